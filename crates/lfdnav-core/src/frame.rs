//! [`MapFrame`]: metres in a map's own frame (ROS's `map` frame, as RViz shows it) ↔ cells.
//!
//! A ROS `map_server` map has a resolution `r` (metres per cell) and an origin `(ox, oy, yaw)`,
//! the pose of the bottom-left corner of the image's bottom-left pixel. ROS's `OccupancyGrid`
//! row 0 is the image's **bottom** row; ours is the image's **top** row (the first row stored
//! in the file, as in PNG and MovingAI maps). So on a map `H` cells tall the centre of our cell
//! `(x, y)` is at
//!
//! ```text
//! X = ox + (x + 0.5)·r,    Y = oy + (H − y − 0.5)·r
//! ```
//!
//! and row 0 has the largest `Y`. A rotated origin (`yaw ≠ 0`) is refused: lfdnav's headings are
//! the grid's own directions, and a rotated map frame would make every metric pose ambiguous by
//! a rotation the user did not see.

use crate::error::{Error, Result};
use crate::grid::Cell;

/// The metric frame of a map: resolution, origin and size; converts both ways.
///
/// ```
/// use lfdnav_core::{Cell, MapFrame};
/// // A 4-row map at 0.5 m per cell whose bottom-left corner is at (10, 20).
/// let f = MapFrame::new(0.5, [10.0, 20.0, 0.0], 3, 4).unwrap();
/// assert_eq!(f.to_metres(Cell::new(0, 3)), (10.25, 20.25)); // bottom-left cell: our last row
/// assert_eq!(f.to_metres(Cell::new(1, 0)), (10.75, 21.75)); // row 0 is the top, largest y
/// assert_eq!(f.to_cell(10.75, 21.75), Some(Cell::new(1, 0)));
/// assert_eq!(f.to_cell(10.5, 20.0), Some(Cell::new(1, 3)), "cell edges belong to the cell up/right");
/// assert_eq!(f.to_cell(f64::NAN, 0.0), None);
/// assert!(MapFrame::new(0.5, [0.0, 0.0, 0.1], 3, 4).is_err(), "a rotated origin is refused");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MapFrame {
    resolution: f64,
    origin: [f64; 2],
    width: usize,
    height: usize,
}

impl MapFrame {
    /// The frame of a `width` × `height` map with `resolution` metres per cell and ROS origin
    /// `[x, y, yaw]`. Errors when the resolution is not a positive finite number, the origin
    /// not finite, or the yaw not zero.
    pub fn new(resolution: f64, origin: [f64; 3], width: usize, height: usize) -> Result<Self> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(Error::Invalid(format!("resolution must be a positive number, got {resolution}")));
        }
        if !origin.iter().all(|v| v.is_finite()) {
            return Err(Error::Invalid(format!("origin must be finite, got {origin:?}")));
        }
        if origin[2] != 0.0 {
            return Err(Error::Invalid(format!(
                "origin yaw {} is not supported: lfdnav needs an unrotated map frame (yaw 0)",
                origin[2]
            )));
        }
        Ok(MapFrame { resolution, origin: [origin[0], origin[1]], width, height })
    }

    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The map frame position `[x, y]` of the bottom-left corner of the map.
    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }

    /// Map width in cells.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Map height in cells.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The map-frame position (metres) of the centre of `cell`.
    pub fn to_metres(&self, cell: Cell) -> (f64, f64) {
        let r = self.resolution;
        (
            self.origin[0] + (cell.x as f64 + 0.5) * r,
            self.origin[1] + (self.height as f64 - cell.y as f64 - 0.5) * r,
        )
    }

    /// The cell containing the map-frame point `(x, y)` (metres); it may lie outside the map
    /// (check with [`crate::OccupancyGrid::contains`]). `None` for a non-finite point.
    pub fn to_cell(&self, x: f64, y: f64) -> Option<Cell> {
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let col = ((x - self.origin[0]) / self.resolution).floor();
        let ros_row = ((y - self.origin[1]) / self.resolution).floor();
        let row = self.height as f64 - 1.0 - ros_row;
        let clamp = |v: f64| v.clamp(i32::MIN as f64, i32::MAX as f64) as i32;
        Some(Cell::new(clamp(col), clamp(row)))
    }

    /// A length in cells as metres.
    pub fn metres(&self, cells: f64) -> f64 {
        cells * self.resolution
    }

    /// A length in metres as cells, rounded to 9 decimals so that `0.105 m / 0.05 m` is 2.1
    /// cells, not 2.0999999999999996.
    pub fn cells(&self, metres: f64) -> f64 {
        let c = metres / self.resolution;
        let rounded = (c * 1e9).round() / 1e9;
        if rounded.is_finite() {
            rounded
        } else {
            c
        }
    }
}

/// A length given in cells or in metres (`"3"`, `"0.105m"`): a robot radius, a cell size.
///
/// ```
/// use lfdnav_core::{Length, MapFrame};
/// let f = MapFrame::new(0.05, [0.0; 3], 10, 10).unwrap();
/// let r: Length = "0.105m".parse().unwrap();
/// assert_eq!(r.in_cells(Some(&f), "robot_radius").unwrap(), 2.1);
/// assert_eq!("2".parse::<Length>().unwrap().in_cells(None, "robot_radius").unwrap(), 2.0);
/// assert!(r.in_cells(None, "robot_radius").is_err(), "metres need a resolution");
/// assert!("-1".parse::<Length>().is_err() && "xm".parse::<Length>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Length {
    /// A number of cells.
    Cells(f64),
    /// Metres, converted with a map's resolution.
    Metres(f64),
}

impl Default for Length {
    fn default() -> Self {
        Length::Cells(0.0)
    }
}

impl Length {
    /// The length in cells on a map with frame `frame`; a length in metres needs a frame
    /// (that error is one of the setting `setting`).
    pub fn in_cells(&self, frame: Option<&MapFrame>, setting: &'static str) -> Result<f64> {
        match (self, frame) {
            (Length::Cells(c), _) => Ok(*c),
            (Length::Metres(m), Some(f)) => Ok(f.cells(*m)),
            (Length::Metres(m), None) => Err(Error::setting(
                setting,
                format!("{m}m is in metres, but the map has no resolution (give it in cells, or use a ROS .yaml map)"),
            )),
        }
    }

    /// Whether this is zero (in either unit).
    pub fn is_zero(&self) -> bool {
        matches!(self, Length::Cells(v) | Length::Metres(v) if *v == 0.0)
    }
}

impl std::str::FromStr for Length {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let t = s.trim();
        let (num, metres) = match t.strip_suffix('m') {
            Some(n) => (n.trim(), true),
            None => (t, false),
        };
        let v: f64 = num.parse().ok().filter(|v: &f64| v.is_finite() && *v >= 0.0).ok_or_else(|| {
            Error::Invalid(format!("{s:?} is not a length ≥ 0 in cells (2.5) or metres (0.1m)"))
        })?;
        Ok(if metres { Length::Metres(v) } else { Length::Cells(v) })
    }
}

impl std::fmt::Display for Length {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Length::Cells(c) => write!(f, "{c}"),
            Length::Metres(m) => write!(f, "{m}m"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_round_trip_on_every_cell() {
        let f = MapFrame::new(0.05, [-10.0, -7.5, 0.0], 9, 6).unwrap();
        for y in 0..6 {
            for x in 0..9 {
                let (mx, my) = f.to_metres(Cell::new(x, y));
                assert_eq!(f.to_cell(mx, my), Some(Cell::new(x, y)));
            }
        }
    }

    #[test]
    fn ros_convention_image_top_row_is_largest_y() {
        // RViz: the origin is the bottom-left corner; image row 0 (our row 0) is the top.
        let f = MapFrame::new(1.0, [0.0; 3], 2, 3).unwrap();
        assert_eq!(f.to_metres(Cell::new(0, 0)), (0.5, 2.5));
        assert_eq!(f.to_metres(Cell::new(0, 2)), (0.5, 0.5));
        assert_eq!(f.to_cell(0.2, 0.2), Some(Cell::new(0, 2)));
        assert_eq!(f.to_cell(-0.2, 3.2), Some(Cell::new(-1, -1)), "outside is a cell off the map");
    }

    #[test]
    fn bad_frames_are_refused() {
        assert!(MapFrame::new(0.0, [0.0; 3], 1, 1).is_err());
        assert!(MapFrame::new(-0.1, [0.0; 3], 1, 1).is_err());
        assert!(MapFrame::new(0.1, [f64::NAN, 0.0, 0.0], 1, 1).is_err());
        let e = MapFrame::new(0.1, [0.0, 0.0, 1.57], 1, 1).unwrap_err().to_string();
        assert!(e.contains("yaw 1.57"), "{e}");
    }
}
