//! The files of a `reproduce` run that are data, written by the library so that every front end
//! writes the same bytes: a seed's `results.json`, `table2.csv`, `table3.csv`, `training.csv`,
//! `dagger.csv` and `timing.json`; a multi-seed run's `summary.json`, `summary.csv` and its
//! tables with the intervals over the seeds; `results.md`; the fitted models. Figures are a front
//! end's ([`super::reproduce_into::RunWriter`]).
//!
//! Every file is written through a temporary file and a rename.
//!
//! ```
//! # let tmp = tempfile::tempdir().unwrap();
//! use lfdnav::experiments::reproduce_files::write_pretty_json;
//! let path = tmp.path().join("r.json");
//! write_pretty_json(&path, &serde_json::json!({"tr": 87.5})).unwrap();
//! assert_eq!(std::fs::read_to_string(&path).unwrap(), "{\n  \"tr\": 87.5\n}\n");
//! ```

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result, SettingError};
use crate::experiments::paper_training::training_csv;
use crate::experiments::reproduce::ReproduceRun;
use crate::experiments::results_md::results_md;
use crate::experiments::seeds::{summary_csv, SeedsSummary};
use crate::model_needs::ModelNeeds;
use crate::report::{dagger_csv, table2_csv, table2_csv_with, table3_csv, table3_csv_with, Metric};
use crate::training::Trained;
use lfdnav_core::io::atomic::{write_atomically, write_bytes};

/// Writes `value` as pretty JSON and a newline to `path`, atomically: the form of every JSON file
/// lfdnav writes (`results.json`, `summary.json`, `timing.json`, reports).
pub fn write_pretty_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    write_atomically(path, |w: &mut dyn Write| -> Result<()> {
        serde_json::to_writer_pretty(&mut *w, value).map_err(|e| Error::invalid(e.to_string()))?;
        writeln!(w).map_err(|e| Error::io("cannot write", path, e))
    })
}

/// Writes one seed's data files into `dir`: `results.json`, `table2.csv`, `table3.csv`,
/// `training.csv`, and `dagger.csv` when the run has DAgger rows (`timing.json` comes last,
/// [`write_timing`], once the front end's files are written too).
pub fn write_seed_files(dir: &Path, run: &ReproduceRun) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io("cannot create", dir, e))?;
    let records = &run.results.models;
    write_pretty_json(&dir.join("results.json"), &run.results)?;
    write_bytes(&dir.join("table2.csv"), table2_csv(records).as_bytes())?;
    write_bytes(&dir.join("table3.csv"), table3_csv(records).as_bytes())?;
    write_bytes(&dir.join("training.csv"), training_csv(&run.trained).as_bytes())?;
    if !run.results.dagger.is_empty() {
        write_bytes(&dir.join("dagger.csv"), dagger_csv(&run.results.dagger).as_bytes())?;
    }
    Ok(())
}

/// Writes the seed's `timing.json` into `dir`.
pub fn write_timing(dir: &Path, run: &ReproduceRun) -> Result<()> {
    write_pretty_json(&dir.join("timing.json"), &run.timing)
}

/// Writes a multi-seed run's summary into `out`: `summary.json`, `summary.csv`, and `table2.csv`
/// and `table3.csv` with every cell the mean ± the half-width of its 95 % interval over the seeds.
pub fn write_summary_files(out: &Path, summary: &SeedsSummary) -> Result<()> {
    write_pretty_json(&out.join("summary.json"), summary)?;
    write_bytes(&out.join("summary.csv"), summary_csv(summary).as_bytes())?;
    let cell = |name: &str, kind: &str, metric: Metric| {
        let m = summary.models.iter().find(|m| m.name == name && m.kind == kind);
        let x = m.map(|m| &m.validation.all);
        let i = x.and_then(|x| match metric {
            Metric::Tr => Some(x.tr),
            Metric::Te => x.te_s,
            Metric::Tp => x.tp,
        });
        i.map(|i| format!("{:.d$} ± {:.d$}", i.mean, i.half_width(), d = metric.digits())).unwrap_or_default()
    };
    write_bytes(&out.join("table2.csv"), table2_csv_with(&cell).as_bytes())?;
    write_bytes(&out.join("table3.csv"), table3_csv_with(&cell).as_bytes())?;
    Ok(())
}

/// Writes `results.md` of `summary` into `out`, headed by `command`, the call that made it.
pub fn write_results_md(out: &Path, summary: &SeedsSummary, command: &str) -> Result<()> {
    Ok(write_bytes(&out.join("results.md"), results_md(summary, command).as_bytes())?)
}

/// Checks before any work that `dir` can hold the models of a run: creates it and writes a probe
/// file. A failure is an error of the setting `save_models`, naming the folder.
pub fn check_models_dir(dir: &Path) -> Result<()> {
    let refused = |what: &str, e: std::io::Error| -> Error {
        SettingError::new("save_models", format!(": cannot {what} {}: {e}", dir.display())).into()
    };
    std::fs::create_dir_all(dir).map_err(|e| refused("create the folder", e))?;
    let probe = dir.join(format!(".lfdnav-probe{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| refused("write into", e))?;
    std::fs::remove_file(&probe).map_err(|e| Error::io("cannot remove", &probe, e))?;
    Ok(())
}

/// Saves every fitted model as `dir/<spec>.json` with what it `needs`: the files
/// `lfdnav train --all` writes.
pub fn save_models(dir: &Path, trained: &[Trained], needs: &ModelNeeds) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io("cannot create", dir, e))?;
    for t in trained {
        let path = dir.join(format!("{}.json", t.spec.file_stem()));
        crate::model_file::save_policy_model(&t.model, needs, &path)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_that_cannot_hold_models_is_refused_naming_the_setting() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("file"), "").unwrap();
        let e = check_models_dir(&tmp.path().join("file/models")).unwrap_err().to_string();
        assert!(e.starts_with("save_models: cannot create the folder") && e.contains("file/models"), "{e}");
        check_models_dir(&tmp.path().join("models")).unwrap();
        assert_eq!(std::fs::read_dir(tmp.path().join("models")).unwrap().count(), 0, "the probe is removed");
    }
}
