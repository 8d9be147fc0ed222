//! The `simulate` subcommand through the real binary on the shipped clamped fin.

mod common;
use common::*;

#[test]
fn simulate_at_500_m_s_dc_40_converges_to_a_saw_tooth() {
    // Paper, Fig 2: U = 500 m/s, DC = 40 %: a stable saw tooth about a positive mean.
    let dir = scratch("simulate_500_40");
    let d = dir.to_str().unwrap();
    let v = json(&[
        "simulate",
        &example("clamped_fin.toml"),
        "--velocity",
        "500",
        "--dc",
        "40",
        "--json",
        "--out",
        d,
    ]);
    assert_eq!(v["response"], "converging");
    assert!(v["pitch_mean_deg"].as_f64().unwrap() > 0.0);
    assert!(v["pitch_peak_to_peak_deg"].as_f64().unwrap() > 0.1);
    for f in [
        "time_history.csv",
        "fin_pitch.png",
        "fin_pitch.svg",
        "pressures.png",
        "summary.json",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("time_history.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for c in [
        "time_s",
        "fin_pitch_deg",
        "pressure_1_pa",
        "p_over_v_1_pa_m3",
        "hinge_moment_nm",
        "xi_1",
    ] {
        assert!(
            header.split(',').any(|h| h == c),
            "column {c} missing in {header}"
        );
    }
    assert!(!csv.contains("NaN") && !csv.contains("inf"));
}

#[test]
fn simulate_at_545_m_s_dc_40_diverges_and_stops_cleanly() {
    // Paper, Fig 3: U = 545 m/s, DC = 40 % diverges.
    let v = json(&[
        "simulate",
        &example("clamped_fin.toml"),
        "--velocity",
        "545",
        "--dc",
        "40",
        "--json",
    ]);
    assert_eq!(v["response"], "diverging");
    // The default divergence guard, 20°: the run stops on the first step beyond it.
    assert_eq!(v["stop"]["reason"], "pitch_limit");
    let p = v["stop"]["pitch_deg"].as_f64().unwrap();
    assert!((20.0..20.5).contains(&p), "{p}");
}

#[test]
fn the_divergence_guard_is_the_models_pitch_limit() {
    // `[analysis] pitch_limit_deg = 16`: the same diverging run stops at 16°, earlier.
    let m = edited_example(
        "pitch_limit_16",
        "duration_s = 2.0",
        "duration_s = 2.0\npitch_limit_deg = 16.0",
    );
    let args = |m: &str| json(&["simulate", m, "--velocity", "545", "--dc", "40", "--json"]);
    let (v16, v20) = (args(&m), args(&example("clamped_fin.toml")));
    assert_eq!(v16["response"], "diverging");
    let p = v16["stop"]["pitch_deg"].as_f64().unwrap();
    assert!((16.0..16.5).contains(&p), "{p}");
    let (t16, t20) = (
        v16["stop"]["time_s"].as_f64().unwrap(),
        v20["stop"]["time_s"].as_f64().unwrap(),
    );
    assert!(t16 < t20, "{t16} vs {t20}");
    for bad in ["0.0", "120.0", "nan"] {
        let m = edited_example(
            &format!("pitch_limit_bad_{bad}"),
            "duration_s = 2.0",
            &format!("duration_s = 2.0\npitch_limit_deg = {bad}"),
        );
        let e = failure(&["simulate", &m, "--velocity", "545", "--dc", "40"]);
        assert!(
            e.contains("analysis.pitch_limit_deg") && e.contains("≤ 90"),
            "{e}"
        );
    }
}

#[test]
fn simulate_rejects_bad_inputs_clearly() {
    let m = example("clamped_fin.toml");
    let e = failure(&["simulate", &m, "--velocity", "500", "--dc", "120"]);
    assert!(e.contains("--dc") && e.contains("100"), "{e}");
    let e = failure(&[
        "simulate",
        &m,
        "--velocity",
        "500",
        "--dc",
        "40",
        "--dt",
        "0.01",
    ]);
    assert!(
        e.contains("time step 0.01 s") && e.contains("mode 5"),
        "{e}"
    );
    let e = failure(&[
        "simulate",
        &m,
        "--velocity",
        "500",
        "--dc",
        "40",
        "--duration",
        "0",
    ]);
    assert!(e.contains("--duration"), "{e}");
    let e = failure(&["simulate", &m, "--velocity", "250", "--dc", "40"]);
    assert!(
        e.contains("velocity 250 m/s") && e.contains("speed of sound"),
        "{e}"
    );
    let e = failure(&[
        "simulate",
        &example("panel_ssss.toml"),
        "--velocity",
        "500",
        "--dc",
        "40",
    ]);
    assert!(e.contains("[actuator]"), "{e}");
}

#[test]
fn a_ramp_schedule_ends_in_the_step_response_periodic_state() {
    // Reference: the PWM-driven fin at 500 m/s has one periodic attractor, so a DC ramp
    // 0 → 40 % over 0.3 s ends in the saw tooth of the DC 40 % step (paper Fig 2); and a
    // schedule on cylinder 2 is the mirror of the negative step.
    let fin = example("clamped_fin.toml");
    let step = json(&[
        "simulate",
        &fin,
        "--velocity",
        "500",
        "--dc",
        "40",
        "--json",
    ]);
    let ramp = json(&[
        "simulate",
        &fin,
        "--velocity",
        "500",
        "--schedule-1",
        "0:0,0.3:40",
        "--json",
    ]);
    let m = |v: &serde_json::Value| v["pitch_mean_deg"].as_f64().unwrap();
    assert!(
        (m(&step) - m(&ramp)).abs() < 0.05,
        "{} vs {}",
        m(&step),
        m(&ramp)
    );
    assert!(ramp["dc_percent"].is_null());
    let down = json(&[
        "simulate",
        &fin,
        "--velocity",
        "500",
        "--dc",
        "-40",
        "--json",
    ]);
    let sched2 = json(&[
        "simulate",
        &fin,
        "--velocity",
        "500",
        "--schedule-2",
        "0:40",
        "--json",
    ]);
    assert!(
        (m(&down) - m(&sched2)).abs() < 1e-9,
        "{} vs {}",
        m(&down),
        m(&sched2)
    );
    assert!((m(&down) + m(&step)).abs() < 1e-6);
    let e = failure(&[
        "simulate",
        &fin,
        "--velocity",
        "500",
        "--schedule-1",
        "0.2:10,0.1:20",
    ]);
    assert!(e.contains("increase"), "{e}");
}

/// `[analysis] moment_hold` reaches the time marching: on the shipped fin (its Δt = 1e-4 s
/// within the highest mode's limit) "auto" is the zero-order hold to the bit and
/// "first_order" the first-order hold, which differs from it by the hold's error only (both
/// second order: 4.5e-4° and 3.3e-4° from a fine reference at this step, docs/theory.md §12);
/// at Δt = 1.5e-4 s, past the zero-order hold's limit (0.2 of the 1512 Hz mode's period,
/// 1.32e-4 s) but within the first-order hold's (0.2 of the 1222 Hz mode's, the highest of the
/// actuator's band, 1.64e-4 s), "zero_order" is refused naming the limit, and "auto" runs the
/// first-order hold.
#[test]
fn the_moment_hold_of_the_model_file_is_the_one_the_simulation_uses() {
    let with = |tag: &str, extra: &str| {
        edited_example(
            tag,
            "friction_duration_s = 6.0",
            &format!("friction_duration_s = 6.0\n{extra}"),
        )
    };
    let pitch = |model: &str, dt: &str| {
        let v = json(&[
            "simulate",
            model,
            "--velocity",
            "500",
            "--dc",
            "40",
            "--dt",
            dt,
            "--json",
        ]);
        v["pitch_peak_to_peak_deg"].as_f64().unwrap()
    };
    let shipped = pitch(&example("clamped_fin.toml"), "1e-4");
    let zero = pitch(&with("hold_zero", "moment_hold = \"zero_order\""), "1e-4");
    let first = pitch(&with("hold_first", "moment_hold = \"first_order\""), "1e-4");
    assert_eq!(zero, shipped);
    assert!(
        first != zero && (first - zero).abs() < 1e-3,
        "{first} {zero}"
    );
    let e = failure(&[
        "simulate",
        &with("hold_zero_big", "moment_hold = \"zero_order\""),
        "--velocity",
        "500",
        "--dt",
        "1.5e-4",
    ]);
    assert!(e.contains("mode 5") && e.contains("Δt ≤ 1.32"), "{e}");
    let auto = pitch(&example("clamped_fin.toml"), "1.5e-4");
    let first_big = pitch(
        &with("hold_first_big", "moment_hold = \"first_order\""),
        "1.5e-4",
    );
    assert_eq!(auto, first_big);
    assert!((auto - shipped).abs() < 0.05 * shipped, "{auto} {shipped}");
}
