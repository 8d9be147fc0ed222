//! CTRIA3 plates in a `[structure.nastran]` deck, through the real binary. Each CQUAD4 of the
//! shipped `examples/clamped_fin_deck.bdf` (the clamped fin's 12 × 8 mesh) is split into two
//! CTRIA3 on the same grids (in small field, clockwise and counter-clockwise alternately, which
//! is the same element); `pneuflutter modes --json` lists the clamped fin's modes with the same
//! names and kinds, the rigid pitch exact, the elastic frequencies within the triangles'
//! discretization error of the quads'. The reference is the convergence study of the MITC3
//! element (`structure::deck::tests`: Leissa's simply supported square to 0.35 % in λ1 on 16 × 16,
//! and the triangulated fin approaching the quad fin by 3-19 × per mesh halving: 0.84 % at
//! 12 × 8, 0.22 % at 24 × 16). A deck of quads and triangles together lies between the two.

mod common;
use common::*;

/// The shipped deck with its CQUAD4 split into CTRIA3 (`every` = 1: all of them; 2: every
/// other one).
fn triangulated_deck(every: usize) -> String {
    let text = std::fs::read_to_string(example("clamped_fin_deck.bdf")).unwrap();
    let mut out = String::new();
    let mut split = 0;
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("CQUAD4")
            && !rest.starts_with('*')
        {
            let f: Vec<u32> = rest
                .split_whitespace()
                .map(|v| v.parse().unwrap())
                .collect();
            let [e, pid, g1, g2, g3, g4] = f[..] else {
                panic!("{line}")
            };
            if (e as usize).is_multiple_of(every) {
                let field = |v: u32| format!("{v:<8}");
                // Ids 10000 + 2e and 10000 + 2e + 1; the second triangle clockwise on odd e.
                let second = if e % 2 == 1 {
                    [g1, g4, g3]
                } else {
                    [g1, g3, g4]
                };
                for (k, tri) in [[g1, g2, g3], second].into_iter().enumerate() {
                    out.push_str(&format!(
                        "CTRIA3  {}{}{}{}{}\n",
                        field(10000 + 2 * e + k as u32),
                        field(pid),
                        field(tri[0]),
                        field(tri[1]),
                        field(tri[2])
                    ));
                }
                split += 1;
                continue;
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    assert!(split >= 48, "{split} quads split");
    out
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
