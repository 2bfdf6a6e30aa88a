//! `lfdnav unseen`: TR per map family that nothing was tuned on — generated rooms joined by
//! doorways, generated corridor mazes, and MovingAI benchmark maps with their scenario queries —
//! beside the paper-style validation set, for the behaviour-cloning and the DAgger model.

use std::path::{Path, PathBuf};

use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::core::clearance::configuration_space;
use crate::core::episode::{derive_seed, EpisodeConfig, EpisodeResult, Outcome, Summary};
use crate::core::io::movingai::{parse_map, parse_scen};
use crate::core::memory::FeatureSet;
use crate::core::paper_maps::random_route;
use crate::core::routes_file::RouteRecord;
use crate::core::teacher::Teacher;
use crate::core::{
    generate, Category, Components, GeneratorConfig, MapSet, OccupancyGrid, Route, SonarConfig,
};
use crate::error::{bad_setting, invalid, Context, Error, Result};
use crate::evaluation::{run_baseline, run_expert, run_model_on, Baseline};
use crate::loaded::LoadedSet;
use crate::ml::persist::Model;
use crate::protocols::dagger::{load_or_train, DaggerProtocol};
use crate::protocols::{load_set, radius_in_cells, Progress};
use crate::shipped::{movingai_files, ShippedSet};

/// Seeds of the unseen maps are derived under this stream, apart from the shipped maps' seeds.
const UNSEEN_STREAM: u64 = 0x0005_EE17;

/// Minimum start–goal distance of a random route on a generated 53×53 map.
const MIN_ROUTE_DISTANCE: f64 = 30.0;

/// `lfdnav unseen`'s configuration (field names and defaults those of its flags).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UnseenProtocol {
    /// Use `bc.json` and `model.json` from this `lfdnav dagger --out` folder instead of training.
    pub models: Option<PathBuf>,
    /// Generated maps per family (rooms, maze).
    pub maps_per_family: usize,
    /// Random routes per generated map.
    pub routes_per_map: usize,
    /// Folder of MovingAI `.map` files with their `.scen` files (`X.map` + `X*.scen`); `None`:
    /// the benchmark maps shipped with lfdnav.
    pub movingai: Option<PathBuf>,
    /// Scenario queries per MovingAI map (taken evenly across each file).
    pub queries_per_map: usize,
    /// How the two models are trained when no `models` folder is given; its maps, sonar range
    /// and seed are the families' too.
    pub train: DaggerProtocol,
}

impl Default for UnseenProtocol {
    fn default() -> Self {
        UnseenProtocol {
            models: None,
            maps_per_family: 10,
            routes_per_map: 2,
            movingai: None,
            queries_per_map: 12,
            train: DaggerProtocol::default(),
        }
    }
}

/// One row of the report: a family and a model.
#[derive(Debug, Clone, Serialize)]
pub struct FamilyRow {
    /// Family name.
    pub family: String,
    /// `bc`, `dagger` or `expert`.
    pub model: String,
    /// TR and outcome counts.
    pub summary: Summary,
}

/// One map of a family: its TR and outcome counts for one model.
#[derive(Debug, Clone, Serialize)]
pub struct MapRow {
    /// Family name.
    pub family: String,
    /// Map name.
    pub map: String,
    /// `bc`, `dagger` or `expert`.
    pub model: String,
    /// TR and outcome counts over the map's routes.
    pub summary: Summary,
}

/// A failing episode worth drawing: the DAgger model's first failure on the maze family.
pub struct Failure {
    /// Its set (the maze family).
    pub set: LoadedSet,
    /// Route index in the set.
    pub route: usize,
    /// The model's episode.
    pub episode: EpisodeResult,
    /// The expert's episode on the same route.
    pub expert: EpisodeResult,
}

/// The result of [`unseen`].
pub struct UnseenRun {
    /// The seed.
    pub seed: u64,
    /// The sonar range of the models.
    pub sonar_range: f32,
    /// The feature set the models read.
    pub features: FeatureSet,
    /// Who labelled the states they learned from.
    pub teacher: Teacher,
    /// The families, in order: validation, rooms, maze, movingai.
    pub families: Vec<String>,
    /// Per family: the expert, then `bc`, then `dagger`.
    pub rows: Vec<FamilyRow>,
    /// Per family and map: `bc`, then `dagger`.
    pub maps: Vec<MapRow>,
    /// The DAgger model's first maze failure, if any.
    pub maze_failure: Option<Failure>,
    /// Per family and learned model: its TR beside the replanning baseline's.
    pub gaps: Vec<GapRow>,
}

impl UnseenRun {
    /// What `lfdnav unseen --json` prints and `lfdnav.unseen()` returns: `seed`, `sonar_range`,
    /// `families`, `rows`, `maps` and `gaps`.
    pub fn report(&self) -> serde_json::Value {
        serde_json::json!({
            "seed": self.seed,
            "sonar_range": self.sonar_range,
            "features": self.features,
            "teacher": self.teacher,
            "families": self.families,
            "rows": self.rows,
            "maps": self.maps,
            "gaps": self.gaps,
        })
    }
}

/// How far a learned model is from the sensor-only replanner on a family: the number future work
/// should close.
#[derive(Debug, Clone, Serialize)]
pub struct GapRow {
    /// Family name.
    pub family: String,
    /// `bc` or `dagger`.
    pub model: String,
    /// The model's TR, percent.
    pub tr: f64,
    /// The replanning baseline's TR, percent.
    pub replan_tr: f64,
    /// `replan_tr − tr`, points.
    pub gap: f64,
}

/// `n` generated maps of `category`, `routes` random routes each (start heading: towards the goal),
/// for a robot of `robot_radius` cells (its routes drawn in the configuration space; 0: the point
/// robot).
pub fn generated_family(
    category: Category,
    n: usize,
    routes: usize,
    seed: u64,
    sonar: SonarConfig,
    robot_radius: f64,
) -> Result<LoadedSet> {
    let config = GeneratorConfig::default();
    family_of(category.name(), category as u64, n, routes, seed, sonar, robot_radius, |map_seed| {
        Ok(generate(category, &config, &[], map_seed)?)
    })
}

/// `n` maps drawn by `draw` (from seeds derived from `seed` and `stream`), named
/// `{name}_{k:02}`, each with `routes` random routes at least 30 cells apart, for a
/// robot of `robot_radius` cells: the one way every generated family is built.
#[allow(clippy::too_many_arguments)]
pub fn family_of(
    name: &str,
    stream: u64,
    n: usize,
    routes: usize,
    seed: u64,
    sonar: SonarConfig,
    robot_radius: f64,
    draw: impl Fn(u64) -> Result<OccupancyGrid>,
) -> Result<LoadedSet> {
    let mut maps = Vec::new();
    let mut records = Vec::new();
    for k in 0..n {
        let map_seed = derive_seed(seed ^ UNSEEN_STREAM, stream << 32 | k as u64);
        let grid = draw(map_seed)?;
        let name = format!("{name}_{:02}", k + 1);
        let space = configuration_space(&grid, robot_radius, &name)?;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(derive_seed(map_seed, 1));
        for r in 0..routes {
            let route = random_route(&space, MIN_ROUTE_DISTANCE, &mut rng).context_with(|| {
                let robot = if robot_radius > 0.0 {
                    format!(" for a robot of radius {robot_radius} cells")
                } else {
                    String::new()
                };
                format!("{name}: no route {r} of length ≥ {MIN_ROUTE_DISTANCE}{robot}")
            })?;
            records.push(RouteRecord::new(&name, Route::new(route.start, route.goal)));
        }
        maps.push((name, grid));
    }
    let set = MapSet::from_parts(maps, records)?.with_robot_radius(robot_radius)?;
    LoadedSet::from_set(set, sonar)
}

/// MovingAI maps with `per_map` queries each from their `.scen` files (`X.map` with `X*.scen`),
/// spread evenly over each file (whose queries run from short to long). `files` are (file name,
/// text, path for errors), sorted by name. For a robot of `robot_radius` cells, only the queries
/// whose start and goal it fits on are kept.
fn movingai_set(
    files: &[(String, String, PathBuf)],
    per_map: usize,
    sonar: SonarConfig,
    robot_radius: f64,
) -> Result<LoadedSet> {
    let mut maps: Vec<(String, OccupancyGrid)> = Vec::new();
    let mut records = Vec::new();
    for (name, text, path) in files.iter().filter(|f| f.0.ends_with(".map")) {
        let stem = name.trim_end_matches(".map");
        let grid = parse_map(text, path)?;
        let space = configuration_space(&grid, robot_radius, name)?;
        // For a sized robot, the queries it fits on (start and goal free and joined in its
        // configuration space). Out-of-map queries are kept, for the set's validation to report.
        let components = (robot_radius > 0.0).then(|| Components::of(&space));
        let fits = |q: &crate::core::io::movingai::ScenarioEntry| match &components {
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
    LoadedSet::from_set(MapSet::from_parts(maps, records)?.with_robot_radius(robot_radius)?, sonar)
}

/// The MovingAI family: the maps of `dir`, or the shipped benchmark maps, for a robot of
/// `robot_radius` cells.
pub fn movingai_family(
    dir: Option<&Path>,
    per_map: usize,
    sonar: SonarConfig,
    robot_radius: f64,
) -> Result<LoadedSet> {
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
                    let text = crate::core::io::read_input_text(&p, crate::core::io::MAX_TEXT_FILE_BYTES)?;
                    Ok((p.file_name().unwrap_or_default().to_string_lossy().into_owned(), text, p))
                })
                .collect::<Result<_>>()?
        }
    };
    let label = dir.map(|d| d.display().to_string()).unwrap_or_else(|| "<shipped movingai>".into());
    movingai_set(&files, per_map, sonar, robot_radius).context_with(|| label)
}

/// The results of `set`'s episodes (in route order) summarised per map, maps in set order.
pub fn per_map(set: &LoadedSet, results: &[EpisodeResult]) -> Vec<(String, Summary)> {
    let routes = set.set.routes();
    set.set
        .maps()
        .iter()
        .enumerate()
        .map(|(m, map)| {
            let mine: Vec<EpisodeResult> =
                results.iter().zip(routes).filter(|(_, r)| r.map == m).map(|(e, _)| e.clone()).collect();
            (map.name.clone(), Summary::from_results(&mine))
        })
        .collect()
}

/// The outcome columns that end every CSV of `unseen`.
const OUTCOME_CSV_HEADER: &str = "episodes,tr,collisions,loops,step_limits,tp";

/// The outcome columns of one summary.
fn outcome_csv(s: &Summary) -> String {
    let tp = s.tp.map(|v| v.to_string()).unwrap_or_default();
    format!("{},{},{},{},{},{tp}", s.episodes, s.tr, s.collisions, s.loops, s.step_limits)
}

/// `unseen.csv`: one line per family and model.
pub fn families_csv(rows: &[FamilyRow]) -> String {
    std::iter::once(format!("family,model,{OUTCOME_CSV_HEADER}\n"))
        .chain(rows.iter().map(|r| format!("{},{},{}\n", r.family, r.model, outcome_csv(&r.summary))))
        .collect()
}

/// `unseen_maps.csv`: one line per family, map and model.
pub fn maps_csv(rows: &[MapRow]) -> String {
    std::iter::once(format!("family,map,model,{OUTCOME_CSV_HEADER}\n"))
        .chain(
            rows.iter().map(|r| format!("{},{},{},{}\n", r.family, r.map, r.model, outcome_csv(&r.summary))),
        )
        .collect()
}

/// Runs the families.
pub fn unseen(p: &UnseenProtocol, progress: &dyn Progress) -> Result<UnseenRun> {
    use crate::limits::{check_count, MAX_GENERATED_MAPS, MAX_PER_MAP};
    for (name, value, max) in [
        ("maps_per_family", p.maps_per_family, MAX_GENERATED_MAPS),
        ("routes_per_map", p.routes_per_map, MAX_PER_MAP),
        ("queries_per_map", p.queries_per_map, MAX_PER_MAP),
    ] {
        if value == 0 {
            bad_setting!(name, "must be at least 1");
        }
        check_count(name, value, max)?;
    }
    let seed = p.train.seed;
    let pair = load_or_train(p.models.as_deref(), &p.train, progress)?;
    let sonar = pair.sonar;
    let options = p.train.map_options();
    // The generated and MovingAI maps have no resolution: the radius is in cells there.
    let radius = radius_in_cells(&options)?;
    let (n, k) = (p.maps_per_family, p.routes_per_map);
    let families: Vec<(String, LoadedSet)> = vec![
        ("validation".into(), load_set(p.train.maps.as_deref(), ShippedSet::Validation, sonar, &options)?),
        ("rooms".into(), generated_family(Category::Rooms, n, k, seed, sonar, radius)?),
        ("maze".into(), generated_family(Category::Maze, n, k, seed, sonar, radius)?),
        ("movingai".into(), movingai_family(p.movingai.as_deref(), p.queries_per_map, sonar, radius)?),
    ];
    let config = EpisodeConfig { seed, ..EpisodeConfig::default() };
    let models: [(&str, &Model); 2] = [("bc", &pair.behaviour_cloning), ("dagger", &pair.dagger)];
    let names: Vec<String> = families.iter().map(|(f, _)| f.clone()).collect();
    let mut rows = Vec::new();
    let mut map_rows = Vec::new();
    let mut maze_failure = None;
    progress.stage("families", families.len() as u64);
    for (family, set) in families {
        let expert = run_expert(&set, &config)?;
        rows.push(FamilyRow {
            family: family.clone(),
            model: "expert".into(),
            summary: Summary::from_results(&expert),
        });
        // The sensor-only baselines plan for the point robot.
        if crate::protocols::is_point_robot(&set) {
            for b in [Baseline::Bug2, Baseline::Replan] {
                let results = run_baseline(&set, b, &config)?;
                rows.push(FamilyRow {
                    family: family.clone(),
                    model: b.name().into(),
                    summary: Summary::from_results(&results),
                });
                for (map, summary) in per_map(&set, &results) {
                    map_rows.push(MapRow { family: family.clone(), map, model: b.name().into(), summary });
                }
            }
        }
        let mut failure = None;
        for (name, m) in models {
            let results = run_model_on(&set, m, pair.features, &config)?;
            if family == "maze" && name == "dagger" {
                failure = results
                    .iter()
                    .position(|r| r.outcome != Outcome::Success)
                    .map(|i| (i, results[i].clone()));
            }
            rows.push(FamilyRow {
                family: family.clone(),
                model: name.into(),
                summary: Summary::from_results(&results),
            });
            for (map, summary) in per_map(&set, &results) {
                map_rows.push(MapRow { family: family.clone(), map, model: name.into(), summary });
            }
        }
        if let Some((route, episode)) = failure {
            let expert = expert[route].clone();
            maze_failure = Some(Failure { set, route, episode, expert });
        }
        progress.advance();
    }
    progress.finish();
    let gaps = gaps(&rows);
    Ok(UnseenRun {
        seed,
        sonar_range: sonar.max_range,
        features: pair.features,
        teacher: p.train.teacher,
        families: names,
        rows,
        maps: map_rows,
        maze_failure,
        gaps,
    })
}

/// Each learned model's gap to the replanner, per family (none where the replanner did not run).
fn gaps(rows: &[FamilyRow]) -> Vec<GapRow> {
    let tr = |family: &str, model: &str| {
        rows.iter().find(|r| r.family == family && r.model == model).map(|r| r.summary.tr)
    };
    rows.iter()
        .filter(|r| r.model == "bc" || r.model == "dagger")
        .filter_map(|r| {
            let replan_tr = tr(&r.family, "replan")?;
            Some(GapRow {
                family: r.family.clone(),
                model: r.model.clone(),
                tr: r.summary.tr,
                replan_tr,
                gap: replan_tr - r.summary.tr,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::Cell;

    fn result(outcome: Outcome) -> EpisodeResult {
        EpisodeResult {
            outcome,
            steps: 3,
            path_length: 3.0,
            optimal_length: Some(3.0),
            wall_time: std::time::Duration::ZERO,
            trajectory: vec![],
        }
    }

    #[test]
    fn generated_families_are_drawn_for_the_robots_size() {
        let sonar = SonarConfig::default();
        let point = generated_family(Category::Rooms, 2, 3, 5, sonar, 0.0).unwrap();
        let sized = generated_family(Category::Rooms, 2, 3, 5, sonar, 1.5).unwrap();
        assert!(point.worlds.iter().all(|w| w.robot_radius() == 0.0));
        for (i, r) in sized.set.routes().iter().enumerate() {
            let w = sized.world_of(i);
            assert_eq!(w.robot_radius(), 1.5);
            assert!(w.grid().is_free(r.route.start) && w.grid().is_free(r.route.goal));
            assert!(w.grid().is_reachable(r.route.start, r.route.goal));
        }
        assert_eq!(
            point.set.maps().iter().map(|m| &m.grid).collect::<Vec<_>>(),
            sized.set.maps().iter().map(|m| &m.grid).collect::<Vec<_>>(),
            "the same maps, the routes drawn where the robot fits"
        );
        // The corridors of a maze are one cell wide: a robot of radius 1 fits nowhere long enough.
        let e = generated_family(Category::Maze, 1, 1, 5, sonar, 1.0).unwrap_err().to_string();
        assert!(e.contains("for a robot of radius 1 cells"), "{e}");
    }

    #[test]
    fn movingai_queries_are_kept_where_the_robot_fits() {
        let sonar = SonarConfig::default();
        let point = movingai_family(None, 1000, sonar, 0.0).unwrap();
        let sized = movingai_family(None, 1000, sonar, 1.0).unwrap();
        assert!(sized.n_routes() < point.n_routes(), "{} vs {}", sized.n_routes(), point.n_routes());
        for (i, r) in sized.set.routes().iter().enumerate() {
            let w = sized.world_of(i);
            assert!(w.grid().is_free(r.route.start) && w.grid().is_free(r.route.goal));
        }
    }

    #[test]
    fn per_map_groups_episodes_by_their_map() {
        let maps =
            vec![("a".to_string(), OccupancyGrid::new(8, 8)), ("b".to_string(), OccupancyGrid::new(8, 8))];
        let r = |m: &str, x| RouteRecord::new(m, Route::new(Cell::new(1, 1), Cell::new(x, 6)));
        // Routes interleave the maps: b, a, b, a.
        let records = vec![r("b", 6), r("a", 6), r("b", 5), r("a", 5)];
        let set =
            LoadedSet::from_set(MapSet::from_parts(maps, records).unwrap(), SonarConfig::default()).unwrap();
        let results =
            [Outcome::Loop, Outcome::Success, Outcome::Collision, Outcome::Success].map(result).to_vec();
        let rows = per_map(&set, &results);
        let names: Vec<&str> = rows.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["a", "b"]);
        let (a, b) = (&rows[0].1, &rows[1].1);
        assert_eq!((a.episodes, a.successes, a.tr), (2, 2, 100.0));
        assert_eq!((b.episodes, b.successes, b.loops, b.collisions, b.tr), (2, 0, 1, 1, 0.0));
    }

    #[test]
    fn the_shipped_movingai_family_has_every_map_with_its_queries() {
        let set = movingai_family(None, 3, SonarConfig::default(), 0.0).unwrap();
        assert!(set.set.maps().len() >= 5, "{}", set.set.maps().len());
        assert_eq!(set.n_routes(), 3 * set.set.maps().len());
    }
}
