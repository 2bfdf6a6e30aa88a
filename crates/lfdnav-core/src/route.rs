//! A [`Route`]: start cell, goal cell and optional start heading.

use crate::grid::Cell;
use crate::robot::Heading;

/// One start → goal query on a map. `heading: None` means the default start rule of the paper (`docs/paper.md`):
/// the grid direction closest to the bearing from start to goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Route {
    /// Start cell.
    pub start: Cell,
    /// Goal cell.
    pub goal: Cell,
    /// Start heading; `None` = face the goal.
    pub heading: Option<Heading>,
}

impl Route {
    /// A route with the default start heading.
    pub const fn new(start: Cell, goal: Cell) -> Self {
        Route { start, goal, heading: None }
    }
}
