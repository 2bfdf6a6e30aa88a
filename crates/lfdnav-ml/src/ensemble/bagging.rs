//! Bagging: members fitted on bootstrap samples (as per-row counts used as weights), in
//! parallel, averaged by their class probabilities (scikit-learn's `BaggingClassifier`).
//! Generic over any [`WeightedFit`] learner.

use std::sync::Arc;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{add_proba, bootstrap_counts, check_members, derive_seed};
use crate::classifier::{Classifier, Fit, WeightedFit};
use crate::dataset::Dataset;
use crate::error::{MlError, Result};
use crate::tree::{DecisionTreeParams, DecisionTreeValidParams};

/// Unchecked bagging parameters over a checked base learner `P`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaggingParams<P> {
    base: P,
    n_estimators: usize,
    bootstrap: bool,
    seed: u64,
}

impl BaggingParams<DecisionTreeValidParams> {
    /// The paper's bagging: 10 fully grown CART trees (scikit-learn's defaults).
    pub fn trees() -> Self {
        BaggingParams::new(DecisionTreeParams::default().check().expect("default tree params are valid"))
    }
}

impl<P> BaggingParams<P> {
    /// Bagging of `base` with 10 members, bootstrap on, seed 0.
    pub fn new(base: P) -> Self {
        BaggingParams { base, n_estimators: 10, bootstrap: true, seed: 0 }
    }
    /// Number of members (≥ 1).
    pub fn n_estimators(mut self, n: usize) -> Self {
        self.n_estimators = n;
        self
    }
    /// Whether members see bootstrap samples (otherwise every row, weight 1: only the member
    /// seeds differ).
    pub fn bootstrap(mut self, on: bool) -> Self {
        self.bootstrap = on;
        self
    }
    /// Seed of the bootstrap samples and member seeds.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Validates the parameters.
    pub fn check(self) -> Result<BaggingValidParams<P>> {
        if !(1..=crate::MAX_ESTIMATORS).contains(&self.n_estimators) {
            return Err(MlError::InvalidParam {
                name: "n_estimators".into(),
                message: format!("{} is not in 1..={}", self.n_estimators, crate::MAX_ESTIMATORS),
            });
        }
        Ok(BaggingValidParams(self))
    }
}

/// Checked bagging parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaggingValidParams<P>(BaggingParams<P>);

impl<P> BaggingValidParams<P> {
    /// The base learner.
    pub fn base(&self) -> &P {
        &self.0.base
    }
    /// Number of members.
    pub fn n_estimators(&self) -> usize {
        self.0.n_estimators
    }
    /// Seed.
    pub fn seed(&self) -> u64 {
        self.0.seed
    }

    /// Fits on data already prepared by the base learner (shared with other ensembles).
    pub fn fit_prepared(&self, prepared: &P::Prepared, data: &Dataset) -> Result<BaggingClassifier<P::Model>>
    where
        P: WeightedFit + Sync,
        P::Model: Classifier,
    {
        let n = data.n_rows();
        let p = &self.0;
        let estimators = (0..p.n_estimators)
            .into_par_iter()
            .map(|i| {
                let counts = if p.bootstrap {
                    bootstrap_counts(n, derive_seed(p.seed, 2 * i as u64))
                } else {
                    vec![1; n]
                };
                let weights: Vec<f32> = match data.weights() {
                    Some(w) => counts.iter().zip(w).map(|(&c, &w)| c as f32 * w).collect(),
                    None => counts.iter().map(|&c| c as f32).collect(),
                };
                p.base.fit_weighted(prepared, data, &weights, derive_seed(p.seed, 2 * i as u64 + 1))
            })
            .collect::<Result<Vec<_>>>()?;
        BaggingClassifier::new(estimators)
    }
}

impl<P> Fit for BaggingValidParams<P>
where
    P: WeightedFit + Sync,
    P::Model: Classifier,
{
    type Model = BaggingClassifier<P::Model>;
    fn fit(&self, data: &Dataset) -> Result<Self::Model> {
        let prepared = self.0.base.prepare(data)?;
        self.fit_prepared(&prepared, data)
    }
}

/// A fitted bagging ensemble: the mean of its members' class probabilities.
///
/// The members are shared (`Arc`): a clone — a model reused by several votes, a round-0 model
/// kept beside later ones — costs no copy of the trees.
///
/// ```
/// use lfdnav_ml::{ensemble::BaggingParams, synth, Classifier, Fit};
/// let d = synth::blobs(300, 2, 3, 3.0, 1);
/// let bag = BaggingParams::trees().n_estimators(5).check().unwrap().fit(&d).unwrap();
/// assert_eq!(bag.estimators().len(), 5);
/// let mut p = [0f32; 3];
/// bag.predict_proba_row(d.features().row(0), &mut p);
/// assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "BaggingIn<M>", into = "BaggingRepr<M>")]
#[serde(bound(
    serialize = "M: Serialize + Clone",
    deserialize = "M: serde::de::DeserializeOwned + Classifier"
))]
pub struct BaggingClassifier<M> {
    estimators: Arc<[M]>,
    n_features: usize,
    n_classes: usize,
}

/// Serialized form of [`BaggingClassifier`].
#[derive(Serialize)]
pub struct BaggingRepr<M> {
    estimators: Vec<M>,
}

/// What [`BaggingClassifier`] deserializes from (members parsed one by one, for error places).
#[derive(Deserialize)]
pub struct BaggingIn<M> {
    estimators: super::Members<M, super::EstimatorsField>,
}

impl<M: serde::de::DeserializeOwned + Classifier> TryFrom<BaggingIn<M>> for BaggingClassifier<M> {
    type Error = String;
    fn try_from(r: BaggingIn<M>) -> std::result::Result<Self, String> {
        BaggingClassifier::from_members(r.estimators.0)
    }
}

impl<M: Clone> From<BaggingClassifier<M>> for BaggingRepr<M> {
    fn from(b: BaggingClassifier<M>) -> Self {
        BaggingRepr { estimators: b.estimators.to_vec() }
    }
}

impl<M: Classifier> BaggingClassifier<M> {
    fn from_members(estimators: Vec<M>) -> std::result::Result<Self, String> {
        let (n_features, n_classes) =
            check_members(&estimators).map_err(|e| e.replace("members", "estimators"))?;
        Ok(BaggingClassifier { estimators: estimators.into(), n_features, n_classes })
    }
    /// An ensemble of fitted members (at least one, all with the same feature and class counts).
    pub fn new(estimators: Vec<M>) -> Result<Self> {
        Self::from_members(estimators).map_err(MlError::InvalidData)
    }
    /// The members.
    pub fn estimators(&self) -> &[M] {
        &self.estimators
    }
}

impl<M: Classifier> Classifier for BaggingClassifier<M> {
    fn n_features(&self) -> usize {
        self.n_features
    }
    fn n_classes(&self) -> usize {
        self.n_classes
    }
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for m in self.estimators.iter() {
            add_proba(m, row, 1.0, out);
        }
        let inv = 1.0 / self.estimators.len() as f32;
        out.iter_mut().for_each(|o| *o *= inv);
    }
}
