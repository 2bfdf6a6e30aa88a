//! `lfdnav._lfdnav.NavSim`: one environment stepped from Python — the engine of `lfdnav.NavEnv`.
//!
//! It is a [`VecEpisodes`] of one environment (autoreset disabled), so a `NavEnv` episode is the
//! episode of environment 0 of a `VecNavEnv` with the same seed, and both follow exactly the
//! rules of `lfdnav eval` and `lfdnav.evaluate`: the core crate's own episode step (actuation
//! slip, collisions, the goal, loop detection, the step limit, sonar noise, the memory features)
//! and the library's step reward ([`lfdnav::sim::reward`]).
//!
//! Loop detection: an agent driving the simulator from outside may not be a deterministic
//! function of what it sees, and then a repeated (cell, heading) does not mean it cycles forever;
//! so it is off unless asked for (`detect_loops=True`), and then, as in the core crate, applies
//! only with noise-free sonars and no slip.

use std::sync::Arc;

use lfdnav::core::episode::{run_episode, EpisodeConfig, ExpertPolicy, StepLimit};
use lfdnav::core::memory::FeatureSet;
use lfdnav::core::render::{render_rgb, RenderOptions, Trajectory, POLICY_COLOUR};
use lfdnav::core::{Action, Outcome, Pose, SonarNoise};
use lfdnav::loaded::LoadedSet;
use lfdnav::sim::{Autoreset, EnvSlot, VecEpisodes};
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

use crate::errors::{core_err, lib_err};
use crate::mapset::{sonar_config, PyMapSet};

/// Checks that `value` of argument `name` lies in `[0, 1]`.
fn check_unit(name: &str, value: f32) -> PyResult<()> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!("{name} must lie in [0, 1], not {value}")))
    }
}

/// The settings every environment takes, as the Python package passes them: a dict with every
/// key (`lfdnav.env._env_settings` builds it).
#[derive(Debug, Clone, FromPyObject)]
#[pyo3(from_item_all)]
pub struct EnvArgs {
    /// Step limit (`None`: 4× the optimal number of steps, at least 64).
    pub max_steps: Option<usize>,
    /// Sonar range in cells (`None`: 10).
    pub sonar_range: Option<f32>,
    /// Sonar noise σ, a fraction of the range in [0, 1].
    pub sonar_sigma: f32,
    /// Actuation slip probability in [0, 1].
    pub slip: f32,
    /// A feature set's name (`"paper"`, `"memory"`, `"sensed"`, ...).
    pub features: String,
    /// Whether loops are detected (deterministic drivers, noise-free, no slip).
    pub detect_loops: bool,
    /// The sonar noise model: a preset (`clean`, `indoor`, `harsh`) or `key=value` pairs
    /// ([`SonarNoise`]); `sonar_sigma` is the shorthand of its `hit_sigma` (give one).
    pub sonar_noise: String,
}

impl Default for EnvArgs {
    /// The environments' defaults, the one definition Python's keyword defaults are read from
    /// ([`env_defaults`]): the core's episode defaults, the paper's features, no loop detection
    /// (an outside driver need not be deterministic: module docs).
    fn default() -> Self {
        let episode = EpisodeConfig::default();
        EnvArgs {
            max_steps: None,
            sonar_range: None,
            sonar_sigma: episode.noise_sigma.unwrap_or(0.0),
            slip: episode.slip,
            features: FeatureSet::Paper.name().to_string(),
            detect_loops: false,
            sonar_noise: episode.sonar_noise.to_string(),
        }
    }
}

/// The defaults of the settings every environment takes ([`EnvArgs`]'s `Default`), as the dict
/// `lfdnav.NavEnv`, `lfdnav.VecNavEnv`, `lfdnav.rollouts` and `lfdnav.to_minari` read their
/// keyword defaults from at import.
#[pyfunction]
pub fn env_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = EnvArgs::default();
    let out = PyDict::new(py);
    out.set_item("max_steps", d.max_steps)?;
    out.set_item("sonar_range", d.sonar_range)?;
    out.set_item("sonar_sigma", d.sonar_sigma)?;
    out.set_item("slip", d.slip)?;
    out.set_item("features", d.features)?;
    out.set_item("detect_loops", d.detect_loops)?;
    out.set_item("sonar_noise", d.sonar_noise)?;
    Ok(out)
}

/// The settings every environment takes, checked, with their arguments' names in the errors.
pub struct EnvSettings {
    /// The map set, its worlds built with the sonar model.
    pub loaded: Arc<LoadedSet>,
    /// The episode rules (step limit, noise, slip, loop detection).
    pub config: EpisodeConfig,
    /// The observation's features.
    pub features: FeatureSet,
}

impl EnvSettings {
    /// Checks and gathers the settings shared by `NavSim`, `VecNavSim` and the rollouts.
    pub fn new(py: Python<'_>, maps: &PyMapSet, a: &EnvArgs) -> PyResult<Self> {
        if maps.set.routes().is_empty() {
            return Err(PyValueError::new_err("the map set has no routes"));
        }
        let sonar = sonar_config(a.sonar_range)?;
        check_unit("sonar_sigma", a.sonar_sigma)?;
        check_unit("slip", a.slip)?;
        let features =
            a.features.parse::<FeatureSet>().map_err(|e| PyValueError::new_err(format!("features: {e}")))?;
        let sonar_noise = sonar_noise_of(&a.sonar_noise)?;
        if a.sonar_sigma > 0.0 && !sonar_noise.is_clean() {
            return Err(PyValueError::new_err(format!(
                "sonar_noise {sonar_noise} and sonar_sigma {} both set the sonar noise: give one (sonar_sigma is the model's hit_sigma)",
                a.sonar_sigma
            )));
        }
        let step_limit = match a.max_steps {
            Some(0) => return Err(PyValueError::new_err("max_steps must be at least 1, not 0")),
            Some(n) => StepLimit::Fixed(n),
            None => StepLimit::default(),
        };
        let config = EpisodeConfig {
            step_limit,
            loop_detection: a.detect_loops,
            noise_sigma: Some(a.sonar_sigma),
            seed: 0,
            slip: a.slip,
            sonar_noise,
            ..EpisodeConfig::default()
        };
        Ok(EnvSettings { loaded: maps.loaded_with(py, sonar)?, config, features })
    }
}

/// The sonar noise model of the text of argument `sonar_noise` (a preset or `key=value` pairs),
/// checked; a bad one is a `ValueError` naming `sonar_noise`.
pub fn sonar_noise_of(text: &str) -> PyResult<SonarNoise> {
    let bad = |e: String| PyValueError::new_err(format!("sonar_noise {text:?}: {e}"));
    let noise = text.parse::<SonarNoise>().map_err(|e| bad(e.to_string()))?;
    lfdnav::run::settings::check_sonar_noise("sonar_noise", &noise).map_err(|e| bad(e.to_string()))?;
    Ok(noise)
}

/// The action of Python integer `action`, or a `ValueError`.
pub fn action_of(action: i64) -> PyResult<Action> {
    usize::try_from(action)
        .ok()
        .and_then(Action::from_index)
        .ok_or_else(|| PyValueError::new_err(format!("action {action} is not in 0..{}", Action::COUNT - 1)))
}

/// A pose as `(x, y, heading)`.
fn pose_tuple(p: &Pose) -> (i32, i32, u8) {
    (p.cell.x, p.cell.y, p.heading.index())
}

/// Steps one environment through episodes on the routes of a map set.
#[pyclass(module = "lfdnav._lfdnav", name = "NavSim")]
#[derive(Debug)]
pub struct NavSim {
    loaded: Arc<LoadedSet>,
    config: EpisodeConfig,
    envs: VecEpisodes,
    started: bool,
}

impl NavSim {
    fn slot(&self) -> PyResult<&EnvSlot> {
        if !self.started {
            return Err(PyRuntimeError::new_err("call reset() before step()"));
        }
        Ok(&self.envs.slots()[0])
    }

    fn observation<'py>(&self, py: Python<'py>, s: &EnvSlot) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &s.observation[..self.envs.features().len()])
    }

    fn info<'py>(&self, py: Python<'py>, s: &EnvSlot) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("expert_action", s.expert_action.map(|a| a.index() as i64).unwrap_or(-1))?;
        d.set_item("executed_action", s.executed_action.map_or(-1, |a| a.index() as i64))?;
        d.set_item("pose", pose_tuple(&s.pose))?;
        d.set_item("goal", (s.goal.x, s.goal.y))?;
        d.set_item("map", &self.loaded.set.maps()[s.map].name)?;
        d.set_item("route", s.route)?;
        d.set_item("steps", s.steps)?;
        d.set_item("max_steps", s.max_steps)?;
        d.set_item("path_length", s.path_length)?;
        d.set_item("optimal_length", s.optimal_length)?;
        d.set_item("outcome", s.outcome.map(Outcome::name))?;
        Ok(d)
    }
}

#[pymethods]
impl NavSim {
    /// A simulator over the routes of `maps` with `settings` ([`EnvArgs`]): step limit, sonar
    /// range and noise, actuation slip, the feature set (one of the 7 of `FeatureSet`, from
    /// `"paper"`, 11 numbers, to `"full"`, 38) and loop detection.
    #[new]
    fn new(py: Python<'_>, maps: &PyMapSet, settings: EnvArgs) -> PyResult<Self> {
        let s = EnvSettings::new(py, maps, &settings)?;
        let envs =
            VecEpisodes::new(&s.loaded, 1, s.config, s.features, Autoreset::Disabled).map_err(lib_err)?;
        Ok(NavSim { loaded: s.loaded, config: s.config, envs, started: false })
    }

    /// Number of routes.
    #[getter]
    fn n_routes(&self) -> usize {
        self.loaded.n_routes()
    }

    /// Number of observation features (11 for `"paper"`, 13 for `"memory"`, up to 38 for `"full"`).
    #[getter]
    fn n_features(&self) -> usize {
        self.envs.features().len()
    }

    /// The feature set's name (`"paper"`, `"memory"`, `"tremaux"`, `"sensed"`, `"frontier"`, `"stall"`
    /// or `"full"`).
    #[getter]
    fn features(&self) -> &'static str {
        self.envs.features().name()
    }

    /// The observation's column names.
    #[getter]
    fn feature_names(&self) -> Vec<&'static str> {
        self.envs.features().names().to_vec()
    }

    /// The sonar range R in cells.
    #[getter]
    fn sonar_range(&self) -> f32 {
        self.loaded.sonar().max_range
    }

    /// The sonar noise σ (fraction of R).
    #[getter]
    fn sonar_sigma(&self) -> f32 {
        self.config.noise_sigma.unwrap_or(0.0)
    }

    /// The actuation slip probability.
    #[getter]
    fn slip(&self) -> f32 {
        self.config.slip
    }

    /// The sonar noise model, as text (`clean`, `indoor`, `hit_sigma=0.05`).
    #[getter]
    fn sonar_noise(&self) -> String {
        self.config.sonar_noise.to_string()
    }

    /// Whether loop detection was asked for.
    #[getter]
    fn detect_loops(&self) -> bool {
        self.config.loop_detection
    }

    /// The largest value of each observation column (its least is 0) on maps whose diagonal is
    /// at most `diagonal` cells, with the episodes' largest step limit: the rule of
    /// `FeatureSet::upper_bounds`, for the environment's observation space.
    fn observation_high(&self, py: Python<'_>, diagonal: f32) -> PyResult<Vec<f32>> {
        let steps = self.max_step_limit(py)?;
        Ok(self.envs.features().upper_bounds(self.sonar_range(), diagonal, steps))
    }

    /// The largest step limit of any route (`max_steps` if given): a bound of the `visits`
    /// feature, which never exceeds the steps taken.
    fn max_step_limit(&self, py: Python<'_>) -> PyResult<usize> {
        if let StepLimit::Fixed(n) = self.config.step_limit {
            return Ok(n);
        }
        let (loaded, limit) = (self.loaded.clone(), self.config.step_limit);
        py.detach(move || {
            loaded
                .set
                .routes()
                .par_iter()
                .map(|r| {
                    let world = &loaded.worlds[r.map];
                    let grid = world.grid();
                    let steps = world.goal(r.route.goal)?.field.steps(r.route.start);
                    Ok(limit.resolve(steps, grid.width(), grid.height()))
                })
                .try_reduce(|| 0, |a, b| Ok(a.max(b)))
        })
        .map_err(core_err)
    }

    /// Starts an episode: with `seed`, the first of the stream seeded `seed` (its sonar noise and
    /// slip seeded by `seed` itself); without, the next of the current stream
    /// ([`lfdnav::sim::RouteStream`]). On route `route_index` when given, else on the stream's
    /// drawn route. Returns `(observation, info)`.
    #[pyo3(signature = (route_index=None, seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        route_index: Option<usize>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        if let Some(r) = route_index.filter(|&r| r >= self.loaded.n_routes()) {
            return Err(PyIndexError::new_err(format!("route {r} of {}", self.loaded.n_routes())));
        }
        self.envs.reset_routes(seed, None, route_index).map_err(lib_err)?;
        self.started = true;
        let s = *self.slot()?;
        Ok((self.observation(py, &s), self.info(py, &s)?))
    }

    /// Takes action `action` (0..7): `(observation, reward, terminated, truncated, info)`.
    /// `terminated` on success or collision, `truncated` at the step limit or a detected loop.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>)> {
        let a = action_of(action)?;
        if self.slot()?.outcome.is_some() {
            return Err(PyRuntimeError::new_err("the episode has ended; call reset()"));
        }
        self.envs.step(&[a]).map_err(lib_err)?;
        let s = *self.slot()?;
        Ok((self.observation(py, &s), s.reward, s.terminated, s.truncated, self.info(py, &s)?))
    }

    /// The core crate's own episode of the A\* expert on route `route_index` with this
    /// simulator's sonar, noise, slip and step limit (`run_episode` with the expert policy, its
    /// noise and slip seeded by `seed`): a dict with `outcome`, `steps`, `path_length`,
    /// `optimal_length` and `trajectory` (the poses `(x, y, heading)`, the start first). The
    /// reference that `reset(route_index, seed)` stepped with `info["expert_action"]` reproduces.
    #[pyo3(signature = (route_index, seed=0))]
    fn expert_episode<'py>(
        &self,
        py: Python<'py>,
        route_index: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let r = self.loaded.set.routes().get(route_index).copied().ok_or_else(|| {
            PyIndexError::new_err(format!("route {route_index} of {}", self.loaded.n_routes()))
        })?;
        let res = run_episode(&self.loaded.worlds[r.map], &r.route, &mut ExpertPolicy, &self.config, seed)
            .map_err(core_err)?;
        let d = PyDict::new(py);
        d.set_item("outcome", res.outcome.name())?;
        d.set_item("steps", res.steps)?;
        d.set_item("path_length", res.path_length)?;
        d.set_item("optimal_length", res.optimal_length)?;
        d.set_item("trajectory", PyList::new(py, res.trajectory.iter().map(pose_tuple))?)?;
        Ok(d)
    }

    /// The A\* expert's action at the current pose (−1 at the goal or where it is unreachable).
    fn expert_action(&self) -> PyResult<i64> {
        Ok(self.slot()?.expert_action.map_or(-1, |a| a.index() as i64))
    }

    /// The poses of the current episode so far, `(x, y, heading)`, the start first.
    fn trajectory(&self) -> PyResult<Vec<(i32, i32, u8)>> {
        self.slot()?;
        Ok(self.envs.episode(0).map(|e| e.trajectory().iter().map(pose_tuple).collect()).unwrap_or_default())
    }

    /// The map with the trajectory so far, start and goal: uint8 `(H, W, 3)`, `scale` pixels per cell.
    #[pyo3(signature = (scale=8))]
    fn render<'py>(&self, py: Python<'py>, scale: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        self.slot()?;
        let e = self.envs.episode(0).ok_or_else(|| PyRuntimeError::new_err("no episode"))?;
        let cells = e.trajectory().iter().map(|p| p.cell).collect();
        let traj = Trajectory::new(cells, POLICY_COLOUR, "");
        let opts = RenderOptions { scale, legend: false, ..RenderOptions::default() };
        let img = render_rgb(e.world().grid(), &[traj], Some(e.route().start), Some(e.route().goal), &opts)
            .map_err(core_err)?;
        PyArray1::from_vec(py, img.pixels).reshape([img.height, img.width, 3])
    }
}
