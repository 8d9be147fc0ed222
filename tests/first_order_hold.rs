//! The first-order hold of the pneumatic moment (issue 18, "step size from the physics"):
//! error against a fine-Δt reference for 5 and 40 modes, its measured order, and the step
//! limit it allows.

use pneuflutter::simulate::coupled::TangentKernel;
use pneuflutter::simulate::{
    CoupledSimulation, DutyCommand, MomentHold, SimulationError, SimulationOptions,
    SimulationResult, actuator_for, actuator_frequency_hz, first_order_time_step_s,
    max_time_step_s, options_for_model, setup,
};
use pneuflutter::stability::floquet::floquet_report;
use pneuflutter::system::AeroelasticSystem;

#[path = "common/monodromy.rs"]
mod monodromy;
use monodromy::{
    block_scales, central_differences, clamped_fin, multiplier_difference, scaled_difference,
    start_and_scales,
};

/// The clamped fin with `modes` modes (beyond 20 on the 24 × 16 mesh, as in benches/common).
fn fin(modes: usize) -> AeroelasticSystem {
    clamped_fin(modes).0
}

fn run(sys: &AeroelasticSystem, dt: f64, hold: MomentHold, duration: f64) -> SimulationResult {
    let o = SimulationOptions {
        time_step_s: dt,
        duration_s: duration,
        hold,
        ..options_for_model(&sys.model)
    };
    // Straight from the parts: no step limit (the study is what sets it).
    let command = DutyCommand::step(0.4).expect("a duty cycle in -1 to 1");
    let spec = sys.model.actuator.expect("actuator");
    let actuator = actuator_for(&spec, o.pneumatic, &command, o.friction).expect("actuator");
    let ss = sys.time_state_space(500.0).expect("state space");
    let mut r = CoupledSimulation::from_parts(&ss, actuator, o, 500.0, command.step_fraction())
        .expect("set-up")
        .run()
        .expect("simulation runs");
    r.history.modal.truncate(sys.modal().n_modes());
    r
}

/// max |θ_a − θ_b| (deg) on a's grid (b's step divides a's).
fn max_pitch_difference_deg(a: &SimulationResult, b: &SimulationResult) -> f64 {
    let ratio = ((b.history.len() - 1) / (a.history.len() - 1)).max(1);
    assert_eq!((a.history.len() - 1) * ratio, b.history.len() - 1);
    a.history
        .fin_pitch_deg
        .iter()
        .enumerate()
        .map(|(k, &p)| (p - b.history.fin_pitch_deg[k * ratio]).abs())
        .fold(0.0, f64::max)
}

#[test]
#[ignore]
fn explore() {
    for modes in [5, 40] {
        let sys = fin(modes);
        let f: Vec<f64> = sys.modal().modes.iter().map(|m| m.frequency_hz).collect();
        println!("{modes} modes: {f:.1?}");
        println!("mode limit {:?}", max_time_step_s(&sys));
        let ss = sys.time_state_space(500.0).expect("state space");
        println!(
            "actuator {:?} Hz, first-order limit {:?}",
            actuator_frequency_hz(&sys.model.actuator.expect("actuator"), &ss),
            first_order_time_step_s(&sys, &ss)
        );
        let d = 0.2;
        let reference = run(&sys, 1e-4 / 64.0, MomentHold::FirstOrder, d);
        let p2p = reference.summary.pitch_peak_to_peak_deg;
        println!("saw tooth {p2p}");
        for k in [-2i32, -1, 0, 1, 2, 3, 4] {
            let dt = 1e-4 / 2f64.powi(k);
            let r = run(&sys, dt, MomentHold::FirstOrder, d);
            let e = max_pitch_difference_deg(&r, &reference);
            let rz = if max_time_step_s(&sys).is_none_or(|l| dt <= l.0) {
                let z = run(&sys, dt, MomentHold::Zero, d);
                max_pitch_difference_deg(&z, &reference)
            } else {
                f64::NAN
            };
            println!(
                "dt {dt:.3e}: FOH error {e:.3e} deg, ZOH {rz:.3e}, corrector {:.2e}",
                r.diagnostics.max_corrector_change_rad.to_degrees()
            );
        }
    }
}

/// The state after `warm` seconds from rest at 500 m/s, DC 40 % (a mid-run state with the gas
/// working), and a simulator restarted there for one PWM cycle.
fn restarted_one_cycle(
    sys: &AeroelasticSystem,
    dt: f64,
    hold: MomentHold,
    warm: f64,
) -> pneuflutter::simulate::CoupledSimulation {
    let o = SimulationOptions {
        time_step_s: dt,
        duration_s: warm,
        hold,
        ..options_for_model(&sys.model)
    };
    let command = DutyCommand::step(0.4).expect("a duty cycle in -1 to 1");
    let mut sim = setup(sys, 540.0, &command, o).expect("set-up");
    let r = sim.run().expect("runs");
    let period = 1.0 / sys.model.actuator.expect("actuator").pwm_frequency_hz;
    sim.restart_from(r.final_state, r.final_gas, period)
        .expect("restart");
    sim
}

#[test]
fn with_the_first_order_hold_the_tangent_run_is_the_run_and_its_monodromy_the_differences() {
    // Reference: central differences of the one-cycle map `run` (today's monodromy,
    // `stability::floquet::monodromy`), from a state 0.3 s into the run at 540 m/s, DC 40 %,
    // with the first-order hold: the 5-mode fin at Δt = 1e-4 s (dense tangent) and the 40-mode
    // fin at Δt = 1e-4 s, twelve times its highest mode's step limit (the modal-basis tangent,
    // checked against the dense one too). The tangent pass must carry `run`'s state bit for bit,
    // and its Jacobian must be the limit the differences approach.
    //
    // The differences' steps are `h` times the block scales (every displacement the largest
    // displacement's magnitude, every rate the largest rate's): with each component's own
    // magnitude, as `FloquetOptions` does, a coordinate near zero gets a tiny step and its
    // column the map's round-off over it (the multipliers then agreed to 1.9e-7 at best).
    // Measured, 5 modes: the multipliers within 1.0e-9, 4.2e-9, 2.8e-9 of max|μ| at h = 5e-5,
    // 2e-5, 1e-5 (the scaled entries 1.7e-9, 4.9e-10, 4.6e-10); at 1e-4 5.3e-6 (the stencil
    // crosses the map's kinks: the gas sub-step count and the orifice law's branches change with
    // the pitch), at 1e-6 6.1e-8 (round-off over h). So 1e-8 on the plateau. 40 modes: 6.6e-9,
    // 1.8e-8, 1.8e-8 (the 82-state matrix, more round-off in each column): 5e-8. Richardson's
    // extrapolation was tried and does not help: above 5e-5 the error is the kinks', not h².
    for modes in [5, 40] {
        let sys = fin(modes);
        let mut sim = restarted_one_cycle(&sys, 1e-4, MomentHold::FirstOrder, 0.3);
        assert!(sim.stepper().first_order());
        let r = sim.clone().run().expect("runs");
        let tan = sim
            .run_with_tangent()
            .expect("runs")
            .expect("inside the guards");
        // The default kernel: dense at 10 states, the modal basis at 80 (accepted since the
        // first-order hold's exponential is balanced: `T⁻¹ Φ T` off its blocks 8e-15 of its
        // largest, where the unbalanced exponential gave 1.4e-8 and the basis was refused).
        assert_eq!(tan.modal_basis, modes == 40, "{modes} modes");
        if modes == 40 {
            // Reference: the dense tangent `[Φ; c Φ] δx` of the same pass, the same variational
            // equations in the state basis.
            let dense = sim
                .run_with_tangent_using(TangentKernel::Dense)
                .expect("runs")
                .expect("inside the guards");
            assert!(!dense.modal_basis);
            let (a, b) = (&tan.jacobian, &dense.jacobian);
            let (ra, rb) = (
                floquet_report(a.as_ref(), 0.04).expect("eigen"),
                floquet_report(b.as_ref(), 0.04).expect("eigen"),
            );
            let (entries, mu) = (
                scaled_difference(a, b, &start_and_scales(&sim).1),
                multiplier_difference(&ra, &rb),
            );
            println!(
                "40 modes: modal vs dense tangent, scaled entries {entries:.1e} of the largest, \
                 multipliers {mu:.1e} of max|μ|"
            );
            assert!(entries < 1e-9 && mu < 1e-9, "{entries:e} {mu:e}");
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&tan.final_state),
            bits(&r.final_state),
            "{modes} modes"
        );
        assert_eq!(tan.final_gas, r.final_gas, "{modes} modes");

        // The step study of the differences (steps `h` times the block scales): truncation
        // and the map's kinks above 5e-5 (the gas sub-step count and the orifice law's branches
        // change inside the stencil), its round-off over `h` below 1e-5.
        let re = floquet_report(tan.jacobian.as_ref(), 0.04).expect("eigen");
        let scales = block_scales(&sim);
        let study: Vec<(f64, f64, f64)> = [1e-4, 5e-5, 2e-5, 1e-5, 1e-6]
            .into_iter()
            .map(|rel| {
                let fd = central_differences(&sim, &scales, rel);
                let rf = floquet_report(fd.as_ref(), 0.04).expect("eigen");
                let (mu, entries) = (
                    multiplier_difference(&re, &rf),
                    scaled_difference(&tan.jacobian, &fd, &scales),
                );
                println!(
                    "{modes} modes, h = {rel:e}: max|μ| exact {:.12}, differences {:.12}; \
                     multipliers differ by {mu:.1e} of max|μ|, scaled entries by {entries:.1e}",
                    re.largest_modulus, rf.largest_modulus
                );
                (rel, mu, entries)
            })
            .collect();
        let bound = if modes == 5 { 1e-8 } else { 5e-8 };
        for &(rel, mu, entries) in &study[1..4] {
            assert!(
                mu < bound && entries < 5e-9,
                "{modes} modes, h = {rel:e}: {mu:e} {entries:e}"
            );
        }
    }
}

#[test]
fn the_hold_is_chosen_by_the_step_limit_and_the_limits_are_errors_naming_the_mode() {
    // Within the highest mode's limit the default (Auto) is the zero-order hold (today's scheme:
    // the shipped fin at 1e-4 s runs it bit for bit); beyond it the first-order hold, up to the
    // actuator's limit; beyond that, and for the zero-order hold forced beyond the mode limit,
    // clear errors.
    let sys = fin(40);
    let command = DutyCommand::step(0.4).expect("a duty cycle in -1 to 1");
    let sim = |dt: f64, hold: MomentHold| {
        let o = SimulationOptions {
            time_step_s: dt,
            duration_s: 0.01,
            hold,
            ..options_for_model(&sys.model)
        };
        setup(&sys, 500.0, &command, o)
    };
    let zoh = sim(8e-6, MomentHold::Auto).expect("set-up");
    assert!(!zoh.stepper().first_order());
    assert_eq!(zoh.options().hold, MomentHold::Zero);
    let foh = sim(1e-4, MomentHold::Auto).expect("set-up");
    assert!(foh.stepper().first_order());
    assert_eq!(foh.options().hold, MomentHold::FirstOrder);
    let e = sim(1e-4, MomentHold::Zero).expect_err("beyond the mode limit");
    assert!(
        matches!(e, SimulationError::TimeStepTooLarge { mode: 40, .. }),
        "{e}"
    );
    let e = sim(1e-3, MomentHold::Auto).expect_err("beyond the actuator's limit");
    assert!(
        matches!(e, SimulationError::FirstOrderTimeStepTooLarge { .. }),
        "{e}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("first-order hold") && msg.contains("mode 40"),
        "{msg}"
    );
    // The shipped fin at its 1e-4 s: the zero-order hold (today's scheme); forced, the
    // first-order hold runs within the mode limit too.
    let five = fin(5);
    let o = |hold| SimulationOptions {
        duration_s: 0.01,
        hold,
        ..options_for_model(&five.model)
    };
    let auto = setup(&five, 500.0, &command, o(MomentHold::Auto)).expect("set-up");
    assert_eq!(auto.options().hold, MomentHold::Zero);
    let forced = setup(&five, 500.0, &command, o(MomentHold::FirstOrder)).expect("set-up");
    assert!(forced.stepper().first_order());
}

#[test]
fn the_first_order_hold_converges_at_second_order_with_an_error_independent_of_the_modes() {
    // Reference: a fine-Δt run of the same scheme (Δt = 1e-4/32 s; its own error is ~1e-3 of
    // the coarsest's by the measured order), 500 m/s, DC 40 %, 0.2 s from rest — the Δt study
    // of tests/simulate.rs, now for 5 and 40 modes. Measured (docs/theory.md §12): 1.32e-3°,
    // 3.28e-4°, 8.16e-5° at 2e-4, 1e-4, 5e-5 s for 5 modes and 1.35e-3°, 3.32e-4°, 8.23e-5° for
    // 40 (against the reference at 1e-4/64 s); the zero-order hold of the 5-mode fin at 1e-4 s:
    // 4.48e-4°.
    let d = 0.2;
    let mut at_1e4 = Vec::new();
    for modes in [5, 40] {
        let sys = fin(modes);
        let reference = run(&sys, 1e-4 / 32.0, MomentHold::FirstOrder, d);
        let p2p = reference.summary.pitch_peak_to_peak_deg;
        let e: Vec<f64> = [2e-4, 1e-4, 5e-5]
            .iter()
            .map(|&dt| {
                max_pitch_difference_deg(&run(&sys, dt, MomentHold::FirstOrder, d), &reference)
            })
            .collect();
        let shown: Vec<String> = e.iter().map(|v| format!("{v:.3e}")).collect();
        println!("{modes} modes: errors {shown:?} deg (saw tooth {p2p:.3}°)");
        for w in e.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(order > 1.8 && order < 2.3, "{modes} modes: order {order}");
        }
        assert!(e[1] < 1.5e-4 * p2p, "{modes} modes: {:e}", e[1]);
        if modes == 5 {
            let zoh = max_pitch_difference_deg(&run(&sys, 1e-4, MomentHold::Zero, d), &reference);
            println!("5 modes, zero-order hold at 1e-4 s: {zoh:.3e} deg");
            assert!(e[1] < zoh, "first-order {:e} vs zero-order {zoh:e}", e[1]);
        }
        at_1e4.push(e[1]);
    }
    // The retained modes above the response band do not change the error.
    let ratio = at_1e4[1] / at_1e4[0];
    assert!(
        (ratio - 1.0).abs() < 0.05,
        "40 vs 5 modes at 1e-4 s: {ratio}"
    );
}
