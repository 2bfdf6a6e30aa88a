//! `lfdnav unseen`: TR per map family that nothing was tuned on — generated rooms joined by
//! doorways, generated corridor mazes, and MovingAI benchmark maps with their scenario queries —
//! beside the paper-style validation set, for the behaviour-cloning and the DAgger model.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use lfdnav_core::episode::{derive_seed, EpisodeConfig, EpisodeResult, Outcome, Summary};
use lfdnav_core::io::movingai::{read_map, read_scen};
use lfdnav_core::render::{write_render_png, RenderOptions, Trajectory, EXPERT_COLOUR, POLICY_COLOUR};
use lfdnav_core::routes::RouteRecord;
use lfdnav_core::shipped::random_route;
use lfdnav_core::{generate, Category, GeneratorConfig, MapSet, OccupancyGrid, Route, SonarConfig};
use lfdnav_ml::persist::Model;
use rand::SeedableRng;

use crate::args::UnseenArgs;
use crate::evaluation::{outcome_name, run_expert, run_model};
use crate::output::{fmt_f, out, outln, print_json, write_atomic, Table};
use crate::plots::{grouped_bars, Series};
use crate::worlds::LoadedSet;

/// Seeds of the unseen maps are derived under this stream, apart from the shipped maps' seeds.
const UNSEEN_STREAM: u64 = 0x0005_EE17;

/// Minimum start–goal distance of a random route on a generated 53×53 map.
const MIN_ROUTE_DISTANCE: f64 = 30.0;

/// `n` generated maps of `category`, `routes` random routes each (start heading: towards the goal).
fn generated_family(
    category: Category,
    n: usize,
    routes: usize,
    seed: u64,
    sonar: SonarConfig,
) -> Result<LoadedSet> {
    let config = GeneratorConfig::default();
    let mut maps = Vec::new();
    let mut records = Vec::new();
    for k in 0..n {
        let map_seed = derive_seed(seed ^ UNSEEN_STREAM, (category as u64) << 32 | k as u64);
        let grid = generate(category, &config, &[], map_seed)?;
        let name = format!("{}_{:02}", category.name(), k + 1);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(derive_seed(map_seed, 1));
        for r in 0..routes {
            let route = random_route(&grid, MIN_ROUTE_DISTANCE, &mut rng)
                .with_context(|| format!("{name}: no route {r} of length ≥ {MIN_ROUTE_DISTANCE}"))?;
            records.push(RouteRecord::new(&name, Route::new(route.start, route.goal)));
        }
        maps.push((name, grid));
    }
    let set = MapSet::from_parts(maps, records)?;
    LoadedSet::from_set(set, sonar)
}

/// The MovingAI maps of `dir` with `per_map` queries each from their `.scen` files, spread evenly
/// over each file (whose queries run from short to long).
fn movingai_family(dir: &Path, per_map: usize, sonar: SonarConfig) -> Result<LoadedSet> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot list {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    let mut maps: Vec<(String, OccupancyGrid)> = Vec::new();
    let mut records = Vec::new();
    for map_path in entries.iter().filter(|p| p.extension().is_some_and(|e| e == "map")) {
        let name = map_path.file_name().unwrap_or_default().to_string_lossy().into_owned();
        let stem = map_path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
        let grid = read_map(map_path)?;
        let mut queries = Vec::new();
        for scen in entries.iter().filter(|p| {
            p.extension().is_some_and(|e| e == "scen")
                && p.file_name().is_some_and(|f| f.to_string_lossy().starts_with(&stem))
        }) {
            queries.extend(read_scen(scen)?.into_iter().filter(|q| q.start != q.goal));
        }
        if queries.is_empty() {
            continue;
        }
        let take = per_map.min(queries.len());
        for i in 0..take {
            let q = &queries[i * queries.len() / take];
            records.push(RouteRecord::new(&name, Route::new(q.start, q.goal)));
        }
        maps.push((name, grid));
    }
    if maps.is_empty() {
        bail!("{}: no MovingAI .map with a matching .scen file", dir.display());
    }
    let set = MapSet::from_parts(maps, records).with_context(|| format!("{}", dir.display()))?;
    LoadedSet::from_set(set, sonar)
}

/// One row of the report.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FamilyRow {
    /// Family name.
    pub family: String,
    /// `bc`, `dagger` or `expert`.
    pub model: String,
    /// TR and outcome counts.
    pub summary: Summary,
}

/// One map of a family: its TR and outcome counts for one model.
#[derive(Debug, Clone, serde::Serialize)]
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

/// The outcome columns that end every table of `unseen`, and their cells for one summary.
const OUTCOME_COLUMNS: [&str; 5] = ["episodes", "TR %", "collision", "loop", "step limit"];

fn outcome_cells(s: &Summary) -> [String; 5] {
    [
        s.episodes.to_string(),
        fmt_f(s.tr, 2),
        s.collisions.to_string(),
        s.loops.to_string(),
        s.step_limits.to_string(),
    ]
}

/// The outcome columns that end every CSV of `unseen`, and their values for one summary.
const OUTCOME_CSV_HEADER: &str = "episodes,tr,collisions,loops,step_limits";

fn outcome_csv(s: &Summary) -> String {
    format!("{},{},{},{},{}", s.episodes, s.tr, s.collisions, s.loops, s.step_limits)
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

fn render_failure(
    path: &Path,
    set: &LoadedSet,
    results: &[EpisodeResult],
    expert: &[EpisodeResult],
    label: &str,
) -> Result<Option<String>> {
    let Some(i) = results.iter().position(|r| r.outcome != Outcome::Success) else { return Ok(None) };
    let route = set.set.routes()[i].route;
    let grid = set.worlds[set.set.routes()[i].map].grid();
    let cells = |r: &EpisodeResult| r.trajectory.iter().map(|p| p.cell).collect::<Vec<_>>();
    let outcome = outcome_name(results[i].outcome);
    write_render_png(
        path,
        grid,
        &[
            Trajectory::new(cells(&expert[i]), EXPERT_COLOUR, "expert"),
            Trajectory::new(cells(&results[i]), POLICY_COLOUR, format!("{label}: {outcome}")),
        ],
        Some(route.start),
        Some(route.goal),
        &RenderOptions::default(),
    )?;
    Ok(Some(format!(
        "{} ({},{})→({},{}): {label} {outcome} after {} steps",
        set.map_name(i),
        route.start.x,
        route.start.y,
        route.goal.x,
        route.goal.y,
        results[i].steps
    )))
}

/// Runs `lfdnav unseen`.
pub fn run(a: UnseenArgs) -> Result<ExitCode> {
    if a.maps_per_family == 0 || a.routes_per_map == 0 || a.queries_per_map == 0 {
        bail!("--maps-per-family, --routes-per-map and --queries-per-map must be at least 1");
    }
    let (bc, dagger, sonar) =
        super::dagger::load_or_train(a.models.as_deref(), &a.train, &a.world, a.seed, a.json)?;
    let families: Vec<(String, LoadedSet)> = vec![
        ("validation".into(), LoadedSet::load(&a.train.maps.join("validation"), None, sonar)?),
        (
            "rooms".into(),
            generated_family(Category::Rooms, a.maps_per_family, a.routes_per_map, a.seed, sonar)?,
        ),
        (
            "maze".into(),
            generated_family(Category::Maze, a.maps_per_family, a.routes_per_map, a.seed, sonar)?,
        ),
        ("movingai".into(), movingai_family(&a.movingai, a.queries_per_map, sonar)?),
    ];
    let config = EpisodeConfig { seed: a.seed, ..EpisodeConfig::default() };
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let models: [(&str, &Model); 2] = [("bc", &bc), ("dagger", &dagger)];
    let mut rows = Vec::new();
    let mut map_rows = Vec::new();
    let mut rendered = Vec::new();
    for (family, set) in &families {
        let expert = run_expert(set, &config)?;
        rows.push(FamilyRow {
            family: family.clone(),
            model: "expert".into(),
            summary: Summary::from_results(&expert),
        });
        for (name, m) in models {
            let results = run_model(set, m, &config)?;
            if family == "maze" && name == "dagger" {
                let path = a.out.join("maze_failure.png");
                if let Some(what) = render_failure(&path, set, &results, &expert, "DAgger")? {
                    rendered.push((path, what));
                }
            }
            rows.push(FamilyRow {
                family: family.clone(),
                model: name.into(),
                summary: Summary::from_results(&results),
            });
            for (map, summary) in per_map(set, &results) {
                map_rows.push(MapRow { family: family.clone(), map, model: name.into(), summary });
            }
        }
    }
    let csv: String = std::iter::once(format!("family,model,{OUTCOME_CSV_HEADER}\n"))
        .chain(rows.iter().map(|r| format!("{},{},{}\n", r.family, r.model, outcome_csv(&r.summary))))
        .collect();
    write_atomic(&a.out.join("unseen.csv"), |w| Ok(w.write_all(csv.as_bytes())?))?;
    let csv: String = std::iter::once(format!("family,map,model,{OUTCOME_CSV_HEADER}\n"))
        .chain(
            map_rows
                .iter()
                .map(|r| format!("{},{},{},{}\n", r.family, r.map, r.model, outcome_csv(&r.summary))),
        )
        .collect();
    write_atomic(&a.out.join("unseen_maps.csv"), |w| Ok(w.write_all(csv.as_bytes())?))?;
    let categories: Vec<String> = families.iter().map(|(f, _)| f.clone()).collect();
    let series: Vec<Series> = ["bc", "dagger"]
        .iter()
        .map(|m| Series {
            name: if *m == "bc" { "behaviour cloning".into() } else { "DAgger".into() },
            values: rows.iter().filter(|r| r.model == *m).map(|r| r.summary.tr).collect(),
        })
        .collect();
    grouped_bars(&a.out.join("unseen.png"), "TR per map family", "TR %", &categories, &series, Some(105.0))?;
    if a.json {
        print_json(&serde_json::json!({
            "seed": a.seed, "sonar_range": sonar.max_range, "rows": rows, "maps": map_rows,
            "rendered": rendered.iter().map(|(p, w)| serde_json::json!({"path": p, "episode": w})).collect::<Vec<_>>(),
        }))?;
    } else {
        outln!("sonar range {}; unseen maps from seed {}", sonar.max_range, a.seed);
        let mut t = Table::new(["family", "model"].into_iter().chain(OUTCOME_COLUMNS));
        for r in &rows {
            t.row([r.family.clone(), r.model.clone()].into_iter().chain(outcome_cells(&r.summary)));
        }
        out!("{}", t.render());
        outln!("MovingAI per map:");
        let mut t = Table::new(["map", "model"].into_iter().chain(OUTCOME_COLUMNS));
        for r in map_rows.iter().filter(|r| r.family == "movingai") {
            t.row([r.map.clone(), r.model.clone()].into_iter().chain(outcome_cells(&r.summary)));
        }
        out!("{}", t.render());
        for (p, w) in &rendered {
            outln!("rendered {}: {w}", p.display());
        }
        outln!("wrote {}/{{unseen.csv,unseen_maps.csv,unseen.png}}", a.out.display());
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use lfdnav_core::Cell;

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
}
