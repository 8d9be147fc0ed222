//! `nastran::bulk` against pyNastran 1.4.1 (the independent writer and reader, pinned in
//! `tests/oracle/requirements.txt`, installed into `target/oracle-venv` by the test set-up):
//! `tests/oracle/bulk_oracle.py` has pyNastran write one deck of every card of the structural
//! subset (CORD2R systems chained to basic, a CORD2C, a CORD2S defined in it and a CORD2R
//! defined in that, GRIDs in them, CQUAD4, CTRIA3, CBAR, CBEAM, CONM2,
//! CELAS2, RBE2, SPC1 with THRU, SPC, PSHELL, PBAR, PBARL ROD/TUBE/BAR/BOX/I, a prismatic PBEAM
//! of one and of two stations, MAT1, the
//! properties and materials through an INCLUDE, PARAM and EIGRL outside the subset) in small
//! field, small field with `+` continuation markers, large field, large field in double
//! precision and free field, and dump what pyNastran reads back. Our reader must hold the same:
//! every written value to the bit, the grids in basic and the systems' origins and axes to
//! 1e-12 (relative to the coordinate), the PBARL areas and inertias to the bit of pyNastran's
//! (ROD, TUBE, BAR, BOX) and to 1e-12 of the section integrated by rectangles (all five), and
//! the cards outside the subset listed in its warning, nothing else; every reference resolved.

mod common;
use common::*;

use pneuflutter::nastran::bulk::{self, BarOrientation, BarProperty, ShellOrientation};
use serde_json::Value;

fn f(v: &Value) -> f64 {
    f64::from_bits(u64::from_str_radix(v.as_str().unwrap(), 16).unwrap())
}

fn bits_eq(what: &str, ours: f64, theirs: &Value) {
    assert!(theirs.is_string(), "{what}: {ours} vs {theirs}");
    assert_eq!(
        ours.to_bits(),
        f(theirs).to_bits(),
        "{what}: {ours} vs {}",
        f(theirs)
    );
}

fn close(what: &str, ours: f64, theirs: f64) {
    assert!(
        (ours - theirs).abs() <= 1e-12 * theirs.abs().max(1.0),
        "{what}: {ours} vs {theirs}"
    );
}

fn u(v: &Value) -> u32 {
    v.as_u64().unwrap() as u32
}

fn digits(v: &[u8]) -> String {
    v.iter().map(|d| char::from(b'0' + d)).collect()
}

fn components(v: &Value) -> String {
    // pyNastran holds components as a string or an int (0 / blank as 0 or "").
    let s = match v {
        Value::Number(n) => n.to_string(),
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        _ => panic!("components {v}"),
    };
    let mut d: Vec<char> = s.chars().filter(|c| *c != '0').collect();
    d.sort_unstable();
    d.into_iter().collect()
}

#[test]
fn decks_written_by_pynastran_read_as_pynastran_reads_them() {
    let dir = scratch("bulk_oracle");
    std::fs::create_dir_all(&dir).unwrap();
    oracle::run("bulk_oracle.py", &[dir.as_os_str()]);
    for fmt in ["small", "plus", "large", "double", "free"] {
        let d: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(fmt).join("dump.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(d["pyNastran"], "1.4.1", "the pinned oracle");
        assert_eq!(
            d["reject_count"],
            serde_json::json!({}),
            "{fmt}: pyNastran rejected cards"
        );
        let main = dir.join(fmt).join("main.bdf");
        let deck = bulk::read_bulk(&main).unwrap_or_else(|e| panic!("{fmt}: {e}"));
        let ctx = |what: &str| format!("{fmt}: {what}");
        deck.check_references()
            .unwrap_or_else(|e| panic!("{fmt}: {e}"));
        assert_eq!(deck.files.len(), 2, "{fmt}: the main file and its include");
        assert!(deck.files[1].ends_with("sub/props.bdf"));

        // The cards outside the subset, and nothing else, listed.
        let mut unknown: Vec<&str> = deck.unknown.iter().map(|c| c.name.as_str()).collect();
        unknown.sort_unstable();
        assert_eq!(unknown, ["EIGRL", "PARAM", "PARAM"], "{fmt}");
        let w = deck.warning().unwrap();
        assert!(
            w.contains("EIGRL ×1") && w.contains("PARAM ×2") && w.contains("main.bdf:"),
            "{w}"
        );
        // PARAM is not read, but WTMASS's value is kept (it scales every mass).
        assert_eq!(deck.wtmass.map(|w| w.0), Some(0.00259), "{fmt}");
        let count = |c: &str| d["card_count"][c].as_u64().unwrap_or(0) as usize;
        assert_eq!(deck.grids.len(), count("GRID"));
        assert_eq!(
            deck.coords.len(),
            count("CORD2R") + count("CORD2C") + count("CORD2S")
        );
        assert_eq!((count("CORD2C"), count("CORD2S")), (1, 1), "{fmt}");
        assert_eq!(deck.shells.len(), count("CQUAD4") + count("CTRIA3"));
        assert_eq!(deck.bars.len(), count("CBAR") + count("CBEAM"));
        assert_eq!(deck.springs.len(), count("CELAS2"));
        assert_eq!(deck.masses.len(), count("CONM2"));
        assert_eq!(deck.rbe2.len(), count("RBE2"));
        assert_eq!(deck.pshells.len(), count("PSHELL"));
        assert_eq!(
            deck.pbars.len(),
            count("PBAR") + count("PBARL") + count("PBEAM")
        );
        assert_eq!(deck.mat1.len(), count("MAT1"));
        assert_eq!(deck.spc1.len(), count("SPC1"));
        assert_eq!(deck.spc.len(), count("SPC"));

        for (id, c) in d["coords"].as_object().unwrap() {
            let s = &deck.coords[&id.parse().unwrap()];
            assert_eq!(s.rid, u(&c["rid"]));
            for i in 0..3 {
                close(
                    &ctx(&format!("{} {id} origin", s.kind.card())),
                    s.origin[i],
                    f(&c["origin"][i]),
                );
                for k in 0..3 {
                    close(
                        &ctx(&format!("{} {id} axis {k}", s.kind.card())),
                        s.axes[k][i],
                        f(&c["axes"][k][i]),
                    );
                }
            }
        }
        let (mut in_systems, mut curvilinear) = (0, 0);
        for (id, g) in d["grids"].as_object().unwrap() {
            let ours = &deck.grids[&id.parse().unwrap()];
            assert_eq!(ours.cp, u(&g["cp"]), "{fmt} GRID {id} CP");
            assert_eq!(ours.cd, u(&g["cd"]), "{fmt} GRID {id} CD");
            assert_eq!(ours.seid, u(&g["seid"]));
            assert_eq!(digits(&ours.ps), components(&g["ps"]), "{fmt} GRID {id} PS");
            for i in 0..3 {
                bits_eq(&ctx(&format!("GRID {id} x")), ours.x[i], &g["xyz"][i]);
                close(
                    &ctx(&format!("GRID {id} in basic")),
                    ours.basic[i],
                    f(&g["basic"][i]),
                );
            }
            in_systems += usize::from(ours.cp != 0);
            curvilinear += usize::from(matches!(ours.cp, 4..=6));
        }
        assert!(in_systems >= 15, "most grids are given in a CORD2R system");
        assert_eq!(
            curvilinear, 6,
            "grids in the CORD2C, the CORD2S and the CORD2R in it"
        );

        for (id, e) in d["elements"].as_object().unwrap() {
            let id: u32 = id.parse().unwrap();
            let ty = e["type"].as_str().unwrap();
            match ty {
                "CQUAD4" | "CTRIA3" => {
                    let s = &deck.shells[&id];
                    assert_eq!(s.pid, u(&e["pid"]));
                    let nids: Vec<u32> = e["nids"].as_array().unwrap().iter().map(u).collect();
                    assert_eq!(s.grids, nids);
                    bits_eq(&ctx("ZOFFS"), s.zoffs, &e["zoffs"]);
                    assert_eq!(s.tflag, e["tflag"].as_i64().unwrap());
                    match s.orientation {
                        ShellOrientation::ThetaDeg(t) => bits_eq(&ctx("THETA"), t, &e["theta"]),
                        ShellOrientation::Mcid(m) => assert_eq!(m, u(&e["mcid"])),
                    }
                    for (k, t) in s.thickness.iter().enumerate() {
                        match t {
                            Some(t) => bits_eq(&ctx("T"), *t, &e["t"][k]),
                            None => assert!(e["t"][k].is_null(), "{fmt} {ty} {id} T{k}"),
                        }
                    }
                }
                "CBAR" | "CBEAM" => {
                    let b = &deck.bars[&id];
                    assert_eq!(format!("{:?}", b.kind).to_uppercase(), ty);
                    assert_eq!(b.pid, u(&e["pid"]));
                    assert_eq!([b.ga, b.gb], [u(&e["nids"][0]), u(&e["nids"][1])]);
                    match b.orientation {
                        BarOrientation::Grid(g) => assert_eq!(g, u(&e["g0"])),
                        BarOrientation::Vector(x) => {
                            assert!(e["g0"].is_null(), "{fmt} {ty} {id}");
                            for i in 0..3 {
                                bits_eq(&ctx("X"), x[i], &e["x"][i]);
                            }
                        }
                    }
                    assert_eq!(b.offt, e["offt"].as_str().unwrap());
                    assert!(b.bit.is_none() && e["bit"].is_null());
                    assert_eq!(digits(&b.pa), components(&e["pa"]), "{fmt} {ty} {id} PA");
                    assert_eq!(digits(&b.pb), components(&e["pb"]), "{fmt} {ty} {id} PB");
                    for i in 0..3 {
                        bits_eq(&ctx("WA"), b.wa[i], &e["wa"][i]);
                        bits_eq(&ctx("WB"), b.wb[i], &e["wb"][i]);
                    }
                }
                "CELAS2" => {
                    let s = &deck.springs[&id];
                    bits_eq(&ctx("K"), s.k, &e["k"]);
                    bits_eq(&ctx("GE"), s.ge, &e["ge"]);
                    bits_eq(&ctx("S"), s.s, &e["s"]);
                    for (end, (n, c)) in [(s.end1, ("1", "c1")), (s.end2, ("2", "c2"))] {
                        let k = if n == "1" { 0 } else { 1 };
                        match end {
                            Some((g, comp)) => {
                                assert_eq!(g, u(&e["nids"][k]));
                                assert_eq!(comp as u64, e[c].as_u64().unwrap());
                            }
                            None => assert!(
                                e["nids"][k].is_null() || e["nids"][k] == 0,
                                "{fmt} CELAS2 {id} end {n}"
                            ),
                        }
                    }
                }
                _ => panic!("{ty}"),
            }
        }
        for (id, m) in d["masses"].as_object().unwrap() {
            let c = &deck.masses[&id.parse().unwrap()];
            assert_eq!(c.grid, u(&m["nid"]));
            assert_eq!(c.cid, m["cid"].as_i64().unwrap());
            bits_eq(&ctx("M"), c.mass, &m["mass"]);
            for i in 0..3 {
                bits_eq(&ctx("CONM2 X"), c.offset[i], &m["X"][i]);
            }
            for i in 0..6 {
                bits_eq(&ctx("CONM2 I"), c.inertia[i], &m["I"][i]);
            }
        }
        for (id, r) in d["rbe2"].as_object().unwrap() {
            let ours = &deck.rbe2[&id.parse().unwrap()];
            assert_eq!(ours.gn, u(&r["gn"]));
            assert_eq!(digits(&ours.cm), components(&r["cm"]));
            let gm: Vec<u32> = r["gm"].as_array().unwrap().iter().map(u).collect();
            assert_eq!(ours.gm, gm);
            bits_eq(&ctx("ALPHA"), ours.alpha, &r["alpha"]);
            bits_eq(&ctx("TREF"), ours.tref, &r["tref"]);
        }
        let spc1 = d["spc1"].as_array().unwrap();
        for (ours, s) in deck.spc1.iter().zip(spc1) {
            assert_eq!(ours.sid, u(&s["sid"]));
            assert_eq!(digits(&ours.components), components(&s["components"]));
            let nodes: Vec<u32> = s["nodes"].as_array().unwrap().iter().map(u).collect();
            assert_eq!(ours.grids, nodes, "{fmt} SPC1 (THRU expanded)");
        }
        let spc = d["spc"].as_array().unwrap();
        for (ours, s) in deck.spc.iter().zip(spc) {
            assert_eq!(ours.sid, u(&s["sid"]));
            for (k, (g, c, v)) in ours.entries.iter().enumerate() {
                assert_eq!(*g, u(&s["nodes"][k]));
                assert_eq!(digits(c), components(&s["components"][k]));
                bits_eq(&ctx("SPC D"), *v, &s["enforced"][k]);
            }
        }

        let opt_eq = |what: &str, ours: Option<f64>, theirs: &Value| match ours {
            Some(v) => bits_eq(&ctx(what), v, theirs),
            None => assert!(theirs.is_null(), "{fmt}: {what} blank vs {theirs}"),
        };
        let opt_id = |ours: Option<u32>, theirs: &Value| {
            assert_eq!(ours.map(u64::from), theirs.as_u64(), "{fmt}: {theirs}");
        };
        let mut sections = 0;
        let mut beams = 0;
        for (id, p) in d["properties"].as_object().unwrap() {
            let id: u32 = id.parse().unwrap();
            match p["type"].as_str().unwrap() {
                "PSHELL" => {
                    let s = &deck.pshells[&id];
                    opt_id(s.mid1, &p["mid1"]);
                    opt_eq("T", s.t, &p["t"]);
                    assert_eq!(s.mid2, p["mid2"].as_i64());
                    bits_eq(&ctx("12I/T3"), s.twelve_i_t3, &p["twelveIt3"]);
                    opt_id(s.mid3, &p["mid3"]);
                    bits_eq(&ctx("TS/T"), s.ts_t, &p["tst"]);
                    bits_eq(&ctx("NSM"), s.nsm, &p["nsm"]);
                    opt_eq("Z1", s.z1, &p["z1"]);
                    opt_eq("Z2", s.z2, &p["z2"]);
                    opt_id(s.mid4, &p["mid4"]);
                }
                "PBAR" => {
                    let b = &deck.pbars[&id];
                    assert!(b.section.is_none());
                    assert_eq!(b.mid, u(&p["mid"]));
                    bits_eq(&ctx("A"), b.area, &p["A"]);
                    bits_eq(&ctx("I1"), b.i1, &p["i1"]);
                    bits_eq(&ctx("I2"), b.i2, &p["i2"]);
                    bits_eq(&ctx("I12"), b.i12, &p["i12"]);
                    bits_eq(&ctx("J"), b.j.unwrap(), &p["j"]);
                    bits_eq(&ctx("NSM"), b.nsm, &p["nsm"]);
                    for k in 0..8 {
                        bits_eq(&ctx("CDEF"), b.stress_points[k / 2][k % 2], &p["cdef"][k]);
                    }
                    opt_eq("K1", b.k1, &p["k1"]);
                    opt_eq("K2", b.k2, &p["k2"]);
                }
                "PBEAM" => {
                    let b = &deck.pbars[&id];
                    assert_eq!(b.card, BarProperty::Pbeam);
                    assert_eq!(b.mid, u(&p["mid"]));
                    bits_eq(&ctx("A"), b.area, &p["A"]);
                    bits_eq(&ctx("I1"), b.i1, &p["i1"]);
                    bits_eq(&ctx("I2"), b.i2, &p["i2"]);
                    bits_eq(&ctx("I12"), b.i12, &p["i12"]);
                    bits_eq(&ctx("J"), b.j.unwrap(), &p["j"]);
                    bits_eq(&ctx("NSM"), b.nsm, &p["nsm"]);
                    for k in 0..8 {
                        bits_eq(&ctx("CDEF"), b.stress_points[k / 2][k % 2], &p["cdef"][k]);
                    }
                    // Blank K1, K2 of a PBEAM are 1 (pyNastran holds the 1).
                    bits_eq(&ctx("K1"), b.k1.unwrap_or(1.0), &p["k1"]);
                    bits_eq(&ctx("K2"), b.k2.unwrap_or(1.0), &p["k2"]);
                    beams += 1;
                }
                "PBARL" => {
                    let b = &deck.pbars[&id];
                    let s = b.section.as_ref().unwrap();
                    assert_eq!(b.mid, u(&p["mid"]));
                    assert_eq!(s.group, p["group"].as_str().unwrap());
                    assert_eq!(s.kind, p["Type"].as_str().unwrap());
                    assert_eq!(s.dims.len(), p["dim"].as_array().unwrap().len());
                    for (k, v) in s.dims.iter().enumerate() {
                        bits_eq(&ctx("DIM"), *v, &p["dim"][k]);
                    }
                    bits_eq(&ctx("NSM"), b.nsm, &p["nsm"]);
                    let what = |q: &str| ctx(&format!("PBARL {} {q}", s.kind));
                    if let Some(own) = p["pynastran"].as_array() {
                        bits_eq(&what("A"), b.area, &own[0]);
                        bits_eq(&what("I1"), b.i1, &own[1]);
                        bits_eq(&what("I2"), b.i2, &own[2]);
                        bits_eq(&what("I12"), b.i12, &own[3]);
                    } else {
                        assert_eq!(s.kind, "I", "pyNastran computes all but the I section");
                    }
                    let r = &p["rect"];
                    close(&what("A by rectangles"), b.area, f(&r[0]));
                    close(&what("I1 by rectangles"), b.i1 / f(&r[1]), 1.0);
                    close(&what("I2 by rectangles"), b.i2 / f(&r[2]), 1.0);
                    sections += 1;
                }
                t => panic!("{t}"),
            }
        }
        assert_eq!((sections, beams), (5, 2));
        for (id, m) in d["mat1"].as_object().unwrap() {
            let ours = &deck.mat1[&id.parse().unwrap()];
            for (k, v) in [
                ("e", ours.e),
                ("g", ours.g),
                ("nu", ours.nu),
                ("rho", ours.rho),
                ("a", ours.a),
                ("tref", ours.tref),
                ("ge", ours.ge),
                ("St", ours.st),
                ("Sc", ours.sc),
                ("Ss", ours.ss),
            ] {
                bits_eq(&ctx(&format!("MAT1 {id} {k}")), v, &m[k]);
            }
            assert_eq!(ours.mcsid, u(&m["mcsid"]));
        }
    }
}
