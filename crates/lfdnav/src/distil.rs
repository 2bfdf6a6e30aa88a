//! A policy cheap at run time, distilled from a big one: one depth-limited CART tree fitted on
//! the states the big policy's DAgger run aggregated, each labelled with the big policy's own
//! action there (so the tree imitates the policy, not the teacher, on the states that policy
//! visits). A tree of depth `d` decides a step in at most `d` comparisons, where a forest walks
//! every one of its trees.

use serde::{Deserialize, Serialize};

use crate::error::{invalid, Result};
use crate::N_ACTIONS;
use lfdnav_ml::persist::Model;
use lfdnav_ml::tree::DecisionTreeParams;
use lfdnav_ml::{Classifier, Dataset, Fit};

/// The depth of the distilled tree by default: a step in at most 12 comparisons, the depth that
/// kept the most TR of the depths measured (`docs/learning-vs-planning.md`, §4).
pub const DEFAULT_DISTIL_DEPTH: usize = 12;

/// The most depth a distilled tree may be given.
pub const MAX_DISTIL_DEPTH: usize = 64;

/// What a distilled policy is, and how it drove the validation episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DistilledRecord {
    /// The tree's depth limit.
    pub max_depth: usize,
    /// Its leaves.
    pub leaves: usize,
    /// The share of the aggregated states, percent, on which it takes the big policy's action.
    pub agreement: f64,
    /// Its success rate on the validation episodes, percent.
    pub tr: f64,
    /// Its microseconds per step on those episodes.
    pub us_per_step: Option<f64>,
    /// The big policy's microseconds per step on the same episodes.
    pub big_us_per_step: Option<f64>,
}

/// A tree of depth at most `max_depth` fitted on the rows of `states` (their labels are not
/// read) labelled with `big`'s predictions, and the share of the rows, percent, on which it
/// agrees with `big`. Seeded by `seed`.
///
/// ```
/// use lfdnav::distil::distil;
/// use lfdnav::prelude::*;
/// let x: Vec<f32> = (0..40).map(|i| i as f32).collect();
/// let y: Vec<u32> = (0..40).map(|i| u32::from(i >= 20)).collect();
/// let data = Dataset::new(x, 1, y, 8)?;
/// let big = fit_base(LearnerKind::RandomForest, &data, &HyperParams::parse(&["n_estimators=5".into()])?, 0)?;
/// let (tree, agreement) = distil(&big, &data, 3, 0)?;
/// assert_eq!(agreement, 100.0);
/// assert_eq!(tree.predict_row(&[30.0]), big.predict_row(&[30.0]));
/// assert!(distil(&big, &data, 0, 0).is_err());
/// # Ok::<(), lfdnav::Error>(())
/// ```
pub fn distil(big: &Model, states: &Dataset, max_depth: usize, seed: u64) -> Result<(Model, f64)> {
    if !(1..=MAX_DISTIL_DEPTH).contains(&max_depth) {
        invalid!("a distilled tree's depth must be 1 to {MAX_DISTIL_DEPTH}, got {max_depth}");
    }
    let x = states.features();
    let labels: Vec<u32> = big.predict(x)?.into_iter().map(|c| c as u32).collect();
    let relabelled = Dataset::new(x.as_slice().to_vec(), x.n_features(), labels.clone(), N_ACTIONS)?;
    let tree =
        DecisionTreeParams::default().max_depth(Some(max_depth)).seed(seed).check()?.fit(&relabelled)?;
    let own = tree.predict(x)?;
    let same = own.iter().zip(&labels).filter(|&(a, &b)| *a == b as usize).count();
    let agreement = if labels.is_empty() { 100.0 } else { 100.0 * same as f64 / labels.len() as f64 };
    Ok((Model::DecisionTree(tree), agreement))
}
