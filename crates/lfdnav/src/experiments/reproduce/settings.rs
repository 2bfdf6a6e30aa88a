//! The settings of `lfdnav reproduce` ([`ReproduceProtocol`], with their defaults) and their
//! check before any work, `dagger_models` parsed included.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::error::{bad_setting, Error, Result, SettingError};
use crate::experiments::dagger::check_fresh_maps_radius;
use crate::run::settings::sonar_config;
use crate::spec::{HyperParams, ModelSpec};
use crate::training::ClassWeight;
use lfdnav_core::dagger::{BetaSchedule, DEFAULT_BETA, DEFAULT_FRESH_MAPS, DEFAULT_ITERATIONS};
use lfdnav_core::demos::DemoOptions;
use lfdnav_core::teacher::Teacher;
use lfdnav_core::{Length, SonarConfig, UnknownCells};

/// The fraction of the demonstration rows `train` and `reproduce` hold out for their metrics by
/// default, because fitting on 95 % of the rows raised the random forest's TR over the seeds
/// measured and still leaves enough held-out rows to pin the accuracy (measured:
/// `docs/experiments.md`, "Behaviour-cloning options on the shipped set").
pub const DEFAULT_TEST_FRACTION: f64 = 0.05;

/// `lfdnav reproduce`'s configuration (field names and defaults those of its flags). With the
/// `clap` feature it derives `clap::Args`: each field's flag, help and place in the help (its
/// `display_order`, between the command's own output flags) are here, the defaults are
/// [`Default`]'s; `seeds` is text on the command line (`N`, `A..B`), parsed by the front end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
#[serde(default, deny_unknown_fields)]
pub struct ReproduceProtocol {
    /// Folder holding `train/` and `validation/` (`None`: the shipped sets).
    #[cfg_attr(feature = "clap", arg(long, display_order = 1, help = crate::run::settings::help::PROTOCOL_MAPS))]
    pub maps: Option<PathBuf>,
    /// Seed of the split, every learner and the episodes.
    #[cfg_attr(feature = "clap", arg(long, display_order = 2, default_value_t = ReproduceProtocol::default().seed, help = "Seed of the split and every learner"))]
    pub seed: u64,
    /// Maximum sonar range in cells (`None`: the default, 10).
    #[cfg_attr(feature = "clap", arg(long, display_order = 7, value_name = "CELLS", help = crate::run::settings::help::SONAR_RANGE))]
    pub sonar_range: Option<f32>,
    /// The robot's radius on the `maps` folder's maps: cells (`2.5`), or metres on maps with a
    /// resolution (`0.105m`); `0` is the point robot.
    #[serde(with = "crate::run::settings::length")]
    #[cfg_attr(feature = "clap", arg(long, display_order = 8, value_name = "R", default_value_t = ReproduceProtocol::default().robot_radius,
        allow_hyphen_values = true, help = crate::run::settings::help::ROBOT_RADIUS))]
    pub robot_radius: Length,
    /// Unknown cells of ROS maps in `maps`: `blocked` or `free`.
    #[serde(with = "crate::run::settings::text")]
    #[cfg_attr(feature = "clap", arg(long, display_order = 9, value_name = "STATE", default_value_t = ReproduceProtocol::default().unknown,
        help = crate::run::settings::help::UNKNOWN))]
    pub unknown: UnknownCells,
    /// Extra expert runs per training route from random poses near its path.
    #[cfg_attr(feature = "clap", arg(long, display_order = 10, value_name = "K", default_value_t = ReproduceProtocol::default().restarts, hide_default_value = true,
        help = crate::run::settings::help::RESTARTS))]
    pub restarts: usize,
    /// Hyper-parameters of the base learners (`key=value`, `learner.key=value`), also used by
    /// the DAgger rows.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "set",
            display_order = 11,
            value_name = "KEY=VALUE",
            help = "A hyper-parameter of the base learners, `key=value` or `learner.key=value` (for example `rf.max_features=1.0`); also used by the DAgger rows. Repeatable"
        )
    )]
    pub set: Vec<String>,
    /// Weights of the training rows by their action: `none`, `balanced`, `balanced:P`.
    #[serde(with = "crate::run::settings::text")]
    #[cfg_attr(feature = "clap", arg(long, display_order = 12, value_name = "WEIGHTS", default_value_t = ReproduceProtocol::default().class_weight,
        help = "Weights of the training rows by their action: `none`, `balanced` (scikit-learn's `class_weight=\"balanced\"`) or `balanced:P` (those weights to the power P, 0 < P ≤ 1). The held-out rows are scored unweighted"))]
    pub class_weight: ClassWeight,
    /// Fraction of the demonstration rows held out for the training metrics.
    #[cfg_attr(feature = "clap", arg(long, display_order = 13, value_name = "F", default_value_t = ReproduceProtocol::default().test_fraction,
        help = "Fraction of the demonstration rows held out for the training metrics; the models are fitted on the rest (the default, 5 % of 410,716 rows, scores on about 20,500; docs/experiments.md §2.2 has the sweep)"))]
    pub test_fraction: f64,
    /// DAgger rounds after behaviour cloning for each of `dagger_models` (0: no DAgger rows).
    #[cfg_attr(feature = "clap", arg(long, display_order = 14, value_name = "N", default_value_t = ReproduceProtocol::default().dagger_rounds,
        help = "Beyond the paper: DAgger rounds after behaviour cloning for each of `--dagger-models`, reported beside the paper's rows; 0 skips DAgger"))]
    pub dagger_rounds: usize,
    /// The models DAgger runs on: specs of the paper's 26 (`xgb`, `soft:rf+ada`, ...) or
    /// [`BEST_VOTE`], the behaviour-cloning vote with the highest selection TR.
    #[cfg_attr(feature = "clap", arg(long, display_order = 15, value_name = "LIST", value_delimiter = ',', default_values_t = ReproduceProtocol::default().dagger_models,
        help = "The models DAgger runs on, comma-separated: specs of the paper's 26 (`rf`, `xgb`, `soft:rf+ada`, ...) or `vote`, the behaviour-cloning vote with the highest selection TR. RF is not in the default: over five seeds DAgger left it where it was (docs/experiments.md §3.3)"))]
    pub dagger_models: Vec<String>,
    /// β schedule of those DAgger runs.
    #[serde(with = "crate::run::settings::text")]
    #[cfg_attr(feature = "clap", arg(long, display_order = 16, value_name = "SCHEDULE", default_value_t = ReproduceProtocol::default().dagger_beta,
        help = "β schedule of those DAgger runs: `constant:P`, `linear`, `exp:P`"))]
    pub dagger_beta: BetaSchedule,
    /// Who labels the states of those DAgger runs.
    #[cfg_attr(feature = "clap", arg(long, display_order = 17, value_name = "NAME", default_value_t = ReproduceProtocol::default().dagger_teacher,
        help = "Who labels the states of those DAgger runs: `expert` or `replan` (see `lfdnav dagger --teacher`); the paper's rows are always the expert's"))]
    pub dagger_teacher: Teacher,
    /// Fresh maps per category each DAgger round ≥ 1 drives (0: the training routes).
    #[cfg_attr(feature = "clap", arg(long, display_order = 18, value_name = "K", default_value_t = ReproduceProtocol::default().dagger_fresh_maps,
        help = "Fresh maps per category (easy, medium, hard) that each DAgger round ≥ 1 drives instead of the training routes (see `lfdnav dagger --fresh-maps`); 0 = the training routes"))]
    pub dagger_fresh_maps: usize,
    /// Seeds of a multi-seed run ([`protocols::seeds`](crate::experiments::seeds)); empty: the one run of `seed`.
    #[cfg_attr(feature = "clap", arg(skip))]
    pub seeds: Vec<u64>,
    /// Selection maps per tier (easy, medium, hard; the paper's two routes on each) that choose
    /// [`Results::selected`](crate::report::Results::selected); 0: no selection.
    #[cfg_attr(feature = "clap", arg(long, display_order = 5, value_name = "K", default_value_t = ReproduceProtocol::default().selection_maps,
        help = "Selection maps per tier (easy, medium, hard; generated, the paper's two routes on each, seeds apart from training and validation): the \"selected\" model is the one with the highest TR there, then reported on the validation episodes. 0: no selection"))]
    pub selection_maps: usize,
    /// Extra validation maps per tier, reported apart from the paper's 80 episodes; 0: none.
    #[cfg_attr(feature = "clap", arg(long, display_order = 6, value_name = "K", default_value_t = ReproduceProtocol::default().validation_maps,
        help = "Extra validation maps per tier (generated like the selection maps, from seeds of their own), reported apart from the paper's 80 episodes. 0: none"))]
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

/// The share of the rows the models are fitted on, given the held-out fraction (strictly
/// between 0 and 1).
pub fn train_fraction(test_fraction: f64) -> Result<f64> {
    if !(test_fraction > 0.0 && test_fraction < 1.0) {
        bad_setting!("test_fraction", "{test_fraction}: must be strictly between 0 and 1");
    }
    Ok(1.0 - test_fraction)
}

/// [`ReproduceProtocol`]'s settings checked, each text setting parsed once where it enters (as
/// linfa's `ParamGuard::check` gives the type a fit accepts): the hyper-parameters of `set`, the
/// DAgger rows' models of `dagger_models`, the sonar model of `sonar_range` and the share of rows
/// fitted on. The run functions ([`reproduce`](super::reproduce),
/// [`reproduce_on`](super::reproduce_on), [`ReproduceSets::load`](super::ReproduceSets::load),
/// the multi-seed runs) take only this; it dereferences to the settings it was made from.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedReproduce {
    protocol: ReproduceProtocol,
    hyper: HyperParams,
    dagger_models: Vec<Option<ModelSpec>>,
    sonar: SonarConfig,
    train_fraction: f64,
}

impl CheckedReproduce {
    /// The settings checked.
    pub fn protocol(&self) -> &ReproduceProtocol {
        &self.protocol
    }

    /// The hyper-parameters of `set`, parsed.
    pub fn hyper(&self) -> &HyperParams {
        &self.hyper
    }

    /// `dagger_models` parsed: `None` for [`BEST_VOTE`], else a spec of the paper's 26 models, in
    /// the order given.
    pub fn dagger_models(&self) -> &[Option<ModelSpec>] {
        &self.dagger_models
    }

    /// The sonar model of `sonar_range`.
    pub fn sonar(&self) -> SonarConfig {
        self.sonar
    }

    /// The share of the demonstration rows the models are fitted on (`1 - test_fraction`).
    pub fn train_fraction(&self) -> f64 {
        self.train_fraction
    }
}

impl std::ops::Deref for CheckedReproduce {
    type Target = ReproduceProtocol;

    fn deref(&self) -> &ReproduceProtocol {
        &self.protocol
    }
}

impl ReproduceProtocol {
    /// [`check`]: the settings checked, each text setting parsed.
    pub fn check(&self) -> Result<CheckedReproduce> {
        check(self)
    }
}

/// Checks the settings that need no maps, so that a bad one fails before any work (the DAgger
/// rows come last), and returns them checked ([`CheckedReproduce`]).
pub fn check(p: &ReproduceProtocol) -> Result<CheckedReproduce> {
    use crate::run::limits::{check_count, MAX_GENERATED_MAPS, MAX_ROUNDS};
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
    check_count("restarts", p.restarts, lfdnav_core::demos::MAX_RESTARTS)?;
    p.dagger_beta.check().map_err(|e| Error::setting("dagger_beta", format!("{}: {e}", p.dagger_beta)))?;
    let hyper = HyperParams::parse(&p.set)?;
    let train_fraction = train_fraction(p.test_fraction)?;
    let sonar = sonar_config(p.sonar_range)?;
    if p.dagger_rounds > 0 {
        let r = p.robot_radius;
        check_fresh_maps_radius(&r, r.is_zero(), p.dagger_fresh_maps, "dagger_fresh_maps")?;
    }
    Ok(CheckedReproduce { protocol: p.clone(), hyper, dagger_models, sonar, train_fraction })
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
    fn check_returns_every_text_setting_parsed() {
        let p = ReproduceProtocol {
            set: vec!["rf.n_estimators=5".into()],
            dagger_models: vec!["vote".into(), "hard:rf+xgb".into()],
            sonar_range: Some(6.0),
            test_fraction: 0.25,
            ..ReproduceProtocol::default()
        };
        let c = p.check().unwrap();
        assert_eq!(c.hyper(), &HyperParams::parse(&p.set).unwrap());
        assert_eq!(c.dagger_models(), [None, Some(ModelSpec::parse("hard:rf+xgb").unwrap())]);
        assert_eq!(c.sonar().max_range, 6.0);
        assert_eq!(c.train_fraction(), 0.75);
        assert_eq!(c.protocol(), &p);
        let e = ReproduceProtocol { sonar_range: Some(-1.0), ..p }.check().unwrap_err();
        assert!(e.to_string().starts_with("sonar_range "), "{e}");
    }

    #[test]
    fn defaults_are_the_95_5_split_and_unit_weights() {
        let p = ReproduceProtocol::default();
        assert_eq!(p.test_fraction, 0.05);
        assert_eq!(p.class_weight, ClassWeight::None);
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
}
