//! A robot with a size on random grids: the exact distance transform against a brute-force
//! clearance check, and the world of a robot of radius R against its configuration space.

use lfdnav_core::clearance::{inflate, squared_clearance};
use lfdnav_core::episode::{run_episode, EpisodeConfig, ExpertPolicy, Outcome};
use lfdnav_core::{Cell, OccupancyGrid, Route, SonarConfig, World};
use proptest::prelude::*;

fn grid_strategy() -> impl Strategy<Value = OccupancyGrid> {
    (1usize..24, 1usize..24, 0.0f64..0.3).prop_flat_map(|(w, h, p)| {
        proptest::collection::vec(proptest::bool::weighted(p), w * h)
            .prop_map(move |cells| OccupancyGrid::from_cells(w, h, cells).unwrap())
    })
}

/// The squared centre-to-centre distance from `c` to the nearest blocked cell or cell outside
/// the map, by looking at every one of them.
fn brute_force(grid: &OccupancyGrid, c: Cell) -> i64 {
    let (w, h) = (grid.width() as i32, grid.height() as i32);
    let mut best = i64::MAX;
    for y in -1..=h {
        for x in -1..=w {
            let q = Cell::new(x, y);
            if grid.is_blocked(q) {
                let (dx, dy) = (i64::from(x - c.x), i64::from(y - c.y));
                best = best.min(dx * dx + dy * dy);
            }
        }
    }
    best
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn distance_transform_is_exact(grid in grid_strategy()) {
        let d2 = squared_clearance(&grid);
        for c in grid.iter_cells() {
            prop_assert_eq!(d2[grid.index(c).unwrap()], brute_force(&grid, c), "cell {}", c);
        }
    }

    #[test]
    fn inflated_cells_are_exactly_those_within_the_radius(grid in grid_strategy(), r in 0.0f64..6.0) {
        let space = inflate(&grid, r);
        for c in grid.iter_cells() {
            let clear = (brute_force(&grid, c) as f64).sqrt() > r;
            prop_assert_eq!(space.is_free(c), clear, "cell {} r {}", c, r);
        }
        if r < 1.0 {
            prop_assert_eq!(&space, &grid);
        }
    }

    #[test]
    fn a_sized_robots_expert_keeps_its_clearance(grid in grid_strategy(), r in 1.0f64..3.0, a in 0usize..600, b in 0usize..600) {
        let Ok(world) = World::with_robot(grid.clone(), SonarConfig::default(), r) else { return Ok(()) };
        let free: Vec<Cell> = world.grid().iter_cells().filter(|&c| world.grid().is_free(c)).collect();
        // A robot too wide for every cell of a small map has no route to drive.
        prop_assume!(!free.is_empty());
        let (start, goal) = (free[a % free.len()], free[b % free.len()]);
        let route = Route::new(start, goal);
        let e = run_episode(&world, &route, &mut ExpertPolicy, &EpisodeConfig::default(), 0).unwrap();
        prop_assert_eq!(e.outcome == Outcome::Success, world.grid().is_reachable(start, goal));
        for p in &e.trajectory {
            prop_assert!((brute_force(&grid, p.cell) as f64).sqrt() > r, "{} too close", p.cell);
        }
    }
}

#[test]
fn sonars_measure_the_real_obstacles_from_the_centre() {
    let mut g = OccupancyGrid::new(20, 9);
    g.fill_rect(12, 0, 12, 8, true);
    let point = World::new(g.clone(), SonarConfig::default()).unwrap();
    let fat = World::with_robot(g, SonarConfig::default(), 2.0).unwrap();
    let pose = lfdnav_core::Pose::new(Cell::new(5, 4), lfdnav_core::Heading::new(0).unwrap());
    let goal = Cell::new(3, 4);
    let (a, b) = (point.observe(pose, point.goal(goal).unwrap()), fat.observe(pose, fat.goal(goal).unwrap()));
    assert_eq!(a, b, "same readings: the inflation is not an obstacle to the sonars");
    assert!(fat.grid().is_blocked(Cell::new(10, 4)) && point.grid().is_free(Cell::new(10, 4)));
}
