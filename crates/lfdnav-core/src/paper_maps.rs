//! The paper-style map sets (validation, training, selection), and the shipped maps in the
//! repository's `maps/` folder, written from them by one pure function.
//!
//! [`write_shipped_maps`]`(out_dir, seed)` writes
//! * `out_dir/validation/`: the paper's 40 validation maps, 53x53 PNG: `easy_01.png` ..
//!   `easy_13.png`, `medium_01..13`, `hard_01..13`, `empty.png`, and `routes.csv` with the paper's
//!   two routes on every map, (2,2)→(48,48) and (49,2)→(3,50): 80 rows, `heading` empty (the
//!   default rule: face the goal). The route endpoints are kept clear when the maps are drawn.
//! * `out_dir/train/`: a training set of its own, drawn from different seeds: by default 200 easy,
//!   200 medium and 200 hard maps (`easy_001.png` .. `hard_200.png`), and `routes.csv` with 20
//!   random routes per map, start and goal free and at least 20 cells apart (Euclidean), each with
//!   a random start heading 0..7. (The paper does not publish its training set; ours has 600
//!   maps because the number of maps is the choice that decides behaviour cloning's TR, measured
//!   in `docs/experiments.md`, "Training set, sensor range, extra expert states".)
//!
//! Every map seed and route seed is derived from `seed` ([`derive_seed`]), so the output is the
//! same byte for byte for the same seed (and `Cargo.lock`). The shipped files were made with
//! [`SHIPPED_SEED`].

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::components::Components;
use crate::error::{Error, Result};
use crate::generate::{generate, Category, GeneratorConfig};
use crate::grid::{Cell, OccupancyGrid};
use crate::io::png::write_png;
use crate::mapset::{MapSet, ROUTES_FILE};
use crate::robot::Heading;
use crate::route::Route;
use crate::routes_file::{write_routes, RouteRecord};

/// The seed the repository's `maps/` was generated with.
pub const SHIPPED_SEED: u64 = 2023;

/// The paper's two validation routes, start → goal.
pub const VALIDATION_ROUTES: [(Cell, Cell); 2] =
    [(Cell::new(2, 2), Cell::new(48, 48)), (Cell::new(49, 2), Cell::new(3, 50))];

/// Maps per obstacle category in the validation set (the paper's 13).
pub const VALIDATION_MAPS_PER_CATEGORY: usize = 13;

/// The side of the paper's maps, in cells.
pub const PAPER_SIZE: usize = 53;

/// The smallest side of a paper-style set ([`ShippedConfig::sized`]): the two validation routes
/// keep their ends 2 to 5 cells from the edges, with a 5×5 clear zone around each, and their
/// distance apart stays above the training routes'.
pub const MIN_SIZE: usize = 16;

/// The largest side of a paper-style set ([`ShippedConfig::sized`]): the 600 training maps of
/// 4096×4096 cells would already take about 10 GB.
pub const MAX_SIZE: usize = 4096;

/// What to write; see [`ShippedConfig::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct ShippedConfig {
    /// Generator parameters (default [`GeneratorConfig::default`], 53x53).
    pub generator: GeneratorConfig,
    /// Training maps per category easy / medium / hard (default 200 each).
    pub train_maps_per_category: usize,
    /// Empty training maps (default 0).
    pub train_empty_maps: usize,
    /// Random routes per training map (default 20).
    pub routes_per_train_map: usize,
    /// Least Euclidean start–goal distance of a training route, in cells (default 20).
    pub min_route_distance: f64,
}

impl Default for ShippedConfig {
    fn default() -> Self {
        ShippedConfig {
            generator: GeneratorConfig::default(),
            train_maps_per_category: 200,
            train_empty_maps: 0,
            routes_per_train_map: 20,
            min_route_distance: 20.0,
        }
    }
}

impl ShippedConfig {
    /// The paper-style sets at `size`×`size` cells: the obstacle counts of every tier scaled by
    /// the area (`(size / 53)²`, the densities kept), the training routes' least distance by the
    /// side, the validation routes' ends at the same distances from their edges
    /// ([`ShippedConfig::validation_routes`]). `sized(53)` is the default, the shipped sets.
    ///
    /// ```
    /// use lfdnav_core::paper_maps::{ShippedConfig, PAPER_SIZE};
    /// assert_eq!(ShippedConfig::sized(PAPER_SIZE).unwrap(), ShippedConfig::default());
    /// let big = ShippedConfig::sized(106).unwrap();
    /// assert_eq!((big.generator.width, big.generator.hard.max_obstacles), (106, 120));
    /// assert_eq!(big.min_route_distance, 40.0);
    /// assert!(ShippedConfig::sized(8).is_err() && ShippedConfig::sized(5000).is_err());
    /// ```
    pub fn sized(size: usize) -> Result<ShippedConfig> {
        if !(MIN_SIZE..=MAX_SIZE).contains(&size) {
            return Err(Error::Invalid(format!(
                "map size {size}: paper-style sets are {MIN_SIZE} to {MAX_SIZE} cells a side"
            )));
        }
        let base = ShippedConfig::default();
        let (side, area) = (size as f64 / PAPER_SIZE as f64, (size as f64 / PAPER_SIZE as f64).powi(2));
        let scale = |r: crate::generate::Recipe| crate::generate::Recipe {
            min_obstacles: ((r.min_obstacles as f64 * area).round() as usize).max(1),
            max_obstacles: ((r.max_obstacles as f64 * area).round() as usize).max(1),
            max_density: r.max_density,
        };
        let g = base.generator;
        Ok(ShippedConfig {
            generator: GeneratorConfig {
                width: size,
                height: size,
                easy: scale(g.easy),
                medium: scale(g.medium),
                hard: scale(g.hard),
                ..g
            },
            min_route_distance: base.min_route_distance * side,
            ..base
        })
    }

    /// The paper's two validation routes ([`VALIDATION_ROUTES`]) on this config's maps: each
    /// coordinate keeps its distance to the nearer edge, so on 53×53 maps they are the paper's.
    ///
    /// ```
    /// use lfdnav_core::paper_maps::{ShippedConfig, VALIDATION_ROUTES};
    /// use lfdnav_core::Cell;
    /// assert_eq!(ShippedConfig::default().validation_routes(), VALIDATION_ROUTES);
    /// let r = ShippedConfig::sized(106).unwrap().validation_routes();
    /// assert_eq!(r[0], (Cell::new(2, 2), Cell::new(101, 101)));
    /// assert_eq!(r[1], (Cell::new(102, 2), Cell::new(3, 103)));
    /// ```
    pub fn validation_routes(&self) -> [(Cell, Cell); 2] {
        let (w, h) = (self.generator.width as i32, self.generator.height as i32);
        let half = PAPER_SIZE as i32 / 2;
        let at = |v: i32, side: i32| if v <= half { v } else { side - (PAPER_SIZE as i32 - v) };
        let cell = |c: Cell| Cell::new(at(c.x, w), at(c.y, h));
        VALIDATION_ROUTES.map(|(s, g)| (cell(s), cell(g)))
    }
}

/// A seed for item `(stream, category, index)` of a run seeded with `seed` (SplitMix64 mixing of
/// the four numbers). Streams: 0 validation maps, 1 training maps, 2 training routes.
pub fn derive_seed(seed: u64, stream: u64, category: u64, index: u64) -> u64 {
    let mut z = seed;
    for v in [stream, category, index] {
        z = splitmix(z ^ splitmix(v.wrapping_add(0x9e37_79b9_7f4a_7c15)));
    }
    z
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

fn category_index(c: Category) -> u64 {
    match c {
        Category::Easy => 0,
        Category::Medium => 1,
        Category::Hard => 2,
        Category::Empty => 3,
        Category::Rooms => 4,
        Category::Maze => 5,
    }
}

/// The paper's validation set in memory: 13 easy, 13 medium, 13 hard maps and one empty map
/// (names as in the module docs), each with the two [`VALIDATION_ROUTES`] (heading `None`).
///
/// ```
/// use lfdnav_core::paper_maps::{validation_set, ShippedConfig};
/// let set = validation_set(1, &ShippedConfig::default()).unwrap();
/// assert_eq!((set.maps().len(), set.routes().len()), (40, 80));
/// assert_eq!(set.maps()[39].name, "empty.png");
/// ```
pub fn validation_set(seed: u64, config: &ShippedConfig) -> Result<MapSet> {
    let paper_routes = config.validation_routes();
    let ends: Vec<Cell> = paper_routes.iter().flat_map(|&(s, g)| [s, g]).collect();
    let mut list: Vec<(String, Category, usize)> = Vec::new();
    for cat in Category::TRAINING {
        for i in 1..=VALIDATION_MAPS_PER_CATEGORY {
            list.push((format!("{}_{i:02}.png", cat.name()), cat, i));
        }
    }
    list.push(("empty.png".to_string(), Category::Empty, 1));
    let mut maps = Vec::with_capacity(list.len());
    let mut routes = Vec::with_capacity(2 * list.len());
    for (name, cat, i) in list {
        let grid =
            generate(cat, &config.generator, &ends, derive_seed(seed, 0, category_index(cat), i as u64))?;
        routes.extend(paper_routes.iter().map(|&(s, g)| RouteRecord::new(name.clone(), Route::new(s, g))));
        maps.push((name, grid));
    }
    MapSet::from_parts(maps, routes)
}

/// The seed stream of [`paper_style_set`]'s selection maps (disjoint from the validation maps'
/// stream 0, the training maps' 1 and routes' 2, and DAgger's fresh maps).
pub const SELECTION_STREAM: u64 = 10;

/// The seed stream of [`paper_style_set`]'s extra validation maps.
pub const EXTRA_VALIDATION_STREAM: u64 = 11;

/// Paper-style maps beyond the shipped 40: `per_tier` maps of each obstacle tier (easy, medium,
/// hard), drawn like the validation maps (route endpoints kept clear) from the seeds of `stream`,
/// each with the paper's two [`VALIDATION_ROUTES`]. Maps are named `{prefix}_{tier}_{i}.png`.
///
/// ```
/// use lfdnav_core::paper_maps::{paper_style_set, validation_set, ShippedConfig, SELECTION_STREAM};
/// let cfg = ShippedConfig::default();
/// let set = paper_style_set(2023, SELECTION_STREAM, 2, "sel", &cfg).unwrap();
/// assert_eq!((set.maps().len(), set.routes().len()), (6, 12));
/// assert_eq!(set.maps()[0].name, "sel_easy_01.png");
/// let shipped = validation_set(2023, &cfg).unwrap();
/// assert!(set.maps().iter().all(|m| shipped.maps().iter().all(|v| v.grid != m.grid)));
/// ```
pub fn paper_style_set(
    seed: u64,
    stream: u64,
    per_tier: usize,
    prefix: &str,
    config: &ShippedConfig,
) -> Result<MapSet> {
    if matches!(stream, 0..=2) {
        return Err(Error::Invalid(format!("seed stream {stream} is the shipped sets' own")));
    }
    let paper_routes = config.validation_routes();
    let ends: Vec<Cell> = paper_routes.iter().flat_map(|&(s, g)| [s, g]).collect();
    let width = per_tier.to_string().len().max(2);
    let list: Vec<(Category, usize)> =
        Category::TRAINING.into_iter().flat_map(|cat| (1..=per_tier).map(move |i| (cat, i))).collect();
    // Each map has its own seed, so drawing them in parallel changes nothing.
    let maps = list
        .par_iter()
        .map(|&(cat, i)| {
            let name = format!("{prefix}_{}_{i:0width$}.png", cat.name());
            let seed = derive_seed(seed, stream, category_index(cat), i as u64);
            Ok((name, generate(cat, &config.generator, &ends, seed)?))
        })
        .collect::<Result<Vec<(String, OccupancyGrid)>>>()?;
    let routes = maps
        .iter()
        .flat_map(|(name, _)| {
            paper_routes.iter().map(|&(s, g)| RouteRecord::new(name.clone(), Route::new(s, g)))
        })
        .collect();
    MapSet::from_parts(maps, routes)
}

/// The training set in memory: [`ShippedConfig::train_maps_per_category`] maps of each obstacle
/// category (and [`ShippedConfig::train_empty_maps`] empty ones), each with
/// [`ShippedConfig::routes_per_train_map`] random routes ([`random_route`]).
pub fn train_set(seed: u64, config: &ShippedConfig) -> Result<MapSet> {
    let mut list: Vec<(String, Category, usize)> = Vec::new();
    // Zero-padded to the widest index (at least 2 digits), so that names sort in index order.
    let width = config.train_maps_per_category.max(config.train_empty_maps).to_string().len().max(2);
    for cat in Category::TRAINING {
        for i in 1..=config.train_maps_per_category {
            list.push((format!("{}_{i:0width$}.png", cat.name()), cat, i));
        }
    }
    for i in 1..=config.train_empty_maps {
        list.push((format!("empty_{i:0width$}.png"), Category::Empty, i));
    }
    let mut maps = Vec::with_capacity(list.len());
    let mut routes = Vec::new();
    for (name, cat, i) in list {
        let grid =
            generate(cat, &config.generator, &[], derive_seed(seed, 1, category_index(cat), i as u64))?;
        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, 2, category_index(cat), i as u64));
        for _ in 0..config.routes_per_train_map {
            let route = random_route(&grid, config.min_route_distance, &mut rng).ok_or_else(|| {
                Error::Invalid(format!(
                    "{name}: no start/goal pair {} cells apart",
                    config.min_route_distance
                ))
            })?;
            routes.push(RouteRecord::new(name.clone(), route));
        }
        maps.push((name, grid));
    }
    MapSet::from_parts(maps, routes)
}

/// Writes `set` into `out/folder/`: each map as PNG under its name, then `routes.csv`. Appends
/// the paths written (relative to `out`) to `written`.
fn write_set(out: &Path, folder: &str, set: &MapSet, written: &mut Vec<PathBuf>) -> Result<()> {
    let dir = out.join(folder);
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    for m in set.maps() {
        let rel = Path::new(folder).join(&m.name);
        write_png(out.join(&rel), &m.grid)?;
        written.push(rel);
    }
    let rel = Path::new(folder).join(ROUTES_FILE);
    write_routes(out.join(&rel), &set.records())?;
    written.push(rel);
    Ok(())
}

/// Writes the validation and training sets under `out_dir` with the default [`ShippedConfig`];
/// returns the files written, relative to `out_dir`, in writing order.
pub fn write_shipped_maps(out_dir: impl AsRef<Path>, seed: u64) -> Result<Vec<PathBuf>> {
    write_shipped_maps_with(out_dir, seed, &ShippedConfig::default())
}

/// [`write_shipped_maps`] with explicit settings.
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// use lfdnav_core::paper_maps::{write_shipped_maps_with, ShippedConfig};
/// let cfg = ShippedConfig { train_maps_per_category: 1, routes_per_train_map: 3, ..ShippedConfig::default() };
/// let files = write_shipped_maps_with(dir.path(), 5, &cfg).unwrap();
/// assert_eq!(files.len(), 40 + 1 + 3 + 1);
/// let val = lfdnav_core::MapSet::load(dir.path().join("validation")).unwrap();
/// assert_eq!((val.maps().len(), val.routes().len()), (40, 80));
/// let train = lfdnav_core::MapSet::load(dir.path().join("train")).unwrap();
/// assert_eq!((train.maps().len(), train.routes().len()), (3, 9));
/// ```
pub fn write_shipped_maps_with(
    out_dir: impl AsRef<Path>,
    seed: u64,
    config: &ShippedConfig,
) -> Result<Vec<PathBuf>> {
    let out = out_dir.as_ref();
    let mut written = Vec::new();
    write_set(out, "validation", &validation_set(seed, config)?, &mut written)?;
    write_set(out, "train", &train_set(seed, config)?, &mut written)?;
    Ok(written)
}

/// A random route between free, mutually reachable cells at least `min_distance` apart, with a
/// random start heading; `None` after 1000 failed draws.
///
/// ```
/// use lfdnav_core::OccupancyGrid;
/// use lfdnav_core::paper_maps::random_route;
/// use rand::SeedableRng;
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let r = random_route(&OccupancyGrid::new(30, 30), 20.0, &mut rng).unwrap();
/// let (dx, dy) = ((r.goal.x - r.start.x) as f64, (r.goal.y - r.start.y) as f64);
/// assert!(dx.hypot(dy) >= 20.0 && r.heading.is_some());
/// assert!(random_route(&OccupancyGrid::new(10, 10), 20.0, &mut rng).is_none());
/// ```
pub fn random_route(grid: &OccupancyGrid, min_distance: f64, rng: &mut ChaCha8Rng) -> Option<Route> {
    let components = Components::of(grid);
    let free: Vec<Cell> = grid.iter_cells().filter(|&c| grid.is_free(c)).collect();
    if free.is_empty() {
        return None;
    }
    for _ in 0..1000 {
        let start = free[rng.random_range(0..free.len())];
        let goal = free[rng.random_range(0..free.len())];
        let (dx, dy) = ((goal.x - start.x) as f64, (goal.y - start.y) as f64);
        if dx.hypot(dy) >= min_distance && components.connected(start, goal) {
            let heading = Heading::new(rng.random_range(0..8u8));
            return Some(Route { start, goal, heading });
        }
    }
    None
}
