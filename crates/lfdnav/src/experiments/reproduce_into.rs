//! A `reproduce` run written into its output folder, end to end: the one loop behind
//! `lfdnav reproduce [--seeds N [--resume]] [--save-models DIR]` and Python's
//! `lfdnav.reproduce_seeds(..., resume=...)`.
//!
//! [`reproduce_into`] stages the output folder (and the models' folder), runs the seeds — one
//! seed straight into the output, several each into `seed-S/` through a [`Journal`] beside the
//! output, so that a killed run keeps the seeds it finished and `resume` continues it — writes the
//! data files of every seed and the summary ([`super::reproduce_files`]), hands the front end's
//! [`RunWriter`] what it adds (figures), swaps the folders in whole and removes the journal.
//!
//! The journal holds what the library writes, keyed by the protocol's settings and whether the
//! models are kept, so a run started by one front end is continued by the other. What a front
//! end adds is its own: a seed finished by a front end that draws no figures has none.
//!
//! ```no_run
//! use lfdnav::experiments::reproduce::ReproduceProtocol;
//! use lfdnav::experiments::reproduce_into::{reproduce_into, DataOnly, RunOutputs};
//! use lfdnav::experiments::NoProgress;
//! # fn main() -> lfdnav::Result<()> {
//! let p = ReproduceProtocol { seeds: vec![0, 1, 2], dagger_rounds: 0, ..Default::default() };
//! let outputs = RunOutputs { out: "results".as_ref(), resume: false, save_models: None };
//! let run = reproduce_into(&p.check()?, &outputs, &mut DataOnly("my program"), &NoProgress)?;
//! assert_eq!(run.summary.seeds, [0, 1, 2]);
//! assert!(std::path::Path::new("results/seed-2/results.json").exists());
//! # Ok(()) }
//! ```
//!
//! [`Journal`]: crate::run::journal::Journal

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::{Result, SettingError};
use crate::experiments::journaled::{reproduce_journaled, JournalOptions};
use crate::experiments::reproduce::{CheckedReproduce, ReproduceRun, ReproduceSets};
use crate::experiments::reproduce_files::{
    check_models_dir, save_models, write_results_md, write_seed_files, write_summary_files, write_timing,
};
use crate::experiments::seeds::{check_seeds, reproduce_seeds, SeedsSummary};
use crate::experiments::Progress;
use crate::report::Results;
use lfdnav_core::io::atomic::Staging;

/// What a front end adds to a run's outputs, beside the data files the library writes.
pub trait RunWriter {
    /// The call that made the run, as its front end spells it (the command line as typed):
    /// the heading of `results.md`.
    fn command(&self) -> String;

    /// Writes the front end's own files of one finished seed (figures) into `dir`, the seed's
    /// staged folder, which already holds the library's files of it. An error stops the run
    /// before the seed is recorded: a front end that was interrupted returns one.
    fn seed_files(&mut self, _dir: &Path, _sets: &ReproduceSets, _run: &ReproduceRun) -> Result<()> {
        Ok(())
    }
}

/// A [`RunWriter`] that adds nothing: the data files alone, `results.md` headed by its text.
#[derive(Debug, Clone, Copy)]
pub struct DataOnly<'a>(pub &'a str);

impl RunWriter for DataOnly<'_> {
    fn command(&self) -> String {
        self.0.to_string()
    }
}

/// Where a run writes and what it keeps.
#[derive(Debug, Clone, Copy)]
pub struct RunOutputs<'a> {
    /// The output folder: one seed's files, or `seed-S/` per seed and the summary over them.
    pub out: &'a Path,
    /// Continue the journal of a killed multi-seed run into `out` instead of starting anew.
    pub resume: bool,
    /// Keep the fitted models here: `<spec>.json` (with several seeds, `seed-S/<spec>.json`).
    /// Inside `out`, they are staged with it; elsewhere, in a staged folder of their own.
    pub save_models: Option<&'a Path>,
}

/// What [`reproduce_into`] returns, once its folders are in place.
pub struct WrittenRun {
    /// The summary over the seeds (one seed's, for a single run).
    pub summary: SeedsSummary,
    /// Every seed's `results.json` record, in the order of the seeds.
    pub records: Vec<Results>,
    /// The seeds a resumed run took from its journal instead of running them.
    pub reused: Vec<u64>,
    /// A single-seed run's whole run (its models, episodes and timing), for the caller to print;
    /// `None` for several seeds.
    pub single: Option<ReproduceRun>,
}

/// The staged output folder `out`, its refusal an error of the setting `out`.
fn stage_out(out: &Path) -> Result<Staging> {
    Staging::new(out).map_err(|e| match e {
        lfdnav_core::Error::Invalid(m) => SettingError::new("out", m).into(),
        e => e.into(),
    })
}

/// Runs `p` into `outputs` (module docs). Checks `out`, `save_models` (created and probed) and
/// the seeds before any work; writes each seed's data files, `writer`'s files and `timing.json`
/// (its `outputs_s` the time writing them took, its `total_s` the run's so far); with several
/// seeds `summary.json`, `summary.csv` and the tables over the seeds; `results.md`; then swaps
/// the models' folder and the output folder in whole and removes the journal. An error leaves
/// both folders as they were (and the journal with the seeds finished before it).
///
/// `resume` without several seeds is an error naming `resume`; see
/// [`crate::run::journal::Journal`] for the journal's own refusals.
pub fn reproduce_into(
    p: &CheckedReproduce,
    outputs: &RunOutputs<'_>,
    writer: &mut dyn RunWriter,
    progress: &dyn Progress,
) -> Result<WrittenRun> {
    let t_all = Instant::now();
    let multi = !p.seeds.is_empty();
    if outputs.resume && !multi {
        return Err(SettingError::new("resume", ": continues a run of several seeds; give `seeds`")
            .mentioning(&["seeds"])
            .into());
    }
    if multi {
        check_seeds(&p.seeds)?;
    }
    let out = outputs.out;
    let inside_out = outputs.save_models.and_then(|m| m.strip_prefix(out).ok());
    if let Some(dir) = outputs.save_models.filter(|_| inside_out.is_none()) {
        check_models_dir(dir)?;
    }
    let stage = stage_out(out)?;
    let staged = stage.path().to_path_buf();
    let (models_stage, models_dir) = match (outputs.save_models, inside_out) {
        (None, _) => (None, None),
        (Some(_), Some(rel)) => (None, Some(staged.join(rel))),
        (Some(m), None) => {
            let s = Staging::new(m)?;
            let path = s.path().to_path_buf();
            (Some(s), Some(path))
        }
    };
    // One seed's files: the data, the front end's, the models, then the timing.
    let mut write_seed = |dir: &Path, models: Option<&Path>, sets: &ReproduceSets, run: &mut ReproduceRun| {
        let t = Instant::now();
        write_seed_files(dir, run)?;
        writer.seed_files(dir, sets, run)?;
        if let Some(models) = models {
            save_models(models, &run.trained, &sets.needs())?;
        }
        run.timing.outputs_s = t.elapsed().as_secs_f64();
        run.timing.total_s = t_all.elapsed().as_secs_f64();
        write_timing(dir, run)
    };
    let (written, journal) = if multi {
        let folders: &[&str] = if models_dir.is_some() { &["seed", "models"] } else { &["seed"] };
        let opts = JournalOptions { out, resume: outputs.resume, save_models: models_dir.is_some(), folders };
        let run = reproduce_journaled(p, &opts, progress, &mut |sets, mut run, dirs: &[PathBuf]| {
            write_seed(&dirs[0], dirs.get(1).map(PathBuf::as_path), sets, &mut run)
        })?;
        // The seeds' folders move from the journal into the staged outputs.
        run.move_folders("seed", &staged)?;
        if let Some(models) = &models_dir {
            run.move_folders("models", models)?;
        }
        write_summary_files(&staged, &run.summary)?;
        let journal = run.journal;
        (
            WrittenRun { summary: run.summary, records: run.records, reused: run.reused, single: None },
            Some(journal),
        )
    } else {
        let mut single = None;
        let summary = reproduce_seeds(p, &[], progress, &mut |sets, mut run| {
            write_seed(&staged, models_dir.as_deref(), sets, &mut run)?;
            single = Some(run);
            Ok(())
        })?;
        let records = single.iter().map(|r: &ReproduceRun| r.results.clone()).collect();
        (WrittenRun { summary, records, reused: Vec::new(), single }, None)
    };
    write_results_md(&staged, &written.summary, &writer.command())?;
    if let Some(s) = models_stage {
        s.commit()?;
    }
    stage.commit()?;
    if let Some(j) = journal {
        j.remove()?;
    }
    Ok(written)
}
