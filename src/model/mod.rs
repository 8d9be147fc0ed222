//! The TOML model file: raw serde schema ([`raw`]), validation ([`validate`]) into typed SI
//! structs ([`spec`]), and errors that name the file, the key path and what is allowed
//! ([`error`]); [`nastran`] the cards of a `[structure.nastran]` deck into its fin,
//! [`nastran_body`] those of a `[structure.missile.body] deck` into the body beam. The format is documented in the README.

pub mod error;
pub mod fuzz;
pub mod nastran;
pub mod nastran_body;
pub mod raw;
pub mod spec;
pub mod validate;
pub mod variant;

pub use error::ModelError;
pub use spec::*;
pub use validate::{load, parse};
