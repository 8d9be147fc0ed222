//! The coupled nonlinear time simulation of the paper ("Time Response to Pneumatic Step
//! Commands"): the structural state space of Eq 9 stepped exactly by Eq 10, driven by the
//! pneumatic actuator of Eq 11-16 through its hinge moment, with O-ring friction (Eq 16) as a
//! set-valued Coulomb law.
//!
//! * [`stepper`] — `Φ(τ), Γ(τ)` by the augmented exponential (no `A⁻¹`), cached sub-steps for
//!   the pieces a valve switch cuts.
//! * [`command`] — the DC step at `t = 0` (either cylinder) or duty schedules.
//! * [`coupled`] — the predictor–corrector coupling, implicit friction, divergence guard.
//! * [`history`] — the recorded time history and its CSV table.
//! * [`classify`] — converging / beating / diverging / static limit / stroke limit from the
//!   envelope of `θ(t) − θ(t − T_p)`.
//! * [`summary`] — the last PWM cycle's saw tooth, pressures and `P/V`.
//! * [`periodic`] — the early end of a run whose state repeats over a PWM period (boundary
//!   searches).
//!
//! A `[structure.modal]` with tabulated `Q(ik)` runs the same way on its Roger lag-state state
//! space ([`AeroelasticSystem::time_state_space`]); its pitch row is `hinge_pitch`
//! (`tests/modal_simulate.rs` checks it against the fin it was exported from).
//!
//! Verification (`tests/simulate.rs` and the unit tests): the constant-moment response against
//! the closed-form oscillator and an independent RK4; a Δt study at 1e-4, 5e-5, 2.5e-5 s; an
//! independent fine-step RK4 of the same coupled ODE (structure + gas) with switches at their
//! exact times; the gas mass balance; the classifier on synthetic signals with known answers.
//!
//! **Step size.** The zero-order hold of the moment needs Δt ≤ 0.2 of the highest mode's
//! period; the first-order hold ([`MomentHold::FirstOrder`], docs/theory.md §12) only of the
//! response band's (the actuator's frequency and the modes up to ten times it), and is taken by
//! default where Δt exceeds the mode limit (`tests/first_order_hold.rs`: its Δt study for 5 and
//! 40 modes and its exact tangent against the differences).

pub mod classify;
pub mod command;
pub mod coupled;
pub mod frequency;
pub mod history;
pub mod oscillations;
pub mod periodic;
pub mod stepper;
pub mod summary;

pub use classify::{Classification, ClassifierOptions, Guard, GuardStop, Response, classify};
pub use command::{DutyCommand, actuator_for};
pub use coupled::{
    CoupledSimulation, MomentHold, RunDiagnostics, SimulationOptions, SimulationResult, StopReason,
};
pub use history::TimeHistory;
pub use stepper::StructuralStepper;
pub use summary::{CycleStats, SimulationSummary};

use crate::model::Model;
use crate::pneumatic::ActuatorSpec;
use crate::system::state_space::StateSpace;
use crate::system::{AeroelasticSystem, BuiltStructure};

/// The fraction of the shortest modal period allowed as Δt (with the first-order hold, of the
/// response band's shortest period, [`first_order_time_step_s`]).
pub const MAX_STEP_FRACTION_OF_PERIOD: f64 = 0.2;

/// Errors of a simulation set-up or run; each carries what was wrong.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    #[error("simulation option `{name}` = {value} is out of range (allowed: {allowed})")]
    InvalidOption {
        name: &'static str,
        value: f64,
        allowed: &'static str,
    },
    #[error("the model has no [actuator] table; the time simulation needs one")]
    NoActuator,
    #[error(
        "the [structure.modal] has no hinge_pitch: the time simulation couples the actuator through the fin-root pitch per unit generalized coordinate (give structure.modal.hinge_pitch, rad, one entry per mode)"
    )]
    NoHingePitch,
    #[error("velocity {velocity_m_s} m/s: allowed is a finite velocity > 0")]
    NonPositiveVelocity { velocity_m_s: f64 },
    #[error(
        "velocity {velocity_m_s} m/s is not supersonic (speed of sound {speed_of_sound_m_s:.1} m/s \
         at the model's altitude; piston theory needs M > 1)"
    )]
    NotSupersonic {
        velocity_m_s: f64,
        speed_of_sound_m_s: f64,
    },
    #[error(
        "velocity {velocity_m_s} m/s is not subsonic (speed of sound {speed_of_sound_m_s:.1} m/s \
         at the model's altitude; Theodorsen strip theory is incompressible: allowed is 0 < U < a)"
    )]
    NotSubsonic {
        velocity_m_s: f64,
        speed_of_sound_m_s: f64,
    },
    #[error(
        "time step {dt_s} s is larger than {fraction} of the period of mode {mode} \
         ({frequency_hz:.1} Hz): allowed is Δt ≤ {limit_s:.3e} s"
    )]
    TimeStepTooLarge {
        dt_s: f64,
        mode: usize,
        frequency_hz: f64,
        fraction: f64,
        limit_s: f64,
    },
    #[error(
        "time step {dt_s} s is larger than {fraction} of the period of the response band's \
         highest frequency ({frequency_hz:.1} Hz) with the first-order hold of the pneumatic \
         moment: allowed is Δt ≤ {limit_s:.3e} s{zero_order}"
    )]
    FirstOrderTimeStepTooLarge {
        dt_s: f64,
        frequency_hz: f64,
        fraction: f64,
        limit_s: f64,
        /// The zero-order hold's limit where Δt exceeds it too (the mode and its frequency),
        /// else empty.
        zero_order: String,
    },
    #[error(
        "numerical failure at t = {time_s} s: state entry {index} of {n_states} is {value} \
         (not a response of the fin: the computation broke down; check the model's actuator and \
         structural values and the time step)"
    )]
    NumericalFailure {
        time_s: f64,
        index: usize,
        n_states: usize,
        value: f64,
    },
    #[error("aeroelastic system: {0}")]
    System(#[from] crate::system::SystemError),
    #[error("discretization: {0}")]
    Linalg(#[from] crate::linalg::LinalgError),
    #[error("pneumatic actuator: {0}")]
    Pneumatic(#[from] crate::pneumatic::PneumaticError),
}

/// The largest allowed Δt: [`MAX_STEP_FRACTION_OF_PERIOD`] of the highest mode's period, and
/// that mode's number and frequency (`None` when every mode is rigid).
pub fn max_time_step_s(sys: &AeroelasticSystem) -> Option<(f64, usize, f64)> {
    sys.modal()
        .modes
        .iter()
        .filter(|m| m.frequency_hz > 0.0)
        .max_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz))
        .map(|m| {
            (
                MAX_STEP_FRACTION_OF_PERIOD / m.frequency_hz,
                m.number,
                m.frequency_hz,
            )
        })
}

/// The moment hold of a run ([`MomentHold::Auto`] resolved: the zero-order hold within the
/// highest mode's step limit, the first-order hold beyond it), or the error of a Δt beyond the
/// limit of the hold that applies.
pub fn resolved_hold(
    sys: &AeroelasticSystem,
    ss: &StateSpace,
    options: &SimulationOptions,
) -> Result<MomentHold, SimulationError> {
    let dt_s = options.time_step_s;
    let mode_limit = max_time_step_s(sys).filter(|(limit_s, _, _)| dt_s > *limit_s);
    let hold = match (options.hold, mode_limit) {
        (MomentHold::Auto, None) => MomentHold::Zero,
        (MomentHold::Auto, Some(_)) => MomentHold::FirstOrder,
        (h, _) => h,
    };
    match (hold, mode_limit) {
        (MomentHold::Zero, Some((limit_s, mode, frequency_hz))) => {
            Err(SimulationError::TimeStepTooLarge {
                dt_s,
                mode,
                frequency_hz,
                fraction: MAX_STEP_FRACTION_OF_PERIOD,
                limit_s,
            })
        }
        (MomentHold::FirstOrder, _) => match first_order_time_step_s(sys, ss) {
            Some((limit_s, frequency_hz)) if dt_s > limit_s => {
                Err(SimulationError::FirstOrderTimeStepTooLarge {
                    dt_s,
                    frequency_hz,
                    fraction: MAX_STEP_FRACTION_OF_PERIOD,
                    limit_s,
                    zero_order: mode_limit.map_or_else(String::new, |(l, mode, f)| {
                        format!(
                            " (and the zero-order hold's, {MAX_STEP_FRACTION_OF_PERIOD} of the \
                             period of mode {mode}, {f:.1} Hz, is Δt ≤ {l:.3e} s)"
                        )
                    }),
                })
            }
            Some(_) => Ok(hold),
            // No actuator frequency (no pitch acceleration per moment, a degenerate actuator):
            // nothing bounds the response band, so the mode limit stays.
            None => match mode_limit {
                Some((limit_s, mode, frequency_hz)) => Err(SimulationError::TimeStepTooLarge {
                    dt_s,
                    mode,
                    frequency_hz,
                    fraction: MAX_STEP_FRACTION_OF_PERIOD,
                    limit_s,
                }),
                None => Ok(hold),
            },
        },
        _ => Ok(hold),
    }
}

/// The largest Δt of the first-order hold, and the frequency that sets it (`None` without an
/// actuator frequency, where [`resolved_hold`] keeps the mode limit): [`MAX_STEP_FRACTION_OF_PERIOD`] of the period of the response band's highest
/// frequency — the actuator's frequency [`actuator_frequency_hz`] or the highest mode up to
/// [`RESPONSE_BAND_FACTOR`] times it, whichever is higher. The modes above the band follow the
/// moment quasi-statically (their dynamic amplification at the actuator's frequency is below
/// 1/(1 − 1/10²) ≈ 1.01), and the first-order hold integrates them exactly for a moment linear
/// over the step: they set no limit (docs/theory.md, "First-order hold of the pneumatic
/// moment"; the error-vs-Δt study of `tests/first_order_hold.rs`).
pub fn first_order_time_step_s(sys: &AeroelasticSystem, ss: &StateSpace) -> Option<(f64, f64)> {
    let spec = sys.model.actuator?;
    let f_a = actuator_frequency_hz(&spec, ss)?;
    let band = RESPONSE_BAND_FACTOR * f_a;
    let top = sys
        .modal()
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .filter(|f| *f > 0.0 && *f <= band)
        .fold(f_a, f64::max);
    Some((MAX_STEP_FRACTION_OF_PERIOD / top, top))
}

/// The response band of the first-order hold in multiples of the actuator's frequency.
pub const RESPONSE_BAND_FACTOR: f64 = 10.0;

/// The actuator's frequency, Hz: the fin's pitch on the pneumatic spring of Eq 17 at its
/// stiffest, both cylinders at the supply pressure at mid-stroke: `ω_a² = k_max / I`,
/// `k_max = 2 n (Ā d)² P_s / V₀`, with `1/I` the largest single-state term `c_θ',i b_i` of the
/// pitch acceleration per unit hinge moment (`r²/m` of the mode that carries the pitch — the
/// fin's rigid pitch; the sum over all modes would grow with the local root rotation of the
/// high modes, which follow the moment quasi-statically). `None` when it is not positive and
/// finite.
pub fn actuator_frequency_hz(spec: &ActuatorSpec, ss: &StateSpace) -> Option<f64> {
    let ad = spec.piston_area_m2 * spec.arm_m;
    let n = spec.options.polytropic_exponent;
    let k = 2.0 * n * ad * ad * spec.supply_pressure_pa / spec.cylinder_volume_m3;
    let inverse_inertia = (0..ss.b.nrows())
        .map(|i| ss.c[(1, i)] * ss.b[(i, 0)])
        .fold(0.0, f64::max);
    let w2 = k * inverse_inertia;
    (w2 > 0.0 && w2.is_finite()).then(|| w2.sqrt() / (2.0 * std::f64::consts::PI))
}

/// The simulation options a model file asks for: its `[analysis]` time step, duration and
/// moment hold and its `[actuator]` pneumatic options (polytropic gas, laminar band, dead volume, valve delays,
/// supply bottle, leakage, backflow); everything else at its default (no friction).
pub fn options_for_model(model: &Model) -> SimulationOptions {
    SimulationOptions {
        time_step_s: model.analysis.time_step_s,
        duration_s: model.analysis.duration_s,
        pitch_limit_rad: model.analysis.pitch_limit_deg.to_radians(),
        pneumatic: model.actuator.map_or_else(Default::default, |a| a.options),
        hold: model.analysis.moment_hold,
        ..SimulationOptions::default()
    }
}

/// Set up the coupled simulation of a model at `velocity_m_s` under `command`, checking the
/// inputs (supersonic velocity for piston theory, subsonic for strip theory, an actuator, DC
/// range) and resolving the moment hold with its step limit ([`resolved_hold`]: the zero-order
/// hold within the highest mode's limit, the first-order hold beyond it up to the response
/// band's limit).
pub fn setup(
    sys: &AeroelasticSystem,
    velocity_m_s: f64,
    command: &DutyCommand,
    options: SimulationOptions,
) -> Result<CoupledSimulation, SimulationError> {
    let spec = sys.model.actuator.ok_or(SimulationError::NoActuator)?;
    let sound = sys.model.flight.atmosphere.speed_of_sound_m_s;
    match &sys.structure {
        // Tabulated aerodynamics: the table's Mach range decides (checked by the state space).
        BuiltStructure::Modal(m) => {
            if m.relative_pitch.iter().all(|r| *r == 0.0) {
                return Err(SimulationError::NoHingePitch);
            }
            if !(velocity_m_s.is_finite() && velocity_m_s > 0.0) {
                return Err(SimulationError::NonPositiveVelocity { velocity_m_s });
            }
        }
        // Theodorsen strip theory (a fin with lag-state aerodynamics) is incompressible.
        _ if matches!(sys.aero, crate::system::SystemAero::Rational { .. }) => {
            if !(velocity_m_s.is_finite() && velocity_m_s > 0.0 && velocity_m_s < sound) {
                return Err(SimulationError::NotSubsonic {
                    velocity_m_s,
                    speed_of_sound_m_s: sound,
                });
            }
        }
        _ => {
            if !(velocity_m_s.is_finite() && velocity_m_s > sound) {
                return Err(SimulationError::NotSupersonic {
                    velocity_m_s,
                    speed_of_sound_m_s: sound,
                });
            }
        }
    }
    let ss = sys.time_state_space(velocity_m_s)?;
    let mut options = options;
    options.hold = resolved_hold(sys, &ss, &options)?;
    let actuator = actuator_for(&spec, options.pneumatic, command, options.friction)?;
    let label = command.step_fraction();
    CoupledSimulation::from_parts(&ss, actuator, options, velocity_m_s, label)
}

/// Set up and run (see [`setup`]). The history keeps the n modal coordinates `ξ` (the run
/// records the first half of the state, which with aerodynamic lag states holds more).
pub fn simulate(
    sys: &AeroelasticSystem,
    velocity_m_s: f64,
    command: &DutyCommand,
    options: SimulationOptions,
) -> Result<SimulationResult, SimulationError> {
    let mut r = setup(sys, velocity_m_s, command, options)?.run()?;
    r.history.modal.truncate(sys.modal().n_modes());
    Ok(r)
}
