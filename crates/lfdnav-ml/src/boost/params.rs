//! Hyper-parameters of gradient boosting: unchecked [`GradientBoostingParams`] and the
//! [`GradientBoostingValidParams`] that [`GradientBoostingParams::check`] returns.

use serde::{Deserialize, Serialize};

use crate::error::{MlError, Result};

/// Unchecked hyper-parameters of multi-class gradient boosting. The defaults are XGBoost's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GradientBoostingParams {
    /// Boosting rounds (one tree per class each); XGBoost's `num_boost_round`, default 100.
    pub n_rounds: usize,
    /// Shrinkage of every leaf (`eta`), in `(0, 1]`; default 0.3.
    pub learning_rate: f32,
    /// Maximum depth of a tree, 1..=16; default 6.
    pub max_depth: usize,
    /// L2 penalty on leaf weights (`lambda`), `>= 0`; default 1.
    pub lambda: f32,
    /// Minimum loss reduction to split (`gamma`, `min_split_loss`), `>= 0`; default 0.
    pub gamma: f32,
    /// Minimum hessian sum in a child, `>= 0`; default 1.
    pub min_child_weight: f32,
    /// Fraction of rows sampled (without replacement) for each tree, `(0, 1]`; default 1.
    pub subsample: f32,
    /// Fraction of features sampled for each tree, `(0, 1]`; default 1.
    pub colsample_bytree: f32,
    /// Histogram bins per feature, 2..=256; default 256.
    pub max_bins: usize,
    /// Initial margin of every class, default 0.5. Softmax is shift-invariant, so this changes no
    /// probability; it is kept so margins match XGBoost's convention.
    pub base_score: f32,
    /// Seed of row and feature sampling.
    pub seed: u64,
}

impl Default for GradientBoostingParams {
    fn default() -> Self {
        GradientBoostingParams {
            n_rounds: 100,
            learning_rate: 0.3,
            max_depth: 6,
            lambda: 1.0,
            gamma: 0.0,
            min_child_weight: 1.0,
            subsample: 1.0,
            colsample_bytree: 1.0,
            max_bins: 256,
            base_score: 0.5,
            seed: 0,
        }
    }
}

/// Hyper-parameters that passed [`GradientBoostingParams::check`]; only these can be fitted.
#[derive(Debug, Clone, PartialEq)]
pub struct GradientBoostingValidParams(pub(crate) GradientBoostingParams);

impl GradientBoostingValidParams {
    /// The checked values.
    pub fn params(&self) -> &GradientBoostingParams {
        &self.0
    }
}

fn invalid(name: &str, message: String) -> MlError {
    MlError::InvalidParam { name: name.into(), message }
}

impl GradientBoostingParams {
    /// Checks every parameter; the error names the first bad one.
    ///
    /// ```
    /// use lfdnav_ml::boost::GradientBoostingParams;
    /// assert!(GradientBoostingParams::default().check().is_ok());
    /// let bad = GradientBoostingParams { learning_rate: 0.0, ..Default::default() };
    /// assert!(bad.check().unwrap_err().to_string().contains("learning_rate"));
    /// ```
    pub fn check(self) -> Result<GradientBoostingValidParams> {
        let p = &self;
        if !(1..=crate::MAX_ESTIMATORS).contains(&p.n_rounds) {
            return Err(invalid(
                "n_rounds",
                format!("{} is not in 1..={}", p.n_rounds, crate::MAX_ESTIMATORS),
            ));
        }
        if !(p.learning_rate > 0.0 && p.learning_rate <= 1.0) {
            return Err(invalid("learning_rate", format!("{} is not in (0, 1]", p.learning_rate)));
        }
        if !(1..=16).contains(&p.max_depth) {
            return Err(invalid("max_depth", format!("{} is not in 1..=16", p.max_depth)));
        }
        for (name, v) in [("lambda", p.lambda), ("gamma", p.gamma), ("min_child_weight", p.min_child_weight)]
        {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(name, format!("{v} is not finite and >= 0")));
            }
        }
        for (name, v) in [("subsample", p.subsample), ("colsample_bytree", p.colsample_bytree)] {
            if !(v > 0.0 && v <= 1.0) {
                return Err(invalid(name, format!("{v} is not in (0, 1]")));
            }
        }
        if !(2..=256).contains(&p.max_bins) {
            return Err(invalid("max_bins", format!("{} is not in 2..=256", p.max_bins)));
        }
        if !p.base_score.is_finite() {
            return Err(invalid("base_score", format!("{} is not finite", p.base_score)));
        }
        Ok(GradientBoostingValidParams(self))
    }
}
