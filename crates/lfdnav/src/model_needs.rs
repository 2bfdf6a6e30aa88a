//! What a navigation model needs to be used — the sonar range its observations were sensed with,
//! its feature set, the actions its classes stand for — recorded in its file under the
//! envelope's `"trained_on"` object and checked wherever the model is used.
//!
//! The ml crate only carries the object ([`lfdnav_ml::persist::Metadata`]); its meaning is here.
//! A file without it (written before it existed, or a real XGBoost model) means today's
//! defaults: the paper's sonar range of 10 cells, the feature set its width implies (when only
//! one set has that width), 8 actions. A recorded feature set is authoritative: it is how two
//! sets of the same width (`sensed`, `frontier`) are told apart.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{invalid, Error, Result, SettingError};
use crate::policy::features_by_width;
use crate::run::settings::sonar_config;
use crate::N_ACTIONS;
use lfdnav_core::memory::FeatureSet;
use lfdnav_core::teacher::Teacher;
use lfdnav_core::{SonarConfig, SonarNoise};
use lfdnav_ml::persist::{Metadata, Model};
use lfdnav_ml::Classifier;

/// What a model needs, as its file records it (`"trained_on":{"sonar_range":10.0,...}`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelNeeds {
    /// The maximum sonar range R, in cells, its observations were sensed with.
    pub sonar_range: f32,
    /// The feature set it reads ([`FeatureSet`]: one of 7, from `paper` (11 features) to `full` (38)).
    pub features: FeatureSet,
    /// The number of actions its class indices stand for (class `k` is action `k`): a model
    /// has at most this many classes.
    pub actions: usize,
    /// Who labelled the states it learned from (`None`: not recorded — a model fitted on a
    /// table, or a file from before teachers were recorded). Not a need: what a command given a
    /// teacher checks a model file against.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub teacher: Option<Teacher>,
    /// The sonar noise of the rollouts it was trained under (`None`: clean, or not recorded).
    /// Not a need either: what it met in training, written as the model's text (`indoor`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sonar_noise: Option<SonarNoise>,
}

/// The record as a file holds it: every field may be missing (then it means the default).
#[derive(Deserialize)]
struct Recorded {
    sonar_range: Option<f32>,
    features: Option<FeatureSet>,
    actions: Option<usize>,
    teacher: Option<Teacher>,
    sonar_noise: Option<SonarNoise>,
}

impl ModelNeeds {
    /// The needs of a model trained on observations of `sonar` with `features`.
    pub fn new(sonar: &SonarConfig, features: FeatureSet) -> ModelNeeds {
        ModelNeeds {
            sonar_range: sonar.max_range,
            features,
            actions: N_ACTIONS,
            teacher: None,
            sonar_noise: None,
        }
    }

    /// The same needs, recording that `teacher` labelled the training states.
    pub fn taught_by(self, teacher: Teacher) -> ModelNeeds {
        ModelNeeds { teacher: Some(teacher), ..self }
    }

    /// The same needs, recording the sonar noise the training rollouts met (a clean one is not
    /// recorded, so a model trained without noise keeps the file it always had).
    pub fn trained_under(self, noise: SonarNoise) -> ModelNeeds {
        ModelNeeds { sonar_noise: (!noise.is_clean()).then_some(noise), ..self }
    }

    /// The record for a file's `"trained_on"` object.
    pub fn to_metadata(&self) -> Metadata {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => unreachable!("a struct of numbers and a name serializes to an object"),
        }
    }

    /// The needs of `model` loaded from `path` with its file's `"trained_on"` object (`None`:
    /// the defaults), checked against the model: it must be a navigation policy
    /// ([`check_policy_model`]), its recorded feature set must have as many features as the
    /// model takes (without a record, the one set of that width, [`model_features`]), its
    /// recorded action count this build's, and its sonar range a valid one. Every error names
    /// `path`.
    ///
    /// ```
    /// use lfdnav::model_needs::ModelNeeds;
    /// use lfdnav::prelude::*;
    /// use std::path::Path;
    /// let data = Dataset::new(vec![1.0; 22], 11, vec![0, 3], 8)?;
    /// let model = fit_base(LearnerKind::RandomForest, &data, &HyperParams::parse(&["n_estimators=1".into()])?, 0)?;
    /// let path = Path::new("m.json");
    /// let old = ModelNeeds::of(&model, None, path)?;
    /// assert_eq!((old.sonar_range, old.features), (10.0, FeatureSet::Paper));
    /// let needs = ModelNeeds::new(&SonarConfig { max_range: 5.0, ..SonarConfig::default() }, FeatureSet::Paper);
    /// assert_eq!(ModelNeeds::of(&model, Some(&needs.to_metadata()), path)?, needs);
    /// let memory = ModelNeeds { features: FeatureSet::Memory, ..needs };
    /// let e = ModelNeeds::of(&model, Some(&memory.to_metadata()), path).unwrap_err().to_string();
    /// assert!(e.contains("m.json") && e.contains("memory"), "{e}");
    /// # Ok::<(), lfdnav::Error>(())
    /// ```
    pub fn of(model: &Model, trained_on: Option<&Metadata>, path: &Path) -> Result<ModelNeeds> {
        check_policy_model(model, path)?;
        let recorded: Recorded = match trained_on {
            Some(m) => serde_json::from_value(serde_json::Value::Object(m.clone()))
                .map_err(|e| Error::BadFile(format!("{}: trained_on: {e}", path.display())))?,
            None => Recorded {
                sonar_range: None,
                features: None,
                actions: None,
                teacher: None,
                sonar_noise: None,
            },
        };
        let needs = ModelNeeds {
            sonar_range: recorded.sonar_range.unwrap_or(SonarConfig::default().max_range),
            features: match recorded.features {
                Some(set) => set,
                None => model_features(model, path)?,
            },
            actions: recorded.actions.unwrap_or(N_ACTIONS),
            teacher: recorded.teacher,
            sonar_noise: recorded.sonar_noise,
        };
        if needs.features.len() != model.n_features() {
            invalid!(
                "{}: trained_on says the {} feature set ({} features), but the model takes {}",
                path.display(),
                needs.features,
                needs.features.len(),
                model.n_features()
            );
        }
        if needs.actions != N_ACTIONS {
            invalid!(
                "{}: trained_on says {} actions; this robot has {N_ACTIONS}",
                path.display(),
                needs.actions
            );
        }
        SonarConfig { max_range: needs.sonar_range, ..SonarConfig::default() }
            .check()
            .map_err(|e| Error::BadFile(format!("{}: trained_on: {e}", path.display())))?;
        Ok(needs)
    }
}

/// The sonar noise a model was trained under, from its file's record: the recorded model, or
/// clean when its record names none (a model trained clean records none: [`ModelNeeds::trained_under`]).
pub fn trained_noise(needs: &ModelNeeds) -> SonarNoise {
    needs.sonar_noise.unwrap_or(SonarNoise::CLEAN)
}

/// Checks that every model of `models` (a file, its needs, and whether the file records them at
/// all) was trained under the sonar noise `asked` it is about to be driven with: a model trained
/// under one noise model and used under another without saying so is refused, naming the file
/// and both models, before any work. A file that records nothing (XGBoost's own JSON, an older
/// file) is taken as it is. `allow` (the setting `allow_noise_mismatch`) says so: no check.
///
/// ```
/// use lfdnav::core::memory::FeatureSet;
/// use lfdnav::core::{SonarConfig, SonarNoise};
/// use lfdnav::model_needs::{check_trained_noise, ModelNeeds};
/// use std::path::Path;
/// let noisy = ModelNeeds::new(&SonarConfig::default(), FeatureSet::Paper).trained_under(SonarNoise::INDOOR);
/// let m = [(Path::new("m.json"), noisy, true)];
/// check_trained_noise(&m, SonarNoise::INDOOR, false).unwrap();
/// check_trained_noise(&m, SonarNoise::CLEAN, true).unwrap();
/// let e = check_trained_noise(&m, SonarNoise::CLEAN, false).unwrap_err().to_string();
/// assert!(e.starts_with("sonar_noise clean: m.json was trained under sonar noise indoor"), "{e}");
/// ```
pub fn check_trained_noise(
    models: &[(&Path, ModelNeeds, bool)],
    asked: SonarNoise,
    allow: bool,
) -> Result<()> {
    if allow {
        return Ok(());
    }
    for (path, needs, recorded) in models {
        let trained = trained_noise(needs);
        if *recorded && trained != asked {
            let message = format!(
                "{asked}: {} was trained under sonar noise {trained}; give `sonar_noise` {trained} to drive it under its own, or `allow_noise_mismatch` to drive it under {asked}",
                path.display()
            );
            return Err(SettingError::new("sonar_noise", message)
                .mentioning(&["sonar_noise", "allow_noise_mismatch"])
                .into());
        }
    }
    Ok(())
}

/// The one sonar model a run over `models` (each with the file it came from) must use: the
/// range they were all trained with, which `asked` (the user's `setting`, e.g. `--sonar-range`)
/// may repeat but not change; with no models, `asked` or the default. Models trained with
/// different ranges, or a range other than theirs asked, are errors naming the files and both
/// ranges.
///
/// ```
/// use lfdnav::core::memory::FeatureSet;
/// use lfdnav::core::SonarConfig;
/// use lfdnav::model_needs::{sonar_for, ModelNeeds};
/// use std::path::Path;
/// let ten = ModelNeeds::new(&SonarConfig::default(), FeatureSet::Paper);
/// let a = (Path::new("a.json"), ten);
/// assert_eq!(sonar_for(&[a], None).unwrap().max_range, 10.0);
/// assert_eq!(sonar_for(&[], Some(3.0)).unwrap().max_range, 3.0);
/// let e = sonar_for(&[a], Some(3.0)).unwrap_err().to_string();
/// assert!(e.starts_with("sonar_range 3: a.json was trained with sonar range 10 cells"), "{e}");
/// ```
pub fn sonar_for(models: &[(&Path, ModelNeeds)], asked: Option<f32>) -> Result<SonarConfig> {
    let Some((first, needs)) = models.first() else {
        return sonar_config(asked);
    };
    if let Some((other, o)) = models.iter().find(|(_, o)| o.sonar_range != needs.sonar_range) {
        invalid!(
            "{} was trained with sonar range {} cells and {} with {}: evaluate them separately",
            first.display(),
            needs.sonar_range,
            other.display(),
            o.sonar_range
        );
    }
    if let Some(r) = asked.filter(|&r| r != needs.sonar_range) {
        let message = format!(
            "{r}: {} was trained with sonar range {} cells (leave `sonar_range` out to use the model's)",
            first.display(),
            needs.sonar_range
        );
        return Err(SettingError::new("sonar_range", message).mentioning(&["sonar_range"]).into());
    }
    sonar_config(Some(needs.sonar_range))
}

/// The needs every member of a vote shares: members trained with other sonar ranges or feature
/// sets do not agree, and are an error naming the first two that differ (`what` names the
/// members, e.g. `members[2]`).
///
/// ```
/// use lfdnav::core::memory::FeatureSet;
/// use lfdnav::core::SonarConfig;
/// use lfdnav::model_needs::{agreed, ModelNeeds};
/// let ten = ModelNeeds::new(&SonarConfig::default(), FeatureSet::Paper);
/// let five = ModelNeeds { sonar_range: 5.0, ..ten };
/// assert_eq!(agreed(&[ten, ten]).unwrap(), Some(ten));
/// assert_eq!(agreed(&[]).unwrap(), None);
/// let e = agreed(&[ten, five]).unwrap_err().to_string();
/// assert!(e.contains("members[0]") && e.contains("members[1]") && e.contains("sonar range 5"), "{e}");
/// ```
pub fn agreed(members: &[ModelNeeds]) -> Result<Option<ModelNeeds>> {
    let Some(first) = members.first() else { return Ok(None) };
    if let Some((i, o)) = members.iter().enumerate().find(|(_, o)| *o != first) {
        invalid!(
            "the members of a vote must be trained alike: members[0] with sonar range {} cells and {} \
             features, members[{i}] with sonar range {} cells and {} features",
            first.sonar_range,
            first.features,
            o.sonar_range,
            o.features
        );
    }
    Ok(Some(*first))
}

/// The feature set a model takes by its width alone ([`features_by_width`]; errors name `path`).
/// A file's recorded name ([`ModelNeeds::of`]) is authoritative; this is the fallback for files
/// without one.
pub fn model_features(model: &Model, path: &Path) -> Result<FeatureSet> {
    features_by_width(model.n_features(), &path.display().to_string())
}

/// Checks that `model` can drive the robot: the features of some [`FeatureSet`] in (which one
/// its file records, [`ModelNeeds`]), at most 8 classes out (class `k` is action `k`). This is
/// the one class-count rule: every command and binding that takes a model calls it (through
/// [`crate::model_file::load_policy_model`] or directly).
pub fn check_policy_model(model: &Model, path: &Path) -> Result<()> {
    if FeatureSet::all_of_len(model.n_features()).is_empty() {
        model_features(model, path)?;
    }
    if model.n_classes() > N_ACTIONS {
        invalid!(
            "{}: the model has {} classes; there are {N_ACTIONS} actions",
            path.display(),
            model.n_classes()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use lfdnav_ml::{Dataset, Fit};

    fn model(width: usize, classes: usize) -> Model {
        let rows = classes.max(2);
        let x: Vec<f32> = (0..rows * width).map(|i| (i / width) as f32).collect();
        let y: Vec<u32> = (0..rows as u32).map(|i| i % classes as u32).collect();
        let d = Dataset::new(x, width, y, classes).unwrap();
        lfdnav_ml::tree::DecisionTreeParams::default().check().unwrap().fit(&d).unwrap().into()
    }

    #[test]
    fn record_round_trips_through_a_file_and_old_files_mean_the_defaults() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.json");
        let m = model(13, 8);
        let needs = ModelNeeds::new(&SonarConfig { max_range: 4.5, noise_sigma: 0.1 }, FeatureSet::Memory);
        crate::model_file::save_policy_model(&m, &needs, &path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains(r#""trained_on":{"actions":8,"features":"memory","sonar_range":4.5}"#),
            "{}",
            &text[..120]
        );
        let (back, meta) = lfdnav_ml::persist::load_with(&path).unwrap();
        assert_eq!(back, m);
        assert_eq!(ModelNeeds::of(&back, meta.as_ref(), &path).unwrap(), needs);
        // Without a record (an old file): range 10, the set by width, 8 actions.
        let old = ModelNeeds::of(&m, None, &path).unwrap();
        assert_eq!(
            old,
            ModelNeeds {
                sonar_range: 10.0,
                features: FeatureSet::Memory,
                actions: 8,
                teacher: None,
                sonar_noise: None
            }
        );
        // Missing fields are defaults too; unknown ones are ignored (a later build's additions).
        let partial: Metadata = serde_json::from_str(r#"{"sonar_range":6,"robot_radius":1.5}"#).unwrap();
        let p = ModelNeeds::of(&m, Some(&partial), &path).unwrap();
        assert_eq!((p.sonar_range, p.features, p.actions), (6.0, FeatureSet::Memory, 8));
    }

    #[test]
    fn records_that_contradict_the_model_are_refused_naming_the_file() {
        let path = Path::new("dir/m.json");
        let m = model(11, 8);
        let bad = |json: &str| {
            let meta: Metadata = serde_json::from_str(json).unwrap();
            ModelNeeds::of(&m, Some(&meta), path).unwrap_err().to_string()
        };
        for (json, needle) in [
            (
                r#"{"features":"memory"}"#,
                "trained_on says the memory feature set (13 features), but the model takes 11",
            ),
            (r#"{"actions":12}"#, "trained_on says 12 actions; this robot has 8"),
            (r#"{"sonar_range":-1}"#, "trained_on: sonar max_range must be > 0, got -1"),
            (r#"{"sonar_range":"ten"}"#, "trained_on: invalid type"),
            (r#"{"features":"both"}"#, "trained_on: unknown variant"),
        ] {
            let e = bad(json);
            assert!(e.contains("dir/m.json") && e.contains(needle), "{json}: {e}");
        }
    }

    #[test]
    fn the_recorded_name_tells_sets_of_one_width_apart() {
        let path = Path::new("dir/wide.json");
        let m = model(19, 8);
        for set in [FeatureSet::Sensed, FeatureSet::Frontier] {
            let needs = ModelNeeds::new(&SonarConfig::default(), set);
            assert_eq!(ModelNeeds::of(&m, Some(&needs.to_metadata()), path).unwrap().features, set);
        }
        // Without a record the width alone cannot say which.
        let e = ModelNeeds::of(&m, None, path).unwrap_err().to_string();
        assert!(
            e.starts_with("dir/wide.json: the model takes 19 features, as the sensed and frontier"),
            "{e}"
        );
        // A recorded set of another width is refused; a width no set has is refused by name.
        let meta: Metadata = serde_json::from_str(r#"{"features":"tremaux"}"#).unwrap();
        let e = ModelNeeds::of(&m, Some(&meta), path).unwrap_err().to_string();
        assert!(
            e.contains("trained_on says the tremaux feature set (21 features), but the model takes 19"),
            "{e}"
        );
        let e = ModelNeeds::of(&model(14, 8), None, path).unwrap_err().to_string();
        assert!(e.contains("dir/wide.json: the model takes 14 features") && e.contains("38 (full)"), "{e}");
        // Unambiguous widths still load without a record (old files).
        assert_eq!(ModelNeeds::of(&model(21, 8), None, path).unwrap().features, FeatureSet::Tremaux);
        assert_eq!(ModelNeeds::of(&model(12, 8), None, path).unwrap().features, FeatureSet::Stall);
    }

    #[test]
    fn one_class_count_rule() {
        let path = Path::new("twelve.json");
        let e = ModelNeeds::of(&model(11, 12), None, path).unwrap_err().to_string();
        assert_eq!(e, "twelve.json: the model has 12 classes; there are 8 actions");
        assert!(ModelNeeds::of(&model(11, 8), None, path).is_ok());
        assert!(ModelNeeds::of(&model(11, 3), None, path).is_ok(), "fewer classes than actions is fine");
    }

    #[test]
    fn sonar_for_models_that_disagree_names_both() {
        let ten = ModelNeeds::new(&SonarConfig::default(), FeatureSet::Paper);
        let five = ModelNeeds { sonar_range: 5.0, ..ten };
        let e = sonar_for(&[(Path::new("a.json"), ten), (Path::new("b.json"), five)], None)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "a.json was trained with sonar range 10 cells and b.json with 5: evaluate them separately"
        );
        let s = sonar_for(&[(Path::new("b.json"), five)], Some(5.0)).unwrap();
        assert_eq!(s.max_range, 5.0);
        assert_eq!(s.noise_sigma, 0.0);
    }
}
