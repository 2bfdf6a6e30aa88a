//! Driving models (and the expert) over every route of a map set, and summarising the episodes
//! as the paper does.

use crate::core::episode::{derive_seed, evaluate, EpisodeConfig, EpisodeResult, ExpertPolicy, Summary};
use crate::error::Result;
use crate::ml::Classifier;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::loaded::LoadedSet;
use crate::policy::{classifier_policy, ActionSampling, SampledPolicy};
use crate::report::{EpisodeRecord, ModelRecord, OutcomeCounts, Scores};

/// Runs `model` on every route of `set` in parallel (results in route order).
pub fn run_model(
    set: &LoadedSet,
    model: &(dyn Classifier + Sync + '_),
    config: &EpisodeConfig,
) -> Result<Vec<EpisodeResult>> {
    Ok(evaluate(&set.jobs(), |_| classifier_policy(model), config)?)
}

/// The stream of [`EpisodeConfig::seed`] the sampling generators are derived from (apart from the
/// episode runner's noise and slip streams).
const SAMPLING_STREAM: u64 = 0x5A4D_504C;

/// Runs `model` on every route of `set` in parallel with its actions drawn by `sampling`; episode
/// `i`'s generator is seeded from `config.seed` and `i`, so results are the same for any number
/// of threads.
pub fn run_model_sampled(
    set: &LoadedSet,
    model: &(dyn Classifier + Sync + '_),
    config: &EpisodeConfig,
    sampling: ActionSampling,
) -> Result<Vec<EpisodeResult>> {
    let stream = derive_seed(config.seed, SAMPLING_STREAM);
    Ok(evaluate(
        &set.jobs(),
        |i| SampledPolicy { model, sampling, rng: ChaCha8Rng::seed_from_u64(derive_seed(stream, i as u64)) },
        config,
    )?)
}

/// Runs the A* expert on every route of `set`.
pub fn run_expert(set: &LoadedSet, config: &EpisodeConfig) -> Result<Vec<EpisodeResult>> {
    Ok(evaluate(&set.jobs(), |_| ExpertPolicy, config)?)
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
                time_s: r.wall_time.as_secs_f64(),
                endpoints_m,
                length_m: frame.map(|f| f.metres(r.path_length)),
            }
        })
        .collect()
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
        outcomes: counts(results),
        tiers: None,
        selection_tr: None,
        extra_validation: None,
        episodes: None,
    }
}
