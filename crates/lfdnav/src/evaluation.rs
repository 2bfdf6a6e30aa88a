//! Driving models (and the expert) over every route of a map set, and summarising the episodes
//! as the paper does.

use crate::error::{Error, Result};
use lfdnav_core::baseline::{Baseline, BeliefReplanPolicy, BeliefSettings, Bug2Policy, ReplanPolicy};
use lfdnav_core::episode::{
    derive_seed, evaluate, EpisodeConfig, EpisodeJob, EpisodeResult, ExpertPolicy, Summary,
};
use lfdnav_ml::Classifier;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::loaded::LoadedSet;
use crate::model_file::spec_of;
use crate::policy::{
    argmax_policy, classifier_policy_on, features_by_width, mapped_policy, ActionSampling, SampledPolicy,
};
use crate::report::{EpisodeRecord, ModelRecord, OutcomeCounts, Scores};
use crate::sim::lockstep::{drive_lockstep, EachEpisode, PerEpisode, Rollout};
use crate::spec::ModelSpec;
use lfdnav_core::memory::FeatureSet;
use lfdnav_core::Action;
use lfdnav_ml::persist::Model;

/// Runs `model` on every route of `set` in parallel (results in route order), on the feature
/// set its width implies ([`features_by_width`]: an error for a width several sets share — use
/// [`run_model_on`] with the set its file records).
pub fn run_model(
    set: &LoadedSet,
    model: &(dyn Classifier + Sync + '_),
    config: &EpisodeConfig,
) -> Result<Vec<EpisodeResult>> {
    run_model_on(set, model, features_by_width(model.n_features(), "the model")?, config)
}

/// Runs `model`, reading the rows of `features`, on every route of `set` in parallel (results
/// in route order). Errors when the model does not take `features.len()` features.
pub fn run_model_on(
    set: &LoadedSet,
    model: &(dyn Classifier + Sync + '_),
    features: FeatureSet,
    config: &EpisodeConfig,
) -> Result<Vec<EpisodeResult>> {
    classifier_policy_on(model, features)?;
    Ok(evaluate(&set.jobs(), |_| argmax_policy(model, features), config)?)
}

/// Runs `model` on every route of `set` in parallel, reading the rows of `features`, its class
/// `k` meaning action `actions[k]` ([`mapped_policy`]: the width of `features` and one action
/// per class, else an error before any episode).
pub fn run_model_mapped(
    set: &LoadedSet,
    model: &(dyn Classifier + Sync + '_),
    features: FeatureSet,
    actions: &[Action],
    config: &EpisodeConfig,
) -> Result<Vec<EpisodeResult>> {
    mapped_policy(model, features, actions)?;
    Ok(evaluate(
        &set.jobs(),
        |_| mapped_policy(model, features, actions).unwrap_or_else(|_| argmax_policy(model, features)),
        config,
    )?)
}

/// The stream of [`EpisodeConfig::seed`] the sampling generators are derived from (apart from the
/// episode runner's noise and slip streams).
const SAMPLING_STREAM: u64 = 0x5A4D_504C;

/// Runs `model` on every route of `set` in parallel with its actions drawn by `sampling`; episode
/// `i`'s generator is seeded from `config.seed` and `i`, so results are the same for any number
/// of threads. Its feature set is the one its width implies, as for [`run_model`].
pub fn run_model_sampled(
    set: &LoadedSet,
    model: &(dyn Classifier + Sync + '_),
    config: &EpisodeConfig,
    sampling: ActionSampling,
) -> Result<Vec<EpisodeResult>> {
    let features = features_by_width(model.n_features(), "the model")?;
    run_model_sampled_on(set, model, features, config, sampling)
}

/// [`run_model_sampled`] with the rows of `features` (the set the model's file records). Errors
/// when the model does not take `features.len()` features.
pub fn run_model_sampled_on(
    set: &LoadedSet,
    model: &(dyn Classifier + Sync + '_),
    features: FeatureSet,
    config: &EpisodeConfig,
    sampling: ActionSampling,
) -> Result<Vec<EpisodeResult>> {
    classifier_policy_on(model, features)?;
    let stream = derive_seed(config.seed, SAMPLING_STREAM);
    Ok(evaluate(
        &set.jobs(),
        |i| SampledPolicy {
            model,
            features,
            sampling,
            rng: ChaCha8Rng::seed_from_u64(derive_seed(stream, i as u64)),
        },
        config,
    )?)
}

/// Runs the A* expert on every route of `set`.
pub fn run_expert(set: &LoadedSet, config: &EpisodeConfig) -> Result<Vec<EpisodeResult>> {
    run_baseline(set, Baseline::Expert, config)
}

/// The belief map settings of episodes of `config` on `jobs`' worlds: the episode's sonar noise
/// (shorthands folded in) with the parameters chosen for it.
fn belief_settings(jobs: &[EpisodeJob<'_>], config: &EpisodeConfig) -> Result<BeliefSettings> {
    let noise = match jobs.first() {
        Some(job) => config.sonar_noise_in(job.world)?,
        None => config.sonar_noise,
    };
    Ok(BeliefSettings::tuned(noise)?)
}

/// Runs baseline `b` on every route of `set` in parallel (results in route order, as
/// [`run_expert`]). The sensor-only baselines plan for the point robot the sonars measure, so a
/// set loaded for a robot radius above 0 is refused for them.
///
/// ```
/// use lfdnav::core::baseline::Baseline;
/// use lfdnav::evaluation::{run_baseline, Episodes};
/// use lfdnav::prelude::*;
/// let set = LoadedSet::shipped(ShippedSet::Validation, SonarConfig::default()).unwrap();
/// let results = run_baseline(&set, Baseline::Replan, &EpisodeConfig::default()).unwrap();
/// assert_eq!(results.len(), 80);
/// assert_eq!(results.summary().collisions, 0);
/// ```
pub fn run_baseline(set: &LoadedSet, b: Baseline, config: &EpisodeConfig) -> Result<Vec<EpisodeResult>> {
    check_point_robot(set, b)?;
    let jobs = set.jobs();
    Ok(match b {
        Baseline::Expert => evaluate(&jobs, |_| ExpertPolicy, config)?,
        Baseline::Bug2 => evaluate(&jobs, |_| Bug2Policy::new(), config)?,
        Baseline::Replan => evaluate(&jobs, |_| ReplanPolicy::new(), config)?,
        Baseline::Belief => {
            let settings = belief_settings(&jobs, config)?;
            evaluate(&jobs, |_| BeliefReplanPolicy::on(settings), config)?
        }
    })
}

/// `results.summary()`: the paper's TR/TE/TP and outcome counts of a slice of episodes.
pub trait Episodes {
    /// [`Summary::from_results`] of these episodes.
    fn summary(&self) -> Summary;
}

impl Episodes for [EpisodeResult] {
    fn summary(&self) -> Summary {
        Summary::from_results(self)
    }
}

/// The sensor-only baselines plan for the point robot the sonars measure: a set loaded for a
/// robot radius is refused for them (the expert plans on the configuration space).
fn check_point_robot(set: &LoadedSet, b: Baseline) -> Result<()> {
    if b != Baseline::Expert
        && let Some(m) = set.set.maps().iter().find(|m| m.robot_radius > 0.0)
    {
        return Err(Error::invalid(format!(
            "the {b} baseline plans for a point robot; map {} was loaded for a robot radius of {} cells",
            m.name, m.robot_radius
        )));
    }
    Ok(())
}

/// [`run_baseline`] driven in lock-step ([`drive_lockstep`]), observing `features`, with each
/// episode's [`Rollout`] when `record`: the same episodes, as the rollouts Python and the
/// vector tools take.
pub fn baseline_lockstep(
    set: &LoadedSet,
    b: Baseline,
    config: &EpisodeConfig,
    features: FeatureSet,
    record: bool,
) -> Result<(Vec<EpisodeResult>, Option<Vec<Rollout>>)> {
    check_point_robot(set, b)?;
    let jobs = set.jobs();
    match b {
        Baseline::Expert => drive_lockstep(&jobs, config, features, &mut EachEpisode(ExpertPolicy), record),
        Baseline::Bug2 => {
            drive_lockstep(&jobs, config, features, &mut PerEpisode::new(Bug2Policy::new), record)
        }
        Baseline::Replan => {
            drive_lockstep(&jobs, config, features, &mut PerEpisode::new(ReplanPolicy::new), record)
        }
        Baseline::Belief => {
            let settings = belief_settings(&jobs, config)?;
            let make = move || BeliefReplanPolicy::on(settings);
            drive_lockstep(&jobs, config, features, &mut PerEpisode::new(make), record)
        }
    }
}

/// TR/TE/TP of a set of episodes.
pub fn scores(results: &[EpisodeResult]) -> Scores {
    let s = Summary::from_results(results);
    Scores { tr: s.tr, te_s: s.te, tp: s.tp }
}

/// Outcome counts.
pub fn counts(results: &[EpisodeResult]) -> OutcomeCounts {
    OutcomeCounts::from(&Summary::from_results(results))
}

/// The per-episode records of `results` on `set`.
pub fn episode_records(set: &LoadedSet, results: &[EpisodeResult]) -> Vec<EpisodeRecord> {
    results
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let route = set.set.routes()[i].route;
            let frame = set.set.maps()[set.set.routes()[i].map].frame;
            let endpoints_m = frame.map(|f| {
                let ((sx, sy), (gx, gy)) = (f.to_metres(route.start), f.to_metres(route.goal));
                [sx, sy, gx, gy]
            });
            EpisodeRecord {
                map: set.map_name(i).to_string(),
                sx: route.start.x,
                sy: route.start.y,
                gx: route.goal.x,
                gy: route.goal.y,
                outcome: r.outcome.name().into(),
                steps: r.steps,
                length: r.path_length,
                optimal_length: r.optimal_length,
                time_s: r.wall_time.as_secs_f64(),
                endpoints_m,
                length_m: frame.map(|f| f.metres(r.path_length)),
            }
        })
        .collect()
}

/// The name, kind and members a model is reported under: the paper's when it is one of its
/// learners or votes (whatever its file is called) or `stem` is a spec (`hard_rf+xgb`);
/// otherwise `stem` and `xgboost` (an imported XGBoost model) or `model`.
///
/// ```
/// use lfdnav::evaluation::model_identity;
/// // A stem that is a spec names the model; an unknown stem is kept.
/// let (name, kind, members) = model_identity(None, "soft_rf+ada");
/// assert_eq!((name.as_str(), kind.as_str(), members), ("RF-ADA", "soft", vec!["rf".to_string(), "ada".into()]));
/// assert_eq!(model_identity(None, "mine"), ("mine".to_string(), "model".to_string(), vec![]));
/// ```
pub fn model_identity(model: Option<&Model>, stem: &str) -> (String, String, Vec<String>) {
    let spec = model.and_then(spec_of).or_else(|| ModelSpec::parse(&stem.replacen('_', ":", 1)).ok());
    if let Some(spec) = spec {
        let members = spec.members().iter().map(|b| b.token().to_string()).collect();
        return (spec.name(), spec.kind().to_string(), members);
    }
    let kind = match model {
        Some(Model::Xgboost(_)) => "xgboost",
        _ => "model",
    };
    (stem.to_string(), kind.to_string(), vec![])
}

/// Microseconds per step over all `results`: their wall time over their steps (`None` without
/// steps). The cost of a policy at run time, the episode step included.
pub fn us_per_step(results: &[EpisodeResult]) -> Option<f64> {
    let steps: usize = results.iter().map(|r| r.steps).sum();
    let time: f64 = results.iter().map(|r| r.wall_time.as_secs_f64()).sum();
    (steps > 0).then(|| time * 1e6 / steps as f64)
}

/// The record of one evaluation, what `lfdnav eval --json` prints per model and
/// `lfdnav.evaluate` returns: [`model_record`] with every episode.
pub fn evaluation_record(
    set: &LoadedSet,
    name: String,
    kind: &str,
    members: Vec<String>,
    results: &[EpisodeResult],
) -> ModelRecord {
    let mut record = model_record(name, kind, members, results);
    record.episodes = Some(episode_records(set, results));
    record
}

/// A results entry without training metrics.
pub fn model_record(
    name: String,
    kind: &str,
    members: Vec<String>,
    results: &[EpisodeResult],
) -> ModelRecord {
    let s = scores(results);
    ModelRecord {
        name,
        kind: kind.into(),
        members,
        fit_s: None,
        accuracy: None,
        precision: None,
        recall: None,
        f1: None,
        tr: s.tr,
        te_s: s.te_s,
        tp: s.tp,
        us_per_step: us_per_step(results),
        outcomes: counts(results),
        tiers: None,
        selection_tr: None,
        extra_validation: None,
        episodes: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shipped::ShippedSet;
    use lfdnav_core::episode::Outcome;
    use lfdnav_core::SonarConfig;

    #[test]
    fn baselines_on_the_validation_set() {
        let set = LoadedSet::shipped(ShippedSet::Validation, SonarConfig::default()).unwrap();
        let config = EpisodeConfig::default();
        let expert = run_expert(&set, &config).unwrap();
        let again = run_baseline(&set, Baseline::Expert, &config).unwrap();
        assert!(expert.iter().zip(&again).all(|(a, b)| a.same_run(b)));
        assert_eq!(expert.summary().tr, 100.0);
        // Replanning never fails; Bug2 never collides and fails 20 routes by the step limit
        // (docs/baselines.md). Results come back in route order: the route's start begins each
        // trajectory.
        let replan = run_baseline(&set, Baseline::Replan, &config).unwrap();
        let bug2 = run_baseline(&set, Baseline::Bug2, &config).unwrap();
        let (r, b) = (replan.summary(), bug2.summary());
        assert_eq!((r.successes, r.collisions), (80, 0));
        assert_eq!((b.successes, b.collisions, b.step_limits), (60, 0, 20));
        for (i, route) in set.set.routes().iter().enumerate() {
            assert_eq!(replan[i].trajectory[0].cell, route.route.start);
            assert_eq!(bug2[i].trajectory[0].cell, route.route.start);
            assert_eq!(replan[i].trajectory.last().unwrap().cell, route.route.goal);
            if bug2[i].outcome == Outcome::Success {
                assert!(bug2[i].path_length >= expert[i].path_length - 1e-9);
            }
        }
        assert!(r.tp.unwrap() > expert.summary().tp.unwrap());
    }
}
