//! Sonar benchmarks: range-table build per method, single ray casts per method, one observation.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use lfdnav_core::sonar::{grid_march, ObstacleShape};
use lfdnav_core::{CastMethod, Cell, CostToGo, GoalView, Heading, Pose, RangeTable, SonarConfig, World};

#[allow(dead_code)]
mod common;

fn bench_sonar(c: &mut Criterion) {
    let grid = common::random_map(1, 120);
    let cells: Vec<Cell> = grid.iter_cells().filter(|&c| grid.is_free(c)).collect();

    let mut g = c.benchmark_group("range_table_build_53x53");
    for (name, m) in [
        ("parry_voxels", CastMethod::Voxels),
        ("parry_compound", CastMethod::Compound),
        ("grid_march", CastMethod::GridMarch),
    ] {
        g.bench_function(name, |b| b.iter(|| RangeTable::build_with(black_box(&grid), m)));
    }
    g.finish();

    // All 8 rays of every free cell, per method (the per-ray time is this / (8 × free cells)).
    let voxels = ObstacleShape::voxels(&grid);
    let compound = ObstacleShape::compound(&grid);
    let mut g = c.benchmark_group(format!("ray_casts_all_free_cells_x8_{}", cells.len() * 8));
    g.bench_function("parry_voxels", |b| {
        b.iter(|| {
            cells
                .iter()
                .map(|&c| Heading::ALL.iter().map(|&d| voxels.cast(c, d).unwrap()).sum::<f32>())
                .sum::<f32>()
        })
    });
    g.bench_function("parry_compound", |b| {
        b.iter(|| {
            cells
                .iter()
                .map(|&c| Heading::ALL.iter().map(|&d| compound.cast(c, d).unwrap()).sum::<f32>())
                .sum::<f32>()
        })
    });
    g.bench_function("grid_march", |b| {
        b.iter(|| {
            cells
                .iter()
                .map(|&c| Heading::ALL.iter().map(|&d| grid_march(&grid, c, d)).sum::<f32>())
                .sum::<f32>()
        })
    });
    g.finish();

    let world = World::new(grid.clone(), SonarConfig::default()).unwrap();
    let goal = world.goal(Cell::new(48, 48)).unwrap();
    let poses: Vec<Pose> =
        cells.iter().take(256).enumerate().map(|(i, &c)| Pose::new(c, Heading::ALL[i % 8])).collect();
    let mut g = c.benchmark_group("observation");
    g.bench_function("one_observation", |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & 255;
            black_box(world.observe(black_box(poses[i]), goal))
        })
    });
    g.bench_function("goal_view_build_r10", |b| {
        b.iter(|| GoalView::new(black_box(&grid), Cell::new(48, 48), 10.0))
    });
    g.bench_function("cost_to_go_build", |b| {
        b.iter(|| CostToGo::new(black_box(world.graph()), Cell::new(48, 48)))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = bench_sonar
}
criterion_main!(benches);
