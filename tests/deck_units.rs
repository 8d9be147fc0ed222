//! A `[structure.nastran]` deck in inches, pounds-force and seconds (`units = "in_lbf_s"`),
//! through the real binary. The test writes the clamped fin's mesh twice as free-field decks,
//! from the same nodes and elements: once in SI, once with every value converted by the exact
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

fn real(v: f64) -> String {
    format!("{v:.17e}").to_uppercase()
}

/// The clamped fin as a free-field deck, every length divided by `l`, force by `f` and mass
/// by `m` (SI: all 1).
fn deck(l: f64, f: f64, m: f64, wtmass: Option<f64>) -> String {
    let model =
        pneuflutter::model::load(std::path::Path::new(&example("clamped_fin.toml"))).unwrap();
    let StructureSpec::Fin(spec) = &model.structure else {
        panic!("a fin")
    };
    let fin = fin_structure(spec, 0.0);
    let (mesh, sections, _) = fin.mesh_sections().unwrap();
    let stress = f / (l * l);
    let density = m / (l * l * l);
    let mut d = String::from("SOL 103\nCEND\nBEGIN BULK\n");
    if let Some(w) = wtmass {
        d.push_str(&format!("PARAM,WTMASS,{}\n", real(w)));
    }
    let mut masses = m;
    if let Some(w) = wtmass {
        masses *= w;
    }
    for (i, p) in mesh.nodes.iter().enumerate() {
        d.push_str(&format!(
            "GRID,{},,{},{},0.,,126\n",
            i + 1,
            real(p[0] / l),
            real(p[1] / l)
        ));
    }
    let hinge = mesh.n_nodes() + 1;
    let x_h = spec.hinge_chord_fraction * spec.planform.root_chord_m;
    d.push_str(&format!("GRID,{hinge},,{},0.,0.\n", real(x_h / l)));
    for (e, (q, s)) in mesh.elements.iter().zip(&sections).enumerate() {
        let id = e + 1;
        d.push_str(&format!(
            "CQUAD4,{id},{id},{},{},{},{}\n",
            q[0] + 1,
            q[1] + 1,
            q[2] + 1,
            q[3] + 1
        ));
        d.push_str(&format!(
            "PSHELL,{id},{id},{},{id},,{id}\n",
            real(s.thickness_m / l)
        ));
        d.push_str(&format!(
            "MAT1,{id},{},,{},{}\n",
            real(s.young_pa / stress),
            real(s.poisson_ratio),
            real(s.density_kg_m3 / density * m / masses)
        ));
    }
    for j in 0..=mesh.n_x {
        d.push_str(&format!(
            "RBE2,{},{hinge},123456,{}\n",
            1000 + j,
            mesh.node_index(0, j) + 1
        ));
    }
    d.push_str(&format!("SPC1,1,12346,{hinge}\n"));
    // A 2 g mass 3 mm aft and 2 mm outboard of a mid-span grid; the pitch inertia on the hinge.
    let mid = mesh.node_index(6, 4) + 1;
    d.push_str(&format!(
        "CONM2,6001,{mid},,{},{},{},0.\n",
        real(0.002 / masses),
        real(0.003 / l),
        real(0.002 / l)
    ));
    d.push_str(&format!(
        "CONM2,6002,{hinge},,0.,,,,,+\n+,0.,0.,{},0.,0.,0.\n",
        real(2.5e-6 / (masses * l * l))
    ));
    // The pitch spring (N·m/rad) and a grounded spring on a tip grid's deflection (N/m).
    d.push_str(&format!(
        "CELAS2,5001,{},{hinge},5\n",
        real(150.5 / (f * l))
    ));
    let tip = mesh.node_index(mesh.n_y, mesh.n_x) + 1;
    d.push_str(&format!("CELAS2,5002,{},{tip},3\n", real(4.0e3 / (f / l))));
    d.push_str("ENDDATA\n");
    d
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
    // Measured 1.7e-9 in velocity, 1.8e-10 in frequency: the root locus's crossing refined
    // from modes equal to round-off (7.7e-16).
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
            si.replace("ENDDATA", "CELAS2,5009,1.,3,3,4,5\nENDDATA"),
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
