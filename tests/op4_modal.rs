//! A modal model whose matrices and QHH come from an OP4 file
//! (`examples/modal_section_op4.toml` + `modal_section.op4`) against the same model given as
//! TOML arrays and a `.qtab` (`examples/modal_section.toml`): the OP4 file is written by
//! pyNastran 1.4.1 (the independent party, `tests/oracle/modal_op4.py`) from the TOML model's
//! numbers, and `flutter --method pk --json` must give the same JSON to the bit. The same
//! matrices in inches, pounds-force and seconds (`units = "in_lbf_s"`) give the same flutter
//! point to rounding. Bad OP4 references are errors naming the model file and the key.

mod common;
use common::*;

use std::path::{Path, PathBuf};

/// pyNastran writes the modal section's OP4 to `dir/modal_section.op4` (`units` "si" or
/// "in_lbf_s"); returns the `q_mach_k = [...]` line it prints.
fn pynastran_op4(dir: &Path, units: &str) -> String {
    std::fs::create_dir_all(dir).unwrap();
    let out = oracle::script("modal_op4.py")
        .arg(example("modal_section.toml"))
        .arg(dir.join("modal_section.op4"))
        .arg(units)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The flutter JSON without the fields that name the model and its table.
fn flutter_pk(model: &str) -> serde_json::Value {
    let mut v = json(&["flutter", model, "--method", "pk", "--json"]);
    let o = v.as_object_mut().unwrap();
    o.remove("model");
    o.remove("q_table");
    v
}

#[test]
fn the_shipped_op4_example_is_what_pynastran_writes() {
    let dir = scratch("op4_modal_regenerate");
    let pairs = pynastran_op4(&dir, "si");
    let shipped = std::fs::read(example("modal_section.op4")).unwrap();
    let written = std::fs::read(dir.join("modal_section.op4")).unwrap();
    assert!(
        shipped == written,
        "examples/modal_section.op4 is pyNastran's output byte for byte"
    );
    // The model's q_mach_k lists the pairs in the QHH's column order.
    let printed: toml::Table = toml::from_str(&pairs).unwrap();
    let model: toml::Table =
        toml::from_str(&std::fs::read_to_string(example("modal_section_op4.toml")).unwrap())
            .unwrap();
    assert_eq!(printed["q_mach_k"], model["aerodynamics"]["q_mach_k"]);
}

#[test]
fn flutter_on_op4_matrices_equals_the_toml_and_qtab_model_to_the_bit() {
    let from_op4 = flutter_pk(&example("modal_section_op4.toml"));
    let from_toml = flutter_pk(&example("modal_section.toml"));
    assert_eq!(from_op4, from_toml);
    let u = from_op4["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    assert!((u - 218.3915).abs() < 1e-3, "{u}");
}

/// `examples/modal_section_op4.toml` with one substitution, in a scratch directory beside the
/// OP4 file `op4` (copied as modal_section.op4).
fn edited(tag: &str, op4: &Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(example("modal_section_op4.toml")).unwrap();
    assert!(text.contains(from), "the example holds `{from}`");
    let dir = scratch(tag);
    std::fs::create_dir_all(&dir).unwrap();
    if op4 != dir.join("modal_section.op4") {
        std::fs::copy(op4, dir.join("modal_section.op4")).unwrap();
    }
    let p = dir.join("model.toml");
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    p
}

#[test]
fn matrices_in_inches_pounds_and_seconds_give_the_same_flutter_point() {
    let dir = scratch("op4_modal_in_lbf_s_op4");
    pynastran_op4(&dir, "in_lbf_s");
    let op4 = dir.join("modal_section.op4");
    let model = edited(
        "op4_modal_in_lbf_s",
        &op4,
        "units = \"si\"",
        "units = \"in_lbf_s\"",
    );
    let us = flutter_pk(model.to_str().unwrap());
    let si = flutter_pk(&example("modal_section.toml"));
    for (a, b) in us["flutter"]
        .as_array()
        .unwrap()
        .iter()
        .zip(si["flutter"].as_array().unwrap())
    {
        for key in ["velocity_m_s", "frequency_hz"] {
            let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-12 * y.abs().max(1.0),
                "{key}: {x} vs {y}"
            );
        }
    }
    // Read as SI, the same file is another model (its matrices 8.9 and 6.1e4 times larger).
    let wrong = edited(
        "op4_modal_in_lbf_s_as_si",
        &op4,
        "units = \"si\"",
        "units = \"si\"",
    );
    let w = flutter_pk(wrong.to_str().unwrap());
    assert_ne!(w["flutter"], si["flutter"]);
}

#[test]
fn bad_op4_references_name_the_model_file_and_the_key() {
    let op4 = PathBuf::from(example("modal_section.op4"));
    let cases = [
        (
            "mass = \"MHH\"",
            "mass = [[\"x\"]]",
            "(key `mass`): expected an array of rows of numbers, or the name of a matrix",
        ),
        (
            "mass = \"MHH\"",
            "mass = \"MXX\"",
            "key `structure.modal.mass` = \"MXX\"",
        ),
        (
            "mass = \"MHH\"",
            "mass = \"MXX\"",
            "no matrix named `MXX` (the file holds `MHH`, `BHH`, `KHH`, `QHH`)",
        ),
        (
            "mass = \"MHH\"",
            "mass = \"QHH\"",
            "structure.modal.mass = \"QHH\" is 2 × 194 in the OP4 file, expected 2 × 2",
        ),
        (
            "op4 = \"modal_section.op4\"\n",
            "",
            "key `structure.modal.op4` is missing",
        ),
        (
            "op4 = \"modal_section.op4\"",
            "op4 = \"none.op4\"",
            "key `structure.modal.op4` = \"none.op4\"",
        ),
        (
            "units = \"si\"",
            "units = \"imperial\"",
            "structure.modal.units",
        ),
        (
            "q_matrix = \"QHH\"",
            "q_matrix = \"KHH\"",
            "matrix `KHH` is 2 × 2, expected 2 × 194",
        ),
        (
            "q_matrix = \"QHH\"",
            "q_matrix = \"QXX\"",
            "key `aerodynamics.q_matrix` = \"QXX\"",
        ),
        (
            "reference_semichord_m = 1.0\n",
            "",
            "key `aerodynamics.reference_semichord_m` is missing",
        ),
        (
            "q_mach_k = [",
            "q_mach_k = [[0.0, -1.0],",
            "aerodynamics.q_mach_k[0]",
        ),
        (
            "q_mach_k = [",
            "q_mach_k = [[0.0, 5.0],",
            "matrix `QHH` is 2 × 194, expected 2 × 196",
        ),
        (
            "q_op4 = \"modal_section.op4\"",
            "q_op4 = \"modal_section.op4\"\nq_table = \"x.qtab\"",
            "not both",
        ),
    ];
    for (i, (from, to, expected)) in cases.iter().enumerate() {
        let p = edited(&format!("op4_modal_bad_{i}"), &op4, from, to);
        let e = failure(&["flutter", p.to_str().unwrap(), "--method", "pk", "--json"]);
        assert!(
            e.contains("model.toml") && e.contains(expected),
            "case {i}: {e}"
        );
    }
    // A QHH whose pairs miss k = 0: the table's own error, naming the OP4 matrix.
    let p = edited(
        "op4_modal_bad_k0",
        &op4,
        "[0.0, 0.0], [0.0, 0.02]",
        "[0.0, 0.5], [0.0, 0.02]",
    );
    let e = failure(&["flutter", p.to_str().unwrap(), "--method", "pk"]);
    assert!(
        e.contains("aerodynamics.q_op4") && e.contains("matrix QHH") && e.contains("k = 0"),
        "{e}"
    );
}

#[test]
fn mkaero_pairs_and_refc_from_a_pynastran_deck_give_the_same_flutter() {
    let dir = scratch("op4_modal_deck");
    std::fs::create_dir_all(&dir).unwrap();
    let deck = dir.join("flutter.bdf");
    let out = oracle::script("mkaero_deck.py")
        .arg(example("modal_section.toml"))
        .arg(&deck)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let expected: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Our reader lists the pairs in pyNastran's mklist() order, REFC as written.
    let cards = pneuflutter::nastran::deck::read_aero(&deck).unwrap();
    let pairs: Vec<(f64, f64)> = expected["mach_k"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    assert_eq!(cards.mach_k, pairs);
    assert_eq!(cards.reference_chord, expected["refc"].as_f64());
    // The model with q_deck instead of q_mach_k and reference_semichord_m.
    let text = std::fs::read_to_string(example("modal_section_op4.toml")).unwrap();
    let start = text.find("q_mach_k = [").unwrap();
    let end = start + text[start..].find("\n]\n").unwrap() + 3;
    let text = format!(
        "{}q_deck = \"flutter.bdf\"\n{}",
        &text[..start],
        &text[end..]
    )
    .replacen("reference_semichord_m = 1.0\n", "", 1);
    std::fs::copy(example("modal_section.op4"), dir.join("modal_section.op4")).unwrap();
    let model = dir.join("model.toml");
    std::fs::write(&model, text).unwrap();
    let from_deck = flutter_pk(model.to_str().unwrap());
    assert_eq!(from_deck, flutter_pk(&example("modal_section.toml")));
}
