//! `lfdnav._lfdnav.NavSim`: one episode at a time, step by step — the engine of `lfdnav.NavEnv`.
//!
//! Each episode is a [`lfdnav_core::episode::Episode`], the core crate's own stepper, so an
//! episode here follows exactly the rules of `lfdnav eval` and `lfdnav.evaluate`: actuation slip,
//! collisions, the goal, loop detection, the step limit, sonar noise and the memory features.
//!
//! Rewards: `+10` on entering the goal cell, `−10` on a collision, otherwise the progress along
//! the expert's cost-to-go (cost before − cost after, in cells) minus `0.01` per step.
//!
//! Loop detection: an agent driving the simulator from outside may not be a deterministic
//! function of what it sees, and then a repeated (cell, heading) does not mean it cycles forever;
//! so it is off unless asked for (`detect_loops=True`), and then, as in the core crate, applies
//! only with noise-free sonars and no slip.

use std::ops::Deref;
use std::sync::Arc;

use lfdnav_core::episode::{run_episode, Episode, EpisodeConfig, ExpertPolicy, StepLimit};
use lfdnav_core::memory::{FeatureSet, MAX_FEATURES};
use lfdnav_core::render::{render_rgb, RenderOptions, Trajectory, POLICY_COLOUR};
use lfdnav_core::{Action, MapSet, Outcome, Pose, World};
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

use crate::errors::core_err;
use crate::mapset::{sonar_config, PyMapSet};

/// Reward for reaching the goal.
const GOAL_REWARD: f64 = 10.0;
/// Reward for a collision.
const COLLISION_REWARD: f64 = -10.0;
/// Cost of every step.
const STEP_COST: f64 = 0.01;

/// One world of a map set, as an episode holds it: the set's worlds and the map's index.
#[derive(Debug, Clone)]
struct MapWorld {
    worlds: Arc<Vec<World>>,
    map: usize,
}

impl Deref for MapWorld {
    type Target = World;
    fn deref(&self) -> &World {
        &self.worlds[self.map]
    }
}

/// The episode under way.
#[derive(Debug)]
struct Running {
    route_index: usize,
    map: usize,
    episode: Episode<MapWorld>,
}

/// Steps the robot through episodes on the routes of a map set.
#[pyclass(module = "lfdnav._lfdnav", name = "NavSim")]
#[derive(Debug)]
pub struct NavSim {
    set: Arc<MapSet>,
    worlds: Arc<Vec<World>>,
    features: FeatureSet,
    sonar_sigma: f32,
    slip: f32,
    detect_loops: bool,
    running: Option<Running>,
}

/// Checks that `value` of argument `name` lies in `[0, 1]`.
fn check_unit(name: &str, value: f32) -> PyResult<()> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!("{name} must lie in [0, 1], not {value}")))
    }
}

/// `outcome` as its name, for Python.
fn outcome_name(outcome: Option<Outcome>) -> Option<&'static str> {
    outcome.map(Outcome::name)
}

impl NavSim {
    fn current(&self) -> PyResult<&Running> {
        self.running.as_ref().ok_or_else(|| PyRuntimeError::new_err("call reset() before step()"))
    }

    fn config(&self, max_steps: Option<usize>, seed: u64) -> PyResult<EpisodeConfig> {
        let step_limit = match max_steps {
            Some(0) => return Err(PyValueError::new_err("max_steps must be at least 1, not 0")),
            Some(n) => StepLimit::Fixed(n),
            None => StepLimit::default(),
        };
        Ok(EpisodeConfig {
            step_limit,
            loop_detection: self.detect_loops,
            noise_sigma: Some(self.sonar_sigma),
            seed,
            slip: self.slip,
        })
    }

    fn route(&self, route_index: usize) -> PyResult<lfdnav_core::MapRoute> {
        self.set.routes().get(route_index).copied().ok_or_else(|| {
            PyIndexError::new_err(format!("route {route_index} of {}", self.set.routes().len()))
        })
    }

    fn observation<'py>(&self, py: Python<'py>, r: &Running) -> Bound<'py, PyArray1<f32>> {
        let mut buf = [0.0; MAX_FEATURES];
        PyArray1::from_slice(py, self.features.fill(r.episode.observation(), r.episode.memory(), &mut buf))
    }

    fn info<'py>(
        &self,
        py: Python<'py>,
        r: &Running,
        executed: Option<Action>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let e = &r.episode;
        let d = PyDict::new(py);
        let pose = e.pose();
        d.set_item("expert_action", e.expert_action().map(|a| a.index() as i64).unwrap_or(-1))?;
        d.set_item("executed_action", executed.map(Action::index))?;
        d.set_item("pose", (pose.cell.x, pose.cell.y, pose.heading.index()))?;
        d.set_item("goal", (e.route().goal.x, e.route().goal.y))?;
        d.set_item("map", &self.set.maps()[r.map].name)?;
        d.set_item("route", r.route_index)?;
        d.set_item("steps", e.steps())?;
        d.set_item("max_steps", e.step_limit())?;
        d.set_item("path_length", e.path_length())?;
        d.set_item("optimal_length", e.optimal_length())?;
        d.set_item("outcome", outcome_name(e.outcome()))?;
        Ok(d)
    }
}

/// A pose as `(x, y, heading)`.
fn pose_tuple(p: &Pose) -> (i32, i32, u8) {
    (p.cell.x, p.cell.y, p.heading.index())
}

#[pymethods]
impl NavSim {
    /// A simulator over the routes of `maps`: sonar range `sonar_range` (cells, default 10),
    /// sonar noise σ `sonar_sigma` (fraction of the range, in [0, 1]), actuation slip probability
    /// `slip` (in [0, 1]), observations of feature set `features` (`"paper"`, 11 numbers, or
    /// `"memory"`, 13), and loop detection when `detect_loops`.
    #[new]
    #[pyo3(signature = (maps, sonar_range=None, sonar_sigma=0.0, slip=0.0, features="paper", detect_loops=false))]
    fn new(
        py: Python<'_>,
        maps: &PyMapSet,
        sonar_range: Option<f32>,
        sonar_sigma: f32,
        slip: f32,
        features: &str,
        detect_loops: bool,
    ) -> PyResult<Self> {
        if maps.set.routes().is_empty() {
            return Err(PyValueError::new_err("the map set has no routes"));
        }
        let sonar = sonar_config(sonar_range)?;
        check_unit("sonar_sigma", sonar_sigma)?;
        check_unit("slip", slip)?;
        let features = features.parse::<FeatureSet>().map_err(|_| {
            PyValueError::new_err(format!("features must be 'paper' or 'memory', not {features:?}"))
        })?;
        Ok(NavSim {
            set: maps.set.clone(),
            worlds: maps.worlds_with(py, sonar)?,
            features,
            sonar_sigma,
            slip,
            detect_loops,
            running: None,
        })
    }

    /// Number of routes.
    #[getter]
    fn n_routes(&self) -> usize {
        self.set.routes().len()
    }

    /// Number of observation features (11 for `"paper"`, 13 for `"memory"`).
    #[getter]
    fn n_features(&self) -> usize {
        self.features.len()
    }

    /// The feature set's name (`"paper"` or `"memory"`).
    #[getter]
    fn features(&self) -> &'static str {
        self.features.name()
    }

    /// The observation's column names.
    #[getter]
    fn feature_names(&self) -> Vec<&'static str> {
        self.features.names().to_vec()
    }

    /// The sonar range R in cells.
    #[getter]
    fn sonar_range(&self) -> f32 {
        self.worlds[0].sonar_config().max_range
    }

    /// The sonar noise σ (fraction of R).
    #[getter]
    fn sonar_sigma(&self) -> f32 {
        self.sonar_sigma
    }

    /// The actuation slip probability.
    #[getter]
    fn slip(&self) -> f32 {
        self.slip
    }

    /// Whether loop detection was asked for.
    #[getter]
    fn detect_loops(&self) -> bool {
        self.detect_loops
    }

    /// The largest step limit of any route (`max_steps` if given): a bound of the `visits`
    /// feature, which never exceeds the steps taken.
    #[pyo3(signature = (max_steps=None))]
    fn max_step_limit(&self, py: Python<'_>, max_steps: Option<usize>) -> PyResult<usize> {
        if let Some(n) = max_steps {
            return Ok(n);
        }
        let (set, worlds) = (self.set.clone(), self.worlds.clone());
        py.detach(move || {
            set.routes()
                .par_iter()
                .map(|r| {
                    let world = &worlds[r.map];
                    let grid = world.grid();
                    let steps = world.goal(r.route.goal)?.field.steps(r.route.start);
                    Ok(StepLimit::default().resolve(steps, grid.width(), grid.height()))
                })
                .try_reduce(|| 0, |a, b| Ok(a.max(b)))
        })
        .map_err(core_err)
    }

    /// Starts an episode on route `route_index`, its sonar noise and slip drawn from streams
    /// seeded by `seed`; `max_steps` defaults to 4× the optimal number of steps (at least 64).
    /// Returns `(observation, info)`.
    #[pyo3(signature = (route_index, max_steps=None, seed=0))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        route_index: usize,
        max_steps: Option<usize>,
        seed: u64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let r = self.route(route_index)?;
        let config = self.config(max_steps, seed)?;
        let world = MapWorld { worlds: self.worlds.clone(), map: r.map };
        let episode = Episode::new(world, &r.route, &config, seed, true).map_err(core_err)?;
        let running = Running { route_index, map: r.map, episode };
        let out = (self.observation(py, &running), self.info(py, &running, None)?);
        self.running = Some(running);
        Ok(out)
    }

    /// Takes action `action` (0..7): `(observation, reward, terminated, truncated, info)`.
    /// `terminated` on success or collision, `truncated` at the step limit or a detected loop.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>)> {
        let a = usize::try_from(action).ok().and_then(Action::from_index).ok_or_else(|| {
            PyValueError::new_err(format!("action {action} is not in 0..{}", Action::COUNT - 1))
        })?;
        let mut running =
            self.running.take().ok_or_else(|| PyRuntimeError::new_err("call reset() before step()"))?;
        if running.episode.is_done() {
            self.running = Some(running);
            return Err(PyRuntimeError::new_err("the episode has ended; call reset()"));
        }
        let cost = |e: &Episode<MapWorld>| e.goal().field.cost(e.pose().cell);
        let before = cost(&running.episode).unwrap_or(0.0);
        let report = running.episode.step(a);
        let report = match report {
            Ok(r) => r,
            Err(e) => {
                self.running = Some(running);
                return Err(core_err(e));
            }
        };
        let reward = match report.outcome {
            Some(Outcome::Success) => GOAL_REWARD,
            Some(Outcome::Collision) => COLLISION_REWARD,
            _ => before - cost(&running.episode).unwrap_or(before) - STEP_COST,
        };
        let terminated = report.outcome.is_some_and(Outcome::is_terminal);
        let truncated = report.outcome.is_some_and(|o| !o.is_terminal());
        let out = (
            self.observation(py, &running),
            reward,
            terminated,
            truncated,
            self.info(py, &running, Some(report.executed))?,
        );
        self.running = Some(running);
        Ok(out)
    }

    /// The core crate's own episode of the A\* expert on route `route_index` with this
    /// simulator's sonar, noise and slip (`run_episode` with the expert policy, seeded by
    /// `seed`): a dict with `outcome`, `steps`, `path_length`, `optimal_length` and
    /// `trajectory` (the poses `(x, y, heading)`, the start first). The reference an episode
    /// stepped with `info["expert_action"]` and the same seed reproduces.
    #[pyo3(signature = (route_index, max_steps=None, seed=0))]
    fn expert_episode<'py>(
        &self,
        py: Python<'py>,
        route_index: usize,
        max_steps: Option<usize>,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let r = self.route(route_index)?;
        let config = self.config(max_steps, seed)?;
        let res =
            run_episode(&self.worlds[r.map], &r.route, &mut ExpertPolicy, &config, seed).map_err(core_err)?;
        let d = PyDict::new(py);
        d.set_item("outcome", res.outcome.name())?;
        d.set_item("steps", res.steps)?;
        d.set_item("path_length", res.path_length)?;
        d.set_item("optimal_length", res.optimal_length)?;
        d.set_item("trajectory", PyList::new(py, res.trajectory.iter().map(pose_tuple))?)?;
        Ok(d)
    }

    /// The poses of the current episode so far, `(x, y, heading)`, the start first.
    fn trajectory(&self) -> PyResult<Vec<(i32, i32, u8)>> {
        Ok(self.current()?.episode.trajectory().iter().map(pose_tuple).collect())
    }

    /// The map with the trajectory so far, start and goal: uint8 `(H, W, 3)`, `scale` pixels per cell.
    #[pyo3(signature = (scale=8))]
    fn render<'py>(&self, py: Python<'py>, scale: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let r = self.current()?;
        let e = &r.episode;
        let cells = e.trajectory().iter().map(|p| p.cell).collect();
        let traj = Trajectory::new(cells, POLICY_COLOUR, "");
        let opts = RenderOptions { scale, legend: false, ..RenderOptions::default() };
        let img = render_rgb(e.world().grid(), &[traj], Some(e.route().start), Some(e.route().goal), &opts)
            .map_err(core_err)?;
        PyArray1::from_vec(py, img.pixels).reshape([img.height, img.width, 3])
    }
}
