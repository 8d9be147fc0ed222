//! The coupled pneumatic time simulation on a `[structure.modal]` with tabulated `Q(ik)`:
//! Roger's rational approximation (Eq 5) substituted into Eq (9), lag states in the state
//! space, the actuator coupled through `structure.modal.hinge_pitch`.
//!
//! Reference: the clamped fin itself (`examples/clamped_fin.toml`, free pitch). `pneuflutter
//! export` writes its modes with piston theory frozen at the export Mach as `modal_model.toml` +
//! `Q.qtab` (with `hinge_pitch` and the `[actuator]`). First-order piston theory is exactly
//! `Q(ik) = Q^R + ik Q^I` (Eq 6), so Roger's fit reproduces it with `A₁ = Q^I` and vanishing
//! `A₂` and lag coefficients (up to round-off), and the lag-state system is Eq (9) plus
//! decoupled lag states. Piston theory depends on Mach, the table does not: every comparison is
//! at the export velocity's Mach — the simulation at the export velocity itself, the flutter
//! against the fin's root locus with `Q` frozen at the export Mach (no neutral band, tight
//! bisection), built from the library here.

mod common;
use common::*;

use std::path::{Path, PathBuf};

use faer::Mat;
use pneuflutter::model::load;
use pneuflutter::system::{AeroelasticSystem, SystemAero};

/// A column of a `time_history.csv`.
fn column(csv: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(csv).expect("time history written");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let j = header.iter().position(|h| *h == name).expect("column");
    lines
        .map(|l| l.split(',').nth(j).unwrap().parse::<f64>().unwrap())
        .collect()
}

/// Column `name` of the history `csv` (of a `what` model) equals the fin's `fin_csv` row by row
/// to the CSV's 11 significant digits: within 2e-10 of the larger of `scale_floor` and the fin
/// column's largest magnitude.
fn assert_column_agrees(csv: &Path, fin_csv: &Path, name: &str, scale_floor: f64, what: &str) {
    let (a, b) = (column(csv, name), column(fin_csv, name));
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(scale_floor, |m: f64, v| m.max(v.abs()));
    let diff = a
        .iter()
        .zip(&b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    eprintln!("{name}: max |{what} − fin| = {diff:.3e} (max |fin| {scale:.4e})");
    assert!(diff <= 2e-10 * scale, "{name}: {diff} vs scale {scale}");
}

fn simulate(model: &str, tag: &str) -> (serde_json::Value, PathBuf) {
    let dir = scratch(tag);
    let v = json(&[
        "simulate",
        model,
        "--velocity",
        "500",
        "--dc",
        "40",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    (v, dir.join("time_history.csv"))
}

#[test]
fn exported_fin_simulates_like_the_fin_itself() {
    let modal = export_fin("modal_sim_export_500", 500.0);
    let (vm, csv_m) = simulate(modal.to_str().unwrap(), "modal_sim_run_modal");
    let (vf, csv_f) = simulate(&example("clamped_fin.toml"), "modal_sim_run_fin");
    assert_eq!(vm["response"], vf["response"]);
    assert_eq!(vm["response"], "converging");
    for (name, scale_floor) in [
        ("fin_pitch_deg", 1.0),
        ("pitch_rate_deg_s", 1.0),
        ("pressure_1_pa", 1e5),
        ("pressure_2_pa", 1e5),
    ] {
        assert!(
            column(&csv_m, name).len() > 5_000,
            "the model's duration at 1e-4 s"
        );
        assert_column_agrees(&csv_m, &csv_f, name, scale_floor, "modal");
    }
    // The history keeps the modal coordinates only (no lag states).
    let header = std::fs::read_to_string(&csv_m).unwrap();
    let header = header.lines().next().unwrap();
    assert!(header.ends_with("xi_5"), "{header}");
}

#[test]
fn roger_fit_of_the_exported_piston_table_is_exact_and_the_lag_system_has_the_fins_roots() {
    // The binary's modes come from sequential kernels (src/linalg/mod.rs); the fin's computed
    // here must too, for the bit-for-bit comparison of the output rows below.
    pneuflutter::linalg::sequential_kernels();
    let modal = export_fin("modal_sim_export_fit", 500.0);
    let m = load(&modal).expect("the exported model is valid");
    let sys = AeroelasticSystem::build(&m, Some(0.0)).expect("modal system builds");
    let SystemAero::Rational { rfa, .. } = &sys.aero else {
        panic!("tabulated aerodynamics")
    };
    let pneuflutter::aero::rational::RationalAero::Roger(fit) = &rfa.fits()[0].1 else {
        panic!("Roger is the default approximation")
    };
    let norm = |a: &Mat<f64>| {
        (0..a.nrows())
            .flat_map(|i| (0..a.ncols()).map(move |j| (i, j)))
            .fold(0.0f64, |s, (i, j)| s.max(a[(i, j)].abs()))
    };
    let a1 = norm(&fit.a[1]);
    let a2 = norm(&fit.a[2]) / a1;
    let lags = fit.a[3..].iter().map(norm).fold(0.0, f64::max) / a1;
    eprintln!(
        "Roger fit of piston theory, lags {:?}: max relative error {:.2e}, rms {:.2e}; |A2|/|A1| = {a2:.2e}, max |A_lag|/|A1| = {lags:.2e}",
        fit.lags, fit.fit.max_relative, fit.fit.rms_abs
    );
    assert!(fit.fit.max_relative < 1e-11, "{}", fit.fit.max_relative);
    assert!(a2 < 1e-10 && lags < 1e-10, "{a2} {lags}");

    // Every root of the fin's Eq (9) at 500 m/s is a root of the lag-state system.
    let fin_model = load(Path::new(&example("clamped_fin.toml"))).unwrap();
    let fin = AeroelasticSystem::build(&fin_model, Some(0.0)).unwrap();
    let (ss, _) = fin.state_space_at(500.0).unwrap();
    let lag = sys.time_state_space(500.0).unwrap();
    let n = fin.modal().n_modes();
    // The lag terms vanish (round-off), so their states are left out (src/aero/rational.rs):
    // the lag-state system is the fin's Eq (9) itself, with its speed.
    assert_eq!(lag.a.nrows(), 2 * n);
    let ev_fin = ss.a.eigenvalues().unwrap();
    let ev_lag = lag.a.eigenvalues().unwrap();
    for l in &ev_fin {
        let d = ev_lag
            .iter()
            .map(|z| (z - l).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d <= 1e-8 * l.norm().max(1.0), "root {l:?}: nearest {d}");
    }
    // Input column and output rows are the fin's.
    for i in 0..lag.a.nrows() {
        let (b, c0, c1) = if i < 2 * n {
            (ss.b[(i, 0)], ss.c[(0, i)], ss.c[(1, i)])
        } else {
            (0.0, 0.0, 0.0)
        };
        assert!(
            (lag.b[(i, 0)] - b).abs() <= 1e-10 * b.abs().max(1.0),
            "b[{i}]"
        );
        assert_eq!((lag.c[(0, i)], lag.c[(1, i)]), (c0, c1), "c[.., {i}]");
    }
}

#[test]
fn lag_state_and_pk_flutter_of_the_exported_fin_are_the_fins_fixed_mach_flutter() {
    // The fin's match-point root locus (`flutter examples/clamped_fin.toml`): 582.07 m/s, free
    // pitch. Exported at that velocity, the fixed-Mach model is evaluated at its own Mach.
    let fin = json(&["flutter", &example("clamped_fin.toml"), "--json"]);
    let u_match = fin["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    assert!((u_match - 582.07).abs() < 0.05, "{u_match}");
    let modal = export_fin("modal_sim_export_flutter", u_match);
    let m = modal.to_str().unwrap();
    let v = json(&["flutter", m, "--method", "root-locus", "--json"]);
    let roger = v["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    let (fixed, _) = fixed_mach_root_locus(0.0, u_match);
    eprintln!(
        "fin match point {u_match} m/s; exported at it: lag-state {roger} m/s, fin frozen at its Mach {fixed} m/s"
    );
    assert!((roger - fixed).abs() <= 1e-7 * fixed, "{roger} vs {fixed}");
    // The match-point root locus uses a neutral band (1e-6 of the largest spectral radius),
    // which places its crossing 0.009 m/s above the exact Re λ = 0.
    assert!((roger - u_match).abs() < 0.02, "{roger} vs {u_match}");
    // p-k on the table: the free pitch has no root in vacuo, so its branches start from the
    // aeroelastic roots at the sweep start; p-k is exact for Q linear in k.
    let v = json(&["flutter", m, "--method", "pk", "--json"]);
    let pk = v["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    eprintln!("p-k on the exported table: {pk} m/s");
    assert!((pk - fixed).abs() <= 1e-5 * fixed, "p-k {pk} vs {fixed}");
}

#[test]
fn equivalent_and_boundary_run_on_the_exported_modal_model() {
    let modal = export_fin("modal_sim_export_eq", 500.0);
    let m = modal.to_str().unwrap();
    let fin = example("clamped_fin.toml");
    let eq = |model: &str| {
        json(&[
            "equivalent",
            model,
            "--dc",
            "40",
            "--velocity",
            "500",
            "--json",
        ])
    };
    let (em, ef) = (eq(m), eq(&fin));
    for i in 0..3 {
        let (a, b) = (&em["boundary"][i], &ef["boundary"][i]);
        let (ka, kb) = (
            a["stiffness_nm_per_rad"].as_f64().unwrap(),
            b["stiffness_nm_per_rad"].as_f64().unwrap(),
        );
        // The same steady P/V: the simulations agree.
        assert!((ka - kb).abs() <= 1e-9 * kb, "spring {ka} vs {kb}");
        let (ua, ub) = (
            a["flutter_velocity_m_s"].as_f64(),
            b["flutter_velocity_m_s"].as_f64(),
        );
        eprintln!(
            "equivalent {}: K {ka:.4} N·m/rad, modal (Mach of 500 m/s) {ua:?} m/s, fin (match point) {ub:?} m/s",
            a["spring"]
        );
        assert_eq!(ua.is_some(), ub.is_some());
    }
    // Fig 7 of a lag-state system: no tracked branches, so the two lowest oscillating roots at
    // each velocity of the sweep are plotted (the plot used to be empty).
    let dir = scratch("modal_sim_equivalent_out");
    succeed(&[
        "equivalent",
        m,
        "--dc",
        "40",
        "--velocity",
        "500",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let svg = std::fs::read_to_string(dir.join("root_loci.svg")).unwrap();
    let velocities = 125; // the exported model's [analysis] sweep
    assert!(
        svg.matches("<circle").count() >= 2 * velocities,
        "root loci: {} points",
        svg.matches("<circle").count()
    );

    // The nonlinear boundary (Floquet criterion, DC 40 %) of the fin exported at its own
    // match-point boundary (rounded to 1 m/s), so that the fixed table Mach is close to the
    // flight Mach there: within 1 m/s (Q ∝ 1/M).
    let boundary = |model: &str| {
        json(&[
            "boundary",
            model,
            "--dc",
            "40",
            "--criterion",
            "floquet",
            "--velocity-start",
            "500",
            "--json",
        ])["boundary"][0]["flutter_velocity_m_s"]
            .as_f64()
            .unwrap()
    };
    let bf = boundary(&fin);
    let modal = export_fin("modal_sim_export_boundary", bf.round());
    let bm = boundary(modal.to_str().unwrap());
    eprintln!(
        "Floquet boundary DC 40 %: modal (Mach of {} m/s) {bm} m/s, fin {bf} m/s",
        bf.round()
    );
    assert!((bm - bf).abs() < 1.0, "{bm} vs {bf}");
}

#[test]
fn simulating_a_modal_model_without_hinge_pitch_is_refused_with_the_key_named() {
    // The Hodges & Pierce modal example with the clamped fin's actuator but no hinge_pitch.
    let text = std::fs::read_to_string(example("modal_section.toml")).unwrap();
    let fin = std::fs::read_to_string(example("clamped_fin.toml")).unwrap();
    let start = fin.find("[actuator]").unwrap();
    let end = fin.find("[analysis]").unwrap();
    let dir = scratch("modal_sim_no_hinge");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        example("modal_section.qtab"),
        dir.join("modal_section.qtab"),
    )
    .unwrap();
    let with_actuator = text.replace("[analysis]", &format!("{}[analysis]", &fin[start..end]));
    let p = dir.join("model.toml");
    std::fs::write(&p, &with_actuator).unwrap();
    let e = failure(&["simulate", p.to_str().unwrap(), "--velocity", "100"]);
    assert!(e.contains("structure.modal.hinge_pitch"), "{e}");
    // With it, the same model simulates (subsonic: the table, not piston theory, decides).
    let with_hinge = with_actuator.replace(
        "structural_damping_g = 0.0\n",
        "structural_damping_g = 0.0\nhinge_pitch = [0.0, 1.0]\n",
    );
    std::fs::write(&p, with_hinge).unwrap();
    let v = json(&[
        "simulate",
        p.to_str().unwrap(),
        "--velocity",
        "100",
        "--dt",
        "1e-3",
        "--duration",
        "0.2",
        "--json",
    ]);
    assert!(v["pitch_mean_deg"].as_f64().unwrap().is_finite(), "{v}");
}

/// Karpel's minimum-state approximation in the coupled time simulation (`rfa =
/// "minimum_state"` in the exported model): piston theory is exactly `A₀ + ik A₁`, so the fit is
/// exact with vanishing lag terms (left out of the state space: 2n states), and the simulation
/// reproduces the fin's own history to the CSV's resolution, as Roger's does.
#[test]
fn minimum_state_aerodynamics_simulates_the_exported_fin_like_the_fin() {
    let modal = minimum_state_copy(&export_fin("modal_sim_export_ms", 500.0));
    let m = load(&modal).expect("the edited model is valid");
    let sys = AeroelasticSystem::build(&m, Some(0.0)).unwrap();
    let SystemAero::Rational { rfa, .. } = &sys.aero else {
        panic!("tabulated aerodynamics")
    };
    let fit = &rfa.fits()[0].1;
    assert_eq!(
        fit.method(),
        pneuflutter::aero::rational::RfaMethod::MinimumState
    );
    eprintln!(
        "minimum-state fit of piston theory: max relative error {:.2e}",
        fit.fit_error().max_relative
    );
    assert!(fit.fit_error().max_relative < 1e-10);
    let n = sys.modal().n_modes();
    assert_eq!(sys.time_state_space(500.0).unwrap().a.nrows(), 2 * n);
    let (vm, csv_m) = simulate(modal.to_str().unwrap(), "modal_sim_run_ms");
    let (vf, csv_f) = simulate(&example("clamped_fin.toml"), "modal_sim_run_fin_ms");
    assert_eq!(vm["response"], vf["response"]);
    for (name, scale_floor) in [("fin_pitch_deg", 1.0), ("pressure_1_pa", 1e5)] {
        assert_column_agrees(&csv_m, &csv_f, name, scale_floor, "minimum state");
    }
}
