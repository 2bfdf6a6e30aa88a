//! Training a list of model specs on one data set: fit each base learner once, compose the votes,
//! score everything on held-out rows.

use anyhow::Result;
use lfdnav_ml::metrics::{accuracy, precision_recall_f1, Average};
use lfdnav_ml::persist::Model;
use std::collections::BTreeMap;

use lfdnav_ml::classifier::argmax;
use lfdnav_ml::{Classifier, Dataset};
use rayon::prelude::*;

use crate::data::N_ACTIONS;
use crate::models::{compose, fit_bases};
use crate::spec::{Base, HyperParams, ModelSpec, VoteKind};

/// Held-out scores in percent (precision, recall and F1 weighted by class support).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// Accuracy %.
    pub accuracy: f64,
    /// Support-weighted precision %.
    pub precision: f64,
    /// Support-weighted recall %.
    pub recall: f64,
    /// Support-weighted F1 %.
    pub f1: f64,
    /// Macro-averaged F1 % (every action counts the same).
    pub macro_f1: f64,
}

/// Scores predictions `pred` of the rows of `test`.
fn metrics(pred: &[usize], test: &Dataset) -> Result<Metrics> {
    let pred = pred.to_vec();
    let w = precision_recall_f1(test.labels(), &pred, N_ACTIONS, Average::Weighted)?;
    let m = precision_recall_f1(test.labels(), &pred, N_ACTIONS, Average::Macro)?;
    Ok(Metrics {
        accuracy: 100.0 * accuracy(test.labels(), &pred)?,
        precision: 100.0 * w.precision,
        recall: 100.0 * w.recall,
        f1: 100.0 * w.f1,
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
    let outputs: BTreeMap<Base, MemberOutputs> =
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

/// The vote of `members` (unit weights) on each of `n` rows: a hard vote adds 1 to each member's
/// label, a soft vote adds the members' probabilities, in member order; the sum is divided by the
/// member count and the first largest class wins — `VotingClassifier`'s arithmetic.
fn vote(members: &[&MemberOutputs], kind: VoteKind, n: usize) -> Vec<usize> {
    let total = members.len() as f32;
    let k = members.first().map_or(N_ACTIONS, |m| m.classes);
    (0..n)
        .map(|i| {
            let mut acc = vec![0f32; k];
            for m in members {
                match kind {
                    VoteKind::Hard => acc[m.labels[i]] += 1.0,
                    VoteKind::Soft => {
                        for (a, &p) in acc.iter_mut().zip(&m.proba[i * k..(i + 1) * k]) {
                            *a += p;
                        }
                    }
                }
            }
            acc.iter_mut().for_each(|a| *a /= total);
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
}
