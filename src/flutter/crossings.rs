//! Crossings of the root-locus branches through `Re λ = 0`: flutter (a complex root) and static
//! divergence (a real root through zero), destabilizing (− to +) and restabilizing (+ to −).
//!
//! **Neutral band.** An undamped structure at `p = 0` has roots on the imaginary axis whose real
//! parts are rounding noise (~1e-15 |λ|), and a rigid mode has a double root at 0 that the
//! eigen-solver splits by ~√ε ρ. A root counts as unstable only when
//! `Re λ > ζ_n |λ| + f_n ρ_max` (defaults ζ_n = 1e-8, f_n = 1e-6, ρ_max the largest spectral
//! radius over the locus); a neutral start is therefore not a crossing. The crossing is the zero of
//! that margin, which differs from `Re λ = 0` by a relative `ζ_n`-sized amount.
//!
//! **Location.** For each locus interval in which some branch changes side, the set S of branches
//! on the starting side is followed by bisection (tracking each midpoint from the stable end by
//! the same MAC/proximity assignment), on `max_{b∈S} margin_b` (destabilizing) or
//! `min_{b∈S} margin_b` (restabilizing). Using the extremum over S keeps the bisection right when
//! the two roots of a coalescence exchange identities. Stop when the bracket is below
//! `parameter_rel_tol` relative; the final point is the linear interpolation of the margin across
//! the bracket and the frequency is `Im λ / 2π` at its unstable end. Two events of the same direction inside one (refined) interval report only the
//! lower one.

use faer::{Mat, c64};

use super::FlutterError;
use super::root_locus::{RootLocus, root_locus};
use super::tracking::{Tracker, abs};

/// Flutter (oscillatory), divergence (static, a real root through 0) or rigid-body
/// instability (a real root through 0 on a branch dominated by a rigid-body coordinate).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CrossingKind {
    Flutter,
    Divergence,
    RigidBody,
}

/// Into (destabilizing) or out of (restabilizing) the right half plane, with increasing p.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CrossingDirection {
    Destabilizing,
    Restabilizing,
}

/// One crossing of `Re λ = 0`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// The parameter (velocity or dynamic pressure, as swept) at the crossing.
    pub parameter: f64,
    /// `Im λ / 2π` at the crossing, Hz (0 for divergence).
    pub frequency_hz: f64,
    /// Branch index (= dominant modal coordinate at the first parameter).
    pub branch: usize,
    pub mode_name: String,
    pub kind: CrossingKind,
    pub direction: CrossingDirection,
}

/// Crossing-location tolerances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossingOptions {
    /// Bisection stops when the bracket is below this fraction of |p|.
    pub parameter_rel_tol: f64,
    /// Damping-ratio half-width ζ_n of the neutral band.
    pub neutral_damping_ratio: f64,
    /// Absolute half-width of the neutral band as a fraction f_n of the largest spectral radius.
    pub neutral_re_fraction: f64,
}

impl Default for CrossingOptions {
    fn default() -> Self {
        Self {
            parameter_rel_tol: 1e-6,
            neutral_damping_ratio: 1e-8,
            neutral_re_fraction: 1e-6,
        }
    }
}

/// Root locus over `params` and all its crossings (default options), lowest parameter first.
pub fn flutter_crossings<F>(
    params: &[f64],
    n_modes: usize,
    mode_names: &[String],
    system: F,
) -> Result<Vec<Crossing>, FlutterError>
where
    F: Fn(f64) -> Result<Mat<f64>, FlutterError>,
{
    let locus = root_locus(params, n_modes, mode_names, &system)?;
    find_crossings(&locus, &system, &CrossingOptions::default())
}

/// Locate every crossing of the branches of `locus` (built from the same `system`), lowest first.
pub fn find_crossings<F>(
    locus: &RootLocus,
    system: F,
    options: &CrossingOptions,
) -> Result<Vec<Crossing>, FlutterError>
where
    F: Fn(f64) -> Result<Mat<f64>, FlutterError>,
{
    let n = locus.n_modes();
    let band_abs = options.neutral_re_fraction * locus.spectral_radius_max;
    let margin = |z: c64| z.re - (options.neutral_damping_ratio * abs(z) + band_abs);
    let thresholds = locus.options.thresholds();
    let mut tracker = Tracker::new(n);
    let mut out = Vec::new();
    let mut in_set = vec![false; n];
    let mut lo_lambda = vec![c64::new(0.0, 0.0); n];
    let mut hi_lambda = lo_lambda.clone();
    let mut mid_lambda = lo_lambda.clone();
    let mut lo_shape = vec![c64::new(0.0, 0.0); n * n];
    let mut movement = vec![0.0; n];

    for k in 0..locus.parameters.len().saturating_sub(1) {
        for direction in [
            CrossingDirection::Destabilizing,
            CrossingDirection::Restabilizing,
        ] {
            let destab = direction == CrossingDirection::Destabilizing;
            let mut any_change = false;
            for (b, branch) in locus.branches.iter().enumerate() {
                let (m0, m1) = (
                    margin(branch.points[k].eigenvalue()),
                    margin(branch.points[k + 1].eigenvalue()),
                );
                in_set[b] = if destab { m0 <= 0.0 } else { m0 > 0.0 };
                any_change |= in_set[b] && (if destab { m1 > 0.0 } else { m1 <= 0.0 });
            }
            if !any_change {
                continue;
            }
            // "Past the event" on the extremal margin over the set S.
            let past = |lambda: &[c64]| {
                let mut ext = if destab {
                    f64::NEG_INFINITY
                } else {
                    f64::INFINITY
                };
                for b in (0..n).filter(|&b| in_set[b]) {
                    let m = margin(lambda[b]);
                    ext = if destab { ext.max(m) } else { ext.min(m) };
                }
                if destab { ext > 0.0 } else { ext <= 0.0 }
            };
            let (mut lo, mut hi) = (locus.parameters[k], locus.parameters[k + 1]);
            for b in 0..n {
                lo_lambda[b] = locus.branches[b].points[k].eigenvalue();
                hi_lambda[b] = locus.branches[b].points[k + 1].eigenvalue();
            }
            lo_shape.copy_from_slice(locus.shapes_at(k));
            let tol = options.parameter_rel_tol * lo.abs().max(hi.abs()) + 1e-15 * (hi - lo).abs();
            while hi - lo > tol {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                tracker.compute(system(mid)?.as_ref(), mid)?;
                for (m, (l, h)) in movement.iter_mut().zip(lo_lambda.iter().zip(&hi_lambda)) {
                    *m = 0.5 * abs(c64::new(h.re - l.re, h.im - l.im));
                }
                tracker.match_to(&lo_shape, &lo_lambda, &movement, thresholds);
                for (m, &j) in mid_lambda.iter_mut().zip(&tracker.assignment) {
                    *m = tracker.lambda[j];
                }
                if past(&mid_lambda) {
                    hi = mid;
                    hi_lambda.copy_from_slice(&mid_lambda);
                } else {
                    lo = mid;
                    lo_lambda.copy_from_slice(&mid_lambda);
                    for b in 0..n {
                        let j = tracker.assignment[b];
                        lo_shape[b * n..(b + 1) * n].copy_from_slice(tracker.shape_of(j));
                    }
                }
            }
            // The event branch: the extremal member of S at the far end.
            let mut event = None;
            for b in (0..n).filter(|&b| in_set[b]) {
                let m = margin(hi_lambda[b]);
                if event.is_none_or(|(_, e)| if destab { m > e } else { m < e }) {
                    event = Some((b, m));
                }
            }
            let Some((b, m_hi)) = event else { continue };
            let m_lo = margin(lo_lambda[b]);
            let t = if m_hi != m_lo {
                (-m_lo / (m_hi - m_lo)).clamp(0.0, 1.0)
            } else {
                0.5
            };
            let parameter = lo + t * (hi - lo);
            let unstable_side = if destab { hi_lambda[b] } else { lo_lambda[b] };
            let kind = if unstable_side.im == 0.0 {
                CrossingKind::Divergence
            } else {
                CrossingKind::Flutter
            };
            let frequency_hz = match kind {
                CrossingKind::Divergence | CrossingKind::RigidBody => 0.0,
                // The unstable end of the converged bracket: interpolating towards the stable
                // end would be wrong just past a coalescence, where Im λ has a square-root
                // branch point on the stable side.
                CrossingKind::Flutter => unstable_side.im / std::f64::consts::TAU,
            };
            out.push(Crossing {
                parameter,
                frequency_hz,
                branch: b,
                mode_name: locus.branches[b].mode_name.clone(),
                kind,
                direction,
            });
        }
    }
    out.sort_by(|a, b| a.parameter.total_cmp(&b.parameter));
    Ok(out)
}
