//! One module per subcommand; each turns parsed arguments into library calls and a report.

pub mod dagger;
pub mod demos;
pub mod eval;
pub mod expert;
pub mod maps;
pub mod predict;
pub mod regimes;
pub mod reproduce;
pub mod reproduce_figures;
pub mod robustness;
pub mod train;
pub mod unseen;
