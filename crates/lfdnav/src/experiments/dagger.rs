//! `lfdnav dagger`: behaviour cloning on the training maps, then DAgger rounds
//! ([`mod@lfdnav_core::dagger`]); validation TR on the validation maps after every round. Also the
//! training (or loading) of the two models that `robustness` and `unseen` compare.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::dataset::rows_dataset;
use crate::distil::{distil, DistilledRecord, DEFAULT_DISTIL_DEPTH, MAX_DISTIL_DEPTH};
use crate::error::{bad_setting, Error, Result, SettingError};
use crate::evaluation::{run_model_on, us_per_step};
use crate::experiments::{load_set, Progress};
use crate::fit::{compose, fit_bases_together};
use crate::loaded::LoadedSet;
use crate::model_file::load_policy_model;
use crate::model_needs::{sonar_for, ModelNeeds};
use crate::policy::argmax_policy;
use crate::run::settings::sonar_config;
use crate::shipped::ShippedSet;
use crate::spec::{HyperParams, ModelSpec};
use lfdnav_core::dagger::{
    run_dagger, BetaSchedule, DaggerConfig, DaggerRun, FreshMaps, RoundRecord, DEFAULT_BETA,
    DEFAULT_FRESH_MAPS, DEFAULT_FRESH_ROUTES, DEFAULT_ITERATIONS,
};
use lfdnav_core::demos::DemoRow;
use lfdnav_core::episode::{EpisodeConfig, Policy, Summary};
use lfdnav_core::memory::FeatureSet;
use lfdnav_core::robotmap::MapOptions;
use lfdnav_core::teacher::Teacher;
use lfdnav_core::{Length, UnknownCells};
use lfdnav_core::{SonarConfig, SonarNoise};
use lfdnav_ml::learner::LearnerKind;
use lfdnav_ml::persist::Model;

/// `lfdnav dagger`'s configuration: the model, its hyper-parameters, rounds, β schedule,
/// rollouts, maps, sonar range and seed. The field names and defaults are those of the flags:
/// with the `clap` feature this struct derives `clap::Args`, so the command line's flags are
/// these fields, with the help of their `arg` attributes and the defaults of [`Default`] (the
/// sonar range and the seed are flags every command shares, set by the front end).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
#[serde(default, deny_unknown_fields)]
pub struct DaggerProtocol {
    /// The model: `rf`, `xgb`, `ada`, `bag`, or a vote such as `soft:rf+xgb`.
    #[serde(with = "crate::run::settings::text")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "SPEC", default_value_t = DaggerProtocol::default().model,
        help = "Model spec: `rf`, `xgb`, `ada`, `bag`, or a vote such as `soft:rf+xgb`"))]
    pub model: ModelSpec,
    /// DAgger rounds after behaviour cloning (round 0).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = DaggerProtocol::default().iterations,
        help = "DAgger rounds after behaviour cloning (round 0)"))]
    pub iterations: usize,
    /// β schedule (probability that the expert's action is executed): `constant:P`, `linear`,
    /// `exp:P`.
    #[serde(with = "crate::run::settings::text")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "SCHEDULE", default_value_t = DaggerProtocol::default().beta_schedule,
        help = "β schedule (probability that the expert's action is executed): `constant:P`, `linear`, `exp:P`. A decaying β (`exp:0.5`) lets the loops grow on fresh maps (docs/experiments.md §3.2)"))]
    pub beta_schedule: BetaSchedule,
    /// Hyper-parameters, `key=value` or `learner.key=value`.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "set",
            value_name = "KEY=VALUE",
            help = "A hyper-parameter, `key=value` or `learner.key=value`. Repeatable"
        )
    )]
    pub set: Vec<String>,
    /// Actuation slip during the training rollouts of rounds ≥ 1 (validation runs without).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = DaggerProtocol::default().rollout_slip,
        help = "Actuation slip during the training rollouts of rounds ≥ 1 (pushes the robot off the expert's paths so the expert labels recoveries); validation always runs without"))]
    pub rollout_slip: f32,
    /// Sonar noise σ during the training rollouts of rounds ≥ 1 (fraction of the range).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = DaggerProtocol::default().rollout_sigma,
        help = "Sonar noise σ during the training rollouts of rounds ≥ 1 (fraction of the range)"))]
    pub rollout_sigma: f32,
    /// Sonar noise model during the training rollouts of rounds ≥ 1 (validation runs without):
    /// a preset or `key=value` pairs ([`lfdnav_core::SonarNoise`]); `rollout_sigma` is the
    /// shorthand of its `hit_sigma`, and the two are not given together. Recorded in the model
    /// files. On the command line `--sonar-noise` of `dagger`, `--rollout-noise` among the
    /// training flags of `robustness` (whose own `--sonar-noise` lists the models measured) and
    /// `unseen`.
    #[cfg_attr(feature = "clap", arg(id = "rollout_noise", long = "sonar-noise", value_name = "MODEL", default_value_t = DaggerProtocol::default().sonar_noise,
        help = "Sonar noise during the training rollouts of rounds ≥ 1: a preset (clean, indoor, harsh) or key=value pairs (docs/sonar-noise.md); `--rollout-sigma` is the shorthand of its hit_sigma (give one)"))]
    pub sonar_noise: SonarNoise,
    /// Newly generated maps per category (easy, medium, hard) each round ≥ 1 drives instead of
    /// the training routes (0 = the training routes every round).
    #[cfg_attr(feature = "clap", arg(long, value_name = "K", default_value_t = DaggerProtocol::default().fresh_maps,
        help = "Drive this many newly generated maps per category (easy, medium, hard) in each round ≥ 1 instead of the training routes (0 = the training routes every round). Fresh maps show the learner unseen maps every round; the training routes it has memorised add few new states"))]
    pub fresh_maps: usize,
    /// Random routes per fresh map.
    #[cfg_attr(feature = "clap", arg(long, value_name = "N", default_value_t = DaggerProtocol::default().fresh_routes,
        help = "Random routes per fresh map"))]
    pub fresh_routes: usize,
    /// Narrow maps added to the fresh maps each round ≥ 1 (needs `fresh_maps`).
    #[cfg_attr(feature = "clap", arg(long, value_name = "N", default_value_t = DaggerProtocol::default().fresh_narrow,
        help = "Beyond the paper, off by default: also drive this many \"narrow\" maps in each round ≥ 1, besides the `--fresh-maps` ones (needs `--fresh-maps`): random one-cell-thick walls with one-cell gaps, one-cell-wide corridors with side exits, and small blocks (`lfdnav::core::narrow`), a geometry the shipped styles rarely have. 0 = none"))]
    pub fresh_narrow: usize,
    /// Folder holding `train/` and `validation/` (`None`: the shipped sets).
    #[cfg_attr(feature = "clap", arg(long, help = crate::run::settings::help::PROTOCOL_MAPS))]
    pub maps: Option<PathBuf>,
    /// Feature set the policy learns on.
    #[cfg_attr(feature = "clap", arg(long, value_name = "SET", default_value_t = DaggerProtocol::default().features,
        help = "Feature set the policy learns on: `paper` (the 11), `memory` (and `prev,visits`), `tremaux` (and the 8 neighbours' visit counts), `sensed`, `frontier`, `stall` or `full` (docs/experiments.md §5.3); policies with memory are not loop-detected, a cycle ends at the step limit"))]
    pub features: FeatureSet,
    /// Who labels the states: the full-map A\* expert or the replanner on the sensed map.
    #[cfg_attr(feature = "clap", arg(long, value_name = "NAME", default_value_t = DaggerProtocol::default().teacher,
        help = "Who labels the visited states: `expert` (A* on the true map, the paper's) or `replan` (A* replanning on the map the sonars have shown, a decision the robot's own history fixes)"))]
    pub teacher: Teacher,
    /// Depth of the tree distilled from the final model ([`crate::distil`]).
    #[cfg_attr(feature = "clap", arg(long, value_name = "D", default_value_t = DaggerProtocol::default().distil_depth,
        help = "Depth of the one tree distilled from the final model (`distilled.json`): trained on the aggregated states labelled by the final model, a policy a few comparisons a step"))]
    pub distil_depth: usize,
    /// The robot's radius on the `maps` folder's maps: cells (`2.5`), or metres on maps with a
    /// resolution (`0.105m`); `0` is the point robot.
    #[serde(with = "crate::run::settings::length")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "R", default_value_t = DaggerProtocol::default().robot_radius,
        allow_hyphen_values = true, help = crate::run::settings::help::ROBOT_RADIUS))]
    pub robot_radius: Length,
    /// Unknown cells of ROS maps in `maps`: `blocked` or `free`.
    #[serde(with = "crate::run::settings::text")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "STATE", default_value_t = DaggerProtocol::default().unknown,
        help = crate::run::settings::help::UNKNOWN))]
    pub unknown: UnknownCells,
    /// Maximum sonar range in cells (`None`: the default, 10).
    #[cfg_attr(feature = "clap", arg(skip))]
    pub sonar_range: Option<f32>,
    /// Seed of the learners, the mixture coins and the episodes.
    #[cfg_attr(feature = "clap", arg(skip))]
    pub seed: u64,
}

impl Default for DaggerProtocol {
    fn default() -> Self {
        DaggerProtocol {
            model: ModelSpec::Base(LearnerKind::RandomForest),
            iterations: DEFAULT_ITERATIONS,
            beta_schedule: DEFAULT_BETA,
            set: Vec::new(),
            rollout_slip: 0.0,
            rollout_sigma: 0.0,
            sonar_noise: SonarNoise::CLEAN,
            fresh_maps: DEFAULT_FRESH_MAPS,
            fresh_routes: DEFAULT_FRESH_ROUTES,
            fresh_narrow: 0,
            features: DEFAULT_FEATURES,
            teacher: DEFAULT_TEACHER,
            distil_depth: DEFAULT_DISTIL_DEPTH,
            maps: None,
            sonar_range: None,
            robot_radius: Length::default(),
            unknown: UnknownCells::default(),
            seed: 0,
        }
    }
}

/// The feature set `lfdnav dagger` learns on by default: the paper's 11 with every memory column
/// (the previous action, the visit counts of the current and the 8 neighbouring cells, the free
/// runs remembered on the sensed map, the unknown cells per sector, the steps since the goal
/// last came closer), all computed in constant time per step. With the replanner as the teacher
/// it measured best of the sets and teachers (`docs/learning-vs-planning.md`, "Teachers ×
/// feature sets").
pub const DEFAULT_FEATURES: FeatureSet = FeatureSet::Full;

/// The teacher `lfdnav dagger` learns from by default: the replanner on the sensed map, whose
/// label depends only on the robot's own history (measured as [`DEFAULT_FEATURES`]).
pub const DEFAULT_TEACHER: Teacher = Teacher::Replan;

/// A finished DAgger training.
pub struct DaggerTraining {
    /// The spec trained.
    pub spec: ModelSpec,
    /// The β schedule.
    pub beta: BetaSchedule,
    /// The feature set the models learn on.
    pub features: FeatureSet,
    /// Who labelled the states.
    pub teacher: Teacher,
    /// Rounds, data and the round-0 and final models.
    pub run: DaggerRun<Model>,
    /// One tree distilled from the final model ([`crate::distil`]): made by [`dagger`], not by
    /// [`train_loaded`] (whose callers drive the final model only).
    pub distilled: Option<Distilled>,
    /// The sensor model (a model must be evaluated with the range it was trained on).
    pub sonar: SonarConfig,
    /// The robot's radius in cells on the training maps (0: the point robot).
    pub robot_radius: f64,
    /// The sonar noise of the training rollouts ([`DaggerProtocol::rollout_noise`]).
    pub noise: SonarNoise,
}

/// A tree distilled from a DAgger training's final model.
pub struct Distilled {
    /// The tree.
    pub model: Model,
    /// What it is and how it drove the validation episodes.
    pub record: DistilledRecord,
}

/// What `lfdnav dagger --json` prints (and `dagger.json` holds): the settings and every round.
#[derive(Debug, Clone, Serialize)]
pub struct DaggerReport {
    /// The version of lfdnav that ran.
    pub lfdnav_version: String,
    /// The spec trained, normalised (`rf`, `soft:rf+xgb`).
    pub model: String,
    /// The paper's name of the spec (`RF`, `RF-XGB`).
    pub name: String,
    /// DAgger rounds after behaviour cloning.
    pub iterations: usize,
    /// The β schedule, normalised.
    pub beta_schedule: String,
    /// The feature set.
    pub features: FeatureSet,
    /// Its column names.
    pub feature_names: &'static [&'static str],
    /// Who labelled the states.
    pub teacher: Teacher,
    /// Actuation slip of the training rollouts.
    pub rollout_slip: f32,
    /// Sonar noise σ of the training rollouts.
    pub rollout_sigma: f32,
    /// The sonar noise model of the training rollouts, `rollout_sigma` folded in (text:
    /// `clean`, `indoor`, `hit_sigma=0.05`).
    pub sonar_noise: SonarNoise,
    /// Fresh maps per category per round.
    pub fresh_maps: usize,
    /// Routes per fresh map.
    pub fresh_routes: usize,
    /// Narrow maps per round.
    pub fresh_narrow: usize,
    /// The seed.
    pub seed: u64,
    /// The sonar range the models were trained with.
    pub sonar_range: f32,
    /// The map folder (`None`: the shipped sets).
    pub maps: Option<PathBuf>,
    /// The robot's radius in cells on those maps (0: the point robot).
    pub robot_radius: f64,
    /// One record per round, round 0 first.
    pub rounds: Vec<RoundRecord>,
    /// The final model's distilled tree on the validation episodes (when it was distilled).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distilled: Option<DistilledRecord>,
}

impl DaggerTraining {
    /// What its models need: the sonar range and feature set they were trained with.
    pub fn needs(&self) -> ModelNeeds {
        ModelNeeds::new(&self.sonar, self.features).taught_by(self.teacher).trained_under(self.noise)
    }

    /// What its round-0 model (`bc.json`) needs: as [`DaggerTraining::needs`], but trained
    /// clean, because round 0 is fitted on the clean demonstrations whatever the rollouts' noise.
    pub fn behaviour_cloning_needs(&self) -> ModelNeeds {
        self.needs().trained_under(SonarNoise::CLEAN)
    }

    /// The report of this training under `protocol`.
    pub fn report(&self, protocol: &DaggerProtocol) -> DaggerReport {
        let t = protocol;
        DaggerReport {
            lfdnav_version: env!("CARGO_PKG_VERSION").into(),
            model: self.spec.to_string(),
            name: self.spec.name(),
            iterations: t.iterations,
            beta_schedule: self.beta.to_string(),
            features: self.features,
            feature_names: self.features.names(),
            teacher: self.teacher,
            rollout_slip: t.rollout_slip,
            rollout_sigma: t.rollout_sigma,
            sonar_noise: t.rollout_noise(),
            fresh_maps: t.fresh_maps,
            fresh_routes: t.fresh_routes,
            fresh_narrow: t.fresh_narrow,
            seed: t.seed,
            sonar_range: self.sonar.max_range,
            maps: t.maps.clone(),
            robot_radius: self.robot_radius,
            rounds: self.run.rounds.clone(),
            distilled: self.distilled.as_ref().map(|d| d.record.clone()),
        }
    }
}

/// [`DaggerProtocol`]'s settings checked, with each text setting parsed once (as linfa's
/// `ParamGuard::check` gives the type a fit accepts): the hyper-parameters of `set`, the sonar
/// model of `sonar_range`, and the rollouts' noise model (`sonar_noise` or `rollout_sigma`). The
/// run functions ([`dagger`], [`train_loaded`], [`load_or_train`]) take only this; the settings
/// themselves read through it (it dereferences to the [`DaggerProtocol`] it was made from).
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedDagger {
    protocol: DaggerProtocol,
    hyper: HyperParams,
    sonar: SonarConfig,
    noise: SonarNoise,
}

impl CheckedDagger {
    /// The settings checked.
    pub fn protocol(&self) -> &DaggerProtocol {
        &self.protocol
    }

    /// The hyper-parameters of `set`, parsed.
    pub fn hyper(&self) -> &HyperParams {
        &self.hyper
    }

    /// The sonar model of `sonar_range` (the training maps are loaded with it).
    pub fn sonar(&self) -> SonarConfig {
        self.sonar
    }

    /// The sonar noise of the training rollouts: `sonar_noise`, or the Gaussian of
    /// `rollout_sigma` when that shorthand is given (the two are never both given).
    pub fn rollout_noise(&self) -> SonarNoise {
        self.noise
    }

    /// Settings checked by a protocol that holds them in its own words (`reproduce`'s
    /// `dagger_rounds`, `dagger_beta`, ...): `hyper` is `protocol.set` already parsed and the
    /// other settings already checked, so nothing is parsed again.
    pub(crate) fn from_checked_parts(
        protocol: DaggerProtocol,
        hyper: HyperParams,
        sonar: SonarConfig,
    ) -> Self {
        let noise = protocol.rollout_noise();
        CheckedDagger { protocol, hyper, sonar, noise }
    }
}

impl std::ops::Deref for CheckedDagger {
    type Target = DaggerProtocol;

    fn deref(&self) -> &DaggerProtocol {
        &self.protocol
    }
}

impl DaggerProtocol {
    /// Checks the settings that need no maps (so that a bad one fails before any loading) and
    /// returns them checked, each text setting parsed ([`CheckedDagger`]).
    pub fn check(&self) -> Result<CheckedDagger> {
        let t = self;
        let hyper = HyperParams::parse(&t.set)?;
        t.beta_schedule
            .check()
            .map_err(|e| Error::setting("beta_schedule", format!("{}: {e}", t.beta_schedule)))?;
        use crate::run::limits::{check_count, MAX_GENERATED_MAPS, MAX_PER_MAP, MAX_ROUNDS};
        check_count("iterations", t.iterations, MAX_ROUNDS)?;
        if !(1..=MAX_DISTIL_DEPTH).contains(&t.distil_depth) {
            bad_setting!("distil_depth", "{}: give 1 to {MAX_DISTIL_DEPTH}", t.distil_depth);
        }
        check_count("fresh_maps", t.fresh_maps, MAX_GENERATED_MAPS)?;
        check_count("fresh_narrow", t.fresh_narrow, MAX_GENERATED_MAPS)?;
        check_count("fresh_routes", t.fresh_routes, MAX_PER_MAP)?;
        if t.fresh_maps > 0 && t.fresh_routes == 0 {
            bad_setting!("fresh_routes", "must be at least 1");
        }
        if t.fresh_narrow > 0 && t.fresh_maps == 0 {
            return Err(SettingError::new(
                "fresh_narrow",
                format!(
                    "{} needs `fresh_maps` at least 1: the narrow maps are added to the fresh maps",
                    t.fresh_narrow
                ),
            )
            .mentioning(&["fresh_maps"])
            .into());
        }
        for (name, v) in [("rollout_slip", t.rollout_slip), ("rollout_sigma", t.rollout_sigma)] {
            if !(0.0..=1.0).contains(&v) {
                bad_setting!(name, "must be a number in 0..=1, got {v}");
            }
        }
        crate::run::settings::check_sonar_noise("sonar_noise", &t.sonar_noise)?;
        if t.rollout_sigma > 0.0 && !t.sonar_noise.is_clean() {
            return Err(SettingError::new(
                "sonar_noise",
                format!(
                    "{} and `rollout_sigma` {} both set the rollouts' noise: give one (`rollout_sigma` is the model's hit_sigma)",
                    t.sonar_noise, t.rollout_sigma
                ),
            )
            .mentioning(&["rollout_sigma"])
            .into());
        }
        let sonar = sonar_config(t.sonar_range)?;
        Ok(CheckedDagger { protocol: t.clone(), hyper, sonar, noise: t.rollout_noise() })
    }

    /// The sonar noise of the training rollouts: `sonar_noise`, or the Gaussian of
    /// `rollout_sigma` when that shorthand is given (the two are not given together: [`Self::check`]).
    pub fn rollout_noise(&self) -> SonarNoise {
        if self.rollout_sigma > 0.0 {
            SonarNoise::gaussian(self.rollout_sigma)
        } else {
            self.sonar_noise
        }
    }

    /// The robot and map reading of `robot_radius` and `unknown`.
    pub fn map_options(&self) -> MapOptions {
        MapOptions { robot_radius: self.robot_radius, unknown: self.unknown }
    }
}

/// Trains `protocol.model` by DAgger on the training maps, scoring each round on the
/// validation maps, then distils one tree of depth `protocol.distil_depth` from the final model
/// ([`DaggerTraining::distilled`]).
pub fn dagger(protocol: &CheckedDagger, progress: &dyn Progress) -> Result<DaggerTraining> {
    let (mut training, val) = train_protocol(protocol, progress)?;
    let distilled = distil_final(&training, protocol, &val, progress)?;
    training.distilled = Some(distilled);
    Ok(training)
}

/// [`dagger`] without the distilled tree, with the validation set it scored the rounds on.
fn train_protocol(protocol: &CheckedDagger, progress: &dyn Progress) -> Result<(DaggerTraining, LoadedSet)> {
    let sonar = protocol.sonar();
    let maps = protocol.maps.as_deref();
    let options = protocol.map_options();
    let r = options.robot_radius;
    check_fresh_maps_radius(&r, r.is_zero(), protocol.fresh_maps, "fresh_maps")?;
    let train_set = load_set(maps, ShippedSet::Train, sonar, &options)?;
    let val = load_set(maps, ShippedSet::Validation, sonar, &options)?;
    let training = train_loaded(protocol.model.clone(), protocol, &train_set, &val, None, progress)?;
    Ok((training, val))
}

/// [`dagger`] on map sets already loaded (with the same sonar model): DAgger of `spec` with the
/// hyper-parameters, rounds, β schedule, rollouts and seed of `t` (its `model`, `maps` and
/// `sonar_range` are not read: the sets hold their sonar model). With `initial`, round 0's model is that one (already fitted, e.g. on a split of the
/// demonstrations) instead of a fit on all the demonstrations. Each round's validation TR is a
/// [`Progress::note`].
pub fn train_loaded(
    spec: ModelSpec,
    t: &CheckedDagger,
    train_set: &LoadedSet,
    val: &LoadedSet,
    initial: Option<Model>,
    progress: &dyn Progress,
) -> Result<DaggerTraining> {
    let seed = t.seed;
    let hyper = t.hyper();
    let (beta, features) = (t.beta_schedule, t.features);
    let robot_radius = train_set.worlds.iter().map(|w| w.robot_radius()).fold(0.0, f64::max);
    check_fresh_maps_radius(&robot_radius, robot_radius == 0.0, t.fresh_maps, "fresh_maps")?;
    let sonar = train_set.sonar();
    let config = DaggerConfig {
        iterations: t.iterations,
        beta,
        episode: EpisodeConfig {
            seed,
            slip: t.rollout_slip,
            noise_sigma: Some(t.rollout_sigma),
            sonar_noise: t.sonar_noise,
            ..EpisodeConfig::default()
        },
        seed,
        fresh_maps: (t.fresh_maps > 0).then_some(FreshMaps {
            maps_per_category: t.fresh_maps,
            routes_per_map: t.fresh_routes,
            narrow_maps: t.fresh_narrow,
        }),
        teacher: t.teacher,
    };
    let bases = spec.members();
    let mut initial = initial;
    let fit = |rows: &[DemoRow]| -> Result<Model> {
        if let Some(m) = initial.take() {
            return Ok(m);
        }
        let data = rows_dataset(rows, features)?;
        let fitted = fit_bases_together(&bases, &data, hyper, seed)?;
        Ok(compose(&spec, &fitted)?.0)
    };
    let val_config = EpisodeConfig { seed, ..EpisodeConfig::default() };
    let validate = |round: usize, m: &Model| -> Result<Summary> {
        let s = Summary::from_results(&run_model_on(val, m, features, &val_config)?);
        progress.note(&format!(
            "dagger {} ({features} features, {} teacher): round {round}: validation TR {:.2}% ({})",
            spec.name(),
            t.teacher,
            s.tr,
            s.failures_text()
        ));
        Ok(s)
    };
    let sources = train_set.sources();
    let run = run_dagger(&sources, &config, fit, boxed_policy_on(features), validate)?;
    Ok(DaggerTraining {
        spec,
        beta,
        features,
        teacher: t.teacher,
        run,
        distilled: None,
        sonar,
        robot_radius,
        noise: t.rollout_noise(),
    })
}

/// One tree of depth `t.distil_depth` distilled from `training`'s final model on the states its
/// run aggregated, and both driving the episodes of `val` (with `t.seed`).
fn distil_final(
    training: &DaggerTraining,
    t: &CheckedDagger,
    val: &LoadedSet,
    progress: &dyn Progress,
) -> Result<Distilled> {
    let (run, features) = (&training.run, training.features);
    progress.note(&format!("distilling one tree of depth {} from the final model", t.distil_depth));
    let states = rows_dataset(&run.data.rows, features)?;
    let (model, agreement) = distil(&run.model, &states, t.distil_depth, t.seed)?;
    let val_config = EpisodeConfig { seed: t.seed, ..EpisodeConfig::default() };
    let big = run_model_on(val, &run.model, features, &val_config)?;
    let small = run_model_on(val, &model, features, &val_config)?;
    let record = DistilledRecord {
        max_depth: t.distil_depth,
        leaves: match &model {
            Model::DecisionTree(tree) => tree.n_leaves(),
            _ => 0,
        },
        agreement,
        tr: Summary::from_results(&small).tr,
        us_per_step: us_per_step(&small),
        big_us_per_step: us_per_step(&big),
    };
    Ok(Distilled { model, record })
}

/// The fresh maps DAgger generates are the paper's, one cell per robot: a robot radius (shown
/// as `radius`, zero when `is_zero`) needs them off (the setting `fresh_maps` 0).
pub(crate) fn check_fresh_maps_radius(
    radius: &dyn std::fmt::Display,
    is_zero: bool,
    fresh_maps: usize,
    fresh_maps_setting: &'static str,
) -> Result<()> {
    if !is_zero && fresh_maps > 0 {
        return Err(SettingError::new(
            "robot_radius",
            format!(
                "{radius}: the fresh maps of DAgger are the paper's, one cell per robot; set `{fresh_maps_setting}` to 0 to roll out on the training routes"
            ),
        )
        .mentioning(&[fresh_maps_setting])
        .into());
    }
    Ok(())
}

/// A model as a boxed robot policy on the rows of `features`.
fn boxed_policy_on(features: FeatureSet) -> impl for<'m> Fn(&'m Model) -> Box<dyn Policy + 'm> {
    move |m| Box::new(argmax_policy(m, features))
}

/// The two models `robustness` and `unseen` compare, with the sonar model they were trained with.
pub struct ModelPair {
    /// Behaviour cloning (DAgger's round 0).
    pub behaviour_cloning: Model,
    /// The final DAgger round.
    pub dagger: Model,
    /// The sonar model.
    pub sonar: SonarConfig,
    /// The feature set both read.
    pub features: FeatureSet,
    /// The sonar noise the DAgger model was trained under (as trained, or as its file records
    /// it; `None`: clean or not recorded).
    pub noise: Option<SonarNoise>,
}

/// The behaviour-cloning and DAgger models from `dir` written by `lfdnav dagger --out dir`
/// (`bc.json`, `model.json`, with the sonar range they record, which `sonar_range` may repeat
/// but not change; for files written before they recorded it, the range of its `dagger.json`
/// unless `sonar_range` is given), or freshly trained by [`dagger`] when `dir` is `None`.
pub fn load_or_train(
    dir: Option<&Path>,
    protocol: &CheckedDagger,
    progress: &dyn Progress,
) -> Result<ModelPair> {
    let Some(dir) = dir else {
        let (tr, _) = train_protocol(protocol, progress)?;
        return Ok(ModelPair {
            behaviour_cloning: tr.run.behaviour_cloning,
            dagger: tr.run.model,
            sonar: tr.sonar,
            features: tr.features,
            noise: Some(tr.noise),
        });
    };
    let (bc_path, dagger_path) = (dir.join("bc.json"), dir.join("model.json"));
    let (bc, da) = (load_policy_model(&bc_path)?, load_policy_model(&dagger_path)?);
    for (path, needs) in [(&bc_path, &bc.needs), (&dagger_path, &da.needs)] {
        check_taught_as_asked(path, needs, protocol)?;
    }
    let sonar = if bc.recorded && da.recorded {
        sonar_for(&[(bc_path.as_path(), bc.needs), (dagger_path.as_path(), da.needs)], protocol.sonar_range)?
    } else {
        // Files written before models recorded their range: the one of `dagger.json`.
        let mut range = protocol.sonar_range;
        if range.is_none() {
            let meta = dir.join("dagger.json");
            if let Ok(text) = lfdnav_core::io::read_input_text(&meta, lfdnav_core::io::MAX_TEXT_FILE_BYTES) {
                let v: serde_json::Value = serde_json::from_str(&text)
                    .map_err(|e| Error::BadFile(format!("{}: {e}", meta.display())))?;
                range = v.get("sonar_range").and_then(|r| r.as_f64()).map(|r| r as f32);
            }
        }
        sonar_config(range)?
    };
    Ok(ModelPair {
        behaviour_cloning: bc.model,
        dagger: da.model,
        sonar,
        features: da.needs.features,
        noise: da.needs.sonar_noise,
    })
}

/// A model file loaded for a protocol must have been trained on the protocol's feature set and,
/// when its file records one, by its teacher: a file that names others is refused, naming the
/// file and the settings that would match it.
fn check_taught_as_asked(path: &Path, needs: &ModelNeeds, protocol: &DaggerProtocol) -> Result<()> {
    if needs.features != protocol.features {
        let message = format!(
            "{}: {} was trained on the {} features; set `features` to {} to use it",
            protocol.features,
            path.display(),
            needs.features,
            needs.features
        );
        return Err(SettingError::new("features", message).mentioning(&["features"]).into());
    }
    if let Some(t) = needs.teacher.filter(|&t| t != protocol.teacher) {
        let message = format!(
            "{}: {} was taught by the {t} teacher; set `teacher` to {t} to use it",
            protocol.teacher,
            path.display()
        );
        return Err(SettingError::new("teacher", message).mentioning(&["teacher"]).into());
    }
    Ok(())
}

/// `rounds.csv`: one line per round.
pub fn rounds_csv(rounds: &[RoundRecord]) -> String {
    let mut s =
        String::from("round,beta,rows,fit_s,tr,collisions,loops,step_limits,new_rows,rollout_s,rollout_tr\n");
    for r in rounds {
        s.push_str(&format!(
            "{},{},{},{:.3},{},{},{},{},{},{:.3},{}\n",
            r.round,
            r.beta,
            r.rows,
            r.fit_s,
            r.validation.tr,
            r.validation.collisions,
            r.validation.loops,
            r.validation.step_limits,
            r.new_rows,
            r.rollout_s,
            r.rollouts.tr
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(tr: f64, collisions: usize) -> Summary {
        Summary {
            episodes: 4,
            successes: (tr / 25.0) as usize,
            collisions,
            loops: 0,
            step_limits: 0,
            tr,
            te: None,
            tp: None,
        }
    }

    #[test]
    fn rounds_csv_has_one_line_per_round() {
        let rec = |round, tr, collisions| RoundRecord {
            round,
            beta: 0.5f64.powi(round as i32),
            new_rows: 10,
            rows: 10 * (round + 1),
            rollout_s: 0.25,
            fit_s: 1.5,
            rollouts: summary(100.0, 0),
            validation: summary(tr, collisions),
        };
        let csv = rounds_csv(&[rec(0, 50.0, 2), rec(1, 75.0, 1)]);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "round,beta,rows,fit_s,tr,collisions,loops,step_limits,new_rows,rollout_s,rollout_tr"
        );
        assert_eq!(lines[1], "0,1,10,1.500,50,2,0,0,10,0.250,100");
        assert_eq!(lines[2], "1,0.5,20,1.500,75,1,0,0,10,0.250,100");
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn settings_read_from_json_with_defaults_and_refuse_unknown_keys() {
        let p: DaggerProtocol = serde_json::from_str(r#"{"model": "xgb", "seed": 3}"#).unwrap();
        assert_eq!((p.model.to_string().as_str(), p.seed, p.iterations), ("xgb", 3, DEFAULT_ITERATIONS));
        let e = serde_json::from_str::<DaggerProtocol>(r#"{"beta_schedule": "sigmoid"}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("sigmoid"), "{e}");
        let e = serde_json::from_str::<DaggerProtocol>(r#"{"features": "both"}"#).unwrap_err().to_string();
        assert!(e.contains("both"), "{e}");
        let e = serde_json::from_str::<DaggerProtocol>(r#"{"iteratons": 2}"#).unwrap_err().to_string();
        assert!(e.contains("iteratons"), "{e}");
    }

    #[test]
    fn robot_radius_reads_as_text_or_as_a_number_of_cells() {
        for (json, radius) in [(r#"{"robot_radius": 2.5}"#, "2.5"), (r#"{"robot_radius": "0.1m"}"#, "0.1m")] {
            let p: DaggerProtocol = serde_json::from_str(json).unwrap();
            assert_eq!(p.robot_radius.to_string(), radius);
            assert_eq!(p.map_options().robot_radius, p.robot_radius);
        }
        assert!(serde_json::from_str::<DaggerProtocol>(r#"{"robot_radius": [1]}"#).is_err());
    }

    #[test]
    fn a_robot_radius_is_refused_on_the_shipped_maps_and_with_fresh_maps() {
        let p =
            DaggerProtocol { robot_radius: Length::Cells(1.0), fresh_maps: 0, ..DaggerProtocol::default() };
        let e = dagger(&p.check().unwrap(), &crate::experiments::NoProgress).err().unwrap().to_string();
        assert!(e.contains("robot_radius 1: the shipped maps are the paper's"), "{e}");
        let e = check_fresh_maps_radius(&"1", false, 20, "fresh_maps").unwrap_err();
        let flag = |n: &str| format!("--{}", n.replace('_', "-"));
        assert!(
            e.render(&flag).contains("--robot-radius 1: the fresh maps")
                && e.render(&flag).contains("`--fresh-maps` to 0"),
            "{e}"
        );
        check_fresh_maps_radius(&"0", true, 20, "fresh_maps").unwrap();
        check_fresh_maps_radius(&"1", false, 0, "fresh_maps").unwrap();
    }

    #[test]
    fn check_returns_the_settings_parsed_and_the_rollouts_noise() {
        let p = DaggerProtocol {
            set: vec!["max_depth=4".into()],
            sonar_range: Some(7.0),
            rollout_sigma: 0.1,
            ..DaggerProtocol::default()
        };
        let c = p.check().unwrap();
        assert_eq!(c.hyper(), &HyperParams::parse(&p.set).unwrap());
        assert_eq!(c.sonar().max_range, 7.0);
        assert_eq!(c.rollout_noise(), SonarNoise::gaussian(0.1));
        assert_eq!((c.protocol(), c.iterations), (&p, p.iterations));
        let e =
            DaggerProtocol { set: vec!["novalue".into()], ..DaggerProtocol::default() }.check().unwrap_err();
        assert!(e.to_string().starts_with("set "), "{e}");
    }

    #[test]
    fn check_errors_name_the_setting() {
        let bad = |p: DaggerProtocol| p.check().unwrap_err();
        let e = bad(DaggerProtocol { iterations: 5_000, ..DaggerProtocol::default() });
        assert!(matches!(&e, Error::Setting(s) if s.setting == "iterations"), "{e}");
        let e = bad(DaggerProtocol { fresh_narrow: 2, fresh_maps: 0, ..DaggerProtocol::default() });
        assert_eq!(
            e.to_string(),
            "fresh_narrow 2 needs `fresh_maps` at least 1: the narrow maps are added to the fresh maps"
        );
        let e = bad(DaggerProtocol { rollout_slip: 2.0, ..DaggerProtocol::default() });
        assert!(e.to_string().starts_with("rollout_slip "), "{e}");
        let e =
            bad(DaggerProtocol { beta_schedule: BetaSchedule::Constant(2.0), ..DaggerProtocol::default() });
        assert!(e.to_string().starts_with("beta_schedule constant:2"), "{e}");
    }

    #[test]
    fn a_model_file_of_another_feature_set_or_teacher_is_refused_naming_both() {
        let needs = ModelNeeds::new(&SonarConfig::default(), FeatureSet::Full).taught_by(Teacher::Replan);
        let path = Path::new("m/model.json");
        let asked = |features, teacher| DaggerProtocol { features, teacher, ..DaggerProtocol::default() };
        check_taught_as_asked(path, &needs, &asked(FeatureSet::Full, Teacher::Replan)).unwrap();
        let e = check_taught_as_asked(path, &needs, &asked(FeatureSet::Paper, Teacher::Replan)).unwrap_err();
        let flag = |n: &str| format!("--{}", n.replace('_', "-"));
        assert_eq!(
            e.render(&flag),
            "--features paper: m/model.json was trained on the full features; set `--features` to full to use it"
        );
        let e = check_taught_as_asked(path, &needs, &asked(FeatureSet::Full, Teacher::Expert)).unwrap_err();
        assert!(
            e.to_string().starts_with("teacher expert: m/model.json was taught by the replan teacher"),
            "{e}"
        );
        // A file that records no teacher is taken with any.
        let old = ModelNeeds { teacher: None, ..needs };
        check_taught_as_asked(path, &old, &asked(FeatureSet::Full, Teacher::Expert)).unwrap();
    }
}
