//! SIGINT and SIGTERM: the command removes every temporary file and staging folder it has open
//! (the registry of [`lfdnav::core::io::atomic`]), says so in one line on stderr and exits with
//! 130 (SIGINT) or 143 (SIGTERM), the shell's 128 + signal number. Nothing half-written stays,
//! and the previous output is untouched: the renames that replace it wait for the registry's
//! lock, which the cleanup keeps until the exit. The Python wheel installs no handler (SIGINT
//! stays Python's). Elsewhere than on Unix no handler is installed.

use std::path::PathBuf;

/// The line printed on stderr after a signal (`removed` are the paths the cleanup removed).
fn report(signal: &str, removed: &[PathBuf]) -> String {
    let what = if removed.is_empty() {
        "no temporary file to remove".to_string()
    } else {
        let list: Vec<String> = removed.iter().map(|p| p.display().to_string()).collect();
        format!(
            "removed {} temporary {}: {}",
            list.len(),
            if list.len() == 1 { "entry" } else { "entries" },
            list.join(", ")
        )
    };
    format!("lfdnav: interrupted by {signal}; {what}")
}

/// Starts the thread that waits for SIGINT and SIGTERM.
#[cfg(unix)]
pub fn install() -> anyhow::Result<()> {
    use anyhow::Context;
    use signal_hook::consts::{SIGINT, SIGTERM};
    use std::io::Write;
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])
        .context("cannot install the SIGINT/SIGTERM handler")?;
    std::thread::Builder::new()
        .name("lfdnav-signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                let removed = lfdnav::core::io::atomic::remove_registered(true);
                let name = if signal == SIGINT { "SIGINT" } else { "SIGTERM" };
                // A closed stderr loses the line, never the cleanup or the exit code.
                let _ = writeln!(std::io::stderr(), "{}", report(name, &removed));
                std::process::exit(128 + signal);
            }
        })
        .context("cannot start the signal thread")?;
    Ok(())
}

/// No handler outside Unix: the default action ends the process.
#[cfg(not(unix))]
pub fn install() -> anyhow::Result<()> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_says_what_was_removed() {
        assert_eq!(report("SIGINT", &[]), "lfdnav: interrupted by SIGINT; no temporary file to remove");
        let one = report("SIGTERM", &[PathBuf::from("out/.m.json.lfdnav-tmp-7")]);
        assert_eq!(
            one,
            "lfdnav: interrupted by SIGTERM; removed 1 temporary entry: out/.m.json.lfdnav-tmp-7"
        );
        assert!(report("SIGINT", &[PathBuf::from("a"), PathBuf::from("b")])
            .ends_with("2 temporary entries: a, b"));
    }
}
