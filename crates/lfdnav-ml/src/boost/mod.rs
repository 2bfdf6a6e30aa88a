//! Multi-class gradient boosting with second-order (Newton) steps on histograms — the paper's
//! "XGB" learner, following XGBoost's `hist` algorithm and defaults.
//!
//! * Objective: softmax cross-entropy; per round and class, `grad = p − y`,
//!   `hess = max(2 p (1 − p), 1e-16)` (XGBoost's `multi:softprob` formulas), times the sample
//!   weight.
//! * Trees: depth-wise to `max_depth`; a split's gain is
//!   `G_L²/(H_L+λ) + G_R²/(H_R+λ) − G²/(H+λ)` (XGBoost's `loss_chg`, twice the textbook
//!   `½[…]`) and the split is made when the gain exceeds `max(γ, 1e-6)` and both children have
//!   hessian sums `≥ min_child_weight` (XGBoost prunes with γ after growing; with the default
//!   γ = 0 the two agree). A leaf is `−G/(H+λ)·eta`.
//! * Histograms: up to 256 quantile bins per feature (`u8` codes); the smaller child's
//!   histogram is built, the larger one is the parent's minus it.
//! * `base_score` 0.5 in margin space for every class, as XGBoost 1.x and 2.x save for
//!   `multi:softprob` (`"5E-1"` in our golden files from 1.7.6 and 2.1.4). Softmax is
//!   shift-invariant, so a common value changes margins, never probabilities. XGBoost 3.x
//!   (3.2.0 in the golden files) instead estimates one intercept per class and saves a vector
//!   (`"[7.255479E-1,-2.630558E-1,…]"`); the loader reads both, native boosting keeps the
//!   1.x/2.x convention.
//! * The softmax uses [`exp_f32`], a vectorisable `exp` within 2 ulp of the exact one (the
//!   gradients of a round are computed class by class over tiles of rows, [`gradients`]).
//! * Parallelism: the trees of one round's classes grow in parallel, each sequentially, so a
//!   fit is bit-identical for any number of threads.
//!
//! ```
//! use lfdnav_ml::{boost::GradientBoostingParams, Classifier, Dataset, Fit};
//! let x: Vec<f32> = (0..40).map(|i| i as f32).collect();
//! let y: Vec<u32> = (0..40).map(|i| u32::from(i >= 20)).collect();
//! let data = Dataset::new(x, 1, y, 2).unwrap();
//! let params = GradientBoostingParams { n_rounds: 10, ..Default::default() }.check().unwrap();
//! let model = params.fit(&data).unwrap();
//! assert_eq!(model.predict_row(&[3.0]), 0);
//! assert_eq!(model.predict_row(&[30.0]), 1);
//! ```

pub mod bins;
pub mod gradients;
pub mod grow;
pub mod masked;
pub mod model;
pub mod params;
#[cfg(test)]
mod test_trees;
pub mod tree;

pub use gradients::exp_f32;
pub use masked::MaskedTrees;
pub use model::GradientBoosting;
pub use params::{GradientBoostingParams, GradientBoostingValidParams};
pub use tree::{Node, TreeArena, TreeRef};
