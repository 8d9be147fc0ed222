//! One cylinder: geometry, equation of state (Eq 12) and the gas ODE with its valve (Eq 14).
//!
//! **Geometry.** Cylinder `i = 0` pushes positive pitch and grows with θ, cylinder 1 the
//! opposite: `V_i = V0 + s_i Ā d θ`, `s_0 = +1`, `s_1 = −1`, `V0` the mid-stroke volume with the
//! dead volume. A volume below the minimum (a fraction of `V0`) is an error: the piston has
//! bottomed out and the model does not describe the stop.
//!
//! **Gas state.** Each cylinder carries its gas mass `G` and the polytropic constant
//! `c = P/ρ^n` (`ρ = G/V`), so `P = c (G/V)^n`. For the paper's isothermal gas (`n = 1`)
//! `c = R T` is constant and `P = G R T / V` is Eq 12. For `n > 1` this is the polytropic
//! charging/discharging model of Richer & Hurmuzlu (2000, Eq 8-9 with `α_in = α_out = n`):
//!
//! `Ṗ = (n R / V)(T_s ṁ_in − T ṁ_out) − n P V̇/V`,
//!
//! which for `n = k` is the exact energy balance of an adiabatic control volume (inflow at the
//! supply stagnation temperature `T_s`, outflow at the cylinder temperature `T = P V/(G R)`).
//! Rewritten for `(G, c)` the volume rate and the outflow drop out:
//!
//! `Ġ = ṁ_in − ṁ_out`,  `ċ = c n Σ_in ṁ_in (T_in − T) / (G T)`,
//!
//! i.e. outflow and piston motion are isentropic for the gas left in the cylinder, and only
//! inflow at a different temperature changes `c`. At frozen `(G, c)` the pressure responds to
//! volume as `∂P/∂V = −n P/V` — the polytropic stiffness of Eq 17.
//!
//! **Valve.** Filling: `P_u = P_s`, `P_d = P` through the fill orifice; venting: `P_u = P`,
//! `P_d = P_atm` through the vent orifice (the paper). A reverse pressure difference reverses the
//! flow (signed Eq 14); through the fill valve this is gas returning to the supply, which
//! [`super::PneumaticOptions::supply_backflow`]` = false` blocks (a check valve). Gas entering
//! from the ambient (vent or leak backflow) is taken at the gas temperature `T_s`. Seal leakage
//! is an always-open orifice to the ambient.

use super::PneumaticError;
use super::params::PneumaticParams;

/// Position of a two-position solenoid valve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Valve {
    /// Open to the supply through the fill orifice.
    Fill,
    /// Open to the ambient through the vent orifice.
    Vent,
}

/// `s_i` of the cylinder at array index `cylinder`: +1 for cylinder 1 (index 0, pushes
/// positive pitch), −1 for cylinder 2 (index 1); [`super::duty::Cylinder`].
pub fn side(cylinder: usize) -> f64 {
    if cylinder == 0 { 1.0 } else { -1.0 }
}

/// The volume of cylinder `i` at pitch θ (rad), or an error if the piston bottomed out.
#[inline]
pub fn volume_m3(
    p: &PneumaticParams,
    cylinder: usize,
    pitch_rad: f64,
) -> Result<f64, PneumaticError> {
    let v = p.mid_volume_m3 + side(cylinder) * p.piston_area_m2 * p.arm_m * pitch_rad;
    if v >= p.minimum_volume_m3 {
        Ok(v)
    } else {
        Err(PneumaticError::PistonBottomedOut {
            cylinder,
            pitch_rad,
            volume_m3: v,
            minimum_m3: p.minimum_volume_m3,
        })
    }
}

/// `P = c (G/V)^n` (Eq 12 for `n = 1`).
#[inline]
pub fn pressure_pa(n: f64, gas_mass_kg: f64, polytropic_constant: f64, volume_m3: f64) -> f64 {
    let rho = gas_mass_kg / volume_m3;
    if n == 1.0 {
        polytropic_constant * rho
    } else {
        polytropic_constant * rho.powf(n)
    }
}

/// The polytropic constant `c = P/ρ^n` of gas at pressure P and temperature T.
pub fn polytropic_constant(p: &PneumaticParams, pressure_pa: f64, temperature_k: f64) -> f64 {
    let rho = pressure_pa / (p.gas_constant_j_kg_k * temperature_k);
    pressure_pa / rho.powf(p.polytropic_exponent)
}

/// The mass flows of one cylinder, kg/s: fill positive *into* the cylinder, vent and leak
/// positive *out* to the ambient.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CylinderFlows {
    pub fill_kg_s: f64,
    pub vent_kg_s: f64,
    pub leak_kg_s: f64,
}

impl CylinderFlows {
    pub fn net_in_kg_s(&self) -> f64 {
        self.fill_kg_s - self.vent_kg_s - self.leak_kg_s
    }
}

/// The flows of a cylinder at pressure P and temperature T with the given valve and supply
/// pressure (Eq 14 with the paper's up/downstream assignment).
pub fn flows(
    p: &PneumaticParams,
    valve: Valve,
    pressure_pa: f64,
    temperature_k: f64,
    supply_pressure_pa: f64,
) -> CylinderFlows {
    flows_sqrt_t(
        p,
        valve,
        pressure_pa,
        temperature_k.sqrt(),
        p.gas_temperature_k.sqrt(),
        supply_pressure_pa,
    )
}

/// [`flows`] with the square roots of the cylinder temperature and of the supply/ambient
/// temperature `T_s` given (the same arithmetic; the step integrator holds them over a segment).
#[inline(always)]
pub fn flows_sqrt_t(
    p: &PneumaticParams,
    valve: Valve,
    pressure_pa: f64,
    sqrt_temperature: f64,
    sqrt_gas_temperature: f64,
    supply_pressure_pa: f64,
) -> CylinderFlows {
    let law = &p.law;
    let sqrt_ts = sqrt_gas_temperature;
    let p_atm = p.atmospheric_pressure_pa;
    let mut f = CylinderFlows::default();
    match valve {
        Valve::Fill => {
            let m = law.mass_flow_sqrt_t_kg_s(
                p.fill_effective_area_m2,
                supply_pressure_pa,
                sqrt_ts,
                pressure_pa,
                sqrt_temperature,
            );
            f.fill_kg_s = if p.supply_backflow { m } else { m.max(0.0) };
        }
        Valve::Vent => {
            f.vent_kg_s = law.mass_flow_sqrt_t_kg_s(
                p.vent_effective_area_m2,
                pressure_pa,
                sqrt_temperature,
                p_atm,
                sqrt_ts,
            );
        }
    }
    if p.leak_effective_area_m2 > 0.0 {
        f.leak_kg_s = law.mass_flow_sqrt_t_kg_s(
            p.leak_effective_area_m2,
            pressure_pa,
            sqrt_temperature,
            p_atm,
            sqrt_ts,
        );
    }
    f
}

/// `ċ` of the polytropic constant (module doc); zero for the isothermal gas.
pub fn polytropic_constant_rate(
    p: &PneumaticParams,
    gas_mass_kg: f64,
    polytropic_constant: f64,
    temperature_k: f64,
    flows: &CylinderFlows,
) -> f64 {
    let n = p.polytropic_exponent;
    if n == 1.0 {
        return 0.0;
    }
    // Every inflow (fill forward, vent or leak backflow) arrives at the gas temperature T_s.
    let inflow =
        flows.fill_kg_s.max(0.0) + (-flows.vent_kg_s).max(0.0) + (-flows.leak_kg_s).max(0.0);
    polytropic_constant * n * inflow * (p.gas_temperature_k - temperature_k)
        / (gas_mass_kg * temperature_k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pneumatic::params::{PneumaticOptions, test_spec};

    fn params(n: f64) -> PneumaticParams {
        let o = PneumaticOptions {
            polytropic_exponent: n,
            ..Default::default()
        };
        PneumaticParams::from_spec(&test_spec(), o).expect("valid")
    }

    #[test]
    fn volumes_move_in_opposite_directions_and_bottoming_out_is_an_error() {
        let p = params(1.0);
        let dv = 1.1e-4 * 0.03 * 0.1;
        assert!((volume_m3(&p, 0, 0.1).unwrap() - (2e-6 + dv)).abs() < 1e-18);
        assert!((volume_m3(&p, 1, 0.1).unwrap() - (2e-6 - dv)).abs() < 1e-18);
        // Ā d θ = V0 at θ = 0.606 rad: far past the 5 % minimum.
        let e = volume_m3(&p, 1, 0.6).unwrap_err();
        assert!(
            matches!(e, PneumaticError::PistonBottomedOut { cylinder: 1, .. }),
            "{e}"
        );
    }

    #[test]
    fn isothermal_pressure_is_the_ideal_gas_law() {
        // Paper Eq 12: P V = G R T.
        let p = params(1.0);
        let c = polytropic_constant(&p, 1e5, 293.0);
        assert!((c - p.gas_constant_j_kg_k * 293.0).abs() < 1e-12 * c);
        let g = 1e5 * 2e-6 / (p.gas_constant_j_kg_k * 293.0);
        assert!((pressure_pa(1.0, g, c, 2e-6) - 1e5).abs() < 1e-9);
    }

    #[test]
    fn adiabatic_charging_of_a_rigid_tank_matches_the_energy_balance() {
        // Cengel & Boles, Thermodynamics, §5-5 (charging a rigid tank from a supply line):
        // m2 cv T2 = m1 cv T1 + (m2 − m1) cp T_line ⇒ T2 = (m1 T1 + (m2 − m1) k T_line)/m2
        // (T2 → k T_line for an evacuated tank).
        let k = 1.4;
        let p = params(k);
        let v = 2e-6;
        let (t_s, r) = (293.0, p.gas_constant_j_kg_k);
        let p1 = 35_652.0;
        let m1 = p1 * v / (r * t_s);
        let mut g = m1;
        let mut c = polytropic_constant(&p, p1, t_s);
        let ps = p.supply_pressure_pa;
        let rhs = |g: f64, c: f64| {
            let pr = pressure_pa(k, g, c, v);
            let t = pr * v / (g * r);
            let f = flows(&p, Valve::Fill, pr, t, ps);
            (f.net_in_kg_s(), polytropic_constant_rate(&p, g, c, t, &f))
        };
        let h = 2e-6;
        for _ in 0..2500 {
            let (a1, b1) = rhs(g, c);
            let (a2, b2) = rhs(g + 0.5 * h * a1, c + 0.5 * h * b1);
            let (a3, b3) = rhs(g + 0.5 * h * a2, c + 0.5 * h * b2);
            let (a4, b4) = rhs(g + h * a3, c + h * b3);
            g += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            c += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        }
        let pr = pressure_pa(k, g, c, v);
        let t2 = pr * v / (g * r);
        let expected = (m1 * t_s + (g - m1) * k * t_s) / g;
        assert!(pr > 0.3 * ps, "charged to {pr} Pa");
        assert!(
            (t2 / expected - 1.0).abs() < 1e-9,
            "T2 = {t2}, energy balance {expected}"
        );
    }

    #[test]
    fn check_valve_blocks_backflow_into_the_supply() {
        let p = params(1.0);
        let over = 1.2 * p.supply_pressure_pa;
        let plain = flows(&p, Valve::Fill, over, 293.0, p.supply_pressure_pa);
        assert!(
            plain.fill_kg_s < 0.0,
            "a plain orifice returns gas to the supply"
        );
        let mut q = p;
        q.supply_backflow = false;
        let checked = flows(&q, Valve::Fill, over, 293.0, q.supply_pressure_pa);
        assert_eq!(checked.fill_kg_s, 0.0);
    }
}
