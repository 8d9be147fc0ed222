//! With the first-order hold of the pneumatic moment the run and the tangent run allocate
//! nothing per step: a counting global allocator (this test binary's own) sees the same number
//! of allocations for one PWM cycle and for three (as tests/tangent_alloc.rs for the zero-order
//! hold).

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use pneuflutter::model::load;
use pneuflutter::simulate::coupled::TangentKernel;
use pneuflutter::simulate::{DutyCommand, MomentHold, SimulationOptions, options_for_model, setup};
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

#[test]
fn with_the_first_order_hold_the_run_and_the_tangent_run_allocate_nothing_per_step() {
    let model = load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/clamped_fin.toml"
    )))
    .expect("the shipped example is valid");
    let sys = AeroelasticSystem::build(&model, Some(0.0)).expect("modes");
    let options = SimulationOptions {
        duration_s: 0.3,
        // A Δt that does not divide the switch instants: every cycle has cut pieces.
        time_step_s: 0.7e-4,
        hold: MomentHold::FirstOrder,
        ..options_for_model(&model)
    };
    let mut sim = setup(
        &sys,
        540.0,
        &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
        options,
    )
    .expect("set-up");
    let warm = sim.run().expect("runs");
    assert!(sim.stepper().first_order());
    // The plain run: its history and classification allocate per run (sized from the
    // duration; the classifier's envelope by the number of cycles: one allocation more was
    // seen for three cycles than for one), never per step — 800 more steps must not add
    // allocations of their own.
    let plain = |cycles: f64| {
        let mut s = sim.clone();
        s.restart_from(warm.final_state.clone(), warm.final_gas, cycles * 0.04)
            .expect("ok");
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let r = s.run().expect("runs");
        let n = ALLOCATIONS.load(Ordering::Relaxed) - before;
        drop(r);
        n
    };
    let (a, b) = (plain(1.0).min(plain(1.0)), plain(3.0).min(plain(3.0)));
    assert!(
        b <= a + 4,
        "run: allocations: {a} for one cycle, {b} for three"
    );
    // The dense tangent (the default at this size) and the modal one (its basis and the blocks
    // of the cached piece lengths built before the marching).
    for kernel in [TangentKernel::Auto, TangentKernel::Modal] {
        let count = |cycles: f64| {
            let mut s = sim.clone();
            s.restart_from(warm.final_state.clone(), warm.final_gas, cycles * 0.04)
                .expect("ok");
            let before = ALLOCATIONS.load(Ordering::Relaxed);
            let t = s
                .run_with_tangent_using(kernel)
                .expect("runs")
                .expect("inside the guards");
            let n = ALLOCATIONS.load(Ordering::Relaxed) - before;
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
