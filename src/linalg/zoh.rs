//! Exact zero-order-hold discretization of `x' = A x + B u` (the paper's Eq 10).
//!
//! With the input held constant over a step, `x_{k+1} = Φ x_k + Γ u_k`, `Φ = e^{AΔt}`,
//! `Γ = ∫₀^Δt e^{Aτ} dτ B`. The paper writes `Γ = A⁻¹(Φ − I)B`, which fails whenever `A` is
//! singular (a rigid mode, the free fin pitch at U = 0). Here both come from one exponential of
//! the augmented matrix (Van Loan, "Computing integrals involving the matrix exponential", IEEE
//! TAC 23(3), 1978):
//!
//! `exp([[A, B], [0, 0]] Δt) = [[Φ, Γ], [0, I]]`,
//!
//! which needs no inverse. The exponential is [`crate::linalg::expm::expm`] (Higham 2005).

use faer::{Mat, MatRef};

use super::LinalgError;
use super::expm::{expm, expm_balanced};

/// The discrete-time transition of one zero-order-hold step of size `dt_s`.
#[derive(Debug, Clone)]
pub struct Discrete {
    /// `Φ = e^{AΔt}`, n × n.
    pub phi: Mat<f64>,
    /// `Γ = ∫₀^Δt e^{Aτ} dτ B`, n × m.
    pub gamma: Mat<f64>,
    /// The step, s.
    pub dt_s: f64,
}

/// The sizes `(n, m)` of `x' = A x + B u` (`A` n × n, `B` n × m) and a finite step > 0, or
/// the error of the first that fails.
fn checked_system(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    dt_s: f64,
) -> Result<(usize, usize), LinalgError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LinalgError::NotSquare {
            rows: n,
            cols: a.ncols(),
        });
    }
    if b.nrows() != n {
        return Err(LinalgError::DimensionMismatch {
            what: "rows of B",
            expected: n,
            got: b.nrows(),
        });
    }
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(LinalgError::InvalidTimeStep(dt_s));
    }
    Ok((n, b.ncols()))
}

/// `Φ` and `Γ` of `x' = A x + B u` held over `dt_s` seconds, by the augmented exponential.
pub fn discretize(a: &Mat<f64>, b: &Mat<f64>, dt_s: f64) -> Result<Discrete, LinalgError> {
    discretize_ref(a.as_ref(), b.as_ref(), dt_s)
}

/// [`discretize`] on matrix views.
pub fn discretize_ref(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    dt_s: f64,
) -> Result<Discrete, LinalgError> {
    let (n, m) = checked_system(a, b, dt_s)?;
    let aug = Mat::from_fn(n + m, n + m, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)] * dt_s,
        (true, false) => b[(i, j - n)] * dt_s,
        _ => 0.0,
    });
    let e = expm(aug.as_ref())?;
    Ok(Discrete {
        phi: e.submatrix(0, 0, n, n).to_owned(),
        gamma: e.submatrix(0, n, n, m).to_owned(),
        dt_s,
    })
}

/// The discrete-time transition of one first-order-hold step: the input varies linearly from
/// `u_k` at the start to `u_{k+1}` at the end, and
///
/// `x_{k+1} = Φ x_k + Γ₀ u_k + Γ₁ u_{k+1}`, `Γ₁ = (1/Δt) ∫₀^Δt e^{Aσ} (Δt − σ) dσ B`,
/// `Γ₀ = Γ − Γ₁`
///
/// (exact for the linear structure under a piecewise-linear input; docs/theory.md, "First-order
/// hold of the pneumatic moment"). All three from one exponential of the augmented matrix
/// (Van Loan 1978, Theorem 1):
///
/// `exp([[A Δt, B Δt, 0], [0, 0, I], [0, 0, 0]]) = [[Φ, Γ, Γ₁], [0, I, I], [0, 0, I]]`.
#[derive(Debug, Clone)]
pub struct DiscreteFirstOrder {
    /// `Φ = e^{AΔt}`, n × n.
    pub phi: Mat<f64>,
    /// `Γ = ∫₀^Δt e^{Aσ} dσ B` (the zero-order hold's), n × m.
    pub gamma: Mat<f64>,
    /// `Γ₁`, the weight of the end-of-step input, n × m.
    pub gamma1: Mat<f64>,
    /// The step, s.
    pub dt_s: f64,
}

/// `Φ`, `Γ` and `Γ₁` of `x' = A x + B u` with `u` linear over `dt_s` seconds (see
/// [`DiscreteFirstOrder`]), by the augmented exponential, balanced
/// ([`crate::linalg::expm::expm_balanced`]): the first-order hold is what runs at steps many
/// times the stiffest mode's period, where the unbalanced exponential's error, `ε ‖A Δt‖₁` of a
/// modal state space (`≈ ε ω²_max Δt`), would reach 6e-6 of the stiff modes' own transitions
/// (the clamped fin's 40 modes at 1e-4 s) and no longer be the round-off the tangent's modal
/// basis may drop ([`crate::simulate::coupled`]). (The zero-order hold's [`discretize`] is not
/// balanced: it runs within the mode limit, and its results stay those of before, bit for bit.)
pub fn discretize_first_order(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    dt_s: f64,
) -> Result<DiscreteFirstOrder, LinalgError> {
    let (n, m) = checked_system(a, b, dt_s)?;
    let size = n + 2 * m;
    let aug = Mat::from_fn(size, size, |i, j| {
        if i < n && j < n {
            a[(i, j)] * dt_s
        } else if i < n && j < n + m {
            b[(i, j - n)] * dt_s
        } else if i >= n && i < n + m && j == i + m {
            1.0
        } else {
            0.0
        }
    });
    let e = expm_balanced(aug.as_ref())?;
    Ok(DiscreteFirstOrder {
        phi: e.submatrix(0, 0, n, n).to_owned(),
        gamma: e.submatrix(0, n, n, m).to_owned(),
        gamma1: e.submatrix(0, n + m, n, m).to_owned(),
        dt_s,
    })
}

impl Discrete {
    /// State dimension n.
    pub fn n_states(&self) -> usize {
        self.phi.nrows()
    }

    /// Input dimension m.
    pub fn n_inputs(&self) -> usize {
        self.gamma.ncols()
    }

    /// One step `x_next = Φ x + Γ u`, written into `x_next` without allocating.
    ///
    /// `x` and `x_next` have length n, `u` length m; they must not alias (the borrow checker
    /// guarantees it).
    pub fn step(&self, x: &[f64], u: &[f64], x_next: &mut [f64]) -> Result<(), LinalgError> {
        let (n, m) = (self.n_states(), self.n_inputs());
        for (what, len, expected) in [
            ("state length", x.len(), n),
            ("next-state length", x_next.len(), n),
            ("input length", u.len(), m),
        ] {
            if len != expected {
                return Err(LinalgError::DimensionMismatch {
                    what,
                    expected,
                    got: len,
                });
            }
        }
        x_next.fill(0.0);
        // Column-major: accumulate column by column for contiguous access.
        for (j, &xj) in x.iter().enumerate() {
            let col = self.phi.col(j);
            for (out, &p) in x_next.iter_mut().zip(col.iter()) {
                *out += p * xj;
            }
        }
        for (j, &uj) in u.iter().enumerate() {
            let col = self.gamma.col(j);
            for (out, &g) in x_next.iter_mut().zip(col.iter()) {
                *out += g * uj;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::expm::tests::{mat, rel_err};
    use faer::linalg::solvers::Solve;

    // Reference: the paper's Eq (10), Γ = A⁻¹(Φ − I)B, valid for nonsingular A (here a damped
    // 2-DOF oscillator with two inputs, A well conditioned).
    #[test]
    fn gamma_equals_the_inverse_form_of_eq_10_for_nonsingular_a() {
        let a = mat(&[
            &[0.0, 0.0, 1.0, 0.0],
            &[0.0, 0.0, 0.0, 1.0],
            &[-400.0, 100.0, -0.8, 0.1],
            &[100.0, -900.0, 0.1, -1.2],
        ]);
        let b = mat(&[&[0.0, 0.0], &[0.0, 0.0], &[1.0, 0.5], &[-0.3, 2.0]]);
        let d = discretize(&a, &b, 1e-2).unwrap();
        let phi_minus_i = Mat::from_fn(4, 4, |i, j| d.phi[(i, j)] - f64::from(i == j));
        let reference = a.partial_piv_lu().solve(&phi_minus_i * &b);
        let err = rel_err(&d.gamma, &reference);
        assert!(err < 1e-13, "relative error {err:e}");
        let phi_ref =
            crate::linalg::expm::expm((Mat::from_fn(4, 4, |i, j| a[(i, j)] * 1e-2)).as_ref())
                .unwrap();
        assert!(rel_err(&d.phi, &phi_ref) < 1e-15);
    }

    // Reference: double integrator x'' = u (A singular, nilpotent): Φ = [[1, Δt], [0, 1]],
    // Γ = [Δt²/2, Δt] exactly.
    #[test]
    fn double_integrator_with_singular_a_has_the_closed_form_gamma() {
        let a = mat(&[&[0.0, 1.0], &[0.0, 0.0]]);
        let b = mat(&[&[0.0], &[1.0]]);
        for dt in [1e-4, 0.1, 3.0] {
            let d = discretize(&a, &b, dt).unwrap();
            assert!(rel_err(&d.phi, &mat(&[&[1.0, dt], &[0.0, 1.0]])) < 1e-15);
            let g = mat(&[&[dt * dt / 2.0], &[dt]]);
            let e0 = ((d.gamma[(0, 0)] - g[(0, 0)]) / g[(0, 0)]).abs();
            let e1 = ((d.gamma[(1, 0)] - g[(1, 0)]) / g[(1, 0)]).abs();
            assert!(e0 < 1e-14 && e1 < 1e-14, "Δt = {dt}: {e0:e}, {e1:e}");
        }
    }

    // Reference: unit-step response of x'' + 2ζω x' + ω² x = u from rest (any vibration text,
    // e.g. Meirovitch, Elements of Vibration Analysis, §3): x(t) = [1 − e^{−ζωt}(cos ω_d t +
    // ζω/ω_d sin ω_d t)]/ω², x'(t) = e^{−ζωt} sin(ω_d t)/ω_d, ω_d = ω√(1−ζ²). Γ is that
    // response at t = Δt (Φ·0 + Γ·1).
    #[test]
    fn damped_oscillator_step_response_matches_the_closed_form_at_dt() {
        let (omega, zeta) = (2.0 * std::f64::consts::PI * 25.0, 0.05);
        let a = mat(&[&[0.0, 1.0], &[-omega * omega, -2.0 * zeta * omega]]);
        let b = mat(&[&[0.0], &[1.0]]);
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        for dt in [1e-4, 1e-3, 0.013] {
            let d = discretize(&a, &b, dt).unwrap();
            let decay = (-zeta * omega * dt).exp();
            let x = (1.0 - decay * ((wd * dt).cos() + zeta * omega / wd * (wd * dt).sin()))
                / (omega * omega);
            let v = decay * (wd * dt).sin() / wd;
            let mut next = [0.0; 2];
            d.step(&[0.0, 0.0], &[1.0], &mut next).unwrap();
            let ex = ((next[0] - x) / x).abs();
            let ev = ((next[1] - v) / v).abs();
            // x(Δt) ~ Δt²/2 for small Δt is computed in closed form by cancellation 1 − (1 − ...),
            // which loses ~ log10(1/(ω Δt)²) digits in the reference itself.
            // At Δt = 0.013 (‖AΔt‖₁ ≈ 320, six squarings) the small displacement entry of Γ
            // (~1/ω²) carries ~1e-13 of the squaring error of the larger velocity entry.
            let ref_digits_lost = (1.0 / (omega * dt).powi(2)).max(1.0);
            assert!(ex < 2e-13 * ref_digits_lost, "Δt = {dt}: x error {ex:e}");
            assert!(ev < 2e-13, "Δt = {dt}: v error {ev:e}");
        }
    }

    // Reference: the semigroup property: Φ(2Δt) = Φ(Δt)², Γ(2Δt) = Φ(Δt)Γ(Δt) + Γ(Δt); on a
    // singular A (a free rigid pitch coupled to an elastic mode).
    #[test]
    fn two_steps_compose_into_one_double_step() {
        let a = mat(&[
            &[0.0, 0.0, 1.0, 0.0],
            &[0.0, 0.0, 0.0, 1.0],
            &[0.0, 50.0, 0.0, 0.0],
            &[0.0, -2500.0, 0.0, -3.0],
        ]);
        let b = mat(&[&[0.0], &[0.0], &[4.0], &[-1.0]]);
        let dt = 2e-3;
        let one = discretize(&a, &b, dt).unwrap();
        let two = discretize(&a, &b, 2.0 * dt).unwrap();
        let phi2 = &one.phi * &one.phi;
        let gamma2 = &(&one.phi * &one.gamma) + &one.gamma;
        let ep = rel_err(&two.phi, &phi2);
        let eg = rel_err(&two.gamma, &gamma2);
        assert!(ep < 1e-13 && eg < 1e-13, "Φ {ep:e}, Γ {eg:e}");
    }

    // Reference: the double integrator x'' = u under the linear input u(s) = u₀ + (u₁ − u₀) s/Δt,
    // integrated by hand: x(Δt) = u₀ Δt²/2 + (u₁ − u₀) Δt²/6, x'(Δt) = (u₀ + u₁) Δt/2, so
    // Γ₁ = [Δt²/6, Δt/2]; and Φ, Γ equal the zero-order hold's.
    #[test]
    fn first_order_hold_of_the_double_integrator_has_the_closed_form_gamma1() {
        let a = mat(&[&[0.0, 1.0], &[0.0, 0.0]]);
        let b = mat(&[&[0.0], &[1.0]]);
        for dt in [1e-4, 0.1, 3.0] {
            let f = discretize_first_order(a.as_ref(), b.as_ref(), dt).unwrap();
            let z = discretize(&a, &b, dt).unwrap();
            assert!(rel_err(&f.phi, &z.phi) < 1e-15);
            assert!(rel_err(&f.gamma, &z.gamma) < 1e-14);
            let g1 = mat(&[&[dt * dt / 6.0], &[dt / 2.0]]);
            assert!(rel_err(&f.gamma1, &g1) < 1e-14, "Δt = {dt}");
        }
    }

    // Reference: the damped oscillator x'' + 2ζω x' + ω² x = u under the ramp u(s) = s/Δt from
    // rest; its closed-form response (the integral of the step response of Meirovitch §3):
    // x(t) = [t − 2ζ/ω + e^{−ζωt}((2ζ/ω) cos ω_d t + ((2ζ² − 1)/ω_d) sin ω_d t)]/(ω² Δt),
    // which is Γ₁ (the ramp's end value is the input at the step end) at t = Δt. Also at
    // ωΔt ≫ 1 (Δt = 20 periods), where the first-order hold must stay exact.
    #[test]
    fn first_order_hold_gamma1_is_the_closed_form_ramp_response_of_an_oscillator() {
        let (omega, zeta) = (2.0 * std::f64::consts::PI * 25.0, 0.05);
        let a = mat(&[&[0.0, 1.0], &[-omega * omega, -2.0 * zeta * omega]]);
        let b = mat(&[&[0.0], &[1.0]]);
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        for dt in [1e-3, 0.013, 0.8] {
            let f = discretize_first_order(a.as_ref(), b.as_ref(), dt).unwrap();
            let t = dt;
            let decay = (-zeta * omega * t).exp();
            let x = (t - 2.0 * zeta / omega
                + decay
                    * (2.0 * zeta / omega * (wd * t).cos()
                        + (2.0 * zeta * zeta - 1.0) / wd * (wd * t).sin()))
                / (omega * omega * dt);
            // x' of the ramp response is the step response x_step(t)/Δt.
            let v = (1.0 - decay * ((wd * t).cos() + zeta * omega / wd * (wd * t).sin()))
                / (omega * omega * dt);
            // `Γ₁` is the response to the ramp u(s) = s/Δt (Γ₀ = Γ − Γ₁ to 1 − s/Δt).
            let ex = (f.gamma1[(0, 0)] - x).abs() / x.abs();
            let ev = (f.gamma1[(1, 0)] - v).abs() / v.abs();
            // The closed forms cancel (t − 2ζ/ω + …) for small ωΔt: ~ 1/(ωΔt)³ of the digits.
            let lost = (1.0 / (omega * dt).powi(3)).max(1.0);
            assert!(ex < 1e-12 * lost, "Δt = {dt}: x {ex:e}");
            assert!(ev < 1e-12 * lost, "Δt = {dt}: v {ev:e}");
        }
    }

    #[test]
    fn first_order_hold_of_a_stiff_badly_scaled_oscillator_is_exact_to_round_off_of_its_scale() {
        // Reference: the closed-form transition of the damped oscillator `x'' + 2ζω x' + ω² x =
        // u` at ω = 1.2e5 rad/s, ζ = 0.03, Δt = 1e-4 s (ω Δt = 12, a stiff mode twelve radians
        // per step, as the clamped fin's 40th mode at 1e-4 s): `Φ = e^{-ζωt}[[cos + ζω/ω_d sin,
        // sin/ω_d], [−ω²/ω_d sin, cos − ζω/ω_d sin]]`. In the balanced units (x ω against x')
        // every entry is O(1); the unbalanced exponential (‖A Δt‖₁ ≈ ω² Δt = 1.4e6) misses them
        // by 5.6e-7 (measured), the balanced one by 4.4e-16: it must be exact to 1e-13.
        let (w, z, dt) = (1.2e5f64, 0.03f64, 1e-4f64);
        let a = mat(&[&[0.0, 1.0], &[-w * w, -2.0 * z * w]]);
        let b = mat(&[&[0.0], &[1.0]]);
        let f = discretize_first_order(a.as_ref(), b.as_ref(), dt).unwrap();
        let wd = w * (1.0 - z * z).sqrt();
        let (sn, cs) = (wd * dt).sin_cos();
        let e = (-z * w * dt).exp();
        let exact = [
            [e * (cs + z * w / wd * sn), e * sn / wd],
            [-e * w * w / wd * sn, e * (cs - z * w / wd * sn)],
        ];
        // Entry (i, j) in the balanced units (x measured as ω x): times ω^(j − i).
        let unit = |i: usize, j: usize| w.powi(j as i32 - i as i32);
        let plain =
            crate::linalg::expm::expm(Mat::from_fn(2, 2, |i, j| a[(i, j)] * dt).as_ref()).unwrap();
        let (mut worst, mut worst_plain) = (0.0f64, 0.0f64);
        for i in 0..2 {
            for j in 0..2 {
                let err = (f.phi[(i, j)] - exact[i][j]).abs() * unit(i, j);
                worst = worst.max(err);
                worst_plain = worst_plain.max((plain[(i, j)] - exact[i][j]).abs() * unit(i, j));
            }
        }
        println!("balanced: {worst:.1e}, unbalanced: {worst_plain:.1e}");
        assert!(worst < 1e-13, "{worst:e}");
        // Γ = A⁻¹ (Φ − I) b (A is nonsingular here): `[(1 − Φ₀₀)/ω², Φ₀₁]`.
        let g = [(1.0 - exact[0][0]) / (w * w), exact[0][1]];
        assert!(
            (f.gamma[(0, 0)] - g[0]).abs() * w * w < 1e-13,
            "{:e}",
            f.gamma[(0, 0)]
        );
        assert!(
            (f.gamma[(1, 0)] - g[1]).abs() * w < 1e-13,
            "{:e}",
            f.gamma[(1, 0)]
        );
    }

    #[test]
    fn step_rejects_wrong_lengths_and_discretize_rejects_bad_steps() {
        let a = mat(&[&[0.0, 1.0], &[-1.0, 0.0]]);
        let b = mat(&[&[0.0], &[1.0]]);
        let d = discretize(&a, &b, 0.1).unwrap();
        let mut out = [0.0; 3];
        assert!(matches!(
            d.step(&[0.0, 0.0], &[1.0], &mut out),
            Err(LinalgError::DimensionMismatch { .. })
        ));
        assert_eq!(
            discretize(&a, &b, 0.0).unwrap_err(),
            LinalgError::InvalidTimeStep(0.0)
        );
        assert!(matches!(
            discretize(&a, &mat(&[&[1.0]]), 0.1),
            Err(LinalgError::DimensionMismatch { .. })
        ));
    }
}
