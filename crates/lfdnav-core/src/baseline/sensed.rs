//! [`SensedMap`]: what the sonars have shown of a map — each cell unknown, free or blocked, and the
//! diagonal steps seen illegal whose blocking cell is not known yet.
//!
//! A reading is turned back into grid facts by [`ray_extent`] along the cells of [`ray_cells`]
//! (the sonar module's own geometry): every step the reading proves legal makes its
//! [`step_footprint`] free (the target and, for a diagonal, the two side cells); a reading below
//! the maximum range proves the next step illegal. For a straight ray that names the blocked cell.
//! For a diagonal ray it says only that one of three cells is blocked: the step is recorded as
//! forbidden, and as soon as two of the three cells are known free the third is marked blocked.
//!
//! Noise-free readings never contradict each other. Noisy ones can: a cell once seen blocked stays
//! blocked (a free reading does not clear it), so a planner on this map never plans through a cell
//! the sonars have seen blocked.

use crate::grid::{step_footprint, Cell, OccupancyGrid};
use crate::planning::StepGraph;
use crate::robot::{Heading, Pose};
use crate::sonar::{ray_cells, ray_extent};

/// What is known of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Sensed {
    /// No sonar has covered it.
    #[default]
    Unknown,
    /// A reading proved it free (or the robot stood on it).
    Free,
    /// A reading proved it an obstacle.
    Blocked,
}

/// The steps from `from` along `direction` one after the other for which `legal(cell)` (the step
/// from `cell` along `direction`) holds, at most `cap`.
#[inline]
pub(crate) fn free_run(from: Cell, direction: Heading, cap: u32, legal: impl Fn(Cell) -> bool) -> u32 {
    let (dx, dy) = direction.offset();
    let (mut from, mut run) = (from, 0);
    while run < cap && legal(from) {
        from = from.offset(dx, dy);
        run += 1;
    }
    run
}

/// The map as the sonars have seen it (see the module docs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SensedMap {
    width: usize,
    height: usize,
    cells: Vec<Sensed>,
    /// Bit `d` of a cell: the step along heading `d` is known illegal.
    forbidden: Vec<u8>,
    /// Forbidden diagonal steps none of whose three cells is known blocked yet.
    pending: Vec<(Cell, Heading)>,
    /// How many obstacle facts (blocked cells, forbidden steps) have been learned.
    facts: usize,
    /// Whether a cell changed state or a step was forbidden since the pending steps were last
    /// resolved (only then can one of them resolve).
    dirty: bool,
    /// The planner's graph, kept up to date with every fact.
    graph: StepGraph,
}

impl SensedMap {
    /// A `width` × `height` map with every cell unknown. Outside it everything counts as blocked,
    /// as on the real map.
    ///
    /// ```
    /// use lfdnav_core::baseline::{Sensed, SensedMap};
    /// use lfdnav_core::Cell;
    /// let m = SensedMap::new(4, 3);
    /// assert_eq!((m.width(), m.height()), (4, 3));
    /// assert_eq!(m.get(Cell::new(1, 1)), Sensed::Unknown);
    /// assert_eq!(m.get(Cell::new(4, 0)), Sensed::Blocked);
    /// ```
    pub fn new(width: usize, height: usize) -> Self {
        SensedMap {
            width,
            height,
            cells: vec![Sensed::Unknown; width * height],
            forbidden: vec![0; width * height],
            pending: Vec::new(),
            facts: 0,
            dirty: false,
            graph: StepGraph::new(&OccupancyGrid::new(width, height)),
        }
    }

    /// Width in cells.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in cells.
    pub fn height(&self) -> usize {
        self.height
    }

    fn index(&self, cell: Cell) -> Option<usize> {
        (cell.x >= 0 && cell.y >= 0 && (cell.x as usize) < self.width && (cell.y as usize) < self.height)
            .then(|| cell.y as usize * self.width + cell.x as usize)
    }

    /// What is known of `cell`; outside the map, [`Sensed::Blocked`].
    pub fn get(&self, cell: Cell) -> Sensed {
        self.index(cell).map_or(Sensed::Blocked, |i| self.cells[i])
    }

    /// Whether `cell` is known blocked (outside the map counts as blocked).
    pub fn is_blocked(&self, cell: Cell) -> bool {
        self.get(cell) == Sensed::Blocked
    }

    /// The number of obstacle facts learned so far (blocked cells and forbidden steps); it grows
    /// exactly when [`SensedMap::update`] returns `true`.
    pub fn facts(&self) -> usize {
        self.facts
    }

    /// The cells known blocked, row-major.
    pub fn blocked_cells(&self) -> impl Iterator<Item = Cell> + '_ {
        (0..self.cells.len())
            .filter(|&i| self.cells[i] == Sensed::Blocked)
            .map(|i| Cell::new((i % self.width) as i32, (i / self.width) as i32))
    }

    /// Whether the step from `from` along `direction` is known illegal: `from` or a cell of its
    /// footprint is known blocked (outside the map counts as blocked), or the step itself was seen
    /// blocked.
    pub fn is_step_forbidden(&self, from: Cell, direction: Heading) -> bool {
        let (dx, dy) = direction.offset();
        self.index(from).is_none_or(|i| {
            self.cells[i] == Sensed::Blocked || self.forbidden[i] & (1 << direction.index()) != 0
        }) || step_footprint(from, dx, dy).any(|c| self.is_blocked(c))
    }

    /// Whether the step from `from` along `direction` is known legal: every cell of its footprint
    /// is known free.
    #[inline]
    pub fn is_step_known_legal(&self, from: Cell, direction: Heading) -> bool {
        let (dx, dy) = direction.offset();
        let free = |c: Cell| self.get(c) == Sensed::Free;
        free(from.offset(dx, dy))
            && (!direction.is_diagonal() || free(from.offset(dx, 0)) && free(from.offset(0, dy)))
    }

    /// The known-legal steps from `from` along `direction`, one after the other, at most `cap`
    /// ([`SensedMap::is_step_known_legal`] of each).
    #[inline]
    pub fn known_free_run(&self, from: Cell, direction: Heading, cap: u32) -> u32 {
        free_run(from, direction, cap, |c| self.is_step_known_legal(c, direction))
    }

    /// The cells row-major, and the width: for callers that index many cells at fixed offsets.
    pub(crate) fn cells(&self) -> &[Sensed] {
        &self.cells
    }

    /// Adds the readings `sonars` (`d1..d8` of a robot at `pose`: reading `k` looks along
    /// `heading + k·45°`) of a sensor of range `max_range`, and the robot's own cell as free.
    /// Returns whether an obstacle fact was learned (a blocked cell or a forbidden step).
    ///
    /// ```
    /// use lfdnav_core::baseline::{Sensed, SensedMap};
    /// use lfdnav_core::{Cell, Heading, Pose};
    /// let mut m = SensedMap::new(10, 1);
    /// // Facing East at (2, 0): 3 free cells ahead, then an obstacle at (6, 0); West: the border.
    /// let mut d = [0.5f32 * 2f32.sqrt(); 8];
    /// d[0] = 3.5;
    /// d[4] = 2.5;
    /// d[2] = 0.5;
    /// d[6] = 0.5;
    /// assert!(m.update(Pose::new(Cell::new(2, 0), Heading::new(0).unwrap()), &d, 10.0));
    /// assert_eq!(m.get(Cell::new(5, 0)), Sensed::Free);
    /// assert_eq!(m.get(Cell::new(6, 0)), Sensed::Blocked);
    /// assert_eq!(m.get(Cell::new(0, 0)), Sensed::Free);
    /// assert_eq!(m.get(Cell::new(7, 0)), Sensed::Unknown);
    /// ```
    pub fn update(&mut self, pose: Pose, sonars: &[f32], max_range: f32) -> bool {
        let before = self.facts;
        self.mark_free(pose.cell);
        for (k, &reading) in sonars.iter().take(Heading::COUNT).enumerate() {
            let direction = pose.heading.turned(k as i32);
            let (dx, dy) = direction.offset();
            let extent = ray_extent(reading, direction, max_range);
            let diagonal = direction.is_diagonal();
            let mut from = pose.cell;
            for next in ray_cells(pose.cell, direction).take(extent.steps as usize) {
                // The step's footprint (`step_footprint`): the target, and for a diagonal the
                // two side cells.
                self.mark_free(next);
                if diagonal {
                    self.mark_free(from.offset(dx, 0));
                    self.mark_free(from.offset(0, dy));
                }
                from = next;
            }
            if extent.blocked {
                self.mark_illegal(from, direction);
            }
        }
        if self.dirty {
            self.resolve();
            self.dirty = false;
        }
        self.facts > before
    }

    fn mark_free(&mut self, cell: Cell) {
        if let Some(i) = self.index(cell)
            && self.cells[i] == Sensed::Unknown
        {
            self.cells[i] = Sensed::Free;
            self.dirty = true;
        }
    }

    fn mark_blocked(&mut self, cell: Cell) {
        if let Some(i) = self.index(cell)
            && self.cells[i] != Sensed::Blocked
        {
            self.cells[i] = Sensed::Blocked;
            self.graph.block(cell);
            self.facts += 1;
            self.dirty = true;
        }
    }

    /// Records that the step from `from` along `direction` is illegal.
    fn mark_illegal(&mut self, from: Cell, direction: Heading) {
        let (dx, dy) = direction.offset();
        if !direction.is_diagonal() {
            self.mark_blocked(from.offset(dx, dy));
            return;
        }
        if step_footprint(from, dx, dy).any(|c| self.is_blocked(c)) {
            return; // already explained by a known obstacle (or the border)
        }
        let (Some(i), Some(j)) = (self.index(from), self.index(from.offset(dx, dy))) else { return };
        if self.forbidden[i] & (1 << direction.index()) == 0 {
            self.forbidden[i] |= 1 << direction.index();
            self.forbidden[j] |= 1 << direction.turned(4).index();
            self.pending.push((from, direction));
            self.graph.forbid(from, direction);
            self.facts += 1;
            self.dirty = true;
        }
    }

    /// Marks the blocked cell of every pending forbidden diagonal step whose other two cells are
    /// known free, until nothing changes; drops the steps a known obstacle explains. Run only
    /// when something changed since the last run ([`SensedMap::update`]): otherwise its fixed
    /// point still holds.
    fn resolve(&mut self) {
        loop {
            let mut changed = false;
            let mut k = 0;
            while k < self.pending.len() {
                let (from, direction) = self.pending[k];
                let (dx, dy) = direction.offset();
                // A pending step is diagonal: its footprint is the target and the two side cells.
                let cells = [from.offset(dx, dy), from.offset(dx, 0), from.offset(0, dy)];
                if cells.iter().any(|&c| self.is_blocked(c)) {
                    self.pending.swap_remove(k);
                    continue;
                }
                let mut unknown = cells.iter().filter(|&&c| self.get(c) != Sensed::Free);
                if let (Some(&only), None) = (unknown.next(), unknown.next()) {
                    self.mark_blocked(only);
                    self.pending.swap_remove(k);
                    changed = true;
                    continue;
                }
                k += 1;
            }
            if !changed {
                return;
            }
        }
    }

    /// The map with unknown cells taken as free (the freespace assumption), blocked cells blocked.
    pub fn optimistic_grid(&self) -> OccupancyGrid {
        let cells = self.cells.iter().map(|&s| s == Sensed::Blocked).collect();
        OccupancyGrid::from_cells(self.width, self.height, cells)
            .unwrap_or_else(|_| OccupancyGrid::new(self.width, self.height))
    }

    /// The legal moves of [`SensedMap::optimistic_grid`] (the robot's step rule) without the
    /// steps seen illegal: the graph a planner on the sensed map searches. Kept up to date as
    /// facts arrive ([`StepGraph::block`], [`StepGraph::forbid`]), not rebuilt.
    ///
    /// ```
    /// use lfdnav_core::baseline::SensedMap;
    /// use lfdnav_core::planning::AStar;
    /// use lfdnav_core::Cell;
    /// let m = SensedMap::new(6, 6);
    /// let path = AStar::new().search(m.step_graph(), Cell::new(0, 0), Cell::new(5, 5)).unwrap();
    /// assert_eq!(path.steps(), 5); // all unknown: planned as free
    /// ```
    pub fn step_graph(&self) -> &StepGraph {
        &self.graph
    }
}
