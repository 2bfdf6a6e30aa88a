//! Tests of the DAgger driver, its rollouts and its fresh maps, with a crude lookup-table learner.

use std::collections::{HashMap, HashSet};

use super::*;
use crate::demos::expert_demonstrations;
use crate::episode::StepContext;
use crate::error::Result;
use crate::grid::{Cell, OccupancyGrid};
use crate::robot::{Action, Pose};
use crate::route::Route;
use crate::world::World;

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
        votes.entry(key(&r.features)).or_default()[r.label.index()] += 1;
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
    run_dagger(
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
    use crate::memory::FeatureSet;
    use crate::policy::FeaturePolicy;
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
        fresh_maps: None,
        ..DaggerConfig::default()
    };
    let r = run_dagger(&srcs, &config, fit, memory_policy, |_, _| Ok::<_, Error>(Summary::from_results(&[])))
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
            assert_eq!(row.label, goal.field.expert_action(o.pose).unwrap());
            if m.visits > 0 {
                revisited += 1;
            }
        }
        k = end;
    }
    assert!(revisited > 0, "no row with visits > 0");
    assert!(r.rounds.iter().skip(1).all(|x| x.rollouts.loops == 0), "a memory policy is never loop-detected");
}

fn run(seed: u64, beta: BetaSchedule) -> DaggerRun<Lookup> {
    let ws = worlds();
    let rs = routes();
    let srcs = sources(&ws, &rs);
    let config = DaggerConfig { iterations: 3, beta, seed, fresh_maps: None, ..DaggerConfig::default() };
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
        assert_eq!(row.label, a);
        assert_eq!(row.features, world.observe(o.pose, goal).0);
        // The labelled action starts an optimal path: cost(here) = step + cost(next).
        if let crate::robot::StepOutcome::Moved { pose, length } = crate::robot::step(world.grid(), o.pose, a)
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
        assert_eq!(Some(row.label), goal.field.expert_action(o.pose));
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

#[test]
fn bad_schedule_is_an_error() {
    let ws = worlds();
    let rs = routes();
    let srcs = [DemoSource { map: "a", world: &ws[0], routes: &rs }];
    let config = DaggerConfig { beta: BetaSchedule::Constant(1.5), ..DaggerConfig::default() };
    let e = run_dagger(
        &srcs,
        &config,
        fit,
        |m| Box::new(LookupPolicy(m)),
        |_, _| Ok::<_, Error>(Summary::from_results(&[])),
    );
    assert!(e.is_err());
}

/// DAgger with the replanner as teacher, β = 0.3, seed 5, on the training routes.
fn run_replan_teacher(ws: &[World], rs: &[Route], beta: BetaSchedule) -> DaggerRun<Lookup> {
    let config = DaggerConfig {
        iterations: 2,
        beta,
        seed: 5,
        fresh_maps: None,
        teacher: crate::teacher::Teacher::Replan,
        ..DaggerConfig::default()
    };
    run_lookup(&sources(ws, rs), &config)
}

/// With the replanner as teacher, round 0 is the replanner's own demonstration, and every row of
/// a learner's rollout is labelled by a shadow replanner that saw the whole episode: replaying a
/// fresh replanner along the recorded states (readings, pose, memory) gives every label again.
/// Some of those labels differ from the expert's (the replanner does not know what it has not
/// sensed).
#[test]
fn replan_teacher_labels_every_state_with_the_robot_s_own_history() {
    use crate::baseline::ReplanPolicy;
    use crate::demos::{teacher_demonstrations, DemoOptions};
    use crate::observe::Observation;
    use crate::teacher::Teacher;
    let ws = worlds();
    let rs = routes();
    let r = run_replan_teacher(&ws, &rs, BetaSchedule::Constant(0.3));
    let demos = teacher_demonstrations(
        &sources(&ws, &rs),
        &DemoOptions { teacher: Teacher::Replan, ..DemoOptions::default() },
    )
    .unwrap();
    let n0 = r.rounds[0].rows;
    assert_eq!(&r.data.rows[..n0], &demos[..], "round 0: the replanner's demonstration");
    assert_eq!(r.rounds[0].rollouts.successes, 6);
    let (mut differ, mut learner_rows, mut k) = (0, 0, 0);
    while k < r.data.rows.len() {
        let mut end = k + 1;
        while end < r.data.rows.len() && r.data.rows[end].step > r.data.rows[end - 1].step {
            end += 1;
        }
        let row = &r.data.rows[k];
        let world = &ws[if row.map == "a" { 0 } else { 1 }];
        let route = &rs[row.route];
        let goal = world.goal(route.goal).unwrap();
        let mut shadow = ReplanPolicy::new();
        shadow.reset(route);
        for i in k..end {
            let (row, o) = (&r.data.rows[i], &r.data.origins[i]);
            let observation = Observation(row.features);
            let ctx = StepContext {
                observation: &observation,
                pose: o.pose,
                world,
                goal,
                route,
                step: row.step,
                memory: row.memory.unwrap(),
            };
            assert_eq!(row.label, shadow.act(&ctx), "row {i}");
            differ += (goal.field.expert_action(o.pose) != Some(row.label)) as usize;
            learner_rows += (r.data.origins[i].round > 0) as usize;
        }
        k = end;
    }
    assert!(
        learner_rows > 0 && differ > 0,
        "{learner_rows} learner rows, {differ} labels unlike the expert's"
    );
    // β = 1 with a learner: the teacher executes every step, so every round repeats round 0.
    let all_teacher = run_replan_teacher(&ws, &rs, BetaSchedule::Constant(1.0));
    let n = all_teacher.rounds[0].rows;
    assert_eq!(all_teacher.rounds[1].new_rows, n);
    assert_eq!(&all_teacher.data.rows[n..2 * n], &all_teacher.data.rows[..n]);
}
