//! The journal of a long run: each finished seed's record, written as it finishes, so that a run
//! killed in its tenth seed keeps the nine before it and continues from there.
//!
//! A journal is the folder `.<name>.lfdnav-journal` beside the output folder `<name>` (the output
//! itself is staged and swapped in whole at the end, so it cannot hold what must survive a kill).
//! It holds `journal.jsonl` — a header line with the run's settings and the lfdnav version, then
//! one line per finished seed: the seed, its key (a hash of the settings, the seed and the
//! version) and its record — and whatever folders the run keeps per seed. Every line is written
//! whole and synced before the next seed starts; a line torn by a kill mid-write is the last one,
//! and is dropped when the journal is read (its seed runs again).
//!
//! ```
//! # let tmp = tempfile::tempdir().unwrap();
//! use lfdnav::run::journal::Journal;
//! let out = tmp.path().join("results");
//! let settings = serde_json::json!({"dagger_rounds": 2, "selection_maps": 20});
//! let j = Journal::create(&out, &settings).unwrap();
//! j.record(7, &serde_json::json!({"tr": 87.5})).unwrap();
//! // A kill, then the same settings again: seed 7's record is kept.
//! let (j, done, _torn) = Journal::resume::<serde_json::Value>(&out, &settings).unwrap();
//! assert_eq!(done, [(7, serde_json::json!({"tr": 87.5}))]);
//! // Other settings are refused, naming the one that differs.
//! let other = serde_json::json!({"dagger_rounds": 0, "selection_maps": 20});
//! let e = Journal::resume::<serde_json::Value>(&out, &other).unwrap_err().to_string();
//! assert!(e.starts_with("dagger_rounds 0: the journal"), "{e}");
//! j.remove().unwrap();
//! assert!(Journal::resume::<serde_json::Value>(&out, &settings).is_err());
//! ```

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, SettingError};

/// The journal's file of lines, inside its folder.
pub const JOURNAL_FILE: &str = "journal.jsonl";

/// The most bytes a journal file may have before reading it is refused.
pub const MAX_JOURNAL_BYTES: u64 = 1 << 30;

/// What the first line of a journal says.
#[derive(Debug, Serialize, Deserialize)]
struct Header {
    lfdnav_journal: u32,
    lfdnav_version: String,
    settings: serde_json::Value,
}

/// One finished seed.
#[derive(Serialize, Deserialize)]
struct Line<R> {
    seed: u64,
    key: String,
    record: R,
}

/// What [`Journal::resume`] finds: the journal, the records of its finished seeds in the order
/// they finished, and whether a torn last line was dropped.
pub type Resumed<R> = (Journal, Vec<(u64, R)>, bool);

/// An open journal (module docs).
#[derive(Debug)]
pub struct Journal {
    dir: PathBuf,
    settings: serde_json::Value,
}

/// The journal folder of the output folder `out`: `.<name>.lfdnav-journal` beside it.
pub fn journal_dir(out: &Path) -> PathBuf {
    let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    out.with_file_name(format!(".{name}.lfdnav-journal"))
}

/// FNV-1a over `bytes`: the key of a record, stable across builds and platforms.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

impl Journal {
    /// Starts the journal of a run with `settings` writing into `out`. An existing journal is an
    /// error that says how to continue it: nothing of an unfinished run is replaced unasked.
    pub fn create(out: &Path, settings: &serde_json::Value) -> Result<Journal> {
        let dir = journal_dir(out);
        if dir.exists() {
            return Err(SettingError::new(
                "resume",
                format!(
                    "not given, but {} holds the journal of an unfinished run into {}: continue it with \
                     `resume`, or delete that folder to start again",
                    dir.display(),
                    out.display()
                ),
            )
            .mentioning(&["resume"])
            .into());
        }
        std::fs::create_dir_all(&dir).map_err(|e| Error::io("cannot create", &dir, e))?;
        let header = Header { lfdnav_journal: 1, lfdnav_version: version(), settings: settings.clone() };
        let j = Journal { dir, settings: settings.clone() };
        j.append(&serde_json::to_string(&header).map_err(|e| Error::invalid(e.to_string()))?)?;
        Ok(j)
    }

    /// Opens the journal of an interrupted run into `out` with the same `settings` and version:
    /// the records of its finished seeds in the order they finished, and whether a torn last line
    /// (a kill mid-write) was dropped. A missing journal, one that is not a journal, or one of
    /// other settings or another version is an error naming the file (and the setting).
    pub fn resume<R: DeserializeOwned>(out: &Path, settings: &serde_json::Value) -> Result<Resumed<R>> {
        let dir = journal_dir(out);
        let file = dir.join(JOURNAL_FILE);
        if !file.exists() {
            return Err(SettingError::new(
                "resume",
                format!(
                    ": no journal of an unfinished run into {} ({} does not exist)",
                    out.display(),
                    file.display()
                ),
            )
            .into());
        }
        let size = std::fs::metadata(&file).map_err(|e| Error::io("cannot read", &file, e))?.len();
        if size > MAX_JOURNAL_BYTES {
            return Err(Error::BadFile(format!(
                "{}: {size} bytes is too large for a journal",
                file.display()
            )));
        }
        let text = std::fs::read_to_string(&file).map_err(|e| Error::io("cannot read", &file, e))?;
        let bad = |line: usize, why: String| Error::BadFile(format!("{}:{line}: {why}", file.display()));
        let mut lines: Vec<&str> = text.split('\n').collect();
        // The text after the last newline is a torn line (or nothing).
        let tail = lines.pop().unwrap_or_default();
        let mut torn = !tail.is_empty();
        let header: Header = match lines.first() {
            Some(l) => serde_json::from_str(l).map_err(|e| bad(1, format!("not an lfdnav journal: {e}")))?,
            None => return Err(bad(1, "not an lfdnav journal: no header line".into())),
        };
        if header.lfdnav_journal != 1 {
            return Err(bad(1, format!("journal format {} is not this build's (1)", header.lfdnav_journal)));
        }
        if header.lfdnav_version != version() {
            return Err(bad(
                1,
                format!(
                    "written by lfdnav {}, this is {}: finish it with that version, or delete {}",
                    header.lfdnav_version,
                    version(),
                    dir.display()
                ),
            ));
        }
        check_same_settings(&header.settings, settings, &file)?;
        let j = Journal { dir, settings: settings.clone() };
        let mut done: Vec<(u64, R)> = Vec::new();
        let mut whole = lines.len();
        for (i, l) in lines.iter().enumerate().skip(1) {
            match serde_json::from_str::<Line<R>>(l) {
                Ok(line) if line.key == j.key(line.seed) => {
                    done.retain(|(s, _)| *s != line.seed);
                    done.push((line.seed, line.record));
                }
                Ok(line) => {
                    return Err(bad(i + 1, format!("seed {}: its key is not these settings'", line.seed)))
                }
                // Only the last line can be torn by a kill; one before it means the file was edited.
                Err(_) if i + 1 == lines.len() && tail.is_empty() => {
                    torn = true;
                    whole = i;
                }
                Err(e) => return Err(bad(i + 1, format!("not a journal line: {e}"))),
            }
        }
        if torn {
            // Keep the whole lines only, so the next record starts a line of its own.
            let keep: String = lines[..whole].iter().map(|l| format!("{l}\n")).collect();
            lfdnav_core::io::atomic::write_bytes(&file, keep.as_bytes())?;
        }
        Ok((j, done, torn))
    }

    /// The key of `seed`'s record under these settings and this version.
    pub fn key(&self, seed: u64) -> String {
        let text = format!("{}\n{}\n{seed}", version(), self.settings);
        format!("{:016x}", fnv1a(text.as_bytes()))
    }

    /// Appends `seed`'s record as one line and syncs it to disk before returning.
    pub fn record<R: Serialize>(&self, seed: u64, record: &R) -> Result<()> {
        let line = Line { seed, key: self.key(seed), record };
        self.append(&serde_json::to_string(&line).map_err(|e| Error::invalid(e.to_string()))?)
    }

    /// The journal's folder, where a run keeps what it writes per seed.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Removes the journal once the run's outputs are in place.
    pub fn remove(self) -> Result<()> {
        std::fs::remove_dir_all(&self.dir).map_err(|e| Error::io("cannot remove", &self.dir, e))
    }

    fn append(&self, line: &str) -> Result<()> {
        let file = self.dir.join(JOURNAL_FILE);
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&file)
            .map_err(|e| Error::io("cannot write", &file, e))?;
        f.write_all(format!("{line}\n").as_bytes())
            .and_then(|()| f.sync_all())
            .map_err(|e| Error::io("cannot write", &file, e))?;
        if let Ok(d) = std::fs::File::open(&self.dir) {
            let _ = d.sync_all();
        }
        Ok(())
    }
}

/// The settings of a journal and of the run continuing it must agree: the first that differs is
/// an error naming it, with both values.
fn check_same_settings(journal: &serde_json::Value, run: &serde_json::Value, file: &Path) -> Result<()> {
    let empty = serde_json::Map::new();
    let (a, b) = (journal.as_object().unwrap_or(&empty), run.as_object().unwrap_or(&empty));
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    for k in keys {
        let (x, y) = (a.get(k), b.get(k));
        if x != y {
            let show = |v: Option<&serde_json::Value>| v.map_or("nothing".to_string(), |v| v.to_string());
            return Err(SettingError::new(
                k.clone(),
                format!(
                    "{}: the journal {} was written with {}; continue it with the same settings, or \
                     delete its folder to start again",
                    show(y).trim_matches('"'),
                    file.display(),
                    show(x)
                ),
            )
            .into());
        }
    }
    if journal.is_object() != run.is_object() {
        return Err(Error::BadFile(format!("{}: the settings are not an object", file.display())));
    }
    Ok(())
}
