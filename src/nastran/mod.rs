//! Nastran interoperability: the file formats in which our users' models and matrices come out
//! of MSC/NX Nastran. [`op4`]: OUTPUT4 matrix files (MHH, KHH, BHH, QHH), read and written;
//! [`units`]: their matrices from Nastran's customary in-lbf-s into SI; [`deck`]: the MKAERO
//! and AERO cards of a bulk-data deck; [`bdf`]: a SOL 103 deck of a plate model (GRID, CQUAD4,
//! PSHELL, MAT1, the root as SPC1 or RBE2 + SPC1), written; [`bulk`]: the structural bulk data
//! of a deck (GRID, CORD2R/C/S, elements, properties, MAT1, constraints, INCLUDE), read.

pub mod bdf;
pub mod bulk;
pub mod deck;
pub mod op4;
pub mod units;
