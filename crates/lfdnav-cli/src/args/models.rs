//! The subcommands of one model: training it on demonstrations (`lfdnav train`), predicting
//! with it (`lfdnav predict`) and driving it on a map set (`lfdnav eval`).

use std::path::PathBuf;

use clap::Args;
use lfdnav::core::memory::FeatureSet;

use super::shared::{reproduce_default, RobotArgs, WorldArgs};

/// `lfdnav train`
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Demonstration CSV with the columns `d1..d8,gr,dg,dr,action` (other columns ignored).
    #[arg(long, default_value = "demos.csv")]
    pub data: PathBuf,
    /// Model spec: `rf`, `xgb`, `ada`, `bag`, or a vote such as `hard:rf+xgb`, `soft:rf+xgb+ada+bag`.
    #[arg(long, required_unless_present = "all", conflicts_with = "all")]
    pub model: Option<String>,
    /// Train the paper's 26 models (4 base + 11 hard + 11 soft votes) into the folder `--out`.
    #[arg(long)]
    pub all: bool,
    /// A hyper-parameter, `key=value` or `learner.key=value` (e.g. `rf.n_estimators=200`). Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output model file (`model.json`; a name ending in `.gz` is written gzip-compressed), or
    /// folder with `--all` (`models`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Evaluate on this CSV instead of a held-out split (then all of `--data` is used to train).
    #[arg(long)]
    pub test: Option<PathBuf>,
    /// Fraction of rows held out for the metrics when no `--test` is given (the same default
    /// as `reproduce`'s).
    #[arg(long, value_name = "F", default_value_t = reproduce_default().test_fraction)]
    pub test_fraction: f64,
    /// Seed of the split and of every learner.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Feature set: `paper` (the 11 of `d1..d8,gr,dg,dr`) or `memory` (those and `prev,visits`,
    /// the previous action and the current cell's earlier visits), or `tremaux`, `sensed`,
    /// `frontier`, `stall`, `full` (docs/experiments.md §5).
    #[arg(long, value_name = "SET", default_value_t = FeatureSet::default())]
    pub features: FeatureSet,
    /// The sonar range `--data` was sensed with (`lfdnav demos --sonar-range`), recorded in the
    /// model file; a reading beyond it is an error.
    #[command(flatten)]
    pub world: WorldArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `lfdnav predict`
#[derive(Debug, Args)]
pub struct PredictArgs {
    /// A model saved by lfdnav, or a real XGBoost JSON model (recognised by its content).
    #[arg(long)]
    pub model: PathBuf,
    /// CSV with the columns of the model's feature set, found by name; others ignored:
    /// `d1..d8,gr,dg,dr`, then that set's memory columns (`prev,visits` for `memory`, all 27 for
    /// `full`); a `lfdnav demos` CSV has every one.
    #[arg(long)]
    pub data: PathBuf,
    /// Also print the class probabilities `p0..p{K-1}` before `action`.
    #[arg(long)]
    pub proba: bool,
    /// Write the CSV here instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Accepted for uniformity; prediction is deterministic.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// `lfdnav eval`
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// A model file, or a folder of model files (`*.json`, as `train --all` writes).
    #[arg(long, default_value = "models")]
    pub model: PathBuf,
    /// Drive a navigator that needs no model instead of `--model`: `bug2` (Bug2 on the sonars),
    /// `replan` (A* replanning on the map the sonars have seen), `belief` (A* replanning on a
    /// log-odds belief map of the echoes, docs/belief-replanner.md) or `expert` (A* on the true map).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["model", "sample_temperature"])]
    pub policy: Option<lfdnav::core::baseline::Baseline>,
    /// Map folder (default: the shipped validation maps, built in).
    #[arg(long)]
    pub maps: Option<PathBuf>,
    /// Routes CSV (default: `routes.csv` in the map folder).
    #[arg(long)]
    pub routes: Option<PathBuf>,
    /// Write one PNG per episode (policy and expert trajectories) into this folder.
    #[arg(long)]
    pub render: Option<PathBuf>,
    /// With `--render`: also draw each episode on this fine ROS map, of which the evaluated maps
    /// are `lfdnav maps resample` coarsenings (`<name>_fine.png`).
    #[arg(long, value_name = "FINE.yaml", requires = "render")]
    pub render_on: Option<PathBuf>,
    /// Sonar options.
    #[command(flatten)]
    pub world: WorldArgs,
    /// The robot's size and unknown cells (maps given with `--maps`).
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Seed (sonar noise, when enabled, and action sampling).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Sonar noise of the episodes (help: [`lfdnav::run::settings::help::SONAR_NOISE`]).
    #[arg(long, value_name = "MODEL", default_value_t = lfdnav::core::SonarNoise::CLEAN,
        help = lfdnav::run::settings::help::SONAR_NOISE)]
    pub sonar_noise: lfdnav::core::SonarNoise,
    /// Drive models under `--sonar-noise` even when their files record another training noise
    /// (refused otherwise, naming the file and both models).
    #[arg(long)]
    pub allow_noise_mismatch: bool,
    /// How the episodes' DG is defined: `line` (the paper's line of sight on the true map) or
    /// `sonar` (from the readings, as a robot's navigator computes it; `docs/navigator.md`).
    #[arg(long, value_name = "DEF", default_value_t = lfdnav::GoalSight::default())]
    pub goal_sight: lfdnav::GoalSight,
    /// Draw each action from the model's class probabilities sharpened as `p^(1/T)` instead of
    /// taking the most probable (off by default; seeded by `--seed`). Loop detection then does
    /// not apply: a cycle ends at the step limit.
    #[arg(long, value_name = "T")]
    pub sample_temperature: Option<f32>,
    /// With `--sample-temperature`: never draw an action whose probability is below P.
    #[arg(long, value_name = "P", requires = "sample_temperature", default_value_t = 0.0)]
    pub sample_floor: f32,
    /// Print JSON (with every episode) instead of a table.
    #[arg(long)]
    pub json: bool,
}
