//! End-to-end: the figures `lfdnav reproduce` writes are real pictures, `training.csv` carries the
//! paper's values in its `paper_*` columns, and `--save-models` keeps 26 models that
//! `lfdnav eval --model DIR` runs.

use std::path::Path;

use lfdnav_tests::{fails_cleanly, json, ok, run, write_set, TINY_TRAIN_ROUTES};

/// A tiny training set and a validation set whose maps name tiers (`easy_a.map`, `hard_b.map`).
fn tiny_maps(dir: &Path) {
    let maps = dir.join("maps");
    write_set(&maps.join("train"), TINY_TRAIN_ROUTES);
    let val = maps.join("validation");
    write_set(&val, "");
    std::fs::rename(val.join("a.map"), val.join("easy_a.map")).unwrap();
    std::fs::rename(val.join("b.map"), val.join("hard_b.map")).unwrap();
    std::fs::write(
        val.join("routes.csv"),
        "map,sx,sy,gx,gy,heading\neasy_a.map,1,14,14,1,\neasy_a.map,14,1,1,14,\n\
         hard_b.map,14,1,1,14,\nhard_b.map,1,1,14,14,\n",
    )
    .unwrap();
}

const FAST: [&str; 8] =
    ["--maps", "maps", "--dagger-rounds", "0", "--set", "n_estimators=3", "--selection-maps", "0"];

/// The figures of one run's folder.
const FIGURES: [&str; 8] = [
    "fig1_2_sensing.png",
    "fig5_validation_maps.png",
    "fig6_training_base.png",
    "fig7_training_votes.png",
    "fig8_training_times.png",
    "fig9_trajectories.png",
    "tr_per_model.png",
    "tr_per_tier.png",
];

/// Decodes a PNG: at least `min` pixels each way, and no colour covering 99.5 % of it.
fn assert_picture(path: &Path, min: (u32, u32)) {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    let (w, h) = img.dimensions();
    assert!(w >= min.0 && h >= min.1, "{}: {w}x{h}", path.display());
    let mut counts = std::collections::HashMap::new();
    for p in img.pixels() {
        *counts.entry(p.0).or_insert(0usize) += 1;
    }
    let top = counts.values().max().copied().unwrap_or(0);
    assert!(counts.len() > 8, "{}: {} colours", path.display(), counts.len());
    assert!((top as f64) < 0.995 * (w * h) as f64, "{}: one colour covers nearly all of it", path.display());
}

fn csv_rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines.map(|l| head.iter().cloned().zip(l.split(',').map(String::from)).collect()).collect()
}

#[test]
fn reproduce_writes_every_figure_the_paper_columns_and_the_models() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    tiny_maps(dir);
    let mut args = vec!["reproduce", "--out", "out", "--save-models", "models", "--quiet"];
    args.extend(FAST);
    ok(&run(dir, &args));
    // The saved models record the range and features they were trained with.
    let rf = std::fs::read_to_string(dir.join("models/rf.json")).unwrap();
    assert!(
        rf.contains(r#""trained_on":{"actions":8,"features":"paper","sonar_range":10.0,"teacher":"expert"}"#),
        "{}",
        &rf[..120]
    );
    let sizes = [(1000, 500), (800, 300), (1000, 300), (1000, 600), (1000, 600), (800, 800), (1000, 600)];
    for (f, min) in FIGURES.iter().zip(sizes) {
        assert_picture(&dir.join("out").join(f), min);
    }
    // No temporary file left beside them (the one hidden file marks the folder as a run's).
    for e in std::fs::read_dir(dir.join("out")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with('.') || name == ".lfdnav-folder", "left behind: {name}");
    }

    let rows = csv_rows(&dir.join("out/training.csv"));
    assert_eq!(rows.len(), 26);
    let head = std::fs::read_to_string(dir.join("out/training.csv")).unwrap();
    assert!(
        head.starts_with(
            "model,kind,members,accuracy,precision_macro,recall_macro,f1_macro,precision_weighted,f1_weighted,\
             fit_s,paper_accuracy,paper_precision,paper_fit_s\n"
        ),
        "{head}"
    );
    let cell = |name: &str, kind: &str, col: &str| {
        let r = rows
            .iter()
            .find(|r| r["model"] == name && r["kind"] == kind)
            .unwrap_or_else(|| panic!("{kind} {name}"));
        r[col].clone()
    };
    assert_eq!(cell("RF", "base", "paper_accuracy"), "95.4");
    assert_eq!(cell("RF", "base", "paper_fit_s"), "2.36");
    assert_eq!(cell("XGB", "base", "paper_accuracy"), "95.2");
    assert_eq!(cell("RF-XGB", "soft", "paper_precision"), "96");
    assert_eq!(cell("ADA-BAG", "soft", "paper_precision"), "82");
    assert_eq!(cell("RF-XGB-ADA", "hard", "paper_precision"), "95.6");
    assert_eq!(cell("ADA-BAG", "hard", "paper_precision"), "73.5");
    let given: usize = rows
        .iter()
        .map(|r| {
            ["paper_accuracy", "paper_precision", "paper_fit_s"].iter().filter(|c| !r[**c].is_empty()).count()
        })
        .sum();
    assert_eq!(given, 7, "only the paper's seven values are filled in");
    // The macro recall is not the accuracy (the support-weighted recall would be).
    assert!(rows.iter().any(|r| r["recall_macro"] != r["accuracy"]));

    // The 26 models, loadable by `eval`.
    let models: Vec<_> = std::fs::read_dir(dir.join("models")).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(
        models.iter().filter(|p| p.extension().is_some_and(|e| e == "json")).count(),
        26,
        "{models:?}"
    );
    assert!(dir.join("models/rf.json").exists() && dir.join("models/soft_rf+xgb.json").exists());
    let e = json(&run(
        dir,
        &[
            "eval",
            "--model",
            "models",
            "--maps",
            "maps/validation",
            "--render",
            "renders",
            "--json",
            "--quiet",
        ],
    ));
    let evaluated = e["models"].as_array().unwrap();
    assert_eq!(evaluated.len(), 26, "{e}");
    // Each saved model drives as it did in the run: the TR `reproduce` reported.
    let reported: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/results.json")).unwrap()).unwrap();
    for m in evaluated {
        let r = reported["models"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["name"] == m["name"] && r["kind"] == m["kind"])
            .unwrap_or_else(|| panic!("{} {} not in results.json", m["kind"], m["name"]));
        assert_eq!(m["tr"], r["tr"], "{} {}", m["kind"], m["name"]);
    }
    // One render per model and episode: a hard and a soft vote of the same learners (`RF-ADA`)
    // write files of their own, and their legends say which.
    let renders = std::fs::read_dir(dir.join("renders"))
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "png"))
        .count();
    assert_eq!(renders, 26 * 4, "a render replaced another");
    assert!(dir.join("renders/hard_RF-ADA_000_easy_a.png").exists());
    assert!(dir.join("renders/soft_RF-ADA_000_easy_a.png").exists());
}

#[test]
fn save_models_is_checked_before_the_work_and_splits_by_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    tiny_maps(dir);
    // A folder that cannot be created (its parent is a file): refused before any work.
    std::fs::write(dir.join("file"), "").unwrap();
    let mut args = vec!["reproduce", "--out", "out", "--save-models", "file/models", "--quiet"];
    args.extend(FAST);
    let o = run(dir, &args);
    fails_cleanly(&o, "file/models");
    assert!(!dir.join("out").exists(), "work started before the check");

    let mut args = vec!["reproduce", "--out", "out", "--save-models", "models", "--seeds", "2", "--quiet"];
    args.extend(FAST);
    ok(&run(dir, &args));
    for s in ["seed-0", "seed-1"] {
        let n = std::fs::read_dir(dir.join("models").join(s)).unwrap().count();
        assert_eq!(n, 26, "{s}");
        for f in FIGURES {
            assert!(dir.join("out").join(s).join(f).exists(), "{s}/{f}");
        }
    }
}
