//! Run outcomes and boundary searches that never take a stopped run for flutter (issue 14),
//! through the real binary on the shipped clamped fin.

mod common;

use common::{bin, edited_example, example, json};

/// `boundary --json` rows of `args`.
fn rows(args: &[&str]) -> Vec<serde_json::Value> {
    json(args)["boundary"].as_array().expect("rows").clone()
}

#[test]
fn the_default_search_steps_over_the_static_limit_and_finds_the_same_boundaries() {
    // Reference: the same search started at 500 m/s, above the static limit (at 380 m/s, DC
    // 40 %, the saw tooth's peaks reach the 20° guard while its ripple decays ×0.6 per cycle).
    // Every criterion must give the same boundary (the paper's 1 m/s steps exactly, Floquet
    // and damping to their 0.05 m/s tolerance) and say where the static limit lies.
    let fin = example("clamped_fin.toml");
    for criterion in ["paper", "floquet", "damping"] {
        let base = [
            "boundary",
            &fin,
            "--dc",
            "20,40,60",
            "--criterion",
            criterion,
            "--json",
        ];
        let default = rows(&base);
        let mut from_500 = base.to_vec();
        from_500.extend(["--velocity-start", "500"]);
        let from_500 = rows(&from_500);
        for (d, r) in default.iter().zip(&from_500) {
            let (ud, ur) = (
                d["flutter_velocity_m_s"].as_f64().expect("a boundary"),
                r["flutter_velocity_m_s"].as_f64().expect("a boundary"),
            );
            assert!((ud - ur).abs() <= 0.05, "{criterion}: {d} vs {r}");
            assert!((530.0..560.0).contains(&ud), "{criterion}: {d}");
            assert_eq!(d["at_sweep_start"], false, "{d}");
        }
        // DC 40 and 60 % are at the static limit at the model's 380 m/s start.
        for d in &default[1..] {
            assert_eq!(d["limit"], "static_limit", "{criterion}: {d}");
            let l = d["limit_up_to_m_s"].as_f64().expect("limit velocity");
            assert!((380.0..500.0).contains(&l), "{criterion}: {d}");
        }
    }
}

#[test]
fn no_flutter_is_reported_at_30_km_where_there_is_none() {
    // Reference: linear flutter of the same fin at 30 km finds no crossing up to 1000 m/s (the
    // air is 2 % of sea level's density); the actuator then pushes the fin past the pitch guard
    // at every velocity: a static limit over the whole range, never flutter.
    let high = edited_example(
        "outcomes_30km",
        "altitude_m = 8000.0",
        "altitude_m = 30000.0",
    );
    let linear = json(&["flutter", &high, "--json"]);
    assert!(linear["flutter"].as_array().unwrap().is_empty(), "{linear}");
    for d in rows(&["boundary", &high, "--dc", "20,40", "--json"]) {
        assert!(d["flutter_velocity_m_s"].is_null(), "{d}");
        assert_eq!(d["at_sweep_start"], false, "{d}");
        assert_eq!(d["limit"], "static_limit", "{d}");
        assert_eq!(d["limit_up_to_m_s"], 1000.0, "{d}");
    }
}

#[test]
fn a_search_that_starts_above_the_boundary_is_flagged_and_exits_non_zero() {
    let fin = example("clamped_fin.toml");
    let out = bin()
        .args([
            "boundary",
            &fin,
            "--dc",
            "40",
            "--velocity-start",
            "560",
            "--json",
        ])
        .output()
        .expect("binary runs");
    assert!(!out.status.success(), "an unresolved boundary is a failure");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("the table is printed");
    let d = &v["boundary"][0];
    assert!(d["flutter_velocity_m_s"].is_null(), "no plain number: {d}");
    assert_eq!(d["at_sweep_start"], true);
    assert_eq!(d["unstable_from_m_s"], 560.0);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("1 of 1 boundaries unresolved"), "{err}");
    // The equivalent system's linear flutter, likewise: no plain number at the sweep start.
    let late = edited_example(
        "outcomes_late",
        "velocity_min_m_s = 380.0",
        "velocity_min_m_s = 560.0",
    );
    let v = json(&[
        "equivalent",
        &late,
        "--dc",
        "40",
        "--velocity",
        "500",
        "--json",
    ]);
    for p in v["boundary"].as_array().unwrap() {
        assert!(p["flutter_velocity_m_s"].is_null(), "{p}");
        assert_eq!(p["unstable_at_sweep_start_m_s"], 560.0, "{p}");
    }
}

#[test]
fn simulate_reports_the_outcome_of_a_stopped_run() {
    // 380 m/s, DC 40 %: the steady push reaches the guard with a decaying ripple (static
    // limit); 700 m/s: flutter grows to the guard within two PWM cycles (its dynamic part
    // dwarfs the quasi-static pitch G(0)·M); 545 m/s: the growing oscillation of the paper's
    // Fig 3 (diverging).
    let fin = example("clamped_fin.toml");
    for (u, expected) in [
        ("380", "static_limit"),
        ("700", "diverging"),
        ("545", "diverging"),
    ] {
        let v = json(&["simulate", &fin, "--velocity", u, "--dc", "40", "--json"]);
        assert_eq!(v["response"], expected, "{u} m/s: {v}");
        assert_eq!(v["stop"]["reason"], "pitch_limit", "{u} m/s");
        let t = v["simulated_s"].as_f64().unwrap();
        assert!(t < 2.0, "the history ends at the stop: {t}");
    }
}

#[test]
fn floquet_finds_the_orbit_at_dc_100_and_reports_the_flutter_frequency() {
    // Reference: the damping criterion on the same runs (its frequency from the full-rate pitch
    // difference) and the paper's criterion (1 m/s steps). DC 100 % is a constant fill, its
    // orbit an equilibrium; DC 99.999 % nearly so. Measured: Floquet 548.574 m/s at 152.446 Hz,
    // damping 548.574 m/s at 152.437 Hz, paper 548 m/s; at DC 40 %, 540.92 m/s at 148.38 Hz
    // against damping's 148.34 Hz.
    let fin = example("clamped_fin.toml");
    let args = |criterion| {
        rows(&[
            "boundary",
            &fin,
            "--dc",
            "100,99.999,40",
            "--criterion",
            criterion,
            "--velocity-start",
            "500",
            "--json",
        ])
    };
    let (floquet, damping) = (args("floquet"), args("damping"));
    for (f, d) in floquet.iter().zip(&damping) {
        let (uf, ud) = (
            f["flutter_velocity_m_s"]
                .as_f64()
                .expect("a Floquet boundary"),
            d["flutter_velocity_m_s"]
                .as_f64()
                .expect("a damping boundary"),
        );
        assert!((uf - ud).abs() <= 0.15, "{f} vs {d}");
        let (ff, fd) = (
            f["frequency_hz"].as_f64().expect("a Floquet frequency"),
            d["frequency_hz"].as_f64().expect("a damping frequency"),
        );
        assert!((ff - fd).abs() < 0.5, "{ff} vs {fd}");
        assert!((140.0..160.0).contains(&ff), "{f}");
    }
}

#[test]
fn floquet_finds_the_orbit_of_a_slow_actuator() {
    // A cylinder ten times the reference (10 cm³): the gas still fills at the end of the 2 s
    // run; the orbit search warms up until a cycle changes the gas by < 1e-4. Reference: the
    // paper's criterion on the same model (577 m/s; Floquet measured 574.28 m/s).
    let soft = edited_example(
        "outcomes_soft",
        "cylinder_volume_m3 = 1.0e-6",
        "cylinder_volume_m3 = 1.0e-5",
    );
    let args = |criterion| {
        rows(&[
            "boundary",
            &soft,
            "--dc",
            "40",
            "--criterion",
            criterion,
            "--velocity-start",
            "540",
            "--json",
        ])
    };
    let uf = args("floquet")[0]["flutter_velocity_m_s"]
        .as_f64()
        .expect("Floquet");
    let up = args("paper")[0]["flutter_velocity_m_s"]
        .as_f64()
        .expect("paper");
    assert!((uf - up).abs() / up < 0.01, "{uf} vs {up}");
}

#[test]
fn dc_0_is_the_vented_equilibrium_and_lies_at_the_free_pitch_end_of_fig_5() {
    // DC 0: no pulse, both cylinders vented at the ambient 0.36 bar: the gas spring is small,
    // so the boundary lies just below the free-pitch linear flutter (582.07 m/s, 137.38 Hz)
    // and above DC 5 % (572 m/s by the paper's criterion). Measured 581.46 m/s at 137.7 Hz.
    let fin = example("clamped_fin.toml");
    let linear = json(&["flutter", &fin, "--json"]);
    let u_free = linear["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    for criterion in ["paper", "floquet"] {
        let d = &rows(&[
            "boundary",
            &fin,
            "--dc",
            "0",
            "--criterion",
            criterion,
            "--json",
        ])[0];
        assert_eq!(d["response_at_boundary"], "vented_equilibrium", "{d}");
        let u = d["flutter_velocity_m_s"].as_f64().expect("a DC-0 boundary");
        assert!(u < u_free && u > u_free - 5.0, "{u} vs {u_free}");
        let f = d["frequency_hz"].as_f64().expect("frequency");
        assert!((f - 137.4).abs() < 1.0, "{f}");
    }
    // With friction the fin rests in stiction: refused per row, with the reason.
    let out = bin()
        .args(["boundary", &fin, "--dc", "0", "--friction", "--json"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let e = v["boundary"][0]["error"].as_str().expect("an error");
    assert!(e.contains("stiction"), "{e}");
}
