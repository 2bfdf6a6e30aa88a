//! The per-step cost of the memory features (`docs/benchmarks.md`, "A step pays for what its
//! policy reads"): a plain step (the move and the sonar reading), a whole `Episode::step` for a
//! driver that reads no memory, and for each feature set an `Episode::step` computing that set's
//! memory columns with the set's row, and the tracker's update alone.
//!
//! Every case replays one recorded 1,000-step random walk (legal moves only) on a 53×53 map, one
//! step per iteration, starting over where the walk ends.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use lfdnav_core::baseline::SensedMap;
use lfdnav_core::episode::{Driver, Episode, EpisodeConfig, StepLimit};
use lfdnav_core::memory::{FeatureSet, MemoryNeeds, MemoryTracker, TrackerSettings, MAX_FEATURES};
use lfdnav_core::{step, Action, Cell, Observation, Pose, Route, SonarConfig, StepOutcome, World};
use rand::{Rng, SeedableRng};

#[allow(dead_code)]
mod common;

/// The walk: the route, then each step's chosen action with the pose and reading it led to.
struct Walk {
    route: Route,
    start: (Pose, Observation),
    steps: Vec<(Action, Pose, Observation)>,
}

fn walk(world: &World, n: usize) -> Walk {
    let grid = world.grid();
    let free: Vec<Cell> = grid.iter_cells().filter(|&c| grid.is_free(c)).collect();
    let route = Route::new(free[free.len() / 3], free[free.len() - 1]);
    let config = EpisodeConfig { step_limit: StepLimit::Fixed(n), ..EpisodeConfig::default() };
    let mut ep = Episode::new(world, &route, &config, 0, Driver::stochastic()).expect("a free start");
    let start = (ep.pose(), *ep.observation());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut steps = Vec::with_capacity(n);
    while !ep.is_done() {
        let legal: Vec<Action> = Action::ALL
            .into_iter()
            .filter(|&a| matches!(step(grid, ep.pose(), a), StepOutcome::Moved { .. }))
            .collect();
        let a = legal[rng.random_range(0..legal.len())];
        ep.step(a).expect("the episode goes on");
        steps.push((a, ep.pose(), *ep.observation()));
    }
    Walk { route, start, steps }
}

fn bench_memory(c: &mut Criterion) {
    let world = World::new(common::random_map(1, 120), SonarConfig::default()).unwrap();
    let goal = world.goal(Cell::new(48, 48)).unwrap();
    let (w, h, range) = (world.grid().width(), world.grid().height(), world.sonar_config().max_range);
    let walk = walk(&world, 1000);
    let n = walk.steps.len();
    let mut g = c.benchmark_group(format!("memory_step_53x53_walk_{n}"));

    // The plain step: the move rule and one sonar reading (no memory).
    g.bench_function("plain_step_move_and_observe", |b| {
        let mut i = 0;
        b.iter(|| {
            let (_, before, _) = walk.steps[i];
            let (a, _, _) = walk.steps[(i + 1) % n];
            i = (i + 1) % n;
            let moved = step(world.grid(), black_box(before), a);
            black_box((moved, world.observe(before, goal)))
        })
    });

    // A whole Episode::step for a driver that reads no memory (the actions given, no row).
    let config = EpisodeConfig { step_limit: StepLimit::Fixed(n), ..EpisodeConfig::default() };
    let episode_steps = |b: &mut criterion::Bencher, driver: Driver, set: Option<FeatureSet>| {
        let mut ep = Episode::new(&world, &walk.route, &config, 0, driver).unwrap();
        let mut buf = [0.0f32; MAX_FEATURES];
        let mut i = 0;
        b.iter(|| {
            if i == n {
                ep.restart(&world, &walk.route, &config, 0, driver).unwrap();
                i = 0;
            }
            let r = ep.step(black_box(walk.steps[i].0)).unwrap();
            i += 1;
            if let Some(set) = set {
                black_box(set.fill(ep.observation(), ep.memory(), &mut buf)[0]);
            }
            black_box(r)
        })
    };
    g.bench_function("episode_step/no_policy", |b| {
        episode_steps(b, Driver::stochastic().reading(MemoryNeeds::NONE), None)
    });
    // Episode::step with the memory of each set (what its policy reads) and the set's row.
    for set in FeatureSet::ALL {
        g.bench_function(format!("episode_step/{set}"), |b| {
            episode_steps(b, Driver::stochastic().reading(MemoryNeeds::of(set)), Some(set))
        });
    }

    // The sensed map's update alone (the bulk of r1..r8 and u1..u8).
    g.bench_function("sensed_map_update", |b| {
        let mut map = SensedMap::new(w, h);
        let mut i = 0;
        b.iter(|| {
            if i == n {
                map = SensedMap::new(w, h);
                i = 0;
            }
            let (_, pose, obs) = &walk.steps[i];
            i += 1;
            black_box(map.update(*pose, obs.sonars(), range))
        })
    });

    // The tracker's update (the columns of each set) and one row of the set.
    for set in FeatureSet::ALL {
        g.bench_function(format!("tracker_record_and_fill/{set}"), |b| {
            let (p0, o0) = &walk.start;
            let needs = MemoryNeeds::of(set);
            let settings = TrackerSettings::new(needs, range);
            let mut t = MemoryTracker::with_settings(&settings, w, h, *p0, o0);
            let mut buf = [0.0f32; MAX_FEATURES];
            let mut i = 0;
            b.iter(|| {
                if i == n {
                    t.restart(&settings, w, h, *p0, o0, walk.steps.iter().map(|s| s.1.cell));
                    i = 0;
                }
                let (a, pose, obs) = &walk.steps[i];
                i += 1;
                t.record(*a, *pose, obs);
                black_box(set.fill(obs, t.state(), &mut buf)[0])
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = bench_memory
}
criterion_main!(benches);
