//! The equivalent linear system of the paper (Eq 17): the pneumatic actuator replaced by a
//! hinge spring `K_θ = n d² Ā² Σᵢ Pᵢ/Vᵢ` from the steady-state `P/V` of a nonlinear run (max,
//! mean or min over the last PWM cycle, both cylinders counted; `n` = 1 for the isothermal
//! gas), and linear flutter of the fin held by it.
//!
//! The spring is added in modal space on the free-pitch basis of the simulation
//! ([`AeroelasticSystem::with_modal_pitch_spring`]), so the linear system is the linearization
//! of the simulated one with the same modes and modal damping (recomputing the modes with the
//! spring would give the new elastic pitch mode the model's modal damping, which the gas spring
//! of the simulation does not have).

use serde::Serialize;

use crate::analysis::linear_flutter::linear_flutter;
use crate::flutter::FlutterError;
use crate::simulate::{DutyCommand, SimulationError, SimulationOptions, simulate};
use crate::system::AeroelasticSystem;

/// Which steady-state `P/V` defines the spring.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Spring {
    #[default]
    Max,
    Mean,
    Min,
}

impl Spring {
    pub const ALL: [Spring; 3] = [Spring::Max, Spring::Mean, Spring::Min];

    /// The spring's name as the JSON and CSV spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Max => "max",
            Self::Mean => "mean",
            Self::Min => "min",
        }
    }
}

/// Errors of the equivalent analysis.
#[derive(Debug, thiserror::Error)]
pub enum EquivalentError {
    #[error("nonlinear run for the steady-state P/V: {0}")]
    Simulation(#[from] SimulationError),
    #[error("linear flutter of the equivalent system: {0}")]
    Flutter(#[from] FlutterError),
    #[error(
        "the nonlinear run at {velocity_m_s} m/s, DC {dc_percent} % did not reach a steady saw \
         tooth ({response}); choose a lower --velocity for the P/V"
    )]
    NotSteady {
        velocity_m_s: f64,
        dc_percent: f64,
        response: String,
    },
}

/// One equivalent spring and its linear flutter (a line of `equivalent.csv`).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct EquivalentPoint {
    pub dc_percent: f64,
    pub spring: Spring,
    pub stiffness_nm_per_rad: f64,
    /// Lowest flutter (or divergence) velocity in the model's sweep, m/s; `None` if none, and
    /// when the system is already unstable at the sweep's first velocity (see below).
    pub flutter_velocity_m_s: Option<f64>,
    /// The sweep's first velocity when the system is already unstable there (the crossing lies
    /// below the sweep), m/s.
    pub unstable_at_sweep_start_m_s: Option<f64>,
    pub frequency_hz: Option<f64>,
    /// The steady-state `Σ P/V` behind the spring, Pa/m³.
    pub p_over_v_sum_pa_m3: f64,
    /// The velocity of the nonlinear run that gave `P/V`, m/s.
    pub reference_velocity_m_s: f64,
}

/// The three springs (max, mean, min) at duty cycle `dc` (signed fraction) from a nonlinear run
/// at `velocity_m_s`, and the linear flutter of each over `velocities_m_s`.
pub fn equivalent_boundary(
    sys: &AeroelasticSystem,
    dc: f64,
    velocity_m_s: f64,
    options: SimulationOptions,
    velocities_m_s: &[f64],
) -> Result<Vec<EquivalentPoint>, EquivalentError> {
    let n = options.pneumatic.polytropic_exponent;
    let r = simulate(
        sys,
        velocity_m_s,
        &DutyCommand::step(dc).map_err(crate::simulate::SimulationError::from)?,
        options,
    )?;
    if r.stop.stopped() || r.summary.response == crate::simulate::Response::Diverging {
        return Err(EquivalentError::NotSteady {
            velocity_m_s,
            dc_percent: 100.0 * dc,
            response: r.summary.response.name().to_string(),
        });
    }
    let act = sys.model.actuator.ok_or(SimulationError::NoActuator)?;
    let ad = act.piston_area_m2 * act.arm_m;
    let pv = &r.summary.p_over_v_pa_m3;
    let mut out = Vec::with_capacity(3);
    for spring in Spring::ALL {
        let s = match spring {
            Spring::Max => pv.max[0] + pv.max[1],
            Spring::Mean => pv.mean[0] + pv.mean[1],
            Spring::Min => pv.min[0] + pv.min[1],
        };
        let k = n * ad * ad * s;
        let f = linear_flutter(&sys.with_modal_pitch_spring(k), velocities_m_s)?;
        let start = f.unstable_at_start.first();
        let first = if start.is_some() {
            None
        } else {
            f.flutter.first()
        };
        out.push(EquivalentPoint {
            dc_percent: crate::boundary::percent(dc),
            spring,
            stiffness_nm_per_rad: k,
            flutter_velocity_m_s: first.map(|p| p.velocity_m_s),
            unstable_at_sweep_start_m_s: start.map(|p| p.velocity_m_s),
            frequency_hz: first.or(start).map(|p| p.frequency_hz),
            p_over_v_sum_pa_m3: s,
            reference_velocity_m_s: velocity_m_s,
        });
    }
    Ok(out)
}

/// How the caller names an equivalent request's options in messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EquivalentNames {
    pub dc: &'static str,
    pub velocity: &'static str,
    pub velocity_start: &'static str,
    /// The boundary search's options (the nonlinear comparison).
    pub boundary: super::boundary::BoundaryNames,
}

impl EquivalentNames {
    /// The command line's flags.
    pub const FLAGS: Self = Self {
        dc: "--dc",
        velocity: "--velocity",
        velocity_start: "--velocity-start",
        boundary: super::boundary::BoundaryNames::FLAGS,
    };
    /// Keyword arguments (the Python package).
    pub const KEYWORDS: Self = Self {
        dc: "dc",
        velocity: "velocity",
        velocity_start: "velocity_start",
        boundary: super::boundary::BoundaryNames::KEYWORDS,
    };
}

/// An equivalent-system request (the paper's Figs 6-7): the duty cycles (percent, default 0,
/// 5, …, 100), the velocity of the nonlinear run whose steady `P/V` defines the springs
/// (default the model's `[flight] velocity_m_s`), and optionally the nonlinear paper-criterion
/// boundary at the same duty cycles (no friction), searched from `velocity_start_m_s`
/// (default: 90 % of the lowest equivalent flutter velocity, not below the model's
/// `velocity_min_m_s`: far below flutter the static deflection at high DC can reach the
/// divergence guard).
#[derive(Debug, Clone, PartialEq)]
pub struct EquivalentRequest {
    pub dc_percent: Option<Vec<f64>>,
    pub velocity_m_s: Option<f64>,
    pub with_nonlinear: bool,
    pub velocity_start_m_s: Option<f64>,
    pub names: EquivalentNames,
}

impl Default for EquivalentRequest {
    fn default() -> Self {
        Self {
            dc_percent: None,
            velocity_m_s: None,
            with_nonlinear: false,
            velocity_start_m_s: None,
            names: EquivalentNames::FLAGS,
        }
    }
}

/// Why an equivalent request is refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum EquivalentRequestError {
    #[error("{0}")]
    Refused(String),
    #[error("{file}: cannot build the aeroelastic system")]
    System {
        file: std::path::PathBuf,
        #[source]
        source: crate::system::SystemError,
    },
    #[error("equivalent system at DC {dc_percent} %")]
    Point {
        dc_percent: f64,
        #[source]
        source: EquivalentError,
    },
    #[error(transparent)]
    Boundary(#[from] super::boundary::BoundaryError),
}

/// The equivalent springs and their flutter, and the nonlinear boundary if asked: the
/// `equivalent --json` object of the command line.
#[derive(Debug, Clone, Serialize)]
pub struct EquivalentReport {
    pub model: String,
    pub reference_velocity_m_s: f64,
    /// Three springs (max, mean, min P/V) per duty cycle, in the order asked.
    pub boundary: Vec<EquivalentPoint>,
    pub nonlinear: Option<Vec<super::boundary::BoundaryRow>>,
    pub wall_time_s: f64,
}

/// The equivalent system of `model` as `r` asks; `tick` is called once per finished duty
/// cycle of each stage (springs, then the nonlinear boundary).
pub fn equivalent(
    model: &crate::model::Model,
    r: &EquivalentRequest,
    tick: &(dyn Fn() + Sync),
) -> Result<EquivalentReport, EquivalentRequestError> {
    use super::boundary::{BoundaryRequest, plan};
    let refuse = EquivalentRequestError::Refused;
    let n = r.names;
    if model.actuator.is_none() {
        return Err(refuse(format!(
            "{}: the model has no [actuator] table; equivalent needs the pneumatic actuator",
            model.file.display()
        )));
    }
    let dcs = r
        .dc_percent
        .clone()
        .unwrap_or_else(super::boundary::all_duty_cycles);
    super::checks::duty_cycles(&dcs, n.dc).map_err(refuse)?;
    let u_ref = r
        .velocity_m_s
        .or(model.flight.velocity_m_s)
        .ok_or_else(|| {
            refuse(format!(
                "{}: no reference velocity for the steady P/V: give {} or [flight] velocity_m_s",
                model.file.display(),
                n.velocity
            ))
        })?;
    super::checks::velocity(n.velocity, u_ref, model).map_err(refuse)?;
    if let Some(u) = r.velocity_start_m_s {
        super::checks::velocity(n.velocity_start, u, model).map_err(refuse)?;
    }
    let sys = AeroelasticSystem::build(model, Some(0.0)).map_err(|source| {
        EquivalentRequestError::System {
            file: model.file.clone(),
            source,
        }
    })?;
    let velocities = super::linear_flutter::default_velocities(&sys);
    let options = crate::simulate::options_for_model(model);
    let clock = std::time::Instant::now();
    let fractions: Vec<f64> = dcs.iter().map(|d| d / 100.0).collect();
    let results = crate::boundary::sweep_duty_cycles(
        &fractions,
        |dc| equivalent_boundary(&sys, dc, u_ref, options.clone(), &velocities),
        |_| tick(),
    );
    let mut points = Vec::new();
    for (r, &d) in results.into_iter().zip(&dcs) {
        points.extend(r.map_err(|source| EquivalentRequestError::Point {
            dc_percent: d,
            source,
        })?);
    }
    let nonlinear = if r.with_nonlinear {
        let lowest = points
            .iter()
            .filter_map(|p| p.flutter_velocity_m_s)
            .fold(f64::INFINITY, f64::min);
        let floor = model.analysis.velocity_min_m_s;
        let start = r.velocity_start_m_s.unwrap_or(if lowest.is_finite() {
            (0.9 * lowest).floor().max(floor)
        } else {
            floor
        });
        let request = BoundaryRequest {
            dc_percent: Some(dcs.clone()),
            velocity_start_m_s: Some(start),
            names: n.boundary,
            ..BoundaryRequest::default()
        };
        Some(
            plan(model, &request)?
                .run(model, &[], &|_| tick())?
                .boundary,
        )
    } else {
        None
    };
    Ok(EquivalentReport {
        model: model.name.clone(),
        reference_velocity_m_s: u_ref,
        boundary: points,
        nonlinear,
        wall_time_s: clock.elapsed().as_secs_f64(),
    })
}
