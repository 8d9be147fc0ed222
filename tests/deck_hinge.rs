//! A hinge line given by two grids, `[structure.nastran] hinge_grids = [A, B]`, through the
//! real binary on the shipped `examples/clamped_fin_deck.toml`: the line from the hinge grid
//! 118 to grid 111 (the tip grid on the hinge line x = 0.025 m) is the deck's hinge about basic
//! Y, so the modes are those of `hinge_grid = 118` (to 1e-12; the hinge line's kinematics at
//! any angle are checked against the TOML fin in
//! `structure::deck::tests::a_hinge_line_at_any_angle_gives_the_fins_modes`). Bad hinge lines
//! are refused naming the model file, the key, the deck and what is allowed.

mod common;
use common::*;

fn model_with(tag: &str, from: &str, to: &str) -> String {
    let dir = scratch(&format!("deck_hinge_{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        example("clamped_fin_deck.bdf"),
        dir.join("clamped_fin_deck.bdf"),
    )
    .unwrap();
    let text = std::fs::read_to_string(example("clamped_fin_deck.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    let path = dir.join("model.toml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path.to_string_lossy().into_owned()
}

const HINGE: &str = "hinge_grid = 118";

#[test]
fn a_hinge_line_along_the_decks_hinge_axis_gives_the_decks_modes() {
    let line = model_with("line", HINGE, "hinge_grids = [118, 111]");
    let a = json(&["modes", &example("clamped_fin_deck.toml"), "--json"]);
    let b = json(&["modes", &line, "--json"]);
    let (ma, mb) = (
        a["modes"].as_array().unwrap(),
        b["modes"].as_array().unwrap(),
    );
    assert_eq!(ma.len(), 5);
    assert_eq!(ma.len(), mb.len());
    for (x, y) in ma.iter().zip(mb) {
        assert_eq!(x["description"], y["description"]);
        assert_eq!(x["kind"], y["kind"]);
        for key in ["frequency_hz", "relative_pitch"] {
            if let (Some(p), Some(q)) = (x[key].as_f64(), y[key].as_f64()) {
                assert!(
                    (p - q).abs() <= 1e-12 * p.abs().max(1e-9),
                    "{key}: {x} vs {y}"
                );
            }
        }
    }
    // The flutter point through the spline is the hinge grid's too.
    let f = |m: &str| {
        let v = json(&["flutter", m, "--json"]);
        v["flutter"][0]["velocity_m_s"].as_f64().unwrap()
    };
    let (ua, ub) = (f(&example("clamped_fin_deck.toml")), f(&line));
    assert!((ua - ub).abs() <= 1e-9 * ua, "{ua} vs {ub}");
}

#[test]
fn bad_hinge_lines_are_refused_naming_the_key_and_what_is_allowed() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "both",
            "hinge_grid = 118\nhinge_grids = [118, 111]",
            &["structure.nastran.hinge_grid", "hinge_grids", "give one"],
        ),
        (
            "same",
            "hinge_grids = [118, 118]",
            &["structure.nastran.hinge_grids", "two different grids"],
        ),
        (
            "three",
            "hinge_grids = [118, 111, 1]",
            &["structure.nastran.hinge_grids", "two grid ids"],
        ),
        (
            "missing",
            "hinge_grids = [118, 9999]",
            &[
                "structure.nastran.hinge_grids",
                "grid 9999 is not a GRID of",
                "clamped_fin_deck.bdf",
            ],
        ),
        (
            "streamwise",
            "hinge_grids = [118, 1]",
            &[
                "structure.nastran.hinge_grids = [118, 1]",
                "90.0° from basic Y",
                "allowed: within 75°",
            ],
        ),
        (
            "inclined_but_r1_fixed",
            "hinge_grids = [118, 112]",
            &["hinge grid 118", "R1 fixed", "allowed: R1 and R2"],
        ),
    ];
    for (tag, to, wants) in cases {
        let model = model_with(tag, HINGE, to);
        let err = failure(&["modes", &model, "--json"]);
        assert!(err.contains(&model), "{tag}: the model file in {err}");
        for w in *wants {
            assert!(err.contains(w), "{tag}: `{w}` not in {err}");
        }
        assert!(!err.contains("panicked"), "{tag}: {err}");
    }
}

/// The hinge line's second grid B may lie on no element (a grid placed only to give the line):
/// it is used, so the deck's warning does not count it among the grids left out, and the
/// modes are those of the line through a plate grid. Another grid on nothing is still counted.
#[test]
fn a_hinge_line_grid_on_no_element_is_not_an_unused_grid() {
    use pneuflutter::model::load;
    use pneuflutter::system::build_structure;
    let dir = scratch("deck_hinge_b_grid");
    std::fs::create_dir_all(&dir).unwrap();
    let deck = std::fs::read_to_string(example("clamped_fin_deck.bdf")).unwrap();
    assert!(deck.contains("ENDDATA"));
    let text = std::fs::read_to_string(example("clamped_fin_deck.toml")).unwrap();
    let frequencies = |grids: &str, extra: &str| {
        std::fs::write(
            dir.join("clamped_fin_deck.bdf"),
            deck.replacen("ENDDATA", &format!("{extra}ENDDATA"), 1),
        )
        .unwrap();
        let path = dir.join("model.toml");
        std::fs::write(&path, text.replacen(HINGE, grids, 1)).unwrap();
        let model = load(&path).unwrap();
        let (built, _) = build_structure(&model, None).unwrap();
        let f: Vec<f64> = built.modal().modes.iter().map(|m| m.frequency_hz).collect();
        (model.warnings().join("; "), f)
    };
    let (_, plate) = frequencies("hinge_grids = [118, 111]", "");
    let (w, alone) = frequencies("hinge_grids = [118, 500]", "GRID,500,,0.025,0.3,0.\n");
    assert!(!w.contains("GRID(s)"), "{w}");
    for (a, b) in plate.iter().zip(&alone) {
        assert!((a - b).abs() <= 1e-12 * a.max(1.0), "{a} vs {b}");
    }
    let (w, _) = frequencies(
        "hinge_grids = [118, 500]",
        "GRID,500,,0.025,0.3,0.\nGRID,501,,0.5,0.3,0.\n",
    );
    assert!(w.contains("1 GRID(s) on no CQUAD4"), "{w}");
}
