//! The matrix exponential `e^A` of a dense real matrix.
//!
//! Algorithm: Padé scaling and squaring with the degree selection of N. J. Higham, "The scaling
//! and squaring method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4),
//! 1179-1193 (2005), Algorithm 2.3 (the algorithm of MATLAB's `expm` since R2006). For
//! `‖A‖₁ ≤ θ_m` the diagonal Padé approximant `r_m` of degree m ∈ {3, 5, 7, 9} is used directly;
//! otherwise `A` is scaled by `2^{-s}` so that `‖A/2^s‖₁ ≤ θ₁₃` and `r₁₃(A/2^s)^{2^s}` is returned.
//! The θ_m are Higham's Table 2.3 bounds that keep the backward error below the unit roundoff
//! 2⁻⁵³; the Padé coefficients are Higham's Eq (2.4) (`b_k = (2m−k)! m! / ((2m)! k! (m−k)!)`,
//! scaled to integers).
//!
//! This is the exponential behind the exact discrete-time transition of the paper's Eq (10)
//! (see [`crate::linalg::zoh`]). It allocates (a handful of n × n temporaries) and is meant to be
//! called once per time step size, not inside a time-marching loop.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};

use super::LinalgError;

/// Higham (2005) Table 2.3: largest ‖A‖₁ for which the degree-m Padé approximant is accurate to
/// unit roundoff, m = 3, 5, 7, 9, 13.
const THETA_3: f64 = 1.495_585_217_958_292e-2;
const THETA_5: f64 = 2.539_398_330_063_23e-1;
const THETA_7: f64 = 9.504_178_996_162_932e-1;
const THETA_9: f64 = 2.097_847_961_257_068e0;
const THETA_13: f64 = 5.371_920_351_148_152e0;

/// Padé coefficients b_0..b_m of Higham (2005) Eq (2.4) for m = 3, 5, 7, 9, 13.
const PADE_3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const PADE_5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const PADE_7: [f64; 8] = [
    17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
];
const PADE_9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const PADE_13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// Operator 1-norm (largest absolute column sum).
pub fn norm_1(a: MatRef<'_, f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `Σ c_k M_k` over same-shaped matrices, plus `c_I · I`.
fn combine(terms: &[(f64, &Mat<f64>)], identity_coeff: f64, n: usize) -> Mat<f64> {
    Mat::from_fn(n, n, |i, j| {
        let mut v = if i == j { identity_coeff } else { 0.0 };
        for (c, m) in terms {
            v += c * m[(i, j)];
        }
        v
    })
}

/// `e^A` for a square real matrix, by Higham's (2005) Padé scaling and squaring.
///
/// ```
/// use faer::Mat;
/// let a = Mat::from_fn(1, 1, |_, _| 1.0);
/// let e = pneuflutter::linalg::expm::expm(a.as_ref()).unwrap();
/// assert!((e[(0, 0)] - std::f64::consts::E).abs() < 1e-15);
/// ```
pub fn expm(a: MatRef<'_, f64>) -> Result<Mat<f64>, LinalgError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LinalgError::NotSquare {
            rows: n,
            cols: a.ncols(),
        });
    }
    for j in 0..n {
        for i in 0..n {
            if !a[(i, j)].is_finite() {
                return Err(LinalgError::NonFinite { row: i, col: j });
            }
        }
    }
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let norm = norm_1(a);
    let a = a.to_owned();
    let a2 = &a * &a;
    for (theta, coeffs) in [
        (THETA_3, &PADE_3[..]),
        (THETA_5, &PADE_5[..]),
        (THETA_7, &PADE_7[..]),
        (THETA_9, &PADE_9[..]),
    ] {
        if norm <= theta {
            return pade_low(&a, &a2, coeffs, norm);
        }
    }
    // Scale so that ‖A/2^s‖₁ ≤ θ₁₃ (the exponent is small and positive here: norm > θ₉).
    let s = (norm / THETA_13).log2().ceil().max(0.0) as i32;
    let scale = 0.5_f64.powi(s);
    let a = Mat::from_fn(n, n, |i, j| a[(i, j)] * scale);
    let a2 = Mat::from_fn(n, n, |i, j| a2[(i, j)] * scale * scale);
    let mut r = pade_13(&a, &a2, norm * scale)?;
    for _ in 0..s {
        r = &r * &r;
    }
    Ok(r)
}

/// `e^A` computed as `S e^{S⁻¹ A S} S⁻¹` with `S` the balancing diagonal of [`balance`] (powers
/// of two: the similarity and its undoing are exact). Scaling and squaring bounds the error by
/// `ε ‖A‖₁` of the matrix it is given; for a badly scaled `A` — a modal state space, whose
/// rate rows carry `ω²` and its displacement rows 1 — the unbalanced norm is `≈ ω²_max Δt`
/// where the balanced one is `≈ ω_max Δt` (2.2e6 against 17 for the clamped fin's 40 modes at
/// Δt = 1e-4 s), and the stiff modes' entries of `e^A` carry that larger error relative to
/// their own scale (6e-6 of their blocks in the modal basis, against 2e-14 balanced).
pub fn expm_balanced(a: MatRef<'_, f64>) -> Result<Mat<f64>, LinalgError> {
    if a.nrows() != a.ncols() {
        return expm(a);
    }
    let s = balance(a);
    let n = a.nrows();
    let balanced = Mat::from_fn(n, n, |i, j| a[(i, j)] * s[j] / s[i]);
    let e = expm(balanced.as_ref())?;
    Ok(Mat::from_fn(n, n, |i, j| e[(i, j)] * s[i] / s[j]))
}

/// The diagonal `s` (powers of 2) that balances `S⁻¹ A S`: each state's row and column of
/// off-diagonal entries of similar size (Parlett and Reinsch's iteration, 1-norms; a row or
/// column of zeros keeps its 1).
pub fn balance(a: MatRef<'_, f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut s = vec![1.0; n];
    for _ in 0..64 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in (0..n).filter(|&j| j != i) {
                c += (a[(j, i)] * s[i] / s[j]).abs();
                r += (a[(i, j)] * s[j] / s[i]).abs();
            }
            if !(c > 0.0 && r > 0.0 && c.is_finite() && r.is_finite()) {
                continue;
            }
            let mut f = 1.0;
            let (mut cf, mut rf) = (c, r);
            while cf < 0.5 * rf {
                f *= 2.0;
                cf *= 2.0;
                rf *= 0.5;
            }
            while cf >= 2.0 * rf {
                f *= 0.5;
                cf *= 0.5;
                rf *= 2.0;
            }
            if cf + rf < 0.95 * (c + r) {
                s[i] *= f;
                converged = false;
            }
        }
        if converged {
            break;
        }
    }
    s
}

/// Degree-m Padé approximant for m ≤ 9: `U = A Σ_{odd k} b_k A^{k−1}`, `V = Σ_{even k} b_k A^k`,
/// `r_m = (V − U)⁻¹ (V + U)`.
fn pade_low(a: &Mat<f64>, a2: &Mat<f64>, b: &[f64], norm_1: f64) -> Result<Mat<f64>, LinalgError> {
    let n = a.nrows();
    let m = b.len() - 1;
    // Even powers A^0 (implicit), A^2, A^4, ..., A^{m-1}.
    let mut powers: Vec<Mat<f64>> = vec![a2.clone()];
    while 2 * (powers.len() + 1) < m {
        let next = powers.last().expect("powers starts with A^2") * a2;
        powers.push(next);
    }
    let odd: Vec<(f64, &Mat<f64>)> = powers
        .iter()
        .enumerate()
        .map(|(k, p)| (b[2 * k + 3], p))
        .collect();
    let even: Vec<(f64, &Mat<f64>)> = powers
        .iter()
        .enumerate()
        .map(|(k, p)| (b[2 * k + 2], p))
        .collect();
    let u = a * combine(&odd, b[1], n);
    let v = combine(&even, b[0], n);
    solve_pade(&u, &v, norm_1)
}

/// Degree-13 Padé approximant with Higham's (2005) Eq (2.5) evaluation (6 products + 1 solve).
fn pade_13(a: &Mat<f64>, a2: &Mat<f64>, norm_1: f64) -> Result<Mat<f64>, LinalgError> {
    let n = a.nrows();
    let b = &PADE_13;
    let a4 = a2 * a2;
    let a6 = &a4 * a2;
    let inner_u = &a6 * combine(&[(b[13], &a6), (b[11], &a4), (b[9], a2)], 0.0, n);
    let u = a * combine(
        &[(1.0, &inner_u), (b[7], &a6), (b[5], &a4), (b[3], a2)],
        b[1],
        n,
    );
    let inner_v = &a6 * combine(&[(b[12], &a6), (b[10], &a4), (b[8], a2)], 0.0, n);
    let v = combine(
        &[(1.0, &inner_v), (b[6], &a6), (b[4], &a4), (b[2], a2)],
        b[0],
        n,
    );
    solve_pade(&u, &v, norm_1)
}

/// `(V − U)⁻¹ (V + U)` by LU with partial pivoting.
fn solve_pade(u: &Mat<f64>, v: &Mat<f64>, norm_1: f64) -> Result<Mat<f64>, LinalgError> {
    let n = u.nrows();
    let q = Mat::from_fn(n, n, |i, j| v[(i, j)] - u[(i, j)]);
    let p = Mat::from_fn(n, n, |i, j| v[(i, j)] + u[(i, j)]);
    let r = q.partial_piv_lu().solve(&p);
    if (0..n).all(|j| (0..n).all(|i| r[(i, j)].is_finite())) {
        Ok(r)
    } else {
        Err(LinalgError::SingularPadeDenominator { norm_1 })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A matrix from row slices (shared by the linalg tests).
    pub(crate) fn mat(rows: &[&[f64]]) -> Mat<f64> {
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    }

    /// Normwise relative error ‖X − R‖₁ / ‖R‖₁.
    pub(crate) fn rel_err(x: &Mat<f64>, r: &Mat<f64>) -> f64 {
        let d = Mat::from_fn(r.nrows(), r.ncols(), |i, j| x[(i, j)] - r[(i, j)]);
        norm_1(d.as_ref()) / norm_1(r.as_ref())
    }

    /// Largest entrywise relative error over the nonzero entries of R.
    fn max_entry_rel_err(x: &Mat<f64>, r: &Mat<f64>) -> f64 {
        let mut e: f64 = 0.0;
        for j in 0..r.ncols() {
            for i in 0..r.nrows() {
                if r[(i, j)] != 0.0 {
                    e = e.max(((x[(i, j)] - r[(i, j)]) / r[(i, j)]).abs());
                } else {
                    e = e.max(x[(i, j)].abs());
                }
            }
        }
        e
    }

    // Reference: e^{[[0, w], [−w, 0]]} = [[cos w, sin w], [−sin w, cos w]] (the rotation group);
    // w = 0.01 hits the m = 3 branch, 0.2 → m = 5, 0.9 → m = 7, 2 → m = 9, 3 and 100 → m = 13
    // with scaling (s = 0 and s = 5).
    #[test]
    fn rotation_generator_gives_the_closed_form_rotation_every_pade_degree() {
        for w in [0.01, 0.2, 0.9, 2.0, 3.0, 100.0] {
            let e = expm(mat(&[&[0.0, w], &[-w, 0.0]]).as_ref()).unwrap();
            let r = mat(&[&[w.cos(), w.sin()], &[-w.sin(), w.cos()]]);
            let err = rel_err(&e, &r);
            // Large w: the reference itself carries cos/sin argument rounding ~ w·ε.
            let tol = 2e-14 * w.max(1.0);
            assert!(err < tol, "w = {w}: relative error {err:e}");
        }
    }

    // Reference: for the nilpotent shift N (ones on the superdiagonal, 4 × 4) and t = 3,
    // e^{tN} = I + tN + t²N²/2 + t³N³/6 exactly (N⁴ = 0); entries 1, 3, 4.5, 4.5 are exact in f64.
    #[test]
    fn nilpotent_jordan_block_gives_the_exact_terminating_series() {
        let t = 3.0;
        let a = Mat::from_fn(4, 4, |i, j| if j == i + 1 { t } else { 0.0 });
        let e = expm(a.as_ref()).unwrap();
        let coeff = [1.0, t, t * t / 2.0, t * t * t / 6.0];
        let r = Mat::from_fn(4, 4, |i, j| if j >= i { coeff[j - i] } else { 0.0 });
        let err = max_entry_rel_err(&e, &r);
        assert!(err < 1e-14, "entrywise relative error {err:e}");
    }

    // Reference: [[a, 1], [0, a]] = aI + N with N² = 0, so e^A = e^a [[1, 1], [0, 1]].
    #[test]
    fn defective_two_by_two_gives_e_to_the_a_times_the_unit_shear() {
        for a in [-4.0, 0.5, 7.0] {
            let e = expm(mat(&[&[a, 1.0], &[0.0, a]]).as_ref()).unwrap();
            let ea = f64::exp(a);
            let r = mat(&[&[ea, ea], &[0.0, ea]]);
            let err = max_entry_rel_err(&e, &r);
            assert!(err < 1e-13, "a = {a}: entrywise relative error {err:e}");
        }
    }

    // Reference: Moler & Van Loan, "Nineteen dubious ways to compute the exponential of a
    // matrix, twenty-five years later", SIAM Rev. 45(1) (2003), example A = [[−49, 24], [−64, 31]].
    // A = V diag(−1, −17) V⁻¹ with V = [[1, 3], [2, 4]], V⁻¹ = [[−2, 3/2], [1, −1/2]], so
    // e^A = [[−2e⁻¹ + 3e⁻¹⁷, 3/2 e⁻¹ − 3/2 e⁻¹⁷], [−4e⁻¹ + 4e⁻¹⁷, 3e⁻¹ − 2e⁻¹⁷]].
    #[test]
    fn moler_van_loan_example_matches_its_exact_exponential() {
        let e = expm(mat(&[&[-49.0, 24.0], &[-64.0, 31.0]]).as_ref()).unwrap();
        let (e1, e17) = (f64::exp(-1.0), f64::exp(-17.0));
        let r = mat(&[
            &[-2.0 * e1 + 3.0 * e17, 1.5 * e1 - 1.5 * e17],
            &[-4.0 * e1 + 4.0 * e17, 3.0 * e1 - 2.0 * e17],
        ]);
        let err = max_entry_rel_err(&e, &r);
        assert!(err < 1e-13, "entrywise relative error {err:e}");
    }

    /// Exact unimodular V = [[2, 1, 0], [1, 1, 0], [0, 1, 1]] and its integer inverse.
    fn unimodular_v() -> (Mat<f64>, Mat<f64>) {
        let v = mat(&[&[2.0, 1.0, 0.0], &[1.0, 1.0, 0.0], &[0.0, 1.0, 1.0]]);
        let v_inv = mat(&[&[1.0, -1.0, 0.0], &[-1.0, 2.0, 0.0], &[1.0, -2.0, 1.0]]);
        (v, v_inv)
    }

    fn v_diag_vinv(d: [f64; 3]) -> Mat<f64> {
        let (v, v_inv) = unimodular_v();
        let vd = Mat::from_fn(3, 3, |i, j| v[(i, j)] * d[j]);
        &vd * &v_inv
    }

    // Reference: A = V diag(λ) V⁻¹ with the exact integer V above (det V = 1) and dyadic λ, so A
    // is exact in f64; e^A = V diag(e^λ) V⁻¹ (the reference carries only a few ulp of rounding).
    #[test]
    fn diagonalizable_three_by_three_matches_v_exp_lambda_v_inverse() {
        let (v, v_inv) = unimodular_v();
        assert_eq!(&v * &v_inv, Mat::<f64>::identity(3, 3));
        for lambda in [[-1.0, 0.5, -3.0], [2.0, -0.25, 1.5], [-20.0, -0.5, -8.0]] {
            let a = v_diag_vinv(lambda);
            let e = expm(a.as_ref()).unwrap();
            let r = v_diag_vinv(lambda.map(f64::exp));
            let err = rel_err(&e, &r);
            assert!(err < 1e-13, "λ = {lambda:?}: relative error {err:e}");
        }
    }

    // Reference: upper-triangular stiff A = [[−1, 1], [0, −1000]]: e^A = [[e⁻¹, (e⁻¹ − e⁻¹⁰⁰⁰)/999],
    // [0, e⁻¹⁰⁰⁰ (= 0 in f64)]]. ‖A‖₁ = 1001 → s = 8 squarings. And a growing
    // [[10, 1], [0, 30]]: [[e¹⁰, (e³⁰ − e¹⁰)/20], [0, e³⁰]].
    #[test]
    fn large_norm_stiff_cases_exercise_scaling_and_squaring() {
        let e = expm(mat(&[&[-1.0, 1.0], &[0.0, -1000.0]]).as_ref()).unwrap();
        let e1 = f64::exp(-1.0);
        let r = mat(&[&[e1, e1 / 999.0], &[0.0, 0.0]]);
        let err = rel_err(&e, &r);
        assert!(err < 1e-13, "stiff decaying: relative error {err:e}");
        assert!(e[(1, 1)].abs() < 1e-300);

        let e = expm(mat(&[&[10.0, 1.0], &[0.0, 30.0]]).as_ref()).unwrap();
        let (e10, e30) = (f64::exp(10.0), f64::exp(30.0));
        let r = mat(&[&[e10, (e30 - e10) / 20.0], &[0.0, e30]]);
        let err = max_entry_rel_err(&e, &r);
        assert!(err < 1e-13, "growing: entrywise relative error {err:e}");
    }

    #[test]
    fn non_square_and_non_finite_inputs_are_reported() {
        assert_eq!(
            expm(Mat::<f64>::zeros(2, 3).as_ref()),
            Err(LinalgError::NotSquare { rows: 2, cols: 3 })
        );
        let mut a = Mat::<f64>::zeros(2, 2);
        a[(1, 0)] = f64::NAN;
        assert_eq!(
            expm(a.as_ref()),
            Err(LinalgError::NonFinite { row: 1, col: 0 })
        );
    }
}
