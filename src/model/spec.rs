//! The validated model: typed SI structs that the solvers take. Built only by
//! [`super::validate`], so every value here has been checked.

use std::path::PathBuf;

use faer::Mat;

pub use crate::aero::piston::PistonTheory;
use crate::aero::unsteady::mach_tables::MachTables;
use crate::atmosphere::AtmosphereState;
use crate::geometry::Planform;
pub use crate::pneumatic::spec::{ActuatorSpec, Gas};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub density_kg_m3: f64,
}

/// A trapezoidal fin on a hinge (the paper's clamped fin).
#[derive(Debug, Clone, PartialEq)]
pub struct FinSpec {
    pub planform: Planform,
    pub thickness_root_m: f64,
    pub thickness_tip_m: f64,
    /// Trailing-edge over mid-chord thickness of a section linear in chord (1 = uniform).
    pub trailing_edge_thickness_ratio: f64,
    pub material: Material,
    /// Rear-zone Young's modulus ratio E2/E0; front zone E1 = (2 − E2/E0) E0.
    pub rear_modulus_ratio: f64,
    pub zone_split_chord_fraction: f64,
    pub hinge_chord_fraction: f64,
    pub mesh_span: usize,
    pub mesh_chord: usize,
    pub modes: usize,
    pub damping_ratio: f64,
    pub pitch_stiffness_nm_per_rad: f64,
    pub fictitious_pitch_inertia_kg_m2: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Edge {
    Clamped,
    SimplySupported,
    Free,
}

/// A rectangular plate (textbook checks, panel flutter).
#[derive(Debug, Clone, PartialEq)]
pub struct PlateSpec {
    pub length_m: f64,
    pub width_m: f64,
    pub thickness_m: f64,
    pub material: Material,
    /// Leading (x = 0), trailing (x = a), root (y = 0), tip (y = b).
    pub edges: [Edge; 4],
    pub mesh_x: usize,
    pub mesh_y: usize,
    pub modes: usize,
    pub damping_ratio: f64,
}

/// The two-degree-of-freedom typical section (heave h positive down, pitch α nose-up about
/// the elastic axis), per unit span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TypicalSectionSpec {
    pub semichord_m: f64,
    pub elastic_axis_semichords: f64,
    pub center_of_mass_offset_semichords: f64,
    pub radius_of_gyration_squared: f64,
    pub mass_ratio: f64,
    pub frequency_ratio: f64,
    pub pitch_frequency_rad_s: f64,
    pub structural_damping_g: f64,
}

/// A modal model given directly: generalized matrices of Eq (3) over named generalized
/// coordinates (checked: square, sizes agree, finite, mass symmetric positive definite).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalStructureSpec {
    pub mode_names: Vec<String>,
    pub mass: Mat<f64>,
    pub damping: Mat<f64>,
    pub stiffness: Mat<f64>,
    pub structural_damping_g: f64,
    /// Relative fin-root pitch per unit generalized coordinate (rad), n finite entries: the
    /// pitch output row and, by virtual work, the hinge moment's generalized force vector.
    /// `None`: no actuator can be coupled (the time simulation refuses the model).
    pub hinge_pitch: Option<Vec<f64>>,
    /// The modes of the OP4 matrices these are (`op4_modes`, 0-based here, one per mode), when
    /// the model keeps some of a larger OP4 output's modes; `None`: all of them, in order.
    pub op4_modes: Option<Vec<usize>>,
}

impl ModalStructureSpec {
    /// The modal model of these matrices, with `hinge_pitch` (or zeros) as its relative
    /// fin-root pitch row.
    pub fn modal_model(&self) -> crate::structure::modal::ModalModel {
        let mut m = crate::structure::modal::ModalModel::from_matrices(
            &self.mode_names,
            &self.mass,
            &self.damping,
            &self.stiffness,
        );
        if let Some(r) = &self.hinge_pitch {
            m.relative_pitch = r.clone();
        }
        m
    }
}

/// A fin on the missile body: its plate and the body station of its root leading edge.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyFinSpec {
    /// The plate (modes and damping are the missile's; a fixed fin has no hinge spring).
    pub fin: FinSpec,
    pub root_leading_edge_station_m: f64,
}

/// The full missile, half model of a symmetric manoeuvre ([`crate::structure::missile`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MissileSpec {
    /// The whole missile's body (the half model takes half of it).
    pub body: crate::structure::body::BodyBeam,
    /// Slender-body dummy panels along the nose.
    pub nose_panels: usize,
    pub movable_fin: BodyFinSpec,
    pub fixed_fin: Option<BodyFinSpec>,
    /// Body station of the actuator's backup point, m.
    pub actuator_backup_station_m: f64,
    pub modes: usize,
    pub damping_ratio: f64,
    /// A body deck's cards and grids not read, in one message (printed once by the CLI).
    pub warning: Option<String>,
}

/// A fin given as a Nastran bulk-data deck (`[structure.nastran]`): the deck's plates, masses,
/// springs and constraints as our FE fin ([`crate::structure::deck::ShellFin`], with the
/// model's pitch spring), and the aerodynamic planform.
#[derive(Debug, Clone, PartialEq)]
pub struct NastranFinSpec {
    /// The deck, as resolved.
    pub deck: PathBuf,
    pub planform: Planform,
    pub fin: crate::structure::deck::ShellFin,
    /// The deck's hinge grid id (its R2 is the pitch), if hinged.
    pub hinge_grid: Option<u32>,
    /// The cards and grids not read, in one message (printed once by the CLI).
    pub warning: Option<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum StructureSpec {
    Fin(FinSpec),
    Plate(PlateSpec),
    TypicalSection(TypicalSectionSpec),
    Modal(ModalStructureSpec),
    Missile(Box<MissileSpec>),
    Nastran(Box<NastranFinSpec>),
}

impl StructureSpec {
    /// The lifting-surface planform (the movable fin's for a missile; `None` for a modal
    /// model, which has no geometry).
    pub fn planform(&self) -> Option<Planform> {
        match self {
            Self::Fin(f) => Some(f.planform),
            Self::Plate(p) => Some(Planform::rectangle(p.length_m, p.width_m)),
            Self::TypicalSection(t) => Some(Planform::rectangle(2.0 * t.semichord_m, 1.0)),
            Self::Modal(_) => None,
            Self::Missile(m) => Some(m.movable_fin.fin.planform),
            Self::Nastran(n) => Some(n.planform),
        }
    }
}

/// Which aerodynamic theory the model uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AeroTheory {
    /// Piston theory on the panel grid (Eq 6-7), supersonic.
    Piston(PistonTheory),
    /// Theodorsen's incompressible unsteady thin-aerofoil theory (typical section).
    Theodorsen,
    /// Generalized forces `Q(ik)` read from a `.qtab` file at one or several Mach numbers
    /// (modal model); the tables are [`Model::q_table`].
    Tabulated,
    /// Theodorsen strip theory over a fin's modes ([`crate::aero::unsteady::strip`]), incompressible:
    /// the span integrated by `panels_span × gauss_points` Gauss–Legendre strips.
    Strip,
}

/// The `.qtab` table of `theory = "tabulated"`, read and checked against the modal model.
#[derive(Debug, Clone, PartialEq)]
pub struct QTableSpec {
    /// The file, as resolved (relative paths are relative to the model file's directory).
    pub path: PathBuf,
    /// One table (fixed Mach) or several Mach numbers (format version 2).
    pub tables: MachTables,
}

#[derive(Debug, Clone, PartialEq)]
pub struct AeroSpec {
    pub theory: AeroTheory,
    pub panels_span: usize,
    pub panels_chord: usize,
    pub gauss_points: usize,
    pub faces: usize,
    pub reference_semichord_m: f64,
    /// Lag roots `γ_j` (reduced frequencies, positive, distinct) of the Roger rational-function
    /// approximation (Eq 5) behind `flutter --method root-locus` on tabulated or Theodorsen
    /// aerodynamics (the comparison start of a search).
    pub rfa_lags: Vec<f64>,
    /// `Some(count)`: search `count` lags instead (`rfa_lags = "auto"` or a count;
    /// [`crate::aero::rational::lag_search`]).
    pub rfa_lag_search: Option<usize>,
    /// Roger or minimum state, and the latter's weighting (`aerodynamics.rfa`,
    /// `rfa_weighting`, `rfa_reference_velocity_m_s`).
    pub rfa: crate::aero::rational::RfaSpec,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightSpec {
    pub altitude_m: f64,
    pub atmosphere: AtmosphereState,
    /// The model's default operating velocity, m/s.
    pub velocity_m_s: Option<f64>,
}

impl Model {
    /// What the model's files hold that was not read (a deck's cards outside the subset), for
    /// the user to see once.
    pub fn warnings(&self) -> Vec<String> {
        match &self.structure {
            StructureSpec::Nastran(n) => n.warning.iter().cloned().collect(),
            StructureSpec::Missile(m) => m.warning.iter().cloned().collect(),
            _ => Vec::new(),
        }
    }
}

/// The default divergence guard on |θ|, deg (`[analysis] pitch_limit_deg`).
pub const DEFAULT_PITCH_LIMIT_DEG: f64 = 20.0;

/// How the pneumatic moment drives the exact structural step of the time simulation
/// (`[analysis] moment_hold`: "auto", "zero_order" or "first_order"; docs/theory.md §12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MomentHold {
    /// [`Self::Zero`] where Δt is within the highest mode's step limit
    /// ([`crate::simulate::max_time_step_s`]; today's scheme, bit for bit), [`Self::FirstOrder`]
    /// where Δt exceeds it (within the actuator's limit,
    /// [`crate::simulate::first_order_time_step_s`]). Resolved by [`crate::simulate::setup`];
    /// [`crate::simulate::CoupledSimulation::from_parts`], which knows no modes, takes it as
    /// [`Self::Zero`].
    #[default]
    Auto,
    /// The step-mean moment held constant (zero-order hold, [`crate::simulate::coupled`]).
    Zero,
    /// The moment linear over the step between its values at the step's ends
    /// (docs/theory.md, "First-order hold of the pneumatic moment").
    FirstOrder,
}

impl MomentHold {
    /// The model file's word for the hold.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Zero => "zero_order",
            Self::FirstOrder => "first_order",
        }
    }

    /// The hold a model file's word names.
    pub fn from_name(word: &str) -> Option<Self> {
        [Self::Auto, Self::Zero, Self::FirstOrder]
            .into_iter()
            .find(|h| h.name() == word)
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysisSpec {
    pub velocity_min_m_s: f64,
    pub velocity_max_m_s: f64,
    pub velocity_points: usize,
    pub time_step_s: f64,
    pub duration_s: f64,
    /// Simulated time of a run with O-ring friction, s (default: `duration_s`): a stick-slip
    /// orbit can settle over seconds where the frictionless saw tooth settles in 0.35 s
    /// (docs/calibration.md, "Friction").
    pub friction_duration_s: f64,
    /// Divergence guard of the time simulation on |θ|, deg (default 20).
    pub pitch_limit_deg: f64,
    /// The hold of the pneumatic moment over a step (default [`MomentHold::Auto`]).
    pub moment_hold: MomentHold,
}

impl AnalysisSpec {
    /// The length of a run, s: `friction_duration_s` with O-ring friction, else `duration_s`.
    pub fn duration_for(&self, friction: bool) -> f64 {
        if friction {
            self.friction_duration_s
        } else {
            self.duration_s
        }
    }

    /// The velocity sweep: `velocity_points` equally spaced from min to max, m/s.
    pub fn velocities(&self) -> Vec<f64> {
        let (a, b, n) = (
            self.velocity_min_m_s,
            self.velocity_max_m_s,
            self.velocity_points,
        );
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    }
}

/// A validated model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub file: PathBuf,
    pub name: String,
    pub description: String,
    pub structure: StructureSpec,
    pub aero: AeroSpec,
    pub flight: FlightSpec,
    pub actuator: Option<ActuatorSpec>,
    pub analysis: AnalysisSpec,
    /// The tabulated aerodynamics of `theory = "tabulated"` (None otherwise).
    pub q_table: Option<QTableSpec>,
}
