//! AdaBoost, multi-class SAMME (scikit-learn's `AdaBoostClassifier`, `algorithm="SAMME"`).
//!
//! With `K` classes and normalised sample weights `w`, round `m` fits a member on `w`, takes its
//! weighted error `err`, and
//! - stops with member weight 1 when `err <= 0`;
//! - drops the member and stops when `err >= 1 - 1/K` (an error if it was the first);
//! - otherwise weighs it `alpha = learning_rate * (ln((1 - err) / err) + ln(K - 1))` and, unless
//!   it is the last round, multiplies the weights of misclassified rows by `exp(alpha)` and
//!   renormalises.
//!
//! The decision for class `c` is `Σ_m alpha_m * (1 if member m predicts c else -1/(K-1)) / Σ alpha`
//! and the probabilities are `softmax(decision / (K - 1))`, which for `K = 2` equals
//! scikit-learn's `softmax([-d/2, d/2])` of its binary decision `d`.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{check_members, derive_seed};
use crate::classifier::{argmax, check_width, Classifier, Fit, WeightedFit};
use crate::dataset::{Dataset, FeaturesView};
use crate::error::{MlError, Result};
use crate::tree::{DecisionTreeParams, DecisionTreeValidParams};

/// Unchecked AdaBoost parameters over a checked base learner `P`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdaBoostParams<P> {
    base: P,
    n_estimators: usize,
    learning_rate: f64,
    seed: u64,
}

impl AdaBoostParams<DecisionTreeValidParams> {
    /// scikit-learn's default: depth-1 trees (stumps), 50 rounds, learning rate 1.
    pub fn stumps() -> Self {
        let stump = DecisionTreeParams::default().max_depth(Some(1)).check().expect("valid stump params");
        AdaBoostParams::new(stump)
    }
}

impl<P> AdaBoostParams<P> {
    /// AdaBoost of `base` with 50 rounds, learning rate 1, seed 0.
    pub fn new(base: P) -> Self {
        AdaBoostParams { base, n_estimators: 50, learning_rate: 1.0, seed: 0 }
    }
    /// Maximum number of rounds (≥ 1).
    pub fn n_estimators(mut self, n: usize) -> Self {
        self.n_estimators = n;
        self
    }
    /// Shrinks every member weight (> 0).
    pub fn learning_rate(mut self, lr: f64) -> Self {
        self.learning_rate = lr;
        self
    }
    /// Seed of the members (round `m` uses a seed derived from it and `m`).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Validates the parameters.
    pub fn check(self) -> Result<AdaBoostValidParams<P>> {
        if !(1..=crate::MAX_ESTIMATORS).contains(&self.n_estimators) {
            return Err(MlError::InvalidParam {
                name: "n_estimators".into(),
                message: format!("{} is not in 1..={}", self.n_estimators, crate::MAX_ESTIMATORS),
            });
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(MlError::InvalidParam {
                name: "learning_rate".into(),
                message: format!("must be finite and > 0, got {}", self.learning_rate),
            });
        }
        Ok(AdaBoostValidParams(self))
    }
}

/// Checked AdaBoost parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdaBoostValidParams<P>(AdaBoostParams<P>);

impl<P> Fit for AdaBoostValidParams<P>
where
    P: WeightedFit + Sync,
    P::Model: Classifier,
{
    type Model = AdaBoostClassifier<P::Model>;
    fn fit(&self, data: &Dataset) -> Result<Self::Model> {
        let p = &self.0;
        let k = data.n_classes();
        if k < 2 {
            return Err(MlError::InvalidData("AdaBoost needs at least 2 classes".into()));
        }
        let prepared = p.base.prepare(data)?;
        let mut w: Vec<f64> = match data.weights() {
            Some(w) => w.iter().map(|&x| x as f64).collect(),
            None => vec![1.0; data.n_rows()],
        };
        let s: f64 = w.iter().sum();
        w.iter_mut().for_each(|x| *x /= s);
        let (mut estimators, mut alphas, mut errors) = (Vec::new(), Vec::new(), Vec::new());
        for m in 0..p.n_estimators {
            let wf: Vec<f32> = w.iter().map(|&x| x as f32).collect();
            let model = p.base.fit_weighted(&prepared, data, &wf, derive_seed(p.seed, m as u64))?;
            let x = data.features();
            let incorrect: Vec<bool> = (0..data.n_rows())
                .into_par_iter()
                .map(|i| model.predict_row(x.row(i)) != data.labels()[i] as usize)
                .collect();
            let total: f64 = w.iter().sum();
            let err = w.iter().zip(&incorrect).filter(|&(_, &bad)| bad).map(|(w, _)| w).sum::<f64>() / total;
            if err <= 0.0 {
                estimators.push(model);
                alphas.push(1.0);
                errors.push(0.0);
                break;
            }
            if err >= 1.0 - 1.0 / k as f64 {
                if estimators.is_empty() {
                    return Err(MlError::InvalidData(
                        "the base learner is worse than random; AdaBoost cannot be fitted".into(),
                    ));
                }
                break;
            }
            let alpha = p.learning_rate * (((1.0 - err) / err).ln() + (k as f64 - 1.0).ln());
            estimators.push(model);
            alphas.push(alpha);
            errors.push(err);
            if m + 1 == p.n_estimators {
                break;
            }
            let boost = alpha.exp();
            for (wi, &bad) in w.iter_mut().zip(&incorrect) {
                if bad && *wi > 0.0 {
                    *wi *= boost;
                }
            }
            let s: f64 = w.iter().sum();
            if !s.is_finite() || s <= 0.0 {
                break;
            }
            w.iter_mut().for_each(|x| *x /= s);
        }
        AdaBoostClassifier::new(estimators, alphas, errors)
    }
}

/// A fitted SAMME ensemble.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AdaBoostIn<M>", into = "AdaBoostRepr<M>")]
#[serde(bound(
    serialize = "M: Serialize + Clone",
    deserialize = "M: serde::de::DeserializeOwned + Classifier"
))]
pub struct AdaBoostClassifier<M> {
    estimators: Vec<M>,
    estimator_weights: Vec<f64>,
    estimator_errors: Vec<f64>,
    n_features: usize,
    n_classes: usize,
}

/// What [`AdaBoostClassifier`] deserializes from (members parsed one by one, for error places).
#[derive(Deserialize)]
pub struct AdaBoostIn<M> {
    estimators: super::Members<M, super::EstimatorsField>,
    estimator_weights: Vec<f64>,
    estimator_errors: Vec<f64>,
}

impl<M: serde::de::DeserializeOwned + Classifier> TryFrom<AdaBoostIn<M>> for AdaBoostClassifier<M> {
    type Error = String;
    fn try_from(r: AdaBoostIn<M>) -> std::result::Result<Self, String> {
        AdaBoostRepr {
            estimators: r.estimators.0,
            estimator_weights: r.estimator_weights,
            estimator_errors: r.estimator_errors,
        }
        .try_into()
    }
}

/// Serialized form of [`AdaBoostClassifier`].
#[derive(Serialize)]
pub struct AdaBoostRepr<M> {
    estimators: Vec<M>,
    estimator_weights: Vec<f64>,
    estimator_errors: Vec<f64>,
}

impl<M: Clone> From<AdaBoostClassifier<M>> for AdaBoostRepr<M> {
    fn from(a: AdaBoostClassifier<M>) -> Self {
        AdaBoostRepr {
            estimators: a.estimators,
            estimator_weights: a.estimator_weights,
            estimator_errors: a.estimator_errors,
        }
    }
}

impl<M: Classifier> TryFrom<AdaBoostRepr<M>> for AdaBoostClassifier<M> {
    type Error = String;
    fn try_from(r: AdaBoostRepr<M>) -> std::result::Result<Self, String> {
        let (n_features, n_classes) =
            check_members(&r.estimators).map_err(|e| e.replace("members", "estimators"))?;
        let n = r.estimators.len();
        if r.estimator_weights.len() != n || r.estimator_errors.len() != n {
            return Err(format!(
                "{n} estimators but {} estimator_weights and {} estimator_errors",
                r.estimator_weights.len(),
                r.estimator_errors.len()
            ));
        }
        if let Some(i) = r.estimator_weights.iter().position(|a| !a.is_finite() || *a <= 0.0) {
            return Err(format!("estimator_weights[{i}]: must be finite and > 0"));
        }
        if n_classes < 2 {
            return Err("AdaBoost needs at least 2 classes".into());
        }
        Ok(AdaBoostClassifier {
            estimators: r.estimators,
            estimator_weights: r.estimator_weights,
            estimator_errors: r.estimator_errors,
            n_features,
            n_classes,
        })
    }
}

impl<M: Classifier> AdaBoostClassifier<M> {
    /// An ensemble from fitted members, their weights `alpha` (finite, > 0) and errors.
    pub fn new(estimators: Vec<M>, estimator_weights: Vec<f64>, estimator_errors: Vec<f64>) -> Result<Self> {
        AdaBoostRepr { estimators, estimator_weights, estimator_errors }
            .try_into()
            .map_err(MlError::InvalidData)
    }
    /// The members.
    pub fn estimators(&self) -> &[M] {
        &self.estimators
    }
    /// Member weights (`alpha`).
    pub fn estimator_weights(&self) -> &[f64] {
        &self.estimator_weights
    }
    /// Weighted training error of each member.
    pub fn estimator_errors(&self) -> &[f64] {
        &self.estimator_errors
    }
}

impl<M: Classifier> Classifier for AdaBoostClassifier<M> {
    fn n_features(&self) -> usize {
        self.n_features
    }
    fn n_classes(&self) -> usize {
        self.n_classes
    }
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        let mut votes = [0f64; 64];
        let mut heap;
        let s: &mut [f64] = if self.n_classes <= 64 {
            &mut votes[..self.n_classes]
        } else {
            heap = vec![0f64; self.n_classes];
            &mut heap
        };
        for (m, &a) in self.estimators.iter().zip(&self.estimator_weights) {
            s[m.predict_row(row)] += a;
        }
        self.votes_to_proba(s, out);
    }

    /// Member-major over blocks of rows (in parallel over blocks): each member votes for every
    /// row of a block before the next, the votes of a row added in member order as
    /// [`Classifier::predict_proba_row`] adds them, so the result is bit-identical to it.
    fn predict_proba(&self, x: FeaturesView<'_>) -> Result<Vec<f32>> {
        check_width(self.n_features, x)?;
        let k = self.n_classes;
        let mut out = vec![0f32; x.n_rows() * k];
        out.par_chunks_mut(BLOCK * k).enumerate().for_each(|(b, block)| {
            let n = block.len() / k;
            let mut votes = vec![0f64; n * k];
            for (m, &a) in self.estimators.iter().zip(&self.estimator_weights) {
                for (i, v) in votes.chunks_exact_mut(k).enumerate() {
                    v[m.predict_row(x.row(b * BLOCK + i))] += a;
                }
            }
            for (v, o) in votes.chunks_exact_mut(k).zip(block.chunks_exact_mut(k)) {
                self.votes_to_proba(v, o);
            }
        });
        Ok(out)
    }

    fn predict(&self, x: FeaturesView<'_>) -> Result<Vec<usize>> {
        Ok(self.predict_proba(x)?.chunks(self.n_classes).map(argmax).collect())
    }
}

/// Rows per block of batch prediction.
const BLOCK: usize = 1024;

impl<M> AdaBoostClassifier<M> {
    /// Turns one row's summed member weights per class `s` into probabilities (`out`).
    fn votes_to_proba(&self, s: &mut [f64], out: &mut [f32]) {
        let k = self.n_classes as f64;
        let total: f64 = self.estimator_weights.iter().sum();
        // decision_c = (S_c - (A - S_c)/(K-1)) / A, then softmax(decision / (K-1)).
        let mut max = f64::NEG_INFINITY;
        for v in s.iter_mut() {
            *v = (*v - (total - *v) / (k - 1.0)) / total / (k - 1.0);
            max = max.max(*v);
        }
        let mut sum = 0.0;
        for v in s.iter_mut() {
            *v = (*v - max).exp();
            sum += *v;
        }
        for (o, &v) in out.iter_mut().zip(s.iter()) {
            *o = (v / sum) as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x = 0..6, labels 0,0,1,1,2,2: the SAMME rounds worked out by hand.
    #[test]
    fn two_stump_rounds_match_hand_computed_samme() {
        let d = Dataset::new(vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0], 1, vec![0, 0, 1, 1, 2, 2], 3).unwrap();
        let ada = AdaBoostParams::stumps().n_estimators(2).check().unwrap().fit(&d).unwrap();
        // Round 1: the stump cuts at 1.5 (gini ties with 3.5; the lower cut is found first), its
        // right leaf predicts class 1, so rows 4 and 5 are wrong: err = 2/6,
        // alpha = ln((2/3)/(1/3)) + ln 2 = ln 4. Misclassified weights grow 4x: after normalising,
        // rows 0..4 weigh 1/12 and rows 4, 5 weigh 1/3.
        assert_eq!(ada.estimators()[0].nodes()[0].threshold, 1.5);
        assert!((ada.estimator_errors()[0] - 1.0 / 3.0).abs() < 1e-6);
        assert!((ada.estimator_weights()[0] - 4f64.ln()).abs() < 1e-6);
        // Round 2: the best gini cut is now 3.5 (left {0,0,1,1} predicts class 0 by the
        // lowest-index tie rule), wrong on rows 2, 3: err = 2/12, alpha = ln 5 + ln 2 = ln 10.
        assert_eq!(ada.estimators()[1].nodes()[0].threshold, 3.5);
        assert!((ada.estimator_errors()[1] - 1.0 / 6.0).abs() < 1e-6);
        assert!((ada.estimator_weights()[1] - 10f64.ln()).abs() < 1e-6);
        // x = 0: both stumps say class 0, decision = [1, -1/2, -1/2], proba = softmax(decision / 2).
        let e = [0.5f64.exp(), (-0.25f64).exp(), (-0.25f64).exp()];
        let sum: f64 = e.iter().sum();
        let mut p = [0f32; 3];
        ada.predict_proba_row(&[0.0], &mut p);
        for c in 0..3 {
            assert!((p[c] as f64 - e[c] / sum).abs() < 1e-6, "{p:?}");
        }
        // x = 2: stump 1 says 1 (ln 4), stump 2 says 0 (ln 10): class 0 wins.
        assert_eq!(ada.predict_row(&[2.0]), 0);
    }

    #[test]
    fn perfect_first_member_stops_with_weight_one() {
        let d = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![0, 0, 1, 1], 2).unwrap();
        let ada = AdaBoostParams::stumps().check().unwrap().fit(&d).unwrap();
        assert_eq!(ada.estimators().len(), 1);
        assert_eq!(ada.estimator_weights(), &[1.0]);
        assert_eq!(ada.predict_row(&[3.0]), 1);
    }

    /// The member-major batch path (blocks of rows in parallel) equals row-by-row prediction
    /// bit for bit, over more than one block.
    #[test]
    fn batch_prediction_equals_row_by_row() {
        let data = crate::synth::blobs(2500, 3, 4, 1.5, 3);
        let ada = AdaBoostParams::stumps().n_estimators(12).check().unwrap().fit(&data).unwrap();
        assert!(ada.estimators().len() > 3);
        let batch = ada.predict_proba(data.features()).unwrap();
        let classes = ada.predict(data.features()).unwrap();
        let mut want = [0f32; 4];
        for i in 0..data.n_rows() {
            ada.predict_proba_row(data.features().row(i), &mut want);
            assert_eq!(
                batch[i * 4..i * 4 + 4].iter().map(|p| p.to_bits()).collect::<Vec<_>>(),
                want.map(f32::to_bits),
                "row {i}"
            );
            assert_eq!(classes[i], ada.predict_row(data.features().row(i)), "row {i}");
        }
        let narrow = crate::dataset::FeaturesView::new(&[0.0; 4], 2).unwrap();
        assert!(ada.predict_proba(narrow).is_err());
    }

    #[test]
    fn rejects_bad_params() {
        assert!(AdaBoostParams::stumps().n_estimators(0).check().is_err());
        assert!(AdaBoostParams::stumps().learning_rate(0.0).check().is_err());
        assert!(AdaBoostParams::stumps().learning_rate(f64::NAN).check().is_err());
    }
}
