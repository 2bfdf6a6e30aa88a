//! Every malformed or unsupported XGBoost model is refused with `InvalidModel` naming the JSON
//! place; none panics.

use std::path::Path;

use lfdnav_ml::xgboost::XgboostBooster;
use lfdnav_ml::MlError;
use serde_json::{json, Value};

fn golden(name: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/xgboost/v2").join(name);
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn refused(v: &Value) -> String {
    match XgboostBooster::from_json_str(&v.to_string()) {
        Err(MlError::InvalidModel { message, .. }) => message,
        other => panic!("expected InvalidModel, got {other:?}"),
    }
}

fn tree0(v: &mut Value) -> &mut Value {
    &mut v["learner"]["gradient_booster"]["model"]["trees"][0]
}

/// Index of the first split node of tree 0 whose children are both splits.
fn internal_with_internal_children(v: &Value) -> usize {
    let t = &v["learner"]["gradient_booster"]["model"]["trees"][0];
    let l = t["left_children"].as_array().unwrap();
    (0..l.len())
        .find(|&j| {
            let a = l[j].as_i64().unwrap();
            a >= 0 && l[a as usize].as_i64().unwrap() >= 0
        })
        .unwrap()
}

#[test]
fn the_unmodified_model_loads() {
    assert!(XgboostBooster::from_json_str(&golden("softprob8.model.json").to_string()).is_ok());
}

type Edit = fn(&mut Value);

#[test]
fn each_defect_is_named_at_its_place() {
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "categorical split",
            |v| tree0(v)["split_type"][2] = json!(1),
            "trees[0].split_type[2]: categorical",
        ),
        ("categories", |v| tree0(v)["categories"] = json!([1, 2]), "trees[0].categories"),
        (
            "vector leaves",
            |v| tree0(v)["tree_param"]["size_leaf_vector"] = json!("8"),
            "trees[0].tree_param.size_leaf_vector",
        ),
        (
            "objective",
            |v| v["learner"]["objective"]["name"] = json!("rank:pairwise"),
            "learner.objective.name",
        ),
        (
            "short array",
            |v| {
                tree0(v)["split_conditions"].as_array_mut().unwrap().pop();
            },
            "trees[0].split_conditions: ",
        ),
        (
            "child out of range",
            |v| tree0(v)["left_children"][0] = json!(9999),
            "trees[0].left_children[0]: child 9999",
        ),
        (
            "negative child",
            |v| tree0(v)["right_children"][0] = json!(-5),
            "trees[0].right_children[0]: child -5",
        ),
        (
            "cycle",
            |v| {
                let j = internal_with_internal_children(v);
                let parent = if j == 0 { 0 } else { j - 1 };
                tree0(v)["left_children"][j] = json!(parent);
            },
            "trees[0].left_children[",
        ),
        (
            "same child twice",
            |v| {
                let r = tree0(v)["right_children"][0].clone();
                tree0(v)["left_children"][0] = r;
            },
            "trees[0].right_children[0]: both children",
        ),
        (
            "two parents",
            |v| {
                let l1 = tree0(v)["left_children"][1].clone();
                tree0(v)["left_children"][2] = l1;
            },
            "already has a parent",
        ),
        ("feature", |v| tree0(v)["split_indices"][0] = json!(11), "trees[0].split_indices[0]: feature 11"),
        (
            "infinite threshold",
            |v| tree0(v)["split_conditions"][0] = json!(1e300),
            "trees[0].split_conditions[0]",
        ),
        ("default_left", |v| tree0(v)["default_left"][0] = json!("yes"), "trees[0].default_left[0]"),
        (
            "tree_info length",
            |v| {
                v["learner"]["gradient_booster"]["model"]["tree_info"].as_array_mut().unwrap().pop();
            },
            "model.tree_info: ",
        ),
        (
            "tree_info group",
            |v| v["learner"]["gradient_booster"]["model"]["tree_info"][3] = json!(8),
            "tree_info[3]: group 8",
        ),
        (
            "base_score text",
            |v| v["learner"]["learner_model_param"]["base_score"] = json!("half"),
            "learner_model_param.base_score",
        ),
        (
            "base_score vector",
            |v| v["learner"]["learner_model_param"]["base_score"] = json!("[5E-1,5E-1]"),
            "base_score: 2 values for 8 outputs",
        ),
        (
            "num_class",
            |v| v["learner"]["learner_model_param"]["num_class"] = json!("1"),
            "num_class: 1 classes",
        ),
        ("num_feature", |v| v["learner"]["learner_model_param"]["num_feature"] = json!("-3"), "num_feature"),
        ("num_nodes", |v| tree0(v)["tree_param"]["num_nodes"] = json!("x"), "trees[0].tree_param.num_nodes"),
        ("multi-target", |v| v["learner"]["learner_model_param"]["num_target"] = json!("2"), "num_target"),
        ("gblinear", |v| v["learner"]["gradient_booster"] = json!({"name": "gblinear"}), "gblinear"),
        ("unknown booster", |v| v["learner"]["gradient_booster"]["name"] = json!("weird"), "line 1"),
        ("missing learner", |v| *v = json!({"version": [2, 1, 0]}), "missing field `learner`"),
    ];
    for (what, edit, place) in cases {
        let mut v = golden("softprob8.model.json");
        edit(&mut v);
        let message = refused(&v);
        assert!(message.contains(place), "{what}: {message:?} does not name {place:?}");
    }
}

#[test]
fn dart_weights_must_match_the_trees() {
    let mut v = golden("dart3.model.json");
    assert!(XgboostBooster::from_json_str(&v.to_string()).is_ok());
    let mut w = v.clone();
    w["learner"]["gradient_booster"]["gbtree"]["model"]["trees"][1]["split_type"][0] = json!(1);
    let m = refused(&w);
    assert!(m.contains("learner.gradient_booster.gbtree.model.trees[1].split_type[0]"), "{m}");
    v["learner"]["gradient_booster"]["weight_drop"].as_array_mut().unwrap().pop();
    assert!(refused(&v).contains("weight_drop: "));
}

#[test]
fn binary_base_score_must_be_a_probability() {
    let mut v = golden("binary.model.json");
    v["learner"]["learner_model_param"]["base_score"] = json!("1.5E0");
    assert!(refused(&v).contains("not a probability"));
}

#[test]
fn truncated_and_non_json_files_are_refused_with_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let text = golden("softprob8.model.json").to_string();
    for (name, body) in [("cut.json", &text[..text.len() / 2]), ("junk.json", "not json"), ("empty.json", "")]
    {
        let path = dir.path().join(name);
        std::fs::write(&path, body).unwrap();
        match XgboostBooster::load(&path) {
            Err(MlError::InvalidModel { path: Some(p), message }) => {
                assert_eq!(p, path);
                assert!(message.contains("line"), "{message}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    assert!(matches!(XgboostBooster::load(dir.path().join("absent.json")), Err(MlError::Io { .. })));
}
