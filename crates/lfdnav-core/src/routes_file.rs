//! Routes files: CSV lists of start → goal queries, one per line, each on a named map.
//!
//! ```text
//! map,sx,sy,gx,gy,heading
//! easy_01.png,2,2,48,48,
//! easy_01.png,49,2,3,50,6
//! ```
//!
//! Columns are found by name in the header; `map`, `sx`, `sy`, `gx`, `gy` are required (or,
//! instead of the four cells, `sx_m`, `sy_m`, `gx_m`, `gy_m`: start and goal in metres in the
//! map frame of a map with a resolution, see [`crate::MapFrame`]; a file gives one or the
//! other, and its routes become cells when their maps are loaded, [`NumberedRoute::resolve`]),
//! `heading`
//! (0..7, see [`Heading`]) is optional and an empty value means the default start rule
//! (`Route::heading = None`). Other columns are ignored. `map` is a path relative to the routes
//! file's folder. The writer always writes the six columns above, `heading` empty for `None`.
//!
//! Errors name the file and the 1-based line: a missing column, a non-integer coordinate, a
//! heading out of range, and, in [`validate_route`], a start or goal that is off the map or an
//! obstacle, or a goal that cannot be reached from the start.

use std::path::Path;

use crate::components::Components;
use crate::error::{Error, Result};
use crate::frame::MapFrame;
use crate::grid::{Cell, OccupancyGrid};
use crate::io::atomic::write_bytes;
use crate::robot::Heading;
use crate::route::Route;

/// One line of a routes file: a route on the map named `map`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct RouteRecord {
    /// The map's path, relative to the routes file's folder (e.g. `easy_01.png`).
    pub map: String,
    /// Start, goal and optional start heading.
    pub route: Route,
}

impl RouteRecord {
    /// A record for `route` on `map`.
    pub fn new(map: impl Into<String>, route: Route) -> Self {
        RouteRecord { map: map.into(), route }
    }
}

/// A [`RouteRecord`] with the 1-based line it was read from, for error messages.
#[derive(Debug, Clone, PartialEq)]
pub struct NumberedRoute {
    /// 1-based line in the routes file.
    pub line: usize,
    /// The record. For a row in metres its start and goal are `(0, 0)` until
    /// [`NumberedRoute::resolve`] converts `metres`.
    pub record: RouteRecord,
    /// Start and goal `[sx, sy, gx, gy]` in metres in the map frame, for a file with the
    /// metric columns.
    pub metres: Option<[f64; 4]>,
}

impl NumberedRoute {
    /// Converts the metric start and goal (if any) to cells of the map with frame `frame`; a
    /// row in cells is unchanged. Errors naming `path` and the line when the row is in metres and
    /// the map has no frame.
    ///
    /// ```
    /// use lfdnav_core::{Cell, MapFrame};
    /// use lfdnav_core::routes_file::parse_routes;
    /// let mut rows = parse_routes(b"map,sx_m,sy_m,gx_m,gy_m\nm.yaml,0.26,0.74,1.0,0.0\n", "r.csv").unwrap();
    /// let frame = MapFrame::new(0.5, [0.0; 3], 4, 2).unwrap();
    /// rows[0].resolve(Some(&frame), "r.csv").unwrap();
    /// assert_eq!((rows[0].record.route.start, rows[0].record.route.goal), (Cell::new(0, 0), Cell::new(2, 1)));
    /// let err = rows[0].resolve(None, "r.csv").unwrap_err().to_string();
    /// assert!(err.starts_with("r.csv:2: the route is in metres (sx_m,sy_m,gx_m,gy_m) but map m.yaml has no resolution"), "{err}");
    /// ```
    pub fn resolve(&mut self, frame: Option<&MapFrame>, path: impl AsRef<Path>) -> Result<()> {
        let Some([sx, sy, gx, gy]) = self.metres else { return Ok(()) };
        let Some(frame) = frame else {
            return Err(Error::parse(
                path.as_ref(),
                self.line,
                format!(
                    "the route is in metres (sx_m,sy_m,gx_m,gy_m) but map {} has no resolution (use a ROS .yaml map, or cells sx,sy,gx,gy)",
                    self.record.map
                ),
            ));
        };
        let cell = |x, y| frame.to_cell(x, y).expect("finite metres, checked when parsed");
        self.record.route.start = cell(sx, sy);
        self.record.route.goal = cell(gx, gy);
        Ok(())
    }
}

/// The header the writer produces.
pub const ROUTES_HEADER: [&str; 6] = ["map", "sx", "sy", "gx", "gy", "heading"];

/// Reads a routes file.
/// A file in metres is an error here (its cells depend on the maps: load it with
/// [`crate::MapSet`], or resolve each row with [`NumberedRoute::resolve`]).
pub fn read_routes(path: impl AsRef<Path>) -> Result<Vec<RouteRecord>> {
    let path = path.as_ref();
    read_routes_numbered(path)?
        .into_iter()
        .map(|n| match n.metres {
            None => Ok(n.record),
            Some(_) => Err(Error::parse(
                path,
                n.line,
                "a route in metres needs its map's frame to become cells (load the routes with their maps)",
            )),
        })
        .collect()
}

/// Reads a routes file, keeping each record's line number.
pub fn read_routes_numbered(path: impl AsRef<Path>) -> Result<Vec<NumberedRoute>> {
    let path = path.as_ref();
    let bytes = crate::io::read_input(path, crate::io::MAX_TEXT_FILE_BYTES)?;
    parse_routes(&bytes, path)
}

/// Parses routes CSV held in memory; `path` names the source in errors.
///
/// ```
/// use lfdnav_core::routes_file::parse_routes;
/// let rows = parse_routes(b"gy,gx,map,sy,sx,note\n5,4,a.png,1,0,hi\n", "r.csv").unwrap();
/// assert_eq!((rows[0].line, rows[0].record.route.goal.x), (2, 4));
/// assert_eq!(rows[0].record.route.heading, None);
/// let err = parse_routes(b"map,sx,sy,gx,gy,heading\na.png,1,1,2,2,9\n", "r.csv").unwrap_err();
/// assert_eq!(err.to_string(), "r.csv:2: heading 9 is not in 0..7");
/// ```
pub fn parse_routes(bytes: &[u8], path: impl AsRef<Path>) -> Result<Vec<NumberedRoute>> {
    let path = path.as_ref();
    let csv_err = |e: csv::Error| {
        let line = e.position().map_or(0, |p| p.line() as usize);
        Error::parse(path, line, format!("bad CSV: {e}"))
    };
    let mut reader =
        csv::ReaderBuilder::new().has_headers(true).flexible(true).trim(csv::Trim::All).from_reader(bytes);
    let headers = reader.headers().map_err(csv_err)?.clone();
    let column = |name: &str| -> Result<usize> {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| Error::parse(path, 1, format!("missing column `{name}` in the header")))
    };
    let has = |name: &str| headers.iter().any(|h| h == name);
    let metric = has("sx_m") || has("sy_m") || has("gx_m") || has("gy_m");
    if metric && (has("sx") || has("sy") || has("gx") || has("gy")) {
        return Err(Error::parse(
            path,
            1,
            "the header gives both cells (sx,sy,gx,gy) and metres (sx_m,sy_m,gx_m,gy_m): keep one",
        ));
    }
    let names = if metric { ["sx_m", "sy_m", "gx_m", "gy_m"] } else { ["sx", "sy", "gx", "gy"] };
    let (map_c, sx_c, sy_c, gx_c, gy_c) =
        (column("map")?, column(names[0])?, column(names[1])?, column(names[2])?, column(names[3])?);
    let heading_c = headers.iter().position(|h| h == "heading");

    let mut out = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map_or(0, |p| p.line() as usize);
        let field = |c: usize, name: &str| -> Result<&str> {
            rec.get(c).ok_or_else(|| Error::parse(path, line, format!("missing value for `{name}`")))
        };
        let int = |c: usize, name: &str| -> Result<i32> {
            let s = field(c, name)?;
            s.parse::<i32>()
                .map_err(|_| Error::parse(path, line, format!("`{name}` must be an integer, got {s:?}")))
        };
        let map = field(map_c, "map")?;
        if map.is_empty() {
            return Err(Error::parse(path, line, "empty `map` value"));
        }
        let metre = |c: usize, name: &str| -> Result<f64> {
            let s = field(c, name)?;
            s.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                Error::parse(path, line, format!("`{name}` must be a number of metres, got {s:?}"))
            })
        };
        let (start, goal, metres) = if metric {
            let m = [metre(sx_c, "sx_m")?, metre(sy_c, "sy_m")?, metre(gx_c, "gx_m")?, metre(gy_c, "gy_m")?];
            (Cell::new(0, 0), Cell::new(0, 0), Some(m))
        } else {
            (
                Cell::new(int(sx_c, "sx")?, int(sy_c, "sy")?),
                Cell::new(int(gx_c, "gx")?, int(gy_c, "gy")?),
                None,
            )
        };
        let heading = match heading_c.and_then(|c| rec.get(c)) {
            None | Some("") => None,
            Some(s) => {
                let v: i64 = s.parse().map_err(|_| {
                    Error::parse(path, line, format!("`heading` must be an integer 0..7, got {s:?}"))
                })?;
                let h = u8::try_from(v).ok().and_then(Heading::new);
                Some(h.ok_or_else(|| Error::parse(path, line, format!("heading {v} is not in 0..7")))?)
            }
        };
        out.push(NumberedRoute {
            line,
            record: RouteRecord { map: map.to_string(), route: Route { start, goal, heading } },
            metres,
        });
    }
    Ok(out)
}

/// The CSV text of `records` (header [`ROUTES_HEADER`], `\n` line ends).
pub fn encode_routes(records: &[RouteRecord]) -> Result<Vec<u8>> {
    let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
    let enc = |e: csv::Error| Error::Invalid(format!("cannot encode routes: {e}"));
    w.write_record(ROUTES_HEADER).map_err(enc)?;
    for r in records {
        let Route { start, goal, heading } = r.route;
        let h = heading.map_or(String::new(), |h| h.index().to_string());
        w.write_record([
            r.map.as_str(),
            &start.x.to_string(),
            &start.y.to_string(),
            &goal.x.to_string(),
            &goal.y.to_string(),
            &h,
        ])
        .map_err(enc)?;
    }
    w.into_inner().map_err(|e| Error::Invalid(format!("cannot encode routes: {e}")))
}

/// Writes `records` to `path` (temporary file + rename).
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// use lfdnav_core::{Cell, Route};
/// use lfdnav_core::routes_file::{read_routes, write_routes, RouteRecord};
/// let recs = vec![RouteRecord::new("m.png", Route::new(Cell::new(2, 2), Cell::new(48, 48)))];
/// let p = dir.path().join("routes.csv");
/// write_routes(&p, &recs).unwrap();
/// assert_eq!(std::fs::read_to_string(&p).unwrap(), "map,sx,sy,gx,gy,heading\nm.png,2,2,48,48,\n");
/// assert_eq!(read_routes(&p).unwrap(), recs);
/// ```
pub fn write_routes(path: impl AsRef<Path>, records: &[RouteRecord]) -> Result<()> {
    write_bytes(path.as_ref(), &encode_routes(records)?)
}

/// Checks `route` against `grid`: start and goal inside the map and free, and the goal
/// reachable from the start by legal steps. Errors name `routes_path`, `line` and the cell.
///
/// ```
/// use lfdnav_core::{Cell, OccupancyGrid, Route};
/// use lfdnav_core::routes_file::validate_route;
/// let mut g = OccupancyGrid::new(5, 5);
/// g.fill_rect(2, 0, 2, 4, true); // a wall splits the map
/// let r = Route::new(Cell::new(0, 0), Cell::new(4, 4));
/// let err = validate_route(&g, &r, "routes.csv", 7).unwrap_err();
/// assert_eq!(err.to_string(), "routes.csv:7: goal (4, 4) cannot be reached from start (0, 0)");
/// ```
pub fn validate_route(
    grid: &OccupancyGrid,
    route: &Route,
    routes_path: impl AsRef<Path>,
    line: usize,
) -> Result<()> {
    validate_route_in(grid, &Components::of(grid), route, routes_path, line)
}

/// [`validate_route`] with the map's [`Components`] computed once, for checking many routes.
pub fn validate_route_in(
    grid: &OccupancyGrid,
    components: &Components,
    route: &Route,
    routes_path: impl AsRef<Path>,
    line: usize,
) -> Result<()> {
    let path = routes_path.as_ref();
    check_endpoint(grid, route.start, "start", path, line)?;
    check_endpoint(grid, route.goal, "goal", path, line)?;
    if !components.connected(route.start, route.goal) {
        return Err(Error::parse(
            path,
            line,
            format!("goal {} cannot be reached from start {}", route.goal, route.start),
        ));
    }
    Ok(())
}

fn check_endpoint(grid: &OccupancyGrid, cell: Cell, what: &str, path: &Path, line: usize) -> Result<()> {
    if !grid.contains(cell) {
        return Err(Error::parse(
            path,
            line,
            format!("{what} {cell} is outside the {}x{} map", grid.width(), grid.height()),
        ));
    }
    if grid.is_blocked(cell) {
        return Err(Error::parse(path, line, format!("{what} {cell} is an obstacle")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn err(text: &str) -> String {
        parse_routes(text.as_bytes(), "maps/routes.csv").unwrap_err().to_string()
    }

    #[test]
    fn bad_rows_name_file_and_line() {
        assert_eq!(err("map,sx,sy,gx\na,1,2,3\n"), "maps/routes.csv:1: missing column `gy` in the header");
        assert_eq!(
            err("map,sx,sy,gx,gy\na,1,2,3,4\na,1,x,3,4\n"),
            "maps/routes.csv:3: `sy` must be an integer, got \"x\""
        );
        assert_eq!(
            err("map,sx,sy,gx,gy,heading\na,1,2,3,4,-1\n"),
            "maps/routes.csv:2: heading -1 is not in 0..7"
        );
        assert_eq!(
            err("map,sx,sy,gx,gy,heading\na,1,2,3,4,8\n"),
            "maps/routes.csv:2: heading 8 is not in 0..7"
        );
        assert_eq!(err("map,sx,sy,gx,gy\na,1,2,3\n"), "maps/routes.csv:2: missing value for `gy`");
        assert!(err("map,sx,sy,gx,gy\n,1,2,3,4\n").starts_with("maps/routes.csv:2: empty `map`"));
    }

    #[test]
    fn headings_and_extra_columns() {
        let rows = parse_routes(b"map,sx,sy,gx,gy,heading,len\na.png,1,2,3,4,7,9.5\nb.png,0,0,1,1,,\n", "r")
            .unwrap();
        assert_eq!(rows[0].record.route.heading, Heading::new(7));
        assert_eq!(rows[1].record.route.heading, None);
        assert_eq!(rows[1].line, 3);
    }

    #[test]
    fn validation_errors_name_line_and_cell() {
        let mut g = OccupancyGrid::new(6, 6);
        g.set_blocked(Cell::new(1, 1), true).unwrap();
        let r = Route::new(Cell::new(1, 1), Cell::new(4, 4));
        assert_eq!(
            validate_route(&g, &r, "r.csv", 3).unwrap_err().to_string(),
            "r.csv:3: start (1, 1) is an obstacle"
        );
        let r = Route::new(Cell::new(0, 0), Cell::new(6, 4));
        assert_eq!(
            validate_route(&g, &r, "r.csv", 4).unwrap_err().to_string(),
            "r.csv:4: goal (6, 4) is outside the 6x6 map"
        );
        assert!(validate_route(&g, &Route::new(Cell::new(0, 0), Cell::new(5, 5)), "r.csv", 5).is_ok());
    }

    fn record() -> impl Strategy<Value = RouteRecord> {
        ("[a-z_]{1,8}\\.png", -5i32..60, -5i32..60, -5i32..60, -5i32..60, proptest::option::of(0u8..8))
            .prop_map(|(map, sx, sy, gx, gy, h)| RouteRecord {
                map,
                route: Route {
                    start: Cell::new(sx, sy),
                    goal: Cell::new(gx, gy),
                    heading: h.and_then(Heading::new),
                },
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn routes_round_trip(recs in proptest::collection::vec(record(), 0..12)) {
            let bytes = encode_routes(&recs).unwrap();
            let back: Vec<RouteRecord> = parse_routes(&bytes, "p.csv").unwrap().into_iter().map(|n| n.record).collect();
            prop_assert_eq!(back, recs);
        }
    }
}
