//! A map cell's three states as map_server reads a pixel (see the parent module's "Pixel
//! semantics"), the unknown-cell policy, and a map with its unknown cells kept apart.

use crate::error::{Error, Result};
use crate::grid::OccupancyGrid;
use crate::io::ros::{RosMapInfo, RosMode};

impl RosMapInfo {
    /// Whether a pixel (grey value `v`, alpha `alpha`) is not free under these settings.
    pub fn pixel_is_obstacle(&self, v: f64, alpha: u8) -> bool {
        self.classify(v, alpha) != CellState::Free
    }

    /// The state of a pixel with grey value `v` (0..=255) and alpha `alpha` under these settings
    /// (see the module docs).
    ///
    /// ```
    /// use lfdnav_core::io::ros::{CellState, RosMapInfo};
    /// let i = RosMapInfo::new("m.pgm", 0.05, [0.0; 3]);
    /// assert_eq!(i.classify(0.0, 255), CellState::Occupied);
    /// assert_eq!(i.classify(205.0, 255), CellState::Unknown); // map_saver's unknown grey
    /// assert_eq!(i.classify(254.0, 255), CellState::Free);
    /// assert_eq!(i.classify(254.0, 0), CellState::Unknown); // transparent
    /// ```
    pub fn classify(&self, v: f64, alpha: u8) -> CellState {
        match self.mode {
            RosMode::Raw => match v.round() as i64 {
                raw @ 0..=100 if raw as f32 / 100.0 <= self.free_thresh as f32 => CellState::Free,
                0..=100 => CellState::Occupied,
                _ => CellState::Unknown,
            },
            RosMode::Trinary | RosMode::Scale => {
                if alpha < 255 {
                    return CellState::Unknown;
                }
                let n = v as f32 / 255.0;
                let p = if self.negate { n } else { 1.0 - n };
                if p >= self.occupied_thresh as f32 {
                    CellState::Occupied
                } else if p <= self.free_thresh as f32 {
                    CellState::Free
                } else if self.mode == RosMode::Scale {
                    CellState::Occupied
                } else {
                    CellState::Unknown
                }
            }
        }
    }
}

/// What a map cell is, as map_server reads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CellState {
    /// Free space (ROS value 0).
    Free,
    /// An obstacle (ROS values 1..=100: occupied, or graded occupancy).
    Occupied,
    /// Unknown (ROS value −1).
    Unknown,
}

/// How unknown cells are driven: blocked (the default, like the outside of the map) or free.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum UnknownCells {
    /// Unknown cells are obstacles.
    #[default]
    Blocked,
    /// Unknown cells are free space.
    Free,
}

impl UnknownCells {
    /// `"blocked"` or `"free"`.
    pub fn name(self) -> &'static str {
        match self {
            UnknownCells::Blocked => "blocked",
            UnknownCells::Free => "free",
        }
    }
}

impl std::fmt::Display for UnknownCells {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for UnknownCells {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "blocked" => Ok(UnknownCells::Blocked),
            "free" => Ok(UnknownCells::Free),
            other => Err(Error::Invalid(format!("unknown cells must be `blocked` or `free`, got {other:?}"))),
        }
    }
}

/// A ROS map with unknown cells kept as their own state: its occupied cells, its unknown cells
/// (each a grid, `true` = occupied / unknown; never both) and its YAML settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RosCells {
    /// The occupied cells.
    pub occupied: OccupancyGrid,
    /// The unknown cells.
    pub unknown: OccupancyGrid,
    /// The YAML settings.
    pub info: RosMapInfo,
}

impl RosCells {
    /// The grid to drive on: occupied cells blocked, unknown cells as `unknown` says.
    ///
    /// ```
    /// use lfdnav_core::OccupancyGrid;
    /// use lfdnav_core::io::ros::{RosCells, RosMapInfo, UnknownCells};
    /// let occupied = OccupancyGrid::from_cells(3, 1, vec![true, false, false]).unwrap();
    /// let unknown = OccupancyGrid::from_cells(3, 1, vec![false, true, false]).unwrap();
    /// let c = RosCells { occupied, unknown, info: RosMapInfo::new("m.pgm", 0.05, [0.0; 3]) };
    /// assert_eq!(c.grid(UnknownCells::Blocked).cells(), &[true, true, false]);
    /// assert_eq!(c.grid(UnknownCells::Free).cells(), &[true, false, false]);
    /// ```
    pub fn grid(&self, unknown: UnknownCells) -> OccupancyGrid {
        match unknown {
            UnknownCells::Free => self.occupied.clone(),
            UnknownCells::Blocked => {
                let cells = self.occupied.cells().iter().zip(self.unknown.cells()).map(|(&o, &u)| o || u);
                OccupancyGrid::from_cells(self.occupied.width(), self.occupied.height(), cells.collect())
                    .expect("same size")
            }
        }
    }

    /// The state of every cell, row-major.
    pub fn states(&self) -> impl Iterator<Item = CellState> + '_ {
        self.occupied.cells().iter().zip(self.unknown.cells()).map(|(&o, &u)| match (o, u) {
            (true, _) => CellState::Occupied,
            (false, true) => CellState::Unknown,
            (false, false) => CellState::Free,
        })
    }
}

/// Converts a decoded image to a grid with map_server's semantics (see the module docs),
/// unknown cells blocked.
pub fn grid_from_image(img: &image::DynamicImage, info: &RosMapInfo) -> Result<OccupancyGrid> {
    let (occupied, unknown) = cells_from_image(img, info)?;
    Ok(RosCells { occupied, unknown, info: info.clone() }.grid(UnknownCells::Blocked))
}

/// The occupied and the unknown cells of a decoded image under `info` (see the module docs).
pub fn cells_from_image(
    img: &image::DynamicImage,
    info: &RosMapInfo,
) -> Result<(OccupancyGrid, OccupancyGrid)> {
    let has_alpha = img.color().has_alpha();
    let colour = img.color().has_color();
    let rgba = img.to_rgba8();
    let states: Vec<CellState> = rgba
        .pixels()
        .map(|p| {
            let [r, g, b, a] = p.0;
            let v = if colour { (r as f64 + g as f64 + b as f64) / 3.0 } else { r as f64 };
            info.classify(v, if has_alpha { a } else { 255 })
        })
        .collect();
    let (w, h) = (rgba.width() as usize, rgba.height() as usize);
    let occupied =
        OccupancyGrid::from_cells(w, h, states.iter().map(|&s| s == CellState::Occupied).collect())?;
    let unknown = OccupancyGrid::from_cells(w, h, states.iter().map(|&s| s == CellState::Unknown).collect())?;
    Ok((occupied, unknown))
}
