//! Parsed arguments → the library's validated configurations: the sonar model, demonstration
//! options, map sets (a folder, or the shipped sets compiled in), and each protocol's config.

use std::path::Path;

use anyhow::Result;
use lfdnav::core::demos::DemoOptions;
use lfdnav::core::robotmap::MapOptions;
use lfdnav::core::SonarConfig;
use lfdnav::loaded::LoadedSet;
use lfdnav::protocols::dagger::DaggerProtocol;
use lfdnav::protocols::reproduce::ReproduceProtocol;
use lfdnav::protocols::robustness::RobustnessProtocol;
use lfdnav::protocols::unseen::UnseenProtocol;
use lfdnav::shipped::ShippedSet;

use crate::args::{
    DaggerTrainArgs, DemoArgs, ReproduceArgs, RobotArgs, RobustnessArgs, UnseenArgs, WorldArgs,
};

/// The sensor model the command line asks for (default: the core crate's default range).
pub fn sonar_config(args: &WorldArgs) -> Result<SonarConfig> {
    Ok(lfdnav::settings::sonar_config(args.sonar_range)?)
}

/// The demonstration options the command line asks for, seeded with `seed` and checked.
pub fn demo_options(
    args: &DemoArgs,
    seed: u64,
    teacher: lfdnav::core::teacher::Teacher,
) -> Result<DemoOptions> {
    let options =
        DemoOptions { restarts: args.restarts.unwrap_or(DemoOptions::default().restarts), seed, teacher };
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
            lfdnav::protocols::refuse_radius_on("the shipped maps", options)?;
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

/// `lfdnav dagger`'s training options as the library's protocol.
pub fn dagger_protocol(t: &DaggerTrainArgs, world: &WorldArgs, seed: u64) -> Result<DaggerProtocol> {
    Ok(DaggerProtocol {
        model: t.model.clone(),
        iterations: t.iterations,
        beta_schedule: t.beta_schedule,
        set: t.set.clone(),
        rollout_slip: t.rollout_slip,
        rollout_sigma: t.rollout_sigma,
        fresh_maps: t.fresh_maps,
        fresh_routes: t.fresh_routes,
        fresh_narrow: t.fresh_narrow,
        features: t.features,
        teacher: t.teacher,
        distil_depth: t.distil_depth,
        maps: maps_root(t.maps.as_deref())?,
        sonar_range: world.sonar_range,
        robot_radius: t.robot.robot_radius,
        unknown: t.robot.unknown,
        seed,
    })
}

/// `lfdnav reproduce`'s options as the library's protocol.
pub fn reproduce_protocol(a: &ReproduceArgs) -> Result<ReproduceProtocol> {
    Ok(ReproduceProtocol {
        maps: maps_root(a.maps.as_deref())?,
        seed: a.seed,
        sonar_range: a.world.sonar_range,
        robot_radius: a.robot.robot_radius,
        unknown: a.robot.unknown,
        restarts: a.demo.restarts.unwrap_or(DemoOptions::default().restarts),
        set: a.set.clone(),
        class_weight: a.class_weight,
        test_fraction: a.test_fraction,
        dagger_rounds: a.dagger_rounds,
        dagger_models: a.dagger_models.clone(),
        dagger_beta: a.dagger_beta,
        dagger_teacher: a.dagger_teacher,
        dagger_fresh_maps: a.dagger_fresh_maps,
        seeds: match &a.seeds {
            Some(text) => lfdnav::protocols::seeds::parse_seeds(text)?,
            None => Vec::new(),
        },
        selection_maps: a.selection_maps,
        validation_maps: a.validation_maps,
    })
}

/// `lfdnav robustness`'s options as the library's protocol.
pub fn robustness_protocol(a: &RobustnessArgs) -> Result<RobustnessProtocol> {
    Ok(RobustnessProtocol {
        models: a.models.clone(),
        sigmas: a.sigmas.clone(),
        slips: a.slips.clone(),
        dropouts: a.dropouts.clone(),
        repeats: a.repeats,
        train: dagger_protocol(&a.train, &a.world, a.seed)?,
    })
}

/// `lfdnav unseen`'s options as the library's protocol.
pub fn unseen_protocol(a: &UnseenArgs) -> Result<UnseenProtocol> {
    Ok(UnseenProtocol {
        models: a.models.clone(),
        maps_per_family: a.maps_per_family,
        routes_per_map: a.routes_per_map,
        movingai: a.movingai.clone(),
        queries_per_map: a.queries_per_map,
        train: dagger_protocol(&a.train, &a.world, a.seed)?,
    })
}
