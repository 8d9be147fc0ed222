//! Normal modes of the constrained structure: the generalized symmetric eigenproblem of Eq (1)
//! without damping and external forces, `K φ = ω² M φ`, solved by a shifted-inverse Cholesky
//! reduction (Bathe, "Finite Element Procedures", §10.2.5 and §11.2): with a shift σ > 0,
//! `K + σM = R Rᵀ`, the symmetric eigenproblem `R⁻¹ M R⁻ᵀ v = μ v` has `μ = 1/(ω² + σ)`, and
//! `φ = R⁻ᵀ v / √μ` is mass-normalized (`φᵀ M φ = 1`).
//!
//! Why not the plain reduction `M = L Lᵀ`, eigen of `L⁻¹ K L⁻ᵀ`: a symmetric eigen solver is
//! accurate to `ε ‖·‖` in absolute terms, and for thin Mindlin plates the highest `ω²` (rotary
//! inertia `ρh³/12` against shear stiffness `kGh`) is 10⁹-10¹⁰ times the lowest; on a 16 × 16
//! Leissa plate the plain reduction returned negative `ω²` for the fundamental mode. In the
//! inverted form the wanted modes are the *largest* `μ`, so their absolute error `ε μ_max` is a
//! relative error. `σ = 1e-6 · tr K / tr M` (raised ×100 until `K + σM` factors): the accuracy
//! of the low modes is insensitive to σ over many decades.
//!
//! Rigid modes: a mode is rigid when `|ω| < RIGID_TOLERANCE · ω_ref`, `ω_ref` being the
//! frequency of the mode just above the requested ones (or the highest requested one when the
//! model has no more). Rigid modes get `ω = 0` exactly. When the caller knows the rigid shapes
//! (the fin rigid pitch, beam heave and pitch) and their number equals the number of rigid
//! modes found, and each is checked to be in the null space of `K`, the rigid modes are
//! replaced by the M-orthonormalized known shapes (Gram–Schmidt in the M inner product, in the
//! given order), which removes round-off mixing inside the zero-frequency subspace and gives
//! the rigid shapes exactly. Otherwise the solver's vectors are kept and named by
//! M-correlation with the known shapes.

use faer::{Mat, Side};

use crate::structure::error::StructureError;

/// Relative frequency below which a mode is rigid (see the module doc).
pub const RIGID_TOLERANCE: f64 = 1e-3;

/// Shift σ as a fraction of `tr K / tr M`.
const SHIFT_FRACTION: f64 = 1e-6;

/// A known zero-energy shape in reduced coordinates, with its name.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidShape {
    pub name: String,
    pub reduced: Vec<f64>,
}

/// The lowest modes in reduced coordinates.
#[derive(Debug, Clone)]
pub struct ModeSet {
    /// Circular frequencies, rad/s (0 for rigid modes).
    pub omega_rad_s: Vec<f64>,
    /// Whether each mode is rigid.
    pub rigid: Vec<bool>,
    /// Name of each rigid mode when it matches a known rigid shape.
    pub rigid_name: Vec<Option<String>>,
    /// Mass-normalized mode vectors, reduced DOFs × modes.
    pub vectors: Mat<f64>,
}

/// `vᵀ M u` for column slices.
pub fn m_inner(m: &Mat<f64>, u: &[f64], v: &[f64]) -> f64 {
    let n = u.len();
    let mut s = 0.0;
    for j in 0..n {
        if u[j] == 0.0 {
            continue;
        }
        let mut col = 0.0;
        for i in 0..n {
            col += v[i] * m[(i, j)];
        }
        s += col * u[j];
    }
    s
}

/// Squared M-correlation `(φᵀ M r)² / ((φᵀ M φ)(rᵀ M r))` in [0, 1].
pub fn m_correlation(m: &Mat<f64>, phi: &[f64], r: &[f64]) -> f64 {
    let pr = m_inner(m, phi, r);
    pr * pr / (m_inner(m, phi, phi) * m_inner(m, r, r))
}

/// Column `j` of a matrix as a vector.
pub fn column(a: &Mat<f64>, j: usize) -> Vec<f64> {
    (0..a.nrows()).map(|i| a[(i, j)]).collect()
}

/// The `n_modes` lowest modes of `K φ = ω² M φ` (both reduced, symmetric, M positive definite).
pub fn lowest_modes(
    k: &Mat<f64>,
    m: &Mat<f64>,
    n_modes: usize,
    known_rigid: &[RigidShape],
) -> Result<ModeSet, StructureError> {
    let n = k.nrows();
    if n_modes == 0 || n_modes > n {
        return Err(StructureError::TooManyModes {
            requested: n_modes,
            available: n,
        });
    }
    // Shift so that K + σM is positive definite even with rigid modes; the accuracy of the
    // low modes is insensitive to σ over many decades (see the module doc).
    let trace_k: f64 = (0..n).map(|i| k[(i, i)].abs()).sum();
    let trace_m: f64 = (0..n).map(|i| m[(i, i)].abs()).sum();
    if trace_m.is_nan() || trace_m <= 0.0 {
        return Err(StructureError::MassNotPositiveDefinite { index: 0 });
    }
    let mut sigma = SHIFT_FRACTION * trace_k / trace_m;
    if sigma.is_nan() || sigma <= 0.0 {
        sigma = 1.0;
    }
    let mut factor = None;
    for _ in 0..6 {
        let shifted = Mat::<f64>::from_fn(n, n, |i, j| k[(i, j)] + sigma * m[(i, j)]);
        match shifted.llt(Side::Lower) {
            Ok(f) => {
                factor = Some(f);
                break;
            }
            Err(_) => sigma *= 100.0,
        }
    }
    let llt = factor.ok_or(StructureError::MassNotPositiveDefinite { index: 0 })?;
    let r = llt.L();
    // X = R⁻¹ M; B = R⁻¹ Xᵀ = R⁻¹ M R⁻ᵀ (M symmetric).
    let mut x = m.clone();
    r.solve_lower_triangular_in_place(x.as_mut());
    let mut b = x.transpose().to_owned();
    r.solve_lower_triangular_in_place(b.as_mut());
    let b = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (b[(i, j)] + b[(j, i)]));
    let evd = b
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| StructureError::EigenNoConvergence { size: n })?;
    // Ascending μ; the lowest modes are the largest μ, taken from the top.
    let mu = evd.S().column_vector();
    let u = evd.U();
    let mu_desc: Vec<f64> = (0..n).map(|j| mu[n - 1 - j]).collect();
    // The highest modes (smallest μ) of a stiff, badly scaled model (a missile body 1000
    // times stiffer beside thin fins: μ down to −2e-7 μ_max, measured) may come out slightly
    // negative; they are orthogonal to the wanted modes and do not touch them. A clearly
    // negative μ is an indefinite M; the wanted modes must have μ > 0.
    let noise = 1e-6 * mu_desc[0].abs();
    if mu_desc.iter().any(|&v| v.is_nan() || v < -noise)
        || mu_desc[..n_modes].iter().any(|&v| v <= 0.0)
    {
        return Err(StructureError::MassNotPositiveDefinite { index: 0 });
    }
    let mut vectors = Mat::<f64>::from_fn(n, n_modes, |i, j| u[(i, n - 1 - j)]);
    r.transpose()
        .solve_upper_triangular_in_place(vectors.as_mut());
    for j in 0..n_modes {
        let scale = 1.0 / mu_desc[j].sqrt();
        for i in 0..n {
            vectors[(i, j)] *= scale;
        }
    }
    let omega_signed: Vec<f64> = mu_desc
        .iter()
        .map(|&v| {
            let lambda = 1.0 / v - sigma;
            lambda.signum() * lambda.abs().sqrt()
        })
        .collect();
    let omega_ref = omega_signed[n_modes.min(n - 1)]
        .abs()
        .max(omega_signed[n_modes - 1].abs());
    let rigid: Vec<bool> = (0..n_modes)
        .map(|j| omega_signed[j].abs() < RIGID_TOLERANCE * omega_ref)
        .collect();
    let n_rigid = rigid.iter().filter(|&&r| r).count();
    let mut omega_rad_s: Vec<f64> = (0..n_modes)
        .map(|j| if rigid[j] { 0.0 } else { omega_signed[j] })
        .collect();
    let mut rigid_name = vec![None; n_modes];

    let k_scale = k.norm_max();
    let is_null = |r: &[f64]| {
        let r_max = r.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        (0..n).all(|i| {
            let f: f64 = (0..n).map(|j| k[(i, j)] * r[j]).sum();
            f.abs() <= 1e-9 * k_scale * r_max
        })
    };
    // Rigid modes come first (ascending eigenvalues, all others are positive).
    let rigid_first = rigid.iter().take(n_rigid).all(|&r| r);
    if n_rigid > 0
        && n_rigid == known_rigid.len()
        && rigid_first
        && known_rigid
            .iter()
            .all(|s| s.reduced.len() == n && is_null(&s.reduced))
    {
        let mut basis: Vec<Vec<f64>> = Vec::with_capacity(n_rigid);
        for s in known_rigid {
            let mut v = s.reduced.clone();
            for b in &basis {
                let c = m_inner(m, &v, b);
                v.iter_mut().zip(b).for_each(|(vi, bi)| *vi -= c * bi);
            }
            let norm = m_inner(m, &v, &v).sqrt();
            v.iter_mut().for_each(|vi| *vi /= norm);
            basis.push(v);
        }
        for (j, (b, s)) in basis.iter().zip(known_rigid).enumerate() {
            for i in 0..n {
                vectors[(i, j)] = b[i];
            }
            rigid_name[j] = Some(s.name.clone());
            omega_rad_s[j] = 0.0;
        }
    } else {
        for j in (0..n_modes).filter(|&j| rigid[j]) {
            let phi = column(&vectors, j);
            rigid_name[j] = known_rigid
                .iter()
                .find(|s| s.reduced.len() == n && m_correlation(m, &phi, &s.reduced) > 0.9)
                .map(|s| s.name.clone());
        }
    }
    Ok(ModeSet {
        omega_rad_s,
        rigid,
        rigid_name,
        vectors,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two-mass spring chain m1 = m2 = 1, k1 = k2 = 1 (wall–m1–m2): ω² = (3 ∓ √5)/2
    /// (closed form of the 2-DOF chain), mass-normalized vectors.
    #[test]
    fn two_dof_chain_matches_closed_form() {
        let k = Mat::<f64>::from_fn(2, 2, |i, j| [[2.0, -1.0], [-1.0, 1.0]][i][j]);
        let m = Mat::<f64>::from_fn(2, 2, |i, j| [[2.0, 0.0], [0.0, 1.0]][i][j]);
        // With m1 = 2: det(K − λM) = (2 − 2λ)(1 − λ) − 1 = 2λ² − 4λ + 1 → λ = 1 ∓ 1/√2.
        let s = lowest_modes(&k, &m, 2, &[]).unwrap();
        let expected = [1.0 - 0.5f64.sqrt(), 1.0 + 0.5f64.sqrt()];
        for (j, e) in expected.iter().enumerate() {
            assert!((s.omega_rad_s[j].powi(2) - e).abs() < 1e-12);
            let phi = column(&s.vectors, j);
            assert!((m_inner(&m, &phi, &phi) - 1.0).abs() < 1e-12);
        }
    }

    /// Asking for more modes than DOFs is an error, not a panic.
    #[test]
    fn too_many_modes_is_an_error() {
        let k = Mat::<f64>::identity(3, 3);
        let m = Mat::<f64>::identity(3, 3);
        assert_eq!(
            lowest_modes(&k, &m, 4, &[]).unwrap_err(),
            StructureError::TooManyModes {
                requested: 4,
                available: 3
            }
        );
    }
}
