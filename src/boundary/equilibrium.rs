//! DC = 0: no pulse. Both cylinders vent, the fin rests at `θ = 0` with both cylinders at
//! `P_atm`, and the boundary is the linear stability of that equilibrium of the coupled fin–gas
//! system (issue 13): the eigenvalues of the Jacobian `J` of the coupled right-hand side, gas
//! states included,
//!
//! ```text
//!   ẋ = A x + B M(m, θ),          θ = C_θ x                 (Eq 9, the hinge moment of Eq 15)
//!   ṁᵢ = qᵢ(mᵢ, θ)                (vent orifice, Eq 13-14, Pᵢ = mᵢ R T / Vᵢ(θ), Eq 11-12)
//!
//!   J = | A + B M_θ C_θ    B M_m |
//!       | q_θ C_θ          q_m   |
//! ```
//!
//! with the scalar derivatives `M_θ` (the gas spring at frozen mass, −Σ d²Ā² Pᵢ/Vᵢ), `M_m`,
//! `q_θ`, `q_m` by central differences of the actuator's own functions (the vent flow at zero
//! pressure drop is on the laminar segment of its law, so they are smooth). The growth rate is
//! `max Re λ(J)`, bisected on the velocity like the other criteria ([`super::bisect`]).
//! Verified against the Floquet multipliers of the exact one-cycle map at DC 0, `μ = e^{λ T_p}`
//! (`tests/cli_outcomes.rs`).

use faer::Mat;
use serde::Serialize;

use super::bisect::{Sample, bracket_and_bisect};
use crate::pneumatic::cylinder;
use crate::simulate::{DutyCommand, SimulationError, SimulationOptions, setup};
use crate::system::AeroelasticSystem;

/// Errors of the equilibrium criterion.
#[derive(Debug, thiserror::Error)]
pub enum EquilibriumError {
    #[error("simulation set-up: {0}")]
    Simulation(#[from] SimulationError),
    #[error("aeroelastic system: {0}")]
    System(#[from] crate::system::SystemError),
    #[error("pneumatic actuator: {0}")]
    Pneumatic(#[from] crate::pneumatic::PneumaticError),
    #[error("eigenvalues of the coupled Jacobian at {velocity_m_s} m/s did not converge")]
    Eigen { velocity_m_s: f64 },
}

/// The least stable eigenvalue of the vented equilibrium at one velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EquilibriumPoint {
    pub velocity_m_s: f64,
    /// `max Re λ`, 1/s (positive: unstable).
    pub growth_rate_per_s: f64,
    /// `|Im λ| / 2π` of that eigenvalue, Hz.
    pub frequency_hz: f64,
}

/// The coupled Jacobian at the vented equilibrium (state `[x, m₁, m₂]`, `x` the structural
/// and aerodynamic state of the time simulation).
pub fn vented_jacobian(
    sys: &AeroelasticSystem,
    u: f64,
    simulation: &SimulationOptions,
) -> Result<Mat<f64>, EquilibriumError> {
    let options = SimulationOptions {
        friction: false,
        ..simulation.clone()
    };
    let coupled = setup(
        sys,
        u,
        &DutyCommand::step(0.0).map_err(crate::simulate::SimulationError::from)?,
        options,
    )?;
    let act = coupled.actuator();
    let ss = sys.time_state_space(u)?;
    let n2 = ss.a.nrows();
    let gas0 = act.initial_state(0.0)?;
    let p = act.params();
    let valves = act.valves(0.0);
    let moment = |m: [f64; 2], th: f64| -> Result<f64, EquilibriumError> {
        let mut g = gas0;
        g.gas_mass_kg = m;
        Ok(act.pressure_moment_nm(&g, th)?)
    };
    let rate = |i: usize, m: [f64; 2], th: f64| -> Result<f64, EquilibriumError> {
        let mut g = gas0;
        g.gas_mass_kg = m;
        let pr = act.pressures_pa(&g, th)?;
        let f = cylinder::flows(
            p,
            valves[i],
            pr[i],
            p.gas_temperature_k,
            act.supply_pressure_pa(&g),
        );
        Ok(f.net_in_kg_s())
    };
    let m0 = gas0.gas_mass_kg;
    let h_th = 1e-7;
    let dm = |i: usize| 1e-6 * m0[i];
    let with = |i: usize, d: f64| {
        let mut m = m0;
        m[i] += d;
        m
    };
    let m_th = (moment(m0, h_th)? - moment(m0, -h_th)?) / (2.0 * h_th);
    let mut m_m = [0.0; 2];
    let mut q_th = [0.0; 2];
    let mut q_m = [0.0; 2];
    for i in 0..2 {
        m_m[i] = (moment(with(i, dm(i)), 0.0)? - moment(with(i, -dm(i)), 0.0)?) / (2.0 * dm(i));
        q_th[i] = (rate(i, m0, h_th)? - rate(i, m0, -h_th)?) / (2.0 * h_th);
        q_m[i] = (rate(i, with(i, dm(i)), 0.0)? - rate(i, with(i, -dm(i)), 0.0)?) / (2.0 * dm(i));
    }
    let c = |j: usize| ss.c[(0, j)];
    let b = |i: usize| ss.b[(i, 0)];
    Ok(Mat::from_fn(n2 + 2, n2 + 2, |i, j| {
        match (i < n2, j < n2) {
            (true, true) => ss.a[(i, j)] + b(i) * m_th * c(j),
            (true, false) => b(i) * m_m[j - n2],
            (false, true) => q_th[i - n2] * c(j),
            (false, false) => {
                if i == j {
                    q_m[i - n2]
                } else {
                    0.0
                }
            }
        }
    }))
}

/// The least stable eigenvalue of the vented equilibrium at `u`.
pub fn vented_stability(
    sys: &AeroelasticSystem,
    u: f64,
    simulation: &SimulationOptions,
) -> Result<EquilibriumPoint, EquilibriumError> {
    let mut j = vented_jacobian(sys, u, simulation)?;
    // A free-free structure's neutral translations (invariant under the coupled Jacobian, which
    // sees the structure through its outputs only) carry eigenvalues 0 that are no instability:
    // the spectrum is the quotient's, `Qᵀ J Q` with Q an orthonormal basis of their complement.
    let neutral = sys.time_state_space(u)?.neutral_directions();
    if !neutral.is_empty() {
        let m = j.nrows();
        let d = neutral.len();
        // P = I − W Wᵀ has m − d unit singular values; their vectors span the complement.
        let p = Mat::from_fn(m, m, |r, c| {
            let w: f64 = neutral
                .iter()
                .map(|v| v.get(r).copied().unwrap_or(0.0) * v.get(c).copied().unwrap_or(0.0))
                .sum();
            f64::from(u8::from(r == c)) - w
        });
        let svd = p
            .thin_svd()
            .map_err(|_| EquilibriumError::Eigen { velocity_m_s: u })?;
        let q = Mat::from_fn(m, m - d, |r, c| svd.U()[(r, c)]);
        j = q.transpose() * &j * &q;
    }
    let ev = j
        .eigenvalues()
        .map_err(|_| EquilibriumError::Eigen { velocity_m_s: u })?;
    let top = ev
        .iter()
        .max_by(|a, b| {
            a.re.total_cmp(&b.re)
                .then(a.im.abs().total_cmp(&b.im.abs()))
        })
        .ok_or(EquilibriumError::Eigen { velocity_m_s: u })?;
    Ok(EquilibriumPoint {
        velocity_m_s: u,
        growth_rate_per_s: top.re,
        frequency_hz: top.im.abs() / std::f64::consts::TAU,
    })
}

/// The DC-0 boundary: `max Re λ` of the vented equilibrium crosses zero.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EquilibriumBoundary {
    pub flutter_velocity_m_s: Option<f64>,
    /// Frequency of the critical eigenvalue at the stable end of the bracket, Hz.
    pub frequency_hz: Option<f64>,
    pub bracket_m_s: Option<(f64, f64)>,
    pub at_sweep_start: bool,
    pub unstable_from_m_s: Option<f64>,
    pub evaluations: Vec<EquilibriumPoint>,
}

/// Coarse steps from `start` until unstable, then bisection to `tolerance`, m/s.
pub fn vented_boundary(
    sys: &AeroelasticSystem,
    start: f64,
    max: f64,
    step: f64,
    tolerance: f64,
    simulation: &SimulationOptions,
) -> Result<EquilibriumBoundary, EquilibriumError> {
    let mut evals = Vec::new();
    let c = bracket_and_bisect(start, max, step, tolerance, |u| {
        let e = vented_stability(sys, u, simulation)?;
        evals.push(e);
        Ok::<_, EquilibriumError>(Sample::Growth(e.growth_rate_per_s))
    })?;
    let frequency_hz = c.bracket_m_s.and_then(|(a, _)| {
        evals
            .iter()
            .rev()
            .find(|e| e.velocity_m_s == a)
            .map(|e| e.frequency_hz)
    });
    Ok(EquilibriumBoundary {
        flutter_velocity_m_s: c.velocity_m_s,
        frequency_hz,
        bracket_m_s: c.bracket_m_s,
        at_sweep_start: c.at_sweep_start,
        unstable_from_m_s: c.unstable_from_m_s,
        evaluations: evals,
    })
}
