//! The typical section's OP4 round trip: the Hodges & Pierce section of
//! `examples/typical_section.toml` (its generalized mass and stiffness as the typical-section
//! path builds them, and Theodorsen's exact Q(ik) at 97 reduced frequencies, the table of
//! `examples/modal_section.qtab`) written by pneuflutter's own OP4 writer (`nastran::op4`, the
//! writer of `export --format op4`) as MHH, KHH, BHH and QHH, in text and in binary, and read
//! back as a `[structure.modal] op4` model with `q_op4`: `flutter --method pk --json` gives the
//! flutter point of the same section given as TOML + `.qtab` (`examples/modal_section.toml`) to
//! the bit, and the typical section's own p-k flutter point (exact Theodorsen, no table) to the
//! table's interpolation error (measured 1.4e-8 in velocity, 1.2e-8 in frequency; bound 1e-6).
//!
//! `export --format op4|csv` on the typical section itself writes the same: its matrices and
//! Theodorsen's Q(ik) on the same 97 reduced frequencies, with a `modal_model.toml` that reads
//! them (the last test).

mod common;
use common::*;

use std::path::Path;

use pneuflutter::aero::unsteady::theodorsen::TheodorsenSection;
use pneuflutter::analysis::section_flutter::SectionSystem;
use pneuflutter::model::load;
use pneuflutter::nastran::op4::{self, Encoding, Op4Matrix};

/// The reduced frequencies of `examples/modal_section.qtab` (tests/modal_section.rs).
fn table_k() -> Vec<f64> {
    let mut k: Vec<f64> = (0..=50).map(|i| 0.02 * f64::from(i)).collect();
    k.extend((11..=40).map(|i| 0.1 * f64::from(i)));
    k.extend((9..=24).map(|i| 0.5 * f64::from(i)));
    k
}

fn pk(model: &str) -> (f64, f64) {
    let v = json(&["flutter", model, "--method", "pk", "--json"]);
    let f = &v["flutter"][0];
    (
        f["velocity_m_s"].as_f64().unwrap(),
        f["frequency_hz"].as_f64().unwrap(),
    )
}

#[test]
fn the_typical_sections_matrices_as_op4_give_its_flutter_point() {
    let sys =
        SectionSystem::build(&load(Path::new(&example("typical_section.toml"))).unwrap()).unwrap();
    let t = sys.section.expect("a typical section");
    let aero = TheodorsenSection {
        semichord_m: t.semichord_m,
        span_m: 1.0,
        elastic_axis_a: t.elastic_axis_semichords,
    };
    let ks = table_k();
    let n = 2;
    let q = faer::Mat::<faer::c64>::from_fn(n, n * ks.len(), |i, c| aero.q(ks[c / n])[(i, c % n)]);
    let m = &sys.modal;
    let matrices = [
        Op4Matrix::from_real("MHH", &m.mass),
        Op4Matrix::from_real("KHH", &m.stiffness),
        Op4Matrix::from_real("BHH", &m.damping),
        Op4Matrix::from_complex("QHH", &q),
    ];
    let pairs: Vec<String> = ks.iter().map(|k| format!("[0.0, {k:?}]")).collect();
    let reference = pk(&example("modal_section.toml"));
    let exact = pk(&example("typical_section.toml"));
    for (tag, encoding) in [
        ("text", Encoding::Text),
        ("binary", Encoding::BinaryLittleEndian),
    ] {
        let dir = scratch(&format!("section_op4_{tag}"));
        std::fs::create_dir_all(&dir).unwrap();
        op4::write(&dir.join("section.op4"), &matrices, encoding).unwrap();
        let model = format!(
            "[model]\nname = \"typical section from OP4\"\n\n[structure.modal]\nmode_names = [\"heave\", \"pitch\"]\nop4 = \"section.op4\"\nmass = \"MHH\"\nstiffness = \"KHH\"\ndamping = \"BHH\"\n\n[aerodynamics]\ntheory = \"tabulated\"\nq_op4 = \"section.op4\"\nq_matrix = \"QHH\"\nreference_semichord_m = {:?}\nq_mach_k = [{}]\n\n[flight]\naltitude_m = 0.0\n\n[analysis]\nvelocity_min_m_s = 10.0\nvelocity_max_m_s = 300.0\nvelocity_points = 59\n",
            t.semichord_m,
            pairs.join(", ")
        );
        let path = dir.join("model.toml");
        std::fs::write(&path, model).unwrap();
        let got = pk(path.to_str().unwrap());
        eprintln!(
            "{tag}: OP4 model {got:?}, TOML + .qtab {reference:?}, typical section {exact:?}"
        );
        assert_eq!(
            (got.0.to_bits(), got.1.to_bits()),
            (reference.0.to_bits(), reference.1.to_bits()),
            "{tag}: {got:?} vs {reference:?}"
        );
        assert!(
            ((got.0 - exact.0) / exact.0).abs() < 1e-6
                && ((got.1 - exact.1) / exact.1).abs() < 1e-6,
            "{tag}: {got:?} vs the typical section's {exact:?}"
        );
    }
}

#[test]
fn exporting_the_typical_section_writes_a_modal_model_with_its_flutter_point() {
    // `export` on a typical section with Theodorsen aerodynamics (issue 17): the section as a
    // `[structure.modal]` with Theodorsen's exact Q(ik) tabulated at the 97 reduced
    // frequencies above. Read back (OP4 and CSV + Q.qtab), p-k gives the flutter point of
    // examples/modal_section.toml to the bit and the section's own (exact Theodorsen) to the
    // table's interpolation error (measured 1.4e-8).
    let reference = pk(&example("modal_section.toml"));
    let exact = pk(&example("typical_section.toml"));
    for format in ["op4", "csv"] {
        let dir = scratch(&format!("section_export_{format}"));
        succeed(&[
            "export",
            &example("typical_section.toml"),
            "--velocity",
            "100",
            "--format",
            format,
            "--out",
            dir.to_str().unwrap(),
        ]);
        let got = pk(dir.join("modal_model.toml").to_str().unwrap());
        assert_eq!(
            (got.0.to_bits(), got.1.to_bits()),
            (reference.0.to_bits(), reference.1.to_bits()),
            "{format}: {got:?} vs {reference:?}"
        );
        assert!(
            ((got.0 - exact.0) / exact.0).abs() < 1e-6,
            "{format}: {got:?} vs {exact:?}"
        );
    }
}

/// `structural_damping_g` survives the export: the modal section (tabulated) and the typical
/// section (Theodorsen), each with g = 0.03, exported (CSV and OP4) and read back give the
/// model's own p-k flutter point (the modal section's to the bit, the typical section's to the
/// table's 1e-6), and g = 0.03 moves it away from g = 0's (so a dropped g would fail).
#[test]
fn an_exported_modal_model_keeps_its_structural_damping() {
    let dir = scratch("export_structural_g");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        example("modal_section.qtab"),
        dir.join("modal_section.qtab"),
    )
    .unwrap();
    for (name, exact) in [
        ("modal_section.toml", true),
        ("typical_section.toml", false),
    ] {
        let text = std::fs::read_to_string(example(name)).unwrap();
        assert!(text.contains("structural_damping_g = 0.0\n"));
        let model = dir.join(name);
        std::fs::write(
            &model,
            text.replace(
                "structural_damping_g = 0.0\n",
                "structural_damping_g = 0.03\n",
            ),
        )
        .unwrap();
        let model = model.to_str().unwrap();
        let damped = pk(model);
        let undamped = pk(&example(name));
        assert!(
            ((damped.0 - undamped.0) / undamped.0).abs() > 1e-3,
            "{name}: g = 0.03 {damped:?} vs g = 0 {undamped:?}"
        );
        for format in ["csv", "op4"] {
            let out = dir.join(format!("{name}_{format}"));
            succeed(&[
                "export",
                model,
                "--velocity",
                "100",
                "--format",
                format,
                "--out",
                out.to_str().unwrap(),
            ]);
            let exported = out.join("modal_model.toml");
            let written = std::fs::read_to_string(&exported).unwrap();
            assert!(
                written.contains("structural_damping_g = 3e-2\n"),
                "{written}"
            );
            let got = pk(exported.to_str().unwrap());
            if exact {
                assert_eq!(
                    (got.0.to_bits(), got.1.to_bits()),
                    (damped.0.to_bits(), damped.1.to_bits()),
                    "{name} {format}: {got:?} vs {damped:?}"
                );
            } else {
                assert!(
                    ((got.0 - damped.0) / damped.0).abs() < 1e-6
                        && ((got.1 - damped.1) / damped.1).abs() < 1e-6,
                    "{name} {format}: {got:?} vs {damped:?}"
                );
            }
        }
    }
}
