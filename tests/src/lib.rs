//! Helpers shared by the end-to-end tests in `tests/tests/`: locate (building if needed) the real
//! `lfdnav` binary, and run it in a temporary folder.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The workspace root (the folder holding `maps/`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ sits in the workspace").to_path_buf()
}

/// The path of the `lfdnav` binary: `$LFDNAV_BIN` when set (`scripts/test.sh` sets it to the
/// binary its test build made, so no test waits on a nested build), else built once per test
/// process with the same profile as the tests.
pub fn lfdnav_path() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        if let Some(bin) = std::env::var_os("LFDNAV_BIN") {
            let bin = PathBuf::from(bin);
            assert!(bin.is_file(), "LFDNAV_BIN={} is not a file", bin.display());
            return bin;
        }
        // The test executable lives in target/<profile>/deps/.
        let exe = std::env::current_exe().expect("current exe");
        let profile_dir = exe.parent().and_then(Path::parent).expect("target/<profile>");
        let mut args = vec!["build", "--quiet", "-p", "lfdnav-cli", "--bin", "lfdnav"];
        if profile_dir.file_name().is_some_and(|n| n == "release") {
            args.push("--release");
        }
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status =
            Command::new(cargo).args(&args).current_dir(workspace_root()).status().expect("cargo runs");
        assert!(status.success(), "building lfdnav failed");
        let bin = profile_dir.join(format!("lfdnav{}", std::env::consts::EXE_SUFFIX));
        assert!(bin.exists(), "{} not found", bin.display());
        bin
    })
}

/// A command running the real binary in `dir`.
pub fn lfdnav(dir: &Path) -> Command {
    let mut c = Command::new(lfdnav_path());
    c.current_dir(dir).env("NO_COLOR", "1");
    c
}

/// Runs `lfdnav args...` in `dir` and returns its output.
pub fn run(dir: &Path, args: &[&str]) -> Output {
    lfdnav(dir).args(args).output().expect("lfdnav runs")
}

/// Stdout as UTF-8.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Stderr as UTF-8.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Stdout of a command that must succeed (panics with its output otherwise).
pub fn ok(o: &Output) -> String {
    assert!(o.status.success(), "exit {:?}\nstdout:\n{}\nstderr:\n{}", o.status, stdout(o), stderr(o));
    stdout(o)
}

/// Stdout of a command that must succeed, parsed as JSON.
pub fn json(o: &Output) -> serde_json::Value {
    serde_json::from_str(&ok(o)).unwrap_or_else(|e| panic!("not JSON ({e}):\n{}", stdout(o)))
}

/// Asserts that a command failed with `needle` in its stderr and without a panic.
pub fn fails_cleanly(o: &Output, needle: &str) {
    assert!(!o.status.success(), "should fail:\n{}", stdout(o));
    let err = stderr(o);
    assert!(err.contains(needle), "stderr lacks `{needle}`:\n{err}");
    assert!(!err.contains("panicked"), "panic:\n{err}");
}

/// A MovingAI map text: `rows` of `.` (free) and `@` (blocked).
fn map_text(rows: &[&str]) -> String {
    format!("type octile\nheight {}\nwidth {}\nmap\n{}\n", rows.len(), rows[0].len(), rows.join("\n"))
}

/// Writes two 16×16 MovingAI maps, `a.map` and `b.map`, and `routes` as `routes.csv` into `dir`:
/// a tiny map set for end-to-end runs.
pub fn write_set(dir: &Path, routes: &str) {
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

/// `v` without its timings (`te_s`, `fit_s`: wall times differ run to run), at any depth.
pub fn untimed(v: &serde_json::Value) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| !matches!(k.as_str(), "te_s" | "fit_s" | "us_per_step" | "time_s"));
                m.values_mut().for_each(strip);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut m = v.clone();
    strip(&mut m);
    m
}

/// `maps/train` ([`TINY_TRAIN_ROUTES`]) and `maps/validation` (two routes) under `dir`: the
/// smallest map folder `reproduce --maps maps` runs on.
pub fn write_tiny_sets(dir: &Path) {
    let maps = dir.join("maps");
    write_set(&maps.join("train"), TINY_TRAIN_ROUTES);
    write_set(&maps.join("validation"), "map,sx,sy,gx,gy,heading\na.map,1,14,14,1,\nb.map,14,1,1,14,\n");
}

/// Six training routes on [`write_set`]'s two maps, the tiny training set of the end-to-end runs.
pub const TINY_TRAIN_ROUTES: &str = "map,sx,sy,gx,gy,heading\na.map,1,1,14,14,\na.map,14,1,1,14,\n\
     a.map,1,12,13,2,\nb.map,1,1,14,14,\nb.map,14,14,1,1,\nb.map,2,8,14,6,\n";
