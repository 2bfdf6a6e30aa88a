//! Map file formats, one module per format, each a parse + write pair.
//!
//! * [`png`]: greyscale (or any colour) images, one pixel per cell, luma < 128 = obstacle.
//! * [`ros`]: ROS `map_server` maps (a YAML file beside an image).
//! * [`movingai`]: MovingAI `.map` grids and `.scen` scenario files.
//!
//! [`load_map`] and [`write_map`] pick the format by file extension. Every writer in this crate goes through
//! [`write_atomically`]: the bytes go to a temporary file in the destination folder, which is then
//! renamed over the destination, so a reader never sees a half-written file.

pub mod movingai;
pub mod png;
pub mod ros;

use std::path::Path;

use crate::error::{Error, Result};
use crate::grid::OccupancyGrid;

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

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
///
/// The temporary name is `.<file name>.tmp-<process id>`; it is removed again if writing fails.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let name =
        path.file_name().ok_or_else(|| Error::Invalid(format!("{}: not a file path", path.display())))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    if let Err(e) = std::fs::write(&tmp, bytes) {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomically(&p, b"one").unwrap();
        write_atomically(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn atomic_write_into_missing_folder_names_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("no/such/a.txt");
        let msg = write_atomically(&p, b"x").unwrap_err().to_string();
        assert!(msg.contains("no/such/a.txt"), "{msg}");
    }
}
