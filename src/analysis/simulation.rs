//! The coupled nonlinear time response of a model with an actuator (Eq 9-16): the request's
//! duty-cycle command from `t = 0` at one flight velocity, checked against the model, marched
//! by [`crate::simulate::simulate`]. On a `[structure.missile]` (the paper's Fig 10) it adds
//! the body's mean-axis heave and pitch and the three oscillations of the fin-root angle (the
//! short period, the pneumatic saw tooth, the fin pitch). The summary serializes to exactly
//! the `simulate --json` object of the command line.

use std::path::PathBuf;

use crate::limits::time_steps;
use crate::model::Model;
use crate::simulate::oscillations::{Oscillation, fin_root_oscillations};
use crate::simulate::{
    DutyCommand, SimulationError, SimulationOptions, SimulationResult, options_for_model, simulate,
};
use crate::system::{AeroelasticSystem, BuiltStructure, SystemError};

/// How the caller names the options in messages (flags or keyword arguments).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SimulateNames {
    pub velocity: &'static str,
    pub dc: &'static str,
    pub duration: &'static str,
    pub dt: &'static str,
    pub disturbance: &'static str,
}

impl SimulateNames {
    pub const FLAGS: Self = Self {
        velocity: "--velocity",
        dc: "--dc",
        duration: "--duration",
        dt: "--dt",
        disturbance: "--disturbance-deg",
    };
    pub const KEYWORDS: Self = Self {
        velocity: "velocity",
        dc: "dc",
        duration: "duration",
        dt: "dt",
        disturbance: "disturbance_deg",
    };
}

/// A time simulation: the velocity, the command (a DC step, default the model's
/// `duty_cycle_percent`, or schedules), run length and step (default the model's
/// `[analysis]`: `friction_duration_s` with friction), and the O-ring friction of Eq 16.
#[derive(Debug, Clone)]
pub struct SimulateRequest {
    pub velocity_m_s: f64,
    /// A DC step at `t = 0`, percent (negative: cylinder 2); ignored with `schedules`.
    pub dc_percent: Option<f64>,
    /// Checked duty-cycle schedules of the two cylinders instead of a step.
    pub schedules: Option<[crate::pneumatic::DutySchedule; 2]>,
    pub duration_s: Option<f64>,
    pub time_step_s: Option<f64>,
    pub friction: bool,
    /// The fin's initial pitch, deg (`None`: at rest, the paper's start;
    /// [`super::checks::disturbed_state`]).
    pub disturbance_deg: Option<f64>,
    pub names: SimulateNames,
}

/// Why a simulation is refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    #[error("{0}")]
    Refused(String),
    #[error("{file}: cannot build the aeroelastic system")]
    System {
        file: PathBuf,
        #[source]
        source: SystemError,
    },
    #[error("time simulation failed")]
    Run(#[source] SimulationError),
}

/// A missile's body motion and the oscillations of its fin-root angle.
#[derive(Debug, Clone)]
pub struct MissileResponse {
    pub body_heave_m: Vec<f64>,
    pub body_pitch_deg: Vec<f64>,
    pub oscillations: Vec<Oscillation>,
}

/// The simulation and, on a missile, its body response.
#[derive(Debug, Clone)]
pub struct SimulateReport {
    pub result: SimulationResult,
    pub missile: Option<MissileResponse>,
}

fn missile_response(sys: &AeroelasticSystem, r: &SimulationResult) -> Option<MissileResponse> {
    let BuiltStructure::Missile(m) = &sys.structure else {
        return None;
    };
    let h = &r.history;
    let combine = |per_mode: &[f64], scale: f64| -> Vec<f64> {
        (0..h.len())
            .map(|k| {
                scale
                    * per_mode
                        .iter()
                        .zip(&h.modal)
                        .map(|(c, x)| c * x[k])
                        .sum::<f64>()
            })
            .collect()
    };
    let f_p = sys.model.actuator.map_or(25.0, |a| a.pwm_frequency_hz);
    let oscillations = fin_root_oscillations(h, f_p);
    Some(MissileResponse {
        body_heave_m: combine(&m.body_heave, 1.0),
        body_pitch_deg: combine(&m.body_pitch, 180.0 / std::f64::consts::PI),
        oscillations,
    })
}

/// Simulate `model` as `r` asks.
pub fn simulate_model(model: &Model, r: &SimulateRequest) -> Result<SimulateReport, SimulateError> {
    let n = &r.names;
    let refuse = SimulateError::Refused;
    let spec = model.actuator.ok_or_else(|| {
        refuse(format!(
            "{}: the model has no [actuator] table; simulate needs the pneumatic actuator",
            model.file.display()
        ))
    })?;
    let dc = r.dc_percent.unwrap_or(100.0 * spec.duty_cycle);
    let duration = r
        .duration_s
        .unwrap_or(model.analysis.duration_for(r.friction));
    let dt = r.time_step_s.unwrap_or(model.analysis.time_step_s);
    time_steps(duration, dt, (n.duration, n.dt)).map_err(refuse)?;
    let v = r.velocity_m_s;
    super::checks::velocity(n.velocity, v, model).map_err(refuse)?;
    let duty = crate::pneumatic::DutyCycle::from_percent(dc).map_err(|_| {
        refuse(format!(
            "{} {dc}: allowed is {}",
            n.dc,
            crate::pneumatic::DUTY_CYCLE_ALLOWED
        ))
    })?;
    let sys =
        AeroelasticSystem::build(model, Some(0.0)).map_err(|source| SimulateError::System {
            file: model.file.clone(),
            source,
        })?;
    let initial_state = match r.disturbance_deg {
        Some(d) => Some(super::checks::disturbed_state(&sys, v, d, n.disturbance).map_err(refuse)?),
        None => None,
    };
    let options = SimulationOptions {
        time_step_s: dt,
        duration_s: duration,
        friction: r.friction,
        initial_state,
        ..options_for_model(model)
    };
    let command = match &r.schedules {
        Some(s) => DutyCommand::Schedules(s.clone()),
        None => DutyCommand::Step(duty),
    };
    let result = simulate(&sys, v, &command, options).map_err(SimulateError::Run)?;
    let missile = missile_response(&sys, &result);
    Ok(SimulateReport { result, missile })
}
