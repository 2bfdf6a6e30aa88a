//! # lfdnav-core: the world a learning-from-demonstration robot navigates
//!
//! Data flows one way: **map → world (grid + sonar geometry) → expert / policy → episodes →
//! demonstrations**. This crate owns that stretch and knows nothing of machine learning or of the
//! command line.
//!
//! Conventions (from the paper summary, `docs/paper.md` in the repository): a map is W×H cells; `(x, y)` = (column, row),
//! 0-based, origin top-left; everything outside the map is an obstacle.
//!
//! Maps come from files ([`io`]: PNG, MovingAI `.map`, ROS `map_server` YAML; [`load_map`] picks by extension) or
//! from the seeded [`generate`](mod@generate) module; routes files ([`routes_file`]) list start → goal queries ([`Route`]);
//! a [`MapSet`] is maps plus validated routes, loaded from a folder such as the repository's
//! `maps/` ([`paper_maps`] generates those). [`render`] draws a map with trajectories.
//!
//! A robot with a size: [`clearance`] (exact distance transform, configuration space),
//! [`World::with_robot`], and [`robotmap`] (a map file prepared for a radius, with the start/goal
//! checks); metres: [`MapFrame`] and [`Length`]; [`resample`] coarsens a fine map to the
//! robot's scale.
//!
//! [`baseline`]: sensor-only navigators to compare a learned policy with — Bug2 and A\* replanning
//! on the sensed map.

pub mod baseline;
pub mod clearance;
pub mod components;
pub mod dagger;
pub mod demos;
pub mod episode;
pub mod error;
pub mod frame;
pub mod generate;
pub mod grid;
pub mod io;
pub mod mapset;
pub mod memory;
pub mod narrow;
pub mod observe;
pub mod paper_maps;
pub mod planning;
pub mod policy;
pub mod render;
pub mod resample;
pub mod robot;
pub mod robotmap;
pub mod route;
pub mod routes_file;
pub mod sonar;
pub mod sonar_noise;
pub mod teacher;
pub mod world;

pub use baseline::{Bug2Policy, ReplanPolicy, SensedMap};
pub use components::Components;
pub use dagger::{run_dagger, Aggregate, BetaSchedule, DaggerConfig, DaggerRun, RoundRecord};
pub use demos::{expert_demonstrations, read_demos_csv, write_demos_csv, DemoRow, DemoSource, DEMO_HEADER};
pub use episode::{
    evaluate, run_episode, Driver, Episode, EpisodeConfig, EpisodeJob, EpisodeResult, ExpertPolicy, Outcome,
    Policy, StepContext, StepLimit, StepReport, Summary,
};
pub use error::{Error, Result};
pub use frame::{Length, MapFrame};
pub use generate::{generate, Category, GeneratorConfig};
pub use grid::{Cell, OccupancyGrid};
pub use io::ros::{CellState, RosCells, RosMap, RosMapInfo, RosMode, UnknownCells};
pub use io::{load_map, write_map};
pub use mapset::{MapRoute, MapSet, NamedMap};
pub use memory::{FeatureSet, MemoryNeeds, MemoryState, MemoryTracker};
pub use narrow::{generate_narrow, narrow_cells, NarrowConfig};
pub use observe::{sensed_observation, GoalSight, GoalView, Observation, FEATURE_NAMES};
pub use paper_maps::{write_shipped_maps, SHIPPED_SEED};
pub use planning::{astar, AStar, CostToGo, Path, StepGraph};
pub use policy::FeaturePolicy;
pub use render::{render_rgb, write_render_png, RenderOptions, RgbImage, Trajectory};
pub use robot::{bearing, default_start_heading, step, Action, Heading, Pose, StepOutcome};
pub use route::Route;
pub use routes_file::{read_routes, write_routes, RouteRecord};
pub use sonar::{CastMethod, RangeTable, SonarConfig};
pub use sonar_noise::SonarNoise;
pub use teacher::Teacher;
pub use world::{GoalInfo, World};
