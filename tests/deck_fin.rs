//! `[structure.nastran]`, a fin given as a bulk-data deck, against the TOML fin the deck was
//! written from. pyNastran 1.4.1 (the independent writer, pinned in
//! `tests/oracle/requirements.txt`; `tests/oracle/deck_fin.py`) writes the TOML fin's own mesh
//! (nodes, quads, each element's thickness and material, the hinge as RBE2 + SPC1, the pitch
//! spring and inertia as CELAS2 and CONM2) in large field and in large field with double
//! precision; `pneuflutter modes DECK_MODEL --json` (the real binary) must list the TOML fin's
//! modes: the same names and kinds, frequencies to 1e-10 relative, and (through the library)
//! the same mode shapes at every node up to sign to 1e-10 of the mode's peak, and the same
//! relative pitch. The shipped `examples/clamped_fin_deck.toml` (its deck written by
//! `export --format bdf`) lists the clamped fin's modes and flutters where the clamped fin does,
//! to the difference of the spline against the FE interpolation (measured and bounded here).
//! Decks we cannot represent are refused naming the deck, the card, its id and what is allowed.

mod common;
use common::*;

use std::path::{Path, PathBuf};

use pneuflutter::model::spec::StructureSpec;
use pneuflutter::system::{BuiltStructure, build_structure};

/// The `[structure.nastran]` block of a deck model with the TOML fin's planform and modes.
fn nastran_block(spec: &pneuflutter::model::FinSpec, deck: &str, hinge: usize) -> String {
    let p = spec.planform;
    format!(
        "[structure.nastran]\ndeck = \"{deck}\"\nhinge_grid = {hinge}\nmodes = {}\ndamping_ratio = {}\nroot_chord_m = {}\ntip_chord_m = {}\nspan_m = {}\nsweep_le_deg = {}\n\n",
        spec.modes,
        spec.damping_ratio,
        p.root_chord_m,
        p.tip_chord_m,
        p.span_m,
        p.sweep_le_rad.to_degrees()
    )
}

/// The model text with its `[structure.fin]` tables replaced by `block`.
fn with_structure(text: &str, block: &str) -> String {
    let start = text.find("[structure.fin]").unwrap();
    let end = text.find("[aerodynamics]").unwrap();
    format!("{}{block}{}", &text[..start], &text[end..])
}

/// pyNastran's deck of the fin of `toml` (with the hinge spring `spring`), in `dir`, and the
/// deck model beside it; returns the deck model's path.
fn pynastran_deck_model(toml: &Path, dir: &Path, size: &str, spring: f64) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let model = pneuflutter::model::load(toml).unwrap();
    let StructureSpec::Fin(spec) = &model.structure else {
        panic!("a fin model")
    };
    let (mesh_json, mesh) = oracle::fin_mesh_json(
        spec,
        spring,
        spec.fictitious_pitch_inertia_kg_m2,
        serde_json::json!({}),
    );
    let json_path = dir.join("mesh.json");
    std::fs::write(&json_path, mesh_json.to_string()).unwrap();
    let deck = dir.join("fin.bdf");
    oracle::run(
        "deck_fin.py",
        &[
            json_path.as_os_str(),
            deck.as_os_str(),
            std::ffi::OsStr::new(size),
        ],
    );
    let text = std::fs::read_to_string(toml).unwrap();
    let deck_model = dir.join("deck_model.toml");
    std::fs::write(
        &deck_model,
        with_structure(&text, &nastran_block(spec, "fin.bdf", mesh.n_nodes() + 1)),
    )
    .unwrap();
    deck_model
}

/// `modes --json` of both models (with `extra` flags on the TOML one) agree: names, kinds,
/// frequencies to 1e-10; through the library, the shapes and relative pitch to 1e-10.
fn same_modes(toml: &Path, deck_model: &Path, toml_spring: Option<f64>) -> f64 {
    let spring = toml_spring.map(|k| k.to_string());
    let mut args = vec!["modes", toml.to_str().unwrap(), "--json"];
    if let Some(k) = &spring {
        args.extend(["--pitch-stiffness", k]);
    }
    let a = json(&args);
    let out = succeed(&["modes", deck_model.to_str().unwrap(), "--json"]);
    let b: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning:") && stderr.contains("EIGRL"),
        "the cards not read are named: {stderr}"
    );
    let (ma, mb) = (
        a["modes"].as_array().unwrap(),
        b["modes"].as_array().unwrap(),
    );
    assert_eq!(ma.len(), mb.len());
    let mut worst = 0.0f64;
    for (x, y) in ma.iter().zip(mb) {
        assert_eq!(x["description"], y["description"]);
        assert_eq!(x["kind"], y["kind"]);
        let (fa, fb) = (
            x["frequency_hz"].as_f64().unwrap(),
            y["frequency_hz"].as_f64().unwrap(),
        );
        let rel = (fa - fb).abs() / fa.max(1e-300);
        if fa == 0.0 {
            assert_eq!(fb, 0.0, "{x} {y}");
        } else {
            assert!(rel < 1e-10, "{x} vs {y}: {rel:e}");
            worst = worst.max(rel);
        }
    }
    // Shapes and relative pitch through the library.
    let (ta, _) = build_structure(&pneuflutter::model::load(toml).unwrap(), toml_spring).unwrap();
    let (tb, _) = build_structure(&pneuflutter::model::load(deck_model).unwrap(), None).unwrap();
    let (BuiltStructure::Fin(fa), BuiltStructure::Deck(fb)) = (&ta, &tb) else {
        panic!("a TOML fin and a deck fin")
    };
    for j in 0..fa.modal.n_modes() {
        let w = fa.shapes.nodal_w(j);
        let peak = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let dot: f64 = (0..w.len()).map(|i| w[i] * fb.full[(3 * i, j)]).sum();
        let sign = dot.signum();
        for (i, wi) in w.iter().enumerate() {
            let d = (sign * fb.full[(3 * i, j)] - wi).abs();
            assert!(
                d < 1e-10 * peak,
                "mode {} node {i}: {d:e} of {peak:e}",
                j + 1
            );
        }
        let (ra, rb) = (fa.modal.relative_pitch[j], fb.modal.relative_pitch[j]);
        assert!(
            (ra - sign * rb).abs() < 1e-10 * ra.abs().max(1e-3),
            "mode {} pitch {ra} vs {rb}",
            j + 1
        );
    }
    worst
}

#[test]
fn a_pynastran_deck_of_the_clamped_fin_has_the_toml_fins_modes() {
    for size in ["16", "double"] {
        let dir = scratch(&format!("deck_fin_clamped_{size}"));
        let deck_model =
            pynastran_deck_model(Path::new(&example("clamped_fin.toml")), &dir, size, 0.0);
        let worst = same_modes(Path::new(&example("clamped_fin.toml")), &deck_model, None);
        eprintln!("{size}: largest relative frequency difference {worst:.1e}");
    }
}

#[test]
fn a_pynastran_deck_of_a_swept_two_zone_fin_with_spring_and_inertia_has_its_modes() {
    let text = std::fs::read_to_string(example("clamped_fin.toml")).unwrap();
    let edited = [
        ("tip_chord_m = 0.10", "tip_chord_m = 0.06"),
        ("sweep_le_deg = 0.0", "sweep_le_deg = 23.0"),
        (
            "thickness_tip_m = 0.00227387",
            "thickness_tip_m = 0.0013\ntrailing_edge_thickness_ratio = 0.7\nrear_modulus_ratio = 0.65\nfictitious_pitch_inertia_kg_m2 = 2.5e-6",
        ),
    ]
    .iter()
    .fold(text, |t, (from, to)| {
        assert!(t.contains(from), "{from}");
        t.replacen(from, to, 1)
    });
    let dir = scratch("deck_fin_swept");
    std::fs::create_dir_all(&dir).unwrap();
    let toml = dir.join("fin.toml");
    std::fs::write(&toml, edited).unwrap();
    // The spring is the deck's CELAS2 (the deck model adds none); the TOML fin gets it by flag.
    let deck_model = pynastran_deck_model(&toml, &dir.join("deck"), "16", 150.5);
    let worst = same_modes(&toml, &deck_model, Some(150.5));
    eprintln!("swept: largest relative frequency difference {worst:.1e}");
}

/// The shipped example: its deck is `export --format bdf` of examples/clamped_fin.toml.
#[test]
fn the_shipped_deck_example_lists_the_clamped_fins_modes_and_flutters_where_it_does() {
    let deck = example("clamped_fin_deck.toml");
    let worst = same_modes(
        Path::new(&example("clamped_fin.toml")),
        Path::new(&deck),
        None,
    );
    eprintln!("example: largest relative frequency difference {worst:.1e}");
    let flutter = |model: &str| {
        let v = json(&["flutter", model, "--json"]);
        let f = &v["flutter"][0];
        assert_eq!(f["kind"], "flutter", "{v}");
        (
            f["velocity_m_s"].as_f64().unwrap(),
            f["frequency_hz"].as_f64().unwrap(),
        )
    };
    let (ua, fa) = flutter(&example("clamped_fin.toml"));
    let (ub, fb) = flutter(&deck);
    let (du, df) = ((ub - ua) / ua, (fb - fa) / fa);
    eprintln!(
        "flutter: TOML fin {ua:.2} m/s {fa:.2} Hz, deck fin {ub:.2} m/s {fb:.2} Hz ({du:+.2e}, {df:+.2e})"
    );
    // Measured: +1.2e-3 in velocity, +5.3e-4 in frequency (root locus, free pitch).
    assert!(du.abs() < 3e-3 && df.abs() < 3e-3, "{du} {df}");
}

/// A small hand-written deck (free field): one CQUAD4 on four grids, clamped on one edge.
const PLATE: &str = "BEGIN BULK
GRID,1,,0.,0.,0.
GRID,2,,0.1,0.,0.
GRID,3,,0.1,0.1,0.
GRID,4,,0.,0.1,0.
CQUAD4,1,1,1,2,3,4
PSHELL,1,1,0.002,1,,1
MAT1,1,7.1+10,,0.33,2800.
SPC1,1,345,1,2
ENDDATA
";

fn deck_case(tag: &str, deck: &str, keys: &str) -> (String, String) {
    let dir = scratch(&format!("deck_fin_bad_{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("plate.bdf"), deck).unwrap();
    let text = std::fs::read_to_string(example("clamped_fin.toml")).unwrap();
    let block = format!(
        "[structure.nastran]\ndeck = \"plate.bdf\"\nmodes = 2\nroot_chord_m = 0.1\ntip_chord_m = 0.1\nspan_m = 0.1\n{keys}\n\n"
    );
    let model = dir.join("model.toml");
    std::fs::write(&model, with_structure(&text, &block)).unwrap();
    let m = model.to_string_lossy().into_owned();
    let err = failure(&["modes", &m, "--json"]);
    (m, err)
}

#[test]
fn decks_we_cannot_represent_are_refused_naming_the_deck_the_card_and_what_is_allowed() {
    // The plain plate is read: the first mode of the one clamped quad (its second, a torsion
    // across one element, is a half-wave per grid: refused below, "too_coarse").
    let dir = scratch("deck_fin_ok_plate");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("plate.bdf"), PLATE).unwrap();
    let text = std::fs::read_to_string(example("clamped_fin.toml")).unwrap();
    let block = "[structure.nastran]\ndeck = \"plate.bdf\"\nmodes = 1\nroot_chord_m = 0.1\ntip_chord_m = 0.1\nspan_m = 0.1\n\n";
    let model = dir.join("model.toml");
    std::fs::write(&model, with_structure(&text, block)).unwrap();
    let v = json(&["modes", model.to_str().unwrap(), "--json"]);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 1);
    assert!(
        modes
            .iter()
            .all(|m| m["frequency_hz"].as_f64().unwrap() > 0.0),
        "{v}"
    );
    let cases: &[(&str, String, &str, &[&str])] = &[
        (
            "ctria3_collinear",
            PLATE.replace("ENDDATA", "GRID,5,,0.05,0.,0.\nCTRIA3,2,1,1,5,2\nENDDATA"),
            "",
            &["plate.bdf", "CTRIA3 2", "no area", "allowed: a triangle"],
        ),
        (
            "too_coarse",
            PLATE.to_string(),
            "",
            &[
                "mesh too coarse for mode 2",
                "grid",
                "structure.nastran.modes",
            ],
        ),
        (
            "out_of_plane",
            PLATE.replace("GRID,3,,0.1,0.1,0.", "GRID,3,,0.1,0.1,0.01"),
            "",
            &["plate.bdf", "GRID 3", "out-of-plane", "allowed"],
        ),
        (
            "mid3_blank",
            PLATE.replace("PSHELL,1,1,0.002,1,,1", "PSHELL,1,1,0.002,1"),
            "",
            &["PSHELL 1", "MID3 is blank", "allowed: MID3 = 1"],
        ),
        (
            "zoffs",
            PLATE.replace("CQUAD4,1,1,1,2,3,4", "CQUAD4,1,1,1,2,3,4,,0.001"),
            "",
            &["CQUAD4 1", "ZOFFS", "allowed"],
        ),
        (
            "g_inconsistent",
            PLATE.replace("MAT1,1,7.1+10,,0.33", "MAT1,1,7.1+10,2.+10,0.33"),
            "",
            &["MAT1 1", "G = ", "allowed: G blank"],
        ),
        (
            "enforced",
            PLATE.replace("SPC1,1,345,1,2", "SPC,1,1,3,0.01"),
            "",
            &["SPC 1", "enforced", "allowed: D blank or 0"],
        ),
        (
            "wtmass",
            PLATE.replace("ENDDATA", "PARAM,WTMASS,0.00259\nENDDATA"),
            "",
            &["PARAM WTMASS = 0.00259", "allowed: WTMASS 1"],
        ),
        (
            "two_sets",
            PLATE.replace("SPC1,1,345,1,2", "SPC1,1,345,1,2\nSPC1,2,345,1,2"),
            "",
            &["plate.bdf", "sets", "structure.nastran.spc_set"],
        ),
        (
            "hinge",
            PLATE.to_string(),
            "hinge_grid = 77",
            &[
                "structure.nastran.hinge_grid = 77",
                "not a GRID of",
                "allowed",
            ],
        ),
        (
            "planform",
            PLATE.to_string(),
            "root_leading_edge_m = [0.05, 0.0]",
            &["planform", "outside the plates", "root_leading_edge_m"],
        ),
        (
            "spring_without_hinge",
            PLATE.to_string(),
            "pitch_stiffness_nm_per_rad = 10.0",
            &["structure.nastran.pitch_stiffness_nm_per_rad", "hinge_grid"],
        ),
    ];
    for (tag, deck, keys, wants) in cases {
        let (model, err) = deck_case(tag, deck, keys);
        assert!(err.contains(&model), "{tag}: the model file in {err}");
        assert!(err.contains("structure.nastran"), "{tag}: the key in {err}");
        for w in *wants {
            assert!(err.contains(w), "{tag}: `{w}` not in {err}");
        }
        assert!(!err.contains("panicked"), "{tag}: {err}");
    }
}
