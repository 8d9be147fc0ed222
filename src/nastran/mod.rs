//! Nastran interoperability: the file formats in which our users' models and matrices come out
//! of MSC/NX Nastran. [`op4`]: OUTPUT4 matrix files (MHH, KHH, BHH, QHH), read and written.

pub mod op4;
