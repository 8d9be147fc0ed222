//! Nastran interoperability: the file formats in which our users' models and matrices come out
//! of MSC/NX Nastran. [`op4`]: OUTPUT4 matrix files (MHH, KHH, BHH, QHH), read and written;
//! [`units`]: their matrices from Nastran's customary in-lbf-s into SI.

pub mod op4;
pub mod units;
