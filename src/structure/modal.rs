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
