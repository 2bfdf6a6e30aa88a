//! End-to-end tests of every command on a small map set in a temporary folder.

use std::path::{Path, PathBuf};

use lfdnav_core::OccupancyGrid;
use lfdnav_tests::{fails_cleanly, json, ok, run, stderr, stdout, workspace_root, write_set};
use serde_json::Value;

/// Two 20x20 maps with walls and six routes, written as `dir/{train,validation}/`.
fn small_maps(dir: &Path) -> PathBuf {
    let root = dir.join("maps");
    for (sub, shift) in [("train", 0), ("validation", 1)] {
        let d = root.join(sub);
        std::fs::create_dir_all(&d).unwrap();
        let mut a = OccupancyGrid::new(20, 20);
        a.fill_rect(6 + shift, 0, 7 + shift, 12, true);
        a.fill_rect(12, 8, 19, 9, true);
        lfdnav_core::io::png::write_png(d.join("a.png"), &a).unwrap();
        let mut b = OccupancyGrid::new(20, 20);
        b.fill_rect(3, 10, 15, 11 + shift, true);
        lfdnav_core::io::png::write_png(d.join("b.png"), &b).unwrap();
        std::fs::write(
            d.join("routes.csv"),
            "map,sx,sy,gx,gy,heading\na.png,1,1,18,1,\na.png,18,18,2,3,4\na.png,1,18,16,3,\n\
             b.png,1,1,18,18,\nb.png,18,1,2,18,2\nb.png,10,2,10,17,\n",
        )
        .unwrap();
    }
    root
}

/// The PNG files in `dir` (a staged folder also holds its `.lfdnav-folder` marker).
fn pngs_in(dir: &Path) -> usize {
    std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "png"))
        .count()
}

#[test]
fn demos_train_predict_eval() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let maps = small_maps(dir);
    let train = maps.join("train");
    let d = json(&run(dir, &["demos", "--maps", train.to_str().unwrap(), "--out", "demos.csv", "--json"]));
    let rows = d["rows"].as_u64().unwrap();
    assert!(rows > 50, "{d}");
    let csv = std::fs::read_to_string(dir.join("demos.csv")).unwrap();
    // The paper's columns, then the (off-by-default) memory features prev,visits, the label, and
    // the other memory columns (v1..v8, r1..r8, u1..u8, stall).
    assert!(csv.starts_with("map,route,step,d1,d2,d3,d4,d5,d6,d7,d8,gr,dg,dr,prev,visits,action,v1,"));
    assert_eq!(csv.lines().count() as u64, rows + 1);
    // Restarts add rows; the noise-injected rollouts (`--perturb`, `--rollouts`) measured no gain
    // and are gone, from `demos` and `reproduce` alike.
    let r = json(&run(
        dir,
        &["demos", "--maps", train.to_str().unwrap(), "--out", "r.csv", "--restarts", "2", "--json"],
    ));
    assert!(r["rows"].as_u64().unwrap() > rows, "{r}");
    for cmd in ["demos", "reproduce"] {
        for flag in [["--perturb", "0.2"], ["--rollouts", "4"]] {
            fails_cleanly(&run(dir, &[cmd, flag[0], flag[1]]), &format!("unexpected argument '{}'", flag[0]));
        }
    }

    let t = json(&run(
        dir,
        &["train", "--data", "demos.csv", "--model", "soft:rf+xgb", "--set", "n_estimators=5", "--json"],
    ));
    let m = &t["models"][0];
    assert_eq!(m["name"], "RF-XGB");
    assert_eq!(m["kind"], "soft");
    for k in ["accuracy", "precision", "recall", "f1", "fit_s"] {
        assert!(m[k].as_f64().is_some(), "{k} missing: {m}");
    }
    assert!(dir.join("model.json").exists());

    let p = ok(&run(dir, &["predict", "--model", "model.json", "--data", "demos.csv", "--proba"]));
    let mut lines = p.lines();
    assert_eq!(lines.next().unwrap(), "p0,p1,p2,p3,p4,p5,p6,p7,action");
    let first: Vec<f64> = lines.next().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(first.len(), 9);
    assert!((first[..8].iter().sum::<f64>() - 1.0).abs() < 1e-4);
    assert_eq!(p.lines().count() as u64, rows + 1);

    let e = json(&run(
        dir,
        &["eval", "--model", "model.json", "--maps", maps.join("validation").to_str().unwrap(), "--json"],
    ));
    assert_eq!(e["episodes"], 6);
    assert_eq!(e["expert"]["tr"], 100.0);
    let ep = &e["models"][0]["episodes"];
    assert_eq!(ep.as_array().unwrap().len(), 6);
    for k in ["map", "sx", "sy", "gx", "gy", "outcome", "steps", "length", "time_s"] {
        assert!(!ep[0][k].is_null(), "episode field {k} missing");
    }
    let outcomes = &e["models"][0]["outcomes"];
    let total: u64 =
        ["success", "collision", "loop", "step_limit"].iter().map(|k| outcomes[k].as_u64().unwrap()).sum();
    assert_eq!(total, 6);

    // Rendering writes one PNG per episode.
    ok(&run(
        dir,
        &[
            "eval",
            "--model",
            "model.json",
            "--maps",
            maps.join("validation").to_str().unwrap(),
            "--render",
            "renders",
        ],
    ));
    assert_eq!(pngs_in(&dir.join("renders")), 6);

    // Actions drawn from the probabilities: seeded, the same with 1 and 2 threads.
    let v = maps.join("validation");
    let v = v.to_str().unwrap();
    let sampled = |threads: &str, seed: &str| {
        let args = ["--threads", threads, "eval", "--model", "model.json", "--maps", v, "--json"];
        let e = json(&run(
            dir,
            &[&args[..], &["--sample-temperature", "1", "--sample-floor", "0.1", "--seed", seed]].concat(),
        ));
        assert_eq!(e["sample_temperature"], 1.0);
        let ep = e["models"][0]["episodes"].as_array().unwrap().clone();
        ep.iter().map(|x| (x["outcome"].to_string(), x["steps"].as_u64().unwrap())).collect::<Vec<_>>()
    };
    assert_eq!(sampled("1", "3"), sampled("2", "3"));
    let eval = ["eval", "--model", "model.json", "--maps", v];
    fails_cleanly(&run(dir, &[&eval[..], &["--sample-temperature", "0"]].concat()), "--sample-temperature");
    fails_cleanly(
        &run(dir, &[&eval[..], &["--sample-temperature", "1", "--sample-floor", "1"]].concat()),
        "--sample-floor",
    );
    fails_cleanly(&run(dir, &[&eval[..], &["--sample-floor", "0.2"]].concat()), "--sample-temperature");
}

#[test]
fn reproduce_is_thread_count_independent() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let maps = small_maps(dir);
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = format!("results{threads}");
        let o = run(
            dir,
            &[
                "--threads",
                threads,
                "reproduce",
                "--maps",
                maps.to_str().unwrap(),
                "--out",
                &out,
                "--seed",
                "3",
                "--dagger-fresh-maps",
                "1",
                "--dagger-rounds",
                "1",
            ],
        );
        let text = ok(&o);
        assert!(text.contains("Table 2") && text.contains("Table 3"), "{text}");
        assert!(text.contains("Beyond the paper: DAgger"), "{text}");
        for f in [
            "results.json",
            "table2.csv",
            "table3.csv",
            "training.csv",
            "fig6_training_base.png",
            "fig7_training_votes.png",
            "fig8_training_times.png",
            "tr_per_model.png",
            "fig9_trajectories.png",
            "dagger.csv",
            "dagger_rounds.png",
        ] {
            assert!(dir.join(&out).join(f).exists(), "{out}/{f} missing");
        }
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(&out).join("results.json")).unwrap())
                .unwrap();
        // Timings differ between runs; everything else must not.
        let v = lfdnav_tests::untimed(&v);
        outs.push(v);
    }
    assert_eq!(outs[0], outs[1]);
    let v = &outs[0];
    assert_eq!(v["seed"], 3);
    assert_eq!(v["episodes"], 6);
    let models = v["models"].as_array().unwrap();
    assert_eq!(models.len(), 26);
    assert_eq!(models.iter().filter(|m| m["kind"] == "base").count(), 4);
    assert!(models.iter().any(|m| m["name"] == "RF-ADA-BAG-XGB" && m["kind"] == "hard"));
    // Beyond the paper: DAgger rows for the default `--dagger-models xgb,vote` (1 round after
    // BC here): XGB, then the best behaviour-cloning vote on the selection episodes.
    let dagger = v["dagger"].as_array().unwrap();
    assert_eq!(dagger.len(), 2);
    assert_eq!(dagger[0]["spec"], "xgb");
    assert!(dagger[1]["model"]["kind"] == "hard" || dagger[1]["model"]["kind"] == "soft");
    // The first vote (paper order) of the highest selection TR.
    let mut best_vote: Option<&Value> = None;
    for m in models.iter().filter(|m| m["kind"] != "base") {
        if best_vote.is_none_or(|b| m["selection_tr"].as_f64() > b["selection_tr"].as_f64()) {
            best_vote = Some(m);
        }
    }
    let best_vote = best_vote.unwrap();
    assert_eq!(
        (&dagger[1]["model"]["kind"], &dagger[1]["model"]["members"]),
        (&best_vote["kind"], &best_vote["members"])
    );
    for d in dagger {
        let rounds = d["rounds"].as_array().unwrap();
        assert_eq!(rounds.len(), 2);
        assert!(rounds.windows(2).all(|w| w[1]["rows"].as_u64() > w[0]["rows"].as_u64()));
        let o = &d["model"]["outcomes"];
        let total: u64 =
            ["success", "collision", "loop", "step_limit"].iter().map(|k| o[k].as_u64().unwrap()).sum();
        assert_eq!(total, 6);
    }
    let csv = std::fs::read_to_string(dir.join("results1/dagger.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 2);
    let t3 = std::fs::read_to_string(dir.join("results1/table3.csv")).unwrap();
    assert_eq!(t3.lines().count(), 12);
    assert!(t3.lines().nth(3).unwrap().starts_with("RF-XGB,"));
}

#[test]
fn maps_and_expert_commands() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let g = ok(&run(dir, &["maps", "generate", "--out", "gen"]));
    assert!(g.contains("wrote"));
    // Regenerated with the default seed: byte for byte the shipped validation maps.
    for f in ["easy_01.png", "hard_13.png", "routes.csv"] {
        let shipped = std::fs::read(workspace_root().join("maps/validation").join(f)).unwrap();
        assert_eq!(std::fs::read(dir.join("gen/validation").join(f)).unwrap(), shipped, "{f}");
    }
    ok(&run(
        dir,
        &[
            "maps",
            "show",
            "gen/validation/hard_01.png",
            "--routes",
            "gen/validation/routes.csv",
            "--out",
            "h.png",
        ],
    ));
    assert!(std::fs::read(dir.join("h.png")).unwrap().starts_with(b"\x89PNG"));
    let shown = json(&run(
        dir,
        &[
            "maps",
            "show",
            "gen/validation/empty.png",
            "--routes",
            "gen/validation/routes.csv",
            "--out",
            "e.png",
            "--json",
        ],
    ));
    assert_eq!(
        (shown["width"].as_u64(), shown["height"].as_u64(), shown["blocked"].as_u64()),
        (Some(53), Some(53), Some(0))
    );
    let drawn = shown["routes"].as_array().unwrap();
    assert_eq!(drawn.len(), 2);
    // (2,2) -> (48,48) on the empty map: 46 diagonal steps.
    assert!((drawn[0]["optimal_length"].as_f64().unwrap() - 46.0 * 2f64.sqrt()).abs() < 1e-9);
    let generated = json(&run(dir, &["maps", "generate", "--out", "gen2", "--seed", "5", "--json"]));
    assert_eq!(generated["seed"], 5);
    assert_eq!(generated["validation"]["maps"], 40);
    assert_eq!(generated["validation"]["routes"], 80);
    assert_eq!(generated["train"]["routes"], 12000);
    assert_eq!(generated["files"].as_array().unwrap().len(), 642);
    // A smaller training set: the same first maps and routes as the shipped one.
    let small = json(&run(
        dir,
        &["maps", "generate", "--out", "gen3", "--train-maps", "2", "--train-routes", "3", "--json"],
    ));
    assert_eq!((small["train"]["maps"].as_u64(), small["train"]["routes"].as_u64()), (Some(6), Some(18)));
    assert_eq!(
        std::fs::read(dir.join("gen3/train/hard_02.png")).unwrap(),
        std::fs::read(workspace_root().join("maps/train/hard_002.png")).unwrap()
    );
    let shipped_routes = std::fs::read_to_string(workspace_root().join("maps/train/routes.csv")).unwrap();
    let first = std::fs::read_to_string(dir.join("gen3/train/routes.csv")).unwrap();
    let strip = |l: &str| l.split_once(',').map(|(_, rest)| rest.to_string()).unwrap_or_default();
    assert_eq!(strip(first.lines().nth(1).unwrap()), strip(shipped_routes.lines().nth(1).unwrap()));
    let bad = run(dir, &["maps", "generate", "--out", "gen4", "--train-maps", "0"]);
    assert!(!bad.status.success() && stderr(&bad).contains("--train-maps"));
    // Larger paper-style sets: N×N maps, the paper's two routes kept at their distances from the
    // edges, the obstacle counts scaled by the area.
    let big = json(&run(
        dir,
        &[
            "maps",
            "generate",
            "--out",
            "gen5",
            "--size",
            "106",
            "--train-maps",
            "1",
            "--train-routes",
            "2",
            "--json",
        ],
    ));
    assert_eq!((big["size"].as_u64(), big["validation"]["routes"].as_u64()), (Some(106), Some(80)));
    let png = image::open(dir.join("gen5/validation/hard_01.png")).unwrap();
    assert_eq!((png.width(), png.height()), (106, 106));
    let routes = std::fs::read_to_string(dir.join("gen5/validation/routes.csv")).unwrap();
    assert!(
        routes.contains("hard_01.png,2,2,101,101,") && routes.contains("hard_01.png,102,2,3,103,"),
        "{routes}"
    );
    for size in ["8", "5000"] {
        let bad = run(dir, &["maps", "generate", "--out", "gen6", "--size", size]);
        assert!(
            !bad.status.success() && stderr(&bad).contains(&format!("--size {size}")),
            "{}",
            stderr(&bad)
        );
        assert!(stderr(&bad).contains("16 to 4096"), "{}", stderr(&bad));
        assert!(!dir.join("gen6").exists(), "nothing written before the check");
    }

    let data = workspace_root().join("crates/lfdnav-core/tests/data/movingai");
    let map = data.join("arena.map");
    let scen = data.join("arena.map.scen");
    let s = json(&run(
        dir,
        &["expert", "--map", map.to_str().unwrap(), "--scen", scen.to_str().unwrap(), "--json"],
    ));
    assert_eq!(s["mismatches"], 0);
    assert_eq!(s["queries"], 160);
    let q = json(&run(
        dir,
        &["expert", "--map", map.to_str().unwrap(), "--from", "1,11", "--to", "1,12", "--json"],
    ));
    assert_eq!(q["length"], 1.0);
    // A scenario whose optimal lengths are wrong: mismatches reported, exit 1.
    let bad = std::fs::read_to_string(&scen).unwrap().replacen("\t1\n", "\t2\n", 1);
    std::fs::write(dir.join("bad.scen"), bad).unwrap();
    let o = run(dir, &["expert", "--map", map.to_str().unwrap(), "--scen", "bad.scen"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).contains("1 mismatches"));
}

#[test]
fn bad_inputs_give_clear_errors_and_no_output() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let maps = small_maps(dir);
    fails_cleanly(
        &run(dir, &["train", "--data", "nope.csv", "--model", "rf", "--out", "m.json"]),
        "nope.csv",
    );
    std::fs::write(dir.join("bad.csv"), "d1,d2,d3,d4,d5,d6,d7,d8,gr,dg,dr,action\n1,1,1,1,1,1,1,1,0,0,x,0\n")
        .unwrap();
    fails_cleanly(
        &run(dir, &["train", "--data", "bad.csv", "--model", "rf", "--out", "m.json"]),
        "bad.csv:2: column dr",
    );
    std::fs::write(
        dir.join("ok.csv"),
        "d1,d2,d3,d4,d5,d6,d7,d8,gr,dg,dr,action\n1,1,1,1,1,1,1,1,0,0,3,0\n2,1,1,1,1,1,1,1,0,0,3,1\n",
    )
    .unwrap();
    fails_cleanly(
        &run(dir, &["train", "--data", "ok.csv", "--model", "svm", "--out", "m.json"]),
        "unknown learner `svm`",
    );
    fails_cleanly(
        &run(dir, &["train", "--data", "ok.csv", "--model", "rf", "--set", "n_trees=3", "--out", "m.json"]),
        "n_trees",
    );
    assert!(!dir.join("m.json").exists(), "no model written after an error");

    // A model trained on other features is refused by predict and eval.
    let d = lfdnav_ml::Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 2, vec![0, 1], 2).unwrap();
    let tree = lfdnav_ml::learner::fit_learner(
        lfdnav_ml::learner::LearnerKind::DecisionTree,
        &Default::default(),
        0,
        &d,
    )
    .unwrap();
    std::fs::write(dir.join("two.json"), lfdnav_ml::persist::to_json(&tree).unwrap()).unwrap();
    fails_cleanly(
        &run(dir, &["predict", "--model", "two.json", "--data", "ok.csv", "--out", "p.csv"]),
        "2 features",
    );
    assert!(!dir.join("p.csv").exists());
    fails_cleanly(
        &run(dir, &["eval", "--model", "two.json", "--maps", maps.join("validation").to_str().unwrap()]),
        "2 features",
    );
    std::fs::write(
        dir.join("junk.json"),
        "{\"format\":\"lfdnav-model\",\"version\":1,\"model\":{\"kind\":\"decision_tree\"",
    )
    .unwrap();
    fails_cleanly(&run(dir, &["predict", "--model", "junk.json", "--data", "ok.csv"]), "junk.json");
    // A route whose start is an obstacle names the routes file and line.
    std::fs::write(maps.join("validation/routes.csv"), "map,sx,sy,gx,gy\na.png,1,1,18,1\na.png,7,3,2,2\n")
        .unwrap();
    fails_cleanly(
        &run(dir, &["eval", "--model", "two.json", "--maps", maps.join("validation").to_str().unwrap()]),
        "2 features",
    );
    fails_cleanly(
        &run(dir, &["demos", "--maps", maps.join("validation").to_str().unwrap(), "--out", "d.csv"]),
        "routes.csv:3",
    );
    assert!(!dir.join("d.csv").exists());
    fails_cleanly(
        &run(dir, &["expert", "--map", "missing.png", "--from", "1,1", "--to", "2,2"]),
        "missing.png",
    );
    fails_cleanly(&run(dir, &["--threads", "0", "demos"]), "--threads");
}

#[test]
fn eval_drives_the_baselines() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let maps = small_maps(dir);
    let v = maps.join("validation");
    let v = v.to_str().unwrap();
    for name in ["expert", "bug2", "replan"] {
        let o = json(&run(dir, &["eval", "--policy", name, "--maps", v, "--render", name, "--json"]));
        let m = &o["models"][0];
        assert_eq!((m["name"].as_str(), m["kind"].as_str()), (Some(name), Some("baseline")), "{o}");
        assert_eq!(m["episodes"].as_array().unwrap().len(), 6);
        assert_eq!(m["outcomes"]["collision"].as_u64(), Some(0), "{o}");
        assert_eq!(pngs_in(&dir.join(name)), 6);
        if name != "bug2" {
            assert_eq!(m["tr"].as_f64(), Some(100.0), "{o}");
        }
    }
    let table = ok(&run(dir, &["eval", "--policy", "replan", "--maps", v]));
    assert!(table.contains("replan") && table.contains("baseline"), "{table}");
    fails_cleanly(&run(dir, &["eval", "--policy", "replan", "--model", "m.json"]), "cannot be used with");
    fails_cleanly(&run(dir, &["eval", "--policy", "dijkstra"]), "expected one of expert, bug2, replan");
    // The sensor-only baselines plan for a point robot: a robot radius is refused, the expert's not.
    let open = dir.join("open");
    std::fs::create_dir_all(&open).unwrap();
    lfdnav_core::io::png::write_png(open.join("o.png"), &OccupancyGrid::new(20, 20)).unwrap();
    std::fs::write(open.join("routes.csv"), "map,sx,sy,gx,gy,heading\no.png,5,5,14,14,\n").unwrap();
    let o = open.to_str().unwrap();
    ok(&run(dir, &["eval", "--policy", "expert", "--maps", o, "--robot-radius", "1"]));
    fails_cleanly(
        &run(dir, &["eval", "--policy", "bug2", "--maps", o, "--robot-radius", "1"]),
        "point robot",
    );
}

#[test]
fn what_a_new_user_met() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let maps = small_maps(dir);
    let (train, v) = (maps.join("train"), maps.join("validation"));
    let (train, v) = (train.to_str().unwrap(), v.to_str().unwrap());
    ok(&run(dir, &["demos", "--maps", train, "--out", "demos.csv"]));
    std::fs::create_dir(dir.join("models")).unwrap();
    for (file, features) in [("models/rf_paper.json", "paper"), ("models/rf_full.json", "full")] {
        let args = ["train", "--data", "demos.csv", "--model", "rf", "--set", "n_estimators=3"];
        ok(&run(dir, &[&args[..], &["--features", features, "--out", file]].concat()));
    }
    // Two forests in one folder: each row is named by its file and shows its feature set.
    let e = json(&run(dir, &["eval", "--model", "models", "--maps", v, "--json"]));
    let rows: Vec<(&str, &str, &str)> = e["models"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| (m["file"].as_str().unwrap(), m["name"].as_str().unwrap(), m["features"].as_str().unwrap()))
        .collect();
    let file = |name: &str| Path::new("models").join(name).display().to_string();
    assert_eq!(
        rows,
        [(file("rf_full.json").as_str(), "RF", "full"), (file("rf_paper.json").as_str(), "RF", "paper")]
    );
    let table = ok(&run(dir, &["eval", "--model", "models", "--maps", v]));
    let line = |f: &str| {
        table.lines().find(|l| l.contains(f)).unwrap_or_else(|| panic!("{f}:\n{table}")).to_string()
    };
    assert!(line("rf_full.json").contains(" full ") && line("rf_paper.json").contains(" paper "), "{table}");
    assert!(table.lines().nth(1).unwrap().starts_with("file ") && table.contains(" features "), "{table}");

    // A map file given as --maps is named as a file, not as a missing folder.
    fails_cleanly(
        &run(dir, &["eval", "--model", "models", "--maps", &format!("{v}/a.png")]),
        "a file, not a folder",
    );
    fails_cleanly(&run(dir, &["demos", "--maps", &format!("{v}/a.png")]), "a file, not a folder");
    // A misspelt hyper-parameter gets the closest known name.
    fails_cleanly(
        &run(dir, &["train", "--data", "demos.csv", "--model", "rf", "--set", "rf.n_estimator=10"]),
        "did you mean `n_estimators`?",
    );
    // A missing file: its cause is said once, not again as a "caused by" line.
    for args in [
        &["expert", "--map", "arena.map", "--scen", "arena.map.scen"][..],
        &["train", "--data", "none.csv", "--model", "rf"],
        &["eval", "--model", "models", "--maps", v, "--routes", "none.csv"],
    ] {
        let o = run(dir, args);
        let err = stderr(&o);
        assert!(!o.status.success(), "{args:?}");
        assert_eq!(err.matches("No such file or directory").count(), 1, "{args:?}:\n{err}");
    }
}

#[test]
fn regimes_over_seeds_write_each_seed_and_a_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let small = [
        "--sizes",
        "32",
        "--sigmas",
        "0.1",
        "--maps-per-family",
        "1",
        "--routes-per-map",
        "1",
        "--queries-per-map",
        "1",
        "-q",
    ];
    let mut args = vec!["regimes", "--seeds", "2", "--out", "r"];
    args.extend(small);
    let out = ok(&run(dir, &args));
    assert!(out.contains("over 2 seeds") && out.contains("| validation | 53 | 0.1 | 80 |"), "{out}");
    for seed in ["seed-0", "seed-1"] {
        assert!(dir.join("r").join(seed).join("regimes.json").is_file(), "{seed}");
    }
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("r/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["seeds"], serde_json::json!([0, 1]));
    let belief = summary["rows"].as_array().unwrap().iter().find(|r| r["policy"] == "belief").unwrap();
    assert_eq!(belief["tr"]["n"], 2, "{belief}");
    // A folder with per-seed policies but not every seed's is refused before any work.
    std::fs::create_dir_all(dir.join("m/seed-0")).unwrap();
    let mut bad = vec!["regimes", "--seeds", "2", "--models", "x=m", "--out", "r2"];
    bad.extend(small);
    fails_cleanly(&run(dir, &bad), "seed-1");
    assert!(!dir.join("r2").exists());
    fails_cleanly(&run(dir, &["regimes", "--seeds", "2", "--seed", "3"]), "cannot be used with");
}

#[test]
fn robustness_over_seeds_writes_each_seed_and_a_summary() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_set(&dir.join("maps/train"), "map,sx,sy,gx,gy,heading\na.map,1,1,14,14,\nb.map,2,8,14,6,\n");
    write_set(&dir.join("maps/validation"), "map,sx,sy,gx,gy,heading\na.map,1,14,14,1,\nb.map,14,1,1,14,\n");
    let small = [
        "--maps",
        "maps",
        "--set",
        "rf.n_estimators=2",
        "--iterations",
        "1",
        "--fresh-maps",
        "0",
        "--sigmas",
        "0,0.1",
        "--slips",
        "0",
        "--dropouts",
        "0.1",
        "-q",
    ];
    let mut args = vec!["robustness", "--seeds", "2", "--out", "r"];
    args.extend(small);
    let out = ok(&run(dir, &args));
    assert!(out.contains("Robustness over 2 seeds") && out.contains("| σ 0.1 |"), "{out}");
    assert!(out.contains("| dropout 0.1 |") && out.contains("belief"), "{out}");
    for seed in ["seed-0", "seed-1"] {
        for file in ["robustness.csv", "robustness_sigma.png", "robustness_dropout.png"] {
            assert!(dir.join("r").join(seed).join(file).is_file(), "{seed}/{file}");
        }
    }
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("r/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["seeds"], serde_json::json!([0, 1]));
    let rows = summary["rows"].as_array().unwrap();
    assert!(rows.iter().all(|r| r["tr"]["n"] == 2), "{summary}");
    // Each seed's sweep is the single-seed command's with that seed.
    let single = ok(&run(dir, &[&["robustness", "--seed", "1", "--out", "one"][..], &small[..]].concat()));
    assert!(single.contains("wrote"), "{single}");
    let csv = |p: &str| {
        std::fs::read_to_string(dir.join(p))
            .unwrap()
            .lines()
            .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_string()) // without µs/step
            .collect::<Vec<_>>()
    };
    assert_eq!(csv("r/seed-1/robustness.csv"), csv("one/robustness.csv"));
    // A models folder with per-seed folders but not every seed's is refused before any work.
    std::fs::create_dir_all(dir.join("m/seed-0")).unwrap();
    let mut bad = vec!["robustness", "--seeds", "2", "--models", "m", "--out", "r2"];
    bad.extend(small);
    fails_cleanly(&run(dir, &bad), "seed-1");
    assert!(!dir.join("r2").exists());
    fails_cleanly(&run(dir, &["robustness", "--seeds", "2", "--seed", "3"]), "cannot be used with");
}
