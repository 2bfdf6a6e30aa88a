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
                let (x, y) = (i % w, i / w);
                let left = x > 0 && !cells[i - 1];
                let right = x + 1 < w && !cells[i + 1];
                let up = y > 0 && !cells[i - w];
                let down = y + 1 < h && !cells[i + w];
                let mut visit = |j: usize| {
                    if labels[j] == NONE && !cells[j] {
                        labels[j] = label;
                        queue.push(j);
                    }
                };
                if left {
                    visit(i - 1);
                }
                if right {
                    visit(i + 1);
                }
                if up {
                    visit(i - w);
                    if left {
                        visit(i - w - 1);
                    }
                    if right {
                        visit(i - w + 1);
                    }
                }
                if down {
                    visit(i + w);
                    if left {
                        visit(i + w - 1);
                    }
                    if right {
                        visit(i + w + 1);
                    }
                }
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
    }
}
