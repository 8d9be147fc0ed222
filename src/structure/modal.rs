//! The modal model: generalized matrices of Eq (3) and what the rest of the pipeline needs to
//! know about the modes (names, kinds, the fin-root pitch row, shapes on the lifting surface).

use faer::Mat;

/// Whether a mode is a rigid-body mode (zero frequency) or an elastic one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    Rigid,
    Elastic,
}

/// One normal mode's description.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Mode {
    /// 1-based mode number, in ascending frequency.
    pub number: usize,
    /// Natural frequency, Hz (0 for rigid modes).
    pub frequency_hz: f64,
    pub kind: ModeKind,
    /// What the mode looks like, e.g. "fin rigid pitch", "first bending".
    pub description: String,
}

/// Mode shapes evaluated on the lifting surface: what aerodynamics needs from a structure.
///
/// Implemented by the finite-element mode sets and by the analytic fields of the reference
/// problems (rigid typical section, sine modes of a panel).
pub trait ModeShapeField: Sync {
    /// Number of modes.
    fn n_modes(&self) -> usize;
    /// Fill `w[j]` (out-of-plane displacement, m per unit generalized coordinate) and
    /// `slope[j]` (∂w/∂x, rad per unit generalized coordinate) for every mode j at (x, y).
    fn eval(&self, x_m: f64, y_m: f64, w: &mut [f64], slope: &mut [f64]);
}

/// Generalized-coordinate model of Eq (3): `Mn ξ'' + Bn ξ' + Kn ξ = F`.
#[derive(Debug, Clone)]
pub struct ModalModel {
    pub modes: Vec<Mode>,
    /// Generalized mass `Mn` (identity for mass-normalized modes), n × n.
    pub mass: Mat<f64>,
    /// Generalized (modal) damping `Bn`, n × n.
    pub damping: Mat<f64>,
    /// Generalized stiffness `Kn`, n × n.
    pub stiffness: Mat<f64>,
    /// Relative fin-root pitch (fin hinge rotation minus backup-structure rotation, rad) per unit
    /// generalized coordinate. It is the output row for the pitch and, by virtual work, the input
    /// column of an actuator hinge moment applied equal and opposite on the hinge and the backup.
    pub relative_pitch: Vec<f64>,
}

impl ModalModel {
    /// The first of the modes named in `names`, in the order given (the fin's pitch or first
    /// bending by the names the builders give them: a missile lists its body first).
    pub fn named(&self, names: &[&str]) -> Option<&Mode> {
        names
            .iter()
            .find_map(|n| self.modes.iter().find(|m| m.description == *n))
    }

    /// A modal model given by its matrices over named generalized coordinates (a
    /// `[structure.modal]`, e.g. from Nastran): mode `i` is coordinate `i`, its frequency the
    /// uncoupled `√(K_ii / M_ii) / 2π` (rigid where `K_ii ≤ 0`). No fin hinge is known here, so
    /// `relative_pitch` is zero (the model file's `hinge_pitch` is set by
    /// `ModalStructureSpec::modal_model`).
    pub fn from_matrices(
        names: &[String],
        mass: &Mat<f64>,
        damping: &Mat<f64>,
        stiffness: &Mat<f64>,
    ) -> Self {
        let n = names.len();
        // Rigid: no stiffness, or one that is round-off next to the stiffest mode (a Nastran
        // rigid mode's ~1e-14), ω² ≤ RIGID_OMEGA2_RATIO · max ω².
        let w2 = |i: usize| stiffness[(i, i)] / mass[(i, i)];
        let w2_max = (0..n).map(w2).fold(0.0, f64::max);
        let modes = names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let (k, m) = (stiffness[(i, i)], mass[(i, i)]);
                let rigid = k <= 0.0 || k / m <= RIGID_OMEGA2_RATIO * w2_max;
                Mode {
                    number: i + 1,
                    frequency_hz: if rigid {
                        0.0
                    } else {
                        (k / m).sqrt() / std::f64::consts::TAU
                    },
                    kind: if rigid {
                        ModeKind::Rigid
                    } else {
                        ModeKind::Elastic
                    },
                    description: name.clone(),
                }
            })
            .collect();
        Self {
            modes,
            mass: mass.clone(),
            damping: damping.clone(),
            stiffness: stiffness.clone(),
            relative_pitch: vec![0.0; names.len()],
        }
    }

    /// Number of modes.
    pub fn n_modes(&self) -> usize {
        self.modes.len()
    }

    /// The coupled in-vacuo modes `K φ = ω² M φ` (symmetric `K`, `M` positive definite), by
    /// Cholesky `M = L Lᵀ` and the symmetric eigenproblem of `L⁻¹ K L⁻ᵀ`; ascending ω², shapes
    /// M-normalized. A mode is rigid where `|ω²| ≤ RIGID_OMEGA2_RATIO · max |ω²|` (its ω² is
    /// then set to 0). `None` if M is not positive definite or the iteration fails.
    pub fn in_vacuo(&self) -> Option<Vec<InVacuoMode>> {
        let n = self.n_modes();
        let llt = self.mass.llt(faer::Side::Lower).ok()?;
        let l = llt.L();
        let mut x = self.stiffness.clone();
        l.solve_lower_triangular_in_place(x.as_mut());
        let mut b = x.transpose().to_owned();
        l.solve_lower_triangular_in_place(b.as_mut());
        let b = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (b[(i, j)] + b[(j, i)]));
        let evd = b.self_adjoint_eigen(faer::Side::Lower).ok()?;
        let w2 = evd.S().column_vector();
        let mut shapes = evd.U().to_owned();
        l.transpose()
            .solve_upper_triangular_in_place(shapes.as_mut());
        let w2_max = (0..n).map(|j| w2[j].abs()).fold(0.0, f64::max);
        let modes: Vec<InVacuoMode> = (0..n)
            .map(|j| {
                let rigid = w2[j].abs() <= RIGID_OMEGA2_RATIO * w2_max;
                let shape: Vec<f64> = (0..n).map(|i| shapes[(i, j)]).collect();
                // Dominant coordinate: the largest kinetic-energy share φ_i (M φ)_i.
                let energy =
                    |i: usize| shape[i] * (0..n).map(|c| self.mass[(i, c)] * shape[c]).sum::<f64>();
                let dominant = (0..n)
                    .max_by(|&a, &c| energy(a).total_cmp(&energy(c)))
                    .unwrap_or(0);
                InVacuoMode {
                    omega_squared: if rigid { 0.0 } else { w2[j] },
                    rigid,
                    shape,
                    dominant,
                }
            })
            .collect();
        modes
            .iter()
            .all(|m| m.omega_squared.is_finite() && m.shape.iter().all(|v| v.is_finite()))
            .then_some(modes)
    }

    /// The generalized displacements of a fin pitched by `pitch_rad` at its hinge by a static
    /// hinge moment (equal and opposite on the fin and its backup structure, as the actuator
    /// applies it): `K ξ = r M_h` with `r` the relative pitch, scaled so that `rᵀ ξ = θ`. In
    /// the in-vacuo modes `φ_j` (M-normalized) that is `ξ ∝ Σ φ_j (φ_jᵀ r) / ω_j²`; where a
    /// rigid mode carries hinge pitch (a free hinge, as the clamped fin's and the missile's)
    /// the static moment has no equilibrium and the shape is its limit for a vanishing hinge
    /// spring, `ξ ∝ Σ_rigid φ_j (φ_jᵀ r)`: the fin rotated rigidly about its hinge (on a
    /// free-free body, with the body's counter-rotation). The initial state of an
    /// amplitude-dependence study (issue 15, docs/boundaries.md). An error (why) without a
    /// hinge pitch, without in-vacuo modes, or on a statically unstable structure.
    pub fn pitch_disturbance(&self, pitch_rad: f64) -> Result<Vec<f64>, &'static str> {
        let n = self.n_modes();
        let r = &self.relative_pitch;
        let r_max = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if r_max == 0.0 {
            return Err("the model has no hinge pitch (relative_pitch is zero in every mode)");
        }
        let modes = self.in_vacuo().ok_or(
            "the in-vacuo modes could not be computed (the mass matrix is not positive definite)",
        )?;
        let c: Vec<f64> = modes
            .iter()
            .map(|m| (0..n).map(|i| m.shape[i] * r[i]).sum::<f64>())
            .collect();
        let c_max = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let carries = |j: usize| c[j].abs() > 1e-12 * c_max;
        let rigid = (0..n).any(|j| modes[j].rigid && carries(j));
        if !rigid && modes.iter().any(|m| m.omega_squared < 0.0) {
            return Err("the structure is statically unstable (a negative ω²): no static shape");
        }
        let mut xi = vec![0.0; n];
        for (j, m) in modes.iter().enumerate() {
            let weight = match (rigid, m.rigid) {
                (true, true) => c[j],
                (false, false) => c[j] / m.omega_squared,
                _ => 0.0,
            };
            (0..n).for_each(|i| xi[i] += weight * m.shape[i]);
        }
        let theta: f64 = (0..n).map(|i| r[i] * xi[i]).sum();
        if !(theta.is_finite() && theta.abs() > 0.0) {
            return Err("no static shape carries hinge pitch");
        }
        xi.iter_mut().for_each(|v| *v *= pitch_rad / theta);
        Ok(xi)
    }
}

/// Rigid where ω² is at most this fraction of the largest (structure/modal.rs).
pub const RIGID_OMEGA2_RATIO: f64 = 1e-12;

/// One coupled in-vacuo mode of a [`ModalModel`].
#[derive(Debug, Clone, PartialEq)]
pub struct InVacuoMode {
    /// ω², rad²/s² (0 for a rigid mode; negative for a statically unstable structure).
    pub omega_squared: f64,
    pub rigid: bool,
    /// M-normalized shape over the generalized coordinates.
    pub shape: Vec<f64>,
    /// The generalized coordinate carrying most of the mode's kinetic energy.
    pub dominant: usize,
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;

    fn model(mass: Mat<f64>, stiffness: Mat<f64>, r: Vec<f64>) -> ModalModel {
        let n = r.len();
        let names: Vec<String> = (0..n).map(|i| format!("q{i}")).collect();
        let mut m = ModalModel::from_matrices(&names, &mass, &Mat::zeros(n, n), &stiffness);
        m.relative_pitch = r;
        m
    }

    /// `(K + k_h r rᵀ) ξ = r`, scaled to `rᵀ ξ = θ`: the static shape under a hinge moment
    /// with a hinge spring `k_h`, by a direct dense solve (the reference).
    fn static_shape(m: &ModalModel, k_h: f64, theta: f64) -> Vec<f64> {
        let n = m.n_modes();
        let r = &m.relative_pitch;
        let k = Mat::<f64>::from_fn(n, n, |i, j| m.stiffness[(i, j)] + k_h * r[i] * r[j]);
        let rhs = Mat::<f64>::from_fn(n, 1, |i, _| r[i]);
        let x = k.partial_piv_lu().solve(&rhs);
        let t: f64 = (0..n).map(|i| r[i] * x[(i, 0)]).sum();
        (0..n).map(|i| x[(i, 0)] * theta / t).collect()
    }

    #[test]
    fn a_pitch_disturbance_is_the_static_shape_under_a_hinge_moment() {
        // A coupled 3-DOF structure (full M and K, every coordinate carrying hinge pitch) with a
        // stiff hinge: the shape equals the direct solve K ξ = r, scaled to the pitch.
        let mass = Mat::from_fn(3, 3, |i, j| if i == j { 2.0 + i as f64 } else { 0.3 });
        let stiffness = Mat::from_fn(
            3,
            3,
            |i, j| {
                if i == j { [4e4, 9e4, 2.5e5][i] } else { -1e4 }
            },
        );
        let m = model(mass, stiffness, vec![0.8, -0.3, 0.5]);
        let theta = 0.02;
        let xi = m.pitch_disturbance(theta).unwrap();
        let reference = static_shape(&m, 0.0, theta);
        for (a, b) in xi.iter().zip(&reference) {
            assert!((a - b).abs() < 1e-12 * theta, "{xi:?} {reference:?}");
        }
        let pitch: f64 = xi.iter().zip(&m.relative_pitch).map(|(x, r)| x * r).sum();
        assert!((pitch - theta).abs() < 1e-15, "{pitch}");
    }

    #[test]
    fn on_a_free_hinge_the_disturbance_is_the_rigid_rotation_the_spring_limit() {
        // The clamped fin's form: a rigid pitch mode (ω = 0) and elastic modes that all carry
        // hinge pitch (relative pitch 111.8, 57.1, 123.7 per unit coordinate, session 11). The
        // shape is the rigid mode alone, ξ = θ/r₁ e₁, without strain (K ξ = 0). Reference: the
        // direct solve of the fin restrained by a hinge spring k_h (K + k_h r rᵀ) ξ = r, whose
        // spring reacts the whole moment (k_h θ = M_h) and so leaves the same rigid rotation
        // for every k_h.
        let mass = Mat::<f64>::identity(3, 3);
        let w = std::f64::consts::TAU * 202.0;
        let stiffness = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (1, 1) => w * w,
            (2, 2) => 9.0 * w * w,
            _ => 0.0,
        });
        let m = model(mass, stiffness, vec![111.76, 57.08, 123.74]);
        let theta = 1f64.to_radians();
        let xi = m.pitch_disturbance(theta).unwrap();
        assert!((xi[0] - theta / 111.76).abs() < 1e-15, "{xi:?}");
        assert!(xi[1].abs() < 1e-15 && xi[2].abs() < 1e-15, "{xi:?}");
        for k_h in [1e4, 1.0, 1e-4] {
            let s = static_shape(&m, k_h, theta);
            let gap = s
                .iter()
                .zip(&xi)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(gap < 1e-12 * xi[0], "k_h {k_h}: {s:?} {xi:?}");
        }
    }

    #[test]
    fn a_model_without_hinge_pitch_has_no_pitch_disturbance() {
        let m = model(
            Mat::identity(2, 2),
            Mat::from_fn(2, 2, |i, j| if i == j { 1.0 } else { 0.0 }),
            vec![0.0, 0.0],
        );
        assert!(
            m.pitch_disturbance(0.01)
                .unwrap_err()
                .contains("no hinge pitch")
        );
    }
}
