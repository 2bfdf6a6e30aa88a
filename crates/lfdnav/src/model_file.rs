//! Loading any model file by its content (an lfdnav model or vote, or a real XGBoost JSON model),
//! checking that it can drive the robot, and saving one atomically — a policy with what it needs
//! ([`ModelNeeds`]).

use std::path::Path;

use crate::error::{Context, Error, Result};
use crate::model_needs::ModelNeeds;
use crate::spec::{ModelSpec, VoteKind};
use lfdnav_ml::ensemble::VotingMode;
use lfdnav_ml::learner::LearnerKind;
use lfdnav_ml::persist::{Metadata, Model};
use lfdnav_ml::XgboostClassifier;

/// Writes `model` to `path` through the workspace's atomic writer
/// ([`core::io::atomic::write_atomically`](lfdnav_core::io::atomic::write_atomically): a
/// `.<name>.lfdnav-tmp-<pid>` file beside it, renamed into place, removed on error or on a
/// signal), gzip-compressed when the path ends in `.gz`.
///
/// ```
/// use lfdnav::ml::persist::Model;
/// use lfdnav::ml::{synth, tree::DecisionTreeParams, Fit};
/// # let dir = tempfile::tempdir().unwrap();
/// let m: Model = DecisionTreeParams::default().check().unwrap().fit(&synth::blobs(60, 2, 3, 1.5, 1)).unwrap().into();
/// let path = dir.path().join("m.json.gz");
/// lfdnav::model_file::save_model(&m, &path).unwrap();
/// assert_eq!(lfdnav::model_file::load_model(&path).unwrap(), m);
/// assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
/// ```
pub fn save_model(model: &Model, path: &Path) -> Result<()> {
    save_model_with(model, None, path)
}

/// [`save_model`] with a `"trained_on"` object in the envelope (none when `None`).
pub fn save_model_with(model: &Model, trained_on: Option<&Metadata>, path: &Path) -> Result<()> {
    let gzip = lfdnav_ml::persist::gzip_for(path);
    lfdnav_core::io::atomic::write_atomically(path, |w| {
        lfdnav_ml::persist::write_model_with(model, trained_on, w, gzip)
            .map_err(|e| lfdnav_core::Error::io(path, e))
    })
    .map_err(Error::from)
}

/// A model file: lfdnav's envelope (plain or gzip-compressed) or a real XGBoost JSON model, told
/// apart by content.
pub fn load_model(path: &Path) -> Result<Model> {
    load_model_with_metadata(path).map(|(model, _)| model)
}

/// A navigation policy loaded from its file.
#[derive(Debug, Clone)]
pub struct PolicyFile {
    /// The model, checked to be a policy ([`crate::model_needs::check_policy_model`]).
    pub model: Model,
    /// What it needs ([`ModelNeeds::of`]: its record, or the defaults for a file without one).
    pub needs: ModelNeeds,
    /// Whether the file records them (`false`: an older file, or XGBoost's JSON).
    pub recorded: bool,
}

/// A navigation policy's file, with what it needs.
pub fn load_policy_model(path: &Path) -> Result<PolicyFile> {
    let (model, trained_on) = load_model_with_metadata(path)?;
    let needs = ModelNeeds::of(&model, trained_on.as_ref(), path)?;
    Ok(PolicyFile { model, needs, recorded: trained_on.is_some() })
}

/// Writes a navigation policy's file: `model` with the record of what it `needs` (as
/// [`save_model`]: atomically, gzip-compressed when `path` ends in `.gz`).
pub fn save_policy_model(model: &Model, needs: &ModelNeeds, path: &Path) -> Result<()> {
    save_model_with(model, Some(&needs.to_metadata()), path)
}

/// [`load_model`], and the envelope's `"trained_on"` object (always `None` for XGBoost's JSON),
/// for any model (a navigation policy or not; [`ModelNeeds::of`] reads the object of a policy).
pub fn load_model_with_metadata(path: &Path) -> Result<(Model, Option<Metadata>)> {
    // Plain or gzip-compressed JSON.
    let text =
        lfdnav_ml::persist::read_text(path).context_with(|| format!("cannot read {}", path.display()))?;
    parse_with_metadata(&text, path)
}

/// [`load_model`] of a file's text already read (`path` names it in errors).
pub fn parse_model(text: &str, path: &Path) -> Result<Model> {
    parse_with_metadata(text, path).map(|(model, _)| model)
}

fn parse_with_metadata(text: &str, path: &Path) -> Result<(Model, Option<Metadata>)> {
    // Which top-level keys are there, read without building the model (values are skipped).
    #[derive(serde::Deserialize)]
    struct Head {
        format: Option<serde::de::IgnoredAny>,
        learner: Option<serde::de::IgnoredAny>,
    }
    let head: Head = serde_json::from_str(text).map_err(|e| Error::Context {
        context: format!("{}: not a JSON model file", path.display()),
        source: Box::new(Error::BadFile(e.to_string())),
    })?;
    let loaded = if head.format.is_some() {
        lfdnav_ml::persist::from_json_with(text, Some(path))?
    } else if head.learner.is_some() {
        (Model::Xgboost(XgboostClassifier::from_json_str(text, path)?), None)
    } else {
        return Err(Error::BadFile(format!(
            "{}: neither an lfdnav model (no \"format\") nor an XGBoost model (no \"learner\")",
            path.display()
        )));
    };
    Ok(loaded)
}

/// The paper's spec of a model built from its learners — a base learner (`rf`, `xgb`, `ada`,
/// `bag`) or an unweighted hard or soft vote of two or more distinct ones — or `None` (a single
/// tree, a pipeline, a real XGBoost model, a weighted vote, ...).
///
/// ```
/// use lfdnav::model_file::spec_of;
/// use lfdnav::prelude::*;
/// let data = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![0, 0, 1, 1], 2)?;
/// let hyper = HyperParams::parse(&["n_estimators=2".into()])?;
/// let fitted = lfdnav::fit::fit_bases(&[LearnerKind::RandomForest, LearnerKind::Bagging], &data, &hyper, 0)?;
/// let vote = lfdnav::fit::compose(&ModelSpec::parse("soft:bag+rf")?, &fitted)?.0;
/// assert_eq!(spec_of(&vote).unwrap().to_string(), "soft:bag+rf");
/// assert_eq!(spec_of(&fitted[&LearnerKind::RandomForest].model), Some(ModelSpec::Base(LearnerKind::RandomForest)));
/// # Ok::<(), lfdnav::Error>(())
/// ```
pub fn spec_of(model: &Model) -> Option<ModelSpec> {
    let base = |m: &Model| match m {
        Model::RandomForest(_) => Some(LearnerKind::RandomForest),
        Model::GradientBoosting(_) => Some(LearnerKind::GradientBoosting),
        Model::AdaBoost(_) => Some(LearnerKind::AdaBoost),
        Model::Bagging(_) => Some(LearnerKind::Bagging),
        _ => None,
    };
    match model {
        Model::Voting(v) if v.weights().iter().all(|&w| w == 1.0) => {
            let members = v.members().iter().map(base).collect::<Option<Vec<_>>>()?;
            let kind = match v.mode() {
                VotingMode::Hard => VoteKind::Hard,
                VotingMode::Soft => VoteKind::Soft,
            };
            ModelSpec::vote(kind, members).ok()
        }
        m => base(m).map(ModelSpec::Base),
    }
}
