//! Bad inputs through the real binary: a clear message naming the file, the key and what is
//! allowed; a failing exit status; nothing on stdout; never a panic.

mod common;
use common::*;

fn assert_clear(err: &str, must: &[&str]) {
    assert!(!err.contains("panicked"), "{err}");
    for m in must {
        assert!(err.contains(m), "`{m}` not in: {err}");
    }
}

#[test]
fn unknown_key_names_the_file_and_the_key() {
    let p = edited_example("bad_key", "span_m = ", "spam_m = ");
    assert_clear(
        &failure(&["modes", &p, "--json"]),
        &["model.toml", "unknown field `spam_m`"],
    );
}

#[test]
fn negative_thickness_names_the_key_path() {
    let p = edited_example(
        "bad_t",
        "thickness_root_m = 0.002",
        "thickness_root_m = -0.002",
    );
    assert_clear(
        &failure(&["flutter", &p, "--json"]),
        &["structure.fin.thickness_root_m", "> 0"],
    );
}

#[test]
fn duty_cycle_above_100_percent_is_rejected() {
    let p = edited_example(
        "bad_dc",
        "duty_cycle_percent = 40.0",
        "duty_cycle_percent = 140.0",
    );
    assert_clear(
        &failure(&["modes", &p]),
        &["actuator.duty_cycle_percent", "0 to 100"],
    );
}

#[test]
fn altitude_outside_the_atmosphere_is_rejected() {
    let p = edited_example("bad_alt", "altitude_m = 8000.0", "altitude_m = 95000.0");
    assert_clear(&failure(&["flutter", &p]), &["flight.altitude_m", "86000"]);
}

#[test]
fn mesh_too_coarse_for_the_modes_is_rejected() {
    let p = edited_example("bad_mesh", "modes = 5", "modes = 40");
    assert_clear(&failure(&["modes", &p]), &["too coarse", "40 modes"]);
}

#[test]
fn missing_file_and_bad_flags_are_reported() {
    assert_clear(
        &failure(&["modes", "no/such/model.toml"]),
        &["no/such/model.toml", "cannot read"],
    );
    let m = example("clamped_fin.toml");
    assert_clear(
        &failure(&["flutter", &m, "--pitch-stiffness", "-5"]),
        &["--pitch-stiffness", "≥ 0"],
    );
    assert_clear(
        &failure(&["export", &m, "--velocity", "200", "--out", "/tmp/x"]),
        &["--velocity", "supersonic"],
    );
    assert_clear(
        &failure(&["flutter", &m, "--velocity-min", "100"]),
        &["--velocity-min", "M > 1"],
    );
}

// ---- issue 14: every class of bad input gives one clear error (tests/mutants.rs runs the
// corpus; these pin the messages of the flags) ----

/// The first line of stderr, which must be the whole error (clap's usage hint aside).
fn first_line(err: &str) -> &str {
    err.lines().next().unwrap_or("")
}

#[test]
fn negative_and_non_finite_flag_values_are_values_refused_by_their_range() {
    let m = example("clamped_fin.toml");
    let e = failure(&["simulate", &m, "--velocity", "-1"]);
    assert_clear(&e, &["--velocity -1", "allowed is a velocity > 0"]);
    assert!(!e.contains("unexpected argument"), "{e}");
    let e = failure(&["boundary", &m, "--velocity-start", "nan", "--dc", "20"]);
    assert_clear(&e, &["--velocity-start", "finite"]);
    assert!(!e.contains("velocity_max_m_s"), "{e}");
    // A value clap's own number test misses is still a value, not the short flag `-1`.
    succeed(&["atmosphere", "--altitude", "-1e-3", "--json"]);
    let e = failure(&["atmosphere", "--altitude", "-1e-300e"]);
    assert_clear(&e, &["--altitude", "not a number"]);
    let e = failure(&["atmosphere", "--altitude", "1e308"]);
    assert_clear(&e, &["altitude 1e308 m"]);
    assert!(e.len() < 200, "{e}");
    let e = failure(&["simulate", &m, "--velocity", "1e308"]);
    assert_clear(first_line(&e), &["--velocity 1e308", "Mach 10"]);
    let e = failure(&[
        "export",
        &m,
        "--velocity",
        "500",
        "--out",
        "/tmp/x",
        "--table-velocities",
        "500,1e308",
    ]);
    assert_clear(&e, &["--table-velocities 1e308", "Mach 10"]);
}

#[test]
fn step_counts_and_sweep_steps_are_bounded_before_running() {
    let m = example("clamped_fin.toml");
    let e = failure(&[
        "simulate",
        &m,
        "--velocity",
        "500",
        "--duration",
        "1e6",
        "--dt",
        "1e-9",
    ]);
    assert_clear(
        &e,
        &[
            "--duration 1e6 with --dt 1e-9",
            "1e15 time steps",
            "limit is 1e6",
        ],
    );
    let e = failure(&["simulate", &m, "--velocity", "500", "--dt", "1e-300"]);
    assert_clear(&e, &["--dt 1e-300", "2e300 time steps"]);
    assert!(
        e.len() < 400 && !e.contains("0.00000"),
        "numbers print short: {e}"
    );
    let e = failure(&["boundary", &m, "--steps", "1e-300", "1e-300", "--dc", "20"]);
    assert_clear(&e, &["--steps 1e-300,1e-300", "limit is 10000"]);
    let e = failure(&["boundary", &m, "--tolerance", "1e-300", "--dc", "20"]);
    assert_clear(&e, &["--tolerance 1e-300", "never ends"]);
    let e = failure(&["boundary", &m, "--steps", "1", "5", "--dc", "20"]);
    assert_clear(&e, &["fine step no longer than the coarse"]);
}

#[test]
fn a_duty_cycle_given_twice_is_refused() {
    let m = example("clamped_fin.toml");
    for cmd in ["boundary", "equivalent"] {
        let e = failure(&[cmd, &m, "--dc", "20,20"]);
        assert_clear(&e, &["--dc 20", "given twice"]);
    }
}

#[test]
fn a_huge_hinge_spring_is_refused_at_once() {
    let m = example("clamped_fin.toml");
    let e = failure(&["flutter", &m, "--pitch-stiffness", "1e308"]);
    assert_clear(&e, &["--pitch-stiffness", "≤ 1e9"]);
}

#[test]
fn a_q_table_error_describes_the_file_not_its_content() {
    let p = edited_example_of(
        "modal_section.toml",
        "qtab_passwd",
        "\"modal_section.qtab\"",
        "\"/etc/passwd\"",
    );
    let e = failure(&["flutter", &p]);
    assert_clear(&e, &["aerodynamics.q_table", "/etc/passwd", "line 1"]);
    assert!(!e.contains("root") && !e.contains("/bin/"), "{e}");
    let e = failure(&["modes", "/etc/passwd"]);
    assert_clear(&e, &["/etc/passwd", "line 1"]);
    assert!(!e.contains("root:") && !e.contains("/bin/"), "{e}");
}

#[test]
fn degenerate_plate_modes_are_named_from_their_shapes() {
    let v = json(&["modes", &example("panel_ssss.toml"), "--json"]);
    let names: Vec<&str> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["description"].as_str().unwrap())
        .collect();
    let mut pair = [names[4], names[5]];
    pair.sort();
    assert_eq!(
        pair,
        ["plate mode (1, 3)", "plate mode (3, 1)"],
        "{names:?}"
    );
    let mut pair = [names[1], names[2]];
    pair.sort();
    assert_eq!(
        pair,
        ["plate mode (1, 2)", "plate mode (2, 1)"],
        "{names:?}"
    );
}
