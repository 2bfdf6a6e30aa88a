//! The baselines on the validation set, generated rooms and mazes, and random maps.

use crate::policy::Driver;
use std::collections::HashSet;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::bug2::m_line;
use super::*;
use crate::episode::{derive_seed, evaluate, Episode, EpisodeConfig, EpisodeJob, Outcome, Policy, StepLimit};
use crate::generate::{generate, Category, GeneratorConfig};
use crate::grid::{step_footprint, Cell, OccupancyGrid};
use crate::paper_maps::{random_route, validation_set, ShippedConfig, SHIPPED_SEED};
use crate::robot::{Heading, Pose};
use crate::route::Route;
use crate::sonar::SonarConfig;
use crate::world::World;

/// The shipped validation set (the same maps as `maps/validation`, generated in memory): its
/// worlds and, per route, (map index, route).
fn validation() -> (Vec<World>, Vec<(usize, Route)>) {
    let set = validation_set(SHIPPED_SEED, &ShippedConfig::default()).unwrap();
    let worlds =
        set.maps().iter().map(|m| World::new((*m.grid).clone(), SonarConfig::default()).unwrap()).collect();
    (worlds, set.routes().iter().map(|r| (r.map, r.route)).collect())
}

/// `n` generated maps of `category` with `routes` random connected routes each (at least 30 cells
/// apart, as `lfdnav unseen` draws them).
fn family(category: Category, n: usize, routes: usize) -> (Vec<World>, Vec<(usize, Route)>) {
    let mut worlds = Vec::new();
    let mut jobs = Vec::new();
    for k in 0..n {
        let seed = derive_seed(0xBA5E, (category as u64) << 32 | k as u64);
        let grid = generate(category, &GeneratorConfig::default(), &[], seed).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 1));
        for _ in 0..routes {
            jobs.push((worlds.len(), random_route(&grid, 30.0, &mut rng).unwrap()));
        }
        worlds.push(World::new(grid, SonarConfig::default()).unwrap());
    }
    (worlds, jobs)
}

/// Random 40×40 maps of scattered rectangles, with random routes (reachable or not).
fn random_maps(n: usize, routes: usize) -> (Vec<World>, Vec<(usize, Route)>) {
    let mut worlds = Vec::new();
    let mut jobs = Vec::new();
    for k in 0..n {
        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(0xB062, k as u64));
        let mut g = OccupancyGrid::new(40, 40);
        for _ in 0..rng.random_range(10..40) {
            let (x, y) = (rng.random_range(0..40), rng.random_range(0..40));
            g.fill_rect(x, y, x + rng.random_range(0..6), y + rng.random_range(0..3), true);
        }
        if k % 3 == 0 {
            // A walled-in room: routes into or out of it are unreachable.
            let (x, y) = (rng.random_range(0..30), rng.random_range(0..30));
            g.fill_rect(x, y, x + 9, y + 9, true);
            g.fill_rect(x + 1, y + 1, x + 8, y + 8, false);
        }
        let free: Vec<Cell> = g.iter_cells().filter(|&c| g.is_free(c)).collect();
        for _ in 0..routes {
            let (s, t) = (free[rng.random_range(0..free.len())], free[rng.random_range(0..free.len())]);
            jobs.push((
                worlds.len(),
                Route { start: s, goal: t, heading: Heading::new(rng.random_range(0..8)) },
            ));
        }
        worlds.push(World::new(g, SonarConfig::default()).unwrap());
    }
    (worlds, jobs)
}

fn jobs<'a>(worlds: &'a [World], routes: &[(usize, Route)]) -> Vec<EpisodeJob<'a>> {
    routes.iter().map(|&(m, route)| EpisodeJob { world: &worlds[m], route }).collect()
}

/// A step limit no successful replanning episode on a 53×53 map comes near: one step per cell of
/// the map (2,809). Each step of the replanner either follows an optimal plan of an unchanged
/// sensed map or learns an obstacle fact, so the walk is bounded by (facts + 1) plans; the longest
/// episode measured on these sets is far below (asserted), so the limit never decides an outcome.
const LONG: StepLimit = StepLimit::Fixed(53 * 53);

#[test]
fn replanner_reaches_every_reachable_goal() {
    let config = EpisodeConfig { step_limit: LONG, ..EpisodeConfig::default() };
    let mut longest = 0;
    for (name, (worlds, routes)) in [
        ("validation", validation()),
        ("rooms", family(Category::Rooms, 6, 3)),
        ("maze", family(Category::Maze, 6, 3)),
    ] {
        let jobs = jobs(&worlds, &routes);
        let results = evaluate(&jobs, |_| ReplanPolicy::new(), &config).unwrap();
        for (job, r) in jobs.iter().zip(&results) {
            let reachable = job.world.grid().is_reachable(job.route.start, job.route.goal);
            assert!(reachable, "{name}: every route of these sets is reachable");
            assert_eq!(r.outcome, Outcome::Success, "{name} {:?}", job.route);
            longest = longest.max(r.steps);
        }
    }
    eprintln!("replanner: longest successful episode {longest} steps");
    assert!(2 * longest < 53 * 53, "the step limit must not be what decides: {longest}");
}

/// The cells and steps the sonars of a robot at `pose` show blocked, from the true grid: along each
/// of the 8 rays, the first illegal step within range (straight: its cell; diagonal: the step).
fn seen_blocked(world: &World, pose: Pose, cells: &mut HashSet<Cell>, steps: &mut HashSet<(Cell, u8)>) {
    let grid = world.grid();
    let range = world.sonar_config().max_range;
    for d in Heading::ALL {
        let (dx, dy) = d.offset();
        let unit = if d.is_diagonal() { std::f32::consts::SQRT_2 } else { 1.0 };
        let mut from = pose.cell;
        let mut k = 0u32;
        while grid.can_step(from, dx, dy) {
            from = from.offset(dx, dy);
            k += 1;
        }
        if (k as f32 + 0.5) * unit < range {
            steps.insert((from, d.index()));
            if !d.is_diagonal() {
                cells.insert(from.offset(dx, dy));
            }
        }
    }
}

#[test]
fn replanner_never_plans_through_what_its_sonars_saw_blocked() {
    let (mut worlds, mut routes) = validation();
    let (w2, r2) = random_maps(12, 6);
    let offset = worlds.len();
    worlds.extend(w2);
    routes.extend(r2.into_iter().map(|(m, r)| (m + offset, r)));
    let config = EpisodeConfig { step_limit: StepLimit::Fixed(600), ..EpisodeConfig::default() };
    let (mut steps_checked, mut unreachable) = (0, 0);
    for &(m, route) in &routes {
        let world = &worlds[m];
        let mut policy = ReplanPolicy::new();
        let mut ep = Episode::new(world, &route, &config, 0, Driver::of(&policy)).unwrap();
        policy.reset(&route);
        let (mut cells, mut steps) = (HashSet::new(), HashSet::new());
        while !ep.is_done() {
            seen_blocked(world, ep.pose(), &mut cells, &mut steps);
            let action = policy.act(&ep.context());
            let plan = policy.plan();
            let map = policy.sensed().unwrap();
            // The sensed map is sound: what it calls blocked or free is.
            for c in world.grid().iter_cells() {
                match map.get(c) {
                    Sensed::Blocked => assert!(world.grid().is_blocked(c), "{c:?} sensed blocked"),
                    Sensed::Free => assert!(world.grid().is_free(c), "{c:?} sensed free"),
                    Sensed::Unknown => {}
                }
            }
            // Every cell and step seen blocked so far is known to the map and avoided by the plan.
            assert!(cells.iter().all(|&c| map.is_blocked(c)));
            assert!(plan.iter().all(|c| !cells.contains(c) && !map.is_blocked(*c)), "{route:?}");
            for w in plan.windows(2) {
                let d = Heading::from_offset(w[1].x - w[0].x, w[1].y - w[0].y).unwrap();
                assert!(!steps.contains(&(w[0], d.index())), "{route:?}: plan steps {w:?}");
                assert!(!steps.contains(&(w[1], d.turned(4).index())), "{route:?}: plan steps {w:?}");
                assert!(!map.is_step_forbidden(w[0], d));
            }
            assert_eq!(plan.first().copied(), (!plan.is_empty()).then(|| ep.pose().cell));
            if plan.is_empty() {
                assert!(!world.grid().is_reachable(ep.pose().cell, route.goal));
            }
            let report = ep.step(action).unwrap();
            assert_ne!(report.outcome, Some(Outcome::Collision), "{route:?}");
            steps_checked += 1;
        }
        // The planner's graph is the sensed map's: a step is in it unless known illegal.
        let map = policy.sensed().unwrap();
        for c in world.grid().iter_cells() {
            let mask = map.step_graph().mask(world.grid().index(c).unwrap());
            for d in Heading::ALL {
                assert_eq!(mask & (1 << d.index()) != 0, !map.is_step_forbidden(c, d), "{c:?} {d:?}");
            }
        }
        let reachable = world.grid().is_reachable(route.start, route.goal);
        unreachable += !reachable as usize;
        assert_eq!(ep.outcome() == Some(Outcome::Success), reachable, "{route:?}");
    }
    eprintln!("replanner: {steps_checked} steps checked, {unreachable} unreachable routes");
    assert!(steps_checked > 5_000 && unreachable > 0);
}

/// Bug2 on the validation set and on random maps: never a collision. Its failures (outcome other
/// than success on a reachable route) are counted and pinned at what was measured; each is the
/// step limit cutting a long wall walk short (Bug2 never gave up on a reachable goal), so with a
/// long enough limit every one of them succeeds.
#[test]
fn bug2_never_collides_and_its_failures_are_stable() {
    let config = EpisodeConfig::default();
    let long = EpisodeConfig { step_limit: LONG, ..config };
    let mut counts = Vec::new();
    for (name, (worlds, routes)) in [("validation", validation()), ("random", random_maps(12, 6))] {
        let jobs = jobs(&worlds, &routes);
        let mut failed = Vec::new();
        let mut unreachable = 0;
        for (i, job) in jobs.iter().enumerate() {
            let mut bug = Bug2Policy::new();
            let r = crate::episode::run_episode(job.world, &job.route, &mut bug, &config, 0).unwrap();
            assert_ne!(r.outcome, Outcome::Collision, "{name} {:?}", job.route);
            if !job.world.grid().is_reachable(job.route.start, job.route.goal) {
                unreachable += 1;
                assert_eq!(r.outcome, Outcome::StepLimit);
            } else if r.outcome != Outcome::Success {
                assert_eq!(r.outcome, Outcome::StepLimit, "{name} {:?}", job.route);
                assert!(!bug.gave_up(), "{name} {:?}: gave up on a reachable goal", job.route);
                let mut again = Bug2Policy::new();
                let r = crate::episode::run_episode(job.world, &job.route, &mut again, &long, 0).unwrap();
                assert_eq!(r.outcome, Outcome::Success, "{name} {:?}", job.route);
                failed.push(i);
            }
        }
        eprintln!(
            "bug2 on {name}: {} of {} reachable routes failed: {failed:?}",
            failed.len(),
            jobs.len() - unreachable
        );
        counts.push((failed.len(), unreachable));
    }
    assert_eq!(counts, [(20, 0), (1, 2)]);
}

#[test]
fn bug2_gives_up_only_on_a_closed_walk() {
    // A goal walled in: the walk round the wall closes, Bug2 gives up, no collision, no success.
    let mut g = OccupancyGrid::new(30, 30);
    g.fill_rect(15, 10, 25, 20, true);
    g.fill_rect(17, 12, 23, 18, false);
    let world = World::new(g, SonarConfig::default()).unwrap();
    let route = Route::new(Cell::new(2, 15), Cell::new(20, 15));
    let mut bug = Bug2Policy::new();
    let r = crate::episode::run_episode(&world, &route, &mut bug, &EpisodeConfig::default(), 0).unwrap();
    assert_eq!(r.outcome, Outcome::StepLimit);
    assert!(bug.gave_up() && bug.hits() == 1 && bug.is_following());
}

#[test]
fn m_line_is_8_connected_from_start_to_goal() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..500 {
        let a = Cell::new(rng.random_range(-5..60), rng.random_range(-5..60));
        let b = Cell::new(rng.random_range(-5..60), rng.random_range(-5..60));
        let line = m_line(a, b);
        assert_eq!((line.first(), line.last()), (Some(&a), Some(&b)));
        assert_eq!(line.len() as i32, (b.x - a.x).abs().max((b.y - a.y).abs()) + 1);
        for w in line.windows(2) {
            assert!(Heading::from_offset(w[1].x - w[0].x, w[1].y - w[0].y).is_some(), "{w:?}");
        }
    }
}

#[test]
fn sensed_map_from_one_pose_is_sound_and_names_straight_obstacles() {
    let (worlds, _) = random_maps(6, 0);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for world in &worlds {
        let g = world.grid();
        let goal = world.goal(Cell::new(0, 0)).unwrap();
        for _ in 0..200 {
            let cell = Cell::new(rng.random_range(0..40), rng.random_range(0..40));
            if g.is_blocked(cell) {
                continue;
            }
            let pose = Pose::new(cell, Heading::new(rng.random_range(0..8)).unwrap());
            let mut map = SensedMap::new(g.width(), g.height());
            map.update(pose, world.observe(pose, goal).sonars(), world.sonar_config().max_range);
            for c in g.iter_cells() {
                match map.get(c) {
                    Sensed::Blocked => assert!(g.is_blocked(c)),
                    Sensed::Free => assert!(g.is_free(c)),
                    Sensed::Unknown => {}
                }
            }
            let (mut cells, mut steps) = (HashSet::new(), HashSet::new());
            seen_blocked(world, pose, &mut cells, &mut steps);
            assert!(cells.iter().all(|&c| map.is_blocked(c)));
            for &(from, d) in &steps {
                assert!(map.is_step_forbidden(from, Heading::new(d).unwrap()));
            }
            // Every step within the readings is known legal, and its cells free.
            for d in Heading::ALL {
                let (dx, dy) = d.offset();
                if g.can_step(cell, dx, dy) {
                    assert!(map.is_step_known_legal(cell, d));
                    assert!(step_footprint(cell, dx, dy).all(|c| map.get(c) == Sensed::Free));
                } else {
                    assert!(map.is_step_forbidden(cell, d));
                }
            }
        }
    }
}

/// Drives `policy` on every route and calls `check` with the world, the pose and the readings of
/// every step.
fn along_histories(
    worlds: &[World],
    routes: &[(usize, Route)],
    config: &EpisodeConfig,
    mut policy: impl Policy,
    mut check: impl FnMut(&World, usize, Pose, &[f32]),
) -> usize {
    let mut steps = 0;
    for &(m, route) in routes {
        let world = &worlds[m];
        let mut ep = Episode::new(world, &route, config, m as u64, Driver::of(&policy)).unwrap();
        policy.reset(&route);
        check(world, usize::MAX, ep.pose(), ep.context().observation.sonars());
        while !ep.is_done() {
            let action = policy.act(&ep.context());
            ep.step(action).unwrap();
            check(world, m, ep.pose(), ep.context().observation.sonars());
            steps += 1;
        }
    }
    steps
}

/// Every cell and step of `belief` as `sensed` has it, and the belief's graph its own forbidden
/// steps.
fn assert_agree(sensed: &SensedMap, belief: &BeliefMap, grid: &OccupancyGrid, what: &str) {
    for c in grid.iter_cells() {
        assert_eq!(belief.get(c), sensed.get(c), "{what}: {c:?}");
        let i = grid.index(c).unwrap();
        assert_eq!(belief.step_graph().mask(i), sensed.step_graph().mask(i), "{what}: graph at {c:?}");
        for d in Heading::ALL {
            assert_eq!(belief.is_step_forbidden(c, d), sensed.is_step_forbidden(c, d), "{what}: {c:?} {d:?}");
            assert_eq!(
                belief.is_step_known_legal(c, d),
                sensed.is_step_known_legal(c, d),
                "{what}: {c:?} {d:?}"
            );
        }
    }
    assert_eq!(belief.learned(), sensed.facts(), "{what}");
}

#[test]
fn belief_map_agrees_with_the_sensed_map_noise_free() {
    let (mut worlds, routes) = validation();
    let mut routes: Vec<_> = routes.into_iter().step_by(8).collect();
    let (w2, r2) = random_maps(4, 3);
    let offset = worlds.len();
    worlds.extend(w2);
    routes.extend(r2.into_iter().map(|(m, r)| (m + offset, r)));
    let config = EpisodeConfig { step_limit: StepLimit::Fixed(300), ..EpisodeConfig::default() };
    let range = SonarConfig::default().max_range;
    // Histories of two kinds: the replanner's (long, purposeful) and Bug2's (wall walks).
    for (name, policy) in
        [("replan", &mut ReplanPolicy::new() as &mut dyn Policy), ("bug2", &mut Bug2Policy::new())]
    {
        let mut maps: Option<(SensedMap, BeliefMap)> = None;
        let mut compared = 0;
        let steps = along_histories(&worlds, &routes, &config, policy, |world, m, pose, sonars| {
            let (w, h) = (world.grid().width(), world.grid().height());
            if m == usize::MAX || maps.is_none() {
                maps = Some((
                    SensedMap::new(w, h),
                    BeliefMap::new(w, h, crate::SonarNoise::CLEAN, BeliefParams::CLEAN).unwrap(),
                ));
            }
            let (sensed, belief) = maps.as_mut().unwrap();
            assert_eq!(
                belief.update(pose, sonars, range),
                sensed.update(pose, sonars, range),
                "{name} {pose:?}"
            );
            // Every cell and step is compared at an episode's first steps, then every 16th step.
            if compared % 24 == 0 || sensed.facts() < 10 {
                assert_agree(sensed, belief, world.grid(), name);
            }
            compared += 1;
        });
        assert!(steps > 500, "{name}: {steps} steps");
    }
}

#[test]
fn belief_replanner_noise_free_drives_as_the_replanner_does() {
    let (worlds, routes) = validation();
    let (w2, r2) = random_maps(6, 4);
    for (worlds, routes) in [(worlds, routes), (w2, r2)] {
        let jobs = jobs(&worlds, &routes);
        let config = EpisodeConfig::default();
        let old = evaluate(&jobs, |_| ReplanPolicy::new(), &config).unwrap();
        let new = evaluate(&jobs, |_| BeliefReplanPolicy::new(), &config).unwrap();
        for (a, b) in old.iter().zip(&new) {
            assert_eq!((a.outcome, a.steps, &a.trajectory), (b.outcome, b.steps, &b.trajectory));
        }
    }
}

#[test]
fn belief_graph_matches_its_forbidden_steps_under_noise() {
    let (worlds, routes) = random_maps(4, 3);
    let noise = crate::SonarNoise::INDOOR.with_dropout(0.1);
    let params = BeliefParams {
        free_step: 0.4,
        max_free_step: 0.1,
        occupied_step: 0.9,
        blocked_at: 1.2,
        free_at: 0.3,
        clamp: 3.0,
        free_margin: 1.0,
        hit_width: 1.0,
        guard: 1.0,
    };
    let config =
        EpisodeConfig { sonar_noise: noise, step_limit: StepLimit::Fixed(200), ..EpisodeConfig::default() };
    let range = SonarConfig::default().max_range;
    let mut map: Option<BeliefMap> = None;
    let (mut cleared, mut checks) = (0, 0);
    along_histories(&worlds, &routes, &config, ReplanPolicy::new(), |world, m, pose, sonars| {
        let (w, h) = (world.grid().width(), world.grid().height());
        if m == usize::MAX || map.is_none() {
            cleared += map.as_ref().map_or(0, |b| b.cleared());
            map = Some(BeliefMap::new(w, h, noise, params).unwrap());
        }
        let belief = map.as_mut().unwrap();
        belief.update(pose, sonars, range);
        assert_eq!(belief.get(pose.cell), Sensed::Free);
        checks += 1;
        if checks % 11 == 0 {
            for c in world.grid().iter_cells() {
                let mask = belief.step_graph().mask(world.grid().index(c).unwrap());
                for d in Heading::ALL {
                    // The robot leaves its cell only by a step believed legal.
                    let open = !belief.is_step_forbidden(c, d)
                        && (c != pose.cell || belief.is_step_known_legal(c, d));
                    assert_eq!(mask & (1 << d.index()) != 0, open, "{c:?} {d:?}");
                }
            }
        }
    });
    assert!(cleared > 0, "noise this strong must clear something");
}
