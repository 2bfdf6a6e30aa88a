//! Parsed arguments → the library's validated configurations: the sonar model, demonstration
//! options, map sets (a folder, or the shipped sets compiled in), and each protocol's config.

use std::path::Path;

use anyhow::Result;
use lfdnav::core::demos::DemoOptions;
use lfdnav::core::robotmap::MapOptions;
use lfdnav::core::SonarConfig;
use lfdnav::experiments::dagger::DaggerProtocol;
use lfdnav::experiments::reproduce::ReproduceProtocol;
use lfdnav::experiments::robustness::RobustnessProtocol;
use lfdnav::experiments::unseen::UnseenProtocol;
use lfdnav::loaded::LoadedSet;
use lfdnav::shipped::ShippedSet;

use lfdnav::experiments::regimes::RegimesProtocol;

use crate::args::{DemoArgs, RegimesArgs, ReproduceArgs, RobotArgs, RobustnessArgs, UnseenArgs, WorldArgs};

/// The sensor model the command line asks for (default: the core crate's default range).
pub fn sonar_config(args: &WorldArgs) -> Result<SonarConfig> {
    Ok(lfdnav::run::settings::sonar_config(args.sonar_range)?)
}

/// The demonstration options the command line asks for, seeded with `seed` and checked.
pub fn demo_options(
    args: &DemoArgs,
    seed: u64,
    teacher: lfdnav::core::teacher::Teacher,
    sonar_noise: lfdnav::core::SonarNoise,
) -> Result<DemoOptions> {
    lfdnav::run::settings::check_sonar_noise("sonar_noise", &sonar_noise)?;
    let restarts = args.restarts.unwrap_or(DemoOptions::default().restarts);
    let options = DemoOptions { restarts, seed, teacher, sonar_noise, ..DemoOptions::default() };
    options.check()?;
    Ok(options)
}

/// The robot and map reading the command line asks for.
pub fn map_options(args: &RobotArgs) -> MapOptions {
    MapOptions { robot_radius: args.robot_radius, unknown: args.unknown }
}

/// The map set of `--maps DIR` (with `--routes`), or the shipped set `which` when no folder is
/// given, for the robot of `options`. A folder that does not exist is an error that says how to
/// use the shipped maps; the shipped maps are the paper's, for its point robot only.
pub fn map_set(
    dir: Option<&Path>,
    routes: Option<&Path>,
    which: ShippedSet,
    sonar: SonarConfig,
    options: &MapOptions,
) -> Result<LoadedSet> {
    match (dir, routes) {
        (None, None) => {
            lfdnav::loaded::refuse_radius_on("the shipped maps", options)?;
            Ok(LoadedSet::shipped(which, sonar)?)
        }
        (dir, routes) => {
            let dir = dir.unwrap_or_else(|| Path::new("."));
            check_folder(dir, routes.is_none())?;
            Ok(LoadedSet::load_with(dir, routes, sonar, options)?)
        }
    }
}

/// Checks that a `--maps` folder exists before anything reads it.
pub fn check_folder(dir: &Path, needed: bool) -> Result<()> {
    if needed && !dir.is_dir() {
        if dir.exists() {
            anyhow::bail!(
                "--maps {}: a file, not a folder (--maps takes the folder holding routes.csv and its maps)",
                dir.display()
            );
        }
        anyhow::bail!(
            "--maps {}: no such folder (leave --maps out to use the maps shipped with lfdnav)",
            dir.display()
        );
    }
    Ok(())
}

/// A protocol's `--maps` folder holding `train/` and `validation/`, checked to exist.
pub fn maps_root(dir: Option<&Path>) -> Result<Option<std::path::PathBuf>> {
    if let Some(d) = dir {
        check_folder(d, true)?;
    }
    Ok(dir.map(Path::to_path_buf))
}

/// DAgger's training settings as parsed, completed with the flags every command shares (the
/// sonar range and the seed) and the `--maps` folder checked to exist.
pub fn dagger_protocol(train: &DaggerProtocol, world: &WorldArgs, seed: u64) -> Result<DaggerProtocol> {
    Ok(DaggerProtocol {
        maps: maps_root(train.maps.as_deref())?,
        sonar_range: world.sonar_range,
        seed,
        ..train.clone()
    })
}

/// `lfdnav reproduce`'s protocol: the parsed settings with `--seeds` read and `--maps` checked.
pub fn reproduce_protocol(a: &ReproduceArgs) -> Result<ReproduceProtocol> {
    Ok(ReproduceProtocol {
        maps: maps_root(a.protocol.maps.as_deref())?,
        seeds: match &a.seeds {
            Some(text) => lfdnav::experiments::seeds::parse_seeds(text)?,
            None => Vec::new(),
        },
        ..a.protocol.clone()
    })
}

/// `lfdnav robustness`'s protocol: the parsed sweep, its training completed as [`dagger_protocol`].
pub fn robustness_protocol(a: &RobustnessArgs) -> Result<RobustnessProtocol> {
    Ok(RobustnessProtocol {
        train: dagger_protocol(&a.protocol.train, &a.world, a.seed)?,
        ..a.protocol.clone()
    })
}

/// `lfdnav unseen`'s protocol: the parsed families, the training completed as [`dagger_protocol`].
pub fn unseen_protocol(a: &UnseenArgs) -> Result<UnseenProtocol> {
    Ok(UnseenProtocol { train: dagger_protocol(&a.protocol.train, &a.world, a.seed)?, ..a.protocol.clone() })
}

/// `lfdnav regimes`'s protocol: the parsed table settings with the seed.
pub fn regimes_protocol(a: &RegimesArgs) -> RegimesProtocol {
    RegimesProtocol { seed: a.seed, ..a.protocol.clone() }
}
