//! One root per structural mode, and the matching of roots between parameter steps.
//!
//! **Roots of one `A(p)`.** `A` is 2n × 2n with state `{ξ, ξ'}`; its eigenvectors are
//! `{φ, λφ}`, so the first n entries `φ` are the modal shape of the root. The real eigen-solver
//! (faer's Hessenberg–Schur `evd_real`, sequential, reusable workspace) returns conjugate pairs and
//! real roots. Each conjugate pair is one oscillatory mode, represented by its root with
//! `Im λ > 0`. The real roots (an overdamped or rigid mode, or a diverged one) come in even number
//! and are grouped in pairs with the most similar shapes, largest real part first; a pair is
//! represented by its larger (least stable) root, so that a root crossing through zero — static
//! divergence — is the one tracked. This yields exactly n roots.
//!
//! **Aerodynamic lag states.** A system with `m > 2n` states `{ξ, ξ', x}` (Eq 5 into Eq 9: the
//! lag states x of a rational approximation) has `m − 2n` more roots, the aerodynamic lag roots
//! (real, near `−(U/b) γ_l`). On a structural root the lag states are the filtered displacement,
//! `x_l = λ/(λ + β_l) ξ`, comparable to ξ; on a lag root x dominates. The structural roots are the
//! 2n (counting conjugates) with the smallest lag content `‖x‖²/‖ξ‖²`, chosen greedily (a
//! conjugate pair counts twice); they are then reduced to n as above.
//!
//! **Matching.** Root j of the new step is assigned to branch i of the previous step by
//! minimizing, over permutations, `Σ (1 − MAC_ij) + d_ij`, with the modal assurance criterion
//! `MAC_ij = |φ_iᴴ φ_j|² / (|φ_i|² |φ_j|²)` (Allemang & Brown 1982) and the distance to the
//! predicted root `λ̂_i` in units of the branch's expected movement over the step,
//! `d_ij = min(1, |λ_j − λ̂_i| / (δ_i + 10⁻³|λ̂_i| + 10⁻⁶ρ))` (δ_i the last step's movement scaled
//! to this step, ρ the spectral radius). Both terms lie in [0, 1]; the assignment is the Hungarian
//! method. Measuring proximity against the movement (not against |λ|) keeps two roots that share a
//! shape — past a coalescence, where they differ only in Re λ — clearly apart once they have
//! separated by more than a step's movement. A match is *ambiguous* when a matched MAC is
//! low or another assignment is nearly as cheap; the caller then refines the step.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::{Mat, MatRef, Par, c64};

use super::FlutterError;
use super::assignment::Hungarian;

/// Thresholds deciding whether a match between steps is trustworthy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchThresholds {
    /// Smallest acceptable MAC between a branch and its matched root.
    pub mac_min: f64,
    /// Smallest acceptable cost gap between the chosen match of a branch (or root) and its
    /// best alternative.
    pub margin_min: f64,
}

/// How well one step's roots matched the previous step's branches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchQuality {
    /// Smallest MAC over the matched pairs.
    pub min_mac: f64,
    /// Smallest cost gap to an alternative match.
    pub min_margin: f64,
    /// `min_mac < mac_min` or `min_margin < margin_min`.
    pub ambiguous: bool,
}

/// `|z|`.
pub fn abs(z: c64) -> f64 {
    z.re.hypot(z.im)
}

/// MAC of two unit vectors, `|aᴴ b|²`.
fn mac_unit(a: &[c64], b: &[c64]) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        // conj(x) · y
        re += x.re * y.re + x.im * y.im;
        im += x.re * y.im - x.im * y.re;
    }
    re * re + im * im
}

fn normalize(v: &mut [c64]) {
    let norm = v
        .iter()
        .map(|z| z.re * z.re + z.im * z.im)
        .sum::<f64>()
        .sqrt();
    if norm > 0.0 {
        for z in v {
            z.re /= norm;
            z.im /= norm;
        }
    }
}

/// The n mode roots of one `A(p)` and the reusable eigen-solver and matching workspace.
pub struct Tracker {
    n: usize,
    s_re: Diag<f64>,
    s_im: Diag<f64>,
    u: Mat<f64>,
    mem: MemBuffer,
    reals: Vec<usize>,
    real_used: Vec<bool>,
    /// Per eigenvalue group (first column, is a conjugate pair, lag content): lag-state systems.
    groups: Vec<(usize, bool, f64)>,
    selected: Vec<bool>,
    order: Vec<usize>,
    /// Number of states m of the workspace (2n, or more with lag states).
    m: usize,
    /// Roots of the last [`Tracker::compute`], one per mode (order arbitrary).
    pub lambda: Vec<c64>,
    /// Unit modal shapes of those roots, root j at `j*n .. (j+1)*n`.
    pub shape: Vec<c64>,
    /// Spectral radius of the last `A`.
    pub spectral_radius: f64,
    cost: Vec<f64>,
    mac: Vec<f64>,
    hungarian: Hungarian,
    /// After [`Tracker::match_to`]: the root index assigned to each branch.
    pub assignment: Vec<usize>,
}

impl Tracker {
    /// Workspace for n modes (2n states).
    pub fn new(n: usize) -> Self {
        let m = 2 * n;
        let req = evd::evd_scratch::<f64>(
            m,
            ComputeEigenvectors::No,
            ComputeEigenvectors::Yes,
            Par::Seq,
            Default::default(),
        );
        Self {
            n,
            s_re: Diag::zeros(m),
            s_im: Diag::zeros(m),
            u: Mat::zeros(m, m),
            mem: MemBuffer::new(req),
            reals: Vec::with_capacity(m),
            real_used: Vec::with_capacity(m),
            groups: Vec::with_capacity(m),
            selected: Vec::with_capacity(m),
            order: Vec::with_capacity(m),
            m,
            lambda: vec![c64::new(0.0, 0.0); n],
            shape: vec![c64::new(0.0, 0.0); n * n],
            spectral_radius: 0.0,
            cost: vec![0.0; n * n],
            mac: vec![0.0; n * n],
            hungarian: Hungarian::new(),
            assignment: vec![0; n],
        }
    }

    /// Number of modes.
    pub fn n_modes(&self) -> usize {
        self.n
    }

    /// Unit shape of root j.
    pub fn shape_of(&self, j: usize) -> &[c64] {
        &self.shape[j * self.n..(j + 1) * self.n]
    }

    /// Eigen-solve `a` (at `parameter`, for error reports) and reduce it to one root per mode.
    pub fn compute(&mut self, a: MatRef<'_, f64>, parameter: f64) -> Result<(), FlutterError> {
        let n = self.n;
        if a.nrows() < 2 * n || a.ncols() != a.nrows() {
            return Err(FlutterError::SystemShape {
                parameter,
                rows: a.nrows(),
                cols: a.ncols(),
                expected: 2 * n,
            });
        }
        let m = a.nrows();
        if m != self.m {
            // A lag-state system: resize the workspace once.
            self.s_re = Diag::zeros(m);
            self.s_im = Diag::zeros(m);
            self.u = Mat::zeros(m, m);
            self.mem = MemBuffer::new(evd::evd_scratch::<f64>(
                m,
                ComputeEigenvectors::No,
                ComputeEigenvectors::Yes,
                Par::Seq,
                Default::default(),
            ));
            self.m = m;
        }
        if !(0..m).all(|j| (0..m).all(|i| a[(i, j)].is_finite())) {
            return Err(FlutterError::NonFiniteSystem { parameter });
        }
        evd::evd_real(
            a,
            self.s_re.as_mut(),
            self.s_im.as_mut(),
            None,
            Some(self.u.as_mut()),
            Par::Seq,
            MemStack::new(&mut self.mem),
            Default::default(),
        )
        .map_err(|_| FlutterError::EigenNoConvergence { parameter })?;

        let (s_re, s_im, u) = (&self.s_re, &self.s_im, &self.u);
        self.spectral_radius = (0..m).map(|j| s_re[j].hypot(s_im[j])).fold(0.0, f64::max);
        // Eigenvalue groups (a conjugate pair or a real root) and, with lag states, the
        // structural ones (module docs).
        self.groups.clear();
        let mut j = 0;
        while j < m {
            let pair = s_im[j] != 0.0 && j + 1 < m;
            let cols = if pair { j..j + 2 } else { j..j + 1 };
            let (mut xi, mut lag) = (0.0, 0.0);
            for c in cols {
                for i in 0..n {
                    xi += u[(i, c)] * u[(i, c)];
                }
                for i in 2 * n..m {
                    lag += u[(i, c)] * u[(i, c)];
                }
            }
            let content = if xi > 0.0 { lag / xi } else { f64::INFINITY };
            self.groups.push((j, pair, content));
            j += if pair { 2 } else { 1 };
        }
        self.selected.clear();
        self.selected.resize(self.groups.len(), m == 2 * n);
        if m > 2 * n {
            self.order.clear();
            self.order.extend(0..self.groups.len());
            let groups = &self.groups;
            self.order
                .sort_by(|&x, &y| groups[x].2.total_cmp(&groups[y].2));
            let mut taken = 0;
            for &g in &self.order {
                let w = if self.groups[g].1 { 2 } else { 1 };
                if taken + w <= 2 * n {
                    self.selected[g] = true;
                    taken += w;
                }
                if taken == 2 * n {
                    break;
                }
            }
        }
        self.reals.clear();
        let mut count = 0;
        for (g, &(j, pair, _)) in self.groups.iter().enumerate() {
            if !self.selected[g] {
                continue;
            }
            if pair {
                // faer pairs (j, j+1): eigenvector of s_re + i s_im[j] is U_j + i U_{j+1}.
                let sign = s_im[j].signum();
                if count < n {
                    self.lambda[count] = c64::new(s_re[j], s_im[j].abs());
                    let dst = &mut self.shape[count * n..(count + 1) * n];
                    for (i, z) in dst.iter_mut().enumerate() {
                        *z = c64::new(u[(i, j)], sign * u[(i, j + 1)]);
                    }
                    normalize(dst);
                }
                count += 1;
            } else {
                self.reals.push(j);
            }
        }
        // Real roots: largest first, each grouped with the remaining root of the most similar shape.
        self.reals
            .sort_unstable_by(|&x, &y| s_re[y].total_cmp(&s_re[x]));
        self.real_used.clear();
        self.real_used.resize(self.reals.len(), false);
        let real_shape_mac = |x: usize, y: usize| {
            let (mut dot, mut nx, mut ny) = (0.0, 0.0, 0.0);
            for i in 0..n {
                dot += u[(i, x)] * u[(i, y)];
                nx += u[(i, x)] * u[(i, x)];
                ny += u[(i, y)] * u[(i, y)];
            }
            if nx > 0.0 && ny > 0.0 {
                dot * dot / (nx * ny)
            } else {
                0.0
            }
        };
        for a_idx in 0..self.reals.len() {
            if self.real_used[a_idx] {
                continue;
            }
            self.real_used[a_idx] = true;
            let col = self.reals[a_idx];
            let mut best: Option<(usize, f64)> = None;
            for b_idx in a_idx + 1..self.reals.len() {
                if !self.real_used[b_idx] {
                    let mac = real_shape_mac(col, self.reals[b_idx]);
                    if best.is_none_or(|(_, m)| mac > m) {
                        best = Some((b_idx, mac));
                    }
                }
            }
            if let Some((b_idx, _)) = best {
                self.real_used[b_idx] = true;
            }
            if count < n {
                self.lambda[count] = c64::new(s_re[col], 0.0);
                let dst = &mut self.shape[count * n..(count + 1) * n];
                for (i, z) in dst.iter_mut().enumerate() {
                    *z = c64::new(u[(i, col)], 0.0);
                }
                normalize(dst);
            }
            count += 1;
        }
        if count != n {
            return Err(FlutterError::System {
                parameter,
                message: format!(
                    "{count} structural roots found for {n} modes (lag roots not separable)"
                ),
            });
        }
        Ok(())
    }

    /// Assign the current roots to branches with unit shapes `prev_shape` (branch i at `i*n..`),
    /// predicted roots `predicted` and expected movements `movement` (1/s) over the step; the
    /// result is in [`Tracker::assignment`].
    pub fn match_to(
        &mut self,
        prev_shape: &[c64],
        predicted: &[c64],
        movement: &[f64],
        thresholds: MatchThresholds,
    ) -> MatchQuality {
        let n = self.n;
        let floor = 1e-6 * self.spectral_radius + f64::MIN_POSITIVE;
        for i in 0..n {
            let pi = &prev_shape[i * n..(i + 1) * n];
            for j in 0..n {
                let mac = mac_unit(pi, &self.shape[j * n..(j + 1) * n]);
                let (lp, lj) = (predicted[i], self.lambda[j]);
                let dist = abs(c64::new(lj.re - lp.re, lj.im - lp.im));
                let d = (dist / (movement[i] + 1e-3 * abs(lp) + floor)).min(1.0);
                self.mac[i * n + j] = mac;
                self.cost[i * n + j] = (1.0 - mac) + d;
            }
        }
        let cost = &self.cost;
        self.hungarian
            .solve(n, |i, j| cost[i * n + j], &mut self.assignment);
        let mut min_mac = f64::INFINITY;
        let mut min_margin = f64::INFINITY;
        for i in 0..n {
            let j = self.assignment[i];
            let c = cost[i * n + j];
            min_mac = min_mac.min(self.mac[i * n + j]);
            for k in 0..n {
                if k != j {
                    min_margin = min_margin.min(cost[i * n + k] - c);
                }
                if k != i {
                    min_margin = min_margin.min(cost[k * n + j] - c);
                }
            }
        }
        MatchQuality {
            min_mac,
            min_margin,
            ambiguous: min_mac < thresholds.mac_min || min_margin < thresholds.margin_min,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: an undamped 2-DOF with M = I, K = diag(ω1², ω2²) has roots ±iω1, ±iω2 with shapes
    // e1, e2; with strong damping c² > 4k on mode 2 its roots are real,
    // λ = (−c ± √(c² − 4k))/2, represented by the larger one.
    #[test]
    fn roots_are_one_per_mode_with_upper_half_plane_and_largest_real_representatives() {
        let (k1, k2, c2) = (400.0, 100.0, 50.0);
        let a = Mat::from_fn(4, 4, |i, j| match (i, j) {
            (0, 2) | (1, 3) => 1.0,
            (2, 0) => -k1,
            (3, 1) => -k2,
            (3, 3) => -c2,
            _ => 0.0,
        });
        let mut t = Tracker::new(2);
        t.compute(a.as_ref(), 0.0).unwrap();
        let osc = (0..2).find(|&j| t.lambda[j].im != 0.0).unwrap();
        let real = 1 - osc;
        assert!((t.lambda[osc].im - 20.0).abs() < 1e-12 && t.lambda[osc].re.abs() < 1e-12);
        let expected = (-c2 + (c2 * c2 - 4.0 * k2).sqrt()) / 2.0;
        assert!((t.lambda[real].re - expected).abs() < 1e-11 * expected.abs());
        assert!(abs(t.shape_of(osc)[0]) > 1.0 - 1e-12);
        assert!(abs(t.shape_of(real)[1]) > 1.0 - 1e-12);
    }
}
