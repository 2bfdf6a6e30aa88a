//! `lfdnav regimes --seeds`: the where-learning-wins table once per seed — the generated maps,
//! routes and sonar noise reseeded, and each learned policy the one trained with that seed — and
//! a summary over the seeds: every cell's TR as a mean with its Student-t 95 % interval.
//!
//! A `NAME=DIR` entry whose folder holds `seed-S/` folders (what `lfdnav dagger --seed S --out
//! DIR/seed-S` writes) gives seed `S` the policies of `DIR/seed-S`; a folder without them gives
//! every seed the same policies, so only the maps and the noise vary ([`models_of_seed`]).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{bad_setting, Result};
use crate::experiments::regimes::{
    noise_label, regimes, table_md, RegimeRow, RegimesProtocol, RegimesReport, TableCell,
};
use crate::experiments::stats::{rate_over_seeds, SeedInterval};
use crate::experiments::{Progress, SeedsRun};
use lfdnav_core::memory::FeatureSet;
use lfdnav_core::teacher::Teacher;
use lfdnav_core::SonarNoise;

/// One cell of the summary: a family at a size and a noise level, driven by one policy, over
/// the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimeSeedsRow {
    /// The family (as [`RegimeRow::family`]).
    pub family: String,
    /// The maps' side, cells.
    pub size: usize,
    /// The noise level: a σ, or a noise model's text.
    pub noise: String,
    /// The policy (as [`RegimeRow::policy`]).
    pub policy: String,
    /// Who labelled a learned policy's states (`None` for the planners).
    pub teacher: Option<Teacher>,
    /// The feature set a learned policy reads (`None` for the planners).
    pub features: Option<FeatureSet>,
    /// The sonar noise a learned policy was trained under (`None`: the planners, or clean).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trained_noise: Option<SonarNoise>,
    /// Episodes per seed.
    pub episodes: usize,
    /// Success rate over the seeds, percent (its interval clipped to 0..=100).
    pub tr: SeedInterval,
    /// Microseconds per step, the mean over the seeds.
    pub us_per_step: Option<f64>,
}

/// What `lfdnav regimes --seeds` writes as `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegimesSeedsReport {
    /// The version of lfdnav that ran.
    pub lfdnav_version: String,
    /// The settings (the seed field is the first seed's).
    pub protocol: RegimesProtocol,
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// Every cell, in the first seed's row order.
    pub rows: Vec<RegimeSeedsRow>,
}

/// The `models` entries for seed `seed`: each `NAME=DIR` whose `DIR/seed-{seed}` is a folder
/// becomes `NAME=DIR/seed-{seed}`; the others stay. Errors, naming `models`, when some folder
/// of the entries has per-seed folders but not this seed's (a run that would silently mix).
///
/// ```
/// use lfdnav::experiments::regimes_seeds::models_of_seed;
/// let d = tempfile::tempdir().unwrap();
/// std::fs::create_dir_all(d.path().join("a/seed-3")).unwrap();
/// std::fs::create_dir_all(d.path().join("b")).unwrap();
/// let entries = [format!("A={}", d.path().join("a").display()), format!("B={}", d.path().join("b").display())];
/// let three = models_of_seed(&entries, 3).unwrap();
/// assert!(three[0].ends_with("a/seed-3") && three[1].ends_with("/b"));
/// let e = models_of_seed(&entries, 4).unwrap_err().to_string();
/// assert!(e.starts_with("models ") && e.contains("seed-4"), "{e}");
/// ```
pub fn models_of_seed(entries: &[String], seed: u64) -> Result<Vec<String>> {
    let mut out = Vec::with_capacity(entries.len());
    for entry in entries {
        match entry.split_once('=') {
            Some((name, dir)) => match seed_folder(Path::new(dir), seed)? {
                Some(per_seed) => out.push(format!("{name}={}", per_seed.display())),
                None => out.push(entry.clone()),
            },
            None => out.push(entry.clone()),
        }
    }
    Ok(out)
}

/// Seed `seed`'s folder of a models folder `dir`: `dir/seed-S` when it exists, `None` when `dir`
/// holds no `seed-S` folder at all (every seed then takes `dir` itself); an error naming
/// `models` when `dir` holds other seeds' folders but not this one's.
///
/// ```
/// use lfdnav::experiments::regimes_seeds::seed_folder;
/// let dir = tempfile::tempdir()?;
/// assert_eq!(seed_folder(dir.path(), 3)?, None);
/// std::fs::create_dir(dir.path().join("seed-0"))?;
/// assert_eq!(seed_folder(dir.path(), 0)?, Some(dir.path().join("seed-0")));
/// assert!(seed_folder(dir.path(), 3).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn seed_folder(dir: &Path, seed: u64) -> Result<Option<PathBuf>> {
    let per_seed = dir.join(format!("seed-{seed}"));
    if per_seed.is_dir() {
        Ok(Some(per_seed))
    } else if has_seed_folders(dir) {
        bad_setting!("models", "`{}` has per-seed folders but no {}", dir.display(), per_seed.display());
    } else {
        Ok(None)
    }
}

/// Whether `dir` holds a `seed-S` folder.
fn has_seed_folders(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|entries| {
        entries.flatten().any(|e| {
            e.file_name()
                .to_str()
                .and_then(|n| n.strip_prefix("seed-"))
                .is_some_and(|s| s.parse::<u64>().is_ok())
                && e.path().is_dir()
        })
    })
}

/// Runs the table once per seed of `seeds` (each with the policies of [`models_of_seed`]):
/// every seed's report, in order. Every seed's models are checked before the first runs.
pub fn regimes_per_seed(
    p: &RegimesProtocol,
    seeds: &[u64],
    progress: &dyn Progress,
) -> Result<Vec<RegimesReport>> {
    if seeds.is_empty() {
        bad_setting!("seeds", "give at least one seed");
    }
    let protocols: Vec<RegimesProtocol> = seeds
        .iter()
        .map(|&seed| Ok(RegimesProtocol { models: models_of_seed(&p.models, seed)?, seed, ..p.clone() }))
        .collect::<Result<_>>()?;
    protocols.iter().map(|q| regimes(q, progress)).collect()
}

/// [`regimes_per_seed`], then [`summarise`]: what `lfdnav regimes --seeds` and Python's
/// `lfdnav.regimes_seeds` run.
pub fn regimes_seeds(
    p: &RegimesProtocol,
    seeds: &[u64],
    progress: &dyn Progress,
) -> Result<SeedsRun<RegimesReport, RegimesSeedsReport>> {
    let runs = regimes_per_seed(p, seeds, progress)?;
    Ok(SeedsRun { summary: summarise(&runs, seeds)?, runs })
}

/// The summary of the per-seed reports `runs` (of seeds `seeds`, the same families, noise
/// levels and policy names in each): each cell's TR over the seeds. Errors when a cell of the
/// first run is missing from another.
pub fn summarise(runs: &[RegimesReport], seeds: &[u64]) -> Result<RegimesSeedsReport> {
    let Some(first) = runs.first() else {
        bad_setting!("seeds", "no run to summarise");
    };
    let key = |r: &RegimeRow| (r.family.clone(), r.size, noise_label(r), r.policy.clone());
    let mut rows = Vec::with_capacity(first.rows.len());
    for row in &first.rows {
        let k = key(row);
        let cells: Vec<&RegimeRow> =
            runs.iter().filter_map(|run| run.rows.iter().find(|r| key(r) == k)).collect();
        if cells.len() != runs.len() {
            bad_setting!("seeds", "the cell {} {} {} {} is missing from a seed's run", k.0, k.1, k.2, k.3);
        }
        let tr: Vec<f64> = cells.iter().map(|r| r.tr).collect();
        let us: Vec<Option<f64>> = cells.iter().map(|r| r.us_per_step).collect();
        let (tr, us_per_step) = rate_over_seeds(&tr, &us);
        rows.push(RegimeSeedsRow {
            family: row.family.clone(),
            size: row.size,
            noise: k.2,
            policy: row.policy.clone(),
            teacher: row.teacher,
            features: row.features,
            trained_noise: row.trained_noise,
            episodes: row.episodes,
            tr,
            us_per_step,
        });
    }
    Ok(RegimesSeedsReport {
        lfdnav_version: first.lfdnav_version.clone(),
        protocol: first.protocol.clone(),
        seeds: seeds.to_vec(),
        rows,
    })
}

/// `summary.md`: for each family, size and noise level, each policy's `TR ± half-width` over the
/// seeds (the 95 % interval's half-width; the interval itself is in `summary.json`), the
/// planners first, with the command that made it and what each policy knows.
pub fn summary_md(report: &RegimesSeedsReport, command: &str) -> String {
    let mut md = format!(
        "# Where learning wins over {} seeds: TR % ± the 95 % interval's half-width\n\nWritten by \
         `{command}` (lfdnav {}), seeds {}. Each cell is the policy's success rate on the family's \
         episodes (per seed), the mean over the seeds with the half-width of its Student-t 95 % \
         interval; each seed has maps, routes and noise of its own, and learned policies trained \
         with that seed. The tables of each seed, with µs/step, are in `seed-S/`.\n\n",
        report.seeds.len(),
        report.lfdnav_version,
        report.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(", ")
    );
    let cells = report.rows.iter().map(|r| {
        let cell = TableCell {
            family: &r.family,
            size: r.size,
            noise: r.noise.clone(),
            episodes: r.episodes,
            policy: &r.policy,
            teacher: r.teacher,
            features: r.features,
            trained_noise: r.trained_noise,
        };
        (cell, format!("{:.1} ± {:.1}", r.tr.mean, r.tr.half_width()))
    });
    md.push_str(&table_md("noise", cells.collect()));
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(policy: &str, tr: f64) -> RegimeRow {
        RegimeRow {
            family: "validation".into(),
            size: 53,
            sigma: 0.1,
            sonar_noise: None,
            policy: policy.into(),
            teacher: None,
            features: None,
            trained_noise: None,
            episodes: 80,
            tr,
            tp: None,
            us_per_step: Some(2.0 * tr),
            collisions: 0,
            loops: 0,
            step_limits: 0,
        }
    }

    fn report(rows: Vec<RegimeRow>) -> RegimesReport {
        RegimesReport { lfdnav_version: "0".into(), protocol: RegimesProtocol::default(), rows }
    }

    #[test]
    fn each_cell_is_summarised_over_the_seeds_and_laid_out() {
        let runs = [
            report(vec![row("belief", 90.0), row("x dagger", 80.0)]),
            report(vec![row("belief", 92.5), row("x dagger", 85.0)]),
            report(vec![row("belief", 95.0), row("x dagger", 90.0)]),
        ];
        let s = summarise(&runs, &[0, 1, 2]).unwrap();
        assert_eq!(s.rows.len(), 2);
        assert_eq!((s.rows[0].policy.as_str(), s.rows[0].tr.mean, s.rows[0].tr.n), ("belief", 92.5, 3));
        assert_eq!(s.rows[1].us_per_step, Some(170.0));
        let md = summary_md(&s, "lfdnav regimes --seeds 3");
        // 92.5 ∓ 4.3027 · 2.5 / √3 = 92.5 ∓ 6.2
        assert!(md.contains("| validation | 53 | 0.1 | 80 | 92.5 ± 6.2 | 85.0 ± 12.4 |"), "{md}");
        let short = [report(vec![row("belief", 90.0)]), report(vec![])];
        assert!(summarise(&short, &[0, 1]).unwrap_err().to_string().contains("missing"));
    }

    /// The committed `summary.md` of runs over seeds under `docs/` are what [`summary_md`]
    /// writes from the `summary.json` beside them, which is the summary of the seeds' own
    /// `seed-S/regimes.json` (`LFDNAV_UPDATE_DOCS=1` rewrites the tables).
    #[test]
    fn the_committed_summaries_are_what_their_seeds_give() {
        let docs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs");
        for dir in crate::experiments::regimes::tests::committed_runs(&docs, "summary.json") {
            let read = |p: std::path::PathBuf| {
                std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
            };
            let summary: RegimesSeedsReport = match serde_json::from_str(&read(dir.join("summary.json"))) {
                Ok(s) => s,
                Err(_) => continue, // another protocol's summary (`reproduce --seeds`)
            };
            let runs: Vec<RegimesReport> = summary
                .seeds
                .iter()
                .map(|s| serde_json::from_str(&read(dir.join(format!("seed-{s}/regimes.json")))).unwrap())
                .collect();
            assert_eq!(summarise(&runs, &summary.seeds).unwrap(), summary, "{}", dir.display());
            let old = read(dir.join("summary.md"));
            let command =
                old.split_once("Written by `").and_then(|(_, r)| r.split_once("` (lfdnav")).unwrap().0;
            let md = summary_md(&summary, command);
            if std::env::var_os("LFDNAV_UPDATE_DOCS").is_some() {
                std::fs::write(dir.join("summary.md"), &md).unwrap();
            } else {
                assert_eq!(md, old, "{}: run with LFDNAV_UPDATE_DOCS=1", dir.display());
            }
        }
    }
}
