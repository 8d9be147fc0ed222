//! The Floquet criterion (docs/boundaries.md, docs/theory.md §9): under a constant DC the PWM-driven fin is a
//! periodic system of period `T_p = 1/f_p`. Its state at the start of a PWM cycle — the modal
//! state `{ξ, ξ'}` and the gas masses of both cylinders — is mapped by the exact coupled
//! simulation of one cycle, `z_{k+1} = F(z_k)`. The steady saw tooth is a fixed point
//! `z* = F(z*)`, found by Newton shooting from the state after the model's run (so weakly
//! stable and unstable orbits are found too); the monodromy `M = ∂F/∂z` at `z*` — by default
//! from the tangent equations integrated with the state over one cycle (exact for the discrete
//! map, also Newton's Jacobian; [`MonodromyMethod`]), or by central differences — gives the
//! Floquet multipliers. The orbit is stable while the largest `|μ| < 1`;
//! the boundary is where it crosses 1, bracketed from below and bisected, and the way the
//! dominant multiplier leaves — through +1, −1 (period doubling, a parametric instability no
//! equivalent spring can show) or as a complex pair (flutter riding on the saw tooth) — is
//! reported.
//!
//! **Friction** (the stick law, issue 15): the time stepping puts every stick/slip transition
//! at a step end, so the one-cycle map is continuous and piecewise smooth — on each step the
//! friction moment is on its stick branch or one of its slip branches — and its derivative is
//! the tangent run's, with the branch derivative of the clamp (src/simulate/coupled/tangent.rs).
//!
//! Limits: a finite supply bottle drains (no periodic orbit), the polytropic gas adds its
//! `P/ρⁿ` states and the regularized and sign friction laws have no tangent — refused with a
//! clear error; the gas of the paper (isothermal, infinite supply) is the default.

use std::cell::Cell;

use faer::Mat;
use serde::Serialize;

use super::bisect::{Sample, bracket_and_bisect};
use crate::pneumatic::{ActuatorState, FrictionLaw};
use crate::simulate::classify::sample_at;
use crate::simulate::frequency::dominant_frequency_hz;
use crate::simulate::{DutyCommand, Response, SimulationError, SimulationOptions, setup};
use crate::stability::floquet::{
    Departure, FloquetError, Multiplier, ShootingOptions, find_periodic_orbit,
    find_periodic_orbit_with_jacobian, floquet_report, monodromy,
};
use crate::system::AeroelasticSystem;
use crate::system::state_space::project_off;

/// Errors of the Floquet criterion.
#[derive(Debug, thiserror::Error)]
pub enum FloquetCriterionError {
    #[error("simulation: {0}")]
    Simulation(#[from] SimulationError),
    #[error("Floquet analysis: {0}")]
    Floquet(#[from] FloquetError),
    #[error("state space: {0}")]
    System(#[from] crate::system::SystemError),
    #[error("the Floquet criterion does not apply: {0}")]
    NotPeriodic(&'static str),
    #[error(
        "the run at {velocity_m_s} m/s stopped at the divergence guard before a periodic state \
         (it counts as unstable in a boundary search)"
    )]
    Diverged { velocity_m_s: f64 },
    #[error(
        "the run at {velocity_m_s} m/s ended at a {} (the fin carried to a guard by the \
         steady hinge moment, its oscillation not growing): there is no periodic orbit inside \
         the guard to analyse (a boundary search steps over it)",
        .outcome.name()
    )]
    Limit {
        velocity_m_s: f64,
        outcome: Response,
    },
    #[error(
        "the bisection met a static or stroke limit at {velocity_m_s} m/s inside the bracket \
         {stable_m_s}-{unstable_m_s} m/s: the boundary cannot be resolved there"
    )]
    LimitInBracket {
        velocity_m_s: f64,
        stable_m_s: f64,
        unstable_m_s: f64,
    },
}

/// The relative change of the gas masses over one cycle below which the run's end state is a
/// start for Newton shooting.
const SETTLED_GAS: f64 = 1e-4;

/// The longest warm-up run, simulated seconds (see [`floquet_at`]).
const WARM_UP_S: f64 = 60.0;

/// How the monodromy matrix (and the Newton shooting's Jacobian) is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MonodromyMethod {
    /// The tangent equations integrated with the state over the cycle
    /// ([`crate::simulate::CoupledSimulation::run_with_tangent`]): one pass, exact for the
    /// discrete map up to round-off. Falls back to the differences where the tangent is not
    /// implemented (a leaking seal).
    Tangent,
    /// Central differences of the one-cycle map (`2(n + 2)` cycles, relative step
    /// [`FloquetOptions::rel_step`]).
    FiniteDifference,
}

/// Settings of the Floquet analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct FloquetOptions {
    /// Relative finite-difference step of the monodromy.
    pub rel_step: f64,
    pub shooting: ShootingOptions,
    pub monodromy: MonodromyMethod,
    /// Continuation in a boundary search ([`floquet_boundary`]): each velocity's Newton starts
    /// from the orbit of the nearest velocity analysed, without the warm-up run from rest
    /// ([`floquet_at_from`]). Off by default: the verdict then no longer includes the run from
    /// rest (a run that diverges from rest while a stable orbit exists counts as unstable
    /// without continuation), and on the clamped fin (20 DCs, no friction) it moved the
    /// boundary at DC 55 % and 60 % by 0.16 and 0.20 m/s (docs/performance.md), beyond the
    /// search's 0.05 m/s.
    pub continuation: bool,
}

impl Default for FloquetOptions {
    fn default() -> Self {
        Self {
            rel_step: 1e-6,
            shooting: ShootingOptions {
                tol: 1e-9,
                ..ShootingOptions::default()
            },
            monodromy: MonodromyMethod::Tangent,
            continuation: false,
        }
    }
}

/// The Floquet analysis at one operating point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FloquetPoint {
    pub velocity_m_s: f64,
    /// `max |μ|`.
    pub largest_modulus: f64,
    /// Frequency of the dominant multiplier, Hz, folded into `[0, f_p/2]` (the strobe only
    /// knows it modulo `f_p`).
    pub folded_frequency_hz: f64,
    pub departure: Departure,
    /// `ln max|μ| / T_p`, 1/s.
    pub exponent_per_s: f64,
    /// Scaled residual `max |F(z) − z| / scale` of the orbit.
    pub orbit_residual: f64,
    /// One-cycle simulations used (shooting and monodromy).
    pub map_evaluations: usize,
    /// The four largest multipliers.
    pub multipliers: Vec<Multiplier>,
    /// The orbit's structural state `{ξ, ξ'}` at a cycle start, and its gas state.
    #[serde(skip)]
    pub orbit_state: Vec<f64>,
    #[serde(skip)]
    pub orbit_gas: ActuatorState,
}

/// Floquet multipliers of the periodic orbit at velocity `u`, duty cycle `dc` (signed fraction).
pub fn floquet_at(
    sys: &AeroelasticSystem,
    dc: f64,
    u: f64,
    simulation: &SimulationOptions,
    opts: &FloquetOptions,
) -> Result<FloquetPoint, FloquetCriterionError> {
    floquet_at_from(sys, dc, u, simulation, opts, None)
}

/// [`floquet_at`] with Newton started from a neighbouring point's orbit (continuation: the
/// orbit at a nearby velocity and the same DC): no warm-up run. Where that Newton fails — an
/// iterate leaving the guard, no convergence, a singular step — the point is analysed as
/// [`floquet_at`] does, from the warm-up run, so the outcome differs from it only by which
/// Newton iterates led to the same orbit (the orbit to the shooting tolerance).
pub fn floquet_at_from(
    sys: &AeroelasticSystem,
    dc: f64,
    u: f64,
    simulation: &SimulationOptions,
    opts: &FloquetOptions,
    neighbour: Option<&FloquetPoint>,
) -> Result<FloquetPoint, FloquetCriterionError> {
    if simulation.friction && simulation.pneumatic.friction_law != FrictionLaw::Stick {
        return Err(FloquetCriterionError::NotPeriodic(
            "the Floquet criterion with O-ring friction is implemented for the stick law \
             (friction_law = \"stick\"); use the paper or damping criterion with the others",
        ));
    }
    if simulation.pneumatic.supply_bottle_volume_m3.is_some() {
        return Err(FloquetCriterionError::NotPeriodic(
            "a finite supply bottle drains, so the PWM response has no periodic orbit",
        ));
    }
    if simulation.pneumatic.polytropic_exponent != 1.0 {
        return Err(FloquetCriterionError::NotPeriodic(
            "the polytropic gas carries extra P/ρⁿ states; the Floquet criterion is implemented \
             for the paper's isothermal gas",
        ));
    }
    let period = 1.0 / sys.model.actuator.map_or(f64::NAN, |a| a.pwm_frequency_hz);
    let cycles = (simulation.duration_s / period).floor().max(1.0);
    let mut base = simulation.clone();
    base.duration_s = cycles * period;
    let sim = setup(
        sys,
        u,
        &DutyCommand::step(dc).map_err(crate::simulate::SimulationError::from)?,
        base,
    )?;
    if let Some(p) = neighbour
        && p.orbit_state.len() == sim.stepper().n_states()
        && let Ok(point) = orbit_analysis(
            sys,
            u,
            simulation,
            opts,
            sim.clone(),
            period,
            (&p.orbit_state, p.orbit_gas),
            None,
        )
    {
        return Ok(point);
    }
    let stopped = |r: &crate::simulate::SimulationResult| {
        let outcome = r.summary.response;
        if outcome.is_limit() {
            FloquetCriterionError::Limit {
                velocity_m_s: u,
                outcome,
            }
        } else {
            FloquetCriterionError::Diverged { velocity_m_s: u }
        }
    };
    let mut first = sim.clone().run()?;
    if first.stop.stopped() {
        return Err(stopped(&first));
    }
    // A slow actuator (a large cylinder, small orifices) may still be filling at the end of the
    // model's run: Newton from there meets the gas's strong nonlinearity (choked flow) far from
    // the orbit. The run goes on, a model duration at a time, while the gas is such a relaxing
    // transient: two probe cycles change each cylinder's gas the same way, less in the second,
    // by more than `SETTLED_GAS` of itself, and each extension shrinks the change (at most
    // `WARM_UP_S` simulated). An oscillation (a fin near or past flutter modulates the gas)
    // is no transient: Newton starts from the model's run, as it finds unstable orbits too.
    let mut warmed = cycles * period;
    let mut last_change = f64::INFINITY;
    loop {
        let mut probe = sim.clone();
        probe.restart_from(first.final_state.clone(), first.final_gas, period)?;
        let one = probe.run()?;
        if one.stop.stopped() {
            break;
        }
        probe.restart_from(one.final_state.clone(), one.final_gas, period)?;
        let two = probe.run()?;
        let m0 = first.final_gas.gas_mass_kg;
        let (m1, m2) = (one.final_gas.gas_mass_kg, two.final_gas.gas_mass_kg);
        let rel = |i: usize, a: f64, b: f64| (b - a) / m0[i].abs().max(f64::MIN_POSITIVE);
        let change = (0..2)
            .map(|i| rel(i, m0[i], m1[i]).abs())
            .fold(0.0, f64::max);
        let relaxing = (0..2).all(|i| {
            let (d1, d2) = (rel(i, m0[i], m1[i]), rel(i, m1[i], m2[i]));
            d1.abs() <= SETTLED_GAS || (d1 * d2 > 0.0 && d2.abs() < d1.abs())
        });
        if two.stop.stopped()
            || change <= SETTLED_GAS
            || !relaxing
            || change >= 0.9 * last_change
            || warmed >= WARM_UP_S
        {
            break;
        }
        last_change = change;
        let mut more = sim.clone();
        more.restart_from(first.final_state.clone(), first.final_gas, cycles * period)?;
        first = more.run()?;
        if first.stop.stopped() {
            return Err(stopped(&first));
        }
        warmed += cycles * period;
    }
    let fallback = WarmUp {
        dc,
        first: &first,
        warmed,
        model_duration_s: cycles * period,
    };
    orbit_analysis(
        sys,
        u,
        simulation,
        opts,
        sim,
        period,
        (&first.final_state, first.final_gas),
        Some(fallback),
    )
}

/// The warm-up run a Newton start came from: where an iterate leaves the guard, the physical
/// run decides ([`orbit_analysis`]).
struct WarmUp<'a> {
    dc: f64,
    first: &'a crate::simulate::SimulationResult,
    warmed: f64,
    model_duration_s: f64,
}

/// Newton shooting from `start` (a structural state and gas at a cycle start) and the
/// multipliers of the orbit found.
#[allow(clippy::too_many_arguments)]
fn orbit_analysis(
    sys: &AeroelasticSystem,
    u: f64,
    simulation: &SimulationOptions,
    opts: &FloquetOptions,
    mut sim: crate::simulate::CoupledSimulation,
    period: f64,
    start: (&[f64], ActuatorState),
    warm_up: Option<WarmUp<'_>>,
) -> Result<FloquetPoint, FloquetCriterionError> {
    let n2 = start.0.len();
    let template = start.1;
    let mut z0 = start.0.to_vec();
    z0.extend_from_slice(&template.gas_mass_kg);
    // A free-free structure (the missile) drifts along its neutral translations (heave, a
    // steady pull-up): the map is taken modulo them, `G(z) = P F(P z)` with `P` the orthogonal
    // projection off them, so the orbit is the fixed point of the quotient map and the
    // translations give multipliers 0 instead of a singular Newton step.
    let neutral = sys.time_state_space(u)?.neutral_directions();
    let project = |z: &mut [f64]| project_off(&neutral, z);
    project(&mut z0[..n2]);
    let block_max = |r: std::ops::Range<usize>| z0[r].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // Displacements ξ (and aerodynamic lag states, in the units of ξ) then rates ξ'.
    let n = sys.modal().n_modes();
    // Rates scale at least as the displacements at the PWM frequency: an orbit that is an
    // equilibrium (DC 100 %, a constant fill) has rates of round-off size, which are no scale.
    let dmax = block_max(0..n).max(block_max(2 * n..n2));
    let vmax = block_max(n..2 * n).max(std::f64::consts::TAU / period * dmax);
    let scales: Vec<f64> = z0
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let floor = if i < n || (2 * n..n2).contains(&i) {
                1e-3 * dmax
            } else if i < n2 {
                1e-3 * vmax
            } else {
                1e-3 * v.abs()
            };
            v.abs().max(floor).max(f64::MIN_POSITIVE)
        })
        .collect();
    let evaluations = Cell::new(0usize);
    let left_guard = Cell::new(false);
    let outside = || {
        left_guard.set(true);
        SimulationError::InvalidOption {
            name: "one-cycle map",
            value: u,
            allowed: "a cycle that stays inside the divergence guard",
        }
    };
    let start_gas = |z: &[f64]| {
        let mut gas = template;
        gas.gas_mass_kg = [z[n2], z[n2 + 1]];
        gas
    };
    let start_state = |z: &[f64]| {
        let mut start = z[..n2].to_vec();
        project(&mut start);
        start
    };
    let mut tangent_sim = sim.clone();
    let exact = opts.monodromy == MonodromyMethod::Tangent && tangent_sim.has_tangent();
    // Slipping pieces of the last tangent cycle (friction: 0 is a fin held throughout).
    let slips = Cell::new(usize::MAX);
    let mut map = |z: &[f64], out: &mut [f64]| -> Result<(), SimulationError> {
        evaluations.set(evaluations.get() + 1);
        sim.restart_from(start_state(z), start_gas(z), period)?;
        let r = sim.run()?;
        if r.stop.stopped() {
            return Err(outside());
        }
        out[..n2].copy_from_slice(&r.final_state);
        project(&mut out[..n2]);
        out[n2..].copy_from_slice(&r.final_gas.gas_mass_kg);
        Ok(())
    };
    // The one-cycle map's exact Jacobian by the tangent equations (one cycle each).
    let mut jacobian = |z: &[f64]| -> Result<Mat<f64>, SimulationError> {
        evaluations.set(evaluations.get() + 1);
        tangent_sim.restart_from(start_state(z), start_gas(z), period)?;
        match tangent_sim.run_with_tangent()? {
            // The quotient map's Jacobian P J P (P off the neutral translations).
            Some(mut t) => {
                slips.set(t.slipping_pieces);
                let m = t.jacobian.nrows();
                let mut col = vec![0.0; m];
                for j in 0..m {
                    (0..m).for_each(|i| col[i] = t.jacobian[(i, j)]);
                    project(&mut col[..n2]);
                    (0..m).for_each(|i| t.jacobian[(i, j)] = col[i]);
                }
                for i in 0..m {
                    (0..m).for_each(|j| col[j] = t.jacobian[(i, j)]);
                    project(&mut col[..n2]);
                    (0..m).for_each(|j| t.jacobian[(i, j)] = col[j]);
                }
                Ok(t.jacobian)
            }
            None => Err(outside()),
        }
    };
    let found = if exact {
        find_periodic_orbit_with_jacobian(&mut map, &mut jacobian, &z0, &scales, &opts.shooting)
            .and_then(|orbit| {
                let m = jacobian(&orbit.x).map_err(|e| FloquetError::Map {
                    context: "the exact monodromy at the orbit".to_string(),
                    source: e.into(),
                })?;
                Ok((m, orbit))
            })
    } else {
        find_periodic_orbit(&mut map, &z0, &scales, &opts.shooting).and_then(|orbit| {
            Ok((
                monodromy(&mut map, &orbit.x, &scales, opts.rel_step)?,
                orbit,
            ))
        })
    };
    let (evaluations, left_guard) = (evaluations.get(), left_guard.get());
    let (m, orbit) = match found {
        Ok(v) => v,
        // An iterate that left the divergence guard within one cycle: the orbit may repel, or a
        // Newton trial point (not a trajectory) may have strayed. The physical run decides: on
        // from the warm-up's end for two more model durations; diverging there is unstable for
        // the search, anything else leaves the orbit not found (an error, not flutter).
        Err(e) if left_guard => {
            // From a neighbour's orbit (continuation) the caller analyses from the warm-up.
            let Some(WarmUp {
                dc,
                first,
                warmed,
                model_duration_s,
            }) = warm_up
            else {
                return Err(e.into());
            };
            // Without a warm-up extension the run is repeated from rest for three model
            // durations, so a guard reached soon after the first duration's end is classified
            // on the whole history (a slowly growing large oscillation, not a quasi-static
            // split of a few cycles).
            let r = if warmed <= model_duration_s {
                let mut long = simulation.clone();
                long.duration_s = 3.0 * model_duration_s;
                setup(
                    sys,
                    u,
                    &DutyCommand::step(dc).map_err(crate::simulate::SimulationError::from)?,
                    long,
                )?
                .run()?
            } else {
                let mut on = sim.clone();
                on.restart_from(
                    first.final_state.clone(),
                    first.final_gas,
                    2.0 * model_duration_s,
                )?;
                on.run()?
            };
            if r.stop.stopped() && r.summary.response.is_flutter() {
                return Err(FloquetCriterionError::Diverged { velocity_m_s: u });
            }
            return Err(e.into());
        }
        Err(e) => return Err(e.into()),
    };
    let mut report = floquet_report(m.as_ref(), period)?;
    // Held throughout: friction on with a capacity (zero coefficients are the frictionless
    // map, no piece counted as slipping) and no slipping piece.
    if tangent_sim.friction_on() && exact && slips.get() == 0 {
        report = without_the_held_pitch(report)?;
    }
    Ok(FloquetPoint {
        velocity_m_s: u,
        largest_modulus: report.largest_modulus,
        folded_frequency_hz: report.frequency_hz,
        departure: report.departure,
        exponent_per_s: report.exponent_per_s,
        orbit_residual: orbit.residual,
        map_evaluations: evaluations,
        multipliers: report.multipliers.into_iter().take(4).collect(),
        orbit_state: orbit.x[..n2].to_vec(),
        orbit_gas: {
            let mut g = template;
            g.gas_mass_kg = [orbit.x[n2], orbit.x[n2 + 1]];
            g
        },
    })
}

/// The report of a cycle the friction held throughout, without the multiplier of its rest
/// pitch: a held fin rests at any pitch whose moment stays within the capacity, a continuum of
/// periodic orbits, so the monodromy has a multiplier 1 along it (round-off puts it a few ulps
/// either side) that is neither flutter nor decay. The nearest real multiplier to 1 is dropped;
/// the rest (the structure with the hinge held) decide. An error if none is within 1e-6 of 1.
fn without_the_held_pitch(
    report: crate::stability::floquet::FloquetReport,
) -> Result<crate::stability::floquet::FloquetReport, FloquetCriterionError> {
    use crate::stability::floquet::MultiplierKind;
    let mut multipliers = report.multipliers;
    let neutral = multipliers
        .iter()
        .enumerate()
        .filter(|(_, m)| m.kind == MultiplierKind::RealPositive)
        .min_by(|a, b| {
            (a.1.modulus - 1.0)
                .abs()
                .total_cmp(&(b.1.modulus - 1.0).abs())
        })
        .filter(|(_, m)| (m.modulus - 1.0).abs() < 1e-6)
        .map(|(i, _)| i)
        .ok_or(FloquetCriterionError::NotPeriodic(
            "a fin the friction holds throughout the cycle has no multiplier 1 along its rest \
             pitch (not a held orbit)",
        ))?;
    multipliers.remove(neutral);
    let top = *multipliers
        .first()
        .ok_or(FloquetCriterionError::NotPeriodic(
            "no multiplier left besides the held pitch's",
        ))?;
    Ok(crate::stability::floquet::FloquetReport {
        largest_modulus: top.modulus,
        frequency_hz: top.frequency_hz,
        exponent_per_s: top.exponent_per_s,
        damping_ratio: top.damping_ratio,
        departure: match top.kind {
            MultiplierKind::RealPositive => Departure::PlusOne,
            MultiplierKind::RealNegative => Departure::MinusOne,
            MultiplierKind::ComplexPair => Departure::ComplexPair,
        },
        stable: top.modulus < 1.0,
        multipliers,
        ..report
    })
}

/// PWM cycles of the perturbation runs behind [`flutter_frequency_hz`].
const FREQUENCY_CYCLES: f64 = 16.0;

/// The flutter frequency at an analysed point, Hz. The dominant multiplier's angle gives it
/// only modulo `f_p` ([`FloquetPoint::folded_frequency_hz`], `f = k f_p ± f_folded`); the PWM
/// harmonic `k` it rides on comes from two runs from the orbit a tiny perturbation apart
/// (relative 1e-6 on every modal displacement): their pitch difference is the perturbation
/// dynamics, dominated near the boundary by the critical multiplier, and its dominant
/// frequency picks the nearest `k f_p ± f_folded`, which is returned (exact, from the
/// multiplier). `None` when the difference has no dominant frequency.
pub fn flutter_frequency_hz(
    sys: &AeroelasticSystem,
    dc: f64,
    point: &FloquetPoint,
    simulation: &SimulationOptions,
) -> Result<Option<f64>, FloquetCriterionError> {
    let f_p = sys.model.actuator.map_or(f64::NAN, |a| a.pwm_frequency_hz);
    let duration = FREQUENCY_CYCLES / f_p;
    let run = |x0: Vec<f64>| -> Result<crate::simulate::SimulationResult, FloquetCriterionError> {
        let mut sim = setup(
            sys,
            point.velocity_m_s,
            &DutyCommand::step(dc).map_err(crate::simulate::SimulationError::from)?,
            simulation.clone(),
        )?;
        sim.restart_from(x0, point.orbit_gas, duration)?;
        Ok(sim.run()?)
    };
    let x0 = point.orbit_state.clone();
    let n = sys.modal().n_modes();
    let dmax = x0[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut xb = x0.clone();
    for v in &mut xb[..n] {
        *v += 1e-6 * v.abs().max(1e-3 * dmax).max(f64::MIN_POSITIVE);
    }
    let (a, b) = (run(x0)?, run(xb)?);
    let (ha, hb) = (&a.history, &b.history);
    let len = ha.len().min(hb.len());
    let diff: Vec<f64> = (0..len)
        .map(|k| sample_at(&hb.time_s, &hb.fin_pitch_deg, ha.time_s[k]) - ha.fin_pitch_deg[k])
        .collect();
    let f_hi = (0.25 / simulation.time_step_s).min(1000.0);
    let Some(measured) = dominant_frequency_hz(&ha.time_s[..len], &diff, 0.0, f_hi) else {
        return Ok(None);
    };
    Ok(Some(nearest_harmonic(
        measured,
        point.folded_frequency_hz,
        f_p,
    )))
}

/// The frequency `k f_p ± folded` (k ≥ 0, non-negative) nearest `measured`.
fn nearest_harmonic(measured: f64, folded: f64, f_p: f64) -> f64 {
    let k = (measured / f_p).floor();
    [k - 1.0, k, k + 1.0]
        .into_iter()
        .flat_map(|k| [k * f_p + folded, k * f_p - folded])
        .filter(|f| *f >= 0.0)
        .min_by(|x, y| (x - measured).abs().total_cmp(&(y - measured).abs()))
        .unwrap_or(folded)
}

/// The analysed point nearest `u` (the earlier one of two as near).
fn nearest(evals: &[FloquetPoint], u: f64) -> Option<&FloquetPoint> {
    evals.iter().min_by(|a, b| {
        (a.velocity_m_s - u)
            .abs()
            .total_cmp(&(b.velocity_m_s - u).abs())
    })
}

/// The Floquet boundary at one duty cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FloquetBoundary {
    pub dc_percent: f64,
    /// Whether the runs had O-ring friction.
    pub friction: bool,
    /// Midpoint of the final bracket, m/s; `None` if stable up to the maximum or when no stable
    /// velocity lies below the first unstable one.
    pub flutter_velocity_m_s: Option<f64>,
    pub bracket_m_s: Option<(f64, f64)>,
    /// True when the first analysable velocity was already unstable.
    pub at_sweep_start: bool,
    /// Where instability was first seen when there is no bracket, m/s.
    pub unstable_from_m_s: Option<f64>,
    /// The highest velocity below the boundary at a static or stroke limit, m/s, and its
    /// outcome.
    pub limit_up_to_m_s: Option<f64>,
    pub limit_outcome: Option<Response>,
    /// How the dominant multiplier leaves the unit circle (at the unstable end of the bracket).
    pub departure: Option<Departure>,
    /// Folded frequency of the dominant multiplier at the boundary, Hz.
    pub folded_frequency_hz: Option<f64>,
    /// The flutter frequency at the boundary, Hz: the folded one on its PWM harmonic
    /// ([`flutter_frequency_hz`] at the lowest unstable velocity analysed).
    pub frequency_hz: Option<f64>,
    pub evaluations: Vec<FloquetPoint>,
}

/// Settings of the Floquet boundary search.
#[derive(Debug, Clone, PartialEq)]
pub struct FloquetProtocol {
    pub velocity_start_m_s: f64,
    pub velocity_max_m_s: f64,
    pub coarse_step_m_s: f64,
    /// Bisect until the bracket is narrower than this, m/s.
    pub tolerance_m_s: f64,
    pub simulation: SimulationOptions,
    pub floquet: FloquetOptions,
}

/// `max|μ|` crosses 1 at duty cycle `dc`: coarse steps from the start until unstable, then
/// bisection to the tolerance.
pub fn floquet_boundary(
    sys: &AeroelasticSystem,
    dc: f64,
    p: &FloquetProtocol,
) -> Result<FloquetBoundary, FloquetCriterionError> {
    let mut evals: Vec<FloquetPoint> = Vec::new();
    let c = bracket_and_bisect(
        p.velocity_start_m_s,
        p.velocity_max_m_s,
        p.coarse_step_m_s,
        p.tolerance_m_s,
        // With continuation each velocity starts Newton from the nearest analysed one's orbit.
        |u| {
            let neighbour = p.floquet.continuation.then(|| nearest(&evals, u)).flatten();
            match floquet_at_from(sys, dc, u, &p.simulation, &p.floquet, neighbour) {
                Ok(p) => {
                    let g = p.exponent_per_s;
                    evals.push(p);
                    Ok(Sample::Growth(g))
                }
                Err(FloquetCriterionError::Diverged { .. }) => Ok(Sample::Growth(f64::INFINITY)),
                Err(FloquetCriterionError::Limit { outcome, .. }) => Ok(Sample::Limit(outcome)),
                Err(e) => Err(e),
            }
        },
    )?;
    if let (Some(m), Some((a, b))) = (c.limit_in_bracket_m_s, c.bracket_m_s) {
        return Err(FloquetCriterionError::LimitInBracket {
            velocity_m_s: m,
            stable_m_s: a,
            unstable_m_s: b,
        });
    }
    // The departure is read at the lowest unstable velocity analysed (the bracket's unstable end
    // when its orbit was found, else the next one up that was, else the stable end).
    let unstable = evals
        .iter()
        .filter(|e| e.exponent_per_s >= 0.0)
        .min_by(|a, b| a.velocity_m_s.total_cmp(&b.velocity_m_s));
    // Where the unstable end diverged before an orbit (the saw tooth near the guard), the stable
    // end of the bracket carries the critical multiplier (just inside the unit circle).
    let unstable = unstable.or_else(|| {
        let (a, _) = c.bracket_m_s?;
        evals.iter().rev().find(|e| e.velocity_m_s == a)
    });
    let frequency_hz = match (unstable, c.velocity_m_s) {
        (Some(point), Some(_)) => flutter_frequency_hz(sys, dc, point, &p.simulation)?,
        _ => None,
    };
    Ok(FloquetBoundary {
        dc_percent: super::percent(dc),
        friction: p.simulation.friction,
        flutter_velocity_m_s: c.velocity_m_s,
        bracket_m_s: c.bracket_m_s,
        at_sweep_start: c.at_sweep_start,
        unstable_from_m_s: c.unstable_from_m_s,
        limit_up_to_m_s: c.limit_up_to_m_s,
        limit_outcome: c.limit_outcome,
        departure: unstable.map(|p| p.departure),
        folded_frequency_hz: unstable.map(|p| p.folded_frequency_hz),
        frequency_hz,
        evaluations: evals,
    })
}

#[cfg(test)]
mod tests {
    use super::nearest_harmonic;

    #[test]
    fn the_folded_frequency_is_put_on_the_nearest_pwm_harmonic() {
        // Known answers: at f_p = 25 Hz a 148.4 Hz flutter folds to |148.4 − 150| = 1.6 Hz
        // (k = 6, minus); a 143.8 Hz one to 6.2 Hz (k = 6, minus); 137 Hz to 12 Hz (k = 5,
        // plus); a period doubling (folded 12.5) at 162.5 Hz.
        let cases = [
            (148.2, 1.6, 148.4),
            (144.1, 6.2, 143.8),
            (136.5, 12.0, 137.0),
            (160.0, 12.5, 162.5),
        ];
        for (measured, folded, expected) in cases {
            let f = nearest_harmonic(measured, folded, 25.0);
            assert!((f - expected).abs() < 1e-9, "{measured}, {folded}: {f}");
        }
        assert_eq!(nearest_harmonic(1.0, 1.2, 25.0), 1.2);
    }
}
