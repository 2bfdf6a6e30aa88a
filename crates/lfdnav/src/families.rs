//! The map families: the one definition of "the map set of family F", which `lfdnav unseen`,
//! `lfdnav regimes` and the Python environment ids (`lfdnav/Rooms-v0`, ...) all build from.
//!
//! | [`Family`] | name | maps | routes |
//! |---|---|---|---|
//! | [`Family::Validation`] | `validation` | the shipped validation set: 40 maps, 53×53 | the paper's 2 per map |
//! | [`Family::Train`] | `train` | the shipped training set: 600 maps, 53×53 | 20 random routes per map |
//! | [`Family::Rooms`] | `rooms` | `maps_per_family` generated rooms maps, 53×53 | `routes_per_map` random routes per map |
//! | [`Family::Maze`] | `maze` | `maps_per_family` generated corridor mazes, 53×53 | `routes_per_map` random routes per map |
//! | [`Family::Narrow`] | `narrow` | `maps_per_family` narrow maps ([`lfdnav_core::narrow`]), 53×53 | `routes_per_map` random routes per map |
//! | [`Family::MovingAi`] | `movingai` | the shipped MovingAI benchmark maps (or a folder's) | up to `queries_per_map` scenario queries per map |
//! | [`Family::PaperStyle`]`(N)` | `paperN` | `maps_per_family` paper-style maps of each obstacle tier at N×N | the paper's 2 per map, scaled to the side |
//!
//! The counts in backticks are [`FamilySettings`]' fields. A generated map's seed is derived from
//! `seed` and the family, its random routes (start and goal free, joined, at least 30 cells
//! apart, a random start heading) from the map's seed. MovingAI queries are taken evenly across
//! each map's `.scen` files (which run from short to long). Paper-style maps at other sizes
//! follow [`ShippedConfig::sized`] (obstacle counts scaled by the area).
//!
//! [`FamilySettings::default`] holds the defaults of `lfdnav unseen` and `lfdnav regimes` (10
//! maps, 2 routes per map, 12 queries per map, seed 0, the point robot): with them a family's set
//! is exactly the one those commands measure (unseen: validation, rooms, maze, movingai;
//! regimes: those, narrow, and the paper-style sizes), and the one behind its Gymnasium id
//! ([`Family::env_id`]; [`Family::registered`] lists the families that have one).
//!
//! ```
//! use lfdnav::families::{Family, FamilySettings};
//! let rooms: Family = "rooms".parse().unwrap();
//! let set = rooms.map_set(&FamilySettings::default()).unwrap();
//! assert_eq!((set.maps().len(), set.routes().len()), (10, 20));
//! assert_eq!(set.maps()[0].name, "rooms_01");
//! assert_eq!(rooms.env_id(), "lfdnav/Rooms-v0");
//! assert_eq!(Family::PaperStyle(106).name(), "paper106");
//! ```

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use rand::SeedableRng;

use crate::error::{invalid, Context, Error, Result};
use crate::loaded::refuse_radius_on;
use crate::loaded::LoadedSet;
use crate::shipped::{movingai_files, ShippedSet};
use lfdnav_core::clearance::configuration_space;
use lfdnav_core::episode::derive_seed;
use lfdnav_core::io::movingai::{parse_map, parse_scen, ScenarioEntry};
use lfdnav_core::narrow::{generate_narrow, NarrowConfig};
use lfdnav_core::paper_maps::SHIPPED_SEED;
use lfdnav_core::paper_maps::{paper_style_set, random_route, ShippedConfig, MAX_SIZE, MIN_SIZE, PAPER_SIZE};
use lfdnav_core::robotmap::MapOptions;
use lfdnav_core::routes_file::RouteRecord;
use lfdnav_core::SonarConfig;
use lfdnav_core::{generate, Category, Components, GeneratorConfig, Length, MapSet, OccupancyGrid, Route};

/// Seeds of the generated families' maps are derived under this stream, apart from the shipped
/// maps' seeds.
const UNSEEN_STREAM: u64 = 0x0005_EE17;

/// Minimum start–goal distance of a random route on a generated 53×53 map.
const MIN_ROUTE_DISTANCE: f64 = 30.0;

/// The seed stream of the paper-style maps at other sizes (apart from the shipped, selection and
/// extra validation streams).
const SIZED_STREAM: u64 = 12;

/// The stream of the narrow family's map seeds.
const NARROW_STREAM: u64 = 0x4E41;

/// The sides of the paper-style families that have a name of their own in
/// [`Family::registered`] (and a Gymnasium id): `lfdnav regimes`'s default sizes.
pub const PAPER_STYLE_SIZES: [usize; 4] = [53, 106, 212, 424];

/// A map family (see the module docs for its maps and routes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// The shipped validation set.
    Validation,
    /// The shipped training set.
    Train,
    /// Generated rooms joined by doorways.
    Rooms,
    /// Generated corridor mazes.
    Maze,
    /// Generated narrow maps: one-cell gaps and one-cell-wide corridors.
    Narrow,
    /// MovingAI benchmark maps with their scenario queries.
    MovingAi,
    /// Paper-style maps (easy, medium and hard tiers) at this side, in cells
    /// ([`MIN_SIZE`]..=[`MAX_SIZE`]).
    PaperStyle(usize),
}

/// How many maps and routes a generated family has, its seed, the robot, and where MovingAI maps
/// come from. The defaults are `lfdnav unseen`'s and `lfdnav regimes`'s.
#[derive(Debug, Clone, PartialEq)]
pub struct FamilySettings {
    /// Generated maps per family (rooms, maze, narrow), and per obstacle tier of a paper-style
    /// family (default 10).
    pub maps_per_family: usize,
    /// Random routes per generated rooms, maze or narrow map (default 2).
    pub routes_per_map: usize,
    /// Scenario queries per MovingAI map (default 12).
    pub queries_per_map: usize,
    /// Seed of the generated maps and their routes (default 0).
    pub seed: u64,
    /// The robot's radius in cells (default 0, the point robot): generated and MovingAI routes
    /// are drawn where it fits; the shipped and paper-style families refuse any other than 0.
    pub robot_radius: f64,
    /// Folder of MovingAI `.map` files with their `.scen` files (`X.map` + `X*.scen`); `None`
    /// (the default): the benchmark maps shipped with lfdnav.
    pub movingai: Option<PathBuf>,
}

impl Default for FamilySettings {
    fn default() -> Self {
        FamilySettings {
            maps_per_family: 10,
            routes_per_map: 2,
            queries_per_map: 12,
            seed: 0,
            robot_radius: 0.0,
            movingai: None,
        }
    }
}

impl FamilySettings {
    /// Checks the counts: each at least 1 and within [`crate::run::limits`]; the error names the
    /// setting (`maps_per_family`, `routes_per_map`, `queries_per_map`).
    ///
    /// ```
    /// use lfdnav::families::FamilySettings;
    /// assert!(FamilySettings::default().check().is_ok());
    /// let e = FamilySettings { routes_per_map: 0, ..Default::default() }.check().unwrap_err();
    /// assert!(e.to_string().starts_with("routes_per_map "), "{e}");
    /// ```
    pub fn check(&self) -> Result<()> {
        use crate::run::limits::{check_count, MAX_GENERATED_MAPS, MAX_PER_MAP};
        for (name, value, max) in [
            ("maps_per_family", self.maps_per_family, MAX_GENERATED_MAPS),
            ("routes_per_map", self.routes_per_map, MAX_PER_MAP),
            ("queries_per_map", self.queries_per_map, MAX_PER_MAP),
        ] {
            if value == 0 {
                return Err(Error::setting(name, "must be at least 1"));
            }
            check_count(name, value, max)?;
        }
        Ok(())
    }
}

impl Family {
    /// The families with a name of their own and a Gymnasium id, in order: validation, train,
    /// rooms, maze, narrow, movingai, then the paper-style families of [`PAPER_STYLE_SIZES`].
    ///
    /// ```
    /// use lfdnav::families::Family;
    /// let names: Vec<String> = Family::registered().iter().map(|f| f.name()).collect();
    /// assert_eq!(names[..6], ["validation", "train", "rooms", "maze", "narrow", "movingai"]);
    /// assert_eq!(names[6..], ["paper53", "paper106", "paper212", "paper424"]);
    /// ```
    pub fn registered() -> Vec<Family> {
        let named = [
            Family::Validation,
            Family::Train,
            Family::Rooms,
            Family::Maze,
            Family::Narrow,
            Family::MovingAi,
        ];
        named.into_iter().chain(PAPER_STYLE_SIZES.map(Family::PaperStyle)).collect()
    }

    /// The family's name: `validation`, `train`, `rooms`, `maze`, `narrow`, `movingai`, or
    /// `paperN` for the paper-style maps at N×N; what [`Family::from_str`] reads back.
    pub fn name(self) -> String {
        match self {
            Family::PaperStyle(n) => format!("paper{n}"),
            Family::Validation => "validation".into(),
            Family::Train => "train".into(),
            Family::Rooms => "rooms".into(),
            Family::Maze => "maze".into(),
            Family::Narrow => "narrow".into(),
            Family::MovingAi => "movingai".into(),
        }
    }

    /// The family's Gymnasium id: `lfdnav/Validation-v0`, `lfdnav/Train-v0`, `lfdnav/Rooms-v0`,
    /// `lfdnav/Maze-v0`, `lfdnav/Narrow-v0`, `lfdnav/MovingAI-v0`, `lfdnav/PaperStyleN-v0`.
    pub fn env_id(self) -> String {
        let title = match self {
            Family::PaperStyle(n) => return format!("lfdnav/PaperStyle{n}-v0"),
            Family::Validation => "Validation",
            Family::Train => "Train",
            Family::Rooms => "Rooms",
            Family::Maze => "Maze",
            Family::Narrow => "Narrow",
            Family::MovingAi => "MovingAI",
        };
        format!("lfdnav/{title}-v0")
    }

    /// The side of the family's maps in cells; `None` for MovingAI maps, whose sizes differ.
    pub fn side(self) -> Option<usize> {
        match self {
            Family::PaperStyle(n) => Some(n),
            Family::MovingAi => None,
            _ => Some(PAPER_SIZE),
        }
    }

    /// What the family's set holds with settings `s`, in one line (its maps and routes).
    ///
    /// ```
    /// use lfdnav::families::{Family, FamilySettings};
    /// let s = FamilySettings::default();
    /// assert_eq!(Family::Maze.describe(&s), "10 generated corridor mazes (53×53, seed 0), 2 random routes each");
    /// ```
    pub fn describe(self, s: &FamilySettings) -> String {
        let generated = |what: &str| {
            format!(
                "{} generated {what} (53×53, seed {}), {} random routes each",
                s.maps_per_family, s.seed, s.routes_per_map
            )
        };
        match self {
            Family::Validation => "the shipped validation set: 40 maps (53×53), the paper's 2 routes each".into(),
            Family::Train => "the shipped training set: 600 maps (53×53), 20 random routes each".into(),
            Family::Rooms => generated("rooms maps"),
            Family::Maze => generated("corridor mazes"),
            Family::Narrow => generated("narrow maps"),
            Family::MovingAi => {
                let source = match &s.movingai {
                    Some(dir) => format!("the MovingAI maps of {}", dir.display()),
                    None => format!(
                        "the {} shipped MovingAI benchmark maps",
                        movingai_files().iter().filter(|(n, _)| n.ends_with(".map")).count()
                    ),
                };
                format!("{source}, up to {} scenario queries each", s.queries_per_map)
            }
            Family::PaperStyle(n) => format!(
                "{} paper-style maps ({n}×{n}, seed {}): {} easy, medium and hard each, the paper's 2 routes each",
                3 * s.maps_per_family,
                s.seed,
                s.maps_per_family
            ),
        }
    }

    /// The family's maps and routes with settings `s` (checked first: [`FamilySettings::check`]).
    /// A robot radius other than 0 on the shipped or paper-style maps, a paper-style side out of
    /// range, or a generated map with no route long enough for the robot is an error.
    pub fn map_set(self, s: &FamilySettings) -> Result<MapSet> {
        s.check()?;
        let refuse_radius = |what: &str| {
            refuse_radius_on(
                what,
                &MapOptions { robot_radius: Length::Cells(s.robot_radius), ..Default::default() },
            )
        };
        match self {
            Family::Validation | Family::Train => {
                refuse_radius("the shipped maps")?;
                let which =
                    if self == Family::Validation { ShippedSet::Validation } else { ShippedSet::Train };
                which.map_set()
            }
            Family::Rooms | Family::Maze => {
                let category = if self == Family::Rooms { Category::Rooms } else { Category::Maze };
                let config = GeneratorConfig::default();
                generated(category.name(), category as u64, s, |map_seed| {
                    Ok(generate(category, &config, &[], map_seed)?)
                })
            }
            Family::Narrow => {
                let config = NarrowConfig::default();
                generated("narrow", NARROW_STREAM, s, |map_seed| Ok(generate_narrow(&config, map_seed)?))
            }
            Family::MovingAi => movingai(s.movingai.as_deref(), s.queries_per_map, s.robot_radius),
            Family::PaperStyle(n) => {
                refuse_radius("the paper-style maps")?;
                let config = ShippedConfig::sized(n).map_err(|e| Error::setting("family", e.to_string()))?;
                Ok(paper_style_set(
                    SHIPPED_SEED ^ s.seed,
                    SIZED_STREAM,
                    s.maps_per_family,
                    &self.name(),
                    &config,
                )?)
            }
        }
    }

    /// [`Family::map_set`] with its worlds built for the sensor model `sonar`.
    pub fn loaded(self, s: &FamilySettings, sonar: SonarConfig) -> Result<LoadedSet> {
        LoadedSet::from_set(self.map_set(s)?, sonar)
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for Family {
    type Err = Error;

    /// A family by its name ([`Family::name`]; `paperN` takes any side N of
    /// [`MIN_SIZE`]..=[`MAX_SIZE`]); any other text is an error naming the setting `family`.
    ///
    /// ```
    /// use lfdnav::families::Family;
    /// assert_eq!("movingai".parse::<Family>().unwrap(), Family::MovingAi);
    /// assert_eq!("paper64".parse::<Family>().unwrap(), Family::PaperStyle(64));
    /// assert!("paper8".parse::<Family>().unwrap_err().to_string().starts_with("family "));
    /// assert!("forest".parse::<Family>().unwrap_err().to_string().starts_with("family "));
    /// ```
    fn from_str(text: &str) -> Result<Family> {
        if let Some(side) = text.strip_prefix("paper").and_then(|n| n.parse::<usize>().ok()) {
            if !(MIN_SIZE..=MAX_SIZE).contains(&side) {
                return Err(Error::setting(
                    "family",
                    format!("`{text}`: paper-style maps are {MIN_SIZE} to {MAX_SIZE} cells a side"),
                ));
            }
            return Ok(Family::PaperStyle(side));
        }
        let named = Family::registered();
        named.into_iter().find(|f| f.name() == text).ok_or_else(|| {
            Error::setting(
                "family",
                format!(
                    "`{text}` is not a map family: give validation, train, rooms, maze, narrow, movingai or \
                     paperN (N the side, {MIN_SIZE}..={MAX_SIZE})"
                ),
            )
        })
    }
}

/// `s.maps_per_family` maps drawn by `draw` (from seeds derived from `s.seed` and `stream`),
/// named `{name}_{k:02}` from 1, each with `s.routes_per_map` random routes at least 30 cells
/// apart, for a robot of `s.robot_radius` cells (its routes drawn in the configuration space):
/// the one way every generated family is built.
fn generated(
    name: &str,
    stream: u64,
    s: &FamilySettings,
    draw: impl Fn(u64) -> Result<OccupancyGrid>,
) -> Result<MapSet> {
    let radius = s.robot_radius;
    let mut maps = Vec::new();
    let mut records = Vec::new();
    for k in 0..s.maps_per_family {
        let map_seed = derive_seed(s.seed ^ UNSEEN_STREAM, stream << 32 | k as u64);
        let grid = draw(map_seed)?;
        let name = format!("{name}_{:02}", k + 1);
        let space = configuration_space(&grid, radius, &name)?;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(derive_seed(map_seed, 1));
        for r in 0..s.routes_per_map {
            let route = random_route(&space, MIN_ROUTE_DISTANCE, &mut rng).context_with(|| {
                let robot = if radius > 0.0 {
                    format!(" for a robot of radius {radius} cells")
                } else {
                    String::new()
                };
                format!("{name}: no route {r} of length ≥ {MIN_ROUTE_DISTANCE}{robot}")
            })?;
            records.push(RouteRecord::new(&name, Route::new(route.start, route.goal)));
        }
        maps.push((name, grid));
    }
    Ok(MapSet::from_parts(maps, records)?.with_robot_radius(radius)?)
}

/// MovingAI maps with `per_map` queries each from their `.scen` files (`X.map` with `X*.scen`),
/// spread evenly over each file (whose queries run from short to long). `files` are (file name,
/// text, path for errors), sorted by name. For a robot of `robot_radius` cells, only the queries
/// whose start and goal it fits on are kept.
fn movingai_set(files: &[(String, String, PathBuf)], per_map: usize, robot_radius: f64) -> Result<MapSet> {
    let mut maps: Vec<(String, OccupancyGrid)> = Vec::new();
    let mut records = Vec::new();
    for (name, text, path) in files.iter().filter(|f| f.0.ends_with(".map")) {
        let stem = name.trim_end_matches(".map");
        let grid = parse_map(text, path)?;
        let space = configuration_space(&grid, robot_radius, name)?;
        // For a sized robot, the queries it fits on (start and goal free and joined in its
        // configuration space). Out-of-map queries are kept, for the set's validation to report.
        let components = (robot_radius > 0.0).then(|| Components::of(&space));
        let fits = |q: &ScenarioEntry| match &components {
            None => true,
            Some(_) if !(space.contains(q.start) && space.contains(q.goal)) => true,
            Some(c) => space.is_free(q.start) && space.is_free(q.goal) && c.connected(q.start, q.goal),
        };
        let mut queries = Vec::new();
        for (_, scen, scen_path) in files.iter().filter(|f| f.0.ends_with(".scen") && f.0.starts_with(stem)) {
            queries.extend(parse_scen(scen, scen_path)?.into_iter().filter(|q| q.start != q.goal && fits(q)));
        }
        if queries.is_empty() {
            continue;
        }
        let take = per_map.min(queries.len());
        for i in 0..take {
            let q = &queries[i * queries.len() / take];
            records.push(RouteRecord::new(name, Route::new(q.start, q.goal)));
        }
        maps.push((name.clone(), grid));
    }
    if maps.is_empty() {
        invalid!("no MovingAI .map with a matching .scen file (and a query the robot fits on)");
    }
    Ok(MapSet::from_parts(maps, records)?.with_robot_radius(robot_radius)?)
}

/// The MovingAI family: the maps of `dir`, or the shipped benchmark maps, for a robot of
/// `robot_radius` cells.
fn movingai(dir: Option<&Path>, per_map: usize, robot_radius: f64) -> Result<MapSet> {
    let files: Vec<(String, String, PathBuf)> = match dir {
        None => movingai_files()
            .iter()
            .map(|(n, b)| {
                let path = PathBuf::from(format!("<shipped movingai>/{n}"));
                let text = String::from_utf8(b.to_vec())
                    .map_err(|_| Error::BadFile(format!("{}: not UTF-8 text", path.display())))?;
                Ok((n.to_string(), text, path))
            })
            .collect::<Result<_>>()?,
        Some(dir) => {
            let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
                .map_err(|e| Error::io("cannot list", dir, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "map" || e == "scen"))
                .collect();
            paths.sort();
            paths
                .into_iter()
                .map(|p| {
                    let text = lfdnav_core::io::read_input_text(&p, lfdnav_core::io::MAX_TEXT_FILE_BYTES)?;
                    Ok((p.file_name().unwrap_or_default().to_string_lossy().into_owned(), text, p))
                })
                .collect::<Result<_>>()?
        }
    };
    let label = dir.map(|d| d.display().to_string()).unwrap_or_else(|| "<shipped movingai>".into());
    movingai_set(&files, per_map, robot_radius).context_with(|| label)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stable digest of a set's map names, grids, robot radii and routes (FNV-1a).
    fn digest(set: &MapSet) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |bytes: &[u8]| {
            for b in bytes {
                h = (h ^ *b as u64).wrapping_mul(0x0100_0000_01b3);
            }
        };
        for m in set.maps() {
            eat(m.name.as_bytes());
            eat(&[m.grid.width() as u8, (m.grid.width() >> 8) as u8, m.grid.height() as u8]);
            eat(&m.robot_radius.to_le_bytes());
            let cells: Vec<u8> = m.grid.iter_cells().map(|c| m.grid.is_blocked(c) as u8).collect();
            eat(&cells);
        }
        for r in set.routes() {
            eat(format!("{} {:?}", r.map, r.route).as_bytes());
        }
        h
    }

    /// The sets `lfdnav unseen` and `lfdnav regimes` drove before the families moved here: the
    /// digests were recorded from their own code at commit bba9050 (`unseen::generated_family`,
    /// `unseen::movingai_family`, regimes' narrow `family_of` and `paper_style_set` calls, the
    /// shipped validation set), so the refactor keeps every map and route.
    #[test]
    fn the_families_are_the_ones_unseen_and_regimes_drew() {
        let d = FamilySettings::default();
        let cases: Vec<(&str, Family, FamilySettings, u64)> = vec![
            ("validation", Family::Validation, d.clone(), 0x70ea25f90bba30f3),
            ("rooms", Family::Rooms, d.clone(), 0x61bff734e1a3771b),
            ("maze", Family::Maze, d.clone(), 0xdbb91fb088fc54e2),
            ("movingai", Family::MovingAi, d.clone(), 0x89ec09d5d0207f7b),
            (
                "rooms, 3 maps, seed 7, radius 1.5",
                Family::Rooms,
                FamilySettings { maps_per_family: 3, seed: 7, robot_radius: 1.5, ..d.clone() },
                0xe0e0429ffa84027f,
            ),
            (
                "movingai, radius 1",
                Family::MovingAi,
                FamilySettings { robot_radius: 1.0, ..d.clone() },
                0x00f5b73fc3ca124f,
            ),
            ("narrow", Family::Narrow, d.clone(), 0x1d22fb2f847e5537),
            ("paper53", Family::PaperStyle(53), d.clone(), 0xa11d7b1ad1777334),
            ("paper106", Family::PaperStyle(106), d.clone(), 0xd4b581cd9b0dccb7),
            ("paper212", Family::PaperStyle(212), d.clone(), 0xe6c31f7965f5eb64),
        ];
        for (what, family, settings, want) in cases {
            let got = digest(&family.map_set(&settings).unwrap());
            assert_eq!(got, want, "{what}: {got:#018x}");
        }
    }

    /// [`Family::PaperStyle`]`(424)` against its digest from before the refactor (and before the
    /// generator checked each obstacle with [`lfdnav_core::components::SplitCheck`] instead of a
    /// whole labelling: the same maps).
    #[test]
    fn the_largest_paper_style_family_is_the_one_regimes_drew() {
        let got = digest(&Family::PaperStyle(424).map_set(&FamilySettings::default()).unwrap());
        assert_eq!(got, 0x73a0556f5b01dcb1, "{got:#018x}");
    }

    #[test]
    fn each_family_has_the_maps_and_routes_its_settings_say() {
        let s = FamilySettings {
            maps_per_family: 2,
            routes_per_map: 3,
            queries_per_map: 4,
            ..Default::default()
        };
        for family in Family::registered() {
            if family == Family::Train || family == Family::PaperStyle(424) {
                continue; // large; their counts are the shipped set's and paper_style_set's
            }
            let set = family.map_set(&s).unwrap();
            let (maps, routes) = (set.maps().len(), set.routes().len());
            match family {
                Family::Validation => assert_eq!((maps, routes), (40, 80)),
                Family::Rooms | Family::Maze | Family::Narrow => {
                    assert_eq!((maps, routes), (2, 6), "{family}")
                }
                Family::MovingAi => assert_eq!(routes, 4 * maps),
                Family::PaperStyle(_) => assert_eq!((maps, routes), (6, 12), "{family}"),
                Family::Train => unreachable!(),
            }
            if let Some(side) = family.side() {
                assert!(
                    set.maps().iter().all(|m| m.grid.width() == side && m.grid.height() == side),
                    "{family}"
                );
            }
            assert_eq!(family.name().parse::<Family>().unwrap(), family);
        }
    }

    #[test]
    fn names_and_ids_are_one_per_family() {
        let all = Family::registered();
        let names: std::collections::HashSet<String> = all.iter().map(|f| f.name()).collect();
        let ids: std::collections::HashSet<String> = all.iter().map(|f| f.env_id()).collect();
        assert_eq!((names.len(), ids.len()), (all.len(), all.len()));
        assert_eq!(Family::MovingAi.env_id(), "lfdnav/MovingAI-v0");
        assert_eq!(Family::PaperStyle(212).env_id(), "lfdnav/PaperStyle212-v0");
    }

    #[test]
    fn bad_settings_are_errors_naming_them() {
        let err = |f: Family, s: FamilySettings| f.map_set(&s).unwrap_err().to_string();
        let d = FamilySettings::default();
        assert!(err(Family::Rooms, FamilySettings { maps_per_family: 0, ..d.clone() })
            .starts_with("maps_per_family "));
        let e = err(Family::Validation, FamilySettings { robot_radius: 1.0, ..d.clone() });
        assert!(e.starts_with("robot_radius ") && e.contains("the shipped maps"), "{e}");
        assert!(err(Family::PaperStyle(53), FamilySettings { robot_radius: 1.0, ..d.clone() })
            .starts_with("robot_radius "));
        assert!(err(Family::PaperStyle(8), d.clone()).starts_with("family "));
        let e = err(Family::MovingAi, FamilySettings { movingai: Some("/no/such/dir".into()), ..d });
        assert!(e.contains("/no/such/dir"), "{e}");
    }

    #[test]
    fn generated_families_are_drawn_for_the_robots_size() {
        let s = FamilySettings { maps_per_family: 2, routes_per_map: 3, seed: 5, ..Default::default() };
        let point = Family::Rooms.map_set(&s).unwrap();
        let sized =
            Family::Rooms.loaded(&FamilySettings { robot_radius: 1.5, ..s.clone() }, SonarConfig::default());
        let sized = sized.unwrap();
        assert!(point.maps().iter().all(|m| m.robot_radius == 0.0));
        for (i, r) in sized.set.routes().iter().enumerate() {
            let w = sized.world_of(i);
            assert_eq!(w.robot_radius(), 1.5);
            assert!(w.grid().is_free(r.route.start) && w.grid().is_free(r.route.goal));
            assert!(w.grid().is_reachable(r.route.start, r.route.goal));
        }
        assert_eq!(
            point.maps().iter().map(|m| &m.grid).collect::<Vec<_>>(),
            sized.set.maps().iter().map(|m| &m.grid).collect::<Vec<_>>(),
            "the same maps, the routes drawn where the robot fits"
        );
        // The corridors of a maze are one cell wide: a robot of radius 1 fits nowhere long enough.
        let maze = FamilySettings { maps_per_family: 1, routes_per_map: 1, robot_radius: 1.0, ..s };
        let e = Family::Maze.map_set(&maze).unwrap_err().to_string();
        assert!(e.contains("for a robot of radius 1 cells"), "{e}");
    }

    #[test]
    fn movingai_queries_are_kept_where_the_robot_fits() {
        let s = FamilySettings { queries_per_map: 1000, ..Default::default() };
        let point = Family::MovingAi.map_set(&s).unwrap();
        let sized =
            Family::MovingAi.loaded(&FamilySettings { robot_radius: 1.0, ..s }, SonarConfig::default());
        let sized = sized.unwrap();
        assert!(sized.n_routes() < point.routes().len(), "{} vs {}", sized.n_routes(), point.routes().len());
        for (i, r) in sized.set.routes().iter().enumerate() {
            let w = sized.world_of(i);
            assert!(w.grid().is_free(r.route.start) && w.grid().is_free(r.route.goal));
        }
    }

    #[test]
    fn the_shipped_movingai_family_has_every_map_with_its_queries() {
        let set =
            Family::MovingAi.map_set(&FamilySettings { queries_per_map: 3, ..Default::default() }).unwrap();
        assert!(set.maps().len() >= 5, "{}", set.maps().len());
        assert_eq!(set.routes().len(), 3 * set.maps().len());
    }
}
