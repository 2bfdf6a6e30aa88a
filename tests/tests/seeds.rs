//! End-to-end: `lfdnav reproduce --seeds` on a tiny map set writes each seed's outputs, a summary
//! whose means are those of the seeds' own results, a selected model chosen on the selection
//! episodes, tiers on the generated maps, and the same run for a seed whether alone or among
//! others.

use std::path::Path;

use lfdnav_tests::{run, stderr, untimed, write_tiny_sets};
use serde_json::Value;

fn read(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
        .unwrap()
}

/// A results.json's models without their timings (which differ run to run), at any depth.
fn models(v: &Value) -> Value {
    untimed(&v["models"])
}

const FAST: [&str; 12] = [
    "--maps",
    "maps",
    "--dagger-rounds",
    "0",
    "--set",
    "n_estimators=3",
    "--selection-maps",
    "2",
    "--validation-maps",
    "1",
    "--quiet",
    "--json",
];

#[test]
fn seeds_write_each_run_and_a_summary_of_them() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_tiny_sets(dir);
    let mut args = vec!["reproduce", "--seeds", "2", "--out", "r"];
    args.extend(FAST);
    let o = run(dir, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let seeds = [read(&dir.join("r/seed-0/results.json")), read(&dir.join("r/seed-1/results.json"))];
    let summary = read(&dir.join("r/summary.json"));
    assert_eq!(summary["seeds"], serde_json::json!([0, 1]));
    assert_eq!((summary["episodes"].as_u64(), summary["selection_episodes"].as_u64()), (Some(2), Some(12)));
    assert_eq!(summary["extra_validation_episodes"], 6);
    let rows = summary["models"].as_array().unwrap();
    assert_eq!(rows.len(), 26);
    for (i, m) in rows.iter().enumerate() {
        let trs: Vec<f64> = seeds.iter().map(|s| s["models"][i]["tr"].as_f64().unwrap()).collect();
        assert_eq!(m["name"], seeds[0]["models"][i]["name"]);
        assert!((m["tr"]["mean"].as_f64().unwrap() - (trs[0] + trs[1]) / 2.0).abs() < 1e-9, "{m}");
        let successes: u64 =
            seeds.iter().map(|s| s["models"][i]["outcomes"]["success"].as_u64().unwrap()).sum();
        assert_eq!(m["tr_pooled"]["successes"], successes);
        assert_eq!(m["tr_pooled"]["episodes"], 4);
        // The generated maps' names give their tiers.
        let extra = &m["extra_validation"];
        assert_eq!(extra["tiers"]["hard"]["tr_pooled"]["episodes"], 4, "{extra}");
        assert!(m["tiers"].as_object().unwrap().is_empty(), "a.map and b.map name no tier");
    }
    for s in &seeds {
        let sel = &s["selected"];
        let best_sel = s["models"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["selection_tr"].as_f64().unwrap())
            .fold(f64::MIN, f64::max);
        assert_eq!(sel["selection_tr"].as_f64().unwrap(), best_sel, "{sel}");
        let best_val = s["models"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["tr"].as_f64().unwrap())
            .fold(f64::MIN, f64::max);
        assert_eq!(s["best_optimistic"]["tr"].as_f64().unwrap(), best_val);
        assert!(s["best_optimistic"]["rule"].as_str().unwrap().contains("optimistic"));
    }
    assert_eq!(summary["selected"]["per_seed"].as_array().unwrap().len(), 2);
    // The sensor-only baselines beside the models, on every set; the same in every seed.
    let names: Vec<&str> =
        seeds[0]["baselines"].as_array().unwrap().iter().map(|b| b["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["bug2", "replan"]);
    assert!(untimed(&seeds[0]["baselines"]) == untimed(&seeds[1]["baselines"]), "no seed in a baseline");
    assert_eq!(summary["baselines"][1]["extra_validation"]["tr_pooled"]["episodes"], 12);
    let csv = std::fs::read_to_string(dir.join("r/summary.csv")).unwrap();
    assert!(csv.starts_with("model,kind,members,set,tier,seeds,tr_mean,tr_sd,tr_ci95_low"));
    assert!(csv.lines().any(|l| l.starts_with("RF,base,rf,extra_validation,easy,2,")), "{csv}");
    let t2 = std::fs::read_to_string(dir.join("r/table2.csv")).unwrap();
    assert!(t2.lines().nth(1).unwrap().contains(" ± "), "{t2}");
    let md = std::fs::read_to_string(dir.join("r/results.md")).unwrap();
    assert!(md.contains("`lfdnav reproduce --seeds 2 --out r") && md.contains("## Table 3"), "{md}");

    // Seed 1 alone is seed 1 of the two-seed run.
    let mut args = vec!["reproduce", "--seed", "1", "--out", "one"];
    args.extend(FAST);
    let o = run(dir, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(models(&read(&dir.join("one/results.json"))) == models(&seeds[1]), "seed 1 alone differs");

    for (bad, needle) in [("0", "between 1 and"), ("3..1", "between 1 and"), ("x", "a count N")] {
        let o = run(dir, &["reproduce", "--seeds", bad, "--maps", "maps", "--quiet"]);
        assert!(!o.status.success() && stderr(&o).contains(needle), "{bad}: {}", stderr(&o));
    }
}
