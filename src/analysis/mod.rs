//! The analyses of a model: linear flutter by the root locus of Eq (9) ([`linear_flutter`]),
//! by p-k at the match point ([`pk_flutter`]) and in the frequency domain for tabulated `Q(ik)`
//! ([`section_flutter`], Eq 4-5), and the equivalent linear system of Eq (17)
//! ([`equivalent`]), and the nonlinear boundary over duty cycles by three criteria
//! ([`boundary`], the paper's Fig 5). [`method`] picks the linear flutter analysis for a model's kind and
//! [`modes`] its normal modes: the library's entry points, which the command line and the
//! Python package call.

pub mod boundary;
pub mod checks;
pub mod equivalent;
pub mod linear_flutter;
pub mod method;
pub mod modes;
pub mod pk_flutter;
pub mod section_flutter;
pub mod simulation;

pub use method::{FlutterMethod, FlutterReport, FlutterRequest, OptionNames, flutter};
pub use modes::{ModesReport, modes};
