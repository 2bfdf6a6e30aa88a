//! Predictions of models trained by real XGBoost (1.7, 2.x, 3.x; see
//! `scripts/xgboost_golden.py`) match XGBoost's own outputs stored next to them.

use std::path::{Path, PathBuf};

use lfdnav_ml::xgboost::{XgboostBooster, XgboostClassifier, XgboostObjective};
use lfdnav_ml::{Classifier, MlError};
use serde::Deserialize;

#[derive(Deserialize)]
struct Expected {
    xgboost_version: String,
    objective: String,
    n_classes: usize,
    inputs: Vec<Vec<Option<f32>>>,
    margin: Vec<Vec<f64>>,
    prediction: Vec<Vec<f64>>,
}

const MODELS: [&str; 6] = ["softprob8", "softmax3", "binary", "binary_base_score", "regression", "dart3"];

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/xgboost")
}

fn versions() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(data_dir()).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    assert!(v.len() >= 2, "golden files of at least two XGBoost versions");
    v
}

fn check_model(dir: &Path, name: &str) -> usize {
    let booster = XgboostBooster::load(dir.join(format!("{name}.model.json"))).unwrap();
    let text = std::fs::read_to_string(dir.join(format!("{name}.expected.json"))).unwrap();
    let e: Expected = serde_json::from_str(&text).unwrap();
    let ctx = format!("{} {name} (xgboost {})", dir.display(), e.xgboost_version);
    assert_eq!(booster.objective().name(), e.objective, "{ctx}");
    let mut nan_rows = 0;
    for (i, input) in e.inputs.iter().enumerate() {
        let row: Vec<f32> = input.iter().map(|v| v.unwrap_or(f32::NAN)).collect();
        nan_rows += usize::from(row.iter().any(|v| v.is_nan()));
        let mut margin = vec![0f32; booster.n_outputs()];
        booster.predict_margin_row(&row, &mut margin);
        assert_eq!(margin.len(), e.margin[i].len(), "{ctx} row {i}");
        for (a, b) in margin.iter().zip(&e.margin[i]) {
            assert!((*a as f64 - b).abs() <= 1e-5 * (1.0 + b.abs()), "{ctx} row {i}: margin {a} vs {b}");
        }
        let value = booster.predict_value_row(&row);
        match booster.objective() {
            XgboostObjective::MultiSoftmax => {
                let class = lfdnav_ml::classifier::argmax(&value);
                assert_eq!(class as f64, e.prediction[i][0], "{ctx} row {i}");
            }
            XgboostObjective::RegSquaredError => {
                let b = e.prediction[i][0];
                assert!((value[0] as f64 - b).abs() <= 1e-5 * (1.0 + b.abs()), "{ctx} row {i}");
            }
            _ => {
                for (a, b) in value.iter().zip(&e.prediction[i]) {
                    assert!((*a as f64 - b).abs() <= 1e-6, "{ctx} row {i}: probability {a} vs {b}");
                }
            }
        }
        if booster.objective() != XgboostObjective::RegSquaredError {
            let clf = booster.clone().into_classifier().unwrap();
            assert_eq!(clf.n_classes(), e.n_classes);
            let mut p = vec![0f32; clf.n_classes()];
            clf.predict_proba_row(&row, &mut p);
            assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
            if booster.objective() == XgboostObjective::BinaryLogistic {
                assert!((p[1] as f64 - e.prediction[i][0]).abs() <= 1e-6, "{ctx} row {i}");
            }
        }
    }
    nan_rows
}

#[test]
fn every_golden_model_matches_xgboost() {
    for dir in versions() {
        let mut nan_rows = 0;
        for name in MODELS {
            nan_rows += check_model(&dir, name);
        }
        assert!(nan_rows > 20, "the inputs exercise missing values");
    }
}

#[test]
fn the_multiclass_model_has_eight_classes_and_default_directions_both_ways() {
    for dir in versions() {
        let clf = XgboostClassifier::load(dir.join("softprob8.model.json")).unwrap();
        assert_eq!((clf.n_features(), clf.n_classes()), (11, 8));
        let nodes = &clf.booster().arena().nodes;
        let splits: Vec<_> = nodes.iter().filter(|n| !n.is_leaf()).collect();
        assert!(splits.iter().any(|n| n.feature & lfdnav_ml::boost::tree::DEFAULT_LEFT != 0));
        assert!(splits.iter().any(|n| n.feature & lfdnav_ml::boost::tree::DEFAULT_LEFT == 0));
    }
}

#[test]
fn regression_is_not_a_classifier() {
    let dir = &versions()[0];
    let path = dir.join("regression.model.json");
    assert!(XgboostBooster::load(&path).unwrap().into_classifier().is_err());
    match XgboostClassifier::load(&path) {
        Err(MlError::InvalidModel { path: Some(p), message }) => {
            assert_eq!(p, path);
            assert!(message.contains("reg:squarederror"), "{message}");
        }
        other => panic!("expected InvalidModel, got {other:?}"),
    }
}

#[test]
fn categorical_models_are_refused_with_the_place() {
    let mut seen = 0;
    for dir in versions() {
        let path = dir.join("categorical.model.json");
        if !path.exists() {
            continue;
        }
        seen += 1;
        match XgboostBooster::load(&path) {
            Err(MlError::InvalidModel { path: Some(p), message }) => {
                assert_eq!(p, path);
                assert!(
                    message.contains("].split_type[") || message.contains("categorical splits"),
                    "{message}"
                );
            }
            other => panic!("expected InvalidModel, got {other:?}"),
        }
    }
    assert!(seen >= 1);
}
