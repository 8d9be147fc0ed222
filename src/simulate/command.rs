//! The pneumatic command of a simulation: the paper's DC step at `t = 0` (signed: positive
//! drives cylinder 1, which pushes the fin nose-up; negative cylinder 2), or a duty-cycle
//! schedule per cylinder (ramps, sequences) through the PWM of [`crate::pneumatic::pwm`].

use crate::pneumatic::ActuatorSpec;
use crate::pneumatic::{
    DutyCycle, DutySchedule, FrictionModel, PneumaticActuator, PneumaticError, PneumaticOptions,
    PneumaticParams, PwmCommand,
};

/// What the valves are told to do.
#[derive(Debug, Clone, PartialEq)]
pub enum DutyCommand {
    /// A jump of DC at `t = 0` (its sign selects the cylinder, [`crate::pneumatic::duty`]).
    Step(DutyCycle),
    /// Schedules of both cylinders (fractions 0-1).
    Schedules([DutySchedule; 2]),
}

impl DutyCommand {
    /// A step of the signed fraction `dc` (−1 to 1), checked.
    pub fn step(dc: f64) -> Result<Self, PneumaticError> {
        DutyCycle::from_fraction(dc).map(Self::Step)
    }

    /// The step's signed fraction (`None` for schedules).
    pub fn step_fraction(&self) -> Option<f64> {
        match self {
            Self::Step(dc) => Some(dc.fraction()),
            Self::Schedules(_) => None,
        }
    }
}

/// The model's actuator under `command`, with friction (Eq 16) left to the caller's implicit
/// Coulomb law when `friction` is on, and the friction coefficients zeroed when it is off.
pub fn actuator_for(
    spec: &ActuatorSpec,
    options: PneumaticOptions,
    command: &DutyCommand,
    friction: bool,
) -> Result<PneumaticActuator, PneumaticError> {
    let mut spec = *spec;
    if !friction {
        spec.friction_static = 0.0;
        spec.friction_dynamic = 0.0;
    }
    let options = PneumaticOptions {
        friction_model: FrictionModel::Implicit,
        ..options
    };
    let params = PneumaticParams::from_spec(&spec, options)?;
    let pwm = match command {
        DutyCommand::Step(dc) => PwmCommand::signed_step(
            params.pwm_period_s(),
            dc.fraction(),
            params.valve_opening_delay_s,
            params.valve_closing_delay_s,
        )?,
        DutyCommand::Schedules(s) => PwmCommand::new(
            params.pwm_period_s(),
            s.clone(),
            params.valve_opening_delay_s,
            params.valve_closing_delay_s,
        )?,
    };
    Ok(PneumaticActuator::new(params, pwm))
}
