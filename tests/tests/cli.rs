//! End-to-end tests of the `lfdnav` binary.

use lfdnav_tests::{run, stderr, stdout};

#[test]
fn help_lists_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(dir.path(), &["--help"]);
    assert!(o.status.success());
    let s = stdout(&o);
    for cmd in ["maps", "expert", "demos", "train", "predict", "eval", "reproduce", "completions"] {
        assert!(s.contains(cmd), "--help lacks {cmd}:\n{s}");
    }
}

#[test]
fn completions_for_bash() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(dir.path(), &["completions", "bash"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("_lfdnav"));
}

#[test]
fn unknown_flag_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(dir.path(), &["train", "--no-such-flag"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--no-such-flag"));
}

#[test]
fn a_closed_stdout_is_not_a_panic() {
    // `lfdnav ... | head -0`: the reader goes away before anything is printed; a table printed
    // through `outln!` and a completion script must both end quietly with success.
    let dir = tempfile::tempdir().unwrap();
    let map = lfdnav_tests::workspace_root().join("maps/validation/empty.png");
    let map = map.to_str().unwrap();
    for args in [&["expert", "--map", map, "--from", "2,2", "--to", "48,48"][..], &["completions", "bash"]] {
        let mut child = lfdnav_tests::lfdnav(dir.path())
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = stderr(&o);
        assert!(o.status.success(), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_bad_dagger_schedule_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(dir.path(), &["reproduce", "--dagger-beta", "bogus", "--out", "res"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--dagger-beta"), "{}", stderr(&o));
    assert!(!dir.path().join("res").exists());
}
