//! Output: JSON summaries, CSV tables, `.npy` arrays and plots, all written atomically.

pub mod export;
pub mod exporter;
pub mod flutter_output;
pub mod heatmap;
pub mod plot;

pub use crate::output::files::{OutputError, Table, write_atomic, write_json};
pub use plot::Plot;
