//! `lfdnav unseen`: TR per map family that nothing was tuned on — generated rooms joined by
//! doorways, generated corridor mazes, and MovingAI benchmark maps with their scenario queries —
//! beside the paper-style validation set, for the behaviour-cloning and the DAgger model.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::evaluation::{run_baseline, run_expert, run_model_on};
use crate::experiments::dagger::{load_or_train, DaggerProtocol};
use crate::experiments::{load_set, radius_in_cells, Progress};
use crate::families::{Family, FamilySettings};
use crate::loaded::LoadedSet;
use crate::shipped::ShippedSet;
use lfdnav_core::baseline::Baseline;
use lfdnav_core::episode::{EpisodeConfig, EpisodeResult, Outcome, Summary};
use lfdnav_core::memory::FeatureSet;
use lfdnav_core::teacher::Teacher;
use lfdnav_ml::persist::Model;

/// The families `lfdnav unseen` measures, in its report's order.
pub const UNSEEN_FAMILIES: [Family; 4] = [Family::Validation, Family::Rooms, Family::Maze, Family::MovingAi];

/// `lfdnav unseen`'s configuration (field names and defaults those of its flags; with the
/// `clap` feature it derives `clap::Args`, the training settings flattened).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
#[cfg_attr(feature = "clap", command(mut_arg("rollout_noise", |a| a.long("rollout-noise"))))]
#[serde(default, deny_unknown_fields)]
pub struct UnseenProtocol {
    /// Use `bc.json` and `model.json` from this `lfdnav dagger --out` folder instead of training.
    #[cfg_attr(feature = "clap", arg(long, help = crate::run::settings::help::DAGGER_FOLDER))]
    pub models: Option<PathBuf>,
    /// How the two models are trained when no `models` folder is given; its maps, sonar range
    /// and seed are the families' too.
    #[cfg_attr(feature = "clap", command(flatten))]
    pub train: DaggerProtocol,
    /// Generated maps per family (rooms, maze).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = UnseenProtocol::default().maps_per_family,
        help = "Generated maps per family (rooms, maze)"))]
    pub maps_per_family: usize,
    /// Random routes per generated map.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = UnseenProtocol::default().routes_per_map,
        help = "Random routes per generated map"))]
    pub routes_per_map: usize,
    /// Folder of MovingAI `.map` files with their `.scen` files (`X.map` + `X*.scen`); `None`:
    /// the benchmark maps shipped with lfdnav.
    #[cfg_attr(
        feature = "clap",
        arg(
            long,
            help = "Folder of MovingAI `.map` files with their `.scen` files (`X.map` + `X*.scen`) (default: the benchmark maps shipped with lfdnav, built in)"
        )
    )]
    pub movingai: Option<PathBuf>,
    /// Scenario queries per MovingAI map (taken evenly across each file).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = UnseenProtocol::default().queries_per_map,
        help = "Scenario queries per MovingAI map (taken evenly across each file's buckets)"))]
    pub queries_per_map: usize,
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

impl UnseenProtocol {
    /// The settings of the generated and MovingAI families for a robot of `robot_radius` cells:
    /// this protocol's counts, MovingAI folder and seed (the training seed).
    pub fn family_settings(&self, robot_radius: f64) -> FamilySettings {
        FamilySettings {
            maps_per_family: self.maps_per_family,
            routes_per_map: self.routes_per_map,
            queries_per_map: self.queries_per_map,
            seed: self.train.seed,
            robot_radius,
            movingai: self.movingai.clone(),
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
    let seed = p.train.seed;
    let options = p.train.map_options();
    // The generated and MovingAI maps have no resolution: the radius is in cells there.
    let settings = p.family_settings(radius_in_cells(&options)?);
    settings.check()?;
    let train = p.train.check()?;
    let pair = load_or_train(p.models.as_deref(), &train, progress)?;
    let sonar = pair.sonar;
    let mut families: Vec<(String, LoadedSet)> = Vec::new();
    for family in UNSEEN_FAMILIES {
        // The validation set is the training configuration's: a `maps` folder's, else the
        // shipped one (the family's).
        let set = match (family, &p.train.maps) {
            (Family::Validation, Some(dir)) => {
                load_set(Some(dir.as_path()), ShippedSet::Validation, sonar, &options)?
            }
            _ => family.loaded(&settings, sonar)?,
        };
        families.push((family.name(), set));
    }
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
        if crate::experiments::is_point_robot(&set) {
            for b in [Baseline::Bug2, Baseline::Replan, Baseline::Belief] {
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
    use lfdnav_core::routes_file::RouteRecord;
    use lfdnav_core::{Cell, MapSet, OccupancyGrid, Route, SonarConfig};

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
