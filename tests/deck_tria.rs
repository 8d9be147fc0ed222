//! CTRIA3 plates in a `[structure.nastran]` deck, through the real binary. pyNastran 1.4.1 (the
//! independent writer, `tests/oracle/tria_deck.py`) splits each CQUAD4 of the shipped
//! `examples/clamped_fin_deck.bdf` (the clamped fin's 12 × 8 mesh) into two CTRIA3 on the same
//! grids (large field, clockwise and counter-clockwise alternately, which is the same element); `pneuflutter modes --json` lists the clamped fin's modes with the same
//! names and kinds, the rigid pitch exact, the elastic frequencies within the triangles'
//! discretization error of the quads'. The reference is the convergence study of the MITC3
//! element (`structure::deck::tests`: Leissa's simply supported square to 0.35 % in λ1 on 16 × 16,
//! and the triangulated fin approaching the quad fin by 3-19 × per mesh halving: 0.84 % at
//! 12 × 8, 0.22 % at 24 × 16). A deck of quads and triangles together lies between the two.

mod common;
use common::*;

/// The shipped deck with its CQUAD4 split into CTRIA3 by pyNastran (`every` = 1: all of them;
/// 2: every other one).
fn triangulated_deck(every: usize) -> String {
    let dir = scratch(&format!("deck_tria_writer_{every}"));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("fin.bdf");
    let example = example("clamped_fin_deck.bdf");
    let printed = oracle::output(
        "tria_deck.py",
        &[
            example.as_ref(),
            out.as_os_str(),
            every.to_string().as_ref(),
        ],
    );
    let split: usize = printed.trim().parse().unwrap();
    assert!(split >= 48, "{split} quads split");
    std::fs::read_to_string(out).unwrap()
}

fn modes_of(every: usize) -> Vec<serde_json::Value> {
    let dir = scratch(&format!("deck_tria_{every}"));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("fin.bdf"), triangulated_deck(every)).unwrap();
    let model = std::fs::read_to_string(example("clamped_fin_deck.toml"))
        .unwrap()
        .replace("\"clamped_fin_deck.bdf\"", "\"fin.bdf\"");
    let path = dir.join("model.toml");
    std::fs::write(&path, model).unwrap();
    let v = json(&["modes", path.to_str().unwrap(), "--json"]);
    v["modes"].as_array().unwrap().clone()
}

#[test]
fn a_deck_of_ctria3_lists_the_clamped_fins_modes_to_the_triangles_discretization() {
    let quads = json(&["modes", &example("clamped_fin.toml"), "--json"])["modes"]
        .as_array()
        .unwrap()
        .clone();
    let f = |m: &serde_json::Value| m["frequency_hz"].as_f64().unwrap();
    let mut worst = [0.0f64; 2];
    for (slot, every) in [1, 2].into_iter().enumerate() {
        let tri = modes_of(every);
        assert_eq!(tri.len(), quads.len());
        for (j, (q, t)) in quads.iter().zip(&tri).enumerate() {
            assert_eq!(q["description"], t["description"], "mode {}", j + 1);
            assert_eq!(q["kind"], t["kind"]);
            if f(q) == 0.0 {
                assert_eq!(f(t), 0.0, "the rigid pitch: {t}");
                continue;
            }
            let rel = (f(t) - f(q)) / f(q);
            eprintln!(
                "every {every}: mode {} {}: quads {:.3} Hz, triangles {:.3} Hz ({rel:+.2e})",
                j + 1,
                q["description"],
                f(q),
                f(t)
            );
            worst[slot] = worst[slot].max(rel.abs());
        }
    }
    // Measured: all triangles 8.4e-3 (the unit test's 12 × 8 value), half of them less.
    assert!(worst[0] < 1e-2 && worst[0] > 1e-4, "{worst:?}");
    assert!(worst[1] < worst[0], "{worst:?}");
}
