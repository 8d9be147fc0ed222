//! Structural models: finite-element plates and beams, the fin, normal modes (Eq 1-3).
//!
//! * [`fem`]: element matrices — MITC4 Mindlin–Reissner plate (`w, βx, βy` with
//!   `βx ≈ ∂w/∂x`, `βy ≈ ∂w/∂y`) and the Hermite Euler–Bernoulli beam (`w, ∂w/∂x`).
//! * [`mesh`], [`assembly`], [`constraints`]: structured quad meshes with point location,
//!   dense assembly, fixed DOFs and multi-point constraints `u = T u_r`.
//! * [`eigen`], [`modes`]: `K φ = ω² M φ` by Cholesky reduction, rigid modes, the
//!   [`modal::ModalModel`] of Eq (3).
//! * [`fin`], [`plate`], [`beam`]: builders — the hinged fin, rectangular plates with any edge
//!   conditions, beams with end conditions.
//! * [`shapes`]: FE mode shapes at any planform point ([`modal::ModeShapeField`]).
//! * [`deck`], [`spline`]: a fin given as a Nastran deck's plates, grids and constraints, its
//!   modes carried to the panels by the infinite-plate spline.

pub mod assembly;
pub mod beam;
pub mod body;
pub mod constraints;
pub mod deck;
pub mod describe;
pub mod eigen;
pub mod error;
pub mod fem;
pub mod fin;
pub mod mesh;
pub mod missile;
pub mod modal;
pub mod modes;
pub mod plate;
mod plate_solve;
pub mod shapes;
pub mod spline;
#[cfg(test)]
mod verification;

pub use error::StructureError;
pub use fin::{FinModes, FinRoot, FinStructure, ThicknessDistribution};
pub use shapes::PlateModeShapes;
