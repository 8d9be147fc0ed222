//! The structural part of the tangent equations in the real modal (block-diagonal) basis of `A`
//! (paper Eq 9-10): `Φ(τ) = e^{Aτ}` shares the eigenvectors of `A`, so with `T` the real basis
//! of them (a complex pair `λ = α ± iβ, v = v_r ± i v_i` gives the columns `v_r, v_i`, a real
//! eigenvalue its real vector) `T⁻¹ Φ(τ) T = D(τ)` is block diagonal (2 × 2 rotations
//! `e^{ατ}[[cos βτ, sin βτ], [−sin βτ, cos βτ]]` and 1 × 1 `e^{λτ}`) for every piece length.
//! The tangent columns `δx = T δy` then advance as `δy⁺ = D δy + (T⁻¹ Γ) δM̄`, and the free
//! response's pitch and rate are `(c T D) δy`: `≈ 5 n` operations per column and piece instead
//! of the dense product's `(n + 2) n` (16 × fewer at 80 states).
//!
//! `D(τ)` is not formed from the eigenvalues but as `T⁻¹ Φ(τ) T` from the very `Φ(τ)` the
//! trajectory uses (its blocks are the trajectory's transition, to the round-off of the
//! product; `e^{λτ}` from the eigenvalues would differ from the zero-order hold's blocks by the
//! error of its unbalanced exponential, 1.7e-6 at the clamped fin's 40 modes, and the tangent
//! would no longer be the trajectory's); the entries off its blocks must be round-off (≤ [`OFF_BLOCK_TOLERANCE`] of
//! its largest), else the basis is refused and the tangent runs dense. It is refused too where
//! `A` has no complete real eigenbasis (a defective eigenvalue, such as a free rigid mode's
//! double zero: the eigenvectors nearly parallel) — detected by the condition of `T`
//! ([`CONDITION_LIMIT`]) and the residual of `T⁻¹`. The tangent so computed is the derivative of
//! the same discrete map to round-off amplified by `cond(T)` (`tests/monodromy.rs` compares the
//! modal and dense tangents and the central differences).

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};

use crate::linalg::expm::balance;

use crate::simulate::stepper::{
    CACHE_CAPACITY, SAME_LENGTH_TOLERANCE, StepLength, StructuralStepper,
};

/// The largest `‖T‖₁ ‖T⁻¹‖₁` accepted.
pub const CONDITION_LIMIT: f64 = 1e8;

/// The largest entry of `T⁻¹ Φ T` off its diagonal blocks accepted, relative to its largest.
/// What is there is the error of `Φ` seen in the modal basis: the exponential's `ε ‖A τ‖₁` of
/// the matrix it was given, relative to each mode's own scale. The zero-order hold's `Φ` is the
/// exponential of the unbalanced state space (`‖A τ‖₁ ≈ ω²_max τ`): measured 5e-12 for the
/// clamped fin with 5 modes, 5e-10 with 20 and 9e-10 with 40 at their mode limits (and the
/// blocks themselves off `e^{λτ}` by up to 1.7e-6 at 40 modes, the stiff modes'). The
/// first-order hold's is balanced ([`crate::linalg::zoh::discretize_first_order`]): 8e-15 off
/// the blocks and 2e-14 in them at 40 modes and τ = 1e-4 s, where the unbalanced one gave 1.4e-8
/// and 6e-6 (refused here, the tangent dense). Dropping what is off the blocks makes the
/// tangent that of `T D T⁻¹`, within that error of `Φ`; over a cycle the Jacobian's scaled
/// entries then differ from the dense tangent's by 6e-11 (5 modes) and 1.5e-8 (20 modes), the
/// multipliers by 3e-11 and 7e-9 of `max|μ|` (tests/monodromy.rs; 40 modes with the
/// first-order hold: tests/first_order_hold.rs).
pub const OFF_BLOCK_TOLERANCE: f64 = 1e-8;

/// The real modal basis of one stepper's `A` and the block-diagonal transitions of the piece
/// lengths met so far.
#[derive(Debug, Clone)]
pub struct ModalBasis {
    /// Complex pairs (`p`) and real eigenvalues (`r`), `2p + r = n`.
    pairs: usize,
    reals: usize,
    /// `T` (columns `v_r` of the pairs, then their `v_i`, then the real vectors) and `T⁻¹`.
    t: Mat<f64>,
    t_inv: Mat<f64>,
    pitch_t: Vec<f64>,
    rate_t: Vec<f64>,
    steps: Vec<ModalStep>,
    /// Whether the CPU has AVX2 and FMA (the loops' fused copy).
    fused: bool,
}

/// `D(τ)` by its blocks, `T⁻¹ Γ(τ)` and the free outputs' rows `c T D(τ)`.
#[derive(Debug, Clone)]
struct ModalStep {
    tau_s: f64,
    /// A pair's block `[[a, b], [c, d]]` acting on `(u, v)`.
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    /// The real eigenvalues' factors.
    e: Vec<f64>,
    /// `T⁻¹ Γ` (the first-order hold: `T⁻¹ Γ₀`) and the first-order hold's `T⁻¹ Γ₁` (empty
    /// for the zero-order hold).
    g: Vec<f64>,
    g1: Vec<f64>,
    pitch_d: Vec<f64>,
    rate_d: Vec<f64>,
}

/// The 1-norm (largest column sum) of a matrix.
fn norm_1(m: MatRef<'_, f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

impl ModalBasis {
    /// The basis of `stepper`'s `A`, or `None` where it has no well-conditioned real
    /// eigenbasis (module doc).
    pub fn new(stepper: &StructuralStepper) -> Option<Self> {
        let a = stepper.state_matrix();
        let n = a.nrows();
        // Eigenvectors of the balanced `S⁻¹ A S` (the displacements and rates of a modal state
        // differ by the modes' frequencies), scaled back: `v = S v'`.
        let scale = balance(a);
        let balanced = Mat::from_fn(n, n, |i, j| a[(i, j)] * scale[j] / scale[i]);
        let eig = balanced.eigen().ok()?;
        let (s, u) = (eig.S(), eig.U());
        let mut pair_cols = Vec::new();
        let mut real_cols = Vec::new();
        for j in 0..n {
            let l = s[j];
            if !(l.re.is_finite() && l.im.is_finite()) {
                return None;
            }
            if l.im > 0.0 {
                pair_cols.push(j);
            } else if l.im == 0.0 {
                real_cols.push(j);
            }
        }
        let (pairs, reals) = (pair_cols.len(), real_cols.len());
        if 2 * pairs + reals != n {
            return None;
        }
        let mut t = Mat::<f64>::zeros(n, n);
        for (k, &j) in pair_cols.iter().enumerate() {
            let norm = (0..n).map(|i| u[(i, j)].norm_sqr()).sum::<f64>().sqrt();
            if !(norm > 0.0 && norm.is_finite()) {
                return None;
            }
            for i in 0..n {
                t[(i, k)] = u[(i, j)].re / norm * scale[i];
                t[(i, pairs + k)] = u[(i, j)].im / norm * scale[i];
            }
        }
        for (k, &j) in real_cols.iter().enumerate() {
            // A real eigenvalue's vector up to a complex phase: turned real by its largest entry.
            let big = (0..n).max_by(|&x, &y| u[(x, j)].norm().total_cmp(&u[(y, j)].norm()))?;
            let z = u[(big, j)];
            let phase = z.conj() / z.norm();
            let v: Vec<_> = (0..n).map(|i| u[(i, j)] * phase).collect();
            let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            let imag = v.iter().map(|z| z.im.abs()).fold(0.0, f64::max);
            if !(norm > 0.0 && norm.is_finite()) || imag > 1e-10 * norm {
                return None;
            }
            for i in 0..n {
                t[(i, 2 * pairs + k)] = v[i].re / norm * scale[i];
            }
        }
        let t_inv = t.full_piv_lu().solve(Mat::<f64>::identity(n, n));
        let cond = norm_1(t.as_ref()) * norm_1(t_inv.as_ref());
        if cond.is_nan() || cond > CONDITION_LIMIT {
            return None;
        }
        let residual = &t * &t_inv - Mat::<f64>::identity(n, n);
        let worst = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| residual[(i, j)].abs())
            .fold(0.0, f64::max);
        if worst.is_nan() || worst > 1e-12 * cond {
            return None;
        }
        let (pitch_row, rate_row) = stepper.output_rows();
        let row_t = |row: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|j| (0..n).map(|i| row[i] * t[(i, j)]).sum())
                .collect()
        };
        let (pitch_t, rate_t) = (row_t(pitch_row), row_t(rate_row));
        Some(Self {
            pairs,
            reals,
            t,
            t_inv,
            pitch_t,
            rate_t,
            steps: Vec::new(),
            fused: fused_available(),
        })
    }

    pub fn n_states(&self) -> usize {
        self.t.nrows()
    }

    /// `T⁻¹ X` (the modal coordinates of the columns of `X`).
    pub fn modal_of(&self, x: MatRef<'_, f64>) -> Mat<f64> {
        &self.t_inv * x
    }

    /// `T Y` (the states of modal columns `Y`).
    pub fn states_of(&self, y: MatRef<'_, f64>) -> Mat<f64> {
        &self.t * y
    }

    /// The index of the block-diagonal transition of `l` (computed on the first use of its
    /// length), or `None` when `T⁻¹ Φ T` is not block diagonal to [`OFF_BLOCK_TOLERANCE`].
    pub fn step_index(&mut self, stepper: &StructuralStepper, l: StepLength) -> Option<usize> {
        let tau = stepper.length_s(l);
        let tol = SAME_LENGTH_TOLERANCE * stepper.dt_s();
        if let Some(i) = self.steps.iter().position(|s| (s.tau_s - tau).abs() <= tol) {
            return Some(i);
        }
        let step = self.block_transition(stepper, l)?;
        // As many as the stepper keeps, and the full step (a ramped DC moves the cut lengths
        // every cycle); an index is used only within its piece.
        if self.steps.len() == CACHE_CAPACITY + 1 {
            self.steps.remove(0);
        }
        self.steps.push(step);
        Some(self.steps.len() - 1)
    }

    fn block_transition(&self, stepper: &StructuralStepper, l: StepLength) -> Option<ModalStep> {
        let (n, p) = (self.n_states(), self.pairs);
        let dm = &self.t_inv * (stepper.transition_matrix(l) * &self.t);
        // The block each index belongs to: a pair's u and v share one.
        let block = |i: usize| if i < 2 * p { i % p } else { i };
        let mut big = 0.0f64;
        let mut off = 0.0f64;
        for j in 0..n {
            for i in 0..n {
                let v = dm[(i, j)].abs();
                if !v.is_finite() {
                    return None;
                }
                big = big.max(v);
                if block(i) != block(j) {
                    off = off.max(v);
                }
            }
        }
        if off.is_nan() || off > OFF_BLOCK_TOLERANCE * big {
            return None;
        }
        let modal_of = |gamma: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|i| (0..n).map(|j| self.t_inv[(i, j)] * gamma[j]).sum())
                .collect()
        };
        // The first-order hold: `T⁻¹ Γ₀` in `g` (the start moment's) and `T⁻¹ Γ₁` in `g1`.
        let (g, g1) = if stepper.first_order() {
            let [g0, g1] = stepper.input_columns01(l);
            (modal_of(g0), modal_of(g1))
        } else {
            (modal_of(stepper.input_column(l)), Vec::new())
        };
        let a: Vec<f64> = (0..p).map(|k| dm[(k, k)]).collect();
        let b: Vec<f64> = (0..p).map(|k| dm[(k, p + k)]).collect();
        let c: Vec<f64> = (0..p).map(|k| dm[(p + k, k)]).collect();
        let d: Vec<f64> = (0..p).map(|k| dm[(p + k, p + k)]).collect();
        let e: Vec<f64> = (0..self.reals)
            .map(|k| dm[(2 * p + k, 2 * p + k)])
            .collect();
        // `c T D` with D by its blocks: column u_k of D is (a, c) on (u_k, v_k), column v_k is
        // (b, d).
        let row_d = |rt: &[f64]| -> Vec<f64> {
            let mut out = vec![0.0; n];
            for k in 0..p {
                out[k] = rt[k] * a[k] + rt[p + k] * c[k];
                out[p + k] = rt[k] * b[k] + rt[p + k] * d[k];
            }
            for k in 0..self.reals {
                out[2 * p + k] = rt[2 * p + k] * e[k];
            }
            out
        };
        let (pitch_d, rate_d) = (row_d(&self.pitch_t), row_d(&self.rate_t));
        Some(ModalStep {
            tau_s: stepper.length_s(l),
            a,
            b,
            c,
            d,
            e,
            g,
            g1,
            pitch_d,
            rate_d,
        })
    }

    /// The free response's pitch and rate tangents `c T D δy` of every column of `y` (the
    /// transition `step` of [`Self::step_index`]).
    pub fn free_outputs(&self, step: usize, y: &Mat<f64>, dfp: &mut [f64], dfr: &mut [f64]) {
        let s = &self.steps[step];
        #[cfg(target_arch = "x86_64")]
        if self.fused {
            // SAFETY: `fused` is set only where the CPU has AVX2 and FMA.
            unsafe { free_outputs_fused(s, y, dfp, dfr) };
            return;
        }
        free_outputs_body::<false>(s, y, dfp, dfr);
    }

    /// `δy ← D δy + (T⁻¹ Γ) δM` for every column (`du` its moment tangent).
    pub fn advance(&self, step: usize, y: &mut Mat<f64>, du: &[f64]) {
        let s = &self.steps[step];
        debug_assert!(s.g1.is_empty());
        #[cfg(target_arch = "x86_64")]
        if self.fused {
            // SAFETY: as in `free_outputs`.
            unsafe { advance_fused(s, self.pairs, y, du) };
            return;
        }
        advance_body::<false>(s, self.pairs, y, du);
    }
}

impl ModalBasis {
    /// The first-order hold's `δy ← D δy + (T⁻¹ Γ₀) δM₀ + (T⁻¹ Γ₁) δM₁` for every column
    /// (`du0`, `du1` the start and end moments' tangents): the zero-order update with `T⁻¹ Γ₀`,
    /// then `T⁻¹ Γ₁ δM₁` added.
    pub fn advance_first_order(&self, step: usize, y: &mut Mat<f64>, du0: &[f64], du1: &[f64]) {
        let s = &self.steps[step];
        debug_assert_eq!(s.g1.len(), s.g.len());
        #[cfg(target_arch = "x86_64")]
        if self.fused {
            // SAFETY: as in `free_outputs`.
            unsafe { advance_fused(s, self.pairs, y, du0) };
        } else {
            advance_body::<false>(s, self.pairs, y, du0);
        }
        #[cfg(not(target_arch = "x86_64"))]
        advance_body::<false>(s, self.pairs, y, du0);
        for (c, &d) in du1.iter().enumerate() {
            for (yk, &g) in y.col_as_slice_mut(c).iter_mut().zip(&s.g1) {
                *yk += g * d;
            }
        }
    }
}

/// Whether the fused copies of the loops can run (AVX2 and FMA, detected at run time; the
/// fused sums round once per multiply-add, so results differ from the plain copy's at
/// round-off, as the stepper's fused kernels do).
fn fused_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `a b + c`, fused where `FUSED` (only in a copy compiled with FMA).
#[inline(always)]
fn madd<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED { a.mul_add(b, c) } else { a * b + c }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn free_outputs_fused(s: &ModalStep, y: &Mat<f64>, dfp: &mut [f64], dfr: &mut [f64]) {
    free_outputs_body::<true>(s, y, dfp, dfr);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn advance_fused(s: &ModalStep, pairs: usize, y: &mut Mat<f64>, du: &[f64]) {
    advance_body::<true>(s, pairs, y, du);
}

#[inline(always)]
fn free_outputs_body<const FUSED: bool>(
    s: &ModalStep,
    y: &Mat<f64>,
    dfp: &mut [f64],
    dfr: &mut [f64],
) {
    for (c, (p, r)) in dfp.iter_mut().zip(dfr.iter_mut()).enumerate() {
        (*p, *r) = dot2::<FUSED>(&s.pitch_d, &s.rate_d, y.col_as_slice(c));
    }
}

#[inline(always)]
fn advance_body<const FUSED: bool>(s: &ModalStep, p: usize, y: &mut Mat<f64>, du: &[f64]) {
    let (gu, rest) = s.g.split_at(p);
    let (gv, gw) = rest.split_at(p);
    for (c, &du) in du.iter().enumerate() {
        let col = y.col_as_slice_mut(c);
        let (u, rest) = col.split_at_mut(p);
        let (v, w) = rest.split_at_mut(p);
        for k in 0..p {
            let (uk, vk) = (u[k], v[k]);
            u[k] = madd::<FUSED>(s.a[k], uk, madd::<FUSED>(s.b[k], vk, gu[k] * du));
            v[k] = madd::<FUSED>(s.c[k], uk, madd::<FUSED>(s.d[k], vk, gv[k] * du));
        }
        for ((wk, &e), &g) in w.iter_mut().zip(&s.e).zip(gw) {
            *wk = madd::<FUSED>(e, *wk, g * du);
        }
    }
}

/// `(a·x, b·x)` with four partial sums each (vectorizable without reordering a single sum).
#[inline(always)]
fn dot2<const FUSED: bool>(a: &[f64], b: &[f64], x: &[f64]) -> (f64, f64) {
    let (mut sa, mut sb) = ([0.0; 4], [0.0; 4]);
    let n4 = x.len() / 4 * 4;
    for ((ca, cb), cx) in a[..n4]
        .chunks_exact(4)
        .zip(b[..n4].chunks_exact(4))
        .zip(x[..n4].chunks_exact(4))
    {
        for i in 0..4 {
            sa[i] = madd::<FUSED>(ca[i], cx[i], sa[i]);
            sb[i] = madd::<FUSED>(cb[i], cx[i], sb[i]);
        }
    }
    for i in n4..x.len() {
        sa[i - n4] = madd::<FUSED>(a[i], x[i], sa[i - n4]);
        sb[i - n4] = madd::<FUSED>(b[i], x[i], sb[i - n4]);
    }
    (
        (sa[0] + sa[1]) + (sa[2] + sa[3]),
        (sb[0] + sb[1]) + (sb[2] + sb[3]),
    )
}
