//! The full missile (`examples/full_missile.toml`, `[structure.missile]`): its modes, the
//! clamped-fin limit of a rigid, fixed body, and the short period against the classical
//! rigid-missile estimate from the aerodynamic derivatives of the same piston-theory model.

mod common;
use common::*;

use pneuflutter::model::{StructureSpec, load};
use pneuflutter::system::{AeroelasticSystem, BuiltStructure};

/// `modes` lists 13 modes: 3 rigid (body heave and pitch, the fin rigid pitch), the first
/// elastic one the body bending at 28 Hz ± 2 %, the movable fin's first bending at 233 Hz ± 2 %
/// (the paper's reference missile).
#[test]
fn the_reference_missile_has_the_papers_modes() {
    let v = json(&["modes", &example("full_missile.toml"), "--json"]);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 13);
    let rigid: Vec<&str> = modes
        .iter()
        .filter(|m| m["kind"] == "rigid")
        .map(|m| m["description"].as_str().unwrap())
        .collect();
    assert_eq!(
        rigid,
        ["body rigid heave", "body rigid pitch", "fin rigid pitch"]
    );
    let first_elastic = modes.iter().find(|m| m["kind"] == "elastic").unwrap();
    assert_eq!(first_elastic["description"], "first body bending");
    let f1 = first_elastic["frequency_hz"].as_f64().unwrap();
    assert!((f1 - 28.0).abs() < 0.02 * 28.0, "body bending {f1} Hz");
    let fin = modes
        .iter()
        .find(|m| m["description"] == "movable fin first bending")
        .unwrap();
    let f = fin["frequency_hz"].as_f64().unwrap();
    assert!((f - 233.0).abs() < 0.02 * 233.0, "fin bending {f} Hz");
}

/// The clamped fin's fin on a body 1e5 times heavier and stiffer than a missile's, its hinge
/// at the body's centre of mass and a body too thin to lift: the fin's elastic modes and its
/// linear flutter on a hinge spring are the clamped fin's (the limit of a rigid, fixed body).
#[test]
fn a_rigid_heavy_body_gives_the_clamped_fin() {
    let clamped = std::fs::read_to_string(example("clamped_fin.toml")).unwrap();
    let fin_table = |key: &str| -> String {
        clamped
            .lines()
            .find(|l| l.starts_with(key))
            .unwrap_or_else(|| panic!("clamped_fin.toml has {key}"))
            .to_string()
    };
    let mut text = String::from(
        "[model]\nname = \"clamped limit\"\n\n[structure.missile]\nmodes = 7\ndamping_ratio = 0.03\n\n\
         [structure.missile.body]\nlength_m = 2.0\ndiameter_m = 1.0e-4\nnose_length_m = 0.1\n\
         stations_m = [0.0, 2.0]\nbending_stiffness_n_m2 = [1.0e11, 1.0e11]\n\
         mass_per_length_kg_m = [1.0e4, 1.0e4]\nelements = 20\n\n\
         [structure.missile.movable_fin]\nroot_leading_edge_station_m = 0.975\n",
    );
    for key in [
        "root_chord_m",
        "tip_chord_m",
        "span_m",
        "thickness_root_m",
        "hinge_chord_fraction",
        "mesh_span",
        "mesh_chord",
    ] {
        text += &fin_table(key);
        text.push('\n');
    }
    text += "\n[structure.missile.movable_fin.material]\nyoungs_modulus_pa = 71.0e9\npoisson_ratio = 0.33\ndensity_kg_m3 = 2800.0\n\n";
    let rest = &clamped[clamped.find("[aerodynamics]").unwrap()..];
    text += rest;
    let dir = scratch("clamped_limit");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("model.toml");
    std::fs::write(&path, text).unwrap();
    let path = path.to_str().unwrap();

    let fin = json(&["modes", &example("clamped_fin.toml"), "--json"]);
    let missile = json(&["modes", path, "--json"]);
    let fin_modes = fin["modes"].as_array().unwrap();
    let elastic: Vec<&serde_json::Value> = missile["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["kind"] == "elastic")
        .collect();
    for (k, f) in fin_modes
        .iter()
        .filter(|m| m["kind"] == "elastic")
        .enumerate()
    {
        let (a, b) = (
            f["frequency_hz"].as_f64().unwrap(),
            elastic[k]["frequency_hz"].as_f64().unwrap(),
        );
        assert!(
            (a - b).abs() < 1e-5 * a,
            "mode {k}: clamped {a} Hz, missile {b} Hz"
        );
        assert_eq!(
            elastic[k]["description"].as_str().unwrap(),
            format!("movable fin {}", f["description"].as_str().unwrap())
        );
    }
    for k in ["50", "150"] {
        let flutter = |model: &str| -> (f64, f64) {
            let v = json(&["flutter", model, "--pitch-stiffness", k, "--json"]);
            let f = v["flutter"]
                .as_array()
                .unwrap()
                .iter()
                .find(|c| c["kind"] == "flutter")
                .unwrap_or_else(|| panic!("{model}: a flutter crossing at K = {k}: {v}"))
                .clone();
            (
                f["velocity_m_s"].as_f64().unwrap(),
                f["frequency_hz"].as_f64().unwrap(),
            )
        };
        let (uc, fc) = flutter(&example("clamped_fin.toml"));
        let (um, fm) = flutter(path);
        assert!(
            (uc - um).abs() < 1e-3 * uc,
            "K = {k}: clamped {uc} m/s, missile {um} m/s"
        );
        assert!(
            (fc - fm).abs() < 1e-3 * fc,
            "K = {k}: clamped {fc} Hz, missile {fm} Hz"
        );
    }
}

/// Second area moments of a fin planform about the station `x0` (fin coordinates offset by
/// `station`), by a fine midpoint rule over the trapezoid: `(∫dA, ∫(x−x0)dA, ∫(x−x0)²dA)`.
fn planform_moments(p: &pneuflutter::geometry::Planform, station: f64, x0: f64) -> [f64; 3] {
    let n = 400;
    let mut m = [0.0; 3];
    for i in 0..n {
        let eta = (i as f64 + 0.5) / n as f64;
        let y = eta * p.span_m;
        let (x_le, c) = (p.leading_edge_x(y), p.chord(y));
        for j in 0..n {
            let x = station + x_le + (j as f64 + 0.5) / n as f64 * c - x0;
            let da = c / n as f64 * p.span_m / n as f64;
            m[0] += da;
            m[1] += x * da;
            m[2] += x * x * da;
        }
    }
    m
}

/// The short period of the missile at 1300 m/s (movable fin held by a stiff spring) against
/// the classical rigid-missile estimate: heave and pitch of a rigid body of the half model's
/// mass and inertia under piston-theory lift `(4q/M) α dA` on each fin and slender-body lift
/// `2 q (½ dS/dx) α dx` on the nose, with the local angle of attack
/// `α = θ + (x − x_cg) θ'/U − h'/U` (the static derivative C_mα from `Σ∫(x − x_cg)`, the
/// damping C_mq from `Σ∫(x − x_cg)²`; Etkin, "Dynamics of Atmospheric Flight", 1972, §8.6,
/// in dimensional form). With the body and the fins made 1000 times stiffer the finite-element
/// model is the rigid missile and must agree to 0.1 % in frequency (measured 1.3e-4); the
/// reference missile's flexibility (a 28 Hz body, fins bending at 52 Hz) lowers the static
/// margin and so the frequency, by 21 % (measured 4.39 vs 5.60 Hz).
#[test]
fn the_short_period_matches_the_rigid_missile_estimate() {
    let stiff = edited_example_of(
        "full_missile.toml",
        "stiff_missile",
        "bending_stiffness_n_m2 = [6.1e5, 6.1e5, 6.1e5]",
        "bending_stiffness_n_m2 = [6.1e8, 6.1e8, 6.1e8]",
    );
    let text = std::fs::read_to_string(&stiff).unwrap();
    std::fs::write(
        &stiff,
        text.replace("youngs_modulus_pa = 71.0e9", "youngs_modulus_pa = 71.0e12"),
    )
    .unwrap();
    let (f_rigid, f_rigid_est, z_rigid, z_rigid_est) = short_period(&stiff);
    assert!(
        (f_rigid - f_rigid_est).abs() < 1e-3 * f_rigid_est,
        "rigid missile: short period {f_rigid} Hz, estimate {f_rigid_est} Hz"
    );
    assert!(
        (z_rigid - z_rigid_est).abs() < 0.02 * z_rigid_est,
        "rigid missile: damping ratio {z_rigid}, estimate {z_rigid_est}"
    );
    let (f, f_est, ..) = short_period(&example("full_missile.toml"));
    assert!(
        f < f_est && f > 0.7 * f_est && (f - 4.5).abs() < 0.1 * 4.5,
        "reference missile: short period {f} Hz (paper about 4.5 Hz), rigid estimate {f_est} Hz"
    );
}

/// The finite-element short period at 1300 m/s and the rigid estimate: (f, f_est, ζ, ζ_est).
fn short_period(path: &str) -> (f64, f64, f64, f64) {
    let model = load(std::path::Path::new(path)).unwrap();
    let sys = AeroelasticSystem::build(&model, Some(1.0e4)).unwrap();
    let u = 1300.0;
    let (ss, aero) = sys.state_space_at(u).unwrap();
    let ev = ss.a.eigenvalues().unwrap();
    let sp = ev
        .iter()
        .filter(|l| l.im > 0.0 && l.im < std::f64::consts::TAU * 20.0)
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .expect("a short-period root below 20 Hz");

    let BuiltStructure::Missile(mm) = &sys.structure else {
        panic!("a missile")
    };
    let StructureSpec::Missile(spec) = &model.structure else {
        panic!("a missile")
    };
    let (m, i, x_cg) = (
        mm.layout.half_model_mass_kg,
        mm.layout.half_model_pitch_inertia_kg_m2,
        mm.layout.center_of_mass_station_m,
    );
    let atm = model.flight.atmosphere;
    let (q, mach) = (0.5 * atm.density_kg_m3 * u * u, aero.mach);
    // Lift per unit angle of attack and q: A0 = Σ∫c, A1 = Σ∫c(x − x_cg), A2 = Σ∫c(x − x_cg)².
    let mut a = [0.0; 3];
    for f in std::iter::once(&spec.movable_fin).chain(spec.fixed_fin.as_ref()) {
        let pm = planform_moments(&f.fin.planform, f.root_leading_edge_station_m, x_cg);
        for k in 0..3 {
            a[k] += 4.0 / mach * pm[k];
        }
    }
    let n = 20_000;
    let l = spec.body.nose_length_m;
    for s in 0..n {
        let x = (s as f64 + 0.5) * l / n as f64;
        let c = 2.0 * 0.5 * spec.body.area_slope_at(x) * l / n as f64;
        let d = x - x_cg;
        a[0] += c;
        a[1] += c * d;
        a[2] += c * d * d;
    }
    // y = [h', θ, θ']: m h'' = q(A0 θ + A1 θ'/U − A0 h'/U), I θ'' = −q(A1 θ + A2 θ'/U − A1 h'/U).
    let rigid = faer::Mat::<f64>::from_fn(3, 3, |r, c| match (r, c) {
        (0, 0) => -q * a[0] / (m * u),
        (0, 1) => q * a[0] / m,
        (0, 2) => q * a[1] / (m * u),
        (1, 2) => 1.0,
        (2, 0) => q * a[1] / (i * u),
        (2, 1) => -q * a[1] / i,
        (2, 2) => -q * a[2] / (i * u),
        _ => 0.0,
    });
    let est = rigid
        .eigenvalues()
        .unwrap()
        .into_iter()
        .find(|l| l.im > 0.0)
        .expect("a statically stable missile oscillates");
    let zeta = |l: &faer::c64| -l.re / l.norm();
    (
        sp.im / std::f64::consts::TAU,
        est.im / std::f64::consts::TAU,
        zeta(sp),
        zeta(&est),
    )
}

/// The missile's neutral translations: its heave and the steady pull-up (two), none for the
/// clamped fin (`StateSpace::neutral_directions`, docs/theory.md §10).
#[test]
fn a_free_free_missile_has_two_neutral_translations() {
    for (name, expected) in [("full_missile.toml", 2), ("clamped_fin.toml", 0)] {
        let model = load(std::path::Path::new(&example(name))).unwrap();
        let sys = AeroelasticSystem::build(&model, Some(0.0)).unwrap();
        let ss = sys.time_state_space(1300.0).unwrap();
        let w = ss.neutral_directions();
        assert_eq!(w.len(), expected, "{name}");
        for v in &w {
            // A w stays in span(W), C w = 0.
            let m = v.len();
            let av: Vec<f64> = (0..m)
                .map(|i| (0..m).map(|j| ss.a[(i, j)] * v[j]).sum())
                .collect();
            let in_span: Vec<f64> = w.iter().fold(av.clone(), |mut r, q| {
                let c: f64 = q.iter().zip(&av).map(|(a, b)| a * b).sum();
                r.iter_mut().zip(q).for_each(|(x, a)| *x -= c * a);
                r
            });
            let scale = av.iter().fold(1.0f64, |s, x| s.max(x.abs()));
            assert!(in_span.iter().all(|x| x.abs() < 1e-9 * scale));
            for r in 0..ss.c.nrows() {
                let cv: f64 = (0..m).map(|j| ss.c[(r, j)] * v[j]).sum();
                assert!(cv.abs() < 1e-12);
            }
        }
    }
}

/// The paper's DC 50 % flutter of the movable fin, about 1400 m/s (± 5 %), by all three
/// criteria, which agree to 1 % (docs/calibration.md, "The full missile": Floquet 1374.0,
/// paper 1371.0, damping 1373.4 m/s, all at 188 Hz).
#[test]
fn the_three_criteria_find_the_papers_missile_flutter() {
    let mut found = Vec::new();
    for criterion in ["floquet", "paper", "damping"] {
        let v = json(&[
            "boundary",
            &example("full_missile.toml"),
            "--dc",
            "50",
            "--criterion",
            criterion,
            "--no-friction",
            "--json",
        ]);
        let b = &v["boundary"][0];
        let u = b["flutter_velocity_m_s"]
            .as_f64()
            .unwrap_or_else(|| panic!("{criterion}: a boundary: {b}"));
        let f = b["frequency_hz"].as_f64().unwrap();
        assert!((u - 1400.0).abs() < 0.05 * 1400.0, "{criterion}: {u} m/s");
        assert!((f - 188.0).abs() < 5.0, "{criterion}: {f} Hz");
        found.push(u);
    }
    let (lo, hi) = found
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &u| (a.min(u), b.max(u)));
    assert!(hi - lo < 0.01 * lo, "criteria disagree: {found:?}");
}

/// `simulate` on the missile (the paper's Fig 10 at 1300 m/s, DC 50 %): the body's heave and
/// pitch are in the history, and the fin-root angle's three oscillations are measured: a short
/// period of about 4.5 Hz, the 25 Hz saw tooth, and a fin-pitch component in 100-400 Hz.
#[test]
fn simulate_reports_the_missiles_three_oscillations() {
    let dir = scratch("missile_fig10");
    succeed(&[
        "simulate",
        &example("full_missile.toml"),
        "--velocity",
        "1300",
        "--dc",
        "50",
        "--no-friction",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let csv = std::fs::read_to_string(dir.join("time_history.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.ends_with("xi_13,body_heave_m,body_pitch_deg"),
        "{header}"
    );
    let o: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("oscillations.json")).unwrap())
            .unwrap();
    let f = |name: &str| {
        o.as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap()["frequency_hz"]
            .as_f64()
            .unwrap()
    };
    assert!((f("short period") - 4.5).abs() < 0.3, "{o}");
    assert!((f("pneumatic") - 25.0).abs() < 0.01);
    assert!((100.0..400.0).contains(&f("fin pitch")));
}

/// Missile keys are checked with their names: a station table that does not start at the nose,
/// a hinge key on the fixed fin, a fin whose root runs off the body.
#[test]
fn missile_keys_are_validated_with_their_names() {
    let cases = [
        (
            "stations_m = [0.0, 0.6, 4.0]",
            "stations_m = [0.1, 0.6, 4.0]",
            "structure.missile.body.stations_m",
        ),
        (
            "thickness_root_m = 0.008",
            "thickness_root_m = 0.008\nhinge_chord_fraction = 0.3",
            "structure.missile.fixed_fin.hinge_chord_fraction",
        ),
        (
            "root_leading_edge_station_m = 3.42",
            "root_leading_edge_station_m = 3.9",
            "structure.missile.fixed_fin.root_leading_edge_station_m",
        ),
    ];
    for (i, (from, to, key)) in cases.iter().enumerate() {
        let path = edited_example_of("full_missile.toml", &format!("missile_key_{i}"), from, to);
        let e = failure(&["modes", &path]);
        assert!(e.contains(key), "{key}: {e}");
    }
}

/// DC 0 on the missile: the vented equilibrium's stability excludes the neutral translations'
/// zero eigenvalues, and with both cylinders at ambient pressure (almost no pneumatic
/// stiffness) it lies within 1 % of the free-pitch root-locus flutter (1214.4 vs 1212.0 m/s).
#[test]
fn the_vented_missile_flutters_as_its_free_pitch_linear_system() {
    let v = json(&[
        "boundary",
        &example("full_missile.toml"),
        "--dc",
        "0",
        "--no-friction",
        "--json",
    ]);
    let u0 = v["boundary"][0]["flutter_velocity_m_s"].as_f64().unwrap();
    let lin = json(&["flutter", &example("full_missile.toml"), "--json"]);
    let ul = lin["flutter"][0]["velocity_m_s"].as_f64().unwrap();
    assert!(
        (u0 - ul).abs() < 0.01 * ul,
        "DC 0 {u0} m/s, free-pitch linear {ul} m/s"
    );
}

/// Fig 11's mechanism (docs/calibration.md, "The full missile"): with f_p raised from 25 to
/// 28 Hz, the body-bending frequency, the saw tooth falls as 1/f_p (each half-cycle fills the
/// cylinder for 1/(2 f_p)), and the reference body's bending barely changes it: the canard's
/// loads bend the 97 kg half body by about 4e-5 rad at the hinge. Reference: the same missile
/// with a rigid body (EI × 1000, bending at 880 Hz), whose saw tooth is the actuator's and the
/// fin's alone. At both frequencies the flexible body's pneumatic component (1300 m/s, DC 50 %)
/// is within 1 % of the rigid body's, and amplitude × f_p is the same within 1 %.
#[test]
fn the_body_bending_barely_changes_the_saw_tooth() {
    let text = std::fs::read_to_string(example("full_missile.toml")).unwrap();
    let set = |text: &str, key: &str, value: &str| -> String {
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{key} =")))
            .unwrap_or_else(|| panic!("full_missile.toml sets {key}"));
        text.replacen(line, &format!("{key} = {value}"), 1)
    };
    let ripple = |tag: &str, rigid: bool, pwm_hz: f64| -> f64 {
        let mut t = set(&text, "pwm_frequency_hz", &pwm_hz.to_string());
        if rigid {
            t = set(&t, "bending_stiffness_n_m2", "[6.1e8, 6.1e8, 6.1e8]");
        }
        let dir = scratch(tag);
        std::fs::create_dir_all(&dir).unwrap();
        let model = dir.join("model.toml");
        std::fs::write(&model, t).unwrap();
        let out = dir.join("out");
        succeed(&[
            "simulate",
            model.to_str().unwrap(),
            "--velocity",
            "1300",
            "--dc",
            "50",
            "--no-friction",
            "--out",
            out.to_str().unwrap(),
        ]);
        let o: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("oscillations.json")).unwrap())
                .unwrap();
        let pn = o
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == "pneumatic")
            .unwrap_or_else(|| panic!("{tag}: a pneumatic component: {o}"));
        assert!((pn["frequency_hz"].as_f64().unwrap() - pwm_hz).abs() < 0.05);
        pn["amplitude_deg"].as_f64().unwrap()
    };
    let mut per_fp = Vec::new();
    for pwm_hz in [25.0, 28.0] {
        let flexible = ripple(&format!("missile_ripple_{pwm_hz}"), false, pwm_hz);
        let rigid = ripple(&format!("missile_ripple_rigid_{pwm_hz}"), true, pwm_hz);
        assert!(
            (flexible / rigid - 1.0).abs() < 0.01,
            "f_p {pwm_hz} Hz: flexible {flexible}°, rigid body {rigid}°"
        );
        per_fp.push(rigid * pwm_hz);
    }
    assert!(
        (per_fp[1] / per_fp[0] - 1.0).abs() < 0.01,
        "amplitude × f_p: {per_fp:?} °/s"
    );
}
