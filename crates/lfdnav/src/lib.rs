//! # lfdnav: teach a mobile robot to navigate by learning from demonstration
//!
//! The crate a Rust user adds. It re-exports the world ([`core`], `lfdnav-core`: maps, the
//! 8-sonar robot, the A\* expert, episodes, demonstrations, DAgger's rollouts) and the learners
//! ([`ml`], `lfdnav-ml`: random forest, gradient boosting, AdaBoost, bagging, voting, XGBoost
//! models), and owns the seam between them, once each. Its modules are in three parts, by who
//! reads them.
//!
//! **The library a robotics or ML program uses** (the top level):
//!
//! - [`policy`]: a fitted model drives the robot (on the rows of its [`FeatureSet`]);
//! - [`navigator`]: a trained policy drives a robot of your own, from its readings, pose and
//!   goal, in cells or metres ([`Navigator`]);
//! - [`model_file`]: any model file loaded by its content (ours, a vote, a real XGBoost JSON);
//! - [`model_needs`]: what a model needs (its sonar range, its feature set), recorded in its file;
//! - [`dataset`] and [`table`]: demonstrations and feature CSVs as an ml [`ml::Dataset`];
//! - [`loaded`]: a map set with its worlds built, its demonstration sources and episode jobs,
//!   including the [`shipped`] sets compiled into the crate;
//! - [`spec`], [`fit`], [`training`] and [`distil`]: the paper's learners by spec, each base
//!   fitted once and the 22 votes composed from them, class weights, held-out metrics; a small
//!   tree distilled from a big policy;
//! - [`evaluation`], [`report`] and [`tiers`]: episodes over a set, TR/TE/TP, per tier, the
//!   `results.json` schema;
//! - [`families`]: the map families (validation, train, rooms, maze, narrow, MovingAI, paper-style
//!   maps at other sizes), one definition each, behind the experiments and the Python ids;
//! - [`sim`]: episodes driven from outside — `N` environments stepped together with Gymnasium's
//!   autoreset modes, the step reward, lock-step driving by a batch policy, recorded rollouts.
//!
//! **The paper's experiments and their reports** ([`experiments`]): the paper reproduction,
//! DAgger, the robustness sweep, the unseen map families and the regimes table, as functions over
//! plain config structs returning serde-serialisable results, one seed or several; the files a
//! run writes, `results.md`, the paper's training figures and the intervals over seeds.
//!
//! **The machinery of a run** ([`run`]): typed settings, the documented limits on counts, the
//! journal that keeps a long run's finished seeds.
//!
//! Nothing here prints or parses command-line flags: the `lfdnav` command and the Python wheel
//! are thin layers over these functions.
//!
//! ## The types a navigator program names
//!
//! Re-exported by name, so `lfdnav::Pose` is the one spelling a program needs and these docs
//! describe each (the items of [`core`] and [`ml`] a program names are documented here too):
//!
//! - from `lfdnav-core`'s robot ([`core::robot`]): [`Pose`] (a [`Cell`] and a [`Heading`], one of
//!   8), [`Action`] (the 8 moves, class `k` = action `k`);
//! - from its grid and metres ([`lfdnav_core::grid`], [`lfdnav_core::frame`]): [`Cell`], [`OccupancyGrid`],
//!   [`MapFrame`] (cells ↔ metres and radians, the frame of a ROS map) and [`Length`];
//! - from its sensing ([`lfdnav_core::observe`], [`lfdnav_core::sonar`]): [`Observation`] (the paper's 11
//!   numbers: `d1..d8`, GR, DG, DR), [`GoalSight`] (how DG is defined), [`SonarConfig`];
//! - from its memory ([`core::memory`]): [`FeatureSet`] (the 7 sets a model reads — `paper` (11
//!   columns), `memory` (13), `tremaux` (21), `sensed` (19), `frontier` (19), `stall` (12),
//!   `full` (38)) and [`MemoryState`] (the memory columns of one tick);
//! - from its simulator ([`lfdnav_core::world`], [`core::mapset`], [`lfdnav_core::route`], [`core::episode`]):
//!   [`World`], [`MapSet`], [`Route`], [`EpisodeConfig`], [`EpisodeResult`], [`Outcome`],
//!   [`Summary`] — to test a policy on the project's maps before the robot;
//! - from `lfdnav-ml` ([`ml`]): [`Classifier`] (any fitted model), [`Dataset`], [`Model`] (a
//!   model file's learner);
//! - from this crate: [`Navigator`], [`MetricPose`], [`Command`], [`NavigatorError`] ([`navigator`]),
//!   [`Error`] and [`Result`] ([`error`]).
//!
//! [`prelude`] brings the most used of them, and the loaders and learners, in one `use`.
//!
//! ```no_run
//! use lfdnav::prelude::*;
//!
//! fn main() -> Result<(), lfdnav::Error> {
//!     let sonar = SonarConfig::default();
//!     let train = LoadedSet::shipped(ShippedSet::Train, sonar)?;
//!     let validation = LoadedSet::shipped(ShippedSet::Validation, sonar)?;
//!     let data = train.demonstrations(&DemoOptions::default())?.dataset(FeatureSet::Paper)?;
//!     let forest = fit_base(LearnerKind::RandomForest, &data, &HyperParams::default(), 0)?;
//!     let summary = validation.drive(&forest, &EpisodeConfig::default())?.summary();
//!     println!("random forest: TR {:.2} % on {} episodes", summary.tr, summary.episodes);
//!     assert!(summary.tr >= 85.0, "the forest scored {:.2} %", summary.tr);
//!     Ok(())
//! }
//! ```

/// The world's items a program of the facade names (`lfdnav-core`), re-exported by name: what
/// the command, the Python wheel, the ROS 2 node and the examples use beside the facade's own
/// modules. The rest of `lfdnav-core` is the facade's to use, not its users'.
pub mod core {
    #[doc(inline)]
    pub use lfdnav_core::{
        astar, baseline, dagger, demos, episode, generate, io, mapset, memory, narrow, paper_maps, planning,
        policy, render, resample, robot, robotmap, routes_file, teacher,
    };
    #[doc(inline)]
    pub use lfdnav_core::{
        load_map, write_map, Action, Cell, Error, Length, MapSet, OccupancyGrid, Outcome, Pose, Route,
        SonarConfig, SonarNoise, UnknownCells, World, FEATURE_NAMES, SHIPPED_SEED,
    };
}

/// The learners' items a program of the facade names (`lfdnav-ml`), re-exported by name: the
/// fitted-model interface, data sets, the learners, model files and the XGBoost loader.
pub mod ml {
    #[doc(inline)]
    pub use lfdnav_ml::{ensemble, learner, persist, synth, tree};
    #[doc(inline)]
    pub use lfdnav_ml::{Classifier, Dataset, FeaturesView, Fit, MlError, XgboostClassifier};
}

// The library a program uses.
pub mod dataset;
pub mod distil;
pub mod error;
pub mod evaluation;
pub mod families;
pub mod fit;
pub mod loaded;
pub mod model_file;
pub mod model_needs;
pub mod navigator;
pub mod policy;
pub mod report;
pub mod shipped;
pub mod sim;
pub mod spec;
pub mod table;
pub mod tiers;
pub mod training;

// The paper's experiments and their reports.
pub mod experiments;

// The machinery of a run.
pub mod run;

pub use error::{Error, Result};

/// The README's Rust programs, compiled as doc tests: each compiles as written in a crate that
/// depends on `lfdnav` alone.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeRustPrograms;
pub use navigator::{Command, MetricPose, Navigator, NavigatorError};

/// The core types a navigator program names, re-exported so that `lfdnav::Pose` is the one
/// spelling and `cargo doc -p lfdnav` documents them (where each comes from: the crate docs).
pub use lfdnav_core::{
    Action, Cell, EpisodeConfig, EpisodeResult, FeatureSet, GoalSight, Heading, Length, MapFrame, MapSet,
    MemoryState, Observation, OccupancyGrid, Outcome, Pose, Route, SonarConfig, SonarNoise, Summary, World,
};
/// The learner types a navigator program names (see the crate docs).
pub use lfdnav_ml::{persist::Model, Classifier, Dataset};

/// The number of actions, and so of classes a navigation policy predicts.
pub const N_ACTIONS: usize = core::Action::COUNT;

/// The names a navigation program uses most, in one `use`.
pub mod prelude {
    pub use crate::dataset::RowsDataset;
    pub use crate::evaluation::Episodes;
    pub use crate::fit::fit_base;
    pub use crate::loaded::LoadedSet;
    pub use crate::model_file::load_model;
    pub use crate::navigator::{MetricPose, Navigator, NavigatorError};
    pub use crate::policy::{classifier_policy, ClassifierPolicy};
    pub use crate::shipped::ShippedSet;
    pub use crate::spec::{HyperParams, ModelSpec};
    pub use crate::{Error, Result};
    pub use lfdnav_core::demos::DemoOptions;
    pub use lfdnav_core::episode::{EpisodeConfig, EpisodeResult, Outcome, Summary};
    pub use lfdnav_core::memory::FeatureSet;
    pub use lfdnav_core::{Action, Cell, Heading, MapFrame, MapSet, Observation, OccupancyGrid, Pose, Route};
    pub use lfdnav_core::{SonarConfig, SonarNoise, World};
    pub use lfdnav_ml::learner::LearnerKind;
    pub use lfdnav_ml::persist::Model;
    pub use lfdnav_ml::{Classifier, Dataset};
}
