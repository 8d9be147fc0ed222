//! `pneuflutter reproduce`: the paper's Figs 2-11 from the built-in models through the real
//! binary, every figure's files written, and the statements that the calibrated no-friction
//! fin and the full missile reproduce (docs/calibration.md) holding.

mod common;
use common::*;

#[test]
fn reproduce_writes_every_figure_and_the_statements_table() {
    let dir = scratch("reproduce");
    let v = json(&["reproduce", "--out", dir.to_str().unwrap(), "--json"]);
    let figures = v["figures"].as_array().unwrap();
    let numbers: Vec<u64> = figures
        .iter()
        .map(|f| f["number"].as_u64().unwrap())
        .collect();
    assert_eq!(numbers, (2..=11).collect::<Vec<_>>());
    let mut total = 0;
    for f in figures {
        assert!(f.get("error").is_none(), "{f}");
        let statements = f["statements"].as_array().unwrap();
        assert!(!statements.is_empty(), "{f}");
        total += statements.len();
        for p in f["plots"].as_array().unwrap() {
            for ext in ["png", "svg"] {
                let file = dir.join(format!("{}.{ext}", p.as_str().unwrap()));
                assert!(file.metadata().unwrap().len() > 1000, "{}", file.display());
            }
        }
        // Every table is there; a curve that does not exist (friction holding the fin) is a
        // header without rows, but each figure has data.
        let mut rows = 0;
        for t in f["tables"].as_array().unwrap() {
            let text = std::fs::read_to_string(dir.join(t.as_str().unwrap())).unwrap();
            rows += text.lines().count() - 1;
            assert!(!text.contains("NaN") && !text.contains("inf"), "{t}");
        }
        assert!(rows > 0, "{f}: no data");
        for s in statements {
            let verdict = s["verdict"].as_str().unwrap();
            assert!(["holds", "partly", "does_not_hold"].contains(&verdict));
            // A statement that does not hold says why; one that holds has no excuse.
            assert_eq!(s.get("why").is_some(), verdict != "holds", "{s}");
        }
    }
    let counted = ["holds", "partly", "does_not_hold"]
        .iter()
        .map(|k| v[k].as_u64().unwrap() as usize)
        .sum::<usize>();
    assert_eq!(counted, total);
    let holds = |fig: u64, start: &str| {
        let f = &figures[(fig - 2) as usize];
        let s = f["statements"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["statement"].as_str().unwrap().starts_with(start))
            .unwrap_or_else(|| panic!("Fig {fig}: no statement starting {start:?}"));
        assert_eq!(s["verdict"], "holds", "Fig {fig}: {s}");
    };
    holds(2, "Steady state is achieved after about 0.35 s");
    holds(3, "At 545 m/s, DC 20 %");
    holds(3, "At 545 m/s, DC 40 %");
    holds(4, "At 540 m/s, DC 40 %");
    holds(
        5,
        "The minimal flutter velocities are reached at DC = 25-40 %",
    );
    // Issue 15: the friction curve of the recalibrated O-ring (7 bar, 6 s runs with friction).
    holds(
        2,
        "With friction (f1 = 0.06, f2 = 0.08) the saw-tooth amplitudes",
    );
    holds(5, "The friction flutter velocities are larger");
    holds(5, "With friction the flutter velocity is more sensitive");
    // The exact (Floquet) boundary of the stick-slip orbit within 1 % of the paper criterion's
    // at every DC (measured: 0.0-0.11 %, 0.81 % at DC 35 %, where runs from rest beat from
    // 655 m/s while the period-1 orbit stays stable to 659.3 m/s: docs/boundaries.md).
    let curve = |name: &str| -> Vec<(f64, f64)> {
        std::fs::read_to_string(dir.join(name))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let (d, u) = l.split_once(',').unwrap();
                (d.parse().unwrap(), u.parse().unwrap())
            })
            .collect()
    };
    let (paper, exact) = (
        curve("fig05_paper_friction.csv"),
        curve("fig05_floquet_friction.csv"),
    );
    assert_eq!(paper.len(), 20, "{paper:?}");
    assert_eq!(exact.len(), 20, "every DC resolved: {exact:?}");
    for ((d, a), (e, b)) in paper.iter().zip(&exact) {
        assert_eq!(d, e);
        assert!(
            (b / a - 1.0).abs() < 0.01,
            "DC {d} %: Floquet {b}, paper {a}"
        );
    }
    holds(6, "The max-P/V equivalent spring is conservative");
    holds(7, "The fin pitch frequency increases");
    holds(8, "Reducing the rear chordwise stiffness");
    holds(9, "Tailoring (E2/E0 = 0.1) raises the flutter velocity");
    holds(10, "The flutter velocity of the movable fin with DC 50 %");
    holds(10, "The largest are short-period oscillations");
    let md = std::fs::read_to_string(dir.join("reproduce.md")).unwrap();
    let rows = md.lines().filter(|l| l.starts_with("| ")).count();
    assert_eq!(
        rows,
        total + 2,
        "a header, its rule and one row per statement"
    );
    let html = std::fs::read_to_string(dir.join("reproduce.html")).unwrap();
    assert!(html.contains("<table>") && html.contains("fig05_flutter_vs_dc.png"));
}
