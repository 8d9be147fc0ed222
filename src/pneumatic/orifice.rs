//! Mass flow of an ideal gas through a converging orifice (paper Eq 13-14).
//!
//! `Ġ = C_d C_2 A_d P_u f(P_d/P_u) / √T_u` with the flow function
//!
//! * `f(r) = 1` for `r ≤ r_cr = (2/(k+1))^{k/(k−1)}` (choked, Eq 13),
//! * `f(r) = (C_1/C_2) r^{1/k} √(1 − r^{(k−1)/k})` for `r_cr < r < 1 − ε` (isentropic, Eq 14),
//! * `f(r) = f(1 − ε)·(1 − r)/ε` for `1 − ε ≤ r ≤ 1` (a linear, "laminar" segment),
//!
//! `C_1 = √(2k/((k−1)R))`, `C_2 = √(k/(R((k+1)/2)^{(k+1)/(k−1)}))`. The two branches of Eq 14
//! meet with value 1 *and* zero slope at `r_cr` (the isentropic branch has its maximum there), so
//! the law is C¹ through the critical ratio.
//!
//! **The laminar segment (beyond the paper).** The isentropic branch behaves like
//! `√(2(1−r)/k)·C_1/C_2` as `r → 1`: its slope is infinite at zero flow, so the gas ODE is not
//! Lipschitz at equilibrium (a filled cylinder approaching `P_s`), and Jacobians / Floquet
//! multipliers are undefined there. On `[1 − ε, 1]` the law is replaced by the chord from
//! `(1 − ε, f(1 − ε))` to `(1, 0)`: continuous in value, slope `f(1−ε)/ε` (the largest slope of
//! the whole law; exactly twice the isentropic slope at `1 − ε` to leading order). Default `ε = 0.005`: the band
//! is 0.5 % of the upstream pressure (0.29 atm at a 58 atm supply), the flow inside it is at most
//! `f(1−ε) ≈ 0.146` of the choked flow, and the fastest gas time constant it creates for the
//! default actuator (~0.4 ms) stays four times longer than the paper's 0.1 ms structural step.
//! Halving ε changes the blocked-cylinder PWM steady pressures by far less than 0.1 %
//! (see the actuator tests), because the cylinder only dwells in the band near the end of
//! long fills.
//!
//! Reverse flow: when `P_d > P_u` the roles swap and the flow is negative
//! ([`OrificeLaw::mass_flow_kg_s`] is signed, positive from side a to side b).
//!
//! **Evaluation of the subsonic branch (no `powf`).** The gas integrator evaluates the flow
//! function eight to sixteen times per structural step, and a `powf` (a library call of some
//! hundred instructions) was its largest single cost. Near `r = 1` the branch behaves like
//! `√(1 − r)`, so it is written `f(r) = √(1 − r) g(r)` with `g` analytic on `[r_cr, 1 − ε]`
//! (its nearest singularity is the branch point of `r^{1/k}` at `r = 0`), and `g` is
//! tabulated at construction as 16 polynomials of degree 7 — the Chebyshev interpolants on 16
//! equal sub-intervals, sampled from the closed form with `1 − r^{(k−1)/k} = −expm1(((k−1)/k)
//! ln r)` (no cancellation). The same is done for the flow function seen from the upstream side,
//! `F(q) = q f(1/q) = √(q − 1) h(q)` with `q = P_u/P_d` ([`OrificeLaw::upstream_flow_function`]),
//! so a flow out of a cylinder, `C_2 C_d A P_d F(P/P_d)/√T`, needs no quotient by the cylinder
//! pressure. The unit tests bound the deviation from the closed form of Eq 14 by 1e-14 relative
//! over the whole branch (for k from 1.1 to 5/3 and ε from 0.005 to 0.1): round-off, below
//! the `powf` form's own error near `1 − ε` (which reaches 2e-13 for k → 1). The laminar chord
//! starts from the tabulated value at `1 − ε`, so the law stays continuous.
//!
//! References: Anderson, *Modern Compressible Flow*, 3rd ed., §5.4 (choked mass flow
//! `ṁ = A P_0 √(k/(R T_0)) (2/(k+1))^{(k+1)/(2(k−1))}`); the isentropic (Saint-Venant–Wantzel)
//! orifice law as used by Richer & Hurmuzlu, ASME J. Dyn. Sys. Meas. Control 122 (2000) 416-425.

use super::PneumaticError;

/// The orifice flow law of one gas (Eq 13-14 with the laminar segment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrificeLaw {
    specific_heat_ratio: f64,
    gas_constant_j_kg_k: f64,
    c1: f64,
    c2: f64,
    critical_ratio: f64,
    laminar_band: f64,
    /// `f(1 − ε)`, the value the laminar segment starts from.
    laminar_start_value: f64,
    /// `f(1 − ε)/ε`, the laminar segment's slope.
    laminar_slope: f64,
    /// `1/(1 − ε)` and `1/r_cr`: the laminar and choked limits of the upstream ratio `P_u/P_d`.
    laminar_upstream_ratio: f64,
    critical_upstream_ratio: f64,
    /// The subsonic branch as `f(r) = √(1 − r) g(r)` on `[r_cr, 1 − ε]` and, from the upstream
    /// side, `F(q) = q f(1/q) = √(q − 1) h(q)` on `[1/(1 − ε), 1/r_cr]` (module doc).
    subsonic: Piecewise,
    subsonic_upstream: Piecewise,
}

/// Sub-intervals and polynomial degree of [`Piecewise`].
const PIECES: usize = 16;
const DEGREE: usize = 7;

/// A smooth function on `[x₀, x₁]` as [`PIECES`] polynomials of degree [`DEGREE`], each the
/// Chebyshev interpolant on its sub-interval written in the local variable `t ∈ [−1, 1]`
/// (monomial coefficients; on a sub-interval this short the series decays fast and the monomial
/// form is well conditioned).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piecewise {
    x0: f64,
    /// `2·PIECES/(x₁ − x₀)`: `u = (x − x₀)·scale` runs over `[0, 2·PIECES]`.
    scale: f64,
    coefficients: [[f64; DEGREE + 1]; PIECES],
}

impl Piecewise {
    fn fit(x0: f64, x1: f64, g: impl Fn(f64) -> f64) -> Self {
        const NODES: usize = DEGREE + 1;
        let half = 0.5 * (x1 - x0) / PIECES as f64;
        // Chebyshev nodes t_i = cos θ_i, T_m(t_i) = cos(m θ_i) by the three-term recurrence.
        let ts: [f64; NODES] =
            std::array::from_fn(|i| (std::f64::consts::PI * (i as f64 + 0.5) / NODES as f64).cos());
        let mut cheb = [[0.0; NODES]; NODES]; // cheb[m][i] = T_m(t_i)
        for i in 0..NODES {
            cheb[0][i] = 1.0;
            cheb[1][i] = ts[i];
            for m in 2..NODES {
                cheb[m][i] = 2.0 * ts[i] * cheb[m - 1][i] - cheb[m - 2][i];
            }
        }
        // The monomial coefficients of T_m: mono[m][j] (T_{m+1} = 2t T_m − T_{m−1}).
        let mut mono = [[0.0; NODES]; NODES];
        mono[0][0] = 1.0;
        mono[1][1] = 1.0;
        for m in 2..NODES {
            for j in 0..NODES {
                let shifted = if j > 0 { 2.0 * mono[m - 1][j - 1] } else { 0.0 };
                mono[m][j] = shifted - mono[m - 2][j];
            }
        }
        let mut coefficients = [[0.0; NODES]; PIECES];
        for (piece, a) in coefficients.iter_mut().enumerate() {
            let centre = x0 + (2 * piece + 1) as f64 * half;
            let ys: [f64; NODES] = std::array::from_fn(|i| g(centre + half * ts[i]));
            for m in 0..NODES {
                let weight = if m == 0 { 1.0 } else { 2.0 } / NODES as f64;
                let c = weight * (0..NODES).map(|i| ys[i] * cheb[m][i]).sum::<f64>();
                for (aj, bj) in a.iter_mut().zip(&mono[m]) {
                    *aj += c * bj;
                }
            }
        }
        Self {
            x0,
            scale: 1.0 / half,
            coefficients,
        }
    }

    /// The polynomial of the sub-interval holding `x` (the end ones beyond the range).
    #[inline(always)]
    fn eval(&self, x: f64) -> f64 {
        let u = (x - self.x0) * self.scale;
        // `u ≥ 0` in use; the cast saturates (and maps NaN to 0), the `min` keeps the last piece.
        let j = ((0.5 * u) as usize).min(PIECES - 1);
        let t = u - (2 * j + 1) as f64;
        let a = &self.coefficients[j];
        // Estrin's scheme.
        let t2 = t * t;
        let t4 = t2 * t2;
        let p01 = a[0] + a[1] * t;
        let p23 = a[2] + a[3] * t;
        let p45 = a[4] + a[5] * t;
        let p67 = a[6] + a[7] * t;
        (p01 + p23 * t2) + (p45 + p67 * t2) * t4
    }

    /// The derivative in `x` of [`Self::eval`] (of the same polynomial piece).
    #[inline(always)]
    fn slope(&self, x: f64) -> f64 {
        let u = (x - self.x0) * self.scale;
        let j = ((0.5 * u) as usize).min(PIECES - 1);
        let t = u - (2 * j + 1) as f64;
        let a = &self.coefficients[j];
        let mut d = 0.0;
        for k in (1..=DEGREE).rev() {
            d = d * t + k as f64 * a[k];
        }
        d * self.scale
    }
}

impl OrificeLaw {
    /// The law of a gas with gas constant `R` (J/(kg K)), ratio of specific heats `k` and the
    /// laminar band width `ε` (a fraction of the upstream pressure, `0 < ε ≤ 0.1`).
    pub fn new(
        gas_constant_j_kg_k: f64,
        specific_heat_ratio: f64,
        laminar_band: f64,
    ) -> Result<Self, PneumaticError> {
        let k = specific_heat_ratio;
        if !(k > 1.0 && k < 2.0) {
            return Err(PneumaticError::invalid(
                "specific_heat_ratio",
                k,
                "1 < k < 2",
            ));
        }
        if !(gas_constant_j_kg_k > 0.0 && gas_constant_j_kg_k.is_finite()) {
            return Err(PneumaticError::invalid(
                "gas_constant_j_kg_k",
                gas_constant_j_kg_k,
                "a positive number",
            ));
        }
        if !(laminar_band > 0.0 && laminar_band <= 0.1) {
            return Err(PneumaticError::invalid(
                "laminar_band",
                laminar_band,
                "0 < ε ≤ 0.1",
            ));
        }
        let r = gas_constant_j_kg_k;
        let c1 = (2.0 * k / ((k - 1.0) * r)).sqrt();
        let c2 = (k / (r * ((k + 1.0) / 2.0).powf((k + 1.0) / (k - 1.0)))).sqrt();
        let critical_ratio = (2.0 / (k + 1.0)).powf(k / (k - 1.0));
        // The smooth factors `g(r) = f(r)/√(1 − r)` and `h(q) = F(q)/√(q − 1) = √q g(1/q)`
        // evaluated without cancellation: with `a = (k−1)/k`, `1 − r^a = −expm1(a ln r)`.
        let a = (k - 1.0) / k;
        let c12 = c1 / c2;
        let g = |r: f64| {
            let l = (r - 1.0).ln_1p();
            c12 * (l / k).exp() * ((a * l).exp_m1() / (r - 1.0)).sqrt()
        };
        let h = |q: f64| {
            let l = (q - 1.0).ln_1p();
            c12 * (-l / k).exp() * q.sqrt() * (q * -(-a * l).exp_m1() / (q - 1.0)).sqrt()
        };
        let r_lam = 1.0 - laminar_band;
        let (q_lam, q_cr) = (1.0 / r_lam, 1.0 / critical_ratio);
        let mut law = Self {
            specific_heat_ratio: k,
            gas_constant_j_kg_k: r,
            c1,
            c2,
            critical_ratio,
            laminar_band,
            laminar_start_value: 0.0,
            laminar_slope: 0.0,
            laminar_upstream_ratio: q_lam,
            critical_upstream_ratio: q_cr,
            subsonic: Piecewise::fit(critical_ratio, r_lam, g),
            subsonic_upstream: Piecewise::fit(q_lam, q_cr, h),
        };
        // The laminar chord starts from the value the model law takes at `1 − ε`.
        law.laminar_start_value = law.subsonic_flow_function(r_lam);
        law.laminar_slope = law.laminar_start_value / laminar_band;
        Ok(law)
    }

    /// The critical pressure ratio `P_CR/P_u = (2/(k+1))^{k/(k−1)}` (Eq 13).
    pub fn critical_ratio(&self) -> f64 {
        self.critical_ratio
    }

    /// `C_2` of Eq 14, `√(kg K)/ (J)`-style units: `Ġ = C_d C_2 A P_u f/√T`.
    pub fn c2(&self) -> f64 {
        self.c2
    }

    /// `C_1` of Eq 14.
    pub fn c1(&self) -> f64 {
        self.c1
    }

    pub fn specific_heat_ratio(&self) -> f64 {
        self.specific_heat_ratio
    }

    pub fn gas_constant_j_kg_k(&self) -> f64 {
        self.gas_constant_j_kg_k
    }

    /// The laminar band width ε.
    pub fn laminar_band(&self) -> f64 {
        self.laminar_band
    }

    /// Eq 14's flow function without the laminar segment, for `0 ≤ r ≤ 1`, by the closed form
    /// (one `powf`): the reference the tables of [`Self::flow_function`] are tested against.
    pub fn isentropic_flow_function(&self, pressure_ratio: f64) -> f64 {
        let r = pressure_ratio.clamp(0.0, 1.0);
        if r <= self.critical_ratio {
            1.0
        } else {
            let k = self.specific_heat_ratio;
            // r^{(k−1)/k} = r / r^{1/k}.
            let a = r.powf(1.0 / k);
            let s = (1.0 - r / a).max(0.0);
            self.c1 / self.c2 * a * s.sqrt()
        }
    }

    /// The subsonic branch of Eq 14 on `r_cr < r ≤ 1 − ε`, as `√(1 − r) g(r)` (module doc).
    #[inline(always)]
    fn subsonic_flow_function(&self, r: f64) -> f64 {
        (1.0 - r).sqrt() * self.subsonic.eval(r)
    }

    /// The flow function `f(P_d/P_u)` used by the model, for `0 ≤ r ≤ 1` (clamped outside).
    #[inline(always)]
    pub fn flow_function(&self, pressure_ratio: f64) -> f64 {
        let r = pressure_ratio.clamp(0.0, 1.0);
        if r >= 1.0 - self.laminar_band {
            self.laminar_slope * (1.0 - r)
        } else if r <= self.critical_ratio {
            1.0
        } else {
            self.subsonic_flow_function(r)
        }
    }

    /// The flow function seen from the upstream side, `F(q) = q f(1/q)` for the ratio
    /// `q = P_u/P_d ≥ 1` (clamped below): the flow is `C_2 C_d A P_d F(P_u/P_d)/√T_u`, with no
    /// quotient by the upstream pressure. Laminar `S(q − 1)` for `q ≤ 1/(1 − ε)`, choked `q`
    /// for `q ≥ 1/r_cr`, and `√(q − 1) h(q)` between (module doc).
    #[inline(always)]
    pub fn upstream_flow_function(&self, upstream_ratio: f64) -> f64 {
        let q = upstream_ratio.max(1.0);
        if q <= self.laminar_upstream_ratio {
            self.laminar_slope * (q - 1.0)
        } else if q >= self.critical_upstream_ratio {
            q
        } else {
            (q - 1.0).sqrt() * self.subsonic_upstream.eval(q)
        }
    }

    /// `df/dr` of [`Self::flow_function`] as evaluated (the derivative of its piece: `−S` on the
    /// laminar segment, 0 where choked or clamped, the tabulated branch's otherwise), for the
    /// tangent equations of the gas ODE.
    #[inline(always)]
    pub fn flow_function_slope(&self, pressure_ratio: f64) -> f64 {
        let r = pressure_ratio;
        if !(0.0..=1.0).contains(&r) {
            0.0
        } else if r >= 1.0 - self.laminar_band {
            -self.laminar_slope
        } else if r <= self.critical_ratio {
            0.0
        } else {
            // f = √(1 − r) g(r).
            let w = (1.0 - r).sqrt();
            -0.5 * self.subsonic.eval(r) / w + w * self.subsonic.slope(r)
        }
    }

    /// `dF/dq` of [`Self::upstream_flow_function`] as evaluated (`S` laminar, 1 choked, 0 where
    /// clamped, the tabulated branch's otherwise).
    #[inline(always)]
    pub fn upstream_flow_function_slope(&self, upstream_ratio: f64) -> f64 {
        let q = upstream_ratio;
        if q < 1.0 {
            0.0
        } else if q <= self.laminar_upstream_ratio {
            self.laminar_slope
        } else if q >= self.critical_upstream_ratio {
            1.0
        } else {
            // F = √(q − 1) h(q).
            let w = (q - 1.0).sqrt();
            0.5 * self.subsonic_upstream.eval(q) / w + w * self.subsonic_upstream.slope(q)
        }
    }

    /// The largest `|df/dr|` of the model law: the laminar segment's slope `f(1−ε)/ε`.
    pub fn max_flow_function_slope(&self) -> f64 {
        self.laminar_slope
    }

    /// Signed mass flow (kg/s) from side a to side b through an orifice of effective area
    /// `C_d·A` (m²); each side's stagnation pressure (Pa) and temperature (K). The upstream
    /// side is the one with the higher pressure; its temperature sets the flow (Eq 14).
    #[inline]
    pub fn mass_flow_kg_s(
        &self,
        effective_area_m2: f64,
        pressure_a_pa: f64,
        temperature_a_k: f64,
        pressure_b_pa: f64,
        temperature_b_k: f64,
    ) -> f64 {
        self.mass_flow_sqrt_t_kg_s(
            effective_area_m2,
            pressure_a_pa,
            temperature_a_k.sqrt(),
            pressure_b_pa,
            temperature_b_k.sqrt(),
        )
    }

    /// [`Self::mass_flow_kg_s`] with the square roots of the two temperatures given instead of
    /// the temperatures (the same arithmetic, for callers that hold them fixed over many
    /// evaluations).
    #[inline(always)]
    pub fn mass_flow_sqrt_t_kg_s(
        &self,
        effective_area_m2: f64,
        pressure_a_pa: f64,
        sqrt_temperature_a: f64,
        pressure_b_pa: f64,
        sqrt_temperature_b: f64,
    ) -> f64 {
        if pressure_a_pa >= pressure_b_pa {
            if pressure_a_pa <= 0.0 {
                return 0.0;
            }
            self.forward_flow(
                effective_area_m2,
                pressure_a_pa,
                pressure_b_pa,
                sqrt_temperature_a,
            )
        } else {
            -self.forward_flow(
                effective_area_m2,
                pressure_b_pa,
                pressure_a_pa,
                sqrt_temperature_b,
            )
        }
    }

    /// `C_2 C_d A P_u f(P_d/P_u)/√T_u` for `P_u ≥ P_d`, `P_u > 0`.
    #[inline(always)]
    fn forward_flow(&self, area: f64, upstream_pa: f64, downstream_pa: f64, sqrt_tu: f64) -> f64 {
        self.c2 * area * upstream_pa * self.flow_function(downstream_pa / upstream_pa) / sqrt_tu
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R_N2: f64 = 296.8;
    const K: f64 = 1.4;

    fn law() -> OrificeLaw {
        OrificeLaw::new(R_N2, K, 0.005).expect("valid constants")
    }

    #[test]
    fn branches_of_eq14_meet_at_the_critical_ratio_with_unit_value_and_zero_slope() {
        // Paper Eq 13-14: both branches give f = 1 at P_d = P_CR (closed form: the product
        // (C1/C2) r_cr^{1/k} √(1 − r_cr^{(k−1)/k}) reduces to 1 algebraically).
        let l = law();
        let rc = l.critical_ratio();
        assert!((rc - 0.528_281_787_717_174_6).abs() < 1e-15, "r_cr = {rc}");
        let k = K;
        let unchoked = l.c1 / l.c2 * rc.powf(1.0 / k) * (1.0 - rc.powf((k - 1.0) / k)).sqrt();
        assert!(
            (unchoked - 1.0).abs() < 1e-12,
            "unchoked branch at r_cr = {unchoked}"
        );
        // Value continuity just either side.
        let h = 1e-9;
        assert!((l.flow_function(rc - h) - 1.0).abs() < 1e-12);
        assert!((l.flow_function(rc + h) - 1.0).abs() < 1e-12);
        // Slope: the isentropic branch has its maximum at r_cr, so the one-sided slope is 0
        // like the choked branch's (central difference of the branch formula ≈ 0).
        let d = 1e-5;
        let branch = |r: f64| l.c1 / l.c2 * r.powf(1.0 / k) * (1.0 - r.powf((k - 1.0) / k)).sqrt();
        let slope = (branch(rc + d) - branch(rc - d)) / (2.0 * d);
        assert!(slope.abs() < 1e-6, "slope at r_cr = {slope}");
    }

    #[test]
    fn choked_flow_matches_the_textbook_formula() {
        // Anderson, Modern Compressible Flow §5.4:
        // ṁ = C_d A P0 √(k/(R T0)) (2/(k+1))^{(k+1)/(2(k−1))}.
        let l = law();
        let (cd, a, p0, t0) = (0.8, 1.0e-6, 5.8767e6, 293.0);
        let textbook = cd
            * a
            * p0
            * (K / (R_N2 * t0)).sqrt()
            * (2.0 / (K + 1.0)).powf((K + 1.0) / (2.0 * (K - 1.0)));
        let got = l.mass_flow_kg_s(cd * a, p0, t0, 101_325.0, t0);
        assert!((got / textbook - 1.0).abs() < 1e-13, "{got} vs {textbook}");
        // 0.8 mm² effective of nitrogen at 58 atm, 293 K: ≈ 10.9 g/s.
        assert!((got - 0.010_92).abs() < 5e-5, "{got}");
    }

    #[test]
    fn unchoked_flow_matches_the_saint_venant_wantzel_formula() {
        // ṁ = C_d A P_u √( 2k/((k−1) R T) (r^{2/k} − r^{(k+1)/k}) ), the textbook subsonic
        // isentropic nozzle flow (Anderson §5.4), for r between r_cr and 1 − ε.
        let l = law();
        let (cd, a, pu, t) = (0.8, 1.0e-6, 2.0e6, 293.0);
        for r in [0.55_f64, 0.7, 0.9, 0.99] {
            let textbook = cd
                * a
                * pu
                * (2.0 * K / ((K - 1.0) * R_N2 * t) * (r.powf(2.0 / K) - r.powf((K + 1.0) / K)))
                    .sqrt();
            let got = l.mass_flow_kg_s(cd * a, pu, t, r * pu, t);
            assert!(
                (got / textbook - 1.0).abs() < 1e-12,
                "r = {r}: {got} vs {textbook}"
            );
        }
    }

    #[test]
    fn flow_vanishes_at_equal_pressures_and_is_monotone_in_the_ratio() {
        let l = law();
        assert_eq!(l.flow_function(1.0), 0.0);
        let mut prev = l.flow_function(0.0);
        assert_eq!(prev, 1.0);
        for i in 1..=20_000 {
            let f = l.flow_function(i as f64 / 20_000.0);
            assert!(
                f <= prev + 1e-15,
                "not monotone at r = {}",
                i as f64 / 20_000.0
            );
            prev = f;
        }
    }

    #[test]
    fn laminar_segment_is_continuous_and_its_slope_bounds_the_law() {
        let l = law();
        let r0 = 1.0 - l.laminar_band();
        let h = 1e-12;
        let left = l.flow_function(r0 - h);
        let right = l.flow_function(r0 + h);
        assert!((left - right).abs() < 1e-9, "{left} vs {right}");
        assert!(
            (l.laminar_start_value - 0.1457).abs() < 1e-3,
            "{}",
            l.laminar_start_value
        );
        // The chord slope is ≈ 2× the isentropic slope at 1 − ε (√(1−r) behaviour).
        let d = 1e-7;
        let iso_slope =
            (l.isentropic_flow_function(r0 - d) - l.isentropic_flow_function(r0 + d)) / (2.0 * d);
        let ratio = l.max_flow_function_slope() / iso_slope;
        assert!(
            (ratio - 2.0).abs() < 0.02,
            "chord/isentropic slope = {ratio}"
        );
        // Lipschitz: no finite-difference slope anywhere exceeds the bound.
        let s = l.max_flow_function_slope();
        for i in 0..10_000 {
            let r = i as f64 / 10_000.0;
            let fd = (l.flow_function(r) - l.flow_function(r + 1e-4)) / 1e-4;
            assert!(fd <= s * (1.0 + 1e-9), "slope {fd} > bound {s} at r = {r}");
        }
    }

    #[test]
    fn flow_function_slopes_equal_central_differences_of_the_law() {
        // Reference: the central difference (f(r + h) − f(r − h))/(2h) of the law's own values
        // (truncation ~h² f‴, round-off ~1e-16/h: ~1e-10 at h = 1e-6 where the law is smooth),
        // on every branch and for two laminar bands; not across a branch end or a Chebyshev
        // piece end, where the slope jumps.
        for eps in [0.005, 0.1] {
            let law = OrificeLaw::new(R_N2, K, eps).expect("valid");
            let h = 1e-6;
            let (r_cr, r_lam) = (law.critical_ratio(), 1.0 - eps);
            let (q_lam, q_cr) = (1.0 / r_lam, 1.0 / r_cr);
            let near_end = |x: f64, a: f64, b: f64| {
                let piece = (x - a) / (b - a) * 16.0;
                (x - a).abs() < 1e-4 || (x - b).abs() < 1e-4 || (piece - piece.round()).abs() < 1e-3
            };
            let mut checked = 0;
            for i in 1..400 {
                let r = i as f64 / 400.0;
                if near_end(r, r_cr, r_lam) {
                    continue;
                }
                let fd = (law.flow_function(r + h) - law.flow_function(r - h)) / (2.0 * h);
                let got = law.flow_function_slope(r);
                assert!(
                    (got - fd).abs() <= 1e-7 * (1.0 + fd.abs()),
                    "{eps} r {r}: {got} {fd}"
                );
                let q = 1.0 / r;
                if near_end(q, q_lam, q_cr) {
                    continue;
                }
                let hq = h * q;
                let fdq = (law.upstream_flow_function(q + hq) - law.upstream_flow_function(q - hq))
                    / (2.0 * hq);
                let got_q = law.upstream_flow_function_slope(q);
                assert!(
                    (got_q - fdq).abs() <= 1e-7 * (1.0 + fdq.abs()),
                    "{eps} q {q}: {got_q} {fdq}"
                );
                checked += 1;
            }
            assert!(checked > 300, "{checked}");
            assert_eq!(law.flow_function_slope(0.1), 0.0);
            assert_eq!(
                law.flow_function_slope(1.0 - 0.5 * eps),
                -law.max_flow_function_slope()
            );
            assert_eq!(law.upstream_flow_function_slope(10.0), 1.0);
        }
    }

    #[test]
    fn reverse_flow_is_antisymmetric() {
        let l = law();
        for (pa, pb) in [(3.0e6, 1.0e6), (1.0e5, 0.99e5), (5.0e6, 4.999e6)] {
            let fwd = l.mass_flow_kg_s(1e-6, pa, 293.0, pb, 293.0);
            let rev = l.mass_flow_kg_s(1e-6, pb, 293.0, pa, 293.0);
            assert!(fwd > 0.0);
            assert_eq!(fwd, -rev);
        }
        assert_eq!(l.mass_flow_kg_s(1e-6, 2e5, 293.0, 2e5, 293.0), 0.0);
    }

    #[test]
    fn tabulated_subsonic_branch_equals_the_closed_form_of_eq14() {
        // The subsonic branch of paper Eq 14, f(r) = (C_1/C_2) r^{1/k} √(1 − r^{(k−1)/k}),
        // against the piecewise polynomials the model evaluates: f(r) on [r_cr, 1 − ε] and
        // F(q) = q f(1/q) on [1/(1 − ε), 1/r_cr], for several gases and band widths. Two
        // references: the same closed form with `1 − r^{(k−1)/k} = −expm1(((k−1)/k) ln r)`
        // (no cancellation; bound 1e-14 relative), and the plain `powf` form of
        // `isentropic_flow_function`, which itself loses up to ~2e-13 to the cancellation in
        // `1 − r^{(k−1)/k}` near 1 − ε for k → 1 (bound 1e-12).
        let mut worst: f64 = 0.0;
        for k in [1.4, 1.3, 1.667, 1.1] {
            for eps in [0.005, 0.02, 0.1] {
                let l = OrificeLaw::new(R_N2, k, eps).expect("valid");
                let (rc, r1) = (l.critical_ratio(), 1.0 - eps);
                let c12 = l.c1 / l.c2;
                let accurate = |r: f64| {
                    let ln_r = (r - 1.0).ln_1p();
                    c12 * (ln_r / k).exp() * (-((k - 1.0) / k * ln_r).exp_m1()).sqrt()
                };
                let n = 20_000;
                for i in 1..n {
                    let r = rc + (r1 - rc) * i as f64 / n as f64;
                    let got = l.flow_function(r);
                    let e = (got / accurate(r) - 1.0).abs();
                    assert!(e < 1e-14, "k {k} ε {eps} r {r}: relative error {e:e}");
                    let e_pow = (got / l.isentropic_flow_function(r) - 1.0).abs();
                    assert!(e_pow < 1e-12, "k {k} ε {eps} r {r}: vs powf {e_pow:e}");
                    // From the upstream side at q = 1/r (the reference at the rounded 1/q).
                    let q = 1.0 / r;
                    let exact_up = q * accurate(1.0 / q);
                    let e_up = (l.upstream_flow_function(q) / exact_up - 1.0).abs();
                    assert!(e_up < 1e-14, "k {k} ε {eps} q {q}: relative error {e_up:e}");
                    worst = worst.max(e).max(e_up);
                }
                // The branches outside the tables: choked and laminar, from either side.
                assert_eq!(l.upstream_flow_function(1.5 / rc), 1.5 / rc);
                let q = 1.0 + 0.5 * eps;
                let laminar = q * l.flow_function(1.0 / q);
                assert!((l.upstream_flow_function(q) / laminar - 1.0).abs() < 1e-12);
                assert_eq!(l.upstream_flow_function(1.0), 0.0);
            }
        }
        println!("largest relative deviation from the closed form: {worst:e}");
    }

    #[test]
    fn invalid_constants_are_rejected() {
        assert!(OrificeLaw::new(R_N2, 1.0, 0.005).is_err());
        assert!(OrificeLaw::new(-1.0, 1.4, 0.005).is_err());
        assert!(OrificeLaw::new(R_N2, 1.4, 0.0).is_err());
        assert!(OrificeLaw::new(R_N2, 1.4, 0.5).is_err());
    }
}
