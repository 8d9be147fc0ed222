//! The foundation through the real binary on the shipped clamped-fin example: modes, linear
//! flutter and its hinge-stiffness trend (the paper's Fig 6), export and the main job.

mod common;
use common::*;

#[test]
fn modes_lists_rigid_pitch_then_bending_at_202_hz() {
    // Paper: 5 modes incl. one fin rigid-body pitch; first elastic (bending) at 202 Hz.
    let v = json(&["modes", &example("clamped_fin.toml"), "--json"]);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 5);
    assert_eq!(modes[0]["kind"], "rigid");
    assert_eq!(modes[0]["description"], "fin rigid pitch");
    assert_eq!(modes[0]["frequency_hz"].as_f64().unwrap(), 0.0);
    assert_eq!(modes[1]["kind"], "elastic");
    assert!(
        modes[1]["description"]
            .as_str()
            .unwrap()
            .contains("bending")
    );
    let f = modes[1]["frequency_hz"].as_f64().unwrap();
    assert!((f - 202.0).abs() < 0.01 * 202.0, "first bending {f} Hz");
    let freqs: Vec<f64> = modes
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    assert!(
        freqs.windows(2).all(|w| w[0] <= w[1]),
        "ascending: {freqs:?}"
    );
}

fn flutter_velocity(k: &str) -> (f64, f64) {
    let v = json(&[
        "flutter",
        &example("clamped_fin.toml"),
        "--pitch-stiffness",
        k,
        "--json",
    ]);
    let f = &v["flutter"][0];
    assert_eq!(f["kind"], "flutter");
    for key in [
        "velocity_m_s",
        "frequency_hz",
        "dynamic_pressure_pa",
        "mach",
    ] {
        assert!(f[key].as_f64().unwrap() > 0.0, "{key}");
    }
    assert!(f["mode"].is_string());
    (
        f["velocity_m_s"].as_f64().unwrap(),
        f["frequency_hz"].as_f64().unwrap(),
    )
}

#[test]
fn stiffer_hinge_spring_lowers_the_flutter_velocity_as_in_fig_6() {
    // Paper, Fig 6 and Fig 7: a stiffer equivalent spring starts the pitch branch at a higher
    // frequency, closer to bending, so flutter comes at a lower dynamic pressure — while the
    // pitch frequency stays below the bending frequency (here: up to 30 N·m/rad, 92 Hz vs 209 Hz).
    let (v0, f0) = flutter_velocity("0");
    let (v10, _) = flutter_velocity("10");
    let (v30, f30) = flutter_velocity("30");
    assert!(v0 > v10 && v10 > v30, "{v0} > {v10} > {v30}");
    assert!(v0 - v30 > 40.0, "a clear trend: {v0} → {v30}");
    // Pitch-bending coalescence: the flutter frequency lies between the pitch and bending modes.
    assert!(f0 > 100.0 && f0 < 202.0 && f30 > f0, "{f0} {f30}");
}

#[test]
fn flutter_out_writes_plots_tables_and_summary() {
    let dir = scratch("flutter_out");
    let d = dir.to_str().unwrap();
    succeed(&["flutter", &example("clamped_fin.toml"), "--out", d]);
    for f in [
        "root_locus.csv",
        "vg.png",
        "vg.svg",
        "vf.png",
        "root_locus.png",
        "summary.json",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("root_locus.csv")).unwrap();
    assert!(csv.starts_with("velocity_m_s,branch,eigenvalue_re_1_s,"));
    assert!(!csv.contains("NaN") && !csv.contains("inf"));
}

#[test]
fn export_writes_every_matrix_as_csv_and_npy_with_an_index() {
    let dir = scratch("export");
    let d = dir.to_str().unwrap();
    succeed(&[
        "export",
        &example("clamped_fin.toml"),
        "--velocity",
        "500",
        "--out",
        d,
    ]);
    let index: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("index.json")).unwrap()).unwrap();
    let names: Vec<&str> = index["matrices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    for n in ["Mn", "Bn", "Kn", "QR", "QI", "A", "B", "C", "Phi", "Gamma"] {
        assert!(names.contains(&n), "{n} not exported");
        assert!(dir.join(format!("{n}.csv")).is_file() && dir.join(format!("{n}.npy")).is_file());
    }
    assert_eq!(index["metadata"]["velocity_m_s"], 500.0);
    // A is 2n × 2n for the 5 modes.
    let a = index["matrices"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "A")
        .unwrap();
    assert_eq!(
        (a["rows"].as_u64(), a["cols"].as_u64()),
        (Some(10), Some(10))
    );
    let npy = std::fs::read(dir.join("Phi.npy")).unwrap();
    assert_eq!(&npy[..6], b"\x93NUMPY");
}

#[test]
fn run_writes_the_report_for_the_built_in_model() {
    let dir = scratch("run");
    let d = dir.to_str().unwrap();
    let v = json(&["run", "--out", d, "--json", "--pitch-stiffness", "0,30"]);
    assert_eq!(v["model"], "clamped fin");
    let study = v["pitch_stiffness_study"].as_array().unwrap();
    assert_eq!(study.len(), 2);
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("## Linear flutter") && report.contains("vg.png"));
    for f in [
        "vg.png",
        "vf.png",
        "root_locus.png",
        "flutter_vs_pitch_stiffness.png",
        "modes.csv",
        "mode_shapes.csv",
        "pitch_stiffness_study.csv",
        "nonlinear_boundary.csv",
        "flutter_vs_dc.png",
        "step_response.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // The nonlinear section: the Floquet boundary at DC 40 % is the calibrated 540.9 m/s (the
    // paper's criterion gives 540, Figs 3-4; docs/boundaries.md), and the max-P/V equivalent
    // spring is conservative (paper Fig 6).
    assert!(report.contains("## Nonlinear flutter boundary vs duty cycle"));
    let rows = v["nonlinear"]["rows"].as_array().expect("nonlinear rows");
    let dc40 = rows
        .iter()
        .find(|r| r["dc_percent"] == 40.0)
        .expect("DC 40 %");
    let u = dc40["flutter_velocity_m_s"].as_f64().expect("a boundary");
    assert!((540.5..=542.0).contains(&u), "{u}");
    let eq = dc40["equivalent_m_s"][0].as_f64().expect("max-P/V spring");
    assert!(eq <= u, "equivalent {eq} vs nonlinear {u}");
}

#[test]
fn plate_model_modes_match_leissa_through_the_binary() {
    // Leissa, Vibration of Plates (NASA SP-160, 1969), Table 4.3: SSSS square, λ1 = 2π².
    let v = json(&["modes", &example("panel_ssss.toml"), "--json"]);
    let f1 = v["modes"][0]["frequency_hz"].as_f64().unwrap();
    let (a, h, e, nu, rho) = (0.3f64, 0.0015f64, 71.0e9, 0.3, 2800.0);
    let d = e * h.powi(3) / (12.0 * (1.0 - nu * nu));
    let exact = 2.0 * std::f64::consts::PI.powi(2) / a.powi(2) * (d / (rho * h)).sqrt()
        / std::f64::consts::TAU;
    // 16 × 16 MITC4: 0.4 % high (docs/verification.md).
    assert!((f1 - exact).abs() < 0.01 * exact, "{f1} vs {exact}");
    assert_eq!(v["modes"][0]["kind"], "elastic");
}

#[test]
fn a_sweep_starting_above_flutter_says_so_instead_of_reporting_no_flutter() {
    let v = json(&[
        "flutter",
        &example("clamped_fin.toml"),
        "--velocity-min",
        "600",
        "--json",
    ]);
    assert!(v["flutter"].as_array().unwrap().is_empty());
    let s = v["unstable_at_sweep_start"].as_array().unwrap();
    assert_eq!(s.len(), 1, "{s:?}");
    assert_eq!(s[0]["velocity_m_s"], 600.0);
    assert_eq!(s[0]["unphysical_aero"], false);
}

#[test]
fn mach_corrected_low_mach_instability_is_flagged_as_an_artifact() {
    // DESIGN.md §3: the Mach-corrected rate coefficient (M² − 2)/(M² − 1)^{3/2} is negative
    // below M = √2 (435.7 m/s at 8000 m): an instability there is not flutter.
    let p = edited_example(
        "mach_corrected",
        "theory = \"first_order\"",
        "theory = \"mach_corrected\"",
    );
    let v = json(&["flutter", &p, "--json"]);
    let start = v["unstable_at_sweep_start"].as_array().unwrap();
    assert!(!start.is_empty() && start.iter().all(|p| p["unphysical_aero"] == true));
    assert!(
        v["flutter"]
            .as_array()
            .unwrap()
            .iter()
            .all(|p| p["mach"].as_f64().unwrap() >= 2f64.sqrt())
    );
}
