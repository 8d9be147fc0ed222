//! Eq 16's `P_s` as its own key (issue 15): `oring_assembly_pressure_pa`.

mod common;

use common::{edited_example, json};

fn simulate(model: &str, dc: &str) -> serde_json::Value {
    let mut v = json(&[
        "simulate",
        model,
        "--velocity",
        "500",
        "--dc",
        dc,
        "--friction",
        "--json",
    ]);
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

#[test]
fn the_oring_assembly_pressure_is_the_p_s_of_the_static_friction_term() {
    // Known answers by Eq 16, capacity d Σ (f₁ P_s + f₂ Pᵢ) Ā: without the key P_s is the supply
    // pressure, to the bit; P_s = 0 is the same run as f₁ = 0, to the bit. Measured on the fin at
    // 500 m/s: with P_s = the supply the fin is locked (saw tooth 0.01 % of the frictionless
    // one), with P_s = 0 it is 78 % (DC 20) and 32 % (DC 40) of it.
    let anchor = "oring_assembly_pressure_pa = 7.0e5";
    let supply = edited_example("oring_absent", anchor, "");
    let same = edited_example(
        "oring_supply",
        anchor,
        "oring_assembly_pressure_pa = 5.8767e6",
    );
    let zero = edited_example("oring_zero", anchor, "oring_assembly_pressure_pa = 0");
    let no_f1 = edited_example_of_text(&zero, "friction_static = 0.06", "friction_static = 0");
    for dc in ["20", "40"] {
        let locked = simulate(&supply, dc);
        assert_eq!(simulate(&same, dc), locked, "DC {dc}");
        let (z, f) = (simulate(&zero, dc), simulate(&no_f1, dc));
        assert_eq!(z, f, "DC {dc}");
        let p2p = |v: &serde_json::Value| v["pitch_peak_to_peak_deg"].as_f64().unwrap();
        assert!(p2p(&z) > 100.0 * p2p(&locked), "DC {dc}: {z} vs {locked}");
    }
}

/// The model file `path` with one text substitution, written next to it as `model_b.toml`.
fn edited_example_of_text(path: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{path} holds `{from}`");
    let p = std::path::Path::new(path).with_file_name("model_b.toml");
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn the_reference_friction_saw_tooth_is_20_to_70_percent_of_the_frictionless_one() {
    // Issue 15's calibration target on the shipped fin (O-ring pressure 7 bar, 6 s runs with
    // friction), 500 m/s: the paper's "significantly smaller than those with no friction" but
    // present. Measured: 61.2 % at DC 20 %, 25.6 % at DC 40 %.
    let fin = common::example("clamped_fin.toml");
    for dc in ["20", "40"] {
        let with = simulate(&fin, dc)["pitch_peak_to_peak_deg"]
            .as_f64()
            .unwrap();
        let without = json(&["simulate", &fin, "--velocity", "500", "--dc", dc, "--json"])
            ["pitch_peak_to_peak_deg"]
            .as_f64()
            .unwrap();
        let r = with / without;
        assert!(
            (0.2..=0.7).contains(&r),
            "DC {dc}: {with} / {without} = {r}"
        );
    }
}

/// `simulate` at 500 m/s with friction on a model with the given `[actuator]` friction lines.
fn with_friction_lines(tag: &str, lines: &str, dc: &str) -> serde_json::Value {
    let m = edited_example(tag, "oring_assembly_pressure_pa = 7.0e5", lines);
    simulate(&m, dc)
}

#[test]
fn the_friction_law_at_rest_is_a_key_whose_default_is_the_stick_law() {
    // The default law is the set-valued (stick) one, to the bit. Against it, on a fin that
    // slips every cycle (O-ring pressure 5 bar, DC 40 %, 500 m/s): the implicit regularized law
    // converges to it as ω_ε → 0 (Leine & Nijmeijer: the smoothed law's solutions tend to the
    // set-valued law's), and the explicit sign law, which never sticks, chatters: its saw tooth
    // is the larger (less friction on average) and its friction moment changes sign within the
    // slip phases.
    let po = "oring_assembly_pressure_pa = 5e5";
    let stick = with_friction_lines("law_default", po, "40");
    let named = with_friction_lines(
        "law_stick",
        &format!("{po}\nfriction_law = \"stick\""),
        "40",
    );
    assert_eq!(stick, named);
    let p2p = |v: &serde_json::Value| v["pitch_peak_to_peak_deg"].as_f64().unwrap();
    let mut last_gap = f64::INFINITY;
    for w in ["1e-1", "1e-3", "1e-5"] {
        let reg = with_friction_lines(
            &format!("law_reg_{w}"),
            &format!("{po}\nfriction_law = \"regularized\"\nfriction_velocity_scale_rad_s = {w}"),
            "40",
        );
        let gap = (p2p(&reg) - p2p(&stick)).abs();
        assert!(gap < last_gap, "ω_ε {w}: {gap} vs {last_gap}");
        last_gap = gap;
    }
    assert!(last_gap < 0.01 * p2p(&stick), "{last_gap}");
    let sign = with_friction_lines("law_sign", &format!("{po}\nfriction_law = \"sign\""), "40");
    assert!(
        p2p(&sign) > 1.5 * p2p(&stick),
        "{} {}",
        p2p(&sign),
        p2p(&stick)
    );
}

#[test]
fn bad_friction_keys_name_the_file_the_key_and_the_allowed_values() {
    for (tag, line, must) in [
        (
            "bad_law",
            "friction_law = \"karnopp\"",
            ["actuator.friction_law", "\"stick\""],
        ),
        (
            "bad_scale",
            "friction_velocity_scale_rad_s = 0",
            ["actuator.friction_velocity_scale_rad_s", "1e-9 to 10 rad/s"],
        ),
        (
            "bad_oring",
            "oring_assembly_pressure_pa = -1",
            ["actuator.oring_assembly_pressure_pa", "0 to"],
        ),
    ] {
        let m = edited_example(tag, "oring_assembly_pressure_pa = 7.0e5", line);
        let err = common::failure(&["simulate", &m, "--velocity", "500", "--friction"]);
        assert!(
            err.contains("model.toml") && !err.contains("panicked"),
            "{err}"
        );
        for s in must {
            assert!(err.contains(s), "`{s}` not in {err}");
        }
    }
}

#[test]
fn the_reference_friction_boundary_is_above_the_frictionless_one_and_spreads_more() {
    // Issue 15 on the shipped fin (paper criterion, 2 s runs, 6 s with friction): with friction
    // the boundary is at least 20 % higher at DC 5, 40 and 100 % and varies more over DC ("the
    // sensitivity of flutter velocity to the actuator hinge moment is also larger"). Measured:
    // 572 / 540 / 548 m/s without friction, 778 / 851 / 888 m/s with it. (The whole map, 1.21 to
    // 1.75 times at every DC, is in docs/calibration.md; `reproduce` checks all 20 DCs.)
    let fin = common::example("clamped_fin.toml");
    let v = json(&[
        "boundary",
        &fin,
        "--dc",
        "5,40,100",
        "--both-friction",
        "--criterion",
        "paper",
        "--json",
    ]);
    let rows = v["boundary"].as_array().unwrap();
    let speed = |dc: f64, friction: bool| {
        rows.iter()
            .find(|r| r["dc_percent"].as_f64() == Some(dc) && r["friction"] == friction)
            .and_then(|r| r["flutter_velocity_m_s"].as_f64())
            .unwrap_or_else(|| panic!("DC {dc} friction {friction}: {rows:?}"))
    };
    let (mut with, mut without) = (vec![], vec![]);
    for dc in [5.0, 40.0, 100.0] {
        let (f, n) = (speed(dc, true), speed(dc, false));
        assert!(f >= 1.2 * n, "DC {dc}: {f} vs {n}");
        with.push(f);
        without.push(n);
    }
    let spread = |v: &[f64]| {
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(spread(&with) > spread(&without), "{with:?} {without:?}");
}

#[test]
fn the_floquet_boundary_with_friction_is_the_paper_criterion_s_within_one_percent() {
    // Issue 15's exact stability with stick-slip: Newton shooting of the one-cycle map with the
    // non-smooth monodromy (the tangent run on each step's stick or slip branch) against the
    // independent paper criterion (time marching, first beating), on the shipped fin. Measured:
    // DC 40 % 850.9 against 851 m/s (a complex pair: flutter riding on the stick-slip saw
    // tooth), DC 100 % 887.8 against 888 m/s (the hinge held throughout the cycle, its rest
    // pitch's neutral multiplier set aside).
    let fin = common::example("clamped_fin.toml");
    let run = |criterion: &str| {
        json(&[
            "boundary",
            &fin,
            "--dc",
            "40,100",
            "--friction",
            "--criterion",
            criterion,
            "--json",
        ])
    };
    let (f, p) = (run("floquet"), run("paper"));
    for i in 0..2 {
        let uf = f["boundary"][i]["flutter_velocity_m_s"]
            .as_f64()
            .expect("floquet");
        let up = p["boundary"][i]["flutter_velocity_m_s"]
            .as_f64()
            .expect("paper");
        assert_eq!(f["boundary"][i]["friction"], true);
        assert!(
            (uf - up).abs() < 0.01 * up,
            "row {i}: floquet {uf} vs paper {up}"
        );
    }
    assert_eq!(f["boundary"][0]["departure"], "complex_pair", "{f}");
}

/// `boundary --criterion paper --dc 40` from 500 m/s, with `extra` flags: (no friction,
/// friction) boundaries, m/s.
fn boundary_40(extra: &[&str]) -> (f64, f64) {
    let fin = common::example("clamped_fin.toml");
    let mut args = vec![
        "boundary",
        &fin,
        "--both-friction",
        "--dc",
        "40",
        "--velocity-start",
        "500",
        "--json",
    ];
    args.extend_from_slice(extra);
    let v = json(&args);
    let rows = v["boundary"].as_array().unwrap();
    let at = |friction: bool| {
        rows.iter().find(|r| r["friction"] == friction).unwrap()["flutter_velocity_m_s"]
            .as_f64()
            .unwrap()
    };
    (at(false), at(true))
}

#[test]
fn a_friction_damped_fin_is_stable_to_small_disturbances_and_unstable_to_large_ones() {
    // Issue 15's amplitude dependence (docs/boundaries.md, "Amplitude dependence"), on the
    // shipped fin at DC 40 %, paper criterion. Without friction the boundary does not depend on
    // the initial pitch (a linear structure on a smooth gas spring: the orbit attracts every
    // start inside the guard). With friction it falls with the disturbance, towards the vented
    // fin's boundary (DC 0, 581.5 m/s, docs/boundaries.md): a pitch whose aerodynamic moment
    // breaks the O-ring's hold sets the fin fluttering in the first cycle, before the cylinder
    // has filled. Measured: 540 m/s for 0 and 2°; 851 → 750 (0.5°) → 661 (1°) → 607 (2°) with
    // friction.
    let (free, held) = boundary_40(&[]);
    let (free_2, held_2) = boundary_40(&["--disturbance-deg", "2"]);
    let (_, held_half) = boundary_40(&["--disturbance-deg", "0.5"]);
    assert!((free_2 - free).abs() <= 1.0, "{free} {free_2}");
    assert!(
        held > held_half + 50.0 && held_half > held_2 + 50.0,
        "{held} {held_half} {held_2}"
    );
    assert!(held_2 > 581.5 && held_2 > free, "{held_2}");
}

#[test]
fn a_pitch_disturbance_starts_the_fin_pitched_or_is_refused_with_the_option_named() {
    // The initial pitch is the fin's rigid rotation about the hinge: the history starts there.
    let fin = common::example("clamped_fin.toml");
    let dir = common::scratch("disturbed_step");
    common::succeed(&[
        "simulate",
        &fin,
        "--velocity",
        "500",
        "--dc",
        "40",
        "--disturbance-deg",
        "-1.5",
        "--duration",
        "0.5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let csv = std::fs::read_to_string(dir.join("time_history.csv")).unwrap();
    let first: Vec<f64> = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    assert_eq!(
        (first[0], first[1], first[2]),
        (0.0, -1.5, 0.0),
        "t, pitch, rate: {first:?}"
    );
    for (args, must) in [
        (
            vec![
                "simulate",
                &fin,
                "--velocity",
                "500",
                "--disturbance-deg",
                "25",
            ],
            ["--disturbance-deg 25", "analysis.pitch_limit_deg"],
        ),
        (
            vec![
                "boundary",
                &fin,
                "--criterion",
                "floquet",
                "--disturbance-deg",
                "1",
            ],
            [
                "--disturbance-deg 1 with the Floquet criterion",
                "paper or damping",
            ],
        ),
        (
            vec!["boundary", &fin, "--dc", "0,40", "--disturbance-deg", "1"],
            ["--disturbance-deg 1 at DC 0", "pulsed duty cycles"],
        ),
    ] {
        let e = common::failure(&args);
        for m in must {
            assert!(e.contains(m), "{args:?}: {e}");
        }
    }
}

#[test]
fn with_zero_friction_coefficients_the_floquet_boundary_is_the_frictionless_one() {
    // Issue 15's smooth case: the non-smooth (stick-law) map and monodromy with f1 = f2 = 0 is
    // the frictionless map (a zero capacity: every step on its slip branch with a zero moment),
    // so the Floquet boundary with --friction must equal today's frictionless one. Measured:
    // DC 40 % 540.918 m/s both ways.
    let zero = edited_example(
        "zero_coefficients",
        "friction_dynamic = 0.08",
        "friction_dynamic = 0",
    );
    let zero = edited_example_of_text(&zero, "friction_static = 0.06", "friction_static = 0");
    let run = |friction: &str| {
        json(&[
            "boundary",
            &zero,
            "--dc",
            "40",
            friction,
            "--criterion",
            "floquet",
            "--velocity-start",
            "530",
            "--json",
        ])["boundary"][0]
            .clone()
    };
    let (with, without) = (run("--friction"), run("--no-friction"));
    let u = |r: &serde_json::Value| r["flutter_velocity_m_s"].as_f64().unwrap();
    assert!((u(&with) - u(&without)).abs() < 1e-9, "{with} {without}");
    assert!((u(&without) - 540.92).abs() < 0.05, "{without}");
    assert_eq!(with["departure"], without["departure"]);
}

#[test]
fn the_damping_criterion_on_a_held_fin_sets_its_rest_pitch_aside_as_floquet_does() {
    // Issue 15: where the O-ring holds the fin throughout (DC 100 %: the pressure does not
    // swing), the perturbed run rests at a slightly different pitch for good: a strobed
    // difference with a multiplier 1 − 1e-7 that the criterion read as the boundary (615 m/s
    // before). The second differences of the strobes remove it; the boundary is then the held
    // structure's, the Floquet criterion's (887.75 m/s, its held pitch's multiplier set aside).
    // Measured: damping 887.754 against Floquet 887.754 m/s.
    let fin = common::example("clamped_fin.toml");
    let run = |criterion: &str| {
        json(&[
            "boundary",
            &fin,
            "--dc",
            "100",
            "--friction",
            "--criterion",
            criterion,
            "--velocity-start",
            "860",
            "--json",
        ])["boundary"][0]["flutter_velocity_m_s"]
            .as_f64()
            .unwrap()
    };
    let (damping, floquet) = (run("damping"), run("floquet"));
    assert!(
        (damping - floquet).abs() < 0.1,
        "damping {damping}, Floquet {floquet}"
    );
}
