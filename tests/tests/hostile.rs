//! End-to-end hostile input against the real binary: outputs that would destroy an input are
//! refused before any work, and the input is left byte for byte as it was.

use std::path::Path;

use lfdnav_tests::{run, stderr, write_set};

/// Runs `args` in `dir`, asserts it fails naming `needle`, and that `kept` is unchanged.
fn refused(dir: &Path, args: &[&str], needle: &str, kept: &str) {
    let before = std::fs::read(dir.join(kept)).unwrap();
    let o = run(dir, args);
    assert!(!o.status.success(), "{args:?} should fail");
    assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    assert_eq!(std::fs::read(dir.join(kept)).unwrap(), before, "{args:?} changed {kept}");
}

#[test]
fn an_out_that_is_an_input_is_refused_and_the_input_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_set(&dir.join("maps"), "map,sx,sy,gx,gy,heading\na.map,1,1,14,14,\nb.map,1,1,14,14,\n");
    let o = run(dir, &["demos", "--maps", "maps", "--out", "d.csv", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(
        dir,
        &[
            "train",
            "--data",
            "d.csv",
            "--model",
            "rf",
            "--set",
            "n_estimators=2",
            "--out",
            "m.json",
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::create_dir(dir.join("sub")).unwrap();
    let same = "same file as the input";
    refused(dir, &["train", "--data", "d.csv", "--model", "rf", "--out", "d.csv", "--quiet"], same, "d.csv");
    refused(
        dir,
        &["train", "--data", "d.csv", "--model", "rf", "--out", "sub/../d.csv", "--quiet"],
        same,
        "d.csv",
    );
    refused(dir, &["predict", "--model", "m.json", "--data", "d.csv", "--out", "m.json"], same, "m.json");
    refused(dir, &["predict", "--model", "m.json", "--data", "d.csv", "--out", "./d.csv"], same, "d.csv");
    refused(
        dir,
        &["demos", "--maps", "maps", "--out", "maps/routes.csv", "--quiet"],
        same,
        "maps/routes.csv",
    );
    refused(dir, &["maps", "show", "maps/a.map", "--out", "maps/a.map"], same, "maps/a.map");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(dir.join("d.csv"), dir.join("link.csv")).unwrap();
        refused(
            dir,
            &["train", "--data", "d.csv", "--model", "rf", "--out", "link.csv", "--quiet"],
            same,
            "d.csv",
        );
    }
    // An output of the wrong kind fails at once, before the work.
    refused(
        dir,
        &["train", "--data", "d.csv", "--model", "rf", "--out", "sub", "--quiet"],
        "is a folder",
        "d.csv",
    );
    refused(
        dir,
        &["train", "--data", "d.csv", "--model", "rf", "--out", "d.csv/m.json", "--quiet"],
        "is a file, not a folder",
        "d.csv",
    );
    refused(dir, &["reproduce", "--maps", "maps", "--out", "m.json", "--quiet"], "is a file", "m.json");
    // A folder replaced whole by the run: one made by hand is refused before the work.
    std::fs::write(dir.join("sub/notes.txt"), "by hand").unwrap();
    refused(
        dir,
        &["reproduce", "--maps", "maps", "--out", "sub", "--quiet"],
        "lfdnav did not write it",
        "sub/notes.txt",
    );
    assert_eq!(std::fs::read_dir(dir.join("sub")).unwrap().count(), 1, "nothing written into sub/");
    refused(dir, &["dagger", "--maps", "maps", "--out", "m.json", "--quiet"], "is a file", "m.json");

    // Counts and flags validated where they enter, before any work.
    for (args, needle) in [
        (&["--threads", "100000", "maps", "show", "maps/a.map"][..], "give 1 to 1024"),
        (
            &[
                "train",
                "--data",
                "d.csv",
                "--model",
                "rf",
                "--set",
                "rf.n_estimators=4000000000",
                "--out",
                "x.json",
            ],
            "n_estimators",
        ),
        (&["dagger", "--maps", "maps", "--rollout-sigma", "nan", "--quiet"], "--rollout-sigma"),
        (&["dagger", "--maps", "maps", "--rollout-sigma=-0.5", "--quiet"], "--rollout-sigma"),
        (&["dagger", "--maps", "maps", "--rollout-slip", "inf", "--quiet"], "--rollout-slip"),
        (
            &["dagger", "--maps", "maps", "--iterations", "1000000000", "--quiet"],
            "--iterations 1000000000 is too many",
        ),
        (&["dagger", "--maps", "maps", "--fresh-maps", "1000000000000", "--quiet"], "--fresh-maps"),
        (
            &["reproduce", "--maps", "maps", "--validation-maps", "1000000000000", "--quiet"],
            "--validation-maps",
        ),
        (&["reproduce", "--maps", "maps", "--dagger-rounds", "100000", "--quiet"], "--dagger-rounds"),
        (&["reproduce", "--maps", "maps", "--dagger-models", "xgb,mlp", "--quiet"], "--dagger-models `mlp`"),
        (&["reproduce", "--maps", "maps", "--dagger-models", "vote,vote", "--quiet"], "names `vote` twice"),
        (&["reproduce", "--maps", "maps", "--dagger-models", "", "--quiet"], "--dagger-models is empty"),
        (&["demos", "--maps", "maps", "--restarts", "1000000000", "--out", "r.csv"], "--restarts"),
        (&["unseen", "--maps-per-family", "1000000000", "--quiet"], "--maps-per-family"),
        (&["robustness", "--repeats", "1000000000000", "--quiet"], "--repeats"),
    ] {
        let o = run(dir, args);
        assert!(!o.status.success() && stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
    assert!(!dir.join("x.json").exists());
    // A size from a file's header is checked before anything is allocated.
    std::fs::write(dir.join("huge.map"), "type octile\nheight 1000000000\nwidth 1000000000\nmap\n").unwrap();
    let o = run(dir, &["maps", "show", "huge.map", "--out", "huge.png"]);
    assert!(
        !o.status.success() && stderr(&o).contains("huge.map:4: a 1000000000x1000000000 map is too large"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("huge.png").exists());
    // A scenario must be for the map it is run on, its queries inside it.
    let data = lfdnav_tests::workspace_root().join("crates/lfdnav-core/tests/data/movingai");
    let scen = std::fs::read_to_string(data.join("arena.map.scen")).unwrap();
    let other: String =
        scen.lines().take(2).map(|l| l.replacen("arena.map", "lak303d.map", 1) + "\n").collect();
    std::fs::write(dir.join("other.scen"), other).unwrap();
    let arena = data.join("arena.map");
    let o = run(dir, &["expert", "--map", arena.to_str().unwrap(), "--scen", "other.scen"]);
    assert!(
        !o.status.success() && stderr(&o).contains("other.scen:2: query is for map lak303d.map"),
        "{}",
        stderr(&o)
    );
    let mut fields: Vec<String> = scen.lines().nth(1).unwrap().split('\t').map(String::from).collect();
    fields[4] = "4000".into();
    std::fs::write(dir.join("outside.scen"), format!("version 1\n{}\n", fields.join("\t"))).unwrap();
    let o = run(dir, &["expert", "--map", arena.to_str().unwrap(), "--scen", "outside.scen"]);
    assert!(!o.status.success() && stderr(&o).contains("outside.scen:2: start (4000,"), "{}", stderr(&o));
    // Inputs must be regular files: a device or a FIFO is refused before any read (no hang, no
    // unbounded memory).
    #[cfg(unix)]
    {
        assert!(std::process::Command::new("mkfifo").arg(dir.join("fifo.map")).status().unwrap().success());
        let fifo = dir.join("fifo.map");
        std::os::unix::fs::symlink("/dev/zero", dir.join("zero.png")).unwrap();
        for args in [
            vec!["train", "--data", "/dev/zero", "--model", "rf", "--out", "z.json"],
            vec!["maps", "show", "zero.png", "--out", "z.png"],
            vec!["maps", "show", fifo.to_str().unwrap(), "--out", "z.png"],
            vec!["predict", "--model", "/dev/zero", "--data", "d.csv"],
            vec!["eval", "--model", "/dev/zero"],
            vec!["demos", "--maps", "maps", "--routes", fifo.to_str().unwrap(), "--out", "z.csv"],
        ] {
            let o = run(dir, &args);
            assert!(
                !o.status.success() && stderr(&o).contains("not a regular file"),
                "{args:?}: {}",
                stderr(&o)
            );
        }
    }
}
