//! The paper's 11-number state: `d1..d8`, GR, DG, DR ([`Observation`], [`FEATURE_NAMES`]).
//!
//! * `d1..d8`: the sonar ring ([`crate::sonar`]), sonar `i` looking along `heading + (i−1)·45°`.
//! * **GR** (goal region, 0..7): `round(((bearing − heading angle) mod 360°) / 45°) mod 8`, 0 =
//!   straight ahead, counting left. Angles are counter-clockwise as seen on screen, so the bearing
//!   uses `−dy` ([`crate::robot::bearing`]).
//! * **DG** (which sonar detects the goal, 0..8): `i` when the goal lies in sonar `i`'s 45° sector
//!   (that is `i = GR + 1`), its centre is within `R` of the robot's centre, and the straight
//!   segment between the two centres is free of obstacles ([`line_of_sight`]); 0 otherwise.
//! * **DR**: the Euclidean distance between the two cell centres, in cells.
//!
//! At the goal cell itself (never observed by an episode, which ends on entering it) GR = DG =
//! DR = 0.
//!
//! DG as the paper defines it needs the true map, which a robot does not have. [`GoalSight`]
//! chooses the definition: [`GoalSight::Line`] (the paper's, the default of every episode) or
//! [`GoalSight::Sonar`] (from the readings alone, [`sonar_dg`]); [`sensed_observation`] is the
//! whole state from the readings, the pose and the goal.
//!
//! [`GoalView`] precomputes, for one goal, each cell's absolute bearing sector, distance and
//! visibility, so with the sonar [`crate::RangeTable`] an observation is pure lookups.

use crate::grid::{Cell, OccupancyGrid};
use crate::robot::{bearing, sector_of, Pose};

/// Names of the 11 features, in [`Observation`] order (also the CSV column names).
pub const FEATURE_NAMES: [&str; 11] = ["d1", "d2", "d3", "d4", "d5", "d6", "d7", "d8", "gr", "dg", "dr"];

/// Index of GR in an [`Observation`].
pub const GR: usize = 8;
/// Index of DG in an [`Observation`].
pub const DG: usize = 9;
/// Index of DR in an [`Observation`].
pub const DR: usize = 10;

/// The 11-number state `[d1..d8, gr, dg, dr]` in [`FEATURE_NAMES`] order.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Observation(pub [f32; 11]);

impl Observation {
    /// The 11 features.
    #[inline]
    pub fn features(&self) -> &[f32; 11] {
        &self.0
    }

    /// The sonar readings `d1..d8`.
    #[inline]
    pub fn sonars(&self) -> &[f32] {
        &self.0[..8]
    }

    /// GR, the goal region 0..7.
    #[inline]
    pub fn gr(&self) -> u8 {
        self.0[GR] as u8
    }

    /// DG, the sonar 1..8 that sees the goal, 0 when none does.
    #[inline]
    pub fn dg(&self) -> u8 {
        self.0[DG] as u8
    }

    /// DR, the Euclidean distance to the goal in cells.
    #[inline]
    pub fn dr(&self) -> f32 {
        self.0[DR]
    }
}

/// How DG ("which sonar detects the goal") is defined.
///
/// * [`GoalSight::Line`] (`line`, the default): the paper's — the goal within `R` and the straight
///   segment to it free of obstacles on the true map ([`line_of_sight`]).
/// * [`GoalSight::Sonar`] (`sonar`): what a robot can tell from its readings alone — the goal
///   within `R` and the sonar whose sector holds it (`GR + 1`) reading at least the distance to
///   the goal, i.e. that sonar echoes nothing nearer than the goal ([`sonar_dg`]).
///
/// Both give `GR + 1` or 0. On an open segment along a sonar's own axis they agree; they part
/// where an obstacle lies beside the segment but not on the sonar's axis, or on the axis but not
/// on the segment (`docs/navigator.md` measures what that changes).
///
/// ```
/// use lfdnav_core::observe::GoalSight;
/// assert_eq!(GoalSight::default(), GoalSight::Line);
/// assert_eq!("sonar".parse::<GoalSight>().unwrap(), GoalSight::Sonar);
/// assert_eq!(GoalSight::Sonar.to_string(), "sonar");
/// assert!("eyes".parse::<GoalSight>().unwrap_err().to_string().contains("line, sonar"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GoalSight {
    /// The paper's: line of sight on the true map.
    #[default]
    Line,
    /// From the readings: the sonar towards the goal reads at least its distance.
    Sonar,
}

impl GoalSight {
    /// Both definitions, the default first.
    pub const ALL: [GoalSight; 2] = [GoalSight::Line, GoalSight::Sonar];

    /// The name: `line` or `sonar`.
    pub fn name(self) -> &'static str {
        match self {
            GoalSight::Line => "line",
            GoalSight::Sonar => "sonar",
        }
    }

    /// Whether this is the paper's definition, the default (so a setting left at it is not
    /// written, and every committed result stays as it was).
    pub fn is_line(&self) -> bool {
        *self == GoalSight::Line
    }
}

impl std::fmt::Display for GoalSight {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for GoalSight {
    type Err = crate::error::Error;

    fn from_str(s: &str) -> crate::error::Result<Self> {
        GoalSight::ALL.into_iter().find(|g| g.name() == s.trim()).ok_or_else(|| {
            crate::error::Error::Invalid(format!("goal sight {s:?}: expected one of line, sonar"))
        })
    }
}

/// DG by [`GoalSight::Sonar`]: `gr + 1` when the goal is within `max_range` (`dr ≤ R`) and the
/// reading of sonar `gr + 1` (`sonars[gr]`) is at least `dr`; 0 otherwise. `gr` is the goal
/// region, `dr` the distance to the goal, both in cells, as in an [`Observation`].
///
/// ```
/// use lfdnav_core::observe::sonar_dg;
/// let mut d = [10.0f32; 8];
/// assert_eq!(sonar_dg(2, 5.0, &d, 10.0), 3); // sonar 3 reads free space out to R
/// d[2] = 4.5;
/// assert_eq!(sonar_dg(2, 5.0, &d, 10.0), 0); // an echo nearer than the goal
/// assert_eq!(sonar_dg(0, 11.0, &[10.0; 8], 10.0), 0); // beyond R
/// ```
#[inline]
pub fn sonar_dg(gr: u8, dr: f32, sonars: &[f32], max_range: f32) -> u8 {
    match sonars.get(gr as usize) {
        Some(&reading) if dr <= max_range && reading >= dr => gr + 1,
        _ => 0,
    }
}

/// The absolute 45° sector (0 = East, counting left) of the bearing from `from` to `goal`: GR of
/// a robot facing East, and what GR is measured from ([`goal_region`]).
#[inline]
pub fn goal_sector(from: Cell, goal: Cell) -> u8 {
    sector_of(bearing(from, goal)) as u8 & 7
}

/// GR of a robot at `pose` heading for `goal`: [`goal_sector`] relative to the heading.
///
/// ```
/// use lfdnav_core::observe::goal_region;
/// use lfdnav_core::{Cell, Heading, Pose};
/// let north = Pose::new(Cell::new(5, 5), Heading::new(2).unwrap());
/// assert_eq!(goal_region(north, Cell::new(5, 0)), 0); // straight ahead
/// assert_eq!(goal_region(north, Cell::new(9, 5)), 6); // East: 90° right
/// ```
#[inline]
pub fn goal_region(pose: Pose, goal: Cell) -> u8 {
    goal_sector(pose.cell, goal).wrapping_sub(pose.heading.index()) & 7
}

/// The whole 11-number state from what a robot has: its eight readings `sonars` (in cells,
/// capped at `max_range`), its pose and the goal — GR and DR as always, DG by
/// [`GoalSight::Sonar`]. At the goal cell GR = DG = DR = 0, as [`GoalView`] gives.
///
/// ```
/// use lfdnav_core::observe::{sensed_observation, GoalSight};
/// use lfdnav_core::episode::{Driver, Episode, EpisodeConfig};
/// use lfdnav_core::{Cell, OccupancyGrid, Route, SonarConfig, World};
/// let mut g = OccupancyGrid::new(20, 20);
/// g.fill_rect(8, 3, 8, 12, true);
/// let world = World::new(g, SonarConfig::default()).unwrap();
/// let config = EpisodeConfig { goal_sight: GoalSight::Sonar, ..EpisodeConfig::default() };
/// let ep = Episode::new(&world, &Route::new(Cell::new(3, 6), Cell::new(12, 9)), &config, 0, Driver::deterministic()).unwrap();
/// let d: [f32; 8] = ep.observation().sonars().try_into().unwrap();
/// assert_eq!(sensed_observation(ep.pose(), Cell::new(12, 9), &d, 10.0), *ep.observation());
/// ```
pub fn sensed_observation(pose: Pose, goal: Cell, sonars: &[f32; 8], max_range: f32) -> Observation {
    let mut o = [0.0f32; 11];
    o[..8].copy_from_slice(sonars);
    if pose.cell != goal {
        let (gr, dr) = (goal_region(pose, goal), goal_distance(pose.cell, goal));
        o[GR] = gr as f32;
        o[DG] = sonar_dg(gr, dr, sonars, max_range) as f32;
        o[DR] = dr;
    }
    Observation(o)
}

/// Whether the straight segment between the centres of `a` and `b` is free of obstacles.
///
/// The segment is blocked when it touches any blocked cell, boundary included (closed unit
/// squares). So a segment that passes exactly through a corner point next to a blocked cell is
/// blocked — consistent with the no-corner-cutting rule and with the sonar corner rule. Exact:
/// computed in integer arithmetic. `false` when either cell is blocked or outside the map.
///
/// ```
/// use lfdnav_core::{observe::line_of_sight, Cell, OccupancyGrid};
/// let mut g = OccupancyGrid::new(5, 5);
/// g.set_blocked(Cell::new(2, 1), true).unwrap();
/// assert!(line_of_sight(&g, Cell::new(0, 0), Cell::new(4, 0)));
/// assert!(!line_of_sight(&g, Cell::new(0, 1), Cell::new(4, 1)));
/// assert!(!line_of_sight(&g, Cell::new(1, 0), Cell::new(3, 2)), "through the centre of (2, 1)");
/// // A diagonal that only grazes the corner of a blocked cell is blocked too.
/// let mut g = OccupancyGrid::new(5, 5);
/// g.set_blocked(Cell::new(2, 0), true).unwrap();
/// assert!(!line_of_sight(&g, Cell::new(1, 0), Cell::new(3, 2)), "touches the corner of (2, 0)");
/// assert!(line_of_sight(&g, Cell::new(0, 1), Cell::new(4, 1)));
/// ```
pub fn line_of_sight(grid: &OccupancyGrid, a: Cell, b: Cell) -> bool {
    if grid.is_blocked(a) || grid.is_blocked(b) {
        return false;
    }
    let (x0, x1) = (a.x.min(b.x), a.x.max(b.x));
    let (y0, y1) = (a.y.min(b.y), a.y.max(b.y));
    for y in y0..=y1 {
        for x in x0..=x1 {
            let c = Cell::new(x, y);
            if grid.is_blocked(c) && segment_touches_cell(a, b, c) {
                return false;
            }
        }
    }
    true
}

/// Whether the segment between the centres of `a` and `b` touches the closed unit square of `c`.
/// In doubled coordinates the centres are odd integers and the square is `[2x, 2x+2]`.
fn segment_touches_cell(a: Cell, b: Cell, c: Cell) -> bool {
    // Parametric p(t) = A + t·D, t ∈ [0, 1]; t kept as exact fractions num/den with den > 0.
    let (ax, ay) = (2 * a.x as i64 + 1, 2 * a.y as i64 + 1);
    let (dx, dy) = (2 * (b.x - a.x) as i64, 2 * (b.y - a.y) as i64);
    let (mut lo_n, mut lo_d) = (0i64, 1i64);
    let (mut hi_n, mut hi_d) = (1i64, 1i64);
    for (p, d, lo, hi) in
        [(ax, dx, 2 * c.x as i64, 2 * c.x as i64 + 2), (ay, dy, 2 * c.y as i64, 2 * c.y as i64 + 2)]
    {
        if d == 0 {
            if p < lo || p > hi {
                return false;
            }
            continue;
        }
        // t at the two slab planes, ordered.
        let (mut n1, mut n2, mut den) = (lo - p, hi - p, d);
        if den < 0 {
            n1 = -n1;
            n2 = -n2;
            den = -den;
        }
        let (e_n, x_n) = if n1 <= n2 { (n1, n2) } else { (n2, n1) };
        // lo = max(lo, e/den), hi = min(hi, x/den)
        if e_n * lo_d > lo_n * den {
            lo_n = e_n;
            lo_d = den;
        }
        if x_n * hi_d < hi_n * den {
            hi_n = x_n;
            hi_d = den;
        }
    }
    lo_n * hi_d <= hi_n * lo_d
}

/// Bit of a [`GoalView`] cell byte set when the goal is visible (within range, line of sight).
const VISIBLE: u8 = 1 << 3;

/// The Euclidean distance between the centres of `c` and `goal`, in `f32` (DR).
///
/// ```
/// use lfdnav_core::{observe::goal_distance, Cell};
/// assert_eq!(goal_distance(Cell::new(1, 1), Cell::new(4, 5)), 5.0);
/// ```
#[inline]
pub fn goal_distance(c: Cell, goal: Cell) -> f32 {
    let (dx, dy) = ((goal.x - c.x) as f32, (goal.y - c.y) as f32);
    (dx * dx + dy * dy).sqrt()
}

/// GR/DG/DR of one goal for every cell of one map, precomputed for a given sonar range `R`.
///
/// One byte a cell (a world keeps a view per goal its episodes use): the absolute bearing sector
/// of the goal (bits 0–2) and whether it is visible (bit 3). DR is recomputed from the two cells
/// by the same `f32` arithmetic, so it is the same number as a stored one.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalView {
    goal: Cell,
    width: usize,
    height: usize,
    max_range: f32,
    cells: Vec<u8>,
}

impl GoalView {
    /// Precomputes the view of `goal` on `grid` for sonar range `max_range`.
    ///
    /// ```
    /// use lfdnav_core::{observe::GoalView, Cell, Heading, OccupancyGrid, Pose};
    /// let g = OccupancyGrid::new(20, 20);
    /// let view = GoalView::new(&g, Cell::new(10, 5), 10.0);
    /// // Goal 5 cells straight up; robot faces East: goal region 2 (90° left), seen by sonar 3.
    /// let (gr, dg, dr) = view.features(Pose::new(Cell::new(10, 10), Heading::new(0).unwrap()));
    /// assert_eq!((gr, dg, dr), (2, 3, 5.0));
    /// // 15 cells away: beyond R = 10, so no sonar sees it.
    /// let (_, dg, _) = view.features(Pose::new(Cell::new(10, 19), Heading::new(0).unwrap()));
    /// assert_eq!(dg, 0);
    /// ```
    pub fn new(grid: &OccupancyGrid, goal: Cell, max_range: f32) -> Self {
        let cells = grid
            .iter_cells()
            .map(|c| {
                if c == goal {
                    return 0;
                }
                let sector = goal_sector(c, goal);
                let visible = goal_distance(c, goal) <= max_range && line_of_sight(grid, c, goal);
                if visible {
                    sector | VISIBLE
                } else {
                    sector
                }
            })
            .collect();
        GoalView { goal, width: grid.width(), height: grid.height(), max_range, cells }
    }

    /// The goal.
    pub fn goal(&self) -> Cell {
        self.goal
    }

    /// The sonar range the view was built for.
    pub fn max_range(&self) -> f32 {
        self.max_range
    }

    /// `(GR, DG, DR)` of a robot at `pose` (zeros outside the map and at the goal).
    #[inline]
    pub fn features(&self, pose: Pose) -> (u8, u8, f32) {
        let c = pose.cell;
        if c.x < 0 || c.y < 0 || c.x as usize >= self.width || c.y as usize >= self.height || c == self.goal {
            return (0, 0, 0.0);
        }
        let gc = self.cells[c.y as usize * self.width + c.x as usize];
        let gr = (gc.wrapping_sub(pose.heading.index())) & 7;
        let dg = if gc & VISIBLE != 0 { gr + 1 } else { 0 };
        (gr, dg, goal_distance(c, self.goal))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Heading;

    /// GR by the paper's formula in degrees, for comparison with the sector lookup.
    fn gr_formula(from: Cell, to: Cell, h: Heading) -> u8 {
        let b = (-((to.y - from.y) as f64)).atan2((to.x - from.x) as f64).to_degrees();
        let rel = (b - 45.0 * h.index() as f64).rem_euclid(360.0);
        ((rel / 45.0).round() as i64).rem_euclid(8) as u8
    }

    #[test]
    fn gr_matches_the_paper_formula() {
        let g = OccupancyGrid::new(15, 15);
        let goal = Cell::new(6, 9);
        let view = GoalView::new(&g, goal, 10.0);
        for c in g.iter_cells().filter(|&c| c != goal) {
            for h in Heading::ALL {
                let (gr, dg, _) = view.features(Pose::new(c, h));
                assert_eq!(gr, gr_formula(c, goal, h), "{c:?} {h:?}");
                if dg != 0 {
                    assert_eq!(dg, gr + 1);
                }
            }
        }
    }

    #[test]
    fn gr_counts_left() {
        let g = OccupancyGrid::new(10, 10);
        let view = GoalView::new(&g, Cell::new(5, 5), 10.0);
        let east = Heading::new(0).unwrap();
        // Goal to the North-West of (7,7)... bearing 135° -> GR 3 facing East; facing North -> 1.
        assert_eq!(view.features(Pose::new(Cell::new(7, 7), east)).0, 3);
        assert_eq!(view.features(Pose::new(Cell::new(7, 7), Heading::new(2).unwrap())).0, 1);
        // Goal behind-right: robot at (3,3) facing North, goal SE -> bearing -45° -> GR = 5.
        assert_eq!(view.features(Pose::new(Cell::new(3, 3), Heading::new(2).unwrap())).0, 5);
    }

    #[test]
    fn line_of_sight_is_symmetric_and_respects_corners() {
        let mut g = OccupancyGrid::new(6, 6);
        g.set_blocked(Cell::new(2, 2), true).unwrap();
        g.set_blocked(Cell::new(4, 1), true).unwrap();
        for a in g.iter_cells() {
            for b in g.iter_cells() {
                assert_eq!(line_of_sight(&g, a, b), line_of_sight(&g, b, a), "{a:?} {b:?}");
            }
        }
        // Centres (1.5, 3.5) -> (3.5, 1.5) pass through the centre of the blocked (2, 2).
        assert!(!line_of_sight(&g, Cell::new(1, 3), Cell::new(3, 1)));
        assert!(line_of_sight(&g, Cell::new(0, 5), Cell::new(5, 5)));
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(5, 5)), "through (2,2)");
        // A single free diagonal gap between two orthogonal blocks is blocked.
        let mut g = OccupancyGrid::new(3, 3);
        g.set_blocked(Cell::new(1, 0), true).unwrap();
        g.set_blocked(Cell::new(0, 1), true).unwrap();
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(2, 2)));
    }

    #[test]
    fn dg_needs_range_and_sight() {
        let mut g = OccupancyGrid::new(20, 3);
        let goal = Cell::new(15, 1);
        let east = Heading::new(0).unwrap();
        let view = GoalView::new(&g, goal, 10.0);
        assert_eq!(view.features(Pose::new(Cell::new(5, 1), east)), (0, 1, 10.0));
        assert_eq!(view.features(Pose::new(Cell::new(4, 1), east)).1, 0, "11 > R");
        assert_eq!(view.features(Pose::new(Cell::new(5, 1), Heading::new(4).unwrap())), (4, 5, 10.0));
        g.set_blocked(Cell::new(10, 1), true).unwrap();
        let view = GoalView::new(&g, goal, 10.0);
        assert_eq!(view.features(Pose::new(Cell::new(5, 1), east)).1, 0, "wall between");
        assert_eq!(view.features(Pose::new(goal, east)), (0, 0, 0.0));
    }
}
