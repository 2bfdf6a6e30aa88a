//! End-to-end: a multi-seed `lfdnav reproduce` keeps each finished seed in a journal beside
//! `--out`; killed (SIGKILL or SIGTERM) after its first seed, `--resume` reuses that seed (its
//! folder byte for byte, the log says so) and ends with the summary an uninterrupted run writes;
//! a torn last line is run again; a journal of other settings is refused.

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use lfdnav_tests::{lfdnav, run, stderr, untimed, write_tiny_sets};
use serde_json::Value;

const FAST: [&str; 9] =
    ["--maps", "maps", "--dagger-rounds", "0", "--set", "n_estimators=3", "--selection-maps", "0", "--quiet"];

fn args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["reproduce", "--seeds", "3", "--out", out];
    v.extend(FAST);
    v.extend_from_slice(extra);
    v
}

fn summary(dir: &Path, out: &str) -> Value {
    let text = std::fs::read_to_string(dir.join(out).join("summary.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v.as_object_mut().unwrap().remove("total_s");
    untimed(&v)
}

/// Starts the run, waits until the journal holds its first seed's line, then sends `signal`.
fn kill_after_first_seed(dir: &Path, out: &str, signal: &str) {
    let mut child =
        lfdnav(dir).args(args(out, &[])).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let journal = dir.join(format!(".{out}.lfdnav-journal/journal.jsonl"));
    let t = Instant::now();
    loop {
        let lines = std::fs::read_to_string(&journal).map(|t| t.lines().count()).unwrap_or(0);
        if lines >= 2 {
            break;
        }
        assert!(t.elapsed() < Duration::from_secs(600), "no seed finished");
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it was killed");
        std::thread::sleep(Duration::from_millis(20));
    }
    let sent =
        std::process::Command::new("kill").arg(format!("-{signal}")).arg(child.id().to_string()).status();
    assert!(sent.unwrap().success());
    let _ = child.wait();
}

#[test]
fn a_killed_multi_seed_run_resumes_from_its_journal() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write_tiny_sets(dir);
    // The uninterrupted run, for comparison.
    let o = run(dir, &args("whole", &[]));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!dir.join(".whole.lfdnav-journal").exists(), "the journal goes once the outputs are in place");
    let whole = summary(dir, "whole");

    for signal in ["KILL", "TERM"] {
        let out = format!("r{signal}");
        kill_after_first_seed(dir, &out, signal);
        let journal = dir.join(format!(".{out}.lfdnav-journal"));
        assert!(!dir.join(&out).exists(), "{signal}: the staged outputs were not swapped in");
        let kept = std::fs::read(journal.join("seed-0/results.json")).unwrap();
        // Without --resume the run says a journal exists and how to continue it.
        let o = run(dir, &args(&out, &[]));
        assert!(!o.status.success());
        assert!(
            stderr(&o).contains("--resume not given") && stderr(&o).contains("continue it with `--resume`"),
            "{}",
            stderr(&o)
        );
        let o = run(dir, &args(&out, &["--resume"]));
        assert!(o.status.success(), "{signal}: {}", stderr(&o));
        assert!(stderr(&o).contains("seed 0: reused from the journal"), "{}", stderr(&o));
        assert_eq!(
            std::fs::read(dir.join(&out).join("seed-0/results.json")).unwrap(),
            kept,
            "seed 0 was not rerun"
        );
        assert_eq!(summary(dir, &out), whole, "{signal}: the summary is the uninterrupted run's");
        assert!(!journal.exists());
    }

    // A torn last line (a kill mid-write): dropped, and its seed runs again.
    kill_after_first_seed(dir, "torn", "KILL");
    let file = dir.join(".torn.lfdnav-journal/journal.jsonl");
    let mut text = std::fs::read_to_string(&file).unwrap();
    text.push_str("{\"seed\":1,\"key\":\"00");
    std::fs::write(&file, text).unwrap();
    let o = run(dir, &args("torn", &["--resume"]));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("last line was cut"), "{}", stderr(&o));
    assert_eq!(summary(dir, "torn"), whole);

    // A journal of other settings is refused, naming the setting; one that is not a journal too.
    kill_after_first_seed(dir, "other", "KILL");
    let mut other = args("other", &["--resume"]);
    let rounds = other.iter().position(|a| *a == "--set").unwrap();
    other[rounds + 1] = "n_estimators=4";
    let o = run(dir, &other);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--set [\"n_estimators=4\"]: the journal"), "{}", stderr(&o));
    std::fs::write(dir.join(".other.lfdnav-journal/journal.jsonl"), "garbage\n").unwrap();
    let o = run(dir, &args("other", &["--resume"]));
    assert!(
        !o.status.success() && stderr(&o).contains("journal.jsonl:1: not an lfdnav journal"),
        "{}",
        stderr(&o)
    );
    // --resume without a journal.
    let o = run(dir, &args("nothing", &["--resume"]));
    assert!(!o.status.success() && stderr(&o).contains("--resume: no journal"), "{}", stderr(&o));
}
