//! Building the worlds of a map set once, and the list of episodes over them.

use std::path::Path;

use anyhow::{Context, Result};
use lfdnav_core::episode::EpisodeJob;
use lfdnav_core::{MapSet, SonarConfig, World};
use rayon::prelude::*;

use crate::args::{DemoArgs, WorldArgs};
use lfdnav_core::demos::DemoOptions;

/// The sensor model the command line asks for (default: the core crate's default range).
pub fn sonar_config(args: &WorldArgs) -> Result<SonarConfig> {
    let mut s = SonarConfig::default();
    if let Some(r) = args.sonar_range {
        s.max_range = r;
    }
    s.check().context("--sonar-range")?;
    Ok(s)
}

/// Default extra runs per training route from random poses near its path (none, as in the paper).
pub const DEFAULT_RESTARTS: usize = 0;

/// The demonstration options the command line asks for, seeded with `seed`.
pub fn demo_options(args: &DemoArgs, seed: u64) -> Result<DemoOptions> {
    Ok(DemoOptions { restarts: args.restarts.unwrap_or(DEFAULT_RESTARTS), seed })
}

/// A map set with one [`World`] per map, in the set's map order.
pub struct LoadedSet {
    /// Maps and routes.
    pub set: MapSet,
    /// One world per map.
    pub worlds: Vec<World>,
}

impl LoadedSet {
    /// Loads `dir` (with `routes` or `dir/routes.csv`) and builds the worlds in parallel.
    pub fn load(dir: &Path, routes: Option<&Path>, sonar: SonarConfig) -> Result<Self> {
        let set = match routes {
            Some(r) => MapSet::load_routes_file(r),
            None => MapSet::load(dir),
        }
        .with_context(|| format!("cannot load the map set {}", dir.display()))?;
        Self::from_set(set, sonar)
    }

    /// Builds the worlds of an already loaded set.
    pub fn from_set(set: MapSet, sonar: SonarConfig) -> Result<Self> {
        let worlds = set
            .maps()
            .par_iter()
            .map(|m| World::new((*m.grid).clone(), sonar).with_context(|| format!("map {}", m.name)))
            .collect::<Result<Vec<_>>>()?;
        Ok(LoadedSet { set, worlds })
    }

    /// One episode per route, in file order.
    pub fn jobs(&self) -> Vec<EpisodeJob<'_>> {
        self.set.routes().iter().map(|r| EpisodeJob { world: &self.worlds[r.map], route: r.route }).collect()
    }

    /// The map name of route `i`.
    pub fn map_name(&self, i: usize) -> &str {
        &self.set.maps()[self.set.routes()[i].map].name
    }
}
