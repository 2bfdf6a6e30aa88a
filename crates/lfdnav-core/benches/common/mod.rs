//! Shared bench inputs: seeded random 53x53 obstacle maps (rectangles of varied size).

use lfdnav_core::{Cell, OccupancyGrid};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A 53x53 map with `rects` random rectangles (1..=6 cells a side), the two paper routes' corners
/// kept free.
pub fn random_map(seed: u64, rects: usize) -> OccupancyGrid {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut g = OccupancyGrid::new(53, 53);
    for _ in 0..rects {
        let (x, y) = (rng.random_range(0..53), rng.random_range(0..53));
        let (w, h) = (rng.random_range(0..6), rng.random_range(0..6));
        g.fill_rect(x, y, x + w, y + h, true);
    }
    for (x, y) in [(2, 2), (48, 48), (49, 2), (3, 50)] {
        g.fill_rect(x - 1, y - 1, x + 1, y + 1, false);
    }
    g
}

/// `n` random (start, goal) pairs of free cells connected in `g`.
pub fn random_queries(g: &OccupancyGrid, seed: u64, n: usize) -> Vec<(Cell, Cell)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let s = Cell::new(rng.random_range(0..53), rng.random_range(0..53));
        let t = Cell::new(rng.random_range(0..53), rng.random_range(0..53));
        if g.is_free(s) && g.is_free(t) && g.is_reachable(s, t) {
            out.push((s, t));
        }
    }
    out
}
