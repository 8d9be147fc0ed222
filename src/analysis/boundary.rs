//! The nonlinear flutter boundary of a model with an actuator over duty cycles (the paper's
//! Fig 5), by one of three criteria: the paper's first beating response of the step command
//! (Eq 9-16 marched in 5 then 1 m/s steps), the damping of a perturbation strobed once per PWM
//! period, or the Floquet multipliers of the periodic orbit (docs/boundaries.md). DC 0 (no
//! pulse) is the vented fin–gas equilibrium's linear stability for every criterion. Duty
//! cycles run in parallel; the rows keep the order asked and serialize to exactly the
//! `boundary --json` rows of the command line. The one place that turns a boundary request
//! into searches: the command line, `study`, `envelope`, `reproduce` and the Python package
//! call it.

use std::path::PathBuf;

use serde::Serialize;

use crate::boundary::equilibrium::{EquilibriumBoundary, vented_boundary};
use crate::boundary::floquet::{
    FloquetBoundary, FloquetOptions, FloquetProtocol, floquet_boundary,
};
use crate::boundary::{
    BisectionProtocol, DampingBoundary, DampingOptions, PaperBoundary, PaperProtocol,
    damping_boundary, paper_boundary, sweep_tasks,
};
use crate::limits::time_steps;
use crate::model::Model;
use crate::simulate::{SimulationOptions, options_for_model};
use crate::stability::floquet::Departure;
use crate::system::{AeroelasticSystem, SystemError};

use super::checks::{self, SearchNames};

/// Stability criterion of a boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    /// The paper's: first beating response, 5 m/s then 1 m/s velocity steps.
    Paper,
    /// Perturbation difference of two runs, strobed once per PWM period and fitted by matrix
    /// pencil; `σ = 0` bisected to the tolerance.
    Damping,
    /// Floquet multipliers of the periodic orbit: Newton shooting of the exact one-cycle map;
    /// `max|μ| = 1` bisected to the tolerance.
    Floquet,
}

impl Criterion {
    /// The criterion's name as the command line and the JSON spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Damping => "damping",
            Self::Floquet => "floquet",
        }
    }

    /// The criterion by name (`paper`, `damping`, `floquet`).
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::Paper, Self::Damping, Self::Floquet]
            .into_iter()
            .find(|c| c.name() == name)
    }

    /// Its name in titles ("paper criterion").
    pub fn title(self) -> &'static str {
        match self {
            Self::Paper => "paper criterion",
            Self::Damping => "damping criterion",
            Self::Floquet => "Floquet criterion",
        }
    }
}

/// Which O-ring friction cases of Eq 16 a request computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrictionCases {
    /// Without friction (the default).
    #[default]
    Off,
    /// With the model's f1, f2.
    On,
    /// Both, without then with (the paper's Fig 5).
    Both,
}

impl FrictionCases {
    /// The cases in the order they are computed and reported.
    pub fn cases(self) -> Vec<bool> {
        match self {
            Self::Off => vec![false],
            Self::On => vec![true],
            Self::Both => vec![false, true],
        }
    }
}

/// One duty cycle's boundary: the `boundary` array of the JSON, a line of `boundary.csv`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, serde::Deserialize)]
pub struct BoundaryRow {
    pub dc_percent: f64,
    pub friction: bool,
    pub flutter_velocity_m_s: Option<f64>,
    pub frequency_hz: Option<f64>,
    pub response_at_boundary: Option<String>,
    /// Highest velocity found stable below the boundary (paper: converging; damping: the stable
    /// end of the final bracket), m/s.
    pub last_stable_m_s: Option<f64>,
    /// True when the first analysable velocity already fluttered: no stable velocity below it,
    /// so no flutter velocity (see `unstable_from_m_s`).
    pub at_sweep_start: bool,
    /// With `at_sweep_start`: the lowest velocity found unstable, m/s.
    pub unstable_from_m_s: Option<f64>,
    /// The highest velocity below the boundary (or up to the maximum, without one) where the
    /// run ended at a limit instead of a flutter statement, m/s, and that limit
    /// (`static_limit`: the steady hinge moment drives the fin past the pitch guard;
    /// `stroke_limit`: a piston bottoms out; `undetermined`).
    pub limit_up_to_m_s: Option<f64>,
    pub limit: Option<String>,
    pub simulations: usize,
    /// Floquet: how the dominant multiplier leaves the unit circle (plus_one, minus_one,
    /// complex_pair).
    pub departure: Option<String>,
    /// Floquet: the dominant multiplier's frequency folded into [0, f_p/2], Hz.
    pub folded_frequency_hz: Option<f64>,
    /// Why the search failed at this duty cycle (the row then has no velocity).
    pub error: Option<String>,
}

impl BoundaryRow {
    /// A duty cycle whose search failed: kept in the table (no velocity) with the reason, so
    /// one degenerate point does not lose the rest of the sweep.
    pub fn failed(dc_percent: f64, friction: bool, reason: String) -> Self {
        Self {
            dc_percent,
            friction,
            flutter_velocity_m_s: None,
            frequency_hz: None,
            response_at_boundary: Some("failed".into()),
            last_stable_m_s: None,
            at_sweep_start: false,
            unstable_from_m_s: None,
            limit_up_to_m_s: None,
            limit: None,
            simulations: 0,
            departure: None,
            folded_frequency_hz: None,
            error: Some(reason),
        }
    }

    /// No answer: the search failed, or found no stable velocity below instability.
    pub fn unresolved(&self) -> bool {
        self.error.is_some() || self.at_sweep_start
    }

    /// What the row says besides its velocity: where the search met a limit, and why it has
    /// no velocity (`lengthen` and `lower` name the run-length and start options).
    pub fn note(&self, duration: &str, velocity_start: &str) -> String {
        let mut note = String::new();
        if let (Some(u), Some(kind)) = (self.limit_up_to_m_s, self.limit.as_deref()) {
            note.push_str(&format!("  {} up to {u:.1} m/s", kind.replace('_', " ")));
        }
        if self.at_sweep_start {
            let u = self.unstable_from_m_s.unwrap_or(f64::NAN);
            note.push_str(&match self.limit.as_deref() {
                Some("undetermined") => format!(
                    "  (unstable from {u:.1} m/s; the runs below were undetermined, their transient outlasting the run: lengthen {duration}; no boundary)"
                ),
                Some(_) => format!(
                    "  (unstable from {u:.1} m/s, the first velocity above the limit: flutter sets in where the fin cannot be trimmed; no boundary)"
                ),
                None => format!(
                    "  (unstable from {u:.1} m/s, the first velocity analysed: the boundary lies below it; lower {velocity_start})"
                ),
            });
        } else if self.limit.as_deref() == Some("undetermined") {
            note.push_str(&format!(
                "  (undetermined runs: their transient outlasts the run; lengthen {duration})"
            ));
        }
        note
    }
}

impl From<&PaperBoundary> for BoundaryRow {
    fn from(b: &PaperBoundary) -> Self {
        Self {
            dc_percent: b.dc_percent,
            friction: b.friction,
            flutter_velocity_m_s: b.flutter_velocity_m_s,
            frequency_hz: b.frequency_hz,
            response_at_boundary: b.response_at_boundary.map(|r| r.name().to_string()),
            last_stable_m_s: b.last_converging_m_s,
            at_sweep_start: b.at_sweep_start,
            unstable_from_m_s: b.unstable_from_m_s,
            limit_up_to_m_s: b.limit_up_to_m_s,
            limit: b.limit_outcome.map(|r| r.name().to_string()),
            simulations: b.runs.len(),
            departure: None,
            folded_frequency_hz: None,
            error: None,
        }
    }
}

impl From<&DampingBoundary> for BoundaryRow {
    fn from(b: &DampingBoundary) -> Self {
        Self {
            dc_percent: b.dc_percent,
            friction: b.friction,
            flutter_velocity_m_s: b.flutter_velocity_m_s,
            frequency_hz: b.frequency_hz,
            response_at_boundary: None,
            last_stable_m_s: b.bracket_m_s.map(|(a, _)| a),
            at_sweep_start: b.at_sweep_start,
            unstable_from_m_s: b.unstable_from_m_s,
            limit_up_to_m_s: b.limit_up_to_m_s,
            limit: b.limit_outcome.map(|r| r.name().to_string()),
            // Three runs per point: up to the window, then the reference and the perturbed
            // continuation.
            simulations: 3 * b.evaluations.len(),
            departure: None,
            folded_frequency_hz: None,
            error: None,
        }
    }
}

impl From<&EquilibriumBoundary> for BoundaryRow {
    fn from(b: &EquilibriumBoundary) -> Self {
        Self {
            dc_percent: 0.0,
            friction: false,
            flutter_velocity_m_s: b.flutter_velocity_m_s,
            frequency_hz: b.frequency_hz,
            response_at_boundary: Some("vented_equilibrium".into()),
            last_stable_m_s: b.bracket_m_s.map(|(a, _)| a),
            at_sweep_start: b.at_sweep_start,
            unstable_from_m_s: b.unstable_from_m_s,
            limit_up_to_m_s: None,
            limit: None,
            simulations: 0,
            departure: None,
            folded_frequency_hz: None,
            error: None,
        }
    }
}

/// The snake_case name of a departure, as in the JSON and CSV outputs.
pub fn departure_name(d: Departure) -> &'static str {
    match d {
        Departure::PlusOne => "plus_one",
        Departure::MinusOne => "minus_one",
        Departure::ComplexPair => "complex_pair",
    }
}

impl From<&FloquetBoundary> for BoundaryRow {
    fn from(b: &FloquetBoundary) -> Self {
        Self {
            dc_percent: b.dc_percent,
            friction: b.friction,
            flutter_velocity_m_s: b.flutter_velocity_m_s,
            frequency_hz: b.frequency_hz,
            response_at_boundary: None,
            last_stable_m_s: b.bracket_m_s.map(|(a, _)| a),
            at_sweep_start: b.at_sweep_start,
            unstable_from_m_s: b.unstable_from_m_s,
            limit_up_to_m_s: b.limit_up_to_m_s,
            limit: b.limit_outcome.map(|r| r.name().to_string()),
            simulations: b.evaluations.iter().map(|e| e.map_evaluations).sum(),
            departure: b.departure.map(|d| departure_name(d).to_string()),
            folded_frequency_hz: b.folded_frequency_hz,
            error: None,
        }
    }
}

/// One run of the paper's protocol (a line of `runs.csv`).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct PaperRunRecord {
    pub dc_percent: f64,
    pub friction: bool,
    pub velocity_m_s: f64,
    pub response: &'static str,
    pub envelope_growth_per_cycle: Option<f64>,
}

/// One Floquet analysis of the search (a line of `evaluations.csv`).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct FloquetRecord {
    pub dc_percent: f64,
    pub friction: bool,
    pub velocity_m_s: f64,
    pub largest_multiplier_modulus: f64,
    pub exponent_per_s: f64,
    pub folded_frequency_hz: f64,
    pub departure: &'static str,
    pub orbit_residual: f64,
    pub cycle_simulations: usize,
}

/// One damping evaluation of the search (a line of `evaluations.csv`).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct DampingRecord {
    pub dc_percent: f64,
    pub friction: bool,
    pub velocity_m_s: f64,
    pub multiplier_modulus: f64,
    pub growth_rate_per_s: f64,
    pub frequency_hz: Option<f64>,
    pub damping_ratio: Option<f64>,
}

/// The per-evaluation detail of a boundary search, by criterion.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoundaryDetails {
    pub paper_runs: Vec<PaperRunRecord>,
    pub floquet: Vec<FloquetRecord>,
    pub damping: Vec<DampingRecord>,
}

impl BoundaryDetails {
    fn of_paper(b: &PaperBoundary) -> Self {
        Self {
            paper_runs: b
                .runs
                .iter()
                .map(|r| PaperRunRecord {
                    dc_percent: b.dc_percent,
                    friction: b.friction,
                    velocity_m_s: r.velocity_m_s,
                    response: r.response.name(),
                    envelope_growth_per_cycle: r.envelope_growth_per_cycle,
                })
                .collect(),
            ..Self::default()
        }
    }

    fn of_floquet(b: &FloquetBoundary) -> Self {
        Self {
            floquet: b
                .evaluations
                .iter()
                .map(|e| FloquetRecord {
                    dc_percent: b.dc_percent,
                    friction: b.friction,
                    velocity_m_s: e.velocity_m_s,
                    largest_multiplier_modulus: e.largest_modulus,
                    exponent_per_s: e.exponent_per_s,
                    folded_frequency_hz: e.folded_frequency_hz,
                    departure: departure_name(e.departure),
                    orbit_residual: e.orbit_residual,
                    cycle_simulations: e.map_evaluations,
                })
                .collect(),
            ..Self::default()
        }
    }

    fn of_damping(b: &DampingBoundary) -> Self {
        Self {
            damping: b
                .evaluations
                .iter()
                .map(|e| DampingRecord {
                    dc_percent: b.dc_percent,
                    friction: b.friction,
                    velocity_m_s: e.velocity_m_s,
                    multiplier_modulus: e.multiplier_modulus,
                    growth_rate_per_s: e.growth_rate_per_s,
                    frequency_hz: e.frequency_hz,
                    damping_ratio: e.damping_ratio,
                })
                .collect(),
            ..Self::default()
        }
    }

    fn append(&mut self, other: Self) {
        self.paper_runs.extend(other.paper_runs);
        self.floquet.extend(other.floquet);
        self.damping.extend(other.damping);
    }
}

/// The settings of one boundary search: the velocity range and steps, the bisection tolerance
/// and each run's length (without and with friction) and step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundarySearch {
    pub start_m_s: f64,
    pub max_m_s: f64,
    pub coarse_m_s: f64,
    pub fine_m_s: f64,
    pub tolerance_m_s: f64,
    pub duration_s: f64,
    /// The length of a run with O-ring friction, s.
    pub friction_duration_s: f64,
    pub time_step_s: f64,
    /// The fin's initial pitch, deg (0: the paper's start at rest; the paper and damping
    /// criteria, [`checks::disturbed_state`]).
    pub disturbance_deg: f64,
}

/// The paper's velocity steps, m/s (coarse, fine).
pub const PAPER_STEPS_M_S: (f64, f64) = (5.0, 1.0);
/// The default bisection tolerance of the damping and Floquet criteria, m/s.
pub const DEFAULT_TOLERANCE_M_S: f64 = 0.05;
/// The duty cycles of the paper's Fig 5, percent (5, 10, …, 100).
pub fn paper_duty_cycles() -> Vec<f64> {
    (1..=20).map(|k| 5.0 * k as f64).collect()
}

/// The vented equilibrium (DC 0) and the paper's duty cycles, percent (0, 5, …, 100).
pub fn all_duty_cycles() -> Vec<f64> {
    (0..=20).map(|k| 5.0 * k as f64).collect()
}

impl BoundarySearch {
    /// The defaults for `model`: its `[analysis]` sweep and runs, the paper's steps, 0.05 m/s.
    pub fn of_model(model: &Model) -> Self {
        Self {
            start_m_s: model.analysis.velocity_min_m_s,
            max_m_s: model.analysis.velocity_max_m_s,
            coarse_m_s: PAPER_STEPS_M_S.0,
            fine_m_s: PAPER_STEPS_M_S.1,
            tolerance_m_s: DEFAULT_TOLERANCE_M_S,
            duration_s: model.analysis.duration_s,
            friction_duration_s: model.analysis.friction_duration_s,
            time_step_s: model.analysis.time_step_s,
            disturbance_deg: 0.0,
        }
    }

    /// The run length of a case, s.
    pub fn duration_for(&self, friction: bool) -> f64 {
        if friction {
            self.friction_duration_s
        } else {
            self.duration_s
        }
    }

    /// The range and steps checked against `model` ([`checks::sweep`]).
    pub fn check_range(&self, model: &Model, names: &SearchNames) -> Result<(), String> {
        checks::sweep(
            (self.start_m_s, self.max_m_s),
            (self.coarse_m_s, self.fine_m_s, self.tolerance_m_s),
            model,
            names,
        )
    }

    /// The run lengths checked against `model`'s PWM: at least 8 periods (the classifier reads
    /// the envelope over the second half of each run), a step shorter than the run, and at most
    /// [`crate::limits::MAX_TIME_STEPS`] steps. `friction_name` names the friction run length
    /// where it is not `names.duration` (the model's key).
    pub fn check_run(
        &self,
        model: &Model,
        names: &SearchNames,
        friction_name: &str,
    ) -> Result<(), String> {
        Self::check_length(
            self.duration_s,
            self.time_step_s,
            model,
            names,
            names.duration,
        )?;
        Self::check_length(
            self.friction_duration_s,
            self.time_step_s,
            model,
            names,
            friction_name,
        )
    }

    fn check_length(
        duration: f64,
        dt: f64,
        model: &Model,
        names: &SearchNames,
        duration_name: &str,
    ) -> Result<(), String> {
        let period = 1.0 / model.actuator.map_or(25.0, |s| s.pwm_frequency_hz);
        if !(duration.is_finite() && duration >= 8.0 * period) {
            return Err(format!(
                "{duration_name} {duration}: allowed is at least 8 PWM periods ({:.3} s): the classifier reads the envelope over the second half of each run",
                8.0 * period
            ));
        }
        if !(dt.is_finite() && dt > 0.0 && dt < duration) {
            return Err(format!(
                "{} {dt}: allowed is a finite time step > 0 s, shorter than the duration",
                names.dt
            ));
        }
        time_steps(duration, dt, (duration_name, names.dt)).map(|_| ())
    }

    fn simulation(&self, model: &Model, friction: bool) -> SimulationOptions {
        SimulationOptions {
            time_step_s: self.time_step_s,
            duration_s: self.duration_for(friction),
            friction,
            ..options_for_model(model)
        }
    }
}

/// An error and its causes on one line, after `context` (as the command line prints a failed
/// duty cycle's reason).
fn reason(context: &str, e: &(dyn std::error::Error + 'static)) -> String {
    [context.to_string(), e.to_string()]
        .into_iter()
        .chain(crate::errors::new_causes(e))
        .collect::<Vec<_>>()
        .join(": ")
}

/// DC 0 with friction: the fin rests in stiction.
fn stiction_reason(friction_off: &str) -> String {
    format!(
        "DC 0 with friction: the fin rests in stiction, whose linearization is not defined; allowed without friction{friction_off}"
    )
}

/// One duty cycle's boundary (percent) by `criterion`, and its detail (DC 0: the vented
/// equilibrium); a failed search is a failed row with its reason. `friction_off` completes
/// the stiction refusal at DC 0 with the option that turns friction off (` (--no-friction)`).
fn row_and_details(
    sys: &AeroelasticSystem,
    dc_percent: f64,
    criterion: Criterion,
    friction: bool,
    s: &BoundarySearch,
    friction_off: &str,
) -> (BoundaryRow, BoundaryDetails) {
    let mut simulation = s.simulation(&sys.model, friction);
    let dc = dc_percent / 100.0;
    let context = if dc_percent == 0.0 {
        "boundary at DC 0 % (vented equilibrium)".to_string()
    } else {
        format!("boundary at DC {dc_percent} %")
    };
    let failed = |e: &(dyn std::error::Error + 'static)| {
        (
            BoundaryRow::failed(dc_percent, friction, reason(&context, e)),
            BoundaryDetails::default(),
        )
    };
    if s.disturbance_deg != 0.0 {
        match checks::disturbed_state(sys, s.start_m_s, s.disturbance_deg, "disturbance") {
            Ok(x0) => simulation.initial_state = Some(x0),
            Err(why) => {
                return (
                    BoundaryRow::failed(dc_percent, friction, format!("{context}: {why}")),
                    BoundaryDetails::default(),
                );
            }
        }
    }
    if dc_percent == 0.0 {
        if friction {
            return (
                BoundaryRow::failed(dc_percent, friction, stiction_reason(friction_off)),
                BoundaryDetails::default(),
            );
        }
        return match vented_boundary(
            sys,
            s.start_m_s,
            s.max_m_s,
            s.coarse_m_s,
            s.tolerance_m_s,
            &simulation,
        ) {
            Ok(b) => (BoundaryRow::from(&b), BoundaryDetails::default()),
            Err(e) => failed(&e),
        };
    }
    match criterion {
        Criterion::Paper => {
            let protocol = PaperProtocol {
                velocity_start_m_s: s.start_m_s,
                velocity_max_m_s: s.max_m_s,
                coarse_step_m_s: s.coarse_m_s,
                fine_step_m_s: s.fine_m_s,
                simulation,
            };
            match paper_boundary(sys, dc, &protocol) {
                Ok(b) => (BoundaryRow::from(&b), BoundaryDetails::of_paper(&b)),
                Err(e) => failed(&e),
            }
        }
        Criterion::Floquet => {
            let protocol = FloquetProtocol {
                velocity_start_m_s: s.start_m_s,
                velocity_max_m_s: s.max_m_s,
                coarse_step_m_s: s.coarse_m_s,
                tolerance_m_s: s.tolerance_m_s,
                simulation,
                floquet: FloquetOptions::default(),
            };
            match floquet_boundary(sys, dc, &protocol) {
                Ok(b) => (BoundaryRow::from(&b), BoundaryDetails::of_floquet(&b)),
                Err(e) => failed(&e),
            }
        }
        Criterion::Damping => {
            let protocol = BisectionProtocol {
                velocity_start_m_s: s.start_m_s,
                velocity_max_m_s: s.max_m_s,
                coarse_step_m_s: s.coarse_m_s,
                tolerance_m_s: s.tolerance_m_s,
                simulation,
                damping: DampingOptions::default(),
            };
            match damping_boundary(sys, dc, &protocol) {
                Ok(b) => (BoundaryRow::from(&b), BoundaryDetails::of_damping(&b)),
                Err(e) => failed(&e),
            }
        }
    }
}

/// One duty cycle's boundary (percent) by `criterion` as a row, as `boundary` computes it
/// (DC 0: the vented equilibrium); a failed search is a failed row with its reason.
pub fn boundary_row(
    sys: &AeroelasticSystem,
    dc_percent: f64,
    criterion: Criterion,
    friction: bool,
    s: &BoundarySearch,
) -> BoundaryRow {
    row_and_details(sys, dc_percent, criterion, friction, s, "").0
}

/// How the caller names a boundary request's options in messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoundaryNames {
    pub dc: &'static str,
    pub search: SearchNames,
    /// Appended to the DC 0 stiction refusal: the option that turns friction off.
    pub friction_off: &'static str,
}

impl BoundaryNames {
    /// The command line's flags.
    pub const FLAGS: Self = Self {
        dc: "--dc",
        search: SearchNames::FLAGS,
        friction_off: " (--no-friction)",
    };
    /// Keyword arguments (the Python package).
    pub const KEYWORDS: Self = Self {
        dc: "dc",
        search: SearchNames::KEYWORDS,
        friction_off: " (friction=False)",
    };
}

/// A boundary request: the duty cycles, the criterion, the friction cases, and overrides of
/// the model's search (`None`: the model's `[analysis]` and the paper's steps).
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryRequest {
    /// Percent (default: 5, 10, …, 100, the paper's Fig 5); 0 is the vented equilibrium.
    pub dc_percent: Option<Vec<f64>>,
    pub criterion: Criterion,
    pub friction: FrictionCases,
    pub velocity_start_m_s: Option<f64>,
    pub velocity_max_m_s: Option<f64>,
    /// Coarse and fine velocity steps, m/s.
    pub steps_m_s: Option<(f64, f64)>,
    pub tolerance_m_s: Option<f64>,
    /// The length of every run, with and without friction (default: the model's
    /// `duration_s` and `friction_duration_s`).
    pub duration_s: Option<f64>,
    pub time_step_s: Option<f64>,
    /// The fin's initial pitch, deg (`None`: at rest, the paper's step); the paper and
    /// damping criteria, pulsed duty cycles.
    pub disturbance_deg: Option<f64>,
    pub names: BoundaryNames,
}

impl Default for BoundaryRequest {
    fn default() -> Self {
        Self {
            dc_percent: None,
            criterion: Criterion::Paper,
            friction: FrictionCases::Off,
            velocity_start_m_s: None,
            velocity_max_m_s: None,
            steps_m_s: None,
            tolerance_m_s: None,
            duration_s: None,
            time_step_s: None,
            disturbance_deg: None,
            names: BoundaryNames::FLAGS,
        }
    }
}

/// Why a boundary request is refused or cannot start; each names the model file or the
/// option. A duty cycle whose search fails is a failed row, not an error.
#[derive(Debug, thiserror::Error)]
pub enum BoundaryError {
    #[error("{0}")]
    Refused(String),
    #[error("{file}: cannot build the aeroelastic system")]
    System {
        file: PathBuf,
        #[source]
        source: SystemError,
    },
}

/// A checked request with its defaults resolved: what will be computed.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryPlan {
    pub dc_percent: Vec<f64>,
    pub criterion: Criterion,
    /// The friction cases, in order.
    pub cases: Vec<bool>,
    pub search: BoundarySearch,
    pub names: BoundaryNames,
}

/// The boundary table: the `boundary --json` object of the command line.
#[derive(Debug, Clone, Serialize)]
pub struct BoundaryReport {
    pub model: String,
    pub criterion: Criterion,
    pub velocity_start_m_s: f64,
    pub velocity_max_m_s: f64,
    pub coarse_step_m_s: f64,
    pub fine_step_m_s: f64,
    pub duration_s: f64,
    /// The length of the runs with friction, s.
    pub friction_duration_s: f64,
    pub time_step_s: f64,
    /// The fin's initial pitch, deg (0: at rest).
    pub disturbance_deg: f64,
    pub wall_time_s: f64,
    /// One row per (friction case, duty cycle), cases in order, duty cycles as asked.
    pub boundary: Vec<BoundaryRow>,
    /// The runs or evaluations behind the rows (`runs.csv`, `evaluations.csv`).
    #[serde(skip)]
    pub details: BoundaryDetails,
}

impl BoundaryReport {
    /// Rows without an answer (a failed search, or unstable from the first velocity).
    pub fn unresolved(&self) -> usize {
        self.boundary.iter().filter(|r| r.unresolved()).count()
    }
}

/// Check `r` against `model` and resolve its defaults.
pub fn plan(model: &Model, r: &BoundaryRequest) -> Result<BoundaryPlan, BoundaryError> {
    let refuse = BoundaryError::Refused;
    if model.actuator.is_none() {
        return Err(refuse(format!(
            "{}: the model has no [actuator] table; boundary needs the pneumatic actuator",
            model.file.display()
        )));
    }
    let n = r.names;
    let dcs = match &r.dc_percent {
        Some(list) => {
            checks::duty_cycles(list, n.dc).map_err(refuse)?;
            list.clone()
        }
        None => paper_duty_cycles(),
    };
    let mut search = BoundarySearch::of_model(model);
    let friction_name = match r.duration_s {
        Some(d) => {
            (search.duration_s, search.friction_duration_s) = (d, d);
            n.search.duration.to_string()
        }
        None => format!("{}: analysis.friction_duration_s", model.file.display()),
    };
    search.time_step_s = r.time_step_s.unwrap_or(search.time_step_s);
    search
        .check_run(model, &n.search, &friction_name)
        .map_err(refuse)?;
    (search.coarse_m_s, search.fine_m_s) = r.steps_m_s.unwrap_or(PAPER_STEPS_M_S);
    search.start_m_s = r.velocity_start_m_s.unwrap_or(search.start_m_s);
    search.max_m_s = r.velocity_max_m_s.unwrap_or(search.max_m_s);
    search.tolerance_m_s = r.tolerance_m_s.unwrap_or(search.tolerance_m_s);
    search.check_range(model, &n.search).map_err(refuse)?;
    if let Some(d) = r.disturbance_deg {
        let name = n.search.disturbance;
        checks::disturbance(name, d, model).map_err(refuse)?;
        if d != 0.0 && r.criterion == Criterion::Floquet {
            return Err(refuse(format!(
                "{name} {d} with the Floquet criterion: its multipliers are the periodic orbit's stability to small disturbances, whatever the start; allowed is a disturbance with the paper or damping criterion"
            )));
        }
        if d != 0.0 && dcs.contains(&0.0) {
            return Err(refuse(format!(
                "{name} {d} at DC 0: the vented equilibrium's boundary is its linear stability; allowed is a disturbance at pulsed duty cycles ({} 5-100)",
                n.dc
            )));
        }
        search.disturbance_deg = d;
    }
    Ok(BoundaryPlan {
        dc_percent: dcs,
        criterion: r.criterion,
        cases: r.friction.cases(),
        search,
        names: n,
    })
}

impl BoundaryPlan {
    /// The number of rows the plan computes.
    pub fn len(&self) -> usize {
        self.dc_percent.len() * self.cases.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Compute the plan on `model`: duty cycles in parallel, each finished row passed to
    /// `on_row` as it is done (for streaming and progress); rows of `done` (an interrupted
    /// sweep's, matched by friction and duty cycle) are taken as they are.
    pub fn run(
        &self,
        model: &Model,
        done: &[BoundaryRow],
        on_row: &(dyn Fn(&BoundaryRow) + Sync),
    ) -> Result<BoundaryReport, BoundaryError> {
        let sys =
            AeroelasticSystem::build(model, Some(0.0)).map_err(|source| BoundaryError::System {
                file: model.file.clone(),
                source,
            })?;
        let clock = std::time::Instant::now();
        let s = &self.search;
        let finished = |friction: bool, d: f64| {
            done.iter()
                .find(|r| r.friction == friction && r.dc_percent == d)
                .cloned()
        };
        // DC 0 first (one linear analysis per case), then the pulsed duty cycles of every case
        // on one queue, the cases with friction (runs of `friction_duration_s`) first: the
        // longest tasks first balance the cores ([`crate::boundary::sweep_tasks`]).
        let vented: Vec<Option<BoundaryRow>> = self
            .cases
            .iter()
            .map(|&friction| {
                (self.dc_percent.contains(&0.0) && finished(friction, 0.0).is_none()).then(|| {
                    let row = row_and_details(
                        &sys,
                        0.0,
                        self.criterion,
                        friction,
                        s,
                        self.names.friction_off,
                    )
                    .0;
                    on_row(&row);
                    row
                })
            })
            .collect();
        let mut todo: Vec<(bool, f64)> = self
            .cases
            .iter()
            .flat_map(|&friction| self.dc_percent.iter().map(move |&d| (friction, d)))
            .filter(|&(friction, d)| d != 0.0 && finished(friction, d).is_none())
            .collect();
        // Stable: within a case the duty cycles keep their order.
        todo.sort_by_key(|&(friction, _)| !friction);
        let computed = sweep_tasks(
            &todo,
            |&(friction, d)| {
                Ok::<_, std::convert::Infallible>(row_and_details(
                    &sys,
                    // The percentage through its fraction, as every pulsed row has it.
                    100.0 * (d / 100.0),
                    self.criterion,
                    friction,
                    s,
                    self.names.friction_off,
                ))
            },
            |r| {
                if let Ok((row, _)) = r {
                    on_row(row);
                }
            },
        );
        let mut fresh: Vec<Option<(BoundaryRow, BoundaryDetails)>> =
            computed.into_iter().map(Result::ok).collect();
        let mut rows = Vec::with_capacity(self.len());
        let mut details = BoundaryDetails::default();
        for (c, &friction) in self.cases.iter().enumerate() {
            for &d in &self.dc_percent {
                match finished(friction, d) {
                    Some(r) => rows.push(r),
                    None if d == 0.0 => rows.extend(vented[c].clone()),
                    None => {
                        let i = todo
                            .iter()
                            .position(|&t| t == (friction, d))
                            .expect("every pulsed row not resumed is a task");
                        if let Some((row, detail)) = fresh[i].take() {
                            rows.push(row);
                            details.append(detail);
                        }
                    }
                }
            }
        }
        Ok(BoundaryReport {
            model: model.name.clone(),
            criterion: self.criterion,
            velocity_start_m_s: s.start_m_s,
            velocity_max_m_s: s.max_m_s,
            coarse_step_m_s: s.coarse_m_s,
            fine_step_m_s: s.fine_m_s,
            duration_s: s.duration_s,
            friction_duration_s: s.friction_duration_s,
            time_step_s: s.time_step_s,
            disturbance_deg: s.disturbance_deg,
            wall_time_s: clock.elapsed().as_secs_f64(),
            boundary: rows,
            details,
        })
    }
}

/// The boundary of `model` as `r` asks (no resumed rows, no per-row callback).
pub fn boundary(model: &Model, r: &BoundaryRequest) -> Result<BoundaryReport, BoundaryError> {
    plan(model, r)?.run(model, &[], &|_| {})
}
