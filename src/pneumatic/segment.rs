//! The gas ODE over one segment of an actuator step — the valves fixed between two switch
//! instants — and its classical RK4 sub-step (the scheme is described in [`super::actuator`]).
//!
//! This is the innermost loop of the coupled simulation (four right-hand sides per sub-step,
//! two cylinders each), so everything constant over the segment is taken out of the right-hand
//! side (the actuator's [`super::actuator::StepConstants`], [`Segment::new`], and per sub-step):
//!
//! * the pitch path as a cubic in the local time, `θ(u) = a₀ + u(a₁ + u(a₂ + u a₃))` (the
//!   [`Motion`] is linear or cubic Hermite);
//! * per cylinder its volume slope `s_i Ā d` and the orifice factors `C_2 C_d A/√T_u` of its open
//!   valve and leak (for the isothermal gas `T = c/R` of each cylinder does not change, so no
//!   square root is left in the loop; Eq 14 with `√T_u` of the upstream side);
//! * per sub-step the volumes and their reciprocals at the three stage times, so the isothermal
//!   pressure is `c G (1/V)` and a flow out of a cylinder uses `F(P/P_atm)`
//!   ([`OrificeLaw::upstream_flow_function`]): no quotient is left on the stage's dependency
//!   chain;
//! * the supply pressure when the supply is infinite, and the laminar slope of the law.
//!
//! The isothermal and the polytropic gas get separate copies of the right-hand side (a const
//! parameter), and so does the paper's set-up (infinite supply, no leak, no friction in the
//! moment): neither carries the other's branches. Only the states the right-hand side reads
//! (`G`, `c`, `G_b`) get RK4 stage values; the quadratures (fill, vent, moment integral) are
//! advanced by the same RK4 sum. The results equal the term-by-term formulas of
//! [`super::cylinder`] and [`super::orifice`] up to round-off (a product is regrouped, a quotient
//! by a constant becomes a product, `P f(P_atm/P)` becomes `P_atm F(P/P_atm)`). Nothing
//! allocates.

use super::PneumaticError;
use super::actuator::{Motion, PneumaticActuator};
use super::cylinder::Valve;
use super::orifice::OrificeLaw;
use super::params::PneumaticParams;

/// Layout of the integrated vector.
pub(super) const N: usize = 10;
pub(super) const G0: usize = 0;
pub(super) const C0: usize = 2;
pub(super) const GB: usize = 4;
pub(super) const FILL0: usize = 5;
pub(super) const OUT0: usize = 7;
pub(super) const MINT: usize = 9;

/// The pitch path as a cubic in the local time `u` (seconds from the step start).
#[derive(Debug, Clone, Copy)]
struct Cubic([f64; 4]);

impl Cubic {
    fn of(motion: &Motion, dt: f64) -> Self {
        match *motion {
            Motion::Linear {
                pitch_start_rad: a,
                pitch_end_rad: b,
            } => Self([a, (b - a) / dt, 0.0, 0.0]),
            Motion::Hermite {
                pitch_start_rad: p0,
                rate_start_rad_s: v0,
                pitch_end_rad: p1,
                rate_end_rad_s: v1,
            } => {
                // θ(s) = p0 + Δt v0 s + (3Δp − Δt(2v0 + v1)) s² + (Δt(v0 + v1) − 2Δp) s³, s = u/Δt.
                let dp = p1 - p0;
                let c2 = (3.0 * dp - dt * (2.0 * v0 + v1)) / (dt * dt);
                let c3 = (dt * (v0 + v1) - 2.0 * dp) / (dt * dt * dt);
                Self([p0, v0, c2, c3])
            }
        }
    }

    /// `(θ, θ')` at `u`.
    #[inline(always)]
    fn at(&self, u: f64) -> (f64, f64) {
        let [a0, a1, a2, a3] = self.0;
        (
            a0 + u * (a1 + u * (a2 + u * a3)),
            a1 + u * (2.0 * a2 + u * (3.0 * a3)),
        )
    }
}

/// One cylinder's constants over a segment.
#[derive(Debug, Clone, Copy)]
struct Cylinder {
    valve: Valve,
    /// `dV/dθ = s_i Ā d`, m³/rad.
    volume_slope: f64,
    /// `C_2 C_d A` of the open valve, and of the seal leak.
    valve_factor: f64,
    leak_factor: f64,
    /// `1/√T` of the cylinder gas (isothermal only; the polytropic copy computes it).
    inv_sqrt_t: f64,
}

/// The pitch, rate and cylinder volumes at one stage time of a sub-step (shared by the two
/// middle stages).
#[derive(Debug, Clone, Copy)]
struct Stage {
    th: f64,
    rate: f64,
    v: [f64; 2],
    inv_v: [f64; 2],
}

/// The states the right-hand side reads (`G`, `c`, the bottle's `G_b`: indices `0..DYN`); the
/// rest are quadratures, which need no stage values.
const DYN: usize = 5;
const _: () = assert!(G0 + 2 <= DYN && C0 + 2 <= DYN && GB < DYN && FILL0 >= DYN);

/// The gas ODE of one segment.
pub(super) struct Segment<'a> {
    act: &'a PneumaticActuator,
    p: &'a PneumaticParams,
    law: &'a OrificeLaw,
    path: Cubic,
    cylinders: [Cylinder; 2],
    inv_sqrt_ts: f64,
    /// `1/P_s` of the infinite supply, and `1/P_atm`.
    inv_supply_pressure: f64,
    inv_atmospheric_pressure: f64,
    /// `R T_s/V_b` of a finite bottle (its pressure per kg), `None` for the infinite supply.
    bottle_pressure_per_kg: Option<f64>,
    isothermal: bool,
    /// The paper's set-up: infinite supply, no leak, and a hinge moment without friction (none,
    /// or left to the caller): the bottle, leak and friction terms are compiled out.
    plain: bool,
    /// `Ā d`.
    area_arm: f64,
    /// `+∞` (see [`Segment::rhs`]).
    mass_limit_kg: f64,
}

impl<'a> Segment<'a> {
    /// The segment from state `y` with the valves `valves`, along `motion` over the step `dt`.
    #[inline(always)]
    pub(super) fn new(
        act: &'a PneumaticActuator,
        motion: &Motion,
        dt: f64,
        valves: [Valve; 2],
        y: &[f64; N],
    ) -> Self {
        let p = act.params();
        let k = act.constants();
        let isothermal = k.isothermal;
        let cylinders = [0, 1].map(|i| Cylinder {
            valve: valves[i],
            volume_slope: k.volume_slope[i],
            valve_factor: match valves[i] {
                Valve::Fill => k.fill_factor,
                Valve::Vent => k.vent_factor,
            },
            leak_factor: k.leak_factor,
            inv_sqrt_t: if isothermal {
                1.0 / (y[C0 + i] / p.gas_constant_j_kg_k).sqrt()
            } else {
                f64::NAN
            },
        });
        Self {
            act,
            p,
            law: &p.law,
            path: Cubic::of(motion, dt),
            cylinders,
            inv_sqrt_ts: k.inv_sqrt_ts,
            inv_supply_pressure: k.inv_supply_pressure,
            inv_atmospheric_pressure: k.inv_atmospheric_pressure,
            bottle_pressure_per_kg: k.bottle_pressure_per_kg,
            isothermal,
            plain: k.plain,
            area_arm: k.area_arm,
            mass_limit_kg: k.mass_limit_kg,
        }
    }

    /// `n` classical RK4 sub-steps of length `h` from time `t` in the step starting at `t0`,
    /// with the right-hand side's copy fixed by the caller (`ISO`, `PLAIN` must be the
    /// segment's `isothermal` and `plain`).
    #[inline(always)]
    pub(super) fn integrate_as<const ISO: bool, const PLAIN: bool>(
        &self,
        y: &mut [f64; N],
        (t, t0): (f64, f64),
        h: f64,
        n: usize,
    ) -> Result<(), PneumaticError> {
        debug_assert!(ISO == self.isothermal && PLAIN == self.plain);
        let u = |j: usize| t + j as f64 * h - t0;
        for j in 0..n {
            self.rk4::<ISO, PLAIN>(y, u(j), h)?;
        }
        Ok(())
    }

    /// The path and the volumes at local time `u`.
    #[inline(always)]
    fn stage(&self, u: f64) -> Stage {
        let (th, rate) = self.path.at(u);
        let v = [0, 1].map(|i| self.p.mid_volume_m3 + self.cylinders[i].volume_slope * th);
        Stage {
            th,
            rate,
            v,
            inv_v: [1.0 / v[0], 1.0 / v[1]],
        }
    }

    /// The derivative of the integrated vector at a stage (`ISO`: `n = 1`; `PLAIN`: see
    /// [`Segment::plain`]).
    #[inline(always)]
    fn rhs<const ISO: bool, const PLAIN: bool>(
        &self,
        y: &[f64; DYN],
        s: &Stage,
    ) -> Result<[f64; N], PneumaticError> {
        let p = self.p;
        let law = self.law;
        let bottle = if PLAIN {
            None
        } else {
            self.bottle_pressure_per_kg
        };
        let (ps, inv_ps) = match bottle {
            None => (p.supply_pressure_pa, self.inv_supply_pressure),
            Some(k) => (y[GB] * k, 1.0 / (y[GB] * k)),
        };
        let p_atm = p.atmospheric_pressure_pa;
        let its = self.inv_sqrt_ts;
        let mut d = [0.0; N];
        let mut pr = [0.0; 2];
        for (i, cyl) in self.cylinders.iter().enumerate() {
            let g = y[G0 + i];
            // `0 < G < ∞` against a bound held in memory: written with the constant, the
            // optimizer turns the test into a bit-class test of some sixteen integer
            // instructions.
            if !(g > 0.0 && g < self.mass_limit_kg) {
                return Err(unphysical_mass(g));
            }
            let v = s.v[i];
            if v < p.minimum_volume_m3 || v.is_nan() {
                return Err(bottomed_out(p, i, s.th, v));
            }
            let c = y[C0 + i];
            // Eq 12 (`P = c ρ^n`) and the gas temperature `T = P V/(G R)`.
            // (The polytropic copy keeps the quotient: its `T_s − T` is a difference of nearby
            // numbers, and the term-by-term formula divides.)
            let rho = if ISO { g * s.inv_v[i] } else { g / v };
            let (pi, t, inv_sqrt_t) = if ISO {
                (c * rho, 0.0, cyl.inv_sqrt_t)
            } else {
                let pi = c * rho.powf(p.polytropic_exponent);
                let t = pi * v / (g * p.gas_constant_j_kg_k);
                (pi, t, 1.0 / t.sqrt())
            };
            pr[i] = pi;
            // `super::cylinder::flows` (signed Eq 14): fill positive in, vent and leak positive
            // out; the reverse branches are the rare backflows. A flow out of the cylinder is
            // `C_2 C_d A P_atm F(P/P_atm)/√T` (`OrificeLaw::upstream_flow_function`): no quotient
            // by the pressure on the dependency chain.
            let q = pi * self.inv_atmospheric_pressure;
            let out_of = |factor: f64| {
                if q >= 1.0 {
                    factor * p_atm * inv_sqrt_t * law.upstream_flow_function(q)
                } else {
                    -(factor * p_atm * its * law.flow_function(q))
                }
            };
            let (mut fill, mut vent) = (0.0, 0.0);
            match cyl.valve {
                Valve::Fill => {
                    let ratio = pi * inv_ps;
                    let m = if ps >= pi {
                        cyl.valve_factor * ps * its * law.flow_function(ratio)
                    } else {
                        -(cyl.valve_factor * ps * inv_sqrt_t * law.upstream_flow_function(ratio))
                    };
                    fill = if p.supply_backflow { m } else { m.max(0.0) };
                }
                Valve::Vent => vent = out_of(cyl.valve_factor),
            }
            let leak = if !PLAIN && cyl.leak_factor > 0.0 {
                out_of(cyl.leak_factor)
            } else {
                0.0
            };
            d[G0 + i] = fill - vent - leak;
            if !ISO {
                // `super::cylinder::polytropic_constant_rate`: inflow arrives at T_s.
                let inflow = fill.max(0.0) + (-vent).max(0.0) + (-leak).max(0.0);
                d[C0 + i] =
                    c * p.polytropic_exponent * inflow * (p.gas_temperature_k - t) / (g * t);
            }
            d[FILL0 + i] = fill;
            d[OUT0 + i] = vent + leak;
            if bottle.is_some() {
                d[GB] -= fill;
            }
        }
        d[MINT] = if PLAIN {
            // `PneumaticActuator::moment_from_pressures` without friction.
            let ad = self.area_arm;
            (pr[0] - p_atm) * ad - (pr[1] - p_atm) * ad
        } else {
            self.act.moment_from_pressures(pr, s.rate)
        };
        Ok(d)
    }

    /// One classical RK4 sub-step of length `h` from local time `u`. Only the states the
    /// right-hand side reads get stage values; every state is advanced by the same RK4 sum.
    #[inline(always)]
    fn rk4<const ISO: bool, const PLAIN: bool>(
        &self,
        y: &mut [f64; N],
        u: f64,
        h: f64,
    ) -> Result<(), PneumaticError> {
        let stage_state = |s: f64, k: &[f64; N]| {
            let mut o = [0.0; DYN];
            for j in 0..DYN {
                o[j] = if ISO && PLAIN && j != G0 && j != G0 + 1 {
                    y[j]
                } else {
                    y[j] + s * k[j]
                };
            }
            o
        };
        let s1 = self.stage(u);
        let s2 = self.stage(u + 0.5 * h);
        let s4 = self.stage(u + h);
        let mut y0 = [0.0; DYN];
        y0.copy_from_slice(&y[..DYN]);
        let k1 = self.rhs::<ISO, PLAIN>(&y0, &s1)?;
        let k2 = self.rhs::<ISO, PLAIN>(&stage_state(0.5 * h, &k1), &s2)?;
        let k3 = self.rhs::<ISO, PLAIN>(&stage_state(0.5 * h, &k2), &s2)?;
        let k4 = self.rhs::<ISO, PLAIN>(&stage_state(h, &k3), &s4)?;
        for j in 0..N {
            // With `ISO && PLAIN` the derivatives of `c` and `G_b` are zero: those states stay.
            if (ISO && PLAIN && (C0..C0 + 2).contains(&j)) || (PLAIN && j == GB) {
                continue;
            }
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        Ok(())
    }
}

/// Tangent inputs of a gas step: the two gas masses, then the Hermite path's `θ₀, θ'₀, θ₁, θ'₁`.
pub(super) const TANGENT_INPUTS: usize = 6;

/// The tangent of `(G₀, G₁, ∫M dt)` with respect to the [`TANGENT_INPUTS`].
pub(super) type GasTangent = [[f64; TANGENT_INPUTS]; 3];

impl Segment<'_> {
    /// `∂θ(u)/∂(θ₀, θ'₀, θ₁, θ'₁)` of the Hermite path over the step `dt` (the Hermite basis;
    /// the path of a [`Motion::Linear`] is not used by the tangent).
    #[inline(always)]
    fn path_basis(u: f64, dt: f64) -> [f64; 4] {
        let s = u / dt;
        let (s2, s3) = (s * s, s * s * s);
        [
            2.0 * s3 - 3.0 * s2 + 1.0,
            dt * (s3 - 2.0 * s2 + s),
            -2.0 * s3 + 3.0 * s2,
            dt * (s3 - s2),
        ]
    }

    /// The Jacobian of [`Self::rhs`] of the paper's set-up (`ISO && PLAIN`) in `(G₀, G₁)` and
    /// in the stage pitch: rows `Ġ₀, Ġ₁, M`; per row the two mass derivatives (each flow depends
    /// on its own cylinder only) and the pitch derivative. Mirrors the branches of `rhs`.
    #[inline(always)]
    fn rhs_jacobian_plain(&self, y: &[f64; DYN], s: &Stage) -> [[f64; 3]; 3] {
        let p = self.p;
        let law = self.law;
        let ps = p.supply_pressure_pa;
        let inv_ps = self.inv_supply_pressure;
        let its = self.inv_sqrt_ts;
        let ad = self.area_arm;
        let mut jac = [[0.0; 3]; 3];
        for (i, cyl) in self.cylinders.iter().enumerate() {
            let g = y[G0 + i];
            let c = y[C0 + i];
            let rho = g * s.inv_v[i];
            let pi = c * rho;
            // ∂P/∂G = c/V, ∂P/∂θ = −P (dV/dθ)/V.
            let dp_dg = c * s.inv_v[i];
            let dp_dth = -pi * s.inv_v[i] * cyl.volume_slope;
            let q = pi * self.inv_atmospheric_pressure;
            // ∂(net inflow)/∂P.
            let dflow = match cyl.valve {
                Valve::Fill => {
                    let ratio = pi * inv_ps;
                    let (m, dm) = if ps >= pi {
                        (
                            cyl.valve_factor * ps * its * law.flow_function(ratio),
                            cyl.valve_factor * its * law.flow_function_slope(ratio),
                        )
                    } else {
                        (
                            -(cyl.valve_factor
                                * ps
                                * cyl.inv_sqrt_t
                                * law.upstream_flow_function(ratio)),
                            -(cyl.valve_factor
                                * cyl.inv_sqrt_t
                                * law.upstream_flow_function_slope(ratio)),
                        )
                    };
                    if p.supply_backflow || m > 0.0 {
                        dm
                    } else {
                        0.0
                    }
                }
                Valve::Vent => {
                    // −∂(vent)/∂P.
                    if q >= 1.0 {
                        -(cyl.valve_factor * cyl.inv_sqrt_t * law.upstream_flow_function_slope(q))
                    } else {
                        cyl.valve_factor * its * law.flow_function_slope(q)
                    }
                }
            };
            jac[i][i] = dflow * dp_dg;
            jac[i][2] = dflow * dp_dth;
            let side = if i == 0 { ad } else { -ad };
            jac[2][i] = side * dp_dg;
            jac[2][2] += side * dp_dth;
        }
        jac
    }

    /// [`Self::integrate_as`]`::<true, true>` (the paper's set-up) with the tangent `tan` of
    /// `(G₀, G₁, ∫M dt)` carried along: the same primal operations in the same order (so `y`
    /// ends bit for bit as there), and the RK4 stages' derivatives by the chain rule through
    /// the stage states and the stage pitch (`dt` the whole step, for the path basis).
    #[inline(always)]
    pub(super) fn integrate_tangent_plain(
        &self,
        y: &mut [f64; N],
        tan: &mut GasTangent,
        (t, t0): (f64, f64),
        h: f64,
        n: usize,
        dt: f64,
    ) -> Result<(), PneumaticError> {
        debug_assert!(self.isothermal && self.plain);
        let u = |j: usize| t + j as f64 * h - t0;
        for j in 0..n {
            self.rk4_tangent_plain(y, tan, u(j), h, dt)?;
        }
        Ok(())
    }

    /// One RK4 sub-step of [`Self::rk4`]`::<true, true>` with its tangent.
    #[inline(always)]
    fn rk4_tangent_plain(
        &self,
        y: &mut [f64; N],
        tan: &mut GasTangent,
        u: f64,
        h: f64,
        dt: f64,
    ) -> Result<(), PneumaticError> {
        const M: usize = TANGENT_INPUTS;
        let stage_state = |s: f64, k: &[f64; N]| {
            let mut o = [0.0; DYN];
            for j in 0..DYN {
                o[j] = if j != G0 && j != G0 + 1 {
                    y[j]
                } else {
                    y[j] + s * k[j]
                };
            }
            o
        };
        let s1 = self.stage(u);
        let s2 = self.stage(u + 0.5 * h);
        let s4 = self.stage(u + h);
        // ∂θ/∂inputs at the three stage times (zero in the two mass inputs).
        let dth = |uu: f64| {
            let b = Self::path_basis(uu, dt);
            [0.0, 0.0, b[0], b[1], b[2], b[3]]
        };
        let (dth1, dth2, dth4) = (dth(u), dth(u + 0.5 * h), dth(u + h));
        // The stage derivative's tangent from the stage state's (rows G₀, G₁) and pitch's.
        let dk = |jac: [[f64; 3]; 3], dy: &[[f64; M]; 2], dth: &[f64; M]| {
            let mut o = [[0.0; M]; 3];
            for (r, row) in o.iter_mut().enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = jac[r][0] * dy[0][c] + jac[r][1] * dy[1][c] + jac[r][2] * dth[c];
                }
            }
            o
        };
        let stage_tangent = |s: f64, d: &[[f64; M]; 3]| {
            let mut o = [[0.0; M]; 2];
            for r in 0..2 {
                for c in 0..M {
                    o[r][c] = tan[r][c] + s * d[r][c];
                }
            }
            o
        };
        let mut y0 = [0.0; DYN];
        y0.copy_from_slice(&y[..DYN]);
        let t0 = [tan[0], tan[1]];
        let k1 = self.rhs::<true, true>(&y0, &s1)?;
        let d1 = dk(self.rhs_jacobian_plain(&y0, &s1), &t0, &dth1);
        let y2 = stage_state(0.5 * h, &k1);
        let k2 = self.rhs::<true, true>(&y2, &s2)?;
        let d2 = dk(
            self.rhs_jacobian_plain(&y2, &s2),
            &stage_tangent(0.5 * h, &d1),
            &dth2,
        );
        let y3 = stage_state(0.5 * h, &k2);
        let k3 = self.rhs::<true, true>(&y3, &s2)?;
        let d3 = dk(
            self.rhs_jacobian_plain(&y3, &s2),
            &stage_tangent(0.5 * h, &d2),
            &dth2,
        );
        let y4 = stage_state(h, &k3);
        let k4 = self.rhs::<true, true>(&y4, &s4)?;
        let d4 = dk(
            self.rhs_jacobian_plain(&y4, &s4),
            &stage_tangent(h, &d3),
            &dth4,
        );
        for j in 0..N {
            if (C0..C0 + 2).contains(&j) || j == GB {
                continue;
            }
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        for (r, row) in tan.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v += h / 6.0 * (d1[r][c] + 2.0 * d2[r][c] + 2.0 * d3[r][c] + d4[r][c]);
            }
        }
        Ok(())
    }
}

#[cold]
fn unphysical_mass(g: f64) -> PneumaticError {
    PneumaticError::UnphysicalState {
        what: "gas_mass_kg",
        value: g,
    }
}

#[cold]
fn bottomed_out(p: &PneumaticParams, cylinder: usize, pitch_rad: f64, v: f64) -> PneumaticError {
    PneumaticError::PistonBottomedOut {
        cylinder,
        pitch_rad,
        volume_m3: v,
        minimum_m3: p.minimum_volume_m3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pneumatic::cylinder::{self, flows, polytropic_constant_rate, pressure_pa};
    use crate::pneumatic::params::{PneumaticOptions, test_spec};

    /// The right-hand side written term by term from [`super::super::cylinder`] (Eq 12, Eq 14
    /// through `flows`, the polytropic rate) and the Hermite path of [`Motion::at`].
    fn reference(act: &PneumaticActuator, y: &[f64; N], th: f64, valves: [Valve; 2]) -> [f64; N] {
        let p = act.params();
        let (n, r) = (p.polytropic_exponent, p.gas_constant_j_kg_k);
        let ps = p
            .supply_bottle_volume_m3
            .map_or(p.supply_pressure_pa, |vb| {
                y[GB] * r * p.gas_temperature_k / vb
            });
        let mut d = [0.0; N];
        let mut pr = [0.0; 2];
        for i in 0..2 {
            let v = cylinder::volume_m3(p, i, th).expect("volume");
            pr[i] = pressure_pa(n, y[G0 + i], y[C0 + i], v);
            let t = pr[i] * v / (y[G0 + i] * r);
            let f = flows(p, valves[i], pr[i], t, ps);
            d[G0 + i] = f.net_in_kg_s();
            d[C0 + i] = polytropic_constant_rate(p, y[G0 + i], y[C0 + i], t, &f);
            d[FILL0 + i] = f.fill_kg_s;
            d[OUT0 + i] = f.vent_kg_s + f.leak_kg_s;
            if p.supply_bottle_volume_m3.is_some() {
                d[GB] -= f.fill_kg_s;
            }
        }
        d[MINT] = act.moment_from_pressures(pr, 0.0);
        d
    }

    #[test]
    fn hoisted_right_hand_side_equals_the_term_by_term_formulas() {
        let base = PneumaticOptions::default();
        let variants = [
            base,
            PneumaticOptions {
                polytropic_exponent: 1.4,
                ..base
            },
            PneumaticOptions {
                polytropic_exponent: 1.2,
                leak_effective_area_m2: 2e-8,
                supply_bottle_volume_m3: Some(5e-5),
                supply_backflow: false,
                ..base
            },
        ];
        for options in variants {
            let act = PneumaticActuator::from_spec(&test_spec(), options, Some(0.4)).expect("ok");
            let p = *act.params();
            let dt = 1e-4;
            let motion = Motion::Hermite {
                pitch_start_rad: 0.01,
                rate_start_rad_s: 2.0,
                pitch_end_rad: 0.0103,
                rate_end_rad_s: 3.5,
            };
            // Pressures across every regime: reverse flow, choked, subsonic, laminar band.
            let mut pairs = Vec::new();
            let fill_ratios = [0.2, 0.5, 0.7, 0.9, 0.997, 1.0, 1.2];
            let vent_ratios = [10.0, 3.0, 1.9, 1.5, 1.002, 1.0, 0.5];
            for (&ratio, &over) in fill_ratios.iter().zip(&vent_ratios) {
                let p0 = ratio * p.supply_pressure_pa;
                let p1 = over * p.atmospheric_pressure_pa;
                for valves in [[Valve::Fill, Valve::Vent], [Valve::Vent, Valve::Fill]] {
                    let s = act.state_at_pressures([p0, p1], 0.01).expect("state");
                    let mut y = [0.0; N];
                    y[G0..G0 + 2].copy_from_slice(&s.gas_mass_kg);
                    // A warmer gas in cylinder 1 (index 0) for the polytropic copies.
                    y[C0] = s.polytropic_constant[0]
                        * if options.polytropic_exponent == 1.0 {
                            1.0
                        } else {
                            1.1
                        };
                    y[C0 + 1] = s.polytropic_constant[1];
                    y[GB] = 0.8 * s.supply_gas_mass_kg;
                    let seg = Segment::new(&act, &motion, dt, valves, &y);
                    for u in [0.0, 0.3 * dt, dt] {
                        let (th, rate) = motion.at(u, dt);
                        let (th_c, rate_c) = seg.path.at(u);
                        assert!((th_c - th).abs() < 1e-15 && (rate_c - rate).abs() < 1e-12);
                        let stage = Stage {
                            rate: 0.0,
                            ..seg.stage(u)
                        };
                        let mut y_dyn = [0.0; DYN];
                        y_dyn.copy_from_slice(&y[..DYN]);
                        let got = match (seg.isothermal, seg.plain) {
                            (true, true) => seg.rhs::<true, true>(&y_dyn, &stage),
                            (true, false) => seg.rhs::<true, false>(&y_dyn, &stage),
                            (false, true) => seg.rhs::<false, true>(&y_dyn, &stage),
                            (false, false) => seg.rhs::<false, false>(&y_dyn, &stage),
                        }
                        .expect("rhs");
                        let want = reference(&act, &y, th, valves);
                        pairs.push((got, want, format!("ratio {ratio} {valves:?} u {u}")));
                    }
                }
            }
            // Round-off only, relative to each value and to its component's scale (the
            // laminar segment `f = S(1 − r)` amplifies the ratio's round-off by 1/(1 − r), and
            // at equal pressures the flow is round-off itself).
            let mut scale = [0.0f64; N];
            for (_, want, _) in &pairs {
                for j in 0..N {
                    scale[j] = scale[j].max(want[j].abs());
                }
            }
            for (got, want, case) in &pairs {
                for j in 0..N {
                    let tol = 1e-12 * want[j].abs() + 1e-14 * scale[j];
                    assert!(
                        (got[j] - want[j]).abs() <= tol,
                        "{options:?} {case}: [{j}] {} vs {}",
                        got[j],
                        want[j]
                    );
                }
            }
        }
    }
}
