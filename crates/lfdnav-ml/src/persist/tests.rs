use super::*;
use crate::ensemble::{AdaBoostParams, BaggingParams, RandomForestParams, VotingMode};
use crate::scale::ScalerKind;
use crate::tree::DecisionTreeParams;
use crate::{synth, Fit};
use serde_json::{json, Value};

/// A model file written through the stream writer (the atomic path writer lives in `lfdnav`).
fn save(m: &Model, path: &Path) -> std::io::Result<()> {
    write_model(m, &mut std::fs::File::create(path)?, gzip_for(path))
}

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
    let m = corrupt(|v| v["version"] = json!(3));
    assert!(m.contains("version"), "{m}");
    let m = corrupt(|v| v["format"] = json!("other"));
    assert!(m.contains("format"), "{m}");
    let m = corrupt(|v| v["model"]["kind"] = json!("mystery"));
    assert!(m.contains("mystery"), "{m}");
    let tree = |v: &Value, t: usize| v["model"]["estimators"][t].clone();
    let m = corrupt(|v| v["model"]["estimators"][3]["nodes"][0] = json!(99_999));
    assert!(m.contains("estimators[3]") && m.contains("nodes[0]: threshold 99999 is out of range"), "{m}");
    let m = corrupt(|v| {
        let leaf =
            tree(v, 3)["nodes"].as_array().unwrap().iter().position(|c| c.as_i64().unwrap() < 0).unwrap();
        v["model"]["estimators"][3]["nodes"][leaf] = json!(-1_000_000);
    });
    assert!(m.contains("estimators[3]") && m.contains("leaf -1000000 is out of range"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][3]["thresholds"][0][0] = json!(1e300));
    assert!(m.contains("estimators[3]") && m.contains("thresholds[0][0]"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][3]["thresholds"][0] = Value::Null);
    assert!(m.contains("estimators[3]"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][3]["thresholds"] = json!([[0.5]]));
    assert!(m.contains("thresholds: 1 features, expected 3"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][1]["mixed"] = json!([0.5, 0.5]));
    assert!(m.contains("estimators[1]") && m.contains("mixed"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][1]["mixed"] = json!([0.5, -0.5, 1.0]));
    assert!(m.contains("estimators[1]") && m.contains("finite and >= 0"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][1]["mixed"] = json!([0.5, 0.5, 0.5]));
    assert!(m.contains("estimators[1]") && m.contains("mixed[0]: probabilities sum to 1.5, not 1"), "{m}");
    // A tree cut short (its last leaf missing), and one with a node past its end.
    let m = corrupt(|v| {
        v["model"]["estimators"][2]["nodes"].as_array_mut().unwrap().pop();
    });
    assert!(m.contains("estimators[2]") && m.contains("before all its leaves"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][2]["nodes"].as_array_mut().unwrap().push(json!(-1)));
    assert!(m.contains("estimators[2]") && m.contains("ended before this node"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][2]["nodes"] = json!([]));
    assert!(m.contains("no nodes"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"][2]["n_classes"] = json!(4));
    assert!(m.contains("estimators[2]"), "{m}");
    let m = corrupt(|v| {
        v["model"]["estimators"][2]["feature"] = json!([-1]);
    });
    assert!(m.contains("both `nodes`"), "{m}");
    let m = corrupt(|v| v["model"]["estimators"] = json!([]));
    assert!(m.contains("no estimators"), "{m}");
}

/// Version-1 trees (parallel node arrays) are still checked as before.
#[test]
fn corrupted_version_1_trees_are_invalid_model_errors_with_places() {
    let v1 = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/persist_v1/forest.json"),
    )
    .unwrap();
    let check = |edit: &dyn Fn(&mut Value)| {
        let mut v: Value = serde_json::from_str(&v1).unwrap();
        edit(&mut v);
        from_json(&serde_json::to_string(&v).unwrap(), None).unwrap_err().to_string()
    };
    let internal = |v: &Value| {
        v["model"]["estimators"][3]["feature"]
            .as_array()
            .unwrap()
            .iter()
            .position(|f| f.as_i64() != Some(-1))
            .unwrap()
    };
    let m = check(&|v| {
        let i = internal(v);
        v["model"]["estimators"][3]["left"][i] = json!(99_999);
    });
    assert!(m.contains("estimators[3]") && m.contains("].left"), "{m}");
    let m = check(&|v| v["model"]["estimators"][3]["feature"][0] = json!(7));
    assert!(m.contains("estimators[3]") && m.contains("nodes[0].feature"), "{m}");
    let m = check(&|v| v["model"]["estimators"][3]["threshold"][0] = json!(1e300));
    assert!(m.contains("nodes[0].threshold"), "{m}");
    let m = check(&|v| v["model"]["estimators"][1]["leaves"][2] = json!([0.5, 0.5]));
    assert!(m.contains("estimators[1]") && m.contains("leaves[2]"), "{m}");
    let m = check(&|v| {
        let t = v["model"]["estimators"][3].clone();
        let leaf = t["feature"].as_array().unwrap().iter().position(|f| f.as_i64() == Some(-1)).unwrap();
        v["model"]["estimators"][3]["left"][leaf] = json!(1_000_000);
    });
    assert!(m.contains("leaf index"), "{m}");
    let m = check(&|v| {
        v["model"]["estimators"][3].as_object_mut().unwrap().remove("right");
    });
    assert!(m.contains("missing field `right`"), "{m}");
}

/// Version 2 is several times smaller than version 1 for the same forest, and gzip smaller
/// still; all three load to the same model.
#[test]
fn compact_and_compressed_files_load_to_the_same_model() {
    let d = synth::blobs(3000, 4, 5, 2.5, 8);
    let m: Model =
        RandomForestParams::default().n_estimators(8).seed(1).check().unwrap().fit(&d).unwrap().into();
    let dir = tempfile::tempdir().unwrap();
    let (plain, gz) = (dir.path().join("m.json"), dir.path().join("m.json.gz"));
    save(&m, &plain).unwrap();
    save(&m, &gz).unwrap();
    assert_eq!(load(&plain).unwrap(), m);
    assert_eq!(load(&gz).unwrap(), m);
    // The same trees in version 1's shape.
    let Model::RandomForest(rf) = &m else { unreachable!() };
    let v1_trees: Vec<Value> = rf
        .trees()
        .iter()
        .map(|t| {
            let mut leaves = Vec::new();
            let mut feature = Vec::new();
            let (mut left, mut right, mut threshold) = (Vec::new(), Vec::new(), Vec::new());
            for n in t.nodes() {
                if n.is_leaf() {
                    feature.push(-1);
                    left.push(n.left);
                    right.push(0);
                } else {
                    feature.push(n.feature as i64);
                    left.push(n.left);
                    right.push(n.right);
                }
                threshold.push(n.threshold);
            }
            for l in 0..t.n_leaves() {
                leaves.push(t.leaf_proba(l).to_vec());
            }
            json!({"n_features": 4, "n_classes": 5, "feature": feature, "threshold": threshold,
                   "left": left, "right": right, "leaves": leaves})
        })
        .collect();
    let v1 = serde_json::to_string(
        &json!({"format": FORMAT, "version": 1, "model": {"kind": "random_forest", "estimators": v1_trees}}),
    )
    .unwrap();
    assert_eq!(from_json(&v1, None).unwrap(), m);
    let (v1_len, v2_len) = (v1.len() as u64, std::fs::metadata(&plain).unwrap().len());
    let gz_len = std::fs::metadata(&gz).unwrap().len();
    assert!(v2_len * 3 < v1_len, "version 2: {v2_len} bytes, version 1: {v1_len}");
    assert!(gz_len * 2 < v2_len, "gzip: {gz_len} bytes, version 2: {v2_len}");
    // A damaged gzip file is an InvalidModel error.
    let bytes = std::fs::read(&gz).unwrap();
    std::fs::write(&gz, &bytes[..bytes.len() / 2]).unwrap();
    assert!(matches!(load(&gz), Err(MlError::InvalidModel { path: Some(_), .. })));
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
    let bad = text.replacen(r#""nodes":["#, r#""nodes":[true,"#, 1);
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
    let e = from_json(r#"{"format":"lfdnav-model","version":2,"model":{}}"#, None).unwrap_err().to_string();
    assert!(e.contains("missing field `kind`"), "{e}");
    let e = from_json(r#"{"format":"lfdnav-model","version":2,"model":[1]}"#, None).unwrap_err().to_string();
    assert!(e.contains("a model object"), "{e}");
}

#[test]
fn trained_on_round_trips_unchanged_and_is_optional() {
    let dir = tempfile::tempdir().unwrap();
    let meta: Metadata =
        serde_json::from_value(json!({"sonar_range": 5.0, "features": "memory", "x": [1, {}]})).unwrap();
    for (i, m) in all_models().into_iter().enumerate() {
        for name in [format!("m{i}.json"), format!("m{i}.json.gz")] {
            let path = dir.path().join(&name);
            let write = |meta: Option<&Metadata>| {
                let mut bytes = Vec::new();
                write_model_with(&m, meta, &mut bytes, gzip_for(&path)).unwrap();
                std::fs::write(&path, bytes).unwrap();
            };
            write(Some(&meta));
            assert_eq!(load_with(&path).unwrap(), (m.clone(), Some(meta.clone())), "{name}");
            assert_eq!(load(&path).unwrap(), m, "{name}: load ignores it");
            write(None);
            assert_eq!(load_with(&path).unwrap(), (m.clone(), None), "{name}: none written, none read");
        }
    }
    // Written before the model, absent when there is none.
    let text = to_json_with(&forest(), Some(&meta)).unwrap();
    assert!(text.starts_with(r#"{"format":"lfdnav-model","version":2,"trained_on":{"#), "{}", &text[..80]);
    assert!(!to_json(&forest()).unwrap().contains("trained_on"));
    // A value that is not an object is refused, naming the key; null means none.
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["trained_on"] = json!([10]);
    let e = from_json_with(&v.to_string(), Some(Path::new("m.json"))).unwrap_err().to_string();
    assert!(e.contains("m.json") && e.contains("trained_on: expected a JSON object, found [10]"), "{e}");
    v["trained_on"] = Value::Null;
    assert_eq!(from_json_with(&v.to_string(), None).unwrap(), (forest(), None));
}

/// Found by the `model_json` fuzz target: an imported XGBoost model written into a model file
/// (`{"kind":"xg_boost",...}`) did not read back ("invalid type: map, expected tuple struct
/// XgboostClassifier"), alone or as a vote member.
#[test]
fn imported_xgboost_model_survives_a_write_and_read() {
    let text = include_str!("../../tests/data/xgboost/v3/binary_base_score.model.json");
    let imported = Model::from(XgboostClassifier::from_json_str(text, Path::new("b.json")).unwrap());
    assert_eq!(from_json(&to_json(&imported).unwrap(), None).unwrap(), imported);
    let vote: Model =
        VotingClassifier::new(vec![imported.clone(), imported], VotingMode::Soft, None).unwrap().into();
    assert_eq!(from_json(&to_json(&vote).unwrap(), None).unwrap(), vote);
}

/// Found by the `model_json` fuzz target (its crashing input is `fuzz_shared_child.json`: the
/// version-1 `tree.json` with node 7's right child changed from 10 to 20, so node 20 had two
/// parents and node 10 none): a version-1 "tree" that shares a subtree was accepted and came back
/// from a write as another tree. Such files, and ones with a node no parent reaches, are refused.
#[test]
fn version_1_tree_must_be_a_tree() {
    let shared = include_str!("../../tests/data/persist_v1/fuzz_shared_child.json");
    let e = from_json(shared, None).unwrap_err().to_string();
    assert!(e.contains("nodes[17].right: node 20 already has a parent"), "{e}");
    let tree = |left: &str, right: &str| {
        format!(
            r#"{{"format":"lfdnav-model","version":1,"model":{{"kind":"decision_tree","n_features":1,
            "n_classes":2,"feature":[0,-1,-1,-1],"threshold":[0.5,0,0,0],"left":{left},"right":{right},
            "leaves":[[1.0,0.0],[0.0,1.0]]}}}}"#
        )
    };
    assert!(from_json(&tree("[1,0,1,0]", "[2,0,0,0]"), None)
        .unwrap_err()
        .to_string()
        .contains("nodes[3] is not reached"));
    assert!(from_json(&tree("[1,0,1,1]", "[3,0,0,0]"), None).is_err());
    from_json(
        &tree("[1,0,1,0]", "[2,0,0,0]")
            .replace("[0,-1,-1,-1]", "[0,-1,-1]")
            .replace("[0.5,0,0,0]", "[0.5,0,0]")
            .replace("[1,0,1,0]", "[1,0,1]")
            .replace("[2,0,0,0]", "[2,0,0]"),
        None,
    )
    .unwrap();
}
