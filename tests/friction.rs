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
    // Known answers by Eq 16, capacity d Σ (f₁ P_s + f₂ Pᵢ) Ā: P_s equal to the supply pressure
    // is the default, to the bit; P_s = 0 is the same run as f₁ = 0, to the bit. Measured on the
    // shipped fin at 500 m/s: with P_s = 0 the friction saw tooth is 78 % (DC 20) and 32 %
    // (DC 40) of the frictionless one, against 0.01 % with the default.
    let fin = common::example("clamped_fin.toml");
    let anchor = "friction_dynamic = 0.08";
    let same = edited_example(
        "oring_supply",
        anchor,
        "friction_dynamic = 0.08\noring_assembly_pressure_pa = 5.8767e6",
    );
    let zero = edited_example(
        "oring_zero",
        anchor,
        "friction_dynamic = 0.08\noring_assembly_pressure_pa = 0",
    );
    let no_f1 = edited_example(
        "oring_no_f1",
        "friction_static = 0.06",
        "friction_static = 0",
    );
    for dc in ["20", "40"] {
        assert_eq!(simulate(&same, dc), simulate(&fin, dc), "DC {dc}");
        let (z, f) = (simulate(&zero, dc), simulate(&no_f1, dc));
        assert_eq!(z, f, "DC {dc}");
        let p2p = z["pitch_peak_to_peak_deg"].as_f64().unwrap();
        let locked = simulate(&fin, dc)["pitch_peak_to_peak_deg"]
            .as_f64()
            .unwrap();
        assert!(p2p > 100.0 * locked, "DC {dc}: {p2p} vs {locked}");
    }
}
