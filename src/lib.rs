//! # pneuflutter
//!
//! Flutter analysis of missile fins driven by nonlinear pneumatic actuators, after Yehezkely &
//! Karpel, "Nonlinear Flutter Analysis of Missiles with Pneumatic Fin Actuators" (J. Guidance,
//! Control, and Dynamics, 1996). Equation numbers in the module docs are the paper's.
//!
//! The pipeline:
//!
//! 1. [`model`] parses and validates a TOML model file into SI structs.
//! 2. [`structure`] builds a finite-element fin (or a textbook plate / beam), solves the
//!    generalized eigenproblem and returns a [`structure::modal::ModalModel`] (Eq 1-3).
//! 3. [`atmosphere`] and the flight condition give Mach and dynamic pressure.
//! 4. [`aero`] integrates piston theory over a panel grid into `Q^R` and `Q^I` (Eq 6-7).
//! 5. [`aeroelastic`] assembles the state space of Eq 8-9.
//! 6. [`flutter`] finds linear flutter by the root locus of `A`; [`linalg`] holds the exact
//!    discrete-time transition (Eq 10) used by time marching.
//! 7. [`report`] writes JSON, CSV, `.npy` and plots.

pub mod aero;
pub mod aeroelastic;
pub mod atmosphere;
pub mod boundary;
pub mod equivalent;
pub mod flutter;
pub mod geometry;
pub mod linalg;
pub mod linear_flutter;
pub mod model;
pub mod nastran;
pub mod pk_flutter;
pub mod pneumatic;
pub mod report;
pub mod section_flutter;
pub mod simulate;
pub mod stability;
pub mod structure;
pub mod system;
