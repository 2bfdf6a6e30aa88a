//! The one atomic writer of the workspace, the staging folder, and the cleanup of what an
//! interrupted run left.
//!
//! * [`write_atomically`] streams a file into `.<name>.lfdnav-tmp-<pid>` beside it, syncs it and
//!   renames it over the destination; on error the temporary file is removed, so the destination
//!   is either the old file or the whole new one.
//! * [`Staging`] is a folder written as `.<name>.lfdnav-staging-<pid>` beside its destination and
//!   swapped in whole by [`Staging::commit`], so a folder always holds one run's files.
//! * While a temporary file or a staging folder exists its path is in a process-wide registry;
//!   [`remove_registered`] removes them all (what a SIGINT/SIGTERM handler calls before exiting).
//! * What a SIGKILL left cannot be removed by the killed process: [`cleanup_stale`] removes, in one
//!   folder, the entries of these patterns whose process id is no longer alive. Each writer calls
//!   it on its destination folder before it writes.

use std::ffi::OsString;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use crate::error::{Error, Result};

/// The marker in the name of a temporary file: `.<name>.lfdnav-tmp-<pid>`.
pub const TEMP_MARKER: &str = "lfdnav-tmp";
/// The marker in the name of a staging folder: `.<name>.lfdnav-staging-<pid>`.
pub const STAGING_MARKER: &str = "lfdnav-staging";
/// The marker in the name of a replaced folder while a staging folder is swapped in:
/// `.<name>.lfdnav-old-<pid>`.
pub const OLD_MARKER: &str = "lfdnav-old";

/// The file every staged folder holds: it marks a folder as one run's output, which the next run
/// may replace whole. A folder without it (made by hand, or holding other files) is not replaced.
pub const FOLDER_MARKER: &str = ".lfdnav-folder";

/// The live temporary files and staging folders of this process.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the lock was held leaves the list as it was: still the right list.
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Registers `path` and creates it with `create` under the registry's lock, so that a signal's
/// cleanup either sees the path or runs before it exists (and then holds the lock until the exit).
fn create_registered<T>(path: &Path, create: impl FnOnce(&Path) -> std::io::Result<T>) -> std::io::Result<T> {
    let mut list = live();
    let made = create(path)?;
    list.push(path.to_path_buf());
    Ok(made)
}

fn unregister(list: &mut Vec<PathBuf>, path: &Path) {
    list.retain(|p| p != path);
}

/// Removes every registered temporary file and staging folder and returns their paths (those
/// that existed). Called on SIGINT/SIGTERM; the registry stays locked until the process exits
/// when `hold` is true, so no writer renames or swaps after the cleanup.
pub fn remove_registered(hold: bool) -> Vec<PathBuf> {
    let mut list = live();
    let removed = remove_from(&mut list, |_| true);
    if hold {
        // The caller exits the process next: keep the registry locked so that another thread's
        // rename or swap (which takes this lock) cannot run between the cleanup and the exit.
        std::mem::forget(list);
    }
    removed
}

/// Removes the registered paths that `pick` selects, from the disk and from `list`; returns
/// those that existed.
fn remove_from(list: &mut Vec<PathBuf>, pick: impl Fn(&Path) -> bool) -> Vec<PathBuf> {
    let mut removed = Vec::new();
    list.retain(|p| {
        if !pick(p) {
            return true;
        }
        let gone = if p.is_dir() { std::fs::remove_dir_all(p) } else { std::fs::remove_file(p) };
        if gone.is_ok() {
            removed.push(p.clone());
        }
        false
    });
    removed
}

/// The paths registered now (for tests and diagnostics).
pub fn registered() -> Vec<PathBuf> {
    live().clone()
}

/// `.<name>.<marker>-<pid>` beside `path`.
fn sibling(path: &Path, marker: &str) -> Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::Invalid(format!("{}: not a file or folder name", path.display())))?;
    let mut s = OsString::from(".");
    s.push(name);
    s.push(format!(".{marker}-{}", std::process::id()));
    Ok(path.with_file_name(s))
}

/// The folder `path` is in (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// What a name of the temporary patterns says: the destination's name, the marker, the pid.
fn parse_name(name: &str) -> Option<(&str, &'static str, u32)> {
    let rest = name.strip_prefix('.')?;
    for marker in [TEMP_MARKER, STAGING_MARKER, OLD_MARKER] {
        let tail = format!(".{marker}-");
        if let Some(at) = rest.rfind(&tail) {
            let pid = &rest[at + tail.len()..];
            if !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()) {
                return Some((&rest[..at], marker, pid.parse().ok()?));
            }
        }
    }
    None
}

/// Whether process `pid` may be alive: on Linux, whether `/proc/<pid>` exists; elsewhere always
/// true (nothing is removed that may belong to a running process).
pub fn pid_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Removes, in `dir`, the temporary files and staging folders of dead processes; a replaced
/// folder (`.<name>.lfdnav-old-<pid>`) whose destination is missing (its process died between
/// the two renames of a swap) is renamed back into place instead. Returns what it removed or
/// restored. Entries it cannot read or remove are left; a missing `dir` has nothing to clean.
pub fn cleanup_stale(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut done = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some((target, marker, pid)) = name.to_str().and_then(parse_name) else { continue };
        if pid_alive(pid) {
            continue;
        }
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        let dest = dir.join(target);
        let ok = if marker == OLD_MARKER && !dest.exists() {
            std::fs::rename(&path, &dest).is_ok()
        } else if is_dir {
            std::fs::remove_dir_all(&path).is_ok()
        } else {
            std::fs::remove_file(&path).is_ok()
        };
        if ok {
            done.push(path);
        }
    }
    done
}

/// Writes `path` atomically: `write` streams the content into a temporary file
/// `.<name>.lfdnav-tmp-<pid>` in the same folder (created if missing), which is synced and
/// renamed over `path` only when `write` succeeded; on any error it is removed and `path` is
/// unchanged. Stale temporary files of dead processes in that folder are removed first.
///
/// The error type is the caller's (`From<Error>` carries this function's own I/O errors, which
/// name `path`), so a closure can use `?` on its own errors.
///
/// ```
/// use std::io::Write;
/// use lfdnav_core::io::atomic::write_atomically;
/// # let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("out.csv");
/// write_atomically(&p, |w| w.write_all(b"a,b\n").map_err(|e| lfdnav_core::Error::io(&p, e))).unwrap();
/// assert_eq!(std::fs::read(&p).unwrap(), b"a,b\n");
/// let failed: lfdnav_core::Result<()> = write_atomically(&p, |w| {
///     w.write_all(b"half").unwrap();
///     Err(lfdnav_core::Error::Invalid("stop".into()))
/// });
/// assert!(failed.is_err());
/// assert_eq!(std::fs::read(&p).unwrap(), b"a,b\n"); // the old file, and no temporary beside it
/// assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
/// ```
pub fn write_atomically<E: From<Error>>(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::result::Result<(), E>,
) -> std::result::Result<(), E> {
    let tmp = sibling(path, TEMP_MARKER)?;
    let dir = parent_of(path);
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    cleanup_stale(dir);
    let result = (|| {
        let file = create_registered(&tmp, |p| File::create(p)).map_err(|e| Error::io(path, e))?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| Error::io(path, e.into_error()))?;
        file.sync_all().map_err(|e| Error::io(path, e))?;
        let mut list = live();
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))?;
        unregister(&mut list, &tmp);
        Ok(())
    })();
    if result.is_err() {
        let mut list = live();
        let _ = std::fs::remove_file(&tmp);
        unregister(&mut list, &tmp);
    }
    result
}

/// Writes `bytes` to `path` through [`write_atomically`].
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomically(path, |w| w.write_all(bytes).map_err(|e| Error::io(path, e)))
}

/// A folder written beside its destination and swapped in whole.
///
/// [`Staging::new`] creates `.<name>.lfdnav-staging-<pid>` beside the destination (its parents
/// too) and registers it; the caller writes into [`Staging::path`]; [`Staging::commit`] renames
/// the old destination aside (`.<name>.lfdnav-old-<pid>`), renames the staging folder into place
/// and removes the old one. Dropped without a commit, the staging folder is removed and the
/// destination is untouched.
///
/// Every staging folder gets a [`FOLDER_MARKER`]. Only a folder a staged run wrote (it has the
/// marker), or one holding nothing but other runs' folders, or an empty or missing one, is
/// replaced: [`Staging::new`] refuses any other before the work starts. Other runs' folders
/// inside the old one (a marker deeper down, say `results/robustness` in `results`) are moved
/// into the new folder by the commit, not removed.
///
/// The window: between the two renames of a commit (two `rename` calls, microseconds) the
/// destination does not exist. A SIGINT or SIGTERM waits for the swap to finish; after a SIGKILL
/// in that window the next writer into the parent folder ([`cleanup_stale`]) renames the old
/// folder back.
///
/// ```
/// use lfdnav_core::io::atomic::{write_bytes, Staging};
/// # let dir = tempfile::tempdir().unwrap();
/// let out = dir.path().join("results");
/// let first = Staging::new(&out).unwrap();
/// write_bytes(&first.path().join("old.csv"), b"from the last run").unwrap();
/// first.commit().unwrap();
/// let stage = Staging::new(&out).unwrap();
/// write_bytes(&stage.path().join("new.csv"), b"this run").unwrap();
/// assert!(out.join("old.csv").exists()); // untouched until the commit
/// stage.commit().unwrap();
/// assert!(!out.join("old.csv").exists());
/// assert_eq!(std::fs::read(out.join("new.csv")).unwrap(), b"this run");
/// assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
/// ```
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl Staging {
    /// Creates the staging folder of `target` (after removing stale ones of dead processes in
    /// its parent folder).
    pub fn new(target: &Path) -> Result<Staging> {
        let staging = sibling(target, STAGING_MARKER)?;
        let dir = parent_of(target);
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        cleanup_stale(dir);
        if target.exists() && !target.is_dir() {
            return Err(Error::Invalid(format!(
                "{}: is a file, and a folder is written here",
                target.display()
            )));
        }
        check_replaceable(target)?;
        // A leftover of this same pid (a reused pid) is not ours to keep.
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(|e| Error::io(&staging, e))?;
        }
        create_registered(&staging, |p| std::fs::create_dir(p)).map_err(|e| Error::io(&staging, e))?;
        let stage = Staging { target: target.to_path_buf(), staging, committed: false };
        write_bytes(
            &stage.staging.join(FOLDER_MARKER),
            b"lfdnav output folder: the next run writing here replaces it whole\n",
        )?;
        Ok(stage)
    }

    /// Where the folder's files are written until the commit.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The destination the folder is swapped into.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Swaps the staging folder in place of the destination (see the type's documentation).
    pub fn commit(mut self) -> Result<()> {
        let old = sibling(&self.target, OLD_MARKER)?;
        {
            let mut list = live();
            let had_old = self.target.exists();
            if had_old {
                // Other runs' folders inside (say `results/robustness` in `results`) are not this
                // run's to replace: they move into the new folder, unless it wrote the same path.
                for rel in contents(&self.target).runs {
                    let to = self.staging.join(&rel);
                    if to.exists() {
                        continue;
                    }
                    if let Some(parent) = to.parent() {
                        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
                    }
                    let from = self.target.join(&rel);
                    std::fs::rename(&from, &to).map_err(|e| Error::io(&from, e))?;
                }
                if old.exists() {
                    std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, e))?;
                }
                std::fs::rename(&self.target, &old).map_err(|e| Error::io(&self.target, e))?;
            }
            if let Err(e) = std::fs::rename(&self.staging, &self.target) {
                if had_old {
                    let _ = std::fs::rename(&old, &self.target);
                }
                return Err(Error::io(&self.target, e));
            }
            unregister(&mut list, &self.staging);
            self.committed = true;
            if had_old {
                // Registered until it is gone: a signal now removes the rest of it.
                list.push(old.clone());
            }
        }
        if old.exists() {
            let removed = std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, e));
            unregister(&mut live(), &old);
            removed?;
        }
        Ok(())
    }
}

/// What an existing folder holds, for a swap: the folders of other runs in it (each with its
/// own [`FOLDER_MARKER`], the topmost ones, relative to it) and the first file or folder that
/// belongs to no run (outside those folders), if any.
struct Contents {
    runs: Vec<PathBuf>,
    foreign: Option<PathBuf>,
}

fn contents(target: &Path) -> Contents {
    let mut c = Contents { runs: Vec::new(), foreign: None };
    let mut todo = vec![PathBuf::new()];
    while let Some(rel) = todo.pop() {
        let Ok(entries) = std::fs::read_dir(target.join(&rel)) else { continue };
        for e in entries.flatten() {
            let sub = rel.join(e.file_name());
            let path = e.path();
            let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
            if rel.as_os_str().is_empty() && e.file_name() == FOLDER_MARKER {
                continue;
            }
            if is_dir && path.join(FOLDER_MARKER).is_file() {
                c.runs.push(sub);
            } else if is_dir {
                todo.push(sub);
            } else if c.foreign.is_none() {
                c.foreign = Some(sub);
            }
        }
    }
    c.runs.sort();
    c
}

/// Whether `target` may be replaced whole: missing, a folder a staged run wrote (it holds
/// [`FOLDER_MARKER`]), or one that holds nothing but other runs' folders (made as their parent,
/// say `results/` of `results/robustness`).
fn check_replaceable(target: &Path) -> Result<()> {
    if !target.is_dir() || target.join(FOLDER_MARKER).is_file() {
        return Ok(());
    }
    match contents(target).foreign {
        None => Ok(()),
        Some(f) => Err(Error::Invalid(format!(
            "{}: this folder is replaced whole by the run, and lfdnav did not write it ({} is in it, \
             and no {FOLDER_MARKER}); give a new or empty folder, or remove this one",
            target.display(),
            f.display()
        ))),
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let mut list = live();
            let _ = std::fs::remove_dir_all(&self.staging);
            unregister(&mut list, &self.staging);
        }
    }
}

#[cfg(test)]
mod tests;
