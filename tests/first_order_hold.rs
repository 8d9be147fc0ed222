//! The first-order hold of the pneumatic moment (issue 18, "step size from the physics"):
//! error against a fine-Δt reference for 5 and 40 modes, its measured order, and the step
//! limit it allows.

use std::path::Path;

use pneuflutter::model::load;
use pneuflutter::model::spec::StructureSpec;
use pneuflutter::simulate::{
    CoupledSimulation, DutyCommand, MomentHold, SimulationError, SimulationOptions,
    SimulationResult, actuator_for, actuator_frequency_hz, first_order_time_step_s,
    max_time_step_s, options_for_model, setup,
};
use pneuflutter::stability::floquet::{floquet_report, monodromy};
use pneuflutter::system::AeroelasticSystem;

/// The clamped fin with `modes` modes (beyond 20 on the 24 × 16 mesh, as in benches/common).
fn fin(modes: usize) -> AeroelasticSystem {
    let mut model = load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/clamped_fin.toml"
    )))
    .expect("the shipped example is valid");
    match &mut model.structure {
        StructureSpec::Fin(f) => {
            f.modes = modes;
            if modes > 20 {
                (f.mesh_span, f.mesh_chord) = (24, 16);
            }
        }
        _ => unreachable!("the clamped fin is a fin"),
    }
    AeroelasticSystem::build(&model, Some(0.0)).expect("modes")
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
    // `stability::floquet::monodromy`, relative steps 1e-5 and 1e-6 of the state magnitudes),
    // from a state 0.3 s into the run at 540 m/s, DC 40 %, with the first-order hold: the
    // 5-mode fin at Δt = 1e-4 s (dense tangent) and the 40-mode fin at Δt = 1e-4 s, twelve times
    // its highest mode's step limit (the modal-basis tangent). The tangent pass must carry
    // `run`'s state bit for bit, and its Jacobian must be the limit the differences approach:
    // the multipliers to the differences' own accuracy (tests/monodromy.rs: 6e-8 - 1.4e-7 of
    // max|μ| with the zero-order hold).
    for modes in [5, 40] {
        let sys = fin(modes);
        let mut sim = restarted_one_cycle(&sys, 1e-4, MomentHold::FirstOrder, 0.3);
        assert!(sim.stepper().first_order());
        let r = sim.clone().run().expect("runs");
        let tan = sim
            .run_with_tangent()
            .expect("runs")
            .expect("inside the guards");
        // At 40 modes and Δt = 1e-4 s the modal basis is refused (the off-block round-off of
        // `T⁻¹ Φ T` exceeds its tolerance at this ‖A Δt‖): the tangent runs dense.
        println!("{modes} modes: modal basis {}", tan.modal_basis);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&tan.final_state),
            bits(&r.final_state),
            "{modes} modes"
        );
        assert_eq!(tan.final_gas, r.final_gas, "{modes} modes");

        let start = sim.options().initial_state.clone().expect("restarted");
        let gas0 = sim.options().initial_gas.expect("restarted");
        let n2 = start.len();
        let m = n2 + 2;
        let period = sim.options().duration_s;
        let mut z = start.clone();
        z.extend_from_slice(&gas0.gas_mass_kg);
        let scales: Vec<f64> = z.iter().map(|v| v.abs().max(1e-12)).collect();
        let mut map_sim = sim.clone();
        let mut map = |x: &[f64], out: &mut [f64]| -> Result<(), String> {
            let mut g = gas0;
            g.gas_mass_kg = [x[n2], x[n2 + 1]];
            map_sim
                .restart_from(x[..n2].to_vec(), g, period)
                .map_err(|e| e.to_string())?;
            let r = map_sim.run().map_err(|e| e.to_string())?;
            out[..n2].copy_from_slice(&r.final_state);
            out[n2..].copy_from_slice(&r.final_gas.gas_mass_kg);
            Ok(())
        };
        let exact = &tan.jacobian;
        let re = floquet_report(exact.as_ref(), period).expect("eigen");
        let mut best = (f64::INFINITY, f64::INFINITY);
        for rel in [1e-5, 1e-6] {
            let fd = monodromy(&mut map, &z, &scales, rel).expect("monodromy");
            let rf = floquet_report(fd.as_ref(), period).expect("eigen");
            let top = rf.largest_modulus;
            let mu = re
                .multipliers
                .iter()
                .zip(&rf.multipliers)
                .take(6)
                .map(|(a, b)| (a.re - b.re).hypot(a.im - b.im) / top)
                .fold(0.0, f64::max);
            let (mut entry, mut norm) = (0.0f64, 0.0f64);
            for i in 0..m {
                for j in 0..m {
                    let s = scales[j] / scales[i];
                    entry = entry.max(((exact[(i, j)] - fd[(i, j)]) * s).abs());
                    norm = norm.max((fd[(i, j)] * s).abs());
                }
            }
            println!(
                "{modes} modes, h = {rel:e}: max|μ| exact {:.12}, differences {top:.12}; \
                 multipliers differ by {mu:.1e} of max|μ|, scaled entries by {:.1e}",
                re.largest_modulus,
                entry / norm
            );
            best = (best.0.min(mu), best.1.min(entry / norm));
        }
        assert!(best.0 < 3e-7, "{modes} modes: multipliers {best:?}");
        assert!(best.1 < 5e-8, "{modes} modes: entries {best:?}");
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
