//! Continuation in the Floquet boundary search (`FloquetOptions::continuation`, issue 18): each
//! velocity's Newton shooting starts from the nearest analysed velocity's orbit instead of a
//! warm-up run from rest. Reference: the search without it (the default) at DC 40 % of the
//! clamped fin, where the run from rest and the orbit agree: the same boundary to the search's
//! 0.05 m/s, the same departure, the same multipliers at the velocities both analysed.

use std::path::Path;

use pneuflutter::boundary::floquet::{FloquetOptions, FloquetProtocol, floquet_boundary};
use pneuflutter::model::load;
use pneuflutter::simulate::options_for_model;
use pneuflutter::system::AeroelasticSystem;

#[test]
fn continuation_finds_the_same_boundary_at_dc_40() {
    let model = load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/clamped_fin.toml"
    )))
    .expect("the shipped example is valid");
    let sys = AeroelasticSystem::build(&model, Some(0.0)).expect("modes");
    let protocol = |continuation| FloquetProtocol {
        velocity_start_m_s: 535.0,
        velocity_max_m_s: model.analysis.velocity_max_m_s,
        coarse_step_m_s: 5.0,
        tolerance_m_s: 0.05,
        simulation: options_for_model(&model),
        floquet: FloquetOptions {
            continuation,
            ..FloquetOptions::default()
        },
    };
    let plain = floquet_boundary(&sys, 0.4, &protocol(false)).expect("boundary");
    let cont = floquet_boundary(&sys, 0.4, &protocol(true)).expect("boundary");
    let (a, b) = (
        plain.flutter_velocity_m_s.expect("a boundary"),
        cont.flutter_velocity_m_s.expect("a boundary"),
    );
    println!("DC 40 %: {a} m/s without continuation, {b} m/s with it");
    assert!((a - b).abs() <= 0.05, "{a} vs {b}");
    assert_eq!(plain.departure, cont.departure);
    // The points after the first start from a neighbour: the multipliers of the same orbits.
    for (p, c) in plain.evaluations.iter().zip(&cont.evaluations) {
        if p.velocity_m_s == c.velocity_m_s {
            assert!(
                (p.largest_modulus - c.largest_modulus).abs() < 1e-6,
                "{} m/s: {} vs {}",
                p.velocity_m_s,
                p.largest_modulus,
                c.largest_modulus
            );
        }
    }
}
