//! End-to-end: a run killed with SIGINT or SIGTERM removes its temporary files and staging
//! folder, says so on stderr, exits 130 / 143 and leaves the previous output as it was; what a
//! SIGKILL left (a name with a dead pid) is removed by the next run, and a name with a live pid
//! is not.
#![cfg(target_os = "linux")]

use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use lfdnav_tests::{lfdnav, ok, run, stderr, write_tiny_sets};

/// A pid above Linux's largest `pid_max` (2^22): never a live process.
const DEAD_PID: u32 = 4_999_999;

/// The smallest reproduce run (the tiny map sets, three trees, no DAgger, no selection maps).
const FAST: [&str; 8] =
    ["--maps", "maps", "--dagger-rounds", "0", "--set", "n_estimators=3", "--selection-maps", "0"];

/// Every path under `dir` (recursively), with its bytes for files.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Option<Vec<u8>>)> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p.clone());
                out.push((p, None));
            } else {
                let bytes = std::fs::read(&p).unwrap();
                out.push((p, Some(bytes)));
            }
        }
    }
    out.sort();
    out
}

/// The entries under `dir` whose names carry a marker of the atomic writer.
fn debris(dir: &Path) -> Vec<PathBuf> {
    snapshot(dir)
        .into_iter()
        .map(|(p, _)| p)
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.contains("lfdnav-tmp") || n.contains("lfdnav-staging") || n.contains("lfdnav-old")
        })
        .collect()
}

/// Waits (at most 60 s) until an entry named with `marker` appears directly in `dir`.
fn wait_for(child: &mut Child, dir: &Path, marker: &str) {
    let t = Instant::now();
    loop {
        let seen = std::fs::read_dir(dir)
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().contains(marker));
        if seen {
            return;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before a {marker} entry appeared");
        }
        assert!(t.elapsed() < Duration::from_secs(60), "no {marker} entry after 60 s");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Sends `signal` (`INT`, `TERM`) to `child` with kill(1), and returns its exit code and stderr.
fn interrupt(child: Child, signal: &str) -> (Option<i32>, String) {
    let sent =
        std::process::Command::new("kill").arg(format!("-{signal}")).arg(child.id().to_string()).status();
    assert!(sent.unwrap().success(), "kill -{signal} failed");
    let o = child.wait_with_output().unwrap();
    (o.status.code(), stderr(&o))
}

#[test]
fn a_reproduce_interrupted_mid_run_leaves_the_last_folder_whole() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        write_tiny_sets(dir);
        let mut args = vec!["reproduce", "--out", "res", "--quiet"];
        args.extend(FAST);
        ok(&run(dir, &args));
        let before = snapshot(&dir.join("res"));
        assert!(before.iter().any(|(p, _)| p.ends_with("results.json")));

        // The same run with another seed and a forest so big that the signal lands while it fits
        // (with 3 trees a fast machine can finish between the staging folder and the signal).
        let mut again: Vec<&str> =
            args.iter().map(|a| if *a == "n_estimators=3" { "n_estimators=100000" } else { a }).collect();
        again.extend(["--seed", "7"]);
        let mut child =
            lfdnav(dir).args(&again).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
        wait_for(&mut child, dir, "lfdnav-staging");
        let (got, err) = interrupt(child, signal);
        assert_eq!(got, Some(code), "SIG{signal}: stderr:\n{err}");
        assert!(err.contains(&format!("interrupted by SIG{signal}")), "{err}");
        assert!(err.contains("lfdnav-staging"), "the line names what it removed: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(debris(dir), Vec::<PathBuf>::new(), "SIG{signal}");
        assert!(snapshot(&dir.join("res")) == before, "SIG{signal}: the previous folder changed");
    }
}

#[test]
fn a_train_interrupted_while_it_writes_leaves_the_last_model() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_tiny_sets(dir);
    ok(&run(dir, &["demos", "--maps", "maps/train", "--out", "d.csv", "--quiet"]));
    let train = ["train", "--data", "d.csv", "--model", "rf", "--set", "n_estimators=2", "--out", "m.json"];
    ok(&run(dir, &[&train[..], &["--quiet"]].concat()));
    let before = std::fs::read(dir.join("m.json")).unwrap();
    // Many trees: the run is still fitting when the signal arrives.
    let big =
        ["train", "--data", "d.csv", "--model", "rf", "--set", "n_estimators=100000", "--out", "m.json"];
    let child =
        lfdnav(dir).args(big).arg("--quiet").stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let (got, err) = interrupt(child, "TERM");
    assert_eq!(got, Some(143), "{err}");
    assert!(err.contains("interrupted by SIGTERM"), "{err}");
    assert_eq!(std::fs::read(dir.join("m.json")).unwrap(), before);
    assert_eq!(debris(dir), Vec::<PathBuf>::new());
}

#[test]
fn leftovers_of_dead_processes_are_removed_and_live_ones_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_tiny_sets(dir);
    let out = dir.join("out");
    std::fs::create_dir(&out).unwrap();
    let me = std::process::id();
    let dead_tmp = out.join(format!(".d.csv.lfdnav-tmp-{DEAD_PID}"));
    let dead_stage = out.join(format!(".res.lfdnav-staging-{DEAD_PID}"));
    let live_tmp = out.join(format!(".d.csv.lfdnav-tmp-{me}"));
    std::fs::write(&dead_tmp, vec![0u8; 4096]).unwrap();
    std::fs::create_dir(&dead_stage).unwrap();
    std::fs::write(dead_stage.join("table2.csv"), "half").unwrap();
    std::fs::write(&live_tmp, "someone is writing this").unwrap();
    ok(&run(dir, &["demos", "--maps", "maps/train", "--out", "out/d.csv", "--quiet"]));
    assert!(out.join("d.csv").is_file());
    assert!(!dead_tmp.exists(), "a dead pid's temporary file stays");
    assert!(!dead_stage.exists(), "a dead pid's staging folder stays");
    assert_eq!(std::fs::read(&live_tmp).unwrap(), b"someone is writing this");
}
