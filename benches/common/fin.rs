//! The clamped fin (`examples/clamped_fin.toml`) with a given number of retained modes, for the
//! size-scaling benchmarks of issue 18 (`simulation`: per step; `boundary`: Floquet at DC 40 %).

use std::path::Path;

use pneuflutter::model::load;
use pneuflutter::model::spec::StructureSpec;
use pneuflutter::simulate::{SimulationOptions, max_time_step_s, options_for_model};
use pneuflutter::system::AeroelasticSystem;

/// The model sizes benchmarked (modes; twice as many states).
pub const SIZES: [usize; 4] = [5, 10, 20, 40];

/// The clamped fin with `modes` modes and the model's options at the largest Δt that divides the
/// PWM period and keeps within the step limit (0.2 of the highest mode's period): 1e-4, 4e-5,
/// 1.6e-5 and 5e-6 s for 5, 10, 20 and 40 modes (the last on a 24 × 16 mesh).
pub fn fin(modes: usize) -> (AeroelasticSystem, SimulationOptions) {
    let mut model = load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/clamped_fin.toml"
    )))
    .expect("the shipped example is valid");
    match &mut model.structure {
        StructureSpec::Fin(f) => {
            f.modes = modes;
            // The shipped 12 × 8 mesh resolves 20 modes; 40 need a finer one.
            if modes > 20 {
                (f.mesh_span, f.mesh_chord) = (24, 16);
            }
        }
        _ => unreachable!("the clamped fin is a fin"),
    }
    let period = 1.0 / model.actuator.expect("actuator").pwm_frequency_hz;
    let sys = AeroelasticSystem::build(&model, Some(0.0)).expect("modes");
    let limit = max_time_step_s(&sys).map_or(1e-4, |(l, _, _)| l).min(1e-4);
    let dt = period / (period / limit * (1.0 - 1e-12)).ceil();
    let options = SimulationOptions {
        time_step_s: dt,
        ..options_for_model(&model)
    };
    (sys, options)
}

/// The sizes benchmarked with the first-order hold at the shipped Δt = 1e-4 s (beyond the
/// highest mode's step limit from 10 modes on; the 5-mode fin runs the zero-order hold there).
#[allow(dead_code)]
pub const FIRST_ORDER_SIZES: [usize; 3] = [10, 20, 40];

/// [`fin`] at the model's own Δt = 1e-4 s with the default hold: the first-order hold of the
/// pneumatic moment wherever 1e-4 s exceeds the highest mode's step limit (issue 18, "step size
/// from the physics").
#[allow(dead_code)]
pub fn fin_first_order(modes: usize) -> (AeroelasticSystem, SimulationOptions) {
    let (sys, options) = fin(modes);
    let options = SimulationOptions {
        time_step_s: 1e-4,
        ..options
    };
    (sys, options)
}
