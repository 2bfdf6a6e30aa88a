//! The flag groups several subcommands share — the sonar ring ([`WorldArgs`]), the robot and
//! how it reads a map ([`RobotArgs`]), how demonstrations are collected ([`DemoArgs`]) — and the
//! library defaults their flags show.

use clap::Args;
use lfdnav::core::{Length, UnknownCells};
use lfdnav::experiments::dagger::DaggerProtocol;
use lfdnav::experiments::reproduce::ReproduceProtocol;

/// The defaults of `dagger`'s training settings: the library's.
pub(super) fn dagger_default() -> DaggerProtocol {
    DaggerProtocol::default()
}

/// The defaults of `reproduce`: the library's.
pub(super) fn reproduce_default() -> ReproduceProtocol {
    ReproduceProtocol::default()
}

/// The robot and how it reads a map, shared by the commands that plan or drive on map files.
#[derive(Debug, Args, Clone)]
pub struct RobotArgs {
    /// The robot's radius (help: [`lfdnav::run::settings::help::ROBOT_RADIUS`]).
    #[arg(long, value_name = "R", default_value_t = dagger_default().robot_radius, allow_hyphen_values = true,
        help = lfdnav::run::settings::help::ROBOT_RADIUS)]
    pub robot_radius: Length,
    /// Unknown cells of ROS maps (help: [`lfdnav::run::settings::help::UNKNOWN`]).
    #[arg(long, value_name = "STATE", default_value_t = dagger_default().unknown, help = lfdnav::run::settings::help::UNKNOWN)]
    pub unknown: UnknownCells,
}

/// World options shared by every command that observes: the sonar ring.
#[derive(Debug, Args, Clone)]
pub struct WorldArgs {
    /// Maximum sonar range R in cells (help: [`lfdnav::run::settings::help::SONAR_RANGE`]).
    #[arg(long, value_name = "CELLS", help = lfdnav::run::settings::help::SONAR_RANGE)]
    pub sonar_range: Option<f32>,
}

/// How demonstrations are collected (see `lfdnav::core::demos::DemoOptions`).
#[derive(Debug, Args, Clone)]
pub struct DemoArgs {
    /// Extra expert runs per training route (help: [`lfdnav::run::settings::help::RESTARTS`]).
    #[arg(long, value_name = "K", help = lfdnav::run::settings::help::RESTARTS)]
    pub restarts: Option<usize>,
}
