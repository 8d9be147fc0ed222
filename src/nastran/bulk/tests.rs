//! The reader's fields, numbers and errors (pyNastran's decks are read in tests/bulk_oracle.rs).

use super::lex::{integer, real};
use super::*;

fn parse(text: &str) -> Result<BulkDeck, BulkError> {
    parse_bulk(text, Path::new("deck.bdf"))
}

fn small(f: &[&str]) -> String {
    f.iter().map(|x| format!("{x:<8}")).collect::<String>() + "\n"
}

/// A scratch directory of this test process.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pneuflutter-bulk-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn numbers_in_nastran_forms() {
    for (s, v) in [
        ("1.5", 1.5),
        (".5", 0.5),
        ("-.5", -0.5),
        ("5.", 5.0),
        ("1.5-3", 1.5e-3),
        ("1.5+3", 1.5e3),
        ("-1.5-3", -1.5e-3),
        ("1.D0", 1.0),
        ("1.5D-3", 1.5e-3),
        ("1.5d+2", 150.0),
        ("1.5E-3", 1.5e-3),
        ("1.5e3", 1.5e3),
        ("+2.", 2.0),
        ("7", 7.0),
        ("-12", -12.0),
        ("1+3", 1000.0),
    ] {
        assert_eq!(real(s), Some(v), "{s}");
    }
    for s in [
        "", "inf", "NaN", "infinity", "1.5.3", "E3", "x", "-", ".", "1e999", "1.5-", "1,5",
    ] {
        assert_eq!(real(s), None, "{s}");
    }
    assert_eq!(integer("12"), Some(12));
    assert_eq!(integer("-1"), Some(-1));
    assert_eq!(integer("+3"), Some(3));
    for s in ["", "1.", "1e3", "a", "+", "1 2"] {
        assert_eq!(integer(s), None, "{s}");
    }
}

#[test]
fn small_large_and_free_field_with_continuations() {
    // One CORD2R written five ways: small with a `+` marker, small with a blank-name
    // continuation, large with `*`, free with a `+` marker, free with a blank first field.
    let large = |name: &str, f: &[&str]| {
        format!("{name:<8}") + &f.iter().map(|x| format!("{x:>16}")).collect::<String>() + "\n"
    };
    let decks = [
        small(&["CORD2R", "1", "", "1.", "2.", "3.", "1.", "2.", "4.", "+A1"])
            + &small(&["+A1", "2.", "2.", "3."]),
        small(&["CORD2R", "1", "", "1.", "2.", "3.", "1.", "2.", "4."])
            + &small(&["", "2.", "2.", "3."]),
        large("CORD2R*", &["1", "", "1.", "2."])
            + &large("*", &["3.", "1.", "2.", "4."])
            + &large("*", &["2.", "2.", "3."]),
        "CORD2R,1,,1.,2.,3.,1.,2.,4.,+A1\n+A1,2.,2.,3.\n".to_string(),
        "cord2r,1,,1.,2.,3.,1.,2.,4.\n,2.,2.,3.\n".to_string(),
    ];
    for text in &decks {
        let text = format!("{text}{}", small(&["GRID", "7", "1", "1.", "-1.", "0.5"]));
        let d = parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let s = &d.coords[&1];
        assert_eq!(
            (s.a, s.b, s.c),
            ([1., 2., 3.], [1., 2., 4.], [2., 2., 3.]),
            "{text}"
        );
        assert_eq!(s.axes, [[1., 0., 0.], [0., 1., 0.], [0., 0., 1.]]);
        assert_eq!(d.grids[&7].basic, [2.0, 1.0, 3.5]);
        assert!(d.unknown.is_empty());
    }
    // Tabs to 8-column stops; a `$` comment; lower case.
    let d = parse("grid\t3\t\t1.5-3\t2.\t3.$ a comment\n").unwrap();
    assert_eq!(d.grids[&3].x, [1.5e-3, 2.0, 3.0]);
}

#[test]
fn case_control_is_skipped_and_enddata_ends() {
    let text = format!(
        "SOL 103\nCEND\nTITLE = GRID 1 is not a card here\nINCLUDE 'case.inc'\nBEGIN BULK\n{}ENDDATA\n{}",
        small(&["GRID", "1", "", "0.", "0.", "0."]),
        small(&["GRID", "2", "", "0.", "0.", "0."]),
    );
    let d = parse(&text).unwrap();
    assert_eq!(d.grids.keys().copied().collect::<Vec<_>>(), [1]);
    let w = d.warning().unwrap();
    assert!(
        w.contains("deck.bdf:4") && w.contains("before BEGIN BULK"),
        "{w}"
    );
}

/// CORD2C and CORD2S points (R, θ, Z) and (R, θ, φ) by their definitions (MSC Quick Reference
/// Guide), and a rectangular system whose points A, B, C are given in a cylindrical one.
#[test]
fn cylindrical_and_spherical_systems_resolve_to_basic() {
    // Both at the basic origin with basic axes; system 3 rectangular, defined in system 1:
    // A = (R 1, θ 90°, Z 0) = basic (0, 1, 0), B = (1, 90°, 1) above it, C = (√2, 45°, 0) = (1, 1, 0).
    let text = "CORD2C,1,,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\nCORD2S,2,,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\n\
CORD2R,3,1,1.,90.,0.,1.,90.,1.\n,1.4142135623730951,45.,0.\n\
GRID,1,1,2.,90.,1.\nGRID,2,2,2.,90.,90.\nGRID,3,2,2.,0.,0.\nGRID,4,1,2.,30.,-1.\nGRID,5,3,1.,0.,0.\n";
    let d = parse(text).unwrap();
    let want: [(u32, [f64; 3]); 5] = [
        (1, [0.0, 2.0, 1.0]),
        (2, [0.0, 2.0, 0.0]),
        (3, [0.0, 0.0, 2.0]),
        (4, [3f64.sqrt(), 1.0, -1.0]),
        (5, [1.0, 1.0, 0.0]),
    ];
    for (id, w) in want {
        let g = d.grids[&id].basic;
        for (a, b) in g.iter().zip(w) {
            assert!((a - b).abs() < 1e-15, "grid {id}: {g:?} vs {w:?}");
        }
    }
    assert_eq!(
        d.coords[&3].origin.map(|v| (v * 1e12).round()),
        [0.0, 1e12, 0.0]
    );
    assert_eq!(d.coords[&1].kind.card(), "CORD2C");
    assert_eq!(d.coords[&2].kind.card(), "CORD2S");
}

#[test]
fn cord2r_chains_resolve_to_basic() {
    // System 2 in system 1 (rotated 90° about z, origin (1, 0, 0)): its x is basic y.
    let text = "CORD2R,1,,1.,0.,0.,1.,0.,1.\n,1.,1.,0.\nCORD2R,2,1,0.,0.,1.,0.,0.,2.\n,1.,0.,1.\nGRID,5,2,1.,2.,3.,1\n";
    let d = parse(text).unwrap();
    let s1 = &d.coords[&1];
    assert_eq!(s1.axes[0], [0., 1., 0.]);
    let s2 = &d.coords[&2];
    assert_eq!(s2.origin, [1.0, 0.0, 1.0]);
    let g = d.grids[&5].basic;
    // Point (1, 2, 3) of system 2 = (1, 2, 4) of system 1 = basic (1 - 2, 1, 4).
    for (a, b) in g.iter().zip([-1.0, 1.0, 4.0]) {
        assert!((a - b).abs() < 1e-15, "{g:?}");
    }
    assert_eq!(d.grids[&5].cd, 1);

    let e =
        parse("CORD2R,1,2,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\nCORD2R,2,1,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\n")
            .unwrap_err()
            .to_string();
    assert!(e.contains("cycle") && e.contains("CORD2R"), "{e}");
    let e = parse("CORD2R,1,9,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("deck.bdf:1: CORD2R 1") && e.contains("RID 9"),
        "{e}"
    );
    let e = parse("CORD2R,1,,0.,0.,0.,0.,0.,1.\n,0.,0.,5.\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("xz plane"), "{e}");
    let e = parse("GRID,1,4,0.,0.,0.\n").unwrap_err().to_string();
    assert!(
        e.contains("deck.bdf:1: GRID 1") && e.contains("CP 4"),
        "{e}"
    );
}

#[test]
fn defaults_and_completions() {
    let text = "GRDSET,,1,,,,2,456\nCORD2R,1,,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\nCORD2R,2,,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\nGRID,1,,1.,2.,3.\nGRID,2,0,1.,2.,3.,0,1\n\
MAT1,1,7.e10,,.3\nMAT1,2,,2.e10,.25\nMAT1,3,3.e10,1.e10\nMAT1,4,5.e10\n\
PSHELL,1,1,.002\nCQUAD4,5,,1,2,3,4\nCTRIA3,6,1,1,2,3,7\nSPC1,1,123,1,THRU,4,9\nRBE2,7,1,123456,2,3,1.-5\n";
    let d = parse(text).unwrap();
    assert_eq!(
        (d.grids[&1].cp, d.grids[&1].cd, &d.grids[&1].ps[..]),
        (1, 2, &[4, 5, 6][..])
    );
    assert_eq!(
        (d.grids[&2].cp, d.grids[&2].cd, &d.grids[&2].ps[..]),
        (0, 0, &[1][..])
    );
    let m = |i| {
        let m = &d.mat1[&i];
        (m.e, m.g, m.nu)
    };
    assert_eq!(m(1), (7e10, 7e10 / 2. / 1.3, 0.3));
    assert_eq!(m(2), (2. * 1.25 * 2e10, 2e10, 0.25));
    assert_eq!(m(3), (3e10, 1e10, 0.5));
    assert_eq!(m(4), (5e10, 0.0, 0.0));
    let p = &d.pshells[&1];
    assert_eq!(
        (p.twelve_i_t3, p.ts_t, p.z1, p.z2),
        (1.0, 0.833333, Some(-0.001), Some(0.001))
    );
    assert_eq!(d.shells[&5].pid, 5, "PID defaults to EID");
    assert_eq!(d.shells[&6].orientation, ShellOrientation::Mcid(7));
    assert_eq!(d.spc1[0].grids, [1, 2, 3, 4, 9]);
    assert_eq!(
        (d.rbe2[&7].gm.clone(), d.rbe2[&7].alpha),
        (vec![2, 3], 1e-5)
    );
}

#[test]
fn unknown_cards_are_listed_in_one_warning() {
    let d = parse("PARAM,POST,-1\nGRID,1,,0.,0.,0.\nEIGRL,1,,,10\nPARAM,WTMASS,.00259\nCHEXA,1,1,1,2,3,4,5,6\n,7,8\n")
        .unwrap();
    let names: Vec<&str> = d.unknown.iter().map(|u| u.name.as_str()).collect();
    assert_eq!(names, ["PARAM", "EIGRL", "PARAM", "CHEXA"]);
    assert_eq!(d.unknown[3].at.line, 5);
    let w = d.warning().unwrap();
    assert!(w.starts_with("4 card(s) not read"), "{w}");
    assert!(
        w.contains("PARAM ×2 (first at deck.bdf:1)")
            && w.contains("EIGRL ×1 (first at deck.bdf:3)")
            && w.contains("CHEXA ×1 (first at deck.bdf:5)"),
        "{w}"
    );
    assert_eq!(parse("GRID,1,,0.,0.,0.\n").unwrap().warning(), None);
}

#[test]
fn bad_cards_name_the_file_the_line_and_the_card() {
    let cases: &[(&str, &[&str])] = &[
        (
            "GRID,1,,0.,0.,0.\nGRID,2,,0.,1.x,0.\n",
            &["deck.bdf:2: GRID 2", "field 5", "`1.X`", "not a real"],
        ),
        ("GRID,1,,0.,0.,inf\n", &["deck.bdf:1: GRID 1", "`INF`"]),
        (
            "CQUAD4,1,1,1,2,3,4.\n",
            &["CQUAD4 1", "G4 (field 7)", "not an integer"],
        ),
        ("CQUAD4,1,1,1,2,3\n", &["G4 (field 7) is blank"]),
        (
            "MAT1,1,7.e10,,.3,2700.,,,,\n,1.,2.,3.,x\n",
            &["MAT1 1", "MCSID (field 5 of continuation 1)"],
        ),
        (
            "GRID,1,,0.,0.,0.\nGRID,1,,1.,0.,0.\n",
            &["deck.bdf:2: GRID 1", "already defined at deck.bdf:1"],
        ),
        (
            "CQUAD4,1,1,1,2,3,4\nCTRIA3,1,1,1,2,3\n",
            &["CTRIA3 1", "already defined"],
        ),
        ("GRID,1,,0.,0.,0.,,7\n", &["PS (field 8) `7`"]),
        ("GRID,0,,0.,0.,0.\n", &["ID (field 2) 0"]),
        (
            "GRID,1,,0.,0.,0.\n,9\n",
            &["field 2 of continuation 1", "`9` is not a field of GRID"],
        ),
        (
            "PBARL,1,1,,CHAN\n,1.,1.,1.,1.\n",
            &["PBARL 1", "`CHAN` is not read"],
        ),
        ("PBARL,1,1,,TUBE\n,1.,2.\n", &["inner radius"]),
        (
            "MAT1,1,,,.3\n",
            &["E (field 3) and G (field 4) are both blank"],
        ),
        ("CBAR,1,1,1,2\n", &["orientation", "blank"]),
        ("CBAR,1,1,1,2,3,1.,0.\n", &["G0"]),
        ("SPC1,1,123,5,THRU,2\n", &["5 THRU 2"]),
        ("RBE2,1,1,,2\n", &["CM (field 4) is blank"]),
        (
            "+CONT,1.,2.\n",
            &["deck.bdf:1:", "continuation line", "without a card"],
        ),
        (
            "GRID,1,,0.,0.,0.,,,,,,\n",
            &["deck.bdf:1:", "free-field line with 11 fields"],
        ),
        ("1GRID,1\n", &["deck.bdf:1:", "not a card name"]),
    ];
    for (text, wanted) in cases {
        let e = parse(text).unwrap_err().to_string();
        for w in *wanted {
            assert!(e.contains(w), "`{text}`: `{e}` lacks `{w}`");
        }
    }
}

#[test]
fn includes_are_relative_bounded_and_cycles_refused() {
    let d = scratch("include");
    std::fs::create_dir_all(d.join("sub/deeper")).unwrap();
    std::fs::write(
        d.join("main.bdf"),
        "SOL 103\nCEND\nBEGIN BULK\nGRID,1,,0.,0.,0.\nINCLUDE 'sub/a.bdf'\nGRID,4,,0.,0.,0.\nENDDATA\n",
    )
    .unwrap();
    // A path over two lines; relative to the including file (sub/), not to main.
    std::fs::write(
        d.join("sub/a.bdf"),
        "GRID,2,,0.,0.,0.\ninclude 'deeper/\n  b.bdf'\n",
    )
    .unwrap();
    std::fs::write(d.join("sub/deeper/b.bdf"), "GRID,3,,0.,0.,0.\nFOO,1\n").unwrap();
    let deck = read_bulk(&d.join("main.bdf")).unwrap();
    assert_eq!(deck.grids.keys().copied().collect::<Vec<_>>(), [1, 2, 3, 4]);
    assert_eq!(deck.files.len(), 3);
    assert!(deck.files[2].ends_with("deeper/b.bdf"));
    let w = deck.warning().unwrap();
    assert!(
        w.contains("FOO ×1 (first at") && w.contains("b.bdf:2"),
        "{w}"
    );

    // ENDDATA in an include ends the deck.
    std::fs::write(d.join("sub/deeper/b.bdf"), "GRID,3,,0.,0.,0.\nENDDATA\n").unwrap();
    let deck = read_bulk(&d.join("main.bdf")).unwrap();
    assert_eq!(deck.grids.keys().copied().collect::<Vec<_>>(), [1, 2, 3]);

    // A cycle: b includes a.
    std::fs::write(d.join("sub/deeper/b.bdf"), "INCLUDE '../a.bdf'\n").unwrap();
    let e = read_bulk(&d.join("main.bdf")).unwrap_err();
    assert!(matches!(e, BulkError::Include { line: 1, .. }), "{e:?}");
    let e = e.to_string();
    assert!(e.contains("b.bdf:1: INCLUDE") && e.contains("cycle"), "{e}");

    // A missing file: named, with the including file and line.
    std::fs::write(
        d.join("sub/deeper/b.bdf"),
        "GRID,3,,0.,0.,0.\nINCLUDE 'gone.bdf'\n",
    )
    .unwrap();
    let e = read_bulk(&d.join("main.bdf")).unwrap_err().to_string();
    assert!(
        e.contains("b.bdf:2: INCLUDE") && e.contains("gone.bdf"),
        "{e}"
    );
    // A file including itself.
    std::fs::write(d.join("self.bdf"), "INCLUDE 'self.bdf'\n").unwrap();
    let e = read_bulk(&d.join("self.bdf")).unwrap_err().to_string();
    assert!(e.contains("cycle"), "{e}");
    // Too deep: a chain of distinct files.
    for k in 0..=MAX_INCLUDE_DEPTH + 1 {
        std::fs::write(
            d.join(format!("n{k}.bdf")),
            format!("INCLUDE 'n{}.bdf'\n", k + 1),
        )
        .unwrap();
    }
    let e = read_bulk(&d.join("n0.bdf")).unwrap_err().to_string();
    assert!(e.contains("INCLUDEs deep"), "{e}");
    // The main file itself missing, or not a file.
    let e = read_bulk(&d.join("none.bdf")).unwrap_err();
    assert!(
        matches!(e, BulkError::Read { .. }) && e.to_string().contains("none.bdf"),
        "{e}"
    );
    let e = read_bulk(&d).unwrap_err().to_string();
    assert!(e.contains("directory"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn pbarl_sections() {
    let d = parse("PBARL,1,1,,BAR\n,2.,3.\nPBARL,2,1,,BOX\n,4.,6.,1.,1.\nPBARL,3,1,,I\n,10.,4.,4.,1.,1.,1.\nPBARL,4,1,,ROD\n,1.\n").unwrap();
    let p = |i| {
        let p = &d.pbars[&i];
        (p.area, p.i1, p.i2)
    };
    assert_eq!(p(1), (6.0, 2.0 * 27.0 / 12.0, 3.0 * 8.0 / 12.0));
    assert_eq!(
        p(2),
        (
            24.0 - 8.0,
            (4.0 * 216.0 - 2.0 * 64.0) / 12.0,
            (6.0 * 64.0 - 4.0 * 8.0) / 12.0
        )
    );
    // A symmetric I: I1 = (4 10³ - 3 8³) / 12.
    let (a, i1, i2) = p(3);
    assert_eq!(a, 16.0);
    assert!((i1 - (4000.0 - 3.0 * 512.0) / 12.0).abs() < 1e-12, "{i1}");
    assert!((i2 - (2.0 * 64.0 + 8.0) / 12.0).abs() < 1e-12, "{i2}");
    assert_eq!(d.pbars[&4].j, Some(std::f64::consts::PI / 2.0));
}

#[test]
fn references_are_checked_on_request() {
    let base = "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,1.,1.,0.\nMAT1,1,7.e10,,.3\nPSHELL,1,1,.002,1,,1\nPBARL,2,1,,ROD\n,.01\nCTRIA3,1,1,1,2,3\nCBAR,2,2,1,2,3\nRBE2,3,1,123456,2,3\nSPC1,1,123,1\nCONM2,4,3,,1.\nCELAS2,5,1.,3,4\n";
    parse(base).unwrap().check_references().unwrap();
    for (extra, wanted) in [
        ("CQUAD4,9,1,1,2,3,4\n", "CQUAD4 9: grid 4"),
        ("CTRIA3,9,7,1,2,3\n", "CTRIA3 9: property 7 is not a PSHELL"),
        (
            "CBAR,9,1,1,2,0.,0.,1.\n",
            "CBAR 9: property 1 is not a PBAR",
        ),
        ("PSHELL,8,2,.001\n", "PSHELL 8: material 2"),
        ("SPC1,2,1,8\n", "SPC1 2: grid 8"),
        ("RBE2,9,1,1,9\n", "RBE2 9: grid 9"),
    ] {
        let e = parse(&format!("{base}{extra}"))
            .unwrap()
            .check_references()
            .unwrap_err()
            .to_string();
        assert!(e.contains(wanted), "{e}");
    }
}

#[test]
fn a_prismatic_pbeam_is_read_and_a_tapered_one_refused() {
    let d = parse("PBEAM,1,1,2.,3.,4.,,5.\n,,,,,,,,\n,YESA,1.,,3.\n,.9\n").unwrap();
    let p = &d.pbars[&1];
    assert_eq!(p.card, BarProperty::Pbeam);
    assert_eq!(
        (p.area, p.i1, p.i2, p.i12, p.j, p.k1),
        (2., 3., 4., 0., Some(5.), Some(0.9))
    );
    let e = parse("PBEAM,1,1,2.,3.,4.,,5.\n,NO,1.,1.,3.\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("PBEAM 1") && e.contains("tapered") && e.contains("continuation 1"),
        "{e}"
    );
    let e = parse("PBEAM,1,1,2.,3.,4.,,5.\n,\n,.8,.7,1.\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("shear relief"), "{e}");
}

#[test]
fn a_card_is_bounded_in_fields() {
    let mut text = String::from("SPC1,1,123,1\n");
    for _ in 0..MAX_CARD_FIELDS / 8 + 1 {
        text.push_str(",1,2,3,4,5,6,7,8\n");
    }
    let e = parse(&text).unwrap_err().to_string();
    assert!(
        e.contains("deck.bdf:1:") && e.contains("SPC1 has more than"),
        "{e}"
    );
}
