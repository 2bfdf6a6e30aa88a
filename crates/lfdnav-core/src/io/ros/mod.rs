//! ROS `map_server` maps: a YAML file that names an image and says how to read it.
//!
//! ```yaml
//! image: office.png        # relative to the YAML file's folder (or absolute)
//! resolution: 0.05         # metres per cell
//! origin: [-10.0, -5.0, 0.0]  # world pose (x, y, yaw) of the image's bottom-left corner
//! negate: 0
//! occupied_thresh: 0.65
//! free_thresh: 0.196
//! mode: trinary            # optional: trinary (default), scale or raw
//! ```
//!
//! `image` and `resolution` are required; the others default to the values shown (origin
//! `[0, 0, 0]`). Other keys are ignored. The parser handles the flat YAML these files use:
//! `key: value` lines, `#` comments, quoted scalars, and `origin` as a flow (`[a, b, c]`) or block
//! (`- a` lines) sequence; nested mappings are rejected with the line.
//!
//! # Pixel semantics (as Nav2's `map_server`, `nav2_map_server/src/map_io.cpp`)
//! Each pixel becomes one of three [`CellState`]s. The grey value `v` is the pixel's value for a
//! grey image (8-bit, or 16-bit scaled to 8 bits) and the mean of its colour channels for a
//! colour one (alpha excluded).
//! * `trinary` and `scale`: `p = v / 255` with `negate: 1`, `p = 1 − v / 255` with `negate: 0`
//!   (in `f32`, as map_server); `p ≥ occupied_thresh` is occupied, `p ≤ free_thresh` is free,
//!   anything between is unknown in `trinary`. In `scale` the in-between values are graded
//!   occupancy in ROS; our grid is binary, so they count as occupied (a robot never plans
//!   through a cell ROS calls partly occupied). A pixel whose alpha is below 255 is unknown in
//!   both modes.
//! * `raw`: the grey byte is itself the ROS cell value, as map_server reads it (`negate` is not
//!   applied, as in map_server); values above 100 (negative as ROS's `int8`) are unknown. A
//!   value `0..=100` is an occupancy percentage: free when `value / 100 ≤ free_thresh`,
//!   otherwise occupied (graded values are obstacles, as in `scale`).
//!
//! The image path is resolved as map_server does: an absolute path as written, a relative one
//! against the YAML file's folder (so `../shared/map.pgm` leaves the folder because the YAML
//! says so). Unlike map_server, `occupied_thresh` and `free_thresh` may be left out (defaults
//! below), and they must satisfy `0 ≤ free_thresh < occupied_thresh ≤ 1`.
//!
//! Unknown cells are blocked by default (the robot does not drive where the map knows
//! nothing, like the outside of the map); [`read_ros_cells`] keeps them as their own state and
//! [`RosCells::grid`] decides with [`UnknownCells`].
//!
//! # Coordinates
//! Our grid row 0 is the image's **top** row (the first row stored in the file); column `x` is the
//! image column. [`RosMapInfo::frame`] gives the metric [`MapFrame`] (ROS's row 0 is the image's
//! bottom row; the frame converts).

use std::path::{Path, PathBuf};

mod cells;
mod yaml;

pub use cells::{cells_from_image, grid_from_image, CellState, RosCells, UnknownCells};
pub use yaml::parse_ros_yaml;

use crate::error::{Error, Result};
use crate::frame::MapFrame;
use crate::grid::OccupancyGrid;
use crate::io::atomic::write_bytes;
use crate::io::png;

/// How pixel values become occupancy (`mode:` in the YAML).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RosMode {
    /// Occupied / free / unknown by the two thresholds (the default).
    #[default]
    Trinary,
    /// Graded occupancy; transparent pixels are unknown.
    Scale,
    /// Pixel values are ROS cell values (0..=100, other values unknown).
    Raw,
}

impl RosMode {
    /// The name used in the YAML file.
    pub fn name(self) -> &'static str {
        match self {
            RosMode::Trinary => "trinary",
            RosMode::Scale => "scale",
            RosMode::Raw => "raw",
        }
    }
}

/// The content of a `map_server` YAML file.
#[derive(Debug, Clone, PartialEq)]
pub struct RosMapInfo {
    /// The image path as written in the YAML (relative to the YAML's folder unless absolute).
    pub image: PathBuf,
    /// Metres per cell.
    pub resolution: f64,
    /// World pose `[x, y, yaw]` of the bottom-left corner of the image.
    pub origin: [f64; 3],
    /// Whether white means occupied.
    pub negate: bool,
    /// Occupancy above which a cell is occupied (default 0.65).
    pub occupied_thresh: f64,
    /// Occupancy below which a cell is free (default 0.196).
    pub free_thresh: f64,
    /// Interpretation of pixel values.
    pub mode: RosMode,
}

impl RosMapInfo {
    /// Default thresholds, `negate: 0`, trinary mode, for the given image, resolution and origin.
    pub fn new(image: impl Into<PathBuf>, resolution: f64, origin: [f64; 3]) -> Self {
        RosMapInfo {
            image: image.into(),
            resolution,
            origin,
            negate: false,
            occupied_thresh: DEFAULT_OCCUPIED_THRESH,
            free_thresh: DEFAULT_FREE_THRESH,
            mode: RosMode::Trinary,
        }
    }

    /// The metric frame of a `width` × `height` map with this resolution and origin; errors
    /// on a non-zero yaw (see [`MapFrame::new`]).
    ///
    /// ```
    /// use lfdnav_core::Cell;
    /// use lfdnav_core::io::ros::RosMapInfo;
    /// let f = RosMapInfo::new("m.png", 0.5, [10.0, 20.0, 0.0]).frame(2, 4).unwrap();
    /// assert_eq!(f.to_metres(Cell::new(0, 3)), (10.25, 20.25));
    /// ```
    pub fn frame(&self, width: usize, height: usize) -> Result<MapFrame> {
        MapFrame::new(self.resolution, self.origin, width, height)
    }
}

/// `map_server`'s default `occupied_thresh`.
pub const DEFAULT_OCCUPIED_THRESH: f64 = 0.65;
/// `map_server`'s default `free_thresh`.
pub const DEFAULT_FREE_THRESH: f64 = 0.196;

/// A loaded ROS map: the grid (row 0 = image top row) and its YAML settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RosMap {
    /// The occupancy grid, unknown cells blocked.
    pub grid: OccupancyGrid,
    /// The YAML settings.
    pub info: RosMapInfo,
}

/// Reads a ROS map: the YAML at `yaml_path` and the image it names, unknown cells blocked.
///
/// Errors name the YAML file and line (missing key, bad value, image file missing) or the image
/// file (undecodable image).
pub fn read_ros_map(yaml_path: impl AsRef<Path>) -> Result<RosMap> {
    let cells = read_ros_cells(yaml_path)?;
    Ok(RosMap { grid: cells.grid(UnknownCells::Blocked), info: cells.info })
}

/// Reads a ROS map keeping unknown cells as their own state (see [`read_ros_map`]).
pub fn read_ros_cells(yaml_path: impl AsRef<Path>) -> Result<RosCells> {
    let yaml_path = yaml_path.as_ref();
    let text = crate::io::read_input(yaml_path, crate::io::MAX_TEXT_FILE_BYTES)?;
    let info = parse_ros_yaml(&text, yaml_path)?;
    let image_path = image_path(yaml_path, &info);
    let bytes = crate::io::read_input(&image_path, crate::io::MAX_IMAGE_FILE_BYTES).map_err(|e| {
        let line = yaml_line(&text, yaml_path, "image");
        Error::parse(yaml_path, line, format!("cannot read image file {}: {e}", image_path.display()))
    })?;
    parse_ros_image(&bytes, &image_path, info)
}

/// Decodes a map image held in memory (PGM as map_saver writes, PNG, or any image the readers
/// take) under the YAML settings `info`, keeping unknown cells as their own state; `image_path`
/// only names the image in errors. [`read_ros_cells`] reads the two files and calls this.
///
/// ```
/// use std::path::Path;
/// use lfdnav_core::io::ros::{parse_ros_image, CellState, RosMapInfo};
/// let info = RosMapInfo::new("m.pgm", 0.05, [0.0; 3]);
/// let c = parse_ros_image(b"P5\n3 1\n255\n\x00\xcd\xff", Path::new("m.pgm"), info).unwrap();
/// let states: Vec<CellState> = c.states().collect();
/// assert_eq!(states, [CellState::Occupied, CellState::Unknown, CellState::Free]);
/// let e = parse_ros_image(b"P5\n3 1\n255\n\x00", Path::new("cut.pgm"), c.info).unwrap_err();
/// assert!(e.to_string().starts_with("cut.pgm"), "{e}");
/// ```
pub fn parse_ros_image(bytes: &[u8], image_path: &Path, info: RosMapInfo) -> Result<RosCells> {
    let img = png::decode(bytes, image_path)?;
    let (occupied, unknown) = cells_from_image(&img, &info)?;
    Ok(RosCells { occupied, unknown, info })
}

/// The line of `key` in the YAML `text` (0 when it is not there), for error messages.
pub(crate) fn yaml_line(text: &[u8], yaml_path: &Path, key: &str) -> usize {
    let (keys, _) = yaml::parse_flat_yaml(text, yaml_path).unwrap_or_default();
    keys.get(key).map_or(0, |(l, _)| *l)
}

/// The image file of a map, resolved as map_server does: an absolute `image` as written, a
/// relative one against the YAML file's folder.
///
/// ```
/// use std::path::Path;
/// use lfdnav_core::io::ros::{image_path, RosMapInfo};
/// let yaml = Path::new("maps/office/office.yaml");
/// assert_eq!(image_path(yaml, &RosMapInfo::new("office.pgm", 0.05, [0.0; 3])), Path::new("maps/office/office.pgm"));
/// assert_eq!(image_path(yaml, &RosMapInfo::new("../a.pgm", 0.05, [0.0; 3])), Path::new("maps/office/../a.pgm"));
/// assert_eq!(image_path(yaml, &RosMapInfo::new("/srv/b.pgm", 0.05, [0.0; 3])), Path::new("/srv/b.pgm"));
/// ```
pub fn image_path(yaml_path: &Path, info: &RosMapInfo) -> PathBuf {
    yaml_path.parent().unwrap_or(Path::new("")).join(&info.image)
}

/// Writes `map` as a YAML file at `yaml_path` and its image at `map.info.image` (relative to
/// the YAML's folder), both through a temporary file and a rename.
///
/// The image (`.pgm`: 8-bit binary P5 as map_saver writes; `.png`: 8-bit grey) has pixel values
/// that read back as `map.grid` under `map.info` (black obstacles / white free for `negate: 0`
/// trinary or scale; raw values 100 / 0 for `raw`).
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// use lfdnav_core::{Cell, OccupancyGrid};
/// use lfdnav_core::io::ros::{read_ros_map, write_ros_map, RosMap, RosMapInfo};
/// let mut grid = OccupancyGrid::new(4, 3);
/// grid.set_blocked(Cell::new(3, 0), true).unwrap();
/// let map = RosMap { grid, info: RosMapInfo::new("room.png", 0.05, [-1.0, 2.0, 0.0]) };
/// let yaml = dir.path().join("room.yaml");
/// write_ros_map(&yaml, &map).unwrap();
/// assert_eq!(read_ros_map(&yaml).unwrap(), map);
/// ```
pub fn write_ros_map(yaml_path: impl AsRef<Path>, map: &RosMap) -> Result<()> {
    let g = &map.grid;
    let cells = RosCells {
        occupied: map.grid.clone(),
        unknown: OccupancyGrid::new(g.width(), g.height()),
        info: map.info.clone(),
    };
    write_ros_cells(yaml_path, &cells)
}

/// Writes `cells` as a YAML + image pair (see [`write_ros_map`]), unknown cells as a grey that
/// map_server reads as unknown under the map's thresholds (205 with the defaults, 255 = −1 in
/// `raw`), so that [`read_ros_cells`] reads back `cells` exactly.
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// use lfdnav_core::OccupancyGrid;
/// use lfdnav_core::io::ros::{read_ros_cells, write_ros_cells, RosCells, RosMapInfo};
/// let occupied = OccupancyGrid::from_cells(3, 1, vec![true, false, false]).unwrap();
/// let unknown = OccupancyGrid::from_cells(3, 1, vec![false, true, false]).unwrap();
/// let c = RosCells { occupied, unknown, info: RosMapInfo::new("m.pgm", 0.05, [0.0; 3]) };
/// write_ros_cells(dir.path().join("m.yaml"), &c).unwrap();
/// assert_eq!(std::fs::read(dir.path().join("m.pgm")).unwrap(), b"P5\n3 1\n255\n\x00\xcd\xff");
/// assert_eq!(read_ros_cells(dir.path().join("m.yaml")).unwrap(), c);
/// ```
pub fn write_ros_cells(yaml_path: impl AsRef<Path>, cells: &RosCells) -> Result<()> {
    let yaml_path = yaml_path.as_ref();
    let info = &cells.info;
    let ext = info.image.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if ext != "png" && ext != "pgm" {
        return Err(Error::Invalid(format!(
            "{}: the image must be a .pgm or .png file",
            info.image.display()
        )));
    }
    let ok_thresh =
        0.0 < info.free_thresh && info.free_thresh < info.occupied_thresh && info.occupied_thresh < 1.0;
    let ok_geometry =
        info.resolution.is_finite() && info.resolution > 0.0 && info.origin.iter().all(|v| v.is_finite());
    if !(ok_thresh && ok_geometry) {
        return Err(Error::Invalid(format!(
            "{}: cannot write a map that would not read back (need 0 < free_thresh < occupied_thresh < 1, \
             a positive resolution and a finite origin)",
            yaml_path.display()
        )));
    }
    let (w, h) = (cells.occupied.width(), cells.occupied.height());
    if (cells.unknown.width(), cells.unknown.height()) != (w, h) {
        return Err(Error::Invalid(format!(
            "{}: the unknown layer is not the map's size",
            yaml_path.display()
        )));
    }
    let value = |state: CellState| -> Result<u8> {
        let v = match (info.mode, state) {
            (RosMode::Raw, CellState::Occupied) => 100,
            (RosMode::Raw, CellState::Free) => 0,
            (RosMode::Raw, CellState::Unknown) => 255,
            (_, CellState::Occupied) => 0,
            (_, CellState::Free) => 255,
            (_, CellState::Unknown) => {
                // map_saver's grey 205 when these thresholds read it as unknown, else the grey
                // whose occupancy lies midway between the thresholds.
                let saver = if info.negate { 50 } else { 205 };
                if info.classify(f64::from(saver), 255) == CellState::Unknown {
                    return Ok(saver);
                }
                let p = (info.free_thresh + info.occupied_thresh) / 2.0;
                (255.0 * (1.0 - p)).round() as u8
            }
        };
        let v = if info.negate && info.mode != RosMode::Raw { 255 - v } else { v };
        if info.classify(v as f64, 255) != state {
            return Err(Error::Invalid(format!(
                "{}: no grey value reads back as {state:?} under mode {} with these thresholds",
                yaml_path.display(),
                info.mode.name()
            )));
        }
        Ok(v)
    };
    let lut = [value(CellState::Free)?, value(CellState::Occupied)?, {
        if cells.unknown.blocked_count() > 0 {
            value(CellState::Unknown)?
        } else {
            0
        }
    }];
    let pixels: Vec<u8> = cells
        .states()
        .map(|s| match s {
            CellState::Free => lut[0],
            CellState::Occupied => lut[1],
            CellState::Unknown => lut[2],
        })
        .collect();
    let image_name = info
        .image
        .to_str()
        .ok_or_else(|| Error::Invalid(format!("{}: image path is not valid UTF-8", info.image.display())))?;
    let yaml = format!(
        "image: {image_name}\nmode: {}\nresolution: {:?}\norigin: [{:?}, {:?}, {:?}]\nnegate: {}\n\
         occupied_thresh: {:?}\nfree_thresh: {:?}\n",
        info.mode.name(),
        info.resolution,
        info.origin[0],
        info.origin[1],
        info.origin[2],
        u8::from(info.negate),
        info.occupied_thresh,
        info.free_thresh,
    );
    let bytes = if ext == "pgm" { encode_pgm(&pixels, w, h) } else { png::encode_grey(&pixels, w, h)? };
    write_bytes(&image_path(yaml_path, info), &bytes)?;
    write_bytes(yaml_path, yaml.as_bytes())
}

/// An 8-bit binary PGM (P5), the format map_saver writes, of `width × height` grey `pixels`
/// (row-major, row 0 at the top).
///
/// ```
/// use lfdnav_core::io::{png::parse_png, ros::encode_pgm};
/// let bytes = encode_pgm(&[0, 255, 255, 0], 2, 2);
/// assert_eq!(bytes, b"P5\n2 2\n255\n\x00\xff\xff\x00");
/// assert_eq!(parse_png(&bytes, "m.pgm").unwrap().cells(), &[true, false, false, true]);
/// ```
pub fn encode_pgm(pixels: &[u8], width: usize, height: usize) -> Vec<u8> {
    let mut out = format!("P5\n{width} {height}\n255\n").into_bytes();
    out.extend_from_slice(pixels);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(mode: RosMode, negate: bool) -> RosMapInfo {
        RosMapInfo { mode, negate, ..RosMapInfo::new("m.png", 1.0, [0.0; 3]) }
    }

    #[test]
    fn trinary_thresholds_follow_map_server() {
        let i = info(RosMode::Trinary, false);
        assert!(i.pixel_is_obstacle(0.0, 255), "black is occupied");
        assert!(!i.pixel_is_obstacle(255.0, 255), "white is free");
        assert!(i.pixel_is_obstacle(205.0, 255), "ROS's unknown grey 205 is unknown → obstacle");
        assert!(!i.pixel_is_obstacle(206.0, 255), "p = 49/255 < 0.196 is free");
        let n = info(RosMode::Trinary, true);
        assert!(n.pixel_is_obstacle(255.0, 255) && !n.pixel_is_obstacle(0.0, 255));
    }

    #[test]
    fn scale_alpha_and_raw_values() {
        let s = info(RosMode::Scale, false);
        assert!(s.pixel_is_obstacle(255.0, 100), "transparent is unknown");
        assert!(!s.pixel_is_obstacle(255.0, 255));
        let r = info(RosMode::Raw, false);
        assert!(!r.pixel_is_obstacle(0.0, 255));
        assert!(!r.pixel_is_obstacle(19.0, 255), "19% < free_thresh");
        assert!(r.pixel_is_obstacle(100.0, 255));
        assert!(r.pixel_is_obstacle(255.0, 255), "255 is ROS's unknown (-1)");
    }

    #[test]
    fn yaml_syntax_variants() {
        let text = b"# a map\nimage: \"my map.png\"  # quoted\nresolution: 0.025\norigin:\n  - -1.5\n  - 2\n  - 0.5\n\
                     negate: 1\noccupied_thresh: 0.9\nfree_thresh: 0.1\nmode: scale\nextra: ignored\n";
        let i = parse_ros_yaml(text, "v.yaml").unwrap();
        assert_eq!(i.image, PathBuf::from("my map.png"));
        assert_eq!(i.origin, [-1.5, 2.0, 0.5]);
        assert!(i.negate);
        assert_eq!((i.occupied_thresh, i.free_thresh, i.mode), (0.9, 0.1, RosMode::Scale));
    }

    fn err(text: &str) -> String {
        parse_ros_yaml(text.as_bytes(), "maps/x.yaml").unwrap_err().to_string()
    }

    #[test]
    fn bad_yaml_names_file_and_line() {
        assert_eq!(err("resolution: 0.05\norigin: [0, 0, 0]\n"), "maps/x.yaml:2: missing key `image`");
        assert_eq!(
            err("image: a.png\nresolution: 0.05\noccupied_thresh: 1.5\n"),
            "maps/x.yaml:3: `occupied_thresh` must be in [0, 1], got 1.5"
        );
        assert_eq!(
            err("image: a.png\nresolution: 0.05\nfree_thresh: -0.1\n"),
            "maps/x.yaml:3: `free_thresh` must be in [0, 1], got -0.1"
        );
        assert!(err("image: a.png\nresolution: 1\nfree_thresh: 0.7\noccupied_thresh: 0.6\n")
            .starts_with("maps/x.yaml:3: `free_thresh` (0.7) must be below"));
        assert!(
            err("image: a.png\nresolution: 1\nmode: fancy\n").starts_with("maps/x.yaml:3: `mode` must be")
        );
        assert!(err("image: a.png\nresolution: x\n").starts_with("maps/x.yaml:2:"));
        assert!(err("image: a.png\nresolution: 1\norigin: [1, 2]\n").starts_with("maps/x.yaml:3:"));
        assert!(err("image: a.png\nimage: b.png\n").starts_with("maps/x.yaml:2: duplicate key"));
        assert!(err("image: a.png\n  nested: 1\n").starts_with("maps/x.yaml:2: nested"));
        assert!(err("image: a.png\nresolution: 1\nnegate: 2\n").starts_with("maps/x.yaml:3:"));
    }

    #[test]
    fn missing_image_file_names_yaml_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let yaml = dir.path().join("m.yaml");
        std::fs::write(&yaml, "resolution: 0.05\nimage: gone.png\n").unwrap();
        let msg = read_ros_map(&yaml).unwrap_err().to_string();
        assert!(msg.starts_with(&format!("{}:2: cannot read image file", yaml.display())), "{msg}");
        assert!(msg.contains("gone.png"), "{msg}");
    }

    #[test]
    fn reads_grey_unknown_and_colour_like_map_server() {
        let dir = tempfile::tempdir().unwrap();
        // 3x1 RGB: black, unknown grey 205, white.
        let img = image::RgbImage::from_raw(3, 1, vec![0, 0, 0, 205, 205, 205, 255, 255, 255]).unwrap();
        img.save(dir.path().join("c.png")).unwrap();
        std::fs::write(dir.path().join("c.yaml"), "image: c.png\nresolution: 0.1\n").unwrap();
        let m = read_ros_map(dir.path().join("c.yaml")).unwrap();
        assert_eq!(m.grid.cells(), &[true, true, false]);
    }

    #[test]
    fn write_read_round_trip_all_modes() {
        let dir = tempfile::tempdir().unwrap();
        let mut grid = OccupancyGrid::new(5, 4);
        grid.fill_rect(1, 1, 2, 3, true);
        for mode in [RosMode::Trinary, RosMode::Scale, RosMode::Raw] {
            for negate in [false, true] {
                let map = RosMap {
                    grid: grid.clone(),
                    info: RosMapInfo { mode, negate, ..RosMapInfo::new("w.png", 0.2, [1.0, -2.0, 0.3]) },
                };
                let yaml = dir.path().join("w.yaml");
                write_ros_map(&yaml, &map).unwrap();
                assert_eq!(read_ros_map(&yaml).unwrap(), map, "{mode:?} negate={negate}");
            }
        }
    }
}
