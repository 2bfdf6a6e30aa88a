//! The journaled loop over the seeds of a `reproduce` run: each finished seed kept in a
//! [`Journal`] beside the output, a killed run continued from it. Inside
//! [`super::reproduce_into`], which owns the whole run (staging, the folders' moves, the summary,
//! the commit).
//!
//! [`reproduce_journaled`] opens the journal (a new one, or the one of an interrupted run when
//! `resume`), reuses the seeds it has finished (each with its folders), runs the others — each
//! seed's folders written staged inside the journal, then its record appended and synced — and
//! returns the summary, every seed's record and the journal.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::error::{Error, Result};
use crate::experiments::reproduce::{CheckedReproduce, ReproduceProtocol, ReproduceRun, ReproduceSets};
use crate::experiments::seeds::{reproduce_seeds, SeedsSummary};
use crate::experiments::Progress;
use crate::report::Results;
use crate::run::journal::Journal;
use lfdnav_core::io::atomic::{Staging, FOLDER_MARKER};

/// Where and how a journaled run keeps its seeds.
#[derive(Debug, Clone)]
pub struct JournalOptions<'a> {
    /// The output folder; the journal is the folder `.<name>.lfdnav-journal` beside it.
    pub out: &'a Path,
    /// Continue the journal of an interrupted run instead of starting a new one.
    pub resume: bool,
    /// Whether the run keeps its fitted models (a `models` folder per seed): it enters the
    /// journal's header and key beside the protocol's settings, so a run that keeps them does not
    /// continue one that did not.
    pub save_models: bool,
    /// The folders kept per seed, by prefix: seed `S` gets `<prefix>-S` in the journal's folder
    /// for each. A finished seed is reused only when all of its folders are there.
    pub folders: &'a [&'a str],
}

/// What [`reproduce_journaled`] returns.
#[derive(Debug)]
pub struct JournaledRun {
    /// The summary over every seed (reused or run), as `summary.json` holds it.
    pub summary: SeedsSummary,
    /// Every seed's record, in the order of the protocol's seeds.
    pub records: Vec<Results>,
    /// The seeds taken from the journal instead of run again.
    pub reused: Vec<u64>,
    /// The journal, holding every seed's folders until [`JournaledRun::move_folders`]; the
    /// caller removes it once its outputs are in place.
    pub journal: Journal,
}

/// What [`reproduce_journaled`] hands each seed it runs: the loaded sets, the seed's run, and the
/// staged paths of its folders (one per [`JournalOptions::folders`], in order) to write into.
pub type EachSeed<'a> = dyn FnMut(&ReproduceSets, ReproduceRun, &[PathBuf]) -> Result<()> + 'a;

/// The settings a journal is keyed by: the protocol's (but its seeds, each seed being one record
/// of the journal) and whether the run keeps its models.
fn journal_settings(p: &ReproduceProtocol, save_models: bool) -> Result<Value> {
    let mut settings = serde_json::to_value(p).map_err(|e| Error::invalid(e.to_string()))?;
    let Some(m) = settings.as_object_mut() else {
        return Err(Error::invalid("the protocol's settings are not an object"));
    };
    m.remove("seeds");
    m.remove("seed");
    m.insert("save_models".into(), save_models.into());
    Ok(settings)
}

/// The folder `<prefix>-<seed>` of `seed` in the journal.
fn seed_folder(journal: &Journal, prefix: &str, seed: u64) -> PathBuf {
    journal.dir().join(format!("{prefix}-{seed}"))
}

/// Runs `p.seeds` with a journal (module docs): opens it (a new one, or with `opts.resume` the
/// one of an interrupted run of the same settings and version), reuses the seeds it finished
/// whose folders are all there, and runs the others. For each seed run, `each` gets the loaded
/// sets, the run and the staged paths of the seed's folders (one per `opts.folders`, in order) to
/// write into; the folders are swapped into the journal and the seed's record appended (and
/// synced) only when `each` succeeds, so an error or a kill keeps exactly the seeds finished
/// before it.
///
/// The seeds are checked by the caller ([`crate::experiments::seeds::check_seeds`]). A journal
/// that exists without `resume`, or `resume` without one, an error naming `resume`; other settings than the
/// journal's an error naming the first that differs.
pub fn reproduce_journaled(
    p: &CheckedReproduce,
    opts: &JournalOptions<'_>,
    progress: &dyn Progress,
    each: &mut EachSeed<'_>,
) -> Result<JournaledRun> {
    let settings = journal_settings(p.protocol(), opts.save_models)?;
    let (journal, done) = if opts.resume {
        let (j, done, torn) = Journal::resume::<Results>(opts.out, &settings)?;
        if torn {
            progress.note("lfdnav: the journal's last line was cut by the kill: that seed runs again");
        }
        (j, done)
    } else {
        (Journal::create(opts.out, &settings)?, Vec::new())
    };
    // A seed is reused only with its folders (written before its line, so present unless removed).
    let done: Vec<(u64, Results)> = done
        .into_iter()
        .filter(|(seed, _)| {
            p.seeds.contains(seed) && opts.folders.iter().all(|f| seed_folder(&journal, f, *seed).is_dir())
        })
        .collect();
    let mut ran: Vec<Results> = Vec::new();
    let summary = reproduce_seeds(p, &done, progress, &mut |sets, run| {
        let seed = run.results.seed;
        let stages = opts
            .folders
            .iter()
            .map(|f| Staging::new(&seed_folder(&journal, f, seed)))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let dirs: Vec<PathBuf> = stages.iter().map(|s| s.path().to_path_buf()).collect();
        let record = run.results.clone();
        each(sets, run, &dirs)?;
        for s in stages {
            s.commit()?;
        }
        journal.record(seed, &record)?;
        ran.push(record);
        Ok(())
    })?;
    let reused: Vec<u64> = done.iter().map(|(s, _)| *s).collect();
    let mut records = Vec::with_capacity(p.seeds.len());
    for seed in &p.seeds {
        let found = done.iter().map(|(_, r)| r).chain(&ran).find(|r| r.seed == *seed);
        records.push(found.cloned().ok_or_else(|| Error::invalid(format!("seed {seed}: no record")))?);
    }
    Ok(JournaledRun { summary, records, reused, journal })
}

impl JournaledRun {
    /// Moves every seed's folder `<prefix>-S` out of the journal to `into/seed-S` (without the
    /// marker that made it a staged folder of its own): into the caller's staged output.
    pub fn move_folders(&self, prefix: &str, into: &Path) -> Result<()> {
        std::fs::create_dir_all(into).map_err(|e| Error::io("cannot create", into, e))?;
        for r in &self.records {
            let from = seed_folder(&self.journal, prefix, r.seed);
            let to = into.join(format!("seed-{}", r.seed));
            std::fs::rename(&from, &to).map_err(|e| Error::io("cannot move", &from, e))?;
            let marker = to.join(FOLDER_MARKER);
            if marker.exists() {
                std::fs::remove_file(&marker).map_err(|e| Error::io("cannot remove", &marker, e))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_key_leaves_out_the_seeds_and_takes_whether_models_are_kept() {
        let p = ReproduceProtocol { seeds: vec![0, 1], seed: 4, ..Default::default() };
        let s = journal_settings(&p, true).unwrap();
        assert!(s.get("seeds").is_none() && s.get("seed").is_none());
        assert_eq!(s["save_models"], true);
        let q = ReproduceProtocol { seeds: vec![5], ..Default::default() };
        assert_eq!(journal_settings(&q, true).unwrap(), s, "other seeds, the same journal");
        assert_ne!(journal_settings(&q, false).unwrap(), s);
    }

    #[test]
    fn a_journal_that_keeps_models_is_not_continued_without_them() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("results");
        let p = ReproduceProtocol { seeds: vec![0], ..Default::default() };
        Journal::create(&out, &journal_settings(&p, true).unwrap()).unwrap();
        let opts = JournalOptions { out: &out, resume: true, save_models: false, folders: &["seed"] };
        let each = &mut |_: &ReproduceSets, _, _: &[PathBuf]| Ok(());
        let e = reproduce_journaled(&p.check().unwrap(), &opts, &crate::experiments::NoProgress, each)
            .unwrap_err();
        assert!(e.to_string().starts_with("save_models false: the journal"), "{e}");
        // Without `resume`, the journal that exists is named.
        let opts = JournalOptions { resume: false, ..opts };
        let e = reproduce_journaled(&p.check().unwrap(), &opts, &crate::experiments::NoProgress, each)
            .unwrap_err();
        assert!(e.to_string().starts_with("resume not given, but"), "{e}");
    }
}
