//! Wall time of the whole Fig 5 map of the clamped fin: the paper-criterion boundary at DC 5,
//! 10, …, 100 % without and with O-ring friction (1 s runs at Δt = 1e-4 s, 5 m/s then 1 m/s
//! steps from 500 m/s up to the model's 1000 m/s), duty cycles in parallel (rayon).
//! Also the Floquet boundary (Newton shooting + monodromy, bisection to 0.05 m/s) at DC 5-95 %.
//!
//! `floquet boundary DC 40 %/<modes>` (issue 18): the Floquet boundary at DC 40 % of the
//! clamped fin with 5, 10, 20 and 40 modes at its largest allowed Δt (from 535 m/s in 5 m/s
//! steps, bisection to 0.05 m/s), and with the first-order hold at Δt = 1e-4 s for 10, 20 and
//! 40 modes. Criterion times 5 and 10 modes; 20 and 40 (seconds to
//! minutes each) are timed once by a plain loop, printed. Only these:
//! `cargo bench --bench boundary -- "floquet boundary DC 40"`.
//! Run with `cargo bench --bench boundary`; figures go to docs/performance.md.

#[path = "common/fin.rs"]
mod fin;

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use pneuflutter::boundary::floquet::{FloquetOptions, FloquetProtocol, floquet_boundary};
use pneuflutter::boundary::{PaperProtocol, paper_boundary, sweep_duty_cycles};
use pneuflutter::model::load;
use pneuflutter::simulate::{SimulationOptions, options_for_model};
use pneuflutter::system::AeroelasticSystem;

fn bench(c: &mut Criterion) {
    let model = load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/clamped_fin.toml"
    )))
    .expect("the shipped example is valid");
    let sys = AeroelasticSystem::build(&model, Some(0.0)).expect("modes");
    let dcs: Vec<f64> = (1..=20).map(|k| 0.05 * k as f64).collect();
    let protocol = |friction| PaperProtocol {
        velocity_start_m_s: 500.0,
        velocity_max_m_s: model.analysis.velocity_max_m_s,
        coarse_step_m_s: 5.0,
        fine_step_m_s: 1.0,
        simulation: SimulationOptions {
            friction,
            ..options_for_model(&model)
        },
    };
    let mut g = c.benchmark_group("fig 5 map");
    g.sample_size(10);
    g.bench_function("20 DCs x {no friction, friction}, paper protocol", |b| {
        b.iter(|| {
            for friction in [false, true] {
                let p = protocol(friction);
                black_box(sweep_duty_cycles(
                    &dcs,
                    |dc| paper_boundary(&sys, dc, &p),
                    |_| {},
                ));
            }
        })
    });
    let floquet = FloquetProtocol {
        velocity_start_m_s: 500.0,
        velocity_max_m_s: model.analysis.velocity_max_m_s,
        coarse_step_m_s: 5.0,
        tolerance_m_s: 0.05,
        simulation: options_for_model(&model),
        floquet: FloquetOptions::default(),
    };
    let floquet_dcs: Vec<f64> = (1..=19).map(|k| 0.05 * k as f64).collect();
    g.bench_function(
        "Floquet boundary, 19 DCs (5-95 %), bisection to 0.05 m/s",
        |b| {
            b.iter(|| {
                black_box(sweep_duty_cycles(
                    &floquet_dcs,
                    |dc| floquet_boundary(&sys, dc, &floquet),
                    |_| {},
                ))
            })
        },
    );
    g.finish();
}

/// The Floquet boundary at DC 40 % per model size (see the module doc).
fn floquet_sizes(c: &mut Criterion) {
    let mut g = c.benchmark_group("floquet boundary DC 40 %");
    g.sample_size(10);
    let mut once = Vec::new();
    let cases = fin::SIZES
        .map(|m| (m, false))
        .into_iter()
        .chain(fin::FIRST_ORDER_SIZES.map(|m| (m, true)));
    for (modes, first_order) in cases {
        let (sys, simulation) = if first_order {
            fin::fin_first_order(modes)
        } else {
            fin::fin(modes)
        };
        let hold = if first_order {
            "first-order hold, 1e-4 s"
        } else {
            "zero-order hold at the mode limit"
        };
        let p = FloquetProtocol {
            velocity_start_m_s: 535.0,
            velocity_max_m_s: 600.0,
            coarse_step_m_s: 5.0,
            tolerance_m_s: 0.05,
            simulation,
            floquet: FloquetOptions::default(),
        };
        if modes <= 10 {
            let id = if first_order {
                BenchmarkId::new("first-order hold", modes)
            } else {
                BenchmarkId::from_parameter(modes)
            };
            g.bench_with_input(id, &p, |b, p| {
                b.iter(|| black_box(floquet_boundary(&sys, 0.4, p).expect("boundary")))
            });
        } else {
            let start = Instant::now();
            let r = floquet_boundary(&sys, 0.4, &p).expect("boundary");
            once.push((
                modes,
                hold,
                start.elapsed().as_secs_f64(),
                r.flutter_velocity_m_s,
            ));
        }
    }
    g.finish();
    for (modes, hold, s, u) in once {
        println!(
            "floquet boundary DC 40 %, {modes} modes, {hold}: {s:.2} s (one run), boundary \
             {u:?} m/s"
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench, floquet_sizes
}
criterion_main!(benches);
