//! Expert demonstrations: the A\* expert drives every route of a set of maps, and every state it
//! visits is recorded with the expert's action ([`DemoRow`]).
//!
//! CSV schema ([`DEMO_HEADER`]), one row per visited state (the goal state itself is not a row,
//! since no action is taken there):
//!
//! ```text
//! map,route,step,d1,d2,d3,d4,d5,d6,d7,d8,gr,dg,dr,action
//! ```
//!
//! `route` is the route's index within its map's route list, `step` the 0-based step index, the
//! 11 features are [`crate::Observation`] in [`crate::FEATURE_NAMES`] order (noise-free), and
//! `action` the paper's action index 0..7. Floats are written in Rust's shortest round-trip form,
//! so reading a file back gives bit-identical features.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::robot::{step, Action, StepOutcome};
use crate::route::Route;
use crate::world::World;

/// The CSV header of a demonstrations file.
pub const DEMO_HEADER: [&str; 15] =
    ["map", "route", "step", "d1", "d2", "d3", "d4", "d5", "d6", "d7", "d8", "gr", "dg", "dr", "action"];

/// One demonstrated state: where it comes from, the 11 features and the expert's action.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoRow {
    /// Name of the map.
    pub map: String,
    /// Index of the route in the map's route list.
    pub route: usize,
    /// 0-based step index within the route.
    pub step: usize,
    /// The observation `[d1..d8, gr, dg, dr]`.
    pub features: [f32; 11],
    /// The expert's action.
    pub action: Action,
}

/// The routes of one map to demonstrate.
#[derive(Debug, Clone, Copy)]
pub struct DemoSource<'a> {
    /// Map name, written in the `map` column.
    pub map: &'a str,
    /// The map's world.
    pub world: &'a World,
    /// The routes to drive.
    pub routes: &'a [Route],
}

/// The expert's demonstration of one route: every visited state with its action, until the goal.
/// Errors when the goal cannot be reached from the start (or either is outside the map).
pub fn demonstrate_route(
    map: &str,
    world: &World,
    route_index: usize,
    route: &Route,
) -> Result<Vec<DemoRow>> {
    drive_expert(map, world, route_index, route, |_, _, expert| expert)
}

/// Drives `route` from its start pose, recording every visited state with the expert's action;
/// `execute(world, pose, expert_action)` picks the action actually taken (the expert's for a
/// plain demonstration). Stops at the goal or after `4 × optimal steps + 64` steps; errors when
/// the goal is unreachable or an executed action collides.
fn drive_expert(
    map: &str,
    world: &World,
    route_index: usize,
    route: &Route,
    mut execute: impl FnMut(&World, crate::robot::Pose, Action) -> Action,
) -> Result<Vec<DemoRow>> {
    let goal = world.goal(route.goal)?;
    let steps = goal.field.steps(route.start).ok_or_else(|| {
        Error::Invalid(format!(
            "map {map} route {route_index}: goal ({}, {}) unreachable from ({}, {})",
            route.goal.x, route.goal.y, route.start.x, route.start.y
        ))
    })?;
    let limit = 4 * steps + 64;
    let mut rows = Vec::with_capacity(steps);
    let mut pose = world.start_pose(route);
    while pose.cell != route.goal && rows.len() < limit {
        let action = goal.field.expert_action(pose).ok_or_else(|| {
            Error::Invalid(format!("map {map} route {route_index}: no expert action at {pose:?}"))
        })?;
        rows.push(DemoRow {
            map: map.to_string(),
            route: route_index,
            step: rows.len(),
            features: world.observe(pose, goal).0,
            action,
        });
        match step(world.grid(), pose, execute(world, pose, action)) {
            StepOutcome::Moved { pose: next, .. } => pose = next,
            StepOutcome::Collision => {
                return Err(Error::Invalid(format!("map {map} route {route_index}: collided at {pose:?}")))
            }
        }
    }
    Ok(rows)
}

/// How the expert's demonstrations are collected.
///
/// The paper records the states of the expert's own optimal runs (`perturb = 0`, one rollout per
/// route — the default). With `perturb > 0` each route is also driven `rollouts` more times while,
/// at every step with probability `perturb`, a random *legal* action other than the expert's is
/// executed instead of the expert's; every visited state is still labelled with the expert's
/// action from the cost-to-go field (noise injection in the demonstrator, as in DART). The robot
/// so sees, and learns to leave, states just off the optimal path — where a cloned policy lands
/// after its first mistake. The learner plays no part in it (that is DAgger).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DemoOptions {
    /// Probability of a random legal deviation per step in the extra rollouts, in `[0, 1)`.
    pub perturb: f64,
    /// Extra perturbed rollouts per route (ignored when `perturb` is 0).
    pub rollouts: usize,
    /// Extra expert runs per route that start from a random pose near the route's optimal path
    /// (a free cell within 2 cells of a random path cell, any of the 8 headings) — the states a
    /// robot is in after a wrong turn, facing walls included.
    pub restarts: usize,
    /// Seed of the deviations; route `i` of the set uses [`crate::episode::derive_seed`]`(seed, i)`.
    pub seed: u64,
}

impl Default for DemoOptions {
    fn default() -> Self {
        DemoOptions { perturb: 0.0, rollouts: 0, restarts: 0, seed: 0 }
    }
}

impl DemoOptions {
    /// Checks the ranges.
    pub fn check(&self) -> Result<()> {
        if !(0.0..1.0).contains(&self.perturb) {
            return Err(Error::Invalid(format!("perturb must lie in [0, 1), not {}", self.perturb)));
        }
        Ok(())
    }
}

/// One perturbed rollout of `route`: see [`DemoOptions`]. Stops at the goal or after
/// `4 × optimal steps + 64` steps.
pub fn perturbed_rollout(
    map: &str,
    world: &World,
    route_index: usize,
    route: &Route,
    perturb: f64,
    rng: &mut impl rand::Rng,
) -> Result<Vec<DemoRow>> {
    drive_expert(map, world, route_index, route, |world, pose, expert| {
        if perturb <= 0.0 || !rng.random_bool(perturb) {
            return expert;
        }
        let legal: Vec<Action> = Action::ALL
            .into_iter()
            .filter(|&a| a != expert && matches!(step(world.grid(), pose, a), StepOutcome::Moved { .. }))
            .collect();
        if legal.is_empty() {
            expert
        } else {
            legal[rng.random_range(0..legal.len())]
        }
    })
}

/// As [`expert_demonstrations`], with the perturbed rollouts of `options` after each route's
/// clean run. Deterministic for a seed, whatever the number of threads.
pub fn expert_demonstrations_with(sources: &[DemoSource<'_>], options: &DemoOptions) -> Result<Vec<DemoRow>> {
    options.check()?;
    let jobs: Vec<(usize, usize)> =
        sources.iter().enumerate().flat_map(|(s, src)| (0..src.routes.len()).map(move |r| (s, r))).collect();
    let per_route: Vec<Vec<DemoRow>> = jobs
        .par_iter()
        .enumerate()
        .map(|(j, &(s, r))| {
            let src = &sources[s];
            let mut rows = demonstrate_route(src.map, src.world, r, &src.routes[r])?;
            let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(
                crate::episode::derive_seed(options.seed, j as u64),
            );
            if options.restarts > 0 {
                let route = &src.routes[r];
                let cells = crate::expert::astar(src.world.grid(), route.start, route.goal)
                    .map(|p| p.cells)
                    .unwrap_or_default();
                for _ in 0..options.restarts {
                    if cells.is_empty() {
                        break;
                    }
                    let mut start = None;
                    for _ in 0..32 {
                        use rand::Rng;
                        let c = cells[rng.random_range(0..cells.len())]
                            .offset(rng.random_range(-2..=2), rng.random_range(-2..=2));
                        if c != route.goal && src.world.grid().is_reachable(c, route.goal) {
                            start = Some(c);
                            break;
                        }
                    }
                    if let Some(c) = start {
                        use rand::Rng;
                        let heading = crate::robot::Heading::new(rng.random_range(0..8)).expect("0..8");
                        let restart = Route { start: c, goal: route.goal, heading: Some(heading) };
                        rows.extend(perturbed_rollout(src.map, src.world, r, &restart, 0.0, &mut rng)?);
                    }
                }
            }
            if options.perturb > 0.0 {
                for _ in 0..options.rollouts {
                    rows.extend(perturbed_rollout(
                        src.map,
                        src.world,
                        r,
                        &src.routes[r],
                        options.perturb,
                        &mut rng,
                    )?);
                }
            }
            Ok(rows)
        })
        .collect::<Result<_>>()?;
    Ok(per_route.into_iter().flatten().collect())
}

/// Demonstrations of every route of every source, in parallel over routes; rows come out in
/// source order, then route order, then step order, whatever the number of threads.
///
/// ```
/// use lfdnav_core::demos::{expert_demonstrations, DemoSource};
/// use lfdnav_core::{Action, Cell, OccupancyGrid, Route, SonarConfig, World};
/// let world = World::new(OccupancyGrid::new(8, 8), SonarConfig::default()).unwrap();
/// let routes = [Route::new(Cell::new(0, 0), Cell::new(5, 0))];
/// let rows = expert_demonstrations(&[DemoSource { map: "open", world: &world, routes: &routes }]).unwrap();
/// assert_eq!(rows.len(), 5);
/// assert!(rows.iter().all(|r| r.action == Action::Forward));
/// assert_eq!(rows[4].features[10], 1.0); // DR one step before the goal
/// ```
pub fn expert_demonstrations(sources: &[DemoSource<'_>]) -> Result<Vec<DemoRow>> {
    let jobs: Vec<(usize, usize)> =
        sources.iter().enumerate().flat_map(|(s, src)| (0..src.routes.len()).map(move |r| (s, r))).collect();
    let per_route: Vec<Vec<DemoRow>> = jobs
        .par_iter()
        .map(|&(s, r)| {
            let src = &sources[s];
            demonstrate_route(src.map, src.world, r, &src.routes[r])
        })
        .collect::<Result<_>>()?;
    Ok(per_route.into_iter().flatten().collect())
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `rows` as CSV with [`DEMO_HEADER`] to `path`, through a temporary file in the same
/// folder renamed into place.
pub fn write_demos_csv(path: &Path, rows: &[DemoRow]) -> Result<()> {
    let tmp = temp_path(path);
    let result = (|| -> Result<()> {
        let file = File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        let mut w = csv::Writer::from_writer(BufWriter::new(file));
        let csv_err = |e: csv::Error| Error::Invalid(format!("{}: {e}", tmp.display()));
        w.write_record(DEMO_HEADER).map_err(csv_err)?;
        let mut record: Vec<String> = Vec::with_capacity(15);
        for r in rows {
            record.clear();
            record.push(r.map.clone());
            record.push(r.route.to_string());
            record.push(r.step.to_string());
            record.extend(r.features.iter().map(|f| f.to_string()));
            record.push(r.action.index().to_string());
            w.write_record(&record).map_err(csv_err)?;
        }
        let mut inner = w.into_inner().map_err(|e| Error::Invalid(format!("{}: {e}", tmp.display())))?;
        inner.flush().map_err(|e| Error::io(&tmp, e))?;
        inner.get_ref().sync_all().map_err(|e| Error::io(&tmp, e))?;
        Ok(())
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// Reads a demonstrations CSV. The header must be [`DEMO_HEADER`]; a malformed row is an
/// [`Error::Parse`] naming the file and the 1-based line.
pub fn read_demos_csv(path: &Path) -> Result<Vec<DemoRow>> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let mut reader = csv::ReaderBuilder::new().has_headers(true).flexible(true).from_reader(file);
    let headers = reader.headers().map_err(|e| csv_parse_error(path, e))?.clone();
    if headers.iter().ne(DEMO_HEADER.iter().copied()) {
        return Err(Error::parse(
            path,
            1,
            format!("header is {:?}, expected {}", headers.iter().collect::<Vec<_>>(), DEMO_HEADER.join(",")),
        ));
    }
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| csv_parse_error(path, e))?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        let bad = |msg: String| Error::parse(path, line, msg);
        if record.len() != DEMO_HEADER.len() {
            return Err(bad(format!("{} fields, expected {}", record.len(), DEMO_HEADER.len())));
        }
        let int = |i: usize| -> Result<usize> {
            record[i]
                .trim()
                .parse()
                .map_err(|_| bad(format!("{} = {:?} is not an integer", DEMO_HEADER[i], &record[i])))
        };
        let mut features = [0.0f32; 11];
        for (k, f) in features.iter_mut().enumerate() {
            let field = &record[3 + k];
            *f =
                field.trim().parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                    bad(format!("{} = {field:?} is not a finite number", DEMO_HEADER[3 + k]))
                })?;
        }
        let a = int(14)?;
        let action = Action::from_index(a).ok_or_else(|| bad(format!("action {a} is not in 0..7")))?;
        rows.push(DemoRow { map: record[0].to_string(), route: int(1)?, step: int(2)?, features, action });
    }
    Ok(rows)
}

fn csv_parse_error(path: &Path, e: csv::Error) -> Error {
    let line = e.position().map_or(0, |p| p.line() as usize);
    Error::parse(path, line, e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Cell, OccupancyGrid};
    use crate::sonar::SonarConfig;

    fn sample() -> (World, Vec<Route>) {
        let mut g = OccupancyGrid::new(20, 20);
        g.fill_rect(8, 0, 9, 14, true);
        let w = World::new(g, SonarConfig::default()).unwrap();
        let routes = vec![
            Route::new(Cell::new(1, 1), Cell::new(18, 1)),
            Route::new(Cell::new(18, 18), Cell::new(2, 3)),
            Route {
                start: Cell::new(5, 5),
                goal: Cell::new(5, 6),
                heading: Some(crate::Heading::new(2).unwrap()),
            },
        ];
        (w, routes)
    }

    #[test]
    fn extra_rollouts_add_off_path_states_labelled_optimally() {
        let (w, routes) = sample();
        let src = [DemoSource { map: "m", world: &w, routes: &routes }];
        let clean = expert_demonstrations(&src).unwrap();
        let opts = DemoOptions { perturb: 0.3, rollouts: 2, restarts: 3, seed: 9 };
        let more = expert_demonstrations_with(&src, &opts).unwrap();
        assert!(more.len() > clean.len());
        assert_eq!(more, expert_demonstrations_with(&src, &opts).unwrap(), "seeded");
        let other = expert_demonstrations_with(&src, &DemoOptions { seed: 10, ..opts }).unwrap();
        assert_ne!(more, other);
        let on_path: std::collections::HashSet<Vec<u32>> =
            clean.iter().map(|r| r.features.iter().map(|f| f.to_bits()).collect()).collect();
        assert!(more
            .iter()
            .any(|r| !on_path.contains(&r.features.iter().map(|f| f.to_bits()).collect::<Vec<_>>())));
        // No extras by default: exactly the paper's demonstrations.
        assert_eq!(expert_demonstrations_with(&src, &DemoOptions::default()).unwrap(), clean);
        assert!(DemoOptions { perturb: 1.0, ..opts }.check().is_err());
    }

    #[test]
    fn rows_follow_an_optimal_path() {
        let (w, routes) = sample();
        let rows = expert_demonstrations(&[DemoSource { map: "m", world: &w, routes: &routes }]).unwrap();
        for (r, route) in routes.iter().enumerate() {
            let mine: Vec<&DemoRow> = rows.iter().filter(|x| x.route == r).collect();
            let steps = w.goal(route.goal).unwrap().field.steps(route.start).unwrap();
            assert_eq!(mine.len(), steps);
            assert!(mine.iter().enumerate().all(|(i, x)| x.step == i));
        }
        // Facing North with the goal one cell South: the expert moves back.
        assert_eq!(rows.last().unwrap().action, Action::Back);
        // Row order is source, route, step.
        assert!(rows.windows(2).all(|p| (p[0].route, p[0].step) < (p[1].route, p[1].step)));
    }

    #[test]
    fn unreachable_route_is_an_error() {
        let mut g = OccupancyGrid::new(5, 5);
        g.fill_rect(2, 0, 2, 4, true);
        let w = World::new(g, SonarConfig::default()).unwrap();
        let routes = [Route::new(Cell::new(0, 0), Cell::new(4, 4))];
        let e =
            expert_demonstrations(&[DemoSource { map: "split", world: &w, routes: &routes }]).unwrap_err();
        assert!(e.to_string().contains("split route 0"), "{e}");
    }

    #[test]
    fn csv_round_trip_and_errors() {
        let (w, routes) = sample();
        let rows = expert_demonstrations(&[DemoSource { map: "m,1", world: &w, routes: &routes }]).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("demos.csv");
        write_demos_csv(&path, &rows).unwrap();
        assert_eq!(read_demos_csv(&path).unwrap(), rows);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("map,route,step,d1,d2,d3,d4,d5,d6,d7,d8,gr,dg,dr,action\n"));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");

        let bad = dir.path().join("bad.csv");
        let header = DEMO_HEADER.join(",");
        std::fs::write(
            &bad,
            format!("{header}\nm,0,0,1,1,1,1,1,1,1,1,0,0,3,2\nm,0,1,1,1,x,1,1,1,1,1,0,0,3,2\n"),
        )
        .unwrap();
        let e = read_demos_csv(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.csv:3") && e.contains("d3"), "{e}");
        std::fs::write(&bad, format!("{header}\nm,0,0,1,1,1,1,1,1,1,1,0,0,3,8\n")).unwrap();
        assert!(read_demos_csv(&bad).unwrap_err().to_string().contains("bad.csv:2"));
        std::fs::write(&bad, format!("{header}\nm,0,0,1,1\n")).unwrap();
        assert!(read_demos_csv(&bad).unwrap_err().to_string().contains("bad.csv:2"));
        std::fs::write(&bad, "map,route\n").unwrap();
        assert!(read_demos_csv(&bad).unwrap_err().to_string().contains("bad.csv:1"));
    }
}
