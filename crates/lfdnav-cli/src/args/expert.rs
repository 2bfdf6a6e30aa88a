//! The subcommands that run the A* expert on maps: one query or a scenario file (`lfdnav
//! expert`), and recording its demonstrations on a map set (`lfdnav demos`).

use std::path::PathBuf;

use clap::Args;
use lfdnav::core::teacher::Teacher;

use super::shared::{DemoArgs, RobotArgs, WorldArgs};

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
    /// Sonar noise the demonstrations are drawn with (help:
    /// [`lfdnav::run::settings::help::SONAR_NOISE`]).
    #[arg(long, value_name = "MODEL", default_value_t = lfdnav::core::SonarNoise::CLEAN,
        help = lfdnav::run::settings::help::SONAR_NOISE)]
    pub sonar_noise: lfdnav::core::SonarNoise,
    /// How the rows' DG is defined: `line` (the paper's line of sight on the true map) or
    /// `sonar` (from the readings, as a robot's navigator computes it; `docs/navigator.md`).
    #[arg(long, value_name = "DEF", default_value_t = lfdnav::GoalSight::default())]
    pub goal_sight: lfdnav::GoalSight,
    /// Seed of the restart poses (`--restarts`) and of the sonar noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print a JSON summary instead of a table.
    #[arg(long)]
    pub json: bool,
}
