//! The run of one seed of `reproduce`: demonstrations, the 26 models, their episodes on every
//! set, the DAgger rows and the models chosen, into a [`ReproduceRun`] with its [`Timing`].

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::dataset::rows_dataset;
use crate::error::{bad_setting, Result};
use crate::evaluation::{run_expert, scores};
use crate::experiments::Progress;
use crate::loaded::LoadedSet;
use crate::report::{Choice, ModelRecord, Results};
use crate::spec::ModelSpec;
use crate::tiers::{SetScores, Tiers};
use crate::training::{train_all, Trained};
use lfdnav_core::demos::DemoOptions;
use lfdnav_core::episode::{EpisodeConfig, EpisodeResult};
use lfdnav_ml::synth::train_test_split;

use super::dagger_rows::dagger_rows;
use super::scoring::{baseline_rows, drive_sets};
use super::sets::{ReproduceSets, FEATURES};
use super::settings::CheckedReproduce;

/// Where the time went, seconds.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Loading the maps and building their worlds.
    pub load_s: f64,
    /// The expert's demonstrations.
    pub demos_s: f64,
    /// Fitting the 26 models and scoring them on the held-out rows.
    pub fit_s: f64,
    /// The validation episodes of the expert and the 26 models.
    pub episodes_s: f64,
    /// Everything above: the paper's pipeline.
    pub paper_s: f64,
    /// The DAgger runs beyond the paper.
    pub dagger_s: f64,
    /// Writing the outputs (filled in by the caller that writes them).
    pub outputs_s: f64,
    /// The whole run (filled in by the caller).
    pub total_s: f64,
}

/// Everything a run produced: the `results.json` record, and what the tables and figures need.
pub struct ReproduceRun {
    /// `results.json`.
    pub results: Results,
    /// The 26 models with their held-out metrics, in the paper's order.
    pub trained: Vec<Trained>,
    /// Each model's validation episodes (route order), in the order of `trained`.
    pub episodes: Vec<Vec<EpisodeResult>>,
    /// The expert's validation episodes.
    pub expert: Vec<EpisodeResult>,
    /// Demonstration rows (all), training rows, held-out rows, training routes.
    pub rows: usize,
    /// Rows the models were fitted on.
    pub train_rows: usize,
    /// Held-out rows.
    pub test_rows: usize,
    /// Training routes.
    pub training_routes: usize,
    /// The index in `trained` of the model with the highest validation TR (the first in the
    /// paper's order on ties): [`Results::best_optimistic`].
    pub best: usize,
    /// The index in `trained` of [`Results::selected`], when a selection set ran.
    pub selected: Option<usize>,
    /// Where the time went.
    pub timing: Timing,
}

/// Runs the paper's pipeline, then the DAgger rows, for `p.seed`.
pub fn reproduce(p: &CheckedReproduce, progress: &dyn Progress) -> Result<ReproduceRun> {
    if !p.seeds.is_empty() {
        bad_setting!(
            "seeds",
            ": one run takes one seed; several seeds run through `protocols::seeds::reproduce_seeds`"
        );
    }
    progress.stage("loading maps", 0);
    let t = Instant::now();
    let sets = ReproduceSets::load(p)?;
    let load_s = t.elapsed().as_secs_f64();
    progress.finish();
    let mut run = reproduce_on(p, &sets, p.seed, &mut SeedCache::default(), progress)?;
    run.timing.load_s = load_s;
    run.timing.paper_s += load_s;
    Ok(run)
}

/// What a multi-seed run computes once: the demonstrations (without restarts they do not depend
/// on the seed), and the expert's and the sensor-only baselines' episodes (the episodes of a run
/// have no noise, so no seed enters them).
#[derive(Default)]
pub struct SeedCache {
    rows: Option<(lfdnav_ml::Dataset, usize)>,
    baselines: Option<Vec<ModelRecord>>,
    expert: Option<Vec<EpisodeResult>>,
    expert_extra: Option<Option<SetScores>>,
}

/// One seed of the pipeline on sets already loaded: demonstrations (from `cache` when they do not
/// depend on the seed), the split and the 26 models seeded with `seed`, their episodes on every
/// set, then the DAgger rows.
pub fn reproduce_on(
    p: &CheckedReproduce,
    sets: &ReproduceSets,
    seed: u64,
    cache: &mut SeedCache,
    progress: &dyn Progress,
) -> Result<ReproduceRun> {
    let t_all = Instant::now();
    let mut timing = Timing::default();
    let hyper = p.hyper();
    let class_weight = p.class_weight;
    let train_fraction = p.train_fraction();
    let (train_set, val) = (&sets.train, &sets.validation);

    progress.stage("demonstrations", 0);
    let t = Instant::now();
    if p.restarts > 0 || cache.rows.is_none() {
        let demo = DemoOptions { restarts: p.restarts, seed, ..Default::default() };
        let demo_rows = train_set.demonstrations(&demo)?;
        let n = demo_rows.len();
        cache.rows = Some((rows_dataset(&demo_rows, FEATURES)?, n));
    }
    let (data, rows) = cache.rows.as_ref().map(|(d, n)| (d, *n)).expect("filled above");
    timing.demos_s = t.elapsed().as_secs_f64();
    progress.finish();

    progress.stage("fitting", 0);
    let (train, test) = train_test_split(data, train_fraction, seed);
    let train = class_weight.apply(train)?;
    let t = Instant::now();
    let trained = train_all(&ModelSpec::paper_models(), &train, &test, hyper, seed)?;
    let (train_rows, test_rows) = (train.n_rows(), test.n_rows());
    drop((train, test));
    timing.fit_s = t.elapsed().as_secs_f64();
    progress.finish();

    let t = Instant::now();
    let config = EpisodeConfig { seed, ..EpisodeConfig::default() };
    let expert = match &cache.expert {
        Some(e) => e.clone(),
        None => cache.expert.insert(run_expert(val, &config)?).clone(),
    };
    progress.stage("episodes", trained.len() as u64);
    let mut episodes = Vec::with_capacity(trained.len());
    let mut records = Vec::with_capacity(trained.len());
    for tm in &trained {
        let (results, mut rec) = drive_sets(&tm.spec, &tm.model, sets, &config)?;
        rec.fit_s = Some(tm.fit_s);
        rec.accuracy = Some(tm.metrics.accuracy);
        rec.precision = Some(tm.metrics.precision);
        rec.recall = Some(tm.metrics.recall);
        rec.f1 = Some(tm.metrics.f1);
        records.push(rec);
        episodes.push(results);
        progress.advance();
    }
    let baselines = match &cache.baselines {
        Some(b) => b.clone(),
        None => cache.baselines.insert(baseline_rows(sets, &config)?).clone(),
    };
    progress.finish();
    timing.episodes_s = t.elapsed().as_secs_f64();
    timing.paper_s = t_all.elapsed().as_secs_f64();

    let t = Instant::now();
    let dagger = dagger_rows(p, seed, &records, &trained, sets, &config, progress)?;
    timing.dagger_s = t.elapsed().as_secs_f64();

    let best = best_index(&records, |r| Some(r.tr));
    let selected = sets.selection.as_ref().map(|_| best_index(&records, |r| r.selection_tr));
    let choice = |i: usize, rule: &str| {
        let r = &records[i];
        Choice {
            name: r.name.clone(),
            kind: r.kind.clone(),
            rule: rule.into(),
            selection_tr: r.selection_tr,
            tr: r.tr,
            extra_validation_tr: r.extra_validation.map(|e| e.all.tr),
        }
    };
    let results = Results {
        lfdnav_version: env!("CARGO_PKG_VERSION").into(),
        seed,
        episodes: val.n_routes(),
        test_fraction: Some(p.test_fraction),
        class_weight: Some(class_weight.to_string()),
        expert: scores(&expert),
        expert_tiers: Some(Tiers::of(val, &expert)).filter(|t| !t.is_empty()),
        selection_episodes: sets.selection.as_ref().map_or(0, LoadedSet::n_routes),
        selected: selected.map(|i| choice(i, SELECTED_RULE)),
        best_optimistic: Some(choice(best, OPTIMISTIC_RULE)),
        extra_validation_episodes: sets.extra.as_ref().map_or(0, LoadedSet::n_routes),
        expert_extra_validation: match cache.expert_extra {
            Some(e) => e,
            None => {
                let scores = match &sets.extra {
                    Some(x) => Some(SetScores::of(x, &run_expert(x, &config)?)),
                    None => None,
                };
                *cache.expert_extra.insert(scores)
            }
        },
        models: records,
        baselines,
        dagger,
    };
    Ok(ReproduceRun {
        results,
        trained,
        episodes,
        expert,
        training_routes: train_set.n_routes(),
        rows,
        train_rows,
        test_rows,
        best,
        selected,
        timing,
    })
}

/// How [`Results::selected`] is chosen.
pub const SELECTED_RULE: &str =
    "highest TR on the selection episodes (generated paper-style maps, seeds apart from training and validation), first in the paper's order on ties";

/// How [`Results::best_optimistic`] is chosen.
pub const OPTIMISTIC_RULE: &str =
    "highest TR on the validation episodes themselves: optimistic, chosen on the episodes it is reported on";

/// The index of the highest `key` (the first on ties; records without one never win).
fn best_index(records: &[ModelRecord], key: impl Fn(&ModelRecord) -> Option<f64>) -> usize {
    let k = |r: &ModelRecord| key(r).unwrap_or(f64::NEG_INFINITY);
    records
        .iter()
        .enumerate()
        .max_by(|x, y| k(x.1).partial_cmp(&k(y.1)).unwrap_or(std::cmp::Ordering::Equal).then(y.0.cmp(&x.0)))
        .map(|(i, _)| i)
        .unwrap_or(0)
}
