//! MovingAI grid benchmarks: `.map` files (read and write) and `.scen` scenario files (read).
//!
//! A `.map` file is a header — `type octile`, `height H`, `width W`, `map` — followed by `H` rows
//! of `W` characters. Row 0 is the top, cell `(x, y)` = (column, row). `.`, `G` and `S` are free;
//! `@`, `O`, `T` and `W` are blocked (swamp `S` is passable ground, water `W` is not passable from
//! normal ground, so it is an obstacle here). Any other character is an error naming
//! `file:line:column`; a row whose length or count disagrees with the header is an error naming
//! the line.
//!
//! A `.scen` file starts with a `version` line; every other non-empty line holds nine
//! tab-separated fields: bucket, map name, map width, map height, start x, start y, goal x,
//! goal y, optimal length (8-connected, √2 diagonals, no corner cutting).
//!
//! Reference: N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012,
//! <https://movingai.com/benchmarks/>.

use std::path::Path;

use crate::error::{Error, Result};
use crate::grid::{Cell, OccupancyGrid};

/// Whether a MovingAI terrain character is blocked (`Some(true)`), free (`Some(false)`) or not a
/// terrain character (`None`).
pub fn terrain_blocked(c: char) -> Option<bool> {
    match c {
        '.' | 'G' | 'S' => Some(false),
        '@' | 'O' | 'T' | 'W' => Some(true),
        _ => None,
    }
}

/// Parses the text of a `.map` file; `path` only names the file in errors.
///
/// ```
/// use lfdnav_core::{io::movingai::parse_map, Cell};
/// let text = "type octile\nheight 2\nwidth 3\nmap\n..@\nT.G\n";
/// let g = parse_map(text, "tiny.map".as_ref()).unwrap();
/// assert_eq!((g.width(), g.height()), (3, 2));
/// assert!(g.is_blocked(Cell::new(2, 0)) && g.is_blocked(Cell::new(0, 1)) && g.is_free(Cell::new(2, 1)));
/// let e = parse_map("type octile\nheight 1\nwidth 2\nmap\n.x\n", "bad.map".as_ref()).unwrap_err();
/// assert_eq!(e.to_string(), "bad.map:5:2: unknown terrain character 'x'");
/// ```
pub fn parse_map(text: &str, path: &Path) -> Result<OccupancyGrid> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)));
    let (mut width, mut height, mut kind) = (None, None, None);
    let mut last_line = 0;
    loop {
        let Some((no, line)) = lines.next() else {
            return Err(Error::parse(path, last_line, "header ends before the `map` line"));
        };
        last_line = no;
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if line == "map" {
            break;
        }
        let (key, value) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        let value = value.trim();
        let number =
            || -> Result<usize> {
                value.parse::<usize>().ok().filter(|&n| n > 0).ok_or_else(|| {
                    Error::parse(path, no, format!("{key} {value:?} is not a positive integer"))
                })
            };
        match key {
            "type" => kind = Some(value.to_string()),
            "height" => height = Some(number()?),
            "width" => width = Some(number()?),
            _ => return Err(Error::parse(path, no, format!("unknown header line {line:?}"))),
        }
    }
    if kind.as_deref() != Some("octile") {
        return Err(Error::parse(path, last_line, format!("map type {kind:?}, expected \"octile\"")));
    }
    let (Some(w), Some(h)) = (width, height) else {
        return Err(Error::parse(path, last_line, "header lacks `width` or `height`"));
    };
    OccupancyGrid::check_size(w, h).map_err(|e| Error::parse(path, last_line, e.to_string()))?;
    let mut cells = Vec::with_capacity(w * h);
    let mut rows = 0;
    for (no, line) in lines {
        if rows == h {
            if line.trim().is_empty() {
                continue;
            }
            return Err(Error::parse(path, no, format!("extra row: the header says height {h}")));
        }
        let mut n = 0;
        for (col, c) in line.chars().enumerate() {
            let b = terrain_blocked(c).ok_or_else(|| Error::ParseAt {
                path: path.to_path_buf(),
                line: no,
                column: col + 1,
                message: format!("unknown terrain character {c:?}"),
            })?;
            cells.push(b);
            n += 1;
        }
        if n != w {
            return Err(Error::parse(path, no, format!("row has {n} cells, the header says width {w}")));
        }
        rows += 1;
        last_line = no;
    }
    if rows != h {
        return Err(Error::parse(path, last_line, format!("{rows} rows, the header says height {h}")));
    }
    OccupancyGrid::from_cells(w, h, cells)
}

/// Reads a `.map` file.
pub fn read_map(path: &Path) -> Result<OccupancyGrid> {
    let text = crate::io::read_input_text(path, crate::io::MAX_TEXT_FILE_BYTES)?;
    parse_map(&text, path)
}

/// The `.map` text of `grid` (`.` free, `@` blocked).
///
/// ```
/// use lfdnav_core::{io::movingai::{format_map, parse_map}, Cell, OccupancyGrid};
/// let mut g = OccupancyGrid::new(3, 2);
/// g.set_blocked(Cell::new(1, 1), true).unwrap();
/// let text = format_map(&g);
/// assert_eq!(text, "type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n");
/// assert_eq!(parse_map(&text, "x.map".as_ref()).unwrap(), g);
/// ```
pub fn format_map(grid: &OccupancyGrid) -> String {
    let mut s = format!("type octile\nheight {}\nwidth {}\nmap\n", grid.height(), grid.width());
    for row in grid.cells().chunks(grid.width().max(1)) {
        s.extend(row.iter().map(|&b| if b { '@' } else { '.' }));
        s.push('\n');
    }
    s
}

/// Writes `grid` as a `.map` file through a temporary file in the same folder renamed into place.
pub fn write_map(path: &Path, grid: &OccupancyGrid) -> Result<()> {
    crate::io::atomic::write_bytes(path, format_map(grid).as_bytes())
}

/// One query of a `.scen` file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScenarioEntry {
    /// Bucket (usually `floor(optimal length / 4)`).
    pub bucket: u32,
    /// The map field as written (may be a path; match on its basename, see [`Self::map_name`]).
    pub map: String,
    /// Map width stated by the scenario.
    pub width: usize,
    /// Map height stated by the scenario.
    pub height: usize,
    /// Start cell.
    pub start: Cell,
    /// Goal cell.
    pub goal: Cell,
    /// Optimal path length (√2 diagonals, no corner cutting).
    pub optimal_length: f64,
}

impl ScenarioEntry {
    /// The basename of the map field (`maps/dao/arena.map` → `arena.map`).
    pub fn map_name(&self) -> &str {
        self.map.rsplit(['/', '\\']).next().unwrap_or(&self.map)
    }
}

/// Parses the text of a `.scen` file; `path` only names the file in errors.
///
/// ```
/// use lfdnav_core::{io::movingai::parse_scen, Cell};
/// let text = "version 1\n0\tmaps/dao/arena.map\t49\t49\t1\t11\t1\t12\t1\n";
/// let q = parse_scen(text, "a.scen".as_ref()).unwrap();
/// assert_eq!((q[0].start, q[0].goal, q[0].optimal_length), (Cell::new(1, 11), Cell::new(1, 12), 1.0));
/// assert_eq!(q[0].map_name(), "arena.map");
/// let e = parse_scen("version 1\n0\tm\t4\t4\t1\tx\t2\t2\t1\n", "a.scen".as_ref()).unwrap_err();
/// assert!(e.to_string().starts_with("a.scen:2: field 6 (start y)"));
/// ```
pub fn parse_scen(text: &str, path: &Path) -> Result<Vec<ScenarioEntry>> {
    const NAMES: [&str; 9] = [
        "bucket",
        "map",
        "map width",
        "map height",
        "start x",
        "start y",
        "goal x",
        "goal y",
        "optimal length",
    ];
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)));
    match lines.next() {
        Some((_, l)) if l.trim().starts_with("version") => {}
        _ => return Err(Error::parse(path, 1, "expected a `version` line")),
    }
    let mut out = Vec::new();
    for (no, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split('\t').collect();
        if f.len() != 9 {
            return Err(Error::parse(path, no, format!("{} tab-separated fields, expected 9", f.len())));
        }
        let bad = |i: usize| {
            Error::parse(path, no, format!("field {} ({}) = {:?} is invalid", i + 1, NAMES[i], f[i]))
        };
        let uint = |i: usize| f[i].trim().parse::<usize>().map_err(|_| bad(i));
        let coord = |i: usize| -> Result<i32> {
            f[i].trim().parse::<i32>().ok().filter(|&v| v >= 0).ok_or_else(|| bad(i))
        };
        let optimal_length =
            f[8].trim().parse::<f64>().ok().filter(|v| v.is_finite() && *v >= 0.0).ok_or_else(|| bad(8))?;
        out.push(ScenarioEntry {
            bucket: f[0].trim().parse::<u32>().map_err(|_| bad(0))?,
            map: f[1].to_string(),
            width: uint(2)?,
            height: uint(3)?,
            start: Cell::new(coord(4)?, coord(5)?),
            goal: Cell::new(coord(6)?, coord(7)?),
            optimal_length,
        });
    }
    Ok(out)
}

/// Reads a `.scen` file.
pub fn read_scen(path: &Path) -> Result<Vec<ScenarioEntry>> {
    let text = crate::io::read_input_text(path, crate::io::MAX_TEXT_FILE_BYTES)?;
    parse_scen(&text, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("t.map")
    }

    #[test]
    fn map_errors_name_the_line() {
        let e = parse_map("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", p()).unwrap_err();
        assert_eq!(e.to_string(), "t.map:6: row has 2 cells, the header says width 3");
        let e = parse_map("type octile\nheight 2\nwidth 3\nmap\n...\n", p()).unwrap_err();
        assert_eq!(e.to_string(), "t.map:5: 1 rows, the header says height 2");
        let e = parse_map("type octile\nheight 1\nwidth 3\nmap\n...\n@@@\n", p()).unwrap_err();
        assert_eq!(e.to_string(), "t.map:6: extra row: the header says height 1");
        let e = parse_map("type octile\nheight x\nwidth 3\nmap\n", p()).unwrap_err();
        assert!(e.to_string().starts_with("t.map:2:"), "{e}");
        let e = parse_map("type square\nheight 1\nwidth 1\nmap\n.\n", p()).unwrap_err();
        assert!(e.to_string().starts_with("t.map:4:"), "{e}");
        assert!(parse_map("type octile\nheight 1\n", p()).is_err());
        let e = parse_map("type octile\r\nheight 1\r\nwidth 2\r\nmap\r\n.W\r\n\r\n", p()).unwrap();
        assert!(e.is_blocked(Cell::new(1, 0)));
    }

    #[test]
    fn scen_errors_name_the_line() {
        assert!(parse_scen("0\tm\t1\t1\t0\t0\t0\t0\t0\n", p())
            .unwrap_err()
            .to_string()
            .starts_with("t.map:1:"));
        let e = parse_scen("version 1\n\n0\tm\t1\t1\t0\t0\t0\t0\n", p()).unwrap_err();
        assert_eq!(e.to_string(), "t.map:3: 8 tab-separated fields, expected 9");
        let e = parse_scen("version 1\n0\tm\t1\t1\t0\t0\t0\t0\tnan\n", p()).unwrap_err();
        assert!(e.to_string().contains("field 9 (optimal length)"), "{e}");
    }

    #[test]
    fn write_then_read() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("g.map");
        let mut g = OccupancyGrid::new(7, 4);
        g.fill_rect(1, 1, 3, 2, true);
        write_map(&path, &g).unwrap();
        assert_eq!(read_map(&path).unwrap(), g);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        assert!(read_map(&dir.path().join("missing.map")).is_err());
    }
}
