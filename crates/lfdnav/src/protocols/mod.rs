//! The experiment protocols, each a function over a plain config struct (serde, with the
//! command's defaults) returning a typed, serde-serialisable result:
//!
//! - [`reproduce`](mod@reproduce): the paper's pipeline — demonstrations, the 26 models, 80
//!   validation episodes each — and DAgger rows beside it;
//! - [`dagger`](mod@dagger): behaviour cloning, then DAgger rounds, validated per round;
//! - [`robustness`](mod@robustness): TR of two models under sonar noise and actuation slip;
//! - [`unseen`](mod@unseen): TR on map families nothing was tuned on.
//!
//! Long runs report what they are doing through a [`Progress`] (the command draws bars with it;
//! [`NoProgress`] ignores it). Nothing here prints.

use std::path::{Path, PathBuf};

use crate::core::SonarConfig;
use crate::error::{Context, Result};
use crate::loaded::LoadedSet;
use crate::shipped::ShippedSet;

pub mod dagger;
pub mod reproduce;
pub mod robustness;
pub mod unseen;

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

/// The sonar model of a protocol: the default one with `range` as its maximum range when given.
pub fn sonar_config(range: Option<f32>) -> Result<SonarConfig> {
    let mut s = SonarConfig::default();
    if let Some(r) = range {
        s.max_range = r;
    }
    s.check().context_with(|| "--sonar-range")?;
    Ok(s)
}

/// One of the two map sets of a protocol: `dir/train` or `dir/validation` when a folder is given,
/// else the shipped set compiled into the crate.
pub fn load_set(dir: Option<&Path>, which: ShippedSet, sonar: SonarConfig) -> Result<LoadedSet> {
    match dir {
        Some(d) => LoadedSet::load(&d.join(which.name()), None, sonar),
        None => LoadedSet::shipped(which, sonar),
    }
}

/// How a map folder is named in reports: its path, or `<shipped>`.
pub fn maps_label(dir: Option<&PathBuf>) -> String {
    dir.map(|d| d.display().to_string()).unwrap_or_else(|| "<shipped>".into())
}
