//! Fitting the paper's learners by spec, composing votes from fitted members, loading model files
//! (lfdnav's or real XGBoost's), and driving a classifier as a robot policy.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use lfdnav_core::episode::{Policy, StepContext};
use lfdnav_core::memory::{FeatureSet, MAX_FEATURES};
use lfdnav_core::Action;
use lfdnav_ml::ensemble::{VotingClassifier, VotingMode};
use lfdnav_ml::learner::{fit_learner, LearnerKind};
use lfdnav_ml::persist::Model;
use lfdnav_ml::{Classifier, Dataset, XgbClassifier};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::data::N_ACTIONS;
use crate::spec::{Base, HyperParams, ModelSpec, VoteKind};

/// The ml learner behind a base token.
pub fn learner_kind(b: Base) -> LearnerKind {
    match b {
        Base::Rf => LearnerKind::RandomForest,
        Base::Xgb => LearnerKind::GradientBoosting,
        Base::Ada => LearnerKind::AdaBoost,
        Base::Bag => LearnerKind::Bagging,
    }
}

/// The seed of base learner `b` under the run's `seed` (distinct per learner, fixed per run).
pub fn base_seed(seed: u64, b: Base) -> u64 {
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

/// Fits every base learner in `bases` (once each) on `train`, in order.
pub fn fit_bases(
    bases: &[Base],
    train: &Dataset,
    hyper: &HyperParams,
    seed: u64,
) -> Result<BTreeMap<Base, Fitted>> {
    // Every key must apply to at least one learner of the run.
    for (learner, key, _) in &hyper.entries {
        let applies = bases.iter().any(|&b| {
            (learner.is_none() || *learner == Some(b))
                && learner_kind(b).defaults().contains_key(key.as_str())
        });
        if !applies {
            let who = learner
                .map(|b| b.token().to_string())
                .unwrap_or_else(|| bases.iter().map(|b| b.token()).collect::<Vec<_>>().join("/"));
            bail!("--set {key}: no parameter `{key}` for {who}");
        }
    }
    let mut out = BTreeMap::new();
    for &b in bases {
        if out.contains_key(&b) {
            continue;
        }
        let kind = learner_kind(b);
        let defaults = kind.defaults();
        let params: BTreeMap<String, String> =
            hyper.for_base(b).into_iter().filter(|(k, _)| defaults.contains_key(k.as_str())).collect();
        let t0 = Instant::now();
        let model = fit_learner(kind, &params, base_seed(seed, b), train)
            .with_context(|| format!("training {}", b.paper_name()))?;
        out.insert(b, Fitted { model, fit_s: t0.elapsed().as_secs_f64() });
    }
    Ok(out)
}

/// The model of `spec` from fitted members (a vote reuses them, it does not refit), and its fit
/// time: the sum of its members' (as the paper's figures count it).
pub fn compose(spec: &ModelSpec, fitted: &BTreeMap<Base, Fitted>) -> Result<(Model, f64)> {
    let get = |b: &Base| fitted.get(b).with_context(|| format!("{} was not trained", b.paper_name()));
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

/// A model file: lfdnav's envelope (plain or gzip-compressed) or a real XGBoost JSON model, told
/// apart by content.
pub fn load_model(path: &Path) -> Result<Model> {
    let text =
        lfdnav_ml::persist::read_text(path).with_context(|| format!("cannot read {}", path.display()))?;
    // Which top-level keys are there, read without building the model (values are skipped).
    #[derive(serde::Deserialize)]
    struct Head {
        format: Option<serde::de::IgnoredAny>,
        learner: Option<serde::de::IgnoredAny>,
    }
    let head: Head =
        serde_json::from_str(&text).with_context(|| format!("{}: not a JSON model file", path.display()))?;
    let model = if head.format.is_some() {
        lfdnav_ml::persist::from_json(&text, Some(path))?
    } else if head.learner.is_some() {
        Model::XgBoost(XgbClassifier::load(path)?)
    } else {
        bail!(
            "{}: neither an lfdnav model (no \"format\") nor an XGBoost model (no \"learner\")",
            path.display()
        );
    };
    Ok(model)
}

/// The feature set a model takes, recognised by its number of features: 11 = the paper's
/// (`d1..d8,gr,dg,dr`), 13 = with memory (`...,prev,visits`); anything else is an error naming
/// `path`.
pub fn model_features(model: &Model, path: &Path) -> Result<FeatureSet> {
    let n = model.n_features();
    FeatureSet::from_len(n).with_context(|| {
        format!(
            "{}: the model takes {n} features; a navigation policy takes the 11 of {} (paper) or the 13 of \
             {} (--features memory)",
            path.display(),
            FeatureSet::Paper.names().join(","),
            FeatureSet::Memory.names().join(",")
        )
    })
}

/// Checks that `model` can drive the robot: 11 (paper) or 13 (memory) features in, at most 8
/// classes out.
pub fn check_policy_model(model: &Model, path: &Path) -> Result<()> {
    model_features(model, path)?;
    if model.n_classes() > N_ACTIONS {
        bail!(
            "{}: the model has {} classes; there are {N_ACTIONS} actions",
            path.display(),
            model.n_classes()
        );
    }
    Ok(())
}

/// A classifier driving the robot: the row of its feature set in (the observation's 11 numbers,
/// then `prev,visits` for a 13-feature model), the predicted action out.
///
/// A memory model's action depends on the episode's history, so it reports
/// [`Policy::is_deterministic`]` == false`: loop detection does not apply, and a cycle ends at
/// the step limit (counted as a step limit).
pub struct ClassifierPolicy<'a, C: Classifier + ?Sized>(pub &'a C);

impl<C: Classifier + ?Sized> ClassifierPolicy<'_, C> {
    fn features(&self) -> FeatureSet {
        // check_policy_model guarantees 11 or 13.
        FeatureSet::from_len(self.0.n_features()).unwrap_or(FeatureSet::Paper)
    }
}

impl<C: Classifier + ?Sized> Policy for ClassifierPolicy<'_, C> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        let mut buf = [0.0; MAX_FEATURES];
        let row = self.features().fill(ctx.observation, ctx.memory, &mut buf);
        let class = self.0.predict_row(row);
        // check_policy_model guarantees class < 8.
        Action::from_index(class).unwrap_or(Action::Forward)
    }

    fn is_deterministic(&self) -> bool {
        self.features() == FeatureSet::Paper
    }
}

/// How a sampling policy picks its action from the model's class probabilities (`lfdnav eval
/// --sample-temperature T [--sample-floor P]`, off by default): classes below `floor` are
/// dropped, the rest weighted by `p^(1/T)` and one is drawn. A small `T` approaches the argmax; a
/// memoryless policy that samples can leave a cycle that its argmax would repeat forever.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActionSampling {
    /// The temperature `T > 0`.
    pub temperature: f32,
    /// Classes with probability below this (`0 <= floor < 1`) are never drawn.
    pub floor: f32,
}

impl ActionSampling {
    /// Checks the settings (a finite `T > 0`, `0 <= floor < 1`).
    pub fn new(temperature: f32, floor: f32) -> Result<ActionSampling> {
        if !(temperature.is_finite() && temperature > 0.0) {
            bail!("--sample-temperature must be a finite number above 0 (got {temperature})");
        }
        if !(0.0..1.0).contains(&floor) {
            bail!("--sample-floor must be at least 0 and below 1 (got {floor})");
        }
        Ok(ActionSampling { temperature, floor })
    }

    /// Draws a class from `proba` with `rng`: the argmax when no class reaches the floor.
    pub fn draw(&self, proba: &[f32], rng: &mut impl Rng) -> usize {
        let weight = |p: f32| if p >= self.floor && p > 0.0 { p.powf(1.0 / self.temperature) } else { 0.0 };
        let total: f32 = proba.iter().map(|&p| weight(p)).sum();
        if total > 0.0 && total.is_finite() {
            let mut u = rng.random::<f32>() * total;
            for (c, &p) in proba.iter().enumerate() {
                let w = weight(p);
                if u < w {
                    return c;
                }
                u -= w;
            }
        }
        lfdnav_ml::classifier::argmax(proba)
    }
}

/// A classifier driving the robot with its action drawn from its class probabilities
/// ([`ActionSampling`]) by a generator of its own (seed it per episode).
pub struct SampledPolicy<'a, C: Classifier + ?Sized> {
    /// The model and the row it is fed, as for [`ClassifierPolicy`].
    pub policy: ClassifierPolicy<'a, C>,
    /// How the action is drawn.
    pub sampling: ActionSampling,
    /// The episode's generator.
    pub rng: ChaCha8Rng,
}

impl<C: Classifier + ?Sized> Policy for SampledPolicy<'_, C> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        let mut buf = [0.0; MAX_FEATURES];
        let row = self.policy.features().fill(ctx.observation, ctx.memory, &mut buf);
        let mut proba = [0f32; N_ACTIONS];
        let k = self.policy.0.n_classes().min(N_ACTIONS);
        self.policy.0.predict_proba_row(row, &mut proba[..k]);
        Action::from_index(self.sampling.draw(&proba[..k], &mut self.rng)).unwrap_or(Action::Forward)
    }

    fn is_deterministic(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod sampling_tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn settings_are_checked() {
        assert!(ActionSampling::new(0.5, 0.1).is_ok());
        for (t, f) in
            [(0.0, 0.0), (-1.0, 0.0), (f32::NAN, 0.0), (f32::INFINITY, 0.0), (1.0, 1.0), (1.0, -0.1)]
        {
            assert!(ActionSampling::new(t, f).is_err(), "{t} {f}");
        }
    }

    #[test]
    fn draws_follow_the_sharpened_probabilities_and_the_floor() {
        let proba = [0.1, 0.6, 0.3, 0.0];
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let count = |s: ActionSampling, rng: &mut ChaCha8Rng| {
            let mut n = [0usize; 4];
            (0..20_000).for_each(|_| n[s.draw(&proba, rng)] += 1);
            n
        };
        // T = 1: the probabilities themselves (within sampling error); a zero is never drawn.
        let n = count(ActionSampling::new(1.0, 0.0).unwrap(), &mut rng);
        assert!((n[1] as f64 / 20_000.0 - 0.6).abs() < 0.02 && n[3] == 0, "{n:?}");
        // The floor drops class 0; a small T is (nearly) the argmax.
        let n = count(ActionSampling::new(1.0, 0.2).unwrap(), &mut rng);
        assert_eq!(n[0], 0);
        assert!((n[1] as f64 / 20_000.0 - 2.0 / 3.0).abs() < 0.02, "{n:?}");
        assert_eq!(count(ActionSampling::new(0.01, 0.0).unwrap(), &mut rng)[1], 20_000);
        // Nothing at the floor: the argmax.
        assert_eq!(ActionSampling::new(1.0, 0.9).unwrap().draw(&proba, &mut rng), 1);
        // Seeded: the same draws from the same seed.
        let s = ActionSampling::new(1.0, 0.0).unwrap();
        let draws = |seed| {
            let mut r = ChaCha8Rng::seed_from_u64(seed);
            (0..50).map(|_| s.draw(&proba, &mut r)).collect::<Vec<_>>()
        };
        assert_eq!(draws(7), draws(7));
    }
}
