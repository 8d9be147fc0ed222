//! The checks of a request's flight velocities and boundary-search range against a model,
//! made before anything is allocated; each message names the option (a command-line flag or
//! a keyword argument), what is wrong and what is allowed.

use crate::limits::{MACH_REASON, MAX_MACH, MAX_SWEEP_STEPS, SWEEP_STEPS_REASON, num};
use crate::model::Model;

/// Smallest bisection tolerance of a boundary search relative to its coarse step (20 halvings).
pub const MIN_TOLERANCE_FRACTION: f64 = 1e-6;

/// A flight velocity at the model's altitude: finite, > 0 and at most Mach [`MAX_MACH`].
pub fn velocity(name: &str, v: f64, model: &Model) -> Result<(), String> {
    let limit = (MAX_MACH * model.flight.atmosphere.speed_of_sound_m_s).floor();
    if !(v.is_finite() && v > 0.0 && v <= limit) {
        return Err(format!(
            "{name} {}: allowed is a velocity > 0 and ≤ {} m/s (Mach {MAX_MACH} at the model's altitude: {MACH_REASON})",
            num(v),
            num(limit)
        ));
    }
    Ok(())
}

/// How the caller names a boundary search's options in messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SearchNames {
    pub velocity_start: &'static str,
    pub velocity_max: &'static str,
    pub steps: &'static str,
    pub tolerance: &'static str,
    pub duration: &'static str,
    pub dt: &'static str,
    pub disturbance: &'static str,
}

impl SearchNames {
    /// The command line's flags.
    pub const FLAGS: Self = Self {
        velocity_start: "--velocity-start",
        velocity_max: "--velocity-max",
        steps: "--steps",
        tolerance: "--tolerance",
        duration: "--duration",
        dt: "--dt",
        disturbance: "--disturbance-deg",
    };
    /// Keyword arguments (the Python package).
    pub const KEYWORDS: Self = Self {
        velocity_start: "velocity_start",
        velocity_max: "velocity_max",
        steps: "steps",
        tolerance: "tolerance",
        duration: "duration",
        dt: "dt",
        disturbance: "disturbance_deg",
    };
}

/// The velocity range, the coarse and fine steps and the bisection tolerance of a boundary
/// search: the velocities checked by [`velocity`], the range increasing, the steps finite and
/// positive, the fine no longer than the coarse, at most [`MAX_SWEEP_STEPS`] steps of either
/// kind, and the tolerance at least [`MIN_TOLERANCE_FRACTION`] of the coarse step.
pub fn sweep(
    (start, max): (f64, f64),
    (coarse, fine, tolerance): (f64, f64, f64),
    model: &Model,
    n: &SearchNames,
) -> Result<(), String> {
    velocity(n.velocity_start, start, model)?;
    velocity(n.velocity_max, max, model)?;
    if max <= start {
        return Err(format!(
            "{} {}: allowed is a velocity above the start {} m/s",
            n.velocity_max,
            num(max),
            num(start)
        ));
    }
    for (what, step) in [("coarse", coarse), ("fine", fine)] {
        if !(step.is_finite() && step > 0.0) {
            return Err(format!(
                "{}: the {what} step {}: allowed is a finite step > 0 m/s",
                n.steps,
                num(step)
            ));
        }
    }
    if fine > coarse {
        return Err(format!(
            "{} {},{}: allowed is a fine step no longer than the coarse one",
            n.steps,
            num(coarse),
            num(fine)
        ));
    }
    if !(tolerance.is_finite() && tolerance >= MIN_TOLERANCE_FRACTION * coarse) {
        return Err(format!(
            "{} {}: allowed is a tolerance ≥ {} m/s ({} of the coarse step {} m/s): every bisection halving is a full run, and a tolerance below the velocity's floating-point resolution never ends",
            n.tolerance,
            num(tolerance),
            num(MIN_TOLERANCE_FRACTION * coarse),
            num(MIN_TOLERANCE_FRACTION),
            num(coarse)
        ));
    }
    let (n_coarse, n_fine) = ((max - start) / coarse, coarse / fine);
    if n_coarse > MAX_SWEEP_STEPS || n_fine > MAX_SWEEP_STEPS {
        return Err(format!(
            "{} {},{}: {} coarse steps over {}-{} m/s and {} fine steps per coarse step; the limit is {} of each ({SWEEP_STEPS_REASON})",
            n.steps,
            num(coarse),
            num(fine),
            num(n_coarse.ceil()),
            num(start),
            num(max),
            num(n_fine.ceil()),
            num(MAX_SWEEP_STEPS)
        ));
    }
    Ok(())
}

/// Duty cycles, percent: a non-empty list of distinct values from −100 to 100 (negative:
/// cylinder 2), checked before any run.
pub fn duty_cycles(dcs: &[f64], name: &str) -> Result<(), String> {
    if dcs.is_empty() {
        return Err(format!(
            "{name}: allowed is a comma-separated list of duty cycles, percent"
        ));
    }
    for (i, d) in dcs.iter().enumerate() {
        if dcs[..i].contains(d) {
            return Err(format!(
                "{name} {}: the duty cycle is given twice; allowed is a list of distinct duty cycles",
                num(*d)
            ));
        }
    }
    for &d in dcs {
        crate::pneumatic::DutyCycle::from_percent(d).map_err(|_| {
            format!(
                "{name} {d}: allowed is {}",
                crate::pneumatic::DUTY_CYCLE_ALLOWED
            )
        })?;
    }
    Ok(())
}

/// A cylinder's duty-cycle schedule from `(time_s, dc_percent)` points: times ≥ 0 s and
/// increasing, duty cycles 0-100 %, at least one point; piecewise linear in fractions
/// ([`crate::pneumatic::DutySchedule`]). `name` is the option (`--schedule-1`, `schedule_1`).
pub fn schedule(
    name: &str,
    points: &[(f64, f64)],
) -> Result<crate::pneumatic::DutySchedule, String> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(points.len());
    for &(t, d) in points {
        let p = format!("{}:{}", num(t), num(d));
        if !(t.is_finite() && t >= 0.0 && d.is_finite() && (0.0..=100.0).contains(&d)) {
            return Err(format!(
                "{name} `{p}`: allowed are times ≥ 0 s and duty cycles 0-100 %"
            ));
        }
        if let Some(&(t0, _)) = out.last()
            && t <= t0
        {
            return Err(format!("{name} `{p}`: the times must increase"));
        }
        out.push((t, d / 100.0));
    }
    if out.is_empty() {
        return Err(format!(
            "{name}: give at least one `time_s:dc_percent` point"
        ));
    }
    Ok(crate::pneumatic::DutySchedule::PiecewiseLinear(out))
}

/// The schedules of cylinders 1 and 2 ([`schedule`], `names` their options): `None` when
/// neither is given (the command is a step); a cylinder without one vents.
pub fn schedules(
    names: [&str; 2],
    points: [Option<&[(f64, f64)]>; 2],
) -> Result<Option<[crate::pneumatic::DutySchedule; 2]>, String> {
    if points.iter().all(Option::is_none) {
        return Ok(None);
    }
    let one = |i: usize| match points[i] {
        Some(p) => schedule(names[i], p),
        None => Ok(crate::pneumatic::DutySchedule::Constant(0.0)),
    };
    Ok(Some([one(0)?, one(1)?]))
}

/// An initial pitch disturbance, deg: finite and inside the model's pitch guard.
pub fn disturbance(name: &str, pitch_deg: f64, model: &Model) -> Result<(), String> {
    let limit = model.analysis.pitch_limit_deg;
    if pitch_deg.is_finite() && pitch_deg.abs() < limit {
        Ok(())
    } else {
        Err(format!(
            "{name} {pitch_deg}: allowed is a finite pitch, deg, inside the divergence guard (|θ| < {limit}, {}: analysis.pitch_limit_deg)",
            model.file.display()
        ))
    }
}

/// The initial state of a run whose fin is pitched by `pitch_deg` at its hinge and released
/// at rest ([`crate::structure::modal::ModalModel::pitch_disturbance`]: the static shape of a
/// hinge moment, the rigid rotation on a free hinge; aerodynamic lag states zero), sized for
/// the state space at `velocity_m_s`. `name` names the option in messages.
pub fn disturbed_state(
    sys: &crate::system::AeroelasticSystem,
    velocity_m_s: f64,
    pitch_deg: f64,
    name: &str,
) -> Result<Vec<f64>, String> {
    disturbance(name, pitch_deg, &sys.model)?;
    let file = sys.model.file.display();
    let xi = sys
        .modal()
        .pitch_disturbance(pitch_deg.to_radians())
        .map_err(|why| format!("{name} {pitch_deg}: {file}: {why}"))?;
    let n_states = sys
        .time_state_space(velocity_m_s)
        .map_err(|e| {
            format!("{name} {pitch_deg}: {file}: the state space at {velocity_m_s} m/s: {e}")
        })?
        .a
        .nrows();
    let mut x = vec![0.0; n_states];
    x[..xi.len()].copy_from_slice(&xi);
    Ok(x)
}
