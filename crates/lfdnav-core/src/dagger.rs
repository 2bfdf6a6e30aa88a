//! DAgger (dataset aggregation): train a policy on the expert's demonstrations, let it drive, ask
//! the expert what it should have done in every state it reached, add those labelled states to
//! the data and train again.
//!
//! Behaviour cloning only ever sees states on the expert's optimal paths; one wrong step puts the
//! robot in a state it has never seen. Our expert can answer at any pose (the goal's cost-to-go
//! field, [`crate::CostToGo::expert_action`]), so DAgger labels exactly those states.
//!
//! * Round 0 is behaviour cloning: the expert drives every training route (β = 1) and every state
//!   it visits is a row, exactly the rows of [`crate::expert_demonstrations`].
//! * Round `i ≥ 1`: on every training route the robot is driven by a mixture: at each step a coin
//!   (a ChaCha8 generator seeded per round and route) executes the expert's action with
//!   probability β_i ([`BetaSchedule`]), the current policy's otherwise. Every visited state —
//!   the state a collision happened from included, and then the episode ends — is labelled with
//!   the expert's action and appended to the aggregated data; the trainer is called on all of it.
//!   Every row also records the episode's memory ([`crate::memory::MemoryState`]: the action the
//!   mixture returned at the previous step, true visit counts), so the trainer may use
//!   [`crate::memory::FeatureSet::Memory`].
//! * Fresh maps ([`DaggerConfig::fresh_maps`], off by default): a learner that has memorised the
//!   training routes drives them almost like the expert, so their rollouts add few new states.
//!   With fresh maps, each round `i ≥ 1` instead drives newly generated training maps (the
//!   shipped generator's easy/medium/hard styles, seeds derived from the run's seed and the
//!   round, never the shipped maps) with random routes: the learner meets unseen maps every
//!   round, as it will in validation. [`FreshMaps::narrow_maps`] (0 by default) adds that many
//!   maps of the [`crate::narrow`] style per round: one-cell gaps and one-cell-wide corridors,
//!   which the shipped styles rarely have.
//! * Expert takeover ([`DaggerConfig::takeover`], off by default): with β = 0.5 the expert's coin
//!   breaks a learner's excursion within a few steps, so the states deep in a learner's cycle are
//!   almost never labelled. With takeover the rollout runs the mixture until the robot is about to
//!   fail (a revisited (cell, heading) or a colliding action) and the expert drives from there to
//!   the goal; [`RowOrigin::after_takeover`] marks those rows.
//! * Exploration restarts ([`DaggerConfig::restarts`], off by default): with β = 0.5 the states
//!   deep in a concave pocket or a dead end are rarely reached, so never labelled. With restarts
//!   each round `i ≥ 1` also drives extra rollouts of the same mixture from random poses of each
//!   rollout map ([`Restarts::sample`]: free cells from which a route's goal is reachable, random
//!   heading, optionally preferring cells whose optimal path makes a long detour), so those states
//!   are labelled too; [`RowOrigin::restart`] marks their rows. Measured on the shipped 600-map
//!   set (README, "Exploration restarts and segments") it did not raise validation TR: the
//!   episodes it fixes are replaced by loops on other maps.
//! * Segments ([`DaggerConfig::segment`], 1 by default): the mixture's coin is flipped every
//!   `segment` steps instead of every step, and whoever it picks drives the whole segment
//!   ([`Mixing`]), so the learner drives several steps in a row before the expert can step in
//!   (measured with 4 and 8 steps: no better than 1).
//! * The crate knows no machine learning: a caller-supplied `train` closure fits a model on
//!   `&[DemoRow]`, a `policy` closure turns a model into a [`Policy`], and a `validate` closure
//!   scores each round's model (typically TR on a validation set, as a [`Summary`]).
//!
//! Everything is seeded: the same seed gives the same rows for any number of rayon threads.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::demos::{DemoRow, DemoSource};
use crate::episode::{derive_seed, run_episode, EpisodeConfig, Outcome, Policy, StepContext, Summary};
use crate::error::{Error, Result};
use crate::narrow::{generate_narrow, NarrowConfig};
use crate::robot::{step, Action, Heading, Pose, StepOutcome};
use crate::route::Route;
use crate::shipped::{derive_seed as shipped_seed, random_route, train_set, ShippedConfig};
use crate::sonar::SonarConfig;
use crate::world::World;

/// How β (the probability that the expert's action is executed) falls with the round `i ≥ 1`.
/// Round 0 always has β = 1 (the expert's demonstrations).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum BetaSchedule {
    /// β_i = p for every round `i ≥ 1`.
    Constant(f64),
    /// β_i = 1 − i / (N + 1) over N rounds: falls evenly, never quite 0 before the end.
    Linear,
    /// β_i = p^i.
    Exponential(f64),
}

impl Default for BetaSchedule {
    fn default() -> Self {
        BetaSchedule::Exponential(0.5)
    }
}

impl BetaSchedule {
    /// β of round `round` out of `rounds` DAgger rounds (round 0 = 1).
    ///
    /// ```
    /// use lfdnav_core::dagger::BetaSchedule;
    /// assert_eq!(BetaSchedule::Constant(0.3).beta(0, 5), 1.0);
    /// assert_eq!(BetaSchedule::Constant(0.3).beta(2, 5), 0.3);
    /// assert_eq!(BetaSchedule::Exponential(0.5).beta(3, 5), 0.125);
    /// assert_eq!(BetaSchedule::Linear.beta(1, 3), 0.75);
    /// assert_eq!(BetaSchedule::Linear.beta(3, 3), 0.25);
    /// ```
    pub fn beta(&self, round: usize, rounds: usize) -> f64 {
        if round == 0 {
            return 1.0;
        }
        match *self {
            BetaSchedule::Constant(p) => p,
            BetaSchedule::Linear => 1.0 - round as f64 / (rounds as f64 + 1.0),
            BetaSchedule::Exponential(p) => p.powi(round as i32),
        }
    }

    /// Checks that the parameter is a probability.
    pub fn check(&self) -> Result<()> {
        match *self {
            BetaSchedule::Constant(p) | BetaSchedule::Exponential(p) if !(0.0..=1.0).contains(&p) => {
                Err(Error::Invalid(format!("beta schedule parameter must lie in 0..=1, got {p}")))
            }
            _ => Ok(()),
        }
    }
}

impl std::fmt::Display for BetaSchedule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BetaSchedule::Constant(p) => write!(f, "constant:{p}"),
            BetaSchedule::Linear => write!(f, "linear"),
            BetaSchedule::Exponential(p) => write!(f, "exp:{p}"),
        }
    }
}

impl std::str::FromStr for BetaSchedule {
    type Err = Error;

    /// Parses `constant:P`, `linear` or `exp:P`.
    ///
    /// ```
    /// use lfdnav_core::dagger::BetaSchedule;
    /// assert_eq!("exp:0.5".parse::<BetaSchedule>().unwrap(), BetaSchedule::Exponential(0.5));
    /// assert_eq!("linear".parse::<BetaSchedule>().unwrap(), BetaSchedule::Linear);
    /// assert!("constant:2".parse::<BetaSchedule>().is_err());
    /// assert!("sigmoid".parse::<BetaSchedule>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        let bad = || Error::Invalid(format!("beta schedule {s:?}: expected constant:P, linear or exp:P"));
        let (name, arg) = match s.split_once(':') {
            Some((n, a)) => (n.trim(), Some(a.trim().parse::<f64>().map_err(|_| bad())?)),
            None => (s.trim(), None),
        };
        let schedule = match (name, arg) {
            ("constant", Some(p)) => BetaSchedule::Constant(p),
            ("linear", None) => BetaSchedule::Linear,
            ("exp", Some(p)) => BetaSchedule::Exponential(p),
            _ => return Err(bad()),
        };
        schedule.check()?;
        Ok(schedule)
    }
}

/// Settings of a DAgger run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DaggerConfig {
    /// DAgger rounds after behaviour cloning (0 = behaviour cloning only).
    pub iterations: usize,
    /// The β schedule.
    pub beta: BetaSchedule,
    /// How the rollouts of rounds ≥ 1 run (step limit, loop detection, noise, slip). Round 0 is
    /// always the clean expert demonstration (no noise, no slip). Slip here is a way to push the
    /// robot off the expert's paths so that the expert labels recoveries.
    pub episode: EpisodeConfig,
    /// Seed of the mixture coins (and, through the episode seeds, of noise and slip).
    pub seed: u64,
    /// Roll out rounds ≥ 1 on newly generated maps instead of the training routes (`None`, the
    /// default: the training routes every round).
    pub fresh_maps: Option<FreshMaps>,
    /// Expert takeover (off by default): in the rollouts of rounds ≥ 1, once the robot is about
    /// to fail — it reaches a (cell, heading) it was in before in the episode (a memoryless
    /// learner would cycle), or the action chosen would collide — the expert drives the rest of
    /// the episode. Every state stays labelled, so a learner's whole cycle and the expert's way
    /// out of it, from the learner's own state, are in the data; without takeover a loop or a
    /// collision ends the rollout there.
    pub takeover: bool,
    /// Exploration restarts (`None`, the default: none): extra rollouts in rounds ≥ 1 from random
    /// poses of each rollout map (see [`Restarts`]).
    pub restarts: Option<Restarts>,
    /// Steps per mixture coin in the rollouts of rounds ≥ 1 ([`Mixing::segment`]; 1, the
    /// default, flips the coin every step).
    pub segment: usize,
}

impl Default for DaggerConfig {
    fn default() -> Self {
        DaggerConfig {
            iterations: 8,
            beta: BetaSchedule::default(),
            episode: EpisodeConfig::default(),
            seed: 0,
            fresh_maps: None,
            takeover: false,
            restarts: None,
            segment: 1,
        }
    }
}

/// How many fresh maps each DAgger round drives (see [`DaggerConfig::fresh_maps`]).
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

/// Where exploration restarts start ([`Restarts::placement`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum RestartPlacement {
    /// Every free cell from which the goal is reachable (the goal excepted) is equally likely.
    #[default]
    Uniform,
    /// A cell is chosen with probability proportional to its detour, the optimal path length to
    /// the goal minus the octile distance (the optimal length on an empty grid): cells behind obstacles and inside concave
    /// pockets (where heading for the goal is wrong) are preferred, open cells in view of the goal
    /// (detour 0) are never chosen. Falls back to uniform when no cell has a detour.
    Detour,
}

impl std::fmt::Display for RestartPlacement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RestartPlacement::Uniform => "uniform",
            RestartPlacement::Detour => "detour",
        })
    }
}

impl std::str::FromStr for RestartPlacement {
    type Err = Error;

    /// Parses `uniform` or `detour`.
    ///
    /// ```
    /// use lfdnav_core::dagger::RestartPlacement;
    /// assert_eq!("detour".parse::<RestartPlacement>().unwrap(), RestartPlacement::Detour);
    /// assert!("pockets".parse::<RestartPlacement>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        match s.trim() {
            "uniform" => Ok(RestartPlacement::Uniform),
            "detour" => Ok(RestartPlacement::Detour),
            _ => Err(Error::Invalid(format!("restart placement {s:?}: expected uniform or detour"))),
        }
    }
}

/// Exploration restarts ([`DaggerConfig::restarts`]): in rounds ≥ 1, for every route of every
/// rollout map, `per_route` extra rollouts toward the route's goal from random poses of the map.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Restarts {
    /// Extra rollouts per route (at least 1).
    pub per_route: usize,
    /// How start cells are chosen.
    pub placement: RestartPlacement,
    /// β of the restart rollouts; `None` = the round's β.
    pub beta: Option<f64>,
    /// Start facing the goal (the default start rule of a route, as in validation: a learner
    /// entering a pocket heads roughly for the goal) instead of a uniformly random heading.
    pub face_goal: bool,
}

impl Restarts {
    /// Checks that `per_route ≥ 1` and that β, if given, is a probability.
    pub fn check(&self) -> Result<()> {
        if self.per_route == 0 {
            return Err(Error::Invalid("restarts per route must be at least 1".into()));
        }
        match self.beta {
            Some(b) if !(0.0..=1.0).contains(&b) => {
                Err(Error::Invalid(format!("restart beta must lie in 0..=1, got {b}")))
            }
            _ => Ok(()),
        }
    }

    /// `per_route` restart routes toward the goal of `route` on `world`, in draw order: start
    /// cells drawn (with replacement) by [`Restarts::placement`] among the free cells other than
    /// the goal from which the goal is reachable, headings uniform over the 8 (or `None`, facing
    /// the goal, with [`Restarts::face_goal`]). Empty when no such
    /// cell exists. Errors when the goal lies outside the map.
    ///
    /// ```
    /// use lfdnav_core::dagger::{RestartPlacement, Restarts};
    /// use lfdnav_core::{Cell, OccupancyGrid, Route, SonarConfig, World};
    /// let mut g = OccupancyGrid::new(10, 10);
    /// g.fill_rect(0, 5, 9, 5, true); // a wall cuts off the bottom half
    /// let world = World::new(g, SonarConfig::default()).unwrap();
    /// let route = Route::new(Cell::new(0, 0), Cell::new(9, 0));
    /// let r = Restarts { per_route: 50, placement: RestartPlacement::Uniform, beta: None, face_goal: false };
    /// let starts = r.sample(&world, &route, 3).unwrap();
    /// assert_eq!(starts.len(), 50);
    /// assert!(starts.iter().all(|s| s.goal == route.goal && s.start.y < 5 && s.start != route.goal));
    /// assert!(starts.iter().all(|s| s.heading.is_some()));
    /// assert_eq!(starts, r.sample(&world, &route, 3).unwrap()); // seeded
    /// ```
    pub fn sample(&self, world: &World, route: &Route, seed: u64) -> Result<Vec<Route>> {
        let field = &world.goal(route.goal)?.field;
        let (gx, gy) = (route.goal.x as f64, route.goal.y as f64);
        let mut cells = Vec::new();
        let mut weights = Vec::new();
        for cell in world.grid().iter_cells() {
            if cell == route.goal {
                continue;
            }
            let Some(cost) = field.cost(cell) else { continue };
            let w = match self.placement {
                RestartPlacement::Uniform => 1.0,
                RestartPlacement::Detour => (cost - octile(cell.x as f64 - gx, cell.y as f64 - gy)).max(0.0),
            };
            cells.push(cell);
            weights.push(w);
        }
        if cells.is_empty() {
            return Ok(Vec::new());
        }
        if weights.iter().all(|&w| w <= 1e-9) {
            weights.iter_mut().for_each(|w| *w = 1.0);
        }
        let mut cumulative = Vec::with_capacity(weights.len());
        let mut total = 0.0;
        for w in &weights {
            total += if *w > 1e-9 { *w } else { 0.0 };
            cumulative.push(total);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        Ok((0..self.per_route)
            .map(|_| {
                let x = rng.random_range(0.0..total);
                let i = cumulative.partition_point(|&c| c <= x).min(cells.len() - 1);
                let heading = Heading::ALL[rng.random_range(0..8)];
                Route { start: cells[i], goal: route.goal, heading: (!self.face_goal).then_some(heading) }
            })
            .collect())
    }

    /// The restart routes of every route of `sources` (see [`Restarts::sample`]), one list per
    /// source; the draws of source `s`, route `r` are seeded by `seed`, `s` and `r`.
    pub fn routes(&self, sources: &[DemoSource<'_>], seed: u64) -> Result<Vec<Vec<Route>>> {
        sources
            .par_iter()
            .enumerate()
            .map(|(s, src)| {
                let source_seed = derive_seed(seed, s as u64);
                let mut out = Vec::with_capacity(src.routes.len() * self.per_route);
                for (r, route) in src.routes.iter().enumerate() {
                    out.extend(self.sample(src.world, route, derive_seed(source_seed, r as u64))?);
                }
                Ok(out)
            })
            .collect()
    }
}

/// The octile distance of an offset: the optimal path length on an empty 8-connected grid.
fn octile(dx: f64, dy: f64) -> f64 {
    let (a, b) = (dx.abs().max(dy.abs()), dx.abs().min(dy.abs()));
    a - b + b * std::f64::consts::SQRT_2
}

/// Where an aggregated row came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowOrigin {
    /// The round whose rollouts visited the state (0 = the expert's demonstrations).
    pub round: usize,
    /// The true pose of the robot in that state.
    pub pose: Pose,
    /// Whether the expert had taken over the episode ([`DaggerConfig::takeover`]) before this
    /// state: the state lies on the expert's way out of a learner's cycle or near-collision.
    pub after_takeover: bool,
    /// Whether the row comes from an exploration restart ([`DaggerConfig::restarts`]); its `route`
    /// then indexes the map's restart routes ([`Restarts::routes`]), not the map's routes.
    pub restart: bool,
}

/// The aggregated data: rows (features + expert label) and, for each row, where it came from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Aggregate {
    /// Every labelled state so far, round by round, in source/route/step order within a round.
    pub rows: Vec<DemoRow>,
    /// `origins[k]` describes `rows[k]`.
    pub origins: Vec<RowOrigin>,
}

/// What one round did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RoundRecord {
    /// Round index (0 = behaviour cloning).
    pub round: usize,
    /// β of the round's rollouts.
    pub beta: f64,
    /// Rows added by this round's rollouts.
    pub new_rows: usize,
    /// Aggregated rows the round's model was trained on.
    pub rows: usize,
    /// Wall time of the rollouts, seconds.
    pub rollout_s: f64,
    /// Wall time of the trainer, seconds.
    pub fit_s: f64,
    /// How the round's training rollouts ended (with the mixture policy).
    pub rollouts: Summary,
    /// The caller's score of the round's model.
    pub validation: Summary,
}

/// The result of [`dagger`].
#[derive(Debug, Clone)]
pub struct DaggerRun<M> {
    /// One record per round, round 0 first.
    pub rounds: Vec<RoundRecord>,
    /// The aggregated data the final model was trained on.
    pub data: Aggregate,
    /// The round-0 (behaviour-cloning) model.
    pub behaviour_cloning: M,
    /// The final round's model.
    pub model: M,
}

/// How a rollout shares the driving between the learner and the expert.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixing {
    /// Probability that the expert drives (a step, or a segment).
    pub beta: f64,
    /// Steps per coin: the coin is flipped at steps 0, `segment`, 2 `segment`, ... and whoever
    /// it picks drives the whole segment. 1 (the classic DAgger mixture) flips it every step;
    /// longer segments let the learner drive several steps in a row, deeper into its own
    /// mistakes, before the expert's coin can end the excursion. 0 counts as 1.
    pub segment: usize,
}

impl Mixing {
    /// The classic mixture: a coin per step with probability `beta` for the expert.
    pub const fn per_step(beta: f64) -> Self {
        Mixing { beta, segment: 1 }
    }
}

/// The learner/expert mixture that drives the rollouts and records every state with the expert's
/// label.
struct Mixture<P> {
    learner: Option<P>,
    beta: f64,
    /// Steps per coin flip ([`Mixing::segment`]).
    segment: usize,
    /// The current segment's coin: whether the expert drives it.
    expert_turn: bool,
    coin: ChaCha8Rng,
    map: String,
    route: usize,
    rows: Vec<DemoRow>,
    poses: Vec<Pose>,
    /// Hand the episode to the expert before a revisit or a collision.
    takeover: bool,
    /// Whether the expert has taken over (then it drives to the end).
    taken_over: bool,
    /// `after_takeover` of each row.
    after: Vec<bool>,
    /// (cell, heading) pairs visited so far, when `takeover` is on.
    seen: std::collections::HashSet<Pose>,
}

impl<P: Policy> Policy for Mixture<P> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        let expert = ctx.goal.field.expert_action(ctx.pose);
        if self.takeover && !self.taken_over && !self.seen.insert(ctx.pose) {
            // Back in a (cell, heading) of this episode: a memoryless learner would cycle.
            self.taken_over = true;
        }
        if let Some(a) = expert {
            self.rows.push(DemoRow {
                map: self.map.clone(),
                route: self.route,
                step: ctx.step,
                features: ctx.observation.0,
                memory: Some(ctx.memory),
                action: a,
            });
            self.poses.push(ctx.pose);
            self.after.push(self.taken_over);
        }
        let expert_action = expert.unwrap_or(Action::Forward);
        if self.taken_over {
            return expert_action;
        }
        let use_expert = match &self.learner {
            None => true,
            Some(_) if self.beta >= 1.0 => true,
            Some(_) if self.beta <= 0.0 => false,
            Some(_) => {
                if ctx.step % self.segment == 0 {
                    self.expert_turn = self.coin.random_bool(self.beta);
                }
                self.expert_turn
            }
        };
        match (&mut self.learner, use_expert) {
            (Some(l), false) => {
                let a = l.act(ctx);
                if self.takeover && matches!(step(ctx.world.grid(), ctx.pose, a), StepOutcome::Collision) {
                    self.taken_over = true;
                    expert_action
                } else {
                    a
                }
            }
            _ => expert_action,
        }
    }

    fn reset(&mut self, route: &Route) {
        if let Some(l) = &mut self.learner {
            l.reset(route);
        }
    }

    fn is_deterministic(&self) -> bool {
        match &self.learner {
            None => true,
            // With takeover the action depends on the episode's history.
            Some(_) if self.takeover => false,
            Some(l) if self.beta <= 0.0 => l.is_deterministic(),
            Some(_) => self.beta >= 1.0,
        }
    }
}

/// The labelled states of [`rollouts`]: rows (in source, route, step order) and, for each, where
/// it came from (the `round` field is left 0 for the caller to set), and how the episodes ended.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rollouts {
    /// The visited states with the expert's labels.
    pub rows: Vec<DemoRow>,
    /// `origins[k]` describes `rows[k]`.
    pub origins: Vec<RowOrigin>,
    /// One outcome per route.
    pub outcomes: Vec<Outcome>,
}

/// Drives every route of `sources` with the mixture of `learner` (none = the expert alone) and the
/// expert ([`Mixing`]: at probability β, per step or per segment), with expert takeover ([`DaggerConfig::takeover`]) when
/// `takeover` is set; returns the labelled states and how the episodes ended.
///
/// Errors when a route's goal is unreachable from its start or the episode runner fails.
pub fn rollouts<'p>(
    sources: &[DemoSource<'_>],
    learner: Option<&(dyn Fn() -> Box<dyn Policy + 'p> + Sync)>,
    mixing: Mixing,
    takeover: bool,
    episode: &EpisodeConfig,
    seed: u64,
) -> Result<Rollouts> {
    let jobs: Vec<(usize, usize)> =
        sources.iter().enumerate().flat_map(|(s, src)| (0..src.routes.len()).map(move |r| (s, r))).collect();
    type PerRoute = (Vec<DemoRow>, Vec<Pose>, Vec<bool>, Outcome);
    let per_route: Vec<PerRoute> = jobs
        .par_iter()
        .enumerate()
        .map(|(j, &(s, r))| {
            let src = &sources[s];
            let route = &src.routes[r];
            let goal = src.world.goal(route.goal)?;
            if goal.field.steps(route.start).is_none() {
                return Err(Error::Invalid(format!(
                    "map {} route {r}: goal ({}, {}) unreachable from ({}, {})",
                    src.map, route.goal.x, route.goal.y, route.start.x, route.start.y
                )));
            }
            let job_seed = derive_seed(seed, j as u64);
            let mut mixture = Mixture {
                learner: learner.map(|f| f()),
                beta: mixing.beta,
                segment: mixing.segment.max(1),
                expert_turn: true,
                coin: ChaCha8Rng::seed_from_u64(job_seed),
                map: src.map.to_string(),
                route: r,
                rows: Vec::new(),
                poses: Vec::new(),
                takeover: takeover && learner.is_some(),
                taken_over: false,
                after: Vec::new(),
                seen: Default::default(),
            };
            let result =
                run_episode(src.world, route, &mut mixture, episode, derive_seed(episode.seed, job_seed))?;
            Ok((mixture.rows, mixture.poses, mixture.after, result.outcome))
        })
        .collect::<Result<_>>()?;
    let mut out = Rollouts::default();
    for (r, p, a, o) in per_route {
        out.rows.extend(r);
        out.origins.extend(p.into_iter().zip(a).map(|(pose, after_takeover)| RowOrigin {
            round: 0,
            pose,
            after_takeover,
            restart: false,
        }));
        out.outcomes.push(o);
    }
    Ok(out)
}

/// Seed stream of the restart rollouts within a round (apart from the routes' job indices' use of
/// the round seed).
const RESTART_STREAM: u64 = 0x5245_5354;

/// The exploration-restart rollouts of one round on `sources` ([`DaggerConfig::restarts`]):
/// draws the restart routes ([`Restarts::routes`], from `seed`) and drives them like
/// [`rollouts`] (from another seed derived from `seed`); every origin has `restart` set.
pub fn restart_rollouts<'p>(
    sources: &[DemoSource<'_>],
    restarts: &Restarts,
    learner: &(dyn Fn() -> Box<dyn Policy + 'p> + Sync),
    mixing: Mixing,
    takeover: bool,
    episode: &EpisodeConfig,
    seed: u64,
) -> Result<Rollouts> {
    restarts.check()?;
    let routes = restarts.routes(sources, derive_seed(seed, 0))?;
    let restart_sources: Vec<DemoSource> = sources
        .iter()
        .zip(&routes)
        .map(|(src, routes)| DemoSource { map: src.map, world: src.world, routes })
        .collect();
    let mut out = rollouts(&restart_sources, Some(learner), mixing, takeover, episode, derive_seed(seed, 1))?;
    out.origins.iter_mut().for_each(|o| o.restart = true);
    Ok(out)
}

/// Runs DAgger on the training routes `sources`.
///
/// * `train(rows)` fits a model on the aggregated rows (called once per round, on all rows so
///   far);
/// * `policy(model)` makes a fresh (boxed) policy from a model (called once per rollout episode,
///   from several threads);
/// * `validate(round, model)` scores a round's model, e.g. by [`crate::episode::evaluate`] on a
///   validation set.
///
/// ```
/// use lfdnav_core::dagger::{dagger, BetaSchedule, DaggerConfig};
/// use lfdnav_core::demos::DemoSource;
/// use lfdnav_core::episode::{ExpertPolicy, Summary};
/// use lfdnav_core::{Action, Cell, OccupancyGrid, Route, SonarConfig, World};
/// // A "model" that is just the number of rows it saw, and a policy that always goes forward.
/// struct Forward;
/// impl lfdnav_core::Policy for Forward {
///     fn act(&mut self, _: &lfdnav_core::StepContext<'_>) -> Action { Action::Forward }
/// }
/// let world = World::new(OccupancyGrid::new(12, 12), SonarConfig::default()).unwrap();
/// let routes = [Route::new(Cell::new(1, 1), Cell::new(10, 1)), Route::new(Cell::new(1, 1), Cell::new(10, 10))];
/// let sources = [DemoSource { map: "open", world: &world, routes: &routes }];
/// let config = DaggerConfig { iterations: 2, beta: BetaSchedule::Constant(0.0), ..DaggerConfig::default() };
/// let run = dagger(&sources, &config, |rows| Ok::<_, lfdnav_core::Error>(rows.len()), |_| Box::new(Forward),
///     |_, _| Ok(Summary::from_results(&[]))).unwrap();
/// assert_eq!(run.rounds.len(), 3);
/// assert_eq!(run.behaviour_cloning, 9 + 9); // the expert's two optimal paths
/// assert!(run.model > run.behaviour_cloning); // learner-visited states were added
/// assert!(run.rounds.windows(2).all(|w| w[1].rows > w[0].rows));
/// ```
pub fn dagger<M, E, T, F, V>(
    sources: &[DemoSource<'_>],
    config: &DaggerConfig,
    mut train: T,
    policy: F,
    mut validate: V,
) -> std::result::Result<DaggerRun<M>, E>
where
    M: Clone + Sync,
    E: From<Error>,
    T: FnMut(&[DemoRow]) -> std::result::Result<M, E>,
    F: for<'m> Fn(&'m M) -> Box<dyn Policy + 'm> + Sync,
    V: FnMut(usize, &M) -> std::result::Result<Summary, E>,
{
    config.beta.check()?;
    if let Some(r) = &config.restarts {
        r.check()?;
    }
    let mut data = Aggregate::default();
    let mut rounds = Vec::with_capacity(config.iterations + 1);
    let mut current: Option<M> = None;
    let mut behaviour_cloning: Option<M> = None;
    for round in 0..=config.iterations {
        let beta = config.beta.beta(round, config.iterations);
        let t0 = Instant::now();
        let round_seed = derive_seed(config.seed, round as u64);
        let done = match &current {
            None => {
                let clean = EpisodeConfig { slip: 0.0, noise_sigma: Some(0.0), ..config.episode };
                rollouts(sources, None, Mixing::per_step(1.0), false, &clean, round_seed)?
            }
            Some(m) => {
                let make = || policy(m);
                let mixing = |beta| Mixing { beta, segment: config.segment };
                let fresh = match &config.fresh_maps {
                    None => Vec::new(),
                    Some(fresh) => {
                        let sonar =
                            sources.first().map_or_else(SonarConfig::default, |s| *s.world.sonar_config());
                        fresh.generate(config.seed, round, sonar)?
                    }
                };
                let fresh_sources: Vec<DemoSource> = fresh
                    .iter()
                    .map(|(name, world, routes)| DemoSource { map: name, world, routes })
                    .collect();
                let active = if config.fresh_maps.is_some() { &fresh_sources[..] } else { sources };
                let mut done = rollouts(
                    active,
                    Some(&make),
                    mixing(beta),
                    config.takeover,
                    &config.episode,
                    round_seed,
                )?;
                if let Some(restarts) = &config.restarts {
                    let restart_seed = derive_seed(round_seed, RESTART_STREAM);
                    let extra = restart_rollouts(
                        active,
                        restarts,
                        &make,
                        mixing(restarts.beta.unwrap_or(beta)),
                        config.takeover,
                        &config.episode,
                        restart_seed,
                    )?;
                    done.rows.extend(extra.rows);
                    done.origins.extend(extra.origins);
                    done.outcomes.extend(extra.outcomes);
                }
                done
            }
        };
        let rollout_s = t0.elapsed().as_secs_f64();
        let new_rows = done.rows.len();
        let outcomes = done.outcomes;
        data.origins.extend(done.origins.into_iter().map(|o| RowOrigin { round, ..o }));
        data.rows.extend(done.rows);
        let t1 = Instant::now();
        let model = train(&data.rows)?;
        let fit_s = t1.elapsed().as_secs_f64();
        let validation = validate(round, &model)?;
        rounds.push(RoundRecord {
            round,
            beta,
            new_rows,
            rows: data.rows.len(),
            rollout_s,
            fit_s,
            rollouts: Summary::from_outcomes(&outcomes),
            validation,
        });
        if round == 0 {
            behaviour_cloning = Some(model.clone());
        }
        current = Some(model);
    }
    let model = current.ok_or_else(|| Error::Invalid("DAgger ran no round".into()))?;
    let behaviour_cloning = behaviour_cloning.unwrap_or_else(|| model.clone());
    Ok(DaggerRun { rounds, data, behaviour_cloning, model })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demos::expert_demonstrations;
    use crate::grid::{Cell, OccupancyGrid};
    use crate::sonar::SonarConfig;
    use crate::world::World;
    use std::collections::{HashMap, HashSet};

    /// A crude "learned" policy: a lookup table from a coarse key of the observation (goal
    /// region, goal sensor, front sonar rounded down) to the majority label seen for it, forward
    /// for anything unseen. Deterministic and memoryless like a tree ensemble, and — since many
    /// states share a key — it makes mistakes that lead it off the expert's paths.
    #[derive(Clone, Debug)]
    struct Lookup(HashMap<[u32; 3], Action>);

    fn key(f: &[f32; 11]) -> [u32; 3] {
        [f[8] as u32, f[9] as u32, f[0].floor() as u32]
    }

    fn fit(rows: &[DemoRow]) -> Result<Lookup> {
        let mut votes: HashMap<[u32; 3], [usize; 8]> = HashMap::new();
        for r in rows {
            votes.entry(key(&r.features)).or_default()[r.action.index()] += 1;
        }
        let table = votes
            .into_iter()
            .map(|(k, v)| {
                let best = (0..8).max_by_key(|&a| (v[a], std::cmp::Reverse(a))).unwrap();
                (k, Action::ALL[best])
            })
            .collect();
        Ok(Lookup(table))
    }

    struct LookupPolicy<'a>(&'a Lookup);
    impl Policy for LookupPolicy<'_> {
        fn act(&mut self, ctx: &StepContext<'_>) -> Action {
            *self.0 .0.get(&key(&ctx.observation.0)).unwrap_or(&Action::Forward)
        }
    }

    /// Maps "a" and "b" of `ws`, each with the routes `rs`.
    fn sources<'a>(ws: &'a [World], rs: &'a [Route]) -> Vec<DemoSource<'a>> {
        ws.iter().zip(["a", "b"]).map(|(w, m)| DemoSource { map: m, world: w, routes: rs }).collect()
    }

    /// DAgger with the lookup learner and no validation.
    fn run_lookup(sources: &[DemoSource<'_>], config: &DaggerConfig) -> DaggerRun<Lookup> {
        dagger(
            sources,
            config,
            fit,
            |m| Box::new(LookupPolicy(m)),
            |_, _| Ok::<_, Error>(Summary::from_results(&[])),
        )
        .unwrap()
    }

    fn worlds() -> Vec<World> {
        (0..2)
            .map(|i| {
                let mut g = OccupancyGrid::new(24, 24);
                g.fill_rect(8 + i, 3, 9 + i, 17, true);
                g.fill_rect(14, 8 + 2 * i, 20, 9 + 2 * i, true);
                g.fill_rect(3, 12, 5, 14, true);
                World::new(g, SonarConfig::default()).unwrap()
            })
            .collect()
    }

    fn routes() -> Vec<Route> {
        vec![
            Route::new(Cell::new(1, 1), Cell::new(22, 22)),
            Route::new(Cell::new(22, 1), Cell::new(2, 21)),
            Route::new(Cell::new(12, 20), Cell::new(16, 2)),
        ]
    }

    /// A memory learner: at the first step it backs up, and after backing up onto a new cell it
    /// backs up again (returning to a cell it has been in); otherwise the lookup's answer.
    fn memory_policy(m: &Lookup) -> Box<dyn Policy + '_> {
        use crate::memory::{FeaturePolicy, FeatureSet};
        Box::new(FeaturePolicy::new(FeatureSet::Memory, move |row: &[f32]| {
            let f: [f32; 11] = row[..11].try_into().unwrap();
            let (prev, visits) = (row[11], row[12]);
            if prev == 8.0 || (prev == Action::Back.index() as f32 && visits == 0.0) {
                Action::Back
            } else {
                *m.0.get(&key(&f)).unwrap_or(&Action::Forward)
            }
        }))
    }

    #[test]
    fn memory_rows_hold_true_history_and_optimal_labels() {
        let ws = worlds();
        let rs = routes();
        let srcs = sources(&ws, &rs);
        let config = DaggerConfig {
            iterations: 3,
            beta: BetaSchedule::Constant(0.2),
            seed: 4,
            ..DaggerConfig::default()
        };
        let r = dagger(&srcs, &config, fit, memory_policy, |_, _| Ok::<_, Error>(Summary::from_results(&[])))
            .unwrap();
        let data = &r.data;
        let mut revisited = 0;
        let mut k = 0;
        while k < data.rows.len() {
            // One episode: consecutive rows of the same round, map and route with rising steps.
            let mut end = k + 1;
            while end < data.rows.len()
                && data.rows[end].step == data.rows[end - 1].step + 1
                && data.rows[end].route == data.rows[k].route
                && data.rows[end].map == data.rows[k].map
                && data.origins[end].round == data.origins[k].round
            {
                end += 1;
            }
            let mut counts: HashMap<Cell, u32> = HashMap::new();
            for i in k..end {
                let (row, o) = (&data.rows[i], &data.origins[i]);
                let m = row.memory.expect("every DAgger row has memory");
                let seen = counts.entry(o.pose.cell).or_default();
                assert_eq!(m.visits, *seen, "row {i}");
                *seen += 1;
                if i == k {
                    assert_eq!(m.prev, None);
                } else {
                    // No slip: the previous returned action turned the previous heading into this one.
                    let turned = Action::turning(data.origins[i - 1].pose.heading, o.pose.heading);
                    assert_eq!(m.prev, Some(turned), "row {i}");
                }
                let world = &ws[if row.map == "a" { 0 } else { 1 }];
                let goal = world.goal(rs[row.route].goal).unwrap();
                assert_eq!(row.action, goal.field.expert_action(o.pose).unwrap());
                if m.visits > 0 {
                    revisited += 1;
                }
            }
            k = end;
        }
        assert!(revisited > 0, "no row with visits > 0");
        assert!(
            r.rounds.iter().skip(1).all(|x| x.rollouts.loops == 0),
            "a memory policy is never loop-detected"
        );
    }

    fn run(seed: u64, beta: BetaSchedule) -> DaggerRun<Lookup> {
        let ws = worlds();
        let rs = routes();
        let srcs = sources(&ws, &rs);
        let config = DaggerConfig { iterations: 3, beta, seed, ..DaggerConfig::default() };
        run_lookup(&srcs, &config)
    }

    #[test]
    fn round_zero_is_the_expert_demonstration() {
        let ws = worlds();
        let rs = routes();
        let srcs = sources(&ws, &rs);
        let demos = expert_demonstrations(&srcs).unwrap();
        let r = run(1, BetaSchedule::Exponential(0.5));
        let n0 = r.rounds[0].rows;
        assert_eq!(n0, demos.len());
        assert_eq!(&r.data.rows[..n0], &demos[..]);
        assert_eq!(r.rounds[0].beta, 1.0);
        assert_eq!(r.rounds[0].rollouts.successes, 6);
    }

    #[test]
    fn aggregate_grows_with_learner_states_labelled_optimally() {
        let ws = worlds();
        let rs = routes();
        let r = run(2, BetaSchedule::Constant(0.3));
        assert_eq!(r.rounds.len(), 4);
        assert!(r.rounds.windows(2).all(|w| w[1].rows > w[0].rows && w[1].new_rows > 0));
        assert_eq!(r.rounds.last().unwrap().rows, r.data.rows.len());
        assert_eq!(r.data.rows.len(), r.data.origins.len());
        // States on the expert's paths.
        let expert: HashSet<(String, usize, Pose)> = r
            .data
            .rows
            .iter()
            .zip(&r.data.origins)
            .filter(|(_, o)| o.round == 0)
            .map(|(row, o)| (row.map.clone(), row.route, o.pose))
            .collect();
        let mut off_path = 0;
        for (row, o) in r.data.rows.iter().zip(&r.data.origins) {
            let world = &ws[if row.map == "a" { 0 } else { 1 }];
            let goal = world.goal(rs[row.route].goal).unwrap();
            // The label is the cost-to-go field's optimal action, and the features are the pose's.
            let a = goal.field.expert_action(o.pose).unwrap();
            assert_eq!(row.action, a);
            assert_eq!(row.features, world.observe(o.pose, goal).0);
            // The labelled action starts an optimal path: cost(here) = step + cost(next).
            if let crate::robot::StepOutcome::Moved { pose, length } =
                crate::robot::step(world.grid(), o.pose, a)
            {
                let (c0, c1) = (goal.field.cost(o.pose.cell).unwrap(), goal.field.cost(pose.cell).unwrap());
                assert!((c0 - length - c1).abs() < 1e-9);
            } else {
                panic!("expert label collides at {:?}", o.pose);
            }
            if o.round > 0 && !expert.contains(&(row.map.clone(), row.route, o.pose)) {
                off_path += 1;
            }
        }
        assert!(off_path > 0, "no learner-visited state off the expert's paths");
    }

    #[test]
    fn same_seed_same_data_any_thread_count() {
        let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
        let a = pool(1).install(|| run(7, BetaSchedule::Linear));
        let b = pool(2).install(|| run(7, BetaSchedule::Linear));
        assert_eq!(a.data, b.data);
        let c = run(8, BetaSchedule::Linear);
        assert_ne!(a.data, c.data, "a different seed should change the mixture's coins");
    }

    /// DAgger with the lookup learner, β = 0.5 and seed 4, rolling out on `fresh` maps.
    fn run_fresh(fresh: FreshMaps, iterations: usize) -> DaggerRun<Lookup> {
        let ws = worlds();
        let rs = routes();
        let config = DaggerConfig {
            iterations,
            beta: BetaSchedule::Constant(0.5),
            seed: 4,
            fresh_maps: Some(fresh),
            ..DaggerConfig::default()
        };
        run_lookup(&sources(&ws, &rs), &config)
    }

    /// Asserts that every row of `data` on map `name` is the expert's label and the observation
    /// at its pose on `world`; returns how many rows there were.
    fn assert_expert_labels(data: &Aggregate, name: &str, world: &World, routes: &[Route]) -> usize {
        let mut checked = 0;
        for (row, o) in data.rows.iter().zip(&data.origins).filter(|(row, _)| row.map == name) {
            let goal = world.goal(routes[row.route].goal).unwrap();
            assert_eq!(Some(row.action), goal.field.expert_action(o.pose));
            assert_eq!(row.features, world.observe(o.pose, goal).0);
            checked += 1;
        }
        checked
    }

    #[test]
    fn fresh_maps_are_new_every_round_and_labelled_optimally() {
        let fresh = FreshMaps { maps_per_category: 1, routes_per_map: 2, narrow_maps: 0 };
        let r = run_fresh(fresh, 2);
        // Round 0 on the given routes; rounds 1 and 2 each on 3 new maps x 2 routes.
        assert_eq!(r.rounds[1].rollouts.episodes, 6);
        assert_eq!(r.rounds[2].rollouts.episodes, 6);
        for (row, o) in r.data.rows.iter().zip(&r.data.origins) {
            if o.round == 0 {
                assert!(row.map == "a" || row.map == "b");
                continue;
            }
            assert!(row.map.starts_with(&format!("fresh{}_", o.round)), "{}", row.map);
        }
        // The rows of a round are the expert's labels on those maps (regenerated here).
        let maps = fresh.generate(4, 2, SonarConfig::default()).unwrap();
        let (name, world, routes) = &maps[0];
        assert!(assert_expert_labels(&r.data, name, world, routes) > 0);
        // Round 1 and round 2 maps differ.
        let other = fresh.generate(4, 1, SonarConfig::default()).unwrap();
        assert_ne!(other[0].1.grid(), world.grid());
    }

    #[test]
    fn narrow_fresh_maps_are_driven_and_labelled_optimally() {
        let fresh = FreshMaps { maps_per_category: 1, routes_per_map: 2, narrow_maps: 2 };
        let r = run_fresh(fresh, 1);
        // 3 shipped-style maps and 2 narrow maps, 2 routes each.
        assert_eq!(r.rounds[1].rollouts.episodes, 10);
        let maps = fresh.generate(4, 1, SonarConfig::default()).unwrap();
        assert_eq!(maps.len(), 5);
        for (name, world, routes) in &maps[3..] {
            assert!(name.starts_with("fresh1_narrow_"), "{name}");
            assert!(crate::narrow::narrow_cells(world.grid()) >= 20, "{name}");
            assert!(assert_expert_labels(&r.data, name, world, routes) > 0, "{name} was not driven");
        }
        // Same seed, same maps for any thread count; the shipped-style maps do not move.
        let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
        let one = pool(1).install(|| fresh.generate(4, 1, SonarConfig::default()).unwrap());
        let grids = |m: &[(String, World, Vec<Route>)]| -> Vec<(String, OccupancyGrid, Vec<Route>)> {
            m.iter().map(|(n, w, r)| (n.clone(), w.grid().clone(), r.clone())).collect()
        };
        assert_eq!(grids(&one), grids(&maps));
        let plain = FreshMaps { narrow_maps: 0, ..fresh }.generate(4, 1, SonarConfig::default()).unwrap();
        assert_eq!(grids(&plain), grids(&maps[..3]));
    }

    /// A learner that always takes the same action.
    struct Always(Action);
    impl Policy for Always {
        fn act(&mut self, _: &StepContext<'_>) -> Action {
            self.0
        }
    }

    fn open_world() -> World {
        let mut g = OccupancyGrid::new(24, 24);
        g.fill_rect(10, 0, 10, 15, true);
        World::new(g, SonarConfig::default()).unwrap()
    }

    /// Checks that rows are labelled optimally, and that from the first after-takeover row on the
    /// poses follow an optimal path to the goal (cost falls by each step's length).
    fn check_expert_tail(world: &World, route: &Route, r: &Rollouts, from: usize) {
        let goal = world.goal(route.goal).unwrap();
        for (row, o) in r.rows.iter().zip(&r.origins) {
            assert_eq!(Some(row.action), goal.field.expert_action(o.pose));
            assert_eq!(row.features, world.observe(o.pose, goal).0);
        }
        for (k, o) in r.origins.iter().enumerate() {
            assert_eq!(o.after_takeover, k >= from, "row {k}");
        }
        for w in r.origins[from..].windows(2) {
            let (c0, c1) =
                (goal.field.cost(w[0].pose.cell).unwrap(), goal.field.cost(w[1].pose.cell).unwrap());
            assert!(c1 < c0, "not the expert's path after takeover: {:?} -> {:?}", w[0].pose, w[1].pose);
        }
        let last = r.origins.last().unwrap().pose;
        assert_eq!(goal.field.steps(last.cell), Some(1), "the last row is one step before the goal");
    }

    /// The rollouts of `route` by a learner that always takes `action` (β = 0), without and with
    /// expert takeover.
    fn without_and_with_takeover(
        world: &World,
        route: Route,
        action: Action,
        seed: u64,
    ) -> (Rollouts, Rollouts) {
        let routes = [route];
        let srcs = [DemoSource { map: "o", world, routes: &routes }];
        let make = || -> Box<dyn Policy> { Box::new(Always(action)) };
        let episode = EpisodeConfig::default();
        let run =
            |takeover| rollouts(&srcs, Some(&make), Mixing::per_step(0.0), takeover, &episode, seed).unwrap();
        (run(false), run(true))
    }

    #[test]
    fn takeover_labels_the_learners_cycle_and_the_way_out() {
        let world = open_world();
        let routes = [Route::new(Cell::new(4, 20), Cell::new(20, 4))];
        // Without takeover the learner's 4-step square is detected as a loop and ends the rollout.
        let (plain, r) = without_and_with_takeover(&world, routes[0], Action::Left90, 3);
        assert_eq!(plain.outcomes, vec![Outcome::Loop]);
        assert_eq!(plain.rows.len(), 4);
        assert!(plain.origins.iter().all(|o| !o.after_takeover));
        // With takeover: the same 4 learner states, then the revisited start pose and the expert's
        // path from it to the goal.
        assert_eq!(r.outcomes, vec![Outcome::Success]);
        assert_eq!(&r.rows[..4], &plain.rows[..]);
        let cycle: HashSet<Pose> = r.origins[..4].iter().map(|o| o.pose).collect();
        assert_eq!(cycle.len(), 4, "four distinct learner-visited states");
        assert_eq!(r.origins[4].pose, r.origins[0].pose, "takeover at the first revisit");
        assert!(r.rows.len() > 4 + 10);
        check_expert_tail(&world, &routes[0], &r, 4);
    }

    #[test]
    fn takeover_replaces_a_colliding_action() {
        let world = open_world();
        // Heading east, straight into the wall at x = 10.
        let routes = [Route::new(Cell::new(7, 5), Cell::new(14, 5))];
        let (plain, r) = without_and_with_takeover(&world, routes[0], Action::Forward, 0);
        assert_eq!(plain.outcomes, vec![Outcome::Collision]);
        // (7,5), (8,5) and (9,5), the state it collided from.
        assert_eq!(plain.rows.len(), 3);
        assert_eq!(r.outcomes, vec![Outcome::Success]);
        assert_eq!(&r.rows[..3], &plain.rows[..]);
        // The state the learner would have collided from is still its own; the expert drives on.
        assert_eq!(r.origins[2].pose.cell, Cell::new(9, 5));
        check_expert_tail(&world, &routes[0], &r, 3);
        // The expert alone never takes over.
        let srcs = [DemoSource { map: "o", world: &world, routes: &routes }];
        let e = rollouts(&srcs, None, Mixing::per_step(0.0), true, &EpisodeConfig::default(), 0).unwrap();
        assert!(e.origins.iter().all(|o| !o.after_takeover));
        assert_eq!(e.outcomes, vec![Outcome::Success]);
    }

    #[test]
    fn dagger_with_takeover_has_no_failed_rollouts() {
        let ws = worlds();
        let rs = routes();
        let srcs = sources(&ws, &rs);
        let config = DaggerConfig {
            iterations: 2,
            beta: BetaSchedule::Constant(0.0),
            takeover: true,
            ..DaggerConfig::default()
        };
        let r = run_lookup(&srcs, &config);
        for round in &r.rounds[1..] {
            assert_eq!(round.rollouts.successes, round.rollouts.episodes, "{round:?}");
        }
        let taken = r.data.origins.iter().filter(|o| o.after_takeover).count();
        assert!(taken > 0, "the lookup learner fails somewhere, so the expert takes over");
        assert!(r.data.origins.iter().all(|o| o.round > 0 || !o.after_takeover));
    }

    fn restart_run(seed: u64, restarts: Restarts) -> (DaggerRun<Lookup>, Vec<World>, Vec<Route>) {
        let ws = worlds();
        let rs = routes();
        let srcs = sources(&ws, &rs);
        let config = DaggerConfig {
            iterations: 2,
            beta: BetaSchedule::Constant(0.5),
            seed,
            restarts: Some(restarts),
            ..DaggerConfig::default()
        };
        let r = run_lookup(&srcs, &config);
        (r, ws, rs)
    }

    #[test]
    fn restarts_label_learner_states_from_random_poses_optimally() {
        let restarts =
            Restarts { per_route: 4, placement: RestartPlacement::Uniform, beta: None, face_goal: false };
        let (r, ws, rs) = restart_run(5, restarts);
        let srcs = sources(&ws, &rs);
        assert!(r.data.origins.iter().all(|o| o.round > 0 || !o.restart), "no restarts in round 0");
        for round in 1..=2 {
            // The restart routes of this round, drawn again from the documented seeds.
            let restart_seed = derive_seed(derive_seed(5, round as u64), RESTART_STREAM);
            let drawn = restarts.routes(&srcs, derive_seed(restart_seed, 0)).unwrap();
            assert_eq!(drawn.iter().map(Vec::len).sum::<usize>(), 2 * 3 * 4);
            // 6 normal episodes and 24 restart episodes.
            assert_eq!(r.rounds[round].rollouts.episodes, 6 + 24);
            let rows: Vec<(&DemoRow, &RowOrigin)> = r
                .data
                .rows
                .iter()
                .zip(&r.data.origins)
                .filter(|(_, o)| o.round == round && o.restart)
                .collect();
            assert!(!rows.is_empty());
            let mut starts = 0;
            for (row, o) in &rows {
                let m = if row.map == "a" { 0 } else { 1 };
                let route = drawn[m][row.route];
                let goal = ws[m].goal(route.goal).unwrap();
                assert_eq!(Some(row.action), goal.field.expert_action(o.pose), "the expert's label");
                assert_eq!(row.features, ws[m].observe(o.pose, goal).0);
                if row.step == 0 {
                    assert_eq!(o.pose, ws[m].start_pose(&route));
                    starts += 1;
                }
            }
            assert_eq!(starts, 24, "every restart episode labels its start");
            // Restart starts lie off the routes' starts (a random cell of a 24 x 24 map).
            let route_starts: HashSet<Cell> = rs.iter().map(|x| x.start).collect();
            let off =
                rows.iter().filter(|(row, o)| row.step == 0 && !route_starts.contains(&o.pose.cell)).count();
            assert!(off >= 20, "{off} of 24 restart starts off the routes' starts");
        }
        // Without restarts, round 0 and round 1's route rollouts are the same (same model, same
        // coins); restarts only add rows.
        let ws2 = worlds();
        let sources2 = sources(&ws2, &rs);
        let config = DaggerConfig {
            iterations: 2,
            beta: BetaSchedule::Constant(0.5),
            seed: 5,
            ..DaggerConfig::default()
        };
        let none = run_lookup(&sources2, &config);
        let n1 = none.rounds[0].rows;
        assert_eq!(&none.data.rows[..n1], &r.data.rows[..n1], "round 0 is unchanged");
        let round1 = |d: &Aggregate| -> Vec<DemoRow> {
            d.rows
                .iter()
                .zip(&d.origins)
                .filter(|(_, o)| o.round == 1 && !o.restart)
                .map(|(x, _)| x.clone())
                .collect()
        };
        assert_eq!(round1(&none.data), round1(&r.data));
        assert!(r.rounds[1].new_rows > none.rounds[1].new_rows);
    }

    #[test]
    fn restarts_same_seed_same_data_any_thread_count() {
        let restarts =
            Restarts { per_route: 2, placement: RestartPlacement::Detour, beta: Some(0.2), face_goal: false };
        let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
        let a = pool(1).install(|| restart_run(9, restarts).0);
        let b = pool(2).install(|| restart_run(9, restarts).0);
        assert_eq!(a.data, b.data);
        assert!(a.data.origins.iter().any(|o| o.restart));
        let c = restart_run(10, restarts).0;
        assert_ne!(a.data, c.data);
    }

    #[test]
    fn detour_restarts_start_behind_obstacles() {
        // A wall between the left half and the goal on the right: only cells whose straight
        // route is blocked have a detour.
        let mut g = OccupancyGrid::new(20, 20);
        g.fill_rect(10, 2, 10, 19, true);
        let world = World::new(g, SonarConfig::default()).unwrap();
        let route = Route::new(Cell::new(2, 10), Cell::new(15, 10));
        let goal = world.goal(route.goal).unwrap();
        let r =
            Restarts { per_route: 200, placement: RestartPlacement::Detour, beta: None, face_goal: false };
        let starts = r.sample(&world, &route, 1).unwrap();
        assert_eq!(starts.len(), 200);
        for s in &starts {
            let c = s.start;
            let dx = (c.x - 15) as f64;
            let dy = (c.y - 10) as f64;
            assert!(goal.field.cost(c).unwrap() > octile(dx, dy) + 1e-9, "{c:?} has no detour");
        }
        assert!(starts.iter().all(|s| s.start.x < 10), "the right half is in view of the goal");
        let headings: HashSet<Heading> = starts.iter().map(|s| s.heading.unwrap()).collect();
        assert_eq!(headings.len(), 8);
        // Facing the goal: the same cells, the route's default heading.
        let facing = Restarts { face_goal: true, ..r }.sample(&world, &route, 1).unwrap();
        assert!(facing.iter().zip(&starts).all(|(f, s)| f.start == s.start && f.heading.is_none()));
        // Uniform placement reaches both halves.
        let u = Restarts { placement: RestartPlacement::Uniform, ..r }.sample(&world, &route, 1).unwrap();
        assert!(u.iter().any(|s| s.start.x > 10) && u.iter().any(|s| s.start.x < 10));
        // An open map has no detour anywhere: detour falls back to uniform.
        let open = World::new(OccupancyGrid::new(8, 8), SonarConfig::default()).unwrap();
        let o = r.sample(&open, &Route::new(Cell::new(0, 0), Cell::new(7, 7)), 2).unwrap();
        assert_eq!(o.len(), 200);
        assert!(o.iter().all(|s| s.start != Cell::new(7, 7)));
    }

    #[test]
    fn bad_restarts_are_errors() {
        let ws = worlds();
        let rs = routes();
        let srcs = [DemoSource { map: "a", world: &ws[0], routes: &rs }];
        for (restarts, needle) in [
            (
                Restarts { per_route: 0, placement: RestartPlacement::Uniform, beta: None, face_goal: false },
                "at least 1",
            ),
            (
                Restarts {
                    per_route: 1,
                    placement: RestartPlacement::Uniform,
                    beta: Some(1.5),
                    face_goal: false,
                },
                "0..=1",
            ),
        ] {
            let config = DaggerConfig { restarts: Some(restarts), ..DaggerConfig::default() };
            let e = dagger(
                &srcs,
                &config,
                fit,
                |m| Box::new(LookupPolicy(m)),
                |_, _| Ok::<_, Error>(Summary::from_results(&[])),
            )
            .unwrap_err();
            assert!(e.to_string().contains(needle), "{e}");
        }
        assert!("pockets".parse::<RestartPlacement>().is_err());
        assert_eq!("uniform".parse::<RestartPlacement>().unwrap().to_string(), "uniform");
    }

    /// Counts the blocks of `segment` steps of the episodes in `r` driven only by an always-left-90
    /// learner, only by the expert, and by both (a step of each; ambiguous blocks are not counted).
    fn block_drivers(world: &World, route: &Route, r: &Rollouts, segment: usize) -> [usize; 3] {
        let goal = world.goal(route.goal).unwrap();
        let mut counts = [0; 3];
        let mut k = 0;
        while k < r.rows.len() {
            let mut end = k + 1;
            while end < r.rows.len() && r.rows[end].step == r.rows[end - 1].step + 1 {
                end += 1;
            }
            // The action taken at each step of the episode, from the next row's pose.
            let taken: Vec<(usize, Action, Action)> = (k..end - 1)
                .map(|i| {
                    let (a, b) = (r.origins[i].pose, r.origins[i + 1].pose);
                    assert_eq!(Some(r.rows[i].action), goal.field.expert_action(a));
                    (r.rows[i].step, Action::turning(a.heading, b.heading), r.rows[i].action)
                })
                .collect();
            for block in taken.chunk_by(|a, b| a.0 / segment == b.0 / segment) {
                let learner = block.iter().all(|&(_, a, _)| a == Action::Left90);
                let expert = block.iter().all(|&(_, a, e)| a == e);
                match (learner, expert) {
                    (true, false) => counts[0] += 1,
                    (false, true) => counts[1] += 1,
                    (false, false) => counts[2] += 1,
                    (true, true) => {}
                }
            }
            k = end;
        }
        counts
    }

    #[test]
    fn segments_hand_whole_blocks_of_steps_to_one_driver() {
        let world = open_world();
        let routes = vec![Route::new(Cell::new(4, 20), Cell::new(20, 4)); 8];
        let srcs = [DemoSource { map: "o", world: &world, routes: &routes }];
        let make = || -> Box<dyn Policy> { Box::new(Always(Action::Left90)) };
        let episode = EpisodeConfig::default();
        let r = rollouts(&srcs, Some(&make), Mixing { beta: 0.5, segment: 4 }, false, &episode, 11).unwrap();
        let [learner, expert, both] = block_drivers(&world, &routes[0], &r, 4);
        assert!(learner > 0 && expert > 0, "{learner} / {expert}");
        assert_eq!(both, 0, "a block of 4 steps driven by both");
        // With a coin per step, blocks of 4 steps do mix drivers.
        let a = rollouts(&srcs, Some(&make), Mixing::per_step(0.5), false, &episode, 11).unwrap();
        assert!(block_drivers(&world, &routes[0], &a, 4)[2] > 0);
        // Segment 1 is the classic per-step mixture.
        let b = rollouts(&srcs, Some(&make), Mixing { beta: 0.5, segment: 1 }, false, &episode, 11).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn bad_schedule_is_an_error() {
        let ws = worlds();
        let rs = routes();
        let srcs = [DemoSource { map: "a", world: &ws[0], routes: &rs }];
        let config = DaggerConfig { beta: BetaSchedule::Constant(1.5), ..DaggerConfig::default() };
        let e = dagger(
            &srcs,
            &config,
            fit,
            |m| Box::new(LookupPolicy(m)),
            |_, _| Ok::<_, Error>(Summary::from_results(&[])),
        );
        assert!(e.is_err());
    }
}
