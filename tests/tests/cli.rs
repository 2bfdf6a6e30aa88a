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
