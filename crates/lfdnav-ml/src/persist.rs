//! Fitted models to and from versioned JSON.
//!
//! A file is an envelope `{"format":"lfdnav-model","version":2,"model":{"kind":...,...}}` around
//! a [`Model`]. Loading checks everything a prediction relies on — the format and version, child,
//! feature and leaf indices, finite thresholds, probability vector lengths, member shapes — and
//! reports a failure as [`MlError::InvalidModel`] naming the file and the place (for example
//! `model: estimators[3]: nodes[17]: threshold 99 is out of range`), never by panicking.
//! [`write_model`] writes to a stream (the path-level, atomic writer is
//! `lfdnav::model_file::save_model`); a path ending in `.gz` is written gzip-compressed
//! ([`gzip_for`]), and [`load`] reads either (it looks at the first bytes, not the name).
//!
//! Version 2 (written since the compact format) stores what a prediction needs and nothing
//! else: a CART tree is one integer a node in preorder (a split's index into the tree's table of
//! each feature's distinct thresholds, or a leaf's class when it is pure, or its row in the
//! tree's table of distinct mixed distributions; children and leaf indices are implicit), and a
//! boosting arena is one array per field (no key per node, no `left` for a leaf), so files are
//! several times smaller than in version 1 (measured: `docs/benchmarks.md`, "Inference layouts and
//! model files"). Version 1 files (parallel node arrays and a probability vector per
//! leaf; an object per boosting node) still load, into the same models: every shape is read by
//! the same types, told apart by its fields.
//!
//! An envelope may also carry `"trained_on"`, a free JSON object written before the model
//! ([`write_model_with`], [`to_json_with`]) and read back unchanged ([`load_with`], [`from_json_with`]).
//! This crate gives it no meaning (it knows nothing of robots); lfdnav records there what the
//! model needs to be used (its sonar range, its feature set). Files without it load as before,
//! and readers that do not know it skip it, so it needs no new version.

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::classifier::Classifier;
use crate::ensemble::{AdaBoostClassifier, BaggingClassifier, RandomForestClassifier, VotingClassifier};
use crate::error::{MlError, Result};
use crate::pipeline::Pipeline;
use crate::tree::DecisionTree;
use crate::{GradientBoosting, XgboostClassifier};

/// The `format` of every model file.
pub const FORMAT: &str = "lfdnav-model";
/// The `version` this crate writes.
pub const VERSION: u32 = 2;
/// The versions this crate reads.
pub const READS: [u32; 2] = [1, 2];

/// Any fitted model this crate can save, itself a [`Classifier`].
///
/// Native gradient boosting (the `xgb` learner, [`Model::GradientBoosting`]) and a model trained
/// by XGBoost itself and loaded from its JSON ([`Model::Xgboost`]) are two variants; voting
/// members and pipelines hold either.
///
/// It is written internally tagged (`{"kind":"random_forest",...}`, `kind` first) and read by a
/// streaming deserializer of its own (`persist/streaming.rs`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Model {
    /// A CART tree.
    DecisionTree(DecisionTree),
    /// A random forest.
    RandomForest(RandomForestClassifier),
    /// Bagging of trees.
    Bagging(BaggingClassifier<DecisionTree>),
    /// AdaBoost (SAMME) of trees.
    AdaBoost(AdaBoostClassifier<DecisionTree>),
    /// Voting over models.
    Voting(VotingClassifier<Model>),
    /// A scaler and a model.
    Pipeline(Pipeline<Box<Model>>),
    /// Histogram gradient boosting (the paper's "XGB").
    GradientBoosting(GradientBoosting),
    /// A model trained by real XGBoost, imported from its JSON (kind `xg_boost` in a file).
    #[serde(rename = "xg_boost")]
    Xgboost(XgboostClassifier),
}

macro_rules! dispatch {
    ($self:ident, $m:ident => $e:expr_2021) => {
        match $self {
            Model::DecisionTree($m) => $e,
            Model::RandomForest($m) => $e,
            Model::Bagging($m) => $e,
            Model::AdaBoost($m) => $e,
            Model::Voting($m) => $e,
            Model::Pipeline($m) => $e,
            Model::GradientBoosting($m) => $e,
            Model::Xgboost($m) => $e,
        }
    };
}

impl Classifier for Model {
    fn n_features(&self) -> usize {
        dispatch!(self, m => m.n_features())
    }
    fn n_classes(&self) -> usize {
        dispatch!(self, m => m.n_classes())
    }
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        dispatch!(self, m => m.predict_proba_row(row, out))
    }
    fn predict_row(&self, row: &[f32]) -> usize {
        dispatch!(self, m => m.predict_row(row))
    }
    fn predict(&self, x: crate::FeaturesView<'_>) -> Result<Vec<usize>> {
        dispatch!(self, m => m.predict(x))
    }
    fn predict_proba(&self, x: crate::FeaturesView<'_>) -> Result<Vec<f32>> {
        dispatch!(self, m => m.predict_proba(x))
    }
}

impl From<DecisionTree> for Model {
    fn from(m: DecisionTree) -> Model {
        Model::DecisionTree(m)
    }
}
impl From<RandomForestClassifier> for Model {
    fn from(m: RandomForestClassifier) -> Model {
        Model::RandomForest(m)
    }
}
impl From<BaggingClassifier<DecisionTree>> for Model {
    fn from(m: BaggingClassifier<DecisionTree>) -> Model {
        Model::Bagging(m)
    }
}
impl From<AdaBoostClassifier<DecisionTree>> for Model {
    fn from(m: AdaBoostClassifier<DecisionTree>) -> Model {
        Model::AdaBoost(m)
    }
}
impl From<VotingClassifier<Model>> for Model {
    fn from(m: VotingClassifier<Model>) -> Model {
        Model::Voting(m)
    }
}
impl From<GradientBoosting> for Model {
    fn from(m: GradientBoosting) -> Model {
        Model::GradientBoosting(m)
    }
}
impl From<XgboostClassifier> for Model {
    fn from(m: XgboostClassifier) -> Model {
        Model::Xgboost(m)
    }
}
impl From<Pipeline<Box<Model>>> for Model {
    fn from(m: Pipeline<Box<Model>>) -> Model {
        Model::Pipeline(m)
    }
}

/// The free JSON object a model file may carry under `"trained_on"` (see the module docs).
pub type Metadata = serde_json::Map<String, serde_json::Value>;

#[derive(Serialize)]
struct EnvelopeOut<'a> {
    format: &'static str,
    version: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    trained_on: Option<&'a Metadata>,
    model: &'a Model,
}

/// The envelope's head: read first (the model is skipped without being built), so that a file of
/// another format or version is refused before its model is parsed.
#[derive(Deserialize)]
struct EnvelopeHead {
    format: String,
    version: u32,
    #[serde(default)]
    trained_on: Option<serde_json::Value>,
}

/// The whole envelope, parsed in one pass straight into the model (no intermediate
/// `serde_json::Value`: loading takes about the memory of the model itself, and errors keep
/// their line and column in the file).
#[derive(Deserialize)]
struct EnvelopeIn {
    model: Model,
}

fn invalid(path: Option<&Path>, message: String) -> MlError {
    MlError::InvalidModel { path: path.map(Path::to_path_buf), message }
}

/// The model in its JSON envelope.
///
/// ```
/// use lfdnav_ml::{persist, tree::DecisionTreeParams, Dataset, Fit};
/// let d = Dataset::new(vec![0.0, 1.0], 1, vec![0, 1], 2).unwrap();
/// let m = persist::Model::from(DecisionTreeParams::default().check().unwrap().fit(&d).unwrap());
/// let json = persist::to_json(&m).unwrap();
/// assert!(json.starts_with(r#"{"format":"lfdnav-model","version":2,"model":{"kind":"decision_tree""#));
/// assert_eq!(persist::from_json(&json, None).unwrap(), m);
/// ```
pub fn to_json(model: &Model) -> Result<String> {
    to_json_with(model, None)
}

/// [`to_json`] with a `"trained_on"` object (none when `None`).
///
/// ```
/// use lfdnav_ml::{persist, tree::DecisionTreeParams, Dataset, Fit};
/// let d = Dataset::new(vec![0.0, 1.0], 1, vec![0, 1], 2).unwrap();
/// let m = persist::Model::from(DecisionTreeParams::default().check().unwrap().fit(&d).unwrap());
/// let mut meta = persist::Metadata::new();
/// meta.insert("source".into(), "demos.csv".into());
/// let json = persist::to_json_with(&m, Some(&meta)).unwrap();
/// assert!(json.starts_with(r#"{"format":"lfdnav-model","version":2,"trained_on":{"source":"demos.csv"},"model":"#));
/// assert_eq!(persist::from_json_with(&json, None).unwrap(), (m, Some(meta)));
/// ```
pub fn to_json_with(model: &Model, trained_on: Option<&Metadata>) -> Result<String> {
    serde_json::to_string(&EnvelopeOut { format: FORMAT, version: VERSION, trained_on, model })
        .map_err(|e| invalid(None, format!("cannot serialize: {e}")))
}

/// Parses and checks a model envelope; `path` only names the source in errors.
pub fn from_json(text: &str, path: Option<&Path>) -> Result<Model> {
    from_json_with(text, path).map(|(model, _)| model)
}

/// [`from_json`], and the envelope's `"trained_on"` object (`None` when the file has none; a
/// value that is not an object is an error).
pub fn from_json_with(text: &str, path: Option<&Path>) -> Result<(Model, Option<Metadata>)> {
    let env: EnvelopeHead = serde_json::from_str(text).map_err(|e| invalid(path, e.to_string()))?;
    if env.format != FORMAT {
        return Err(invalid(path, format!("format: expected \"{FORMAT}\", found \"{}\"", env.format)));
    }
    if !READS.contains(&env.version) {
        return Err(invalid(
            path,
            format!("version: this build reads versions {READS:?}, found {}", env.version),
        ));
    }
    let trained_on = match env.trained_on {
        None | Some(serde_json::Value::Null) => None,
        Some(serde_json::Value::Object(m)) => Some(m),
        Some(other) => {
            return Err(invalid(path, format!("trained_on: expected a JSON object, found {other}")));
        }
    };
    let model =
        serde_json::from_str::<EnvelopeIn>(text).map_err(|e| invalid(path, format!("model: {e}")))?.model;
    model.validate_boosters("model").map_err(|e| match e {
        MlError::InvalidModel { message, .. } => invalid(path, message),
        e => e,
    })?;
    Ok((model, trained_on))
}

impl Model {
    /// Runs the checks of the boosting variants (their trees share one arena whose indices are
    /// validated after deserializing), recursing into votes and pipelines; `place` names where the
    /// model sits in the file.
    fn validate_boosters(&self, place: &str) -> Result<()> {
        let at = |e: MlError| match e {
            MlError::InvalidModel { message, .. } => {
                MlError::InvalidModel { path: None, message: format!("{place}: {message}") }
            }
            e => e,
        };
        match self {
            Model::GradientBoosting(m) => m.validate().map_err(at),
            Model::Xgboost(m) => m.validate().map_err(at),
            Model::Voting(v) => v
                .members()
                .iter()
                .enumerate()
                .try_for_each(|(i, m)| m.validate_boosters(&format!("{place}: members[{i}]"))),
            Model::Pipeline(p) => p.classifier().validate_boosters(&format!("{place}: classifier")),
            _ => Ok(()),
        }
    }
}

/// Whether a model file at `path` is written gzip-compressed: its name ends in `.gz`.
pub fn gzip_for(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "gz")
}

/// Writes the envelope of `model` to `w`, gzip-compressed when `gzip` (see [`gzip_for`]).
///
/// This crate writes to a stream, not to a path: the path-level writer (a temporary file beside
/// the destination, renamed into place, removed on a signal) is `lfdnav::model_file::save_model`,
/// built on the workspace's one atomic writer in `lfdnav-core`.
///
/// ```
/// use lfdnav_ml::persist::{self, Model};
/// use lfdnav_ml::tree::DecisionTreeParams;
/// use lfdnav_ml::{synth, Fit};
/// let data = synth::blobs(60, 2, 3, 1.5, 1);
/// let m: Model = DecisionTreeParams::default().check().unwrap().fit(&data).unwrap().into();
/// let mut plain = Vec::new();
/// persist::write_model(&m, &mut plain, false).unwrap();
/// assert_eq!(persist::from_json(std::str::from_utf8(&plain).unwrap(), None).unwrap(), m);
/// let mut gz = Vec::new();
/// persist::write_model(&m, &mut gz, true).unwrap();
/// assert!(gz.starts_with(&[0x1f, 0x8b]));
/// ```
pub fn write_model(model: &Model, w: &mut dyn Write, gzip: bool) -> std::io::Result<()> {
    write_model_with(model, None, w, gzip)
}

/// [`write_model`] with a `"trained_on"` object (none when `None`).
pub fn write_model_with(
    model: &Model,
    trained_on: Option<&Metadata>,
    w: &mut dyn Write,
    gzip: bool,
) -> std::io::Result<()> {
    let envelope = EnvelopeOut { format: FORMAT, version: VERSION, trained_on, model };
    if gzip {
        let mut z = flate2::write::GzEncoder::new(w, flate2::Compression::default());
        serde_json::to_writer(&mut z, &envelope)?;
        z.finish()?.flush()
    } else {
        serde_json::to_writer(&mut *w, &envelope)?;
        w.flush()
    }
}

/// Reads and checks a model file (plain or gzip-compressed JSON).
pub fn load(path: &Path) -> Result<Model> {
    load_with(path).map(|(model, _)| model)
}

/// [`load`], and the file's `"trained_on"` object ([`from_json_with`]).
pub fn load_with(path: &Path) -> Result<(Model, Option<Metadata>)> {
    from_json_with(&read_text(path)?, Some(path))
}

/// The most bytes a model file may have, and may decompress to: far above the largest model of the
/// paper's data (sizes in `docs/benchmarks.md`, "Inference layouts and model files").
pub const MAX_MODEL_BYTES: u64 = 4 << 30;

/// The JSON text of a file, decompressed when it is gzip (it starts with the gzip magic bytes
/// `1f 8b`, which no JSON text does).
pub fn read_text(path: &Path) -> Result<String> {
    use std::io::Read;
    let io = |error| MlError::Io { path: path.to_path_buf(), error };
    // A regular file of at most MAX_MODEL_BYTES, decompressed to at most as much: a device, a FIFO
    // or a gzip bomb is an error, not unbounded memory or a hang.
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(invalid(
            Some(path),
            "not a regular file (a folder, device or FIFO); give a model file".into(),
        ));
    }
    let too_large =
        || invalid(Some(path), format!("larger than the limit of {MAX_MODEL_BYTES} bytes for a model"));
    if meta.len() > MAX_MODEL_BYTES {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path).map_err(io)?.take(MAX_MODEL_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    let bytes = if bytes.starts_with(&[0x1f, 0x8b]) {
        let mut out = Vec::new();
        flate2::read::MultiGzDecoder::new(&bytes[..])
            .take(MAX_MODEL_BYTES + 1)
            .read_to_end(&mut out)
            .map_err(|e| invalid(Some(path), format!("not a valid gzip file: {e}")))?;
        if out.len() as u64 > MAX_MODEL_BYTES {
            return Err(too_large());
        }
        out
    } else {
        bytes
    };
    String::from_utf8(bytes).map_err(|e| invalid(Some(path), format!("not UTF-8 text: {e}")))
}

mod streaming;
#[cfg(test)]
mod tests;
