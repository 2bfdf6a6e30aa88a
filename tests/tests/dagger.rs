//! End-to-end test of `lfdnav dagger` on a tiny map set: rounds.csv grows round by round, and the
//! model it writes drives `lfdnav eval`.

use std::path::Path;

use lfdnav_tests::{run, stderr, stdout};

/// A MovingAI map text: `rows` of `.` (free) and `@` (blocked).
fn map_text(rows: &[&str]) -> String {
    format!("type octile\nheight {}\nwidth {}\nmap\n{}\n", rows.len(), rows[0].len(), rows.join("\n"))
}

fn write_set(dir: &Path, routes: &str) {
    std::fs::create_dir_all(dir).unwrap();
    let a = [
        "................",
        "................",
        "......@@........",
        "......@@........",
        "......@@...@@@..",
        "......@@........",
        "......@@........",
        "................",
        "..@@@@..........",
        "................",
        "..........@@....",
        "..........@@....",
        "..........@@....",
        "................",
        "................",
        "................",
    ];
    let b = [
        "................",
        "................",
        "................",
        "...@@@@@@@@.....",
        "................",
        "................",
        "........@.......",
        "........@.......",
        "........@.......",
        "........@.......",
        "................",
        "................",
        "....@@@@@@@@@...",
        "................",
        "................",
        "................",
    ];
    std::fs::write(dir.join("a.map"), map_text(&a)).unwrap();
    std::fs::write(dir.join("b.map"), map_text(&b)).unwrap();
    std::fs::write(dir.join("routes.csv"), routes).unwrap();
}

#[test]
fn dagger_writes_growing_rounds_and_a_usable_model() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    write_set(
        &maps.join("train"),
        "map,sx,sy,gx,gy,heading\na.map,1,1,14,14,\na.map,14,1,1,14,\na.map,1,12,13,2,\n\
         b.map,1,1,14,14,\nb.map,14,14,1,1,\nb.map,2,8,14,6,\n",
    );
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
