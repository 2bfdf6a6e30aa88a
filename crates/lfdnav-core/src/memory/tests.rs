//! The tracker's tests: a hand-made history, real episodes (each memory column, slip, restarts,
//! narrowed needs) and a brute-force replay on random maps.

use super::columns::frontier_disc;
use super::*;
use crate::baseline::sensed::Sensed;
use crate::episode::{run_episode, Episode, EpisodeConfig, Outcome, StepLimit};
use crate::grid::Cell;
use crate::grid::OccupancyGrid;
use crate::observe::Observation;
use crate::policy::Driver;
use crate::policy::{Policy, StepContext};
use crate::robot::{Action, Heading, Pose};
use crate::route::Route;
use crate::sonar::SonarConfig;
use crate::world::World;

fn east(cell: Cell) -> Pose {
    Pose::new(cell, Heading::new(0).unwrap())
}

#[test]
fn tracker_on_a_hand_made_episode() {
    // (action chosen, cell entered): right, right, back, back, back, forward.
    let steps = [
        (Action::Forward, Cell::new(1, 0)),
        (Action::Forward, Cell::new(2, 0)),
        (Action::Back, Cell::new(1, 0)),
        (Action::Back, Cell::new(2, 0)),
        (Action::Back, Cell::new(1, 0)),
        (Action::Left90, Cell::new(1, 1)),
        (Action::Right90, Cell::new(0, 1)),
        (Action::Right90, Cell::new(0, 0)),
    ];
    let obs = Observation([0.5; 11]);
    let mut t = MemoryTracker::new(3, 2, east(Cell::new(0, 0)), &obs, 10.0);
    let mut seen = vec![t.state()];
    for (a, c) in steps {
        t.record(a, east(c), &obs);
        seen.push(t.state());
    }
    let prev: Vec<Option<Action>> = seen.iter().map(|s| s.prev).collect();
    let visits: Vec<u32> = seen.iter().map(|s| s.visits).collect();
    let mut want_prev = vec![None];
    want_prev.extend(steps.iter().map(|s| Some(s.0)));
    assert_eq!(prev, want_prev);
    assert_eq!(visits, [0, 0, 0, 1, 1, 2, 0, 0, 1]);
    let feats: Vec<[f32; 2]> = seen.iter().map(|s| s.features()).collect();
    assert_eq!(feats[0], [8.0, 0.0]);
    assert_eq!(feats[3], [7.0, 1.0]);
    assert_eq!(feats[6], [3.0, 0.0]);
    // dr never changes: it stalls from the first step on.
    let stall: Vec<u32> = seen.iter().map(|s| s.recall.unwrap().stall).collect();
    assert_eq!(stall, (0..9).collect::<Vec<u32>>());
    // Outside the map counts nothing (and does not panic).
    t.record(Action::Forward, east(Cell::new(-1, 0)), &obs);
    assert_eq!((t.state().prev, t.state().visits), (Some(Action::Forward), 0));
}

/// An episode on `grid` from `start` facing East towards `goal`, sonar range `range`.
fn world(grid: OccupancyGrid, range: f32) -> World {
    World::new(grid, SonarConfig { max_range: range, ..SonarConfig::default() }).unwrap()
}

fn recall<W: std::ops::Deref<Target = World>>(ep: &Episode<W>) -> Recall {
    ep.memory().recall.expect("an episode's memory has a recall")
}

#[test]
fn tremaux_counts_the_neighbours_in_the_robot_s_frame() {
    let w = world(OccupancyGrid::new(10, 10), 10.0);
    let route =
        Route { start: Cell::new(4, 4), goal: Cell::new(9, 9), heading: Some(Heading::new(0).unwrap()) };
    let mut ep = Episode::new(&w, &route, &EpisodeConfig::default(), 0, Driver::stochastic()).unwrap();
    assert_eq!(recall(&ep).neighbour_visits, [0; 8]);
    // East to (5, 4), back West to (4, 4), on West to (3, 4), then back East to (4, 4).
    for a in [Action::Forward, Action::Back, Action::Forward, Action::Back] {
        ep.step(a).unwrap();
    }
    assert_eq!(ep.pose(), east(Cell::new(4, 4)));
    // Facing East: ahead (5, 4) once, behind (3, 4) once; the robot's own cell is `visits`.
    assert_eq!(recall(&ep).neighbour_visits, [1, 0, 0, 0, 1, 0, 0, 0]);
    assert_eq!(ep.memory().visits, 2);
    // Left 90° (now North) to (4, 3): (4, 4) is behind (sonar 5), visited 3 times now.
    ep.step(Action::Left90).unwrap();
    let v = recall(&ep).neighbour_visits;
    assert_eq!(v[4], 3);
    assert_eq!(v.iter().sum::<u32>(), 3 + 1 + 1, "(5, 4) and (3, 4) are diagonal-behind");
    assert_eq!((v[3], v[5]), (1, 1));
}

#[test]
fn the_free_run_remembers_a_wall_beyond_the_sonar_range() {
    // One row, an obstacle at x = 14; the sonars reach 4 cells.
    let mut g = OccupancyGrid::new(20, 1);
    g.fill_rect(14, 0, 14, 0, true);
    let w = world(g, 4.0);
    let route =
        Route { start: Cell::new(3, 0), goal: Cell::new(0, 0), heading: Some(Heading::new(0).unwrap()) };
    let mut ep = Episode::new(&w, &route, &EpisodeConfig::default(), 0, Driver::stochastic()).unwrap();
    // Facing East at x = 3: the reading is capped (4 steps known), West 3 cells to the border.
    let r = recall(&ep).free_run;
    assert_eq!((r[0], r[4]), (4, 3));
    assert_eq!(r[1] + r[2] + r[3] + r[5] + r[6] + r[7], 0, "off the row is off the map");
    // East to x = 10, where the wall (3 cells ahead) comes within range.
    for _ in 0..7 {
        ep.step(Action::Forward).unwrap();
    }
    assert_eq!(recall(&ep).free_run[0], 3);
    // Turn away and drive West to x = 6: the wall is 8 cells behind, beyond the sonar range.
    ep.step(Action::Back).unwrap();
    for _ in 0..3 {
        ep.step(Action::Forward).unwrap();
    }
    assert_eq!(ep.pose(), Pose::new(Cell::new(6, 0), Heading::new(4).unwrap()));
    assert_eq!(ep.observation().sonars()[0], 4.0, "the current readings only say `at least 4`");
    assert_eq!(ep.observation().sonars()[4], 4.0);
    let r = recall(&ep).free_run;
    assert_eq!((r[0], r[4]), (6, 7), "West to the border, East up to the wall: both remembered");
    // A fresh episode there knows only the current readings' 4 steps each way.
    let fresh = Route { start: Cell::new(6, 0), heading: Some(Heading::new(4).unwrap()), ..route };
    let fresh = Episode::new(&w, &fresh, &EpisodeConfig::default(), 0, Driver::stochastic()).unwrap();
    assert_eq!((recall(&fresh).free_run[0], recall(&fresh).free_run[4]), (4, 4));
}

#[test]
fn the_frontier_counts_unknown_cells_per_sector() {
    // One row of 30: off the row is off the map (known), so only row cells can be unknown.
    let w = world(OccupancyGrid::new(30, 1), 4.0);
    let route =
        Route { start: Cell::new(10, 0), goal: Cell::new(29, 0), heading: Some(Heading::new(0).unwrap()) };
    let mut ep = Episode::new(&w, &route, &EpisodeConfig::default(), 0, Driver::stochastic()).unwrap();
    // Seen: x = 6..=14. Within 8 cells, unknown: x = 15..=18 ahead, x = 2..=5 behind.
    assert_eq!(recall(&ep).unknown, [4, 0, 0, 0, 4, 0, 0, 0]);
    ep.step(Action::Forward).unwrap(); // x = 11 sees x = 15
    assert_eq!(recall(&ep).unknown, [4, 0, 0, 0, 3, 0, 0, 0]);
    ep.step(Action::Back).unwrap(); // back at x = 10, facing West: ahead is West now
    assert_eq!(recall(&ep).unknown, [4, 0, 0, 0, 3, 0, 0, 0]);
    // On an open map from the centre, the 8 sonar rays leave every other disc cell unknown.
    let w = world(OccupancyGrid::new(40, 40), 10.0);
    let route =
        Route { start: Cell::new(20, 20), goal: Cell::new(39, 39), heading: Some(Heading::new(0).unwrap()) };
    let ep = Episode::new(&w, &route, &EpisodeConfig::default(), 0, Driver::stochastic()).unwrap();
    let u = recall(&ep).unknown;
    let disc = frontier_disc().len() as u32;
    let known = ep.world().grid().iter_cells().filter(|&c| {
        c != Cell::new(20, 20)
            && (c.x - 20).pow(2) + (c.y - 20).pow(2) <= FRONTIER_RADIUS.pow(2)
            && ep_sensed_known(&ep, c)
    });
    assert_eq!(u.iter().sum::<u32>(), disc - known.count() as u32);
    assert!(u.iter().all(|&n| n == u[0] || n == u[1]), "symmetric: {u:?}");
}

fn ep_sensed_known<W: std::ops::Deref<Target = World>>(ep: &Episode<W>, c: Cell) -> bool {
    ep.sensed().expect("a memory episode senses").get(c) != Sensed::Unknown
}

#[test]
fn stall_counts_steps_since_the_closest_approach() {
    let w = world(OccupancyGrid::new(12, 3), 10.0);
    let route =
        Route { start: Cell::new(5, 1), goal: Cell::new(11, 1), heading: Some(Heading::new(0).unwrap()) };
    let mut ep = Episode::new(&w, &route, &EpisodeConfig::default(), 0, Driver::stochastic()).unwrap();
    let mut stall = vec![recall(&ep).stall];
    // Closer, away, away, closer (back to the best: no new minimum), closer (new), closer.
    for a in [Action::Forward, Action::Back, Action::Forward, Action::Back, Action::Forward, Action::Forward]
    {
        ep.step(a).unwrap();
        stall.push(recall(&ep).stall);
    }
    // x: 5, 6, 5, 4, 5, 6, 7.
    assert_eq!(stall, [0, 0, 1, 2, 3, 4, 0]);
}

/// Records what the runner hands the policy.
struct Recorder(Vec<Action>, Vec<MemoryState>);
impl Policy for Recorder {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        self.1.push(ctx.memory);
        self.0[ctx.step % self.0.len()]
    }
    fn is_deterministic(&self) -> bool {
        false
    }
}

#[test]
fn the_runner_hands_the_true_history_to_the_policy() {
    let world = World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap();
    let route = Route::new(Cell::new(1, 1), Cell::new(8, 8));
    let mut p = Recorder(vec![Action::Forward, Action::Back], vec![]);
    let cfg = EpisodeConfig { step_limit: StepLimit::Fixed(5), ..EpisodeConfig::default() };
    let r = run_episode(&world, &route, &mut p, &cfg, 0).unwrap();
    assert_eq!(r.outcome, Outcome::StepLimit);
    let visits: Vec<u32> = p.1.iter().map(|m| m.visits).collect();
    // Forward to (2, 2), back to (1, 1), forward (now facing North-West) to (0, 0), back.
    assert_eq!(visits, [0, 0, 1, 0, 2]);
    assert_eq!(p.1[0].prev, None);
    assert!(p.1[1..].iter().enumerate().all(|(i, m)| m.prev == Some(p.0[i % 2])));
}

/// Random actions (seeded), never loop-detected; records the context of every step. With
/// `.4`, only actions whose step is legal (when there is one), so episodes run long.
struct Random(rand_chacha::ChaCha8Rng, Vec<MemoryState>, Vec<Action>, Vec<Observation>, bool);
impl Policy for Random {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        use rand::Rng;
        self.1.push(ctx.memory);
        self.3.push(*ctx.observation);
        let legal: Vec<Action> = Action::ALL
            .into_iter()
            .filter(|a| {
                let (dx, dy) = ctx.pose.heading.turned(a.heading_offset()).offset();
                !self.4 || ctx.world.grid().can_step(ctx.pose.cell, dx, dy)
            })
            .collect();
        let choice = if legal.is_empty() { &Action::ALL[..] } else { &legal[..] };
        let a = choice[self.0.random_range(0..choice.len())];
        self.2.push(a);
        a
    }
    fn is_deterministic(&self) -> bool {
        false
    }
}

#[test]
fn memory_matches_the_trajectory_under_slip() {
    use rand::SeedableRng;
    let mut g = OccupancyGrid::new(12, 12);
    g.fill_rect(5, 2, 6, 9, true);
    let world = World::new(g, SonarConfig::default()).unwrap();
    let route = Route::new(Cell::new(1, 1), Cell::new(10, 10));
    for seed in 0..20 {
        let mut p = Random(rand_chacha::ChaCha8Rng::seed_from_u64(seed), vec![], vec![], vec![], false);
        let cfg = EpisodeConfig { slip: 0.3, step_limit: StepLimit::Fixed(60), ..EpisodeConfig::default() };
        let r = run_episode(&world, &route, &mut p, &cfg, seed).unwrap();
        // One memory per step asked, visits = earlier occurrences of the cell in the trajectory,
        // prev = the action chosen (not the slipped one) at the step before.
        for (i, m) in p.1.iter().enumerate() {
            let cell = r.trajectory[i].cell;
            let earlier = r.trajectory[..i].iter().filter(|q| q.cell == cell).count() as u32;
            assert_eq!(m.visits, earlier, "seed {seed} step {i}");
            assert_eq!(m.prev, i.checked_sub(1).map(|j| p.2[j]), "seed {seed} step {i}");
        }
    }
}

/// The recall at step `i` computed from scratch from the history: the poses and readings of
/// steps `0..=i`, by plain scans of the whole map.
/// The recall at the last of `poses`, recomputed from the whole history; the map is the one
/// for readings of `noise` (a belief map under noise, [`super::MemoryMap::blank`]).
fn brute_recall(
    width: usize,
    height: usize,
    range: f32,
    noise: &crate::SonarNoise,
    poses: &[Pose],
    readings: &[Observation],
) -> Recall {
    let mut sensed = super::MemoryMap::blank(width, height, noise);
    for (p, o) in poses.iter().zip(readings) {
        sensed.update(*p, o.sonars(), range);
    }
    let here = *poses.last().unwrap();
    let visits = |c: Cell| poses.iter().filter(|p| p.cell == c).count() as u32;
    let legal = |from: Cell, (dx, dy): (i32, i32)| {
        let mut cells = vec![from.offset(dx, dy)];
        if dx != 0 && dy != 0 {
            cells.extend([from.offset(dx, 0), from.offset(0, dy)]);
        }
        cells.iter().all(|&c| sensed.get(c) == Sensed::Free)
    };
    let mut r = Recall::default();
    for k in 0..8 {
        let d = here.heading.turned(k as i32).offset();
        r.neighbour_visits[k] = visits(here.cell.offset(d.0, d.1));
        let mut n = 0;
        while n < FREE_RUN_CAP && legal(here.cell.offset(d.0 * n as i32, d.1 * n as i32), d) {
            n += 1;
        }
        r.free_run[k] = n;
    }
    for y in 0..height as i32 {
        for x in 0..width as i32 {
            let (dx, dy) = (x - here.cell.x, y - here.cell.y);
            if (dx, dy) == (0, 0) || dx * dx + dy * dy > FRONTIER_RADIUS * FRONTIER_RADIUS {
                continue;
            }
            if sensed.get(Cell::new(x, y)) == Sensed::Unknown {
                let angle = (-dy as f64).atan2(dx as f64).to_degrees() - 45.0 * here.heading.index() as f64;
                let sector = (angle / 45.0).round().rem_euclid(8.0) as usize;
                r.unknown[sector] += 1;
            }
        }
    }
    let dr: Vec<f32> = readings.iter().map(|o| o.dr()).collect();
    let last_best = (0..dr.len()).rev().find(|&j| dr[..j].iter().all(|&b| dr[j] < b)).unwrap();
    r.stall = (dr.len() - 1 - last_best) as u32;
    r
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 48, ..Default::default() })]

    /// On random maps, under random actions with slip and sonar noise, the tracker's recall
    /// equals the one recomputed from the whole history at every step.
    #[test]
    /// The maps are 18×14 (the frontier disc always crosses the border) or 40×30 (the disc
    /// is often whole, where the tracker reads it by fixed offsets).
    #[test]
    fn the_tracker_agrees_with_a_brute_force_replay(
        cells in proptest::collection::vec(proptest::bool::weighted(0.25), 40 * 30),
        big in proptest::bool::ANY,
        seed in 0u64..1000,
        noise in proptest::prop_oneof![proptest::strategy::Just(0.0f32), 0.0f32..0.1],
        range in 2.0f32..12.0,
    ) {
        use rand::SeedableRng;
        let (width, height) = if big { (40usize, 30usize) } else { (18, 14) };
        let mut grid = OccupancyGrid::from_cells(width, height, cells[..width * height].to_vec()).unwrap();
        let (start, goal) = (Cell::new(1, 1), Cell::new(width as i32 - 2, height as i32 - 2));
        grid.set_blocked(start, false).unwrap();
        grid.set_blocked(goal, false).unwrap();
        let w = World::new(grid, SonarConfig { max_range: range, noise_sigma: noise }).unwrap();
        let mut p = Random(rand_chacha::ChaCha8Rng::seed_from_u64(seed), vec![], vec![], vec![], true);
        let cfg = EpisodeConfig { slip: 0.1, step_limit: StepLimit::Fixed(if big { 160 } else { 80 }), ..EpisodeConfig::default() };
        let r = run_episode(&w, &Route::new(start, goal), &mut p, &cfg, seed).unwrap();
        for (i, m) in p.1.iter().enumerate() {
            let noise = crate::SonarNoise::gaussian(noise);
            let want = brute_recall(width, height, range, &noise, &r.trajectory[..=i], &p.3[..=i]);
            proptest::prop_assert_eq!(m.recall, Some(want), "step {}", i);
        }
    }
}

/// An episode that computes only what a set reads gives that set the same row at every step
/// as one that computes everything, on the same run; and a tracker restarted across needs
/// and map sizes equals a new one.
#[test]
fn narrowed_needs_give_the_same_rows() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let sizes = [(40usize, 30usize), (18, 14), (40, 30), (25, 40)];
    let worlds: Vec<World> = sizes
        .iter()
        .map(|&(width, height)| {
            let mut g = OccupancyGrid::new(width, height);
            for _ in 0..width * height / 12 {
                let (x, y) = (rng.random_range(0..width as i32), rng.random_range(0..height as i32));
                g.set_blocked(Cell::new(x, y), true).unwrap();
            }
            g.set_blocked(Cell::new(1, 1), false).unwrap();
            g.set_blocked(Cell::new(width as i32 - 2, height as i32 - 2), false).unwrap();
            world(g, 6.0)
        })
        .collect();
    let mut slot: Option<Episode<&World>> = None;
    for (map, w) in worlds.iter().enumerate() {
        let (width, height) = (w.grid().width(), w.grid().height());
        let route = Route::new(Cell::new(1, 1), Cell::new(width as i32 - 2, height as i32 - 2));
        let cfg = EpisodeConfig {
            step_limit: StepLimit::Fixed(150),
            noise_sigma: Some(0.05),
            ..EpisodeConfig::default()
        };
        let actions: Vec<Action> =
            (0..150).map(|_| Action::ALL[rng.random_range(0..Action::COUNT)]).collect();
        for set in FeatureSet::ALL {
            let driver = Driver::stochastic().reading(MemoryNeeds::of(set));
            let mut all = Episode::new(w, &route, &cfg, map as u64, Driver::stochastic()).unwrap();
            let narrow = match &mut slot {
                Some(ep) => {
                    ep.restart(w, &route, &cfg, map as u64, driver).unwrap();
                    ep
                }
                None => slot.insert(Episode::new(w, &route, &cfg, map as u64, driver).unwrap()),
            };
            assert_eq!(narrow.sensed().is_some(), MemoryNeeds::of(set).senses(), "{set}");
            let (mut a, mut b) = ([0.0; MAX_FEATURES], [0.0; MAX_FEATURES]);
            for (i, &action) in actions.iter().enumerate() {
                let want = set.fill(all.observation(), all.memory(), &mut a);
                let got = set.fill(narrow.observation(), narrow.memory(), &mut b);
                assert_eq!(got, want, "{set} on {width}x{height} at step {i}");
                if all.is_done() {
                    break;
                }
                assert_eq!(narrow.step(action).unwrap(), all.step(action).unwrap());
            }
            assert_eq!(narrow.trajectory(), all.trajectory());
        }
    }
}

#[test]
fn a_restarted_tracker_equals_a_new_one() {
    let mut g = OccupancyGrid::new(15, 15);
    g.fill_rect(7, 0, 7, 10, true);
    let w = world(g, 5.0);
    let (a, b) =
        (Route::new(Cell::new(1, 1), Cell::new(13, 1)), Route::new(Cell::new(2, 12), Cell::new(13, 13)));
    let mut ep = Episode::new(&w, &a, &EpisodeConfig::default(), 0, Driver::stochastic()).unwrap();
    for _ in 0..4 {
        ep.step(Action::Forward).unwrap();
    }
    ep.restart(&w, &b, &EpisodeConfig::default(), 0, Driver::stochastic()).unwrap();
    let fresh = Episode::new(&w, &b, &EpisodeConfig::default(), 0, Driver::stochastic()).unwrap();
    assert_eq!(ep.memory(), fresh.memory());
    assert_eq!(ep.sensed(), fresh.sensed());
}
