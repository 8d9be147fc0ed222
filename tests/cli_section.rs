//! `flutter --method pk|k|root-locus` on the shipped typical section (Theodorsen aerodynamics)
//! through the real binary.
//!
//! Reference: Hodges & Pierce, *Introduction to Structural Dynamics and Aeroelasticity*, ch. 5
//! (a = −1/5, x_θ = 1/10, μ = 20, r² = 6/25, σ = 2/5): U_F/(b ω_θ) ≈ 2.17 read from the text's
//! plots; the classical Smilg–Wasserman determinant of the same section gives 2.183915
//! (src/flutter/unsteady_tests.rs), so with b = 1 m and ω_θ = 100 rad/s the flutter velocity is
//! 218.39 m/s.

mod common;
use common::*;

fn flutter(method: &str) -> (f64, f64) {
    let v = json(&[
        "flutter",
        &example("typical_section.toml"),
        "--method",
        method,
        "--json",
    ]);
    let f = &v["flutter"][0];
    (
        f["velocity_m_s"].as_f64().unwrap(),
        f["frequency_hz"].as_f64().unwrap(),
    )
}

#[test]
fn pk_k_and_rfa_root_locus_agree_on_the_hodges_pierce_section() {
    let (pk, f_pk) = flutter("pk");
    let (k, f_k) = flutter("k");
    let (rl, f_rl) = flutter("root-locus");
    let exact = 218.3915;
    assert!((pk - exact).abs() < 1e-4 * exact, "p-k {pk}");
    assert!((k - pk).abs() < 1e-4 * pk, "k {k} vs p-k {pk}");
    assert!(
        (rl - pk).abs() < 0.005 * pk,
        "Roger root locus {rl} vs p-k {pk}"
    );
    assert!(
        (pk - 217.0).abs() < 0.01 * 217.0,
        "Hodges & Pierce ≈ 2.17 b ω_θ: {pk}"
    );
    for f in [f_pk, f_k, f_rl] {
        // ω/ω_θ ≈ 0.649.
        assert!(
            (f * std::f64::consts::TAU / 100.0 - 0.649).abs() < 0.005,
            "{f} Hz"
        );
    }
}

#[test]
fn root_locus_writes_the_rfa_fit_report() {
    let dir = scratch("section_rfa");
    let d = dir.to_str().unwrap();
    succeed(&[
        "flutter",
        &example("typical_section.toml"),
        "--method",
        "root-locus",
        "--out",
        d,
    ]);
    let csv = std::fs::read_to_string(dir.join("rfa_fit_error.csv")).unwrap();
    assert!(csv.starts_with("row,col,max_relative_error"));
    assert_eq!(csv.lines().count(), 5);
    for f in ["rfa_fit_q00.png", "rfa_fit_q11.svg", "summary.json"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn pk_writes_a_nastran_like_summary_and_vg_plots() {
    let dir = scratch("section_pk");
    let d = dir.to_str().unwrap();
    succeed(&[
        "flutter",
        &example("typical_section.toml"),
        "--method",
        "pk",
        "--out",
        d,
    ]);
    let t = std::fs::read_to_string(dir.join("flutter_summary.txt")).unwrap();
    assert!(t.contains("VELOCITY") && t.contains("DAMPING"));
    assert!(
        dir.join("vg.png").is_file()
            && dir.join("vf.svg").is_file()
            && dir.join("vg.csv").is_file()
    );
}

#[test]
fn methods_and_theories_that_do_not_fit_the_model_are_refused_clearly() {
    let e = failure(&["flutter", &example("clamped_fin.toml"), "--method", "k"]);
    assert!(
        e.contains("--method k") && e.contains("--method pk") && e.contains("root-locus"),
        "{e}"
    );
    let p = edited_example(
        "theodorsen_fin",
        "theory = \"first_order\"",
        "theory = \"theodorsen\"",
    );
    let e = failure(&["flutter", &p]);
    assert!(
        e.contains("aerodynamics.theory")
            && e.contains("\"strip\" (Theodorsen strip theory over a fin)"),
        "{e}"
    );
    // `modes` on a typical section lists its coupled modes since issue 19
    // (tests/section_divergence.rs); a stray --pitch-stiffness there is refused.
    let e = failure(&[
        "modes",
        &example("typical_section.toml"),
        "--pitch-stiffness",
        "10",
    ]);
    assert!(e.contains("--pitch-stiffness"), "{e}");
}

/// The typical-section example with `rfa_lags` set, written to a scratch file.
fn section_with_lags(tag: &str, lags: &str) -> String {
    let text = std::fs::read_to_string(example("typical_section.toml")).unwrap();
    let from = "theory = \"theodorsen\"";
    assert!(text.contains(from));
    let dir = scratch(tag);
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("model.toml");
    std::fs::write(
        &p,
        text.replacen(from, &format!("{from}\nrfa_lags = {lags}"), 1),
    )
    .unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn user_chosen_roger_lags_converge_towards_the_exact_p_k_flutter_speed() {
    // Reference: p-k with exact Theodorsen aerodynamics (218.391 m/s). The Roger root locus
    // with one lag misses by ≈ 1.5 %, with four (the default) by ≈ 0.12 %; giving the default
    // lags explicitly reproduces the default exactly, and bad lags are named.
    let u = |file: &str, method: &str| {
        json(&["flutter", file, "--method", method, "--json"])["flutter"][0]["velocity_m_s"]
            .as_f64()
            .expect("a flutter speed")
    };
    let exact = u(&example("typical_section.toml"), "pk");
    let default = u(&example("typical_section.toml"), "root-locus");
    let explicit = u(
        &section_with_lags("lags_default", "[0.05, 0.15, 0.4, 1.0]"),
        "root-locus",
    );
    let one = u(&section_with_lags("lags_one", "[0.2]"), "root-locus");
    assert_eq!(default, explicit);
    let err = |v: f64| (v - exact).abs() / exact;
    assert!(err(default) < 2e-3, "{default} vs {exact}");
    assert!(
        err(one) > 5.0 * err(default),
        "one lag {one}, four {default}, exact {exact}"
    );
    let e = failure(&[
        "flutter",
        &section_with_lags("lags_bad", "[0.1, 0.1]"),
        "--method",
        "root-locus",
    ]);
    assert!(e.contains("aerodynamics.rfa_lags[1]"), "{e}");
}

#[test]
fn searched_roger_lags_beat_the_default_lags_against_the_exact_p_k_flutter_speed() {
    // Reference: p-k with exact Theodorsen aerodynamics (218.391 m/s); the default lags give
    // −0.12 %. `rfa_lags = "auto"` searches four lags (Nelder–Mead on ln γ from a geometric
    // start and from the defaults) minimizing the weighted fit error over the sampled Q(ik).
    let exact = json(&[
        "flutter",
        &example("typical_section.toml"),
        "--method",
        "pk",
        "--json",
    ])["flutter"][0]["velocity_m_s"]
        .as_f64()
        .unwrap();
    let run = |lags: &str, tag: &str| {
        json(&[
            "flutter",
            &section_with_lags(tag, lags),
            "--method",
            "root-locus",
            "--json",
        ])
    };
    let default = run("[0.05, 0.15, 0.4, 1.0]", "lags_default_for_auto");
    let auto = run("\"auto\"", "lags_auto");
    let v = |j: &serde_json::Value| j["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    let err = |j: &serde_json::Value| (v(j) - exact).abs() / exact;
    let s = &auto["rfa_lag_search"];
    eprintln!(
        "p-k {exact}; default lags {} ({:.2e}); searched lags {} -> {} ({:.2e}); weighted fit error {} vs default {}",
        v(&default),
        err(&default),
        auto["rfa_lags"],
        v(&auto),
        err(&auto),
        s["weighted_fit_error"],
        s["default_weighted_fit_error"]
    );
    assert!(
        s["weighted_fit_error"].as_f64().unwrap()
            <= s["default_weighted_fit_error"].as_f64().unwrap()
    );
    assert_eq!(auto["rfa_lags"].as_array().unwrap().len(), 4);
    assert!(err(&auto) < 0.5 * err(&default), "{auto} vs {default}");
    // A count searches that many lags; bad values are named with what is allowed.
    let six = run("6", "lags_six");
    assert_eq!(six["rfa_lags"].as_array().unwrap().len(), 6);
    for (bad, tag) in [("0", "lags_zero"), ("\"best\"", "lags_word")] {
        let e = failure(&[
            "flutter",
            &section_with_lags(tag, bad),
            "--method",
            "root-locus",
        ]);
        assert!(
            e.contains("aerodynamics.rfa_lags") && e.contains("\"auto\""),
            "{e}"
        );
    }
}

/// The typical-section example with `extra` lines after `theory = "theodorsen"`.
fn section_with(tag: &str, extra: &str) -> String {
    edited_example_of(
        "typical_section.toml",
        tag,
        "theory = \"theodorsen\"",
        &format!("theory = \"theodorsen\"\n{extra}"),
    )
}

/// Karpel's minimum-state approximation from the model file (`rfa = "minimum_state"`, physical
/// weighting by default): with the default four lags it needs 4 lag states (Roger: 8) and its
/// root locus lands within 0.5 % of exact p-k (measured 218.224 m/s, −0.08 %; unweighted
/// 218.122, −0.12 %); with two lags (2 states) 218.411 (+0.01 %). `--out` writes the fit
/// report: per-entry errors, the error against k, the fit plots and the convergence of the
/// alternating least squares, whose weighted error never rises.
#[test]
fn minimum_state_root_locus_matches_pk_and_writes_its_fit_report() {
    let (pk, _) = flutter("pk");
    let model = section_with("section_ms", "rfa = \"minimum_state\"");
    let dir = scratch("section_ms_out");
    let v = json(&[
        "flutter",
        &model,
        "--method",
        "root-locus",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let u = v["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    assert!((u - pk).abs() < 0.005 * pk, "minimum state {u} vs p-k {pk}");
    assert_eq!(v["rfa"], "minimum_state");
    assert_eq!(v["rfa_lag_states"], 4);
    assert_eq!(v["rfa_weighting"], "physical");
    assert_eq!(
        v["rfa_reference_velocity_m_s"], 155.0,
        "middle of 10-300 m/s"
    );
    assert_eq!(v["rfa_converged"], true);
    let conv = std::fs::read_to_string(dir.join("rfa_convergence.csv")).unwrap();
    let errors: Vec<f64> = conv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(errors.len() >= 2, "{conv}");
    for w in errors.windows(2) {
        assert!(w[1] <= w[0] * (1.0 + 1e-9), "{conv}");
    }
    for f in [
        "rfa_fit_error.csv",
        "rfa_fit_error_k.svg",
        "rfa_fit_q01.png",
        "rfa_convergence.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let two = section_with(
        "section_ms_two",
        "rfa = \"minimum_state\"\nrfa_lags = [0.1, 0.5]\nrfa_weighting = \"normalized\"",
    );
    let v = json(&["flutter", &two, "--method", "root-locus", "--json"]);
    let u2 = v["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    assert_eq!(v["rfa_lag_states"], 2);
    assert_eq!(v["rfa_weighting"], "normalized");
    assert!((u2 - pk).abs() < 0.005 * pk, "two states: {u2} vs p-k {pk}");
    // Two lags searched for the minimum state (its own weighted error, physical weights):
    // measured 218.353 m/s (−0.018 %), weighted error 1.61e-2 from 2.25e-1 at the start.
    let searched = section_with("section_ms_search", "rfa = \"minimum_state\"\nrfa_lags = 2");
    let v = json(&["flutter", &searched, "--method", "root-locus", "--json"]);
    let u3 = v["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    let search = &v["rfa_lag_search"];
    let (e, e0) = (
        search["weighted_fit_error"].as_f64().unwrap(),
        search["start_weighted_fit_error"].as_f64().unwrap(),
    );
    eprintln!("minimum state, 2 lags searched: {u3} m/s, weighted error {e:.3e} (start {e0:.3e})");
    assert_eq!(v["rfa_lag_states"], 2);
    assert!(e <= e0, "{e} vs start {e0}");
    assert!((u3 - pk).abs() < 1e-3 * pk, "searched: {u3} vs p-k {pk}");
}

#[test]
fn rfa_keys_are_checked_with_what_is_allowed() {
    for (extra, needle) in [
        ("rfa = \"karpel\"", "\"roger\""),
        (
            "rfa_weighting = \"physical\"",
            "only with aerodynamics.rfa = \"minimum_state\"",
        ),
        (
            "rfa = \"minimum_state\"\nrfa_weighting = \"heavy\"",
            "\"normalized\"",
        ),
        (
            "rfa = \"minimum_state\"\nrfa_weighting = \"none\"\nrfa_reference_velocity_m_s = 100.0",
            "only with rfa_weighting = \"physical\"",
        ),
        (
            "rfa = \"minimum_state\"\nrfa_reference_velocity_m_s = -5.0",
            "rfa_reference_velocity_m_s",
        ),
    ] {
        let m = section_with("section_rfa_bad", extra);
        let e = failure(&["flutter", &m, "--method", "root-locus"]);
        assert!(
            e.contains(needle) && e.contains("aerodynamics.rfa"),
            "{extra}: {e}"
        );
    }
}

/// `run` on the frequency-domain examples writes the report of what the model supports: its
/// modes and the three methods, each equal to its own `flutter --json` (the same library call),
/// the p-k onset at Hodges & Pierce's 218.39 m/s on the section and its modal twin.
#[test]
fn run_on_a_section_or_modal_model_reports_its_modes_and_three_methods() {
    for name in ["typical_section.toml", "modal_section.toml"] {
        let dir = scratch(&format!("run_{name}"));
        let d = dir.to_str().unwrap();
        let v = json(&["run", &example(name), "--out", d, "--json"]);
        assert_eq!(v["modes"]["modes"].as_array().unwrap().len(), 2, "{name}");
        let methods = v["flutter"].as_array().unwrap();
        let names: Vec<&str> = methods
            .iter()
            .map(|m| m["method"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["pk", "k", "root-locus"], "{name}");
        for m in methods {
            let method = m["method"].as_str().unwrap();
            let alone = json(&["flutter", &example(name), "--method", method, "--json"]);
            assert_eq!(m["result"], alone, "{name} {method}");
            let folder = if method == "root-locus" {
                "root_locus"
            } else {
                method
            };
            assert!(
                dir.join(folder).join("summary.json").exists(),
                "{name} {folder}"
            );
        }
        let pk = methods[0]["result"]["flutter"][0]["velocity_m_s"]
            .as_f64()
            .unwrap();
        assert!((pk - 218.3915).abs() < 1e-4 * 218.3915, "{name}: p-k {pk}");
        for f in [
            "report.md",
            "modes.csv",
            "modal_shapes.csv",
            "pk/vg.png",
            "root_locus/root_locus.png",
            "root_locus/rfa_fit_error.csv",
        ] {
            assert!(dir.join(f).exists(), "{name}: {f}");
        }
        let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
        assert!(
            md.contains("## Linear flutter by three methods") && md.contains("218.391"),
            "{md}"
        );
    }
}

#[test]
fn run_refuses_a_hinge_study_on_a_section() {
    let out = common::bin()
        .args([
            "run",
            &example("typical_section.toml"),
            "--pitch-stiffness",
            "10",
            "--out",
        ])
        .arg(scratch("run_section_refused"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--pitch-stiffness is the hinge-stiffness study of a [structure.fin]"),
        "{err}"
    );
}

/// `run` on a frequency-domain model with an `[actuator]`: the clamped fin exported at 540 m/s
/// (a `[structure.modal]` with its `hinge_pitch`, the actuator and piston theory frozen at that
/// Mach in a one-Mach `.qtab`, fitted by Roger's rational functions) gets the nonlinear part of
/// the main job. Reference: the clamped fin's own Floquet boundary at DC 40 % (540.9 m/s, at
/// the match point); piston theory is linear in k, so the rational fit is exact, and the Mach
/// frozen 0.2 % below the boundary's moves it by less than 0.5 %.
#[test]
fn run_on_an_exported_modal_model_adds_the_nonlinear_boundary() {
    let exported = scratch("run_modal_export");
    let e = exported.to_str().unwrap();
    succeed(&[
        "export",
        &example("clamped_fin.toml"),
        "--velocity",
        "540",
        "--out",
        e,
    ]);
    let dir = scratch("run_modal_nonlinear");
    let d = dir.to_str().unwrap();
    let modal = exported.join("modal_model.toml");
    let v = json(&["run", modal.to_str().unwrap(), "--out", d, "--json"]);
    assert!(
        v["nonlinear_refused"].is_null(),
        "{}",
        v["nonlinear_refused"]
    );
    let rows = v["nonlinear"]["rows"].as_array().unwrap();
    let dc40 = rows
        .iter()
        .find(|r| r["dc_percent"].as_f64() == Some(40.0))
        .unwrap();
    let ours = dc40["flutter_velocity_m_s"].as_f64().unwrap();
    let clamped = json(&[
        "boundary",
        &example("clamped_fin.toml"),
        "--dc",
        "40",
        "--criterion",
        "floquet",
        "--velocity-start",
        "500",
        "--json",
    ])["boundary"][0]["flutter_velocity_m_s"]
        .as_f64()
        .unwrap();
    assert!(
        (ours - clamped).abs() < 0.005 * clamped,
        "exported modal model {ours} m/s vs clamped fin {clamped} m/s"
    );
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("## Nonlinear flutter boundary vs duty cycle"),
        "{md}"
    );
}

/// `export` on a tabulated model (the modal section: the Hodges & Pierce typical section's
/// matrices and its Theodorsen `Q(ik)` as a one-Mach `.qtab`): its matrices and its own tables
/// as OP4 (MHH, BHH, KHH, QHH, the lag-state A, B, C) and as CSV with a `.qtab`, each with a
/// `modal_model.toml` that reads them back; p-k on either equals p-k on the model to the bit
/// (the same modes, the same tables), the Hodges & Pierce flutter speed (218.39 m/s, above)
/// within 1e-4.
#[test]
fn export_of_a_tabulated_model_reads_back_to_the_same_flutter_point() {
    let original = json(&[
        "flutter",
        &example("modal_section.toml"),
        "--method",
        "pk",
        "--json",
    ]);
    for format in ["op4", "csv"] {
        let dir = scratch(&format!("export_section_{format}"));
        let d = dir.to_str().unwrap();
        succeed(&[
            "export",
            &example("modal_section.toml"),
            "--velocity",
            "200",
            "--format",
            format,
            "--out",
            d,
        ]);
        let modal = dir.join("modal_model.toml");
        let back = json(&[
            "flutter",
            modal.to_str().unwrap(),
            "--method",
            "pk",
            "--json",
        ]);
        assert_eq!(back["flutter"], original["flutter"], "{format}");
        let u = back["flutter"][0]["velocity_m_s"].as_f64().unwrap();
        assert!((u - 218.3915).abs() < 1e-4 * 218.3915, "{format}: {u}");
        let index: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("index.json")).unwrap())
                .unwrap();
        assert!(index["metadata"]["piston_theory"].is_null(), "{index}");
        assert!(
            index["metadata"]["aero_states"].as_u64().unwrap() > 0,
            "{index}"
        );
    }
    // Piston-theory options do not apply to tabulated aerodynamics.
    let out = common::bin()
        .args([
            "export",
            &example("modal_section.toml"),
            "--velocity",
            "200",
            "--table-velocities",
            "200,250",
            "--out",
        ])
        .arg(scratch("export_section_refused"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--table-velocities: the model's aerodynamics are tabulated"),
        "{err}"
    );
}
