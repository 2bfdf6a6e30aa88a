//! `lfdnav.evaluate`: the paper's validation protocol (one episode per route, TR / TE / TP) for a
//! native model (all in Rust, in parallel, off the interpreter) or any Python `predict`.

use std::sync::Arc;

use std::path::Path;

use lfdnav::core::baseline::Baseline;
use lfdnav::core::episode::{EpisodeConfig, EpisodeResult};
use lfdnav::core::memory::FeatureSet;
use lfdnav::core::Action;
use lfdnav::evaluation::{baseline_lockstep, evaluation_record, model_identity, run_model_mapped};
use lfdnav::loaded::LoadedSet;
use lfdnav::ml::Classifier;
use lfdnav::model_needs::sonar_for;
use lfdnav::policy::{classifier_policy, mapped_policy};
use lfdnav::sim::{drive_lockstep, Batch, BatchPolicy, EachEpisode, Rollout};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::lib_err;
use crate::interrupt::run_interruptible;
use crate::mapset::PyMapSet;
use crate::model::NativeModel;
use crate::sim::{EnvArgs, EnvSettings};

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

/// The evaluation record of `results` on `set` ([`evaluation_record`], the one `lfdnav eval
/// --json` prints per model) as a Python dict.
fn record_dict<'py>(
    py: Python<'py>,
    set: &LoadedSet,
    (name, kind, members): (String, String, Vec<String>),
    results: &[EpisodeResult],
) -> PyResult<Bound<'py, PyAny>> {
    let record = evaluation_record(set, name, &kind, members, results);
    let text = serde_json::to_string(&record)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("cannot write the record: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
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
) -> PyResult<Bound<'py, PyAny>> {
    // On the sonar range the model was trained with (10 when it does not say).
    let needs = model.policy_needs("the model")?;
    let sonar = sonar_for(&[(Path::new("the model"), needs)], None).map_err(lib_err)?;
    let actions = actions_of(model.model.n_classes(), class_actions)?;
    let features = needs.features;
    mapped_policy(&*model.model, features, &actions).map_err(lib_err)?;
    let (loaded, m) = (maps.loaded_with(py, sonar)?, Arc::clone(&model.model));
    let set = Arc::clone(&loaded);
    let config = EpisodeConfig { seed, ..EpisodeConfig::default() };
    let results = run_interruptible(py, move || run_model_mapped(&set, &*m, features, &actions, &config))?
        .map_err(lib_err)?;
    record_dict(py, &loaded, model_identity(Some(&model.model), "model"), &results)
}

/// A Python batch `predict(X)` driving every running episode: `X` is `(n, n_features)` float32,
/// and the callable (the package's checked wrapper) returns `n` int64 action indices.
struct PythonBatch<'py> {
    predict: Bound<'py, PyAny>,
    error: Option<PyErr>,
}

impl PythonBatch<'_> {
    fn call(&self, b: &Batch<'_>, out: &mut Vec<Action>) -> PyResult<()> {
        let py = self.predict.py();
        py.check_signals()?;
        let x = PyArray1::from_slice(py, b.rows).reshape([b.len(), b.n_features])?;
        let labels = self.predict.call1((x,))?;
        let labels: PyReadonlyArray1<'_, i64> = labels.extract().map_err(|_| {
            PyTypeError::new_err(
                "the policy's predict(X) must give a 1-d int64 array (lfdnav's wrapper converts it)",
            )
        })?;
        let labels = labels.as_array();
        if labels.len() != b.len() {
            return Err(PyValueError::new_err(format!(
                "predict(X) returned {} labels for {} rows",
                labels.len(),
                b.len()
            )));
        }
        for &label in labels.iter() {
            out.push(usize::try_from(label).ok().and_then(Action::from_index).ok_or_else(|| {
                PyValueError::new_err(format!("predict(X) returned {label}, not an action index 0..7"))
            })?);
        }
        Ok(())
    }
}

impl BatchPolicy for PythonBatch<'_> {
    fn act_batch(&mut self, b: &Batch<'_>, out: &mut Vec<Action>) -> lfdnav::Result<()> {
        self.call(b, out).map_err(|e| {
            self.error = Some(e);
            lfdnav::Error::Invalid("the Python policy failed".into())
        })
    }

    /// [`lfdnav::core::memory::MemoryNeeds::NONE`]: `predict` sees the rows alone.
    fn memory_needs(&self) -> lfdnav::core::memory::MemoryNeeds {
        lfdnav::core::memory::MemoryNeeds::NONE
    }
}

/// Runs `drive_lockstep` with a Python batch policy, its Python error (if any) raised as is.
fn drive_python(
    predict: Bound<'_, PyAny>,
    jobs: &[lfdnav::core::episode::EpisodeJob<'_>],
    config: &EpisodeConfig,
    features: FeatureSet,
    record: bool,
) -> PyResult<(Vec<EpisodeResult>, Option<Vec<Rollout>>)> {
    if !predict.is_callable() {
        return Err(PyTypeError::new_err("policy.predict must be callable"));
    }
    let mut policy = PythonBatch { predict, error: None };
    let out = drive_lockstep(jobs, config, features, &mut policy, record);
    if let Some(e) = policy.error.take() {
        return Err(e);
    }
    out.map_err(lib_err)
}

/// Evaluates a Python batch `predict` callable in lock-step: every episode advances together,
/// one call per step on the rows of the episodes still running, with the results of one
/// episode at a time (the same seeds and rules).
#[pyfunction]
#[pyo3(signature = (predict, maps, seed=0))]
pub fn evaluate_python<'py>(
    py: Python<'py>,
    predict: Bound<'py, PyAny>,
    maps: &PyMapSet,
    seed: u64,
) -> PyResult<Bound<'py, PyAny>> {
    let loaded = maps.loaded(py)?;
    let config = EpisodeConfig { seed, ..EpisodeConfig::default() };
    let (results, _) = drive_python(predict, &loaded.jobs(), &config, FeatureSet::Paper, false)?;
    record_dict(py, &loaded, ("policy".into(), "python".into(), vec![]), &results)
}

/// One rollout as the dict of numpy arrays `lfdnav.rollouts` returns.
fn rollout_dict<'py>(py: Python<'py>, loaded: &LoadedSet, r: &Rollout) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let t = r.actions.len();
    let code = |a: &Action| a.index() as i64;
    d.set_item("obs", PyArray1::from_slice(py, &r.observations).reshape([t + 1, r.n_features])?)?;
    d.set_item("acts", PyArray1::from_vec(py, r.actions.iter().map(code).collect()))?;
    d.set_item("executed_acts", PyArray1::from_vec(py, r.executed.iter().map(code).collect()))?;
    d.set_item(
        "expert_acts",
        PyArray1::from_vec(py, r.expert_actions.iter().map(|a| a.as_ref().map_or(-1, code)).collect()),
    )?;
    d.set_item("rews", PyArray1::from_slice(py, &r.rewards))?;
    let poses: Vec<i32> =
        r.poses.iter().flat_map(|p| [p.cell.x, p.cell.y, p.heading.index() as i32]).collect();
    d.set_item("poses", PyArray1::from_vec(py, poses).reshape([t + 1, 3])?)?;
    d.set_item("terminal", r.terminal())?;
    d.set_item("outcome", r.outcome.name())?;
    d.set_item("map", loaded.map_name(r.job))?;
    d.set_item("route", r.job)?;
    d.set_item("infos", py.None())?;
    Ok(d)
}

/// Rollouts of `policy` on every route of `maps` (one episode each, episode `i` seeded
/// `derive_seed(seed, i)`), driven in lock-step: `policy` is `"expert"`, `"replan"` or `"bug2"`
/// (the sensor-only baselines, each episode with its own), a native model (run in Rust, off the
/// interpreter) or a Python batch `predict`. Returns a list of dicts of arrays.
#[pyfunction]
#[pyo3(signature = (policy, maps, seed, settings, class_actions=None))]
pub fn rollouts_native<'py>(
    py: Python<'py>,
    policy: Bound<'py, PyAny>,
    maps: &PyMapSet,
    seed: u64,
    mut settings: EnvArgs,
    class_actions: Option<Vec<i64>>,
) -> PyResult<Bound<'py, PyList>> {
    let native = policy.extract::<PyRef<'_, NativeModel>>().ok();
    if let Some(model) = &native {
        // A native model runs on the sonar range it was trained with: `sonar_range` may repeat
        // it, not change it.
        let needs = model.policy_needs("the model")?;
        let sonar = sonar_for(&[(Path::new("the model"), needs)], settings.sonar_range).map_err(lib_err)?;
        settings.sonar_range = Some(sonar.max_range);
    }
    let s = EnvSettings::new(py, maps, &settings)?;
    let config = EpisodeConfig { seed, ..s.config };
    let (loaded, features) = (s.loaded.clone(), s.features);
    let baseline = policy.extract::<String>().ok().and_then(|n| n.parse::<Baseline>().ok());
    let rollouts = if let Some(b) = baseline {
        let l = loaded.clone();
        run_interruptible(py, move || baseline_lockstep(&l, b, &config, features, true))?.map_err(lib_err)?.1
    } else if let Some(model) = native {
        let needs = model.policy_needs("the model")?;
        if needs.features != features {
            return Err(PyValueError::new_err(format!(
                "the model reads the {} features ({}) but features={:?}; give features={:?}",
                needs.features,
                model.model.n_features(),
                features.name(),
                needs.features.name()
            )));
        }
        let actions = actions_of(model.model.n_classes(), class_actions)?;
        mapped_policy(&*model.model, features, &actions).map_err(lib_err)?;
        let (l, m) = (loaded.clone(), Arc::clone(&model.model));
        run_interruptible(py, move || {
            let policy = mapped_policy(&*m, features, &actions).unwrap_or_else(|_| classifier_policy(&*m));
            drive_lockstep(&l.jobs(), &config, features, &mut EachEpisode(policy), true)
        })?
        .map_err(lib_err)?
        .1
    } else {
        drive_python(policy, &loaded.jobs(), &config, features, true)?.1
    };
    let list = PyList::empty(py);
    for r in rollouts.unwrap_or_default() {
        list.append(rollout_dict(py, &loaded, &r)?)?;
    }
    Ok(list)
}
