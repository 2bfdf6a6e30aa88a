//! End-to-end test of `lfdnav dagger` on a tiny map set: rounds.csv grows round by round, the
//! model it writes drives `lfdnav eval`, the defaults are the best measured setting and the knobs
//! removed for showing no gain are refused.

use std::path::Path;

use lfdnav_tests::{run, stderr, stdout, write_set, TINY_TRAIN_ROUTES};

/// `lfdnav dagger` arguments for one β = 0.5 round of an 8-tree forest on `maps/`, written to
/// `out`, followed by `extra`.
fn one_round_args(out: &'static str, extra: &[&'static str]) -> Vec<&'static str> {
    let mut a = vec![
        "dagger",
        "--model",
        "rf",
        "--set",
        "rf.n_estimators=8",
        "--iterations",
        "1",
        "--beta-schedule",
        "constant:0.5",
        "--maps",
        "maps",
        "--out",
        out,
        "--quiet",
    ];
    a.extend_from_slice(extra);
    a
}

/// Asserts that `lfdnav dagger` (one round, see [`one_round_args`]) with each case's extra
/// arguments fails and its error message contains the case's text.
fn assert_refused(dir: &Path, cases: &[(&[&'static str], &str)]) {
    for &(extra, needle) in cases {
        let o = run(dir, &one_round_args("bad", extra));
        assert!(!o.status.success(), "{extra:?} should fail");
        assert!(stderr(&o).contains(needle), "{extra:?}: {}", stderr(&o));
    }
}

#[test]
fn dagger_writes_growing_rounds_and_a_usable_model() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    write_set(&maps.join("train"), TINY_TRAIN_ROUTES);
    write_set(&maps.join("validation"), "map,sx,sy,gx,gy,heading\na.map,1,14,14,1,\nb.map,14,1,1,14,\n");
    let out = dir.path().join("run");
    let o = run(
        dir.path(),
        &[
            "dagger",
            "--model",
            "rf",
            "--set",
            "rf.n_estimators=8",
            "--iterations",
            "3",
            "--beta-schedule",
            "constant:0.5",
            "--fresh-maps",
            "0",
            "--maps",
            "maps",
            "--out",
            "run",
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("val TR %"), "{}", stdout(&o));
    let csv = std::fs::read_to_string(out.join("rounds.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines.next().unwrap().starts_with("round,beta,rows,fit_s,tr,collisions,loops,step_limits"));
    let rounds: Vec<Vec<String>> = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    assert_eq!(rounds.len(), 4, "{csv}");
    let rows: Vec<usize> = rounds.iter().map(|r| r[2].parse().unwrap()).collect();
    assert!(rows.windows(2).all(|w| w[1] > w[0]), "aggregated rows must grow: {rows:?}");
    let betas: Vec<f64> = rounds.iter().map(|r| r[1].parse().unwrap()).collect();
    assert_eq!(betas, [1.0, 0.5, 0.5, 0.5]);
    for r in &rounds {
        let tr: f64 = r[4].parse().unwrap();
        assert!((0.0..=100.0).contains(&tr));
    }

    // The final model drives `lfdnav eval` and scores what the last round reported.
    let o = run(dir.path(), &["eval", "--model", "run/model.json", "--maps", "maps/validation", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let tr_last: f64 = rounds[3][4].parse().unwrap();
    assert_eq!(v["models"][0]["tr"].as_f64(), Some(tr_last), "eval of model.json vs the last round");
    assert_eq!(v["episodes"].as_u64(), Some(2));

    // The same seed gives the same rounds (fit times aside).
    let o = run(
        dir.path(),
        &[
            "dagger",
            "--model",
            "rf",
            "--set",
            "rf.n_estimators=8",
            "--iterations",
            "3",
            "--beta-schedule",
            "constant:0.5",
            "--fresh-maps",
            "0",
            "--maps",
            "maps",
            "--out",
            "again",
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let again = std::fs::read_to_string(dir.path().join("again/rounds.csv")).unwrap();
    let key = |s: &str| -> Vec<String> {
        s.lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .enumerate()
                    .filter(|(i, _)| *i != 3 && *i != 9)
                    .map(|(_, f)| f.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            })
            .collect()
    };
    assert_eq!(key(&csv), key(&again));

    // A bad schedule is a clear error.
    let o = run(dir.path(), &["dagger", "--beta-schedule", "sometimes", "--maps", "maps", "--quiet"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("beta"), "{}", stderr(&o));
}

#[test]
fn dagger_with_memory_features_writes_a_13_feature_model_that_eval_and_predict_use() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    write_set(
        &maps.join("train"),
        "map,sx,sy,gx,gy,heading\na.map,1,1,14,14,\na.map,14,1,1,14,\nb.map,1,1,14,14,\nb.map,2,8,14,6,\n",
    );
    write_set(&maps.join("validation"), "map,sx,sy,gx,gy,heading\na.map,1,14,14,1,\nb.map,14,1,1,14,\n");
    let args = |features: &'static str, out: &'static str| {
        vec![
            "dagger",
            "--model",
            "rf",
            "--set",
            "rf.n_estimators=8",
            "--iterations",
            "2",
            "--beta-schedule",
            "constant:0.5",
            "--fresh-maps",
            "0",
            "--maps",
            "maps",
            "--features",
            features,
            "--out",
            out,
            "--quiet",
        ]
    };
    let o = run(dir.path(), &args("memory", "mem"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("memory features"), "{}", stdout(&o));
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("mem/dagger.json")).unwrap()).unwrap();
    assert_eq!(meta["features"], "memory");
    assert_eq!(meta["feature_names"].as_array().unwrap().len(), 13);
    let model = |p: &str| lfdnav_ml::persist::load(&dir.path().join(p)).unwrap();
    use lfdnav_ml::Classifier;
    assert_eq!(model("mem/model.json").n_features(), 13);
    assert_eq!(model("mem/bc.json").n_features(), 13);
    // Both files record what they need: the memory features and the range they were trained with.
    for f in ["mem/model.json", "mem/bc.json"] {
        let text = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(
            text.contains(r#""trained_on":{"actions":8,"features":"memory","sonar_range":10.0,"teacher":"replan"},"model":"#),
            "{f}: {}",
            &text[..120]
        );
    }
    let csv = std::fs::read_to_string(dir.path().join("mem/rounds.csv")).unwrap();
    let last: Vec<String> = csv.lines().last().unwrap().split(',').map(str::to_string).collect();
    // A memory policy is never loop-detected: a cycle is a step limit.
    assert!(csv.lines().skip(1).all(|l| l.split(',').nth(6) == Some("0")), "{csv}");

    // `eval` drives the 13-feature model and scores what the last round reported.
    let o = run(dir.path(), &["eval", "--model", "mem/model.json", "--maps", "maps/validation", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["models"][0]["tr"].as_f64(), Some(last[4].parse().unwrap()));
    assert_eq!(v["models"][0]["outcomes"]["loop"].as_u64(), Some(0));

    // `demos` writes prev,visits; `predict` reads them for a 13-feature model.
    let o = run(dir.path(), &["demos", "--maps", "maps/train", "--out", "d.csv", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let demos = std::fs::read_to_string(dir.path().join("d.csv")).unwrap();
    assert!(demos.starts_with("map,route,step,d1,d2,d3,d4,d5,d6,d7,d8,gr,dg,dr,prev,visits,action,v1,"));
    let o = run(dir.path(), &["predict", "--model", "mem/model.json", "--data", "d.csv", "--out", "p.csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let p = std::fs::read_to_string(dir.path().join("p.csv")).unwrap();
    assert_eq!(p.lines().count(), demos.lines().count());
    // `train --features memory` trains on the same file; a table without prev,visits is refused.
    let o = run(
        dir.path(),
        &["train", "--data", "d.csv", "--model", "rf", "--features", "memory", "--out", "t.json", "--json"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(model("t.json").n_features(), 13);
    let old: String = demos
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            format!("{},{}\n", f[3..14].join(","), f[16])
        })
        .collect();
    std::fs::write(dir.path().join("old.csv"), old).unwrap();
    let o = run(dir.path(), &["predict", "--model", "mem/model.json", "--data", "old.csv"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("prev, visits"), "{}", stderr(&o));
    let o = run(dir.path(), &["train", "--data", "old.csv", "--model", "rf", "--out", "paper.json"]);
    assert!(o.status.success(), "old tables still train the paper set: {}", stderr(&o));
    assert_eq!(model("paper.json").n_features(), 11);

    // The paper set, and a model of a width no set has is refused with a clear message.
    let o = run(dir.path(), &args("paper", "paper"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(model("paper/model.json").n_features(), 11);
    // 14 features: no feature set has that many (12 is the stall set's).
    let d = lfdnav_ml::Dataset::new(vec![0.0; 28], 14, vec![0, 1], 2).unwrap();
    let tree = lfdnav_ml::learner::fit_learner(
        lfdnav_ml::learner::LearnerKind::DecisionTree,
        &Default::default(),
        0,
        &d,
    )
    .unwrap();
    std::fs::write(dir.path().join("fourteen.json"), lfdnav_ml::persist::to_json(&tree).unwrap()).unwrap();
    for cmd in [
        vec!["eval", "--model", "fourteen.json", "--maps", "maps/validation"],
        vec!["predict", "--model", "fourteen.json", "--data", "d.csv"],
    ] {
        let o = run(dir.path(), &cmd);
        assert!(!o.status.success());
        let e = stderr(&o);
        assert!(
            e.contains("fourteen.json") && e.contains("takes 14 features") && e.contains("13 (memory)"),
            "{e}"
        );
    }
    let o = run(dir.path(), &["dagger", "--features", "both", "--maps", "maps", "--quiet"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--features"), "{}", stderr(&o));
}

#[test]
fn dagger_defaults_are_the_best_measured_setting_and_removed_knobs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    write_set(&maps.join("train"), "map,sx,sy,gx,gy,heading\na.map,1,1,14,14,\n");
    write_set(&maps.join("validation"), "map,sx,sy,gx,gy,heading\na.map,1,14,14,1,\n");
    // No DAgger flag: 2 rounds of constant β 0.5 on 20 fresh maps per category, 20 routes each
    // (a small forest keeps the test quick; it is not a DAgger setting).
    let o = run(dir.path(), &["dagger", "--maps", "maps", "--set", "rf.n_estimators=4", "--json", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["model"], "rf");
    assert_eq!(v["iterations"], 2);
    assert_eq!(v["beta_schedule"], "constant:0.5");
    assert_eq!((v["fresh_maps"].as_u64(), v["fresh_routes"].as_u64()), (Some(20), Some(20)));
    assert_eq!(v["fresh_narrow"], 0);
    assert_eq!((v["rollout_slip"].as_f64(), v["rollout_sigma"].as_f64()), (Some(0.0), Some(0.0)));
    for gone in
        ["expert_takeover", "restarts", "restart_placement", "restart_beta", "restart_heading", "segment"]
    {
        assert!(v.get(gone).is_none(), "{gone} is still reported: {v}");
    }
    let rounds = v["rounds"].as_array().unwrap();
    let betas: Vec<f64> = rounds.iter().map(|r| r["beta"].as_f64().unwrap()).collect();
    assert_eq!(betas, [1.0, 0.5, 0.5]);
    // Each round >= 1 drives the 3 x 20 fresh maps' 20 routes, not the 1 training route.
    for r in &rounds[1..] {
        assert_eq!(r["rollouts"]["episodes"], 1200, "{r}");
    }
    assert_eq!(rounds[0]["rollouts"]["episodes"], 1);

    // The knobs removed for showing no gain are unknown to the parser.
    for flag in [
        &["--expert-takeover"][..],
        &["--restarts", "1"],
        &["--restart-placement", "detour"],
        &["--restart-beta", "0.2"],
        &["--restart-heading", "goal"],
        &["--segment", "4"],
    ] {
        let o = run(dir.path(), &one_round_args("bad", flag));
        assert!(!o.status.success(), "{flag:?} should be refused");
        assert!(
            stderr(&o).contains(&format!("unexpected argument '{}'", flag[0])),
            "{flag:?}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn dagger_fresh_narrow_maps_are_driven_and_bad_values_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    write_set(&maps.join("train"), "map,sx,sy,gx,gy,heading\na.map,1,1,14,14,\n");
    write_set(&maps.join("validation"), "map,sx,sy,gx,gy,heading\na.map,1,14,14,1,\n");
    let o = run(
        dir.path(),
        &one_round_args(
            "narrow",
            &["--fresh-maps", "1", "--fresh-routes", "1", "--fresh-narrow", "2", "--save-data"],
        ),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let data = std::fs::read_to_string(dir.path().join("narrow/data.csv")).unwrap();
    for name in ["fresh1_narrow_01.png", "fresh1_narrow_02.png", "fresh1_hard_01.png"] {
        assert!(data.lines().any(|l| l.starts_with(name)), "no rows from {name}");
    }
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("narrow/dagger.json")).unwrap())
            .unwrap();
    assert_eq!(meta["fresh_narrow"], 2);

    assert_refused(
        dir.path(),
        &[
            (
                &["--fresh-maps", "0", "--fresh-narrow", "3"][..],
                "--fresh-narrow 3 needs `--fresh-maps` at least 1",
            ),
            (&["--fresh-maps", "1", "--fresh-narrow", "many"][..], "--fresh-narrow"),
            (&["--fresh-maps", "1", "--fresh-narrow=-1"][..], "--fresh-narrow"),
        ],
    );
}

#[test]
fn a_robot_with_a_size_trains_and_is_validated_on_its_configuration_space() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    // Every start and goal at least 2 cells from the obstacles and the edge.
    write_set(
        &maps.join("train"),
        "map,sx,sy,gx,gy,heading\na.map,10,2,13,14,\na.map,13,2,2,13,\nb.map,2,1,13,14,\nb.map,13,14,2,6,\n",
    );
    write_set(&maps.join("validation"), "map,sx,sy,gx,gy,heading\na.map,2,13,13,1,\nb.map,13,1,2,14,\n");
    let o =
        run(dir.path(), &one_round_args("sized", &["--robot-radius", "1", "--fresh-maps", "0", "--json"]));
    assert!(o.status.success(), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(report["robot_radius"], 1.0);
    let point = run(dir.path(), &one_round_args("point", &["--fresh-maps", "0", "--json"]));
    let point: serde_json::Value = serde_json::from_str(&stdout(&point)).unwrap();
    assert_eq!(point["robot_radius"], 0.0);
    assert_ne!(
        report["rounds"][0]["rows"], point["rounds"][0]["rows"],
        "the sized expert drives other paths"
    );
    // Robustness and unseen take the radius too: the validation routes on the --maps folder,
    // the generated and MovingAI maps in cells.
    let o = run(
        dir.path(),
        &[
            "robustness",
            "--models",
            "sized",
            "--maps",
            "maps",
            "--robot-radius",
            "1",
            "--sigmas",
            "0",
            "--slips",
            "0",
            "--json",
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // Unseen's generated mazes have one-cell corridors: a robot of radius 1 does not fit
    // (`protocols::unseen`'s unit tests show the families drawn for a robot that fits).
    let o = run(
        dir.path(),
        &[
            "unseen",
            "--models",
            "sized",
            "--maps",
            "maps",
            "--robot-radius",
            "1",
            "--out",
            "unseen",
            "--quiet",
        ],
    );
    assert!(!o.status.success() && stderr(&o).contains("for a robot of radius 1 cells"), "{}", stderr(&o));
    assert!(!dir.path().join("unseen").exists());

    // A start within the radius of an obstacle names the route; the radius is refused on the
    // shipped maps and with fresh maps, before any work.
    write_set(&maps.join("validation"), "map,sx,sy,gx,gy,heading\na.map,5,3,13,1,\n");
    assert_refused(
        dir.path(),
        &[
            (&["--robot-radius", "1", "--fresh-maps", "0"], "within the robot radius"),
            (&["--robot-radius", "1"], "set `--fresh-maps` to 0"),
        ],
    );
    let o = run(dir.path(), &["reproduce", "--robot-radius", "1", "--dagger-rounds", "0", "--quiet"]);
    assert!(!o.status.success() && stderr(&o).contains("the shipped maps are the paper's"), "{}", stderr(&o));
    let o = run(dir.path(), &["reproduce", "--maps", "maps", "--robot-radius", "1", "--quiet"]);
    assert!(!o.status.success() && stderr(&o).contains("set `--dagger-fresh-maps` to 0"), "{}", stderr(&o));
}

#[test]
fn a_noisy_dagger_records_its_noise_in_the_final_model_and_none_in_round_0s() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    write_set(&maps.join("train"), "map,sx,sy,gx,gy,heading\na.map,1,1,14,14,\nb.map,2,8,14,6,\n");
    write_set(&maps.join("validation"), "map,sx,sy,gx,gy,heading\na.map,1,14,14,1,\n");
    let args = [
        "dagger",
        "--set",
        "rf.n_estimators=4",
        "--iterations",
        "1",
        "--fresh-maps",
        "0",
        "--maps",
        "maps",
        "--sonar-noise",
        "harsh",
        "--out",
        "noisy",
        "--quiet",
    ];
    let o = run(dir.path(), &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let trained_on = |f: &str| {
        let text = std::fs::read_to_string(dir.path().join("noisy").join(f)).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["trained_on"].clone()
    };
    // Round 0 is fitted on the clean demonstrations; the later rounds' rollouts ran under harsh.
    assert_eq!(trained_on("model.json")["sonar_noise"], "harsh");
    assert!(trained_on("bc.json").get("sonar_noise").is_none(), "{}", trained_on("bc.json"));
    assert_eq!(trained_on("bc.json")["teacher"], "replan");
}
