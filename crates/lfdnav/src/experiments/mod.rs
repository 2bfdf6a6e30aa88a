//! The paper's experiments and their reports. Each protocol is a function over a plain config
//! struct (serde, with the command's defaults) returning a typed, serde-serialisable result:
//!
//! - [`reproduce`](mod@reproduce): the paper's pipeline — demonstrations, the 26 models, 80
//!   validation episodes each — and DAgger rows beside it; [`reproduce_into`](mod@reproduce_into)
//!   writes a run (one seed or several, journaled) into its folder, with
//!   [`reproduce_files`](mod@reproduce_files)' data files;
//! - [`dagger`](mod@dagger): behaviour cloning, then DAgger rounds, validated per round;
//! - [`robustness`](mod@robustness): TR of two models under sonar noise and actuation slip, on
//!   one seed or over several ([`robustness_seeds`](mod@robustness_seeds));
//! - [`unseen`](mod@unseen): TR on map families nothing was tuned on;
//! - [`regimes`](mod@regimes): where learning wins — family × size × noise, planners beside
//!   learned policies, on one seed or over several ([`regimes_seeds`](mod@regimes_seeds)).
//!
//! Their reports: [`results_md`](mod@results_md) (`results.md`), [`paper_training`] (the paper's
//! training figures beside ours), [`stats`] (intervals over seeds and pooled rates) and
//! [`seeds`](mod@seeds) (the summary over seeds).
//!
//! Long runs report what they are doing through a [`Progress`] (the command draws bars with it;
//! [`NoProgress`] ignores it). Nothing here prints.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::loaded::refuse_radius_on;
use crate::loaded::LoadedSet;
use crate::shipped::ShippedSet;
use lfdnav_core::robotmap::MapOptions;
use lfdnav_core::{Length, SonarConfig};

/// A table run once per seed: the summary over the seeds and each seed's report, in the seeds'
/// order (what `--seeds` writes as `summary.json` and `seed-S/`; what the Python `*_seeds`
/// functions return).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SeedsRun<R, S> {
    /// The summary over the seeds.
    pub summary: S,
    /// Each seed's report.
    pub runs: Vec<R>,
}

pub mod dagger;
mod journaled;
pub mod regimes;
pub mod regimes_seeds;
pub mod reproduce;
pub mod reproduce_files;
pub mod reproduce_into;
pub mod robustness;
pub mod robustness_seeds;
pub mod seeds;
pub mod unseen;

pub mod paper_training;
pub mod results_md;
pub mod stats;

/// What a long protocol tells its caller as it goes. Every method has an empty default.
pub trait Progress: Sync {
    /// A stage of `len` steps begins (`len` 0: unknown).
    fn stage(&self, _name: &str, _len: u64) {}
    /// One step of the current stage is done.
    fn advance(&self) {}
    /// A line worth showing (a DAgger round's validation TR, ...).
    fn note(&self, _line: &str) {}
    /// The current stage is over.
    fn finish(&self) {}
}

/// A [`Progress`] that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}

/// A robot radius in cells on maps without a resolution (generated maps, MovingAI maps).
pub fn radius_in_cells(options: &MapOptions) -> Result<f64> {
    match options.robot_radius {
        Length::Cells(c) => Ok(c),
        Length::Metres(m) => Err(Error::setting(
            "robot_radius",
            format!("{m}m is in metres, but these maps have no resolution: give it in cells"),
        )),
    }
}

/// One of the two map sets of a protocol: `dir/train` or `dir/validation` when a folder is given
/// (for the robot of `options`), else the shipped set compiled into the crate (for the point
/// robot only: see [`refuse_radius_on`]).
pub fn load_set(
    dir: Option<&Path>,
    which: ShippedSet,
    sonar: SonarConfig,
    options: &MapOptions,
) -> Result<LoadedSet> {
    match dir {
        Some(d) => LoadedSet::load_with(&d.join(which.name()), None, sonar, options),
        None => {
            refuse_radius_on("the shipped maps", options)?;
            LoadedSet::shipped(which, sonar)
        }
    }
}

/// Whether every world of `set` is for the point robot.
pub fn is_point_robot(set: &LoadedSet) -> bool {
    set.worlds.iter().all(|w| w.robot_radius() == 0.0)
}

/// How a map folder is named in reports: its path, or `<shipped>`.
pub fn maps_label(dir: Option<&PathBuf>) -> String {
    dir.map(|d| d.display().to_string()).unwrap_or_else(|| "<shipped>".into())
}
