//! Benchmark of the full missile (issue 12): a 1 s coupled run of `examples/full_missile.toml`
//! (13 modes, 26 states) at 1300 m/s, DC 50 %, Δt = 1e-4 s (10 000 steps), next to the clamped
//! fin's 1 s run at 500 m/s, DC 40 % (5 modes), in one process; criterion reports steps per
//! second as throughput, and a timing loop prints ns per step for both (best of five batches,
//! setup and classification included) and their ratio.
//! Run with `cargo bench --bench missile`; figures go to docs/performance.md.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pneuflutter::model::load;
use pneuflutter::simulate::{DutyCommand, SimulationOptions, options_for_model, simulate};
use pneuflutter::system::AeroelasticSystem;

struct Case {
    label: &'static str,
    sys: AeroelasticSystem,
    velocity_m_s: f64,
    command: DutyCommand,
    options: SimulationOptions,
}

fn case(file: &str, label: &'static str, velocity_m_s: f64, dc: f64) -> Case {
    let path = format!("{}/examples/{file}", env!("CARGO_MANIFEST_DIR"));
    let model = load(Path::new(&path)).expect("the shipped example is valid");
    let sys = AeroelasticSystem::build(&model, Some(0.0)).expect("modes");
    Case {
        label,
        sys,
        velocity_m_s,
        command: DutyCommand::step(dc).expect("a duty cycle in -1 to 1"),
        options: SimulationOptions {
            duration_s: 1.0,
            time_step_s: 1e-4,
            ..options_for_model(&model)
        },
    }
}

fn bench(c: &mut Criterion) {
    let cases = [
        case("clamped_fin.toml", "clamped fin, 5 modes", 500.0, 0.4),
        case("full_missile.toml", "full missile, 13 modes", 1300.0, 0.5),
    ];
    let mut group = c.benchmark_group("1 s coupled run");
    group.throughput(Throughput::Elements(10_000));
    for k in &cases {
        group.bench_function(k.label, |b| {
            b.iter(|| {
                black_box(simulate(&k.sys, k.velocity_m_s, &k.command, k.options.clone()).unwrap())
            })
        });
    }
    group.finish();
    let mut per_step = Vec::new();
    for k in &cases {
        let runs = 20;
        let best = (0..5)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..runs {
                    black_box(
                        simulate(&k.sys, k.velocity_m_s, &k.command, k.options.clone()).unwrap(),
                    );
                }
                t.elapsed().as_secs_f64() / runs as f64
            })
            .fold(f64::INFINITY, f64::min);
        let ns = best * 1e9 / 10_000.0;
        println!(
            "{}: {:.2} ms per 1 s run, {ns:.0} ns per step",
            k.label,
            best * 1e3
        );
        per_step.push(ns);
    }
    println!(
        "missile / clamped fin per step: {:.2}",
        per_step[1] / per_step[0]
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).without_plots();
    targets = bench
}
criterion_main!(benches);
