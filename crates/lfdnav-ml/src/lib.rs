//! # lfdnav-ml: native tree ensembles for tabular classification
//!
//! Learns from any table of `f32` features and class labels; knows nothing of robots.

pub mod classifier;
pub mod dataset;
pub mod error;

pub mod synth;
pub mod tree;

pub use classifier::{Classifier, Fit, WeightedFit};
pub use dataset::{Dataset, FeaturesView};
pub use error::{MlError, Result};
pub mod ensemble;
#[cfg(feature = "linfa")]
pub mod linfa_interop;
pub mod metrics;
pub mod persist;
pub mod pipeline;
pub mod scale;
