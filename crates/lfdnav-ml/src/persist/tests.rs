use super::*;
use crate::ensemble::{AdaBoostParams, BaggingParams, RandomForestParams, VotingMode};
use crate::scale::ScalerKind;
use crate::tree::DecisionTreeParams;
use crate::{synth, Fit};
use serde_json::{json, Value};

fn data() -> crate::Dataset {
    synth::blobs(400, 3, 3, 1.5, 21)
}

fn forest() -> Model {
    RandomForestParams::default().n_estimators(5).seed(3).check().unwrap().fit(&data()).unwrap().into()
}

fn all_models() -> Vec<Model> {
    let d = data();
    let tree: Model = DecisionTreeParams::default().check().unwrap().fit(&d).unwrap().into();
    let bag: Model = BaggingParams::trees().n_estimators(3).check().unwrap().fit(&d).unwrap().into();
    let ada: Model = AdaBoostParams::stumps().n_estimators(5).check().unwrap().fit(&d).unwrap().into();
    let vote: Model = VotingClassifier::new(
        vec![forest(), ada.clone(), bag.clone()],
        VotingMode::Soft,
        Some(vec![2.0, 1.0, 1.0]),
    )
    .unwrap()
    .into();
    let hard: Model =
        VotingClassifier::new(vec![tree.clone(), forest()], VotingMode::Hard, None).unwrap().into();
    let params = RandomForestParams::default().n_estimators(3).check().unwrap();
    let rf = Pipeline::fit(ScalerKind::MinMax, &params, &d).unwrap();
    let pipe: Model =
        Pipeline::new(rf.scaler().clone(), Box::new(Model::from(rf.classifier().clone()))).unwrap().into();
    vec![tree, forest(), bag, ada, vote, hard, pipe]
}

#[test]
fn save_load_round_trip_predicts_identically() {
    let dir = tempfile::tempdir().unwrap();
    let d = data();
    for (i, m) in all_models().into_iter().enumerate() {
        let path = dir.path().join(format!("m{i}.json"));
        save(&m, &path).unwrap();
        let back = load(&path).unwrap();
        assert_eq!(back, m, "model {i}");
        let (a, b) = (m.predict_proba(d.features()).unwrap(), back.predict_proba(d.features()).unwrap());
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "model {i}");
    }
    // No temporary file is left behind.
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 7, "{names:?}");
}

/// Saves the forest, applies `edit` to its JSON, and returns the load error message.
fn corrupt(edit: impl FnOnce(&mut Value)) -> String {
    let mut v: Value = serde_json::from_str(&to_json(&forest()).unwrap()).unwrap();
    edit(&mut v);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.json");
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    match load(&path) {
        Err(MlError::InvalidModel { path: Some(p), message }) => {
            assert_eq!(p, path);
            message
        }
        other => panic!("expected InvalidModel, got {other:?}"),
    }
}

#[test]
fn corrupted_files_are_invalid_model_errors_with_places() {
    let tree3 = |v: &mut Value| v["model"]["estimators"][3].clone();
    let m = corrupt(|v| v["version"] = json!(2));
    assert!(m.contains("version"), "{m}");
    let m = corrupt(|v| v["format"] = json!("other"));
    assert!(m.contains("format"), "{m}");
    let m = corrupt(|v| v["model"]["kind"] = json!("mystery"));
    assert!(m.contains("mystery"), "{m}");
    let internal = |v: &mut Value| {
        let t = tree3(v);
        t["feature"].as_array().unwrap().iter().position(|f| f.as_i64() != Some(-1)).unwrap()
    };
    let m = corrupt(|v| {
        let i = internal(v);
        v["model"]["estimators"][3]["left"][i] = json!(99_999);
    });
    assert!(m.contains("estimators[3]") && m.contains("].left"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][3]["feature"][0] = json!(7));
    assert!(m.contains("estimators[3]") && m.contains("nodes[0].feature"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][3]["threshold"][0] = json!(1e300));
    assert!(m.contains("nodes[0].threshold"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][3]["threshold"][0] = Value::Null);
    assert!(m.contains("estimators[3]"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][1]["leaves"][2] = json!([0.5, 0.5]));
    assert!(m.contains("estimators[1]") && m.contains("leaves[2]"), "{m}");
    let m = corrupt(|v| {
        let t = tree3(v);
        let leaf = t["feature"].as_array().unwrap().iter().position(|f| f.as_i64() == Some(-1)).unwrap();
        v["model"]["estimators"][3]["left"][leaf] = json!(1_000_000);
    });
    assert!(m.contains("leaf index"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][2]["n_classes"] = json!(4));
    assert!(m.contains("estimators[2]"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"] = json!([]));
    assert!(m.contains("no estimators"), "{m}");
}

#[test]
fn truncated_file_and_missing_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut.json");
    let text = to_json(&forest()).unwrap();
    for cut in [0, 1, text.len() / 3, text.len() - 1] {
        std::fs::write(&path, &text[..cut]).unwrap();
        assert!(matches!(load(&path), Err(MlError::InvalidModel { path: Some(_), .. })), "cut {cut}");
    }
    assert!(matches!(load(&dir.path().join("none.json")), Err(MlError::Io { .. })));
}

#[test]
fn kind_first_streams_and_kind_elsewhere_or_missing_is_handled() {
    let m = forest();
    let text = to_json(&m).unwrap();
    assert!(text.contains(r#""model":{"kind":"random_forest","#), "save writes kind first");
    // The streaming path keeps the parser's position in its errors.
    let bad = text.replacen(r#""threshold":["#, r#""threshold":[true,"#, 1);
    let e = from_json(&bad, None).unwrap_err().to_string();
    assert!(e.contains("line 1 column") && e.contains("estimators"), "{e}");
    // `kind` last (serde_json's map sorts keys): read through a collected value, same model.
    let mut v: Value = serde_json::from_str(&text).unwrap();
    let sorted = serde_json::to_string(&v).unwrap();
    assert!(!sorted.contains(r#""model":{"kind""#));
    assert_eq!(from_json(&sorted, None).unwrap(), m);
    v["model"].as_object_mut().unwrap().remove("kind");
    let e = from_json(&serde_json::to_string(&v).unwrap(), None).unwrap_err().to_string();
    assert!(e.contains("missing field `kind`"), "{e}");
    let e = from_json(r#"{"format":"lfdnav-model","version":1,"model":{}}"#, None).unwrap_err().to_string();
    assert!(e.contains("missing field `kind`"), "{e}");
    let e = from_json(r#"{"format":"lfdnav-model","version":1,"model":[1]}"#, None).unwrap_err().to_string();
    assert!(e.contains("a model object"), "{e}");
}
