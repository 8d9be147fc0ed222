//! Damping through the saw tooth: the perturbation-difference criterion (docs/boundaries.md).
//!
//! The paper notes that "the pneumatic oscillations do not allow easy determination of the
//! structural damping by the curve-fitting methods". Two runs that differ only by a tiny initial
//! structural perturbation `δx(0)` share the saw tooth exactly; their difference
//! `δx(t) = x_B(t) − x_A(t)` is the perturbation dynamics alone — linear in `δx(0)` as long as it
//! stays small — along the PWM-driven trajectory. Once that trajectory is periodic, strobing the
//! difference once per PWM period gives `δx_{k+1} = M δx_k` with `M` the monodromy matrix, so a
//! matrix-pencil fit of the strobed modal differences (all modes as channels) returns the
//! Floquet multipliers `μ` of the orbit from the signal alone. The least stable one gives the
//! growth rate `σ = ln|μ| / T_p` (per second); the frequency is the dominant one of the
//! full-rate pitch difference (the strobed signal only knows it modulo `f_p`), and
//! `ζ = −σ / √(σ² + ω²)`.
//!
//! The perturbation is applied at the first PWM cycle boundary of the window (default: half the
//! run), on a continuation of the reference run from its state there, so the difference starts
//! at full size after the pneumatic transient; the strobes stop where a well-damped difference
//! has decayed towards round-off ([`NOISE_DECAY`]).
//!
//! The boundary is where `σ(U)` crosses zero: coarse velocity steps from the start until
//! `σ ≥ 0` (so a lower boundary is never skipped), then bisection to the requested tolerance.

use serde::Serialize;

use super::bisect::{Sample, bracket_and_bisect};
use crate::simulate::classify::sample_at;
use crate::simulate::frequency::dominant_frequency_hz;
use crate::simulate::{
    DutyCommand, Response, SimulationError, SimulationOptions, SimulationResult, simulate,
};
use crate::stability::pencil::{ModelOrder, PencilError, PencilOptions, matrix_pencil_multi};
use crate::system::AeroelasticSystem;
use crate::system::state_space::project_off;

/// Errors of the damping criterion.
#[derive(Debug, thiserror::Error)]
pub enum DampingError {
    #[error("simulation: {0}")]
    Simulation(#[from] SimulationError),
    #[error("matrix-pencil fit of the strobed perturbation: {0}")]
    Pencil(#[from] PencilError),
    #[error(
        "a run at {velocity_m_s} m/s diverged (an oscillation growing to a guard): the \
         perturbation dynamics cannot be read there (it counts as unstable in a boundary search)"
    )]
    Diverged { velocity_m_s: f64 },
    #[error(
        "a run at {velocity_m_s} m/s ended at a {} (the fin carried to a guard by the \
         steady hinge moment, its oscillation not growing): no flutter statement is possible \
         there (a boundary search steps over it)",
        .outcome.name()
    )]
    Limit {
        velocity_m_s: f64,
        outcome: Response,
    },
    #[error("{0}")]
    Options(String),
}

/// The strobed difference is used while it stays above this fraction of the initial
/// perturbation (1e-6 · 1e-5 = 1e-11 of the state's range, 1e5 above round-off).
pub const NOISE_DECAY: f64 = 1e-5;

/// Settings of the perturbation-difference estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct DampingOptions {
    /// Perturbation of each modal displacement, relative to its largest value in the reference
    /// run (small enough to stay linear, large enough to dwarf round-off).
    pub relative_perturbation: f64,
    /// Start of the strobing window, s; `None` = half the run (after the pneumatic transient).
    pub window_start_s: Option<f64>,
}

impl Default for DampingOptions {
    fn default() -> Self {
        Self {
            relative_perturbation: 1e-6,
            window_start_s: None,
        }
    }
}

/// The least stable perturbation dynamics at one operating point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PerturbationDamping {
    pub velocity_m_s: f64,
    /// `|μ|` of the least stable multiplier (growth of the perturbation per PWM cycle).
    pub multiplier_modulus: f64,
    /// `ln|μ| / T_p`, 1/s (positive: unstable).
    pub growth_rate_per_s: f64,
    /// Dominant frequency of the pitch difference in the window, Hz.
    pub frequency_hz: Option<f64>,
    /// `−σ / √(σ² + ω²)` with that frequency.
    pub damping_ratio: Option<f64>,
}

/// A run a guard stopped: a limit (static or stroke) or divergence, as its class says.
fn stopped_run(r: &SimulationResult, u: f64) -> Result<(), DampingError> {
    if !r.stop.stopped() {
        return Ok(());
    }
    let outcome = r.summary.response;
    Err(if outcome.is_limit() {
        DampingError::Limit {
            velocity_m_s: u,
            outcome,
        }
    } else {
        DampingError::Diverged { velocity_m_s: u }
    })
}

/// The perturbation-difference damping at velocity `u` and duty cycle `dc` (signed fraction).
pub fn perturbation_damping(
    sys: &AeroelasticSystem,
    dc: f64,
    u: f64,
    simulation: &SimulationOptions,
    opts: &DampingOptions,
) -> Result<PerturbationDamping, DampingError> {
    if !(opts.relative_perturbation > 0.0 && opts.relative_perturbation < 1e-2) {
        return Err(DampingError::Options(format!(
            "relative_perturbation = {}: allowed is 0 < value < 1e-2",
            opts.relative_perturbation
        )));
    }
    let period = 1.0 / sys.model.actuator.map_or(f64::NAN, |a| a.pwm_frequency_hz);
    let cmd = DutyCommand::step(dc).map_err(crate::simulate::SimulationError::from)?;
    // The run up to the first PWM cycle boundary of the window, then the reference and the
    // perturbed continuations from its end state (a constant DC is PWM-periodic from t = 0, so
    // a continuation from a cycle boundary is the same trajectory): the difference starts at
    // the window, at full size, and is not lost in round-off over a long run.
    let start = opts.window_start_s.unwrap_or(0.5 * simulation.duration_s);
    let k0 = (start / period).ceil().max(1.0);
    let t_perturb = k0 * period;
    let rest = simulation.duration_s - t_perturb;
    let cycles = (rest / period + 1e-9).floor() as usize;
    if cycles < 6 {
        return Err(DampingError::Options(format!(
            "the window {t_perturb:.3}-{:.3} s holds fewer than 6 PWM cycles: lengthen the run",
            simulation.duration_s
        )));
    }
    let pre = simulate(
        sys,
        u,
        &cmd,
        SimulationOptions {
            duration_s: t_perturb,
            ..simulation.clone()
        },
    )?;
    stopped_run(&pre, u)?;
    let continuation = SimulationOptions {
        duration_s: cycles as f64 * period,
        initial_state: Some(pre.final_state.clone()),
        initial_gas: Some(pre.final_gas),
        ..simulation.clone()
    };
    let a = simulate(sys, u, &cmd, continuation.clone())?;
    stopped_run(&a, u)?;
    let scales: Vec<f64> = pre
        .history
        .modal
        .iter()
        .map(|m| {
            m.iter()
                .fold(0.0f64, |s, v| s.max(v.abs()))
                .max(f64::MIN_POSITIVE)
        })
        .collect();
    let mut x0 = pre.final_state.clone();
    for (x, sc) in x0.iter_mut().zip(&scales) {
        *x += opts.relative_perturbation * sc;
    }
    let b = simulate(
        sys,
        u,
        &cmd,
        SimulationOptions {
            initial_state: Some(x0),
            ..continuation
        },
    )?;
    stopped_run(&b, u)?;
    let (ha, hb) = (&a.history, &b.history);
    let len = ha.time_s.len().min(hb.time_s.len());
    let mut strobed: Vec<Vec<f64>> = ha
        .modal
        .iter()
        .zip(&hb.modal)
        .map(|(xa, xb)| {
            (0..=cycles)
                .map(|k| {
                    let t = k as f64 * period;
                    sample_at(&hb.time_s[..len], &xb[..len], t)
                        - sample_at(&ha.time_s[..len], &xa[..len], t)
                })
                .collect()
        })
        .collect();
    // A free-free structure's neutral translations (a missile's heave, a steady pull-up;
    // [`crate::system::state_space::StateSpace::neutral_directions`]) carry a difference that never
    // decays (multiplier 1) and is no flutter: the strobed displacements are taken off their
    // displacement span. Nothing changes for a model without them.
    let neutral = sys
        .time_state_space(u)
        .map_err(|e| DampingError::Options(format!("state space: {e}")))?
        .neutral_directions();
    let n_modes = strobed.len();
    let mut span: Vec<Vec<f64>> = Vec::new();
    for w in &neutral {
        let mut d = w[..n_modes].to_vec();
        project_off(&span, &mut d);
        let norm = d.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm > 1e-6 {
            d.iter_mut().for_each(|a| *a /= norm);
            span.push(d);
        }
    }
    // Strobe by strobe: each is one vector over the modes (channel-major storage).
    if !span.is_empty() {
        let mut strobe = vec![0.0; n_modes];
        for k in 0..=cycles {
            strobe.iter_mut().zip(&strobed).for_each(|(s, c)| *s = c[k]);
            project_off(&span, &mut strobe);
            strobed.iter_mut().zip(&strobe).for_each(|(c, s)| c[k] = *s);
        }
    }
    // A fin the friction holds throughout rests at any pitch whose moment stays within the
    // capacity: the perturbed run rests at a slightly different pitch for good, a multiplier 1
    // (a constant strobed difference; the stuck state relaxes by 2-4e-5° per cycle, so 1 − 1e-7
    // or so) that is neither flutter nor decay, as the Floquet criterion's held orbit
    // (`floquet::without_the_held_pitch`), and the two rest pitches creep apart at a constant
    // rate (a double pole at 1). The second differences of the strobes
    // `δx_{k+2} − 2δx_{k+1} + δx_k` obey the same monodromy without the offset and the creep:
    // the rest (the structure with the hinge held) decide (first differences left the creep:
    // DC 70 %, 790 m/s, |μ| 0.98 at z ≈ 1). Held: both runs' hinge rate below HELD_RATE_DEG_S throughout (the stick law
    // holds it at 0 on every stuck step; the elastic modes leave round-off, measured 4e-13
    // deg/s at DC 100 %, 620 m/s).
    let held_in = |h: &crate::simulate::history::TimeHistory| {
        h.pitch_rate_deg_s.iter().all(|r| r.abs() < HELD_RATE_DEG_S)
    };
    if simulation.friction && held_in(ha) && held_in(hb) {
        for c in &mut strobed {
            *c = c.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect();
        }
    }
    let cycles = strobed.first().map_or(0, |c| c.len() - 1);
    let largest = strobed.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    // A well-damped difference decays towards round-off (×0.58 per cycle is 1e-12 in 50
    // cycles): the strobes end where every channel has fallen NOISE_DECAY below the
    // perturbation (keeping at least six).
    let quiet = |k: usize| {
        strobed
            .iter()
            .zip(&scales)
            .all(|(c, sc)| c[k].abs() < NOISE_DECAY * opts.relative_perturbation * sc)
    };
    let k_end = (6..=cycles).find(|&k| quiet(k)).unwrap_or(cycles + 1);
    let channels: Vec<&[f64]> = strobed
        .iter()
        .map(|c| &c[..k_end])
        .filter(|c| c.iter().any(|v| v.abs() > 1e-12 * largest))
        .collect();
    let fit = matrix_pencil_multi(
        &channels,
        period,
        &PencilOptions {
            order: ModelOrder::Threshold(1e-4),
            pencil_parameter: None,
        },
    )?;
    let pole = fit
        .least_stable(1e-2)
        .ok_or_else(|| DampingError::Options("the pencil fit returned no pole".into()))?;
    let modulus = pole.z_modulus();
    let sigma = modulus.ln() / period;
    // Frequency from the full-rate pitch difference over the strobed cycles.
    let to = ha
        .time_s
        .partition_point(|&t| t <= (k_end - 1) as f64 * period + 1e-9 * period)
        .min(len);
    let diff: Vec<f64> = (0..to)
        .map(|i| hb.fin_pitch_deg[i] - ha.fin_pitch_deg[i])
        .collect();
    let f_hi = (0.25 / simulation.time_step_s).min(1000.0);
    let frequency_hz = dominant_frequency_hz(&ha.time_s[..to], &diff, 0.5 / period, f_hi);
    let damping_ratio = frequency_hz.map(|f| {
        let w = std::f64::consts::TAU * f;
        -sigma / sigma.hypot(w)
    });
    Ok(PerturbationDamping {
        velocity_m_s: u,
        multiplier_modulus: modulus,
        growth_rate_per_s: sigma,
        frequency_hz,
        damping_ratio,
    })
}

/// The hinge rate below which a run counts as held by friction, deg/s (the classifier's
/// absolute floor is 1e-9°).
const HELD_RATE_DEG_S: f64 = 1e-9;

/// Settings of the bracketing and bisection of `σ(U) = 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct BisectionProtocol {
    pub velocity_start_m_s: f64,
    pub velocity_max_m_s: f64,
    pub coarse_step_m_s: f64,
    /// Bisect until the bracket is narrower than this, m/s.
    pub tolerance_m_s: f64,
    pub simulation: SimulationOptions,
    pub damping: DampingOptions,
}

/// The damping-criterion boundary at one duty cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DampingBoundary {
    pub dc_percent: f64,
    pub friction: bool,
    /// Midpoint of the final bracket, m/s; `None` if `σ < 0` up to the maximum or when no
    /// stable velocity lies below the first unstable one.
    pub flutter_velocity_m_s: Option<f64>,
    /// Frequency and damping at the stable end of the final bracket.
    pub frequency_hz: Option<f64>,
    /// Final bracket `[stable, unstable]`, m/s.
    pub bracket_m_s: Option<(f64, f64)>,
    /// True when the first analysable velocity was already unstable.
    pub at_sweep_start: bool,
    /// Where instability was first seen when there is no bracket, m/s.
    pub unstable_from_m_s: Option<f64>,
    /// The highest velocity below the boundary at a static or stroke limit, m/s, and its
    /// outcome.
    pub limit_up_to_m_s: Option<f64>,
    pub limit_outcome: Option<Response>,
    pub evaluations: Vec<PerturbationDamping>,
}

/// `σ` at `u`; a run that diverges counts as unstable, one at a static or stroke limit as a
/// limit (stepped over).
fn growth(
    sys: &AeroelasticSystem,
    dc: f64,
    u: f64,
    p: &BisectionProtocol,
    evals: &mut Vec<PerturbationDamping>,
) -> Result<Sample, DampingError> {
    match perturbation_damping(sys, dc, u, &p.simulation, &p.damping) {
        Ok(d) => {
            evals.push(d);
            Ok(Sample::Growth(d.growth_rate_per_s))
        }
        Err(DampingError::Diverged { .. }) => Ok(Sample::Growth(f64::INFINITY)),
        Err(DampingError::Limit { outcome, .. }) => Ok(Sample::Limit(outcome)),
        Err(e) => Err(e),
    }
}

/// The velocity where the perturbation growth rate crosses zero at duty cycle `dc`.
pub fn damping_boundary(
    sys: &AeroelasticSystem,
    dc: f64,
    p: &BisectionProtocol,
) -> Result<DampingBoundary, DampingError> {
    let valid = p.coarse_step_m_s > 0.0
        && p.tolerance_m_s > 0.0
        && p.velocity_max_m_s >= p.velocity_start_m_s;
    if !valid {
        return Err(DampingError::Options(format!(
            "coarse step {} m/s, tolerance {} m/s, velocities {}-{} m/s: allowed are positive steps and start ≤ max",
            p.coarse_step_m_s, p.tolerance_m_s, p.velocity_start_m_s, p.velocity_max_m_s
        )));
    }
    let mut evals = Vec::new();
    let c = bracket_and_bisect(
        p.velocity_start_m_s,
        p.velocity_max_m_s,
        p.coarse_step_m_s,
        p.tolerance_m_s,
        |u| growth(sys, dc, u, p, &mut evals),
    )?;
    if let Some(m) = c.limit_in_bracket_m_s {
        return Err(DampingError::Options(format!(
            "the bisection met a static or stroke limit at {m} m/s inside the bracket {:?} m/s: \
             the boundary cannot be resolved there",
            c.bracket_m_s
        )));
    }
    let Some((a, b)) = c.bracket_m_s else {
        return Ok(DampingBoundary {
            dc_percent: super::percent(dc),
            friction: p.simulation.friction,
            flutter_velocity_m_s: c.velocity_m_s,
            frequency_hz: None,
            bracket_m_s: None,
            at_sweep_start: c.at_sweep_start,
            unstable_from_m_s: c.unstable_from_m_s,
            limit_up_to_m_s: c.limit_up_to_m_s,
            limit_outcome: c.limit_outcome,
            evaluations: evals,
        });
    };
    let frequency_hz = evals
        .iter()
        .rev()
        .find(|e| e.velocity_m_s == a)
        .and_then(|e| e.frequency_hz);
    Ok(DampingBoundary {
        dc_percent: super::percent(dc),
        friction: p.simulation.friction,
        flutter_velocity_m_s: c.velocity_m_s,
        frequency_hz,
        bracket_m_s: Some((a, b)),
        at_sweep_start: c.at_sweep_start,
        unstable_from_m_s: c.unstable_from_m_s,
        limit_up_to_m_s: c.limit_up_to_m_s,
        limit_outcome: c.limit_outcome,
        evaluations: evals,
    })
}
