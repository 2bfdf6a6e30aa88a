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

use crate::core::robotmap::MapOptions;
use crate::core::SonarConfig;
use crate::error::{invalid, Context, Result};
use crate::loaded::LoadedSet;
use crate::shipped::ShippedSet;

pub mod dagger;
pub mod reproduce;
pub mod robustness;
pub mod seeds;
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

/// The robot and map reading of a protocol's `robot_radius` (cells, `2.5`, or metres on maps
/// with a resolution, `0.105m`) and `unknown` (`blocked` or `free`) settings.
///
/// ```
/// use lfdnav::core::Length;
/// let o = lfdnav::protocols::map_options("0.2m", "free").unwrap();
/// assert_eq!(o.robot_radius, Length::Metres(0.2));
/// assert!(lfdnav::protocols::map_options("-1", "blocked").unwrap_err().to_string().contains("--robot-radius"));
/// assert!(lfdnav::protocols::map_options("0", "maybe").unwrap_err().to_string().contains("--unknown"));
/// ```
pub fn map_options(robot_radius: &str, unknown: &str) -> Result<MapOptions> {
    Ok(MapOptions {
        robot_radius: robot_radius.parse().context_with(|| format!("--robot-radius {robot_radius}"))?,
        unknown: unknown.parse().context_with(|| "--unknown")?,
    })
}

/// Reads a `robot_radius` setting written as text (`"0.105m"`, `"2.5"`) or as a number of cells
/// (`2.5`, from Python or JSON).
pub(crate) fn radius_text<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<String, D::Error> {
    #[derive(serde::Deserialize)]
    #[serde(untagged)]
    enum Text {
        Number(f64),
        Text(String),
    }
    Ok(match <Text as serde::Deserialize>::deserialize(d)? {
        Text::Number(v) => v.to_string(),
        Text::Text(s) => s,
    })
}

/// The one rule for the shipped sets and the generated maps: they are the paper's, one cell per
/// robot, so a robot radius other than 0 is refused there (`what` names them in the error).
pub fn refuse_radius_on(what: &str, options: &MapOptions) -> Result<()> {
    if !options.robot_radius.is_zero() {
        invalid!(
            "--robot-radius {}: {what} are the paper's maps, one cell per robot; the radius applies to maps given with --maps",
            options.robot_radius
        );
    }
    Ok(())
}

/// A robot radius in cells on maps without a resolution (generated maps, MovingAI maps).
pub fn radius_in_cells(options: &MapOptions) -> Result<f64> {
    Ok(options.robot_radius.in_cells(None, "--robot-radius")?)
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
