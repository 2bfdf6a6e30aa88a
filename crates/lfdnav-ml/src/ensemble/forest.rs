//! Random forest: bagging of randomised CART trees (bootstrap rows, `sqrt(n_features)` features
//! drawn per split), 100 trees by default, fitted in parallel on features binned once.
//! Probabilities are the mean of the trees' (scikit-learn's rule).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::bagging::{BaggingClassifier, BaggingParams, BaggingValidParams};
use rayon::prelude::*;

use crate::classifier::{argmax, check_width, Classifier, Fit, WeightedFit};
use crate::dataset::{Dataset, FeaturesView};
use crate::error::Result;
use crate::tree::{
    BlockedForest, Criterion, DecisionTree, DecisionTreeParams, DecisionTreeValidParams, MaxFeatures,
};

/// Unchecked random-forest parameters; defaults are scikit-learn's `RandomForestClassifier`
/// (100 trees, gini, unlimited depth, `sqrt` features, bootstrap).
///
/// ```
/// use lfdnav_ml::{ensemble::RandomForestParams, synth, Classifier, Fit};
/// let d = synth::blobs(400, 3, 3, 3.0, 5);
/// let rf = RandomForestParams::default().n_estimators(10).seed(1).check().unwrap().fit(&d).unwrap();
/// assert_eq!(rf.trees().len(), 10);
/// assert_eq!(rf.n_classes(), 3);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RandomForestParams {
    tree: DecisionTreeParams,
    n_estimators: usize,
    bootstrap: bool,
    seed: u64,
}

impl Default for RandomForestParams {
    fn default() -> Self {
        RandomForestParams {
            tree: DecisionTreeParams::default().max_features(MaxFeatures::Sqrt),
            n_estimators: 100,
            bootstrap: true,
            seed: 0,
        }
    }
}

impl RandomForestParams {
    /// Number of trees (≥ 1).
    pub fn n_estimators(mut self, n: usize) -> Self {
        self.n_estimators = n;
        self
    }
    /// Split criterion of every tree.
    pub fn criterion(mut self, c: Criterion) -> Self {
        self.tree = self.tree.criterion(c);
        self
    }
    /// Maximum tree depth.
    pub fn max_depth(mut self, d: Option<usize>) -> Self {
        self.tree = self.tree.max_depth(d);
        self
    }
    /// Minimum rows to split a node.
    pub fn min_samples_split(mut self, n: usize) -> Self {
        self.tree = self.tree.min_samples_split(n);
        self
    }
    /// Minimum rows per leaf.
    pub fn min_samples_leaf(mut self, n: usize) -> Self {
        self.tree = self.tree.min_samples_leaf(n);
        self
    }
    /// Features drawn per split.
    pub fn max_features(mut self, m: MaxFeatures) -> Self {
        self.tree = self.tree.max_features(m);
        self
    }
    /// Bins per feature (2..=256).
    pub fn max_bins(mut self, n: usize) -> Self {
        self.tree = self.tree.max_bins(n);
        self
    }
    /// Bootstrap rows per tree (on by default).
    pub fn bootstrap(mut self, on: bool) -> Self {
        self.bootstrap = on;
        self
    }
    /// Seed; tree `i` uses seeds derived from it and `i`.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Validates the parameters.
    pub fn check(self) -> Result<RandomForestValidParams> {
        let tree = self.tree.check()?;
        let bagging = BaggingParams::new(tree)
            .n_estimators(self.n_estimators)
            .bootstrap(self.bootstrap)
            .seed(self.seed);
        Ok(RandomForestValidParams(bagging.check()?))
    }
}

/// Checked random-forest parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RandomForestValidParams(BaggingValidParams<DecisionTreeValidParams>);

impl RandomForestValidParams {
    /// The parameters of every tree (their seed is replaced per tree).
    pub fn tree(&self) -> &DecisionTreeValidParams {
        self.0.base()
    }
    /// Number of trees.
    pub fn n_estimators(&self) -> usize {
        self.0.n_estimators()
    }
}

impl Fit for RandomForestValidParams {
    type Model = RandomForestClassifier;
    fn fit(&self, data: &Dataset) -> Result<RandomForestClassifier> {
        let bins = self.0.base().prepare(data)?;
        Ok(self.0.fit_prepared(&bins, data)?.into())
    }
}

/// A fitted random forest.
///
/// Besides its trees (what is saved), it holds their [`BlockedForest`] layout (the four-level
/// byte blocks on CPUs with AVX2, else the float blocks), rebuilt whenever a forest is made
/// (fitted, deserialized or built from trees), which every prediction walks. Trees and layout
/// are shared (`Arc`): a clone (a forest reused by several votes) copies neither.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(from = "BaggingClassifier<DecisionTree>", into = "BaggingClassifier<DecisionTree>")]
pub struct RandomForestClassifier {
    forest: BaggingClassifier<DecisionTree>,
    layout: Option<Arc<BlockedForest>>,
}

impl PartialEq for RandomForestClassifier {
    /// Forests are equal when their trees are (the inference layout is derived from them).
    fn eq(&self, other: &Self) -> bool {
        self.forest == other.forest
    }
}

impl From<BaggingClassifier<DecisionTree>> for RandomForestClassifier {
    fn from(forest: BaggingClassifier<DecisionTree>) -> Self {
        let layout = BlockedForest::build(forest.estimators()).map(Arc::new);
        RandomForestClassifier { forest, layout }
    }
}

impl From<RandomForestClassifier> for BaggingClassifier<DecisionTree> {
    fn from(f: RandomForestClassifier) -> Self {
        f.forest
    }
}

impl RandomForestClassifier {
    /// A forest of fitted trees (at least one, all with the same feature and class counts).
    pub fn from_trees(trees: Vec<DecisionTree>) -> Result<Self> {
        Ok(BaggingClassifier::new(trees)?.into())
    }

    /// The trees.
    pub fn trees(&self) -> &[DecisionTree] {
        self.forest.estimators()
    }

    /// The blocked inference layout of the trees (`None` only for forests that do not fit it,
    /// which then predict by walking the tree arenas).
    pub fn layout(&self) -> Option<&BlockedForest> {
        self.layout.as_deref()
    }

    /// Sums of the trees' class distributions of `row` by walking each tree's arena: the
    /// reference the blocked layout is checked against, and the fallback when there is none.
    pub fn accumulate_row_plain(&self, row: &[f32], out: &mut [f32]) {
        for t in self.trees() {
            for (o, &p) in out.iter_mut().zip(t.proba_of(row)) {
                *o += p;
            }
        }
    }
}

impl Classifier for RandomForestClassifier {
    fn n_features(&self) -> usize {
        self.forest.n_features()
    }
    fn n_classes(&self) -> usize {
        self.forest.n_classes()
    }
    #[inline]
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        match &self.layout {
            Some(c) => c.accumulate_row(row, out),
            None => self.accumulate_row_plain(row, out),
        }
        let inv = 1.0 / self.trees().len() as f32;
        out.iter_mut().for_each(|o| *o *= inv);
    }

    /// Tree-major over blocks of rows (in parallel over blocks), so each tree's nodes stay in
    /// cache across a block; bit-identical to row-by-row prediction.
    fn predict_proba(&self, x: FeaturesView<'_>) -> Result<Vec<f32>> {
        check_width(self.n_features(), x)?;
        let (k, nf) = (self.n_classes(), self.n_features());
        let mut out = vec![0f32; x.n_rows() * k];
        let inv = 1.0 / self.trees().len() as f32;
        let rows = x.as_slice();
        out.par_chunks_mut(BLOCK * k).enumerate().for_each(|(b, block)| {
            let n = block.len() / k;
            match &self.layout {
                Some(c) => c.accumulate_block(&rows[b * BLOCK * nf..(b * BLOCK + n) * nf], block),
                None => {
                    for t in self.trees() {
                        for (i, o) in block.chunks_mut(k).enumerate() {
                            for (o, &p) in o.iter_mut().zip(t.proba_of(x.row(b * BLOCK + i))) {
                                *o += p;
                            }
                        }
                    }
                }
            }
            block.iter_mut().for_each(|o| *o *= inv);
        });
        Ok(out)
    }

    fn predict(&self, x: FeaturesView<'_>) -> Result<Vec<usize>> {
        let k = self.n_classes();
        Ok(self.predict_proba(x)?.chunks(k).map(argmax).collect())
    }
}

/// Rows per block of batch prediction.
const BLOCK: usize = 1024;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth;

    fn accuracy(m: &dyn Classifier, d: &Dataset) -> f64 {
        let p = m.predict(d.features()).unwrap();
        p.iter().zip(d.labels()).filter(|&(p, &l)| *p == l as usize).count() as f64 / d.n_rows() as f64
    }

    #[test]
    fn forest_beats_a_single_tree_on_held_out_data() {
        let d = synth::blobs(3000, 6, 5, 1.2, 11);
        let (train, test) = synth::train_test_split(&d, 0.7, 1);
        let tree = DecisionTreeParams::default().check().unwrap().fit(&train).unwrap();
        let rf = RandomForestParams::default().n_estimators(40).check().unwrap().fit(&train).unwrap();
        let (at, af) = (accuracy(&tree, &test), accuracy(&rf, &test));
        assert!(af > at + 0.02, "forest {af} vs tree {at}");
    }

    #[test]
    fn same_seed_is_bit_identical_with_one_and_two_threads() {
        let d = synth::blobs(1500, 5, 4, 1.0, 12);
        let p = RandomForestParams::default().n_estimators(12).seed(99).check().unwrap();
        let fit_with = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| p.fit(&d).unwrap())
        };
        let (a, b) = (fit_with(1), fit_with(2));
        assert_eq!(a, b);
        let pa = a.predict_proba(d.features()).unwrap();
        let pb = b.predict_proba(d.features()).unwrap();
        assert!(pa.iter().zip(&pb).all(|(x, y)| x.to_bits() == y.to_bits()));
        // The blocked batch path equals row-by-row prediction.
        let mut row = [0f32; 4];
        for i in 0..d.n_rows() {
            a.predict_proba_row(d.features().row(i), &mut row);
            assert_eq!(&pa[i * 4..i * 4 + 4], &row);
        }
        let other =
            RandomForestParams::default().n_estimators(12).seed(100).check().unwrap().fit(&d).unwrap();
        assert_ne!(a, other);
    }

    #[test]
    fn blocked_layout_predicts_bit_identically_to_the_arenas_and_survives_json() {
        let d = synth::blobs(2000, 6, 5, 1.0, 21);
        let rf = RandomForestParams::default().n_estimators(37).seed(5).check().unwrap().fit(&d).unwrap();
        assert_eq!(rf.layout().unwrap().n_trees(), 37);
        // A fitted forest's trees share their bins, so it fits the four-level byte layout
        // wherever the CPU has AVX2.
        let simd = crate::kernel::Kernel::detect() != crate::kernel::Kernel::Portable;
        assert_eq!(rf.layout().unwrap().ranked_blocks().is_some(), simd);
        let back: RandomForestClassifier =
            serde_json::from_str(&serde_json::to_string(&rf).unwrap()).unwrap();
        assert_eq!(back.layout(), rf.layout());
        let batch = rf.predict_proba(d.features()).unwrap();
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
        for i in 0..500 {
            let row: Vec<f32> = (0..6).map(|_| rand::Rng::random_range(&mut rng, -5f32..5.0)).collect();
            let mut want = [0f32; 5];
            rf.accumulate_row_plain(&row, &mut want);
            want.iter_mut().for_each(|v| *v *= 1.0 / 37.0);
            let mut got = [0f32; 5];
            rf.predict_proba_row(&row, &mut got);
            assert_eq!(want.map(f32::to_bits), got.map(f32::to_bits), "random row {i}");
            let train_row = d.features().row(i);
            let mut want = [0f32; 5];
            rf.accumulate_row_plain(train_row, &mut want);
            want.iter_mut().for_each(|v| *v *= 1.0 / 37.0);
            assert_eq!(&batch[i * 5..i * 5 + 5], &want, "training row {i}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(16))]
        #[test]
        fn probabilities_sum_to_one(seed in 0u64..1000, row in proptest::collection::vec(-6f32..6.0, 3)) {
            let d = synth::blobs(200, 3, 4, 2.0, seed);
            let rf = RandomForestParams::default().n_estimators(5).seed(seed).check().unwrap().fit(&d).unwrap();
            let mut p = [0f32; 4];
            rf.predict_proba_row(&row, &mut p);
            proptest::prop_assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
            proptest::prop_assert!(p.iter().all(|&x| (0.0..=1.0).contains(&x)));
        }
    }
}
