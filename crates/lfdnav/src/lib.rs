//! # lfdnav: teach a mobile robot to navigate by learning from demonstration
//!
//! The crate a Rust user adds. It re-exports the world ([`core`], `lfdnav-core`: maps, the
//! 8-sonar robot, the A\* expert, episodes, demonstrations, DAgger's rollouts) and the learners
//! ([`ml`], `lfdnav-ml`: random forest, gradient boosting, AdaBoost, bagging, voting, XGBoost
//! models), and owns the seam between them, once each:
//!
//! - [`policy`]: a fitted model drives the robot (on the rows of its [`FeatureSet`]);
//! - [`navigator`]: a trained policy drives a robot of your own, from its readings, pose and
//!   goal, in cells or metres ([`Navigator`]);
//! - [`model_file`]: any model file loaded by its content (ours, a vote, a real XGBoost JSON);
//! - [`model_needs`]: what a model needs (its sonar range, its feature set), recorded in its file;
//! - [`dataset`] and [`table`]: demonstrations and feature CSVs as an ml [`ml::Dataset`];
//! - [`loaded`]: a map set with its worlds built, its demonstration sources and episode jobs,
//!   including the [`shipped`] sets compiled into the crate;
//! - [`spec`], [`fit`] and [`training`]: the paper's learners by spec, each base fitted once and
//!   the 22 votes composed from them, class weights, held-out metrics;
//! - [`evaluation`] and [`report`]: episodes over a set, TR/TE/TP, the `results.json` schema;
//! - [`families`]: the map families (validation, train, rooms, maze, narrow, MovingAI, paper-style
//!   maps at other sizes), one definition each, behind the protocols and the Python ids;
//! - [`protocols`]: the paper reproduction, DAgger, the robustness sweep and the unseen map
//!   families, as functions over plain config structs returning serde-serialisable results;
//! - [`sim`]: episodes driven from outside — `N` environments stepped together with Gymnasium's
//!   autoreset modes, the step reward, lock-step driving by a batch policy, recorded rollouts.
//!
//! Nothing here prints or parses command-line flags: the `lfdnav` command and the Python wheel
//! are thin layers over these functions.
//!
//! ## The types a navigator program names
//!
//! Re-exported by name, so `lfdnav::Pose` is the one spelling a program needs and these docs
//! describe each (the whole of [`core`] and [`ml`] is documented here too):
//!
//! - from `lfdnav-core`'s robot ([`core::robot`]): [`Pose`] (a [`Cell`] and a [`Heading`], one of
//!   8), [`Action`] (the 8 moves, class `k` = action `k`);
//! - from its grid and metres ([`core::grid`], [`core::frame`]): [`Cell`], [`OccupancyGrid`],
//!   [`MapFrame`] (cells ↔ metres and radians, the frame of a ROS map) and [`Length`];
//! - from its sensing ([`core::observe`], [`core::sonar`]): [`Observation`] (the paper's 11
//!   numbers: `d1..d8`, GR, DG, DR), [`GoalSight`] (how DG is defined), [`SonarConfig`];
//! - from its memory ([`core::memory`]): [`FeatureSet`] (the 7 sets a model reads — `paper` (11
//!   columns), `memory` (13), `tremaux` (21), `sensed` (19), `frontier` (19), `stall` (12),
//!   `full` (38)) and [`MemoryState`] (the memory columns of one tick);
//! - from its simulator ([`core::world`], [`core::mapset`], [`core::route`], [`core::episode`]):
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

/// The world (`lfdnav-core`), documented here in full so every link from these docs resolves.
#[doc(inline)]
pub use lfdnav_core as core;
/// The learners (`lfdnav-ml`), documented here in full so every link from these docs resolves.
#[doc(inline)]
pub use lfdnav_ml as ml;

pub mod dataset;
pub mod distil;
pub mod error;
pub mod evaluation;
pub mod families;
pub mod fit;
pub mod journal;
pub mod limits;
pub mod loaded;
pub mod model_file;
pub mod model_needs;
pub mod navigator;
pub mod paper_training;
pub mod policy;
pub mod protocols;
pub mod report;
pub mod results_md;
pub mod settings;
pub mod shipped;
pub mod sim;
pub mod spec;
pub mod stats;
pub mod table;
pub mod tiers;
pub mod training;

pub use error::{Error, Result};

/// The README's Rust programs, compiled as doc tests: each compiles as written in a crate that
/// depends on `lfdnav` alone.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeRustPrograms;
pub use navigator::{Command, MetricPose, Navigator, NavigatorError};

/// The core types a navigator program names, re-exported so that `lfdnav::Pose` is the one
/// spelling and `cargo doc -p lfdnav` documents them (where each comes from: the crate docs).
pub use crate::core::{
    Action, Cell, EpisodeConfig, EpisodeResult, FeatureSet, GoalSight, Heading, Length, MapFrame, MapSet,
    MemoryState, Observation, OccupancyGrid, Outcome, Pose, Route, SonarConfig, SonarNoise, Summary, World,
};
/// The learner types a navigator program names (see the crate docs).
pub use crate::ml::{persist::Model, Classifier, Dataset};

/// The number of actions, and so of classes a navigation policy predicts.
pub const N_ACTIONS: usize = core::Action::COUNT;

/// The names a navigation program uses most, in one `use`.
pub mod prelude {
    pub use crate::core::demos::DemoOptions;
    pub use crate::core::episode::{EpisodeConfig, EpisodeResult, Outcome, Summary};
    pub use crate::core::memory::FeatureSet;
    pub use crate::core::{Action, Cell, Heading, MapFrame, MapSet, Observation, OccupancyGrid, Pose, Route};
    pub use crate::core::{SonarConfig, SonarNoise, World};
    pub use crate::dataset::RowsDataset;
    pub use crate::evaluation::Episodes;
    pub use crate::fit::fit_base;
    pub use crate::loaded::LoadedSet;
    pub use crate::ml::learner::LearnerKind;
    pub use crate::ml::persist::Model;
    pub use crate::ml::{Classifier, Dataset};
    pub use crate::model_file::load_model;
    pub use crate::navigator::{MetricPose, Navigator, NavigatorError};
    pub use crate::policy::{classifier_policy, ClassifierPolicy};
    pub use crate::shipped::ShippedSet;
    pub use crate::spec::{HyperParams, ModelSpec};
    pub use crate::{Error, Result};
}
