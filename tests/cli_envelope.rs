//! `pneuflutter envelope`: the keep-out map over altitude × DC through the real binary.

mod common;
use common::*;

/// Over 4, 8 and 12 km at DC 20 and 40 %: the boundary rises with altitude (piston theory's
/// aerodynamic stiffness scales with ρ U a, so the flutter velocity roughly as 1/ρ: 0.82, 0.53,
/// 0.31 kg/m³ give ≈ 1.6× and 1.7× per step), the 8 km row is exactly `boundary`'s, and the
/// equivalent spring's linear flutter lies within 3 % of each nonlinear boundary.
#[test]
fn the_envelope_rises_with_altitude_and_matches_boundary() {
    let dir = scratch("envelope");
    let v = json(&[
        "envelope",
        &example("clamped_fin.toml"),
        "--altitudes",
        "4000,8000,12000",
        "--dc",
        "20,40",
        "--velocity-start",
        "330",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let rows = v["envelope"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    let u = |i: usize| rows[i]["flutter_velocity_m_s"].as_f64().unwrap();
    for dc in 0..2 {
        let (a, b, c) = (u(dc), u(2 + dc), u(4 + dc));
        assert!(b > 1.4 * a && c > 1.4 * b, "{a} {b} {c}");
    }
    for r in rows {
        let (un, ue) = (
            r["flutter_velocity_m_s"].as_f64().unwrap(),
            r["equivalent_flutter_velocity_m_s"].as_f64().unwrap(),
        );
        assert!((un - ue).abs() < 0.03 * un, "{un} vs {ue}");
        let m = r["flutter_mach"].as_f64().unwrap();
        assert!((m - un / r["speed_of_sound_m_s"].as_f64().unwrap()).abs() < 1e-12);
    }
    let b = json(&[
        "boundary",
        &example("clamped_fin.toml"),
        "--dc",
        "20",
        "--criterion",
        "floquet",
        "--velocity-start",
        "330",
        "--json",
    ]);
    assert_eq!(
        b["boundary"][0]["flutter_velocity_m_s"].as_f64(),
        Some(u(2))
    );
    for f in [
        "envelope.csv",
        "envelope.json",
        "envelope.png",
        "envelope.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f}");
    }
}

/// A bad altitude is refused with the key, through the model's own validation.
#[test]
fn altitudes_are_validated() {
    let e = failure(&[
        "envelope",
        &example("clamped_fin.toml"),
        "--altitudes",
        "1e7",
    ]);
    assert!(e.contains("flight.altitude_m"), "{e}");
    let e = failure(&[
        "envelope",
        &example("clamped_fin.toml"),
        "--altitudes",
        "8000,8000",
    ]);
    assert!(e.contains("distinct"), "{e}");
}
