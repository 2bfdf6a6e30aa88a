//! The fitted [`GradientBoosting`] model and its training loop ([`Fit`] for
//! [`GradientBoostingValidParams`]).

use rand::seq::index::sample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::bins::BinnedMatrix;
use super::gradients::softmax_gradients;
use super::grow::{grow_tree, GradPair, GrowParams};
use super::masked::MaskedTrees;
use super::params::GradientBoostingValidParams;
use super::tree::TreeArena;
use crate::classifier::{Classifier, Fit};
use crate::dataset::Dataset;
use crate::error::{MlError, Result};
use crate::kernel::Kernel;

/// A multi-class gradient-boosted tree ensemble with a softmax output: `n_classes` trees per
/// round, tree `t` adding to class `t % n_classes`.
///
/// Besides the arena (what is saved) it holds the trees' [`MaskedTrees`] layout when the CPU has
/// AVX2 and the trees fit its byte limits (depth 6, 16 features, 255 thresholds a feature): rows
/// without missing values walk it. Every other row, CPU or model walks the arena
/// ([`TreeArena::accumulate_complete`], or [`TreeArena::accumulate`] for rows with a `NaN`),
/// bit-identically. The layout is rebuilt whenever a model is made (fitted, deserialized or
/// built from parts).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(from = "GradientBoostingRepr", into = "GradientBoostingRepr")]
pub struct GradientBoosting {
    n_features: usize,
    n_classes: usize,
    base_score: f32,
    arena: TreeArena,
    /// Boxed, so that a model (and the enums holding one) stays small to move.
    masked: Option<Box<MaskedTrees>>,
}

/// The saved form of [`GradientBoosting`] (unchanged by the inference layout).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct GradientBoostingRepr {
    n_features: usize,
    n_classes: usize,
    base_score: f32,
    arena: TreeArena,
}

impl From<GradientBoostingRepr> for GradientBoosting {
    fn from(r: GradientBoostingRepr) -> Self {
        let masked = MaskedTrees::build(&r.arena, r.n_features, r.n_classes, Kernel::detect()).map(Box::new);
        GradientBoosting {
            n_features: r.n_features,
            n_classes: r.n_classes,
            base_score: r.base_score,
            arena: r.arena,
            masked,
        }
    }
}

impl From<GradientBoosting> for GradientBoostingRepr {
    fn from(m: GradientBoosting) -> Self {
        GradientBoostingRepr {
            n_features: m.n_features,
            n_classes: m.n_classes,
            base_score: m.base_score,
            arena: m.arena,
        }
    }
}

impl PartialEq for GradientBoosting {
    /// Models are equal when their saved parts are (the layout is derived from them).
    fn eq(&self, other: &Self) -> bool {
        self.n_features == other.n_features
            && self.n_classes == other.n_classes
            && self.base_score.to_bits() == other.base_score.to_bits()
            && self.arena == other.arena
    }
}

/// Softmax in place, XGBoost's way (subtract the max, `f32`).
#[inline]
pub fn softmax_in_place(v: &mut [f32]) {
    let max = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut sum = 0.0f32;
    for x in v.iter_mut() {
        *x = (*x - max).exp();
        sum += *x;
    }
    for x in v.iter_mut() {
        *x /= sum;
    }
}

/// A 64-bit seed for item `(a, b)` of a run seeded with `seed` (SplitMix64 mixing).
fn derive_seed(seed: u64, a: u64, b: u64) -> u64 {
    let mut z = seed ^ a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl GradientBoosting {
    /// Builds a model from parts, checking them ([`GradientBoosting::validate`]).
    pub fn from_parts(
        n_features: usize,
        n_classes: usize,
        base_score: f32,
        arena: TreeArena,
    ) -> Result<Self> {
        let m: GradientBoosting = GradientBoostingRepr { n_features, n_classes, base_score, arena }.into();
        m.validate()?;
        Ok(m)
    }

    /// Checks a (deserialized) model: at least one feature and class, a finite base score,
    /// and a well-formed arena (child and feature indices in range, finite values).
    pub fn validate(&self) -> Result<()> {
        let bad = |message: String| MlError::InvalidModel { path: None, message };
        if self.n_features == 0 || self.n_classes == 0 {
            return Err(bad("n_features and n_classes must be at least 1".into()));
        }
        if self.n_classes > crate::MAX_CLASSES {
            return Err(bad(format!("n_classes {} is more than {}", self.n_classes, crate::MAX_CLASSES)));
        }
        if !self.base_score.is_finite() {
            return Err(bad(format!("base_score {} is not finite", self.base_score)));
        }
        self.arena.validate(self.n_features, self.n_classes).map_err(bad)
    }

    /// The trees.
    pub fn arena(&self) -> &TreeArena {
        &self.arena
    }

    /// Number of boosting rounds (trees per class).
    pub fn n_rounds(&self) -> usize {
        self.arena.trees.len().checked_div(self.n_classes).unwrap_or(0)
    }

    /// The layout rows without missing values walk, when the CPU has AVX2 ([`Kernel::detect`])
    /// and the trees fit its limits (depth, features and thresholds per feature, see
    /// [`masked`](super::masked)); else they walk the arena.
    pub fn masked_trees(&self) -> Option<&MaskedTrees> {
        self.masked.as_deref()
    }

    /// The raw scores (margins) of one row, before the softmax.
    pub fn predict_margin_row(&self, row: &[f32], out: &mut [f32]) {
        out.iter_mut().for_each(|o| *o = self.base_score);
        if row.len() >= self.n_features && !row.iter().any(|v| v.is_nan()) {
            match &self.masked {
                Some(m) => m.accumulate(row, out),
                None => self.arena.accumulate_complete(row, out),
            }
        } else {
            self.arena.accumulate(row, out);
        }
    }
}

impl Classifier for GradientBoosting {
    fn n_features(&self) -> usize {
        self.n_features
    }

    fn n_classes(&self) -> usize {
        self.n_classes
    }

    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        self.predict_margin_row(row, out);
        softmax_in_place(out);
    }
}

impl Fit for GradientBoostingValidParams {
    type Model = GradientBoosting;

    /// Fits `n_rounds` rounds of softmax boosting: per round, gradients `p - y` and hessians
    /// `max(2 p (1 - p), 1e-16)` (times the sample weight), then one histogram tree per class,
    /// the classes in parallel.
    fn fit(&self, data: &Dataset) -> Result<GradientBoosting> {
        fit_with_margins(self, data).map(|(model, _)| model)
    }
}

/// The fit, also returning the final training margins (`margins[class][row]`).
fn fit_with_margins(
    params: &GradientBoostingValidParams,
    data: &Dataset,
) -> Result<(GradientBoosting, Vec<Vec<f32>>)> {
    {
        let p = &params.0;
        let n = data.n_rows();
        let k = data.n_classes();
        let nf = data.n_features();
        if n > u32::MAX as usize {
            return Err(MlError::InvalidData(format!("{n} rows exceed the 2^32 limit")));
        }
        let binned = BinnedMatrix::new(data.features(), p.max_bins);
        let gp = GrowParams {
            max_depth: p.max_depth,
            lambda: p.lambda as f64,
            gamma: p.gamma as f64,
            min_child_weight: p.min_child_weight as f64,
            learning_rate: p.learning_rate as f64,
        };
        let labels = data.labels();
        let weights = data.weights();
        // margins[c][r], class-major so that each class's tree updates its own vector.
        let mut margins: Vec<Vec<f32>> = vec![vec![p.base_score; n]; k];
        // grads[c][r]: class c's gradient pair of row r, all classes made in one pass per round.
        let mut grads: Vec<Vec<GradPair>> = vec![vec![GradPair::default(); n]; k];
        let mut arena = TreeArena::new();
        let n_sub = ((p.subsample as f64 * n as f64).round() as usize).clamp(1, n);
        let n_cols = ((p.colsample_bytree as f64 * nf as f64).round() as usize).clamp(1, nf);
        for round in 0..p.n_rounds {
            softmax_gradients(&margins, labels, weights, &mut grads);
            let trees: Vec<_> = margins
                .par_iter_mut()
                .zip(&grads)
                .enumerate()
                .map(|(cls, (margin, grads))| {
                    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(p.seed, round as u64, cls as u64));
                    let rows: Vec<u32> = if n_sub == n {
                        (0..n as u32).collect()
                    } else {
                        let mut s: Vec<u32> =
                            sample(&mut rng, n, n_sub).into_iter().map(|i| i as u32).collect();
                        s.sort_unstable();
                        s
                    };
                    let features: Vec<usize> = if n_cols == nf {
                        (0..nf).collect()
                    } else {
                        let mut f = sample(&mut rng, nf, n_cols).into_vec();
                        f.sort_unstable();
                        f
                    };
                    let tree = grow_tree(&binned, grads, rows, &features, &gp);
                    if n_sub == n {
                        tree.for_each_row_value(&binned, |r, v| margin[r] += v);
                    } else {
                        let nodes = &tree.nodes;
                        for (r, m) in margin.iter_mut().enumerate() {
                            let codes = &binned.codes[r * nf..(r + 1) * nf];
                            let mut i = 0;
                            while !nodes[i].is_leaf() {
                                let f = (nodes[i].feature & super::tree::FEATURE_MASK) as usize;
                                let bin = super::bins::bin_of(&binned.cuts[f], nodes[i].value);
                                i = nodes[i].left as usize + usize::from(codes[f] >= bin);
                            }
                            *m += nodes[i].value;
                        }
                    }
                    tree.nodes
                })
                .collect();
            for (cls, nodes) in trees.iter().enumerate() {
                arena.push_tree(nodes, cls as u32, 1.0);
            }
        }
        Ok((GradientBoosting::from_parts(nf, k, p.base_score, arena)?, margins))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boost::GradientBoostingParams;

    /// The layout built at fit and at load predicts bit-identically to the arena walk, on
    /// random rows.
    #[test]
    fn masked_layout_matches_the_arena_after_fit_and_json() {
        let n = 400;
        let x: Vec<f32> = (0..n * 4).map(|i| ((i * 53 % 97) as f32 * 0.21).cos()).collect();
        let y: Vec<u32> =
            (0..n).map(|r| u32::from(x[r * 4] > 0.1) + 2 * u32::from(x[r * 4 + 3] < -0.2)).collect();
        let data = Dataset::new(x, 4, y, 4).unwrap();
        let params = GradientBoostingParams { n_rounds: 7, max_depth: 4, ..Default::default() };
        let model = params.check().unwrap().fit(&data).unwrap();
        let back: GradientBoosting = serde_json::from_str(&serde_json::to_string(&model).unwrap()).unwrap();
        assert_eq!(back, model);
        for m in [&model, &back] {
            assert_eq!(m.masked_trees().is_some(), Kernel::detect() != Kernel::Portable);
            for r in 0..200 {
                let row: Vec<f32> = (0..4).map(|j| ((r * 7 + j * 13) % 29) as f32 * 0.08 - 1.1).collect();
                let (mut want, mut got) = ([model.base_score; 4], [0f32; 4]);
                m.arena().accumulate_complete(&row, &mut want);
                m.predict_margin_row(&row, &mut got);
                assert_eq!(want.map(f32::to_bits), got.map(f32::to_bits), "row {r}");
            }
        }
    }

    /// The margins updated during training (from leaf row ranges, or by walking binned rows
    /// when subsampling) equal the fitted model's own predictions on the training rows.
    #[test]
    fn training_margins_equal_model_predictions() {
        let n = 300;
        let x: Vec<f32> = (0..n * 3).map(|i| ((i * 37 % 101) as f32 * 0.13).sin()).collect();
        let y: Vec<u32> = (0..n)
            .map(|r| ((x[r * 3] + x[r * 3 + 1] * 2.0 > 0.3) as u32) + u32::from(x[r * 3 + 2] > 0.5))
            .collect();
        let data = Dataset::new(x, 3, y, 3).unwrap();
        for subsample in [1.0, 0.5] {
            let params = GradientBoostingParams { n_rounds: 4, subsample, seed: 1, ..Default::default() };
            let (model, margins) = fit_with_margins(&params.check().unwrap(), &data).unwrap();
            let mut out = [0f32; 3];
            for r in 0..n {
                model.predict_margin_row(data.features().row(r), &mut out);
                for (c, m) in margins.iter().enumerate() {
                    assert_eq!(out[c], m[r], "subsample {subsample}, row {r}, class {c}");
                }
            }
        }
    }
}
