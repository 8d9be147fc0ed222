//! Issue 19 and the linear-flutter items of issue 14 on the typical section
//! (`examples/typical_section.toml`) and its modal twin (`examples/modal_section.toml`), through
//! the real binary: static divergence by p-k, k and root locus, a sweep that starts above
//! flutter, no 0 Hz "flutter", the root locus's structural damping and fit warnings,
//! `--out`'s root_locus.csv, and `modes` on section and modal models.

mod common;
use common::*;

use serde_json::Value;

/// Static divergence of the Hodges & Pierce section, closed form (quasi-steady lift at the
/// quarter chord, `C(0) = 1`: `q_D = K_α / (2π b² (a + ½))`, Hodges & Pierce ch. 5 / Bisplinghoff,
/// Ashley & Halfman §8-1): `U_D = b ω_θ √(μ r² / (2 (a + ½)))` with b = 1 m, ω_θ = 100 rad/s,
/// μ = 20, r² = 0.24, a = −0.2: `100 √8` m/s.
fn divergence_closed_form() -> f64 {
    let (b, w, mu, r2, a) = (1.0f64, 100.0f64, 20.0f64, 0.24f64, -0.2f64);
    b * w * (mu * r2 / (2.0 * (a + 0.5))).sqrt()
}

fn points<'a>(v: &'a Value, key: &str) -> &'a Vec<Value> {
    v[key].as_array().unwrap()
}

fn of_kind<'a>(v: &'a Value, kind: &str) -> Vec<&'a Value> {
    points(v, "flutter")
        .iter()
        .filter(|p| p["kind"] == kind)
        .collect()
}

#[test]
fn divergence_of_the_typical_section_matches_the_closed_form_by_every_method() {
    let ud = divergence_closed_form();
    for model in ["typical_section.toml", "modal_section.toml"] {
        for (method, tol) in [("pk", 1e-8), ("k", 1e-7), ("root-locus", 1e-7)] {
            let v = json(&["flutter", &example(model), "--method", method, "--json"]);
            let d = of_kind(&v, "divergence");
            assert_eq!(d.len(), 1, "{model} {method}: {v}");
            let u = d[0]["velocity_m_s"].as_f64().unwrap();
            assert!(
                (u - ud).abs() <= tol * ud,
                "{model} {method}: divergence {u} m/s, closed form {ud}"
            );
            assert_eq!(d[0]["frequency_hz"].as_f64().unwrap(), 0.0);
            assert!(d[0]["mode"].as_str().is_some_and(|m| !m.is_empty()));
            // Next to it the flutter point (218.39 m/s, tests/cli_section.rs).
            let f = of_kind(&v, "flutter");
            assert_eq!(f.len(), 1, "{model} {method}: {v}");
            let uf = f[0]["velocity_m_s"].as_f64().unwrap();
            assert!((uf - 218.3915).abs() < 5e-3 * 218.3915, "{uf}");
        }
    }
}

#[test]
fn no_zero_hertz_flutter_above_divergence_and_everything_finite() {
    // A grid velocity 2 % above divergence (288.5 m/s) is on the 10 m/s grid to 400 m/s.
    for method in ["pk", "k", "root-locus"] {
        let v = json(&[
            "flutter",
            &example("typical_section.toml"),
            "--method",
            method,
            "--velocity-max",
            "400",
            "--velocity-points",
            "40",
            "--json",
        ]);
        for p in of_kind(&v, "flutter") {
            assert!(p["frequency_hz"].as_f64().unwrap() > 1.0, "{method}: {p}");
        }
        assert_eq!(of_kind(&v, "divergence").len(), 1, "{method}: {v}");
    }
}

#[test]
fn a_sweep_that_starts_above_flutter_says_so_for_every_method() {
    for model in ["typical_section.toml", "modal_section.toml"] {
        for method in ["pk", "k", "root-locus"] {
            let v = json(&[
                "flutter",
                &example(model),
                "--method",
                method,
                "--velocity-min",
                "230",
                "--json",
            ]);
            let s = points(&v, "unstable_at_sweep_start");
            assert_eq!(s.len(), 1, "{model} {method}: {v}");
            assert_eq!(s[0]["kind"], "flutter");
            assert_eq!(s[0]["velocity_m_s"].as_f64().unwrap(), 230.0);
            assert!(s[0]["mode"].as_str().is_some_and(|m| !m.is_empty()));
            // No flutter onset inside the sweep; the divergence above it still is.
            assert!(of_kind(&v, "flutter").is_empty(), "{model} {method}: {v}");
            assert_eq!(of_kind(&v, "divergence").len(), 1, "{model} {method}: {v}");
        }
    }
}

#[test]
fn root_locus_says_it_leaves_out_structural_damping() {
    let model = edited_example_of(
        "typical_section.toml",
        "rl_damping_g",
        "structural_damping_g = 0.0",
        "structural_damping_g = 0.03",
    );
    let out = succeed(&["flutter", &model, "--method", "root-locus", "--json"]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["structural_damping_g"].as_f64().unwrap(), 0.03);
    assert_eq!(v["structural_damping_g_included"], false);
    let w = v["warnings"].as_array().unwrap();
    assert!(
        w.iter()
            .any(|w| w.as_str().unwrap().contains("structural_damping_g"))
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning") && stderr.contains("structural_damping_g"),
        "{stderr}"
    );
    // p-k includes it: the flutter speed rises with g (tests in src/flutter/unsteady_tests.rs).
    let pk = json(&["flutter", &model, "--method", "pk", "--json"]);
    assert_eq!(pk["structural_damping_g_included"], true);
    assert!(pk["warnings"].as_array().unwrap().is_empty());
}

#[test]
fn a_poor_rational_fit_is_warned_about_with_the_lag_search_suggested() {
    // One lag far above the flutter range: Roger's fit of Theodorsen's Q is then poor.
    let model = edited_example_of(
        "typical_section.toml",
        "rl_bad_lags",
        "theory = \"theodorsen\"",
        "theory = \"theodorsen\"\nrfa_lags = [8.0]",
    );
    let out = succeed(&["flutter", &model, "--method", "root-locus", "--json"]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let err = v["rfa_fit_max_relative_error"].as_f64().unwrap();
    assert!(err > 0.05, "fit error {err}");
    let w = v["warnings"].as_array().unwrap();
    assert!(
        w.iter()
            .any(|w| w.as_str().unwrap().contains("rfa_lags = \"auto\"")),
        "{w:?}"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("lag search"));
    // The default lags fit within 1 %: no warning.
    let ok = json(&[
        "flutter",
        &example("typical_section.toml"),
        "--method",
        "root-locus",
        "--json",
    ]);
    assert!(ok["warnings"].as_array().unwrap().is_empty());
}

#[test]
fn section_root_locus_out_writes_the_root_locus_table() {
    let dir = scratch("section_root_locus_out");
    succeed(&[
        "flutter",
        &example("typical_section.toml"),
        "--method",
        "root-locus",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let csv = std::fs::read_to_string(dir.join("root_locus.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.contains("eigenvalue_re_1_s") && header.contains("frequency_hz"));
    // Two branches (heave, pitch) over at least the 59 requested velocities.
    assert!(csv.lines().count() > 2 * 59);
    for name in ["root_locus.svg", "vg.svg", "vf.svg", "summary.json"] {
        assert!(dir.join(name).exists(), "{name}");
    }
}

#[test]
fn modes_lists_the_coupled_in_vacuo_modes_of_section_and_modal_models() {
    // Reference: det(K − ω² M) = 0 for the Hodges & Pierce section,
    // (ω_h² − ω²)(ω_θ² − ω²) r² − x_θ² ω⁴ = 0 with ω_h = 40, ω_θ = 100 rad/s, r² = 0.24,
    // x_θ = 0.1.
    let (wh2, wt2, r2, x) = (1600.0f64, 10000.0f64, 0.24, 0.1);
    let (a, b, c) = (r2 - x * x, -r2 * (wh2 + wt2), r2 * wh2 * wt2);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let f = |w2: f64| w2.sqrt() / std::f64::consts::TAU;
    let expected = [f((-b - disc) / (2.0 * a)), f((-b + disc) / (2.0 * a))];
    for model in ["typical_section.toml", "modal_section.toml"] {
        let v = json(&["modes", &example(model), "--json"]);
        let modes = v["modes"].as_array().unwrap();
        assert_eq!(modes.len(), 2);
        for (m, e) in modes.iter().zip(expected) {
            let got = m["frequency_hz"].as_f64().unwrap();
            assert!((got - e).abs() <= 1e-9 * e, "{model}: {got} vs {e}");
            assert_eq!(m["kind"], "elastic");
        }
        assert_eq!(modes[0]["description"], "heave");
        assert_eq!(v["shapes"].as_array().unwrap().len(), 2);
    }
    // The free-free model: its two rigid modes at exactly 0 Hz, then the elastic ones.
    let v = json(&["modes", &example("free_free_section.toml"), "--json"]);
    let modes = v["modes"].as_array().unwrap();
    let kinds: Vec<&str> = modes.iter().map(|m| m["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["rigid", "rigid", "elastic", "elastic"]);
    assert_eq!(modes[0]["frequency_hz"].as_f64().unwrap(), 0.0);
    let dir = scratch("modal_modes_out");
    succeed(&[
        "modes",
        &example("free_free_section.toml"),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(dir.join("modes.csv").exists() && dir.join("modal_shapes.csv").exists());
}
