//! [`MapSet`]: maps and the routes to drive on them, loaded from a folder and validated.
//!
//! A folder holds a `routes.csv` (see [`crate::routes_file`]) and the maps it names, by paths relative
//! to the folder, in any format [`crate::io::load_map`] reads. Each map is loaded once and shared
//! by all its routes; maps keep the order in which the routes file first names them, routes keep
//! the file's order. Every route is checked against its map when the set is built.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::components::Components;
use crate::error::{Error, Result};
use crate::frame::MapFrame;
use crate::grid::OccupancyGrid;
use crate::robotmap::{MapOptions, RobotMap};
use crate::route::Route;
use crate::routes_file::{read_routes_numbered, validate_route_in, RouteRecord};

/// A named map of a [`MapSet`].
#[derive(Debug, Clone, PartialEq)]
pub struct NamedMap {
    /// The name as written in the routes file (a relative path such as `easy_01.png`).
    pub name: String,
    /// The grid, shared by the set's routes.
    pub grid: Arc<OccupancyGrid>,
    /// The metric frame, for a map with a resolution (ROS maps).
    pub frame: Option<MapFrame>,
    /// The robot's radius on this map, in cells (0: the point robot).
    pub robot_radius: f64,
}

/// A route of a [`MapSet`], pointing at its map by index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MapRoute {
    /// Index into [`MapSet::maps`].
    pub map: usize,
    /// Start, goal and optional heading.
    pub route: Route,
}

/// Maps with validated routes.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSet {
    maps: Vec<NamedMap>,
    routes: Vec<MapRoute>,
}

/// The routes file [`MapSet::load`] looks for in a folder.
pub const ROUTES_FILE: &str = "routes.csv";

impl MapSet {
    /// Loads `dir/routes.csv` and the maps it names.
    ///
    /// ```
    /// # let dir = tempfile::tempdir().unwrap();
    /// use lfdnav_core::{Cell, OccupancyGrid, Route, MapSet};
    /// use lfdnav_core::routes_file::{write_routes, RouteRecord};
    /// lfdnav_core::io::png::write_png(dir.path().join("a.png"), &OccupancyGrid::new(10, 10)).unwrap();
    /// let r = Route::new(Cell::new(0, 0), Cell::new(9, 9));
    /// write_routes(dir.path().join("routes.csv"), &[RouteRecord::new("a.png", r), RouteRecord::new("a.png", r)]).unwrap();
    /// let set = MapSet::load(dir.path()).unwrap();
    /// assert_eq!((set.maps().len(), set.routes().len()), (1, 2));
    /// assert_eq!(set.map_of(&set.routes()[1]).name, "a.png");
    /// ```
    pub fn load(dir: impl AsRef<Path>) -> Result<MapSet> {
        Self::load_routes_file(dir.as_ref().join(ROUTES_FILE))
    }

    /// Loads the routes file `routes_path` and the maps it names (relative to its folder).
    /// Errors name the routes file and line for a bad route, the map file for a bad map.
    pub fn load_routes_file(routes_path: impl AsRef<Path>) -> Result<MapSet> {
        Self::load_routes_file_with(routes_path, &MapOptions::default())
    }

    /// Errors unless `dir` is a folder (a map set is a folder holding `routes.csv`): an existing
    /// file is named as a file, not as a missing folder.
    ///
    /// ```
    /// # let dir = tempfile::tempdir().unwrap();
    /// use lfdnav_core::MapSet;
    /// let file = dir.path().join("a.png");
    /// std::fs::write(&file, b"").unwrap();
    /// assert!(MapSet::check_folder(dir.path()).is_ok());
    /// assert!(MapSet::check_folder(&file).unwrap_err().to_string().ends_with("a file, not a folder"));
    /// assert!(MapSet::check_folder(dir.path().join("none")).unwrap_err().to_string().ends_with("no such folder"));
    /// ```
    pub fn check_folder(dir: impl AsRef<Path>) -> Result<()> {
        let dir = dir.as_ref();
        if dir.is_dir() {
            return Ok(());
        }
        let (kind, what) = if dir.exists() {
            (std::io::ErrorKind::NotADirectory, "a file, not a folder")
        } else {
            (std::io::ErrorKind::NotFound, "no such folder")
        };
        Err(Error::io(dir, std::io::Error::new(kind, what)))
    }

    /// [`MapSet::load`] for a robot of a size and with unknown cells as `options` say.
    pub fn load_with(dir: impl AsRef<Path>, options: &MapOptions) -> Result<MapSet> {
        Self::load_routes_file_with(dir.as_ref().join(ROUTES_FILE), options)
    }

    /// [`MapSet::load_routes_file`] with `options`: every route is checked against the
    /// configuration space of its map (start and goal must be more than the robot radius from
    /// every obstacle, and connected there); routes in metres become cells of their map's frame.
    /// Errors name the routes file and line, or the map file (a radius in metres on a map without
    /// a resolution, a radius that blocks every cell).
    ///
    /// ```
    /// # let dir = tempfile::tempdir().unwrap();
    /// use lfdnav_core::{Cell, Length, OccupancyGrid, MapSet};
    /// use lfdnav_core::robotmap::MapOptions;
    /// let mut g = OccupancyGrid::new(10, 10);
    /// g.fill_rect(5, 0, 5, 6, true);
    /// lfdnav_core::io::png::write_png(dir.path().join("a.png"), &g).unwrap();
    /// std::fs::write(dir.path().join("routes.csv"), "map,sx,sy,gx,gy\na.png,3,2,8,2\n").unwrap();
    /// assert!(MapSet::load(dir.path()).is_ok());
    /// let fat = MapOptions { robot_radius: Length::Cells(2.0), ..MapOptions::default() };
    /// let err = MapSet::load_with(dir.path(), &fat).unwrap_err().to_string();
    /// assert!(err.ends_with("routes.csv:2: start (3, 2) is within the robot radius (2 cells) of an obstacle or the map's edge on map a.png"), "{err}");
    /// ```
    pub fn load_routes_file_with(routes_path: impl AsRef<Path>, options: &MapOptions) -> Result<MapSet> {
        let routes_path = routes_path.as_ref();
        let dir = routes_path.parent().unwrap_or(Path::new(""));
        let rows = read_routes_numbered(routes_path)?;
        let mut index: HashMap<String, usize> = HashMap::new();
        let mut maps: Vec<NamedMap> = Vec::new();
        let mut spaces: Vec<RobotMap> = Vec::new();
        let mut components: Vec<Components> = Vec::new();
        let mut routes = Vec::with_capacity(rows.len());
        for mut row in rows {
            let map = match index.get(&row.record.map) {
                Some(&i) => i,
                None => {
                    let path: PathBuf = dir.join(&row.record.map);
                    let loaded = RobotMap::load(&path, options).map_err(|e| match e {
                        Error::Io { error, .. } if error.kind() == std::io::ErrorKind::NotFound => {
                            Error::parse(
                                routes_path,
                                row.line,
                                format!("map file {} not found", path.display()),
                            )
                        }
                        other => other,
                    })?;
                    components.push(Components::of(&loaded.space));
                    maps.push(NamedMap {
                        name: row.record.map.clone(),
                        grid: Arc::new(loaded.map.clone()),
                        frame: loaded.frame,
                        robot_radius: loaded.robot_radius,
                    });
                    spaces.push(loaded);
                    index.insert(row.record.map.clone(), maps.len() - 1);
                    maps.len() - 1
                }
            };
            row.resolve(maps[map].frame.as_ref(), routes_path)?;
            let route = &row.record.route;
            let problem = [(route.start, "start"), (route.goal, "goal")]
                .into_iter()
                .find_map(|(cell, what)| spaces[map].endpoint_problem(cell, what));
            match problem {
                Some(message) => Err(Error::parse(routes_path, row.line, message)),
                None => validate_route_in(&spaces[map].space, &components[map], route, routes_path, row.line),
            }
            .map_err(|e| annotate_map(e, &row.record.map))?;
            routes.push(MapRoute { map, route: row.record.route });
        }
        Ok(MapSet { maps, routes })
    }

    /// A set from maps held in memory and routes naming them; every route is validated (errors
    /// say `<memory>` and the route's 1-based position in `routes`). Map names must be unique.
    ///
    /// ```
    /// use lfdnav_core::{Cell, OccupancyGrid, Route, MapSet};
    /// use lfdnav_core::routes_file::RouteRecord;
    /// let maps = vec![("open".to_string(), OccupancyGrid::new(8, 8))];
    /// let ok = MapSet::from_parts(maps.clone(), vec![RouteRecord::new("open", Route::new(Cell::new(0, 0), Cell::new(7, 7)))]);
    /// assert!(ok.is_ok());
    /// let bad = MapSet::from_parts(maps, vec![RouteRecord::new("open", Route::new(Cell::new(0, 0), Cell::new(8, 7)))]);
    /// assert!(bad.unwrap_err().to_string().contains("goal (8, 7) is outside"));
    /// ```
    pub fn from_parts(maps: Vec<(String, OccupancyGrid)>, routes: Vec<RouteRecord>) -> Result<MapSet> {
        let mut index: HashMap<String, usize> = HashMap::new();
        let mut named = Vec::with_capacity(maps.len());
        let mut components = Vec::with_capacity(maps.len());
        for (name, grid) in maps {
            if index.insert(name.clone(), named.len()).is_some() {
                return Err(Error::Invalid(format!("map name {name:?} given twice")));
            }
            components.push(Components::of(&grid));
            named.push(NamedMap { name, grid: Arc::new(grid), frame: None, robot_radius: 0.0 });
        }
        let mut out = Vec::with_capacity(routes.len());
        for (i, rec) in routes.into_iter().enumerate() {
            let Some(&map) = index.get(&rec.map) else {
                return Err(Error::parse(
                    "<memory>",
                    i + 1,
                    format!("route names unknown map {:?}", rec.map),
                ));
            };
            validate_route_in(&named[map].grid, &components[map], &rec.route, "<memory>", i + 1)
                .map_err(|e| annotate_map(e, &rec.map))?;
            out.push(MapRoute { map, route: rec.route });
        }
        Ok(MapSet { maps: named, routes: out })
    }

    /// This set for a robot of `radius` cells on every map: each route's start and goal must be
    /// in the configuration space ([`crate::clearance`]) and joined there (errors say `<memory>`
    /// and the route's 1-based position). 0 is the point robot.
    ///
    /// ```
    /// use lfdnav_core::{Cell, OccupancyGrid, Route, MapSet};
    /// use lfdnav_core::routes_file::RouteRecord;
    /// let maps = vec![("open".to_string(), OccupancyGrid::new(9, 9))];
    /// let route = |x| vec![RouteRecord::new("open", Route::new(Cell::new(x, 4), Cell::new(6, 4)))];
    /// let set = MapSet::from_parts(maps.clone(), route(2)).unwrap().with_robot_radius(2.0).unwrap();
    /// assert_eq!(set.maps()[0].robot_radius, 2.0);
    /// let e = MapSet::from_parts(maps, route(1)).unwrap().with_robot_radius(2.0).unwrap_err();
    /// assert!(e.to_string().contains("start (1, 4)"), "{e}");
    /// ```
    pub fn with_robot_radius(mut self, radius: f64) -> Result<MapSet> {
        if radius == 0.0 {
            for m in &mut self.maps {
                m.robot_radius = 0.0;
            }
            return Ok(self);
        }
        for (i, m) in self.maps.iter_mut().enumerate() {
            let space = crate::clearance::configuration_space(&m.grid, radius, &m.name)?;
            let components = Components::of(&space);
            for (k, r) in self.routes.iter().enumerate().filter(|(_, r)| r.map == i) {
                validate_route_in(&space, &components, &r.route, "<memory>", k + 1)
                    .map_err(|e| annotate_map(e, &m.name))?;
            }
            m.robot_radius = radius;
        }
        Ok(self)
    }

    /// The maps, in order of first mention.
    pub fn maps(&self) -> &[NamedMap] {
        &self.maps
    }

    /// The routes, in file order.
    pub fn routes(&self) -> &[MapRoute] {
        &self.routes
    }

    /// The map a route runs on.
    pub fn map_of(&self, route: &MapRoute) -> &NamedMap {
        &self.maps[route.map]
    }

    /// The map called `name`, if any.
    pub fn map(&self, name: &str) -> Option<&NamedMap> {
        self.maps.iter().find(|m| m.name == name)
    }

    /// Every route with its map: `(map, route)` in file order.
    pub fn iter(&self) -> impl Iterator<Item = (&NamedMap, &Route)> + '_ {
        self.routes.iter().map(move |r| (&self.maps[r.map], &r.route))
    }

    /// The routes as records (map name + route), e.g. to write them back.
    pub fn records(&self) -> Vec<RouteRecord> {
        self.iter().map(|(m, r)| RouteRecord::new(m.name.clone(), *r)).collect()
    }
}

/// Adds the map's name to a validation error's message.
fn annotate_map(e: Error, map: &str) -> Error {
    match e {
        Error::Parse { path, line, message } => {
            Error::Parse { path, line, message: format!("{message} on map {map}") }
        }
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;
    use crate::io::png::write_png;
    use crate::routes_file::write_routes;

    #[test]
    fn maps_are_loaded_once_in_first_mention_order() {
        let dir = tempfile::tempdir().unwrap();
        let mut b = OccupancyGrid::new(10, 10);
        b.fill_rect(5, 0, 5, 5, true);
        write_png(dir.path().join("b.png"), &b).unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        write_png(dir.path().join("sub/a.png"), &OccupancyGrid::new(10, 10)).unwrap();
        let r = Route::new(Cell::new(0, 0), Cell::new(9, 9));
        let recs = vec![
            RouteRecord::new("b.png", r),
            RouteRecord::new("sub/a.png", r),
            RouteRecord::new("b.png", r),
        ];
        write_routes(dir.path().join("routes.csv"), &recs).unwrap();
        let set = MapSet::load(dir.path()).unwrap();
        let names: Vec<&str> = set.maps().iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["b.png", "sub/a.png"]);
        assert_eq!(set.routes().iter().map(|r| r.map).collect::<Vec<_>>(), [0, 1, 0]);
        assert_eq!(*set.maps()[0].grid, b);
        assert_eq!(Arc::strong_count(&set.maps()[0].grid), 1, "one grid, indexed by routes");
        assert_eq!(set.records(), recs);
    }

    #[test]
    fn bad_routes_name_routes_file_line_and_cell() {
        let dir = tempfile::tempdir().unwrap();
        let mut g = OccupancyGrid::new(10, 10);
        g.fill_rect(5, 0, 5, 9, true);
        g.set_blocked(Cell::new(1, 1), true).unwrap();
        write_png(dir.path().join("m.png"), &g).unwrap();
        let routes = dir.path().join("routes.csv");
        let cases = [
            ("m.png,0,0,4,4,\nm.png,1,1,4,4,\n", ":3: start (1, 1) is an obstacle on map m.png"),
            ("m.png,0,0,5,3,\n", ":2: goal (5, 3) is an obstacle on map m.png"),
            ("m.png,0,0,9,9,\n", ":2: goal (9, 9) cannot be reached from start (0, 0) on map m.png"),
            ("m.png,0,0,4,4,\nnone.png,0,0,1,1,\n", ":3: map file"),
        ];
        for (rows, want) in cases {
            std::fs::write(&routes, format!("map,sx,sy,gx,gy,heading\n{rows}")).unwrap();
            let msg = MapSet::load(dir.path()).unwrap_err().to_string();
            assert!(msg.starts_with(&format!("{}{want}", routes.display())), "{msg} vs {want}");
        }
    }

    #[test]
    fn from_parts_rejects_unknown_and_duplicate_maps() {
        let g = OccupancyGrid::new(4, 4);
        let r = RouteRecord::new("x", Route::new(Cell::new(0, 0), Cell::new(3, 3)));
        assert!(MapSet::from_parts(vec![("y".into(), g.clone())], vec![r.clone()]).is_err());
        assert!(MapSet::from_parts(vec![("x".into(), g.clone()), ("x".into(), g)], vec![r]).is_err());
    }
}
