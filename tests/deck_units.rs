//! A `[structure.nastran]` deck in inches, pounds-force and seconds (`units = "in_lbf_s"`),
//! through the real binary. pyNastran 1.4.1 (the independent writer, `tests/oracle/deck_fin.py`)
//! writes the clamped fin's mesh as large-field decks, from the same nodes and elements: once
//! in SI, once with every value converted by the exact
//! definitions (1 in = 0.0254 m, 1 lbf = 4.448 221 615 260 5 N; masses in lbf·s²/in, or in
//! pounds-mass with `PARAM,WTMASS,0.00259`), with a point mass at an offset (CONM2), the
//! fictitious pitch inertia (CONM2 I22), the pitch spring (CELAS2 on R2, lbf·in/rad) and a
//! translational spring (CELAS2 on T3, lbf/in). `modes --json` of the in-lbf-s decks equals
//! the SI deck's: names, kinds, frequencies and relative pitch to 1e-10 relative; the same
//! in-lbf-s deck read as SI gives other frequencies. The SI deck path is the one checked
//! against the TOML fin and pyNastran in `tests/deck_fin.rs`.

mod common;
use common::*;

use pneuflutter::model::spec::StructureSpec;
use pneuflutter::system::{BuiltStructure, build_structure, fin_structure};

const IN: f64 = 0.0254;
const LBF: f64 = 4.448_221_615_260_5;
/// Pounds-mass per lbf·s²/in: Nastran's customary WTMASS = 1/386.088.
const WTMASS: f64 = 0.00259;

/// The clamped fin as pyNastran writes it (`tests/oracle/deck_fin.py`, large field), every
/// length divided by `l`, force by `f` and mass by `m` (SI: all 1), or with `PARAM,WTMASS` by
/// `m · wtmass`: its mesh, the hinge grid 118 with its RBE2 and SPC1, the fictitious pitch
/// inertia 2.5e-6 kg·m² (CONM2 I22) and a 2 g CONM2 3 mm aft and 2 mm outboard of a mid-span
/// grid. The two springs are appended in free field, 17 digits: the pitch spring 150.5 N·m/rad
/// (CELAS2 on R2) and a grounded 4 kN/m CELAS2 on a tip grid's T3 — pyNastran 1.4.1 writes a
/// CELAS2 in small field whatever the size asked, its K to 7 digits (a 2e-8 error in the
/// frequencies in inches), which is what this test cannot use.
fn deck(l: f64, f: f64, m: f64, wtmass: Option<f64>) -> String {
    let model =
        pneuflutter::model::load(std::path::Path::new(&example("clamped_fin.toml"))).unwrap();
    let StructureSpec::Fin(spec) = &model.structure else {
        panic!("a fin")
    };
    let mesh = fin_structure(spec, 0.0).mesh_sections().unwrap().0;
    let (mesh_json, _) = oracle::fin_mesh_json(
        spec,
        0.0,
        2.5e-6,
        serde_json::json!({
            "point_masses": [[mesh.node_index(6, 4), 0.002, 0.003, 0.002]],
            "units": {"length": l, "force": f, "mass": m, "wtmass": wtmass},
        }),
    );
    // One directory per call: the tests run in parallel, some with the same deck.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = scratch(&format!("deck_units_writer_{call}"));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("mesh.json"), mesh_json.to_string()).unwrap();
    let out = dir.join("fin.bdf");
    oracle::run(
        "deck_fin.py",
        &[
            dir.join("mesh.json").as_os_str(),
            out.as_os_str(),
            std::ffi::OsStr::new("16"),
        ],
    );
    let hinge = mesh.n_nodes() + 1;
    let tip = mesh.node_index(mesh.n_y, mesh.n_x) + 1;
    let real = |v: f64| format!("{v:.17e}").to_uppercase();
    std::fs::read_to_string(out).unwrap()
        + &format!(
            "CELAS2,5001,{},{hinge},5\nCELAS2,5002,{},{tip},3\n",
            real(150.5 / (f * l)),
            real(4.0e3 / (f / l))
        )
}

fn model(tag: &str, deck_text: &str, units: &str) -> String {
    let dir = scratch(&format!("deck_units_{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("fin.bdf"), deck_text).unwrap();
    let text = std::fs::read_to_string(example("clamped_fin_deck.toml"))
        .unwrap()
        .replace("\"clamped_fin_deck.bdf\"", "\"fin.bdf\"")
        .replace(
            "damping_ratio = 0.03",
            &format!("damping_ratio = 0.03\n{units}"),
        );
    let path = dir.join("model.toml");
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

fn modes(path: &str) -> Vec<serde_json::Value> {
    json(&["modes", path, "--json"])["modes"]
        .as_array()
        .unwrap()
        .clone()
}

#[test]
fn a_deck_in_inches_pounds_and_seconds_has_the_si_decks_modes() {
    let si_model = model("si", &deck(1.0, 1.0, 1.0, None), "");
    let si = modes(&si_model);
    let slinch = LBF / IN;
    let us = deck(IN, LBF, slinch, None);
    let lbm = deck(IN, LBF, slinch, Some(WTMASS));
    assert!(us.contains("CONM2") && lbm.contains("WTMASS"));
    let f = |m: &serde_json::Value, k: &str| m[k].as_f64().unwrap();
    for (tag, text) in [("in_lbf_s", &us), ("in_lbm_wtmass", &lbm)] {
        let got = modes(&model(tag, text, "units = \"in_lbf_s\""));
        assert_eq!(got.len(), si.len());
        let mut worst = 0.0f64;
        for (a, b) in si.iter().zip(&got) {
            assert_eq!(a["description"], b["description"]);
            assert_eq!(a["kind"], b["kind"]);
            let (fa, fb) = (f(a, "frequency_hz"), f(b, "frequency_hz"));
            assert!(fa > 0.0, "the spring holds the pitch: {a}");
            let rel = (fa - fb).abs() / fa;
            assert!(rel < 1e-10, "{tag}: {a} vs {b}");
            worst = worst.max(rel);
        }
        // The relative pitch and the mass through the library.
        let build = |m: &str| {
            let model = pneuflutter::model::load(std::path::Path::new(m)).unwrap();
            match build_structure(&model, None).unwrap().0 {
                BuiltStructure::Deck(d) => d,
                _ => panic!("a deck fin"),
            }
        };
        let (a, b) = (
            build(&si_model),
            build(&model(tag, text, "units = \"in_lbf_s\"")),
        );
        assert!(
            (a.mass_kg - b.mass_kg).abs() < 1e-12 * a.mass_kg,
            "{} {}",
            a.mass_kg,
            b.mass_kg
        );
        for (j, (pa, pb)) in a
            .modal
            .relative_pitch
            .iter()
            .zip(&b.modal.relative_pitch)
            .enumerate()
        {
            assert!(
                (pa - pb).abs() < 1e-10 * pa.abs().max(1e-3),
                "mode {}: {pa} vs {pb}",
                j + 1
            );
        }
        eprintln!(
            "{tag}: {:?} Hz, largest relative difference to SI {worst:.1e}",
            got.iter().map(|m| f(m, "frequency_hz")).collect::<Vec<_>>()
        );
    }
    // Frequencies are the same in any coherent system: the conversion shows in the mass and
    // in the geometry the panels see. Read as SI, the inch deck has another mass (its grids in
    // inches); converted, the flutter point is the SI deck's.
    let model_us = model("in_lbf_s", &us, "units = \"in_lbf_s\"");
    let mass = |m: &str| {
        let model = pneuflutter::model::load(std::path::Path::new(m)).unwrap();
        match build_structure(&model, None).unwrap().0 {
            BuiltStructure::Deck(d) => d.mass_kg,
            _ => panic!("a deck fin"),
        }
    };
    let (m_si, m_wrong) = (mass(&si_model), mass(&model("as_si", &us, "")));
    assert!((m_wrong / m_si - 1.0).abs() > 0.1, "{m_si} {m_wrong}");
    let flutter = |m: &str| {
        let v = json(&["flutter", m, "--json"]);
        let f = &v["flutter"][0];
        (
            f["velocity_m_s"].as_f64().unwrap(),
            f["frequency_hz"].as_f64().unwrap(),
        )
    };
    let ((ua, fa), (ub, fb)) = (flutter(&si_model), flutter(&model_us));
    eprintln!("flutter: SI deck {ua} m/s {fa} Hz, in-lbf-s deck {ub} m/s {fb} Hz");
    // Measured 2.0e-9 in velocity, 1.1e-10 in frequency: the root locus's crossing refined
    // from modes equal to 3.2e-12 (pyNastran's large field prints 13-15 digits).
    assert!((ua - ub).abs() < 1e-8 * ua && (fa - fb).abs() < 1e-8 * fa);
}

#[test]
fn unit_errors_name_the_key_and_what_is_allowed() {
    let si = deck(1.0, 1.0, 1.0, None);
    let cases: &[(&str, String, &str, &[&str])] = &[
        (
            "bad_units",
            si.clone(),
            "units = \"imperial\"",
            &["structure.nastran.units", "\"in_lbf_s\""],
        ),
        (
            "wtmass_si",
            si.replace("BEGIN BULK\n", "BEGIN BULK\nPARAM,WTMASS,0.00259\n"),
            "",
            &["PARAM WTMASS = 0.00259", "units = \"in_lbf_s\"", "fin.bdf"],
        ),
        (
            "mixed_spring",
            format!("{si}CELAS2,5009,1.,3,3,4,5\n"),
            "units = \"in_lbf_s\"",
            &["CELAS2 5009", "translation (3) to a rotation", "allowed"],
        ),
    ];
    for (tag, text, units, wants) in cases {
        let m = model(tag, text, units);
        let err = failure(&["modes", &m, "--json"]);
        assert!(err.contains(&m), "{tag}: {err}");
        for w in *wants {
            assert!(err.contains(w), "{tag}: `{w}` not in {err}");
        }
    }
}
