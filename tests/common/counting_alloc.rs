//! A counting global allocator for the allocation tests (tests/tangent_alloc.rs,
//! tests/first_order_alloc.rs): the including test binary's allocator, and the check that a
//! tangent run allocates as much for three PWM cycles as for one (nothing per step). Included
//! by `#[path]`: a `#[global_allocator]` must not reach the other test binaries through
//! `common/mod.rs`.

#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use pneuflutter::model::load;
use pneuflutter::simulate::coupled::TangentKernel;
use pneuflutter::simulate::{
    CoupledSimulation, DutyCommand, SimulationOptions, SimulationResult, options_for_model, setup,
};
use pneuflutter::system::AeroelasticSystem;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator, counting the calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The allocations made so far by this test binary.
pub fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::Relaxed)
}

/// The shipped clamped fin after a 0.3 s run at 540 m/s, DC 40 %, with `options` (the model's
/// but for what `edit` sets), and that run's result.
pub fn warmed_clamped_fin(
    edit: impl FnOnce(SimulationOptions) -> SimulationOptions,
) -> (CoupledSimulation, SimulationResult) {
    let model = load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/clamped_fin.toml"
    )))
    .expect("the shipped example is valid");
    let sys = AeroelasticSystem::build(&model, Some(0.0)).expect("modes");
    let options = edit(SimulationOptions {
        duration_s: 0.3,
        ..options_for_model(&model)
    });
    let mut sim = setup(
        &sys,
        540.0,
        &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
        options,
    )
    .expect("set-up");
    let warm = sim.run().expect("runs");
    (sim, warm)
}

/// Asserts that the tangent run from `warm`'s end allocates as much over three PWM cycles as
/// over one, with the dense tangent (the default at the clamped fin's size) and the modal one
/// (its basis and the blocks of the cached piece lengths built before the marching).
pub fn assert_tangent_runs_allocate_nothing_per_step(
    sim: &CoupledSimulation,
    warm: &SimulationResult,
) {
    for kernel in [TangentKernel::Auto, TangentKernel::Modal] {
        let count = |cycles: f64| {
            let mut s = sim.clone();
            s.restart_from(warm.final_state.clone(), warm.final_gas, cycles * 0.04)
                .expect("ok");
            let before = allocations();
            let t = s
                .run_with_tangent_using(kernel)
                .expect("runs")
                .expect("inside the guards");
            let n = allocations() - before;
            assert_eq!(t.modal_basis, kernel == TangentKernel::Modal);
            drop(t);
            n
        };
        // Twice each: the first tangent run of a clone may discretize the cycle's cut pieces.
        let (one, three) = (count(1.0), count(3.0));
        let (one, three) = (one.min(count(1.0)), three.min(count(3.0)));
        assert_eq!(
            one, three,
            "{kernel:?}: allocations: {one} for one cycle, {three} for three"
        );
    }
}
