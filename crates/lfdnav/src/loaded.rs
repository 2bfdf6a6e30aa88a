//! A map set with one [`World`] per map built once: its demonstration sources (routes grouped by
//! map), its episode jobs (one per route, in file order), and the expert's demonstrations and a
//! model's episodes over it.

use std::path::Path;
use std::sync::Arc;

use rayon::prelude::*;

use crate::error::{Context, Result, SettingError};
use crate::shipped::ShippedSet;
use lfdnav_core::demos::{teacher_demonstrations, DemoOptions, DemoRow, DemoSource};
use lfdnav_core::episode::{EpisodeConfig, EpisodeJob, EpisodeResult};
use lfdnav_core::robotmap::MapOptions;
use lfdnav_core::{MapSet, Route, SonarConfig, World};
use lfdnav_ml::Classifier;

/// A map set with one [`World`] per map, in the set's map order, all with one sonar model.
#[derive(Debug)]
pub struct LoadedSet {
    /// Maps and routes.
    pub set: MapSet,
    /// One world per map, shared (a caller that keeps the worlds, such as the Python wheel's
    /// simulator, holds them without copying or rebuilding them).
    pub worlds: Arc<Vec<World>>,
    /// Each map's routes, in file order (the demonstration sources' routes).
    per_map: Vec<Vec<Route>>,
}

impl LoadedSet {
    /// Loads `dir` (with `routes`, or `dir/routes.csv`) and builds the worlds in parallel. A
    /// missing folder is an error that names it.
    pub fn load(dir: &Path, routes: Option<&Path>, sonar: SonarConfig) -> Result<Self> {
        Self::load_with(dir, routes, sonar, &MapOptions::default())
    }

    /// [`LoadedSet::load`] for a robot of a size, unknown cells as `options` say (see
    /// [`MapSet::load_routes_file_with`]).
    pub fn load_with(
        dir: &Path,
        routes: Option<&Path>,
        sonar: SonarConfig,
        options: &MapOptions,
    ) -> Result<Self> {
        let set = match routes {
            Some(r) => MapSet::load_routes_file_with(r, options),
            None => MapSet::check_folder(dir).and_then(|()| MapSet::load_with(dir, options)),
        }
        .context_with(|| format!("cannot load the map set {}", dir.display()))?;
        Self::from_set(set, sonar)
    }

    /// One of the map sets shipped with lfdnav (compiled into the crate).
    pub fn shipped(which: ShippedSet, sonar: SonarConfig) -> Result<Self> {
        Self::from_set(which.map_set()?, sonar)
    }

    /// Builds the worlds of an already loaded set, each for the robot radius its map was loaded
    /// with.
    pub fn from_set(set: MapSet, sonar: SonarConfig) -> Result<Self> {
        sonar.check()?;
        let worlds = set
            .maps()
            .par_iter()
            .map(|m| {
                World::with_robot((*m.grid).clone(), sonar, m.robot_radius)
                    .context_with(|| format!("map {}", m.name))
            })
            .collect::<Result<Vec<_>>>()?;
        let per_map = (0..set.maps().len())
            .map(|m| set.routes().iter().filter(|r| r.map == m).map(|r| r.route).collect())
            .collect();
        Ok(LoadedSet { set, worlds: Arc::new(worlds), per_map })
    }

    /// The sonar model the worlds were built with.
    pub fn sonar(&self) -> SonarConfig {
        self.worlds.first().map(|w| *w.sonar_config()).unwrap_or_default()
    }

    /// Number of routes (episodes).
    pub fn n_routes(&self) -> usize {
        self.set.routes().len()
    }

    /// One episode per route, in file order.
    pub fn jobs(&self) -> Vec<EpisodeJob<'_>> {
        self.set.routes().iter().map(|r| EpisodeJob { world: &self.worlds[r.map], route: r.route }).collect()
    }

    /// One demonstration source per map: its name, world and routes.
    pub fn sources(&self) -> Vec<DemoSource<'_>> {
        self.set
            .maps()
            .iter()
            .zip(self.worlds.iter())
            .zip(&self.per_map)
            .map(|((m, w), routes)| DemoSource { map: &m.name, world: w, routes })
            .collect()
    }

    /// The map name of route `i`.
    pub fn map_name(&self, i: usize) -> &str {
        &self.set.maps()[self.set.routes()[i].map].name
    }

    /// The world of route `i`.
    pub fn world_of(&self, i: usize) -> &World {
        &self.worlds[self.set.routes()[i].map]
    }

    /// The expert's demonstrations of every route, rows in route-file order per map.
    pub fn demonstrations(&self, options: &DemoOptions) -> Result<Vec<DemoRow>> {
        Ok(teacher_demonstrations(&self.sources(), options)?)
    }

    /// `model` driving every route in parallel (results in route order).
    pub fn drive(
        &self,
        model: &(dyn Classifier + Sync + '_),
        config: &EpisodeConfig,
    ) -> Result<Vec<EpisodeResult>> {
        Ok(lfdnav_core::episode::evaluate(&self.jobs(), |_| crate::policy::classifier_policy(model), config)?)
    }
}

/// The one rule for the shipped sets and the generated maps: they are the paper's, one cell per
/// robot, so a robot radius other than 0 is refused there (`what` names them in the error).
pub fn refuse_radius_on(what: &str, options: &MapOptions) -> Result<()> {
    if !options.robot_radius.is_zero() {
        return Err(SettingError::new(
            "robot_radius",
            format!(
                "{}: {what} are the paper's maps, one cell per robot; the radius applies to a folder given with `maps`",
                options.robot_radius
            ),
        )
        .mentioning(&["maps"])
        .into());
    }
    Ok(())
}
