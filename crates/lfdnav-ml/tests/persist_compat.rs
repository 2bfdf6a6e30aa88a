//! Files written by the version before the compact inference layouts (commit a5428ae, by a
//! throw-away program that fitted and saved the models and recorded their `predict_proba`) still
//! load, and predict the recorded probabilities bit for bit through the new layouts.

use std::path::Path;

use lfdnav_ml::persist::{self, Model};
use lfdnav_ml::{Classifier, FeaturesView};

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/persist_v1").join(name)
}

#[test]
fn old_files_load_and_predict_the_recorded_probabilities() {
    let expected: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("expected.json")).unwrap()).unwrap();
    let rows: Vec<f32> = serde_json::from_value(expected["rows"].clone()).unwrap();
    let view = FeaturesView::new(&rows, 4).unwrap();
    for name in ["forest", "boosting"] {
        let model = persist::load(&fixture(&format!("{name}.json"))).unwrap();
        match (&model, name) {
            (Model::RandomForest(rf), "forest") => assert!(rf.layout().is_some()),
            (Model::GradientBoosting(gb), "boosting") => assert!(gb.complete_trees().is_some()),
            _ => panic!("{name}: unexpected model kind"),
        }
        let want: Vec<u32> = serde_json::from_value(expected[name].clone()).unwrap();
        let batch = model.predict_proba(view).unwrap();
        assert_eq!(batch.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), want, "{name}: batch");
        let mut row = [0f32; 3];
        for (i, r) in rows.chunks(4).enumerate() {
            model.predict_proba_row(r, &mut row);
            assert_eq!(row.map(f32::to_bits).to_vec(), want[i * 3..i * 3 + 3], "{name}: row {i}");
        }
        // Saving again writes the same document.
        let again = persist::to_json(&model).unwrap();
        let before: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(fixture(&format!("{name}.json"))).unwrap())
                .unwrap();
        assert_eq!(serde_json::from_str::<serde_json::Value>(&again).unwrap(), before, "{name}: re-saved");
    }
}
