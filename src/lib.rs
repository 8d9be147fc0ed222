//! # pneuflutter
//!
//! Flutter analysis of missile fins driven by nonlinear pneumatic actuators, after Yehezkely &
//! Karpel, "Nonlinear Flutter Analysis of Missiles with Pneumatic Fin Actuators" (J. Guidance,
//! Control, and Dynamics, 1996). Equation numbers in the module docs are the paper's.
//!
//! The pipeline (docs/architecture.md has the folders, the main types and how to extend them):
//!
//! 1. [`model`] parses and validates a TOML model file into SI structs.
//! 2. [`structure`] builds a finite-element fin, the full missile (a free-free body with its
//!    fins) or a textbook plate / section, and returns a [`structure::modal::ModalModel`]
//!    (Eq 1-3).
//! 3. [`atmosphere`] and the flight condition give Mach and dynamic pressure.
//! 4. [`aero`] integrates piston theory over a panel grid into `Q^R` and `Q^I` (Eq 6-7), or
//!    fits tabulated `Q(ik)` by rational functions (Eq 4-5).
//! 5. [`system`] ties a model to its structure and aerodynamics; [`aeroelastic`] assembles the
//!    state space of Eq 8-9.
//! 6. [`linear_flutter`], [`pk_flutter`] and [`section_flutter`] find linear flutter (the
//!    machinery in [`flutter`]); [`linalg`] holds the exact discrete-time transition (Eq 10).
//! 7. [`simulate`] marches the structure coupled with the nonlinear [`pneumatic`] actuator
//!    (Eq 10-16); [`boundary`] finds the nonlinear flutter velocity against the duty cycle (the
//!    paper's criterion, perturbation damping, Floquet multipliers from [`stability`]);
//!    [`equivalent`] replaces the actuator by the linear spring of Eq 17.
//! 8. [`report`] writes JSON, CSV, `.npy`, plots and maps.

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
