//! "Narrow" maps: a seeded generator of maps full of one-cell gaps and one-cell-wide corridors,
//! for DAgger's fresh rollout maps only ([`crate::dagger::FreshMaps::narrow_maps`], off by
//! default).
//!
//! The shipped styles (easy, medium, hard) scatter blocks, bars, L/T shapes and pockets; a free
//! cell with walls on both opposite sides is rare there, so a learner trained on them has hardly
//! ever been in a one-cell corridor or driven through a one-cell gap. A narrow map is an open
//! 53×53 grid on which three kinds of feature are placed one at a time, in a random order:
//!
//! * **gapped walls**: straight walls one cell thick (horizontal or vertical, random length and
//!   place), broken by a one-cell gap every few cells;
//! * **corridors**: two parallel walls two cells apart, so the cells between them form a
//!   one-cell-wide corridor open at both ends, usually with a one-cell gap in one of its walls
//!   (a side exit);
//! * **blocks**: small rectangles, as on the easy maps.
//!
//! A feature that would push the density over [`NarrowConfig::max_density`] or split the free
//! space is rejected and redrawn (bounded attempts), so **all free cells form one connected
//! region** under the robot's step rule and every route between free cells is solvable. This is
//! neither the held-out `rooms` style (full-length walls at a pitch of 11–18 cells, 3-cell
//! doorways) nor the `maze` style (2-cell corridors); nothing here reads a MovingAI map.
//!
//! Determinism: one [`ChaCha8Rng`] seeded with `seed` drives everything, so the same
//! `(config, seed)` always gives the same grid.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::generate::{check_map_size, free_space_is_connected};
use crate::grid::{Cell, OccupancyGrid};

/// Parameters of [`generate_narrow`]; every range is inclusive and drawn uniformly. The defaults
/// (documented on each field) are the ones DAgger's fresh narrow maps use; they are the denser
/// of the two settings measured, because half as many walls and corridors helped the MovingAI
/// room map less (measured: `docs/experiments.md`, "Narrow fresh maps").
#[derive(Debug, Clone, PartialEq)]
pub struct NarrowConfig {
    /// Map width in cells (default 53, as the shipped maps).
    pub width: usize,
    /// Map height in cells (default 53).
    pub height: usize,
    /// Gapped walls per map (default 8..=12; long walls cross, so chambers with one-cell gaps form).
    pub walls: (usize, usize),
    /// Length of a gapped wall in cells (default 15..=45).
    pub wall_length: (usize, usize),
    /// Wall cells between two gaps of a gapped wall (default 2..=6).
    pub gap_spacing: (usize, usize),
    /// One-cell-wide corridors per map (default 5..=9).
    pub corridors: (usize, usize),
    /// Length of a corridor in cells (default 6..=18).
    pub corridor_length: (usize, usize),
    /// Probability that a corridor gets a one-cell side exit in one of its walls (default 0.7).
    pub side_exit: f64,
    /// Small blocks per map (default 2..=5).
    pub blocks: (usize, usize),
    /// Side of a block in cells (default 1..=3).
    pub block_side: (usize, usize),
    /// Cap on the fraction of blocked cells (default 0.35).
    pub max_density: f64,
    /// Attempts allowed per feature before the generator settles for fewer (default 40).
    pub attempts_per_feature: usize,
}

impl Default for NarrowConfig {
    fn default() -> Self {
        NarrowConfig {
            width: 53,
            height: 53,
            walls: (8, 12),
            wall_length: (15, 45),
            gap_spacing: (2, 6),
            corridors: (5, 9),
            corridor_length: (6, 18),
            side_exit: 0.7,
            blocks: (2, 5),
            block_side: (1, 3),
            max_density: 0.35,
            attempts_per_feature: 40,
        }
    }
}

impl NarrowConfig {
    /// Checks the parameters; [`generate_narrow`] calls it first. The error names the field.
    ///
    /// ```
    /// use lfdnav_core::narrow::NarrowConfig;
    /// assert!(NarrowConfig::default().check().is_ok());
    /// let bad = NarrowConfig { gap_spacing: (0, 4), ..NarrowConfig::default() };
    /// assert!(bad.check().unwrap_err().to_string().contains("gap_spacing"));
    /// ```
    pub fn check(&self) -> Result<()> {
        let bad = |m: String| Err(Error::Invalid(format!("narrow map config: {m}")));
        check_map_size(self.width, self.height).or_else(bad)?;
        let ranges = [
            ("walls", self.walls, 0),
            ("wall_length", self.wall_length, 3),
            ("gap_spacing", self.gap_spacing, 1),
            ("corridors", self.corridors, 0),
            ("corridor_length", self.corridor_length, 3),
            ("blocks", self.blocks, 0),
            ("block_side", self.block_side, 1),
        ];
        for (name, (lo, hi), least) in ranges {
            if lo > hi || lo < least {
                return bad(format!("{name}: need {least} ≤ min ≤ max, got {lo}..={hi}"));
            }
        }
        if !(0.0..=1.0).contains(&self.side_exit) {
            return bad(format!("side_exit must be a probability, got {}", self.side_exit));
        }
        if !(0.0..1.0).contains(&self.max_density) {
            return bad(format!("max_density must be in [0, 1), got {}", self.max_density));
        }
        if self.attempts_per_feature == 0 {
            return bad("attempts_per_feature must be ≥ 1".into());
        }
        Ok(())
    }
}

/// One kind of feature of a narrow map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Feature {
    Wall,
    Corridor,
    Block,
}

/// Generates a narrow map (see the module docs): connected free space, gapped walls, one-cell
/// corridors and small blocks.
///
/// ```
/// use lfdnav_core::generate::free_space_is_connected;
/// use lfdnav_core::narrow::{generate_narrow, narrow_cells, NarrowConfig};
/// let cfg = NarrowConfig::default();
/// let g = generate_narrow(&cfg, 3).unwrap();
/// assert_eq!(g, generate_narrow(&cfg, 3).unwrap(), "same seed, same map");
/// assert_ne!(g, generate_narrow(&cfg, 4).unwrap());
/// assert!(free_space_is_connected(&g));
/// assert!(narrow_cells(&g) >= 20, "one-cell gaps and corridors");
/// ```
pub fn generate_narrow(config: &NarrowConfig, seed: u64) -> Result<OccupancyGrid> {
    config.check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut plan = Vec::new();
    for (kind, (lo, hi)) in [
        (Feature::Wall, config.walls),
        (Feature::Corridor, config.corridors),
        (Feature::Block, config.blocks),
    ] {
        let n = rng.random_range(lo..=hi);
        plan.extend(std::iter::repeat_n(kind, n));
    }
    plan.shuffle(&mut rng);
    let (w, h) = (config.width, config.height);
    let mut grid = OccupancyGrid::new(w, h);
    let max_blocked = (config.max_density * (w * h) as f64).floor() as usize;
    for kind in plan {
        for _ in 0..config.attempts_per_feature {
            let (walls, must_be_free) = match kind {
                Feature::Wall => gapped_wall(config, &mut rng),
                Feature::Corridor => corridor(config, &mut rng),
                Feature::Block => (block(config, &mut rng), Vec::new()),
            };
            if try_place(&mut grid, &walls, &must_be_free, max_blocked) {
                break;
            }
        }
    }
    Ok(grid)
}

/// Blocks the cells of `walls` that lie in the map, unless that would leave a cell of
/// `must_be_free` blocked, exceed `max_blocked` blocked cells, add nothing, or split the free
/// space; in those cases the grid is left unchanged. Returns whether the feature was placed.
fn try_place(grid: &mut OccupancyGrid, walls: &[Cell], must_be_free: &[Cell], max_blocked: usize) -> bool {
    if must_be_free.iter().any(|&c| !grid.is_free(c)) {
        return false;
    }
    let mut added: Vec<Cell> = walls.iter().copied().filter(|&c| grid.is_free(c)).collect();
    added.sort_unstable_by_key(|c| (c.y, c.x));
    added.dedup();
    if added.is_empty() || grid.blocked_count() + added.len() > max_blocked {
        return false;
    }
    for &c in &added {
        let _ = grid.set_blocked(c, true);
    }
    if free_space_is_connected(grid) {
        return true;
    }
    for &c in &added {
        let _ = grid.set_blocked(c, false);
    }
    false
}

/// A random anchor cell and a unit direction along the feature (`(1, 0)` or `(0, 1)`).
fn anchor_and_direction(config: &NarrowConfig, rng: &mut ChaCha8Rng) -> (Cell, (i32, i32)) {
    let anchor =
        Cell::new(rng.random_range(0..config.width as i32), rng.random_range(0..config.height as i32));
    let dir = if rng.random_bool(0.5) { (1, 0) } else { (0, 1) };
    (anchor, dir)
}

/// A straight one-cell-thick wall with a one-cell gap every `gap_spacing` wall cells (at least
/// one gap). Returns the wall cells (gaps excluded) and the gap cells, which must stay free.
fn gapped_wall(config: &NarrowConfig, rng: &mut ChaCha8Rng) -> (Vec<Cell>, Vec<Cell>) {
    let (start, (dx, dy)) = anchor_and_direction(config, rng);
    let len = rng.random_range(config.wall_length.0..=config.wall_length.1) as i32;
    let (lo, hi) = config.gap_spacing;
    // The first gap lies strictly inside the wall, so it has wall cells on both sides.
    let mut next_gap = rng.random_range(1..=hi.min(len as usize - 2)) as i32;
    let (mut walls, mut gaps) = (Vec::new(), Vec::new());
    for i in 0..len {
        let c = start.offset(i * dx, i * dy);
        if i == next_gap && i + 1 < len {
            gaps.push(c);
            next_gap += 1 + rng.random_range(lo..=hi) as i32;
        } else {
            walls.push(c);
        }
    }
    (walls, gaps)
}

/// Two parallel walls two cells apart: the cells between them are a one-cell-wide corridor, open
/// at both ends, with an optional one-cell side exit. Returns the wall cells and the corridor's
/// cells (which must be free when it is placed, so that it really is a corridor).
fn corridor(config: &NarrowConfig, rng: &mut ChaCha8Rng) -> (Vec<Cell>, Vec<Cell>) {
    let (start, (dx, dy)) = anchor_and_direction(config, rng);
    let len = rng.random_range(config.corridor_length.0..=config.corridor_length.1) as i32;
    // Across the corridor: the perpendicular direction.
    let (ax, ay) = (dy, dx);
    let exit = rng
        .random_bool(config.side_exit)
        .then(|| (rng.random_range(1..len - 1), if rng.random_bool(0.5) { 0 } else { 2 }));
    let (mut walls, mut lane) = (Vec::new(), Vec::new());
    for i in 0..len {
        for side in [0, 2] {
            if exit == Some((i, side)) {
                continue;
            }
            walls.push(start.offset(i * dx + side * ax, i * dy + side * ay));
        }
        lane.push(start.offset(i * dx + ax, i * dy + ay));
    }
    (walls, lane)
}

/// A small rectangle.
fn block(config: &NarrowConfig, rng: &mut ChaCha8Rng) -> Vec<Cell> {
    let (lo, hi) = config.block_side;
    let (bw, bh) = (rng.random_range(lo..=hi) as i32, rng.random_range(lo..=hi) as i32);
    let x0 = rng.random_range(0..config.width as i32);
    let y0 = rng.random_range(0..config.height as i32);
    (0..bh).flat_map(|y| (0..bw).map(move |x| Cell::new(x0 + x, y0 + y))).collect()
}

/// How many free cells of `grid` are pinched: both left and right neighbours, or both upper and
/// lower neighbours, lie in the map and are blocked — the cells of one-cell gaps and one-cell-wide
/// corridors, where a robot's two side sonars read half a cell.
///
/// ```
/// use lfdnav_core::OccupancyGrid;
/// use lfdnav_core::narrow::narrow_cells;
/// let mut g = OccupancyGrid::new(7, 5);
/// assert_eq!(narrow_cells(&g), 0);
/// g.fill_rect(3, 0, 3, 4, true); // a wall...
/// g.fill_rect(3, 2, 3, 2, false); // ...with a one-cell gap at (3, 2)
/// assert_eq!(narrow_cells(&g), 1);
/// ```
pub fn narrow_cells(grid: &OccupancyGrid) -> usize {
    let wall = |c: Cell| grid.contains(c) && grid.is_blocked(c);
    grid.iter_cells()
        .filter(|&c| grid.is_free(c))
        .filter(|&c| {
            (wall(c.offset(-1, 0)) && wall(c.offset(1, 0))) || (wall(c.offset(0, -1)) && wall(c.offset(0, 1)))
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{generate, Category, GeneratorConfig};

    #[test]
    fn maps_are_connected_deterministic_and_full_of_narrow_cells() {
        let cfg = NarrowConfig::default();
        let mut narrow_total = 0;
        for seed in 0..12 {
            let g = generate_narrow(&cfg, seed).unwrap();
            assert_eq!((g.width(), g.height()), (53, 53));
            assert!(free_space_is_connected(&g), "seed {seed}");
            assert_eq!(g, generate_narrow(&cfg, seed).unwrap(), "seed {seed}");
            assert!(g.blocked_count() as f64 <= cfg.max_density * (53.0 * 53.0));
            let n = narrow_cells(&g);
            assert!(n >= 20, "seed {seed}: only {n} narrow cells");
            narrow_total += n;
        }
        // The shipped hard maps (the densest training style) have far fewer.
        let hard_total: usize = (0..12)
            .map(|seed| {
                narrow_cells(&generate(Category::Hard, &GeneratorConfig::default(), &[], seed).unwrap())
            })
            .sum();
        assert!(narrow_total > 3 * hard_total, "narrow {narrow_total} vs hard {hard_total}");
    }

    #[test]
    fn gaps_are_one_cell_wide_and_kept_open() {
        let cfg = NarrowConfig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for _ in 0..200 {
            let (walls, gaps) = gapped_wall(&cfg, &mut rng);
            assert!(!gaps.is_empty());
            for g in &gaps {
                // Both neighbours along the wall are wall cells.
                let along: Vec<Cell> =
                    walls.iter().copied().filter(|w| (w.x - g.x).abs() + (w.y - g.y).abs() == 1).collect();
                assert_eq!(along.len(), 2, "gap {g:?}");
            }
            let (walls, lane) = corridor(&cfg, &mut rng);
            assert!(lane.len() >= cfg.corridor_length.0);
            // Every lane cell has a wall on at least one side, all but at most one on both.
            let both = lane
                .iter()
                .filter(|l| walls.iter().filter(|w| (w.x - l.x).abs() + (w.y - l.y).abs() == 1).count() == 2)
                .count();
            assert!(both + 1 >= lane.len());
        }
    }

    #[test]
    fn rejected_features_leave_the_grid_unchanged() {
        let mut g = OccupancyGrid::new(5, 5);
        // A full wall would split the map: rejected, nothing blocked.
        let wall: Vec<Cell> = (0..5).map(|y| Cell::new(2, y)).collect();
        assert!(!try_place(&mut g, &wall, &[], 25));
        assert_eq!(g.blocked_count(), 0);
        // Over the density cap: rejected.
        assert!(!try_place(&mut g, &wall[..4], &[], 3));
        assert_eq!(g.blocked_count(), 0);
        // A cell that must stay free is blocked already: rejected.
        g.set_blocked(Cell::new(0, 0), true).unwrap();
        assert!(!try_place(&mut g, &wall[..4], &[Cell::new(0, 0)], 25));
        assert!(try_place(&mut g, &wall[..4], &[Cell::new(2, 4)], 25));
        assert_eq!(g.blocked_count(), 5);
    }

    #[test]
    fn bad_configs_are_refused_with_the_field_named() {
        for (cfg, field) in [
            (NarrowConfig { width: 4, ..NarrowConfig::default() }, "8x8"),
            (NarrowConfig { walls: (5, 2), ..NarrowConfig::default() }, "walls"),
            (NarrowConfig { corridor_length: (2, 9), ..NarrowConfig::default() }, "corridor_length"),
            (NarrowConfig { side_exit: 1.5, ..NarrowConfig::default() }, "side_exit"),
            (NarrowConfig { max_density: 1.0, ..NarrowConfig::default() }, "max_density"),
            (NarrowConfig { attempts_per_feature: 0, ..NarrowConfig::default() }, "attempts"),
        ] {
            let e = generate_narrow(&cfg, 0).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }
}
