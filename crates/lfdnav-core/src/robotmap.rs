//! [`RobotMap`]: one map file prepared for a robot of a size — the map as loaded, its metric
//! frame, the robot's radius in cells and the configuration space its centre may use — with the
//! start/goal checks every command that plans or drives shares.

use std::path::Path;

use crate::clearance::configuration_space;
use crate::error::{Error, Result};
use crate::frame::{Length, MapFrame};
use crate::grid::{Cell, OccupancyGrid};
use crate::io::load_map_with;
use crate::io::ros::UnknownCells;

/// How maps are read and driven: the robot's radius (cells, or metres on maps with a
/// resolution) and whether unknown cells of ROS maps are blocked (the default) or free.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MapOptions {
    /// The robot's radius (see [`crate::clearance`]); 0 is the point robot.
    pub robot_radius: Length,
    /// What unknown cells are.
    pub unknown: UnknownCells,
}

/// A map prepared for a robot of a size.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotMap {
    /// The map as loaded (unknown cells as asked): the real obstacles.
    pub map: OccupancyGrid,
    /// The configuration space: cells the robot's centre may stand on.
    pub space: OccupancyGrid,
    /// The metric frame, for maps with a resolution.
    pub frame: Option<MapFrame>,
    /// The robot's radius in cells.
    pub robot_radius: f64,
    /// Cells the file marks unknown.
    pub unknown_cells: usize,
}

impl RobotMap {
    /// Loads `path` (any format [`crate::io::load_map`] reads) for the robot of `options`.
    /// Errors name the file: a bad map, a radius in metres on a map without a resolution, a
    /// radius that blocks every cell.
    ///
    /// ```
    /// # let dir = tempfile::tempdir().unwrap();
    /// use lfdnav_core::{Cell, Length, OccupancyGrid};
    /// use lfdnav_core::robotmap::{MapOptions, RobotMap};
    /// std::fs::write(dir.path().join("m.pgm"), b"P2\n5 3\n255\n255 255 255 255 255\n255 255 255 255 0\n255 255 255 255 255\n").unwrap();
    /// std::fs::write(dir.path().join("m.yaml"), "image: m.pgm\nresolution: 0.1\n").unwrap();
    /// let opts = MapOptions { robot_radius: Length::Metres(0.1), ..MapOptions::default() };
    /// let m = RobotMap::load(dir.path().join("m.yaml"), &opts).unwrap();
    /// assert_eq!(m.robot_radius, 1.0);
    /// assert_eq!(m.space.cells().iter().filter(|&&b| !b).count(), 2, "(1, 1) and (2, 1)");
    /// assert_eq!(m.endpoint_problem(Cell::new(3, 1), "goal").unwrap(),
    ///     "goal (3, 1) is within the robot radius (1 cells) of an obstacle or the map's edge");
    /// assert_eq!(m.endpoint_problem(Cell::new(4, 1), "goal").unwrap(), "goal (4, 1) is an obstacle");
    /// assert!(m.endpoint_problem(Cell::new(2, 1), "start").is_none());
    /// ```
    pub fn load(path: impl AsRef<Path>, options: &MapOptions) -> Result<Self> {
        let path = path.as_ref();
        let loaded = load_map_with(path, options.unknown)?;
        let what = path.display().to_string();
        let radius = options
            .robot_radius
            .in_cells(loaded.frame.as_ref(), "robot_radius")
            .map_err(|e| e.about(&what))?;
        let space = configuration_space(&loaded.grid, radius, &what)?;
        Ok(RobotMap {
            map: loaded.grid,
            space,
            frame: loaded.frame,
            robot_radius: radius,
            unknown_cells: loaded.unknown_cells,
        })
    }

    /// What is wrong with `cell` as a start or goal (`what`), in words: outside the map, an
    /// obstacle, or within the robot's radius of one; `None` when the robot may stand there.
    pub fn endpoint_problem(&self, cell: Cell, what: &str) -> Option<String> {
        if !self.map.contains(cell) {
            return Some(format!(
                "{what} {cell} is outside the {}x{} map",
                self.map.width(),
                self.map.height()
            ));
        }
        if self.map.is_blocked(cell) {
            return Some(format!("{what} {cell} is an obstacle"));
        }
        if self.space.is_blocked(cell) {
            return Some(format!(
                "{what} {cell} is within the robot radius ({} cells) of an obstacle or the map's edge",
                self.robot_radius
            ));
        }
        None
    }

    /// The cell of a point in metres in the map frame; errors when the map has no frame.
    pub fn cell_at_metres(&self, x: f64, y: f64, what: &str) -> Result<Cell> {
        let frame = self.frame.as_ref().ok_or_else(|| {
            Error::Invalid(format!("{what} is in metres but the map has no resolution (use a ROS .yaml map)"))
        })?;
        frame
            .to_cell(x, y)
            .ok_or_else(|| Error::Invalid(format!("{what} ({x}, {y}) m is not a finite point")))
    }
}
