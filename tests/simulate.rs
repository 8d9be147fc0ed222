//! Verification of the coupled time simulation on the reference clamped fin
//! (examples/clamped_fin.toml): exact stepping against an independent RK4, a Δt study, an
//! independent fine-step RK4 of the same coupled structure + gas ODE, and the gas mass balance.

use std::sync::OnceLock;

use pneuflutter::pneumatic::cylinder::{flows, volume_m3};
use pneuflutter::simulate::stepper::StepLength;
use pneuflutter::simulate::{
    DutyCommand, Response, SimulationOptions, SimulationResult, StructuralStepper,
    options_for_model, setup, simulate,
};
use pneuflutter::system::AeroelasticSystem;

fn system() -> &'static AeroelasticSystem {
    static SYS: OnceLock<AeroelasticSystem> = OnceLock::new();
    SYS.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/clamped_fin.toml");
        let model = pneuflutter::model::load(std::path::Path::new(path)).expect("model loads");
        AeroelasticSystem::build(&model, Some(0.0)).expect("system builds")
    })
}

/// The model's simulation options (its `[actuator]` laminar band and the other options).
fn base() -> SimulationOptions {
    options_for_model(&system().model)
}

fn run(u: f64, dc: f64, dt: f64, duration: f64, friction: bool) -> SimulationResult {
    let o = SimulationOptions {
        time_step_s: dt,
        duration_s: duration,
        friction,
        ..base()
    };
    simulate(
        system(),
        u,
        &DutyCommand::step(dc).expect("a duty cycle in -1 to 1"),
        o,
    )
    .expect("simulation runs")
}

/// Classical RK4 of `x' = A x + b M` with constant M, `steps` steps of `h`.
fn rk4_constant_moment(st: &StructuralStepper, x: &mut [f64], m: f64, h: f64, steps: usize) {
    let n = x.len();
    let (mut k1, mut k2, mut k3, mut k4, mut y) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    for _ in 0..steps {
        st.derivative(x, m, &mut k1);
        for i in 0..n {
            y[i] = x[i] + 0.5 * h * k1[i];
        }
        st.derivative(&y, m, &mut k2);
        for i in 0..n {
            y[i] = x[i] + 0.5 * h * k2[i];
        }
        st.derivative(&y, m, &mut k3);
        for i in 0..n {
            y[i] = x[i] + h * k3[i];
        }
        st.derivative(&y, m, &mut k4);
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

#[test]
fn exact_stepping_with_a_constant_moment_matches_fine_rk4_on_the_fin_modal_system() {
    // Reference: an independent classical RK4 at h = Δt/100 (local error ~ (ωh)^5 ≈ 1e-12 for
    // the 1385 Hz mode) of the clamped fin's Eq 9 at 500 m/s under a constant 0.5 N·m moment.
    let (ss, _) = system().state_space_at(500.0).expect("state space");
    let dt = 1e-4;
    let st = StructuralStepper::new(&ss, dt).expect("discretizes");
    let n = st.n_states();
    let (mut x, mut free, mut next) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut y = vec![0.0; n];
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for _ in 0..500 {
        st.free(StepLength::Full, &x, &mut free);
        st.add_input(StepLength::Full, &free, 0.5, &mut next);
        std::mem::swap(&mut x, &mut next);
        rk4_constant_moment(&st, &mut y, 0.5, dt / 100.0, 100);
        worst = worst.max((st.pitch_of(&x) - st.pitch_of(&y)).abs());
        scale = scale.max(st.pitch_of(&y).abs());
    }
    assert!(scale > 1e-4, "the moment moves the fin ({scale} rad)");
    assert!(
        worst < 1e-9 * scale,
        "max pitch error {worst:e} of {scale:e} rad"
    );
}

fn max_pitch_difference_deg(a: &SimulationResult, b: &SimulationResult) -> f64 {
    // Compare on the coarse grid of `a` (b's step divides a's).
    let ratio = ((b.history.len() - 1) / (a.history.len() - 1)).max(1);
    a.history
        .fin_pitch_deg
        .iter()
        .enumerate()
        .map(|(k, &p)| (p - b.history.fin_pitch_deg[k * ratio]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn time_step_study_at_500_m_s_dc_40_converges_at_second_order() {
    // Reference: Richardson-style self-convergence (the paper: Δt = 1e-4 s, "smaller time steps
    // gave identical results"). Halving Δt from 1e-4 to 5e-5 to 2.5e-5 s must shrink the pitch
    // difference by ≈ 4 (second order of the step-mean predictor–corrector).
    let d = 0.2;
    let r1 = run(500.0, 0.4, 1e-4, d, false);
    let r2 = run(500.0, 0.4, 5e-5, d, false);
    let r3 = run(500.0, 0.4, 2.5e-5, d, false);
    assert!(r1.stop == r3.stop && !r1.stop.stopped());
    let d12 = max_pitch_difference_deg(&r1, &r2);
    let d23 = max_pitch_difference_deg(&r2, &r3);
    let p2p = r3.summary.pitch_peak_to_peak_deg;
    eprintln!(
        "Δt study: |θ(1e-4) − θ(5e-5)| = {d12:e}°, |θ(5e-5) − θ(2.5e-5)| = {d23:e}°, saw tooth {p2p}°"
    );
    assert!(d12 < 1e-2 * p2p, "{d12} vs saw tooth {p2p}");
    assert!(d12 / d23 > 2.5, "convergence ratio {}", d12 / d23);
    assert!(r1.diagnostics.max_corrector_change_rad < 1e-3 * p2p.to_radians());
}

#[test]
fn coupled_run_agrees_with_an_independent_fine_rk4_of_the_structure_and_gas_odes() {
    // Reference: classical RK4 of the SAME ODE, z = {x, G₁, G₂}: x' = A x + b (P₁ − P₂)Ā d,
    // G_i' = Eq 14 flows with P_i = G_i R T/V_i(θ) (Eq 12), θ = c x — written here from the gas
    // primitives without the actuator's step integrator or the ZOH, at h ≈ 1e-6 s, with every
    // valve switch at its exact instant (no friction).
    let sys = system();
    let (u, dc, dt, dur) = (500.0, 0.4, 1e-4, 0.12);
    let o = SimulationOptions {
        time_step_s: dt,
        duration_s: dur,
        ..base()
    };
    let mut sim = setup(
        sys,
        u,
        &DutyCommand::step(dc).expect("a duty cycle in -1 to 1"),
        o,
    )
    .expect("set up");
    let act = sim.actuator().clone();
    let st = sim.stepper().clone();
    let r = sim.run().expect("runs");
    let p = *act.params();
    let n = st.n_states();
    let rt = p.gas_constant_j_kg_k * p.gas_temperature_k;
    let g0 = act.initial_state(0.0).expect("state").gas_mass_kg;
    let mut z: Vec<f64> = vec![0.0; n + 2];
    z[n] = g0[0];
    z[n + 1] = g0[1];
    let rhs = |z: &[f64], valves: [pneuflutter::pneumatic::Valve; 2], out: &mut [f64]| {
        let th = st.pitch_of(&z[..n]);
        let mut pr = [0.0; 2];
        for i in 0..2 {
            let v = volume_m3(&p, i, th).expect("volume");
            pr[i] = z[n + i] * rt / v;
            out[n + i] = flows(
                &p,
                valves[i],
                pr[i],
                p.gas_temperature_k,
                p.supply_pressure_pa,
            )
            .net_in_kg_s();
        }
        let m = (pr[0] - pr[1]) * p.piston_area_m2 * p.arm_m;
        st.derivative(&z[..n], m, &mut out[..n]);
    };
    let h0 = 1e-6;
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    let (mut k1, mut k2, mut k3, mut k4, mut y) = (
        vec![0.0; n + 2],
        vec![0.0; n + 2],
        vec![0.0; n + 2],
        vec![0.0; n + 2],
        vec![0.0; n + 2],
    );
    for k in 1..r.history.len() {
        let t_k = k as f64 * dt;
        while t < t_k - 1e-15 {
            let sw = act.next_switch_time_s(t);
            let end = if sw < t_k - 1e-15 { sw } else { t_k };
            let valves = act.valves(0.5 * (t + end));
            let m = ((end - t) / h0).ceil().max(1.0) as usize;
            let h = (end - t) / m as f64;
            for _ in 0..m {
                rhs(&z, valves, &mut k1);
                for i in 0..n + 2 {
                    y[i] = z[i] + 0.5 * h * k1[i];
                }
                rhs(&y, valves, &mut k2);
                for i in 0..n + 2 {
                    y[i] = z[i] + 0.5 * h * k2[i];
                }
                rhs(&y, valves, &mut k3);
                for i in 0..n + 2 {
                    y[i] = z[i] + h * k3[i];
                }
                rhs(&y, valves, &mut k4);
                for i in 0..n + 2 {
                    z[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            t = end;
        }
        let diff = (st.pitch_of(&z[..n]).to_degrees() - r.history.fin_pitch_deg[k]).abs();
        worst = worst.max(diff);
    }
    let p2p = r.summary.pitch_peak_to_peak_deg;
    eprintln!("independent RK4: max |Δθ| = {worst:e}° over {dur} s (saw tooth {p2p}°)");
    assert!(
        worst < 1e-3 * p2p,
        "max pitch difference {worst}° vs saw tooth {p2p}°"
    );
}

#[test]
fn corrector_passes_converge() {
    // Reference: fixed-point convergence of the predictor–corrector (each pass re-integrates the
    // gas along the corrected path): the change from a third pass is far below that of the second.
    let with = |corrections| {
        let o = SimulationOptions {
            duration_s: 0.2,
            corrections,
            ..base()
        };
        simulate(
            system(),
            500.0,
            &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
            o,
        )
        .expect("runs")
    };
    let (r1, r2, r3) = (with(1), with(2), with(3));
    let (d12, d23) = (
        max_pitch_difference_deg(&r1, &r2),
        max_pitch_difference_deg(&r2, &r3),
    );
    eprintln!("corrector passes: |1 − 2| = {d12:e}°, |2 − 3| = {d23:e}°");
    assert!(d23 < 0.1 * d12 && d23 < 1e-5 * r3.summary.pitch_peak_to_peak_deg);
}

#[test]
fn gas_mass_balance_closes_over_a_run() {
    // Reference: conservation of mass, G(t) − G(0) = ∫ fill − ∫ vent, per cylinder.
    let r = run(500.0, 0.2, 1e-4, 0.2, false);
    let d = r.diagnostics;
    assert!(d.mass_filled_kg[0] > 0.0);
    assert!(
        d.relative_mass_error() < 1e-12,
        "{:?}",
        d.mass_balance_error_kg
    );
}

#[test]
fn the_second_cylinder_mirrors_the_first() {
    // Reference: symmetry. The structure and piston theory are linear and the cylinders are
    // mirror images (V = V0 ± Ā d θ), so DC −40 % (cylinder 2) gives exactly −θ of DC +40 %.
    let a = run(500.0, 0.4, 1e-4, 0.2, false);
    let b = run(500.0, -0.4, 1e-4, 0.2, false);
    let worst = a
        .history
        .fin_pitch_deg
        .iter()
        .zip(&b.history.fin_pitch_deg)
        .map(|(x, y)| (x + y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9 * a.summary.pitch_peak_to_peak_deg, "{worst}");
    assert!((a.summary.pressure_pa.mean[0] - b.summary.pressure_pa.mean[1]).abs() < 1e-6);
}

#[test]
fn a_ramped_schedule_runs_with_a_bounded_sub_step_cache() {
    // A DC ramp 0 → 37 % over 0.2 s moves the switch offset every cycle: each cycle computes new
    // sub-step pairs (at most two per cycle), and the run ends on the DC 37 % saw tooth.
    use pneuflutter::pneumatic::DutySchedule;
    let ramp = DutySchedule::PiecewiseLinear(vec![(0.0, 0.0), (0.2, 0.37)]);
    let cmd = DutyCommand::Schedules([ramp, DutySchedule::Constant(0.0)]);
    let o = SimulationOptions {
        duration_s: 0.3,
        ..base()
    };
    let r = simulate(system(), 500.0, &cmd, o).expect("runs");
    assert!(!r.stop.stopped());
    let cycles = (0.3_f64 / 0.04).ceil() as usize;
    assert!(r.diagnostics.discretizations_computed <= 2 * cycles);
    assert!(r.diagnostics.split_pieces > 0);
    assert!(r.summary.pitch_mean_deg > 0.0 && r.summary.dc_percent.is_none());
}

#[test]
fn switches_off_the_time_grid_are_split_with_cached_sub_steps() {
    // DC 37.3 % at 25 Hz ends the fill 14.92 ms into each cycle, off the 0.1 ms grid: every cycle
    // has one split step, and the two sub-step lengths are discretized once.
    let r = run(500.0, 0.373, 1e-4, 0.2, false);
    assert_eq!(r.diagnostics.split_pieces, 5);
    assert_eq!(r.diagnostics.discretizations_computed, 2);
}

#[test]
fn friction_run_converges_with_the_time_step_and_differs_from_frictionless() {
    // The implicit Coulomb law has no parameter; what remains is Δt. Stick/slip transitions are
    // timed to within one step (first order), so halving Δt must roughly halve the change
    // (self-convergence, ratio > 1.5) and the 5e-5 vs 2.5e-5 s difference be < 3 % of the saw tooth.
    let a = run(500.0, 0.4, 1e-4, 0.2, true);
    let b = run(500.0, 0.4, 5e-5, 0.2, true);
    let c = run(500.0, 0.4, 2.5e-5, 0.2, true);
    let free = run(500.0, 0.4, 1e-4, 0.2, false);
    let p2p = c.summary.pitch_peak_to_peak_deg.max(1e-6);
    let (dab, dbc) = (
        max_pitch_difference_deg(&a, &b),
        max_pitch_difference_deg(&b, &c),
    );
    eprintln!("friction Δt study: {dab:e}°, {dbc:e}° (saw tooth {p2p}°)");
    assert!(dab / dbc > 1.5, "ratio {}", dab / dbc);
    assert!(dbc < 3e-2 * p2p, "{dbc} vs {p2p}");
    assert!(max_pitch_difference_deg(&a, &free) > 1e-2 * p2p);
    assert!(a.history.friction_moment_nm.iter().any(|m| m.abs() > 0.0));
}

#[test]
fn divergence_is_stopped_cleanly_with_finite_outputs() {
    // Well above linear flutter (560.2 m/s with the free pitch): the run must stop at the guard
    // (or a bottomed piston) and report diverging, with every recorded value finite.
    let r = run(700.0, 0.4, 1e-4, 0.5, false);
    assert!(r.stop.stopped(), "{:?}", r.stop);
    assert_eq!(r.summary.response, Response::Diverging);
    assert!(
        r.history
            .table()
            .rows
            .iter()
            .flatten()
            .all(|v| v.is_finite())
    );
}

#[test]
fn bad_inputs_are_rejected_with_what_is_allowed() {
    let sys = system();
    let o = base;
    let err =
        |r: Result<_, pneuflutter::simulate::SimulationError>| r.expect_err("rejected").to_string();
    let e = err(setup(
        sys,
        250.0,
        &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
        o(),
    )
    .map(|_| ()));
    assert!(e.contains("not supersonic"), "{e}");
    // A duty cycle outside -1 to 1 cannot be built: the command's type holds a checked one.
    let e = DutyCommand::step(1.4).expect_err("rejected").to_string();
    assert!(e.contains("outside -100 to 100 %"), "{e}");
    let big = SimulationOptions {
        time_step_s: 1e-3,
        ..o()
    };
    let e = err(setup(
        sys,
        500.0,
        &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
        big,
    )
    .map(|_| ()));
    assert!(e.contains("mode 5"), "{e}");
    let neg = SimulationOptions {
        duration_s: -1.0,
        ..o()
    };
    assert!(
        err(setup(
            sys,
            500.0,
            &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
            neg
        )
        .map(|_| ()))
        .contains("duration")
    );
    let mut m = sys.model.clone();
    m.actuator = None;
    let bare = AeroelasticSystem {
        model: m,
        ..sys.clone()
    };
    let e = err(setup(
        &bare,
        500.0,
        &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
        o(),
    )
    .map(|_| ()));
    assert!(e.contains("[actuator]"), "{e}");
}

#[test]
fn calibrated_fin_reproduces_the_paper_figures_2_to_4() {
    // Paper Fig 2 (500 m/s, DC 20 and 40 %): converging saw tooth, steady after about 0.35 s;
    // Fig 3 (545 m/s): DC 20 % stable, DC 40 % diverging; Fig 4 (540 m/s, DC 40 %): beating.
    // Runs of the model's [analysis] duration (2 s), as `simulate` does; docs/calibration.md.
    let duration = system().model.analysis.duration_s;
    for dc in [0.2, 0.4] {
        let r = run(500.0, dc, 1e-4, duration, false);
        assert_eq!(r.summary.response, Response::Converging, "DC {dc}");
        let ts = r.summary.settling_time_s.expect("settles");
        // Achieved 0.38 s (DC 20 %) and 0.33 s (DC 40 %): the paper's "about 0.35 s", read as
        // ±0.1 s (the band is 5 % of the saw tooth, src/simulate/classify.rs).
        assert!((0.25..=0.45).contains(&ts), "DC {dc}: settling {ts} s");
    }
    for (u, dc, expected) in [
        (545.0, 0.2, Response::Converging),
        (545.0, 0.4, Response::Diverging),
        (540.0, 0.4, Response::Beating),
    ] {
        let r = run(u, dc, 1e-4, duration, false);
        assert_eq!(r.summary.response, expected, "{u} m/s, DC {dc}");
    }
}

#[test]
#[ignore = "timing report, run with --ignored --nocapture"]
fn report_cost_of_a_half_second_run() {
    let o = base();
    let mut sim = setup(
        system(),
        500.0,
        &DutyCommand::step(0.4).expect("a duty cycle in -1 to 1"),
        o,
    )
    .expect("set up");
    let _ = sim.clone().run().expect("warm-up");
    let t = std::time::Instant::now();
    let reps = 20;
    let mut steps = 0;
    for _ in 0..reps {
        steps += sim.clone().run().expect("runs").diagnostics.steps;
    }
    let el = t.elapsed().as_secs_f64();
    let r = sim.run().expect("runs");
    eprintln!(
        "0.5 s run: {:.2} ms wall, {:.0} ns per coupled step, {:.2} gas RK4 sub-steps per step",
        1e3 * el / reps as f64,
        1e9 * el / steps as f64,
        r.diagnostics.gas_substeps as f64 / r.diagnostics.steps as f64
    );
}

/// A run of the boundary searches, ended once its state repeats over a PWM period
/// (`SimulationOptions::stop_when_periodic`, src/simulate/periodic.rs), against the same run
/// marched to its end: the stopped history is the full one's beginning to the bit; what the
/// full run does after the stop repeats its last period to 1e-10 of the pitch (the claim the
/// stop rests on, checked on the full run itself); and the class, the fitted decay and the
/// settling time are the full run's. Runs that never become periodic (a fin on a slowly
/// creeping stick-slip, a beating fin, a frictionless 2 s run still decaying) are not stopped
/// and equal the full run to the bit.
#[test]
fn a_run_stopped_once_periodic_has_the_full_runs_class_and_its_rest_repeats_the_period() {
    let period = 1.0 / system().model.actuator.unwrap().pwm_frequency_hz;
    let case = |u: f64, dc: f64, friction: bool, duration: f64| {
        let command = DutyCommand::step(dc).unwrap();
        let o = SimulationOptions {
            duration_s: duration,
            friction,
            ..base()
        };
        let full = simulate(system(), u, &command, o.clone()).unwrap();
        let early = simulate(
            system(),
            u,
            &command,
            SimulationOptions {
                stop_when_periodic: true,
                ..o
            },
        )
        .unwrap();
        assert_eq!(full.diagnostics.periodic_from_s, None);
        (full, early)
    };
    // Held by friction: DC 40 %, 700 m/s (its boundary is 851 m/s), and DC 20 %, 600 m/s.
    for (u, dc) in [(700.0, 0.40), (600.0, 0.20)] {
        let (full, early) = case(u, dc, true, 6.0);
        let t_stop = early
            .diagnostics
            .periodic_from_s
            .unwrap_or_else(|| panic!("{u} m/s DC {dc}: the held fin's run is not stopped"));
        assert!(t_stop <= 5.0, "{u} m/s DC {dc}: stopped only at {t_stop} s");
        let n = early.history.len();
        assert_eq!(early.history.time_s[n - 1], t_stop);
        assert_eq!(
            early.history.fin_pitch_deg[..],
            full.history.fin_pitch_deg[..n]
        );
        assert_eq!(
            early.history.pressure_pa[0][..],
            full.history.pressure_pa[0][..n]
        );
        let scale = full
            .history
            .fin_pitch_deg
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let p = (period / full.history.time_s[1]).round() as usize;
        let after = (n - 1..full.history.len())
            .map(|j| (full.history.fin_pitch_deg[j] - full.history.fin_pitch_deg[j - p]).abs())
            .fold(0.0f64, f64::max);
        assert!(
            after <= 1e-10 * scale,
            "{u} m/s DC {dc}: after the stop the full run's pitch residual reaches {after:e} deg"
        );
        let (a, b) = (&full.summary, &early.summary);
        assert_eq!(a.response, Response::Converging);
        assert_eq!(b.response, a.response);
        assert_eq!(
            b.classification.envelope_growth_per_cycle,
            a.classification.envelope_growth_per_cycle
        );
        assert_eq!(b.settling_time_s, a.settling_time_s);
        assert!((b.pitch_peak_to_peak_deg - a.pitch_peak_to_peak_deg).abs() <= 1e-10 * scale);
    }
    // Never periodic to round-off: identical to the full run.
    for (u, dc, friction, duration) in [
        (450.0, 0.55, true, 6.0),  // held, creeping by 1e-5 deg a cycle
        (860.0, 0.40, true, 6.0),  // beating (friction boundary 851 m/s)
        (500.0, 0.40, false, 2.0), // frictionless, converging
    ] {
        let (full, early) = case(u, dc, friction, duration);
        assert_eq!(early.diagnostics.periodic_from_s, None, "{u} m/s DC {dc}");
        assert_eq!(early.history.fin_pitch_deg, full.history.fin_pitch_deg);
        assert_eq!(early.summary.response, full.summary.response);
    }
}
