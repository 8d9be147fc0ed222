//! Benchmarks of the OP4 reader on the size: a 500-mode QHH at 100 (Mach, k) pairs
//! (500 × 50 000 complex double, 400 MB) in binary, parsed from memory; and a 100-mode QHH at
//! 100 pairs (1e6 entries, 48 MB) as text. The matrices are generated here. Run with
//! `cargo bench --bench op4`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use faer::{Mat, c64};
use pneuflutter::nastran::op4::{Encoding, Op4Matrix, parse_named, to_bytes};

fn qhh(modes: usize, pairs: usize) -> Op4Matrix {
    Op4Matrix::from_complex(
        "QHH",
        &Mat::from_fn(modes, modes * pairs, |i, j| {
            c64::new(
                1.0 + (i * 7 + j) as f64 * 1e-3,
                -0.5 + (i + 3 * j) as f64 * 1e-4,
            )
        }),
    )
}

fn op4(c: &mut Criterion) {
    let mut g = c.benchmark_group("op4");
    g.sample_size(10);
    let big = to_bytes(&[qhh(500, 100)], Encoding::BinaryLittleEndian).expect("writable");
    g.bench_function("read QHH 500 modes x 100 pairs, binary (400 MB)", |b| {
        b.iter(|| black_box(parse_named(black_box(&big), "bench.op4", &["QHH"]).unwrap()))
    });
    let text = to_bytes(&[qhh(100, 100)], Encoding::Text).expect("writable");
    g.bench_function("read QHH 100 modes x 100 pairs, text (48 MB)", |b| {
        b.iter(|| black_box(parse_named(black_box(&text), "bench.op4", &["QHH"]).unwrap()))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = op4
}
criterion_main!(benches);
