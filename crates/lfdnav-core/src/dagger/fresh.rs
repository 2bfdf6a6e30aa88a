//! Fresh maps: each DAgger round `i ≥ 1` drives newly generated maps instead of the training
//! routes.
//!
//! A forest of full-depth trees memorises its training maps, so its rollouts there retrace the
//! expert's paths and add states the data already has. With fresh maps the learner meets unseen
//! maps every round, as it will in validation: the shipped generator's easy/medium/hard styles,
//! seeds derived from the run's seed and the round, never the shipped maps. [`FreshMaps::default`]
//! is 20 maps per category with 20 routes each, because one round on them does what ten rounds on
//! the training routes did and more maps per category are no better (measured:
//! `docs/experiments.md`, "Rollouts on the training routes (60-map set)" and "Fresh maps every
//! round (60-map set)").
//!
//! [`FreshMaps::narrow_maps`] (0 by default) adds maps of the [`crate::narrow`] style: one-cell
//! gaps and one-cell-wide corridors, which the shipped styles rarely have. It stays an option, off
//! by default, because it fixes collisions on MovingAI's room map but does not raise validation TR
//! (measured: `docs/experiments.md`, "Narrow fresh maps").

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::episode::derive_seed;
use crate::error::{Error, Result};
use crate::narrow::{generate_narrow, NarrowConfig};
use crate::paper_maps::{derive_seed as shipped_seed, random_route, train_set, ShippedConfig};
use crate::route::Route;
use crate::sonar::SonarConfig;
use crate::world::World;

/// Fresh maps per category of the best measured setting (see the module docs).
pub const DEFAULT_FRESH_MAPS: usize = 20;
/// Random routes per fresh map of the best measured setting.
pub const DEFAULT_FRESH_ROUTES: usize = 20;

/// How many fresh maps each DAgger round drives (see [`super::DaggerConfig::fresh_maps`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct FreshMaps {
    /// New maps per obstacle category (easy, medium, hard) per round.
    pub maps_per_category: usize,
    /// Random routes per new map (start and goal at least 20 cells apart, random heading).
    pub routes_per_map: usize,
    /// Narrow maps ([`crate::narrow`]: one-cell gaps and one-cell-wide corridors) per round, in
    /// addition to the `3 × maps_per_category` shipped-style maps (default 0, none; a run
    /// without them drives exactly the maps it drove before they existed).
    #[serde(default)]
    pub narrow_maps: usize,
}

impl Default for FreshMaps {
    /// The best measured setting: [`DEFAULT_FRESH_MAPS`] maps per category with
    /// [`DEFAULT_FRESH_ROUTES`] routes each, no narrow maps.
    fn default() -> Self {
        FreshMaps {
            maps_per_category: DEFAULT_FRESH_MAPS,
            routes_per_map: DEFAULT_FRESH_ROUTES,
            narrow_maps: 0,
        }
    }
}

impl FreshMaps {
    /// The maps and routes of round `round` of a run seeded with `seed`, as worlds with `sonar`.
    /// Map names are `fresh{round}_{category}_{i}.png`, then the narrow maps
    /// `fresh{round}_narrow_{i}.png` (`i` from 1, zero-padded to at least 2 digits). Each map and
    /// its routes come from seeds derived from `(seed, round, map)`, so the result is the same for
    /// any number of threads, and the shipped-style maps do not depend on `narrow_maps`.
    ///
    /// ```
    /// use lfdnav_core::dagger::FreshMaps;
    /// use lfdnav_core::SonarConfig;
    /// let fresh = FreshMaps { maps_per_category: 1, routes_per_map: 2, narrow_maps: 2 };
    /// let maps = fresh.generate(5, 1, SonarConfig::default()).unwrap();
    /// let names: Vec<&str> = maps.iter().map(|(n, _, _)| n.as_str()).collect();
    /// assert_eq!(names[3..], ["fresh1_narrow_01.png", "fresh1_narrow_02.png"]);
    /// assert!(maps.iter().all(|(_, _, routes)| routes.len() == 2));
    /// let plain = FreshMaps { narrow_maps: 0, ..fresh }.generate(5, 1, SonarConfig::default()).unwrap();
    /// assert_eq!(plain.len(), 3);
    /// assert_eq!(plain[2].1.grid(), maps[2].1.grid(), "narrow maps are appended, nothing else moves");
    /// ```
    pub fn generate(
        &self,
        seed: u64,
        round: usize,
        sonar: SonarConfig,
    ) -> Result<Vec<(String, World, Vec<Route>)>> {
        let config = ShippedConfig {
            train_maps_per_category: self.maps_per_category,
            routes_per_train_map: self.routes_per_map,
            ..ShippedConfig::default()
        };
        // Stream 7 keeps these seeds apart from the shipped sets' (validation 0, training 1, 2).
        let round_seed = derive_seed(derive_seed(seed, 7), round as u64);
        let set = train_set(round_seed, &config)?;
        let maps: Vec<(String, World)> = set
            .maps()
            .par_iter()
            .map(|m| Ok((format!("fresh{round}_{}", m.name), World::new((*m.grid).clone(), sonar)?)))
            .collect::<Result<_>>()?;
        let mut out: Vec<(String, World, Vec<Route>)> = maps
            .into_iter()
            .enumerate()
            .map(|(i, (name, world))| {
                let routes = set.routes().iter().filter(|r| r.map == i).map(|r| r.route).collect();
                (name, world, routes)
            })
            .collect();
        out.extend(self.narrow(round_seed, round, &config, sonar)?);
        Ok(out)
    }

    /// The `narrow_maps` narrow maps of a round, with `routes_per_map` random routes each (map and
    /// route seeds on streams 8 and 9 of the round's seed, apart from the shipped-style maps').
    fn narrow(
        &self,
        round_seed: u64,
        round: usize,
        config: &ShippedConfig,
        sonar: SonarConfig,
    ) -> Result<Vec<(String, World, Vec<Route>)>> {
        let width = self.narrow_maps.to_string().len().max(2);
        (1..=self.narrow_maps)
            .into_par_iter()
            .map(|i| {
                let name = format!("fresh{round}_narrow_{i:0width$}.png");
                let grid =
                    generate_narrow(&NarrowConfig::default(), shipped_seed(round_seed, 8, 0, i as u64))?;
                let mut rng = ChaCha8Rng::seed_from_u64(shipped_seed(round_seed, 9, 0, i as u64));
                let routes = (0..self.routes_per_map)
                    .map(|_| {
                        random_route(&grid, config.min_route_distance, &mut rng).ok_or_else(|| {
                            Error::Invalid(format!(
                                "{name}: no start/goal pair {} cells apart",
                                config.min_route_distance
                            ))
                        })
                    })
                    .collect::<Result<Vec<Route>>>()?;
                Ok((name, World::new(grid, sonar)?, routes))
            })
            .collect()
    }
}
