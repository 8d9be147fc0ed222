//! Bracketing from below and bisection of a growth-rate zero crossing `g(U) = 0` — shared by
//! the damping and Floquet criteria. Coarse steps from the start velocity until `g ≥ 0` (so a
//! lower boundary is never skipped), then bisection until the bracket is narrower than the
//! tolerance.
//!
//! A velocity where the fin cannot be analysed for flutter — the steady hinge moment drives it
//! past the pitch guard, or a piston bottoms out ([`Sample::Limit`]) — is neither stable nor
//! unstable: the coarse search steps over it (recording the highest such velocity below the
//! bracket) and continues, so a static limit at low speed is never taken for flutter. A search
//! whose first analysable velocity is already unstable has no stable end: it is flagged
//! ([`Crossing::at_sweep_start`]) and carries no flutter velocity, only where instability was
//! first seen ([`Crossing::unstable_from_m_s`]).

use crate::simulate::Response;

/// What the criterion found at one velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sample {
    /// The growth rate (`< 0` stable, `≥ 0` unstable; `+∞` for a run that diverged).
    Growth(f64),
    /// A static or stroke limit (or an undetermined run, the outcome given): no flutter
    /// statement possible at this velocity.
    Limit(Response),
}

/// The outcome of a search.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// Midpoint of the final bracket, m/s; `None` when `g < 0` up to the maximum, and when no
    /// stable velocity lies below the first unstable one ([`Self::at_sweep_start`]).
    pub velocity_m_s: Option<f64>,
    /// Final bracket `[stable, unstable]`, m/s.
    pub bracket_m_s: Option<(f64, f64)>,
    /// True when the first analysable velocity was already unstable.
    pub at_sweep_start: bool,
    /// The lowest velocity found unstable when there is no bracket (at the sweep start), m/s.
    pub unstable_from_m_s: Option<f64>,
    /// The highest velocity below the bracket (or, without one, below the first unstable
    /// velocity, or up to the maximum) at which the fin was at a static or stroke limit, m/s.
    pub limit_up_to_m_s: Option<f64>,
    /// The outcome of the run at [`Self::limit_up_to_m_s`].
    pub limit_outcome: Option<Response>,
    /// A bisection midpoint that was at a limit: the bracket `[stable, unstable]` then holds a
    /// limit, and the crossing is not resolved (no velocity).
    pub limit_in_bracket_m_s: Option<f64>,
}

/// Search `g(u) = 0` on `[start, max]` with coarse `step` and bisection to `tolerance`.
pub fn bracket_and_bisect<E>(
    start: f64,
    max: f64,
    step: f64,
    tolerance: f64,
    mut g: impl FnMut(f64) -> Result<Sample, E>,
) -> Result<Crossing, E> {
    let (mut lo, mut hi) = (None, None);
    let mut limit_up_to: Option<(f64, Response)> = None;
    // Velocities by index from the start (no accumulated round-off in `u`).
    let n_coarse = ((max - start) / step + 1e-9).floor().max(0.0) as usize;
    for j in 0..=n_coarse {
        let u = start + j as f64 * step;
        match g(u)? {
            Sample::Growth(v) if v < 0.0 => lo = Some(u),
            Sample::Growth(_) => {
                hi = Some(u);
                break;
            }
            Sample::Limit(r) => limit_up_to = Some((u, r)),
        }
    }
    let (Some(mut a), Some(mut b)) = (lo, hi) else {
        return Ok(Crossing {
            velocity_m_s: None,
            bracket_m_s: None,
            at_sweep_start: hi.is_some(),
            unstable_from_m_s: hi,
            limit_up_to_m_s: limit_up_to.map(|l| l.0),
            limit_outcome: limit_up_to.map(|l| l.1),
            limit_in_bracket_m_s: None,
        });
    };
    let mut limit_in_bracket = None;
    while b - a > tolerance {
        let m = 0.5 * (a + b);
        // A tolerance below the velocity's floating-point resolution: the bracket cannot narrow.
        if m <= a || m >= b {
            break;
        }
        match g(m)? {
            Sample::Growth(v) if v < 0.0 => a = m,
            Sample::Growth(_) => b = m,
            Sample::Limit(_) => {
                limit_in_bracket = Some(m);
                break;
            }
        }
    }
    Ok(Crossing {
        velocity_m_s: limit_in_bracket.is_none().then_some(0.5 * (a + b)),
        bracket_m_s: Some((a, b)),
        at_sweep_start: false,
        unstable_from_m_s: None,
        limit_up_to_m_s: limit_up_to.map(|l| l.0),
        limit_outcome: limit_up_to.map(|l| l.1),
        limit_in_bracket_m_s: limit_in_bracket,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn growth(f: impl Fn(f64) -> f64) -> impl FnMut(f64) -> Result<Sample, ()> {
        move |u| Ok(Sample::Growth(f(u)))
    }

    #[test]
    fn finds_the_lowest_crossing_to_the_tolerance() {
        // g = (u − 541.3)(u − 600) · (−1): negative below 541.3, positive until 600: the coarse
        // search must stop at the first sign change, not skip to a later one.
        let g = growth(|u| -(u - 541.3) * (u - 600.0));
        let c = bracket_and_bisect(500.0, 1000.0, 5.0, 0.05, g).unwrap();
        let (a, b) = c.bracket_m_s.unwrap();
        assert!(a < 541.3 && b >= 541.3 && b - a <= 0.05, "{c:?}");
        assert!(!c.at_sweep_start);
        let none = bracket_and_bisect(500.0, 520.0, 5.0, 0.05, growth(|_| -1.0)).unwrap();
        assert_eq!(none.velocity_m_s, None);
        assert!(!none.at_sweep_start);
    }

    #[test]
    fn a_tolerance_below_the_floating_point_resolution_ends() {
        let c = bracket_and_bisect(500.0, 1000.0, 5.0, 1e-300, growth(|u| u - 541.3)).unwrap();
        let (a, b) = c.bracket_m_s.unwrap();
        assert!(a < 541.3 && b >= 541.3 && b - a < 1e-12, "{c:?}");
    }

    #[test]
    fn an_unstable_start_is_flagged_without_a_flutter_velocity() {
        let first = bracket_and_bisect(500.0, 520.0, 5.0, 0.05, growth(|_| 1.0)).unwrap();
        assert!(first.at_sweep_start);
        assert_eq!(first.velocity_m_s, None);
        assert_eq!(first.unstable_from_m_s, Some(500.0));
    }

    #[test]
    fn a_static_limit_at_low_speed_is_stepped_over() {
        // Limits below 400 m/s (the fin pushed past the guard), stable up to 541.3, unstable
        // above: the same crossing as a search started at 400, with the limit reported.
        let g = |u: f64| {
            Ok::<_, ()>(if u < 400.0 {
                Sample::Limit(Response::StaticLimit)
            } else {
                Sample::Growth(u - 541.3)
            })
        };
        let c = bracket_and_bisect(380.0, 1000.0, 5.0, 0.05, g).unwrap();
        let plain = bracket_and_bisect(400.0, 1000.0, 5.0, 0.05, growth(|u| u - 541.3)).unwrap();
        assert_eq!(c.velocity_m_s, plain.velocity_m_s);
        assert_eq!(c.limit_up_to_m_s, Some(395.0));
        assert!(!c.at_sweep_start);
        // Unstable right above the limit: flagged, no velocity, the limit kept.
        let g = |u: f64| {
            Ok::<_, ()>(if u < 400.0 {
                Sample::Limit(Response::StaticLimit)
            } else {
                Sample::Growth(1.0)
            })
        };
        let c = bracket_and_bisect(380.0, 1000.0, 5.0, 0.05, g).unwrap();
        assert!(c.at_sweep_start && c.velocity_m_s.is_none());
        assert_eq!(
            (c.limit_up_to_m_s, c.unstable_from_m_s),
            (Some(395.0), Some(400.0))
        );
        // A limit inside the bracket leaves the crossing unresolved.
        let g = |u: f64| {
            Ok::<_, ()>(if (541.0..542.0).contains(&u) {
                Sample::Limit(Response::StaticLimit)
            } else {
                Sample::Growth(u - 541.3)
            })
        };
        let c = bracket_and_bisect(500.0, 1000.0, 5.0, 0.05, g).unwrap();
        assert_eq!(c.velocity_m_s, None);
        assert!(c.limit_in_bracket_m_s.is_some());
    }
}
