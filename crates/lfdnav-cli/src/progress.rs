//! Progress on stderr: bars shown only when stderr is a terminal and `--quiet` is off, and the
//! library's notes (a DAgger round's TR) as lines unless quiet.

use std::io::{IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressStyle};

/// `--quiet`: no bars at all.
static QUIET: AtomicBool = AtomicBool::new(false);

/// Hides every progress bar from now on (`--quiet`).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// A progress bar for `len` steps labelled `what`; hidden when not on a terminal, with
/// `--quiet`, or when `quiet`.
pub fn bar(len: u64, what: &str, quiet: bool) -> ProgressBar {
    if quiet || QUIET.load(Ordering::Relaxed) || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = if len == 0 { ProgressBar::new_spinner() } else { ProgressBar::new(len) };
    let template = if len == 0 {
        "{msg:>14} {spinner} {elapsed_precise}"
    } else {
        "{msg:>14} [{bar:30}] {pos}/{len} {elapsed_precise} eta {eta}"
    };
    pb.set_style(ProgressStyle::with_template(template).expect("static template").progress_chars("=> "));
    pb.set_message(what.to_string());
    if len == 0 {
        pb.enable_steady_tick(std::time::Duration::from_millis(200));
    }
    pb
}

/// The library's [`lfdnav::experiments::Progress`] on stderr: one bar per stage, notes as lines.
pub struct Bars {
    /// No notes (`--json` runs keep stderr for errors).
    quiet_notes: bool,
    current: Mutex<Option<ProgressBar>>,
}

impl Bars {
    /// Bars (see [`bar`]) and, unless `quiet_notes`, notes.
    pub fn new(quiet_notes: bool) -> Self {
        Bars { quiet_notes, current: Mutex::new(None) }
    }

    fn with_bar(&self, f: impl FnOnce(&mut Option<ProgressBar>)) {
        if let Ok(mut b) = self.current.lock() {
            f(&mut b);
        }
    }
}

impl lfdnav::experiments::Progress for Bars {
    fn stage(&self, name: &str, len: u64) {
        self.with_bar(|b| {
            if let Some(old) = b.take() {
                old.finish_and_clear();
            }
            *b = Some(bar(len, name, false));
        });
    }

    fn advance(&self) {
        self.with_bar(|b| {
            if let Some(b) = b {
                b.inc(1);
            }
        });
    }

    fn note(&self, line: &str) {
        if self.quiet_notes {
            return;
        }
        let shown = self.current.lock().ok().and_then(|b| b.clone());
        match shown {
            Some(b) if !b.is_hidden() => b.println(line),
            _ => {
                let _ = writeln!(std::io::stderr().lock(), "{line}");
            }
        }
    }

    fn finish(&self) {
        self.with_bar(|b| {
            if let Some(old) = b.take() {
                old.finish_and_clear();
            }
        });
    }
}
