//! Hyper-parameters of the CART decision tree: an unchecked builder ([`DecisionTreeParams`]) and
//! the checked type ([`DecisionTreeValidParams`]) that alone can fit.

use serde::{Deserialize, Serialize};

use crate::error::{MlError, Result};

/// The impurity a split minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// Gini impurity `1 - Σ p²` (scikit-learn's default).
    #[default]
    Gini,
    /// Shannon entropy `-Σ p ln p`.
    Entropy,
}

/// How many features a split considers (drawn at random per node, without replacement).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MaxFeatures {
    /// Every feature (the default of a single tree).
    #[default]
    All,
    /// `max(1, floor(sqrt(n_features)))` (the default of a random forest).
    Sqrt,
    /// `max(1, floor(log2(n_features)))`.
    Log2,
    /// A fixed count, `1..=n_features`.
    Count(usize),
    /// A fraction in `(0, 1]`: `max(1, floor(fraction * n_features))`.
    Fraction(f64),
}

impl MaxFeatures {
    /// The number of features for `n_features` columns (at least 1, at most `n_features`).
    ///
    /// ```
    /// use lfdnav_ml::tree::MaxFeatures;
    /// assert_eq!(MaxFeatures::Sqrt.resolve(11), 3);
    /// assert_eq!(MaxFeatures::Log2.resolve(11), 3);
    /// assert_eq!(MaxFeatures::Fraction(0.5).resolve(11), 5);
    /// assert_eq!(MaxFeatures::All.resolve(11), 11);
    /// ```
    pub fn resolve(self, n_features: usize) -> usize {
        let n = n_features as f64;
        let k = match self {
            MaxFeatures::All => n_features,
            MaxFeatures::Sqrt => n.sqrt().floor() as usize,
            MaxFeatures::Log2 => n.log2().floor() as usize,
            MaxFeatures::Count(c) => c,
            MaxFeatures::Fraction(f) => (f * n).floor() as usize,
        };
        k.clamp(1, n_features.max(1))
    }
}

/// Unchecked CART hyper-parameters; defaults are scikit-learn's `DecisionTreeClassifier`
/// (gini, unlimited depth, `min_samples_split = 2`, `min_samples_leaf = 1`, all features).
///
/// ```
/// use lfdnav_ml::tree::DecisionTreeParams;
/// let p = DecisionTreeParams::default().max_depth(Some(3)).check().unwrap();
/// assert_eq!(p.max_depth(), Some(3));
/// assert!(DecisionTreeParams::default().min_samples_leaf(0).check().is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecisionTreeParams {
    criterion: Criterion,
    max_depth: Option<usize>,
    min_samples_split: usize,
    min_samples_leaf: usize,
    max_features: MaxFeatures,
    max_bins: usize,
    seed: u64,
}

impl Default for DecisionTreeParams {
    fn default() -> Self {
        DecisionTreeParams {
            criterion: Criterion::Gini,
            max_depth: None,
            min_samples_split: 2,
            min_samples_leaf: 1,
            max_features: MaxFeatures::All,
            max_bins: 256,
            seed: 0,
        }
    }
}

impl DecisionTreeParams {
    /// Split criterion.
    pub fn criterion(mut self, c: Criterion) -> Self {
        self.criterion = c;
        self
    }
    /// Maximum depth (root = depth 0); `None` grows until leaves are pure or too small.
    pub fn max_depth(mut self, d: Option<usize>) -> Self {
        self.max_depth = d;
        self
    }
    /// A node with fewer rows than this is not split (≥ 2).
    pub fn min_samples_split(mut self, n: usize) -> Self {
        self.min_samples_split = n;
        self
    }
    /// Every leaf keeps at least this many rows (≥ 1).
    pub fn min_samples_leaf(mut self, n: usize) -> Self {
        self.min_samples_leaf = n;
        self
    }
    /// Features considered per split.
    pub fn max_features(mut self, m: MaxFeatures) -> Self {
        self.max_features = m;
        self
    }
    /// Number of quantile bins per feature, `2..=256` (features with at most this many distinct
    /// values are split exactly).
    pub fn max_bins(mut self, n: usize) -> Self {
        self.max_bins = n;
        self
    }
    /// Seed of the per-node feature sampling.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Validates the parameters.
    pub fn check(self) -> Result<DecisionTreeValidParams> {
        let bad = |name: &str, message: String| Err(MlError::InvalidParam { name: name.into(), message });
        if self.min_samples_split < 2 {
            return bad("min_samples_split", format!("must be >= 2, got {}", self.min_samples_split));
        }
        if self.min_samples_leaf < 1 {
            return bad("min_samples_leaf", format!("must be >= 1, got {}", self.min_samples_leaf));
        }
        if self.max_depth == Some(0) {
            return bad("max_depth", "must be >= 1 (or None)".into());
        }
        if !(2..=256).contains(&self.max_bins) {
            return bad("max_bins", format!("must be in 2..=256, got {}", self.max_bins));
        }
        match self.max_features {
            MaxFeatures::Count(0) => return bad("max_features", "a count must be >= 1".into()),
            MaxFeatures::Fraction(f) if !(f > 0.0 && f <= 1.0) => {
                return bad("max_features", format!("a fraction must be in (0, 1], got {f}"))
            }
            _ => {}
        }
        Ok(DecisionTreeValidParams(self))
    }
}

/// Checked CART hyper-parameters: the only type that can fit a
/// [`DecisionTree`](crate::tree::DecisionTree).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecisionTreeValidParams(DecisionTreeParams);

impl DecisionTreeValidParams {
    /// Split criterion.
    pub fn criterion(&self) -> Criterion {
        self.0.criterion
    }
    /// Maximum depth.
    pub fn max_depth(&self) -> Option<usize> {
        self.0.max_depth
    }
    /// Minimum rows to split a node.
    pub fn min_samples_split(&self) -> usize {
        self.0.min_samples_split
    }
    /// Minimum rows per leaf.
    pub fn min_samples_leaf(&self) -> usize {
        self.0.min_samples_leaf
    }
    /// Features per split.
    pub fn max_features(&self) -> MaxFeatures {
        self.0.max_features
    }
    /// Bins per feature.
    pub fn max_bins(&self) -> usize {
        self.0.max_bins
    }
    /// Seed.
    pub fn seed(&self) -> u64 {
        self.0.seed
    }
    /// The same checked parameters with another seed (seeds are always valid).
    pub fn with_seed(&self, seed: u64) -> Self {
        let mut p = self.0.clone();
        p.seed = seed;
        DecisionTreeValidParams(p)
    }
    /// Back to the builder, to change a parameter.
    pub fn into_builder(self) -> DecisionTreeParams {
        self.0
    }
}
