//! Nonlinear flutter boundaries from time marching (the paper's "Nonlinear Flutter Boundaries"
//! section, docs/boundaries.md).
//!
//! * [`paper`] — the paper's protocol: velocity steps of 5 m/s until the response stops
//!   converging, then 1 m/s steps from the last converging velocity until beating appears.
//! * [`bisect`] — bracketing from below and bisection of a growth-rate zero crossing.
//! * [`floquet`] — the Floquet criterion: the periodic orbit by Newton shooting of the exact
//!   one-cycle map and the multipliers of its finite-difference monodromy.
//! * [`damping`] — the perturbation-difference criterion: two runs a tiny perturbation apart,
//!   their strobed difference fitted by matrix pencil (Floquet multipliers from the signal).
//! * [`equilibrium`] — DC = 0: the linear stability of the vented fin–gas equilibrium (the
//!   eigenvalues of the coupled Jacobian, gas states included).
//! * [`crate::simulate::frequency`] — the dominant frequency of the non-periodic part of a response.
//! * [`sweep`] — one boundary per duty cycle, in parallel, each result handed to a callback as
//!   it finishes (so a caller can stream it to disk and an interrupted sweep keeps its work).

pub mod bisect;
pub mod damping;
pub mod equilibrium;
pub mod floquet;
pub mod paper;
pub mod sweep;

pub use crate::simulate::frequency::dominant_frequency_hz;
pub use damping::{
    BisectionProtocol, DampingBoundary, DampingError, DampingOptions, PerturbationDamping,
    damping_boundary, perturbation_damping,
};
pub use paper::{PaperBoundary, PaperProtocol, ProtocolRun, paper_boundary};
pub use sweep::{sweep_duty_cycles, sweep_tasks};

/// A duty-cycle fraction as the percent a user typed (`0.55 → 55`, not `55.00000000000001`):
/// rounded to 1e-9 %.
pub fn percent(dc: f64) -> f64 {
    (100.0 * dc * 1e9).round() / 1e9
}
