//! `lfdnav.evaluate`: the paper's validation protocol (one episode per route, TR / TE / TP) for a
//! native model (all in Rust, in parallel, off the interpreter) or any Python `predict`.

use std::sync::Arc;

use std::path::Path;

use lfdnav::model_file::check_policy_model;
use lfdnav::policy::{classifier_policy, mapped_policy};
use lfdnav_core::episode::{
    derive_seed, evaluate, run_episode, EpisodeConfig, EpisodeResult, Policy, StepContext,
};
use lfdnav_core::{Action, MapSet, Summary};
use lfdnav_ml::Classifier;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{core_err, lib_err};
use crate::interrupt::run_interruptible;
use crate::mapset::PyMapSet;
use crate::model::NativeModel;

/// The action of each class index: `class_actions[k]` (defaults to `k`), each in 0..8 (that
/// there is one per class is [`mapped_policy`]'s check).
fn actions_of(n_classes: usize, class_actions: Option<Vec<i64>>) -> PyResult<Vec<Action>> {
    let list: Vec<i64> = class_actions.unwrap_or_else(|| (0..n_classes as i64).collect());
    list.iter()
        .map(|&a| {
            usize::try_from(a)
                .ok()
                .and_then(Action::from_index)
                .ok_or_else(|| PyValueError::new_err(format!("class label {a} is not an action index 0..7")))
        })
        .collect()
}

/// The result dictionary: summary metrics and one record per episode.
fn report<'py>(py: Python<'py>, set: &MapSet, results: &[EpisodeResult]) -> PyResult<Bound<'py, PyDict>> {
    let s = Summary::from_results(results);
    let d = PyDict::new(py);
    d.set_item("tr", s.tr)?;
    d.set_item("te_s", s.te)?;
    d.set_item("tp", s.tp)?;
    d.set_item("episodes", s.episodes)?;
    d.set_item("successes", s.successes)?;
    d.set_item("collisions", s.collisions)?;
    d.set_item("loops", s.loops)?;
    d.set_item("step_limits", s.step_limits)?;
    let list = PyList::empty(py);
    for ((m, route), r) in set.iter().zip(results) {
        let e = PyDict::new(py);
        e.set_item("map", &m.name)?;
        e.set_item("start", (route.start.x, route.start.y))?;
        e.set_item("goal", (route.goal.x, route.goal.y))?;
        e.set_item("outcome", r.outcome.name())?;
        e.set_item("steps", r.steps)?;
        e.set_item("path_length", r.path_length)?;
        e.set_item("optimal_length", r.optimal_length)?;
        e.set_item("wall_time_s", r.wall_time.as_secs_f64())?;
        list.append(e)?;
    }
    d.set_item("outcomes", list)?;
    Ok(d)
}

/// Evaluates a native model on every route of `maps` in parallel (Ctrl-C interrupts it).
#[pyfunction]
#[pyo3(signature = (model, maps, class_actions=None, seed=0))]
pub fn evaluate_native<'py>(
    py: Python<'py>,
    model: &NativeModel,
    maps: &PyMapSet,
    class_actions: Option<Vec<i64>>,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    check_policy_model(&model.model, Path::new("the model")).map_err(lib_err)?;
    let actions = actions_of(model.model.n_classes(), class_actions)?;
    mapped_policy(&*model.model, &actions).map_err(lib_err)?;
    let (loaded, m) = (maps.loaded(py)?, Arc::clone(&model.model));
    let results = run_interruptible(py, move || {
        let config = EpisodeConfig { seed, ..EpisodeConfig::default() };
        // The actions were checked above: every policy is the mapped one.
        evaluate(
            &loaded.jobs(),
            |_| mapped_policy(&*m, &actions).unwrap_or_else(|_| classifier_policy(&*m)),
            &config,
        )
    })?
    .map_err(core_err)?;
    report(py, &maps.set, &results)
}

/// A Python callable `predict(X)` driving the robot, one (1, 11) float32 row per step.
struct PythonPolicy<'py> {
    predict: Bound<'py, PyAny>,
    error: Option<PyErr>,
}

impl PythonPolicy<'_> {
    fn call(&self, features: &[f32; 11]) -> PyResult<Action> {
        let py = self.predict.py();
        let x = PyArray1::from_slice(py, features).reshape([1, 11])?;
        let out = self.predict.call1((x,))?;
        let first = out
            .get_item(0)
            .map_err(|_| PyTypeError::new_err("predict(X) must return a sequence with one label per row"))?;
        let label: i64 = first.call_method0("__int__").and_then(|v| v.extract()).map_err(|_| {
            PyTypeError::new_err(format!("predict(X) returned a label that is not an integer: {first}"))
        })?;
        usize::try_from(label).ok().and_then(Action::from_index).ok_or_else(|| {
            PyValueError::new_err(format!("predict(X) returned {label}, not an action index 0..7"))
        })
    }
}

impl Policy for PythonPolicy<'_> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        if self.error.is_some() {
            return Action::Back;
        }
        match self.call(ctx.observation.features()) {
            Ok(a) => a,
            Err(e) => {
                self.error = Some(e);
                Action::Back
            }
        }
    }
}

/// Evaluates a Python `predict` callable: the same episodes, serially, with the interpreter held.
#[pyfunction]
#[pyo3(signature = (predict, maps, seed=0))]
pub fn evaluate_python<'py>(
    py: Python<'py>,
    predict: Bound<'py, PyAny>,
    maps: &PyMapSet,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    if !predict.is_callable() {
        return Err(PyTypeError::new_err("policy.predict must be callable"));
    }
    let loaded = maps.loaded(py)?;
    let config = EpisodeConfig { seed, ..EpisodeConfig::default() };
    let mut policy = PythonPolicy { predict, error: None };
    let mut results = Vec::with_capacity(loaded.n_routes());
    for (i, job) in loaded.jobs().iter().enumerate() {
        let res = run_episode(job.world, &job.route, &mut policy, &config, derive_seed(seed, i as u64))
            .map_err(core_err)?;
        if let Some(e) = policy.error.take() {
            return Err(e);
        }
        py.check_signals()?;
        results.push(res);
    }
    report(py, &maps.set, &results)
}
