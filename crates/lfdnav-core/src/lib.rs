//! # lfdnav-core: the world a learning-from-demonstration robot navigates
//!
//! Data flows one way: **map → world (grid + sonar geometry) → expert / policy → episodes →
//! demonstrations**. This crate owns that stretch and knows nothing of machine learning or of the
//! command line.
//!
//! Conventions (from the project's `PAPER.md`): a map is W×H cells; `(x, y)` = (column, row),
//! 0-based, origin top-left; everything outside the map is an obstacle.

pub mod demos;
pub mod episode;
pub mod error;
pub mod expert;
pub mod grid;
pub mod io;
pub mod observe;
pub mod robot;
pub mod route;
pub mod sonar;
pub mod world;

pub use demos::{expert_demonstrations, read_demos_csv, write_demos_csv, DemoRow, DemoSource, DEMO_HEADER};
pub use episode::{
    evaluate, run_episode, EpisodeConfig, EpisodeJob, EpisodeResult, ExpertPolicy, Outcome, Policy,
    StepContext, StepLimit, Summary,
};
pub use error::{Error, Result};
pub use expert::{astar, AStar, CostToGo, Path, StepGraph};
pub use grid::{Cell, OccupancyGrid};
pub use observe::{GoalView, Observation, FEATURE_NAMES};
pub use robot::{bearing, default_start_heading, step, Action, Heading, Pose, StepOutcome};
pub use route::Route;
pub use sonar::{CastMethod, RangeTable, SonarConfig};
pub use world::{GoalInfo, World};
