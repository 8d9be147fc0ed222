//! Files on disk, written atomically: CSV tables, `.npy` arrays and JSON documents
//! ([`files`]), and the manifest of every file a command wrote ([`manifest`]). Every stage that
//! writes a file goes through here; the plots and reports built on it are in [`crate::report`].

pub mod files;
pub mod manifest;

pub use files::{
    Cell, OutputError, Table, TextTable, records_csv, write_atomic, write_json, write_records,
};
