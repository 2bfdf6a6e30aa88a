//! Map file formats, one module per format, each a parse + write pair.
//!
//! * [`png`]: greyscale (or any colour) images, one pixel per cell, luma < 128 = obstacle.
//! * [`ros`]: ROS `map_server` maps (a YAML file beside an image).
//! * [`movingai`]: MovingAI `.map` grids and `.scen` scenario files.
//!
//! [`load_map`] and [`write_map`] pick the format by file extension. Every writer of the workspace
//! goes through [`atomic::write_atomically`]: the bytes go to a temporary file in the destination
//! folder, which is then renamed over the destination, so a reader never sees a half-written file.

pub mod atomic;
pub mod movingai;
pub mod png;
pub mod ros;

use std::path::Path;

use crate::error::{Error, Result};
use crate::frame::MapFrame;
use crate::grid::OccupancyGrid;
use crate::io::ros::UnknownCells;

/// The most bytes an image file (PNG, PGM) may have: as much as its decoder may allocate.
pub const MAX_IMAGE_FILE_BYTES: u64 = 256 << 20;

/// The most bytes a text input (a MovingAI map or scenario, a routes CSV, a map_server YAML) may
/// have: a MovingAI map of [`crate::grid::MAX_MAP_CELLS`] cells with its newlines fits.
pub const MAX_TEXT_FILE_BYTES: u64 = 512 << 20;

/// The most bytes a demonstrations CSV may have (the shipped 410,716 rows are 40 MB).
pub const MAX_DEMOS_CSV_BYTES: u64 = 8 << 30;

/// Opens `path` for reading if it is a regular file (a link to one is fine) of at most `limit`
/// bytes; the reader stops at the limit, so a file that grows while read cannot go past it.
/// A device, a FIFO or a folder is an error that says so, before any read (`/dev/zero` would
/// never end, a FIFO could block forever).
///
/// ```
/// use std::io::Read;
/// # let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("r.csv");
/// std::fs::write(&p, "abc").unwrap();
/// let mut s = String::new();
/// lfdnav_core::io::open_input(&p, 10).unwrap().read_to_string(&mut s).unwrap();
/// assert_eq!(s, "abc");
/// assert!(lfdnav_core::io::open_input(&p, 2).unwrap_err().to_string().contains("limit of 2 bytes"));
/// assert!(lfdnav_core::io::open_input(dir.path(), 10).unwrap_err().to_string().contains("not a regular file"));
/// # #[cfg(unix)]
/// assert!(lfdnav_core::io::open_input("/dev/zero".as_ref(), 10).unwrap_err().to_string().contains("not a regular file"));
/// ```
pub fn open_input(path: &Path, limit: u64) -> Result<std::io::Take<std::fs::File>> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if !meta.is_file() {
        return Err(Error::io(
            path,
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a regular file (a folder, device or FIFO); give a file",
            ),
        ));
    }
    if meta.len() > limit {
        return Err(Error::io(
            path,
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("{} bytes, over the limit of {limit} bytes for this kind of file", meta.len()),
            ),
        ));
    }
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    Ok(std::io::Read::take(file, limit))
}

/// The bytes of `path`, read through [`open_input`].
pub fn read_input(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut open_input(path, limit)?, &mut bytes).map_err(|e| Error::io(path, e))?;
    Ok(bytes)
}

/// The text of `path` (UTF-8), read through [`open_input`].
pub fn read_input_text(path: &Path, limit: u64) -> Result<String> {
    String::from_utf8(read_input(path, limit)?)
        .map_err(|_| Error::io(path, std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text")))
}

/// A map read with everything its file says: the grid to drive on, its metric frame (ROS maps
/// have one) and how many cells the file marks unknown (ROS maps; 0 for the other formats).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedMap {
    /// The grid, unknown cells as asked.
    pub grid: OccupancyGrid,
    /// The metric frame, for maps with a resolution and an origin.
    pub frame: Option<MapFrame>,
    /// Cells the file marks unknown (blocked or free in `grid` as asked).
    pub unknown_cells: usize,
}

/// Loads a map as [`load_map`] does, keeping its frame, with unknown cells as `unknown` says.
/// A ROS map whose origin is rotated (yaw ≠ 0) is an error naming the YAML file and the
/// `origin` line.
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// use lfdnav_core::io::{load_map_with, ros::UnknownCells};
/// std::fs::write(dir.path().join("m.pgm"), b"P2\n3 1\n255\n0 205 255\n").unwrap();
/// std::fs::write(dir.path().join("m.yaml"), "image: m.pgm\nresolution: 0.1\norigin: [-1, 2, 0]\n").unwrap();
/// let m = load_map_with(dir.path().join("m.yaml"), UnknownCells::Free).unwrap();
/// assert_eq!((m.grid.cells(), m.unknown_cells), (&[true, false, false][..], 1));
/// assert_eq!(m.frame.unwrap().to_metres(lfdnav_core::Cell::new(0, 0)), (-0.95, 2.05));
/// std::fs::write(dir.path().join("r.yaml"), "image: m.pgm\nresolution: 0.1\norigin: [0, 0, 0.5]\n").unwrap();
/// let err = load_map_with(dir.path().join("r.yaml"), UnknownCells::Blocked).unwrap_err().to_string();
/// assert!(err.ends_with("r.yaml:3: origin yaw 0.5 is not supported: lfdnav needs an unrotated map frame (yaw 0)"), "{err}");
/// ```
pub fn load_map_with(path: impl AsRef<Path>, unknown: UnknownCells) -> Result<LoadedMap> {
    let path = path.as_ref();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if ext != "yaml" && ext != "yml" {
        return Ok(LoadedMap { grid: load_map(path)?, frame: None, unknown_cells: 0 });
    }
    let cells = ros::read_ros_cells(path)?;
    let (w, h) = (cells.occupied.width(), cells.occupied.height());
    let frame = cells.info.frame(w, h).map_err(|e| {
        let line = std::fs::read(path).map_or(0, |t| ros::yaml_line(&t, path, "origin"));
        Error::parse(path, line, e.to_string())
    })?;
    Ok(LoadedMap {
        grid: cells.grid(unknown),
        frame: Some(frame),
        unknown_cells: cells.unknown.blocked_count(),
    })
}

/// Loads a map from `path`, choosing the format by extension (case-insensitive):
/// `.png` (and `.pgm`/`.ppm`/`.pbm`) → [`png::read_png`], `.yaml`/`.yml` → [`ros::read_ros_map`],
/// `.map` → the MovingAI reader.
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// use lfdnav_core::{Cell, OccupancyGrid};
/// let mut g = OccupancyGrid::new(3, 2);
/// g.set_blocked(Cell::new(2, 1), true).unwrap();
/// let path = dir.path().join("m.png");
/// lfdnav_core::io::png::write_png(&path, &g).unwrap();
/// assert_eq!(lfdnav_core::io::load_map(&path).unwrap(), g);
/// assert!(lfdnav_core::io::load_map(dir.path().join("m.txt")).is_err());
/// ```
pub fn load_map(path: impl AsRef<Path>) -> Result<OccupancyGrid> {
    let path = path.as_ref();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "png" | "pgm" | "ppm" | "pbm" => png::read_png(path),
        "yaml" | "yml" => Ok(ros::read_ros_map(path)?.grid),
        "map" => movingai::read_map(path),
        _ => Err(Error::Invalid(format!(
            "{}: unknown map format {ext:?} (expected .png, .pgm, .map, .yaml or .yml)",
            path.display()
        ))),
    }
}

/// Writes `grid` to `path`, choosing the format by extension: `.png` → [`png::write_png`];
/// `.yaml`/`.yml` → [`ros::write_ros_map`] with the image beside it (`<stem>.png`), resolution 1
/// (one cell per metre), origin `[0, 0, 0]` and the default thresholds; `.map` → the MovingAI
/// writer.
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// use lfdnav_core::{Cell, OccupancyGrid};
/// use lfdnav_core::io::{load_map, write_map};
/// let mut g = OccupancyGrid::new(6, 4);
/// g.fill_rect(0, 0, 2, 0, true);
/// for name in ["a.png", "b.yaml", "c.map"] {
///     write_map(dir.path().join(name), &g).unwrap();
///     assert_eq!(load_map(dir.path().join(name)).unwrap(), g);
/// }
/// assert!(dir.path().join("b.png").exists());
/// ```
pub fn write_map(path: impl AsRef<Path>, grid: &OccupancyGrid) -> Result<()> {
    let path = path.as_ref();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "png" => png::write_png(path, grid),
        "yaml" | "yml" => {
            let stem = path.file_stem().unwrap_or_default();
            let mut image = std::path::PathBuf::from(stem);
            image.set_extension("png");
            let map = ros::RosMap { grid: grid.clone(), info: ros::RosMapInfo::new(image, 1.0, [0.0; 3]) };
            ros::write_ros_map(path, &map)
        }
        "map" => movingai::write_map(path, grid),
        _ => Err(Error::Invalid(format!(
            "{}: unknown map format {ext:?} (expected .png, .map, .yaml or .yml)",
            path.display()
        ))),
    }
}
