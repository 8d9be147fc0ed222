//! Floquet analysis of a one-period map `F: ℝ^m → ℝ^m`.
//!
//! For a system `x' = f(t, x)` with `f(t + T, ·) = f(t, ·)` (the PWM-driven fin, `T = 1/f_p`),
//! the period map `F(x₀) = x(t₀ + T; t₀, x₀)` turns a periodic orbit into a fixed point
//! `x* = F(x*)`. A perturbation of the orbit evolves over one period as `δ ↦ M δ` with the
//! monodromy matrix `M = ∂F/∂x(x*)`, whose eigenvalues are the Floquet multipliers `μ_i`
//! (Floquet 1883; Nayfeh & Balachandran 1995, ch. 3). The orbit is asymptotically stable when all
//! `|μ_i| < 1`. A multiplier leaves the unit circle in one of three ways (Nayfeh & Balachandran,
//! ch. 3): through `+1` (cyclic-fold, pitchfork or transcritical), through `−1` (period doubling:
//! a parametric, subharmonic resonance at `f_p/2`) or as a complex pair (secondary Hopf /
//! Neimark–Sacker: an oscillation at a frequency incommensurate with `f_p`, i.e. flutter on top
//! of the PWM cycle).
//!
//! * [`monodromy`] / [`monodromy_par`]: `M` by central differences,
//!   `M e_j = (F(x* + h_j e_j) − F(x* − h_j e_j)) / (2 h_j)` with `h_j = rel_step · scales[j]`
//!   (truncation error `O(h²)` times the third derivative; for a linear map it is exact up to
//!   round-off). The state components of the fin have very different magnitudes (modal
//!   coordinates ~1e-4, gas masses ~1e-6 kg), so the caller gives a typical magnitude per
//!   component; `rel_step ≈ 1e-5 … 1e-6` balances truncation against the map's own noise (for a
//!   map computed by a time integrator with adaptive steps or event location the noise floor can
//!   be much higher than machine precision: use a fixed-step integrator for `F`).
//! * [`multipliers`] / [`floquet_report`]: the eigenvalues of `M` (after a diagonal
//!   power-of-two balancing, Parlett & Reinsch 1969, which leaves them unchanged and makes the
//!   badly scaled `M` well conditioned), classified, with the Floquet exponent
//!   `σ = ln|μ| / T` (growth rate, 1/s), the frequency `|arg μ| / (2π T)` folded into
//!   `[0, f_p/2]` and an equivalent damping ratio `ζ = −σ / √(σ² + ω²)`, `ω = |arg μ| / T`
//!   (meaningful when the true frequency lies below `f_p/2`; `None` for a real positive
//!   multiplier, which has no oscillation).
//! * [`find_periodic_orbit`] / [`find_periodic_orbit_par`]: the fixed point `x*` by plain
//!   iteration, Newton shooting, or both ([`ShootingMethod`]);
//!   [`find_periodic_orbit_with_jacobian`] when the map comes with its exact Jacobian (the
//!   tangent equations integrated with the state), which then replaces the differences.
//!
//! The system is non-autonomous (the PWM clock), so there is no trivial multiplier at `+1`
//! along the flow, unlike the periodic orbit of an autonomous system.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};
use rayon::prelude::*;

/// The error a period map may return, boxed (anything convertible: a `thiserror` enum,
/// `anyhow::Error`, a `String`).
pub type MapError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Errors of the Floquet tools.
#[derive(Debug, thiserror::Error)]
pub enum FloquetError {
    #[error("state vector is empty")]
    EmptyState,
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },
    #[error("scales[{index}] must be positive and finite (got {value})")]
    InvalidScale { index: usize, value: f64 },
    #[error("relative finite-difference step must be positive and finite (got {0})")]
    InvalidStep(f64),
    #[error("period must be positive and finite (got {0} s)")]
    InvalidPeriod(f64),
    #[error("monodromy matrix must be square (got {rows} × {cols})")]
    NotSquare { rows: usize, cols: usize },
    #[error("monodromy matrix has a non-finite entry at ({row}, {col})")]
    NonFiniteMatrix { row: usize, col: usize },
    #[error("period map failed at {context}: {source}")]
    Map {
        context: String,
        #[source]
        source: MapError,
    },
    #[error("period map returned non-finite component {index} ({value}) at {context}")]
    MapNonFinite {
        context: String,
        index: usize,
        value: f64,
    },
    #[error("eigenvalues of the monodromy matrix did not converge")]
    Eigen,
    #[error("invalid shooting option: {0}")]
    InvalidOption(&'static str),
    #[error(
        "periodic orbit not found: best scaled residual {residual:e} > tolerance {tol:e} after \
         {iterations} iterations and {newton_steps} Newton steps ({reason})"
    )]
    NotConverged {
        iterations: usize,
        newton_steps: usize,
        residual: f64,
        tol: f64,
        reason: &'static str,
    },
}

// ---------------------------------------------------------------------------------------------
// Evaluation of the map (serial `FnMut` or shared `Fn + Sync`)
// ---------------------------------------------------------------------------------------------

/// Calls the map, checks the output length is untouched and every component finite.
fn call<F, E>(
    map: &mut F,
    x: &[f64],
    out: &mut [f64],
    context: &dyn Fn() -> String,
) -> Result<(), FloquetError>
where
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
    E: Into<MapError>,
{
    map(x, out).map_err(|e| FloquetError::Map {
        context: context(),
        source: e.into(),
    })?;
    if let Some((index, &value)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(FloquetError::MapNonFinite {
            context: context(),
            index,
            value,
        });
    }
    Ok(())
}

/// Column `j` of the central-difference Jacobian at `x` with step `h`.
fn fd_column<F, E>(map: &mut F, x: &[f64], j: usize, h: f64) -> Result<Vec<f64>, FloquetError>
where
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
    E: Into<MapError>,
{
    let m = x.len();
    let mut xs = x.to_vec();
    let (plus, minus) = (x[j] + h, x[j] - h);
    let mut fp = vec![0.0; m];
    let mut fm = vec![0.0; m];
    xs[j] = plus;
    call(map, &xs, &mut fp, &|| {
        format!("x + h e_{j} (finite-difference column {j})")
    })?;
    xs[j] = minus;
    call(map, &xs, &mut fm, &|| {
        format!("x − h e_{j} (finite-difference column {j})")
    })?;
    // The step actually taken (x ± h is rounded).
    let inv = 1.0 / (plus - minus);
    Ok(fp.iter().zip(&fm).map(|(a, b)| (a - b) * inv).collect())
}

fn columns_to_mat(cols: &[Vec<f64>]) -> Mat<f64> {
    let m = cols.len();
    Mat::from_fn(m, m, |i, j| cols[j][i])
}

/// What the shooting and the monodromy need from a period map.
trait Oracle {
    fn eval(
        &mut self,
        x: &[f64],
        out: &mut [f64],
        context: &dyn Fn() -> String,
    ) -> Result<(), FloquetError>;
    fn jacobian(&mut self, x: &[f64], h: &[f64]) -> Result<Mat<f64>, FloquetError>;
    /// Map evaluations one Jacobian counts as (`2m` central differences by default).
    fn jacobian_evaluations(&self, m: usize) -> usize {
        2 * m
    }
}

/// A map with its exact Jacobian (e.g. from the tangent equations integrated with the state).
struct Exact<'a, F, J>(&'a mut F, &'a mut J);

impl<F, J, E> Oracle for Exact<'_, F, J>
where
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
    J: FnMut(&[f64]) -> Result<Mat<f64>, E>,
    E: Into<MapError>,
{
    fn eval(
        &mut self,
        x: &[f64],
        out: &mut [f64],
        context: &dyn Fn() -> String,
    ) -> Result<(), FloquetError> {
        call(self.0, x, out, context)
    }

    fn jacobian(&mut self, x: &[f64], _h: &[f64]) -> Result<Mat<f64>, FloquetError> {
        let m = (self.1)(x).map_err(|e| FloquetError::Map {
            context: "the exact Jacobian".to_string(),
            source: e.into(),
        })?;
        if m.nrows() != x.len() || m.ncols() != x.len() {
            return Err(FloquetError::DimensionMismatch {
                what: "exact Jacobian",
                expected: x.len(),
                got: if m.nrows() != x.len() {
                    m.nrows()
                } else {
                    m.ncols()
                },
            });
        }
        check_matrix(m.as_ref())?;
        Ok(m)
    }

    fn jacobian_evaluations(&self, _m: usize) -> usize {
        1
    }
}

struct Serial<'a, F>(&'a mut F);

impl<F, E> Oracle for Serial<'_, F>
where
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
    E: Into<MapError>,
{
    fn eval(
        &mut self,
        x: &[f64],
        out: &mut [f64],
        context: &dyn Fn() -> String,
    ) -> Result<(), FloquetError> {
        call(self.0, x, out, context)
    }

    fn jacobian(&mut self, x: &[f64], h: &[f64]) -> Result<Mat<f64>, FloquetError> {
        let cols = (0..x.len())
            .map(|j| fd_column(self.0, x, j, h[j]))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(columns_to_mat(&cols))
    }
}

struct Parallel<'a, F>(&'a F);

impl<F, E> Oracle for Parallel<'_, F>
where
    F: Fn(&[f64], &mut [f64]) -> Result<(), E> + Sync,
    E: Into<MapError>,
{
    fn eval(
        &mut self,
        x: &[f64],
        out: &mut [f64],
        context: &dyn Fn() -> String,
    ) -> Result<(), FloquetError> {
        let mut f = self.0;
        call(&mut f, x, out, context)
    }

    fn jacobian(&mut self, x: &[f64], h: &[f64]) -> Result<Mat<f64>, FloquetError> {
        let map = self.0;
        let cols = (0..x.len())
            .into_par_iter()
            .map(|j| {
                let mut f = map;
                fd_column(&mut f, x, j, h[j])
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(columns_to_mat(&cols))
    }
}

/// Checks `x`, `scales` and `rel_step`; returns the steps `h_i = rel_step · scales[i]`.
fn steps(x: &[f64], scales: &[f64], rel_step: f64) -> Result<Vec<f64>, FloquetError> {
    if x.is_empty() {
        return Err(FloquetError::EmptyState);
    }
    if scales.len() != x.len() {
        return Err(FloquetError::DimensionMismatch {
            what: "scales",
            expected: x.len(),
            got: scales.len(),
        });
    }
    if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(FloquetError::NonFinite {
            what: "x",
            index,
            value,
        });
    }
    if let Some((index, &value)) = scales
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && **v > 0.0))
    {
        return Err(FloquetError::InvalidScale { index, value });
    }
    if !(rel_step.is_finite() && rel_step > 0.0) {
        return Err(FloquetError::InvalidStep(rel_step));
    }
    Ok(scales.iter().map(|s| rel_step * s).collect())
}

/// The monodromy matrix `M = ∂F/∂x` at `x_star` by central differences, one column per state
/// component with step `h_j = rel_step · scales[j]` (2m evaluations of the map).
///
/// `map(x, out)` writes `F(x)` into `out` (length m, zero-filled on entry). The point need not
/// be a fixed point (Newton shooting calls this at its iterates), but the Floquet multipliers
/// are the eigenvalues of `M` only at `x* = F(x*)`.
///
/// ```
/// use pneuflutter::stability::floquet::monodromy;
/// // F(x) = (2 x0 + x1, x0²): Jacobian at (1, 3) is [[2, 1], [2, 0]].
/// let f = |x: &[f64], y: &mut [f64]| -> Result<(), String> {
///     y[0] = 2.0 * x[0] + x[1];
///     y[1] = x[0] * x[0];
///     Ok(())
/// };
/// let m = monodromy(f, &[1.0, 3.0], &[1.0, 1.0], 1e-6).unwrap();
/// assert!((m[(1, 0)] - 2.0).abs() < 1e-8 && (m[(0, 1)] - 1.0).abs() < 1e-8);
/// ```
pub fn monodromy<F, E>(
    mut map: F,
    x_star: &[f64],
    scales: &[f64],
    rel_step: f64,
) -> Result<Mat<f64>, FloquetError>
where
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
    E: Into<MapError>,
{
    let h = steps(x_star, scales, rel_step)?;
    Serial(&mut map).jacobian(x_star, &h)
}

/// [`monodromy`] with the columns evaluated in parallel (rayon) for a map that can be shared
/// between threads (`Fn + Sync`, e.g. one that builds its own simulator per call). The result is
/// bit-for-bit the serial one.
pub fn monodromy_par<F, E>(
    map: F,
    x_star: &[f64],
    scales: &[f64],
    rel_step: f64,
) -> Result<Mat<f64>, FloquetError>
where
    F: Fn(&[f64], &mut [f64]) -> Result<(), E> + Sync,
    E: Into<MapError>,
{
    let h = steps(x_star, scales, rel_step)?;
    Parallel(&map).jacobian(x_star, &h)
}

// ---------------------------------------------------------------------------------------------
// Multipliers
// ---------------------------------------------------------------------------------------------

/// How a multiplier sits on (or would leave) the unit circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MultiplierKind {
    /// Real, `μ > 0`: no oscillation at the strobe; leaves through `+1`.
    RealPositive,
    /// Real, `μ < 0`: alternates sign every period (frequency `f_p/2`); leaves through `−1`
    /// (period doubling).
    RealNegative,
    /// One of a complex-conjugate pair; the pair leaves together (Neimark–Sacker).
    ComplexPair,
}

/// One Floquet multiplier `μ`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Multiplier {
    pub re: f64,
    pub im: f64,
    /// `|μ|`.
    pub modulus: f64,
    /// `|arg μ| / (2π T)`, Hz, in `[0, f_p/2]` (the true frequency modulo `f_p`, folded).
    pub frequency_hz: f64,
    pub kind: MultiplierKind,
    /// Floquet exponent `ln|μ| / T`, 1/s (the growth rate; `−∞` for `μ = 0`).
    pub exponent_per_s: f64,
    /// Equivalent damping ratio `−σ / √(σ² + ω²)` with `σ` the exponent and
    /// `ω = |arg μ| / T`; `None` for a real positive multiplier (and for `μ = 0`).
    pub damping_ratio: Option<f64>,
}

/// The way the dominant multiplier crosses (or would cross) the unit circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Departure {
    /// Through `+1`: cyclic fold / pitchfork (static divergence of the periodic orbit).
    PlusOne,
    /// Through `−1`: period doubling (parametric resonance at `f_p/2`).
    MinusOne,
    /// A complex pair: secondary Hopf (Neimark–Sacker), flutter riding on the PWM cycle.
    ComplexPair,
}

/// Summary of a monodromy matrix.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FloquetReport {
    /// The period `T`, s.
    pub period_s: f64,
    /// All multipliers, by modulus descending.
    pub multipliers: Vec<Multiplier>,
    /// The spectral radius `max |μ|`.
    pub largest_modulus: f64,
    /// Frequency of the dominant multiplier, Hz (folded into `[0, f_p/2]`).
    pub frequency_hz: f64,
    /// Floquet exponent of the dominant multiplier, 1/s.
    pub exponent_per_s: f64,
    /// Equivalent damping ratio of the dominant multiplier (see [`Multiplier::damping_ratio`]).
    pub damping_ratio: Option<f64>,
    /// How the dominant multiplier leaves (or would leave) the unit circle.
    pub departure: Departure,
    /// `largest_modulus < 1`: the periodic orbit is asymptotically stable.
    pub stable: bool,
}

/// Relative size of `Im μ` below which a multiplier is treated as real.
const REAL_TOL: f64 = 1e-12;

/// Diagonal similarity by powers of two that balances row and column 1-norms (Parlett &
/// Reinsch 1969, the scaling half of LAPACK `gebal`). Eigenvalues are unchanged exactly.
fn balance(a: &mut Mat<f64>) {
    let n = a.nrows();
    const RADIX: f64 = 2.0;
    for _sweep in 0..64 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / RADIX;
            while c < g {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            g = r * RADIX;
            while c > g {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + r) / f < 0.95 * s {
                converged = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
}

fn check_matrix(m: MatRef<'_, f64>) -> Result<(), FloquetError> {
    if m.nrows() != m.ncols() {
        return Err(FloquetError::NotSquare {
            rows: m.nrows(),
            cols: m.ncols(),
        });
    }
    if m.nrows() == 0 {
        return Err(FloquetError::EmptyState);
    }
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(FloquetError::NonFiniteMatrix { row: i, col: j });
            }
        }
    }
    Ok(())
}

fn multiplier(re: f64, im: f64, period_s: f64) -> Multiplier {
    let modulus = re.hypot(im);
    let kind = if im.abs() <= REAL_TOL * modulus {
        if re >= 0.0 {
            MultiplierKind::RealPositive
        } else {
            MultiplierKind::RealNegative
        }
    } else {
        MultiplierKind::ComplexPair
    };
    let arg = match kind {
        MultiplierKind::RealPositive => 0.0,
        MultiplierKind::RealNegative => std::f64::consts::PI,
        MultiplierKind::ComplexPair => im.atan2(re).abs(),
    };
    let sigma = modulus.ln() / period_s;
    let omega = arg / period_s;
    let damping_ratio = if kind == MultiplierKind::RealPositive || modulus == 0.0 {
        None
    } else {
        Some(-sigma / sigma.hypot(omega))
    };
    Multiplier {
        re,
        im: if kind == MultiplierKind::ComplexPair {
            im
        } else {
            0.0
        },
        modulus,
        frequency_hz: omega / std::f64::consts::TAU,
        kind,
        exponent_per_s: sigma,
        damping_ratio,
    }
}

/// The Floquet multipliers (eigenvalues of the monodromy matrix `m` over the period `period_s`),
/// by modulus descending (a complex pair adjacent, `Im μ > 0` first).
pub fn multipliers(m: MatRef<'_, f64>, period_s: f64) -> Result<Vec<Multiplier>, FloquetError> {
    check_matrix(m)?;
    if !(period_s.is_finite() && period_s > 0.0) {
        return Err(FloquetError::InvalidPeriod(period_s));
    }
    let mut a = m.to_owned();
    balance(&mut a);
    let ev = a.eigenvalues().map_err(|_| FloquetError::Eigen)?;
    let mut out: Vec<Multiplier> = ev
        .iter()
        .map(|z| multiplier(z.re, z.im, period_s))
        .collect();
    out.sort_by(|a, b| b.modulus.total_cmp(&a.modulus).then(b.im.total_cmp(&a.im)));
    Ok(out)
}

/// [`multipliers`] plus the dominant one's modulus, frequency, exponent and departure.
pub fn floquet_report(m: MatRef<'_, f64>, period_s: f64) -> Result<FloquetReport, FloquetError> {
    let multipliers = multipliers(m, period_s)?;
    let top = multipliers[0];
    let departure = match top.kind {
        MultiplierKind::RealPositive => Departure::PlusOne,
        MultiplierKind::RealNegative => Departure::MinusOne,
        MultiplierKind::ComplexPair => Departure::ComplexPair,
    };
    Ok(FloquetReport {
        period_s,
        largest_modulus: top.modulus,
        frequency_hz: top.frequency_hz,
        exponent_per_s: top.exponent_per_s,
        damping_ratio: top.damping_ratio,
        departure,
        stable: top.modulus < 1.0,
        multipliers,
    })
}

// ---------------------------------------------------------------------------------------------
// Periodic orbit (fixed point of the period map)
// ---------------------------------------------------------------------------------------------

/// How [`find_periodic_orbit`] looks for `x* = F(x*)`.
///
/// * `Iteration`: `x_{k+1} = F(x_k)` (what a long simulation does). One map evaluation per
///   step, but it converges only to a stable orbit and only linearly, the error shrinking by
///   `max|μ|` per period: ~`ln(tol)/ln(max|μ|)` periods, hopeless near a flutter boundary where
///   `max|μ| → 1`. Use it alone for a strongly damped orbit with a large state.
/// * `Newton`: shooting, Newton on `G(x) = F(x) − x` with the finite-difference Jacobian
///   `M − I` and a backtracking line search (Nayfeh & Balachandran 1995, ch. 6). `2m + 1`
///   evaluations per step, quadratic convergence, and it converges to weakly stable and to
///   **unstable** orbits alike (needed on and beyond the boundary). It fails when a multiplier
///   sits at `+1` (`M − I` singular) or from a poor start.
/// * `Auto` (the default, recommended): a few iterations to let the start settle, then Newton,
///   and on Newton failure plain iteration from the best point found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ShootingMethod {
    Iteration,
    Newton,
    Auto,
}

/// Options of [`find_periodic_orbit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShootingOptions {
    pub method: ShootingMethod,
    /// Convergence when `max_i |F(x)_i − x_i| / scales[i] < tol`.
    pub tol: f64,
    /// Largest number of plain iterations (in `Auto`: after a failed Newton).
    pub max_iterations: usize,
    /// Largest number of Newton steps.
    pub max_newton_steps: usize,
    /// Plain iterations before Newton in `Auto`.
    pub warmup_iterations: usize,
    /// Relative finite-difference step of the Newton Jacobian (see [`monodromy`]).
    pub rel_step: f64,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        Self {
            method: ShootingMethod::Auto,
            tol: 1e-9,
            max_iterations: 1000,
            max_newton_steps: 30,
            warmup_iterations: 3,
            rel_step: 1e-6,
        }
    }
}

/// A converged periodic orbit.
#[derive(Debug, Clone)]
pub struct PeriodicOrbit {
    /// The fixed point `x*` (state at the start of a period).
    pub x: Vec<f64>,
    /// `max_i |F(x)_i − x_i| / scales[i]` at `x`.
    pub residual: f64,
    /// The method that converged (`Iteration` or `Newton`).
    pub converged_by: ShootingMethod,
    /// Plain iterations taken.
    pub iterations: usize,
    /// Newton steps taken.
    pub newton_steps: usize,
    /// Map evaluations in total.
    pub map_evaluations: usize,
    /// The last Newton Jacobian `∂F/∂x`, taken at the last Newton iterate (one step before `x`,
    /// so accurate to about the last step size); recompute with [`monodromy`] at `x` for the
    /// multipliers. `None` when Newton was not used.
    pub last_jacobian: Option<Mat<f64>>,
}

fn scaled_residual(fx: &[f64], x: &[f64], scales: &[f64]) -> f64 {
    fx.iter()
        .zip(x)
        .zip(scales)
        .map(|((f, x), s)| (f - x).abs() / s)
        .fold(0.0, f64::max)
}

struct Shooter<'o> {
    oracle: &'o mut dyn Oracle,
    scales: Vec<f64>,
    h: Vec<f64>,
    opts: ShootingOptions,
    evaluations: usize,
    iterations: usize,
    newton_steps: usize,
    jacobian: Option<Mat<f64>>,
    /// Best point so far, its image and residual.
    best: (Vec<f64>, Vec<f64>, f64),
}

enum Outcome {
    Converged,
    Failed(&'static str),
}

impl Shooter<'_> {
    fn eval(&mut self, x: &[f64], what: &'static str) -> Result<(Vec<f64>, f64), FloquetError> {
        let mut fx = vec![0.0; x.len()];
        let k = self.evaluations;
        self.oracle
            .eval(x, &mut fx, &|| format!("{what} (evaluation {k})"))?;
        self.evaluations += 1;
        let r = scaled_residual(&fx, x, &self.scales);
        if r < self.best.2 {
            self.best = (x.to_vec(), fx.clone(), r);
        }
        Ok((fx, r))
    }

    /// Plain iteration from the best point, at most `n` steps.
    fn iterate(&mut self, n: usize) -> Result<Outcome, FloquetError> {
        let (_, mut fx, mut r) = self.best.clone();
        for _ in 0..n {
            if r < self.opts.tol {
                return Ok(Outcome::Converged);
            }
            let x = fx;
            self.iterations += 1;
            (fx, r) = self.eval(&x, "fixed-point iterate")?;
        }
        Ok(if r < self.opts.tol {
            Outcome::Converged
        } else {
            Outcome::Failed("iteration limit")
        })
    }

    /// Damped Newton from the best point.
    fn newton(&mut self) -> Result<Outcome, FloquetError> {
        let m = self.scales.len();
        let (mut x, mut fx, mut r) = self.best.clone();
        for _ in 0..self.opts.max_newton_steps {
            if r < self.opts.tol {
                return Ok(Outcome::Converged);
            }
            let jac = self.oracle.jacobian(&x, &self.h)?;
            self.evaluations += self.oracle.jacobian_evaluations(m);
            // (M − I) dx = −(F(x) − x)
            let a = Mat::from_fn(m, m, |i, j| jac[(i, j)] - if i == j { 1.0 } else { 0.0 });
            let rhs = Mat::from_fn(m, 1, |i, _| x[i] - fx[i]);
            let dx = a.full_piv_lu().solve(&rhs);
            self.jacobian = Some(jac);
            if (0..m).any(|i| !dx[(i, 0)].is_finite()) {
                return Ok(Outcome::Failed(
                    "singular Newton matrix M − I (a multiplier at +1?)",
                ));
            }
            self.newton_steps += 1;
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..12 {
                let xt: Vec<f64> = (0..m).map(|i| x[i] + alpha * dx[(i, 0)]).collect();
                // A trial point where the map fails (e.g. a simulation that blows up) is rejected
                // like one that does not decrease the residual.
                if let Ok((ft, rt)) = self.eval(&xt, "Newton trial point")
                    && rt < (1.0 - 1e-4 * alpha) * r
                {
                    (x, fx, r) = (xt, ft, rt);
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                return Ok(Outcome::Failed("Newton line search stalled"));
            }
        }
        Ok(if r < self.opts.tol {
            Outcome::Converged
        } else {
            Outcome::Failed("Newton step limit")
        })
    }

    fn run(mut self, x0: &[f64]) -> Result<PeriodicOrbit, FloquetError> {
        self.eval(x0, "initial point")?;
        let opts = self.opts;
        let (outcome, by) = match opts.method {
            ShootingMethod::Iteration => (
                self.iterate(opts.max_iterations)?,
                ShootingMethod::Iteration,
            ),
            ShootingMethod::Newton => (self.newton()?, ShootingMethod::Newton),
            ShootingMethod::Auto => match self.iterate(opts.warmup_iterations)? {
                Outcome::Converged => (Outcome::Converged, ShootingMethod::Iteration),
                Outcome::Failed(_) => match self.newton()? {
                    Outcome::Converged => (Outcome::Converged, ShootingMethod::Newton),
                    Outcome::Failed(_) => (
                        self.iterate(opts.max_iterations)?,
                        ShootingMethod::Iteration,
                    ),
                },
            },
        };
        let (x, _, residual) = self.best;
        match outcome {
            Outcome::Converged => Ok(PeriodicOrbit {
                x,
                residual,
                converged_by: if self.newton_steps == 0 {
                    ShootingMethod::Iteration
                } else {
                    by
                },
                iterations: self.iterations,
                newton_steps: self.newton_steps,
                map_evaluations: self.evaluations,
                last_jacobian: self.jacobian,
            }),
            Outcome::Failed(reason) => Err(FloquetError::NotConverged {
                iterations: self.iterations,
                newton_steps: self.newton_steps,
                residual,
                tol: opts.tol,
                reason,
            }),
        }
    }
}

fn shoot(
    oracle: &mut dyn Oracle,
    x0: &[f64],
    scales: &[f64],
    opts: &ShootingOptions,
) -> Result<PeriodicOrbit, FloquetError> {
    let h = steps(x0, scales, opts.rel_step)?;
    if !(opts.tol.is_finite() && opts.tol > 0.0) {
        return Err(FloquetError::InvalidOption(
            "tol must be positive and finite",
        ));
    }
    Shooter {
        oracle,
        scales: scales.to_vec(),
        h,
        opts: *opts,
        evaluations: 0,
        iterations: 0,
        newton_steps: 0,
        jacobian: None,
        best: (x0.to_vec(), x0.to_vec(), f64::INFINITY),
    }
    .run(x0)
}

/// The fixed point `x* = F(x*)` of the period map (the periodic orbit), from `x0`.
///
/// `scales` are typical magnitudes of the state components: they set the convergence norm
/// `max_i |F(x)_i − x_i| / scales[i] < opts.tol` and the finite-difference steps. See
/// [`ShootingMethod`] for which method to use (the default `Auto` is right unless one map
/// evaluation is very expensive and the orbit strongly stable).
pub fn find_periodic_orbit<F, E>(
    mut map: F,
    x0: &[f64],
    scales: &[f64],
    opts: &ShootingOptions,
) -> Result<PeriodicOrbit, FloquetError>
where
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
    E: Into<MapError>,
{
    shoot(&mut Serial(&mut map), x0, scales, opts)
}

/// [`find_periodic_orbit`] with the Newton Jacobian given exactly: `jacobian(x)` returns
/// `∂F/∂x` at `x` (counted as one map evaluation in [`PeriodicOrbit::map_evaluations`]), e.g.
/// from the tangent equations integrated along one period; no finite-difference step is taken
/// (`opts.rel_step` is unused, the scales still set the convergence norm).
pub fn find_periodic_orbit_with_jacobian<F, J, E>(
    mut map: F,
    mut jacobian: J,
    x0: &[f64],
    scales: &[f64],
    opts: &ShootingOptions,
) -> Result<PeriodicOrbit, FloquetError>
where
    F: FnMut(&[f64], &mut [f64]) -> Result<(), E>,
    J: FnMut(&[f64]) -> Result<Mat<f64>, E>,
    E: Into<MapError>,
{
    shoot(&mut Exact(&mut map, &mut jacobian), x0, scales, opts)
}

/// [`find_periodic_orbit`] with the Newton Jacobian columns evaluated in parallel (rayon).
pub fn find_periodic_orbit_par<F, E>(
    map: F,
    x0: &[f64],
    scales: &[f64],
    opts: &ShootingOptions,
) -> Result<PeriodicOrbit, FloquetError>
where
    F: Fn(&[f64], &mut [f64]) -> Result<(), E> + Sync,
    E: Into<MapError>,
{
    shoot(&mut Parallel(&map), x0, scales, opts)
}

#[cfg(test)]
mod tests;
