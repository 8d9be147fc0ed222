//! The paper's boundary protocol ("To find the beating onset speed, computations were first
//! performed with DC increments of 5 % and velocity increments of 5 m/s. When, for a certain DC
//! value, the response changed from converging to diverging, computations with intermediate
//! velocity increments of 1 m/s were performed until beating appeared."):
//!
//! 1. from the start velocity upward in coarse steps while the response converges;
//! 2. at the first non-converging velocity `U_c`, from the last converging one upward in fine
//!    steps: the first beating (or, if beating never shows, diverging) velocity is the
//!    boundary; if every fine step converges the boundary is `U_c` itself.
//!
//! Only flutter (beating or diverging) counts: a run at a static or stroke limit (the steady
//! hinge moment carries the fin to a guard, its oscillation not growing; or an undetermined
//! run) is stepped over, the highest such velocity below the boundary reported
//! ([`PaperBoundary::limit_up_to_m_s`]). A search whose first analysable velocity already
//! flutters has no converging run below it: it is flagged ([`PaperBoundary::at_sweep_start`])
//! and gives no flutter velocity.
//!
//! The response class is [`crate::simulate::classify`]'s (the envelope of `θ(t) − θ(t − T_p)`
//! over the second half of the run). The boundary frequency is the dominant frequency of that
//! residual in the boundary run.

use serde::Serialize;

use crate::simulate::classify::periodic_residual;
use crate::simulate::frequency::dominant_frequency_hz;
use crate::simulate::{DutyCommand, Response, SimulationError, SimulationOptions, simulate};
use crate::system::AeroelasticSystem;

/// Settings of the protocol.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperProtocol {
    /// First velocity tried, m/s (supersonic).
    pub velocity_start_m_s: f64,
    /// Last velocity of the coarse search, m/s.
    pub velocity_max_m_s: f64,
    /// Coarse step, m/s (the paper: 5).
    pub coarse_step_m_s: f64,
    /// Fine step, m/s (the paper: 1).
    pub fine_step_m_s: f64,
    pub simulation: SimulationOptions,
}

/// One run of the protocol.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ProtocolRun {
    pub velocity_m_s: f64,
    pub response: Response,
    pub envelope_growth_per_cycle: Option<f64>,
}

/// The boundary at one duty cycle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperBoundary {
    pub dc_percent: f64,
    pub friction: bool,
    /// The beating-onset velocity (the paper's flutter velocity), m/s; `None` when every run
    /// up to the maximum converged, and when no run converged below the first fluttering one
    /// ([`Self::at_sweep_start`]).
    pub flutter_velocity_m_s: Option<f64>,
    /// Dominant frequency of the non-periodic response at the boundary, Hz.
    pub frequency_hz: Option<f64>,
    /// The class of the boundary run: beating, or diverging when no beating was seen.
    pub response_at_boundary: Option<Response>,
    /// The highest velocity that converged below the boundary, m/s.
    pub last_converging_m_s: Option<f64>,
    /// True when the first analysable velocity already fluttered (no converging run below).
    pub at_sweep_start: bool,
    /// The velocity of that first fluttering run, m/s (when [`Self::at_sweep_start`]).
    pub unstable_from_m_s: Option<f64>,
    /// The highest velocity below the boundary (or up to the maximum, without one) whose run
    /// ended at a static or stroke limit or was undetermined, m/s, and that run's outcome.
    pub limit_up_to_m_s: Option<f64>,
    pub limit_outcome: Option<Response>,
    pub runs: Vec<ProtocolRun>,
}

/// Validation of the protocol settings.
fn check(p: &PaperProtocol) -> Result<(), SimulationError> {
    let bad = |name, value, allowed| {
        Err(SimulationError::InvalidOption {
            name,
            value,
            allowed,
        })
    };
    if !(p.coarse_step_m_s.is_finite() && p.coarse_step_m_s > 0.0) {
        return bad(
            "coarse_step_m_s",
            p.coarse_step_m_s,
            "a finite step > 0 m/s",
        );
    }
    if !(p.fine_step_m_s.is_finite()
        && p.fine_step_m_s > 0.0
        && p.fine_step_m_s <= p.coarse_step_m_s)
    {
        return bad(
            "fine_step_m_s",
            p.fine_step_m_s,
            "a finite step > 0 m/s, no larger than the coarse step",
        );
    }
    if !(p.velocity_max_m_s.is_finite() && p.velocity_max_m_s >= p.velocity_start_m_s) {
        return bad(
            "velocity_max_m_s",
            p.velocity_max_m_s,
            "a finite velocity ≥ the start velocity",
        );
    }
    Ok(())
}

/// The paper's boundary at duty cycle `dc` (a signed fraction, as [`DutyCommand::Step`]).
pub fn paper_boundary(
    sys: &AeroelasticSystem,
    dc: f64,
    p: &PaperProtocol,
) -> Result<PaperBoundary, SimulationError> {
    check(p)?;
    let command = DutyCommand::step(dc).map_err(crate::simulate::SimulationError::from)?;
    // Only the class is read: a run whose state has become periodic ends there.
    let options = SimulationOptions {
        stop_when_periodic: true,
        ..p.simulation.clone()
    };
    let mut runs = Vec::new();
    let mut one = |u: f64| -> Result<(Response, f64, Vec<f64>, Vec<f64>), SimulationError> {
        let r = simulate(sys, u, &command, options.clone())?;
        let c = &r.summary.classification;
        runs.push(ProtocolRun {
            velocity_m_s: u,
            response: r.summary.response,
            envelope_growth_per_cycle: c.envelope_growth_per_cycle,
        });
        Ok((
            r.summary.response,
            c.window_start_s,
            r.history.time_s,
            r.history.fin_pitch_deg,
        ))
    };
    let n_coarse =
        ((p.velocity_max_m_s - p.velocity_start_m_s) / p.coarse_step_m_s + 1e-9).floor() as usize;
    let mut last_converging = None;
    let mut first_bad = None;
    let mut limit: Option<(f64, Response)> = None;
    for j in 0..=n_coarse {
        let u = p.velocity_start_m_s + j as f64 * p.coarse_step_m_s;
        let out = one(u)?;
        match out.0 {
            Response::Converging => last_converging = Some(u),
            r if r.is_flutter() => {
                first_bad = Some((u, out));
                break;
            }
            r => limit = Some((u, r)),
        }
    }
    let mut boundary = None;
    if let (Some(lo), Some((hi, _))) = (last_converging, &first_bad) {
        let n_fine = ((hi - lo) / p.fine_step_m_s - 1e-9).floor() as usize;
        for j in 1..=n_fine {
            let u = lo + j as f64 * p.fine_step_m_s;
            let out = one(u)?;
            match out.0 {
                Response::Converging => last_converging = Some(u),
                r if r.is_flutter() => {
                    boundary = Some((u, out));
                    break;
                }
                r => limit = Some((u, r)),
            }
        }
    }
    let at_sweep_start = last_converging.is_none() && first_bad.is_some();
    let unstable_from_m_s = if at_sweep_start {
        first_bad.as_ref().map(|(u, _)| *u)
    } else {
        None
    };
    let boundary = if at_sweep_start {
        None
    } else {
        boundary.or(first_bad)
    };
    // Limits above the boundary are not reported (the search stops there).
    let below = boundary
        .as_ref()
        .map(|(u, _)| *u)
        .or(unstable_from_m_s)
        .unwrap_or(f64::INFINITY);
    let limit = limit.filter(|(u, _)| *u < below);
    let period = 1.0 / sys.model.actuator.map_or(f64::NAN, |a| a.pwm_frequency_hz);
    let (flutter_velocity_m_s, frequency_hz, response_at_boundary) = match boundary {
        None => (None, None, None),
        Some((u, (resp, window_start, t, x))) => {
            let r = periodic_residual(&t, &x, period);
            let from = t.partition_point(|&ti| ti < window_start);
            let f_hi = (0.25 / p.simulation.time_step_s).min(1000.0);
            let f = dominant_frequency_hz(&t[from..], &r[from..], 1.0 / period, f_hi);
            (Some(u), f, Some(resp))
        }
    };
    Ok(PaperBoundary {
        dc_percent: super::percent(dc),
        friction: p.simulation.friction,
        flutter_velocity_m_s,
        frequency_hz,
        response_at_boundary,
        last_converging_m_s: last_converging,
        at_sweep_start,
        unstable_from_m_s,
        limit_up_to_m_s: limit.map(|(u, _)| u),
        limit_outcome: limit.map(|(_, r)| r),
        runs,
    })
}
