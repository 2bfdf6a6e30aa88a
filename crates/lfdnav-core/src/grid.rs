//! [`OccupancyGrid`]: a W×H map of free and blocked unit cells, with bounds-checked access.
//!
//! Coordinates are `(x, y)` = (column, row), 0-based, origin top-left, as in images and MovingAI
//! files. Every query treats the outside of the map as an obstacle, so callers never index out of
//! range.

use crate::error::{Error, Result};

/// A grid cell `(x, y)`: column and row. Signed so that neighbours of border cells can be named;
/// cells outside the map are blocked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    /// Column, 0 at the left.
    pub x: i32,
    /// Row, 0 at the top.
    pub y: i32,
}

impl Cell {
    /// The cell at column `x`, row `y`.
    ///
    /// ```
    /// let c = lfdnav_core::Cell::new(2, 3);
    /// assert_eq!((c.x, c.y), (2, 3));
    /// ```
    pub const fn new(x: i32, y: i32) -> Self {
        Cell { x, y }
    }

    /// This cell moved by `(dx, dy)`.
    pub const fn offset(self, dx: i32, dy: i32) -> Self {
        Cell { x: self.x + dx, y: self.y + dy }
    }

    /// The centre of the cell in map coordinates (cells are unit squares, cell `(0, 0)` spans
    /// `[0, 1] × [0, 1]`).
    pub fn centre(self) -> (f64, f64) {
        (self.x as f64 + 0.5, self.y as f64 + 0.5)
    }
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// A W×H occupancy grid: each cell is free or blocked. Row-major, row 0 at the top.
///
/// ```
/// use lfdnav_core::{Cell, OccupancyGrid};
/// let mut g = OccupancyGrid::new(4, 3);
/// g.set_blocked(Cell::new(1, 2), true).unwrap();
/// assert!(g.is_blocked(Cell::new(1, 2)));
/// assert!(g.is_free(Cell::new(0, 0)));
/// assert!(g.is_blocked(Cell::new(-1, 0)), "outside counts as obstacle");
/// assert!(g.set_blocked(Cell::new(4, 0), true).is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct OccupancyGrid {
    width: usize,
    height: usize,
    blocked: Vec<bool>,
}

/// The most cells a map may have: 10⁸, a 10,000 × 10,000 map. Sizes read from a file or given by
/// a caller are checked against it ([`OccupancyGrid::check_size`]) before anything is allocated.
pub const MAX_MAP_CELLS: usize = 100_000_000;

impl OccupancyGrid {
    /// Errors unless a `width` × `height` map is non-empty and within [`MAX_MAP_CELLS`] (checked
    /// arithmetic: sizes whose product overflows are refused, not wrapped).
    ///
    /// ```
    /// use lfdnav_core::OccupancyGrid;
    /// assert!(OccupancyGrid::check_size(10_000, 10_000).is_ok());
    /// assert!(OccupancyGrid::check_size(1 << 40, 1 << 40).unwrap_err().to_string().contains("at most 100000000 cells"));
    /// assert!(OccupancyGrid::check_size(0, 5).is_err());
    /// ```
    pub fn check_size(width: usize, height: usize) -> Result<()> {
        match width.checked_mul(height) {
            Some(0) => Err(Error::Invalid(format!("a map needs at least one cell, not {width}x{height}"))),
            Some(n) if n <= MAX_MAP_CELLS => Ok(()),
            _ => Err(Error::Invalid(format!(
                "a {width}x{height} map is too large: at most {MAX_MAP_CELLS} cells (10,000 x 10,000)"
            ))),
        }
    }

    /// An all-free grid of `width` × `height` cells (sizes from outside are first checked with
    /// [`OccupancyGrid::check_size`]).
    pub fn new(width: usize, height: usize) -> Self {
        OccupancyGrid { width, height, blocked: vec![false; width * height] }
    }

    /// A grid from row-major cells (`true` = blocked). Errors when the length is not
    /// `width * height`.
    pub fn from_cells(width: usize, height: usize, blocked: Vec<bool>) -> Result<Self> {
        if blocked.len() != width * height {
            return Err(Error::Invalid(format!(
                "{} cells given for a {width}x{height} map ({} expected)",
                blocked.len(),
                width * height
            )));
        }
        Ok(OccupancyGrid { width, height, blocked })
    }

    /// Width in cells (number of columns).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in cells (number of rows).
    pub fn height(&self) -> usize {
        self.height
    }

    /// The row-major cells, `true` = blocked.
    pub fn cells(&self) -> &[bool] {
        &self.blocked
    }

    /// Whether `cell` lies inside the map.
    pub fn contains(&self, cell: Cell) -> bool {
        cell.x >= 0 && cell.y >= 0 && (cell.x as usize) < self.width && (cell.y as usize) < self.height
    }

    /// The row-major index of `cell`, or `None` outside the map.
    pub fn index(&self, cell: Cell) -> Option<usize> {
        self.contains(cell).then(|| cell.y as usize * self.width + cell.x as usize)
    }

    /// The cell at row-major `index` (no bounds check beyond the arithmetic).
    pub fn cell_at(&self, index: usize) -> Cell {
        Cell::new((index % self.width) as i32, (index / self.width) as i32)
    }

    /// `Some(blocked)` inside the map, `None` outside.
    pub fn get(&self, cell: Cell) -> Option<bool> {
        self.index(cell).map(|i| self.blocked[i])
    }

    /// Whether `cell` is an obstacle; outside the map counts as obstacle.
    #[inline]
    pub fn is_blocked(&self, cell: Cell) -> bool {
        self.get(cell).unwrap_or(true)
    }

    /// Whether `cell` is inside the map and free.
    #[inline]
    pub fn is_free(&self, cell: Cell) -> bool {
        !self.is_blocked(cell)
    }

    /// Marks `cell` blocked or free; errors outside the map.
    pub fn set_blocked(&mut self, cell: Cell, blocked: bool) -> Result<()> {
        match self.index(cell) {
            Some(i) => {
                self.blocked[i] = blocked;
                Ok(())
            }
            None => Err(Error::OutOfBounds {
                x: cell.x as i64,
                y: cell.y as i64,
                width: self.width,
                height: self.height,
            }),
        }
    }

    /// Blocks every cell of the rectangle `[x0, x1] × [y0, y1]` (inclusive) that lies in the map;
    /// the parts outside are ignored.
    pub fn fill_rect(&mut self, x0: i32, y0: i32, x1: i32, y1: i32, blocked: bool) {
        let (xa, xb) = (x0.min(x1).max(0), x0.max(x1).min(self.width as i32 - 1));
        let (ya, yb) = (y0.min(y1).max(0), y0.max(y1).min(self.height as i32 - 1));
        for y in ya..=yb {
            for x in xa..=xb {
                self.blocked[y as usize * self.width + x as usize] = blocked;
            }
        }
    }

    /// Every cell of the map in row-major order.
    pub fn iter_cells(&self) -> impl Iterator<Item = Cell> + '_ {
        (0..self.height as i32).flat_map(move |y| (0..self.width as i32).map(move |x| Cell::new(x, y)))
    }

    /// The number of blocked cells.
    pub fn blocked_count(&self) -> usize {
        self.blocked.iter().filter(|&&b| b).count()
    }

    /// Whether a one-cell step from `from` by `(dx, dy)` (each in −1..=1) is legal: the target is
    /// free and, for a diagonal, both orthogonal neighbours are free (no corner cutting, the
    /// MovingAI rule).
    ///
    /// ```
    /// use lfdnav_core::{Cell, OccupancyGrid};
    /// let mut g = OccupancyGrid::new(3, 3);
    /// g.set_blocked(Cell::new(1, 0), true).unwrap();
    /// assert!(!g.can_step(Cell::new(0, 1), 1, -1), "cuts the corner at (1, 0)");
    /// assert!(g.can_step(Cell::new(0, 1), 1, 1));
    /// ```
    #[inline]
    pub fn can_step(&self, from: Cell, dx: i32, dy: i32) -> bool {
        step_footprint(from, dx, dy).all(|c| self.is_free(c))
    }

    /// Which cells can be reached from `start` by legal 8-connected steps (no corner cutting),
    /// as a row-major mask. Empty (all `false`) when `start` is blocked.
    pub fn reachable_from(&self, start: Cell) -> Vec<bool> {
        let mut seen = vec![false; self.blocked.len()];
        let Some(s) = self.index(start) else { return seen };
        if self.blocked[s] {
            return seen;
        }
        seen[s] = true;
        let mut stack = vec![start];
        while let Some(c) = stack.pop() {
            for (dx, dy) in NEIGHBOUR_OFFSETS {
                if self.can_step(c, dx, dy) {
                    let n = c.offset(dx, dy);
                    let i = n.y as usize * self.width + n.x as usize;
                    if !seen[i] {
                        seen[i] = true;
                        stack.push(n);
                    }
                }
            }
        }
        seen
    }

    /// Whether `goal` can be reached from `start` by legal steps.
    pub fn is_reachable(&self, start: Cell, goal: Cell) -> bool {
        match self.index(goal) {
            Some(g) => self.reachable_from(start)[g],
            None => false,
        }
    }
}

/// The cells a one-cell step from `from` by `(dx, dy)` needs free, the rule of
/// [`OccupancyGrid::can_step`]: the target first, then, for a diagonal step, the two orthogonal
/// neighbours whose shared corner it passes (no corner cutting). A sensor model that learns a step
/// is legal learns these cells are free.
///
/// ```
/// use lfdnav_core::{grid::step_footprint, Cell};
/// let c = Cell::new(3, 3);
/// assert_eq!(step_footprint(c, 1, 0).collect::<Vec<_>>(), [Cell::new(4, 3)]);
/// assert_eq!(step_footprint(c, 1, -1).collect::<Vec<_>>(), [Cell::new(4, 2), Cell::new(4, 3), Cell::new(3, 2)]);
/// ```
#[inline]
pub fn step_footprint(from: Cell, dx: i32, dy: i32) -> impl Iterator<Item = Cell> {
    let diagonal = dx != 0 && dy != 0;
    [Some(from.offset(dx, dy)), diagonal.then(|| from.offset(dx, 0)), diagonal.then(|| from.offset(0, dy))]
        .into_iter()
        .flatten()
}

/// The 8 grid offsets `(dx, dy)`, in heading order: E, NE, N, NW, W, SW, S, SE (screen
/// coordinates: y grows downwards, so "N" is `(0, -1)`).
pub const NEIGHBOUR_OFFSETS: [(i32, i32); 8] =
    [(1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1)];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reachability_respects_corner_rule() {
        // . #
        // # .   the two free cells touch only diagonally: not connected without corner cutting.
        let g = OccupancyGrid::from_cells(2, 2, vec![false, true, true, false]).unwrap();
        assert!(!g.is_reachable(Cell::new(0, 0), Cell::new(1, 1)));
        let g = OccupancyGrid::new(2, 2);
        assert!(g.is_reachable(Cell::new(0, 0), Cell::new(1, 1)));
    }

    #[test]
    fn fill_rect_clips() {
        let mut g = OccupancyGrid::new(5, 5);
        g.fill_rect(-3, 3, 1, 10, true);
        assert_eq!(g.blocked_count(), 4);
        assert!(g.is_blocked(Cell::new(0, 4)) && g.is_blocked(Cell::new(1, 3)));
    }

    #[test]
    fn from_cells_checks_length() {
        assert!(OccupancyGrid::from_cells(3, 3, vec![false; 8]).is_err());
    }
}
