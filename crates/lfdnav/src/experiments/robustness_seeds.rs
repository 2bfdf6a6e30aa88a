//! `lfdnav robustness --seeds`: the sweep once per seed — the noise and slip reseeded, and the
//! models those trained with that seed — and a summary over the seeds: every grid point's TR
//! for every model as a mean with its Student-t 95 % interval.
//!
//! A `models` folder holding `seed-S/` folders (what `lfdnav dagger --seed S --out DIR/seed-S`
//! writes) gives seed `S` the models of `DIR/seed-S`; a folder without them gives every seed the
//! same models, so only the noise and slip vary; no folder trains the models once per seed
//! ([`crate::experiments::regimes_seeds::seed_folder`]).

use serde::{Deserialize, Serialize};

use crate::error::{bad_setting, Result};
use crate::experiments::regimes_seeds::seed_folder;
use crate::experiments::robustness::{robustness, Point, RobustnessProtocol, RobustnessReport};
use crate::experiments::stats::{rate_over_seeds, SeedInterval};
use crate::experiments::{Progress, SeedsRun};
use lfdnav_core::SonarNoise;

/// One grid point of one model over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustnessSeedsRow {
    /// The model or planner (as [`Point::model`]).
    pub model: String,
    /// Which sweep (as [`Point::sweep`]).
    pub sweep: String,
    /// Sonar noise σ (fraction of range).
    pub sigma: f32,
    /// Slip probability.
    pub slip: f32,
    /// Sonar dropout probability.
    pub dropout: f32,
    /// The sonar noise model of a point of the `noise` sweep.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sonar_noise: Option<SonarNoise>,
    /// The sonar noise the model was trained under (the first seed's; `None` for the planners
    /// and for models trained clean).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trained_noise: Option<SonarNoise>,
    /// Episodes per seed.
    pub episodes: usize,
    /// Success rate over the seeds, percent (its interval clipped to 0..=100).
    pub tr: SeedInterval,
    /// Microseconds per step, the mean over the seeds.
    pub us_per_step: Option<f64>,
}

/// What `lfdnav robustness --seeds` writes as `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustnessSeedsReport {
    /// The version of lfdnav that ran.
    pub lfdnav_version: String,
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// Validation routes per repeat.
    pub routes: usize,
    /// Every grid point of every model, in the order of the first seed's report.
    pub rows: Vec<RobustnessSeedsRow>,
}

/// Runs the sweep once per seed of `seeds`: seed `S` with `train.seed = S` and, when `models`
/// holds per-seed folders, the models of `models/seed-S`. Every seed's folder is checked before
/// the first runs. Errors naming `seeds` when there are none.
pub fn robustness_per_seed(
    p: &RobustnessProtocol,
    seeds: &[u64],
    progress: &dyn Progress,
) -> Result<Vec<RobustnessReport>> {
    if seeds.is_empty() {
        bad_setting!("seeds", "give at least one seed");
    }
    let protocols: Vec<RobustnessProtocol> = seeds
        .iter()
        .map(|&seed| {
            let models = match &p.models {
                None => None,
                Some(dir) => Some(seed_folder(dir, seed)?.unwrap_or_else(|| dir.clone())),
            };
            let mut q = RobustnessProtocol { models, ..p.clone() };
            q.train.seed = seed;
            Ok(q)
        })
        .collect::<Result<_>>()?;
    protocols.iter().map(|q| robustness(q, progress)).collect()
}

/// [`robustness_per_seed`], then [`summarise`]: what `lfdnav robustness --seeds` and Python's
/// `lfdnav.robustness_seeds` run.
pub fn robustness_seeds(
    p: &RobustnessProtocol,
    seeds: &[u64],
    progress: &dyn Progress,
) -> Result<SeedsRun<RobustnessReport, RobustnessSeedsReport>> {
    let runs = robustness_per_seed(p, seeds, progress)?;
    Ok(SeedsRun { summary: summarise(&runs, seeds)?, runs })
}

/// The key of a grid point across seeds.
fn key(p: &Point) -> (String, String, u32, u32, u32, Option<String>) {
    let noise = p.sonar_noise.map(|m| m.to_string());
    (p.model.clone(), p.sweep.clone(), p.sigma.to_bits(), p.slip.to_bits(), p.dropout.to_bits(), noise)
}

/// The summary of the per-seed reports `runs` (of seeds `seeds`, the same grid in each). Errors
/// when a point of the first run is missing from another.
///
/// ```
/// use lfdnav::experiments::robustness::{Point, RobustnessReport};
/// use lfdnav::experiments::robustness_seeds::summarise;
/// let point = |tr| Point { model: "belief".into(), sweep: "sigma".into(), sigma: 0.1, slip: 0.0,
///     dropout: 0.0, sonar_noise: None, trained_noise: None, episodes: 80, tr, collisions: 0,
///     loops: 0, step_limits: 0, us_per_step: Some(2.0) };
/// let run = |tr| RobustnessReport { seed: 0, sonar_range: 10.0, features: Default::default(),
///     teacher: Default::default(), routes: 80, points: vec![point(tr)] };
/// let s = summarise(&[run(90.0), run(95.0)], &[0, 1])?;
/// assert_eq!((s.rows[0].tr.mean, s.rows[0].tr.n), (92.5, 2));
/// assert!(summarise(&[run(90.0), RobustnessReport { points: vec![], ..run(95.0) }], &[0, 1]).is_err());
/// # Ok::<(), lfdnav::Error>(())
/// ```
pub fn summarise(runs: &[RobustnessReport], seeds: &[u64]) -> Result<RobustnessSeedsReport> {
    let Some(first) = runs.first() else {
        bad_setting!("seeds", "no run to summarise");
    };
    let mut rows = Vec::with_capacity(first.points.len());
    for point in &first.points {
        let k = key(point);
        let cells: Vec<&Point> =
            runs.iter().filter_map(|run| run.points.iter().find(|q| key(q) == k)).collect();
        if cells.len() != runs.len() {
            bad_setting!(
                "seeds",
                "the point {} {} (σ {}, slip {}, dropout {}) is missing from a seed's run",
                point.model,
                point.sweep,
                point.sigma,
                point.slip,
                point.dropout
            );
        }
        let tr: Vec<f64> = cells.iter().map(|q| q.tr).collect();
        let us: Vec<Option<f64>> = cells.iter().map(|q| q.us_per_step).collect();
        let (tr, us_per_step) = rate_over_seeds(&tr, &us);
        rows.push(RobustnessSeedsRow {
            model: point.model.clone(),
            sweep: point.sweep.clone(),
            sigma: point.sigma,
            slip: point.slip,
            dropout: point.dropout,
            sonar_noise: point.sonar_noise,
            trained_noise: point.trained_noise,
            episodes: point.episodes,
            tr,
            us_per_step,
        });
    }
    Ok(RobustnessSeedsReport {
        lfdnav_version: env!("CARGO_PKG_VERSION").into(),
        seeds: seeds.to_vec(),
        routes: first.routes,
        rows,
    })
}

/// The label of a row's grid point: `clean`, `σ 0.05`, `slip 0.1`, `dropout 0.2` or the noise
/// model's text.
fn point_label(r: &RobustnessSeedsRow) -> String {
    if let Some(m) = r.sonar_noise {
        return format!("`{m}`");
    }
    match (r.sigma, r.slip, r.dropout) {
        (s, _, _) if s > 0.0 => format!("σ {s}"),
        (_, p, _) if p > 0.0 => format!("slip {p}"),
        (_, _, d) if d > 0.0 => format!("dropout {d}"),
        _ => "clean".into(),
    }
}

/// `summary.md`: one row per grid point (the clean point once), one column per model, each cell
/// `TR ± half-width` over the seeds (the 95 % interval's half-width; the interval itself is in
/// `summary.json`), with the command that made it.
pub fn summary_md(report: &RobustnessSeedsReport, command: &str) -> String {
    let mut md = format!(
        "# Robustness over {} seeds: TR % ± the 95 % interval's half-width\n\nWritten by `{command}` \
         (lfdnav {}), seeds {}. Each cell is the model's success rate on the {} validation routes \
         (per seed) at one grid point, the mean over the seeds with the half-width of its \
         Student-t 95 % interval; each seed has noise and slip of its own, and models trained with \
         that seed. Each seed's points, with collisions, loops, step limits and µs/step, are in \
         `seed-S/robustness.csv`.\n\n",
        report.seeds.len(),
        report.lfdnav_version,
        report.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(", "),
        report.routes
    );
    let mut models: Vec<&str> = Vec::new();
    let mut points: Vec<String> = Vec::new();
    for r in &report.rows {
        if !models.contains(&r.model.as_str()) {
            models.push(&r.model);
        }
        let label = point_label(r);
        if !points.contains(&label) {
            points.push(label);
        }
    }
    md.push_str(&format!("| point | {} |\n|---|{}\n", models.join(" | "), "---:|".repeat(models.len())));
    for label in &points {
        let cells: Vec<String> = models
            .iter()
            .map(|m| {
                report
                    .rows
                    .iter()
                    .find(|r| r.model == *m && point_label(r) == *label)
                    .map_or("-".into(), |r| format!("{:.1} ± {:.1}", r.tr.mean, r.tr.half_width()))
            })
            .collect();
        md.push_str(&format!("| {label} | {} |\n", cells.join(" | ")));
    }
    md
}
