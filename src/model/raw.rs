//! The model file as written: serde structs that mirror the TOML one to one.
//!
//! Every table denies unknown keys, so a misspelt key is an error naming it. Nothing here is
//! checked beyond its TOML type: [`super::validate`] turns these into the typed model.

use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawModel {
    pub model: RawMeta,
    pub structure: RawStructure,
    pub aerodynamics: RawAerodynamics,
    pub flight: RawFlight,
    pub actuator: Option<RawActuator>,
    #[serde(default)]
    pub analysis: RawAnalysis,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMeta {
    pub name: String,
    #[serde(default)]
    pub description: String,
}

/// Exactly one of the sub-tables is given.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStructure {
    pub fin: Option<RawFin>,
    pub plate: Option<RawPlate>,
    pub typical_section: Option<RawTypicalSection>,
    pub modal: Option<RawModalStructure>,
    pub missile: Option<RawMissile>,
    pub nastran: Option<RawNastranFin>,
}

/// A fin given as a Nastran bulk-data deck (`[structure.nastran]`): its plates, masses,
/// springs and constraints from the deck, its hinge, modes and aerodynamic planform here.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawNastranFin {
    /// The bulk-data deck, relative to the model file.
    pub deck: String,
    /// The grid whose R2 is the fin's pitch θ (the root's RBE2 independent grid); absent: no
    /// hinge, the fin held as the deck holds it.
    pub hinge_grid: Option<i64>,
    /// A hinge line by two grids `[A, B]` (instead of `hinge_grid`): A's rotation about the line
    /// through A and B is the pitch, the rotation across it held by the hinge.
    pub hinge_grids: Option<Vec<i64>>,
    /// The SPC set to apply (needed when the deck has several).
    pub spc_set: Option<i64>,
    pub modes: usize,
    #[serde(default)]
    pub damping_ratio: f64,
    /// Rotational spring on the hinge grid's pitch, added to the deck's own springs.
    #[serde(default)]
    pub pitch_stiffness_nm_per_rad: f64,
    #[serde(default)]
    pub fictitious_pitch_inertia_kg_m2: f64,
    /// The aerodynamic planform (piston-theory panels of `[aerodynamics]`).
    pub root_chord_m: f64,
    pub tip_chord_m: f64,
    pub span_m: f64,
    #[serde(default)]
    pub sweep_le_deg: f64,
    /// The basic (X, Y) of the planform's root leading edge, m (default [0, 0]).
    pub root_leading_edge_m: Option<Vec<f64>>,
    /// The deck's unit system: "si" (default) or "in_lbf_s".
    pub units: Option<String>,
}

/// The full missile: a free-free body beam with a movable (forward) fin on a hinge and a fixed
/// (aft) fin, the half model of a symmetric manoeuvre (`[structure.missile]`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMissile {
    /// Modes to keep (default 13, the paper's symmetric set).
    #[serde(default = "thirteen")]
    pub modes: usize,
    /// Modal damping ratio of the elastic modes.
    #[serde(default)]
    pub damping_ratio: f64,
    pub body: RawBody,
    #[serde(default)]
    pub masses: Vec<RawLumpedMass>,
    pub movable_fin: RawBodyFin,
    pub fixed_fin: Option<RawBodyFin>,
}

/// The body of the whole missile (the half model takes half of it).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBody {
    pub length_m: f64,
    pub diameter_m: f64,
    pub nose_length_m: f64,
    /// "tangent_ogive" (default) or "cone".
    pub nose_shape: Option<String>,
    /// Property stations from the nose tip, m (increasing, 0 to `length_m`); not with `deck`.
    pub stations_m: Option<Vec<f64>>,
    pub bending_stiffness_n_m2: Option<Vec<f64>>,
    pub mass_per_length_kg_m: Option<Vec<f64>>,
    /// Beam elements of the uniform grid (default 40).
    pub elements: Option<usize>,
    /// The body beam as a bulk-data deck (CBAR / CBEAM, PBAR / PBARL / PBEAM, MAT1, CONM2),
    /// relative to the model file, instead of the station table and `[[structure.missile.masses]]`.
    pub deck: Option<String>,
    /// The deck's unit system: "si" (default) or "in_lbf_s".
    pub units: Option<String>,
    /// The deck's grid at the nose tip (default: the body grid of least basic X).
    pub nose_grid: Option<i64>,
    /// The basic direction of the pitch plane's up (w), normal to the axis (default [0, 0, 1]).
    pub up: Option<Vec<f64>>,
    /// Slender-body dummy panels along the nose (default 8), Gauss points each (default 2).
    pub nose_panels: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLumpedMass {
    pub name: String,
    pub station_m: f64,
    pub mass_kg: f64,
    #[serde(default)]
    pub pitch_inertia_kg_m2: f64,
}

/// A fin on the body: the plate keys of `[structure.fin]`, its body station and, for the
/// movable fin, its hinge, spring, fictitious inertia and actuator backup station.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBodyFin {
    /// Body station of the fin's root leading edge, m from the nose tip.
    pub root_leading_edge_station_m: f64,
    pub root_chord_m: f64,
    pub tip_chord_m: f64,
    pub span_m: f64,
    #[serde(default)]
    pub sweep_le_deg: f64,
    pub thickness_root_m: f64,
    pub thickness_tip_m: Option<f64>,
    #[serde(default = "one")]
    pub trailing_edge_thickness_ratio: f64,
    pub material: RawMaterial,
    #[serde(default = "one")]
    pub rear_modulus_ratio: f64,
    #[serde(default = "half")]
    pub zone_split_chord_fraction: f64,
    pub mesh_span: usize,
    pub mesh_chord: usize,
    pub hinge_chord_fraction: Option<f64>,
    pub pitch_stiffness_nm_per_rad: Option<f64>,
    pub fictitious_pitch_inertia_kg_m2: Option<f64>,
    /// Body station of the actuator's backup point (default: the hinge station).
    pub actuator_backup_station_m: Option<f64>,
}

/// A modal model given directly (modes and matrices from Nastran, ZAERO or a test): the
/// generalized matrices of Eq (3) over named generalized coordinates, SI units of those
/// coordinates, each an n × n array of rows.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawModalStructure {
    /// One name per generalized coordinate (n entries).
    pub mode_names: Vec<String>,
    /// Generalized mass `Mn`, symmetric positive definite.
    pub mass: RawMatrix,
    /// Generalized viscous damping `Bn` (default zero).
    pub damping: Option<RawMatrix>,
    /// Generalized stiffness `Kn`.
    pub stiffness: RawMatrix,
    /// The OP4 file of the matrices given by name (relative to the model file).
    pub op4: Option<String>,
    /// The unit system of the matrices and of an OP4 QHH: "si" (default) or "in_lbf_s".
    pub units: Option<String>,
    /// Structural damping g of the p-k and k methods.
    #[serde(default)]
    pub structural_damping_g: f64,
    /// Relative fin-root pitch per unit generalized coordinate, rad (n entries): the pitch
    /// output row and the hinge moment's generalized force vector of the time simulation.
    pub hinge_pitch: Option<Vec<f64>>,
    /// The modes of the OP4 matrices kept, 1-based (n entries, one per mode name): a model of
    /// some of the modes of a larger SOL 103 / 145 output.
    pub op4_modes: Option<Vec<usize>>,
}

/// A matrix of `[structure.modal]`: an array of rows, or the name of a matrix in its `op4` file.
#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "expected an array of rows of numbers, or the name of a matrix in the OP4 file structure.modal.op4"
)]
pub enum RawMatrix {
    Rows(Vec<Vec<f64>>),
    Op4(String),
}

/// The classic two-degree-of-freedom typical section (heave and pitch), in the
/// nondimensional parameters of Hodges & Pierce, *Introduction to Structural Dynamics and
/// Aeroelasticity*, ch. 5, per unit span.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTypicalSection {
    pub semichord_m: f64,
    /// Elastic-axis position a, semichords aft of mid-chord.
    pub elastic_axis_semichords: f64,
    /// Centre of mass aft of the elastic axis x_θ, semichords.
    pub center_of_mass_offset_semichords: f64,
    /// Radius of gyration about the elastic axis squared, r², in semichords².
    pub radius_of_gyration_squared: f64,
    /// Mass ratio μ = m / (π ρ b²) at the flight density.
    pub mass_ratio: f64,
    /// Uncoupled heave-to-pitch frequency ratio σ = ω_h / ω_θ.
    pub frequency_ratio: f64,
    /// Uncoupled pitch frequency ω_θ, rad/s.
    pub pitch_frequency_rad_s: f64,
    /// Structural damping g of the p-k and k methods.
    #[serde(default)]
    pub structural_damping_g: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    pub youngs_modulus_pa: f64,
    pub poisson_ratio: f64,
    pub density_kg_m3: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFin {
    pub root_chord_m: f64,
    pub tip_chord_m: f64,
    pub span_m: f64,
    #[serde(default)]
    pub sweep_le_deg: f64,
    pub thickness_root_m: f64,
    pub thickness_tip_m: Option<f64>,
    /// Trailing-edge over mid-chord thickness (section linear in chord; 1 = uniform).
    #[serde(default = "one")]
    pub trailing_edge_thickness_ratio: f64,
    pub material: RawMaterial,
    /// E2/E0 of the rear zone; the front zone gets E1 = (2 − E2/E0)·E0 (the paper's study).
    #[serde(default = "one")]
    pub rear_modulus_ratio: f64,
    #[serde(default = "half")]
    pub zone_split_chord_fraction: f64,
    pub hinge_chord_fraction: f64,
    pub mesh_span: usize,
    pub mesh_chord: usize,
    pub modes: usize,
    #[serde(default)]
    pub damping_ratio: f64,
    /// Rotational spring on the hinge for linear flutter (0: the free fin of the nonlinear model).
    #[serde(default)]
    pub pitch_stiffness_nm_per_rad: f64,
    #[serde(default)]
    pub fictitious_pitch_inertia_kg_m2: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPlate {
    pub length_m: f64,
    pub width_m: f64,
    pub thickness_m: f64,
    pub material: RawMaterial,
    /// Edge conditions, each "clamped", "simply_supported" or "free":
    /// [leading (x = 0), trailing (x = a), root (y = 0), tip (y = b)].
    pub edges: Vec<String>,
    pub mesh_x: usize,
    pub mesh_y: usize,
    pub modes: usize,
    #[serde(default)]
    pub damping_ratio: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAerodynamics {
    /// "first_order" or "mach_corrected".
    #[serde(default = "first_order")]
    pub theory: String,
    #[serde(default = "six")]
    pub panels_span: usize,
    #[serde(default = "four")]
    pub panels_chord: usize,
    #[serde(default = "two")]
    pub gauss_points: usize,
    /// 2 for a fin (flow on both faces), 1 for a panel.
    #[serde(default = "two")]
    pub faces: usize,
    pub reference_semichord_m: Option<f64>,
    /// The `.qtab` file of `theory = "tabulated"`, relative to the model file.
    pub q_table: Option<String>,
    /// Or an OP4 file holding the QHH (relative to the model file) ...
    pub q_op4: Option<String>,
    /// ... its matrix name (default "QHH") ...
    pub q_matrix: Option<String>,
    /// ... and the (Mach, k) pair of each block of n columns, in the QHH's column order.
    pub q_mach_k: Option<Vec<Vec<f64>>>,
    /// ... or a bulk-data deck whose MKAERO1/MKAERO2 cards give them, and its AERO card REFC.
    pub q_deck: Option<String>,
    /// Roger lag roots of the RFA: a list of reduced frequencies (default 0.05, 0.15, 0.4,
    /// 1.0), a count of lags to search, or "auto" (four, searched).
    pub rfa_lags: Option<RawLags>,
    /// "roger" (default) or "minimum_state".
    pub rfa: Option<String>,
    /// Weighting of the minimum-state fit: "physical" (default), "normalized" or "none".
    pub rfa_weighting: Option<String>,
    /// `U_ref` of the physical weighting, m/s (default: the middle of the analysis sweep).
    pub rfa_reference_velocity_m_s: Option<f64>,
}

/// `aerodynamics.rfa_lags`: the lags, a number of lags to search, or `"auto"`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum RawLags {
    List(Vec<f64>),
    Count(i64),
    Word(String),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFlight {
    pub altitude_m: f64,
    pub velocity_m_s: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawActuator {
    /// "nitrogen" or "air".
    #[serde(default = "nitrogen")]
    pub gas: String,
    pub supply_pressure_pa: f64,
    pub atmospheric_pressure_pa: Option<f64>,
    pub gas_temperature_k: f64,
    pub piston_area_m2: f64,
    pub arm_m: f64,
    pub cylinder_volume_m3: f64,
    pub fill_orifice_area_m2: f64,
    pub vent_orifice_area_m2: f64,
    #[serde(default = "discharge")]
    pub discharge_coefficient: f64,
    pub pwm_frequency_hz: f64,
    pub duty_cycle_percent: f64,
    #[serde(default)]
    pub friction_static: f64,
    #[serde(default)]
    pub friction_dynamic: f64,
    /// Eq 16's `P_s`, the O-ring's assembly pressure, Pa (default: the supply pressure).
    pub oring_assembly_pressure_pa: Option<f64>,
    // Options beyond the paper (docs/theory.md §8.9 and the README's [actuator] row); each default reproduces the paper.
    pub polytropic_exponent: Option<f64>,
    pub laminar_band: Option<f64>,
    pub dead_volume_m3: Option<f64>,
    pub valve_opening_delay_s: Option<f64>,
    pub valve_closing_delay_s: Option<f64>,
    pub supply_bottle_volume_m3: Option<f64>,
    pub leak_effective_area_m2: Option<f64>,
    pub supply_backflow: Option<bool>,
    /// The friction law at rest: "stick" (default), "regularized" or "sign".
    pub friction_law: Option<String>,
    /// `ω_ε` of the regularized law, rad/s.
    pub friction_velocity_scale_rad_s: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAnalysis {
    pub velocity_min_m_s: Option<f64>,
    pub velocity_max_m_s: Option<f64>,
    pub velocity_points: Option<usize>,
    pub time_step_s: Option<f64>,
    pub duration_s: Option<f64>,
    pub friction_duration_s: Option<f64>,
    pub pitch_limit_deg: Option<f64>,
    pub moment_hold: Option<String>,
}

fn one() -> f64 {
    1.0
}
fn half() -> f64 {
    0.5
}
fn discharge() -> f64 {
    0.8
}
fn thirteen() -> usize {
    13
}
fn two() -> usize {
    2
}
fn four() -> usize {
    4
}
fn six() -> usize {
    6
}
fn first_order() -> String {
    "first_order".into()
}
fn nitrogen() -> String {
    "nitrogen".into()
}
