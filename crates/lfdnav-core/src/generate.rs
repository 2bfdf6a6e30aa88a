//! A seeded map generator for the paper's map categories and two extra styles.
//!
//! * [`Category::Easy`]: a few small obstacles (blocks and discs).
//! * [`Category::Medium`]: obstacles of varied shape: bars, L and T shapes, discs, blocks.
//! * [`Category::Hard`]: many obstacles, most of them dead ends: U-shaped pockets and corridors
//!   closed at one end, plus bars, L shapes and blocks.
//! * [`Category::Empty`]: no obstacles.
//! * [`Category::Rooms`], [`Category::Maze`]: rooms joined by doorways, and a corridor maze; not
//!   used for training, kept for "unseen map" tests.
//!
//! Guarantees, for every category: the cells within [`GeneratorConfig::clear_radius`] (Chebyshev
//! distance) of each cell in `keep_clear` are free, and **all free cells form one connected
//! region** under the robot's step rule (8-connected, no corner cutting), so every route between
//! free cells, in particular between the `keep_clear` cells, is solvable. Obstacles are placed one
//! at a time; one that would touch a clear zone, push the density over the category's cap or split
//! the free space is rejected and redrawn, up to a bounded number of attempts (so a map may end
//! with fewer obstacles than drawn, never with a broken guarantee). Rooms and mazes are built
//! whole, connected by construction; their clear zones are then carved out of the walls.
//!
//! Determinism: one [`ChaCha8Rng`] seeded with `seed` drives everything, so the same
//! `(category, config, keep_clear, seed)` always gives the same grid. The integer and float
//! sampling algorithms belong to `rand` (0.9 here) and could change in another major version;
//! `Cargo.lock` pins it.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::components::{Components, SplitCheck};
use crate::error::{Error, Result};
use crate::grid::{Cell, OccupancyGrid};

/// The kind of map to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Category {
    /// Few, small obstacles.
    Easy,
    /// Obstacles of varied shape.
    Medium,
    /// Many obstacles and dead ends.
    Hard,
    /// No obstacles.
    Empty,
    /// Rooms joined by doorways (not a training category).
    Rooms,
    /// A corridor maze (not a training category).
    Maze,
}

impl Category {
    /// The paper's categories with obstacles, in order.
    pub const TRAINING: [Category; 3] = [Category::Easy, Category::Medium, Category::Hard];

    /// Lower-case name, used in file names (`easy`, `medium`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Category::Easy => "easy",
            Category::Medium => "medium",
            Category::Hard => "hard",
            Category::Empty => "empty",
            Category::Rooms => "rooms",
            Category::Maze => "maze",
        }
    }

    /// The category called `name` (as [`Category::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        [Category::Easy, Category::Medium, Category::Hard, Category::Empty, Category::Rooms, Category::Maze]
            .into_iter()
            .find(|c| c.name() == name)
    }
}

impl std::fmt::Display for Category {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Category {
    type Err = Error;
    /// Parses a [`Category::name`].
    fn from_str(s: &str) -> Result<Self> {
        Category::from_name(s).ok_or_else(|| {
            Error::Invalid(format!(
                "unknown map category {s:?} (expected easy, medium, hard, empty, rooms or maze)"
            ))
        })
    }
}

/// How many obstacles a category gets and how dense it may become.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recipe {
    /// Fewest obstacles to aim for (the number is drawn uniformly in `min..=max`).
    pub min_obstacles: usize,
    /// Most obstacles.
    pub max_obstacles: usize,
    /// Cap on the fraction of blocked cells; obstacles that would exceed it are redrawn.
    pub max_density: f64,
}

/// Generator parameters. Defaults (documented on each field) give the shipped maps.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratorConfig {
    /// Map width in cells (default 53).
    pub width: usize,
    /// Map height in cells (default 53).
    pub height: usize,
    /// Chebyshev radius of the obstacle-free zone around each `keep_clear` cell (default 2, a
    /// 5×5 square).
    pub clear_radius: i32,
    /// Easy maps: 5..=9 obstacles, density ≤ 6%.
    pub easy: Recipe,
    /// Medium maps: 12..=18 obstacles, density ≤ 16%.
    pub medium: Recipe,
    /// Hard maps: 22..=30 obstacles, density ≤ 25%.
    pub hard: Recipe,
    /// Attempts allowed per obstacle before the generator settles for fewer (default 40).
    pub attempts_per_obstacle: usize,
    /// Rooms: smallest and largest room pitch in cells, walls included (default 11..=18).
    pub room_pitch: (usize, usize),
    /// Rooms: doorway width in cells (default 3).
    pub door_width: usize,
    /// Maze: corridor width in cells (default 2; walls are 1 cell thick).
    pub maze_corridor: usize,
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        GeneratorConfig {
            width: 53,
            height: 53,
            clear_radius: 2,
            easy: Recipe { min_obstacles: 5, max_obstacles: 9, max_density: 0.06 },
            medium: Recipe { min_obstacles: 12, max_obstacles: 18, max_density: 0.16 },
            hard: Recipe { min_obstacles: 22, max_obstacles: 30, max_density: 0.25 },
            attempts_per_obstacle: 40,
            room_pitch: (11, 18),
            door_width: 3,
            maze_corridor: 2,
        }
    }
}

impl GeneratorConfig {
    /// Checks the parameters; the generator calls it first.
    pub fn check(&self) -> Result<()> {
        let bad = |m: String| Err(Error::Invalid(format!("generator config: {m}")));
        check_map_size(self.width, self.height).or_else(bad)?;
        if self.clear_radius < 0 {
            return bad(format!("clear_radius must be ≥ 0, got {}", self.clear_radius));
        }
        for (name, r) in [("easy", self.easy), ("medium", self.medium), ("hard", self.hard)] {
            if r.min_obstacles > r.max_obstacles || !(0.0..1.0).contains(&r.max_density) {
                return bad(format!("{name}: need min_obstacles ≤ max_obstacles and 0 ≤ max_density < 1"));
            }
        }
        if self.attempts_per_obstacle == 0 {
            return bad("attempts_per_obstacle must be ≥ 1".into());
        }
        let (lo, hi) = self.room_pitch;
        if lo < self.door_width + 2 || lo > hi || self.door_width == 0 {
            return bad(format!("rooms: need door_width ≥ 1 and door_width + 2 ≤ room_pitch.0 ≤ room_pitch.1, got {lo}..={hi}, door {}", self.door_width));
        }
        if self.maze_corridor == 0 || 2 * (self.maze_corridor + 1) + 1 > self.width.min(self.height) {
            return bad(format!("maze: corridor width {} does not fit the map", self.maze_corridor));
        }
        Ok(())
    }
}

/// The map size every generator accepts: at least 8×8 cells, at most 2^24 cells; the error is the
/// message the caller's config error wraps.
pub(crate) fn check_map_size(width: usize, height: usize) -> std::result::Result<(), String> {
    if width < 8 || height < 8 {
        return Err(format!("maps must be at least 8x8, got {width}x{height}"));
    }
    if width.saturating_mul(height) > 1 << 24 {
        return Err(format!("a {width}x{height} map is too large"));
    }
    Ok(())
}

/// Generates a map of `category` whose `keep_clear` cells (route endpoints) are free, surrounded
/// by a clear zone, and all reachable from each other (see the module docs).
///
/// ```
/// use lfdnav_core::Cell;
/// use lfdnav_core::generate::{generate, Category, GeneratorConfig};
/// let cfg = GeneratorConfig::default();
/// let ends = [Cell::new(2, 2), Cell::new(48, 48)];
/// let a = generate(Category::Hard, &cfg, &ends, 7).unwrap();
/// assert_eq!(a, generate(Category::Hard, &cfg, &ends, 7).unwrap(), "same seed, same map");
/// assert_ne!(a, generate(Category::Hard, &cfg, &ends, 8).unwrap());
/// assert!(a.is_reachable(ends[0], ends[1]));
/// assert!(a.blocked_count() > 53 * 53 / 10);
/// ```
pub fn generate(
    category: Category,
    config: &GeneratorConfig,
    keep_clear: &[Cell],
    seed: u64,
) -> Result<OccupancyGrid> {
    config.check()?;
    let (w, h) = (config.width, config.height);
    let probe = OccupancyGrid::new(w, h);
    if let Some(c) = keep_clear.iter().find(|&&c| !probe.contains(c)) {
        return Err(Error::OutOfBounds { x: c.x as i64, y: c.y as i64, width: w, height: h });
    }
    let mut protected = vec![false; w * h];
    for &c in keep_clear {
        let r = config.clear_radius;
        for y in c.y - r..=c.y + r {
            for x in c.x - r..=c.x + r {
                if let Some(i) = probe.index(Cell::new(x, y)) {
                    protected[i] = true;
                }
            }
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    match category {
        Category::Empty => Ok(probe),
        Category::Easy => Ok(scatter(config, &config.easy, &protected, &mut rng, easy_shape)),
        Category::Medium => Ok(scatter(config, &config.medium, &protected, &mut rng, medium_shape)),
        Category::Hard => Ok(scatter(config, &config.hard, &protected, &mut rng, hard_shape)),
        Category::Rooms => structured(config, &protected, &mut rng, rooms),
        Category::Maze => structured(config, &protected, &mut rng, maze),
    }
}

/// Whether all free cells of `grid` form one region under the step rule.
///
/// ```
/// use lfdnav_core::OccupancyGrid;
/// use lfdnav_core::generate::free_space_is_connected;
/// let mut g = OccupancyGrid::new(5, 5);
/// assert!(free_space_is_connected(&g));
/// g.fill_rect(2, 0, 2, 4, true);
/// assert!(!free_space_is_connected(&g));
/// ```
pub fn free_space_is_connected(grid: &OccupancyGrid) -> bool {
    Components::of(grid).count() <= 1
}

/// Places obstacles drawn by `shape` one at a time, rejecting any that breaks the rules.
fn scatter(
    config: &GeneratorConfig,
    recipe: &Recipe,
    protected: &[bool],
    rng: &mut ChaCha8Rng,
    shape: fn(&mut ChaCha8Rng) -> Shape,
) -> OccupancyGrid {
    let (w, h) = (config.width, config.height);
    let mut grid = OccupancyGrid::new(w, h);
    let target = rng.random_range(recipe.min_obstacles..=recipe.max_obstacles);
    let max_blocked = (recipe.max_density * (w * h) as f64).floor() as usize;
    let mut placed = 0;
    let mut attempts = 0;
    // The free space starts whole (an empty grid) and stays whole, so each obstacle needs only
    // the check of what it could split.
    let mut split = SplitCheck::default();
    while placed < target && attempts < target * config.attempts_per_obstacle {
        attempts += 1;
        let s = shape(rng);
        let anchor = Cell::new(rng.random_range(0..w as i32), rng.random_range(0..h as i32));
        let turns = rng.random_range(0..4u8);
        let cells: Vec<usize> =
            s.cells(anchor, turns).filter_map(|c| grid.index(c)).filter(|&i| !grid.cells()[i]).collect();
        if cells.is_empty()
            || cells.iter().any(|&i| protected[i])
            || grid.blocked_count() + cells.len() > max_blocked
        {
            continue;
        }
        for &i in &cells {
            let _ = grid.set_blocked(grid.cell_at(i), true);
        }
        if split.still_connected(&grid, &cells) {
            placed += 1;
        } else {
            for &i in &cells {
                let _ = grid.set_blocked(grid.cell_at(i), false);
            }
        }
    }
    grid
}

/// Builds a structured map (rooms, maze), carves the clear zones, and redraws (from the same
/// RNG stream) in the unlikely case the free space ends up split.
fn structured(
    config: &GeneratorConfig,
    protected: &[bool],
    rng: &mut ChaCha8Rng,
    build: fn(&GeneratorConfig, &mut ChaCha8Rng) -> OccupancyGrid,
) -> Result<OccupancyGrid> {
    for _ in 0..32 {
        let mut grid = build(config, rng);
        for (i, _) in protected.iter().enumerate().filter(|&(_, &p)| p) {
            let _ = grid.set_blocked(grid.cell_at(i), false);
        }
        if free_space_is_connected(&grid) {
            return Ok(grid);
        }
    }
    Err(Error::Invalid("could not generate a connected map with these settings".into()))
}

/// Rooms: full-length walls at random pitches, a doorway in every wall segment between two
/// crossings (so every pair of neighbouring rooms is joined).
fn rooms(config: &GeneratorConfig, rng: &mut ChaCha8Rng) -> OccupancyGrid {
    let (w, h) = (config.width as i32, config.height as i32);
    let (lo, hi) = (config.room_pitch.0 as i32, config.room_pitch.1 as i32);
    let mut walls = |len: i32| -> Vec<i32> {
        let mut at = Vec::new();
        let mut x = rng.random_range(lo..=hi);
        while x < len - lo {
            at.push(x);
            x += rng.random_range(lo..=hi);
        }
        at
    };
    let (xs, ys) = (walls(w), walls(h));
    let mut grid = OccupancyGrid::new(config.width, config.height);
    for &x in &xs {
        grid.fill_rect(x, 0, x, h - 1, true);
    }
    for &y in &ys {
        grid.fill_rect(0, y, w - 1, y, true);
    }
    let dw = config.door_width as i32;
    // One doorway (a span along the wall) in every segment between two crossings.
    let mut doors = |crossings: &[i32], len: i32| -> Vec<(i32, i32)> {
        let bounds: Vec<i32> =
            std::iter::once(-1).chain(crossings.iter().copied()).chain(std::iter::once(len)).collect();
        let mut spans = Vec::new();
        for pair in bounds.windows(2) {
            let (a, b) = (pair[0] + 1, pair[1] - 1);
            if b < a {
                continue;
            }
            let start = if b - a < dw { a } else { rng.random_range(a..=b - dw + 1) };
            spans.push((start, (start + dw - 1).min(b)));
        }
        spans
    };
    for &x in &xs {
        for (a, b) in doors(&ys, h) {
            grid.fill_rect(x, a, x, b, false);
        }
    }
    for &y in &ys {
        for (a, b) in doors(&xs, w) {
            grid.fill_rect(a, y, b, y, false);
        }
    }
    grid
}

/// A perfect corridor maze (iterative recursive backtracker) with corridors `maze_corridor` wide
/// and walls one cell thick; leftover columns/rows at the right/bottom stay solid.
fn maze(config: &GeneratorConfig, rng: &mut ChaCha8Rng) -> OccupancyGrid {
    let c = config.maze_corridor as i32;
    let pitch = c + 1;
    let (nx, ny) = ((config.width as i32 - 1) / pitch, (config.height as i32 - 1) / pitch);
    let mut grid = OccupancyGrid::new(config.width, config.height);
    grid.fill_rect(0, 0, config.width as i32 - 1, config.height as i32 - 1, true);
    let origin = |i: i32, j: i32| (1 + i * pitch, 1 + j * pitch);
    let mut seen = vec![false; (nx * ny) as usize];
    let mut stack = vec![(0i32, 0i32)];
    seen[0] = true;
    let (x0, y0) = origin(0, 0);
    grid.fill_rect(x0, y0, x0 + c - 1, y0 + c - 1, false);
    while let Some(&(i, j)) = stack.last() {
        let mut next: Vec<(i32, i32)> = [(1, 0), (-1, 0), (0, 1), (0, -1)]
            .into_iter()
            .map(|(di, dj)| (i + di, j + dj))
            .filter(|&(a, b)| a >= 0 && b >= 0 && a < nx && b < ny && !seen[(b * nx + a) as usize])
            .collect();
        if next.is_empty() {
            stack.pop();
            continue;
        }
        next.shuffle(rng);
        let (a, b) = next[0];
        seen[(b * nx + a) as usize] = true;
        let ((xa, ya), (xb, yb)) = (origin(i, j), origin(a, b));
        // Carve both cells and the wall between them: the bounding box of the two squares.
        grid.fill_rect(xa.min(xb), ya.min(yb), xa.max(xb) + c - 1, ya.max(yb) + c - 1, false);
        stack.push((a, b));
    }
    grid
}

/// An obstacle shape in local coordinates, as a union of rectangles, before rotation.
#[derive(Debug, Clone)]
struct Shape {
    /// Inclusive rectangles `(x0, y0, x1, y1)`.
    rects: Vec<(i32, i32, i32, i32)>,
    /// Discs `(radius)` centred on the anchor.
    disc: Option<i32>,
}

impl Shape {
    fn rects(rects: Vec<(i32, i32, i32, i32)>) -> Self {
        Shape { rects, disc: None }
    }

    fn disc(r: i32) -> Self {
        Shape { rects: Vec::new(), disc: Some(r) }
    }

    /// The shape's cells, rotated by `turns` × 90° about the anchor and moved to it.
    fn cells(&self, anchor: Cell, turns: u8) -> impl Iterator<Item = Cell> + '_ {
        let rot = move |(x, y): (i32, i32)| match turns % 4 {
            0 => (x, y),
            1 => (-y, x),
            2 => (-x, -y),
            _ => (y, -x),
        };
        let rect_cells = self
            .rects
            .iter()
            .flat_map(|&(x0, y0, x1, y1)| (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| (x, y))));
        let r = self.disc.unwrap_or(-1);
        let disc_cells = (-r..=r)
            .flat_map(move |y| (-r..=r).map(move |x| (x, y)))
            .filter(move |&(x, y)| x * x + y * y <= r * r + r / 2);
        rect_cells.chain(disc_cells).map(rot).map(move |(x, y)| anchor.offset(x, y))
    }
}

fn block(rng: &mut ChaCha8Rng, lo: i32, hi: i32) -> Shape {
    let (a, b) = (rng.random_range(lo..=hi), rng.random_range(lo..=hi));
    Shape::rects(vec![(0, 0, a - 1, b - 1)])
}

fn bar(rng: &mut ChaCha8Rng, lo: i32, hi: i32) -> Shape {
    let (len, t) = (rng.random_range(lo..=hi), rng.random_range(1..=2));
    Shape::rects(vec![(0, 0, len - 1, t - 1)])
}

fn l_shape(rng: &mut ChaCha8Rng) -> Shape {
    let (a, b, t) = (rng.random_range(4..=9), rng.random_range(4..=9), rng.random_range(1..=2));
    Shape::rects(vec![(0, 0, a - 1, t - 1), (0, 0, t - 1, b - 1)])
}

fn t_shape(rng: &mut ChaCha8Rng) -> Shape {
    let (half, stem, t) = (rng.random_range(3..=5), rng.random_range(3..=7), rng.random_range(1..=2));
    Shape::rects(vec![(-half, 0, half, t - 1), (0, 0, t - 1, stem + t - 1)])
}

/// A pocket open on one side: inner width `inner`, depth `depth`, walls `t` thick. Opening at
/// local `y = depth` (after rotation, any of the four sides).
fn pocket(inner: i32, depth: i32, t: i32) -> Shape {
    let outer = inner + 2 * t;
    Shape::rects(vec![
        (0, 0, outer - 1, t - 1),                 // closed end
        (0, 0, t - 1, t + depth - 1),             // left wall
        (outer - t, 0, outer - 1, t + depth - 1), // right wall
    ])
}

fn easy_shape(rng: &mut ChaCha8Rng) -> Shape {
    if rng.random_bool(0.6) {
        block(rng, 2, 4)
    } else {
        Shape::disc(rng.random_range(1..=2))
    }
}

fn medium_shape(rng: &mut ChaCha8Rng) -> Shape {
    match rng.random_range(0..5) {
        0 => block(rng, 3, 6),
        1 => bar(rng, 6, 14),
        2 => l_shape(rng),
        3 => t_shape(rng),
        _ => Shape::disc(rng.random_range(2..=4)),
    }
}

fn hard_shape(rng: &mut ChaCha8Rng) -> Shape {
    let k = rng.random_range(0..20);
    match k {
        0..=6 => {
            // U-shaped pocket.
            let (inner, depth, t) =
                (rng.random_range(3..=6), rng.random_range(4..=8), rng.random_range(1..=2));
            pocket(inner, depth, t)
        }
        7..=11 => {
            // Corridor closed at one end.
            pocket(rng.random_range(2..=3), rng.random_range(8..=14), 1)
        }
        12..=15 => bar(rng, 8, 16),
        16..=17 => l_shape(rng),
        _ => block(rng, 3, 5),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ENDS: [Cell; 4] = [Cell::new(2, 2), Cell::new(48, 48), Cell::new(49, 2), Cell::new(3, 50)];

    fn density(g: &OccupancyGrid) -> f64 {
        g.blocked_count() as f64 / g.cells().len() as f64
    }

    #[test]
    fn every_category_keeps_endpoints_clear_and_connected() {
        let cfg = GeneratorConfig::default();
        for cat in [
            Category::Easy,
            Category::Medium,
            Category::Hard,
            Category::Empty,
            Category::Rooms,
            Category::Maze,
        ] {
            for seed in 0..6 {
                let g = generate(cat, &cfg, &ENDS, seed).unwrap();
                assert!(free_space_is_connected(&g), "{cat:?} seed {seed}");
                for e in ENDS {
                    for y in e.y - 2..=e.y + 2 {
                        for x in e.x - 2..=e.x + 2 {
                            assert!(
                                g.is_free(Cell::new(x, y)) || !g.contains(Cell::new(x, y)),
                                "{cat:?} {seed} ({x},{y})"
                            );
                        }
                    }
                }
                assert!(g.is_reachable(ENDS[0], ENDS[1]) && g.is_reachable(ENDS[2], ENDS[3]));
            }
        }
    }

    #[test]
    fn densities_rise_with_difficulty_and_respect_caps() {
        let cfg = GeneratorConfig::default();
        let mean = |cat| (0..8).map(|s| density(&generate(cat, &cfg, &ENDS, s).unwrap())).sum::<f64>() / 8.0;
        let (e, m, h) = (mean(Category::Easy), mean(Category::Medium), mean(Category::Hard));
        assert!(0.01 < e && e < m && m < h, "easy {e:.3} medium {m:.3} hard {h:.3}");
        assert!(e <= 0.06 && m <= 0.16 && h <= 0.25);
        assert!(h > 0.12, "hard maps are genuinely full: {h:.3}");
        assert_eq!(generate(Category::Empty, &cfg, &ENDS, 1).unwrap().blocked_count(), 0);
    }

    /// Free cells walled in on at least three of the four sides by an obstacle inside the map
    /// within 12 cells: the inside of pockets and dead-end corridors.
    fn pocket_cells(g: &OccupancyGrid) -> usize {
        let walled = |c: Cell, (dx, dy): (i32, i32)| {
            (1..=12).map(|k| c.offset(k * dx, k * dy)).take_while(|&n| g.contains(n)).any(|n| g.is_blocked(n))
        };
        g.iter_cells()
            .filter(|&c| g.is_free(c))
            .filter(|&c| {
                [(1, 0), (-1, 0), (0, 1), (0, -1)].into_iter().filter(|&d| walled(c, d)).count() >= 3
            })
            .count()
    }

    #[test]
    fn hard_maps_have_more_dead_ends() {
        let cfg = GeneratorConfig::default();
        let pockets =
            |cat| (0..6).map(|s| pocket_cells(&generate(cat, &cfg, &ENDS, s).unwrap())).sum::<usize>() / 6;
        let (e, m, h) = (pockets(Category::Easy), pockets(Category::Medium), pockets(Category::Hard));
        assert!(e < m && 2 * m < h, "pocket cells per map: easy {e}, medium {m}, hard {h}");
    }

    #[test]
    fn bad_config_and_out_of_bounds_endpoints_are_errors() {
        let cfg = GeneratorConfig { width: 4, ..GeneratorConfig::default() };
        assert!(generate(Category::Easy, &cfg, &[], 0).is_err());
        let cfg = GeneratorConfig::default();
        assert!(matches!(
            generate(Category::Easy, &cfg, &[Cell::new(53, 0)], 0),
            Err(Error::OutOfBounds { .. })
        ));
        assert_eq!(Category::from_name("maze"), Some(Category::Maze));
        assert_eq!("hard".parse::<Category>().unwrap().to_string(), "hard");
        assert!("tricky".parse::<Category>().is_err());
    }

    #[test]
    fn maze_is_a_maze_and_rooms_have_walls() {
        let cfg = GeneratorConfig::default();
        let m = generate(Category::Maze, &cfg, &[], 3).unwrap();
        assert!(density(&m) > 0.3, "maze density {}", density(&m));
        let r = generate(Category::Rooms, &cfg, &[], 3).unwrap();
        assert!(density(&r) > 0.03 && density(&r) < 0.2, "rooms density {}", density(&r));
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]
        #[test]
        fn any_endpoints_stay_free_and_connected(
            seed in proptest::prelude::any::<u64>(),
            cat in 0usize..6,
            ends in proptest::collection::vec((0i32..53, 0i32..53), 1..5),
        ) {
            let cats = [Category::Easy, Category::Medium, Category::Hard, Category::Empty, Category::Rooms, Category::Maze];
            let ends: Vec<Cell> = ends.into_iter().map(|(x, y)| Cell::new(x, y)).collect();
            let g = generate(cats[cat], &GeneratorConfig::default(), &ends, seed).unwrap();
            proptest::prop_assert!(free_space_is_connected(&g));
            for &a in &ends {
                proptest::prop_assert!(g.is_free(a));
                proptest::prop_assert!(g.is_reachable(ends[0], a));
            }
        }
    }
}
