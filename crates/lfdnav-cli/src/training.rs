//! Training a list of model specs on one data set: fit each base learner once, compose the votes,
//! score everything on held-out rows.

use anyhow::Result;
use lfdnav_ml::metrics::{accuracy, precision_recall_f1, Average};
use lfdnav_ml::persist::Model;
use lfdnav_ml::{Classifier, Dataset};

use crate::data::N_ACTIONS;
use crate::models::{compose, fit_bases};
use crate::spec::{HyperParams, ModelSpec};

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

/// Scores `model` on `test`.
pub fn score(model: &Model, test: &Dataset) -> Result<Metrics> {
    let pred = model.predict(test.features())?;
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
    specs
        .iter()
        .map(|spec| {
            let (model, fit_s) = compose(spec, &fitted)?;
            let metrics = score(&model, test)?;
            Ok(Trained { spec: spec.clone(), model, fit_s, metrics })
        })
        .collect()
}
