//! Loading models trained by XGBoost (`Booster.save_model("m.json")`, versions 1.x to 3.x) and
//! predicting with them over the same [`TreeArena`] as native boosting.
//!
//! Supported: `gbtree` and `dart` boosters with numerical splits and scalar leaves, objectives
//! `multi:softprob`, `multi:softmax` (both: softmax probabilities), `binary:logistic` (two
//! classes, `[1 − p, p]`) and `reg:squarederror` (a value; [`XgboostBooster::into_classifier`]
//! refuses it). A prediction is XGBoost's: `base_score` in margin space (the logit of it for
//! `binary:logistic`, as XGBoost's `ProbToMargin`; the identity otherwise; a per-class vector
//! `"[…]"` from XGBoost 3.1), plus every tree's leaf (`x < split_condition` left, `NaN` to
//! `default_left`), times dart's `weight_drop`, summed in `f32` in tree order.
//!
//! Refused with [`MlError::InvalidModel`] naming the file and the JSON place: categorical
//! splits, vector leaves, other objectives and boosters, arrays of the wrong length, child
//! indices out of range or not after their parent (so no cycles), nodes with two parents,
//! feature indices `≥ num_feature`, non-finite values.

mod convert;
pub mod schema;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::boost::model::softmax_in_place;
use crate::boost::TreeArena;
use crate::classifier::Classifier;
use crate::error::{MlError, Result};

/// The objectives the loader understands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum XgboostObjective {
    /// `multi:softprob`: softmax over `num_class` margins.
    MultiSoftprob,
    /// `multi:softmax`: the same model; XGBoost outputs the arg-max class.
    MultiSoftmax,
    /// `binary:logistic`: one margin, `p = sigmoid(margin)`.
    BinaryLogistic,
    /// `reg:squarederror`: one margin, the value itself.
    RegSquaredError,
}

impl XgboostObjective {
    /// XGBoost's name of the objective.
    pub fn name(self) -> &'static str {
        match self {
            XgboostObjective::MultiSoftprob => "multi:softprob",
            XgboostObjective::MultiSoftmax => "multi:softmax",
            XgboostObjective::BinaryLogistic => "binary:logistic",
            XgboostObjective::RegSquaredError => "reg:squarederror",
        }
    }
}

/// A loaded XGBoost model: trees, per-output base margins and the objective.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct XgboostBooster {
    objective: XgboostObjective,
    n_features: usize,
    base_margin: Vec<f32>,
    arena: TreeArena,
}

impl XgboostBooster {
    /// Loads `path` (a regular file within [`crate::persist::MAX_MODEL_BYTES`], plain or gzip);
    /// errors name the file.
    pub fn load(path: impl AsRef<Path>) -> Result<XgboostBooster> {
        let path = path.as_ref();
        let text = crate::persist::read_text(path)?;
        Self::from_json_str(&text).map_err(|e| with_path(e, path))
    }

    /// Parses the JSON text of a saved model.
    ///
    /// ```
    /// let json = r#"{"learner": {"objective": {"name": "reg:squarederror"},
    ///   "learner_model_param": {"base_score": "5E-1", "num_class": "0", "num_feature": "1"},
    ///   "gradient_booster": {"name": "gbtree", "model": {"tree_info": [0], "trees": [{
    ///     "tree_param": {"num_nodes": "3", "size_leaf_vector": "1"},
    ///     "left_children": [1, -1, -1], "right_children": [2, -1, -1],
    ///     "split_indices": [0, 0, 0], "split_conditions": [2.5, -1.0, 1.0],
    ///     "default_left": [1, 0, 0], "split_type": [0, 0, 0], "categories": []}]}}}}"#;
    /// let m = lfdnav_ml::xgboost::XgboostBooster::from_json_str(json).unwrap();
    /// assert_eq!(m.predict_value_row(&[1.0]), vec![-0.5]);
    /// assert_eq!(m.predict_value_row(&[f32::NAN]), vec![-0.5]);
    /// assert_eq!(m.predict_value_row(&[3.0]), vec![1.5]);
    /// assert!(m.into_classifier().is_err());
    /// ```
    pub fn from_json_str(text: &str) -> Result<XgboostBooster> {
        let file: schema::ModelFile = serde_json::from_str(text).map_err(|e| {
            // XGBoost writes the non-JSON literal `NaN` as the condition of categorical splits.
            let at = text.lines().nth(e.line().saturating_sub(1)).and_then(|l| l.get(e.column().saturating_sub(1)..));
            let hint = if at.is_some_and(|s| s.starts_with("NaN")) {
                " (a NaN split condition: XGBoost writes these for categorical splits, which are not supported)"
            } else {
                ""
            };
            MlError::InvalidModel {
                path: None,
                message: format!("not an XGBoost JSON model (line {}, column {}): {e}{hint}", e.line(), e.column()),
            }
        })?;
        convert::convert(file)
    }

    /// The objective.
    pub fn objective(&self) -> XgboostObjective {
        self.objective
    }

    /// Number of input features.
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// Number of margins per row: `num_class` for multi-class objectives, else 1.
    pub fn n_outputs(&self) -> usize {
        self.base_margin.len()
    }

    /// The trees.
    pub fn arena(&self) -> &TreeArena {
        &self.arena
    }

    /// XGBoost's `predict(output_margin=True)` of one row into `out` (length [`n_outputs`]).
    ///
    /// [`n_outputs`]: XgboostBooster::n_outputs
    pub fn predict_margin_row(&self, row: &[f32], out: &mut [f32]) {
        for (o, &b) in out.iter_mut().zip(&self.base_margin) {
            *o = b;
        }
        if row.len() >= self.n_features && !row.iter().any(|v| v.is_nan()) {
            self.arena.accumulate_complete(row, out);
        } else {
            self.arena.accumulate(row, out);
        }
    }

    /// XGBoost's `predict()` of one row (allocating): class probabilities for
    /// `multi:softprob` and `multi:softmax` (XGBoost itself returns the arg-max for the latter),
    /// `p` of class 1 for `binary:logistic`, the value for `reg:squarederror`.
    pub fn predict_value_row(&self, row: &[f32]) -> Vec<f32> {
        let mut out = vec![0f32; self.n_outputs()];
        self.predict_margin_row(row, &mut out);
        match self.objective {
            XgboostObjective::MultiSoftprob | XgboostObjective::MultiSoftmax => softmax_in_place(&mut out),
            XgboostObjective::BinaryLogistic => out[0] = sigmoid(out[0]),
            XgboostObjective::RegSquaredError => {}
        }
        out
    }

    /// Checks a (deserialized) booster: shapes agree and the arena is valid.
    pub fn validate(&self) -> Result<()> {
        let bad = |message: String| MlError::InvalidModel { path: None, message };
        let want = match self.objective {
            XgboostObjective::MultiSoftprob | XgboostObjective::MultiSoftmax => self.base_margin.len().max(2),
            _ => 1,
        };
        if self.n_features == 0 || self.base_margin.len() != want {
            return Err(bad(format!(
                "{} outputs and {} features do not fit objective {}",
                self.base_margin.len(),
                self.n_features,
                self.objective.name()
            )));
        }
        if let Some(b) = self.base_margin.iter().find(|b| !b.is_finite()) {
            return Err(bad(format!("base margin {b} is not finite")));
        }
        self.arena.validate(self.n_features, self.base_margin.len()).map_err(bad)
    }

    /// The model as a [`Classifier`]; refuses `reg:squarederror`, which has no classes.
    pub fn into_classifier(self) -> Result<XgboostClassifier> {
        if self.objective == XgboostObjective::RegSquaredError {
            return Err(MlError::InvalidModel {
                path: None,
                message: "objective reg:squarederror is a regression; use predict_value_row".into(),
            });
        }
        Ok(XgboostClassifier(self))
    }
}

/// XGBoost's logistic function, in `f32`.
#[inline]
pub fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

fn with_path(e: MlError, path: &Path) -> MlError {
    match e {
        MlError::InvalidModel { path: None, message } => {
            MlError::InvalidModel { path: Some(PathBuf::from(path)), message }
        }
        e => e,
    }
}

/// A loaded XGBoost classification model (any objective but `reg:squarederror`).
///
/// Serialized as its booster's fields (transparent), so that inside a model file
/// (`{"kind":"xg_boost",...}`, read by the streaming deserializer) it reads back as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct XgboostClassifier(XgboostBooster);

impl XgboostClassifier {
    /// Loads a classification model from `path` ([`XgboostBooster::load`] + [`XgboostBooster::into_classifier`]).
    pub fn load(path: impl AsRef<Path>) -> Result<XgboostClassifier> {
        let path = path.as_ref();
        XgboostBooster::load(path)?.into_classifier().map_err(|e| with_path(e, path))
    }

    /// Parses a classification model from the JSON text of the file `path` (errors name it).
    pub fn from_json_str(text: &str, path: &Path) -> Result<XgboostClassifier> {
        XgboostBooster::from_json_str(text)
            .and_then(XgboostBooster::into_classifier)
            .map_err(|e| with_path(e, path))
    }

    /// The underlying booster.
    pub fn booster(&self) -> &XgboostBooster {
        &self.0
    }

    /// Checks a (deserialized) classifier.
    pub fn validate(&self) -> Result<()> {
        self.0.validate()?;
        if self.0.objective == XgboostObjective::RegSquaredError {
            return Err(MlError::InvalidModel {
                path: None,
                message: "a regression is not a classifier".into(),
            });
        }
        Ok(())
    }
}

impl Classifier for XgboostClassifier {
    fn n_features(&self) -> usize {
        self.0.n_features
    }

    fn n_classes(&self) -> usize {
        match self.0.objective {
            XgboostObjective::BinaryLogistic => 2,
            _ => self.0.base_margin.len(),
        }
    }

    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        match self.0.objective {
            XgboostObjective::BinaryLogistic => {
                let mut m = [0f32; 1];
                self.0.predict_margin_row(row, &mut m);
                let p = sigmoid(m[0]);
                if out.len() >= 2 {
                    out[0] = 1.0 - p;
                    out[1] = p;
                }
            }
            _ => {
                self.0.predict_margin_row(row, out);
                softmax_in_place(out);
            }
        }
    }
}
