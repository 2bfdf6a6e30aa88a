//! # lfdnav-ml: native tree ensembles for tabular classification
//!
//! Learns from any table of `f32` features and class labels; knows nothing of robots.
//!
//! - [`tree`]: CART on features binned once (≤ 256 quantile bins, exact for features with few
//!   distinct values), histogram split search, a flat node arena; `x <= threshold` goes left.
//! - [`ensemble`]: bagging and random forests (generic over [`WeightedFit`]; bootstrap as
//!   per-row counts), AdaBoost SAMME, hard/soft voting and the paper's 11 combinations.
//! - [`boost`]: multi-class histogram gradient boosting with second-order gradients (the paper's
//!   "XGB"); [`xgboost`]: a loader of real XGBoost JSON models on the same tree arena.
//! - Prediction walks immutable layouts built at fit and load time, one fast layout and one
//!   portable fallback per model, all bit-identical to the arena walks. Forests:
//!   [`tree::ranked_blocks`] on CPUs with AVX2 (every split a byte rank, four levels in a 64-byte
//!   line, a block's 15 splits decided by SSSE3 shuffles of the row's ranks and one compare, 16 trees in flight with
//!   software prefetch), else [`tree::blocked`] (three levels of `f32` splits a line, the same
//!   lanes). Boosting: [`boost::masked`] on CPUs with AVX2 (a depth-6 tree's 63 splits decided at
//!   once into a 64-bit mask, the leaf by two table lookups), else the arena walk of
//!   [`boost::TreeArena`], which rows with missing values always take. [`kernel`] picks the SIMD
//!   kernel at run time.
//! - [`scale`], [`pipeline`], [`metrics`], [`persist`] (versioned JSON, compact, optionally
//!   gzip-compressed, checked on load).
//! - `linfa_interop` (feature `linfa`): linfa's `Fit` / `PredictInplace`.
//!
//! Hyper-parameters follow linfa's guard pattern: a builder, `check()`, then `fit`:
//!
//! ```
//! use lfdnav_ml::{ensemble::RandomForestParams, metrics, synth, Classifier, Fit};
//! let (train, test) = synth::train_test_split(&synth::blobs(2000, 4, 3, 2.0, 1), 0.8, 1);
//! let rf = RandomForestParams::default().n_estimators(20).seed(7).check()?.fit(&train)?;
//! let acc = metrics::accuracy(test.labels(), &rf.predict(test.features())?)?;
//! assert!(acc > 0.8, "{acc}");
//! # Ok::<(), lfdnav_ml::MlError>(())
//! ```

/// The most trees (or boosting rounds) an ensemble takes: checked by every ensemble's `check()`,
/// so that a mistyped `n_estimators=4000000000` fails at once instead of growing memory for
/// hours (the paper's forest has 100 trees; 100,000 of them on its data would need tens of GB).
pub const MAX_ESTIMATORS: usize = 100_000;

/// The most classes a data set or a model has: checked where the count enters (a data set, a
/// model file's trees, an XGBoost model's `num_class`) before anything is sized by it (a tree's
/// split search keeps `256 × classes` sums; the paper has 8 actions).
pub const MAX_CLASSES: usize = 4_096;

pub mod boost;
pub mod classifier;
pub mod dataset;
pub mod ensemble;
pub mod error;
pub mod kernel;
pub mod learner;
#[cfg(feature = "linfa")]
pub mod linfa_interop;
pub mod metrics;
pub mod persist;
pub mod pipeline;
pub mod scale;
pub mod synth;
mod three_levels;
pub mod tree;
pub mod xgboost;

pub use boost::{GradientBoosting, GradientBoostingParams, GradientBoostingValidParams};
pub use classifier::{Classifier, Fit, WeightedFit};
pub use dataset::{Dataset, FeaturesView};
pub use error::{MlError, Result};
pub use xgboost::{XgboostBooster, XgboostClassifier, XgboostObjective};
