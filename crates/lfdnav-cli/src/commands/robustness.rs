//! `lfdnav robustness`: TR of the behaviour-cloning and the DAgger model on the validation routes
//! under sonar noise (σ sweep, no slip) and actuation slip (p sweep, no noise).

use std::process::ExitCode;

use anyhow::{bail, Result};
use lfdnav_core::episode::{derive_seed, EpisodeConfig, EpisodeResult, Summary};
use lfdnav_ml::persist::Model;

use crate::args::RobustnessArgs;
use crate::evaluation::run_model;
use crate::output::{fmt_f, out, outln, print_json, write_atomic, Table};
use crate::plots::{lines, Series};
use crate::worlds::LoadedSet;

/// One grid point of one model.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Point {
    /// `bc` or `dagger`.
    pub model: String,
    /// Which sweep: `sigma` or `slip`.
    pub sweep: String,
    /// Sonar noise σ (fraction of range).
    pub sigma: f32,
    /// Slip probability.
    pub slip: f32,
    /// Episodes (routes × repeats).
    pub episodes: usize,
    /// TR %.
    pub tr: f64,
    /// Collisions.
    pub collisions: usize,
    /// Loops.
    pub loops: usize,
    /// Step limits.
    pub step_limits: usize,
}

/// Runs `lfdnav robustness`.
pub fn run(a: RobustnessArgs) -> Result<ExitCode> {
    if a.repeats == 0 {
        bail!("--repeats must be at least 1");
    }
    for &s in a.sigmas.iter().chain(&a.slips) {
        if !(0.0..=1.0).contains(&s) || !s.is_finite() {
            bail!("--sigmas and --slips take values in 0..=1, got {s}");
        }
    }
    let (bc, dagger, sonar) =
        super::dagger::load_or_train(a.models.as_deref(), &a.train, &a.world, a.seed, a.json)?;
    let val = LoadedSet::load(&a.train.maps.join("validation"), None, sonar)?;
    let models: [(&str, &Model); 2] = [("bc", &bc), ("dagger", &dagger)];
    let mut points = Vec::new();
    let grid: Vec<(&str, f32, f32)> = a
        .sigmas
        .iter()
        .map(|&s| ("sigma", s, 0.0))
        .chain(a.slips.iter().map(|&p| ("slip", 0.0, p)))
        .collect();
    for (name, m) in models {
        for &(sweep, sigma, slip) in &grid {
            let mut results: Vec<EpisodeResult> = Vec::new();
            for k in 0..a.repeats {
                let config = EpisodeConfig {
                    noise_sigma: Some(sigma),
                    slip,
                    seed: derive_seed(a.seed, k),
                    ..EpisodeConfig::default()
                };
                results.extend(run_model(&val, m, &config)?);
            }
            let s = Summary::from_results(&results);
            points.push(Point {
                model: name.into(),
                sweep: sweep.into(),
                sigma,
                slip,
                episodes: s.episodes,
                tr: s.tr,
                collisions: s.collisions,
                loops: s.loops,
                step_limits: s.step_limits,
            });
        }
    }
    let mut csv = String::from("model,sweep,sigma,slip,episodes,tr,collisions,loops,step_limits\n");
    for p in &points {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            p.model, p.sweep, p.sigma, p.slip, p.episodes, p.tr, p.collisions, p.loops, p.step_limits
        ));
    }
    write_atomic(&a.out.join("robustness.csv"), |w| Ok(w.write_all(csv.as_bytes())?))?;
    for (sweep, label, xs) in [
        ("sigma", "sonar noise σ (fraction of range)", &a.sigmas),
        ("slip", "actuation slip probability p", &a.slips),
    ] {
        let xs: Vec<f64> = xs.iter().map(|&x| x as f64).collect();
        let series: Vec<Series> = models
            .iter()
            .map(|(name, _)| Series {
                name: if *name == "bc" { "behaviour cloning".into() } else { "DAgger".into() },
                values: points
                    .iter()
                    .filter(|p| p.model == *name && p.sweep == sweep)
                    .map(|p| p.tr)
                    .collect(),
            })
            .collect();
        lines(
            &a.out.join(format!("robustness_{sweep}.png")),
            &format!("TR on the validation routes against {sweep}"),
            label,
            "TR %",
            &xs,
            &series,
        )?;
    }
    if a.json {
        print_json(&serde_json::json!({ "seed": a.seed, "sonar_range": sonar.max_range, "points": points }))?;
    } else {
        outln!(
            "{} validation routes × {} repeat(s), sonar range {}",
            val.set.routes().len(),
            a.repeats,
            sonar.max_range
        );
        let mut t = Table::new(["model", "sigma", "slip", "TR %", "collision", "loop", "step limit"]);
        for p in &points {
            t.row([
                p.model.clone(),
                p.sigma.to_string(),
                p.slip.to_string(),
                fmt_f(p.tr, 2),
                p.collisions.to_string(),
                p.loops.to_string(),
                p.step_limits.to_string(),
            ]);
        }
        out!("{}", t.render());
        outln!("wrote {}/{{robustness.csv,robustness_sigma.png,robustness_slip.png}}", a.out.display());
    }
    Ok(ExitCode::SUCCESS)
}
