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
//! # Pixel semantics (as `map_server`)
//! The pixel value `v` is the mean of its colour channels (alpha excluded). With `negate: 0` the
//! occupancy is `p = (255 − v) / 255`, with `negate: 1` it is `p = v / 255`. Then
//! * `trinary`: `p > occupied_thresh` → occupied, `p < free_thresh` → free, otherwise unknown;
//! * `scale`: as trinary, except that a pixel with alpha < 255 is unknown; the in-between values,
//!   which ROS keeps as graded occupancy, are obstacles here;
//! * `raw`: the (negated if asked) value is itself the ROS cell value: `0..=100` is an occupancy
//!   percentage judged with the thresholds as `p = v / 100`, anything above 100 is unknown.
//!
//! Our grid is binary: **unknown counts as obstacle**, like the outside of the map.
//!
//! # Coordinates
//! Our grid row 0 is the image's **top** row (the first row stored in the file); column `x` is the
//! image column. ROS's `OccupancyGrid` flips the image vertically: its row `j = H − 1 − y`, so its
//! row 0 is the image's bottom row, and `origin` is the world pose of the bottom-left corner of
//! that bottom-left cell. With resolution `r` and origin `(ox, oy, θ)`, the centre of our cell
//! `(x, y)` lies at
//!
//! ```text
//! u = (x + 0.5)·r,   v = (H − y − 0.5)·r              (in the map's own frame)
//! world = (ox + u·cos θ − v·sin θ,  oy + u·sin θ + v·cos θ)
//! ```
//!
//! [`RosMapInfo::cell_to_world`] and [`RosMapInfo::world_to_cell`] implement this and its inverse.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::grid::{Cell, OccupancyGrid};
use crate::io::{png, write_atomically};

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

    /// The world coordinates of the centre of our cell `cell` on a map `height` cells tall.
    ///
    /// ```
    /// use lfdnav_core::Cell;
    /// use lfdnav_core::io::ros::RosMapInfo;
    /// let info = RosMapInfo::new("m.png", 0.5, [10.0, 20.0, 0.0]);
    /// // Bottom-left cell of a 4-row map: row 3 in our top-left convention.
    /// assert_eq!(info.cell_to_world(Cell::new(0, 3), 4), (10.25, 20.25));
    /// assert_eq!(info.cell_to_world(Cell::new(1, 0), 4), (10.75, 21.75));
    /// assert_eq!(info.world_to_cell(10.75, 21.75, 4), Some(Cell::new(1, 0)));
    /// assert_eq!(info.world_to_cell(f64::NAN, 0.0, 4), None);
    /// ```
    pub fn cell_to_world(&self, cell: Cell, height: usize) -> (f64, f64) {
        let r = self.resolution;
        let u = (cell.x as f64 + 0.5) * r;
        let v = (height as f64 - cell.y as f64 - 0.5) * r;
        let (s, c) = self.origin[2].sin_cos();
        (self.origin[0] + u * c - v * s, self.origin[1] + u * s + v * c)
    }

    /// Our cell containing world point `(wx, wy)` on a map `height` cells tall; it may lie
    /// outside the map (check with [`OccupancyGrid::contains`]). `None` for a non-finite point.
    pub fn world_to_cell(&self, wx: f64, wy: f64, height: usize) -> Option<Cell> {
        if !(wx.is_finite() && wy.is_finite()) {
            return None;
        }
        let (dx, dy) = (wx - self.origin[0], wy - self.origin[1]);
        let (s, c) = self.origin[2].sin_cos();
        let (u, v) = (dx * c + dy * s, -dx * s + dy * c);
        let col = (u / self.resolution).floor();
        let ros_row = (v / self.resolution).floor();
        let row = height as f64 - 1.0 - ros_row;
        Some(Cell::new(clamp_i32(col), clamp_i32(row)))
    }

    /// Whether a pixel (mean colour `v`, alpha `alpha`) is an obstacle under these settings.
    pub fn pixel_is_obstacle(&self, v: f64, alpha: u8) -> bool {
        let v = if self.negate { 255.0 - v } else { v };
        let p = match self.mode {
            RosMode::Raw => {
                let raw = v.round();
                if raw > 100.0 {
                    return true;
                }
                raw / 100.0
            }
            RosMode::Scale if alpha < 255 => return true,
            RosMode::Trinary | RosMode::Scale => (255.0 - v) / 255.0,
        };
        // Occupied (p > occupied) and unknown (free <= p <= occupied) are both obstacles.
        p >= self.free_thresh
    }
}

fn clamp_i32(v: f64) -> i32 {
    v.clamp(i32::MIN as f64, i32::MAX as f64) as i32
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

/// Keys of a flat YAML file with the line each was on.
type YamlKeys = BTreeMap<String, (usize, Value)>;

#[derive(Debug)]
enum Value {
    Scalar(String),
    List(Vec<String>),
}

/// Parses the YAML text of a `map_server` map; `path` names the file in errors. Does not read
/// the image.
///
/// ```
/// use lfdnav_core::io::ros::{parse_ros_yaml, RosMode};
/// let info = parse_ros_yaml(b"image: a.png\nresolution: 0.1\norigin: [1, 2, 0]\nmode: raw\n", "a.yaml").unwrap();
/// assert_eq!((info.resolution, info.origin, info.mode), (0.1, [1.0, 2.0, 0.0], RosMode::Raw));
/// let err = parse_ros_yaml(b"resolution: 0.1\n", "b.yaml").unwrap_err();
/// assert_eq!(err.to_string(), "b.yaml:1: missing key `image`");
/// ```
pub fn parse_ros_yaml(text: &[u8], path: impl AsRef<Path>) -> Result<RosMapInfo> {
    let path = path.as_ref();
    let (keys, last_line) = parse_flat_yaml(text, path)?;
    let err = |line: usize, msg: String| Error::parse(path, line, msg);
    let scalar = |key: &str| -> Result<Option<(usize, &str)>> {
        match keys.get(key) {
            None => Ok(None),
            Some((line, Value::Scalar(s))) => Ok(Some((*line, s.as_str()))),
            Some((line, Value::List(_))) => Err(err(*line, format!("`{key}` must be a single value"))),
        }
    };
    let number = |key: &str| -> Result<Option<(usize, f64)>> {
        match scalar(key)? {
            None => Ok(None),
            Some((line, s)) => match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some((line, v))),
                _ => Err(err(line, format!("`{key}` must be a finite number, got {s:?}"))),
            },
        }
    };

    let (_, image) = scalar("image")?.ok_or_else(|| err(last_line, "missing key `image`".to_string()))?;
    if image.is_empty() {
        return Err(err(keys["image"].0, "`image` is empty".into()));
    }
    let (res_line, resolution) =
        number("resolution")?.ok_or_else(|| err(last_line, "missing key `resolution`".to_string()))?;
    if resolution <= 0.0 {
        return Err(err(res_line, format!("`resolution` must be positive, got {resolution}")));
    }
    let origin = match keys.get("origin") {
        None => [0.0; 3],
        Some((line, Value::Scalar(_))) => {
            return Err(err(*line, "`origin` must be a list [x, y, yaw]".into()))
        }
        Some((line, Value::List(items))) => {
            if items.len() != 3 {
                return Err(err(
                    *line,
                    format!("`origin` must have 3 numbers [x, y, yaw], got {}", items.len()),
                ));
            }
            let mut o = [0.0; 3];
            for (slot, item) in o.iter_mut().zip(items) {
                *slot = match item.parse::<f64>() {
                    Ok(v) if v.is_finite() => v,
                    _ => return Err(err(*line, format!("`origin` entry {item:?} is not a finite number"))),
                };
            }
            o
        }
    };
    let negate = match scalar("negate")? {
        None => false,
        Some((_, "0" | "false" | "False" | "FALSE")) => false,
        Some((_, "1" | "true" | "True" | "TRUE")) => true,
        Some((line, other)) => return Err(err(line, format!("`negate` must be 0 or 1, got {other:?}"))),
    };
    let thresh = |key: &str, default: f64| -> Result<(usize, f64)> {
        let (line, v) = number(key)?.unwrap_or((last_line, default));
        if !(0.0..=1.0).contains(&v) {
            return Err(err(line, format!("`{key}` must be in [0, 1], got {v}")));
        }
        Ok((line, v))
    };
    let (_, occupied_thresh) = thresh("occupied_thresh", DEFAULT_OCCUPIED_THRESH)?;
    let (free_line, free_thresh) = thresh("free_thresh", DEFAULT_FREE_THRESH)?;
    if free_thresh >= occupied_thresh {
        return Err(err(
            free_line,
            format!("`free_thresh` ({free_thresh}) must be below `occupied_thresh` ({occupied_thresh})"),
        ));
    }
    let mode = match scalar("mode")? {
        None => RosMode::Trinary,
        Some((_, "trinary")) => RosMode::Trinary,
        Some((_, "scale")) => RosMode::Scale,
        Some((_, "raw")) => RosMode::Raw,
        Some((line, other)) => {
            return Err(err(line, format!("`mode` must be trinary, scale or raw, got {other:?}")))
        }
    };
    Ok(RosMapInfo {
        image: PathBuf::from(image),
        resolution,
        origin,
        negate,
        occupied_thresh,
        free_thresh,
        mode,
    })
}

/// Splits the flat YAML into keys with their line numbers; also returns the last line number
/// (at least 1), used for "missing key" errors.
fn parse_flat_yaml(text: &[u8], path: &Path) -> Result<(YamlKeys, usize)> {
    let text = std::str::from_utf8(text).map_err(|e| {
        let line = 1 + text[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
        Error::parse(path, line, "not valid UTF-8")
    })?;
    let mut keys = YamlKeys::new();
    let mut open_block: Option<String> = None; // a key whose value is an indented `- item` list
    let mut last_line = 1;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        last_line = line_no;
        let line = strip_comment(raw);
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed == "---" || trimmed == "..." {
            continue;
        }
        if let Some(item) = trimmed.strip_prefix("- ").or(if trimmed == "-" { Some("") } else { None }) {
            let Some(key) = &open_block else {
                return Err(Error::parse(path, line_no, "list item outside a list"));
            };
            if let Some((_, Value::List(items))) = keys.get_mut(key) {
                items.push(unquote(item.trim()).to_string());
            }
            continue;
        }
        if line.starts_with([' ', '\t']) {
            return Err(Error::parse(path, line_no, "nested mappings are not supported in a map YAML"));
        }
        open_block = None;
        let Some((key, value)) = split_key(trimmed) else {
            return Err(Error::parse(path, line_no, format!("expected `key: value`, got {trimmed:?}")));
        };
        let key = unquote(key.trim()).to_string();
        let value = value.trim();
        let parsed = if value.is_empty() {
            open_block = Some(key.clone());
            Value::List(Vec::new())
        } else if let Some(inner) = value.strip_prefix('[') {
            let Some(inner) = inner.strip_suffix(']') else {
                return Err(Error::parse(
                    path,
                    line_no,
                    "unterminated `[` list (lists must fit on one line)",
                ));
            };
            let items: Vec<String> = if inner.trim().is_empty() {
                Vec::new()
            } else {
                inner.split(',').map(|s| unquote(s.trim()).to_string()).collect()
            };
            Value::List(items)
        } else {
            Value::Scalar(unquote(value).to_string())
        };
        if keys.contains_key(&key) {
            return Err(Error::parse(path, line_no, format!("duplicate key `{key}`")));
        }
        keys.insert(key, (line_no, parsed));
    }
    Ok((keys, last_line))
}

/// Removes a `#` comment (a `#` at the start or after whitespace, outside quotes).
fn strip_comment(line: &str) -> &str {
    let mut quote: Option<char> = None;
    let mut prev_space = true;
    for (i, ch) in line.char_indices() {
        match quote {
            Some(q) if ch == q => quote = None,
            Some(_) => {}
            None if ch == '"' || ch == '\'' => quote = Some(ch),
            None if ch == '#' && prev_space => return &line[..i],
            None => {}
        }
        prev_space = ch.is_whitespace();
    }
    line
}

/// Splits at the first `:` followed by a space or the end of the line, outside quotes.
fn split_key(line: &str) -> Option<(&str, &str)> {
    let bytes = line.as_bytes();
    let mut quote: Option<u8> = None;
    for (i, &b) in bytes.iter().enumerate() {
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None if b == b'"' || b == b'\'' => quote = Some(b),
            None if b == b':' && (i + 1 == bytes.len() || bytes[i + 1] == b' ' || bytes[i + 1] == b'\t') => {
                return Some((&line[..i], &line[i + 1..]));
            }
            None => {}
        }
    }
    None
}

fn unquote(s: &str) -> &str {
    for q in ['"', '\''] {
        if s.len() >= 2 && s.starts_with(q) && s.ends_with(q) {
            return &s[1..s.len() - 1];
        }
    }
    s
}

/// Reads a ROS map: the YAML at `yaml_path` and the image it names.
///
/// Errors name the YAML file and line (missing key, bad value, image file missing) or the image
/// file (undecodable image).
pub fn read_ros_map(yaml_path: impl AsRef<Path>) -> Result<RosMap> {
    let yaml_path = yaml_path.as_ref();
    let text = std::fs::read(yaml_path).map_err(|e| Error::io(yaml_path, e))?;
    let info = parse_ros_yaml(&text, yaml_path)?;
    let image_path = yaml_path.parent().unwrap_or(Path::new("")).join(&info.image);
    let bytes = std::fs::read(&image_path).map_err(|e| {
        let (keys, _) = parse_flat_yaml(&text, yaml_path).unwrap_or_default();
        let line = keys.get("image").map_or(0, |(l, _)| *l);
        Error::parse(yaml_path, line, format!("cannot read image file {}: {e}", image_path.display()))
    })?;
    let img = png::decode(&bytes, &image_path)?;
    let grid = grid_from_image(&img, &info)?;
    Ok(RosMap { grid, info })
}

/// Converts a decoded image to a grid with `map_server`'s semantics (see the module docs).
pub fn grid_from_image(img: &image::DynamicImage, info: &RosMapInfo) -> Result<OccupancyGrid> {
    let has_alpha = img.color().has_alpha();
    let rgba = img.to_rgba8();
    let channels = if img.color().has_color() { 3.0 } else { 1.0 };
    let blocked = rgba
        .pixels()
        .map(|p| {
            let [r, g, b, a] = p.0;
            let v = if channels == 3.0 { (r as f64 + g as f64 + b as f64) / 3.0 } else { r as f64 };
            info.pixel_is_obstacle(v, if has_alpha { a } else { 255 })
        })
        .collect();
    OccupancyGrid::from_cells(rgba.width() as usize, rgba.height() as usize, blocked)
}

/// Writes `map` as a YAML file at `yaml_path` and its image at `map.info.image` (relative to
/// the YAML's folder), both through a temporary file and a rename.
///
/// The image is an 8-bit grey PNG whose pixel values read back as `map.grid` under `map.info`
/// (black obstacles / white free for `negate: 0` trinary or scale; raw values 100 / 0 for `raw`).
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
    let yaml_path = yaml_path.as_ref();
    let info = &map.info;
    let ext = info.image.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !ext.eq_ignore_ascii_case("png") {
        return Err(Error::Invalid(format!("{}: the image must be a .png file", info.image.display())));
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
    let (obstacle, free) = match info.mode {
        RosMode::Raw => (100u8, 0u8),
        RosMode::Trinary | RosMode::Scale => (0, 255),
    };
    let pixels: Vec<u8> = map
        .grid
        .cells()
        .iter()
        .map(|&b| {
            let v = if b { obstacle } else { free };
            if info.negate {
                255 - v
            } else {
                v
            }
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
    let image_path = yaml_path.parent().unwrap_or(Path::new("")).join(&info.image);
    write_atomically(&image_path, &png::encode_grey(&pixels, map.grid.width(), map.grid.height())?)?;
    write_atomically(yaml_path, yaml.as_bytes())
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

    #[test]
    fn world_conversion_inverts_with_rotation() {
        let i = RosMapInfo::new("m.png", 0.05, [3.0, -1.0, 0.7]);
        for y in 0..6 {
            for x in 0..6 {
                let (wx, wy) = i.cell_to_world(Cell::new(x, y), 6);
                assert_eq!(i.world_to_cell(wx, wy, 6), Some(Cell::new(x, y)));
            }
        }
        // Without rotation, our row 0 (image top) is the highest world y.
        let flat = RosMapInfo::new("m.png", 1.0, [0.0; 3]);
        assert!(flat.cell_to_world(Cell::new(0, 0), 6).1 > flat.cell_to_world(Cell::new(0, 5), 6).1);
    }
}
