//! The coupled nonlinear time simulation: exact structural stepping (Eq 9-10) with the
//! pneumatic hinge moment (Eq 11-16) held over each step, by a predictor–corrector.
//!
//! **Per step `[t_k, t_k + Δt]`** (split at every valve switch inside it, each piece `τ` with its
//! own `Φ(τ), Γ(τ)` from [`super::stepper`]):
//!
//! 1. *Predict* `x⁽⁰⁾ = Φ x_k + Γ M⁽⁰⁾` with `M⁽⁰⁾` the previous piece's step-mean moment (the
//!    paper's explicit scheme holds the start-of-step moment instead).
//! 2. *Evaluate*: integrate the gas over the piece ([`PneumaticActuator::step`]) along the cubic
//!    Hermite pitch path through `(θ, θ')` at both ends (`C x_k`, `C x⁽ⁱ⁾`), from the gas state at
//!    `t_k`; its step-mean pressure moment `M̄⁽ⁱ⁾ = (1/τ)∫(P₁ − P₂)Ā d dt`.
//! 3. *Correct* `x⁽ⁱ⁺¹⁾ = Φ x_k + Γ (M̄⁽ⁱ⁾ + M_fr)`; repeat 2-3 [`SimulationOptions::corrections`]
//!    times (default 1: at 500 m/s a second pass changes the pitch by 4e-6 deg, 40 times less
//!    than halving Δt does; see `tests/simulate.rs`). The gas state kept is the last
//!    evaluation's. The largest pitch change of
//!    the last correction is reported (`max_corrector_change_rad`) — a direct convergence check —
//!    and the Δt study of `tests/simulate.rs` shows the result converges with Δt.
//!
//! With [`MomentHold::FirstOrder`] the moment is instead linear over each piece between the
//! start state's pressure moment and the end gas's, `x⁺ = Φ x + Γ₀ M₀ + Γ₁ M₁`
//! (`CoupledSimulation::piece_first_order`, docs/theory.md §12): exact for the stiff modes,
//! so Δt is no longer tied to the highest retained mode.
//!
//! Since the step-mean moment is what a zero-order hold needs (`Γ` integrates a constant input
//! exactly; for a moment varying along the step the error is only from its variation), the
//! scheme is second order in Δt, versus first order for a start-of-step hold.
//!
//! **Friction (Eq 16)** is the set-valued Coulomb law by Moreau–Jean time stepping
//! ([`implicit_coulomb_moment`]): the end-of-step pitch rate is `θ'_free + s M_fr` with
//! `s = c_rate Γ(τ)`, and the friction moment is the one that stops the hinge if the capacity
//! `d Σ(f₁P_s + f₂P_i)Ā` (at the start of the piece for the predictor, the mean of the start and
//! end pressures for the correctors) allows it, the saturated capacity otherwise. It sticks
//! exactly, never chatters, and has no parameter. That is the default law at rest
//! ([`FrictionLaw::Stick`]); `[actuator] friction_law` selects the implicit regularized law or
//! the explicit sign law instead (src/pneumatic/friction.rs; docs/calibration.md measures what
//! the choice does to the friction boundary).
//!
//! **Initial state** (the paper): `x(0) = 0` (or a given modal state), both cylinders at `P_atm`.
//!
//! **Guards**: the run stops cleanly when `|θ|` exceeds [`SimulationOptions::pitch_limit_rad`]
//! (the model's `[analysis] pitch_limit_deg`, 20°) or when a piston bottoms out; the history then
//! ends at the last good step and the stop reason carries the time. Reaching a guard is not by
//! itself flutter: the classifier reads what the run did before ([`super::classify`]: diverging,
//! or a static / stroke limit), with the quasi-static pitch `G(0) M` of the last sample
//! ([`CoupledSimulation::static_pitch_per_moment`]). A non-finite state is a numerical failure,
//! an error ([`SimulationError::NumericalFailure`]) with the time and the state entry, never a
//! response.
//!
//! **Code paths**: on an x86_64 CPU with AVX the time marching runs in a copy compiled with AVX
//! (chosen at run time, [`CoupledSimulation::run`]); its results are bit for bit the baseline
//! code's (docs/performance.md, third round).

use serde::Serialize;

mod modal;
mod tangent;
pub use tangent::{MODAL_MIN_STATES, TangentKernel, TangentRun};

use super::SimulationError;
use super::classify::{ClassifierOptions, Guard, GuardStop, classify};
use super::history::TimeHistory;
use super::periodic::PeriodicStop;
use super::stepper::{StepLength, StructuralStepper};
use super::summary::{SimulationSummary, summarize};
use crate::pneumatic::cylinder::{pressure_pa, volume_m3};
use crate::pneumatic::{
    ActuatorState, FrictionLaw, Motion, PneumaticActuator, PneumaticError, PneumaticOptions,
    SwitchWindow, explicit_sign_moment, implicit_coulomb_moment, implicit_regularized_moment,
};
use crate::system::state_space::StateSpace;

/// Options of one simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Structural step Δt, s (the paper: 1e-4).
    pub time_step_s: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// O-ring friction of Eq 16 (with the model's f₁, f₂) on or off.
    pub friction: bool,
    /// Corrector passes per step (≥ 1).
    pub corrections: usize,
    /// Divergence guard on |θ|, rad.
    pub pitch_limit_rad: f64,
    pub pneumatic: PneumaticOptions,
    pub classifier: ClassifierOptions,
    /// Initial state `{ξ, ξ'}` (length 2n); `None` = 0 (the paper).
    pub initial_state: Option<Vec<f64>>,
    /// Initial gas state; `None` = both cylinders at `P_atm` (the paper). With a constant DC
    /// the PWM is periodic from `t = 0`, so a run from a gas and structural state taken at a
    /// cycle boundary continues that trajectory (the one-cycle map of the Floquet analysis).
    pub initial_gas: Option<ActuatorState>,
    /// How the pneumatic moment is held over a step ([`MomentHold`]).
    pub hold: MomentHold,
    /// End the run early once its state repeats over a PWM period to round-off
    /// ([`super::periodic`]; the boundary searches of the paper's protocol, which only read the
    /// class). The history then ends there ([`RunDiagnostics::periodic_from_s`]). Default off: a
    /// simulation the user asked for runs its whole duration.
    pub stop_when_periodic: bool,
}

/// How the pneumatic moment drives the exact structural step (the model's `[analysis]
/// moment_hold`; defined with the model, whose file names it).
pub use crate::model::MomentHold;

/// PWM cycles a run goes on past the pitch guard, to classify it (see [`CoupledSimulation::run`]).
const SHADOW_CYCLES: f64 = 4.0;

use crate::model::DEFAULT_PITCH_LIMIT_DEG;

impl Default for SimulationOptions {
    fn default() -> Self {
        Self {
            time_step_s: 1e-4,
            duration_s: 0.5,
            friction: false,
            corrections: 1,
            pitch_limit_rad: DEFAULT_PITCH_LIMIT_DEG.to_radians(),
            pneumatic: PneumaticOptions::default(),
            classifier: ClassifierOptions::default(),
            initial_state: None,
            initial_gas: None,
            hold: MomentHold::Auto,
            stop_when_periodic: false,
        }
    }
}

/// Why the run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum StopReason {
    Completed,
    PitchLimit { time_s: f64, pitch_deg: f64 },
    PistonBottomedOut { time_s: f64, cylinder: usize },
}

impl StopReason {
    /// Whether a guard stopped the run before its end (see [`Self::guard`]).
    pub fn stopped(&self) -> bool {
        !matches!(self, Self::Completed)
    }

    /// The guard that stopped the run, if one did.
    pub fn guard(&self) -> Option<Guard> {
        match self {
            Self::Completed => None,
            Self::PitchLimit { .. } => Some(Guard::Pitch),
            Self::PistonBottomedOut { .. } => Some(Guard::Stroke),
        }
    }
}

/// Counters and checks of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunDiagnostics {
    pub steps: usize,
    /// Pieces cut at valve switches (beyond one per step).
    pub split_pieces: usize,
    /// Sub-step discretizations computed (cache misses).
    pub discretizations_computed: usize,
    /// Gas RK4 sub-steps in total.
    pub gas_substeps: usize,
    /// Largest |Δθ| made by the last corrector pass of any step, rad.
    pub max_corrector_change_rad: f64,
    /// Per cylinder: gas mass now − initial − (filled − vented), kg (0 up to round-off).
    pub mass_balance_error_kg: [f64; 2],
    /// Per cylinder: total mass filled, kg (the scale of the error above).
    pub mass_filled_kg: [f64; 2],
    /// With [`SimulationOptions::stop_when_periodic`], the time at which the run ended because
    /// its state had become periodic (the rest of the run would repeat its last PWM period), s.
    pub periodic_from_s: Option<f64>,
}

/// A finished simulation.
#[derive(Debug, Clone)]
pub struct SimulationResult {
    pub history: TimeHistory,
    pub summary: SimulationSummary,
    pub stop: StopReason,
    pub diagnostics: RunDiagnostics,
    /// The gas state at the end.
    pub final_gas: ActuatorState,
    /// The structural state `{ξ, ξ'}` at the end.
    pub final_state: Vec<f64>,
}

/// The coupled structure + actuator at one velocity.
#[derive(Debug, Clone)]
pub struct CoupledSimulation {
    stepper: StructuralStepper,
    actuator: PneumaticActuator,
    options: SimulationOptions,
    velocity_m_s: f64,
    duty_label: Option<f64>,
    /// `G(0) = C_θ (−A)⁻¹ B`, rad per N·m; `None` for a singular `A`.
    static_gain: Option<f64>,
    /// The modal basis of the tangent runs (built by the first one; `tangent.rs`).
    modal: tangent::ModalState,
}

/// The static gain `C_θ (−A)⁻¹ B` of a state space (pitch per unit steady hinge moment, rad per
/// N·m), `None` when `A` is singular (a free rigid mode) or the solve is not accurate.
fn static_gain(ss: &StateSpace) -> Option<f64> {
    use faer::linalg::solvers::Solve;
    let x = ss.a.full_piv_lu().solve(&ss.b);
    let residual = &ss.a * &x - &ss.b;
    let scale = ss.a.norm_l2() * x.norm_l2() + ss.b.norm_l2();
    let g = -(ss.c.row(0) * x.col(0));
    (g.is_finite() && residual.norm_l2() <= 1e-9 * scale).then_some(g)
}

/// Scratch state of one piece.
struct Work {
    free: Vec<f64>,
    next: Vec<f64>,
}

/// What one piece produced.
#[derive(Clone, Copy)]
struct Piece {
    /// Pitch and rate at the end (of `w.next`).
    end: (f64, f64),
    pressure_moment_nm: f64,
    friction_moment_nm: f64,
    corrector_change_rad: f64,
    gas_substeps: usize,
    /// Whether every entry of the end state is finite.
    finite: bool,
}

impl CoupledSimulation {
    /// From a state space (b = hinge-moment column, c = pitch and rate rows) and an actuator.
    /// `duty_label` is only reported (the signed step DC as a fraction, if any).
    pub fn from_parts(
        ss: &StateSpace,
        actuator: PneumaticActuator,
        options: SimulationOptions,
        velocity_m_s: f64,
        duty_label: Option<f64>,
    ) -> Result<Self, SimulationError> {
        let o = &options;
        let bad = |name: &'static str, value: f64, allowed: &'static str| {
            Err(SimulationError::InvalidOption {
                name,
                value,
                allowed,
            })
        };
        if !(o.time_step_s > 0.0 && o.time_step_s.is_finite()) {
            return bad("time_step_s", o.time_step_s, "a finite step > 0 s");
        }
        if !(o.duration_s > 0.0 && o.duration_s.is_finite()) {
            return bad("duration_s", o.duration_s, "a finite duration > 0 s");
        }
        if o.corrections == 0 {
            return bad("corrections", 0.0, "≥ 1");
        }
        if !(o.pitch_limit_rad > 0.0 && o.pitch_limit_rad.is_finite()) {
            return bad("pitch_limit_rad", o.pitch_limit_rad, "a finite angle > 0");
        }
        let stepper =
            StructuralStepper::with_hold(ss, o.time_step_s, o.hold == MomentHold::FirstOrder)?;
        if let Some(x0) = &o.initial_state
            && (x0.len() != stepper.n_states() || x0.iter().any(|v| !v.is_finite()))
        {
            return bad(
                "initial_state",
                x0.len() as f64,
                "2n finite values (modal displacements then velocities)",
            );
        }
        Ok(Self {
            stepper,
            actuator,
            options,
            velocity_m_s,
            duty_label,
            static_gain: static_gain(ss),
            modal: tangent::ModalState::default(),
        })
    }

    /// The static pitch per unit steady hinge moment, `C_θ (−A)⁻¹ B`, rad per N·m (`None` for a
    /// singular system): the quasi-static part of the pitch under a slowly varying moment.
    pub fn static_pitch_per_moment(&self) -> Option<f64> {
        self.static_gain
    }

    pub fn actuator(&self) -> &PneumaticActuator {
        &self.actuator
    }

    pub fn stepper(&self) -> &StructuralStepper {
        &self.stepper
    }

    pub fn options(&self) -> &SimulationOptions {
        &self.options
    }

    /// Set the initial structural and gas states and the duration of the next [`Self::run`]
    /// (the discretizations are kept).
    pub fn restart_from(
        &mut self,
        state: Vec<f64>,
        gas: ActuatorState,
        duration_s: f64,
    ) -> Result<(), SimulationError> {
        if state.len() != self.stepper.n_states() || state.iter().any(|v| !v.is_finite()) {
            return Err(SimulationError::InvalidOption {
                name: "initial_state",
                value: state.len() as f64,
                allowed: "2n finite values (modal displacements then velocities)",
            });
        }
        if !(duration_s > 0.0 && duration_s.is_finite()) {
            return Err(SimulationError::InvalidOption {
                name: "duration_s",
                value: duration_s,
                allowed: "a finite duration > 0 s",
            });
        }
        self.options.initial_state = Some(state);
        self.options.initial_gas = Some(gas);
        self.options.duration_s = duration_s;
        Ok(())
    }

    /// Whether the run has O-ring friction: on, with a non-zero coefficient.
    pub fn friction_on(&self) -> bool {
        let p = self.actuator.params();
        self.options.friction && (p.friction_static > 0.0 || p.friction_dynamic > 0.0)
    }

    /// The friction moment of the model's law at rest (Eq 16) for capacity `cap`, the
    /// end-of-piece pitch rate without friction `rate` and its sensitivity `s` to a held
    /// moment; `om0` is the start rate (the explicit sign law's).
    #[inline(always)]
    fn friction_law_moment(&self, cap: f64, rate: f64, s: f64, om0: f64) -> f64 {
        match self.options.pneumatic.friction_law {
            FrictionLaw::Stick => implicit_coulomb_moment(cap, rate, s),
            FrictionLaw::Regularized => implicit_regularized_moment(
                cap,
                rate,
                s,
                self.actuator.params().friction_velocity_scale_rad_s,
            ),
            FrictionLaw::Sign => explicit_sign_moment(cap, om0),
        }
    }

    /// The corrector's friction capacity: the mean of the start's and of the capacity at the
    /// end gas state and pitch `end_pitch_rad`.
    #[inline(always)]
    fn corrector_capacity_nm(
        &self,
        gas: &ActuatorState,
        end_pitch_rad: f64,
        cap_start: f64,
    ) -> Result<f64, PneumaticError> {
        let pressure_end_pa = self.actuator.pressures_pa(gas, end_pitch_rad)?;
        Ok(0.5
            * (cap_start
                + self
                    .actuator
                    .friction_capacity_from_pressures(pressure_end_pa)))
    }

    /// One piece `[t, t + τ]` from `x` with pitch and rate `start` (result in `w.next`); the gas
    /// state advances. `window` holds the actuator's next switch time after `t` and the valves
    /// until then.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn piece(
        &self,
        x: &[f64],
        start: (f64, f64),
        gas: &mut ActuatorState,
        t: f64,
        tau: f64,
        l: StepLength,
        moment_guess_nm: f64,
        window: &SwitchWindow,
        w: &mut Work,
    ) -> Result<Piece, PneumaticError> {
        let st = &self.stepper;
        let (th0, om0) = start;
        // The end-of-piece pitch and rate are affine in the held moment: the free response's
        // come with it, each trial moment is then a scalar update.
        let (free_pitch, free_rate) = st.free_with_outputs(l, x, &mut w.free);
        let (sp, s) = (st.pitch_per_moment(l), st.rate_per_moment(l));
        let end_of = |u: f64| (free_pitch + sp * u, free_rate + s * u);
        let friction = self.friction_on();
        let mut cap = if friction {
            self.actuator.friction_capacity_nm(gas, th0)?
        } else {
            0.0
        };
        let cap_start = cap;
        let mut m_p = moment_guess_nm;
        let fr = |m_p: f64, cap: f64| {
            if friction && s > 0.0 {
                self.friction_law_moment(cap, free_rate + s * m_p, s, om0)
            } else {
                0.0
            }
        };
        let mut m_f = fr(m_p, cap);
        let mut end = end_of(m_p + m_f);
        // Each pass integrates from the start state: `gas` itself on the first, a copy of the
        // start restored on the others (kept only when there are others).
        let start_gas = (self.options.corrections > 1).then_some(*gas);
        let mut change = 0.0;
        let mut substeps = 0;
        for pass in 0..self.options.corrections {
            if pass > 0
                && let Some(g) = start_gas
            {
                *gas = g;
            }
            let motion = Motion::Hermite {
                pitch_start_rad: th0,
                rate_start_rad_s: om0,
                pitch_end_rad: end.0,
                rate_end_rad_s: end.1,
            };
            // `τ > 0` and `t` finite by construction of the pieces (see `run`).
            let rep = self
                .actuator
                .step_in_window_checked_by_caller(gas, t, tau, &motion, window)?;
            substeps += rep.substeps;
            m_p = rep.hinge_moment_mean_nm;
            if friction {
                cap = self.corrector_capacity_nm(gas, end.0, cap_start)?;
            }
            m_f = fr(m_p, cap);
            let before = end.0;
            end = end_of(m_p + m_f);
            change = (end.0 - before).abs();
        }
        let finite = st.add_input_checked(l, &w.free, m_p + m_f, &mut w.next);
        Ok(Piece {
            end,
            pressure_moment_nm: m_p,
            friction_moment_nm: m_f,
            corrector_change_rad: change,
            gas_substeps: substeps,
            finite,
        })
    }

    /// [`Self::piece`] with the first-order hold: the pressure moment linear over the piece
    /// from `m_start` (the start state's, exact) to the end value `M₁` (the gas's end state at
    /// the pass's end pitch), predicted as `m_start + slope τ` (the previous piece's slope);
    /// the friction moment held (as with the zero-order hold). `x⁺ = Φ x + Γ₀ (M₀ + M_fr) +
    /// Γ₁ (M₁ + M_fr)`. The returned `pressure_moment_nm` is the piece's mean `(M₀ + M₁)/2`,
    /// `end_moment_nm` is `M₁`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn piece_first_order(
        &self,
        x: &[f64],
        start: (f64, f64),
        gas: &mut ActuatorState,
        t: f64,
        tau: f64,
        l: StepLength,
        (m0, slope): (f64, f64),
        window: &SwitchWindow,
        w: &mut Work,
    ) -> Result<(Piece, f64), PneumaticError> {
        let st = &self.stepper;
        let (th0, om0) = start;
        let (free_pitch, free_rate) = st.free_with_outputs(l, x, &mut w.free);
        let ([sp0, sp1], [s0, s1]) = (st.pitch_per_moment01(l), st.rate_per_moment01(l));
        let (sp, s) = (sp0 + sp1, s0 + s1);
        // The end pitch and rate without friction, and friction's (held) sensitivity.
        let end_of = |m1: f64, mf: f64| {
            (
                free_pitch + sp0 * m0 + sp1 * m1 + sp * mf,
                free_rate + s0 * m0 + s1 * m1 + s * mf,
            )
        };
        let friction = self.friction_on();
        let mut cap = if friction {
            self.actuator.friction_capacity_nm(gas, th0)?
        } else {
            0.0
        };
        let cap_start = cap;
        let mut m1 = m0 + slope * tau;
        let fr = |m1: f64, cap: f64| {
            if friction && s > 0.0 {
                self.friction_law_moment(cap, free_rate + s0 * m0 + s1 * m1, s, om0)
            } else {
                0.0
            }
        };
        let mut m_f = fr(m1, cap);
        let mut end = end_of(m1, m_f);
        let start_gas = (self.options.corrections > 1).then_some(*gas);
        let mut change = 0.0;
        let mut substeps = 0;
        for pass in 0..self.options.corrections {
            if pass > 0
                && let Some(g) = start_gas
            {
                *gas = g;
            }
            let motion = Motion::Hermite {
                pitch_start_rad: th0,
                rate_start_rad_s: om0,
                pitch_end_rad: end.0,
                rate_end_rad_s: end.1,
            };
            let rep = self
                .actuator
                .step_in_window_checked_by_caller(gas, t, tau, &motion, window)?;
            substeps += rep.substeps;
            m1 = self.actuator.pressure_moment_nm(gas, end.0)?;
            if friction {
                cap = self.corrector_capacity_nm(gas, end.0, cap_start)?;
            }
            m_f = fr(m1, cap);
            let before = end.0;
            end = end_of(m1, m_f);
            change = (end.0 - before).abs();
        }
        let finite = st.add_inputs(l, &w.free, m0 + m_f, m1 + m_f, &mut w.next);
        Ok((
            Piece {
                end,
                pressure_moment_nm: 0.5 * (m0 + m1),
                friction_moment_nm: m_f,
                corrector_change_rad: change,
                gas_substeps: substeps,
                finite,
            },
            m1,
        ))
    }

    /// Appends the sample at `t` of state `x` with pitch and rate `(th, om)`.
    #[inline(always)]
    fn record(
        &self,
        h: &mut TimeHistory,
        t: f64,
        x: &[f64],
        (th, om): (f64, f64),
        gas: &ActuatorState,
        moments: (f64, f64),
    ) -> Result<(), PneumaticError> {
        let p = self.actuator.params();
        // Both volumes first: a bottomed-out piston must leave every series of the same length.
        let volumes = [volume_m3(p, 0, th)?, volume_m3(p, 1, th)?];
        h.time_s.push(t);
        h.fin_pitch_deg.push(th.to_degrees());
        h.pitch_rate_deg_s.push(om.to_degrees());
        for (i, &v) in volumes.iter().enumerate() {
            // `PneumaticActuator::pressures_pa` with the volume computed once.
            let pi = pressure_pa(
                p.polytropic_exponent,
                gas.gas_mass_kg[i],
                gas.polytropic_constant[i],
                v,
            );
            h.pressure_pa[i].push(pi);
            h.p_over_v_pa_m3[i].push(pi / v);
        }
        h.hinge_moment_nm.push(moments.0 + moments.1);
        h.friction_moment_nm.push(moments.1);
        for (m, &xj) in h.modal.iter_mut().zip(x) {
            m.push(xj);
        }
        Ok(())
    }

    /// Run from the initial state for the options' duration.
    ///
    /// On an x86_64 CPU with AVX the time marching runs in a copy of the same code compiled
    /// with AVX enabled (detected at run time: the binary stays baseline x86_64). The copy has
    /// the same floating-point operations in the same order — AVX has no fused multiply-add, and
    /// without fast-math flags the compiler neither fuses nor reorders — so the result is bit for
    /// bit the portable code's (unit test); the wider registers and three-operand instructions
    /// only make the 12 × 10 product and the register traffic of the gas step shorter.
    pub fn run(&mut self) -> Result<SimulationResult, SimulationError> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: `run_avx` only requires AVX, which the CPU has (checked just above).
            return unsafe { self.run_avx() };
        }
        self.run_portable()
    }

    /// [`Self::run`] compiled with AVX (everything the time marching calls is inlined into it).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn run_avx(&mut self) -> Result<SimulationResult, SimulationError> {
        self.run_portable()
    }

    /// [`Self::run`] for the baseline target.
    #[inline(always)]
    fn run_portable(&mut self) -> Result<SimulationResult, SimulationError> {
        let dt = self.options.time_step_s;
        let n2 = self.stepper.n_states();
        let n_steps = (self.options.duration_s / dt).round().max(1.0) as usize;
        let eps = 1e-9 * dt;
        let mut x = self
            .options
            .initial_state
            .clone()
            .unwrap_or_else(|| vec![0.0; n2]);
        let th0 = self.stepper.pitch_of(&x);
        // The pitch and rate of `x`, kept along with it.
        let mut outputs = (th0, self.stepper.rate_of(&x));
        let mut gas = match self.options.initial_gas {
            Some(g) => g,
            None => self.actuator.initial_state(th0)?,
        };
        let gas0 = gas;
        let mut w = Work {
            free: vec![0.0; n2],
            next: vec![0.0; n2],
        };
        let mut hist = TimeHistory::with_capacity(n2 / 2, n_steps + 1);
        self.record(&mut hist, 0.0, &x, outputs, &gas, (0.0, 0.0))?;
        let mut diag = RunDiagnostics {
            steps: 0,
            split_pieces: 0,
            discretizations_computed: 0,
            gas_substeps: 0,
            max_corrector_change_rad: 0.0,
            mass_balance_error_kg: [0.0; 2],
            mass_filled_kg: [0.0; 2],
            periodic_from_s: None,
        };
        let mut periodic = if self.options.stop_when_periodic {
            PeriodicStop::new(
                self.actuator.params().pwm_period_s(),
                dt,
                n2,
                self.options.classifier.window_start_s,
            )
        } else {
            None
        };
        let mut guess = self.actuator.pressure_moment_nm(&gas, th0)?;
        // The first-order hold: the previous piece's moment slope, N·m/s (its predictor).
        let first_order = self.stepper.first_order();
        let mut slope = 0.0;
        let mut stop = StopReason::Completed;
        // The actuator's next switch time after `t` and the valves until then, looked up again
        // only once `t` reaches it (the switch instants form a fixed set, so the cached value is
        // the look-up's).
        let mut window = SwitchWindow {
            next_switch_s: f64::NEG_INFINITY,
            valves: self.actuator.valves(0.0),
        };
        // A run that reaches the pitch guard continues, unrecorded in the result, for
        // `SHADOW_CYCLES` PWM cycles (or until a piston bottoms out or |θ| reaches 90°) so that
        // the classifier can tell a growing oscillation from a steady push past the guard; the
        // result ends at the stop (the state, gas and counters there).
        let period = self.actuator.params().pwm_period_s();
        let mut n_total = n_steps;
        let mut at_stop: Option<(Vec<f64>, ActuatorState, RunDiagnostics, usize)> = None;
        let mut k = 0;
        'steps: while k < n_total {
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            k += 1;
            let mut t = t0;
            let (mut mp_int, mut mf_int) = (0.0, 0.0);
            let mut pieces = 0;
            // Whether the state after the last piece is finite (a by-product of its update).
            let mut finite = true;
            while t < t1 - eps {
                if window.next_switch_s <= t {
                    window = self.actuator.switch_window(t);
                }
                let mut sw = window.next_switch_s;
                while sw <= t + eps {
                    sw = self.actuator.next_switch_time_s(sw);
                }
                let end = if sw < t1 - eps { sw } else { t1 };
                let tau = end - t;
                let l = self.stepper.length(tau)?;
                let result = if first_order {
                    // `guess` is the start state's pressure moment `M₀` here.
                    self.piece_first_order(
                        &x,
                        outputs,
                        &mut gas,
                        t,
                        tau,
                        l,
                        (guess, slope),
                        &window,
                        &mut w,
                    )
                    .and_then(|(p, m1)| {
                        slope = (m1 - guess) / tau;
                        Ok((p, self.actuator.pressure_moment_nm(&gas, p.end.0)?))
                    })
                } else {
                    self.piece(&x, outputs, &mut gas, t, tau, l, guess, &window, &mut w)
                        .map(|p| {
                            let m = p.pressure_moment_nm;
                            (p, m)
                        })
                };
                let (piece, next_guess) = match result {
                    Ok(p) => p,
                    Err(PneumaticError::PistonBottomedOut { cylinder, .. }) => {
                        if at_stop.is_none() {
                            stop = StopReason::PistonBottomedOut {
                                time_s: t,
                                cylinder,
                            };
                        }
                        break 'steps;
                    }
                    Err(e) => return Err(e.into()),
                };
                std::mem::swap(&mut x, &mut w.next);
                outputs = piece.end;
                guess = next_guess;
                mp_int += piece.pressure_moment_nm * tau;
                mf_int += piece.friction_moment_nm * tau;
                diag.max_corrector_change_rad = diag
                    .max_corrector_change_rad
                    .max(piece.corrector_change_rad);
                diag.gas_substeps += piece.gas_substeps;
                finite = piece.finite;
                pieces += 1;
                t = end;
            }
            diag.split_pieces += pieces - 1;
            diag.steps += 1;
            let th = outputs.0;
            if !finite {
                if at_stop.is_some() {
                    break;
                }
                let index = x.iter().position(|v| !v.is_finite()).unwrap_or(0);
                return Err(SimulationError::NumericalFailure {
                    time_s: t1,
                    index,
                    n_states: n2,
                    value: x[index],
                });
            }
            if at_stop.is_none() && th.abs() > self.options.pitch_limit_rad {
                stop = StopReason::PitchLimit {
                    time_s: t1,
                    pitch_deg: th.to_degrees(),
                };
                at_stop = Some((x.clone(), gas, diag, hist.len()));
                let extra = (SHADOW_CYCLES * period / dt).ceil() as usize;
                n_total = k + extra;
                hist.reserve(extra);
            }
            if at_stop.is_some() && th.abs() > std::f64::consts::FRAC_PI_2 {
                break;
            }
            match self.record(&mut hist, t1, &x, outputs, &gas, (mp_int / dt, mf_int / dt)) {
                Ok(()) => {}
                Err(PneumaticError::PistonBottomedOut { cylinder, .. }) => {
                    if at_stop.is_none() {
                        stop = StopReason::PistonBottomedOut {
                            time_s: t1,
                            cylinder,
                        };
                    }
                    break;
                }
                Err(e) => return Err(e.into()),
            }
            if at_stop.is_none()
                && let Some(p) = periodic.as_mut()
                && p.at_step(k, &x, &gas, &hist.fin_pitch_deg)
            {
                diag.periodic_from_s = Some(t1);
                break;
            }
        }
        let guard = stop.guard().map(|guard| GuardStop {
            guard,
            quasi_static: self.static_gain.and_then(|g| {
                let m = hist.hinge_moment_nm.last()?;
                Some((g * m).to_degrees())
            }),
        });
        let class = classify(
            &hist.time_s,
            &hist.fin_pitch_deg,
            period,
            guard,
            &self.options.classifier,
        );
        if let Some((xs, gs, ds, len)) = at_stop {
            hist.truncate(len);
            (x, gas, diag) = (xs, gs, ds);
        }
        diag.discretizations_computed = self.stepper.cache_misses();
        for i in 0..2 {
            diag.mass_balance_error_kg[i] = (gas.gas_mass_kg[i] - gas0.gas_mass_kg[i])
                - ((gas.filled_kg[i] - gas0.filled_kg[i]) - (gas.vented_kg[i] - gas0.vented_kg[i]));
            diag.mass_filled_kg[i] = gas.filled_kg[i] - gas0.filled_kg[i];
        }
        let summary = summarize(
            &hist,
            class,
            period,
            SummaryInputs {
                velocity_m_s: self.velocity_m_s,
                duty: self.duty_label,
                options: &self.options,
                stop,
                diagnostics: diag,
            },
        );
        Ok(SimulationResult {
            history: hist,
            summary,
            stop,
            diagnostics: diag,
            final_gas: gas,
            final_state: x,
        })
    }
}

/// What the summary needs besides the history.
pub struct SummaryInputs<'a> {
    pub velocity_m_s: f64,
    pub duty: Option<f64>,
    pub options: &'a SimulationOptions,
    pub stop: StopReason,
    pub diagnostics: RunDiagnostics,
}

#[cfg(test)]
mod tests {
    use crate::simulate::{DutyCommand, SimulationOptions, options_for_model, setup};

    #[test]
    fn the_avx_copy_of_the_time_marching_equals_the_portable_code_bit_for_bit() {
        // `run` dispatches to the AVX-compiled copy where the CPU has AVX; `run_portable` is the
        // baseline code. Both histories must be identical to the last bit (same operations in
        // the same order), with and without friction, polytropic gas with a bottle, leak and
        // check valve, valve delays, and a diverging run.
        let path = std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/clamped_fin.toml"
        ));
        let model = crate::model::load(path).expect("the shipped example is valid");
        let sys = crate::system::AeroelasticSystem::build(&model, Some(0.0)).expect("modes");
        let base = SimulationOptions {
            duration_s: 0.15,
            ..options_for_model(&model)
        };
        let mut poly = base.clone();
        poly.pneumatic.polytropic_exponent = 1.3;
        poly.pneumatic.supply_bottle_volume_m3 = Some(5e-5);
        poly.pneumatic.leak_effective_area_m2 = 2e-9;
        poly.pneumatic.supply_backflow = false;
        let mut delays = base.clone();
        delays.pneumatic.valve_opening_delay_s = 2.3e-3;
        delays.pneumatic.valve_closing_delay_s = 3.1e-3;
        let friction = |o: &SimulationOptions| SimulationOptions {
            friction: true,
            ..o.clone()
        };
        let cases = [
            (500.0, 0.4, base.clone()),
            (500.0, 0.4, friction(&base)),
            (520.0, -0.6, friction(&poly)),
            (450.0, 0.7, friction(&delays)),
            (700.0, 0.4, base),
        ];
        for (u, dc, o) in cases {
            let mut sim = setup(
                &sys,
                u,
                &DutyCommand::step(dc).expect("a duty cycle in -1 to 1"),
                o,
            )
            .expect("set-up");
            let portable = sim.clone().run_portable().expect("runs");
            let dispatched = sim.run().expect("runs");
            let (a, b) = (&portable.history, &dispatched.history);
            let columns = |h: &crate::simulate::TimeHistory| {
                let mut c = vec![
                    h.time_s.clone(),
                    h.fin_pitch_deg.clone(),
                    h.pitch_rate_deg_s.clone(),
                    h.pressure_pa[0].clone(),
                    h.pressure_pa[1].clone(),
                    h.p_over_v_pa_m3[0].clone(),
                    h.p_over_v_pa_m3[1].clone(),
                    h.hinge_moment_nm.clone(),
                    h.friction_moment_nm.clone(),
                ];
                c.extend(h.modal.iter().cloned());
                c
            };
            for (ca, cb) in columns(a).iter().zip(&columns(b)) {
                let bits = |c: &Vec<f64>| c.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(ca), bits(cb), "{u} m/s, DC {dc}");
            }
            assert_eq!(portable.diagnostics, dispatched.diagnostics);
            assert_eq!(portable.stop, dispatched.stop);
            assert_eq!(portable.final_gas, dispatched.final_gas);
        }
    }
}
