//! Tests of the Floquet tools against exact answers.

use std::f64::consts::TAU;

use faer::Mat;

use super::*;
use crate::linalg::expm::expm;

/// Right-hand side `f(t, x, ẋ)` of an ODE.
type Rhs<'a> = &'a dyn Fn(f64, &[f64], &mut [f64]);

/// Classical fourth-order Runge–Kutta over `[t0, t0 + span]` in `n` equal steps.
fn rk4(f: Rhs<'_>, t0: f64, span: f64, n: usize, x: &mut [f64]) {
    let m = x.len();
    let h = span / n as f64;
    let (mut k1, mut k2, mut k3, mut k4, mut y) = (
        vec![0.0; m],
        vec![0.0; m],
        vec![0.0; m],
        vec![0.0; m],
        vec![0.0; m],
    );
    for s in 0..n {
        let t = t0 + s as f64 * h;
        f(t, x, &mut k1);
        for i in 0..m {
            y[i] = x[i] + 0.5 * h * k1[i];
        }
        f(t + 0.5 * h, &y, &mut k2);
        for i in 0..m {
            y[i] = x[i] + 0.5 * h * k2[i];
        }
        f(t + 0.5 * h, &y, &mut k3);
        for i in 0..m {
            y[i] = x[i] + h * k3[i];
        }
        f(t + h, &y, &mut k4);
        for i in 0..m {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

fn mat_vec(a: &Mat<f64>, x: &[f64], out: &mut [f64]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = (0..x.len()).map(|j| a[(i, j)] * x[j]).sum();
    }
}

fn linear_map(a: &Mat<f64>) -> impl Fn(&[f64], &mut [f64]) -> Result<(), String> + Sync + '_ {
    move |x, out| {
        mat_vec(a, x, out);
        Ok(())
    }
}

fn max_rel_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let scale = (0..a.nrows())
        .flat_map(|i| (0..a.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| b[(i, j)].abs())
        .fold(0.0, f64::max);
    (0..a.nrows())
        .flat_map(|i| (0..a.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| (a[(i, j)] - b[(i, j)]).abs())
        .fold(0.0, f64::max)
        / scale
}

/// Two damped oscillators `(ζ, f_n)` in physical coordinates `x = D z` with very different
/// scales (`D = diag(scales)`), so `A = D A_z D⁻¹` is badly scaled.
fn two_oscillators(modes: [(f64, f64); 2], scales: &[f64; 4]) -> Mat<f64> {
    let mut az = Mat::<f64>::zeros(4, 4);
    for (k, &(zeta, f_n)) in modes.iter().enumerate() {
        let w = TAU * f_n;
        let r = 2 * k;
        az[(r, r + 1)] = 1.0;
        az[(r + 1, r)] = -w * w;
        az[(r + 1, r + 1)] = -2.0 * zeta * w;
    }
    Mat::from_fn(4, 4, |i, j| scales[i] * az[(i, j)] / scales[j])
}

/// (a) LTI system over one period: the monodromy is `e^{AT}`, so `μ = e^{λT}` with
/// `λ = −ζω ± iω√(1 − ζ²)` (Floquet theory for constant coefficients, Nayfeh & Balachandran
/// 1995, ch. 3). Mode 2 (13 Hz) is above `f_p/2 = 12.5` Hz and must fold to `f_p − f_d`.
#[test]
fn lti_multipliers_are_exponentials_of_eigenvalues() {
    let modes = [(0.03, 5.0), (0.1, 13.0)];
    let scales = [1e-4, 1e-2, 1e-6, 1e-3];
    let period = 0.04;
    // e^{AT} = D e^{A_z T} D⁻¹ (the exponential of the well-scaled A_z is accurate to round-off).
    let az = two_oscillators(modes, &[1.0; 4]);
    let phi_z = expm(Mat::from_fn(4, 4, |i, j| az[(i, j)] * period).as_ref()).unwrap();
    let phi = Mat::from_fn(4, 4, |i, j| scales[i] * phi_z[(i, j)] / scales[j]);
    let x_star = [0.0; 4];
    let m = monodromy(linear_map(&phi), &x_star, &scales, 1e-3).unwrap();
    let m_par = monodromy_par(linear_map(&phi), &x_star, &scales, 1e-3).unwrap();
    assert_eq!(m, m_par, "parallel columns must equal the serial ones");
    assert!(max_rel_diff(&m, &phi) < 1e-12);

    let mu = multipliers(m.as_ref(), period).unwrap();
    assert_eq!(mu.len(), 4);
    let mut worst: f64 = 0.0;
    for (k, &(zeta, f_n)) in modes.iter().enumerate() {
        let w = TAU * f_n;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let exact = (-zeta * w * period).exp();
        let exact_mu = (exact * (wd * period).cos(), exact * (wd * period).sin());
        let fd = wd / TAU;
        let folded = if fd > 12.5 { 25.0 - fd } else { fd };
        // Mode 1 (lighter damping) has the larger modulus and comes first.
        let got = mu[2 * k];
        assert_eq!(got.kind, MultiplierKind::ComplexPair);
        worst = worst
            .max((got.modulus - exact).abs() / exact)
            .max(
                (got.re - exact_mu.0)
                    .abs()
                    .max((got.im.abs() - exact_mu.1.abs()).abs())
                    / exact,
            )
            .max((got.frequency_hz - folded).abs() / folded)
            .max((got.exponent_per_s + zeta * w).abs() / (zeta * w));
        assert_eq!(mu[2 * k + 1].modulus, got.modulus);
        if k == 0 {
            // Below f_p/2 the equivalent damping ratio is the modal one.
            let z = got.damping_ratio.unwrap();
            worst = worst.max((z - zeta).abs() / zeta);
        }
    }
    println!("LTI multipliers: worst relative error {worst:.2e}");
    assert!(worst < 1e-10, "worst {worst:e}");

    let report = floquet_report(m.as_ref(), period).unwrap();
    assert!(report.stable);
    assert_eq!(report.departure, Departure::ComplexPair);
    assert!((report.frequency_hz - 5.0 * (1.0f64 - 0.03 * 0.03).sqrt()).abs() < 1e-9);
}

/// (b) Piecewise-constant periodic system `x' = A₁x` for τ₁, then `A₂x` for τ₂ (a PWM-like
/// switch): the monodromy is exactly `e^{A₂τ₂} e^{A₁τ₁}` (the transition matrix is the product
/// of the constant-coefficient ones). Compared with central differences of the exact map and of
/// an RK4 map (16 000 steps: RK4's own error, O(h⁴), dominates).
#[test]
fn piecewise_constant_monodromy_is_product_of_exponentials() {
    // An oscillator with a first-order "gas" state feeding it; stiffness and gas time constant
    // switch with the valve.
    let sys = |k: f64, tau_gas: f64| {
        Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 1) => 1.0,
            (1, 0) => -k,
            (1, 1) => -0.8,
            (1, 2) => 3.0,
            (2, 0) => -0.5,
            (2, 2) => -1.0 / tau_gas,
            _ => 0.0,
        })
    };
    let (a1, a2) = (sys(40.0, 0.2), sys(55.0, 0.05));
    let (t1, t2) = (0.3, 0.5);
    let scaled =
        |a: &Mat<f64>, t: f64| expm(Mat::from_fn(3, 3, |i, j| a[(i, j)] * t).as_ref()).unwrap();
    let exact = &scaled(&a2, t2) * &scaled(&a1, t1);

    let x_star = [0.0; 3];
    let scales = [1.0; 3];
    let m_exact_map = monodromy(linear_map(&exact), &x_star, &scales, 1e-2).unwrap();
    let e_exact = max_rel_diff(&m_exact_map, &exact);

    let rk4_map = |x: &[f64], out: &mut [f64]| -> Result<(), String> {
        out.copy_from_slice(x);
        let f1 = |_: f64, y: &[f64], d: &mut [f64]| mat_vec(&a1, y, d);
        let f2 = |_: f64, y: &[f64], d: &mut [f64]| mat_vec(&a2, y, d);
        rk4(&f1, 0.0, t1, 6000, out);
        rk4(&f2, t1, t2, 10000, out);
        Ok(())
    };
    // Linear map: any h works; a nonzero x* checks the differencing is about x*.
    let m_rk4 = monodromy(rk4_map, &[0.3, -1.0, 2.0], &scales, 1e-3).unwrap();
    let e_rk4 = max_rel_diff(&m_rk4, &exact);
    println!("piecewise monodromy: exact map {e_exact:.2e}, RK4 map {e_rk4:.2e}");
    assert!(e_exact < 1e-12, "{e_exact:e}");
    assert!(e_rk4 < 1e-10, "{e_rk4:e}");

    // The multipliers agree too.
    let (me, mr) = (
        multipliers(exact.as_ref(), t1 + t2).unwrap(),
        multipliers(m_rk4.as_ref(), t1 + t2).unwrap(),
    );
    for (p, q) in me.iter().zip(&mr) {
        assert!((p.re - q.re).abs() < 1e-10 && (p.im - q.im).abs() < 1e-10);
    }
}

/// Period map of the damped Mathieu equation `x'' + c x' + (δ + ε cos t) x = 0` over `T = 2π`
/// (RK4, 2000 steps).
fn mathieu_map(
    c: f64,
    delta: f64,
    eps: f64,
) -> impl Fn(&[f64], &mut [f64]) -> Result<(), String> + Sync {
    move |x, out| {
        out.copy_from_slice(x);
        let f = |t: f64, y: &[f64], d: &mut [f64]| {
            d[0] = y[1];
            d[1] = -c * y[1] - (delta + eps * t.cos()) * y[0];
        };
        rk4(&f, 0.0, TAU, 2000, out);
        Ok(())
    }
}

fn mathieu_report(c: f64, delta: f64, eps: f64) -> FloquetReport {
    let m = monodromy(mathieu_map(c, delta, eps), &[0.0, 0.0], &[1.0, 1.0], 1e-3).unwrap();
    floquet_report(m.as_ref(), TAU).unwrap()
}

/// (c1) Abel–Liouville identity: `det M = exp(∫₀ᵀ tr A dt) = exp(−cT)` for the damped Mathieu
/// equation (`tr A = −c`), independent of δ and ε (Liouville's formula; Nayfeh & Balachandran
/// 1995, ch. 3), so the product of the multipliers is `e^{−2πc}`.
#[test]
fn mathieu_determinant_obeys_abel_liouville() {
    let mut worst: f64 = 0.0;
    for &(c, delta, eps) in &[(0.1, 0.4, 0.3), (0.05, 0.25, 0.2), (0.2, 1.3, 0.8)] {
        let m = monodromy(mathieu_map(c, delta, eps), &[0.1, -0.2], &[1.0, 1.0], 1e-3).unwrap();
        let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
        let exact = (-c * TAU).exp();
        let mu = multipliers(m.as_ref(), TAU).unwrap();
        let prod = if mu[0].kind == MultiplierKind::ComplexPair {
            mu[0].modulus * mu[0].modulus
        } else {
            mu[0].re * mu[1].re
        };
        worst = worst
            .max((det - exact).abs() / exact)
            .max((prod - exact).abs() / exact);
    }
    println!("Mathieu det M vs exp(-cT): worst relative error {worst:.2e}");
    assert!(worst < 1e-9, "{worst:e}");
}

/// (c2) First instability tongue of the undamped Mathieu equation `x'' + (δ + ε cos t) x = 0`:
/// transition curves `δ = 1/4 ± ε/2 − ε²/8 ∓ ε³/32 + O(ε⁴)` (Rand, *Lecture Notes on Nonlinear
/// Vibrations*, Cornell, chapter on Mathieu's equation; to first order Nayfeh & Mook,
/// *Nonlinear Oscillations* (1979), ch. 5: `δ = 1/4 ± ε/2`). Inside, a multiplier leaves
/// through −1 (period doubling, response at half the forcing frequency); outside, both
/// multipliers sit on the unit circle.
#[test]
fn mathieu_first_tongue_leaves_through_minus_one() {
    let eps = 0.1;
    let inside = mathieu_report(0.0, 0.25, eps);
    assert!(!inside.stable);
    assert_eq!(inside.departure, Departure::MinusOne);
    assert!((inside.frequency_hz - 0.5 / TAU).abs() < 1e-12, "f_p/2");
    for delta in [0.15, 0.35] {
        let r = mathieu_report(0.0, delta, eps);
        assert!(
            (r.largest_modulus - 1.0).abs() < 1e-8,
            "on the unit circle: {}",
            r.largest_modulus
        );
        assert_eq!(r.departure, Departure::ComplexPair);
    }
    let unstable = |delta: f64| mathieu_report(0.0, delta, eps).largest_modulus > 1.0 + 1e-7;
    let bisect = |mut lo: f64, mut hi: f64| {
        // `lo` stable, `hi` unstable (or reversed).
        let lo_unstable = unstable(lo);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if unstable(mid) == lo_unstable {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let lower = bisect(0.15, 0.25);
    let upper = bisect(0.35, 0.25);
    let exact_lower = 0.25 - eps / 2.0 - eps * eps / 8.0 + eps.powi(3) / 32.0;
    let exact_upper = 0.25 + eps / 2.0 - eps * eps / 8.0 - eps.powi(3) / 32.0;
    println!(
        "Mathieu tongue ε = {eps}: lower {lower:.9} (series {exact_lower:.9}), upper {upper:.9} \
         (series {exact_upper:.9})"
    );
    // The series' next term is O(ε⁴) (ε⁴/384 ≈ 2.6e-7; measured differences 2.8e-7, 2.4e-7).
    assert!(
        (lower - exact_lower).abs() < 1e-6,
        "{lower} vs {exact_lower}"
    );
    assert!(
        (upper - exact_upper).abs() < 1e-6,
        "{upper} vs {exact_upper}"
    );
    // First-order estimate 1/4 ± ε/2 within O(ε²).
    assert!((lower - 0.2).abs() < 2e-3 && (upper - 0.3).abs() < 2e-3);
    // Period doubling at the boundary itself: just inside, the multiplier is real negative.
    let r = mathieu_report(0.0, lower + 1e-4, eps);
    assert_eq!(r.departure, Departure::MinusOne);
}

/// The map, its fixed point and the Jacobian there.
type Henon = (
    Box<dyn Fn(&[f64], &mut [f64]) -> Result<(), String> + Sync>,
    [f64; 2],
    Mat<f64>,
);

/// The Hénon map `(x, y) ↦ (1 − a x² + y, b x)` has the fixed points
/// `x = (−(1 − b) ± √((1 − b)² + 4a)) / (2a)`, `y = b x` (Hénon, Commun. Math. Phys. 50, 1976)
/// and Jacobian `[[−2ax, 1], [b, 0]]`.
fn henon(a: f64, b: f64) -> Henon {
    let x = (-(1.0 - b) + ((1.0 - b).powi(2) + 4.0 * a).sqrt()) / (2.0 * a);
    let jac = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 0) => -2.0 * a * x,
        (0, 1) => 1.0,
        (1, 0) => b,
        _ => 0.0,
    });
    (
        Box::new(move |p: &[f64], out: &mut [f64]| {
            out[0] = 1.0 - a * p[0] * p[0] + p[1];
            out[1] = b * p[0];
            Ok(())
        }),
        [x, b * x],
        jac,
    )
}

/// (d) Shooting on a nonlinear map with a known fixed point: a stable one (a = 0.2, multipliers
/// 0.372 and −0.807) by iteration and by Newton, and the unstable saddle of the classical Hénon
/// map (a = 1.4, b = 0.3) by Newton only (iteration wanders off onto the attractor).
#[test]
fn shooting_finds_stable_and_unstable_fixed_points() {
    let scales = [1.0, 1.0];
    let (f, xs, jac) = henon(0.2, 0.3);
    let start = [xs[0] + 0.2, xs[1] - 0.1];
    for method in [
        ShootingMethod::Iteration,
        ShootingMethod::Newton,
        ShootingMethod::Auto,
    ] {
        let opts = ShootingOptions {
            method,
            tol: 1e-12,
            ..Default::default()
        };
        let orbit = find_periodic_orbit(&f, &start, &scales, &opts).unwrap();
        let err = (orbit.x[0] - xs[0]).abs().max((orbit.x[1] - xs[1]).abs());
        println!(
            "Hénon a = 0.2, {method:?}: error {err:.1e}, {} iterations, {} Newton steps, {} evaluations",
            orbit.iterations, orbit.newton_steps, orbit.map_evaluations
        );
        assert!(err < 1e-11, "{method:?}: {err:e}");
    }
    // Multipliers at the fixed point match the analytic Jacobian's eigenvalues.
    let m = monodromy(&f, &xs, &scales, 1e-5).unwrap();
    let exact = multipliers(jac.as_ref(), 1.0).unwrap();
    let got = multipliers(m.as_ref(), 1.0).unwrap();
    for (p, q) in exact.iter().zip(&got) {
        assert_eq!(p.kind, q.kind);
        assert!((p.re - q.re).abs() < 1e-9);
    }
    assert_eq!(got[0].kind, MultiplierKind::RealNegative);

    let (f, xs, _) = henon(1.4, 0.3);
    let start = [xs[0] + 0.05, xs[1] + 0.05];
    let it = find_periodic_orbit(
        &f,
        &start,
        &scales,
        &ShootingOptions {
            method: ShootingMethod::Iteration,
            max_iterations: 200,
            ..Default::default()
        },
    );
    assert!(
        matches!(it, Err(FloquetError::NotConverged { .. })),
        "{it:?}"
    );
    for par in [false, true] {
        let opts = ShootingOptions {
            tol: 1e-12,
            ..Default::default()
        };
        let orbit = if par {
            find_periodic_orbit_par(&f, &start, &scales, &opts).unwrap()
        } else {
            find_periodic_orbit(&f, &start, &scales, &opts).unwrap()
        };
        let err = (orbit.x[0] - xs[0]).abs().max((orbit.x[1] - xs[1]).abs());
        println!(
            "Hénon a = 1.4 (saddle), Auto, par = {par}: error {err:.1e}, {} Newton steps",
            orbit.newton_steps
        );
        assert!(err < 1e-11);
        assert_eq!(orbit.converged_by, ShootingMethod::Newton);
        let report = floquet_report(
            monodromy(&f, &orbit.x, &scales, 1e-5).unwrap().as_ref(),
            1.0,
        )
        .unwrap();
        assert!(!report.stable);
        assert_eq!(report.departure, Departure::MinusOne);
    }
}

/// Newton with the exact Jacobian: the saddle of the classical Hénon map (a = 1.4, b = 0.3,
/// closed-form fixed point and Jacobian `[[−2a x, 1], [b, 0]]`) found to round-off, each
/// Jacobian counted as one evaluation; a Jacobian of the wrong size is an error.
#[test]
fn shooting_with_the_exact_jacobian_finds_the_henon_saddle() {
    let (a, b) = (1.4, 0.3);
    let (f, xs, _) = henon(a, b);
    let jac = |p: &[f64]| -> Result<Mat<f64>, String> {
        Ok(Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => -2.0 * a * p[0],
            (0, 1) => 1.0,
            (1, 0) => b,
            _ => 0.0,
        }))
    };
    let start = [xs[0] + 0.05, xs[1] + 0.05];
    let opts = ShootingOptions {
        method: ShootingMethod::Newton,
        tol: 1e-12,
        ..Default::default()
    };
    let orbit = find_periodic_orbit_with_jacobian(&f, jac, &start, &[1.0, 1.0], &opts).unwrap();
    let err = (orbit.x[0] - xs[0]).abs().max((orbit.x[1] - xs[1]).abs());
    assert!(err < 1e-12, "{err:e}");
    assert_eq!(orbit.converged_by, ShootingMethod::Newton);
    // Per Newton step one Jacobian and at least one trial point, plus the initial point.
    assert!(orbit.map_evaluations <= 1 + orbit.newton_steps * 13);
    assert!(orbit.map_evaluations > 2 * orbit.newton_steps);
    let fd = find_periodic_orbit(&f, &start, &[1.0, 1.0], &opts).unwrap();
    assert!(fd.map_evaluations >= orbit.map_evaluations + 2 * fd.newton_steps);
    let wrong = |_: &[f64]| -> Result<Mat<f64>, String> { Ok(Mat::zeros(3, 2)) };
    assert!(matches!(
        find_periodic_orbit_with_jacobian(&f, wrong, &start, &[1.0, 1.0], &opts),
        Err(FloquetError::DimensionMismatch { .. })
    ));
}

/// Newton shooting on a forced, damped Duffing oscillator's period map (no closed form): the
/// orbit found is a fixed point to the tolerance and its multipliers obey Abel–Liouville
/// (`μ₁μ₂ = e^{−cT}`), with very different state scales.
#[test]
fn shooting_on_forced_duffing_period_map() {
    let (c, beta, force, w) = (0.3, 5.0, 0.8, 1.3);
    let period = TAU / w;
    // States scaled: x in metres ~1e-4, v ~1e-3 (the equation is written in units of 1e-4 m).
    let s = 1e-4;
    let map = move |x: &[f64], out: &mut [f64]| -> Result<(), String> {
        let mut y = [x[0] / s, x[1] / s];
        let f = |t: f64, y: &[f64], d: &mut [f64]| {
            d[0] = y[1];
            d[1] = -c * y[1] - y[0] - beta * y[0].powi(3) + force * (w * t).cos();
        };
        rk4(&f, 0.0, period, 1000, &mut y);
        out[0] = y[0] * s;
        out[1] = y[1] * s;
        Ok(())
    };
    let scales = [1e-4, 1e-4];
    let orbit =
        find_periodic_orbit(&map, &[0.0, 0.0], &scales, &ShootingOptions::default()).unwrap();
    assert!(orbit.residual < 1e-9);
    let m = monodromy(&map, &orbit.x, &scales, 1e-6).unwrap();
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let exact = (-c * period).exp();
    println!(
        "Duffing orbit: {:?}, det M rel. error {:.1e}, {} evaluations",
        orbit.converged_by,
        (det - exact).abs() / exact,
        orbit.map_evaluations
    );
    assert!((det - exact).abs() / exact < 1e-7);
    assert!(floquet_report(m.as_ref(), period).unwrap().stable);
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let id = |x: &[f64], y: &mut [f64]| -> Result<(), String> {
        y.copy_from_slice(x);
        Ok(())
    };
    assert!(matches!(
        monodromy(id, &[], &[], 1e-6),
        Err(FloquetError::EmptyState)
    ));
    assert!(matches!(
        monodromy(id, &[1.0, 2.0], &[1.0], 1e-6),
        Err(FloquetError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        monodromy(id, &[f64::NAN], &[1.0], 1e-6),
        Err(FloquetError::NonFinite { .. })
    ));
    assert!(matches!(
        monodromy(id, &[1.0], &[0.0], 1e-6),
        Err(FloquetError::InvalidScale { index: 0, .. })
    ));
    assert!(matches!(
        monodromy(id, &[1.0], &[1.0], -1.0),
        Err(FloquetError::InvalidStep(_))
    ));
    let failing =
        |_: &[f64], _: &mut [f64]| -> Result<(), String> { Err("simulation diverged".into()) };
    let e = monodromy(failing, &[1.0], &[1.0], 1e-6).unwrap_err();
    assert!(e.to_string().contains("simulation diverged"), "{e}");
    let nan = |_: &[f64], y: &mut [f64]| -> Result<(), String> {
        y[0] = f64::INFINITY;
        Ok(())
    };
    assert!(matches!(
        monodromy(nan, &[1.0], &[1.0], 1e-6),
        Err(FloquetError::MapNonFinite { .. })
    ));
    let m = Mat::<f64>::zeros(2, 3);
    assert!(matches!(
        multipliers(m.as_ref(), 1.0),
        Err(FloquetError::NotSquare { .. })
    ));
    let m = Mat::<f64>::zeros(0, 0);
    assert!(matches!(
        multipliers(m.as_ref(), 1.0),
        Err(FloquetError::EmptyState)
    ));
    let m = Mat::<f64>::identity(2, 2);
    assert!(matches!(
        multipliers(m.as_ref(), 0.0),
        Err(FloquetError::InvalidPeriod(_))
    ));
    let m = Mat::from_fn(1, 1, |_, _| f64::NAN);
    assert!(matches!(
        multipliers(m.as_ref(), 1.0),
        Err(FloquetError::NonFiniteMatrix { .. })
    ));
    // μ = 0 (a map that forgets its state): exponent −∞, no damping ratio, no panic.
    let m = Mat::<f64>::zeros(1, 1);
    let mu = multipliers(m.as_ref(), 1.0).unwrap();
    assert_eq!(mu[0].exponent_per_s, f64::NEG_INFINITY);
    assert_eq!(mu[0].damping_ratio, None);
    // The identity map: every point is fixed; Newton's M − I is singular but the start converges.
    let orbit = find_periodic_orbit(id, &[1.0], &[1.0], &ShootingOptions::default()).unwrap();
    assert_eq!(orbit.residual, 0.0);
    // x ↦ x + 1 has no fixed point.
    let shift = |x: &[f64], y: &mut [f64]| -> Result<(), String> {
        y[0] = x[0] + 1.0;
        Ok(())
    };
    let e = find_periodic_orbit(
        shift,
        &[0.0],
        &[1.0],
        &ShootingOptions {
            max_iterations: 10,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, FloquetError::NotConverged { .. }), "{e}");
    assert!(matches!(
        find_periodic_orbit(
            id,
            &[0.0],
            &[1.0],
            &ShootingOptions {
                tol: 0.0,
                ..Default::default()
            }
        ),
        Err(FloquetError::InvalidOption(_))
    ));
}
