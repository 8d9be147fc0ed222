//! Benchmarks of the design studies (issue 13) through the release binary, as a user runs them:
//! a `study` (the paper's Fig 9 pair: E2/E0 = 1 and 0.1 at DC 20 and 40 %, Floquet, with the
//! lift runs) and the whole `reproduce` (Figs 2-11). Each sample is one process; criterion's
//! minimum of 10 samples makes the reproduce bench about 10 × its wall time (≈ 5 min on the
//! 2-core machine). Run with `cargo bench --bench studies`; figures go to docs/performance.md
//! and the README.

use std::process::Command;

use criterion::{Criterion, criterion_group, criterion_main};

fn binary(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_pneuflutter"))
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn studies(c: &mut Criterion) {
    let model = format!("{}/examples/clamped_fin.toml", env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("pneuflutter-bench-{}", std::process::id()));
    let out = out.to_str().expect("a UTF-8 temp dir");
    let mut g = c.benchmark_group("studies");
    g.sample_size(10);
    g.bench_function("study_fig9_pair_two_dcs", |b| {
        b.iter(|| {
            binary(&[
                "study",
                &model,
                "--vary",
                "structure.fin.rear_modulus_ratio=1,0.1",
                "--dc",
                "20,40",
                "--json",
            ])
        })
    });
    g.measurement_time(std::time::Duration::from_secs(300));
    g.bench_function("reproduce_whole_paper", |b| {
        b.iter(|| binary(&["reproduce", "--out", out, "--json"]))
    });
    g.finish();
    let _ = std::fs::remove_dir_all(out);
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = studies
}
criterion_main!(benches);
