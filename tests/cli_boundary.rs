//! `boundary` and `equivalent` through the real binary on the shipped clamped fin.

mod common;

use common::{bin, edited_example, example, failure, json, scratch};

#[test]
fn paper_criterion_puts_the_dc_40_boundary_between_540_and_545_m_s() {
    // Paper Figs 3-4 / issue 4: at DC 40 % beating at 540 m/s, diverging at 545 m/s.
    let fin = example("clamped_fin.toml");
    let out = scratch("boundary_dc40");
    let v = json(&[
        "boundary",
        &fin,
        "--dc",
        "40",
        "--velocity-start",
        "520",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    let b = &v["boundary"][0];
    let u = b["flutter_velocity_m_s"].as_f64().expect("a boundary");
    assert!((540.0..=545.0).contains(&u), "{v}");
    assert_eq!(b["response_at_boundary"], "beating", "{v}");
    let f = b["frequency_hz"].as_f64().expect("a frequency");
    assert!(f > 100.0 && f < 202.0, "between pitch and bending: {f}");
    let csv = std::fs::read_to_string(out.join("boundary.csv")).expect("boundary.csv");
    assert!(csv.starts_with("dc_percent,friction,flutter_velocity_m_s,frequency_hz"));
    assert!(
        !out.join("boundary.partial.csv").exists(),
        "the partial stream is removed"
    );
    assert!(out.join("runs.csv").exists() && out.join("flutter_vs_dc.png").exists());
}

#[test]
fn damping_criterion_brackets_the_dc_40_boundary_to_a_tenth_of_a_m_s() {
    // The perturbation-difference criterion bisects σ = 0; it must agree with the paper's
    // criterion (beating at 540, diverging by 545) and resolve the crossing to < 0.1 m/s.
    let fin = example("clamped_fin.toml");
    let v = json(&[
        "boundary",
        &fin,
        "--dc",
        "40",
        "--criterion",
        "damping",
        "--velocity-start",
        "530",
        "--json",
    ]);
    let b = &v["boundary"][0];
    let u = b["flutter_velocity_m_s"].as_f64().expect("a boundary");
    assert!((539.0..=545.0).contains(&u), "{v}");
    let stable = b["last_stable_m_s"].as_f64().expect("bracket");
    assert!(u - stable < 0.05 && u > stable, "{v}");
    let f = b["frequency_hz"].as_f64().expect("a frequency");
    assert!(f > 100.0 && f < 202.0, "{f}");
}

#[test]
fn floquet_and_damping_criteria_agree_at_dc_40() {
    // Two independent routes to the same multiplier: Newton shooting + finite-difference
    // monodromy of the exact one-cycle map, and the matrix pencil of a strobed perturbation
    // difference. Their boundaries must agree to a few bisection tolerances, the flutter must
    // leave the unit circle as a complex pair (flutter riding on the saw tooth), and friction
    // (a non-smooth map) is refused with a reason.
    let fin = example("clamped_fin.toml");
    let run = |criterion: &str| {
        json(&[
            "boundary",
            &fin,
            "--dc",
            "40",
            "--criterion",
            criterion,
            "--velocity-start",
            "535",
            "--json",
        ])
    };
    let f = run("floquet");
    let d = run("damping");
    let uf = f["boundary"][0]["flutter_velocity_m_s"]
        .as_f64()
        .expect("floquet");
    let ud = d["boundary"][0]["flutter_velocity_m_s"]
        .as_f64()
        .expect("damping");
    assert!((uf - ud).abs() < 0.2, "floquet {uf} vs damping {ud}");
    assert_eq!(f["boundary"][0]["departure"], "complex_pair", "{f}");
    // With friction the Floquet criterion needs the stick law's tangent (issue 15); the other
    // laws are refused per row with the reason.
    let sign = edited_example(
        "floquet_sign_law",
        "oring_assembly_pressure_pa = 7.0e5",
        "oring_assembly_pressure_pa = 7.0e5\nfriction_law = \"sign\"",
    );
    let out = bin()
        .args([
            "boundary",
            &sign,
            "--dc",
            "40",
            "--criterion",
            "floquet",
            "--friction",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let e = v["boundary"][0]["error"].as_str().expect("an error");
    assert!(e.contains("stick law"), "{e}");
}

#[test]
fn max_p_over_v_equivalent_spring_is_conservative() {
    // Paper Fig 6: the equivalent system with the max-P/V spring flutters at or below the
    // nonlinear boundary (up to DC 55 %); the paper-criterion resolution is 1 m/s.
    let fin = example("clamped_fin.toml");
    let v = json(&[
        "equivalent",
        &fin,
        "--dc",
        "20,40",
        "--with-nonlinear",
        "--velocity-start",
        "520",
        "--json",
    ]);
    for (i, dc) in [20.0, 40.0].iter().enumerate() {
        let nl = v["nonlinear"][i]["flutter_velocity_m_s"]
            .as_f64()
            .expect("nonlinear");
        let eq = v["boundary"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["dc_percent"].as_f64() == Some(*dc) && p["spring"] == "max")
            .expect("max spring");
        let u = eq["flutter_velocity_m_s"].as_f64().expect("linear flutter");
        assert!(u <= nl + 1.0, "DC {dc}: equivalent {u} vs nonlinear {nl}");
        let k = eq["stiffness_nm_per_rad"].as_f64().unwrap();
        assert!(k > 0.0 && k.is_finite());
    }
}

#[test]
fn bad_boundary_inputs_are_named() {
    let fin = example("clamped_fin.toml");
    assert!(failure(&["boundary", &fin, "--dc", "120"]).contains("0-100"));
    assert!(failure(&["boundary", &fin, "--duration", "0.1"]).contains("8 PWM periods"));
    assert!(failure(&["equivalent", &fin, "--dc", "-150"]).contains("0-100"));
}
