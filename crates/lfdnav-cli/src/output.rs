//! Output helpers: plain-text tables, atomic file writes, JSON printing, and [`out!`] /
//! [`outln!`], which print to stdout and return a closed stdout (`lfdnav ... | head`) as an
//! error where `print!` would panic; `main` treats that error as a quiet exit.

use std::io::Write;
use std::path::Path;

use anyhow::Result;

/// A plain-text table with a header row; columns are padded to their widest cell, numbers
/// right-aligned.
#[derive(Debug, Default)]
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column titles.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        Table { header: header.into_iter().map(Into::into).collect(), rows: Vec::new() }
    }

    /// Appends a row (missing cells are blank).
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) {
        self.rows.push(cells.into_iter().map(Into::into).collect());
    }

    /// Renders the table.
    pub fn render(&self) -> String {
        let n = self.header.len().max(self.rows.iter().map(Vec::len).max().unwrap_or(0));
        let cell = |r: &Vec<String>, i: usize| r.get(i).cloned().unwrap_or_default();
        let widths: Vec<usize> = (0..n)
            .map(|i| {
                std::iter::once(&self.header)
                    .chain(&self.rows)
                    .map(|r| cell(r, i).chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let numeric = |s: &str| s == "-" || s.trim_end_matches('%').parse::<f64>().is_ok();
        // A column is right-aligned (header included) when every body cell is a number.
        let right: Vec<bool> =
            (0..n).map(|i| !self.rows.is_empty() && self.rows.iter().all(|r| numeric(&cell(r, i)))).collect();
        let line = |r: &Vec<String>| {
            let mut out = String::new();
            for (i, w) in widths.iter().enumerate() {
                let c = cell(r, i);
                if i > 0 {
                    out.push_str("  ");
                }
                if right[i] {
                    out.push_str(&format!("{c:>w$}"));
                } else {
                    out.push_str(&format!("{c:<w$}"));
                }
            }
            out.trim_end().to_string()
        };
        let mut s = line(&self.header);
        s.push('\n');
        s.push_str(&widths.iter().map(|w| "-".repeat(*w)).collect::<Vec<_>>().join("  "));
        s.push('\n');
        for r in &self.rows {
            s.push_str(&line(r));
            s.push('\n');
        }
        s
    }
}

/// Writes a file atomically through the workspace's one writer
/// ([`lfdnav::core::io::atomic::write_atomically`]): the content goes to `.<name>.lfdnav-tmp-<pid>`
/// in the same folder, which is renamed over `path` only when `write` succeeded, and removed on
/// an error or a signal. No half-written output is ever left behind.
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    lfdnav::core::io::atomic::write_atomically(path, write)
}

/// Writes `value` as pretty JSON to `path`, atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    Ok(lfdnav::experiments::reproduce_files::write_pretty_json(path, value)?)
}

/// Writes formatted text to stdout (what [`out!`] and [`outln!`] call).
pub fn write_stdout(args: std::fmt::Arguments<'_>) -> std::io::Result<()> {
    std::io::stdout().lock().write_fmt(args)
}

/// `print!` that returns from the enclosing function (with `?`) on a write error.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format_args!($($arg)*))?
    };
}

/// `println!` that returns from the enclosing function (with `?`) on a write error.
macro_rules! outln {
    () => {
        $crate::output::write_stdout(format_args!("\n"))?
    };
    ($($arg:tt)*) => {
        $crate::output::write_stdout(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

pub(crate) use {out, outln};

/// The command as typed, the program by its name (`lfdnav regimes --seeds 5 ...`), an argument
/// with a space quoted: what a table's "Written by" line records.
pub fn command_line() -> String {
    let args: Vec<String> =
        std::env::args().skip(1).map(|s| if s.contains(' ') { format!("'{s}'") } else { s }).collect();
    format!("lfdnav {}", args.join(" "))
}

/// Writes a `--seeds` run into `dir`: each seed's outputs into `dir/seed-S/` (by `write_seed`),
/// then the summary: `summary.md` (`md`) and `summary.json`.
pub fn write_seeds_run<R, S: serde::Serialize>(
    dir: &Path,
    seeds: &[u64],
    run: &lfdnav::experiments::SeedsRun<R, S>,
    md: &str,
    mut write_seed: impl FnMut(&Path, &R) -> Result<()>,
) -> Result<()> {
    for (seed, report) in seeds.iter().zip(&run.runs) {
        let seed_dir = dir.join(format!("seed-{seed}"));
        std::fs::create_dir_all(&seed_dir)?;
        write_seed(&seed_dir, report)?;
    }
    write_atomic(&dir.join("summary.md"), |w| Ok(w.write_all(md.as_bytes())?))?;
    write_json(&dir.join("summary.json"), &run.summary)
}

/// Prints what a run wrote: `value` as JSON with `json`, else `text` and the files `written`
/// (a brace list) under `out`.
pub fn print_written(
    json: bool,
    value: &impl serde::Serialize,
    text: &str,
    out: &Path,
    written: &str,
) -> Result<()> {
    if json {
        return print_json(value);
    }
    outln!("{text}");
    outln!("wrote {}/{written}", out.display());
    Ok(())
}

/// Prints `value` as pretty JSON on stdout.
pub fn print_json(value: &impl serde::Serialize) -> Result<()> {
    let mut out = std::io::stdout().lock();
    serde_json::to_writer_pretty(&mut out, value)?;
    writeln!(out)?;
    Ok(())
}

/// Formats a float with `digits` decimals, or `-` for NaN (e.g. TE with no success).
pub fn fmt_f(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "-".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_aligns_columns() {
        let mut t = Table::new(["model", "TR"]);
        t.row(["RF", "87.50"]);
        t.row(["RF-XGB-ADA", "5.00"]);
        let s = t.render();
        let lines: Vec<&str> = s.lines().collect();
        assert_eq!(lines[0], "model          TR");
        assert_eq!(lines[2], "RF          87.50");
        assert_eq!(lines[3], "RF-XGB-ADA   5.00");
    }

    #[test]
    fn failed_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.csv");
        let r = write_atomic(&p, |w| {
            w.write_all(b"partial")?;
            anyhow::bail!("boom")
        });
        assert!(r.is_err());
        assert!(!p.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        write_atomic(&p, |w| Ok(w.write_all(b"ok")?)).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "ok");
    }
}
