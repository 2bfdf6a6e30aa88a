//! Files of format version 1 still load, and predict the recorded probabilities bit for bit
//! through the current layouts; saved again (version 2, plain and gzip), they load to the same
//! models with the same predictions.
//!
//! The forest and boosting files were written by the version before the compact inference
//! layouts (commit a5428ae), the others (bagging, AdaBoost, a soft vote of a forest, AdaBoost,
//! boosting and bagging with weights, a lone tree) by the last version-1 build (commit fcf655a),
//! each by a throw-away program that fitted and saved the models and recorded their
//! `predict_proba` (as `f32` bits) on the rows of `expected.json`.

use std::path::Path;

use lfdnav_ml::kernel::Kernel;
use lfdnav_ml::persist::{self, Model};
use lfdnav_ml::{Classifier, FeaturesView};

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/persist_v1").join(name)
}

const NAMES: [&str; 6] = ["forest", "boosting", "bagging", "adaboost", "vote", "tree"];

/// Checks `model` predicts `want` (bits, 3 classes a row) on `rows`, batch and row by row.
fn assert_predicts(model: &Model, rows: &[f32], want: &[u32], what: &str) {
    let view = FeaturesView::new(rows, 4).unwrap();
    let batch = model.predict_proba(view).unwrap();
    assert_eq!(batch.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), want, "{what}: batch");
    let mut row = [0f32; 3];
    for (i, r) in rows.chunks(4).enumerate() {
        model.predict_proba_row(r, &mut row);
        assert_eq!(row.map(f32::to_bits).to_vec(), want[i * 3..i * 3 + 3], "{what}: row {i}");
    }
}

#[test]
fn old_files_load_and_predict_the_recorded_probabilities() {
    let expected: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("expected.json")).unwrap()).unwrap();
    let rows: Vec<f32> = serde_json::from_value(expected["rows"].clone()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for name in NAMES {
        let text = std::fs::read_to_string(fixture(&format!("{name}.json"))).unwrap();
        assert!(text.starts_with(r#"{"format":"lfdnav-model","version":1,"#), "{name}: a version-1 file");
        let model = persist::load(&fixture(&format!("{name}.json"))).unwrap();
        match (&model, name) {
            (Model::RandomForest(rf), "forest") => assert!(rf.layout().is_some()),
            (Model::GradientBoosting(gb), "boosting") => {
                assert_eq!(gb.masked_trees().is_some(), Kernel::detect() != Kernel::Portable)
            }
            (Model::Bagging(_), "bagging")
            | (Model::AdaBoost(_), "adaboost")
            | (Model::Voting(_), "vote")
            | (Model::DecisionTree(_), "tree") => {}
            _ => panic!("{name}: unexpected model kind"),
        }
        let want: Vec<u32> = serde_json::from_value(expected[name].clone()).unwrap();
        assert_predicts(&model, &rows, &want, name);
        // Saved again in the current version, plain and compressed: the same model, smaller.
        for file in [format!("{name}.json"), format!("{name}.json.gz")] {
            let path = dir.path().join(&file);
            let mut out = std::fs::File::create(&path).unwrap();
            persist::write_model(&model, &mut out, persist::gzip_for(&path)).unwrap();
            let again = persist::load(&path).unwrap();
            assert_eq!(again, model, "{file}: re-saved");
            assert_predicts(&again, &rows, &want, &file);
            let (old, new) = (text.len() as u64, std::fs::metadata(&path).unwrap().len());
            assert!(new < old, "{file}: {new} bytes, version 1 {old}");
        }
        let resaved = std::fs::read_to_string(dir.path().join(format!("{name}.json"))).unwrap();
        assert!(resaved.starts_with(r#"{"format":"lfdnav-model","version":2,"#), "{name}");
    }
}
