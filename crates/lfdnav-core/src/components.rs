//! [`Components`]: the connected regions of a grid's free space under the robot's step rule
//! (8-connected, a diagonal step needs both orthogonal neighbours free). The rule is symmetric,
//! so "reachable from" is an equivalence and one labelling answers every reachability question on
//! a map: validate many routes, or draw random reachable ones, with a single pass.

use crate::grid::{Cell, OccupancyGrid};

/// A region label per cell; blocked cells have none.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Components {
    width: usize,
    height: usize,
    labels: Vec<u32>,
    sizes: Vec<usize>,
}

const NONE: u32 = u32::MAX;

impl Components {
    /// Labels the free regions of `grid` (breadth-first, labels in row-major order of each
    /// region's first cell).
    ///
    /// ```
    /// use lfdnav_core::{Cell, OccupancyGrid};
    /// use lfdnav_core::components::Components;
    /// // . #
    /// // # .   touching only at a corner: two regions (no corner cutting)
    /// let g = OccupancyGrid::from_cells(2, 2, vec![false, true, true, false]).unwrap();
    /// let c = Components::of(&g);
    /// assert_eq!(c.count(), 2);
    /// assert!(!c.connected(Cell::new(0, 0), Cell::new(1, 1)));
    /// assert_eq!(c.label(Cell::new(1, 0)), None);
    /// ```
    pub fn of(grid: &OccupancyGrid) -> Self {
        let (w, h) = (grid.width(), grid.height());
        let cells = grid.cells();
        let n = cells.len();
        let mut labels = vec![NONE; n];
        let mut sizes = Vec::new();
        let mut queue: Vec<usize> = Vec::with_capacity(n);
        for s in 0..n {
            if cells[s] || labels[s] != NONE {
                continue;
            }
            let label = sizes.len() as u32;
            labels[s] = label;
            queue.clear();
            queue.push(s);
            let mut head = 0;
            while head < queue.len() {
                let i = queue[head];
                head += 1;
                step_neighbours(cells, w, h, i, |j| {
                    if labels[j] == NONE {
                        labels[j] = label;
                        queue.push(j);
                    }
                });
            }
            sizes.push(queue.len());
        }
        Components { width: w, height: h, labels, sizes }
    }

    /// The number of free regions.
    pub fn count(&self) -> usize {
        self.sizes.len()
    }

    /// The cell count of each region, by label.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// The region of `cell`; `None` for a blocked cell or one outside the map.
    pub fn label(&self, cell: Cell) -> Option<u32> {
        if cell.x < 0 || cell.y < 0 || cell.x as usize >= self.width || cell.y as usize >= self.height {
            return None;
        }
        let l = self.labels[cell.y as usize * self.width + cell.x as usize];
        (l != NONE).then_some(l)
    }

    /// Whether `b` can be reached from `a` by legal steps (both free and in one region).
    pub fn connected(&self, a: Cell, b: Cell) -> bool {
        matches!((self.label(a), self.label(b)), (Some(x), Some(y)) if x == y)
    }
}

/// Calls `visit` with every free cell one legal step from the free cell `i` of a `w`×`h` grid
/// of `cells` (`true` = blocked): the 4 orthogonal neighbours, and a diagonal one only when both
/// orthogonal cells beside it are free.
#[inline]
fn step_neighbours(cells: &[bool], w: usize, h: usize, i: usize, mut visit: impl FnMut(usize)) {
    let (x, y) = (i % w, i / w);
    let left = x > 0 && !cells[i - 1];
    let right = x + 1 < w && !cells[i + 1];
    let up = y > 0 && !cells[i - w];
    let down = y + 1 < h && !cells[i + w];
    let mut free = |j: usize| {
        if !cells[j] {
            visit(j);
        }
    };
    if left {
        free(i - 1);
    }
    if right {
        free(i + 1);
    }
    if up {
        free(i - w);
        if left {
            free(i - w - 1);
        }
        if right {
            free(i - w + 1);
        }
    }
    if down {
        free(i + w);
        if left {
            free(i + w - 1);
        }
        if right {
            free(i + w + 1);
        }
    }
}

/// Answers "is the free space still one region?" after cells are blocked in a grid whose free
/// space was one region before, without labelling the whole grid: it is exactly when the free
/// cells around the newly blocked ones (their 8 neighbours) still reach each other. (Any path
/// the new cells broke passed through, or cut a corner of, a new cell, so it left and rejoined
/// the free space at such neighbours.) The search stops as soon as it has met them all, so
/// an accepted obstacle costs about its own surroundings, not the map. Buffers are reused
/// between calls.
///
/// ```
/// use lfdnav_core::components::{Components, SplitCheck};
/// use lfdnav_core::OccupancyGrid;
/// let mut g = OccupancyGrid::new(6, 6);
/// let mut check = SplitCheck::default();
/// g.fill_rect(2, 1, 2, 5, true); // a wall from the bottom edge up: still one region
/// let wall: Vec<usize> = (1..6).map(|y| y * 6 + 2).collect();
/// assert!(check.still_connected(&g, &wall));
/// g.fill_rect(2, 0, 2, 0, true); // closing the gap at the top splits it
/// assert!(!check.still_connected(&g, &[2]));
/// assert_eq!(Components::of(&g).count(), 2);
/// ```
#[derive(Debug, Default)]
pub struct SplitCheck {
    seen: Vec<u32>,
    wanted: Vec<u32>,
    stamp: u32,
    around: Vec<usize>,
    queue: Vec<usize>,
}

impl SplitCheck {
    /// Whether the free space of `grid` is one region, given that it was before the cells at
    /// the row-major indices `blocked` were blocked (and nothing else changed).
    pub fn still_connected(&mut self, grid: &OccupancyGrid, blocked: &[usize]) -> bool {
        let (w, h, cells) = (grid.width(), grid.height(), grid.cells());
        if self.seen.len() != cells.len() {
            self.seen = vec![0; cells.len()];
            self.wanted = vec![0; cells.len()];
            self.stamp = 0;
        }
        self.stamp = match self.stamp.checked_add(1) {
            Some(s) => s,
            None => {
                self.seen.fill(0);
                self.wanted.fill(0);
                1
            }
        };
        let stamp = self.stamp;
        self.around.clear();
        for &b in blocked {
            let (x, y) = ((b % w) as i64, (b / w) as i64);
            for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                    continue;
                }
                let j = ny as usize * w + nx as usize;
                if !cells[j] && self.wanted[j] != stamp {
                    self.wanted[j] = stamp;
                    self.around.push(j);
                }
            }
        }
        let Some(&start) = self.around.first() else { return true };
        let mut missing = self.around.len() - 1;
        self.queue.clear();
        self.queue.push(start);
        self.seen[start] = stamp;
        let mut head = 0;
        while head < self.queue.len() && missing > 0 {
            let i = self.queue[head];
            head += 1;
            let (seen, wanted, queue) = (&mut self.seen, &self.wanted, &mut self.queue);
            step_neighbours(cells, w, h, i, |j| {
                if seen[j] != stamp {
                    seen[j] = stamp;
                    if wanted[j] == stamp {
                        missing -= 1;
                    }
                    queue.push(j);
                }
            });
        }
        missing == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn agrees_with_grid_reachability((w, h, cells) in (1usize..9, 1usize..9)
            .prop_flat_map(|(w, h)| (Just(w), Just(h), proptest::collection::vec(any::<bool>(), w * h))))
        {
            let g = OccupancyGrid::from_cells(w, h, cells).unwrap();
            let c = Components::of(&g);
            for a in g.iter_cells() {
                let reach = g.reachable_from(a);
                for b in g.iter_cells() {
                    prop_assert_eq!(c.connected(a, b), reach[g.index(b).unwrap()], "{} -> {}", a, b);
                }
            }
            prop_assert_eq!(c.sizes().iter().sum::<usize>(), g.cells().len() - g.blocked_count());
        }

        /// Blocks random cell groups one at a time on a grid kept in one region, as the map
        /// generator does: the split check accepts exactly the groups after which a full
        /// labelling still finds one region.
        #[test]
        fn the_split_check_agrees_with_a_full_labelling(
            (w, h, groups) in (2usize..12, 2usize..12).prop_flat_map(|(w, h)| {
                let group = proptest::collection::vec(0..w * h, 1..6);
                (Just(w), Just(h), proptest::collection::vec(group, 1..40))
            })
        ) {
            let mut g = OccupancyGrid::new(w, h);
            let mut check = SplitCheck::default();
            for group in groups {
                let mut new: Vec<usize> = group.into_iter().filter(|&i| !g.cells()[i]).collect();
                new.sort_unstable();
                new.dedup();
                for &i in &new {
                    g.set_blocked(g.cell_at(i), true).unwrap();
                }
                let whole = Components::of(&g).count() <= 1;
                prop_assert_eq!(check.still_connected(&g, &new), whole);
                if !whole {
                    for &i in &new {
                        g.set_blocked(g.cell_at(i), false).unwrap();
                    }
                }
            }
        }
    }
}
