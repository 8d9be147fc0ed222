//! The entry point of the fuzz target (`fuzz/`, `cargo fuzz run model`) and of its stable
//! harness (`tests/fuzz_model.rs`): arbitrary bytes through the model reader and validation, or
//! through the q-table reader. Whatever the input, it must not panic, and what it returns obeys
//! the contract checked here by assertions (a failed assertion is a finding):
//!
//! * a refused input gives one error naming the file, on one line;
//! * an accepted model is within every limit of [`crate::limits`] (sizes, time steps, Mach)
//!   and its actuator values are finite.

use std::path::Path;

use super::spec::{Model, StructureSpec};
use crate::limits::*;
use crate::structure::body::BodySections;

/// The name the fuzzed text is given in messages.
pub const FUZZ_FILE: &str = "fuzz.toml";

/// What the input was read as, and whether it was accepted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Not UTF-8: refused before parsing.
    NotText,
    ModelAccepted,
    ModelRefused,
    TableAccepted,
    TableRefused,
}

/// Feed `data` to the readers: the first byte selects the model reader (even) or the q-table
/// reader (odd), the rest is the text. Panics (a finding) if the contract is broken.
pub fn fuzz_input(data: &[u8]) -> Outcome {
    let Some((&selector, rest)) = data.split_first() else {
        return Outcome::NotText;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return Outcome::NotText;
    };
    if selector % 2 == 0 {
        match super::parse(text, Path::new(FUZZ_FILE)) {
            Ok(model) => {
                check_accepted(&model);
                Outcome::ModelAccepted
            }
            Err(e) => {
                check_message(&e.to_string(), FUZZ_FILE);
                Outcome::ModelRefused
            }
        }
    } else {
        match crate::aero::unsteady::mach_tables::MachTables::parse(text, "fuzz.qtab") {
            Ok(t) => {
                assert!(t.n_modes() >= 1 && t.n_modes() <= MAX_MODES);
                assert!(t.machs().iter().all(|m| (0.0..=MAX_MACH).contains(m)));
                assert!(t.tables().len() <= MAX_TABLE_MACHS);
                Outcome::TableAccepted
            }
            Err(e) => {
                check_message(&e.to_string(), "fuzz.qtab");
                Outcome::TableRefused
            }
        }
    }
}

fn check_message(message: &str, file: &str) {
    assert!(
        message.starts_with(file),
        "the error names the file: {message}"
    );
    assert!(!message.contains('\n'), "the error is one line: {message}");
    assert!(message.len() < 2000, "the error is short: {message}");
}

/// An accepted model is within the limits.
fn check_accepted(m: &Model) {
    let within = |n: usize, max: usize| assert!(n <= max, "{n} > {max}");
    match &m.structure {
        StructureSpec::Fin(f) => {
            within(f.modes, MAX_MODES);
            within(f.mesh_span * f.mesh_chord, MAX_MESH_ELEMENTS);
            assert!(f.pitch_stiffness_nm_per_rad <= MAX_PITCH_STIFFNESS);
        }
        StructureSpec::Plate(p) => {
            within(p.modes, MAX_MODES);
            within(p.mesh_x * p.mesh_y, MAX_MESH_ELEMENTS);
        }
        StructureSpec::Modal(s) => within(s.mode_names.len(), MAX_MODES),
        StructureSpec::TypicalSection(_) => {}
        StructureSpec::Nastran(n) => {
            within(n.fin.n_modes, MAX_MODES);
            within(n.fin.quads.len(), MAX_MESH_ELEMENTS);
            within(n.fin.grids.len(), crate::model::nastran::MAX_DECK_GRIDS);
        }
        StructureSpec::Missile(s) => {
            within(s.modes, MAX_MODES);
            let fins = s.movable_fin.fin.mesh_span * s.movable_fin.fin.mesh_chord
                + s.fixed_fin
                    .as_ref()
                    .map_or(0, |f| f.fin.mesh_span * f.fin.mesh_chord);
            within(fins, MAX_MESH_ELEMENTS);
            let elements = match &s.body.sections {
                BodySections::Stations { n_elements, .. } => *n_elements,
                BodySections::Elements(e) => e.bending_stiffness_n_m2.len(),
            };
            within(elements, crate::limits::MAX_BODY_ELEMENTS);
            for x in s.body.nodes(&[]) {
                assert!((0.0..=s.body.length_m * (1.0 + 1e-6)).contains(&x), "{x}");
            }
        }
    }
    within(m.aero.panels_span * m.aero.panels_chord, MAX_PANELS);
    let a = &m.analysis;
    within(a.velocity_points, MAX_VELOCITY_POINTS);
    assert!((a.duration_s / a.time_step_s).round() <= MAX_TIME_STEPS);
    let sound = m.flight.atmosphere.speed_of_sound_m_s;
    assert!(a.velocity_max_m_s <= MAX_MACH * sound);
    assert!(a.velocity_min_m_s > 0.0 && a.velocity_min_m_s < a.velocity_max_m_s);
    if let Some(act) = &m.actuator {
        for v in [
            act.supply_pressure_pa,
            act.atmospheric_pressure_pa,
            act.gas_temperature_k,
            act.piston_area_m2,
            act.arm_m,
            act.cylinder_volume_m3,
            act.fill_orifice_area_m2,
            act.vent_orifice_area_m2,
            act.pwm_frequency_hz,
        ] {
            assert!(v.is_finite() && v > 0.0, "actuator value {v}");
        }
        // The largest hinge moment the actuator can give is finite.
        assert!((act.supply_pressure_pa * act.piston_area_m2 * act.arm_m).is_finite());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_examples_are_accepted_and_garbage_refused_cleanly() {
        let fin = include_str!("../../examples/clamped_fin.toml");
        let mut data = vec![0u8];
        data.extend_from_slice(fin.as_bytes());
        assert_eq!(fuzz_input(&data), Outcome::ModelAccepted);
        // The missile with its body from a deck (the path relative to the crate root, where
        // the tests run).
        let missile = include_str!("../../examples/full_missile_deck.toml").replace(
            "\"full_missile_body.bdf\"",
            "\"examples/full_missile_body.bdf\"",
        );
        let mut data = vec![0u8];
        data.extend_from_slice(missile.as_bytes());
        assert_eq!(fuzz_input(&data), Outcome::ModelAccepted);
        let table = include_str!("../../examples/modal_section.qtab");
        let mut data = vec![1u8];
        data.extend_from_slice(table.as_bytes());
        assert_eq!(fuzz_input(&data), Outcome::TableAccepted);
        assert_eq!(fuzz_input(b"\x00[model"), Outcome::ModelRefused);
        assert_eq!(fuzz_input(b"\x01k 0"), Outcome::TableRefused);
        assert_eq!(fuzz_input(b"\x00\xff\xfe"), Outcome::NotText);
        assert_eq!(fuzz_input(b""), Outcome::NotText);
    }
}
