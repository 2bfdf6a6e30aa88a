//! Demonstrations: a teacher drives every route of a set of maps, and every state it visits is
//! recorded with its label, the teacher's action there ([`DemoRow::label`]). The teacher is the
//! A\* expert by default; [`DemoOptions::teacher`] may make it the replanner on the sensed map
//! instead ([`crate::teacher`]), which then drives and labels each state with its own action.
//!
//! CSV schema ([`DEMO_HEADER`]), one row per visited state (the goal state itself is not a row,
//! since no action is taken there):
//!
//! ```text
//! map,route,step,d1,d2,d3,d4,d5,d6,d7,d8,gr,dg,dr,prev,visits,action,v1,...,v8,r1,...,r8,u1,...,u8,stall
//! ```
//!
//! `route` is the route's index within its map's route list, `step` the 0-based step index, the
//! 11 features are [`crate::Observation`] in [`crate::FEATURE_NAMES`] order (noise-free), `prev`
//! and `visits` the episode's memory ([`crate::memory::MemoryState::features`]: the previous
//! executed action 0..7, 8 at the first step; earlier visits of the current cell — not among the
//! paper's features, recorded so that [`crate::memory::FeatureSet::Memory`] can be trained on the
//! same file), and `action` the label ([`DemoRow::label`]: the teacher's action, the paper's
//! index 0..7). The columns after `action` are the rest of the memory ([`crate::memory::Recall`]:
//! `v1..v8, r1..r8, u1..u8, stall`, whole numbers), placed last so that the first 17 columns are those of the files written before they existed.
//! Floats are written in Rust's shortest round-trip form, so reading a file back gives
//! bit-identical features.
//!
//! [`read_demos_csv`] finds columns by name. A file written before `prev,visits` existed (15
//! columns) still loads, with [`DemoRow::memory`] `None`: it serves the paper's feature set only.
//! One written before the recall columns existed (17 columns) loads with
//! [`crate::memory::MemoryState::recall`] `None`: it serves the `paper` and `memory` sets;
//! [`crate::memory::FeatureSet::first_missing`] names the column another set would lack.
//!
//! Making the demonstrations is here; their CSV format (writing and reading the schema above) is
//! in `demos/csv.rs`, re-exported here.

mod csv;

use rayon::prelude::*;

use crate::episode::{Driver, Episode, EpisodeConfig, Outcome, StepLimit};
use crate::error::{Error, Result};
use crate::memory::MemoryState;
use crate::observe::GoalSight;
use crate::robot::Action;
use crate::route::Route;
use crate::sonar_noise::SonarNoise;
use crate::teacher::Teacher;
use crate::world::World;

pub use self::csv::{parse_demos_csv, read_demos_csv, write_demos_csv, write_demos_to, DEMO_HEADER};

/// One demonstrated state: where it comes from, the 11 features, the episode's memory and its
/// label, the teacher's action there.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoRow {
    /// Name of the map.
    pub map: String,
    /// Index of the route in the map's route list.
    pub route: usize,
    /// 0-based step index within the route.
    pub step: usize,
    /// The observation `[d1..d8, gr, dg, dr]`.
    pub features: [f32; 11],
    /// The episode's memory in this state (previous action of the driving policy, earlier
    /// visits of the cell, and the rest of [`crate::memory`]); `None` only for rows read from a
    /// file without `prev,visits` (and its recall `None` for a file without `v1..stall`).
    pub memory: Option<MemoryState>,
    /// The label: the teacher's action in this state (the A\* expert's by default, the
    /// replanner's with [`Teacher::Replan`]); the CSV column `action`.
    pub label: Action,
}

/// The routes of one map to demonstrate.
#[derive(Debug, Clone, Copy)]
pub struct DemoSource<'a> {
    /// Map name, written in the `map` column.
    pub map: &'a str,
    /// The map's world.
    pub world: &'a World,
    /// The routes to drive.
    pub routes: &'a [Route],
}

/// The expert's demonstration of one route: every visited state with its action, until the goal.
/// Errors when the goal cannot be reached from the start (or either is outside the map).
/// Stops after `4 × optimal steps + 64` steps at the latest; errors when an action collides.
/// [`demonstrate_route_with`] with [`Teacher::Expert`].
pub fn demonstrate_route(
    map: &str,
    world: &World,
    route_index: usize,
    route: &Route,
) -> Result<Vec<DemoRow>> {
    demonstrate_route_with(map, world, route_index, route, Teacher::Expert)
}

/// The demonstration of one route by `teacher`: the teacher drives from the start, and every
/// visited state is a row labelled with the teacher's action there, until the goal. Errors when
/// the goal cannot be reached from the start (or either is outside the map), when the teacher has
/// no action in a state, or when an action collides. Stops after `4 × optimal steps + 64` steps at
/// the latest (the replanner, which learns the map as it drives, may take more than that).
///
/// ```
/// use lfdnav_core::demos::demonstrate_route_with;
/// use lfdnav_core::teacher::Teacher;
/// use lfdnav_core::{Cell, OccupancyGrid, Route, SonarConfig, World};
/// // A wall across the middle with a gap at the bottom, out of sonar range of the start.
/// let mut g = OccupancyGrid::new(30, 30);
/// g.fill_rect(15, 0, 15, 25, true);
/// let world = World::new(g, SonarConfig::default()).unwrap();
/// let route = Route::new(Cell::new(2, 3), Cell::new(27, 3));
/// let expert = demonstrate_route_with("m", &world, 0, &route, Teacher::Expert).unwrap();
/// let replan = demonstrate_route_with("m", &world, 0, &route, Teacher::Replan).unwrap();
/// // The replanner heads for the wall it does not know yet; the expert goes round it at once.
/// assert!(replan.len() > expert.len());
/// assert_eq!(expert[0].features, replan[0].features);
/// assert_ne!(expert[0].label, replan[0].label);
/// ```
pub fn demonstrate_route_with(
    map: &str,
    world: &World,
    route_index: usize,
    route: &Route,
    teacher: Teacher,
) -> Result<Vec<DemoRow>> {
    demonstrate_route_under(map, world, route_index, route, teacher, SonarNoise::CLEAN, 0)
}

/// [`demonstrate_route_with`] with sonars that err as `noise` does (draws seeded by `seed`): the
/// rows hold the noisy readings the robot would see, and the replanner teacher weighs them on a
/// belief map built for that noise ([`Teacher::labeller_under`]). The episode runs on the one
/// step rule ([`Episode`]). With noise a collision, or a state where the teacher has no action
/// (the belief replanner believes the goal cut off), ends the demonstration (its rows are kept);
/// with clean sonars either is an error, as no teacher collides or loses its way then.
pub fn demonstrate_route_under(
    map: &str,
    world: &World,
    route_index: usize,
    route: &Route,
    teacher: Teacher,
    noise: SonarNoise,
    seed: u64,
) -> Result<Vec<DemoRow>> {
    let options = DemoOptions { teacher, sonar_noise: noise, ..DemoOptions::default() };
    demonstrate_route_seen(map, world, route_index, route, &options, seed)
}

/// [`demonstrate_route_under`] with the teacher, the noise and DG's definition of `options`
/// (its restarts and seed are the caller's), the noise drawn from `seed`.
fn demonstrate_route_seen(
    map: &str,
    world: &World,
    route_index: usize,
    route: &Route,
    options: &DemoOptions,
    seed: u64,
) -> Result<Vec<DemoRow>> {
    let DemoOptions { teacher, sonar_noise: noise, goal_sight, .. } = *options;
    let goal = world.goal(route.goal)?;
    let steps = goal.field.steps(route.start).ok_or_else(|| {
        Error::Invalid(format!(
            "map {map} route {route_index}: goal ({}, {}) unreachable from ({}, {})",
            route.goal.x, route.goal.y, route.start.x, route.start.y
        ))
    })?;
    let config = EpisodeConfig {
        step_limit: StepLimit::Fixed(4 * steps + 64),
        loop_detection: false,
        sonar_noise: noise,
        seed,
        goal_sight,
        ..EpisodeConfig::default()
    };
    let mut episode = Episode::new(world, route, &config, seed, Driver::stochastic())?;
    let mut rows = Vec::with_capacity(steps);
    let mut labeller = teacher.labeller_under(noise)?;
    labeller.reset(route);
    while !episode.is_done() {
        let ctx = episode.context();
        let pose = ctx.pose;
        let Some(action) = labeller.label(&ctx) else {
            if noise.is_clean() {
                return Err(Error::Invalid(format!(
                    "map {map} route {route_index}: no {teacher} action at {pose:?}"
                )));
            }
            break;
        };
        rows.push(DemoRow {
            map: map.to_string(),
            route: route_index,
            step: rows.len(),
            features: ctx.observation.0,
            memory: Some(ctx.memory),
            label: action,
        });
        if episode.step(action)?.outcome == Some(Outcome::Collision) && noise.is_clean() {
            return Err(Error::Invalid(format!("map {map} route {route_index}: collided at {pose:?}")));
        }
    }
    Ok(rows)
}

/// How the teacher's demonstrations are collected ([`teacher_demonstrations`]).
///
/// The paper records the states of the expert's own optimal runs, one per route (the default,
/// `restarts = 0`). With `restarts > 0` each route is also driven by the teacher from that many
/// random poses near its optimal path, so the data holds the states a robot is in after a wrong
/// turn; on the 60-map set this raised TR where noise-injected expert rollouts did not, which is
/// why those were removed (measured: `docs/experiments.md`, "Training set, sensor range, extra
/// expert states").
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct DemoOptions {
    /// Extra teacher runs per route that start from a random pose near the route's optimal path
    /// (a free cell within 2 cells of a random path cell, any of the 8 headings) — the states a
    /// robot is in after a wrong turn, facing walls included.
    pub restarts: usize,
    /// Seed of the restart poses; route `i` of the set uses
    /// [`crate::episode::derive_seed`]`(seed, i)`.
    pub seed: u64,
    /// Who drives every run and labels its states ([`Teacher::Expert`] by default; a file
    /// without the field reads as that).
    #[serde(default)]
    pub teacher: Teacher,
    /// The noise of the sonars the demonstrations are drawn with ([`demonstrate_route_under`];
    /// clean by default, and then not written).
    #[serde(default, skip_serializing_if = "SonarNoise::is_clean")]
    pub sonar_noise: SonarNoise,
    /// How the rows' DG is defined ([`GoalSight`]; the paper's line of sight by default, and
    /// then not written).
    #[serde(default, skip_serializing_if = "GoalSight::is_line")]
    pub goal_sight: GoalSight,
}

/// The most restart runs per route ([`DemoOptions::restarts`]).
pub const MAX_RESTARTS: usize = 10_000;

impl DemoOptions {
    /// Checks the options before any work: at most [`MAX_RESTARTS`] restarts.
    ///
    /// ```
    /// use lfdnav_core::demos::DemoOptions;
    /// assert!(DemoOptions { restarts: 5, ..DemoOptions::default() }.check().is_ok());
    /// let e = DemoOptions { restarts: 1 << 40, ..DemoOptions::default() }.check().unwrap_err().to_string();
    /// assert!(e.starts_with("restarts ") && e.contains("at most 10000"), "{e}");
    /// ```
    pub fn check(&self) -> Result<()> {
        if self.restarts > MAX_RESTARTS {
            return Err(Error::setting(
                "restarts",
                format!("{} is too many: at most {MAX_RESTARTS}", self.restarts),
            ));
        }
        Ok(())
    }
}

/// The demonstrations of every route of every source by [`DemoOptions::teacher`]: each route's
/// clean run, then the restart runs of `options`, every run driven and labelled by that teacher
/// ([`demonstrate_route_with`]). With the default options, the rows of [`expert_demonstrations`].
/// Deterministic for a seed, whatever the number of threads. Fails when `options` do not
/// [`check`](DemoOptions::check).
pub fn teacher_demonstrations(sources: &[DemoSource<'_>], options: &DemoOptions) -> Result<Vec<DemoRow>> {
    options.check()?;
    each_route(sources, |j, src, r| {
        let run_seed = |k: u64| crate::episode::derive_seed(derive_seed_of(options.seed, j), k);
        let mut rows = demonstrate_route_seen(src.map, src.world, r, &src.routes[r], options, run_seed(0))?;
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(
            crate::episode::derive_seed(options.seed, j as u64),
        );
        if options.restarts > 0 {
            let route = &src.routes[r];
            let cells = crate::planning::astar(src.world.grid(), route.start, route.goal)
                .map(|p| p.cells)
                .unwrap_or_default();
            for k in 0..options.restarts {
                if cells.is_empty() {
                    break;
                }
                let mut start = None;
                for _ in 0..32 {
                    use rand::Rng;
                    let c = cells[rng.random_range(0..cells.len())]
                        .offset(rng.random_range(-2..=2), rng.random_range(-2..=2));
                    if c != route.goal && src.world.grid().is_reachable(c, route.goal) {
                        start = Some(c);
                        break;
                    }
                }
                if let Some(c) = start {
                    use rand::Rng;
                    let heading = crate::robot::Heading::new(rng.random_range(0..8)).expect("0..8");
                    let restart = Route { start: c, goal: route.goal, heading: Some(heading) };
                    let seed = run_seed(1 + k as u64);
                    rows.extend(demonstrate_route_seen(src.map, src.world, r, &restart, options, seed)?);
                }
            }
        }
        Ok(rows)
    })
}

/// The rows of every route of every source by `demonstrate` (given the route's job index, its
/// source and its index there), in parallel over routes; rows come out in source order, then
/// route order, whatever the number of threads.
fn each_route<F>(sources: &[DemoSource<'_>], demonstrate: F) -> Result<Vec<DemoRow>>
where
    F: Fn(usize, &DemoSource<'_>, usize) -> Result<Vec<DemoRow>> + Sync,
{
    let jobs: Vec<(usize, usize)> =
        sources.iter().enumerate().flat_map(|(s, src)| (0..src.routes.len()).map(move |r| (s, r))).collect();
    let per_route: Vec<Vec<DemoRow>> = jobs
        .par_iter()
        .enumerate()
        .map(|(j, &(s, r))| demonstrate(j, &sources[s], r))
        .collect::<Result<_>>()?;
    Ok(per_route.into_iter().flatten().collect())
}

/// The seed of the noise draws of route job `j`'s runs (a stream apart from the restart poses').
fn derive_seed_of(seed: u64, j: usize) -> u64 {
    crate::episode::derive_seed(seed ^ DEMO_NOISE_STREAM, j as u64)
}

/// The seed stream of the demonstrations' sonar noise.
const DEMO_NOISE_STREAM: u64 = 0xDE30_5E17;

/// The A\* expert's demonstrations of every route of every source (the paper's: no restarts,
/// clean sonars), in parallel over routes; rows come out in source order, then route order, then
/// step order, whatever the number of threads.
///
/// ```
/// use lfdnav_core::demos::{expert_demonstrations, DemoSource};
/// use lfdnav_core::{Action, Cell, OccupancyGrid, Route, SonarConfig, World};
/// let world = World::new(OccupancyGrid::new(8, 8), SonarConfig::default()).unwrap();
/// let routes = [Route::new(Cell::new(0, 0), Cell::new(5, 0))];
/// let rows = expert_demonstrations(&[DemoSource { map: "open", world: &world, routes: &routes }]).unwrap();
/// assert_eq!(rows.len(), 5);
/// assert!(rows.iter().all(|r| r.label == Action::Forward));
/// assert_eq!(rows[4].features[10], 1.0); // DR one step before the goal
/// ```
pub fn expert_demonstrations(sources: &[DemoSource<'_>]) -> Result<Vec<DemoRow>> {
    each_route(sources, |_, src, r| demonstrate_route(src.map, src.world, r, &src.routes[r]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Cell, OccupancyGrid};
    use crate::sonar::SonarConfig;

    pub(super) fn sample() -> (World, Vec<Route>) {
        let mut g = OccupancyGrid::new(20, 20);
        g.fill_rect(8, 0, 9, 14, true);
        let w = World::new(g, SonarConfig::default()).unwrap();
        let routes = vec![
            Route::new(Cell::new(1, 1), Cell::new(18, 1)),
            Route::new(Cell::new(18, 18), Cell::new(2, 3)),
            Route {
                start: Cell::new(5, 5),
                goal: Cell::new(5, 6),
                heading: Some(crate::Heading::new(2).unwrap()),
            },
        ];
        (w, routes)
    }

    #[test]
    fn demonstrations_under_noise_hold_noisy_readings_and_are_seeded() {
        let (w, routes) = sample();
        let src = [DemoSource { map: "m", world: &w, routes: &routes }];
        let clean = expert_demonstrations(&src).unwrap();
        let noisy = DemoOptions { sonar_noise: SonarNoise::INDOOR, seed: 3, ..DemoOptions::default() };
        let rows = teacher_demonstrations(&src, &noisy).unwrap();
        // The expert plans on the true map: the same states and actions, other readings.
        assert_eq!(rows.len(), clean.len());
        assert!(rows.iter().zip(&clean).all(|(a, b)| a.label == b.label && a.step == b.step));
        assert!(rows.iter().zip(&clean).any(|(a, b)| a.features[..8] != b.features[..8]));
        assert_eq!(rows, teacher_demonstrations(&src, &noisy).unwrap(), "seeded");
        let other = teacher_demonstrations(&src, &DemoOptions { seed: 4, ..noisy }).unwrap();
        assert_ne!(rows, other);
        // The replanner teacher drives on what it senses: its runs change with the noise.
        let replan = DemoOptions { teacher: Teacher::Replan, ..noisy };
        let replan_rows = teacher_demonstrations(&src, &replan).unwrap();
        assert!(!replan_rows.is_empty());
        let replan_clean =
            teacher_demonstrations(&src, &DemoOptions { teacher: Teacher::Replan, ..DemoOptions::default() })
                .unwrap();
        assert_ne!(replan_rows, replan_clean);
    }

    #[test]
    fn extra_rollouts_add_off_path_states_labelled_optimally() {
        let (w, routes) = sample();
        let src = [DemoSource { map: "m", world: &w, routes: &routes }];
        let clean = expert_demonstrations(&src).unwrap();
        let opts = DemoOptions { restarts: 3, seed: 9, ..DemoOptions::default() };
        let more = teacher_demonstrations(&src, &opts).unwrap();
        assert!(more.len() > clean.len());
        assert_eq!(more, teacher_demonstrations(&src, &opts).unwrap(), "seeded");
        let other = teacher_demonstrations(&src, &DemoOptions { seed: 10, ..opts }).unwrap();
        assert_ne!(more, other);
        let on_path: std::collections::HashSet<Vec<u32>> =
            clean.iter().map(|r| r.features.iter().map(|f| f.to_bits()).collect()).collect();
        assert!(more
            .iter()
            .any(|r| !on_path.contains(&r.features.iter().map(|f| f.to_bits()).collect::<Vec<_>>())));
        // No extras by default: exactly the paper's demonstrations.
        assert_eq!(teacher_demonstrations(&src, &DemoOptions::default()).unwrap(), clean);
    }

    #[test]
    fn rows_follow_an_optimal_path() {
        let (w, routes) = sample();
        let rows = expert_demonstrations(&[DemoSource { map: "m", world: &w, routes: &routes }]).unwrap();
        for (r, route) in routes.iter().enumerate() {
            let mine: Vec<&DemoRow> = rows.iter().filter(|x| x.route == r).collect();
            let steps = w.goal(route.goal).unwrap().field.steps(route.start).unwrap();
            assert_eq!(mine.len(), steps);
            assert!(mine.iter().enumerate().all(|(i, x)| x.step == i));
        }
        // Facing North with the goal one cell South: the expert moves back.
        assert_eq!(rows.last().unwrap().label, Action::Back);
        // Row order is source, route, step.
        assert!(rows.windows(2).all(|p| (p[0].route, p[0].step) < (p[1].route, p[1].step)));
    }

    #[test]
    fn unreachable_route_is_an_error() {
        let mut g = OccupancyGrid::new(5, 5);
        g.fill_rect(2, 0, 2, 4, true);
        let w = World::new(g, SonarConfig::default()).unwrap();
        let routes = [Route::new(Cell::new(0, 0), Cell::new(4, 4))];
        let e =
            expert_demonstrations(&[DemoSource { map: "split", world: &w, routes: &routes }]).unwrap_err();
        assert!(e.to_string().contains("split route 0"), "{e}");
    }

    #[test]
    fn demonstrations_record_the_expert_s_own_memory() {
        let (w, routes) = sample();
        let rows = expert_demonstrations(&[DemoSource { map: "m", world: &w, routes: &routes }]).unwrap();
        for (i, r) in rows.iter().enumerate() {
            let m = r.memory.unwrap();
            // An optimal path never re-enters a cell.
            assert_eq!(m.visits, 0);
            if r.step == 0 {
                assert_eq!(m.prev, None);
            } else {
                assert_eq!(m.prev, Some(rows[i - 1].label), "row {i}");
            }
        }
    }
}
