//! `pneuflutter study`: design variants through the real binary (the paper's Fig 8 at DC 0).

mod common;
use common::*;

/// Fig 8, chordwise tailoring at DC 0: the flutter velocity rises as the rear modulus falls
/// (E1 = 2E0 − E2 keeps the bending frequency within 2 % of 202 Hz), and the untailored
/// variant's row is exactly `boundary --dc 0` (the same search).
#[test]
fn the_tailoring_study_raises_the_dc0_boundary_and_matches_boundary() {
    let v = json(&[
        "study",
        &example("clamped_fin.toml"),
        "--vary",
        "structure.fin.rear_modulus_ratio=1,0.5,0.1",
        "--dc",
        "0",
        "--json",
    ]);
    let rows = v["study"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    let u: Vec<f64> = rows
        .iter()
        .map(|r| r["flutter_velocity_m_s"].as_f64().unwrap())
        .collect();
    assert!(u[0] < u[1] && u[1] < u[2], "{u:?}");
    for (r, e) in rows.iter().zip([1.0, 0.5, 0.1]) {
        assert_eq!(r["variant"]["structure.fin.rear_modulus_ratio"], e);
        let b = r["bending_frequency_hz"].as_f64().unwrap();
        assert!((b - 202.2).abs() < 0.02 * 202.2, "{b}");
    }
    let b = json(&[
        "boundary",
        &example("clamped_fin.toml"),
        "--dc",
        "0",
        "--json",
    ]);
    assert_eq!(
        b["boundary"][0]["flutter_velocity_m_s"].as_f64(),
        Some(u[0])
    );
}

/// Two keys give their product, the first varying slowest, each row with both values.
#[test]
fn two_keys_give_their_product_in_order() {
    let v = json(&[
        "study",
        &example("clamped_fin.toml"),
        "--vary",
        "structure.fin.rear_modulus_ratio=1,0.5",
        "--vary",
        "flight.altitude_m=6000:8000:2000",
        "--dc",
        "0",
        "--json",
    ]);
    let got: Vec<(f64, f64)> = v["study"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["variant"]["structure.fin.rear_modulus_ratio"]
                    .as_f64()
                    .unwrap(),
                r["variant"]["flight.altitude_m"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        got,
        [(1.0, 6000.0), (1.0, 8000.0), (0.5, 6000.0), (0.5, 8000.0)]
    );
}

/// A variant is validated like a model file: the error names the variant and the key; a key
/// under a missing table or a non-numeric key is refused before anything runs.
#[test]
fn variants_are_validated_with_the_key() {
    let e = failure(&[
        "study",
        &example("clamped_fin.toml"),
        "--vary",
        "structure.fin.rear_modulus_ratio=5",
    ]);
    assert!(
        e.contains("variant structure.fin.rear_modulus_ratio=5") && e.contains("0.01 to 1.99"),
        "{e}"
    );
    let e = failure(&[
        "study",
        &example("clamped_fin.toml"),
        "--vary",
        "structure.missile.modes=3",
    ]);
    assert!(e.contains("no `structure.missile`"), "{e}");
    let e = failure(&[
        "study",
        &example("clamped_fin.toml"),
        "--vary",
        "actuator.gas=1",
    ]);
    assert!(e.contains("not a number"), "{e}");
}

/// Fig 9, commanded lift: the tailored fin (E2/E0 = 0.1) flutters 5-15 % faster than the
/// uniform one at DC 20 and 40 % and lifts at least as much at its boundary (the paper: "up to
/// about 10 %" without loss of manoeuvrability); the lift grows with the DC. The lift column is
/// the piston-theory lift of the mean deformation (checked against the flat plate's
/// `4 q A θ / M` in `system::lift_tests`).
#[test]
fn the_lift_study_shows_the_tailored_gain_without_loss_of_lift() {
    let v = json(&[
        "study",
        &example("clamped_fin.toml"),
        "--vary",
        "structure.fin.rear_modulus_ratio=1,0.1",
        "--dc",
        "20,40",
        "--json",
    ]);
    let rows = v["study"].as_array().unwrap();
    let get = |i: usize, k: &str| rows[i][k].as_f64().unwrap();
    for dc in 0..2 {
        let (u1, l1) = (get(dc, "flutter_velocity_m_s"), get(dc, "lift_n"));
        let (u2, l2) = (get(2 + dc, "flutter_velocity_m_s"), get(2 + dc, "lift_n"));
        assert!(u2 > 1.05 * u1 && u2 < 1.15 * u1, "{u1} → {u2} m/s");
        assert!(l1 > 0.0 && l2 >= l1, "lift {l1} → {l2} N");
    }
    assert!(get(1, "lift_n") > get(0, "lift_n"));
}

#[cfg(unix)]
#[test]
fn an_interrupted_study_resumes_to_the_same_rows() {
    // A study interrupted (SIGINT) once rows have streamed to study.partial.csv, then resumed:
    // the rows equal an uninterrupted run's bit for bit (the resumed ones are read back, not
    // recomputed), and the finished study removes the stream.
    let fin = example("clamped_fin.toml");
    let dir = scratch("study_resume");
    let d = dir.to_str().unwrap();
    let args = [
        "study",
        fin.as_str(),
        "--vary",
        "structure.fin.rear_modulus_ratio=1,0.5",
        "--dc",
        "5,10,15,20,25,30,35,40,45,50",
        "--json",
    ];
    let mut with_out = args.to_vec();
    with_out.extend(["--out", d]);
    let partial = dir.join("study.partial.csv");
    let (interrupted, status) = interrupt_once_streamed(&with_out, &partial, 5);
    if interrupted {
        assert!(!status.success(), "interrupted");
        assert!(partial.exists(), "the partial stream stays for --resume");
    }
    let strip = |v: serde_json::Value| {
        let mut v = v;
        v.as_object_mut().unwrap().remove("wall_time_s");
        v
    };
    let mut resume = with_out.clone();
    resume.push("--resume");
    let resumed = strip(json(&resume));
    let fresh = strip(json(&args));
    assert_eq!(resumed, fresh);
    assert!(!partial.exists(), "finished: the partial stream is gone");
    assert!(dir.join("study.csv").exists());
    // A stream of other options is refused, naming the file.
    std::fs::write(
        &partial,
        "# pneuflutter study.partial key=0000000000000000\n",
    )
    .unwrap();
    let err = failure(&resume);
    assert!(
        err.contains("study.partial.csv") && err.contains("other options"),
        "{err}"
    );
}

/// Two keys with --out: the table, the curves and one map per DC.
#[test]
fn two_keys_write_a_map_per_duty_cycle() {
    let dir = scratch("study_map");
    let d = dir.to_str().unwrap();
    succeed(&[
        "study",
        &example("clamped_fin.toml"),
        "--vary",
        "structure.fin.rear_modulus_ratio=1,0.5",
        "--vary",
        "flight.altitude_m=6000,8000",
        "--dc",
        "0",
        "--out",
        d,
    ]);
    for f in [
        "study.csv",
        "study.json",
        "flutter_vs_structure_fin_rear_modulus_ratio.png",
        "flutter_map_dc0.png",
        "flutter_map_dc0.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let svg = std::fs::read_to_string(dir.join("flutter_map_dc0.svg")).unwrap();
    assert!(svg.contains("flight.altitude_m") && svg.contains("flutter_velocity_m_s"));
}
