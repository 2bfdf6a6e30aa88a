//! A robot with a size: the exact Euclidean distance transform of a grid and the configuration
//! space it implies.
//!
//! The robot is a disc of radius `R` cells centred on the cell it stands on. Distances are
//! measured **from cell centre to cell centre**: the clearance of a cell is the Euclidean
//! distance from its centre to the centre of the nearest blocked cell, where the outside of the
//! map counts as a ring of blocked cells (so the border keeps the robot off the edge too). A cell
//! belongs to the configuration space, i.e. the robot's centre may stand on it, when its
//! clearance is **more than** `R`. This is Nav2's inscribed inflation (a costmap cell at a
//! distance `≤` the inscribed radius is lethal to the robot's centre), and it makes `R = 0`, or
//! any `R < 1`, the point robot exactly: a blocked cell has clearance 0, a free one at least 1.
//!
//! [`squared_clearance`] is the exact transform of Felzenszwalb and Huttenlocher (a lower
//! envelope of parabolas per column, then per row) in integer arithmetic, so it is exact, not an
//! approximation by chamfer masks; [`inflate`] thresholds it.
//!
//! ```
//! use lfdnav_core::{Cell, OccupancyGrid};
//! use lfdnav_core::clearance::{inflate, squared_clearance};
//! let mut g = OccupancyGrid::new(7, 7);
//! g.set_blocked(Cell::new(3, 3), true).unwrap();
//! let d2 = squared_clearance(&g);
//! assert_eq!(d2[3 * 7 + 3], 0); // the obstacle itself
//! assert_eq!(d2[3 * 7 + 5], 4); // two cells east of it
//! assert_eq!(d2[0], 1); // the corner cell touches the outside ring
//! let space = inflate(&g, 1.5);
//! assert!(space.is_blocked(Cell::new(4, 4)), "√2 ≤ 1.5 from the obstacle");
//! assert!(space.is_free(Cell::new(3, 5)), "2 > 1.5");
//! assert!(space.is_blocked(Cell::new(0, 3)), "1 from the outside ring at x = -1");
//! assert!(space.is_free(Cell::new(1, 3)), "2 from it, 2 from the obstacle");
//! assert_eq!(inflate(&g, 0.0), g, "R = 0 is the point robot");
//! ```

use crate::error::{Error, Result};
use crate::grid::OccupancyGrid;

/// A squared distance larger than any on a grid of this crate's size (used as "no obstacle").
const FAR: i64 = i64::MAX / 4;

/// The squared centre-to-centre distance from every cell to the nearest blocked cell, the
/// outside of the map included (row-major, 0 on blocked cells).
pub fn squared_clearance(grid: &OccupancyGrid) -> Vec<i64> {
    let (w, h) = (grid.width(), grid.height());
    // Pad by one ring of blocked cells: the outside of the map is an obstacle.
    let (pw, ph) = (w + 2, h + 2);
    let blocked = |x: usize, y: usize| {
        x == 0 || y == 0 || x == pw - 1 || y == ph - 1 || grid.cells()[(y - 1) * w + (x - 1)]
    };
    // Pass 1: along each column, the squared distance to the nearest blocked cell of that column.
    let mut cols = vec![FAR; pw * ph];
    let mut f = vec![0i64; pw.max(ph)];
    let mut out = vec![0i64; pw.max(ph)];
    let mut env = Envelope::with_capacity(pw.max(ph));
    for x in 0..pw {
        for (y, fy) in f.iter_mut().enumerate().take(ph) {
            *fy = if blocked(x, y) { 0 } else { FAR };
        }
        env.transform(&f[..ph], &mut out[..ph]);
        for y in 0..ph {
            cols[y * pw + x] = out[y];
        }
    }
    // Pass 2: along each row, the lower envelope of the column distances.
    let mut result = Vec::with_capacity(w * h);
    for y in 1..ph - 1 {
        env.transform(&cols[y * pw..(y + 1) * pw], &mut out[..pw]);
        result.extend_from_slice(&out[1..pw - 1]);
    }
    result
}

/// The configuration space of a robot of radius `radius` cells: a cell stays free when it is
/// free in `grid` and its centre is more than `radius` from the centre of every blocked cell and
/// of every cell outside the map (see the module docs). `radius < 1` returns `grid` unchanged.
pub fn inflate(grid: &OccupancyGrid, radius: f64) -> OccupancyGrid {
    if radius.is_nan() || radius < 1.0 {
        return grid.clone();
    }
    let r2 = radius * radius;
    let blocked = squared_clearance(grid).into_iter().map(|d2| (d2 as f64) <= r2).collect();
    OccupancyGrid::from_cells(grid.width(), grid.height(), blocked).expect("same size as the grid")
}

/// [`inflate`], refusing a radius that is negative or not finite and one that leaves no free
/// cell (`what` names the map in that error).
///
/// ```
/// use lfdnav_core::OccupancyGrid;
/// use lfdnav_core::clearance::configuration_space;
/// let g = OccupancyGrid::new(5, 5);
/// assert_eq!(configuration_space(&g, 2.9, "m.png").unwrap().blocked_count(), 24);
/// let err = configuration_space(&g, 3.0, "m.png").unwrap_err();
/// assert_eq!(err.to_string(), "m.png: a robot radius of 3 cells blocks every cell of this 5x5 map");
/// assert!(configuration_space(&g, -1.0, "m.png").is_err());
/// ```
pub fn configuration_space(grid: &OccupancyGrid, radius: f64, what: &str) -> Result<OccupancyGrid> {
    check_radius(radius)?;
    let space = inflate(grid, radius);
    if space.blocked_count() == space.cells().len() && grid.blocked_count() < grid.cells().len() {
        return Err(Error::Invalid(format!(
            "{what}: a robot radius of {radius} cells blocks every cell of this {}x{} map",
            grid.width(),
            grid.height()
        )));
    }
    Ok(space)
}

/// Errors unless `radius` (in cells) is finite and not negative.
pub fn check_radius(radius: f64) -> Result<()> {
    if !(radius.is_finite() && radius >= 0.0) {
        return Err(Error::Invalid(format!("the robot radius must be a finite number ≥ 0, got {radius}")));
    }
    Ok(())
}

/// Workspace of the 1-D squared distance transform (the lower envelope of the parabolas
/// `(q − p)² + f(p)` over the sites `p` with a finite `f(p)`).
struct Envelope {
    sites: Vec<usize>,
    bounds: Vec<f64>,
}

impl Envelope {
    fn with_capacity(n: usize) -> Self {
        Envelope { sites: Vec::with_capacity(n), bounds: Vec::with_capacity(n + 1) }
    }

    /// `out[q] = min_p (q − p)² + f[p]` (or [`FAR`] when every `f[p]` is [`FAR`]).
    fn transform(&mut self, f: &[i64], out: &mut [i64]) {
        self.sites.clear();
        self.bounds.clear();
        for (p, &fp) in f.iter().enumerate() {
            if fp >= FAR {
                continue;
            }
            // Drop the sites whose parabola lies above the new one from its left bound on.
            loop {
                let Some(&last) = self.sites.last() else {
                    self.sites.push(p);
                    self.bounds.push(f64::NEG_INFINITY);
                    break;
                };
                let s = intersection(f, last, p);
                if s <= *self.bounds.last().expect("one bound per site") {
                    self.sites.pop();
                    self.bounds.pop();
                } else {
                    self.sites.push(p);
                    self.bounds.push(s);
                    break;
                }
            }
        }
        if self.sites.is_empty() {
            out.fill(FAR);
            return;
        }
        let mut k = 0;
        for (q, o) in out.iter_mut().enumerate() {
            while k + 1 < self.sites.len() && self.bounds[k + 1] < q as f64 {
                k += 1;
            }
            let p = self.sites[k];
            let d = q as i64 - p as i64;
            *o = d * d + f[p];
        }
    }
}

/// Where the parabolas of sites `a < b` cross.
fn intersection(f: &[i64], a: usize, b: usize) -> f64 {
    let (a2, b2) = ((a * a) as f64, (b * b) as f64);
    ((f[b] as f64 + b2) - (f[a] as f64 + a2)) / (2.0 * (b as f64 - a as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;

    #[test]
    fn empty_map_clearance_is_distance_to_the_border() {
        let g = OccupancyGrid::new(6, 4);
        let d2 = squared_clearance(&g);
        for c in g.iter_cells() {
            let to_border = (c.x + 1).min(6 - c.x).min(c.y + 1).min(4 - c.y) as i64;
            assert_eq!(d2[g.index(c).unwrap()], to_border * to_border, "{c}");
        }
    }

    #[test]
    fn inflation_matches_nav2_inscribed_rule_at_the_threshold() {
        let mut g = OccupancyGrid::new(13, 13);
        g.set_blocked(Cell::new(6, 6), true).unwrap();
        // (6, 9) is 3 from the obstacle and 4 from the border.
        assert!(inflate(&g, 3.0).is_blocked(Cell::new(6, 9)), "distance equal to R is blocked");
        assert!(inflate(&g, 2.99).is_free(Cell::new(6, 9)));
    }
}
