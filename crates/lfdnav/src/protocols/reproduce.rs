//! `lfdnav reproduce`: the paper in one run — the expert's demonstrations on the training maps,
//! the 26 models (each base learner fitted once, the 22 votes composed from them), their
//! held-out metrics and fit times, the validation episodes of each — and, beyond the paper,
//! DAgger rows for RF, XGB and the best behaviour-cloning vote.

use std::path::PathBuf;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::core::dagger::{DEFAULT_BETA, DEFAULT_FRESH_MAPS, DEFAULT_ITERATIONS};
use crate::core::demos::DemoOptions;
use crate::core::episode::{EpisodeConfig, EpisodeResult};
use crate::core::memory::FeatureSet;
use crate::dataset::rows_dataset;
use crate::error::{invalid, Context, Result};
use crate::evaluation::{model_record, run_expert, run_model, scores};
use crate::loaded::LoadedSet;
use crate::ml::synth::train_test_split;
use crate::protocols::dagger::{check_fresh_maps_radius, train_loaded, DaggerProtocol};
use crate::protocols::{load_set, map_options, sonar_config, Progress};
use crate::report::{DaggerRecord, DaggerRoundRecord, ModelRecord, OutcomeCounts, Results};
use crate::shipped::ShippedSet;
use crate::spec::{HyperParams, ModelSpec};
use crate::training::{train_all, ClassWeight, Trained};

/// The fraction of the demonstration rows `train` and `reproduce` hold out for their metrics by
/// default. Measured (`docs/experiments.md`, "Choices the paper leaves open", `lfdnav reproduce
/// --dagger-rounds 0 --seed S`): fitting on 95 % instead of 80 % raised the random forest's TR
/// from 85.14 to 87.64 % on the mean of seeds 0–8 (the best of the 26: 88.33 → 88.47 %), and 0.1
/// and 0.02 landed lower (best 86.67 % over seeds 0–2; 85.00 % at seed 0).
pub const DEFAULT_TEST_FRACTION: f64 = 0.05;

/// `lfdnav reproduce`'s configuration (field names and defaults those of its flags).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReproduceProtocol {
    /// Folder holding `train/` and `validation/` (`None`: the shipped sets).
    pub maps: Option<PathBuf>,
    /// Seed of the split, every learner and the episodes.
    pub seed: u64,
    /// Maximum sonar range in cells (`None`: the default, 10).
    pub sonar_range: Option<f32>,
    /// The robot's radius on the `maps` folder's maps: cells (`2.5`), or metres on maps with a
    /// resolution (`0.105m`); `0` is the point robot (see [`super::map_options`]).
    #[serde(deserialize_with = "super::radius_text")]
    pub robot_radius: String,
    /// Unknown cells of ROS maps in `maps`: `blocked` or `free`.
    pub unknown: String,
    /// Extra expert runs per training route from random poses near its path.
    pub restarts: usize,
    /// Hyper-parameters of the base learners (`key=value`, `learner.key=value`), also used by
    /// the DAgger rows.
    pub set: Vec<String>,
    /// Weights of the training rows by their action: `none`, `balanced`, `balanced:P`.
    pub class_weight: String,
    /// Fraction of the demonstration rows held out for the training metrics.
    pub test_fraction: f64,
    /// DAgger rounds after behaviour cloning for RF, XGB and the best vote (0: no DAgger rows).
    pub dagger_rounds: usize,
    /// β schedule of those DAgger runs.
    pub dagger_beta: String,
    /// Fresh maps per category each DAgger round ≥ 1 drives (0: the training routes).
    pub dagger_fresh_maps: usize,
}

impl Default for ReproduceProtocol {
    fn default() -> Self {
        ReproduceProtocol {
            maps: None,
            seed: 0,
            sonar_range: None,
            robot_radius: "0".into(),
            unknown: "blocked".into(),
            restarts: DemoOptions::default().restarts,
            set: Vec::new(),
            class_weight: "none".into(),
            test_fraction: DEFAULT_TEST_FRACTION,
            dagger_rounds: DEFAULT_ITERATIONS,
            dagger_beta: DEFAULT_BETA.to_string(),
            dagger_fresh_maps: DEFAULT_FRESH_MAPS,
        }
    }
}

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
    /// The validation set.
    pub validation: LoadedSet,
    /// Demonstration rows (all), training rows, held-out rows, training routes.
    pub rows: usize,
    /// Rows the models were fitted on.
    pub train_rows: usize,
    /// Held-out rows.
    pub test_rows: usize,
    /// Training routes.
    pub training_routes: usize,
    /// The index in `trained` of the model with the highest TR (the first in the paper's order
    /// on ties).
    pub best: usize,
    /// Where the time went.
    pub timing: Timing,
}

/// The share of the rows the models are fitted on, given the held-out fraction (strictly
/// between 0 and 1).
pub fn train_fraction(test_fraction: f64) -> Result<f64> {
    if !(test_fraction > 0.0 && test_fraction < 1.0) {
        invalid!("--test-fraction {test_fraction}: must be strictly between 0 and 1");
    }
    Ok(1.0 - test_fraction)
}

/// Runs the paper's pipeline, then the DAgger rows.
pub fn reproduce(p: &ReproduceProtocol, progress: &dyn Progress) -> Result<ReproduceRun> {
    let t_all = Instant::now();
    let mut timing = Timing::default();
    // Checked before any work: the DAgger rows come last.
    let _: crate::core::dagger::BetaSchedule = p.dagger_beta.parse().context_with(|| "--dagger-beta")?;
    let hyper = HyperParams::parse(&p.set)?;
    let class_weight: ClassWeight = p.class_weight.parse().context_with(|| "--class-weight")?;
    let train_fraction = train_fraction(p.test_fraction)?;
    let demo = DemoOptions { restarts: p.restarts, seed: p.seed };
    let sonar = sonar_config(p.sonar_range)?;
    let options = map_options(&p.robot_radius, &p.unknown)?;
    // Checked before any work: the DAgger rows come last.
    if p.dagger_rounds > 0 {
        let r = options.robot_radius;
        check_fresh_maps_radius(&r, r.is_zero(), p.dagger_fresh_maps, "--dagger-fresh-maps")?;
    }

    progress.stage("loading maps", 0);
    let t = Instant::now();
    let train_set = load_set(p.maps.as_deref(), ShippedSet::Train, sonar, &options)?;
    let val = load_set(p.maps.as_deref(), ShippedSet::Validation, sonar, &options)?;
    timing.load_s = t.elapsed().as_secs_f64();
    progress.finish();

    progress.stage("demonstrations", 0);
    let t = Instant::now();
    let demo_rows = train_set.demonstrations(&demo)?;
    let data = rows_dataset(&demo_rows, FeatureSet::Paper)?;
    let rows = demo_rows.len();
    drop(demo_rows);
    timing.demos_s = t.elapsed().as_secs_f64();
    progress.finish();

    progress.stage("fitting", 0);
    let (train, test) = train_test_split(&data, train_fraction, p.seed);
    drop(data);
    let train = class_weight.apply(train)?;
    let t = Instant::now();
    let trained = train_all(&ModelSpec::paper_models(), &train, &test, &hyper, p.seed)?;
    let (train_rows, test_rows) = (train.n_rows(), test.n_rows());
    drop((train, test));
    timing.fit_s = t.elapsed().as_secs_f64();
    progress.finish();

    let t = Instant::now();
    let config = EpisodeConfig { seed: p.seed, ..EpisodeConfig::default() };
    let expert = run_expert(&val, &config)?;
    progress.stage("episodes", trained.len() as u64);
    let mut episodes = Vec::with_capacity(trained.len());
    let mut records = Vec::with_capacity(trained.len());
    for tm in &trained {
        let results = run_model(&val, &tm.model, &config)?;
        let mut rec = model_record(tm.spec.name(), tm.spec.kind(), member_tokens(&tm.spec), &results);
        rec.fit_s = Some(tm.fit_s);
        rec.accuracy = Some(tm.metrics.accuracy);
        rec.precision = Some(tm.metrics.precision);
        rec.recall = Some(tm.metrics.recall);
        rec.f1 = Some(tm.metrics.f1);
        records.push(rec);
        episodes.push(results);
        progress.advance();
    }
    progress.finish();
    timing.episodes_s = t.elapsed().as_secs_f64();
    timing.paper_s = t_all.elapsed().as_secs_f64();

    let t = Instant::now();
    let dagger = dagger_rows(p, &records, &trained, &train_set, &val, &config, progress)?;
    timing.dagger_s = t.elapsed().as_secs_f64();

    let best = best_index(&records);
    let results = Results {
        lfdnav_version: env!("CARGO_PKG_VERSION").into(),
        seed: p.seed,
        episodes: val.n_routes(),
        test_fraction: Some(p.test_fraction),
        class_weight: Some(class_weight.to_string()),
        expert: scores(&expert),
        models: records,
        dagger,
    };
    Ok(ReproduceRun {
        results,
        trained,
        episodes,
        expert,
        training_routes: train_set.n_routes(),
        validation: val,
        rows,
        train_rows,
        test_rows,
        best,
        timing,
    })
}

/// A spec's member tokens (`rf`, `xgb`, ...).
fn member_tokens(spec: &ModelSpec) -> Vec<String> {
    spec.members().iter().map(|b| b.token().to_string()).collect()
}

/// The index of the highest TR (the first on ties).
fn best_index(records: &[ModelRecord]) -> usize {
    records
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.tr.partial_cmp(&y.1.tr).unwrap_or(std::cmp::Ordering::Equal).then(y.0.cmp(&x.0)))
        .map(|(i, _)| i)
        .unwrap_or(0)
}

/// The specs DAgger runs on: RF, XGB and the best behaviour-cloning vote (highest TR, the first
/// in the paper's order on ties).
fn dagger_specs(records: &[ModelRecord]) -> Result<Vec<ModelSpec>> {
    let mut specs = vec![ModelSpec::parse("rf")?, ModelSpec::parse("xgb")?];
    let best_vote =
        records.iter().enumerate().filter(|(_, r)| r.kind != "base").max_by(|x, y| {
            x.1.tr.partial_cmp(&y.1.tr).unwrap_or(std::cmp::Ordering::Equal).then(y.0.cmp(&x.0))
        });
    if let Some((_, r)) = best_vote {
        specs.push(ModelSpec::parse(&format!("{}:{}", r.kind, r.members.join("+")))?);
    }
    Ok(specs)
}

/// Beyond the paper: `p.dagger_rounds` DAgger rounds for each of [`dagger_specs`], validated on
/// the same episodes; round 0 is the behaviour-cloning row's own model.
fn dagger_rows(
    p: &ReproduceProtocol,
    records: &[ModelRecord],
    bc: &[Trained],
    train_set: &LoadedSet,
    val: &LoadedSet,
    config: &EpisodeConfig,
    progress: &dyn Progress,
) -> Result<Vec<DaggerRecord>> {
    if p.dagger_rounds == 0 {
        return Ok(Vec::new());
    }
    let mut rows = Vec::new();
    for spec in dagger_specs(records)? {
        let t = DaggerProtocol {
            model: spec.to_string(),
            iterations: p.dagger_rounds,
            beta_schedule: p.dagger_beta.clone(),
            set: sets_for(&spec, &p.set)?,
            fresh_maps: p.dagger_fresh_maps,
            robot_radius: p.robot_radius.clone(),
            unknown: p.unknown.clone(),
            seed: p.seed,
            ..DaggerProtocol::default()
        };
        // Round 0 is the behaviour-cloning row's own model (fitted on the training split).
        let initial = bc.iter().find(|b| b.spec == spec).map(|b| b.model.clone());
        let trained = train_loaded(spec.clone(), &t, train_set, val, initial, progress)
            .context_with(|| format!("DAgger of {spec}"))?;
        let results = run_model(val, &trained.run.model, config)?;
        let mut model = model_record(spec.name(), spec.kind(), member_tokens(&spec), &results);
        model.fit_s = trained.run.rounds.last().map(|r| r.fit_s);
        let rounds = trained
            .run
            .rounds
            .iter()
            .map(|r| DaggerRoundRecord {
                round: r.round,
                beta: r.beta,
                rows: r.rows,
                fit_s: r.fit_s,
                tr: r.validation.tr,
                outcomes: OutcomeCounts::from(&r.validation),
            })
            .collect();
        rows.push(DaggerRecord {
            spec: spec.to_string(),
            beta_schedule: trained.beta.to_string(),
            rounds,
            model,
        });
    }
    Ok(rows)
}

/// The `--set` entries that apply to a member of `spec` (the paper's run has all four learners;
/// a DAgger run of one of them must not be handed the others' keys).
fn sets_for(spec: &ModelSpec, sets: &[String]) -> Result<Vec<String>> {
    let members = spec.members();
    let parsed = HyperParams::parse(sets)?;
    // `parse` keeps one entry per string, in order.
    Ok(sets
        .iter()
        .zip(&parsed.entries)
        .filter(|(_, (learner, key, _))| match learner {
            Some(l) => members.contains(l),
            None => {
                members.iter().any(|&b| crate::fit::learner_kind(b).defaults().contains_key(key.as_str()))
            }
        })
        .map(|(s, _)| s.clone())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn test_fraction_must_leave_rows_on_both_sides() {
        assert!((train_fraction(0.05).unwrap() - 0.95).abs() < 1e-12);
        for bad in [0.0, 1.0, -0.1, 1.5, f64::NAN] {
            let e = train_fraction(bad).unwrap_err().to_string();
            assert!(e.contains("--test-fraction"), "{bad}: {e}");
        }
    }

    #[test]
    fn defaults_are_the_95_5_split_and_unit_weights() {
        let p = ReproduceProtocol::default();
        assert_eq!(p.test_fraction, 0.05);
        assert_eq!(p.class_weight.parse::<ClassWeight>().unwrap(), ClassWeight::None);
    }

    #[test]
    fn sets_for_keeps_only_the_keys_of_the_members() {
        let spec = ModelSpec::parse("rf").unwrap();
        let sets = ["rf.n_estimators=5".to_string(), "xgb.max_depth=3".into(), "max_features=0.5".into()];
        assert_eq!(sets_for(&spec, &sets).unwrap(), ["rf.n_estimators=5", "max_features=0.5"]);
    }
}
