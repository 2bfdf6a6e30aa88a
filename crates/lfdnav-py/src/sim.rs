//! `lfdnav._lfdnav.NavSim`: one episode at a time, step by step — the engine of `lfdnav.NavEnv`.
//!
//! Rewards: `+10` on entering the goal cell, `−10` on a collision, otherwise the progress along
//! the expert's cost-to-go (cost before − cost after, in cells) minus `0.01` per step.

use std::sync::Arc;

use lfdnav_core::episode::StepLimit;
use lfdnav_core::render::{render_rgb, RenderOptions, Trajectory, POLICY_COLOUR};
use lfdnav_core::{step, Action, MapSet, Pose, Route, StepOutcome, World};
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::core_err;
use crate::mapset::PyMapSet;

/// Reward for reaching the goal.
const GOAL_REWARD: f64 = 10.0;
/// Reward for a collision.
const COLLISION_REWARD: f64 = -10.0;
/// Cost of every step.
const STEP_COST: f64 = 0.01;

#[derive(Debug)]
struct Episode {
    route_index: usize,
    map: usize,
    route: Route,
    pose: Pose,
    steps: usize,
    limit: usize,
    path_length: f64,
    cells: Vec<lfdnav_core::Cell>,
    done: bool,
}

/// Steps the robot through episodes on the routes of a map set.
#[pyclass(module = "lfdnav._lfdnav", name = "NavSim")]
#[derive(Debug)]
pub struct NavSim {
    set: Arc<MapSet>,
    worlds: Arc<Vec<World>>,
    episode: Option<Episode>,
}

impl NavSim {
    fn current(&self) -> PyResult<&Episode> {
        self.episode.as_ref().ok_or_else(|| PyRuntimeError::new_err("call reset() before step()"))
    }

    fn observation<'py>(&self, py: Python<'py>, e: &Episode) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let world = &self.worlds[e.map];
        let goal = world.goal(e.route.goal).map_err(core_err)?;
        Ok(PyArray1::from_slice(py, world.observe(e.pose, goal).features()))
    }

    fn info<'py>(&self, py: Python<'py>, e: &Episode, outcome: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let world = &self.worlds[e.map];
        let goal = world.goal(e.route.goal).map_err(core_err)?;
        let d = PyDict::new(py);
        let expert = goal.field.expert_action(e.pose).map(|a| a.index() as i64).unwrap_or(-1);
        d.set_item("expert_action", expert)?;
        d.set_item("pose", (e.pose.cell.x, e.pose.cell.y, e.pose.heading.index()))?;
        d.set_item("goal", (e.route.goal.x, e.route.goal.y))?;
        d.set_item("map", &self.set.maps()[e.map].name)?;
        d.set_item("route", e.route_index)?;
        d.set_item("steps", e.steps)?;
        d.set_item("max_steps", e.limit)?;
        d.set_item("path_length", e.path_length)?;
        d.set_item("optimal_length", goal.field.cost(e.route.start))?;
        d.set_item("outcome", outcome)?;
        Ok(d)
    }
}

#[pymethods]
impl NavSim {
    /// A simulator over the routes of `maps`.
    #[new]
    fn new(py: Python<'_>, maps: &PyMapSet) -> PyResult<Self> {
        if maps.set.routes().is_empty() {
            return Err(PyValueError::new_err("the map set has no routes"));
        }
        Ok(NavSim { set: maps.set.clone(), worlds: maps.worlds(py)?, episode: None })
    }

    /// Number of routes.
    #[getter]
    fn n_routes(&self) -> usize {
        self.set.routes().len()
    }

    /// Starts an episode on route `route_index`; `max_steps` defaults to 4× the optimal number of
    /// steps (at least 64). Returns `(observation, info)`.
    #[pyo3(signature = (route_index, max_steps=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        route_index: usize,
        max_steps: Option<usize>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let r = *self.set.routes().get(route_index).ok_or_else(|| {
            PyIndexError::new_err(format!("route {route_index} of {}", self.set.routes().len()))
        })?;
        let world = &self.worlds[r.map];
        let goal = world.goal(r.route.goal).map_err(core_err)?;
        let grid = world.grid();
        let limit = max_steps.unwrap_or_else(|| {
            StepLimit::default().resolve(goal.field.steps(r.route.start), grid.width(), grid.height())
        });
        let pose = world.start_pose(&r.route);
        let e = Episode {
            route_index,
            map: r.map,
            route: r.route,
            pose,
            steps: 0,
            limit,
            path_length: 0.0,
            cells: vec![pose.cell],
            done: false,
        };
        let out = (self.observation(py, &e)?, self.info(py, &e, None)?);
        self.episode = Some(e);
        Ok(out)
    }

    /// Takes action `action` (0..7): `(observation, reward, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>)> {
        let a = usize::try_from(action)
            .ok()
            .and_then(Action::from_index)
            .ok_or_else(|| PyValueError::new_err(format!("action {action} is not in 0..7")))?;
        let e = self.current()?;
        if e.done {
            return Err(PyRuntimeError::new_err("the episode has ended; call reset()"));
        }
        let world = &self.worlds[e.map];
        let goal = world.goal(e.route.goal).map_err(core_err)?;
        let before = goal.field.cost(e.pose.cell).unwrap_or(0.0);
        let mut e = self.episode.take().expect("checked above");
        let (reward, terminated, outcome) = match step(world.grid(), e.pose, a) {
            StepOutcome::Collision => {
                e.done = true;
                (COLLISION_REWARD, true, Some("collision"))
            }
            StepOutcome::Moved { pose, length } => {
                e.pose = pose;
                e.steps += 1;
                e.path_length += length;
                e.cells.push(pose.cell);
                if pose.cell == e.route.goal {
                    e.done = true;
                    (GOAL_REWARD, true, Some("success"))
                } else {
                    let after = goal.field.cost(pose.cell).unwrap_or(before);
                    (before - after - STEP_COST, false, None)
                }
            }
        };
        let truncated = !terminated && e.steps >= e.limit;
        if truncated {
            e.done = true;
        }
        let outcome = outcome.or(truncated.then_some("step_limit"));
        let out = (self.observation(py, &e)?, reward, terminated, truncated, self.info(py, &e, outcome)?);
        self.episode = Some(e);
        Ok(out)
    }

    /// The map with the trajectory so far, start and goal: uint8 `(H, W, 3)`, `scale` pixels per cell.
    #[pyo3(signature = (scale=8))]
    fn render<'py>(&self, py: Python<'py>, scale: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let e = self.current()?;
        let world = &self.worlds[e.map];
        let traj = Trajectory::new(e.cells.clone(), POLICY_COLOUR, "");
        let opts = RenderOptions { scale, legend: false, ..RenderOptions::default() };
        let img = render_rgb(world.grid(), &[traj], Some(e.route.start), Some(e.route.goal), &opts)
            .map_err(core_err)?;
        PyArray1::from_vec(py, img.pixels).reshape([img.height, img.width, 3])
    }
}
