//! The tangent run allocates nothing per step: a counting global allocator (this test binary's
//! own, tests/common/counting_alloc.rs) sees the same number of allocations for one PWM cycle
//! and for three (the buffers are set up once per run, the sub-step discretizations cached by
//! the first run).

#[path = "common/counting_alloc.rs"]
mod counting_alloc;

use pneuflutter::simulate::SimulationOptions;

#[test]
fn the_tangent_run_allocates_nothing_per_step() {
    let (sim, warm) = counting_alloc::warmed_clamped_fin(|o| SimulationOptions {
        // A Δt that does not divide the switch instants: every cycle has cut pieces.
        time_step_s: 0.7e-4,
        ..o
    });
    counting_alloc::assert_tangent_runs_allocate_nothing_per_step(&sim, &warm);
}
