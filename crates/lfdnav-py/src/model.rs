//! `lfdnav._lfdnav.NativeModel`: any fitted lfdnav model (the persisted `Model` enum) — fit by
//! learner name with string-keyed hyper-parameters, predict on float32 arrays, JSON round trip.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use lfdnav::ml::ensemble::{VotingClassifier, VotingMode};
use lfdnav::ml::learner::{fit_learner, LearnerKind};
use lfdnav::ml::persist::{Metadata, Model};
use lfdnav::ml::{Classifier, Dataset, FeaturesView, XgboostClassifier};
use lfdnav::model_needs::{agreed, ModelNeeds};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::errors::{lib_err, ml_err, InvalidDataError};
use crate::interrupt::run_interruptible;

/// A fitted model, shared (immutable) between Python objects and worker threads.
#[pyclass(module = "lfdnav._lfdnav", name = "NativeModel", frozen)]
#[derive(Debug)]
pub struct NativeModel {
    /// The model.
    pub model: Arc<Model>,
    /// What it needs, when known: read from its file, given by the protocol that trained it,
    /// or agreed by the members of a vote (`None`: fitted on arrays, or an XGBoost model).
    pub needs: Option<ModelNeeds>,
}

impl NativeModel {
    /// A model with what it needs (if known).
    pub fn new(model: Model, needs: Option<ModelNeeds>) -> Self {
        NativeModel { model: Arc::new(model), needs }
    }

    /// What it needs as a navigation policy (`what` names it in errors): its record, else the
    /// defaults ([`ModelNeeds::of`], which also applies the one class-count rule).
    pub fn policy_needs(&self, what: &str) -> PyResult<ModelNeeds> {
        let record = self.needs.map(|n| n.to_metadata());
        ModelNeeds::of(&self.model, record.as_ref(), Path::new(what)).map_err(lib_err)
    }

    /// The `trained_on` record its file gets: what it needs, when known; else, for a navigation
    /// policy, the defaults with `sonar_range` if given; nothing for other models.
    fn record(&self, sonar_range: Option<f32>) -> PyResult<Option<Metadata>> {
        let needs = match (self.needs, sonar_range) {
            (Some(n), None) => Some(n),
            (known, Some(r)) => {
                let base = match known {
                    Some(n) => n,
                    None => self.policy_needs("the model")?,
                };
                if known.is_some_and(|n| n.sonar_range != r) {
                    return Err(PyValueError::new_err(format!(
                        "the model was trained with sonar range {} cells; sonar_range={r} asked",
                        base.sonar_range
                    )));
                }
                crate::mapset::sonar_config(Some(r))?;
                Some(ModelNeeds { sonar_range: r, ..base })
            }
            (None, None) => self.policy_needs("the model").ok(),
        };
        Ok(needs.map(|n| n.to_metadata()))
    }

    /// A model read with its file's `trained_on` record (`path` names it in errors): the needs
    /// it records when it is a navigation policy; `None` without a record.
    fn read(model: Model, trained_on: Option<Metadata>, path: &Path) -> PyResult<Self> {
        let needs =
            trained_on.map(|t| ModelNeeds::of(&model, Some(&t), path)).transpose().map_err(lib_err)?;
        Ok(NativeModel::new(model, needs))
    }
}

/// The rows of a C-contiguous float32 array, checked finite, as a flat copy.
fn features(x: &PyReadonlyArray2<'_, f32>) -> PyResult<(Vec<f32>, usize)> {
    let (n, k) = (x.shape()[0], x.shape()[1]);
    let flat: Vec<f32> = x.as_array().iter().copied().collect();
    if let Some(i) = flat.iter().position(|v| !v.is_finite()) {
        return Err(InvalidDataError::new_err(format!(
            "invalid data: row {}, feature {}: value {} is not finite",
            i / k.max(1),
            i % k.max(1),
            flat[i]
        )));
    }
    debug_assert_eq!(flat.len(), n * k);
    Ok((flat, k))
}

fn kind_of(name: &str) -> PyResult<LearnerKind> {
    name.parse().map_err(ml_err)
}

fn mode_of(name: &str) -> PyResult<VotingMode> {
    match name {
        "hard" => Ok(VotingMode::Hard),
        "soft" => Ok(VotingMode::Soft),
        _ => Err(crate::errors::InvalidParameterError::new_err(format!(
            "invalid parameter voting: `{name}` is not hard or soft"
        ))),
    }
}

#[pymethods]
impl NativeModel {
    /// Fits learner `kind` (`tree`, `rf`, `ada`, `bag`, `xgb`) with `params` (missing keys keep
    /// their defaults) and `seed` on `x` (float32, (n, k)) and labels `y` in `0..n_classes`.
    /// Runs off the interpreter; Ctrl-C interrupts it.
    #[staticmethod]
    fn fit(
        py: Python<'_>,
        kind: &str,
        params: BTreeMap<String, String>,
        seed: u64,
        x: PyReadonlyArray2<'_, f32>,
        y: PyReadonlyArray1<'_, i64>,
        n_classes: usize,
    ) -> PyResult<Self> {
        let kind = kind_of(kind)?;
        let (flat, k) = features(&x)?;
        let labels = y
            .as_array()
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                u32::try_from(v).map_err(|_| {
                    InvalidDataError::new_err(format!("invalid data: row {i}: label {v} is negative"))
                })
            })
            .collect::<PyResult<Vec<u32>>>()?;
        let data = Dataset::new(flat, k, labels, n_classes).map_err(ml_err)?;
        let model =
            run_interruptible(py, move || fit_learner(kind, &params, seed, &data))?.map_err(ml_err)?;
        Ok(NativeModel::new(model, None))
    }

    /// The hyper-parameters learner `kind` takes, with their defaults, as strings.
    #[staticmethod]
    fn defaults(kind: &str) -> PyResult<BTreeMap<String, String>> {
        Ok(kind_of(kind)?.defaults().into_iter().map(|(k, v)| (k.to_string(), v)).collect())
    }

    /// A hard or soft vote over fitted `members` (optional weights).
    #[staticmethod]
    #[pyo3(signature = (members, voting, weights=None))]
    fn vote(members: Vec<PyRef<'_, NativeModel>>, voting: &str, weights: Option<Vec<f32>>) -> PyResult<Self> {
        let mode = mode_of(voting)?;
        let ms: Vec<Model> = members.iter().map(|m| (*m.model).clone()).collect();
        // Members that record what they need must all need the same (the others: the defaults).
        let needs = if members.iter().any(|m| m.needs.is_some()) {
            let all = members
                .iter()
                .enumerate()
                .map(|(i, m)| m.policy_needs(&format!("members[{i}]")))
                .collect::<PyResult<Vec<_>>>()?;
            agreed(&all).map_err(lib_err)?
        } else {
            None
        };
        let v = VotingClassifier::new(ms, mode, weights).map_err(ml_err)?;
        Ok(NativeModel::new(Model::Voting(v), needs))
    }

    /// Loads a model file written by `lfdnav train` / `save`, or a real XGBoost JSON model.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (model, trained_on) =
            py.detach(|| lfdnav::model_file::load_model_with_metadata(&path)).map_err(lib_err)?;
        NativeModel::read(model, trained_on, &path)
    }

    /// Loads a real XGBoost JSON model (`Booster.save_model("m.json")`).
    #[staticmethod]
    fn load_xgboost(path: PathBuf) -> PyResult<Self> {
        let m = XgboostClassifier::load(&path).map_err(ml_err)?;
        Ok(NativeModel::new(Model::Xgboost(m), None))
    }

    /// The model from its JSON envelope.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let (model, trained_on) = lfdnav::ml::persist::from_json_with(text, None).map_err(ml_err)?;
        NativeModel::read(model, trained_on, Path::new("the JSON text"))
    }

    /// The model in lfdnav's JSON envelope (what `lfdnav train` writes), with its `trained_on`
    /// record as `save` writes it.
    #[pyo3(signature = (sonar_range=None))]
    fn to_json(&self, sonar_range: Option<f32>) -> PyResult<String> {
        lfdnav::ml::persist::to_json_with(&self.model, self.record(sonar_range)?.as_ref()).map_err(ml_err)
    }

    /// Writes the model file (a temporary file beside it, then a rename; gzip on `.gz`) with its
    /// `trained_on` record: what it needs when known; else, for a navigation policy, the sonar
    /// range `sonar_range` (default 10) its data was sensed with and the feature set of its width.
    #[pyo3(signature = (path, sonar_range=None))]
    fn save(&self, path: PathBuf, sonar_range: Option<f32>) -> PyResult<()> {
        lfdnav::model_file::save_model_with(&self.model, self.record(sonar_range)?.as_ref(), &path)
            .map_err(lib_err)
    }

    /// The sonar range in cells it was trained with, when known (`None`: not recorded).
    #[getter]
    fn sonar_range(&self) -> Option<f32> {
        self.needs.map(|n| n.sonar_range)
    }

    /// The feature set it reads (`paper`, `full`, ...), when known (`None`: not recorded).
    #[getter]
    fn features(&self) -> Option<&'static str> {
        self.needs.map(|n| n.features.name())
    }

    /// Who labelled the states it learned from (`expert`, `replan`), when recorded.
    #[getter]
    fn teacher(&self) -> Option<String> {
        self.needs.and_then(|n| n.teacher).map(|t| t.to_string())
    }

    /// Predicted class indices (int64) of every row of `x` (float32, (n, n_features)).
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let (flat, k) = features(&x)?;
        let model = self.model.clone();
        let out =
            py.detach(move || FeaturesView::new(&flat, k).and_then(|v| model.predict(v))).map_err(ml_err)?;
        Ok(PyArray1::from_vec(py, out.into_iter().map(|c| c as i64).collect()))
    }

    /// Class probabilities (float64, (n, n_classes)) of every row of `x`.
    fn predict_proba<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (flat, k) = features(&x)?;
        let n = x.shape()[0];
        let model = self.model.clone();
        let out = py
            .detach(move || FeaturesView::new(&flat, k).and_then(|v| model.predict_proba(v)))
            .map_err(ml_err)?;
        let c = self.model.n_classes();
        PyArray1::from_vec(py, out.into_iter().map(f64::from).collect()).reshape([n, c])
    }

    /// Number of input features.
    #[getter]
    fn n_features(&self) -> usize {
        self.model.n_features()
    }

    /// Number of classes.
    #[getter]
    fn n_classes(&self) -> usize {
        self.model.n_classes()
    }

    /// The model's kind, as in its JSON (`random_forest`, `voting`, `xg_boost`, ...).
    #[getter]
    fn kind(&self) -> &'static str {
        match &*self.model {
            Model::DecisionTree(_) => "decision_tree",
            Model::RandomForest(_) => "random_forest",
            Model::Bagging(_) => "bagging",
            Model::AdaBoost(_) => "ada_boost",
            Model::Voting(_) => "voting",
            Model::Pipeline(_) => "pipeline",
            Model::GradientBoosting(_) => "gradient_boosting",
            Model::Xgboost(_) => "xg_boost",
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "NativeModel(kind={:?}, n_features={}, n_classes={})",
            self.kind(),
            self.n_features(),
            self.n_classes()
        )
    }
}

/// The seed `lfdnav::core::episode::derive_seed(seed, index)` (SplitMix64); the CLI seeds base
/// learner `b` (rf 0, xgb 1, ada 2, bag 3) with `derive_seed(seed, b + 1)`.
#[pyfunction]
pub fn derive_seed(seed: u64, index: u64) -> u64 {
    lfdnav::core::episode::derive_seed(seed, index)
}
