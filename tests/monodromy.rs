//! The exact monodromy of issue 18: the tangent (variational) equations integrated with the
//! state over one PWM cycle, checked against independent references — the finite differences
//! of the gas step and of the whole one-cycle map, and the primal runs themselves.

use pneuflutter::boundary::floquet::{FloquetOptions, MonodromyMethod, floquet_at};
use pneuflutter::pneumatic::Motion;
use pneuflutter::simulate::{DutyCommand, SimulationOptions, actuator_for, setup};
use pneuflutter::stability::floquet::floquet_report;
use pneuflutter::system::AeroelasticSystem;

#[path = "common/monodromy.rs"]
mod monodromy;
use monodromy::{
    block_scales, central_differences, multiplier_difference, scaled_difference, start_and_scales,
};

/// The shipped clamped fin (5 modes) and its options.
fn clamped_fin() -> (AeroelasticSystem, SimulationOptions) {
    monodromy::clamped_fin(5)
}

#[test]
fn the_gas_step_tangent_equals_central_differences_of_the_gas_step() {
    // Reference: central differences of `step_in_window` itself (relative step 1e-6 of each
    // input's scale: truncation ~1e-12, round-off ~1e-10 of the outputs), in each valve state
    // of the DC 40 % cycle (filling, venting, the switch at 0.4 T inside the step), at low and
    // high cylinder pressures (choked, subsonic and laminar flows). The primal of the tangent
    // step must be `step_in_window`'s bit for bit.
    let (sys, options) = clamped_fin();
    let spec = sys.model.actuator.expect("actuator");
    // The coupled simulation's actuator without friction (the paper's set-up).
    let act = actuator_for(
        &spec,
        options.pneumatic,
        &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
        false,
    )
    .expect("ok");
    assert!(act.has_tangent());
    let period = act.params().pwm_period_s();
    let p_s = act.params().supply_pressure_pa;
    let mut worst: f64 = 0.0;
    for &t0 in &[0.1 * period, 0.4 * period - 3e-5, 0.7 * period] {
        for &(p0, p1) in &[(2e5, 1.5e5), (0.7 * p_s, 3e5), (0.998 * p_s, 1.01e5)] {
            let dt = 1e-4;
            let gas0 = act.state_at_pressures([p0, p1], 0.01).expect("state");
            let window = act.switch_window(t0);
            let base = [
                gas0.gas_mass_kg[0],
                gas0.gas_mass_kg[1],
                0.01,
                2.0,
                0.0103,
                3.5,
            ];
            let run = |v: &[f64; 6]| {
                let mut g = gas0;
                g.gas_mass_kg = [v[0], v[1]];
                let motion = Motion::Hermite {
                    pitch_start_rad: v[2],
                    rate_start_rad_s: v[3],
                    pitch_end_rad: v[4],
                    rate_end_rad_s: v[5],
                };
                let r = act
                    .step_in_window(&mut g, t0, dt, &motion, &window)
                    .expect("step");
                (
                    [g.gas_mass_kg[0], g.gas_mass_kg[1], r.hinge_moment_mean_nm],
                    g,
                )
            };
            let mut g = gas0;
            let motion = Motion::Hermite {
                pitch_start_rad: base[2],
                rate_start_rad_s: base[3],
                pitch_end_rad: base[4],
                rate_end_rad_s: base[5],
            };
            let (rep, jac) = act
                .step_in_window_with_tangent(&mut g, t0, dt, &motion, &window)
                .expect("tangent step");
            let (primal, g_ref) = run(&base);
            assert_eq!(g, g_ref, "primal gas at t0 {t0}");
            assert_eq!(rep.hinge_moment_mean_nm.to_bits(), primal[2].to_bits());
            let scales = [base[0], base[1], 0.01, 2.0, 0.01, 2.0];
            for c in 0..6 {
                let h = 1e-6 * scales[c];
                let (mut up, mut down) = (base, base);
                up[c] += h;
                down[c] -= h;
                let (fu, fd) = (run(&up).0, run(&down).0);
                for r in 0..3 {
                    let d = (fu[r] - fd[r]) / (up[c] - down[c]);
                    // Relative to the output's own scale per unit input scale.
                    let out_scale = [base[0], base[1], primal[2].abs().max(1.0)][r] / scales[c];
                    let err = (jac[r][c] - d).abs() / (out_scale + d.abs());
                    worst = worst.max(err);
                    assert!(
                        err < 1e-7,
                        "t0 {t0} p {p0} {p1}: ∂{r}/∂{c} tangent {} vs differences {d}",
                        jac[r][c]
                    );
                }
            }
        }
    }
    println!("gas step tangent vs central differences: worst scaled difference {worst:.1e}");
}

#[test]
fn the_tangent_run_reproduces_the_run_bit_for_bit() {
    // Reference: `CoupledSimulation::run` from the same state (a mid-cycle gas and a modal
    // state from a 0.3 s run), over one cycle and over a cycle and a half (crossing both valve
    // switches, the second on a cut step), at 500 and 540 m/s.
    let (sys, options) = clamped_fin();
    for u in [500.0, 540.0] {
        let mut sim = setup(
            &sys,
            u,
            &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
            SimulationOptions {
                duration_s: 0.3,
                ..options.clone()
            },
        )
        .expect("set-up");
        let warm = sim.run().expect("runs");
        for duration in [0.04, 0.06] {
            let mut a = sim.clone();
            a.restart_from(warm.final_state.clone(), warm.final_gas, duration)
                .expect("ok");
            let mut b = a.clone();
            let r = a.run().expect("runs");
            let t = b
                .run_with_tangent()
                .expect("runs")
                .expect("inside the guards");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&t.final_state), bits(&r.final_state), "{u} m/s");
            assert_eq!(t.final_gas, r.final_gas, "{u} m/s");
        }
    }
}

#[test]
fn exact_monodromy_multipliers_equal_the_finite_difference_ones_near_the_boundary() {
    // Reference: central differences of the one-cycle map (`stability::floquet::monodromy`,
    // today's monodromy), at the periodic orbit of the clamped fin at DC 40 %, 540 m/s
    // (max|μ| ≈ 0.97, 0.9 m/s below its Floquet boundary), the orbit found by Newton with the
    // difference Jacobian (steps 1e-6 of each component, `FloquetOptions`' default).
    //
    // The step study (steps `h` times the block scales, tests/common/monodromy.rs: every
    // displacement the largest displacement's magnitude, every rate the largest rate's; each
    // component's own magnitude gives a coordinate near zero a tiny step, and the multipliers
    // agreed to 6e-8 at best). Measured: the multipliers within 7.3e-5 and 7.8e-5 of max|μ| at
    // h = 1e-4 and 5e-5 (the stencil crosses the map's kinks: the gas sub-step count and the
    // orifice law's branches change with the pitch), 1.0e-8, 6.6e-9, 1.8e-8 at 3e-5, 2e-5,
    // 1.5e-5 (scaled entries 4.5e-10, 2.5e-10, 2.5e-10), then growing with the round-off over
    // h (4.7e-8 at 1e-5, 7.9e-8 at 1e-6). This orbit 0.9 m/s below the boundary is the
    // sensitive case (its multipliers amplify the entries' error ≈ 30-70 ×): the plateau's
    // best step reaches 1e-8 (issue 18), its neighbours 2e-8; averaging the plateau's matrices
    // (7e-9 to 1.7e-8) or Richardson's extrapolation (the error above 5e-5 is the kinks', not
    // h²) do not do better. The tangent is the limit both sides of the plateau approach.
    let (sys, options) = clamped_fin();
    let fd_opts = FloquetOptions {
        monodromy: MonodromyMethod::FiniteDifference,
        ..FloquetOptions::default()
    };
    let point = floquet_at(&sys, 0.4, 540.0, &options, &fd_opts).expect("orbit");
    let period = 1.0 / sys.model.actuator.expect("actuator").pwm_frequency_hz;
    let mut sim = setup(
        &sys,
        540.0,
        &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
        options,
    )
    .expect("set-up");
    sim.restart_from(point.orbit_state.clone(), point.orbit_gas, period)
        .expect("ok");
    let exact = sim
        .clone()
        .run_with_tangent()
        .expect("runs")
        .expect("inside")
        .jacobian;
    let re = floquet_report(exact.as_ref(), period).expect("eigen");
    let scales = block_scales(&sim);
    let study: Vec<(f64, f64, f64)> = [1e-4, 5e-5, 3e-5, 2e-5, 1.5e-5, 1e-5, 1e-6]
        .into_iter()
        .map(|rel| {
            let fd = central_differences(&sim, &scales, rel);
            let rf = floquet_report(fd.as_ref(), period).expect("eigen");
            let top = rf.largest_modulus;
            assert!(top > 0.9 && top < 1.0, "{top}");
            assert_eq!(re.departure, rf.departure);
            let (mu, entries) = (
                multiplier_difference(&re, &rf),
                scaled_difference(&exact, &fd, &scales),
            );
            println!(
                "h = {rel:e}: max|μ| exact {:.12}, differences {top:.12}; multipliers differ by \
                 {mu:.1e} of max|μ|, scaled entries by {entries:.1e} of the largest",
                re.largest_modulus
            );
            (rel, mu, entries)
        })
        .collect();
    // The plateau: 3e-5, 2e-5, 1.5e-5; its best step 2e-5.
    for &(rel, mu, entries) in &study[2..5] {
        assert!(
            mu < 2e-8 && entries < 1e-9,
            "h = {rel:e}: {mu:e} {entries:e}"
        );
    }
    assert!(study[3].1 < 1e-8, "{study:?}");
    // Off the plateau the differences move away, above by the kinks, below by their noise.
    assert!(study[1].1 > 1e-6 && study[6].1 > study[3].1, "{study:?}");
    // The orbit's own analysis (differences at 1e-6 of each component) is what was reproduced.
    assert!((point.largest_modulus - re.largest_modulus).abs() < 5e-7);
}

#[test]
fn the_tangent_follows_two_corrector_passes_and_delayed_valves() {
    // Reference: central differences (relative step 1e-5 of block scales) of `run` over one
    // cycle, from a state 0.3 s into the run, at 500 m/s DC 40 %: with two corrector passes
    // (the tangent chains the passes' moments), and with valve opening and closing delays (the
    // switches still at clock-fixed instants: no saltation term, which would show here as a
    // mismatch of the gas columns). Scaled entries to 2e-8 of the largest (measured 1e-9).
    let (sys, options) = clamped_fin();
    let mut two = options.clone();
    two.corrections = 2;
    let mut delays = options.clone();
    delays.pneumatic.valve_opening_delay_s = 2.3e-3;
    delays.pneumatic.valve_closing_delay_s = 3.1e-3;
    for (label, o) in [("two passes", two), ("valve delays", delays)] {
        let mut sim = setup(
            &sys,
            500.0,
            &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
            SimulationOptions {
                duration_s: 0.3,
                ..o
            },
        )
        .expect("set-up");
        assert!(sim.has_tangent(), "{label}");
        let warm = sim.run().expect("runs");
        let mut t = sim.clone();
        t.restart_from(warm.final_state.clone(), warm.final_gas, 0.04)
            .expect("ok");
        let scales = block_scales(&t);
        let fd = central_differences(&t, &scales, 1e-5);
        let exact = t
            .run_with_tangent()
            .expect("runs")
            .expect("inside")
            .jacobian;
        let worst = scaled_difference(&exact, &fd, &scales);
        println!("{label}: scaled entries differ by {worst:.1e} of the largest");
        assert!(worst < 2e-8, "{label}: {worst:e}");
    }
}

#[test]
fn with_friction_the_tangent_run_is_the_run_and_its_jacobian_the_central_differences() {
    // Issue 15: the non-smooth monodromy. With the stick law every stick/slip transition falls
    // at a step end, so the one-cycle map is piecewise smooth and the tangent run takes the
    // derivative of the branch of the clamp each step is on (stick: the end rate held at 0;
    // slip: the capacity's own derivative). References: `run` itself (the primal, bit for bit)
    // and central differences of the one-cycle map (`stability::floquet::monodromy`), at a
    // state of the steady stick-slip saw tooth of the shipped fin (DC 40 %, 800 m/s, O-ring
    // 7 bar), after a 1 s run.
    let (sys, options) = clamped_fin();
    let options = SimulationOptions {
        friction: true,
        duration_s: 1.0,
        ..options
    };
    let period = 1.0 / sys.model.actuator.expect("actuator").pwm_frequency_hz;
    let mut sim = setup(
        &sys,
        800.0,
        &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
        options,
    )
    .expect("set-up");
    assert!(sim.has_tangent());
    let warm = sim.run().expect("runs");
    sim.restart_from(warm.final_state.clone(), warm.final_gas, period)
        .expect("ok");
    let r = sim.clone().run().expect("runs");
    let t = sim
        .clone()
        .run_with_tangent()
        .expect("runs")
        .expect("inside the guards");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&t.final_state), bits(&r.final_state));
    assert_eq!(t.final_gas, r.final_gas);
    let steps = (period / options_dt(&sim)).round() as usize;
    assert!(
        t.slipping_pieces > 0 && t.slipping_pieces < steps,
        "stick and slip in the cycle: {} of {steps}",
        t.slipping_pieces
    );
    let (_, scales) = start_and_scales(&sim);
    let exact = &t.jacobian;
    let re = floquet_report(exact.as_ref(), period).expect("eigen");
    let mut worst = vec![];
    for rel in [1e-6, 1e-7] {
        let fd = central_differences(&sim, &scales, rel);
        let entry = scaled_difference(exact, &fd, &scales);
        let rf = floquet_report(fd.as_ref(), period).expect("eigen");
        let mu = (re.largest_modulus - rf.largest_modulus).abs();
        println!(
            "friction, h = {rel:e}: scaled entries differ by {entry:.1e} of the largest; max|μ| \
             {:.9} exact, {:.9} differences",
            re.largest_modulus, rf.largest_modulus
        );
        worst.push((entry, mu));
    }
    // Measured (O-ring 7 bar): 9.7e-9 (h = 1e-6) and 1.7e-7 (1e-7, the differences' noise) of
    // the largest entry; max|μ| 0.399276380 exact and 0.3992751 by the differences. The
    // multiplier amplifies the differences' entry noise: from the same orbit's state after
    // 1.2 s and 1.6 s the exact max|μ| is 0.399276380 again (9 digits) while the differences
    // give 0.3992738 and 0.3992754 (scatter 2.6e-6; with the 7.5 bar O-ring of session 8 the
    // two agreed to 3e-8). The bound on |μ| is the differences' scatter, 1e-5.
    assert!(worst[0].0 < 1e-7 && worst[0].1 < 1e-5, "{worst:?}");
}

fn options_dt(sim: &pneuflutter::simulate::CoupledSimulation) -> f64 {
    sim.options().time_step_s
}

#[test]
fn the_modal_tangent_equals_the_dense_one() {
    // Reference: the dense tangent (`[Φ; c Φ] δx` by faer's product, `TangentKernel::Dense`),
    // the same variational equations in the state basis. The modal basis (`T⁻¹ Φ T` block
    // diagonal) must be found for the clamped fin with 5 and 20 modes, and give the same
    // Jacobian (scaled entries) and multipliers to round-off, over a cycle and a half
    // (both valve switches, cut pieces) from a mid-cycle state of a 0.3 s run at 540 m/s.
    use pneuflutter::simulate::coupled::TangentKernel;
    for modes in [5, 20] {
        let (sys, options) = monodromy::clamped_fin(modes);
        let options = SimulationOptions {
            duration_s: 0.3,
            // Within the step limit of the highest mode (0.2 of its period) at 20 modes.
            time_step_s: if modes > 5 { 0.04 / 2400.0 } else { 1e-4 },
            ..options
        };
        let mut sim = setup(
            &sys,
            540.0,
            &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
            options,
        )
        .expect("set-up");
        let warm = sim.run().expect("runs");
        sim.restart_from(warm.final_state.clone(), warm.final_gas, 0.06)
            .expect("ok");
        let run = |kernel| {
            sim.clone()
                .run_with_tangent_using(kernel)
                .expect("runs")
                .expect("inside the guards")
        };
        let (modal, dense) = (run(TangentKernel::Modal), run(TangentKernel::Dense));
        assert!(modal.modal_basis, "{modes} modes: the modal basis refused");
        assert!(!dense.modal_basis);
        // The default takes the modal basis only beyond 20 states.
        assert_eq!(run(TangentKernel::Auto).modal_basis, modes > 10);
        assert_eq!(modal.final_state, dense.final_state);
        let (a, b) = (&modal.jacobian, &dense.jacobian);
        let diff = scaled_difference(a, b, &start_and_scales(&sim).1);
        let (ra, rb) = (
            floquet_report(a.as_ref(), 0.06).expect("eigen"),
            floquet_report(b.as_ref(), 0.06).expect("eigen"),
        );
        println!(
            "{modes} modes: modal vs dense tangent, scaled entries {diff:.1e} of the largest, \
             max|μ| {} vs {}",
            ra.largest_modulus, rb.largest_modulus
        );
        // Measured 6e-11 and 3e-11 at 5 modes, 1.5e-8 and 7e-9 at 20: the round-off of `Φ` off
        // the modal blocks, dropped (src/simulate/coupled/modal.rs), amplified by `cond(T)`.
        let (entries, mu) = if modes == 5 {
            (5e-10, 5e-10)
        } else {
            (5e-8, 2e-8)
        };
        assert!(diff <= entries, "{modes} modes: {diff:e}");
        let dmu = (ra.largest_modulus - rb.largest_modulus).abs();
        assert!(dmu <= mu * rb.largest_modulus, "{modes} modes: {dmu:e}");
    }
}
