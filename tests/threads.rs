//! Every output is bit-identical for any thread count (issue 14): the binary's JSON with one
//! and with two rayon threads, compared character for character (the wall time left out).

mod common;

use common::{bin, example};

/// stdout of `args` with `threads` rayon threads, without its `wall_time_s` lines.
fn output(args: &[&str], threads: &str) -> String {
    let out = bin()
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("binary runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .expect("UTF-8")
        .lines()
        .filter(|l| !l.contains("\"wall_time_s\""))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn flutter_equivalent_simulate_and_boundary_do_not_depend_on_the_thread_count() {
    let fin = example("clamped_fin.toml");
    let runs: [&[&str]; 6] = [
        &["flutter", &fin, "--json"],
        &["flutter", &fin, "--method", "pk", "--json"],
        &["equivalent", &fin, "--dc", "20,40", "--json"],
        &[
            "simulate",
            &fin,
            "--velocity",
            "500",
            "--dc",
            "40",
            "--friction",
            "--json",
        ],
        &[
            "boundary",
            &fin,
            "--dc",
            "20,40",
            "--velocity-start",
            "530",
            "--json",
        ],
        &[
            "boundary",
            &fin,
            "--dc",
            "20,40",
            "--criterion",
            "floquet",
            "--velocity-start",
            "530",
            "--json",
        ],
    ];
    for args in runs {
        let (one, two) = (output(args, "1"), output(args, "2"));
        assert!(one.len() > 100, "{args:?}: {one}");
        assert!(one == two, "{args:?} differs between 1 and 2 threads");
    }
}
