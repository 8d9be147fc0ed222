//! Benchmark of the coupled nonlinear time simulation on the clamped-fin reference model:
//! a 0.5 s run at Δt = 1e-4 s (5000 exact structural steps, each with the gas integrated across
//! it and one predictor-corrector pass), U = 500 m/s, DC 40 % step, with and without friction.
//! Criterion reports the time per run and, as throughput, structural steps per second
//! (ns per step = 1e9 / that rate; simulations per second = rate / 5000); a plain timing loop
//! afterwards prints both directly (best of five batches, setup and classification included).
//!
//! `per step/<modes>` (issue 18): one PWM cycle (0.04 s) of the clamped fin with 5, 10, 20 and
//! 40 modes (10-80 states) at its largest allowed Δt, 500 m/s, DC 40 %, no friction, from a
//! simulator that has run once (its sub-step discretizations cached); the
//! throughput is coupled steps per second, and a timing loop prints ns per step (best of five
//! batches). Only these: `cargo bench --bench simulation -- "per step"`.
//!
//! `actuator step` (issue 18, "the actuator step"): the gas step alone, `step_in_window` over
//! Δt = 1e-4 s as the coupled loop calls it (its RK4 sub-steps along the Hermite pitch path,
//! both cylinders), replayed over one PWM cycle (400 steps) of the clamped fin's recorded pitch
//! and rate at 500 m/s, DC 40 % from the gas state 0.3 s into the run: the share of the gas in
//! the coupled step (`per step/5`) without the structure, the predictor–corrector and the
//! recording. Only these: `cargo bench --bench simulation -- "actuator step"`.
//!
//! `tangent pass/<kernel>/<modes>` (issue 18): one PWM cycle of `run_with_tangent_using` (the
//! exact monodromy's pass) with the dense and the modal-basis structural columns, 20 and 40
//! modes with the first-order hold at Δt = 1e-4 s, from the state after one cycle. (Before the
//! first-order hold's exponential was balanced the 40-mode modal basis was refused and the pass
//! ran dense.) Only these: `cargo bench --bench simulation -- "tangent pass"`.
//!
//! `mat-vec kernel/<kernel>/<states>`: the product `[Φ; c Φ] x` alone, (n + 2) × n for 10, 20,
//! 26, 40 and 80 states, random entries: each of `linalg::matvec`'s kernels this CPU runs
//! (`Avx512`, `Avx2Fma`, `Portable`) and faer's matrix product on one thread (an (n + 2) × n
//! `Mat` times an n × 1 one), for the choice of the stepper's kernel beyond its unrolled sizes.
//! Each iteration feeds the product back into `x` (a step depends on the last), so the figure is
//! the latency of one product. Only these: `cargo bench --bench simulation -- "mat-vec"`.
//! Run with `cargo bench --bench simulation`; figures go to docs/performance.md.

#[path = "common/fin.rs"]
mod fin;

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use pneuflutter::linalg::matvec::{ColumnMajor, Kernel};
use pneuflutter::model::load;
use pneuflutter::pneumatic::{Motion, SwitchWindow};
use pneuflutter::simulate::coupled::TangentKernel;
use pneuflutter::simulate::{
    DutyCommand, SimulationOptions, actuator_for, options_for_model, setup, simulate,
};
use pneuflutter::system::AeroelasticSystem;

fn bench(c: &mut Criterion) {
    let model = load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/clamped_fin.toml"
    )))
    .expect("the shipped example is valid");
    let sys = AeroelasticSystem::build(&model, Some(0.0)).expect("modes");
    let cmd = DutyCommand::step(0.4).expect("a duty cycle in -1 to 1");
    // The model's pneumatic options (its laminar band), a 0.5 s run at the paper's Δt.
    let options = SimulationOptions {
        duration_s: 0.5,
        time_step_s: 1e-4,
        ..options_for_model(&model)
    };
    let steps = (options.duration_s / options.time_step_s).round() as u64;
    let mut group = c.benchmark_group("coupled simulation");
    group.throughput(Throughput::Elements(steps));
    group.bench_function("0.5 s (5000 steps), 500 m/s, DC 40 %", |b| {
        b.iter(|| black_box(simulate(&sys, 500.0, &cmd, options.clone()).unwrap()))
    });
    let with_friction = SimulationOptions {
        friction: true,
        ..options.clone()
    };
    group.bench_function("0.5 s with O-ring friction", |b| {
        b.iter(|| black_box(simulate(&sys, 500.0, &cmd, with_friction.clone()).unwrap()))
    });
    group.finish();

    for (label, o) in [
        ("no friction", &options),
        ("O-ring friction", &with_friction),
    ] {
        let runs = 100;
        let best = (0..5)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..runs {
                    black_box(simulate(&sys, 500.0, &cmd, o.clone()).unwrap());
                }
                start.elapsed().as_secs_f64() / runs as f64
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "0.5 s run, {label}: {:.3} ms per run, {:.0} ns per coupled step, {:.0} simulations/s",
            best * 1e3,
            best * 1e9 / steps as f64,
            1.0 / best
        );
    }
}

/// One PWM cycle per model size (see the module doc).
fn per_step(c: &mut Criterion) {
    let cmd = DutyCommand::step(0.4).expect("a duty cycle in -1 to 1");
    let mut g = c.benchmark_group("per step");
    let mut timing = Vec::new();
    let cases = fin::SIZES
        .map(|m| (m, "zero-order hold at the mode limit"))
        .into_iter()
        .chain(fin::FIRST_ORDER_SIZES.map(|m| (m, "first-order hold, 1e-4 s")));
    for (modes, hold) in cases {
        let first_order = hold.starts_with("first");
        let (sys, options) = if first_order {
            fin::fin_first_order(modes)
        } else {
            fin::fin(modes)
        };
        let dt = options.time_step_s;
        let o = SimulationOptions {
            duration_s: 0.04,
            ..options
        };
        let steps = (o.duration_s / dt).round() as u64;
        let mut sim = setup(&sys, 500.0, &cmd, o).expect("set-up");
        // One run first: the sub-steps a switch cuts are discretized on the first cycle and
        // cached (an exponential of the (n + 1)-square augmented matrix each, milliseconds at 80
        // states), as in the Floquet map, which runs one simulator cycle after cycle.
        sim.run().expect("runs");
        g.throughput(Throughput::Elements(steps));
        assert_eq!(sim.stepper().first_order(), first_order, "{modes} modes");
        let id = if first_order {
            BenchmarkId::new("first-order hold", modes)
        } else {
            BenchmarkId::from_parameter(modes)
        };
        g.bench_with_input(id, &sim, |b, sim| {
            b.iter(|| black_box(sim.clone().run().expect("runs")))
        });
        let runs = (20_000 / steps).max(1);
        let best = (0..5)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..runs {
                    black_box(sim.clone().run().expect("runs"));
                }
                start.elapsed().as_secs_f64() / runs as f64
            })
            .fold(f64::INFINITY, f64::min);
        timing.push((modes, hold, dt, best * 1e9 / steps as f64, best));
    }
    g.finish();
    for (modes, hold, dt, ns, cycle) in timing {
        println!(
            "per step, {modes} modes ({} states), {hold}, dt {dt:.3e} s: {ns:.0} ns per \
             coupled step, {:.3} ms per PWM cycle",
            2 * modes,
            cycle * 1e3
        );
    }
}

/// The gas step alone over one recorded PWM cycle (see the module doc).
fn actuator_step(c: &mut Criterion) {
    let (sys, options) = fin::fin(5);
    let cmd = DutyCommand::step(0.4).expect("a duty cycle in -1 to 1");
    let (warm, period, dt) = (0.3, 0.04, options.time_step_s);
    let run = |duration_s: f64| {
        let o = SimulationOptions {
            duration_s,
            ..options.clone()
        };
        simulate(&sys, 500.0, &cmd, o).expect("runs")
    };
    let (start, cycle) = (run(warm), run(warm + period));
    let spec = sys.model.actuator.expect("actuator");
    let act = actuator_for(&spec, options.pneumatic, &cmd, false).expect("actuator");
    let h = &cycle.history;
    let first = (warm / dt).round() as usize;
    let steps = (period / dt).round() as usize;
    let motions: Vec<(f64, Motion)> = (first..first + steps)
        .map(|k| {
            (
                h.time_s[k],
                Motion::Hermite {
                    pitch_start_rad: h.fin_pitch_deg[k].to_radians(),
                    rate_start_rad_s: h.pitch_rate_deg_s[k].to_radians(),
                    pitch_end_rad: h.fin_pitch_deg[k + 1].to_radians(),
                    rate_end_rad_s: h.pitch_rate_deg_s[k + 1].to_radians(),
                },
            )
        })
        .collect();
    let replay = || {
        let mut gas = start.final_gas;
        let mut window = SwitchWindow {
            next_switch_s: f64::NEG_INFINITY,
            valves: act.valves(0.0),
        };
        let mut moment = 0.0;
        for (t, motion) in &motions {
            if window.next_switch_s <= *t {
                window = act.switch_window(*t);
            }
            moment += act
                .step_in_window(&mut gas, *t, dt, motion, &window)
                .expect("gas step")
                .hinge_moment_mean_nm;
        }
        (gas, moment)
    };
    let mut g = c.benchmark_group("actuator step");
    g.throughput(Throughput::Elements(steps as u64));
    g.bench_function("one PWM cycle, 1e-4 s steps, 500 m/s, DC 40 %", |b| {
        b.iter(|| black_box(replay()))
    });
    g.finish();
    let runs = 50;
    let best = (0..5)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..runs {
                black_box(replay());
            }
            t0.elapsed().as_secs_f64() / runs as f64
        })
        .fold(f64::INFINITY, f64::min);
    println!(
        "actuator step alone: {:.0} ns per gas step (best of five batches)",
        best * 1e9 / steps as f64
    );
}

/// The tangent pass by structural kernel (see the module doc).
fn tangent_pass(c: &mut Criterion) {
    let cmd = DutyCommand::step(0.4).expect("a duty cycle in -1 to 1");
    let mut g = c.benchmark_group("tangent pass");
    g.sample_size(10);
    for modes in [20, 40] {
        let (sys, options) = fin::fin_first_order(modes);
        let o = SimulationOptions {
            duration_s: 0.04,
            ..options
        };
        let mut sim = setup(&sys, 540.0, &cmd, o).expect("set-up");
        let r = sim.run().expect("runs");
        sim.restart_from(r.final_state, r.final_gas, 0.04)
            .expect("restart");
        for kernel in [TangentKernel::Dense, TangentKernel::Modal] {
            // On the simulator itself: it keeps the modal basis (one eigen-decomposition of `A`,
            // milliseconds at 80 states) for its later tangent passes and clones, as the
            // Floquet analysis's simulator does from one cycle to the next.
            let t = sim
                .run_with_tangent_using(kernel)
                .expect("runs")
                .expect("inside the guards");
            assert_eq!(
                t.modal_basis,
                kernel == TangentKernel::Modal,
                "{modes} modes"
            );
            let id = BenchmarkId::new(format!("{kernel:?}"), modes);
            g.bench_with_input(id, &sim, |b, sim| {
                b.iter(|| black_box(sim.clone().run_with_tangent_using(kernel).expect("runs")))
            });
        }
    }
    g.finish();
}

/// The product alone, by kernel and size (see the module doc).
fn mat_vec(c: &mut Criterion) {
    let mut g = c.benchmark_group("mat-vec kernel");
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for n in [10, 20, 26, 40, 80] {
        let entries: Vec<f64> = (0..(n + 2) * n).map(|_| next()).collect();
        let entry = |i: usize, j: usize| entries[j * (n + 2) + i];
        let a = ColumnMajor::padded(n + 2, n, entry);
        let x0: Vec<f64> = (0..n).map(|_| next()).collect();
        g.throughput(Throughput::Elements(((n + 2) * n) as u64));
        for kernel in [Kernel::Avx512, Kernel::Avx2Fma, Kernel::Portable] {
            if !kernel.is_available() {
                continue;
            }
            let id = BenchmarkId::new(format!("{kernel:?}"), n);
            g.bench_function(id, |b| {
                let (mut x, mut outputs) = (x0.clone(), [0.0; 2]);
                let mut y = vec![0.0; n];
                b.iter(|| {
                    a.mul_vec_with(kernel, black_box(&x), &mut y, &mut outputs);
                    x[0] = x0[0] + 1e-300 * y[n - 1];
                })
            });
        }
        let fa = Mat::from_fn(n + 2, n, entry);
        g.bench_function(BenchmarkId::new("faer", n), |b| {
            let mut x = Mat::from_fn(n, 1, |i, _| x0[i]);
            let mut y = Mat::<f64>::zeros(n + 2, 1);
            b.iter(|| {
                matmul(
                    y.as_mut(),
                    Accum::Replace,
                    fa.as_ref(),
                    black_box(&x).as_ref(),
                    1.0,
                    Par::Seq,
                );
                x[(0, 0)] = x0[0] + 1e-300 * y[(n - 1, 0)];
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).without_plots();
    targets = bench, per_step, actuator_step, tangent_pass, mat_vec
}
criterion_main!(benches);
