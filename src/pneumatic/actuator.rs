//! The actuator pair: state, hinge moment (Eq 15-16), equivalent stiffness (Eq 17) and the
//! step integrator the structural time marching calls once per step.
//!
//! **Hinge moment (Eq 15).** `M = (P_1 − P_atm) Ā d − (P_2 − P_atm) Ā d + M_fr`, cylinder 1
//! (array index 0) pushing positive pitch. **Friction (Eq 16).** Each piston's O-ring carries
//! `F_i = f_1 P_s Ā + f_2 P_i Ā` (P_s the nominal supply — the assembly pressure — and `P_i` the
//! cylinder's absolute pressure); both pistons move with the arm, so
//! `M_fr = −d (F_1 + F_2) tanh(θ'/ω_ε)`. The smooth regularization replaces the sign of Eq 15
//! (which chatters at θ' = 0) by a viscous slope of `d ΣF/ω_ε` inside `|θ'| ≲ ω_ε`; default
//! `ω_ε = 1e-3 rad/s`, three orders below the pitch rates of the paper's saw-tooth responses
//! (~1 rad/s). The tests show the forced response of a spring–inertia changes by < 1 % when
//! `ω_ε` is divided by 10. A caller that steps the structure explicitly must keep
//! `d ΣF Δt/(ω_ε I) ≲ 2` or treat the friction implicitly; [`PneumaticActuator::friction_capacity_nm`]
//! gives `d ΣF` for the parameter-free implicit Coulomb treatment of [`super::friction`]
//! (select [`FrictionModel::Implicit`] so the hinge moment leaves friction to the caller).
//!
//! **Equivalent stiffness (Eq 17).** At frozen gas state `−∂M/∂θ = Σ_i n d² Ā² P_i/V_i`
//! (`n = 1` isothermal as in the paper).
//!
//! **Step integrator.** Over `[t0, t0 + Δt]` the pitch follows a given path ([`Motion`]: linear,
//! or cubic Hermite through the end values and rates). The step is split at every valve switch
//! ([`PneumaticActuator::next_switch_time_s`]), so no sub-step straddles a switch. Each segment is
//! integrated with classical RK4 on fixed sub-steps `h ≤ C/λ`, where `λ` bounds the gas ODE's
//! Jacobian: `λ_i = n R T_i/V_min,i · C_2 ΣA_open (1 + S)/√T_u` with `S = f(1−ε)/ε` the largest
//! slope of the orifice law (so the bound holds for every pressure ratio), `V_min` the smallest
//! volume at the step's ends and middle, plus the bottle's own rate when the supply is finite;
//! `C` = [`super::PneumaticOptions::substep_courant`] (default 0.25: RK4's local error at
//! `hλ = 0.25` is ~1e-5 of a time constant's change). For the default actuator `λ ≈ 2.4e3 /s`,
//! so the paper's `Δt = 1e-4 s` needs one sub-step. The hinge moment's step integral is
//! integrated as a quadrature state of the same RK4, giving the step-mean moment to 4th order.
//! The cumulative fill, vent and leak masses are integrated alongside for mass bookkeeping.
//! Nothing allocates.
//!
//! **Per-step cost.** The constants of the step (orifice factors, reciprocals, the Jacobian
//! bound's factors) are computed once per actuator ([`StepConstants`], each the expression the
//! step evaluated before); a time-marching loop holds the [`SwitchWindow`] — the next switch
//! instant and the valves until then — and calls [`PneumaticActuator::step_in_window`], which
//! skips the start and end moments of [`StepReport`] (the coupled simulation uses only the
//! step-mean moment). The whole step is compiled once per copy of the segment's right-hand
//! side (isothermal or not, the paper's set-up or not; chosen once per actuator), and the
//! usual single sub-step takes its length `h = Δt` without waiting for the Jacobian bound.

use super::PneumaticError;
use super::cylinder::{self, Valve};
use super::friction::FrictionModel;
use super::params::{PneumaticOptions, PneumaticParams};
use super::pwm::PwmCommand;
use super::segment::{C0, FILL0, G0, GB, GasTangent, MINT, N, OUT0, Segment, TANGENT_INPUTS};
use crate::pneumatic::ActuatorSpec;

/// The gas state of the actuator (copyable; the time is the caller's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorState {
    /// Gas mass of each cylinder, kg.
    pub gas_mass_kg: [f64; 2],
    /// `c = P/ρ^n` of each cylinder (`R T` for the isothermal gas), Pa·(m³/kg)^n.
    pub polytropic_constant: [f64; 2],
    /// Gas mass in the supply bottle, kg (0 and unused for the paper's infinite supply).
    pub supply_gas_mass_kg: f64,
    /// Cumulative mass that entered each cylinder through its fill orifice, kg.
    pub filled_kg: [f64; 2],
    /// Cumulative mass that left each cylinder through its vent orifice and seal leak, kg.
    pub vented_kg: [f64; 2],
}

/// The fin-root pitch path over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// θ linear from start to end; θ' = (θ_1 − θ_0)/Δt.
    Linear {
        pitch_start_rad: f64,
        pitch_end_rad: f64,
    },
    /// Cubic Hermite through the end values and rates.
    Hermite {
        pitch_start_rad: f64,
        rate_start_rad_s: f64,
        pitch_end_rad: f64,
        rate_end_rad_s: f64,
    },
}

impl Motion {
    /// A pitch held fixed.
    pub fn held(pitch_rad: f64) -> Self {
        Self::Linear {
            pitch_start_rad: pitch_rad,
            pitch_end_rad: pitch_rad,
        }
    }

    /// `(θ, θ')` at local time `u ∈ [0, Δt]`.
    #[inline]
    pub fn at(&self, u: f64, dt: f64) -> (f64, f64) {
        match *self {
            Self::Linear {
                pitch_start_rad: a,
                pitch_end_rad: b,
            } => {
                let s = u / dt;
                (a + (b - a) * s, (b - a) / dt)
            }
            Self::Hermite {
                pitch_start_rad: p0,
                rate_start_rad_s: v0,
                pitch_end_rad: p1,
                rate_end_rad_s: v1,
            } => {
                let s = u / dt;
                let (s2, s3) = (s * s, s * s * s);
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                let d00 = 6.0 * s2 - 6.0 * s;
                let d10 = 3.0 * s2 - 4.0 * s + 1.0;
                let d01 = -6.0 * s2 + 6.0 * s;
                let d11 = 3.0 * s2 - 2.0 * s;
                (
                    h00 * p0 + h10 * dt * v0 + h01 * p1 + h11 * dt * v1,
                    (d00 * p0 + d01 * p1) / dt + d10 * v0 + d11 * v1,
                )
            }
        }
    }

    /// `θ` at the middle of the step, `at(Δt/2, Δt).0` with the basis values at `s = 1/2`
    /// (exact in binary) written out.
    #[inline]
    fn mid_pitch(&self, dt: f64) -> f64 {
        match *self {
            Self::Linear {
                pitch_start_rad: a,
                pitch_end_rad: b,
            } => a + (b - a) * 0.5,
            Self::Hermite {
                pitch_start_rad: p0,
                rate_start_rad_s: v0,
                pitch_end_rad: p1,
                rate_end_rad_s: v1,
            } => 0.5 * p0 + 0.125 * dt * v0 + 0.5 * p1 + -0.125 * dt * v1,
        }
    }

    /// `(θ_0, θ_1)`.
    fn ends(&self) -> (f64, f64) {
        match *self {
            Self::Linear {
                pitch_start_rad,
                pitch_end_rad,
            }
            | Self::Hermite {
                pitch_start_rad,
                pitch_end_rad,
                ..
            } => (pitch_start_rad, pitch_end_rad),
        }
    }
}

/// What one step produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Hinge moment (Eq 15-16) at the start and the end of the step, N·m.
    pub hinge_moment_start_nm: f64,
    pub hinge_moment_end_nm: f64,
    /// `(1/Δt) ∫ M dt` over the step, N·m.
    pub hinge_moment_mean_nm: f64,
    /// Cylinder pressures at the end of the step, Pa.
    pub pressure_end_pa: [f64; 2],
    /// RK4 sub-steps taken and valve-switch instants crossed.
    pub substeps: usize,
    pub switches: usize,
}

/// `tanh(x)`, skipping the library call where it is ±1 in f64 (|x| > 19.1).
#[inline]
fn smooth_sign(x: f64) -> f64 {
    if x.abs() > 20.0 { x.signum() } else { x.tanh() }
}

/// Sub-step ceiling per step (a guard against a collapsed volume, not a tuning parameter).
const MAX_SUBSTEPS: usize = 1_000_000;

/// The pneumatic actuator: parameters and PWM command.
#[derive(Debug, Clone, PartialEq)]
pub struct PneumaticActuator {
    params: PneumaticParams,
    command: PwmCommand,
    constants: StepConstants,
}

/// Constants of the step integrator derived once from the parameters (each the same
/// expression the per-step code evaluated before).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct StepConstants {
    /// `Ā d`, and `dV_i/dθ = s_i Ā d`.
    pub(super) area_arm: f64,
    pub(super) volume_slope: [f64; 2],
    /// `C_2 C_d A` of the fill and vent orifices and of the seal leak.
    pub(super) fill_factor: f64,
    pub(super) vent_factor: f64,
    pub(super) leak_factor: f64,
    /// `1/√T_s`, `√T_s`, `1/P_s`, `1/P_atm`.
    pub(super) inv_sqrt_ts: f64,
    pub(super) sqrt_ts: f64,
    pub(super) inv_supply_pressure: f64,
    pub(super) inv_atmospheric_pressure: f64,
    /// `R T_s/V_b` of a finite bottle, `None` for the infinite supply.
    pub(super) bottle_pressure_per_kg: Option<f64>,
    /// `1 + S` of the Jacobian bound (module doc), and the open area of a cylinder with its
    /// valve filling / venting (leak included).
    pub(super) slope_factor: f64,
    pub(super) open_area_fill: f64,
    pub(super) open_area_vent: f64,
    /// `+∞`, the exclusive upper bound of a physical gas mass (read from memory by the
    /// right-hand side's check).
    pub(super) mass_limit_kg: f64,
    /// `n = 1`, and the paper's set-up (infinite supply, no leak, a hinge moment without
    /// friction): which copy of the segment's right-hand side runs.
    pub(super) isothermal: bool,
    pub(super) plain: bool,
}

impl StepConstants {
    fn of(p: &PneumaticParams) -> Self {
        let c2 = p.law.c2();
        let ad = p.piston_area_m2 * p.arm_m;
        Self {
            area_arm: ad,
            volume_slope: [0, 1].map(|i| cylinder::side(i) * p.piston_area_m2 * p.arm_m),
            fill_factor: c2 * p.fill_effective_area_m2,
            vent_factor: c2 * p.vent_effective_area_m2,
            leak_factor: c2 * p.leak_effective_area_m2,
            inv_sqrt_ts: 1.0 / p.gas_temperature_k.sqrt(),
            sqrt_ts: p.gas_temperature_k.sqrt(),
            inv_supply_pressure: 1.0 / p.supply_pressure_pa,
            inv_atmospheric_pressure: 1.0 / p.atmospheric_pressure_pa,
            bottle_pressure_per_kg: p
                .supply_bottle_volume_m3
                .map(|vb| p.gas_constant_j_kg_k * p.gas_temperature_k / vb),
            slope_factor: 1.0 + p.law.max_flow_function_slope(),
            open_area_fill: p.fill_effective_area_m2 + p.leak_effective_area_m2,
            open_area_vent: p.vent_effective_area_m2 + p.leak_effective_area_m2,
            mass_limit_kg: f64::INFINITY,
            isothermal: p.polytropic_exponent == 1.0,
            plain: p.supply_bottle_volume_m3.is_none()
                && c2 * p.leak_effective_area_m2 == 0.0
                && moment_is_pressure_only(p),
        }
    }
}

/// Whether [`PneumaticActuator::moment_from_pressures`] is the pressure part alone (no
/// friction, or friction left to the caller).
fn moment_is_pressure_only(p: &PneumaticParams) -> bool {
    (p.friction_static == 0.0 && p.friction_dynamic == 0.0)
        || p.friction_model != FrictionModel::Regularized
}

/// The valve positions between a time and the next instant a valve may switch
/// ([`PneumaticActuator::switch_window`]): a time-marching loop looks them up once per switch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchWindow {
    /// [`PneumaticActuator::next_switch_time_s`] of the window's start.
    pub next_switch_s: f64,
    /// The valves on the window (constant there).
    pub valves: [Valve; 2],
}

/// What [`PneumaticActuator::step_in_window`] produced (the lean [`StepReport`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GasStep {
    /// `(1/Δt) ∫ M dt` over the step, N·m.
    pub hinge_moment_mean_nm: f64,
    /// RK4 sub-steps taken and valve-switch instants crossed.
    pub substeps: usize,
    pub switches: usize,
}

impl PneumaticActuator {
    pub fn new(params: PneumaticParams, command: PwmCommand) -> Self {
        let constants = StepConstants::of(&params);
        Self {
            params,
            command,
            constants,
        }
    }

    pub(super) fn constants(&self) -> &StepConstants {
        &self.constants
    }

    /// The model's actuator with a step command at `t = 0`: `duty` (signed, −1 to 1; positive
    /// drives cylinder 1, index 0) — the model's `duty_cycle` if `None`.
    pub fn from_spec(
        spec: &ActuatorSpec,
        options: PneumaticOptions,
        duty: Option<f64>,
    ) -> Result<Self, PneumaticError> {
        let params = PneumaticParams::from_spec(spec, options)?;
        let command = PwmCommand::signed_step(
            params.pwm_period_s(),
            duty.unwrap_or(spec.duty_cycle),
            params.valve_opening_delay_s,
            params.valve_closing_delay_s,
        )?;
        Ok(Self::new(params, command))
    }

    pub fn params(&self) -> &PneumaticParams {
        &self.params
    }

    pub fn command(&self) -> &PwmCommand {
        &self.command
    }

    /// The paper's initial condition: both cylinders at `P_atm` and the gas temperature
    /// (zero hinge moment), a full bottle.
    pub fn initial_state(&self, pitch_rad: f64) -> Result<ActuatorState, PneumaticError> {
        let p = &self.params;
        self.state_at_pressures([p.atmospheric_pressure_pa; 2], pitch_rad)
    }

    /// A state with the given cylinder pressures at the gas temperature.
    pub fn state_at_pressures(
        &self,
        pressure_pa: [f64; 2],
        pitch_rad: f64,
    ) -> Result<ActuatorState, PneumaticError> {
        let p = &self.params;
        let rt = p.gas_constant_j_kg_k * p.gas_temperature_k;
        let mut s = ActuatorState {
            gas_mass_kg: [0.0; 2],
            polytropic_constant: [0.0; 2],
            supply_gas_mass_kg: p
                .supply_bottle_volume_m3
                .map_or(0.0, |vb| p.supply_pressure_pa * vb / rt),
            filled_kg: [0.0; 2],
            vented_kg: [0.0; 2],
        };
        for (i, &pi) in pressure_pa.iter().enumerate() {
            if !(pi > 0.0 && pi.is_finite()) {
                return Err(PneumaticError::UnphysicalState {
                    what: "pressure_pa",
                    value: pi,
                });
            }
            let v = cylinder::volume_m3(p, i, pitch_rad)?;
            s.gas_mass_kg[i] = pi * v / rt;
            s.polytropic_constant[i] = cylinder::polytropic_constant(p, pi, p.gas_temperature_k);
        }
        Ok(s)
    }

    /// Cylinder pressures at pitch θ (Eq 12), Pa.
    #[inline]
    pub fn pressures_pa(
        &self,
        state: &ActuatorState,
        pitch_rad: f64,
    ) -> Result<[f64; 2], PneumaticError> {
        let p = &self.params;
        let mut out = [0.0; 2];
        for (i, o) in out.iter_mut().enumerate() {
            let v = cylinder::volume_m3(p, i, pitch_rad)?;
            *o = cylinder::pressure_pa(
                p.polytropic_exponent,
                state.gas_mass_kg[i],
                state.polytropic_constant[i],
                v,
            );
        }
        Ok(out)
    }

    /// Cylinder gas temperatures `T = P V/(G R)` at pitch θ, K.
    pub fn temperatures_k(
        &self,
        state: &ActuatorState,
        pitch_rad: f64,
    ) -> Result<[f64; 2], PneumaticError> {
        let p = &self.params;
        let pr = self.pressures_pa(state, pitch_rad)?;
        let mut out = [0.0; 2];
        for i in 0..2 {
            let v = cylinder::volume_m3(p, i, pitch_rad)?;
            out[i] = pr[i] * v / (state.gas_mass_kg[i] * p.gas_constant_j_kg_k);
        }
        Ok(out)
    }

    /// The supply pressure (the bottle's if finite, isothermal), Pa.
    pub fn supply_pressure_pa(&self, state: &ActuatorState) -> f64 {
        let p = &self.params;
        match p.supply_bottle_volume_m3 {
            None => p.supply_pressure_pa,
            Some(vb) => state.supply_gas_mass_kg * p.gas_constant_j_kg_k * p.gas_temperature_k / vb,
        }
    }

    #[inline]
    pub(super) fn moment_from_pressures(&self, pr: [f64; 2], rate_rad_s: f64) -> f64 {
        let p = &self.params;
        let ad = p.piston_area_m2 * p.arm_m;
        let pressure =
            (pr[0] - p.atmospheric_pressure_pa) * ad - (pr[1] - p.atmospheric_pressure_pa) * ad;
        let frictionless = p.friction_static == 0.0 && p.friction_dynamic == 0.0;
        match p.friction_model {
            FrictionModel::Regularized if !frictionless => {
                pressure
                    - self.friction_capacity_from_pressures(pr)
                        * smooth_sign(rate_rad_s / p.friction_velocity_scale_rad_s)
            }
            _ => pressure,
        }
    }

    /// The Coulomb capacity of Eq 16 from the cylinder pressures, `d Σᵢ (f₁ P_s + f₂ Pᵢ) Ā`, N·m,
    /// with `P_s` the O-ring's assembly pressure (`oring_assembly_pressure_pa`).
    #[inline]
    pub fn friction_capacity_from_pressures(&self, pr: [f64; 2]) -> f64 {
        let p = &self.params;
        let a = p.piston_area_m2;
        let f = 2.0 * p.friction_static * p.oring_assembly_pressure_pa * a
            + p.friction_dynamic * (pr[0] + pr[1]) * a;
        f * p.arm_m
    }

    /// The pressure part of Eq 15, `(P_1 − P_2) Ā d` (cylinders 1 and 2), N·m.
    pub fn pressure_moment_nm(
        &self,
        state: &ActuatorState,
        pitch_rad: f64,
    ) -> Result<f64, PneumaticError> {
        Ok(self.moment_from_pressures(self.pressures_pa(state, pitch_rad)?, 0.0))
    }

    /// The Coulomb friction moment magnitude `d Σ_i (f_1 P_s + f_2 P_i) Ā` (Eq 16), N·m.
    #[inline]
    pub fn friction_capacity_nm(
        &self,
        state: &ActuatorState,
        pitch_rad: f64,
    ) -> Result<f64, PneumaticError> {
        Ok(self.friction_capacity_from_pressures(self.pressures_pa(state, pitch_rad)?))
    }

    /// The hinge moment on the fin (Eq 15-16; regularized friction, or none with
    /// [`FrictionModel::Implicit`]), positive nose-up, N·m.
    pub fn hinge_moment_nm(
        &self,
        state: &ActuatorState,
        pitch_rad: f64,
        rate_rad_s: f64,
    ) -> Result<f64, PneumaticError> {
        Ok(self.moment_from_pressures(self.pressures_pa(state, pitch_rad)?, rate_rad_s))
    }

    /// The pneumatic stiffness `−∂M/∂θ` at frozen gas state, `Σ n d² Ā² P_i/V_i` (Eq 17), N·m/rad.
    pub fn stiffness_nm_per_rad(
        &self,
        state: &ActuatorState,
        pitch_rad: f64,
    ) -> Result<f64, PneumaticError> {
        let p = &self.params;
        let pr = self.pressures_pa(state, pitch_rad)?;
        let ad = p.piston_area_m2 * p.arm_m;
        let mut k = 0.0;
        for (i, &pi) in pr.iter().enumerate() {
            k += p.polytropic_exponent * ad * ad * pi / cylinder::volume_m3(p, i, pitch_rad)?;
        }
        Ok(k)
    }

    /// The next instant strictly after `t` at which a valve may switch (split steps there).
    pub fn next_switch_time_s(&self, time_s: f64) -> f64 {
        self.command.next_switch_time_s(time_s)
    }

    /// The valve positions at `t`.
    pub fn valves(&self, time_s: f64) -> [Valve; 2] {
        self.command.valves(time_s)
    }

    /// The next switch instant after `t` and the valves until then (looked up at the middle of
    /// the window: no switch lies strictly between `t` and the next switch instant).
    pub fn switch_window(&self, time_s: f64) -> SwitchWindow {
        let next_switch_s = self.next_switch_time_s(time_s);
        SwitchWindow {
            next_switch_s,
            valves: self.valves(0.5 * (time_s + next_switch_s)),
        }
    }

    /// Integrates the gas over `[t0, t0 + Δt]` along the pitch path; see the module doc.
    pub fn step(
        &self,
        state: &mut ActuatorState,
        t0_s: f64,
        dt_s: f64,
        motion: &Motion,
    ) -> Result<StepReport, PneumaticError> {
        if !(dt_s > 0.0 && dt_s.is_finite() && t0_s.is_finite()) {
            return Err(PneumaticError::InvalidStep { dt_s });
        }
        let next_switch_s = self.next_switch_time_s(t0_s);
        self.step_before_switch(state, t0_s, dt_s, motion, next_switch_s)
    }

    /// [`Self::step`] for a caller that already holds `next_switch_s` =
    /// [`Self::next_switch_time_s`]`(t0_s)` (a time-marching loop looks it up once per switch,
    /// not once per step).
    pub fn step_before_switch(
        &self,
        state: &mut ActuatorState,
        t0_s: f64,
        dt_s: f64,
        motion: &Motion,
        next_switch_s: f64,
    ) -> Result<StepReport, PneumaticError> {
        if !(dt_s > 0.0 && dt_s.is_finite() && t0_s.is_finite()) {
            return Err(PneumaticError::InvalidStep { dt_s });
        }
        debug_assert_eq!(next_switch_s, self.next_switch_time_s(t0_s));
        let (th0, th1) = motion.ends();
        let (_, rate0) = motion.at(0.0, dt_s);
        let (_, rate1) = motion.at(dt_s, dt_s);
        let m_start = self.hinge_moment_nm(state, th0, rate0)?;
        let step = self.advance(state, t0_s, dt_s, motion, next_switch_s, None)?;
        let pressure_end_pa = self.pressures_pa(state, th1)?;
        Ok(StepReport {
            hinge_moment_start_nm: m_start,
            hinge_moment_end_nm: self.moment_from_pressures(pressure_end_pa, rate1),
            hinge_moment_mean_nm: step.hinge_moment_mean_nm,
            pressure_end_pa,
            substeps: step.substeps,
            switches: step.switches,
        })
    }

    /// [`Self::step_before_switch`] for a caller that holds the [`SwitchWindow`] of a time
    /// `≤ t0_s` still ahead of its switch (`t0_s < window.next_switch_s`), reporting only the
    /// step-mean moment: the same integration, without the start and end moments.
    pub fn step_in_window(
        &self,
        state: &mut ActuatorState,
        t0_s: f64,
        dt_s: f64,
        motion: &Motion,
        window: &SwitchWindow,
    ) -> Result<GasStep, PneumaticError> {
        if !(dt_s > 0.0 && dt_s.is_finite() && t0_s.is_finite()) {
            return Err(PneumaticError::InvalidStep { dt_s });
        }
        self.step_in_window_checked_by_caller(state, t0_s, dt_s, motion, window)
    }

    /// [`Self::step_in_window`] without its argument check, for the coupled time marching,
    /// whose pieces are finite and longer than its switch tolerance by construction (the
    /// check's floating-point class tests were some thirty instructions per step).
    #[inline(always)]
    pub(crate) fn step_in_window_checked_by_caller(
        &self,
        state: &mut ActuatorState,
        t0_s: f64,
        dt_s: f64,
        motion: &Motion,
        window: &SwitchWindow,
    ) -> Result<GasStep, PneumaticError> {
        debug_assert!(dt_s > 0.0 && dt_s.is_finite() && t0_s.is_finite());
        debug_assert_eq!(window.next_switch_s, self.next_switch_time_s(t0_s));
        self.advance(
            state,
            t0_s,
            dt_s,
            motion,
            window.next_switch_s,
            Some(window.valves),
        )
    }

    /// The integration of [`Self::step_before_switch`]; `valves` (if known) are those of the
    /// first segment `[t0_s, min(next_switch_s, t0_s + dt_s)]`.
    #[inline(always)]
    fn advance(
        &self,
        state: &mut ActuatorState,
        t0_s: f64,
        dt_s: f64,
        motion: &Motion,
        next_switch_s: f64,
        valves: Option<[Valve; 2]>,
    ) -> Result<GasStep, PneumaticError> {
        // One copy of the whole step per right-hand side (the segment's constants then stay
        // in registers instead of a struct shared by the four).
        let args = (state, t0_s, dt_s, motion, next_switch_s, valves);
        match (self.constants.isothermal, self.constants.plain) {
            (true, true) => self.advance_as::<true, true>(args),
            (true, false) => self.advance_as::<true, false>(args),
            (false, true) => self.advance_as::<false, true>(args),
            (false, false) => self.advance_as::<false, false>(args),
        }
    }

    /// [`Self::advance`] with the right-hand side's copy fixed (see [`Segment::integrate_as`]).
    #[allow(clippy::type_complexity)]
    #[inline(always)]
    fn advance_as<const ISO: bool, const PLAIN: bool>(
        &self,
        (state, t0_s, dt_s, motion, next_switch_s, valves): (
            &mut ActuatorState,
            f64,
            f64,
            &Motion,
            f64,
            Option<[Valve; 2]>,
        ),
    ) -> Result<GasStep, PneumaticError> {
        let v_min = self.smallest_volumes(motion, dt_s)?;

        let mut y = [0.0; N];
        y[G0..G0 + 2].copy_from_slice(&state.gas_mass_kg);
        y[C0..C0 + 2].copy_from_slice(&state.polytropic_constant);
        y[FILL0..FILL0 + 2].copy_from_slice(&state.filled_kg);
        y[OUT0..OUT0 + 2].copy_from_slice(&state.vented_kg);
        y[GB] = state.supply_gas_mass_kg;

        let t_end = t0_s + dt_s;
        let mut t = t0_s;
        let (mut substeps, mut switches) = (0usize, 0usize);
        let mut sw = next_switch_s;
        let mut known_valves = valves;
        while t < t_end {
            if t > t0_s {
                sw = self.command.next_switch_time_s(t);
            }
            let seg_end = if sw < t_end { sw } else { t_end };
            if sw < t_end {
                switches += 1;
            }
            let valves = match known_valves.take() {
                Some(v) => v,
                None => self.valves(0.5 * (t + seg_end)),
            };
            let lambda = self.jacobian_bound(&y, valves, v_min);
            let len = seg_end - t;
            let n = self.substep_count(len, lambda, dt_s)?;
            // `len/1 = len`, written out: the usual single sub-step's length is then known
            // without waiting for the Jacobian bound (a chain of divisions on the state).
            let h = if n == 1 { len } else { len / n as f64 };
            Segment::new(self, motion, dt_s, valves, &y).integrate_as::<ISO, PLAIN>(
                &mut y,
                (t, t0_s),
                h,
                n,
            )?;
            substeps += n;
            t = seg_end;
        }

        state.gas_mass_kg.copy_from_slice(&y[G0..G0 + 2]);
        state.polytropic_constant.copy_from_slice(&y[C0..C0 + 2]);
        state.filled_kg.copy_from_slice(&y[FILL0..FILL0 + 2]);
        state.vented_kg.copy_from_slice(&y[OUT0..OUT0 + 2]);
        state.supply_gas_mass_kg = y[GB];
        Ok(GasStep {
            hinge_moment_mean_nm: y[MINT] / dt_s,
            substeps,
            switches,
        })
    }

    /// Whether [`Self::step_in_window_with_tangent`] applies: the paper's set-up (isothermal
    /// gas, infinite supply, no leak, no friction in the hinge moment).
    pub fn has_tangent(&self) -> bool {
        self.constants.isothermal && self.constants.plain
    }

    /// [`Self::step_in_window`] (the same integration, bit for bit: the same primal operations
    /// in the same order) with the derivatives of the end gas masses and of the step-mean
    /// moment with respect to the start gas masses and the Hermite path's `θ₀, θ'₀, θ₁, θ'₁`:
    /// rows `G₀, G₁, M̄`, columns `G₀, G₁, θ₀, θ'₀, θ₁, θ'₁`. The chain rule through each RK4
    /// stage (the tangent, or variational, equations of the gas ODE integrated by the same
    /// RK4), with the orifice law's exact slopes; the switch instants are fixed by the PWM
    /// clock, so the valves' discontinuities add no saltation term. Only for the paper's set-up
    /// ([`Self::has_tangent`]); `motion` must be [`Motion::Hermite`].
    pub fn step_in_window_with_tangent(
        &self,
        state: &mut ActuatorState,
        t0_s: f64,
        dt_s: f64,
        motion: &Motion,
        window: &SwitchWindow,
    ) -> Result<(GasStep, [[f64; TANGENT_INPUTS]; 3]), PneumaticError> {
        if !(dt_s > 0.0 && dt_s.is_finite() && t0_s.is_finite()) {
            return Err(PneumaticError::InvalidStep { dt_s });
        }
        if !self.has_tangent() {
            return Err(PneumaticError::invalid(
                "tangent",
                self.params.polytropic_exponent,
                "the paper's set-up: isothermal gas, infinite supply, no leak or friction moment",
            ));
        }
        debug_assert!(matches!(motion, Motion::Hermite { .. }));
        debug_assert_eq!(window.next_switch_s, self.next_switch_time_s(t0_s));
        let v_min = self.smallest_volumes(motion, dt_s)?;
        let mut y = [0.0; N];
        y[G0..G0 + 2].copy_from_slice(&state.gas_mass_kg);
        y[C0..C0 + 2].copy_from_slice(&state.polytropic_constant);
        y[FILL0..FILL0 + 2].copy_from_slice(&state.filled_kg);
        y[OUT0..OUT0 + 2].copy_from_slice(&state.vented_kg);
        y[GB] = state.supply_gas_mass_kg;
        let mut tan: GasTangent = [[0.0; TANGENT_INPUTS]; 3];
        tan[0][0] = 1.0;
        tan[1][1] = 1.0;

        let t_end = t0_s + dt_s;
        let mut t = t0_s;
        let (mut substeps, mut switches) = (0usize, 0usize);
        let mut sw = window.next_switch_s;
        let mut known_valves = Some(window.valves);
        while t < t_end {
            if t > t0_s {
                sw = self.command.next_switch_time_s(t);
            }
            let seg_end = if sw < t_end { sw } else { t_end };
            if sw < t_end {
                switches += 1;
            }
            let valves = match known_valves.take() {
                Some(v) => v,
                None => self.valves(0.5 * (t + seg_end)),
            };
            let lambda = self.jacobian_bound(&y, valves, v_min);
            let len = seg_end - t;
            let n = self.substep_count(len, lambda, dt_s)?;
            let h = if n == 1 { len } else { len / n as f64 };
            Segment::new(self, motion, dt_s, valves, &y).integrate_tangent_plain(
                &mut y,
                &mut tan,
                (t, t0_s),
                h,
                n,
                dt_s,
            )?;
            substeps += n;
            t = seg_end;
        }

        state.gas_mass_kg.copy_from_slice(&y[G0..G0 + 2]);
        state.polytropic_constant.copy_from_slice(&y[C0..C0 + 2]);
        state.filled_kg.copy_from_slice(&y[FILL0..FILL0 + 2]);
        state.vented_kg.copy_from_slice(&y[OUT0..OUT0 + 2]);
        state.supply_gas_mass_kg = y[GB];
        for v in &mut tan[2] {
            *v /= dt_s;
        }
        Ok((
            GasStep {
                hinge_moment_mean_nm: y[MINT] / dt_s,
                substeps,
                switches,
            },
            tan,
        ))
    }

    /// The pressure moment [`Self::pressure_moment_nm`] and its derivatives with respect to
    /// the two gas masses and the pitch, `(M, [∂M/∂G₀, ∂M/∂G₁, ∂M/∂θ])` (isothermal gas:
    /// `P = c G/V`).
    pub fn pressure_moment_gradient(
        &self,
        state: &ActuatorState,
        pitch_rad: f64,
    ) -> Result<(f64, [f64; 3]), PneumaticError> {
        let p = &self.params;
        let m = self.pressure_moment_nm(state, pitch_rad)?;
        let ad = p.piston_area_m2 * p.arm_m;
        let mut grad = [0.0; 3];
        for i in 0..2 {
            let v = cylinder::volume_m3(p, i, pitch_rad)?;
            let side = if i == 0 { ad } else { -ad };
            let pi = cylinder::pressure_pa(
                p.polytropic_exponent,
                state.gas_mass_kg[i],
                state.polytropic_constant[i],
                v,
            );
            // ∂P/∂G = n P/G, ∂P/∂V = −n P/V.
            let n = p.polytropic_exponent;
            grad[i] = side * n * pi / state.gas_mass_kg[i];
            grad[2] += side * (-n * pi / v) * self.constants.volume_slope[i];
        }
        Ok((m, grad))
    }

    /// The Eq 16 capacity [`Self::friction_capacity_nm`] and its derivatives with respect to
    /// the two gas masses and the pitch, `(C, [∂C/∂G₀, ∂C/∂G₁, ∂C/∂θ])`: `C` is affine in the
    /// pressures (`∂C/∂Pᵢ = f₂ Ā d`), with `∂P/∂G = n P/G`, `∂P/∂V = −n P/V`.
    pub fn friction_capacity_gradient(
        &self,
        state: &ActuatorState,
        pitch_rad: f64,
    ) -> Result<(f64, [f64; 3]), PneumaticError> {
        let p = &self.params;
        let pr = self.pressures_pa(state, pitch_rad)?;
        let cap = self.friction_capacity_from_pressures(pr);
        let k = p.friction_dynamic * p.piston_area_m2 * p.arm_m;
        let n = p.polytropic_exponent;
        let mut grad = [0.0; 3];
        for (i, &pi) in pr.iter().enumerate() {
            let v = cylinder::volume_m3(p, i, pitch_rad)?;
            grad[i] = k * n * pi / state.gas_mass_kg[i];
            grad[2] += k * (-n * pi / v) * self.constants.volume_slope[i];
        }
        Ok((cap, grad))
    }

    /// Each cylinder's smallest volume at the step's start, middle and end pitch, or the
    /// error of the first of those volumes (in that order, cylinder 1 first) below the minimum.
    #[inline(always)]
    fn smallest_volumes(&self, motion: &Motion, dt_s: f64) -> Result<[f64; 2], PneumaticError> {
        let p = &self.params;
        let (th0, th1) = motion.ends();
        let th_mid = motion.mid_pitch(dt_s);
        // `cylinder::volume_m3` is `V0 ± Ā d θ` (the sign flip is exact), monotone in θ.
        let ad = self.constants.area_arm;
        let (lo, hi) = (th0.min(th_mid).min(th1), th0.max(th_mid).max(th1));
        let v_min = [p.mid_volume_m3 + ad * lo, p.mid_volume_m3 - ad * hi];
        if v_min[0] >= p.minimum_volume_m3 && v_min[1] >= p.minimum_volume_m3 {
            return Ok(v_min);
        }
        for th in [th0, th_mid, th1] {
            for i in 0..2 {
                cylinder::volume_m3(p, i, th)?;
            }
        }
        // Not reached for finite pitches (a NaN pitch fails the volume checks).
        Ok(v_min)
    }

    /// The RK4 sub-steps of a segment of length `len_s` whose Jacobian bound is `lambda`:
    /// `⌈len λ / C⌉`, at least 1, refused beyond [`MAX_SUBSTEPS`] (the primal and the tangent
    /// step count alike; the count is piecewise constant in the state, zero derivative).
    #[inline(always)]
    fn substep_count(&self, len_s: f64, lambda: f64, dt_s: f64) -> Result<usize, PneumaticError> {
        // `ceil` without the library call (the same integer for every finite ratio ≥ 0;
        // a NaN gives 0 as before, then 1).
        let ratio = len_s * lambda / self.params.substep_courant;
        let n = if ratio <= 1.0 {
            // The usual single sub-step, without the saturating conversion.
            1
        } else {
            let mut n = ratio as usize;
            if (n as f64) < ratio {
                n += 1;
            }
            n.max(1)
        };
        if n > MAX_SUBSTEPS {
            return Err(PneumaticError::TooManySubsteps {
                dt_s,
                max: MAX_SUBSTEPS,
            });
        }
        Ok(n)
    }

    /// An upper bound of the gas ODE's Jacobian norm on a segment (module doc), 1/s.
    #[inline(always)]
    fn jacobian_bound(&self, y: &[f64; N], valves: [Valve; 2], v_min: [f64; 2]) -> f64 {
        let p = &self.params;
        let k = &self.constants;
        let n = p.polytropic_exponent;
        let r = p.gas_constant_j_kg_k;
        let ts = p.gas_temperature_k;
        let slope = k.slope_factor;
        let c2 = p.law.c2();
        let mut lambda: f64 = 0.0;
        let mut fill_area = 0.0;
        for i in 0..2 {
            let area = match valves[i] {
                Valve::Fill => k.open_area_fill,
                Valve::Vent => k.open_area_vent,
            };
            if valves[i] == Valve::Fill {
                fill_area += p.fill_effective_area_m2;
            }
            // T = c ρ^{n−1}/R at the smallest volume (the hottest, for n > 1).
            let (t, sqrt_t) = if n == 1.0 {
                (ts, k.sqrt_ts)
            } else {
                let rho = y[G0 + i] / v_min[i];
                let t = y[C0 + i] * rho.powf(n - 1.0) / r;
                let t = if t.is_finite() && t > 0.0 { t } else { ts };
                (t, t.min(ts).sqrt())
            };
            lambda = lambda.max(n * r * t / v_min[i] * c2 * area * slope / sqrt_t);
        }
        if let Some(vb) = p.supply_bottle_volume_m3 {
            lambda = lambda.max(r * ts / vb * c2 * fill_area * slope / k.sqrt_ts);
        }
        lambda
    }
}
