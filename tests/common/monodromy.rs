//! Helpers of the monodromy tests (tests/monodromy.rs, tests/first_order_hold.rs): the clamped
//! fin at a given size, the one-cycle map of a restarted simulation as a function of the state
//! `z = {ξ, ξ', G₀, G₁}`, its central differences, and the measures of agreement of two
//! monodromy matrices. Included by `#[path]` (not part of `common/mod.rs`, which every
//! integration test compiles).

#![allow(dead_code)]

use faer::Mat;
use pneuflutter::simulate::{CoupledSimulation, SimulationOptions, options_for_model};
use pneuflutter::stability::floquet::{FloquetReport, monodromy};
use pneuflutter::system::AeroelasticSystem;

#[path = "../../benches/common/fin.rs"]
mod fin;

/// `examples/clamped_fin.toml` with `modes` modes (beyond 20 on the 24 × 16 mesh: the
/// benchmarks' [`fin::fin`]) and the model's own options (its Δt = 1e-4 s).
pub fn clamped_fin(modes: usize) -> (AeroelasticSystem, SimulationOptions) {
    let (sys, _) = fin::fin(modes);
    let options = options_for_model(&sys.model);
    (sys, options)
}

/// The start `z` of a restarted simulation (`restart_from`) and each component's magnitude
/// (the scales of the differences and of the compared entries).
pub fn start_and_scales(sim: &CoupledSimulation) -> (Vec<f64>, Vec<f64>) {
    let mut z = sim.options().initial_state.clone().expect("restarted");
    z.extend_from_slice(&sim.options().initial_gas.expect("restarted").gas_mass_kg);
    let scales = z.iter().map(|v| v.abs().max(1e-12)).collect();
    (z, scales)
}

/// The one-cycle map `z ↦ z(T)` of `run` from the restarted `sim`'s start (its gas state but
/// for the masses, its duration).
pub fn one_cycle_map(
    sim: &CoupledSimulation,
) -> impl FnMut(&[f64], &mut [f64]) -> Result<(), String> {
    let template = sim.options().initial_gas.expect("restarted");
    let period = sim.options().duration_s;
    let n2 = sim.stepper().n_states();
    let mut map_sim = sim.clone();
    move |x: &[f64], out: &mut [f64]| {
        let mut g = template;
        g.gas_mass_kg = [x[n2], x[n2 + 1]];
        map_sim
            .restart_from(x[..n2].to_vec(), g, period)
            .map_err(|e| e.to_string())?;
        let r = map_sim.run().map_err(|e| e.to_string())?;
        out[..n2].copy_from_slice(&r.final_state);
        out[n2..].copy_from_slice(&r.final_gas.gas_mass_kg);
        Ok(())
    }
}

/// The block scales of the restarted `sim`'s start: the displacements' largest magnitude for
/// every displacement, the rates' for every rate, each gas mass its own. (A component's own
/// magnitude is a poor step scale where it passes near zero: its column's difference step
/// shrinks with it and the map's round-off over that step swamps the column.)
pub fn block_scales(sim: &CoupledSimulation) -> Vec<f64> {
    let (z, _) = start_and_scales(sim);
    let n2 = sim.stepper().n_states();
    let block = |r: std::ops::Range<usize>| z[r].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (d, v) = (block(0..n2 / 2), block(n2 / 2..n2));
    (0..n2 + 2)
        .map(|i| {
            if i < n2 / 2 {
                d
            } else if i < n2 {
                v
            } else {
                z[i]
            }
        })
        .collect()
}

/// Central differences of the restarted `sim`'s one-cycle map with the steps `rel · scales`
/// (`stability::floquet::monodromy`, today's finite-difference monodromy).
pub fn central_differences(sim: &CoupledSimulation, scales: &[f64], rel: f64) -> Mat<f64> {
    let (z, _) = start_and_scales(sim);
    monodromy(one_cycle_map(sim), &z, scales, rel).expect("monodromy")
}

/// `max |(a − b)_ij s_j / s_i|` over `max |b_ij s_j / s_i|`: the entries scaled by the state
/// components' magnitudes `s`.
pub fn scaled_difference(a: &Mat<f64>, b: &Mat<f64>, scales: &[f64]) -> f64 {
    let (mut diff, mut norm) = (0.0f64, 0.0f64);
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            let s = scales[j] / scales[i];
            diff = diff.max(((a[(i, j)] - b[(i, j)]) * s).abs());
            norm = norm.max((b[(i, j)] * s).abs());
        }
    }
    diff / norm
}

/// The largest distance of the six largest multipliers of `a` and `b` (both by modulus
/// descending), over `b`'s `max|μ|`.
pub fn multiplier_difference(a: &FloquetReport, b: &FloquetReport) -> f64 {
    a.multipliers
        .iter()
        .zip(&b.multipliers)
        .take(6)
        .map(|(x, y)| (x.re - y.re).hypot(x.im - y.im))
        .fold(0.0, f64::max)
        / b.largest_modulus
}
