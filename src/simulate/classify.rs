//! The paper's response classes (converging / beating / diverging) from the pitch history, and
//! the settling time of the saw tooth.
//!
//! The paper classifies by eye "from the envelope after the pneumatic transient"; the PWM saw
//! tooth hides the structural envelope. Here the PWM-periodic part is removed by differencing
//! the pitch one PWM period apart, `r(t) = θ(t) − θ(t − T_p)` (a periodic steady state gives
//! `r ≡ 0`; a structural oscillation `e^{st}` survives as `e^{st}(1 − e^{−sT_p})`, so its growth
//! rate is unchanged). Over the analysis window (default the second half of the run) the envelope
//! `e_j = max |r|` of each complete PWM cycle `j` is fitted by `ln e_j = a + b j` (least squares):
//! the growth per cycle is `ρ = e^b`.
//!
//! * **undetermined** — the window's residual is a drift, not an oscillation (its mean more
//!   than half its peak, and not growing): the mean pitch still creeps (a slow actuator still
//!   filling); the transient outlasts the run, which must be longer;
//! * **beating** — the envelope is modulated: an interior cycle's envelope exceeds both ends
//!   (or falls below both) by more than [`ClassifierOptions::modulation`], or `|b| ≤`
//!   [`ClassifierOptions::growth_tolerance`] (a sustained oscillation). The default tolerance,
//!   ±5 % per PWM cycle, is what the eye reads as "neither growing nor decaying" on the paper's
//!   plots: over the second half of a 1 s run (12 cycles) such an envelope changes by less
//!   than a factor 1.8, while the pneumatic transient (×0.5-0.75 per cycle on the reference
//!   fin at 500 m/s) and a clearly converging ripple change it by 50 times or more;
//! * **converging** — otherwise `b < 0`, or the last cycle's residual is below the response
//!   floor ([`ClassifierOptions::response_floor`], 1e-5 of the largest `|θ|`: ~1e-4 deg on the
//!   reference fin, where a fin held by O-ring friction still creeps by 2-4e-5 deg per cycle),
//!   or below the absolute floor ([`ClassifierOptions::absolute_floor`], 1e-9 in the signal's
//!   unit: a fin that never leaves zero, its `|θ|` all round-off, has no relative scale);
//! * **diverging** — otherwise `b > 0`.
//!
//! **A run stopped at a guard** (the pitch guard `[analysis] pitch_limit_deg`, or a piston
//! bottoming out) is classified from what it did before the stop, because reaching a guard is
//! not by itself flutter:
//!
//! * with three or more complete PWM cycles before the stop, the residual's envelope over the
//!   last (up to four) of them is read as above: growing is **diverging** (flutter stopped at the
//!   guard), sustained or modulated is **beating**; decaying, or below the response floor, means
//!   the oscillation about the mean was not growing: the steady hinge moment carried the fin to
//!   the guard, a **static limit** (pitch guard) or a **stroke limit** (a piston bottomed out);
//! * with fewer cycles (the guard reached within the pneumatic transient), the last sample's
//!   pitch is split into its quasi-static part `θ_qs = G(0) M` (the static gain of the
//!   aeroelastic state space times the hinge moment, [`GuardStop::quasi_static`]) and the
//!   dynamic rest `θ − θ_qs`: a quasi-static part at least as large as the rest is a limit, a
//!   larger dynamic part is diverging; without a static gain (a singular system: free rigid
//!   modes) the class is undetermined.
//!
//! Blind spot (documented, inherent to differencing): a structural frequency that is an exact
//! multiple of `f_p` cancels in `r`.

use serde::Serialize;

/// The outcome of a run: the response classes of the paper's criterion, and the two ways a run
/// can end at a guard without fluttering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Response {
    Converging,
    Beating,
    /// An oscillation growing at a structural frequency (stopped at a guard or not).
    Diverging,
    /// The steady hinge moment drove the fin past the pitch guard, the oscillation about the
    /// mean not growing: a limit of the actuator's authority at this speed, not flutter.
    StaticLimit,
    /// A piston bottomed out, the oscillation about the mean not growing.
    StrokeLimit,
    /// Fewer than three complete PWM cycles in the analysis window, or a guard reached within
    /// the transient of a system without a static gain.
    Undetermined,
}

impl Response {
    /// Beating or diverging: what a boundary search counts as flutter.
    pub fn is_flutter(self) -> bool {
        matches!(self, Self::Beating | Self::Diverging)
    }

    /// A static or stroke limit, or undetermined: neither stable nor flutter, so a boundary
    /// search steps over it.
    pub fn is_limit(self) -> bool {
        matches!(
            self,
            Self::StaticLimit | Self::StrokeLimit | Self::Undetermined
        )
    }

    /// The snake_case name, as in the JSON and CSV outputs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Converging => "converging",
            Self::Beating => "beating",
            Self::Diverging => "diverging",
            Self::StaticLimit => "static_limit",
            Self::StrokeLimit => "stroke_limit",
            Self::Undetermined => "undetermined",
        }
    }
}

/// Which guard stopped a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Guard {
    /// `|θ|` exceeded the pitch guard.
    Pitch,
    /// A piston bottomed out.
    Stroke,
}

/// A run that a guard stopped: which guard, and the quasi-static pitch `G(0) M` at the last
/// recorded sample (same unit as the classified signal), where the system has a static gain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardStop {
    pub guard: Guard,
    pub quasi_static: Option<f64>,
}

/// Classifier settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassifierOptions {
    /// Start of the analysis window, s; `None` = half the run.
    pub window_start_s: Option<f64>,
    /// `|ln ρ|` per cycle below which the envelope counts as sustained (beating).
    pub growth_tolerance: f64,
    /// Relative interior excess of the envelope over both window ends that counts as modulation.
    pub modulation: f64,
    /// Settling: `|r| ≤` this fraction of the last cycle's pitch peak-to-peak.
    pub settling_fraction: f64,
    /// A last-cycle envelope below this fraction of the largest `|x|` is no response at all
    /// (converging): a fin held by O-ring friction creeps by ~1e-5 deg, which is not flutter.
    pub response_floor: f64,
    /// A last-cycle envelope below this, in the signal's unit (the simulation classifies the
    /// pitch in degrees), is no response either: a fin that O-ring friction holds at zero
    /// from the start has `|θ| ~ 1e-17` deg of round-off, whose envelope is noise.
    pub absolute_floor: f64,
}

impl Default for ClassifierOptions {
    fn default() -> Self {
        Self {
            window_start_s: None,
            growth_tolerance: 0.05,
            modulation: 0.2,
            settling_fraction: 0.05,
            response_floor: 1e-5,
            absolute_floor: 1e-9,
        }
    }
}

/// What the classifier found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Classification {
    pub response: Response,
    /// `ρ = e^b`, the fitted envelope ratio per PWM cycle (1 = sustained); `None` with fewer
    /// than three cycles. When the window holds no response (converging by the response
    /// floor), the fit runs over the whole run's cycles that are still above the floor, so a
    /// residual that decayed to round-off early reports its decay, not the round-off's drift.
    pub envelope_growth_per_cycle: Option<f64>,
    /// Largest over smallest cycle envelope in the window.
    pub envelope_modulation: f64,
    /// Cycles in the fit, and the start of the first one.
    pub cycles_used: usize,
    pub window_start_s: f64,
    /// Last instant with `|r|` above the settling band; `None` unless converging and settled
    /// before the last cycle.
    pub settling_time_s: Option<f64>,
}

/// Linear interpolation of a sampled signal at time `t` (clamped to the ends).
pub fn sample_at(time_s: &[f64], x: &[f64], t: f64) -> f64 {
    interpolate(time_s, x, time_s.partition_point(|&ti| ti <= t), t)
}

/// [`sample_at`] given `i`, the number of samples at or before `t`.
#[inline]
fn interpolate(time_s: &[f64], x: &[f64], i: usize, t: f64) -> f64 {
    if i == 0 {
        return x[0];
    }
    if i == time_s.len() {
        return x[x.len() - 1];
    }
    let (t0, t1) = (time_s[i - 1], time_s[i]);
    x[i - 1] + (x[i] - x[i - 1]) * (t - t0) / (t1 - t0)
}

/// `r(t_k) = x(t_k) − x(t_k − T_p)` for `t_k ≥ T_p` (0 before). For increasing times the
/// interpolation index of `t_k − T_p` only moves forward, so it is advanced rather than
/// searched for (the same index as [`sample_at`]'s, so the same values).
pub fn periodic_residual(time_s: &[f64], x: &[f64], period_s: f64) -> Vec<f64> {
    let t0 = time_s.first().copied().unwrap_or(0.0);
    let sorted = time_s.is_sorted();
    let n = time_s.len().min(x.len());
    let mut r = Vec::with_capacity(n);
    let mut i = 0;
    for (&t, &xi) in time_s[..n].iter().zip(&x[..n]) {
        let tq = t - period_s;
        r.push(if tq < t0 - 1e-12 * period_s {
            0.0
        } else if sorted {
            while i < time_s.len() && time_s[i] <= tq {
                i += 1;
            }
            xi - interpolate(time_s, x, i, tq)
        } else {
            xi - sample_at(time_s, x, tq)
        });
    }
    r
}

/// Peak-to-peak of `x` over `[t_a, t_b]`.
pub fn peak_to_peak(time_s: &[f64], x: &[f64], t_a: f64, t_b: f64) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (&t, &v) in time_s.iter().zip(x) {
        if t >= t_a && t <= t_b {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if hi >= lo { hi - lo } else { 0.0 }
}

/// Classify a pitch history `x(t)` (any unit) driven at PWM period `period_s`. `stopped` says
/// which guard ended the run, if one did.
pub fn classify(
    time_s: &[f64],
    x: &[f64],
    period_s: f64,
    stopped: Option<GuardStop>,
    opts: &ClassifierOptions,
) -> Classification {
    let t_end = time_s.last().copied().unwrap_or(0.0);
    let start = opts.window_start_s.unwrap_or(0.5 * t_end).max(period_s);
    let r = periodic_residual(time_s, x, period_s);
    let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let floor = (1e-9 * scale).max(f64::MIN_POSITIVE);

    let env = cycle_envelopes(time_s, &r, start, period_s, floor);

    // Settling: last sample above the band (relative to the last cycle's saw tooth).
    let p2p = peak_to_peak(time_s, x, t_end - period_s, t_end);
    let band = opts.settling_fraction * p2p;
    let settling_time_s = time_s
        .iter()
        .zip(&r)
        .rev()
        .find(|&(_, v)| v.abs() > band)
        .map(|(&t, _)| t)
        .filter(|&t| t < t_end - period_s)
        .or(if t_end >= 2.0 * period_s && band > 0.0 {
            // Never above the band after the first period.
            r.iter().all(|v| v.abs() <= band).then_some(period_s)
        } else {
            None
        });

    let n = env.len();
    let modulation = if n > 0 {
        env.iter().cloned().fold(0.0, f64::max) / env.iter().cloned().fold(f64::INFINITY, f64::min)
    } else {
        1.0
    };
    let mut out = Classification {
        response: Response::Undetermined,
        envelope_growth_per_cycle: None,
        envelope_modulation: modulation,
        cycles_used: n,
        window_start_s: start,
        settling_time_s,
    };
    let no_response = floor
        .max(opts.response_floor * scale)
        .max(opts.absolute_floor);
    if let Some(stop) = stopped {
        return classify_stopped(time_s, x, &r, period_s, stop, floor, no_response, opts, out);
    }
    if n < 3 {
        return out;
    }
    let (b, ln) = log_slope(&env);
    out.envelope_growth_per_cycle = Some(b.exp());
    let ends_hi = ln[0].max(ln[n - 1]);
    let ends_lo = ln[0].min(ln[n - 1]);
    let interior = &ln[1..n - 1];
    let lm = (1.0 + opts.modulation).ln();
    let modulated = interior
        .iter()
        .any(|&l| l - ends_hi > lm || ends_lo - l > lm);
    out.response = if env[n - 1] <= no_response {
        // No response left in the window: its envelope is round-off, so the decay is read from
        // the whole run, over the cycles still above the floor.
        let run = cycle_envelopes(time_s, &r, period_s, period_s, floor);
        let above = run
            .iter()
            .rposition(|&e| e > no_response)
            .map_or(0, |i| i + 1);
        if above >= 3 {
            out.envelope_growth_per_cycle = Some(log_slope(&run[..above]).0.exp());
            out.window_start_s = period_s;
            out.cycles_used = above;
        }
        Response::Converging
    } else if b.abs() <= opts.growth_tolerance || (modulated && b > -opts.growth_tolerance) {
        // A modulated envelope (two close frequencies beating, or a slow airframe mode
        // riding on the saw tooth) is sustained unless its trend clearly decays.
        if drifting(time_s, &r, start) && b <= opts.growth_tolerance {
            // A residual of one sign is a mean still creeping (a slow actuator still filling),
            // not an oscillation: the transient outlasts the run.
            Response::Undetermined
        } else {
            Response::Beating
        }
    } else if b < 0.0 {
        Response::Converging
    } else {
        Response::Diverging
    };
    if out.response != Response::Converging {
        out.settling_time_s = None;
    }
    out
}

/// Whether the residual over `[start, end]` is a drift rather than an oscillation: its mean
/// more than half its largest magnitude (an oscillation's residual has a mean near zero).
fn drifting(time_s: &[f64], r: &[f64], start: f64) -> bool {
    let from = time_s.partition_point(|&t| t < start);
    let w = &r[from.min(r.len())..];
    if w.is_empty() {
        return false;
    }
    let mean = w.iter().sum::<f64>() / w.len() as f64;
    let peak = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    mean.abs() > 0.5 * peak
}

/// The class of a run a guard stopped (see the module doc).
#[allow(clippy::too_many_arguments)]
fn classify_stopped(
    time_s: &[f64],
    x: &[f64],
    r: &[f64],
    period_s: f64,
    stop: GuardStop,
    floor: f64,
    no_response: f64,
    opts: &ClassifierOptions,
    mut out: Classification,
) -> Classification {
    let limit = match stop.guard {
        Guard::Pitch => Response::StaticLimit,
        Guard::Stroke => Response::StrokeLimit,
    };
    out.settling_time_s = None;
    let run = cycle_envelopes(time_s, r, period_s, period_s, floor);
    let n = run.len();
    if n >= 3 {
        let last = &run[n - n.min(4)..];
        let b = log_slope(last).0;
        out.envelope_growth_per_cycle = Some(b.exp());
        out.cycles_used = last.len();
        out.window_start_s = period_s * (1 + n - last.len()) as f64;
        out.envelope_modulation = last.iter().cloned().fold(0.0, f64::max)
            / last.iter().cloned().fold(f64::INFINITY, f64::min);
        out.response = if last[last.len() - 1] <= no_response || b < -opts.growth_tolerance {
            limit
        } else if b > opts.growth_tolerance {
            Response::Diverging
        } else {
            Response::Beating
        };
        return out;
    }
    out.cycles_used = n;
    out.response = match (stop.quasi_static, x.last()) {
        (Some(q), Some(&last)) if q.is_finite() => {
            if q.abs() >= (last - q).abs() {
                limit
            } else {
                Response::Diverging
            }
        }
        _ => Response::Undetermined,
    };
    out
}

/// `max |r|` over each complete PWM cycle from `start` to the end of the run (at least `floor`).
fn cycle_envelopes(time_s: &[f64], r: &[f64], start: f64, period_s: f64, floor: f64) -> Vec<f64> {
    let t_end = time_s.last().copied().unwrap_or(0.0);
    let sorted = time_s.is_sorted();
    let mut env = Vec::new();
    let mut j = 0usize;
    loop {
        let (a, b) = (
            start + j as f64 * period_s,
            start + (j + 1) as f64 * period_s,
        );
        if b > t_end + 1e-9 * period_s {
            break;
        }
        let e = if sorted {
            // The samples with a ≤ t < b, found by bisection rather than a scan of the run.
            let (lo, hi) = (
                time_s.partition_point(|&t| t < a),
                time_s.partition_point(|&t| t < b),
            );
            r[lo..hi.max(lo)].iter().fold(0.0f64, |m, v| m.max(v.abs()))
        } else {
            time_s
                .iter()
                .zip(r)
                .filter(|&(&t, _)| t >= a && t < b)
                .fold(0.0f64, |m, (_, v)| m.max(v.abs()))
        };
        env.push(e.max(floor));
        j += 1;
    }
    env
}

/// Least-squares slope `b` of `ln e_j = a + b j` (needs two or more cycles) and the logarithms.
fn log_slope(env: &[f64]) -> (f64, Vec<f64>) {
    let n = env.len();
    let ln: Vec<f64> = env.iter().map(|e| e.ln()).collect();
    let mean_j = (n - 1) as f64 / 2.0;
    let mean_l = ln.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, l) in ln.iter().enumerate() {
        let d = i as f64 - mean_j;
        sxy += d * (l - mean_l);
        sxx += d * d;
    }
    (sxy / sxx, ln)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TP: f64 = 0.04;
    const DT: f64 = 1e-4;

    /// The paper's saw tooth: a PWM-periodic ramp up for DC·T and back, period T_p.
    fn saw(t: f64) -> f64 {
        let s = (t / TP).fract();
        if s < 0.4 {
            2.0 * s / 0.4
        } else {
            2.0 * (1.0 - s) / 0.6
        }
    }

    fn signal(f: impl Fn(f64) -> f64, t_end: f64) -> (Vec<f64>, Vec<f64>) {
        let n = (t_end / DT).round() as usize;
        let t: Vec<f64> = (0..=n).map(|k| k as f64 * DT).collect();
        let x = t.iter().map(|&t| f(t)).collect();
        (t, x)
    }

    #[test]
    fn decaying_ripple_on_a_saw_tooth_is_converging_with_the_exact_decay_per_cycle() {
        // Reference: x = saw(t) + 0.3 e^{−σt} sin(2π·137 t); the residual's envelope decays by
        // exactly e^{−σ T_p} per cycle.
        let sigma = 8.0;
        let (t, x) = signal(
            |t| saw(t) + 0.3 * (-sigma * t).exp() * (std::f64::consts::TAU * 137.0 * t).sin(),
            0.6,
        );
        let c = classify(&t, &x, TP, None, &ClassifierOptions::default());
        assert_eq!(c.response, Response::Converging);
        let expected = (-sigma * TP).exp();
        let g = c.envelope_growth_per_cycle.expect("enough cycles");
        assert!((g - expected).abs() < 0.01, "{g} vs {expected}");
        // Settled once 0.3·e^{−σt}·|1 − e^{σT}|·... drops below 5 % of the 2.0 saw tooth.
        let ts = c.settling_time_s.expect("settles");
        assert!(ts > 0.1 && ts < 0.5, "{ts}");
    }

    #[test]
    fn a_sustained_ripple_below_the_response_floor_is_no_response() {
        // Reference: the stuck fin of the friction runs (10 deg saw tooth, a 3e-5 deg creep
        // decaying ×0.953 per cycle, inside the ±5 % band): below 1e-5 of max|θ| it is no
        // response (converging); the same ripple 1000 times larger is a sustained oscillation.
        let w = std::f64::consts::TAU;
        let ripple = |a: f64| {
            move |t: f64| 10.0 + saw(t) + a * (0.953f64.ln() / TP * t).exp() * (w * 148.0 * t).sin()
        };
        let opts = ClassifierOptions::default();
        let (t, x) = signal(ripple(3e-5), 1.0);
        let c = classify(&t, &x, TP, None, &opts);
        assert_eq!(c.response, Response::Converging);
        let g = c.envelope_growth_per_cycle.expect("enough cycles");
        assert!((g - 0.953).abs() < 0.01, "{g}");
        let (t, x) = signal(ripple(3e-2), 1.0);
        assert_eq!(
            classify(&t, &x, TP, None, &opts).response,
            Response::Beating
        );
    }

    #[test]
    fn a_residual_that_reaches_round_off_early_reports_its_decay() {
        // Reference: x = saw(t) + 0.3 e^{−σt} sin(2π·139 t), σ = 30 1/s: the residual decays by
        // exactly e^{−σ T_p} = 0.301 per cycle and is below the response floor from ≈ 0.35 s, so
        // the window (0.5-1 s) holds no response; the decay comes from the cycles before.
        let sigma = 30.0;
        let (t, x) = signal(
            |t| saw(t) + 0.3 * (-sigma * t).exp() * (std::f64::consts::TAU * 139.0 * t).sin(),
            1.0,
        );
        let c = classify(&t, &x, TP, None, &ClassifierOptions::default());
        assert_eq!(c.response, Response::Converging);
        let g = c.envelope_growth_per_cycle.expect("cycles above the floor");
        let expected = (-sigma * TP).exp();
        assert!((g - expected).abs() < 0.02, "{g} vs {expected}");
        assert_eq!(c.window_start_s, TP);
        assert!((5..=9).contains(&c.cycles_used), "{}", c.cycles_used);
    }

    #[test]
    fn a_fin_that_never_leaves_zero_is_no_response() {
        // Reference: the friction run at DC 5 % (`simulate --dc 5 --friction`): the pneumatic
        // moment never exceeds the O-ring capacity and θ stays within ±5e-17 deg of zero. Its
        // relative floor is round-off too, so only the absolute floor sees no response; a
        // sustained 1e-6 deg ripple (above it) is still a response.
        let w = std::f64::consts::TAU;
        let noise = |a: f64| move |t: f64| a * (w * 148.3 * t).sin() * (w * 3.1 * t).cos();
        let opts = ClassifierOptions::default();
        let (t, x) = signal(noise(5e-17), 2.0);
        assert_eq!(
            classify(&t, &x, TP, None, &opts).response,
            Response::Converging
        );
        let (t, x) = signal(noise(1e-6), 2.0);
        assert_eq!(
            classify(&t, &x, TP, None, &opts).response,
            Response::Beating
        );
        let no_floor = ClassifierOptions {
            absolute_floor: 0.0,
            ..opts
        };
        let (t, x) = signal(noise(5e-17), 2.0);
        assert_ne!(
            classify(&t, &x, TP, None, &no_floor).response,
            Response::Converging,
            "without the absolute floor round-off is classified as a response"
        );
    }

    #[test]
    fn growing_ripple_is_diverging_with_the_exact_growth_per_cycle() {
        let sigma = 5.0;
        let (t, x) = signal(
            |t| saw(t) + 0.01 * (sigma * t).exp() * (std::f64::consts::TAU * 137.3 * t).sin(),
            0.6,
        );
        let c = classify(&t, &x, TP, None, &ClassifierOptions::default());
        assert_eq!(c.response, Response::Diverging);
        let g = c.envelope_growth_per_cycle.expect("enough cycles");
        assert!((g - (sigma * TP).exp()).abs() < 0.01, "{g}");
        assert_eq!(c.settling_time_s, None);
    }

    #[test]
    fn two_close_undamped_tones_are_beating() {
        // Two tones 3 Hz apart (period of the beat 1/3 s) with amplitudes 1 and 0.6: the envelope
        // swings between 0.4 and 1.6 — modulated, neither growing nor decaying.
        let w = std::f64::consts::TAU;
        let (t, x) = signal(
            |t| saw(t) + 0.05 * ((w * 140.0 * t).sin() + 0.6 * (w * 143.0 * t).sin()),
            0.8,
        );
        let c = classify(&t, &x, TP, None, &ClassifierOptions::default());
        assert_eq!(c.response, Response::Beating, "{c:?}");
        assert!(c.envelope_modulation > 2.0);
    }

    #[test]
    fn the_growth_tolerance_separates_sustained_from_decaying_ripples() {
        // Known answers: a ripple decaying by 3 % per cycle (inside ±5 %) is sustained
        // (beating); one decaying by 10 % per cycle is converging; growing by 10 %, diverging.
        let w = std::f64::consts::TAU;
        for (ratio, expected) in [
            (0.97, Response::Beating),
            (0.90, Response::Converging),
            (1.10, Response::Diverging),
        ] {
            let sigma = f64::ln(ratio) / TP;
            let (t, x) = signal(
                |t| saw(t) + 0.05 * (sigma * t).exp() * (w * 141.0 * t).sin(),
                1.0,
            );
            let c = classify(&t, &x, TP, None, &ClassifierOptions::default());
            assert_eq!(c.response, expected, "ratio {ratio}: {c:?}");
            let g = c.envelope_growth_per_cycle.expect("cycles");
            assert!((g - ratio).abs() < 0.01, "{g} vs {ratio}");
        }
    }

    #[test]
    fn a_sustained_ripple_is_found_under_a_decaying_pneumatic_transient() {
        // The session-2 reference fin near its boundary: the mean pressure still builds by
        // ×0.72 per cycle (a decaying copy of the saw tooth) while a 141 Hz ripple stays
        // constant. Over the
        // second half of a 1 s run the transient is 0.72^12 ≈ 2e-2 of its start and the ripple
        // dominates the residual: beating.
        let w = std::f64::consts::TAU;
        let sigma_gas = f64::ln(0.72) / TP;
        let (t, x) = signal(
            |t| saw(t) * (1.0 - (sigma_gas * t).exp()) + 0.02 * (w * 141.0 * t).sin(),
            1.0,
        );
        let c = classify(&t, &x, TP, None, &ClassifierOptions::default());
        assert_eq!(c.response, Response::Beating, "{c:?}");
    }

    #[test]
    fn a_pure_saw_tooth_is_converging_and_a_short_run_is_undetermined() {
        let (t, x) = signal(saw, 0.5);
        let c = classify(&t, &x, TP, None, &ClassifierOptions::default());
        assert_eq!(c.response, Response::Converging);
        assert_eq!(c.settling_time_s, Some(TP));
        let (t, x) = signal(saw, 0.1);
        let c = classify(&t, &x, TP, None, &ClassifierOptions::default());
        assert_eq!(c.response, Response::Undetermined);
    }

    #[test]
    fn a_mean_still_creeping_is_undetermined_not_beating() {
        // Reference: a slow actuator (100 times the reference cylinder) still filling at 2 s:
        // the mean pitch creeps as 0.5 (1 − e^{−t/20 s}) deg under the saw tooth. Its residual
        // is a near-constant drift (×0.998 per cycle, "sustained" by the envelope alone), not an
        // oscillation: undetermined. The same drift with a 140 Hz ripple 10 times larger is
        // beating.
        let w = std::f64::consts::TAU;
        let creep = |a: f64| {
            move |t: f64| 0.5 * (1.0 - (-t / 20.0).exp()) + 0.1 * saw(t) + a * (w * 140.0 * t).sin()
        };
        let opts = ClassifierOptions::default();
        let (t, x) = signal(creep(0.0), 2.0);
        assert_eq!(
            classify(&t, &x, TP, None, &opts).response,
            Response::Undetermined
        );
        let (t, x) = signal(creep(5e-3), 2.0);
        assert_eq!(
            classify(&t, &x, TP, None, &opts).response,
            Response::Beating
        );
    }

    /// `x` up to the first sample above `limit` (that sample excluded, as the simulation
    /// records it).
    fn until_above(t: Vec<f64>, x: Vec<f64>, limit: f64) -> (Vec<f64>, Vec<f64>) {
        let k = x.iter().position(|v| v.abs() > limit).unwrap_or(x.len());
        (t[..k].to_vec(), x[..k].to_vec())
    }

    #[test]
    fn a_mean_pushed_past_the_guard_is_a_static_limit_and_a_growing_ripple_is_diverging() {
        // Reference (known answers by construction): the reference fin at 380 m/s, DC 40 %: the
        // mean pitch builds as 18.4 (1 − e^{−t/0.06 s}) deg under a 3 deg saw tooth with a
        // decaying 140 Hz ripple; its saw-tooth peaks cross 20 deg after a few cycles. The
        // oscillation about the mean decays: a static limit, not flutter; through a bottomed
        // piston, a stroke limit. The same mean with a ripple growing ×1.3 per cycle is flutter.
        let w = std::f64::consts::TAU;
        let mean = |t: f64| 18.4 * (1.0 - (-t / 0.06).exp());
        let pushed =
            move |t: f64| mean(t) + 1.5 * saw(t) + 0.5 * (-20.0 * t).exp() * (w * 140.0 * t).sin();
        let (t, x) = signal(pushed, 2.0);
        let (t, x) = until_above(t, x, 20.0);
        assert!(t.last().unwrap() / TP > 4.0, "stops after several cycles");
        let opts = ClassifierOptions::default();
        for (guard, expected) in [
            (Guard::Pitch, Response::StaticLimit),
            (Guard::Stroke, Response::StrokeLimit),
        ] {
            let stop = GuardStop {
                guard,
                quasi_static: None,
            };
            let c = classify(&t, &x, TP, Some(stop), &opts);
            assert_eq!(c.response, expected, "{c:?}");
            assert!(c.envelope_growth_per_cycle.unwrap() < 1.0);
            assert_eq!(c.settling_time_s, None);
        }
        let sigma = f64::ln(1.3) / TP;
        let growing =
            move |t: f64| 12.0 + 1.5 * saw(t) + 0.05 * (sigma * t).exp() * (w * 140.0 * t).sin();
        let (t, x) = signal(growing, 2.0);
        let (t, x) = until_above(t, x, 20.0);
        let stop = GuardStop {
            guard: Guard::Pitch,
            quasi_static: None,
        };
        let c = classify(&t, &x, TP, Some(stop), &opts);
        assert_eq!(c.response, Response::Diverging, "{c:?}");
        let g = c.envelope_growth_per_cycle.unwrap();
        assert!((g - 1.3).abs() < 0.05, "{g}");
    }

    #[test]
    fn a_guard_reached_within_the_transient_is_split_by_its_quasi_static_part() {
        // Fewer than three cycles before the stop: the last sample's pitch against its
        // quasi-static part G(0)·M. 19.9 deg of which 19 quasi-static: a static limit; 19.9 deg
        // of which 6 quasi-static (a 14 deg oscillation about it): diverging; no static gain:
        // undetermined.
        let (t, x) = signal(|t| 19.9 * (t / 0.05).min(1.0), 0.05);
        let opts = ClassifierOptions::default();
        let at = |q: Option<f64>| {
            let stop = GuardStop {
                guard: Guard::Pitch,
                quasi_static: q,
            };
            classify(&t, &x, TP, Some(stop), &opts).response
        };
        assert_eq!(at(Some(19.0)), Response::StaticLimit);
        assert_eq!(at(Some(6.0)), Response::Diverging);
        assert_eq!(at(None), Response::Undetermined);
    }
}
