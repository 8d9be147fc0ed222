//! The full missile's body given as a bulk-data deck (`[structure.missile.body] deck`), against
//! the same body given as the TOML station table. pyNastran 1.4.1 (the independent writer,
//! `tests/oracle/body_deck.py`, pinned in `tests/oracle/requirements.txt`) writes the beam that
//! `examples/full_missile.toml`'s body is solved on (the same nodes, each element's EI and mass
//! per length, the lumped masses as CONM2) as CBAR / PBAR in plane 1 and in plane 2, CBEAM /
//! PBEAM with a G0, and CBAR / PBARL TUBE, in SI and in in-lbf-s with `PARAM,WTMASS`. The body
//! beam read from the deck is the TOML one node by node and element by element (EI and mass
//! per length) with its lumped masses, to 1e-12 (measured ≤ 4e-14: pyNastran prints 13-16
//! digits; the in-lbf-s deck in large field, whose 15 digits beat the 11 of its double
//! precision in inches); the missile's
//! modes are the TOML missile's to 1e-8 (frequencies relative, body shapes relative to each
//! mode's peak, the relative pitch, the layout's mass, centre of mass and inertia; measured
//! 4.8e-9 SI, 2.9e-11 in-lbf-s). Not 1e-10: the dense eigen-solve of this 683-DOF missile
//! resolves its first body bending to about 2e-9 only — the TOML body's own elements perturbed
//! by 7e-16 (the cylinder's) and 4e-14 (the nose's) move it by 2.2e-9, far above the Rayleigh
//! bound of the perturbation, while the identical elements give identical modes to the bit.
//! Through the real binary, the `modes` of the shipped `examples/full_missile_deck.toml` (its
//! deck written by the same script) are the TOML missile's to 1e-8 and its p-k flutter crossing
//! to 1e-9 (measured: the velocity to the bit, the frequency to 2e-12).

mod common;
use common::*;

use std::path::Path;

use pneuflutter::model::{StructureSpec, load};
use pneuflutter::system::missile_structure;

/// `examples/full_missile.toml` with its body's station table and lumped masses replaced by
/// `deck` and the extra body keys.
fn deck_model(deck: &str, extra: &str) -> String {
    let text = std::fs::read_to_string(example("full_missile.toml")).unwrap();
    let mut out = String::new();
    let mut in_masses = false;
    for line in text.lines() {
        if line.starts_with('[') {
            in_masses = line == "[[structure.missile.masses]]";
        }
        let table_key = [
            "stations_m",
            "bending_stiffness_n_m2",
            "mass_per_length_kg_m",
            "elements",
        ]
        .iter()
        .any(|k| line.starts_with(k));
        if in_masses || table_key || line.starts_with("# Shell and structure") {
            continue;
        }
        if line.starts_with("# EI sets the first body bending") {
            out.push_str(&format!("deck = \"{deck}\"\n{extra}"));
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// The TOML missile's body beam as `body.json` for `body_deck.py`.
fn body_json(dir: &Path) {
    let model = load(Path::new(&example("full_missile.toml"))).unwrap();
    let StructureSpec::Missile(spec) = &model.structure else {
        panic!("a missile")
    };
    let s = missile_structure(spec, 0.0);
    let nodes = s.body_nodes();
    let mid = |w: &[f64]| 0.5 * (w[0] + w[1]);
    let ei: Vec<f64> = nodes
        .windows(2)
        .map(|w| s.body.bending_stiffness_at(mid(w)))
        .collect();
    let mpl: Vec<f64> = nodes
        .windows(2)
        .map(|w| s.body.mass_per_length_at(mid(w)))
        .collect();
    let masses: Vec<[f64; 3]> = s
        .body
        .masses
        .iter()
        .map(|m| [m.station_m, m.mass_kg, m.pitch_inertia_kg_m2])
        .collect();
    let v = serde_json::json!({"nodes": nodes, "ei": ei, "mpl": mpl, "masses": masses});
    std::fs::write(dir.join("body.json"), v.to_string()).unwrap();
}

/// Write the deck `name` with pyNastran and the model using it; the model's path.
fn write_deck(dir: &Path, name: &str, units: &str, size: &str) -> String {
    oracle::run(
        "body_deck.py",
        &[
            dir.join("body.json").as_os_str(),
            dir.join(name).as_os_str(),
            units.as_ref(),
            size.as_ref(),
        ],
    );
    let extra = if units == "si" {
        String::new()
    } else {
        format!("units = \"{units}\"\n")
    };
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, deck_model(name, &extra)).unwrap();
    path.to_string_lossy().into_owned()
}

fn modes_of(path: &str) -> pneuflutter::structure::missile::MissileModes {
    let model = load(Path::new(path)).unwrap();
    let StructureSpec::Missile(spec) = &model.structure else {
        panic!("a missile")
    };
    missile_structure(spec, 0.0).build().unwrap()
}

/// Modes of the deck missile against the TOML's: frequencies, names, relative pitch, body
/// shapes and the rigid layout to `tol`.
fn assert_same_modes(
    what: &str,
    toml: &pneuflutter::structure::missile::MissileModes,
    deck: &pneuflutter::structure::missile::MissileModes,
    tol: f64,
) -> f64 {
    let mut worst = 0.0f64;
    assert_eq!(toml.n_dofs, deck.n_dofs, "{what}");
    assert_eq!(toml.body.nodes().len(), deck.body.nodes().len(), "{what}");
    for (j, (a, b)) in toml.modal.modes.iter().zip(&deck.modal.modes).enumerate() {
        assert_eq!(a.description, b.description, "{what} mode {}", j + 1);
        let df = (a.frequency_hz - b.frequency_hz).abs() / a.frequency_hz.max(1.0);
        worst = worst.max(df);
        let w = toml.body.nodal_w(j);
        let wd = deck.body.nodal_w(j);
        let peak = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (x, y) in w.iter().zip(&wd) {
            worst = worst.max((x - y).abs() / peak);
        }
        let (p, q) = (toml.modal.relative_pitch[j], deck.modal.relative_pitch[j]);
        worst = worst.max((p - q).abs() / p.abs().max(1.0));
    }
    let (la, lb) = (&toml.layout, &deck.layout);
    for (x, y) in [
        (la.half_model_mass_kg, lb.half_model_mass_kg),
        (
            la.half_model_pitch_inertia_kg_m2,
            lb.half_model_pitch_inertia_kg_m2,
        ),
        (la.center_of_mass_station_m, lb.center_of_mass_station_m),
    ] {
        worst = worst.max((x - y).abs() / x.abs());
    }
    eprintln!("{what}: worst relative difference {worst:.2e}");
    assert!(worst < tol, "{what}: {worst:e}");
    worst
}

#[test]
fn a_body_deck_written_by_pynastran_gives_the_toml_missiles_modes() {
    let dir = scratch("missile_deck_oracle");
    std::fs::create_dir_all(&dir).unwrap();
    body_json(&dir);
    let toml = modes_of(&example("full_missile.toml"));
    // pyNastran's large field prints 15 digits (its double precision 11 in inches).
    for (name, units, size) in [("si.bdf", "si", "16"), ("in.bdf", "in_lbf_s", "16")] {
        let path = write_deck(&dir, name, units, size);
        let deck = modes_of(&path);
        // The body beam's elements and masses are the TOML's, element by element.
        let body = |p: &str| {
            let model = load(Path::new(p)).unwrap();
            let StructureSpec::Missile(spec) = &model.structure else {
                panic!("a missile")
            };
            let s = missile_structure(spec, 0.0);
            let nodes = s.body_nodes();
            let props: Vec<(f64, f64)> = nodes
                .windows(2)
                .map(|w| {
                    let x = 0.5 * (w[0] + w[1]);
                    (s.body.bending_stiffness_at(x), s.body.mass_per_length_at(x))
                })
                .collect();
            let masses: Vec<(f64, f64, f64)> = s
                .body
                .masses
                .iter()
                .map(|m| (m.station_m, m.mass_kg, m.pitch_inertia_kg_m2))
                .collect();
            (nodes, props, masses)
        };
        let (a, b) = (body(&example("full_missile.toml")), body(&path));
        let tol = 1e-12;
        assert_eq!(a.0.len(), b.0.len());
        for (i, (x, y)) in a.0.iter().zip(&b.0).enumerate() {
            assert!((x - y).abs() < tol, "{units}: node {i}: {x} vs {y}");
        }
        for (e, (x, y)) in a.1.iter().zip(&b.1).enumerate() {
            let d = ((x.0 - y.0) / x.0).abs().max(((x.1 - y.1) / x.1).abs());
            assert!(d < tol, "{units}: element {e}: {x:?} vs {y:?}");
        }
        for (x, y) in a.2.iter().zip(&b.2) {
            let d = (x.0 - y.0).abs() + ((x.1 - y.1) / x.1).abs() + ((x.2 - y.2) / x.2).abs();
            assert!(d < tol, "{units}: mass {x:?} vs {y:?}");
        }
        assert_same_modes(&format!("{units} deck"), &toml, &deck, 1e-8);
        // The deck's warning: EIGRL (and PARAM) not read, the TUBE's shear flexibility noted.
        let model = load(Path::new(&path)).unwrap();
        let w = model.warnings().join("; ");
        assert!(
            w.contains("EIGRL ×1") && w.contains("PBARL 1000 (TUBE)"),
            "{w}"
        );
    }
    // The same in-lbf-s deck read as SI is refused (its PARAM WTMASS).
    let path = dir.join("in_as_si.toml");
    std::fs::write(&path, deck_model("in.bdf", "")).unwrap();
    let err = load(Path::new(&path)).unwrap_err().to_string();
    assert!(
        err.contains("WTMASS") && err.contains("structure.missile.body.units"),
        "{err}"
    );
}

/// The shipped example is the TOML missile: `modes` (names, kinds, frequencies to 1e-8, see
/// the module doc) and the p-k flutter (each crossing's velocity and frequency to 1e-9)
/// through the binary.
#[test]
fn the_shipped_deck_missile_is_the_toml_missile() {
    let a = json(&["modes", &example("full_missile.toml"), "--json"]);
    let b = json(&["modes", &example("full_missile_deck.toml"), "--json"]);
    let (ma, mb) = (
        a["modes"].as_array().unwrap(),
        b["modes"].as_array().unwrap(),
    );
    assert_eq!(ma.len(), 13);
    assert_eq!(ma.len(), mb.len());
    for (x, y) in ma.iter().zip(mb) {
        assert_eq!(x["description"], y["description"]);
        assert_eq!(x["kind"], y["kind"]);
        let (fa, fb) = (
            x["frequency_hz"].as_f64().unwrap(),
            y["frequency_hz"].as_f64().unwrap(),
        );
        assert!((fa - fb).abs() <= 1e-8 * fa.max(1.0), "{x} vs {y}");
    }
    let flutter = |path: &str| {
        json(&["flutter", path, "--method", "pk", "--json"])["flutter"]
            .as_array()
            .unwrap()
            .clone()
    };
    let (fa, fb) = (
        flutter(&example("full_missile.toml")),
        flutter(&example("full_missile_deck.toml")),
    );
    assert!(!fa.is_empty(), "the missile has a crossing");
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(&fb) {
        assert_eq!(x["kind"], y["kind"]);
        for key in ["velocity_m_s", "frequency_hz"] {
            let (p, q) = (x[key].as_f64().unwrap(), y[key].as_f64().unwrap());
            assert!(
                (p - q).abs() <= 1e-9 * p.abs().max(1.0),
                "{key}: {x} vs {y}"
            );
        }
    }
}

/// The model keys of a deck body: the station table, `elements` or `[[masses]]` beside the
/// deck, a missing table without a deck, a bad `units`, `up` or `nose_grid` are refused naming
/// the key and what is allowed; an attachment between two grids splits their element, said in
/// the warning; a deck error names the key, the deck and the card.
#[test]
fn deck_body_keys_are_checked() {
    let dir = scratch("missile_deck_keys");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        example("full_missile_body.bdf"),
        dir.join("full_missile_body.bdf"),
    )
    .unwrap();
    let text = std::fs::read_to_string(example("full_missile_deck.toml")).unwrap();
    let deck_line = "deck = \"full_missile_body.bdf\"\n";
    let model = |name: &str, t: &str| {
        let p = dir.join(name);
        std::fs::write(&p, t).unwrap();
        load(&p)
    };
    let with = |extra: &str| text.replacen(deck_line, &format!("{deck_line}{extra}\n"), 1);
    for (extra, want) in [
        ("elements = 40", "structure.missile.body.elements"),
        (
            "stations_m = [0.0, 4.0]",
            "structure.missile.body.stations_m",
        ),
        ("units = \"imperial\"", "\"in_lbf_s\""),
        ("up = [0.0, 0.0, 0.0]", "structure.missile.body.up"),
        ("up = [1.0, 0.0, 0.0]", "not normal to the body axis"),
        ("nose_grid = 0", "structure.missile.body.nose_grid"),
        ("nose_grid = 45", "nose_grid = 45 is not a grid of a CBAR"),
    ] {
        let err = model("bad.toml", &with(extra)).unwrap_err().to_string();
        assert!(
            err.contains("bad.toml") && err.contains(want),
            "{extra}: {err}"
        );
    }
    let masses = with("").replace(
        "[structure.missile.movable_fin]",
        "[[structure.missile.masses]]\nname = \"x\"\nstation_m = 1.0\nmass_kg = 1.0\n\n[structure.missile.movable_fin]",
    );
    let err = model("bad.toml", &masses).unwrap_err().to_string();
    assert!(err.contains("CONM2"), "{err}");
    let err = model("bad.toml", &text.replace(deck_line, ""))
        .unwrap_err()
        .to_string();
    assert!(err.contains("stations_m") && err.contains("deck"), "{err}");
    // The canard moved 1 cm aft: its hinge falls between two grids.
    let moved = text.replacen(
        "root_leading_edge_station_m = 0.9\n",
        "root_leading_edge_station_m = 0.91\n",
        1,
    );
    let m = model("moved.toml", &moved).unwrap();
    let w = m.warnings().join("; ");
    assert!(
        w.contains("the movable fin's hinge at station 0.9375 m lies between GRID")
            && w.contains("split there"),
        "{w}"
    );
    // A card error through the model names the key and the deck.
    let bdf = std::fs::read_to_string(dir.join("full_missile_body.bdf")).unwrap();
    std::fs::write(dir.join("pinned.bdf"), bdf.replacen("PBARL*", "PBARX*", 1)).unwrap();
    let err = model(
        "pinned.toml",
        &text.replace("full_missile_body.bdf", "pinned.bdf"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("structure.missile.body.deck = \"pinned.bdf\"") && err.contains("1000"),
        "{err}"
    );
}
