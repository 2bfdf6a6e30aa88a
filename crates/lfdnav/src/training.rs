//! Training a list of model specs on one data set: fit each base learner once, compose the votes,
//! score everything on held-out rows.

use std::fmt;
use std::str::FromStr;

use crate::error::{invalid, Context, Result};
use lfdnav_ml::metrics::{accuracy, precision_recall_f1, Average};
use lfdnav_ml::persist::Model;
use std::collections::BTreeMap;

use lfdnav_ml::classifier::argmax;
use lfdnav_ml::ensemble::{finish_vote, Vote};
use lfdnav_ml::{Classifier, Dataset};
use rayon::prelude::*;

use crate::fit::{compose, fit_bases};
use crate::spec::{HyperParams, ModelSpec, VoteKind};
use crate::N_ACTIONS;
use lfdnav_ml::learner::LearnerKind;

/// How the training rows are weighted by their class (the held-out rows are never weighted).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClassWeight {
    /// Every row weighs 1.
    None,
    /// A row of class `c` weighs `(n / (k · n_c))^power`: `power = 1` is scikit-learn's
    /// `class_weight="balanced"` (every class weighs the same in total), `0 < power < 1` leans
    /// part of the way there.
    Balanced {
        /// The exponent, in `(0, 1]`.
        power: f64,
    },
}

impl ClassWeight {
    /// The weight of each row of `data` ([`Dataset::balanced_class_weights`]); `None` for unit
    /// weights. Classes absent from `data` get no weight (no row has them) and do not count.
    pub fn weights(self, data: &Dataset) -> Option<Vec<f32>> {
        match self {
            ClassWeight::None => None,
            ClassWeight::Balanced { power } => Some(data.balanced_class_weights(power)),
        }
    }

    /// `data` with these weights on its rows (unchanged for [`ClassWeight::None`]).
    pub fn apply(self, data: Dataset) -> Result<Dataset> {
        match self.weights(&data) {
            None => Ok(data),
            Some(w) => Ok(data.with_weights(w).context_with(|| "class weights")?),
        }
    }
}

impl FromStr for ClassWeight {
    type Err = crate::Error;
    /// `none`, `balanced` or `balanced:P` with `0 < P ≤ 1`.
    fn from_str(s: &str) -> Result<Self> {
        let s = s.trim().to_ascii_lowercase();
        let (head, power) = match s.split_once(':') {
            None => (s.as_str(), None),
            Some((h, p)) => (h, Some(p)),
        };
        match (head, power) {
            ("none", None) => Ok(ClassWeight::None),
            ("balanced", None) => Ok(ClassWeight::Balanced { power: 1.0 }),
            ("balanced", Some(p)) => {
                let power: f64 = p
                    .trim()
                    .parse()
                    .ok()
                    .context_with(|| format!("class weight `{s}`: `{p}` is not a number"))?;
                if !(power > 0.0 && power <= 1.0) {
                    invalid!("class weight `{s}`: the power must be in (0, 1]");
                }
                Ok(ClassWeight::Balanced { power })
            }
            _ => invalid!("class weight `{s}`: expected none, balanced or balanced:P (0 < P <= 1)"),
        }
    }
}

impl fmt::Display for ClassWeight {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ClassWeight::None => f.write_str("none"),
            ClassWeight::Balanced { power } if *power == 1.0 => f.write_str("balanced"),
            ClassWeight::Balanced { power } => write!(f, "balanced:{power}"),
        }
    }
}

/// Held-out scores in percent: precision, recall and F1 weighted by class support, and their
/// macro averages (every action counts the same). The support-weighted recall equals the
/// accuracy by construction; the macro recall is the mean of the actions' recalls.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Accuracy %.
    pub accuracy: f64,
    /// Support-weighted precision %.
    pub precision: f64,
    /// Support-weighted recall % (equal to the accuracy).
    pub recall: f64,
    /// Support-weighted F1 %.
    pub f1: f64,
    /// Macro-averaged precision % (a class never predicted counts 0, scikit-learn's
    /// `zero_division=0`).
    pub macro_precision: f64,
    /// Macro-averaged recall %.
    pub macro_recall: f64,
    /// Macro-averaged F1 %.
    pub macro_f1: f64,
}

/// Scores predictions `pred` of the rows of `test`.
fn metrics(pred: &[usize], test: &Dataset) -> Result<Metrics> {
    let w = precision_recall_f1(test.labels(), pred, N_ACTIONS, Average::Weighted)?;
    let m = precision_recall_f1(test.labels(), pred, N_ACTIONS, Average::Macro)?;
    Ok(Metrics {
        accuracy: 100.0 * accuracy(test.labels(), pred)?,
        precision: 100.0 * w.precision,
        recall: 100.0 * w.recall,
        f1: 100.0 * w.f1,
        macro_precision: 100.0 * m.precision,
        macro_recall: 100.0 * m.recall,
        macro_f1: 100.0 * m.f1,
    })
}

/// One trained spec.
pub struct Trained {
    /// What it is.
    pub spec: ModelSpec,
    /// The model.
    pub model: Model,
    /// Fit seconds (a vote: the sum of its members').
    pub fit_s: f64,
    /// Held-out scores.
    pub metrics: Metrics,
}

/// Fits the base learners `specs` need (each once), composes every spec and scores it on `test`.
pub fn train_all(
    specs: &[ModelSpec],
    train: &Dataset,
    test: &Dataset,
    hyper: &HyperParams,
    seed: u64,
) -> Result<Vec<Trained>> {
    let mut bases: Vec<_> = specs.iter().flat_map(|s| s.members()).collect();
    bases.sort();
    bases.dedup();
    let fitted = fit_bases(&bases, train, hyper, seed)?;
    // Each base model predicts the held-out rows once; a vote's predictions are combined from its
    // members' exactly as `VotingClassifier` combines them, so 26 models cost 4 predictions.
    let outputs: BTreeMap<LearnerKind, MemberOutputs> =
        fitted.iter().map(|(&b, f)| (b, MemberOutputs::of(&f.model, test))).collect();
    specs
        .iter()
        .map(|spec| {
            let (model, fit_s) = compose(spec, &fitted)?;
            let pred = match spec {
                ModelSpec::Base(b) => outputs[b].labels.clone(),
                ModelSpec::Vote { kind, members } => {
                    let ms: Vec<&MemberOutputs> = members.iter().map(|b| &outputs[b]).collect();
                    vote(&ms, *kind, test.n_rows())
                }
            };
            let metrics = metrics(&pred, test)?;
            Ok(Trained { spec: spec.clone(), model, fit_s, metrics })
        })
        .collect()
}

/// One fitted base model's labels and class probabilities on the held-out rows.
struct MemberOutputs {
    labels: Vec<usize>,
    proba: Vec<f32>,
    classes: usize,
}

impl MemberOutputs {
    fn of(model: &Model, test: &Dataset) -> Self {
        let x = test.features();
        let k = model.n_classes();
        let labels = (0..x.n_rows()).into_par_iter().map(|i| model.predict_row(x.row(i))).collect();
        let mut proba = vec![0f32; x.n_rows() * k];
        proba.par_chunks_mut(k).enumerate().for_each(|(i, out)| model.predict_proba_row(x.row(i), out));
        MemberOutputs { labels, proba, classes: k }
    }
}

/// The vote of `members` (unit weights) on each of `n` rows, combined from their cached outputs
/// with `VotingClassifier`'s own arithmetic ([`Vote::add_to`], [`finish_vote`], ties to the lowest
/// class), so the scores equal those of the composed models.
fn vote(members: &[&MemberOutputs], kind: VoteKind, n: usize) -> Vec<usize> {
    let total = members.len() as f32;
    let k = members.first().map_or(N_ACTIONS, |m| m.classes);
    let mut acc = vec![0f32; k];
    (0..n)
        .map(|i| {
            acc.iter_mut().for_each(|a| *a = 0.0);
            for m in members {
                let v = match kind {
                    VoteKind::Hard => Vote::Label(m.labels[i]),
                    VoteKind::Soft => Vote::Proba(&m.proba[i * k..(i + 1) * k]),
                };
                v.add_to(1.0, &mut acc);
            }
            finish_vote(&mut acc, total);
            argmax(&acc)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn score(model: &Model, test: &Dataset) -> Result<Metrics> {
        metrics(&model.predict(test.features())?, test)
    }

    #[test]
    fn cached_vote_scores_equal_the_composed_models() {
        // Noisy labels so that the members disagree and votes tie.
        let n = 600;
        let x: Vec<f32> = (0..n * 11).map(|i| ((i * 7919) % 1000) as f32 / 100.0).collect();
        let y: Vec<u32> =
            (0..n).map(|i| ((x[i * 11] + x[i * 11 + 3] * 0.7) as u32 + (i % 3) as u32) % 8).collect();
        let data = Dataset::new(x, 11, y, N_ACTIONS).unwrap();
        let (train, test) = lfdnav_ml::synth::train_test_split(&data, 0.7, 1);
        let hyper = HyperParams::parse(&["n_estimators=5".to_string()]).unwrap();
        let trained = train_all(&ModelSpec::paper_models(), &train, &test, &hyper, 3).unwrap();
        assert_eq!(trained.len(), 26);
        for t in &trained {
            assert_eq!(t.metrics, score(&t.model, &test).unwrap(), "{}", t.spec);
        }
    }

    #[test]
    fn balanced_weights_give_every_present_class_the_same_total() {
        let labels = [0u32, 0, 0, 1, 2, 2, 0, 0];
        let data = Dataset::new(vec![0.0; labels.len()], 1, labels.to_vec(), 5).unwrap();
        let w = ClassWeight::Balanced { power: 1.0 }.weights(&data).unwrap();
        let total =
            |c: u32| -> f32 { labels.iter().zip(&w).filter(|&(&l, _)| l == c).map(|(_, &w)| w).sum() };
        // n = 8 rows over k = 3 present classes: each class sums to 8/3 (classes 3 and 4 are absent).
        for c in 0..3 {
            assert!((total(c) - 8.0 / 3.0).abs() < 1e-5, "class {c}: {}", total(c));
        }
        assert!((w[3] - 8.0 / 3.0).abs() < 1e-6);
        assert!(ClassWeight::None.weights(&data).is_none());
        // Half-way: the square root of the balanced weight.
        let h = ClassWeight::Balanced { power: 0.5 }.weights(&data).unwrap();
        assert!((h[0] - (8.0f32 / 15.0).sqrt()).abs() < 1e-6);
    }

    #[test]
    fn class_weight_parses_and_prints_back() {
        for s in ["none", "balanced", "balanced:0.5"] {
            assert_eq!(s.parse::<ClassWeight>().unwrap().to_string(), s);
        }
        assert_eq!("balanced:1".parse::<ClassWeight>().unwrap(), ClassWeight::Balanced { power: 1.0 });
        for bad in ["", "uniform", "balanced:0", "balanced:2", "balanced:x", "none:1"] {
            assert!(bad.parse::<ClassWeight>().is_err(), "{bad} should be refused");
        }
    }

    #[test]
    fn weighting_the_rare_class_raises_its_recall() {
        // One feature; class 1 is rare and overlaps class 0: unweighted trees mostly say 0 there.
        let n = 400;
        let x: Vec<f32> = (0..n).map(|i| (i % 20) as f32).collect();
        let y: Vec<u32> = (0..n).map(|i| u32::from(i % 20 >= 15 && i % 3 == 0)).collect();
        let data = Dataset::new(x, 1, y, 2).unwrap();
        let hyper = HyperParams::parse(&["n_estimators=5".to_string()]).unwrap();
        let specs = [ModelSpec::Base(LearnerKind::RandomForest)];
        let rare_hits = |d: &Dataset| {
            let t = &train_all(&specs, d, &data, &hyper, 0).unwrap()[0];
            let p = t.model.predict(data.features()).unwrap();
            p.iter().zip(data.labels()).filter(|&(&p, &l)| l == 1 && p == 1).count()
        };
        let plain = rare_hits(&data);
        let weighted = rare_hits(&ClassWeight::Balanced { power: 1.0 }.apply(data.clone()).unwrap());
        assert!(weighted > plain, "weighted {weighted} vs plain {plain}");
    }
}
