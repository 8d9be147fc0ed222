//! Piston theory through tabulated `Q(ik)`: the clamped fin (`examples/clamped_fin.toml`, hinge
//! spring 30 N·m/rad so that every mode oscillates in vacuo, as p-k needs) exported by
//! `pneuflutter export` at one flight point, `U₀ = 530 m/s` at 8000 m (M₀ = 1.7202), as
//! `modal_model.toml` + `Q.qtab`, and fed back through `flutter --method pk`.
//!
//! The table is at the **fixed Mach** M₀, so the reference is the root locus of Eq (9) with the
//! piston-theory matrices frozen at M₀ and only the dynamic pressure and `b/U` varying with U
//! (built here from the library), not the match-point root locus of `flutter` on the fin
//! (532.52 m/s), where every velocity has its own Mach. For aerodynamics linear in `k` the p-k
//! roots are the exact roots of Eq (9) (Hassig 1971; `src/flutter/pk.rs`), so the two must
//! agree to the bisection tolerances.

mod common;
use common::*;

const U0: f64 = 530.0;
const SPRING: f64 = 30.0;

#[test]
fn exported_piston_table_gives_the_fixed_mach_root_locus_flutter_by_pk() {
    let dir = scratch("piston_table_export");
    let d = dir.to_str().unwrap();
    succeed(&[
        "export",
        &example("clamped_fin.toml"),
        "--velocity",
        &U0.to_string(),
        "--pitch-stiffness",
        &SPRING.to_string(),
        "--out",
        d,
    ]);
    let modal = dir.join("modal_model.toml");
    let m = modal.to_str().unwrap();
    let run = |method: &str| {
        let v = json(&["flutter", m, "--method", method, "--json"]);
        assert_eq!(v["aerodynamics"], "tabulated");
        let mach = v["q_table_mach"].as_f64().unwrap();
        assert!((mach - 1.7202).abs() < 1e-4, "table Mach {mach}");
        let f = &v["flutter"][0];
        (
            f["velocity_m_s"].as_f64().unwrap(),
            f["frequency_hz"].as_f64().unwrap(),
        )
    };
    let (pk, f_pk) = run("pk");
    let (rl, f_rl) = fixed_mach_root_locus(SPRING, U0);
    eprintln!("fixed Mach: p-k {pk} m/s {f_pk} Hz, root locus {rl} m/s {f_rl} Hz");
    assert!((pk - rl).abs() <= 1e-6 * rl, "p-k {pk} vs root locus {rl}");
    assert!((f_pk - f_rl).abs() <= 1e-5 * f_rl, "{f_pk} vs {f_rl} Hz");

    // The Roger fit of a table linear in k is exact (A1 = Q^I, lag terms vanish), so the lag
    // state space gives the same point.
    let (roger, _) = run("root-locus");
    eprintln!("fixed Mach: Roger root locus {roger} m/s");
    assert!((roger - rl).abs() <= 1e-6 * rl, "Roger {roger} vs {rl}");

    // Not the match point: there the Mach follows U (532.52 m/s, docs/verification.md).
    let v = json(&[
        "flutter",
        &example("clamped_fin.toml"),
        "--pitch-stiffness",
        &SPRING.to_string(),
        "--json",
    ]);
    let matched = v["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    eprintln!("match point: {matched} m/s");
    assert!((matched - pk).abs() > 1e-4 * pk && (matched - pk).abs() < 0.01 * pk);
}
