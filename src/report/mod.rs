//! Output: JSON summaries, CSV tables, `.npy` arrays and plots, all written atomically.

pub mod export;
pub mod files;
pub mod flutter_output;
pub mod heatmap;
pub mod manifest;
pub mod plot;

pub use files::{OutputError, Table, write_atomic, write_json};
pub use plot::Plot;
