//! Exact zero-order-hold stepping of the structure (paper Eq 10) with the hinge moment as the
//! held input, for the full step `Δt` and for the shorter sub-steps a valve switch cuts.
//!
//! `Φ(τ) = e^{Aτ}` and `Γ(τ) = ∫₀^τ e^{As} ds b` come from the augmented exponential of
//! [`crate::linalg::zoh`] (no `A⁻¹`, so the free fin pitch is fine). `Φ(Δt)` is computed once
//! per velocity; a sub-step of length `τ ≠ Δt` looks its pair up in a small cache and computes it
//! on a miss. With a constant DC and a PWM period that is a multiple of `Δt` a switch falls at
//! the same offset in every cycle, so the cache holds two or three entries for a whole run; a
//! ramped schedule moves the offsets, and the cache then evicts its oldest entry beyond
//! [`CACHE_CAPACITY`]. The only allocations are the cache misses.
//!
//! Each transition is kept as plain column-major arrays (the products are short loops the
//! compiler unrolls) with the output rows appended to `Φ` — `[Φ; c_pitch Φ; c_rate Φ]`, so one
//! product gives the free response and its pitch and rate — and the output sensitivities
//! `c_pitch·Γ`, `c_rate·Γ` precomputed: the predictor–corrector needs the end-of-step pitch and
//! rate for several trial moments, which are then scalar updates of the free response's.
//!
//! **Any size.** For the even sizes up to [`UNROLLED_STATES`] states the product is unrolled
//! for the size (the accumulators in registers; a multiply and an add per entry, summed over the
//! columns in order). Otherwise `[Φ; c Φ]` is a padded, aligned [`ColumnMajor`] and the product
//! is [`ColumnMajor::mul_vec`]: fused multiply-adds in AVX-512 or AVX2 kernels chosen at run
//! time, blocks of 64 or 32 rows in registers across all the columns, and a portable kernel
//! elsewhere (`linalg::matvec`; at 80 states ≈ 0.05 ns per multiply-add where the compiler's
//! unfused blocks took ≈ 0.09, docs/performance.md). The fused sums round once per entry, so
//! beyond the unrolled sizes the results differ from the plain loop's at round-off (and, on a
//! CPU without FMA, from the fused kernels'); they never depend on the thread count.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};

use crate::linalg::LinalgError;
use crate::linalg::matvec::ColumnMajor;
use crate::linalg::zoh::{Discrete, discretize, discretize_first_order};
use crate::system::state_space::StateSpace;

/// Sub-step pairs kept for reuse.
pub const CACHE_CAPACITY: usize = 32;

/// The largest state size with an unrolled product.
pub const UNROLLED_STATES: usize = 20;

/// Two sub-step lengths closer than this fraction of `Δt` share one `Φ, Γ` (the step error is
/// then ~1e-9 of one step's change).
pub const SAME_LENGTH_TOLERANCE: f64 = 1e-9;

/// The discrete structural system at one velocity.
#[derive(Debug, Clone)]
pub struct StructuralStepper {
    a: Mat<f64>,
    b: Mat<f64>,
    /// Output rows: relative fin-root pitch (rad) and its rate (rad/s).
    pitch_row: Vec<f64>,
    rate_row: Vec<f64>,
    full: Transition,
    cache: Vec<Transition>,
    misses: usize,
    /// Whether the transitions carry the first-order hold's `Γ₀, Γ₁` (see [`Self::first_order`]).
    first_order: bool,
}

/// One `Φ(τ), Γ(τ)` pair in flat storage, with its output sensitivities.
#[derive(Debug, Clone)]
struct Transition {
    dt_s: f64,
    /// `[Φ; c_pitch Φ; c_rate Φ]`, (n + 2) × n: packed for a size with an unrolled product,
    /// padded for [`ColumnMajor::mul_vec`] otherwise.
    phi: ColumnMajor,
    /// `Γ` (the hinge-moment column).
    gamma: Vec<f64>,
    /// `c_pitch·Γ` and `c_rate·Γ`.
    pitch_per_moment: f64,
    rate_per_moment: f64,
    /// The first-order hold's `[Γ₀, Γ₁]` (the weights of the start and end moments; empty for
    /// the zero-order hold) and their pitch and rate sensitivities `c·Γ₀, c·Γ₁`.
    gamma01: [Vec<f64>; 2],
    pitch_per_moment01: [f64; 2],
    rate_per_moment01: [f64; 2],
}

impl Transition {
    fn new(d: &Discrete, pitch_row: &[f64], rate_row: &[f64]) -> Self {
        let n = d.phi.nrows();
        let dot = |row: &[f64], col: &[f64]| row.iter().zip(col).map(|(c, g)| c * g).sum();
        let cols: Vec<Vec<f64>> = (0..n)
            .map(|j| {
                let col: Vec<f64> = (0..n).map(|i| d.phi[(i, j)]).collect();
                let outputs = [dot(pitch_row, &col), dot(rate_row, &col)];
                col.into_iter().chain(outputs).collect()
            })
            .collect();
        let entry = |i: usize, j: usize| cols[j][i];
        let phi = if unrolled(n) {
            ColumnMajor::dense(n + 2, n, entry)
        } else {
            ColumnMajor::padded(n + 2, n, entry)
        };
        let gamma: Vec<f64> = (0..n).map(|i| d.gamma[(i, 0)]).collect();
        Self {
            dt_s: d.dt_s,
            pitch_per_moment: dot(pitch_row, &gamma),
            rate_per_moment: dot(rate_row, &gamma),
            phi,
            gamma,
            gamma01: [Vec::new(), Vec::new()],
            pitch_per_moment01: [0.0; 2],
            rate_per_moment01: [0.0; 2],
        }
    }

    /// The first-order hold's transition: `Φ, Γ` and `Γ₀ = Γ − Γ₁`, `Γ₁` from one augmented
    /// exponential ([`discretize_first_order`]).
    fn first_order(
        a: &Mat<f64>,
        b: &Mat<f64>,
        dt_s: f64,
        pitch_row: &[f64],
        rate_row: &[f64],
    ) -> Result<Self, LinalgError> {
        let f = discretize_first_order(a.as_ref(), b.as_ref(), dt_s)?;
        let zoh = Discrete {
            phi: f.phi,
            gamma: f.gamma,
            dt_s,
        };
        let mut tr = Self::new(&zoh, pitch_row, rate_row);
        let n = zoh.phi.nrows();
        let g1: Vec<f64> = (0..n).map(|i| f.gamma1[(i, 0)]).collect();
        let g0: Vec<f64> = (0..n).map(|i| zoh.gamma[(i, 0)] - g1[i]).collect();
        let dot = |row: &[f64], col: &[f64]| row.iter().zip(col).map(|(c, g)| c * g).sum();
        tr.pitch_per_moment01 = [dot(pitch_row, &g0), dot(pitch_row, &g1)];
        tr.rate_per_moment01 = [dot(rate_row, &g0), dot(rate_row, &g1)];
        tr.gamma01 = [g0, g1];
        Ok(tr)
    }
}

/// Whether `n` states have an unrolled product (the even sizes up to [`UNROLLED_STATES`]).
fn unrolled(n: usize) -> bool {
    (2..=UNROLLED_STATES).contains(&n) && n.is_multiple_of(2)
}

/// Which transition a step uses: the full `Δt` or a cached sub-step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepLength {
    Full,
    Cached(usize),
}

impl StructuralStepper {
    /// Discretize `ss` at the step `dt_s` (zero-order hold).
    pub fn new(ss: &StateSpace, dt_s: f64) -> Result<Self, LinalgError> {
        Self::with_hold(ss, dt_s, false)
    }

    /// Discretize `ss` at the step `dt_s`; with `first_order` every transition also carries
    /// the first-order hold's `Γ₀, Γ₁` (its `Φ, Γ` then come from the larger augmented
    /// exponential: equal to the zero-order hold's to round-off, not bit for bit).
    pub fn with_hold(ss: &StateSpace, dt_s: f64, first_order: bool) -> Result<Self, LinalgError> {
        let n = ss.a.nrows();
        let pitch_row: Vec<f64> = (0..n).map(|j| ss.c[(0, j)]).collect();
        let rate_row: Vec<f64> = (0..n).map(|j| ss.c[(1, j)]).collect();
        let full = if first_order {
            Transition::first_order(&ss.a, &ss.b, dt_s, &pitch_row, &rate_row)?
        } else {
            Transition::new(&discretize(&ss.a, &ss.b, dt_s)?, &pitch_row, &rate_row)
        };
        Ok(Self {
            a: ss.a.clone(),
            b: ss.b.clone(),
            pitch_row,
            rate_row,
            full,
            cache: Vec::with_capacity(CACHE_CAPACITY),
            misses: 0,
            first_order,
        })
    }

    /// Whether the transitions carry the first-order hold (the moment linear over a step
    /// between its start and end values): [`Self::add_inputs`] and the `…01` sensitivities.
    pub fn first_order(&self) -> bool {
        self.first_order
    }

    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    pub fn dt_s(&self) -> f64 {
        self.full.dt_s
    }

    /// Sub-step discretizations computed so far (cache misses).
    pub fn cache_misses(&self) -> usize {
        self.misses
    }

    /// The transition for a step of length `tau_s` (computed and cached on a miss).
    #[inline(always)]
    pub fn length(&mut self, tau_s: f64) -> Result<StepLength, LinalgError> {
        let tol = SAME_LENGTH_TOLERANCE * self.full.dt_s;
        if (tau_s - self.full.dt_s).abs() <= tol {
            return Ok(StepLength::Full);
        }
        self.sub_step_length(tau_s, tol)
    }

    /// [`Self::length`] of a sub-step: the cache, or a new discretization.
    #[inline(never)]
    fn sub_step_length(&mut self, tau_s: f64, tol: f64) -> Result<StepLength, LinalgError> {
        if let Some(i) = self
            .cache
            .iter()
            .position(|d| (d.dt_s - tau_s).abs() <= tol)
        {
            return Ok(StepLength::Cached(i));
        }
        let d = if self.first_order {
            Transition::first_order(&self.a, &self.b, tau_s, &self.pitch_row, &self.rate_row)?
        } else {
            Transition::new(
                &discretize(&self.a, &self.b, tau_s)?,
                &self.pitch_row,
                &self.rate_row,
            )
        };
        self.misses += 1;
        if self.cache.len() == CACHE_CAPACITY {
            self.cache.remove(0);
        }
        self.cache.push(d);
        Ok(StepLength::Cached(self.cache.len() - 1))
    }

    #[inline]
    fn transition(&self, l: StepLength) -> &Transition {
        match l {
            StepLength::Full => &self.full,
            StepLength::Cached(i) => &self.cache[i],
        }
    }

    /// `Φ x` into `out` (the free response over the step).
    pub fn free(&self, l: StepLength, x: &[f64], out: &mut [f64]) {
        self.free_with_outputs(l, x, out);
    }

    /// `Φ x` into `out`, and its pitch and rate (`c_pitch Φ x`, `c_rate Φ x`, equal to
    /// [`Self::pitch_of`] and [`Self::rate_of`] of `out` up to round-off).
    #[inline(always)]
    pub fn free_with_outputs(&self, l: StepLength, x: &[f64], out: &mut [f64]) -> (f64, f64) {
        let phi = &self.transition(l).phi;
        // Fixed sizes unroll into registers; the others go to the padded kernels (module doc).
        macro_rules! sized {
            ($($n:literal)*) => {
                match out.len() {
                    $($n if x.len() == $n => mat_vec::<$n, { $n + 2 }>(phi.as_slice(), x, out),)*
                    _ => mat_vec_padded(phi, x, out),
                }
            };
        }
        sized!(2 4 6 8 10 12 14 16 18 20)
    }

    /// `[Φ; c_pitch Φ; c_rate Φ] X` into `out` ((n + 2) × k) for a block of `k` columns `x`
    /// (n × k): the free response and its pitch and rate rows of many states at once, by faer's
    /// matrix product on one thread (a blocked kernel with fused multiply-adds; the sums are
    /// ordered differently from [`Self::free_with_outputs`], so the results equal its to
    /// round-off, not bit for bit — for the tangent equations, not the trajectory).
    pub fn free_block(&self, l: StepLength, x: MatRef<'_, f64>, out: MatMut<'_, f64>) {
        let tr = self.transition(l);
        let n = self.n_states();
        let phi = tr.phi.as_slice();
        let phi = MatRef::from_column_major_slice_with_stride(phi, n + 2, n, tr.phi.stride());
        matmul(out, Accum::Replace, phi, x, 1.0, Par::Seq);
    }

    /// The continuous state matrix `A` (for the modal form of the tangent equations).
    pub fn state_matrix(&self) -> MatRef<'_, f64> {
        self.a.as_ref()
    }

    /// The pitch and rate output rows `c_pitch`, `c_rate`.
    pub fn output_rows(&self) -> (&[f64], &[f64]) {
        (&self.pitch_row, &self.rate_row)
    }

    /// The cached sub-step transitions (their [`StepLength`]s).
    pub fn cached_lengths(&self) -> impl Iterator<Item = StepLength> {
        (0..self.cache.len()).map(StepLength::Cached)
    }

    /// The length `τ` of a transition, s.
    pub fn length_s(&self, l: StepLength) -> f64 {
        self.transition(l).dt_s
    }

    /// `Φ(τ)` (n × n) of a transition, copied out of its packed storage.
    pub fn transition_matrix(&self, l: StepLength) -> Mat<f64> {
        let tr = self.transition(l);
        let (n, stride, phi) = (self.n_states(), tr.phi.stride(), tr.phi.as_slice());
        Mat::from_fn(n, n, |i, j| phi[j * stride + i])
    }

    /// `Γ(τ)` (the hinge-moment column) of a transition.
    pub fn input_column(&self, l: StepLength) -> &[f64] {
        &self.transition(l).gamma
    }

    /// `x_next = free + Γ u` (u the held hinge moment, N·m).
    #[inline(always)]
    pub fn add_input(&self, l: StepLength, free: &[f64], u_nm: f64, x_next: &mut [f64]) {
        self.add_input_checked(l, free, u_nm, x_next);
    }

    /// [`Self::add_input`], and whether every entry of `x_next` is finite (as a by-product:
    /// `Σ 0·xᵢ` is `0` for finite entries and NaN otherwise, in any order of summation).
    #[inline(always)]
    pub fn add_input_checked(
        &self,
        l: StepLength,
        free: &[f64],
        u_nm: f64,
        x_next: &mut [f64],
    ) -> bool {
        let g = &self.transition(l).gamma;
        // Fixed sizes unroll (the same sums in every variant).
        macro_rules! sized {
            ($($n:literal)*) => {
                match x_next.len() {
                    $($n if free.len() == $n && g.len() == $n => {
                        axpy::<$n>(&g[..$n], &free[..$n], u_nm, &mut x_next[..$n])
                    })*
                    _ => axpy_any(g, free, u_nm, x_next),
                }
            };
        }
        sized!(2 4 6 8 10 12 14 16 18 20)
    }

    /// The first-order hold's `Γ₀` and `Γ₁` columns of a transition (empty for the zero-order
    /// hold).
    pub fn input_columns01(&self, l: StepLength) -> [&[f64]; 2] {
        let g = &self.transition(l).gamma01;
        [&g[0], &g[1]]
    }

    /// `x_next = free + Γ₀ u₀ + Γ₁ u₁` (the first-order hold: `u₀`, `u₁` the moments at the
    /// step's start and end, N·m), and whether every entry of `x_next` is finite. Only for a
    /// stepper [`Self::first_order`].
    #[inline(always)]
    pub fn add_inputs(
        &self,
        l: StepLength,
        free: &[f64],
        u0_nm: f64,
        u1_nm: f64,
        x_next: &mut [f64],
    ) -> bool {
        let [g0, g1] = &self.transition(l).gamma01;
        let mut zero = [0.0; 4];
        for (i, ((o, &fi), (&a, &b))) in x_next
            .iter_mut()
            .zip(free)
            .zip(g0.iter().zip(g1))
            .enumerate()
        {
            *o = fi + a * u0_nm + b * u1_nm;
            zero[i % 4] += *o * 0.0;
        }
        (zero[0] + zero[1]) + (zero[2] + zero[3]) == 0.0
    }

    /// `(c_pitch·Γ₀, c_pitch·Γ₁)`: the end-of-step pitch per unit start and end moment of the
    /// first-order hold.
    pub fn pitch_per_moment01(&self, l: StepLength) -> [f64; 2] {
        self.transition(l).pitch_per_moment01
    }

    /// `(c_rate·Γ₀, c_rate·Γ₁)`: the end-of-step pitch rate per unit start and end moment.
    pub fn rate_per_moment01(&self, l: StepLength) -> [f64; 2] {
        self.transition(l).rate_per_moment01
    }

    /// `∂θ'_end/∂M = c_rate·Γ`, the end-of-step pitch-rate sensitivity to the held moment.
    pub fn rate_per_moment(&self, l: StepLength) -> f64 {
        self.transition(l).rate_per_moment
    }

    /// `∂θ_end/∂M = c_pitch·Γ`, the end-of-step pitch sensitivity to the held moment.
    pub fn pitch_per_moment(&self, l: StepLength) -> f64 {
        self.transition(l).pitch_per_moment
    }

    /// The pitch rate `c_rate·x` of a state, rad/s (of `Φ x` it is the free end-of-step rate).
    pub fn rate_of(&self, x: &[f64]) -> f64 {
        self.rate_row.iter().zip(x).map(|(c, x)| c * x).sum()
    }

    /// The relative fin-root pitch of a state, rad.
    pub fn pitch_of(&self, x: &[f64]) -> f64 {
        self.pitch_row.iter().zip(x).map(|(c, x)| c * x).sum()
    }

    /// `A x + b u` (for independent integrators in tests and diagnostics).
    pub fn derivative(&self, x: &[f64], u_nm: f64, out: &mut [f64]) {
        let n = self.n_states();
        for (i, o) in out.iter_mut().enumerate().take(n) {
            let mut s = self.b[(i, 0)] * u_nm;
            for (j, &xj) in x.iter().enumerate() {
                s += self.a[(i, j)] * xj;
            }
            *o = s;
        }
    }
}

/// `out = Φ x` and the two output rows by [`ColumnMajor::mul_vec`] (out of line: inlined into
/// the time marching, a kernel's unrolled blocks took the inlining budget the gas step's small
/// helpers need, +2.7 % instructions at 10 states).
#[inline(never)]
fn mat_vec_padded(phi: &ColumnMajor, x: &[f64], out: &mut [f64]) -> (f64, f64) {
    let mut outputs = [0.0; 2];
    phi.mul_vec(x, out, &mut outputs);
    (outputs[0], outputs[1])
}

/// `out = f + g u`, and whether every entry of `out` is finite (four sums of `0·outᵢ`).
#[inline(always)]
fn axpy_any(g: &[f64], f: &[f64], u: f64, out: &mut [f64]) -> bool {
    let mut zero = [0.0; 4];
    for (i, ((o, &fi), &gi)) in out.iter_mut().zip(f).zip(g).enumerate() {
        *o = fi + gi * u;
        zero[i % 4] += *o * 0.0;
    }
    (zero[0] + zero[1]) + (zero[2] + zero[3]) == 0.0
}

/// [`axpy_any`] for `N` entries known at compile time.
#[inline(always)]
fn axpy<const N: usize>(g: &[f64], f: &[f64], u: f64, out: &mut [f64]) -> bool {
    let (g, f): (&[f64; N], &[f64; N]) = (g.try_into().unwrap(), f.try_into().unwrap());
    let out: &mut [f64; N] = out.try_into().unwrap();
    let mut zero = [0.0; 4];
    for i in 0..N {
        out[i] = f[i] + g[i] * u;
        zero[i % 4] += out[i] * 0.0;
    }
    (zero[0] + zero[1]) + (zero[2] + zero[3]) == 0.0
}

/// `out = Φ x` and the two output rows for `N` states (`R = N + 2` rows, packed column-major)
/// known at compile time, accumulating column by column (a multiply and an add per entry).
#[inline(always)]
fn mat_vec<const N: usize, const R: usize>(phi: &[f64], x: &[f64], out: &mut [f64]) -> (f64, f64) {
    let mut acc = [0.0; R];
    for (col, &xj) in phi[..R * N].chunks_exact(R).zip(&x[..N]) {
        for (o, &p) in acc.iter_mut().zip(col) {
            *o += p * xj;
        }
    }
    out[..N].copy_from_slice(&acc[..N]);
    (acc[N], acc[N + 1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::matvec::mul_vec_reference;

    /// A 1-DOF mass-spring-damper `m q'' + c q' + k q = r M`, output pitch = r q.
    fn one_dof(m: f64, c: f64, k: f64, r: f64) -> StateSpace {
        StateSpace {
            a: Mat::from_fn(2, 2, |i, j| match (i, j) {
                (0, 1) => 1.0,
                (1, 0) => -k / m,
                (1, 1) => -c / m,
                _ => 0.0,
            }),
            b: Mat::from_fn(2, 1, |i, _| if i == 1 { r / m } else { 0.0 }),
            c: Mat::from_fn(2, 2, |i, j| if i == j { r } else { 0.0 }),
        }
    }

    #[test]
    fn constant_moment_step_response_equals_the_closed_form_damped_oscillator() {
        // Reference: the step response of an underdamped oscillator from rest (e.g. Meirovitch,
        // Fundamentals of Vibrations §3.5): q(t) = q_s [1 − e^{−ζωt}(cos ω_d t + ζω/ω_d sin ω_d t)].
        let (m, c, k, r, moment) = (2.0e-4, 0.01, 400.0, 0.8, 0.3);
        let ss = one_dof(m, c, k, r);
        let dt = 1e-4;
        let st = StructuralStepper::new(&ss, dt).expect("discretizes");
        let w = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let qs = r * moment / k;
        let (mut x, mut free, mut next) = (vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]);
        let mut worst: f64 = 0.0;
        for n in 1..=5000 {
            st.free(StepLength::Full, &x, &mut free);
            st.add_input(StepLength::Full, &free, moment, &mut next);
            std::mem::swap(&mut x, &mut next);
            let t = n as f64 * dt;
            let e = (-zeta * w * t).exp();
            let q = qs * (1.0 - e * ((wd * t).cos() + zeta * w / wd * (wd * t).sin()));
            worst = worst.max((st.pitch_of(&x) - r * q).abs());
        }
        assert!(worst < 1e-12 * r * qs * 1e3, "max error {worst}");
    }

    #[test]
    fn first_order_hold_steps_a_ramped_moment_exactly_at_any_step() {
        // Reference: an independent classical RK4 (h = Δt/2000) of `x' = A x + b M(t)` under the
        // ramp `M = 0.3 + 40 t` N·m, on a stiff 1-DOF oscillator (1.5 kHz, Δt = 1e-4 s and
        // 1e-3 s: 0.15 and 1.5 periods per step); `Γ₀ + Γ₁ = Γ` against the closed form
        // `Γ = A⁻¹ (Φ − I) b = (r/m) [(1 − Φ₀₀)/ω², Φ₀₁]` of the damped oscillator (each entry in
        // the balanced units, `x ω` against `x'`: the first-order hold's exponential is balanced,
        // `linalg::expm::expm_balanced`), and the zero-order hold's `Γ` (the unbalanced
        // exponential) to its own accuracy; the sensitivities the dot products of the output rows.
        let (m, c, k, r) = (1e-4, 0.02, 8.9e3, 0.8);
        let ss = one_dof(m, c, k, r);
        let w = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let exact_gamma = |tau: f64| {
            let (sn, cs) = (wd * tau).sin_cos();
            let e = (-zeta * w * tau).exp();
            let (p00, p01) = (e * (cs + zeta * w / wd * sn), e * sn / wd);
            [r / m * (1.0 - p00) / (w * w), r / m * p01]
        };
        for dt in [1e-4, 1e-3] {
            let zoh = StructuralStepper::new(&ss, dt).expect("discretizes");
            let mut st = StructuralStepper::with_hold(&ss, dt, true).expect("discretizes");
            let l = st.length(0.4 * dt).expect("a sub-step");
            for l in [StepLength::Full, l] {
                let [g0, g1] = st.input_columns01(l);
                let exact = exact_gamma(st.length_s(l));
                let unit = [w * w * m / r, w * m / r];
                for i in 0..2 {
                    let err = (g0[i] + g1[i] - exact[i]).abs() * unit[i];
                    assert!(err <= 1e-13, "dt {dt}, {l:?}, Γ[{i}]: {err:e}");
                }
                if l == StepLength::Full {
                    let gz = zoh.input_column(l);
                    let errs: Vec<f64> =
                        (0..2).map(|i| (gz[i] - exact[i]).abs() * unit[i]).collect();
                    // Measured 5.0e-10, 1.7e-10 (1e-4 s) and 4.1e-11, 2.0e-8 (1e-3 s): the
                    // unbalanced exponential's `ε ‖A Δt‖₁` (8.9e3 and 8.9e4 here).
                    assert!(errs.iter().all(|&e| e < 1e-7), "dt {dt}: {errs:?}");
                }
                let dot = |r: &[f64], g: &[f64]| r[0] * g[0] + r[1] * g[1];
                let (pr, rr) = st.output_rows();
                assert_eq!(st.pitch_per_moment01(l), [dot(pr, g0), dot(pr, g1)]);
                assert_eq!(st.rate_per_moment01(l), [dot(rr, g0), dot(rr, g1)]);
            }
            let moment = |t: f64| 0.3 + 40.0 * t;
            let (mut x, mut free, mut next) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            let mut y = [0.0; 2];
            let h = dt / 2000.0;
            let (mut worst, mut scale, mut zoh_worst): (f64, f64, f64) = (0.0, 0.0, 0.0);
            let mut xz = [0.0; 2];
            for k in 0..20 {
                let t0 = k as f64 * dt;
                st.free(StepLength::Full, &x, &mut free);
                st.add_inputs(
                    StepLength::Full,
                    &free,
                    moment(t0),
                    moment(t0 + dt),
                    &mut next,
                );
                x = next;
                zoh.free(StepLength::Full, &xz, &mut free);
                let mean = 0.5 * (moment(t0) + moment(t0 + dt));
                zoh.add_input(StepLength::Full, &free, mean, &mut next);
                xz = next;
                for j in 0..2000 {
                    let t = t0 + j as f64 * h;
                    let f = |t: f64, y: &[f64; 2]| {
                        let mut d = [0.0; 2];
                        st.derivative(y, moment(t), &mut d);
                        d
                    };
                    let k1 = f(t, &y);
                    let k2 = f(
                        t + h / 2.0,
                        &[y[0] + h / 2.0 * k1[0], y[1] + h / 2.0 * k1[1]],
                    );
                    let k3 = f(
                        t + h / 2.0,
                        &[y[0] + h / 2.0 * k2[0], y[1] + h / 2.0 * k2[1]],
                    );
                    let k4 = f(t + h, &[y[0] + h * k3[0], y[1] + h * k3[1]]);
                    for i in 0..2 {
                        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                    }
                }
                worst = worst.max((x[0] - y[0]).abs());
                zoh_worst = zoh_worst.max((xz[0] - y[0]).abs());
                scale = scale.max(y[0].abs());
            }
            // The exponential's round-off is normwise: on the unscaled `[q, q']` (rows ω² ≈ 9e7
            // apart) the displacement keeps ~1e-8 of its digits, as the zero-order hold's.
            assert!(
                worst < 2e-8 * scale,
                "Δt = {dt}: error {worst:e} of {scale:e}"
            );
            // The zero-order hold of the step-mean moment (exact mean of the ramp) is not exact:
            // its staircase rings the mode.
            assert!(
                zoh_worst > 1e-3 * scale || dt < 1e-3,
                "Δt = {dt}: {zoh_worst:e}"
            );
        }
    }

    #[test]
    fn split_steps_compose_to_the_full_step_and_are_cached() {
        // Φ(τ₁)Φ(τ₂) = Φ(τ₁ + τ₂) (semigroup property of e^{At}); the sub-step pair of the same
        // length is computed once.
        let ss = one_dof(1e-3, 0.02, 900.0, 1.0);
        let dt = 1e-4;
        let mut st = StructuralStepper::new(&ss, dt).expect("discretizes");
        let x0 = [0.01, -0.3];
        let (mut free, mut mid, mut end, mut whole) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
        for _ in 0..3 {
            let l1 = st.length(0.37 * dt).expect("ok");
            let l2 = st.length(0.63 * dt).expect("ok");
            st.free(l1, &x0, &mut free);
            st.add_input(l1, &free, 0.2, &mut mid);
            st.free(l2, &mid, &mut free);
            st.add_input(l2, &free, 0.2, &mut end);
        }
        st.free(StepLength::Full, &x0, &mut free);
        st.add_input(StepLength::Full, &free, 0.2, &mut whole);
        for i in 0..2 {
            assert!((end[i] - whole[i]).abs() < 1e-13 * (1.0 + whole[i].abs()));
        }
        assert_eq!(st.cache_misses(), 2);
        assert!(st.rate_per_moment(StepLength::Full) > 0.0);
    }

    #[test]
    fn the_finiteness_flag_of_add_input_checked_equals_the_class_test_of_each_entry() {
        // Sizes with an unrolled update and without; every entry in turn NaN or ±∞ (in the
        // free response or, through an infinite moment, everywhere Γ is nonzero).
        for dofs in [1, 5, 11] {
            let n = 2 * dofs;
            let ss = StateSpace {
                a: Mat::from_fn(n, n, |i, j| match (i < dofs, j < dofs) {
                    (true, false) if j - dofs == i => 1.0,
                    (false, true) if i - dofs == j => -1e4 * (1 + j) as f64,
                    _ => 0.0,
                }),
                b: Mat::from_fn(n, 1, |i, _| if i >= dofs { 1.0 } else { 0.0 }),
                c: Mat::from_fn(2, n, |r, j| if (r == 0) == (j < dofs) { 1.0 } else { 0.0 }),
            };
            let st = StructuralStepper::new(&ss, 1e-4).expect("discretizes");
            let free: Vec<f64> = (0..n).map(|i| [1e308, -3.5, 0.0, -0.0][i % 4]).collect();
            let mut next = vec![0.0; n];
            assert!(st.add_input_checked(StepLength::Full, &free, 0.5, &mut next));
            for i in 0..n {
                for s in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut f = free.clone();
                    f[i] = s;
                    let ok = st.add_input_checked(StepLength::Full, &f, 0.5, &mut next);
                    assert_eq!(ok, next.iter().all(|v| v.is_finite()));
                    assert!(!ok);
                }
            }
            let ok = st.add_input_checked(StepLength::Full, &free, f64::INFINITY, &mut next);
            assert_eq!(ok, next.iter().all(|v| v.is_finite()));
            assert!(!ok);
        }
    }

    #[test]
    fn unrolled_products_equal_the_plain_loop_bit_for_bit_and_padded_ones_to_round_off() {
        // Reference: `mul_vec_reference`, the plain column-by-column loop (the order the
        // unrolled kernels sum in, and the product every size used before the padded kernels).
        // Every size from 1 to 90 states, entries of mixed signs and magnitudes (so a reordered
        // sum would show in the last bits): the unrolled sizes to the bit, the others (fused
        // multiply-adds) to 1e-13 of each row's Σ|Φ_ij x_j|.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            (u - 0.5) * 10f64.powi((seed % 7) as i32 - 3)
        };
        for n in 1..=90 {
            let entries: Vec<f64> = (0..(n + 2) * n).map(|_| next()).collect();
            let entry = |i: usize, j: usize| entries[j * (n + 2) + i];
            let x: Vec<f64> = (0..n).map(|_| next()).collect();
            let dense = ColumnMajor::dense(n + 2, n, entry);
            let mut want = vec![0.0; n + 2];
            mul_vec_reference(&dense, &x, &mut want);
            let mut got = vec![0.0; n];
            let outputs = if unrolled(n) {
                macro_rules! sized {
                    ($($m:literal)*) => {
                        match n {
                            $($m => mat_vec::<$m, { $m + 2 }>(dense.as_slice(), &x, &mut got),)*
                            _ => unreachable!(),
                        }
                    };
                }
                sized!(2 4 6 8 10 12 14 16 18 20)
            } else {
                mat_vec_padded(&ColumnMajor::padded(n + 2, n, entry), &x, &mut got)
            };
            got.extend([outputs.0, outputs.1]);
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                if unrolled(n) {
                    assert_eq!(g.to_bits(), w.to_bits(), "{n} states, row {i}");
                } else {
                    let scale: f64 = (0..n).map(|j| (entry(i, j) * x[j]).abs()).sum();
                    assert!(
                        (g - w).abs() <= 1e-13 * scale,
                        "{n} states, row {i}: {g} {w}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_block_product_equals_the_column_products_to_round_off() {
        // Reference: `free_with_outputs` column by column (the trajectory's kernel), for an
        // unrolled size, an odd one and a blocked one, the full step and a sub-step.
        for n in [10, 7, 42] {
            let dofs = n / 2;
            let ss = StateSpace {
                a: Mat::from_fn(n, n, |i, j| {
                    if i < dofs && j == i + dofs {
                        1.0
                    } else if i >= dofs {
                        -1e4 * (1.0 + ((3 * i + 5 * j) % 7) as f64) * if i == j { 1.0 } else { 0.1 }
                    } else {
                        0.0
                    }
                }),
                b: Mat::from_fn(n, 1, |i, _| if i >= dofs { 1.0 } else { 0.0 }),
                c: Mat::from_fn(2, n, |r, j| ((r + 1) * (j + 1)) as f64 * 0.01),
            };
            let mut st = StructuralStepper::new(&ss, 1e-4).expect("discretizes");
            let k = n + 2;
            let x = Mat::from_fn(n, k, |i, j| ((i * 7 + j * 3) as f64 * 0.37).sin());
            for l in [StepLength::Full, st.length(0.3e-4).expect("ok")] {
                let mut out = Mat::zeros(n + 2, k);
                st.free_block(l, x.as_ref(), out.as_mut());
                for j in 0..k {
                    let col: Vec<f64> = (0..n).map(|i| x[(i, j)]).collect();
                    let mut free = vec![0.0; n];
                    let (p, r) = st.free_with_outputs(l, &col, &mut free);
                    let want: Vec<f64> = free.into_iter().chain([p, r]).collect();
                    let scale = want.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
                    for (i, w) in want.iter().enumerate() {
                        assert!((out[(i, j)] - w).abs() <= 1e-13 * scale, "{n} ({i}, {j})");
                    }
                }
            }
        }
    }

    #[test]
    fn free_response_outputs_and_sensitivities_equal_the_output_rows() {
        // c·(Φ x) by the appended rows, and c·Γ, against the dot products of the states; for a
        // size with an unrolled product and sizes without (blocked, padded rows).
        for dofs in [1, 11, 40] {
            let n = 2 * dofs;
            let ss = StateSpace {
                a: Mat::from_fn(n, n, |i, j| match (i < dofs, j < dofs) {
                    (true, false) if j - dofs == i => 1.0,
                    (false, true) => -(1.0 + (i * 7 + j * 3) as f64 % 5.0) * 1e4,
                    (false, false) => -0.01 * (1 + i + j) as f64,
                    _ => 0.0,
                }),
                b: Mat::from_fn(n, 1, |i, _| if i >= dofs { 1.0 + i as f64 } else { 0.0 }),
                c: Mat::from_fn(2, n, |r, j| match (r, j < dofs) {
                    (0, true) | (1, false) => 0.3 + 0.1 * (j % dofs) as f64,
                    _ => 0.0,
                }),
            };
            let mut st = StructuralStepper::new(&ss, 1e-4).expect("discretizes");
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            for l in [StepLength::Full, st.length(0.4e-4).expect("ok")] {
                let mut free = vec![0.0; n];
                let (pitch, rate) = st.free_with_outputs(l, &x, &mut free);
                let (p_ref, r_ref) = (st.pitch_of(&free), st.rate_of(&free));
                assert!(
                    (pitch - p_ref).abs() <= 1e-14 * (1.0 + p_ref.abs()),
                    "{pitch} {p_ref}"
                );
                assert!(
                    (rate - r_ref).abs() <= 1e-14 * (1.0 + r_ref.abs()),
                    "{rate} {r_ref}"
                );
                let mut g = vec![0.0; n];
                st.add_input(l, &vec![0.0; n], 1.0, &mut g);
                assert_eq!(st.pitch_per_moment(l), st.pitch_of(&g));
                assert_eq!(st.rate_per_moment(l), st.rate_of(&g));
            }
        }
    }
}
