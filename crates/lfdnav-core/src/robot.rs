//! The robot's [`Heading`] (8 grid directions) and the paper's 8 [`Action`]s.
//!
//! Headings are indexed 0..7 starting East and turning left (counter-clockwise as seen on screen):
//! E, NE, N, NW, W, SW, S, SE. A left turn adds, a right turn subtracts, modulo 8.

use crate::grid::NEIGHBOUR_OFFSETS;

/// One of the 8 grid directions, index 0..7: E (1,0), NE (1,−1), N (0,−1), NW (−1,−1), W (−1,0),
/// SW (−1,1), S (0,1), SE (1,1), in screen coordinates (y grows downwards).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "u8", into = "u8")]
pub struct Heading(u8);

impl Heading {
    /// All 8 headings in index order.
    pub const ALL: [Heading; 8] =
        [Heading(0), Heading(1), Heading(2), Heading(3), Heading(4), Heading(5), Heading(6), Heading(7)];

    /// Short names in index order.
    pub const NAMES: [&'static str; 8] = ["E", "NE", "N", "NW", "W", "SW", "S", "SE"];

    /// The heading with index `index`, or `None` unless `index < 8`.
    ///
    /// ```
    /// use lfdnav_core::Heading;
    /// assert_eq!(Heading::new(2).unwrap().offset(), (0, -1)); // North is up on screen
    /// assert!(Heading::new(8).is_none());
    /// ```
    pub const fn new(index: u8) -> Option<Self> {
        if index < 8 {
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
        Heading((self.0 as i32 + steps).rem_euclid(8) as u8)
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
    /// All actions in the paper's order.
    pub const ALL: [Action; 8] = [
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
    pub const NAMES: [&'static str; 8] =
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
        match (to.index() as i32 - from.index() as i32).rem_euclid(8) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turning_inverts_offsets() {
        for h in Heading::ALL {
            for a in Action::ALL {
                assert_eq!(Action::turning(h, h.turned(a.heading_offset())), a);
            }
        }
    }
}
