//! `flutter --method pk` on the piston-theory examples, at the match point (piston theory at
//! the Mach of every velocity), against the root locus of the same model.
//!
//! Why the two must agree (to the bisection tolerance, here asserted to 1e-4 relative):
//! piston theory is linear in ik, `Q(ik) = Q^R + ik Q^I` (Eq 6). The p-k equation at velocity U
//! uses `Q_R = Q^R` as stiffness and `(q b / (U k)) Q_I p = (q b / U) Q^I p` as damping — the
//! `k` cancels — so for the structural damping g = 0 of these models the p-k determinant is
//! exactly that of Eq (9), `[M p² + (B − (q b/U) Q^I) p + (K − q Q^R)] ξ = 0`, at the Mach of U.
//! Its roots are the state-space eigenvalues at every velocity, and both methods bisect the
//! velocity where one root crosses Re p = 0. Differences can only come from the tracking of the
//! branches (p-k follows each mode by Newton from the previous velocity, the root locus by
//! assignment with MAC) and from the bisection tolerances. The free rigid pitch (0 Hz in vacuo)
//! is followed from its aerodynamically stiffened root at the sweep start.

mod common;
use common::*;

fn lowest(args: &[&str]) -> Option<(f64, f64, String)> {
    let v = json(args);
    let f = v["flutter"].as_array().unwrap().first()?.clone();
    Some((
        f["velocity_m_s"].as_f64().unwrap(),
        f["frequency_hz"].as_f64().unwrap(),
        f["mode"].as_str().unwrap().to_string(),
    ))
}

fn compare(model: &str, extra: &[&str]) -> (f64, f64) {
    let mut pk = vec!["flutter", model, "--method", "pk", "--json"];
    pk.extend_from_slice(extra);
    let mut rl = vec!["flutter", model, "--method", "root-locus", "--json"];
    rl.extend_from_slice(extra);
    let (vp, fp, mp) = lowest(&pk).expect("p-k finds flutter");
    let (vr, fr, mr) = lowest(&rl).expect("root locus finds flutter");
    assert!(
        ((vp - vr) / vr).abs() <= 1e-4,
        "p-k {vp} m/s vs root locus {vr} m/s"
    );
    assert!(
        ((fp - fr) / fr).abs() <= 1e-4,
        "p-k {fp} Hz vs root locus {fr} Hz"
    );
    assert_eq!(mp, mr, "same branch");
    (vp, vr)
}

#[test]
fn pk_on_the_free_pitch_fin_equals_the_root_locus() {
    // p-k bisects Re p = 0; the root locus the edge of its neutral band
    // (1e-8 |λ| + 1e-6 ρ(A)), 0.017 m/s (2.9e-5) higher here.
    let (vp, vr) = compare(&example("clamped_fin.toml"), &[]);
    assert!((vr - 582.07).abs() < 0.01, "root locus {vr}");
    assert!((vp - 582.05).abs() < 0.01, "p-k {vp}");
}

#[test]
fn pk_with_a_30_nm_per_rad_hinge_equals_the_root_locus() {
    let (vp, vr) = compare(&example("clamped_fin.toml"), &["--pitch-stiffness", "30"]);
    assert!((vr - 532.52).abs() < 0.01, "root locus {vr}");
    assert!((vp - 532.51).abs() < 0.01, "p-k {vp}");
}

#[test]
fn pk_on_the_simply_supported_panel_matches_its_root_locus() {
    // The shipped sweep (320-1500 m/s) has no crossing with either method; the panel flutters
    // at about 3642 m/s (one-sided flow, first-order piston theory), where both methods agree.
    let model = example("panel_ssss.toml");
    for m in ["pk", "root-locus"] {
        let v = json(&["flutter", &model, "--method", m, "--json"]);
        assert!(v["flutter"].as_array().unwrap().is_empty(), "{m}: {v}");
    }
    let (vp, _) = compare(&model, &["--velocity-max", "6000"]);
    assert!((vp - 3641.72).abs() < 0.1, "p-k {vp}");
}

#[test]
fn pk_out_writes_the_histories_and_the_summary() {
    let dir = scratch("pk_match_out");
    let d = dir.to_str().unwrap();
    succeed(&[
        "flutter",
        &example("clamped_fin.toml"),
        "--method",
        "pk",
        "--out",
        d,
    ]);
    for f in ["flutter_summary.txt", "vg.csv", "summary.json"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let text = std::fs::read_to_string(dir.join("flutter_summary.txt")).unwrap();
    assert!(text.contains("MODE 1"), "{text}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["method"], "pk");
    assert!(s["flutter"][0]["velocity_m_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn pk_reports_a_branch_unstable_at_the_sweep_start_like_the_root_locus() {
    // Start the free-pitch sweep above the flutter velocity.
    let model = example("clamped_fin.toml");
    let args = |m: &'static str| {
        json(&[
            "flutter",
            &model,
            "--method",
            m,
            "--velocity-min",
            "600",
            "--velocity-max",
            "700",
            "--json",
        ])
    };
    let (pk, rl) = (args("pk"), args("root-locus"));
    let (a, b) = (
        pk["unstable_at_sweep_start"].as_array().unwrap(),
        rl["unstable_at_sweep_start"].as_array().unwrap(),
    );
    assert!(!a.is_empty(), "{pk}");
    assert_eq!(a.len(), b.len(), "{pk} {rl}");
    assert_eq!(a[0]["mode"], b[0]["mode"]);
}

#[test]
fn pk_reports_a_statically_divergent_free_pitch_at_the_sweep_start_like_the_root_locus() {
    // Hinge at 95 % chord: the aerodynamic pitch stiffness is negative, the free pitch diverges
    // statically (a real root, unstable from the sweep start). The root locus reports it, and
    // p-k (issue 19: real roots with the quasi-steady aerodynamics, exact for piston theory)
    // reports the same branch with the same kind instead of refusing.
    let p = edited_example(
        "pk_aft_hinge",
        "hinge_chord_fraction = 0.25",
        "hinge_chord_fraction = 0.95",
    );
    let rl = json(&["flutter", &p, "--json"]);
    assert_eq!(rl["unstable_at_sweep_start"][0]["kind"], "divergence");
    let pk = json(&["flutter", &p, "--method", "pk", "--json"]);
    let s = pk["unstable_at_sweep_start"].as_array().unwrap();
    assert!(
        s.iter()
            .any(|p| p["kind"] == "divergence"
                && p["mode"] == rl["unstable_at_sweep_start"][0]["mode"]),
        "p-k {s:?} vs root locus {}",
        rl["unstable_at_sweep_start"]
    );
}
