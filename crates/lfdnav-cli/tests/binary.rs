//! The built `lfdnav` binary answers as a command does: its version, and a clear refusal of a
//! subcommand it does not have. (Also what makes `cargo test` build the binary, which the
//! end-to-end tests in `tests/` run through `LFDNAV_BIN`.)

use std::process::Command;

fn lfdnav(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lfdnav")).args(args).env("NO_COLOR", "1").output().expect("runs")
}

#[test]
fn the_binary_prints_its_version() {
    let o = lfdnav(&["--version"]);
    assert!(o.status.success(), "{o:?}");
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), format!("lfdnav {}", env!("CARGO_PKG_VERSION")));
}

#[test]
fn an_unknown_subcommand_is_refused_with_usage() {
    let o = lfdnav(&["reproduse"]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unrecognized subcommand 'reproduse'") && err.contains("Usage: lfdnav"), "{err}");
}
