//! With the first-order hold of the pneumatic moment the run and the tangent run allocate
//! nothing per step: a counting global allocator (this test binary's own) sees the same number
//! of allocations for one PWM cycle and for three (as tests/tangent_alloc.rs for the zero-order
//! hold).

#[path = "common/counting_alloc.rs"]
mod counting_alloc;

use counting_alloc::allocations;
use pneuflutter::simulate::{MomentHold, SimulationOptions};

#[test]
fn with_the_first_order_hold_the_run_and_the_tangent_run_allocate_nothing_per_step() {
    let (sim, warm) = counting_alloc::warmed_clamped_fin(|o| SimulationOptions {
        // A Δt that does not divide the switch instants: every cycle has cut pieces.
        time_step_s: 0.7e-4,
        hold: MomentHold::FirstOrder,
        ..o
    });
    assert!(sim.stepper().first_order());
    // The plain run: its history and classification allocate per run (sized from the
    // duration; the classifier's envelope by the number of cycles: one allocation more was
    // seen for three cycles than for one), never per step — 800 more steps must not add
    // allocations of their own.
    let plain = |cycles: f64| {
        let mut s = sim.clone();
        s.restart_from(warm.final_state.clone(), warm.final_gas, cycles * 0.04)
            .expect("ok");
        let before = allocations();
        let r = s.run().expect("runs");
        let n = allocations() - before;
        drop(r);
        n
    };
    let (a, b) = (plain(1.0).min(plain(1.0)), plain(3.0).min(plain(3.0)));
    assert!(
        b <= a + 4,
        "run: allocations: {a} for one cycle, {b} for three"
    );
    counting_alloc::assert_tangent_runs_allocate_nothing_per_step(&sim, &warm);
}
