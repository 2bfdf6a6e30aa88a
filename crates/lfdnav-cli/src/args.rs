//! Raw command-line arguments (clap). Parsing only: `config.rs` turns these into validated
//! configurations once parsing has finished.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use lfdnav::core::dagger::BetaSchedule;
use lfdnav::core::memory::FeatureSet;
use lfdnav::core::teacher::Teacher;
use lfdnav::core::{Length, UnknownCells};
use lfdnav::protocols::dagger::DaggerProtocol;
use lfdnav::protocols::regimes::RegimesProtocol;
use lfdnav::protocols::reproduce::ReproduceProtocol;
use lfdnav::protocols::robustness::RobustnessProtocol;
use lfdnav::protocols::unseen::UnseenProtocol;
use lfdnav::spec::ModelSpec;
use lfdnav::training::ClassWeight;

/// The defaults of `dagger`'s training settings: the library's.
fn dagger_default() -> DaggerProtocol {
    DaggerProtocol::default()
}

/// The defaults of `reproduce`: the library's.
fn reproduce_default() -> ReproduceProtocol {
    ReproduceProtocol::default()
}

/// lfdnav: teach a mobile robot to navigate by learning from an A* expert's demonstrations.
///
/// Every command works on the shipped `maps/` with no further arguments, takes `--seed`, prints
/// a human table by default and JSON with `--json`.
#[derive(Debug, Parser)]
#[command(name = "lfdnav", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// Worker threads for parallel work (default: all cores). Results do not depend on it.
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,

    /// Hide progress bars (they are shown only on a terminal anyway).
    #[arg(long, short, global = true)]
    pub quiet: bool,

    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Generate or render maps.
    #[command(subcommand)]
    Maps(MapsCommand),
    /// Run the A* expert on a map: one query, or every query of a MovingAI scenario file.
    Expert(ExpertArgs),
    /// Record the expert's demonstrations (state, action) on a map set as CSV.
    Demos(DemosArgs),
    /// Train a model (or the paper's 26 with --all) on demonstration CSV.
    Train(TrainArgs),
    /// Predict actions for the rows of a CSV with a saved model.
    Predict(PredictArgs),
    /// Drive every route of a map set with one or more models; report TR/TE/TP.
    Eval(EvalArgs),
    /// Reproduce the paper in one run: demos, 26 models, 80 validation episodes each, tables, plots.
    Reproduce(ReproduceArgs),
    /// DAgger: behaviour cloning, then rounds of driving, expert labelling and retraining.
    Dagger(DaggerArgs),
    /// TR of a behaviour-cloning and a DAgger model, and of Bug2 and the replanner, under sonar
    /// noise, actuation slip and sonar dropout.
    Robustness(RobustnessArgs),
    /// TR on map families nothing was tuned on: rooms, mazes and MovingAI benchmark maps.
    Unseen(UnseenArgs),
    /// Where learning wins: TR, TP and µs/step of the planners and learned policies per map
    /// family, map size and sonar noise, in one table.
    Regimes(RegimesArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) to stdout.
    Completions(CompletionsArgs),
}

/// `lfdnav maps ...`
#[derive(Debug, Subcommand)]
pub enum MapsCommand {
    /// Regenerate the shipped map sets (validation and training) from their seeds.
    Generate {
        /// Folder to write `validation/` and `train/` into.
        #[arg(long, default_value = "maps")]
        out: PathBuf,
        /// Base seed of the generator (the shipped maps use the default).
        #[arg(long, default_value_t = lfdnav::core::SHIPPED_SEED)]
        seed: u64,
        /// Side of the maps in cells: paper-style sets at N×N, obstacle counts scaled by the area
        /// and route distances by the side (the shipped sets are 53; 16 to 4096).
        #[arg(long, value_name = "N", default_value_t = lfdnav::core::paper_maps::PAPER_SIZE)]
        size: usize,
        /// Training maps per category (easy, medium, hard); the shipped set has 200. The first
        /// N maps of a category are the same for any N.
        #[arg(long, value_name = "N", default_value_t = 200)]
        train_maps: usize,
        /// Random routes per training map; the shipped set has 20 (the first K routes of a map
        /// are the same for any K).
        #[arg(long, value_name = "K", default_value_t = 20)]
        train_routes: usize,
        /// Print JSON (the files written, maps and routes per set) instead of a line.
        #[arg(long)]
        json: bool,
    },
    /// Coarsen a ROS map (.yaml) to a robot-sized cell, conservatively, in the same map frame:
    /// a coarse cell is occupied if any fine cell under it is, else unknown if any is.
    Resample {
        /// The ROS map (.yaml).
        map: PathBuf,
        /// The coarse cell's side: metres with `m` (`0.2m`) or a whole number of fine cells (`4`).
        #[arg(long, value_name = "SIZE")]
        cell_size: String,
        /// Output YAML; its image is written beside it as `<stem>.pgm`.
        #[arg(long)]
        out: PathBuf,
        /// A routes CSV on the fine map (cells or metres); its rows for this map are written for
        /// the coarse map to `--routes-out`.
        #[arg(long, requires = "routes_out")]
        routes: Option<PathBuf>,
        /// Where to write the coarse routes (cells, `map` = the output YAML's file name).
        #[arg(long, requires = "routes")]
        routes_out: Option<PathBuf>,
        /// Print JSON instead of a line.
        #[arg(long)]
        json: bool,
    },
    /// Render a map (PNG, MovingAI .map, ROS .yaml) to PNG, with its routes if given.
    Show {
        /// The map file.
        map: PathBuf,
        /// A routes CSV (`map,sx,sy,gx,gy[,heading]`); the rows for this map are drawn.
        #[arg(long)]
        routes: Option<PathBuf>,
        /// Output PNG (default: the map's name with `.render.png`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Pixels per cell.
        #[arg(long, default_value_t = 8)]
        scale: u32,
        /// The robot's size (routes are planned for it; the inflated band is drawn) and unknown cells.
        #[command(flatten)]
        robot: RobotArgs,
        /// Accepted for uniformity; rendering is deterministic.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Print JSON (size, blocked cells, each drawn route with its optimal length) instead of a line.
        #[arg(long)]
        json: bool,
    },
}

/// `lfdnav expert`
#[derive(Debug, Args)]
pub struct ExpertArgs {
    /// The map file (PNG, MovingAI .map, ROS .yaml).
    #[arg(long)]
    pub map: PathBuf,
    /// Start cell `X,Y`.
    #[arg(long, value_name = "X,Y", conflicts_with_all = ["scen", "from_m"])]
    pub from: Option<String>,
    /// Goal cell `X,Y`.
    #[arg(long, value_name = "X,Y", conflicts_with_all = ["scen", "to_m"])]
    pub to: Option<String>,
    /// Start in metres `X,Y` in the map frame (as RViz shows it), on maps with a resolution.
    #[arg(long, value_name = "X,Y", conflicts_with = "scen", allow_hyphen_values = true)]
    pub from_m: Option<String>,
    /// Goal in metres `X,Y` in the map frame, on maps with a resolution.
    #[arg(long, value_name = "X,Y", conflicts_with = "scen", allow_hyphen_values = true)]
    pub to_m: Option<String>,
    /// The robot's size and unknown cells.
    #[command(flatten)]
    pub robot: RobotArgs,
    /// A MovingAI scenario file: run every query, compare with its optimal lengths.
    #[arg(long, value_name = "FILE.scen")]
    pub scen: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Accepted for uniformity; A* is deterministic.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// The robot and how it reads a map, shared by the commands that plan or drive on map files.
#[derive(Debug, Args, Clone)]
pub struct RobotArgs {
    /// The robot's radius: cells (`2.5`), or metres with an `m` (`0.105m`) on maps with a
    /// resolution (ROS .yaml). Its centre keeps more than R from every obstacle's centre and
    /// from the map's edge (0: the point robot).
    #[arg(long, value_name = "R", default_value_t = dagger_default().robot_radius, allow_hyphen_values = true)]
    pub robot_radius: Length,
    /// Unknown cells of ROS maps: `blocked` (as the outside of the map) or `free`.
    #[arg(long, value_name = "STATE", default_value_t = dagger_default().unknown)]
    pub unknown: UnknownCells,
}

/// World options shared by every command that observes: the sonar ring.
#[derive(Debug, Args, Clone)]
pub struct WorldArgs {
    /// Maximum sonar range R in cells (default 10, the paper's). `train` records it in the model
    /// file (give the range the demonstrations were sensed with); `eval` uses the model's range
    /// and refuses another.
    #[arg(long, value_name = "CELLS")]
    pub sonar_range: Option<f32>,
}

/// How demonstrations are collected (see `lfdnav::core::demos::DemoOptions`).
#[derive(Debug, Args, Clone)]
pub struct DemoArgs {
    /// Extra expert runs per training route from random poses near its optimal path.
    #[arg(long, value_name = "K")]
    pub restarts: Option<usize>,
}

/// `lfdnav demos`
#[derive(Debug, Args)]
pub struct DemosArgs {
    /// Map folder with a `routes.csv` (default: the shipped training maps, built in).
    #[arg(long)]
    pub maps: Option<PathBuf>,
    /// Routes CSV (default: `routes.csv` in the map folder).
    #[arg(long)]
    pub routes: Option<PathBuf>,
    /// Output CSV.
    #[arg(long, default_value = "demos.csv")]
    pub out: PathBuf,
    /// Sonar options.
    #[command(flatten)]
    pub world: WorldArgs,
    /// The robot's size and unknown cells (maps given with `--maps`).
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Demonstration options.
    #[command(flatten)]
    pub demo: DemoArgs,
    /// Who drives the routes and labels every state: `expert` (A* on the true map, the paper's)
    /// or `replan` (A* replanning on the map the sonars have shown, unknown cells free).
    #[arg(long, value_name = "NAME", default_value_t = Teacher::default())]
    pub teacher: Teacher,
    /// Seed of the restart poses (`--restarts`).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print a JSON summary instead of a table.
    #[arg(long)]
    pub json: bool,
}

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
    /// CSV with the feature columns `d1..d8,gr,dg,dr` (and `prev,visits` for a 13-feature
    /// memory model), found by name; others ignored.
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
    /// `replan` (A* replanning on the map the sonars have seen) or `expert` (A* on the true map).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["model", "sample_temperature"])]
    pub policy: Option<lfdnav::evaluation::Baseline>,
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

/// `lfdnav reproduce`
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output folder for tables, results.json and figures.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Folder holding `train/` and `validation/` map sets (default: the shipped ones, built in).
    #[arg(long)]
    pub maps: Option<PathBuf>,
    /// Seed of the split and every learner.
    #[arg(long, default_value_t = 0, conflicts_with = "seeds")]
    pub seed: u64,
    /// Run the whole pipeline once per seed: `N` (seeds 0..N-1), `A..B` (B excluded) or `A..=B`.
    /// Each seed's outputs go to `OUT/seed-S/`; `OUT/summary.json`, `summary.csv` and the tables
    /// give every model's mean with its 95 % interval over the seeds.
    #[arg(long, value_name = "N|A..B")]
    pub seeds: Option<String>,
    /// Continue a multi-seed run that was killed: the seeds its journal (`.OUT.lfdnav-journal`
    /// beside `--out`, written as each seed finishes) holds are not run again. The settings must
    /// be the killed run's.
    #[arg(long, requires = "seeds")]
    pub resume: bool,
    /// Selection maps per tier (easy, medium, hard; generated, the paper's two routes on each,
    /// seeds apart from training and validation): the "selected" model is the one with the
    /// highest TR there, then reported on the validation episodes. 0: no selection.
    #[arg(long, value_name = "K", default_value_t = reproduce_default().selection_maps)]
    pub selection_maps: usize,
    /// Extra validation maps per tier (generated like the selection maps, from seeds of their
    /// own), reported apart from the paper's 80 episodes. 0: none.
    #[arg(long, value_name = "K", default_value_t = reproduce_default().validation_maps)]
    pub validation_maps: usize,
    /// Sonar options.
    #[command(flatten)]
    pub world: WorldArgs,
    /// The robot's size and unknown cells (maps given with `--maps`; with a radius, the DAgger
    /// rows need `--dagger-fresh-maps 0` and the selection `--selection-maps 0`).
    #[command(flatten)]
    pub robot: RobotArgs,
    /// Demonstration options.
    #[command(flatten)]
    pub demo: DemoArgs,
    /// A hyper-parameter of the base learners, `key=value` or `learner.key=value` (for example
    /// `rf.max_features=1.0`); also used by the DAgger rows. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Weights of the training rows by their action: `none`, `balanced` (scikit-learn's
    /// `class_weight="balanced"`) or `balanced:P` (those weights to the power P, 0 < P ≤ 1). The
    /// held-out rows are scored unweighted.
    #[arg(long, value_name = "WEIGHTS", default_value_t = reproduce_default().class_weight)]
    pub class_weight: ClassWeight,
    /// Fraction of the demonstration rows held out for the training metrics; the models are
    /// fitted on the rest (the default, 5 % of 410,716 rows, scores on about 20,500;
    /// docs/experiments.md §2.2 has the sweep).
    #[arg(long, value_name = "F", default_value_t = reproduce_default().test_fraction)]
    pub test_fraction: f64,
    /// Beyond the paper: DAgger rounds after behaviour cloning for each of `--dagger-models`,
    /// reported beside the paper's rows; 0 skips DAgger.
    #[arg(long, value_name = "N", default_value_t = reproduce_default().dagger_rounds)]
    pub dagger_rounds: usize,
    /// The models DAgger runs on, comma-separated: specs of the paper's 26 (`rf`, `xgb`,
    /// `soft:rf+ada`, ...) or `vote`, the behaviour-cloning vote with the highest selection TR.
    /// RF is not in the default: over five seeds DAgger left it where it was (docs/experiments.md
    /// §3.3).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_values_t = reproduce_default().dagger_models)]
    pub dagger_models: Vec<String>,
    /// β schedule of those DAgger runs: `constant:P`, `linear`, `exp:P`.
    #[arg(long, value_name = "SCHEDULE", default_value_t = reproduce_default().dagger_beta)]
    pub dagger_beta: BetaSchedule,
    /// Who labels the states of those DAgger runs: `expert` or `replan` (see `lfdnav dagger
    /// --teacher`); the paper's rows are always the expert's.
    #[arg(long, value_name = "NAME", default_value_t = reproduce_default().dagger_teacher)]
    pub dagger_teacher: Teacher,
    /// Fresh maps per category (easy, medium, hard) that each DAgger round ≥ 1 drives instead of
    /// the training routes (see `lfdnav dagger --fresh-maps`); 0 = the training routes.
    #[arg(long, value_name = "K", default_value_t = reproduce_default().dagger_fresh_maps)]
    pub dagger_fresh_maps: usize,
    /// Keep the 26 fitted models: `DIR/<spec>.json`, the files `lfdnav train --all` writes (with
    /// `--seeds`, `DIR/seed-S/`). The folder is created and checked before any work.
    #[arg(long, value_name = "DIR")]
    pub save_models: Option<PathBuf>,
    /// Print results.json to stdout instead of the tables.
    #[arg(long)]
    pub json: bool,
}

/// How DAgger trains: the model, its hyper-parameters, rounds, β schedule, teacher and feature
/// set. The defaults are the best measured setting (docs/learning-vs-planning.md): RF, 2 rounds
/// of `constant:0.5` on 20 fresh maps per category with 20 routes each, the replanner as the
/// teacher, the `full` features.
#[derive(Debug, Args, Clone)]
pub struct DaggerTrainArgs {
    /// Model spec: `rf`, `xgb`, `ada`, `bag`, or a vote such as `soft:rf+xgb`.
    #[arg(long, value_name = "SPEC", default_value_t = dagger_default().model)]
    pub model: ModelSpec,
    /// DAgger rounds after behaviour cloning (round 0).
    #[arg(long, default_value_t = dagger_default().iterations)]
    pub iterations: usize,
    /// β schedule (probability that the expert's action is executed): `constant:P`, `linear`,
    /// `exp:P`. A decaying β (`exp:0.5`) lets the loops grow on fresh maps (docs/experiments.md §3.2).
    #[arg(long, value_name = "SCHEDULE", default_value_t = dagger_default().beta_schedule)]
    pub beta_schedule: BetaSchedule,
    /// A hyper-parameter, `key=value` or `learner.key=value`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Actuation slip during the training rollouts of rounds ≥ 1 (pushes the robot off the
    /// expert's paths so the expert labels recoveries); validation always runs without.
    #[arg(long, default_value_t = dagger_default().rollout_slip)]
    pub rollout_slip: f32,
    /// Sonar noise σ during the training rollouts of rounds ≥ 1 (fraction of the range).
    #[arg(long, default_value_t = dagger_default().rollout_sigma)]
    pub rollout_sigma: f32,
    /// Drive this many newly generated maps per category (easy, medium, hard) in each round ≥ 1
    /// instead of the training routes (0 = the training routes every round). Fresh maps show the
    /// learner unseen maps every round; the training routes it has memorised add few new states.
    #[arg(long, value_name = "K", default_value_t = dagger_default().fresh_maps)]
    pub fresh_maps: usize,
    /// Random routes per fresh map.
    #[arg(long, value_name = "N", default_value_t = dagger_default().fresh_routes)]
    pub fresh_routes: usize,
    /// Beyond the paper, off by default: also drive this many "narrow" maps in each round ≥ 1,
    /// besides the `--fresh-maps` ones (needs `--fresh-maps`): random one-cell-thick walls with
    /// one-cell gaps, one-cell-wide corridors with side exits, and small blocks
    /// (`lfdnav::core::narrow`), a geometry the shipped styles rarely have. 0 = none.
    #[arg(long, value_name = "N", default_value_t = dagger_default().fresh_narrow)]
    pub fresh_narrow: usize,
    /// Folder holding `train/` and `validation/` map sets (default: the shipped ones, built in).
    #[arg(long)]
    pub maps: Option<PathBuf>,
    /// Feature set the policy learns on: `paper` (the 11), `memory` (and `prev,visits`),
    /// `tremaux` (and the 8 neighbours' visit counts), `sensed`, `frontier`, `stall` or `full`
    /// (docs/experiments.md §5.3); policies with memory are not loop-detected, a cycle ends at the
    /// step limit.
    #[arg(long, value_name = "SET", default_value_t = dagger_default().features)]
    pub features: FeatureSet,
    /// Who labels the visited states: `expert` (A* on the true map, the paper's) or `replan`
    /// (A* replanning on the map the sonars have shown, a decision the robot's own history fixes).
    #[arg(long, value_name = "NAME", default_value_t = dagger_default().teacher)]
    pub teacher: Teacher,
    /// Depth of the one tree distilled from the final model (`distilled.json`): trained on the
    /// aggregated states labelled by the final model, a policy a few comparisons a step.
    #[arg(long, value_name = "D", default_value_t = dagger_default().distil_depth)]
    pub distil_depth: usize,
    /// The robot's size and unknown cells (maps given with `--maps`; with a radius, DAgger needs
    /// `--fresh-maps 0`; `unseen` uses it, in cells, on its generated and MovingAI maps too).
    #[command(flatten)]
    pub robot: RobotArgs,
}

/// `lfdnav dagger`
#[derive(Debug, Args)]
pub struct DaggerArgs {
    /// Training options.
    #[command(flatten)]
    pub train: DaggerTrainArgs,
    /// Write `model.json` (final round), `bc.json` (round 0), `rounds.csv`, `rounds.png` and `dagger.json` here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Sonar options.
    #[command(flatten)]
    pub world: WorldArgs,
    /// Seed of the learners, the mixture coins and the episodes.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the aggregated rows the final model was trained on to `--out`/`data.csv`
    /// (the `lfdnav demos` schema; rows from fresh maps have map names `fresh{round}_...`).
    #[arg(long, requires = "out")]
    pub save_data: bool,
}

/// `lfdnav robustness`
#[derive(Debug, Args)]
pub struct RobustnessArgs {
    /// Use `bc.json` and `model.json` from this `lfdnav dagger --out` folder instead of training.
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// Training options (when no `--models` is given).
    #[command(flatten)]
    pub train: DaggerTrainArgs,
    /// Sonar noise σ values (fraction of the range), comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = RobustnessProtocol::default().sigmas)]
    pub sigmas: Vec<f32>,
    /// Actuation slip probabilities, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = RobustnessProtocol::default().slips)]
    pub slips: Vec<f32>,
    /// Sonar dropout probabilities, comma-separated: each reading is lost with probability p
    /// and reads as the full range.
    #[arg(long, value_delimiter = ',', default_values_t = RobustnessProtocol::default().dropouts)]
    pub dropouts: Vec<f32>,
    /// Episode seeds per grid point (each runs all validation routes).
    #[arg(long, default_value_t = RobustnessProtocol::default().repeats)]
    pub repeats: u64,
    /// Output folder for `robustness.csv` and the plots.
    #[arg(long, default_value = "results/robustness")]
    pub out: PathBuf,
    /// Sonar options (default: the range recorded in `--models`, else the core default).
    #[command(flatten)]
    pub world: WorldArgs,
    /// Seed of training and of the noise and slip.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `lfdnav unseen`
#[derive(Debug, Args)]
pub struct UnseenArgs {
    /// Use `bc.json` and `model.json` from this `lfdnav dagger --out` folder instead of training.
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// Training options (when no `--models` is given).
    #[command(flatten)]
    pub train: DaggerTrainArgs,
    /// Generated maps per family (rooms, maze).
    #[arg(long, default_value_t = UnseenProtocol::default().maps_per_family)]
    pub maps_per_family: usize,
    /// Random routes per generated map.
    #[arg(long, default_value_t = UnseenProtocol::default().routes_per_map)]
    pub routes_per_map: usize,
    /// Folder of MovingAI `.map` files with their `.scen` files (`X.map` + `X*.scen`)
    /// (default: the benchmark maps shipped with lfdnav, built in).
    #[arg(long)]
    pub movingai: Option<PathBuf>,
    /// Scenario queries per MovingAI map (taken evenly across each file's buckets).
    #[arg(long, default_value_t = UnseenProtocol::default().queries_per_map)]
    pub queries_per_map: usize,
    /// Output folder (`unseen.csv`, `unseen.png`, a rendered failing maze episode).
    #[arg(long, default_value = "results/unseen")]
    pub out: PathBuf,
    /// Sonar options (default: the range recorded in `--models`, else the core default).
    #[command(flatten)]
    pub world: WorldArgs,
    /// Seed of training and of the generated maps and routes.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `lfdnav regimes`
#[derive(Debug, Args)]
pub struct RegimesArgs {
    /// A learned policy folder, `NAME=DIR` (what `lfdnav dagger --out DIR` wrote: its
    /// behaviour-cloning, DAgger and distilled models are rows `NAME bc`, `NAME dagger`,
    /// `NAME distilled`). Repeatable; none: the planners alone.
    #[arg(long = "models", value_name = "NAME=DIR")]
    pub models: Vec<String>,
    /// Map sides of the paper-style sets, comma-separated (16 to 4096).
    #[arg(long, value_delimiter = ',', default_values_t = RegimesProtocol::default().sizes)]
    pub sizes: Vec<usize>,
    /// Sonar noise σ values (fraction of the range), comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = RegimesProtocol::default().sigmas)]
    pub sigmas: Vec<f32>,
    /// Generated maps per family (rooms, maze, narrow) and per tier of a sized set.
    #[arg(long, default_value_t = RegimesProtocol::default().maps_per_family)]
    pub maps_per_family: usize,
    /// Random routes per generated rooms, maze or narrow map.
    #[arg(long, default_value_t = RegimesProtocol::default().routes_per_map)]
    pub routes_per_map: usize,
    /// Scenario queries per MovingAI map.
    #[arg(long, default_value_t = RegimesProtocol::default().queries_per_map)]
    pub queries_per_map: usize,
    /// Output folder (`regimes.md`, `regimes.csv`, `regimes.json`).
    #[arg(long, default_value = "results/regimes")]
    pub out: PathBuf,
    /// Seed of the generated maps, routes and the sonar noise.
    #[arg(long, default_value_t = RegimesProtocol::default().seed)]
    pub seed: u64,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// `lfdnav completions`
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell.
    pub shell: clap_complete::Shell,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn every_default_is_the_protocol_s() {
        let cli = Cli::try_parse_from(["lfdnav", "dagger"]).unwrap();
        let Command::Dagger(a) = cli.command else { panic!("not dagger") };
        let p = crate::config::dagger_protocol(&a.train, &a.world, 0).unwrap();
        assert_eq!(p, DaggerProtocol::default());
        let cli = Cli::try_parse_from(["lfdnav", "reproduce"]).unwrap();
        let Command::Reproduce(r) = cli.command else { panic!("not reproduce") };
        assert_eq!(crate::config::reproduce_protocol(&r).unwrap(), ReproduceProtocol::default());
        let cli = Cli::try_parse_from(["lfdnav", "robustness"]).unwrap();
        let Command::Robustness(r) = cli.command else { panic!("not robustness") };
        assert_eq!(crate::config::robustness_protocol(&r).unwrap(), RobustnessProtocol::default());
        let cli = Cli::try_parse_from(["lfdnav", "unseen"]).unwrap();
        let Command::Unseen(u) = cli.command else { panic!("not unseen") };
        assert_eq!(crate::config::unseen_protocol(&u).unwrap(), UnseenProtocol::default());
        let cli = Cli::try_parse_from(["lfdnav", "train", "--model", "rf"]).unwrap();
        let Command::Train(t) = cli.command else { panic!("not train") };
        assert_eq!(t.test_fraction, ReproduceProtocol::default().test_fraction);
    }

    #[test]
    fn typed_settings_are_refused_by_clap_naming_the_flag() {
        for (args, flag) in [
            (&["lfdnav", "dagger", "--beta-schedule", "sigmoid"][..], "--beta-schedule"),
            (&["lfdnav", "dagger", "--features", "both"][..], "--features"),
            (&["lfdnav", "dagger", "--model", "nn"][..], "--model"),
            (&["lfdnav", "dagger", "--robot-radius", "-1"][..], "--robot-radius"),
            (&["lfdnav", "dagger", "--unknown", "maybe"][..], "--unknown"),
            (&["lfdnav", "reproduce", "--class-weight", "heavy"][..], "--class-weight"),
            (&["lfdnav", "reproduce", "--dagger-beta", "constant:2"][..], "--dagger-beta"),
            (&["lfdnav", "dagger", "--teacher", "oracle"][..], "--teacher"),
            (&["lfdnav", "demos", "--teacher", "oracle"][..], "--teacher"),
            (&["lfdnav", "reproduce", "--dagger-teacher", "oracle"][..], "--dagger-teacher"),
            (&["lfdnav", "unseen", "--features", "everything"][..], "--features"),
            (&["lfdnav", "maps", "generate", "--size", "big"][..], "--size"),
        ] {
            let e = Cli::try_parse_from(args).unwrap_err().to_string();
            assert!(e.contains(flag), "{args:?}: {e}");
        }
    }

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn every_option_has_help() {
        fn walk(cmd: &clap::Command) {
            for arg in cmd.get_arguments() {
                let id = arg.get_id().as_str();
                if id == "help" || id == "version" {
                    continue;
                }
                assert!(arg.get_help().is_some(), "{} --{id} has no help", cmd.get_name());
            }
            for sub in cmd.get_subcommands() {
                assert!(sub.get_about().is_some(), "subcommand {} has no about", sub.get_name());
                walk(sub);
            }
        }
        walk(&Cli::command());
    }
}
