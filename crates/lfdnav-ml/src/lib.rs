//! # lfdnav-ml: native tree ensembles for tabular classification
//!
//! Learns from any table of `f32` features and class labels; knows nothing of robots.

pub mod boost;
pub mod classifier;
pub mod dataset;
pub mod error;
pub mod xgboost;

pub use boost::{GradientBoosting, GradientBoostingParams, GradientBoostingValidParams};
pub use classifier::{Classifier, Fit};
pub use dataset::{Dataset, FeaturesView};
pub use error::{MlError, Result};
pub use xgboost::{XgbBooster, XgbClassifier, XgbObjective};
