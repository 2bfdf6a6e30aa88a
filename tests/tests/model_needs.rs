//! Model files say what they need: `train` records the sonar range and feature set, `eval` uses
//! the recorded range and refuses another, `predict` refuses rows sensed farther, the same
//! class-count rule refuses a 12-class model everywhere, and a file written before the record
//! existed loads with today's defaults.

use std::path::Path;

use lfdnav_ml::Fit;

use lfdnav_tests::{
    fails_cleanly, json, ok, run, stderr, untimed, workspace_root, write_set, TINY_TRAIN_ROUTES,
};

/// Tiny training and validation sets under `dir/maps`.
fn tiny_maps(dir: &Path) {
    write_set(&dir.join("maps/train"), TINY_TRAIN_ROUTES);
    write_set(&dir.join("maps/validation"), "map,sx,sy,gx,gy,heading\na.map,1,14,14,1,\nb.map,14,1,1,14,\n");
}

/// `lfdnav train` of a small forest on `data` into `out`, with `extra` flags.
fn train(dir: &Path, data: &str, out: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["train", "--data", data, "--model", "rf", "--set", "rf.n_estimators=3", "--out", out];
    args.extend(extra);
    run(dir, &args)
}

#[test]
fn the_sonar_range_is_recorded_used_and_enforced() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    tiny_maps(dir);
    ok(&run(dir, &["demos", "--maps", "maps/train", "--sonar-range", "5", "--out", "d5.csv"]));
    ok(&run(dir, &["demos", "--maps", "maps/train", "--out", "d10.csv"]));

    // `train --sonar-range 5` records it; rows sensed farther than the range given are refused.
    let v = json(&train(dir, "d5.csv", "m5.json", &["--sonar-range", "5", "--json"]));
    assert_eq!(v["sonar_range"].as_f64(), Some(5.0));
    let text = std::fs::read_to_string(dir.join("m5.json")).unwrap();
    assert!(
        text.starts_with(
            r#"{"format":"lfdnav-model","version":2,"trained_on":{"actions":8,"features":"paper","sonar_range":5.0},"model":"#
        ),
        "{}",
        &text[..120]
    );
    let o = train(dir, "d10.csv", "bad.json", &["--sonar-range", "5"]);
    fails_cleanly(&o, "d10.csv:");
    fails_cleanly(&o, "is beyond --sonar-range 5: these rows were sensed with a longer sonar range");
    assert!(!dir.join("bad.json").exists());
    ok(&train(dir, "d10.csv", "m10.json", &[]));

    // `eval` without the flag uses the model's range: the same as asking for it.
    let eval = |model: &str, extra: &[&str]| {
        let mut args = vec!["eval", "--model", model, "--maps", "maps/validation", "--json"];
        args.extend(extra);
        run(dir, &args)
    };
    let implicit = json(&eval("m5.json", &[]));
    let explicit = json(&eval("m5.json", &["--sonar-range", "5"]));
    assert_eq!(implicit["sonar_range"].as_f64(), Some(5.0));
    let episodes = |v: &serde_json::Value| -> Vec<serde_json::Value> {
        let mut e = v["models"][0]["episodes"].as_array().unwrap().clone();
        e.iter_mut().for_each(|e| e.as_object_mut().unwrap().retain(|k, _| k != "time_s"));
        e
    };
    assert_eq!(episodes(&implicit), episodes(&explicit));
    let scores = |v: &serde_json::Value| {
        let mut v = untimed(v);
        v["models"][0].as_object_mut().unwrap().remove("episodes");
        v
    };
    assert_eq!(scores(&implicit), scores(&explicit));
    assert_eq!(implicit["episodes"].as_u64(), Some(2));
    // Another range is refused, naming the file and both ranges (the reported symptom: a
    // range-10 model evaluated with --sonar-range 3).
    fails_cleanly(
        &eval("m10.json", &["--sonar-range", "3"]),
        "--sonar-range 3: m10.json was trained with sonar range 10 cells (leave `--sonar-range` out \
         to use the model's)",
    );
    fails_cleanly(
        &eval("m5.json", &["--sonar-range", "10"]),
        "--sonar-range 10: m5.json was trained with sonar range 5 cells",
    );
    // A folder of models trained with different ranges is refused, naming both.
    std::fs::create_dir(dir.join("mixed")).unwrap();
    std::fs::copy(dir.join("m5.json"), dir.join("mixed/a.json")).unwrap();
    std::fs::copy(dir.join("m10.json"), dir.join("mixed/b.json")).unwrap();
    let o = eval("mixed", &[]);
    fails_cleanly(&o, "a.json was trained with sonar range 5 cells and ");
    fails_cleanly(&o, "b.json with 10: evaluate them separately");

    // `predict` refuses rows sensed farther than the model's range, and reads its own.
    let o = run(dir, &["predict", "--model", "m5.json", "--data", "d10.csv", "--out", "p.csv"]);
    fails_cleanly(&o, "d10.csv:");
    fails_cleanly(&o, "is beyond the sonar range of 5 cells m5.json was trained with");
    assert!(!dir.join("p.csv").exists());
    ok(&run(dir, &["predict", "--model", "m5.json", "--data", "d5.csv", "--out", "p.csv"]));
    let rows = std::fs::read_to_string(dir.join("d5.csv")).unwrap().lines().count();
    assert_eq!(std::fs::read_to_string(dir.join("p.csv")).unwrap().lines().count(), rows);
}

#[test]
fn a_twelve_class_model_is_refused_by_predict_and_eval_with_the_same_message() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    tiny_maps(dir);
    ok(&run(dir, &["demos", "--maps", "maps/train", "--out", "d.csv"]));
    let x: Vec<f32> = (0..12 * 11).map(|i| (i / 11) as f32).collect();
    let d = lfdnav_ml::Dataset::new(x, 11, (0..12).collect(), 12).unwrap();
    let tree = lfdnav_ml::tree::DecisionTreeParams::default().check().unwrap().fit(&d).unwrap();
    let mut bytes = Vec::new();
    lfdnav_ml::persist::write_model(&tree.into(), &mut bytes, false).unwrap();
    std::fs::write(dir.join("twelve.json"), bytes).unwrap();
    let message = |args: &[&str]| {
        let o = run(dir, args);
        fails_cleanly(&o, "twelve.json: the model has 12 classes; there are 8 actions");
        stderr(&o).lines().find(|l| l.contains("12 classes")).unwrap().to_string()
    };
    let predict = message(&["predict", "--model", "twelve.json", "--data", "d.csv"]);
    let eval = message(&["eval", "--model", "twelve.json", "--maps", "maps/validation"]);
    assert_eq!(predict, eval);
}

#[test]
fn an_old_model_file_loads_with_the_defaults_and_drives_as_it_did() {
    // Written by `lfdnav train --model rf --set rf.n_estimators=2 --set rf.max_depth=4` on the
    // shipped demonstrations, by the build before model files recorded their needs (73f0d12).
    let fixture = workspace_root().join("tests/fixtures/old_rf_v2.json");
    let text = std::fs::read_to_string(&fixture).unwrap();
    assert!(text.starts_with(r#"{"format":"lfdnav-model","version":2,"model":"#), "no trained_on");
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let old = fixture.to_str().unwrap();
    // On the shipped validation maps (range 10, the default it stands for), the scores that
    // build's `eval` printed: TR 10 %, 8 successes, 72 collisions.
    let o = run(dir, &["eval", "--model", old, "--json"]);
    let v = json(&o);
    assert_eq!(v["sonar_range"].as_f64(), Some(10.0));
    let m = &v["models"][0];
    assert_eq!((m["tr"].as_f64(), m["outcomes"]["success"].as_u64()), (Some(10.0), Some(8)));
    assert_eq!(m["outcomes"]["collision"].as_u64(), Some(72));
    // The file records no range: the default is said to be assumed, not to be the model's, and
    // another one may be given.
    let err = stderr(&o);
    assert!(err.contains("old_rf_v2.json records no sonar range: the default 10 cells is assumed (give another with --sonar-range)"), "{err}");
    let v = json(&run(dir, &["eval", "--model", old, "--sonar-range", "3", "--json"]));
    assert_eq!(v["sonar_range"].as_f64(), Some(3.0));
    // `predict` reads it too.
    let header = "d1,d2,d3,d4,d5,d6,d7,d8,gr,dg,dr\n";
    std::fs::write(
        dir.join("rows.csv"),
        format!("{header}5.5,7.7781744,10,10,10,10,10,7.7781744,4,0,39.05\n"),
    )
    .unwrap();
    let p = ok(&run(dir, &["predict", "--model", old, "--data", "rows.csv"]));
    assert_eq!(p.lines().count(), 2, "{p}");
}
