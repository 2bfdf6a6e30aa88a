//! The robot's [`Heading`] (8 grid directions) and the paper's 8 [`Action`]s.
//!
//! Headings are indexed 0..7 starting East and turning left (counter-clockwise as seen on screen):
//! E, NE, N, NW, W, SW, S, SE. A left turn adds, a right turn subtracts, modulo 8.
//!
//! A [`Pose`] is a cell plus a heading; [`step`] applies an [`Action`] to a pose under the
//! collision rule of the paper (`docs/paper.md`), and [`default_start_heading`] is the start heading of a route.

use crate::grid::{Cell, OccupancyGrid, NEIGHBOUR_OFFSETS};

/// One of the 8 grid directions, index 0..7: E (1,0), NE (1,−1), N (0,−1), NW (−1,−1), W (−1,0),
/// SW (−1,1), S (0,1), SE (1,1), in screen coordinates (y grows downwards).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "u8", into = "u8")]
pub struct Heading(u8);

impl Heading {
    /// The number of headings (8).
    pub const COUNT: usize = 8;

    /// All 8 headings in index order.
    pub const ALL: [Heading; Heading::COUNT] =
        [Heading(0), Heading(1), Heading(2), Heading(3), Heading(4), Heading(5), Heading(6), Heading(7)];

    /// Short names in index order.
    pub const NAMES: [&'static str; Heading::COUNT] = ["E", "NE", "N", "NW", "W", "SW", "S", "SE"];

    /// The heading with index `index`, or `None` unless `index < 8`.
    ///
    /// ```
    /// use lfdnav_core::Heading;
    /// assert_eq!(Heading::new(2).unwrap().offset(), (0, -1)); // North is up on screen
    /// assert!(Heading::new(8).is_none());
    /// ```
    pub const fn new(index: u8) -> Option<Self> {
        if (index as usize) < Heading::COUNT {
            Some(Heading(index))
        } else {
            None
        }
    }

    /// The index 0..7.
    pub const fn index(self) -> u8 {
        self.0
    }

    /// The grid step `(dx, dy)` of this heading.
    pub const fn offset(self) -> (i32, i32) {
        NEIGHBOUR_OFFSETS[self.0 as usize]
    }

    /// The heading of a grid step `(dx, dy)` with each component in −1..=1, not both 0.
    pub fn from_offset(dx: i32, dy: i32) -> Option<Self> {
        NEIGHBOUR_OFFSETS.iter().position(|&o| o == (dx, dy)).map(|i| Heading(i as u8))
    }

    /// This heading turned by `steps` × 45° (positive = left, counter-clockwise on screen).
    ///
    /// ```
    /// use lfdnav_core::Heading;
    /// assert_eq!(Heading::new(0).unwrap().turned(-1), Heading::new(7).unwrap());
    /// ```
    pub const fn turned(self, steps: i32) -> Self {
        Heading((self.0 as i32 + steps).rem_euclid(Heading::COUNT as i32) as u8)
    }

    /// Whether this heading is diagonal (odd index).
    pub const fn is_diagonal(self) -> bool {
        self.0 % 2 == 1
    }

    /// The angle of this heading in radians, counter-clockwise from East as seen on screen.
    pub fn angle(self) -> f64 {
        self.0 as f64 * std::f64::consts::FRAC_PI_4
    }

    /// The short name (`"E"`, `"NE"`, ...).
    pub fn name(self) -> &'static str {
        Self::NAMES[self.0 as usize]
    }

    /// The heading nearest to `angle` (radians, counter-clockwise from East as seen on screen,
    /// any multiple of a turn): the 45° sector of [`Heading::angle`] it falls in, a sector's upper
    /// edge belonging to the next heading. `None` when `angle` is not finite.
    ///
    /// ```
    /// use lfdnav_core::Heading;
    /// use std::f64::consts::PI;
    /// assert_eq!(Heading::nearest(0.1), Heading::new(0));
    /// assert_eq!(Heading::nearest(PI / 2.0 - 0.3), Heading::new(2)); // North
    /// assert_eq!(Heading::nearest(-PI / 4.0), Heading::new(7)); // South-East
    /// assert_eq!(Heading::nearest(3.0 * PI), Heading::new(4)); // West
    /// assert_eq!(Heading::nearest(f64::NAN), None);
    /// ```
    pub fn nearest(angle: f64) -> Option<Self> {
        angle.is_finite().then(|| Heading(sector_of(angle) as u8))
    }
}

impl TryFrom<u8> for Heading {
    type Error = String;
    fn try_from(v: u8) -> Result<Self, String> {
        Heading::new(v).ok_or_else(|| format!("heading {v} is not in 0..7"))
    }
}

impl From<Heading> for u8 {
    fn from(h: Heading) -> u8 {
        h.0
    }
}

/// The paper's 8 actions, in its order (index 0..7). Each turns the robot by a heading offset and
/// then moves it one cell along the new heading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[repr(u8)]
pub enum Action {
    /// Move forward (offset 0).
    Forward = 0,
    /// Turn right 45° and move (offset −1).
    Right45 = 1,
    /// Turn right 90° and move (offset −2).
    Right90 = 2,
    /// Turn left 90° and move (offset +2).
    Left90 = 3,
    /// Turn left 45° and move (offset +1).
    Left45 = 4,
    /// Turn left 135° and move (offset +3).
    Left135 = 5,
    /// Turn right 135° and move (offset −3).
    Right135 = 6,
    /// Turn around and move (offset 4): "move back".
    Back = 7,
}

impl Action {
    /// The number of actions (8).
    ///
    /// ```
    /// use lfdnav_core::{Action, Heading};
    /// assert_eq!(Action::COUNT, Action::ALL.len());
    /// assert_eq!(Action::COUNT, Heading::COUNT); // one action per heading to turn to
    /// ```
    pub const COUNT: usize = 8;

    /// All actions in the paper's order.
    pub const ALL: [Action; Action::COUNT] = [
        Action::Forward,
        Action::Right45,
        Action::Right90,
        Action::Left90,
        Action::Left45,
        Action::Left135,
        Action::Right135,
        Action::Back,
    ];

    /// Names in the paper's order.
    pub const NAMES: [&'static str; Action::COUNT] =
        ["forward", "right45", "right90", "left90", "left45", "left135", "right135", "back"];

    /// The action with index `index` (0..7), or `None`.
    ///
    /// ```
    /// use lfdnav_core::Action;
    /// assert_eq!(Action::from_index(3), Some(Action::Left90));
    /// assert_eq!(Action::Left90.heading_offset(), 2);
    /// ```
    pub fn from_index(index: usize) -> Option<Self> {
        Self::ALL.get(index).copied()
    }

    /// The index 0..7 in the paper's order.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The heading offset in 45° steps (left positive): 0, −1, −2, +2, +1, +3, −3, 4.
    pub const fn heading_offset(self) -> i32 {
        match self {
            Action::Forward => 0,
            Action::Right45 => -1,
            Action::Right90 => -2,
            Action::Left90 => 2,
            Action::Left45 => 1,
            Action::Left135 => 3,
            Action::Right135 => -3,
            Action::Back => 4,
        }
    }

    /// The action that turns `from` into `to`; every pair of headings has exactly one.
    ///
    /// ```
    /// use lfdnav_core::{Action, Heading};
    /// let e = Heading::new(0).unwrap();
    /// assert_eq!(Action::turning(e, Heading::new(6).unwrap()), Action::Right90);
    /// ```
    pub fn turning(from: Heading, to: Heading) -> Self {
        match (to.index() as i32 - from.index() as i32).rem_euclid(Heading::COUNT as i32) {
            0 => Action::Forward,
            1 => Action::Left45,
            2 => Action::Left90,
            3 => Action::Left135,
            4 => Action::Back,
            5 => Action::Right135,
            6 => Action::Right90,
            _ => Action::Right45,
        }
    }

    /// The name (`"forward"`, `"right45"`, ...).
    pub fn name(self) -> &'static str {
        Self::NAMES[self.index()]
    }
}

/// Where the robot is: the cell it stands on (always at the cell centre) and its heading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    /// The cell the robot stands on.
    pub cell: Cell,
    /// The direction it faces.
    pub heading: Heading,
}

impl Pose {
    /// The pose at `cell` facing `heading`.
    pub const fn new(cell: Cell, heading: Heading) -> Self {
        Pose { cell, heading }
    }

    /// The pose the step rule moves to with `action` when the step is legal ([`step`]): turned to
    /// `h' = h + offset`, one cell along `h'`.
    ///
    /// ```
    /// use lfdnav_core::{Action, Cell, Heading, Pose};
    /// let p = Pose::new(Cell::new(3, 3), Heading::new(0).unwrap());
    /// assert_eq!(p.after(Action::Left90), Pose::new(Cell::new(3, 2), Heading::new(2).unwrap()));
    /// ```
    #[inline]
    pub fn after(self, action: Action) -> Pose {
        let heading = self.heading.turned(action.heading_offset());
        let (dx, dy) = heading.offset();
        Pose::new(self.cell.offset(dx, dy), heading)
    }
}

/// Length of a straight step (1 cell).
pub const STRAIGHT_STEP: f64 = 1.0;
/// Length of a diagonal step (√2 cells).
pub const DIAGONAL_STEP: f64 = std::f64::consts::SQRT_2;

/// What one [`step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// The robot moved: its new pose and the length of the step (1 or √2).
    Moved {
        /// The pose after the step (the heading is the turned heading).
        pose: Pose,
        /// 1 for a straight step, √2 for a diagonal one.
        length: f64,
    },
    /// The step would enter an obstacle or leave the map, or a diagonal step would cut a corner.
    Collision,
}

/// The step rule: turn to `h' = h + action offset`, then move one cell along `h'`.
///
/// Collides when the target is blocked or outside the map, or when a diagonal step would cut a
/// corner (either orthogonal neighbour blocked), exactly as [`OccupancyGrid::can_step`].
///
/// ```
/// use lfdnav_core::{step, Action, Cell, Heading, OccupancyGrid, Pose, StepOutcome};
/// let g = OccupancyGrid::new(3, 3);
/// let east = Heading::new(0).unwrap();
/// let p = Pose::new(Cell::new(0, 2), east);
/// match step(&g, p, Action::Left45) {
///     StepOutcome::Moved { pose, length } => {
///         assert_eq!(pose, Pose::new(Cell::new(1, 1), Heading::new(1).unwrap()));
///         assert!((length - 2f64.sqrt()).abs() < 1e-12);
///     }
///     StepOutcome::Collision => unreachable!(),
/// }
/// assert_eq!(step(&g, p, Action::Right90), StepOutcome::Collision); // off the bottom edge
/// ```
#[inline]
pub fn step(grid: &OccupancyGrid, pose: Pose, action: Action) -> StepOutcome {
    let next = pose.after(action);
    let (dx, dy) = next.heading.offset();
    if !grid.can_step(pose.cell, dx, dy) {
        return StepOutcome::Collision;
    }
    let length = if next.heading.is_diagonal() { DIAGONAL_STEP } else { STRAIGHT_STEP };
    StepOutcome::Moved { pose: next, length }
}

/// The bearing from `from` to `to` in radians, counter-clockwise from East as seen on screen
/// (so it uses `-dy`: screen rows grow downwards), in `(-π, π]`. Zero when the cells coincide.
pub fn bearing(from: Cell, to: Cell) -> f64 {
    let dx = (to.x - from.x) as f64;
    let dy = (to.y - from.y) as f64;
    (-dy).atan2(dx)
}

/// The default start heading of a route: the grid direction closest to the bearing from `start`
/// to `goal`.
///
/// The heading index is `floor(bearing / 45° + 1/2) mod 8`. A tie (bearing exactly halfway
/// between two grid directions) cannot occur for integer cell offsets, because
/// `tan(22.5°) = √2 − 1` is irrational; only the degenerate `start == goal` gives bearing 0, i.e.
/// East.
///
/// ```
/// use lfdnav_core::{default_start_heading, Cell};
/// // (2,2) -> (48,48): down-right on screen, i.e. SE (index 7).
/// assert_eq!(default_start_heading(Cell::new(2, 2), Cell::new(48, 48)).index(), 7);
/// // (49,2) -> (3,50): mostly down-left: SW (index 5).
/// assert_eq!(default_start_heading(Cell::new(49, 2), Cell::new(3, 50)).index(), 5);
/// ```
pub fn default_start_heading(start: Cell, goal: Cell) -> Heading {
    Heading::ALL[sector_of(bearing(start, goal))]
}

/// The 45° sector index `floor(angle / 45° + 1/2) mod 8` of an angle in radians.
#[inline]
pub(crate) fn sector_of(angle: f64) -> usize {
    ((angle / std::f64::consts::FRAC_PI_4 + 0.5).floor() as i64).rem_euclid(8) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_rule_matches_can_step_everywhere() {
        let mut g = OccupancyGrid::new(4, 4);
        g.set_blocked(Cell::new(1, 1), true).unwrap();
        g.set_blocked(Cell::new(2, 3), true).unwrap();
        for cell in g.iter_cells().filter(|&c| g.is_free(c)) {
            for h in Heading::ALL {
                for a in Action::ALL {
                    let h2 = h.turned(a.heading_offset());
                    let (dx, dy) = h2.offset();
                    match step(&g, Pose::new(cell, h), a) {
                        StepOutcome::Moved { pose, length } => {
                            assert!(g.can_step(cell, dx, dy));
                            assert_eq!(pose, Pose::new(cell.offset(dx, dy), h2));
                            assert_eq!(length, if h2.is_diagonal() { DIAGONAL_STEP } else { 1.0 });
                        }
                        StepOutcome::Collision => assert!(!g.can_step(cell, dx, dy)),
                    }
                }
            }
        }
    }

    #[test]
    fn corner_cutting_collides() {
        // (1,0) blocked: the NE step from (0,1) would cut its corner.
        let mut g = OccupancyGrid::new(3, 3);
        g.set_blocked(Cell::new(1, 0), true).unwrap();
        let p = Pose::new(Cell::new(0, 1), Heading::new(1).unwrap());
        assert_eq!(step(&g, p, Action::Forward), StepOutcome::Collision);
    }

    #[test]
    fn start_heading_is_closest_direction() {
        let s = Cell::new(10, 10);
        let cases = [((20, 10), 0), ((20, 7), 0), ((20, 2), 1), ((10, 0), 2), ((0, 0), 3), ((0, 11), 4)];
        for ((x, y), want) in cases {
            assert_eq!(default_start_heading(s, Cell::new(x, y)).index(), want, "goal ({x},{y})");
        }
        assert_eq!(default_start_heading(s, Cell::new(12, 20)).index(), 6);
        assert_eq!(default_start_heading(s, Cell::new(20, 20)).index(), 7);
    }

    #[test]
    fn turning_inverts_offsets() {
        for h in Heading::ALL {
            for a in Action::ALL {
                assert_eq!(Action::turning(h, h.turned(a.heading_offset())), a);
            }
        }
    }
}
