//! Fitting the paper's learners by spec: each base learner once, and votes composed from the
//! fitted members (a vote reuses them, it does not refit).

use std::collections::BTreeMap;
use std::time::Instant;

use crate::error::{Context, Result};
use crate::spec::{HyperParams, ModelSpec, VoteKind};
use lfdnav_ml::ensemble::{VotingClassifier, VotingMode};
use lfdnav_ml::learner::{fit_learner, LearnerKind};
use lfdnav_ml::persist::Model;
use lfdnav_ml::Dataset;

/// The seed of base learner `b` under the run's `seed` (distinct per learner, fixed per run).
pub fn base_seed(seed: u64, b: LearnerKind) -> u64 {
    lfdnav_core::episode::derive_seed(seed, b as u64 + 1)
}

/// A fitted base learner and its fit time.
#[derive(Debug, Clone)]
pub struct Fitted {
    /// The model.
    pub model: Model,
    /// Fit wall time, seconds.
    pub fit_s: f64,
}

/// Fits every base learner in `bases` (once each) on `train`, in order: each fit has the
/// machine to itself, so its `fit_s` is its own (the paper's tables and figures compare them).
pub fn fit_bases(
    bases: &[LearnerKind],
    train: &Dataset,
    hyper: &HyperParams,
    seed: u64,
) -> Result<BTreeMap<LearnerKind, Fitted>> {
    check_keys(bases, hyper)?;
    let distinct = distinct(bases);
    let fitted: Vec<Fitted> =
        distinct.iter().map(|&b| fit_one(b, train, hyper, seed)).collect::<Result<_>>()?;
    Ok(distinct.into_iter().zip(fitted).collect())
}

/// [`fit_bases`] with the fits running at the same time, for a caller that needs the models and
/// not each one's fit time (a DAgger round refitting a vote, timed as a whole): a learner whose
/// fit is mostly sequential (AdaBoost's rounds) then runs beside the parallel ones instead of
/// leaving cores idle. The models are the same as [`fit_bases`]'s (a fit depends on its data,
/// parameters and seed, not on the threads it gets); each `fit_s` is its fit's wall time beside
/// the others.
pub fn fit_bases_together(
    bases: &[LearnerKind],
    train: &Dataset,
    hyper: &HyperParams,
    seed: u64,
) -> Result<BTreeMap<LearnerKind, Fitted>> {
    use rayon::prelude::*;
    check_keys(bases, hyper)?;
    let distinct = distinct(bases);
    let fitted: Vec<Fitted> =
        distinct.par_iter().map(|&b| fit_one(b, train, hyper, seed)).collect::<Result<_>>()?;
    Ok(distinct.into_iter().zip(fitted).collect())
}

/// Each learner of `bases` once, in the order of its first appearance.
fn distinct(bases: &[LearnerKind]) -> Vec<LearnerKind> {
    let mut once = Vec::with_capacity(bases.len());
    for &b in bases {
        if !once.contains(&b) {
            once.push(b);
        }
    }
    once
}

/// Every `--set` key must apply to at least one learner of `bases`.
fn check_keys(bases: &[LearnerKind], hyper: &HyperParams) -> Result<()> {
    for (learner, key, _) in &hyper.entries {
        let applies = bases
            .iter()
            .any(|&b| (learner.is_none() || *learner == Some(b)) && b.defaults().contains_key(key.as_str()));
        if !applies {
            let who = learner
                .map(|b| b.token().to_string())
                .unwrap_or_else(|| bases.iter().map(|b| b.token()).collect::<Vec<_>>().join("/"));
            let known: Vec<&str> = bases
                .iter()
                .filter(|&&b| learner.is_none() || *learner == Some(b))
                .flat_map(|&b| b.defaults().into_keys())
                .collect();
            let hint = lfdnav_ml::learner::closest(key, &known)
                .map(|k| format!(" (did you mean `{k}`?)"))
                .unwrap_or_default();
            return Err(crate::Error::setting("set", format!("{key}: no parameter `{key}` for {who}{hint}")));
        }
    }
    Ok(())
}

/// Fits base learner `b` on `train` with the `hyper` entries that apply to it, timed.
fn fit_one(b: LearnerKind, train: &Dataset, hyper: &HyperParams, seed: u64) -> Result<Fitted> {
    let defaults = b.defaults();
    let params: BTreeMap<String, String> =
        hyper.for_base(b).into_iter().filter(|(k, _)| defaults.contains_key(k.as_str())).collect();
    let t0 = Instant::now();
    let model = fit_learner(b, &params, base_seed(seed, b), train)
        .context_with(|| format!("training {}", b.paper_name()))?;
    Ok(Fitted { model, fit_s: t0.elapsed().as_secs_f64() })
}

/// Fits one base learner on `train` with the `--set`-style `hyper` entries that apply to it and
/// the seed `base_seed(seed, base)` (the same model as `lfdnav train --model TOKEN --seed SEED`).
///
/// ```
/// use lfdnav::prelude::*;
/// let x: Vec<f32> = (0..200).map(|i| (i % 10) as f32).collect();
/// let y: Vec<u32> = (0..200).map(|i| u32::from(i % 10 >= 5)).collect();
/// let data = Dataset::new(x, 1, y, 2)?;
/// let hyper = HyperParams::parse(&["n_estimators=5".to_string()])?;
/// let forest = fit_base(LearnerKind::RandomForest, &data, &hyper, 0)?;
/// assert_eq!(forest.predict_row(&[7.0]), 1);
/// # Ok::<(), lfdnav::Error>(())
/// ```
pub fn fit_base(base: LearnerKind, train: &Dataset, hyper: &HyperParams, seed: u64) -> Result<Model> {
    let mut fitted = fit_bases(&[base], train, hyper, seed)?;
    fitted.remove(&base).map(|f| f.model).context_with(|| format!("{} was not trained", base.paper_name()))
}

/// The model of `spec` from fitted members (a vote reuses them, it does not refit), and its fit
/// time: the sum of its members' (as the paper's figures count it).
pub fn compose(spec: &ModelSpec, fitted: &BTreeMap<LearnerKind, Fitted>) -> Result<(Model, f64)> {
    let get = |b: &LearnerKind| fitted.get(b).context_with(|| format!("{} was not trained", b.paper_name()));
    match spec {
        ModelSpec::Base(b) => {
            let f = get(b)?;
            Ok((f.model.clone(), f.fit_s))
        }
        ModelSpec::Vote { kind, members } => {
            let mut ms = Vec::new();
            let mut t = 0.0;
            for b in members {
                let f = get(b)?;
                ms.push(f.model.clone());
                t += f.fit_s;
            }
            let mode = match kind {
                VoteKind::Hard => VotingMode::Hard,
                VoteKind::Soft => VotingMode::Soft,
            };
            Ok((Model::Voting(VotingClassifier::new(ms, mode, None)?), t))
        }
    }
}
