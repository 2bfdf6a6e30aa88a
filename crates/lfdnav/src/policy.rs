//! The model → policy adapter: a classifier drives the robot on the row of its feature set (the
//! paper's 11, or one of the memory sets of [`FeatureSet`]), by its argmax ([`ClassifierPolicy`])
//! or by drawing from its class probabilities ([`SampledPolicy`]).
//!
//! Which set a model reads is what its file records ([`crate::model_needs::ModelNeeds`]); the
//! `_on` constructors take it. The others recognise it by the model's width, which only works
//! where one set has that width.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::error::{invalid, Error, Result};
use crate::N_ACTIONS;
use lfdnav_core::episode::{Policy, StepContext};
use lfdnav_core::memory::{FeatureSet, MAX_FEATURES};
use lfdnav_core::policy::FeaturePolicy;
use lfdnav_core::Action;
use lfdnav_ml::Classifier;

/// A classifier driving the robot: the row of its feature set in (the observation's 11 numbers,
/// then the set's memory columns), the predicted class's action out. It is the core
/// crate's [`FeaturePolicy`] (one rule for the row and for determinism) over the model.
///
/// A memory model's action depends on the episode's history, so it reports
/// [`Policy::is_deterministic`]` == false`: loop detection does not apply, and a cycle ends at
/// the step limit (counted as a step limit).
pub type ClassifierPolicy<'a> = FeaturePolicy<Box<dyn FnMut(&[f32]) -> Action + Send + 'a>>;

/// The feature set of a model by its number of features: the one set of that width; where
/// several sets share it (19), the first of them; for a width no set has, the paper's (no model
/// [`crate::model_needs::check_policy_model`] accepts has one).
fn feature_set(model: &(impl Classifier + ?Sized)) -> FeatureSet {
    let n = model.n_features();
    FeatureSet::from_len(n)
        .or_else(|| FeatureSet::all_of_len(n).first().copied())
        .unwrap_or(FeatureSet::Paper)
}

/// The feature set a model of `n_features` takes when nothing records its name: the one
/// [`FeatureSet`] of that width ([`FeatureSet::from_len`]: 11 = the paper's, 13 = memory,
/// 38 = full, ...). A width no set has, or one several sets share (19: `sensed` and `frontier`),
/// is an error that starts with `what` (the file, or "the model").
///
/// ```
/// use lfdnav::core::memory::FeatureSet;
/// use lfdnav::policy::features_by_width;
/// assert_eq!(features_by_width(13, "m.json").unwrap(), FeatureSet::Memory);
/// let e = features_by_width(19, "m.json").unwrap_err().to_string();
/// assert!(e.starts_with("m.json: the model takes 19 features, as the sensed and frontier feature sets do"), "{e}");
/// let e = features_by_width(14, "m.json").unwrap_err().to_string();
/// assert!(e.contains("11 (paper), 13 (memory), 21 (tremaux)"), "{e}");
/// ```
pub fn features_by_width(n_features: usize, what: &str) -> Result<FeatureSet> {
    if let Some(set) = FeatureSet::from_len(n_features) {
        return Ok(set);
    }
    let same = FeatureSet::all_of_len(n_features);
    if same.is_empty() {
        let widths: Vec<String> = FeatureSet::ALL.iter().map(|s| format!("{} ({s})", s.len())).collect();
        return Err(Error::BadFile(format!(
            "{what}: the model takes {n_features} features; a navigation policy takes those of one feature \
             set: {}",
            widths.join(", ")
        )));
    }
    let names: Vec<&str> = same.iter().map(|s| s.name()).collect();
    Err(Error::BadFile(format!(
        "{what}: the model takes {n_features} features, as the {} feature sets do, and nothing records \
         which of them it was trained on (a model file records it as trained_on.features)",
        names.join(" and ")
    )))
}

/// Checks that `model` takes the features of `set`.
fn check_width(model: &(impl Classifier + ?Sized), set: FeatureSet) -> Result<()> {
    if model.n_features() != set.len() {
        invalid!(
            "the model takes {} features, but the {set} feature set has {}",
            model.n_features(),
            set.len()
        );
    }
    Ok(())
}

/// `model` as a policy on the rows of `set` (the set its file records), as
/// [`classifier_policy`]; errors when the model does not take `set.len()` features.
///
/// ```
/// use lfdnav::core::memory::FeatureSet;
/// use lfdnav::prelude::*;
/// let data = Dataset::new(vec![0.0; 19 * 2], 19, vec![0, 0], 8)?;
/// let model = fit_base(LearnerKind::Bagging, &data, &HyperParams::parse(&["n_estimators=1".into()])?, 0)?;
/// let policy = lfdnav::policy::classifier_policy_on(&model, FeatureSet::Frontier)?;
/// assert_eq!(policy.features(), FeatureSet::Frontier);
/// assert!(lfdnav::policy::classifier_policy_on(&model, FeatureSet::Memory).is_err());
/// # Ok::<(), lfdnav::Error>(())
/// ```
pub fn classifier_policy_on<'a, C: Classifier + Sync + ?Sized>(
    model: &'a C,
    set: FeatureSet,
) -> Result<ClassifierPolicy<'a>> {
    check_width(model, set)?;
    Ok(argmax_policy(model, set))
}

/// `model`'s argmax on the rows of `set` (its width already checked or implied).
pub(crate) fn argmax_policy<'a, C: Classifier + Sync + ?Sized>(
    model: &'a C,
    set: FeatureSet,
) -> ClassifierPolicy<'a> {
    FeaturePolicy::new(set, Box::new(move |row: &[f32]| argmax_action(model, row)))
}

/// The adapter's rule: class `k` of `model`'s argmax on `row` is action `k` (a class beyond the
/// actions drives forward).
fn argmax_action<C: Classifier + ?Sized>(model: &C, row: &[f32]) -> Action {
    Action::from_index(model.predict_row(row)).unwrap_or(Action::Forward)
}

/// `model`, owned, as a policy on the rows of `set`: [`classifier_policy_on`] for a holder that
/// keeps the policy and not the model (a [`crate::Navigator`] made from a file).
///
/// ```
/// use lfdnav::prelude::*;
/// let data = Dataset::new(vec![0.0; 13 * 2], 13, vec![3, 3], 8)?;
/// let model = fit_base(LearnerKind::Bagging, &data, &HyperParams::parse(&["n_estimators=1".into()])?, 0)?;
/// let mut policy = lfdnav::policy::owned_classifier_policy(model, FeatureSet::Memory)?;
/// assert_eq!(policy.act_on(&Observation::default(), Default::default()), Action::Left90);
/// # Ok::<(), lfdnav::Error>(())
/// ```
pub fn owned_classifier_policy<C: Classifier + Send + 'static>(
    model: C,
    set: FeatureSet,
) -> Result<ClassifierPolicy<'static>> {
    check_width(&model, set)?;
    Ok(FeaturePolicy::new(set, Box::new(move |row: &[f32]| argmax_action(&model, row))))
}

/// `model` as a policy: class `k` is action `k` (a class beyond the actions drives forward;
/// [`crate::model_needs::check_policy_model`] refuses such models up front), on the feature set
/// its width implies — for a model of a width several sets share, the first of them: use
/// [`classifier_policy_on`] with the set its file records.
///
/// ```
/// use lfdnav::core::episode::{run_episode, EpisodeConfig, Outcome};
/// use lfdnav::prelude::*;
/// // A "model" that always predicts class 0 (forward), on an open 12x12 map.
/// let x: Vec<f32> = vec![0.0; 11 * 4];
/// let data = Dataset::new(x, 11, vec![0, 0, 0, 0], 8)?;
/// let model = fit_base(LearnerKind::Bagging, &data, &HyperParams::parse(&["n_estimators=1".into()])?, 0)?;
/// let world = World::new(OccupancyGrid::new(12, 12), SonarConfig::default())?;
/// let route = Route::new(Cell::new(1, 5), Cell::new(10, 5));
/// let r = run_episode(&world, &route, &mut lfdnav::policy::classifier_policy(&model), &EpisodeConfig::default(), 0)?;
/// assert_eq!((r.outcome, r.steps), (Outcome::Success, 9));
/// # Ok::<(), lfdnav::Error>(())
/// ```
pub fn classifier_policy<'a, C: Classifier + Sync + ?Sized>(model: &'a C) -> ClassifierPolicy<'a> {
    argmax_policy(model, feature_set(model))
}

/// `model` as a policy whose class `k` means action `actions[k]` (a scikit-learn style model
/// whose `classes_` are a subset of the actions); `actions` must have one entry per class. Its
/// rows are those of `set` (the set its file records), whose width the model must take.
pub fn mapped_policy<'a, C: Classifier + Sync + ?Sized>(
    model: &'a C,
    set: FeatureSet,
    actions: &'a [Action],
) -> Result<ClassifierPolicy<'a>> {
    check_width(model, set)?;
    if actions.len() != model.n_classes() {
        invalid!(
            "the model has {} classes but {} class actions were given",
            model.n_classes(),
            actions.len()
        );
    }
    Ok(FeaturePolicy::new(
        set,
        Box::new(move |row: &[f32]| actions.get(model.predict_row(row)).copied().unwrap_or(Action::Forward)),
    ))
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
            invalid!("--sample-temperature must be a finite number above 0 (got {temperature})");
        }
        if !(0.0..1.0).contains(&floor) {
            invalid!("--sample-floor must be at least 0 and below 1 (got {floor})");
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
    /// The model, taking the features of `features`.
    pub model: &'a C,
    /// The feature set whose rows the model reads.
    pub features: FeatureSet,
    /// How the action is drawn.
    pub sampling: ActionSampling,
    /// The episode's generator.
    pub rng: ChaCha8Rng,
}

impl<C: Classifier + ?Sized> Policy for SampledPolicy<'_, C> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        let mut buf = [0.0; MAX_FEATURES];
        let row = self.features.fill(ctx.observation, ctx.memory, &mut buf);
        let mut proba = [0f32; N_ACTIONS];
        let k = self.model.n_classes().min(N_ACTIONS);
        self.model.predict_proba_row(row, &mut proba[..k]);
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
