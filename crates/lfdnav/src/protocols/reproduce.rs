//! `lfdnav reproduce`: the paper in one run — the expert's demonstrations on the training maps,
//! the 26 models (each base learner fitted once, the 22 votes composed from them), their
//! held-out metrics and fit times, the validation episodes of each — and, beyond the paper,
//! DAgger rows for each of `dagger_models` (by default XGB and the best behaviour-cloning vote).

use std::path::PathBuf;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::core::dagger::{BetaSchedule, DEFAULT_BETA, DEFAULT_FRESH_MAPS, DEFAULT_ITERATIONS};
use crate::core::demos::DemoOptions;
use crate::core::episode::{EpisodeConfig, EpisodeResult};
use crate::core::memory::FeatureSet;
use crate::core::paper_maps::{
    paper_style_set, ShippedConfig, EXTRA_VALIDATION_STREAM, SELECTION_STREAM, SHIPPED_SEED,
};
use crate::core::robotmap::MapOptions;
use crate::core::teacher::Teacher;
use crate::core::{Length, UnknownCells};
use crate::dataset::rows_dataset;
use crate::error::{bad_setting, Context, Error, Result, SettingError};
use crate::evaluation::{model_record, run_baseline, run_expert, run_model, scores, Baseline};
use crate::loaded::LoadedSet;
use crate::ml::synth::train_test_split;
use crate::model_needs::ModelNeeds;
use crate::protocols::dagger::{check_fresh_maps_radius, train_loaded, DaggerProtocol};
use crate::protocols::{load_set, refuse_radius_on, Progress};
use crate::report::{Choice, DaggerRecord, DaggerRoundRecord, ModelRecord, OutcomeCounts, Results};
use crate::settings::sonar_config;
use crate::shipped::ShippedSet;
use crate::spec::{HyperParams, ModelSpec};
use crate::tiers::{SetScores, Tiers};
use crate::training::{train_all, ClassWeight, Trained};

/// The fraction of the demonstration rows `train` and `reproduce` hold out for their metrics by
/// default, because fitting on 95 % of the rows raised the random forest's TR over the seeds
/// measured and still leaves enough held-out rows to pin the accuracy (measured:
/// `docs/experiments.md`, "Behaviour-cloning options on the shipped set").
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
    /// resolution (`0.105m`); `0` is the point robot.
    #[serde(with = "crate::settings::length")]
    pub robot_radius: Length,
    /// Unknown cells of ROS maps in `maps`: `blocked` or `free`.
    #[serde(with = "crate::settings::text")]
    pub unknown: UnknownCells,
    /// Extra expert runs per training route from random poses near its path.
    pub restarts: usize,
    /// Hyper-parameters of the base learners (`key=value`, `learner.key=value`), also used by
    /// the DAgger rows.
    pub set: Vec<String>,
    /// Weights of the training rows by their action: `none`, `balanced`, `balanced:P`.
    #[serde(with = "crate::settings::text")]
    pub class_weight: ClassWeight,
    /// Fraction of the demonstration rows held out for the training metrics.
    pub test_fraction: f64,
    /// DAgger rounds after behaviour cloning for each of `dagger_models` (0: no DAgger rows).
    pub dagger_rounds: usize,
    /// The models DAgger runs on: specs of the paper's 26 (`xgb`, `soft:rf+ada`, ...) or
    /// [`BEST_VOTE`], the behaviour-cloning vote with the highest selection TR.
    pub dagger_models: Vec<String>,
    /// β schedule of those DAgger runs.
    #[serde(with = "crate::settings::text")]
    pub dagger_beta: BetaSchedule,
    /// Who labels the states of those DAgger runs.
    pub dagger_teacher: Teacher,
    /// Fresh maps per category each DAgger round ≥ 1 drives (0: the training routes).
    pub dagger_fresh_maps: usize,
    /// Seeds of a multi-seed run ([`super::seeds`]); empty: the one run of `seed`.
    pub seeds: Vec<u64>,
    /// Selection maps per tier (easy, medium, hard; the paper's two routes on each) that choose
    /// [`Results::selected`]; 0: no selection.
    pub selection_maps: usize,
    /// Extra validation maps per tier, reported apart from the paper's 80 episodes; 0: none.
    pub validation_maps: usize,
}

/// The `dagger_models` entry that stands for the best behaviour-cloning vote (highest TR on the
/// selection episodes, or on the validation ones without a selection set).
pub const BEST_VOTE: &str = "vote";

/// The models DAgger runs on by default: XGB and the best vote, because two rounds lift them and
/// leave RF where it was, so RF's row (a third of the run's time) is asked for with `rf` in the
/// list (measured over five seeds: `docs/experiments.md`, "DAgger rows in `lfdnav reproduce`
/// (shipped set)", outputs in `docs/reproduce/dagger-5/`).
pub const DEFAULT_DAGGER_MODELS: [&str; 2] = ["xgb", BEST_VOTE];

/// Selection maps per tier by default: 60 maps, 120 episodes.
pub const DEFAULT_SELECTION_MAPS: usize = 20;

impl Default for ReproduceProtocol {
    fn default() -> Self {
        ReproduceProtocol {
            maps: None,
            seed: 0,
            sonar_range: None,
            robot_radius: Length::default(),
            unknown: UnknownCells::default(),
            restarts: DemoOptions::default().restarts,
            set: Vec::new(),
            class_weight: ClassWeight::None,
            test_fraction: DEFAULT_TEST_FRACTION,
            dagger_rounds: DEFAULT_ITERATIONS,
            dagger_models: DEFAULT_DAGGER_MODELS.iter().map(|m| m.to_string()).collect(),
            dagger_beta: DEFAULT_BETA,
            dagger_teacher: Teacher::Expert,
            dagger_fresh_maps: DEFAULT_FRESH_MAPS,
            seeds: Vec::new(),
            selection_maps: DEFAULT_SELECTION_MAPS,
            validation_maps: 0,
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

/// The share of the rows the models are fitted on, given the held-out fraction (strictly
/// between 0 and 1).
pub fn train_fraction(test_fraction: f64) -> Result<f64> {
    if !(test_fraction > 0.0 && test_fraction < 1.0) {
        bad_setting!("test_fraction", "{test_fraction}: must be strictly between 0 and 1");
    }
    Ok(1.0 - test_fraction)
}

/// The map sets of a run, loaded (and their worlds built) once for every seed.
pub struct ReproduceSets {
    /// The training maps.
    pub train: LoadedSet,
    /// The validation maps (the paper's 80 episodes by default).
    pub validation: LoadedSet,
    /// The selection maps, when `selection_maps` > 0.
    pub selection: Option<LoadedSet>,
    /// The extra validation maps, when `validation_maps` > 0.
    pub extra: Option<LoadedSet>,
}

/// The feature set the paper's pipeline learns on (the paper's 11).
pub const FEATURES: FeatureSet = FeatureSet::Paper;

impl ReproduceSets {
    /// What the models trained on these sets need: the training maps' sonar range and
    /// [`FEATURES`] (recorded in the files `--save-models` writes).
    pub fn needs(&self) -> ModelNeeds {
        ModelNeeds::new(&self.train.sonar(), FEATURES).taught_by(Teacher::Expert)
    }

    /// Loads the sets `p` asks for.
    pub fn load(p: &ReproduceProtocol) -> Result<Self> {
        let sonar = sonar_config(p.sonar_range)?;
        let options = MapOptions { robot_radius: p.robot_radius, unknown: p.unknown };
        let train = load_set(p.maps.as_deref(), ShippedSet::Train, sonar, &options)?;
        let validation = load_set(p.maps.as_deref(), ShippedSet::Validation, sonar, &options)?;
        let generated = |n: usize, stream: u64, prefix: &str, what: &str| -> Result<Option<LoadedSet>> {
            if n == 0 {
                return Ok(None);
            }
            refuse_radius_on(what, &options)?;
            let set = paper_style_set(SHIPPED_SEED, stream, n, prefix, &ShippedConfig::default())?;
            Ok(Some(LoadedSet::from_set(set, sonar)?))
        };
        let selection = generated(
            p.selection_maps,
            SELECTION_STREAM,
            "sel",
            "the selection maps (`selection_maps` 0 turns them off)",
        )?;
        let extra =
            generated(p.validation_maps, EXTRA_VALIDATION_STREAM, "val", "the extra validation maps")?;
        Ok(ReproduceSets { train, validation, selection, extra })
    }
}

/// Runs the paper's pipeline, then the DAgger rows, for `p.seed`.
pub fn reproduce(p: &ReproduceProtocol, progress: &dyn Progress) -> Result<ReproduceRun> {
    check(p)?;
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

/// Checks the settings that need no maps, so that a bad one fails before any work (the DAgger
/// rows come last).
pub fn check(p: &ReproduceProtocol) -> Result<()> {
    use crate::limits::{check_count, MAX_GENERATED_MAPS, MAX_ROUNDS};
    check_count("dagger_rounds", p.dagger_rounds, MAX_ROUNDS)?;
    let dagger_models = dagger_model_choices(&p.dagger_models)?;
    if p.dagger_rounds > 0 && dagger_models.is_empty() {
        return Err(SettingError::new(
            "dagger_models",
            "is empty: give at least one model, or `dagger_rounds` 0 for no DAgger rows",
        )
        .mentioning(&["dagger_rounds"])
        .into());
    }
    check_count("dagger_fresh_maps", p.dagger_fresh_maps, MAX_GENERATED_MAPS)?;
    check_count("selection_maps", p.selection_maps, MAX_GENERATED_MAPS)?;
    check_count("validation_maps", p.validation_maps, MAX_GENERATED_MAPS)?;
    check_count("restarts", p.restarts, crate::core::demos::MAX_RESTARTS)?;
    p.dagger_beta.check().map_err(|e| Error::setting("dagger_beta", format!("{}: {e}", p.dagger_beta)))?;
    HyperParams::parse(&p.set)?;
    train_fraction(p.test_fraction)?;
    sonar_config(p.sonar_range)?;
    if p.dagger_rounds > 0 {
        let r = p.robot_radius;
        check_fresh_maps_radius(&r, r.is_zero(), p.dagger_fresh_maps, "dagger_fresh_maps")?;
    }
    Ok(())
}

/// What a multi-seed run computes once: the demonstrations (without restarts they do not depend
/// on the seed), and the expert's and the sensor-only baselines' episodes (the episodes of a run
/// have no noise, so no seed enters them).
#[derive(Default)]
pub struct SeedCache {
    rows: Option<(crate::ml::Dataset, usize)>,
    baselines: Option<Vec<ModelRecord>>,
    expert: Option<Vec<EpisodeResult>>,
    expert_extra: Option<Option<SetScores>>,
}

/// One seed of the pipeline on sets already loaded: demonstrations (from `cache` when they do not
/// depend on the seed), the split and the 26 models seeded with `seed`, their episodes on every
/// set, then the DAgger rows.
pub fn reproduce_on(
    p: &ReproduceProtocol,
    sets: &ReproduceSets,
    seed: u64,
    cache: &mut SeedCache,
    progress: &dyn Progress,
) -> Result<ReproduceRun> {
    let t_all = Instant::now();
    let mut timing = Timing::default();
    let hyper = HyperParams::parse(&p.set)?;
    let class_weight = p.class_weight;
    let train_fraction = train_fraction(p.test_fraction)?;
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
    let trained = train_all(&ModelSpec::paper_models(), &train, &test, &hyper, seed)?;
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
    let mut p_seed = p.clone();
    p_seed.seed = seed;
    let dagger = dagger_rows(&p_seed, &records, &trained, sets, &config, progress)?;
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

/// `model` (of `spec`) on every set of `sets`: its validation episodes, and its record with the
/// tiers, the selection TR and the extra validation scores.
fn drive_sets(
    spec: &ModelSpec,
    model: &crate::ml::persist::Model,
    sets: &ReproduceSets,
    config: &EpisodeConfig,
) -> Result<(Vec<EpisodeResult>, ModelRecord)> {
    scored_on_sets(spec.name(), spec.kind(), member_tokens(spec), sets, |set| run_model(set, model, config))
}

/// A record of `drive` (a model or a baseline driving a set) on every set of `sets`, with the
/// validation episodes.
fn scored_on_sets(
    name: String,
    kind: &str,
    members: Vec<String>,
    sets: &ReproduceSets,
    drive: impl Fn(&LoadedSet) -> Result<Vec<EpisodeResult>>,
) -> Result<(Vec<EpisodeResult>, ModelRecord)> {
    let results = drive(&sets.validation)?;
    let mut rec = model_record(name, kind, members, &results);
    rec.tiers = Some(Tiers::of(&sets.validation, &results)).filter(|t| !t.is_empty());
    if let Some(sel) = &sets.selection {
        rec.selection_tr = Some(scores(&drive(sel)?).tr);
    }
    if let Some(x) = &sets.extra {
        rec.extra_validation = Some(SetScores::of(x, &drive(x)?));
    }
    Ok((results, rec))
}

/// The sensor-only baselines (Bug2, replanning on the sensed map) on every set, beside the
/// learned models; none for a robot with a radius (they plan for the point robot).
fn baseline_rows(sets: &ReproduceSets, config: &EpisodeConfig) -> Result<Vec<ModelRecord>> {
    if !crate::protocols::is_point_robot(&sets.validation) {
        return Ok(Vec::new());
    }
    [Baseline::Bug2, Baseline::Replan]
        .into_iter()
        .map(|b| {
            let (_, rec) = scored_on_sets(b.name().into(), "baseline", Vec::new(), sets, |set| {
                run_baseline(set, b, config)
            })?;
            Ok(rec)
        })
        .collect()
}

/// A spec's member tokens (`rf`, `xgb`, ...).
fn member_tokens(spec: &ModelSpec) -> Vec<String> {
    spec.members().iter().map(|b| b.token().to_string()).collect()
}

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

/// `dagger_models` parsed: `None` for [`BEST_VOTE`], else a spec of the paper's 26 models (blank
/// entries skipped). A model named twice is an error.
fn dagger_model_choices(models: &[String]) -> Result<Vec<Option<ModelSpec>>> {
    let paper = ModelSpec::paper_models();
    let mut choices = Vec::new();
    for m in models.iter().map(|m| m.trim()).filter(|m| !m.is_empty()) {
        let choice = if m == BEST_VOTE {
            None
        } else {
            let spec =
                ModelSpec::parse(m).map_err(|e| Error::setting("dagger_models", format!("`{m}`: {e}")))?;
            if !paper.contains(&spec) {
                bad_setting!("dagger_models", "`{m}`: not one of the paper's 26 models (rf, xgb, ada, bag, or a hard or soft vote of two or more of them), nor `{BEST_VOTE}`");
            }
            Some(spec)
        };
        if choices.contains(&choice) {
            bad_setting!("dagger_models", "names `{m}` twice");
        }
        choices.push(choice);
    }
    Ok(choices)
}

/// The specs DAgger runs on: `models` in their order, [`BEST_VOTE`] resolved to the
/// behaviour-cloning vote with the highest selection TR (or validation TR without a selection
/// set; the first in the paper's order on ties). A spec may come twice (the best vote also
/// named): the rows keep their places, so that seeds line up.
fn dagger_specs(models: &[String], records: &[ModelRecord]) -> Result<Vec<ModelSpec>> {
    // Chosen like `selected`: on the selection episodes when they ran, else on the validation ones.
    let key = |r: &ModelRecord| r.selection_tr.unwrap_or(r.tr);
    let best_vote = records.iter().enumerate().filter(|(_, r)| r.kind != "base").max_by(|x, y| {
        key(x.1).partial_cmp(&key(y.1)).unwrap_or(std::cmp::Ordering::Equal).then(y.0.cmp(&x.0))
    });
    let mut specs: Vec<ModelSpec> = Vec::new();
    for choice in dagger_model_choices(models)? {
        let spec = match choice {
            Some(spec) => spec,
            None => match best_vote {
                Some((_, r)) => ModelSpec::parse(&format!("{}:{}", r.kind, r.members.join("+")))?,
                None => continue,
            },
        };
        specs.push(spec);
    }
    Ok(specs)
}

/// Beyond the paper: `p.dagger_rounds` DAgger rounds for each of [`dagger_specs`], validated on
/// the same episodes; round 0 is the behaviour-cloning row's own model.
fn dagger_rows(
    p: &ReproduceProtocol,
    records: &[ModelRecord],
    bc: &[Trained],
    sets: &ReproduceSets,
    config: &EpisodeConfig,
    progress: &dyn Progress,
) -> Result<Vec<DaggerRecord>> {
    if p.dagger_rounds == 0 {
        return Ok(Vec::new());
    }
    let mut rows: Vec<DaggerRecord> = Vec::new();
    for spec in dagger_specs(&p.dagger_models, records)? {
        // The best vote also named: its row again, not a second run.
        if let Some(done) = rows.iter().find(|r| r.spec == spec.to_string()) {
            rows.push(done.clone());
            continue;
        }
        let t = DaggerProtocol {
            model: spec.clone(),
            iterations: p.dagger_rounds,
            beta_schedule: p.dagger_beta,
            teacher: p.dagger_teacher,
            // The paper's features: round 0 is the behaviour-cloning row's model.
            features: FEATURES,
            set: sets_for(&spec, &p.set)?,
            fresh_maps: p.dagger_fresh_maps,
            robot_radius: p.robot_radius,
            unknown: p.unknown,
            seed: p.seed,
            ..DaggerProtocol::default()
        };
        // Round 0 is the behaviour-cloning row's own model (fitted on the training split).
        // With another teacher, round 0 is fitted on that teacher's demonstrations instead.
        let initial = (p.dagger_teacher == Teacher::Expert)
            .then(|| bc.iter().find(|b| b.spec == spec).map(|b| b.model.clone()))
            .flatten();
        let trained = train_loaded(spec.clone(), &t, &sets.train, &sets.validation, initial, progress)
            .context_with(|| format!("DAgger of {spec}"))?;
        let (_, mut model) = drive_sets(&spec, &trained.run.model, sets, config)?;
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
            teacher: trained.teacher,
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
            assert!(e.starts_with("test_fraction "), "{bad}: {e}");
        }
    }

    #[test]
    fn defaults_are_the_95_5_split_and_unit_weights() {
        let p = ReproduceProtocol::default();
        assert_eq!(p.test_fraction, 0.05);
        assert_eq!(p.class_weight, ClassWeight::None);
    }

    #[test]
    fn selection_and_extra_validation_maps_are_disjoint_from_training_validation_and_each_other() {
        let p = ReproduceProtocol { selection_maps: 20, validation_maps: 20, ..ReproduceProtocol::default() };
        let sets = ReproduceSets::load(&p).unwrap();
        let grids = |s: &LoadedSet| s.set.maps().iter().map(|m| m.grid.cells().to_vec()).collect::<Vec<_>>();
        let (train, val) = (grids(&sets.train), grids(&sets.validation));
        let (sel, extra) = (grids(sets.selection.as_ref().unwrap()), grids(sets.extra.as_ref().unwrap()));
        assert_eq!((train.len(), val.len(), sel.len(), extra.len()), (600, 40, 60, 60));
        for g in &sel {
            assert!(!train.contains(g) && !val.contains(g) && !extra.contains(g));
        }
        for g in &extra {
            assert!(!train.contains(g) && !val.contains(g));
        }
        // The paper's two routes on every map; tiers from the names.
        let sel = sets.selection.as_ref().unwrap();
        assert_eq!(sel.n_routes(), 120);
        let tiers: Vec<_> =
            (0..sel.n_routes()).map(|i| crate::tiers::Tier::of_map(sel.map_name(i)).unwrap()).collect();
        assert_eq!(tiers.iter().filter(|&&t| t == crate::tiers::Tier::Hard).count(), 40);
    }

    #[test]
    fn dagger_models_are_paper_specs_or_the_best_vote_each_once() {
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let c = dagger_model_choices(&names(&["xgb", "vote", "soft:rf+ada"])).unwrap();
        assert_eq!(
            c,
            [Some(ModelSpec::parse("xgb").unwrap()), None, Some(ModelSpec::parse("soft:rf+ada").unwrap())]
        );
        for (bad, says) in [
            (&["xgb", "xgb"][..], "twice"),
            (&["vote", "vote"][..], "twice"),
            (&["soft:rf"][..], "dagger_models `soft:rf`"),
            (&["nn"][..], "dagger_models `nn`"),
        ] {
            let e = dagger_model_choices(&names(bad)).unwrap_err().to_string();
            assert!(e.contains(says), "{bad:?}: {e}");
        }
        for empty in [names(&[]), names(&[""]), names(&[" ", ""])] {
            let p = ReproduceProtocol { dagger_models: empty, ..ReproduceProtocol::default() };
            let e = check(&p).unwrap_err();
            assert!(
                e.render(&|n: &str| format!("--{}", n.replace('_', "-"))).contains("`--dagger-rounds` 0"),
                "{e}"
            );
        }
        let p = ReproduceProtocol { dagger_models: Vec::new(), ..ReproduceProtocol::default() };
        check(&ReproduceProtocol { dagger_rounds: 0, ..p }).unwrap();
        // Checked even when no DAgger row runs.
        let p = ReproduceProtocol {
            dagger_rounds: 0,
            dagger_models: names(&["nn"]),
            ..ReproduceProtocol::default()
        };
        assert!(check(&p).unwrap_err().to_string().contains("dagger_models `nn`"));
    }

    #[test]
    fn the_best_vote_is_resolved_on_the_selection_episodes_and_keeps_its_place() {
        let record = |kind: &str, members: &[&str], tr: f64, selection_tr: f64| ModelRecord {
            kind: kind.into(),
            members: members.iter().map(|m| m.to_string()).collect(),
            tr,
            selection_tr: Some(selection_tr),
            ..ModelRecord::default()
        };
        let records = [
            record("base", &["rf"], 99.0, 99.0),
            record("hard", &["rf", "xgb"], 99.0, 80.0),
            record("soft", &["rf", "ada"], 70.0, 90.0),
        ];
        let models = ["xgb", "vote", "soft:rf+ada"].map(String::from);
        let specs: Vec<String> =
            dagger_specs(&models, &records).unwrap().iter().map(|s| s.to_string()).collect();
        assert_eq!(specs, ["xgb", "soft:rf+ada", "soft:rf+ada"]);
    }

    #[test]
    fn sets_for_keeps_only_the_keys_of_the_members() {
        let spec = ModelSpec::parse("rf").unwrap();
        let sets = ["rf.n_estimators=5".to_string(), "xgb.max_depth=3".into(), "max_features=0.5".into()];
        assert_eq!(sets_for(&spec, &sets).unwrap(), ["rf.n_estimators=5", "max_features=0.5"]);
    }
}
