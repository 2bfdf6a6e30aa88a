//! The experiment protocols' subcommands: `lfdnav reproduce`, `dagger`, `robustness`, `unseen`
//! and `regimes`. Each flattens its protocol's settings struct (`lfdnav::experiments::*`, which
//! derives `clap::Args` with the facade's `clap` feature: the flag, its help and its default are
//! defined there once) and adds the command's own outputs (`--out`, `--json`) and the flags every
//! command shares (`--sonar-range`, `--seed`).

use std::path::PathBuf;

use clap::Args;
use lfdnav::experiments::dagger::DaggerProtocol;
use lfdnav::experiments::regimes::RegimesProtocol;
use lfdnav::experiments::reproduce::ReproduceProtocol;
use lfdnav::experiments::robustness::RobustnessProtocol;
use lfdnav::experiments::unseen::UnseenProtocol;

use super::shared::WorldArgs;

/// `lfdnav reproduce`. Every flag has its place in the help (`display_order`): the protocol's
/// between `--out` first and the outputs last.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output folder for tables, results.json and figures.
    #[arg(long, default_value = "results", display_order = 0)]
    pub out: PathBuf,
    /// The protocol's settings.
    #[command(flatten)]
    pub protocol: ReproduceProtocol,
    /// Run the whole pipeline once per seed: `N` (seeds 0..N-1), `A..B` (B excluded) or `A..=B`.
    /// Each seed's outputs go to `OUT/seed-S/`; `OUT/summary.json`, `summary.csv` and the tables
    /// give every model's mean with its 95 % interval over the seeds.
    #[arg(long, value_name = "N|A..B", conflicts_with = "seed", display_order = 3)]
    pub seeds: Option<String>,
    /// Continue a multi-seed run that was killed: the seeds its journal (`.OUT.lfdnav-journal`
    /// beside `--out`, written as each seed finishes) holds are not run again. The settings must
    /// be the killed run's.
    #[arg(long, requires = "seeds", display_order = 4)]
    pub resume: bool,
    /// Keep the 26 fitted models: `DIR/<spec>.json`, the files `lfdnav train --all` writes (with
    /// `--seeds`, `DIR/seed-S/`). The folder is created and checked before any work.
    #[arg(long, value_name = "DIR", display_order = 19)]
    pub save_models: Option<PathBuf>,
    /// Print results.json to stdout instead of the tables.
    #[arg(long, display_order = 20)]
    pub json: bool,
}

/// `lfdnav dagger`
#[derive(Debug, Args)]
pub struct DaggerArgs {
    /// The training settings (but the sonar range and the seed, below).
    #[command(flatten)]
    pub train: DaggerProtocol,
    /// Write `model.json` (final round), `bc.json` (round 0), `rounds.csv`, `rounds.png` and `dagger.json` here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Sonar options.
    #[command(flatten)]
    pub world: WorldArgs,
    /// Seed of the learners, the mixture coins and the episodes.
    #[arg(long, default_value_t = DaggerProtocol::default().seed)]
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
    /// The sweep and its training settings (but the sonar range and the seed, below).
    #[command(flatten)]
    pub protocol: RobustnessProtocol,
    /// Output folder for `robustness.csv` and the plots.
    #[arg(long, default_value = "results/robustness")]
    pub out: PathBuf,
    /// Sonar options (default: the range recorded in `--models`, else the core default).
    #[command(flatten)]
    pub world: WorldArgs,
    /// Seed of training and of the noise and slip.
    #[arg(long, default_value_t = DaggerProtocol::default().seed, conflicts_with = "seeds")]
    pub seed: u64,
    /// Run the sweep once per seed: `N` (seeds 0..N-1), `A..B` (B excluded) or `A..=B`. A
    /// `--models` folder holding `seed-S/` folders gives seed S its models. Each seed's CSV and
    /// plots go to `OUT/seed-S/`; `OUT/summary.md` and `summary.json` give every point's TR as a
    /// mean with its 95 % interval over the seeds.
    #[arg(long, value_name = "N|A..B")]
    pub seeds: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `lfdnav unseen`
#[derive(Debug, Args)]
pub struct UnseenArgs {
    /// The families and the training settings (but the sonar range and the seed, below).
    #[command(flatten)]
    pub protocol: UnseenProtocol,
    /// Output folder (`unseen.csv`, `unseen.png`, a rendered failing maze episode).
    #[arg(long, default_value = "results/unseen")]
    pub out: PathBuf,
    /// Sonar options (default: the range recorded in `--models`, else the core default).
    #[command(flatten)]
    pub world: WorldArgs,
    /// Seed of training and of the generated maps and routes.
    #[arg(long, default_value_t = DaggerProtocol::default().seed)]
    pub seed: u64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `lfdnav regimes`
#[derive(Debug, Args)]
pub struct RegimesArgs {
    /// The table's settings (but the seed, below).
    #[command(flatten)]
    pub protocol: RegimesProtocol,
    /// Output folder (`regimes.md`, `regimes.csv`, `regimes.json`).
    #[arg(long, default_value = "results/regimes")]
    pub out: PathBuf,
    /// Seed of the generated maps, routes and the sonar noise.
    #[arg(long, default_value_t = RegimesProtocol::default().seed, conflicts_with = "seeds")]
    pub seed: u64,
    /// Run the table once per seed: `N` (seeds 0..N-1), `A..B` (B excluded) or `A..=B`. A
    /// `--models` folder holding `seed-S/` folders gives seed S its policies. Each seed's tables
    /// go to `OUT/seed-S/`; `OUT/summary.md` and `summary.json` give every cell's TR as a mean
    /// with its 95 % interval over the seeds.
    #[arg(long, value_name = "N|A..B")]
    pub seeds: Option<String>,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}
