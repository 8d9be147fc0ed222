//! The nonlinear pneumatic fin actuator of the paper (Eq 11-17), self-contained and
//! allocation-free per step.
//!
//! Two cylinders push the actuator arm `d` in opposite directions. Each cylinder holds a gas mass
//! `G` in a volume `V = V0 ± Ā d θ` (Eq 12: `P V = G R T`); a two-position solenoid valve either
//! fills it from the supply `P_s` or vents it to the ambient `P_atm`, with the orifice law of
//! Eq 13-14; the valve of the commanded cylinder fills for `DC·T` at the start of every PWM cycle
//! (Eq 11). The hinge moment is Eq 15 with the O-ring friction of Eq 16, and the small-motion
//! stiffness is Eq 17.
//!
//! * [`orifice`] — Eq 13-14 with a laminar segment at zero flow.
//! * [`cylinder`] — one cylinder's geometry and gas ODE (isothermal as in the paper, or polytropic).
//! * [`friction`] — the O-ring friction of Eq 16: regularized, or implicit (Moreau–Jean) Coulomb.
//! * [`duty`] — the signed duty cycle and the cylinders' numbering (1 nose-up, 2 nose-down).
//! * [`pwm`] — duty-cycle schedules, valve positions with delays, exact switch instants.
//! * [`params`] — the parameter set built from the model's [`spec::ActuatorSpec`]
//!   plus the options beyond the paper (defaults reproduce the paper).
//! * [`actuator`] — the pair: state, hinge moment, stiffness, and the step integrator the
//!   structural time marching calls once per `Δt`; `segment` holds its RK4 sub-step of the gas
//!   ODE between two valve switches.
//! * [`steady`] — the periodic steady state of a blocked actuator (cycle mean / max / min
//!   pressure, `P/V` and Eq 17 stiffness) for the equivalent-spring analysis.
//!
//! Verification (in each file's tests and [`tests`](self) here): Eq 13-14 against Anderson's
//! choked and subsonic nozzle formulas; the adiabatic charging energy balance (Cengel & Boles);
//! a choked fill/vent closed form across a switch inside a step; the PWM periodic state against
//! an independent shooting solution; mass conservation; Eq 17 against finite differences; the
//! friction regularization's parameter independence; a Δt-halving study.

pub mod actuator;
pub mod cylinder;
pub mod duty;
pub mod friction;
pub mod orifice;
pub mod params;
pub mod pwm;
mod segment;
pub mod spec;
pub mod steady;

#[cfg(test)]
mod tests;

pub use actuator::{ActuatorState, GasStep, Motion, PneumaticActuator, StepReport, SwitchWindow};
pub use cylinder::Valve;
pub use duty::{Cylinder, DUTY_CYCLE_ALLOWED, DutyCycle};
pub use friction::{
    FrictionLaw, FrictionModel, explicit_sign_moment, implicit_coulomb_moment,
    implicit_regularized_moment,
};
pub use orifice::OrificeLaw;
pub use params::{PneumaticOptions, PneumaticParams};
pub use pwm::{DutySchedule, PwmCommand};
pub use spec::{ActuatorSpec, Gas};
pub use steady::{CycleSummary, blocked_periodic_state};

/// Errors of the pneumatic layer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PneumaticError {
    #[error("pneumatic option `{name}` = {value} is out of range (allowed: {allowed})")]
    InvalidOption {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    #[error(
        "cylinder {cylinder} volume {volume_m3:e} m³ at pitch {pitch_rad} rad is below the \
         minimum {minimum_m3:e} m³ (the piston bottomed out)"
    )]
    PistonBottomedOut {
        cylinder: usize,
        pitch_rad: f64,
        volume_m3: f64,
        minimum_m3: f64,
    },
    #[error("time step {dt_s} s is not positive and finite")]
    InvalidStep { dt_s: f64 },
    #[error("the gas ODE needs more than {max} sub-steps in a step of {dt_s} s")]
    TooManySubsteps { dt_s: f64, max: usize },
    #[error("duty-cycle schedule: {message}")]
    InvalidSchedule { message: String },
    #[error("duty cycle {dc_percent} % is outside -100 to 100 %")]
    InvalidDutyCycle { dc_percent: f64 },
    #[error("gas state is not physical ({what} = {value})")]
    UnphysicalState { what: &'static str, value: f64 },
}

impl PneumaticError {
    pub(crate) fn invalid(name: &'static str, value: f64, allowed: &'static str) -> Self {
        Self::InvalidOption {
            name,
            value,
            allowed,
        }
    }
}
