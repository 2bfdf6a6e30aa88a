//! `lfdnav._lfdnav.VecNavSim`: `N` environments stepped in one call — the engine of
//! `lfdnav.VecNavEnv`. A thin layer over [`lfdnav::sim::VecEpisodes`]: it checks the arguments,
//! steps the environments off the interpreter and writes what they report into numpy arrays.

use lfdnav::core::Action;
use lfdnav::sim::{Autoreset, EnvSlot, VecEpisodes};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::lib_err;
use crate::mapset::PyMapSet;
use crate::sim::{action_of, EnvArgs, EnvSettings};

/// The largest number of environments of one vector (each holds an episode of a few kB).
pub const MAX_ENVS: usize = 1 << 20;

/// `N` environments over the routes of a map set, stepped together.
#[pyclass(module = "lfdnav._lfdnav", name = "VecNavSim")]
pub struct VecNavSim {
    set: std::sync::Arc<lfdnav::loaded::LoadedSet>,
    envs: Option<VecEpisodes>,
    /// Whether `reset` was called: Gymnasium's vector environments are reset before they step.
    started: bool,
}

/// Columns of the slots as numpy arrays.
struct Columns<'a>(&'a [EnvSlot]);

impl Columns<'_> {
    fn map<'py, T: numpy::Element>(
        &self,
        py: Python<'py>,
        f: impl Fn(&EnvSlot) -> T,
    ) -> Bound<'py, PyArray1<T>> {
        self.0.iter().map(f).collect::<Vec<T>>().into_pyarray(py)
    }

    /// A `(N, width)` array whose row `i` is what `f` pushes for slot `i` (`width` values).
    fn rows<'py, T: numpy::Element + Copy>(
        &self,
        py: Python<'py>,
        width: usize,
        f: impl Fn(&EnvSlot, &mut Vec<T>),
    ) -> PyResult<Bound<'py, PyArray2<T>>> {
        let mut flat: Vec<T> = Vec::with_capacity(self.0.len() * width);
        for s in self.0 {
            f(s, &mut flat);
        }
        let a = Array2::from_shape_vec((self.0.len(), width), flat)
            .map_err(|e| PyRuntimeError::new_err(format!("internal shape error: {e}")))?;
        Ok(a.into_pyarray(py))
    }
}

/// The outcome's code in `info["outcome"]`: its index in `OUTCOME_NAMES`, −1 while running.
fn outcome_code(o: Option<lfdnav::core::Outcome>) -> i8 {
    o.map_or(-1, |o| o.index() as i8)
}

impl VecNavSim {
    fn envs(&self) -> PyResult<&VecEpisodes> {
        self.envs.as_ref().ok_or_else(|| PyRuntimeError::new_err("the environment is closed"))
    }

    fn envs_mut(&mut self) -> PyResult<&mut VecEpisodes> {
        self.envs.as_mut().ok_or_else(|| PyRuntimeError::new_err("the environment is closed"))
    }

    /// The observations, `(N, n_features)` float32.
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let envs = self.envs()?;
        let n = envs.features().len();
        Columns(envs.slots()).rows(py, n, |s, out| out.extend_from_slice(&s.observation[..n]))
    }

    /// `info`: one array per key, one entry per environment.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let envs = self.envs()?;
        let c = Columns(envs.slots());
        let d = PyDict::new(py);
        d.set_item("expert_action", c.map(py, |s| s.expert_action.map_or(-1, |a| a.index() as i64)))?;
        d.set_item("executed_action", c.map(py, |s| s.executed_action.map_or(-1, |a| a.index() as i64)))?;
        d.set_item(
            "pose",
            c.rows(py, 3, |s, out| {
                out.extend([s.pose.cell.x, s.pose.cell.y, s.pose.heading.index() as i32])
            })?,
        )?;
        d.set_item("goal", c.rows(py, 2, |s, out| out.extend([s.goal.x, s.goal.y]))?)?;
        d.set_item("map", c.map(py, |s| s.map as i64))?;
        d.set_item("route", c.map(py, |s| s.route as i64))?;
        d.set_item("steps", c.map(py, |s| s.steps as i64))?;
        d.set_item("max_steps", c.map(py, |s| s.max_steps as i64))?;
        d.set_item("path_length", c.map(py, |s| s.path_length))?;
        d.set_item("optimal_length", c.map(py, |s| s.optimal_length.unwrap_or(f64::NAN)))?;
        d.set_item("outcome", c.map(py, |s| outcome_code(s.outcome)))?;
        if envs.autoreset() == Autoreset::SameStep {
            let n = envs.features().len();
            let ended: Vec<bool> = envs.slots().iter().map(|s| s.ended.is_some()).collect();
            let final_obs = c.rows(py, n, |s, out| match &s.ended {
                Some(e) => out.extend_from_slice(&e.observation[..n]),
                None => out.extend(std::iter::repeat_n(0.0, n)),
            })?;
            d.set_item("final_obs", final_obs)?;
            d.set_item("_final_obs", ended.clone().into_pyarray(py))?;
            d.set_item("final_outcome", c.map(py, |s| outcome_code(s.ended.map(|e| e.outcome))))?;
            d.set_item("final_steps", c.map(py, |s| s.ended.map_or(-1, |e| e.steps as i64)))?;
            d.set_item("final_path_length", c.map(py, |s| s.ended.map_or(f64::NAN, |e| e.path_length)))?;
            d.set_item("final_route", c.map(py, |s| s.ended.map_or(-1, |e| e.route as i64)))?;
            d.set_item("_final_info", ended.into_pyarray(py))?;
        }
        Ok(d)
    }
}

#[pymethods]
impl VecNavSim {
    /// `num_envs` environments over the routes of `maps` with `settings` (as `NavSim`'s), with
    /// autoreset mode `autoreset` (`"NextStep"`, `"SameStep"` or `"Disabled"`, Gymnasium's
    /// names), started reset with `seed` (environment `i` on the stream seeded `seed + i`).
    #[new]
    #[pyo3(signature = (maps, num_envs, seed, settings, autoreset="NextStep"))]
    fn new(
        py: Python<'_>,
        maps: &PyMapSet,
        num_envs: i64,
        seed: u64,
        settings: EnvArgs,
        autoreset: &str,
    ) -> PyResult<Self> {
        let n = usize::try_from(num_envs).ok().filter(|n| (1..=MAX_ENVS).contains(n)).ok_or_else(|| {
            PyValueError::new_err(format!("num_envs must be in 1..={MAX_ENVS}, not {num_envs}"))
        })?;
        let mode: Autoreset = autoreset.parse().map_err(lib_err)?;
        let s = EnvSettings::new(py, maps, &settings)?;
        let mut envs = VecEpisodes::new(&s.loaded, n, s.config, s.features, mode).map_err(lib_err)?;
        envs.reset(Some(seed), None).map_err(lib_err)?;
        Ok(VecNavSim { set: s.loaded, envs: Some(envs), started: false })
    }

    /// The number of environments.
    #[getter]
    fn num_envs(&self) -> PyResult<usize> {
        Ok(self.envs()?.num_envs())
    }

    /// The autoreset mode's Gymnasium name.
    #[getter]
    fn autoreset(&self) -> PyResult<&'static str> {
        Ok(self.envs()?.autoreset().name())
    }

    /// Starts new episodes (in the environments where `mask` is true, or all): with `seed`,
    /// environment `i`'s stream restarts from `seed + i`. Returns `(observations, info)`.
    #[pyo3(signature = (seed=None, mask=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        mask: Option<PyReadonlyArray1<'py, bool>>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>)> {
        let mask: Option<Vec<bool>> = mask.map(|m| m.as_array().to_vec());
        self.envs_mut()?.reset(seed, mask.as_deref()).map_err(lib_err)?;
        self.started = true;
        Ok((self.observations(py)?, self.info(py)?))
    }

    /// Steps every environment with its action (an int64 array of `num_envs` actions 0..7):
    /// `(observations, rewards, terminated, truncated, info)`. Raises before the first `reset`,
    /// as `NavSim.step` does.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyDict>,
    )> {
        let n = self.envs()?.num_envs();
        if !self.started {
            return Err(PyRuntimeError::new_err("call reset() before step()"));
        }
        let view = actions.as_array();
        if view.len() != n {
            return Err(PyValueError::new_err(format!("{} actions for {n} environments", view.len())));
        }
        let envs = self.envs()?;
        // An environment about to be reset (NEXT_STEP autoreset) ignores its action: any value
        // is accepted there, a loop feeding back `info["expert_action"]` (-1 once it ended) too.
        let actions = view
            .iter()
            .enumerate()
            .map(|(i, &a)| if envs.ignores_next_action(i) { Ok(Action::Forward) } else { action_of(a) })
            .collect::<PyResult<Vec<Action>>>()?;
        let envs = self.envs.as_mut().ok_or_else(|| PyRuntimeError::new_err("the environment is closed"))?;
        py.detach(|| envs.step(&actions)).map_err(lib_err)?;
        let c = Columns(self.envs()?.slots());
        Ok((
            self.observations(py)?,
            c.map(py, |s| s.reward),
            c.map(py, |s| s.terminated),
            c.map(py, |s| s.truncated),
            self.info(py)?,
        ))
    }

    /// The A\* expert's action at each environment's current pose (int64; −1 at the goal or
    /// where it is unreachable).
    fn expert_actions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<i64>>> {
        Ok(Columns(self.envs()?.slots()).map(py, |s| s.expert_action.map_or(-1, |a| a.index() as i64)))
    }

    /// The map name of each map index in `info["map"]`.
    #[getter]
    fn map_names(&self) -> Vec<String> {
        self.set.set.maps().iter().map(|m| m.name.clone()).collect()
    }

    /// Frees the environments; any later call raises.
    fn close(&mut self) {
        self.envs = None;
    }

    /// Whether [`VecNavSim::close`] was called.
    #[getter]
    fn closed(&self) -> bool {
        self.envs.is_none()
    }
}
