//! `lfdnav robustness`: TR of the behaviour-cloning and the DAgger model, and of the sensor-only
//! baselines (Bug2, the replanner on the sensed map) beside them, on the validation routes under
//! sonar noise (a σ sweep), actuation slip (a p sweep) and sonar dropout (a reading lost with
//! probability p reads as the full range), one disturbance at a time. A planner that trusts
//! every reading may break where a reactive policy does not: the sweep measures it.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::error::{bad_setting, Result};
use crate::evaluation::{run_baseline, run_model_on, us_per_step};
use crate::experiments::dagger::{load_or_train, DaggerProtocol};
use crate::experiments::{is_point_robot, load_set, Progress};
use crate::shipped::ShippedSet;
use lfdnav_core::baseline::Baseline;
use lfdnav_core::episode::{derive_seed, EpisodeConfig, EpisodeResult, Summary};
use lfdnav_core::SonarNoise;
use lfdnav_ml::persist::Model;

/// `lfdnav robustness`'s configuration (field names and defaults those of its flags; with the
/// `clap` feature it derives `clap::Args`, the training settings flattened).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
#[cfg_attr(feature = "clap", command(mut_arg("rollout_noise", |a| a.long("rollout-noise"))))]
#[serde(default, deny_unknown_fields)]
pub struct RobustnessProtocol {
    /// Use `bc.json` and `model.json` from this `lfdnav dagger --out` folder instead of training.
    #[cfg_attr(feature = "clap", arg(long, help = crate::run::settings::help::DAGGER_FOLDER))]
    pub models: Option<PathBuf>,
    /// How the two models are trained when no `models` folder is given; its maps, sonar range
    /// and seed are the sweep's too.
    #[cfg_attr(feature = "clap", command(flatten))]
    pub train: DaggerProtocol,
    /// Sonar noise σ values (fraction of the range), each in `[0, 1]`.
    #[cfg_attr(feature = "clap", arg(long, value_delimiter = ',', default_values_t = RobustnessProtocol::default().sigmas,
        help = "Sonar noise σ values (fraction of the range), comma-separated"))]
    pub sigmas: Vec<f32>,
    /// Actuation slip probabilities, each in `[0, 1]`.
    #[cfg_attr(feature = "clap", arg(long, value_delimiter = ',', default_values_t = RobustnessProtocol::default().slips,
        help = "Actuation slip probabilities, comma-separated"))]
    pub slips: Vec<f32>,
    /// Sonar dropout probabilities (a reading lost reads as the full range), each in `[0, 1]`.
    #[cfg_attr(feature = "clap", arg(long, value_delimiter = ',', default_values_t = RobustnessProtocol::default().dropouts,
        help = "Sonar dropout probabilities, comma-separated: each reading is lost with probability p and reads as the full range"))]
    pub dropouts: Vec<f32>,
    /// Sonar noise models measured beside the `sigmas` ([`lfdnav_core::SonarNoise`]: a preset or
    /// `key=value` pairs), each a row of its own.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "sonar-noise",
            value_name = "MODEL",
            help = "Sonar noise models measured beside the `--sigmas`: a preset (clean, indoor, harsh) or key=value pairs (docs/sonar-noise.md). Repeatable"
        )
    )]
    pub sonar_noise: Vec<SonarNoise>,
    /// Episode seeds per grid point (each runs all validation routes).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = RobustnessProtocol::default().repeats,
        help = "Episode seeds per grid point (each runs all validation routes)"))]
    pub repeats: u64,
}

impl Default for RobustnessProtocol {
    fn default() -> Self {
        RobustnessProtocol {
            models: None,
            sigmas: vec![0.0, 0.05, 0.1, 0.2],
            slips: vec![0.0, 0.05, 0.1, 0.2],
            dropouts: vec![0.0, 0.05, 0.1, 0.2],
            sonar_noise: Vec::new(),
            repeats: 1,
            train: DaggerProtocol::default(),
        }
    }
}

/// One grid point of one model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// `bc`, `dagger`, or a baseline: `bug2`, `replan`.
    pub model: String,
    /// Which sweep: `sigma`, `slip` or `dropout`.
    pub sweep: String,
    /// Sonar noise σ (fraction of range).
    pub sigma: f32,
    /// Slip probability.
    pub slip: f32,
    /// Sonar dropout probability.
    #[serde(default)]
    pub dropout: f32,
    /// The sonar noise model of a point of the `noise` sweep (its text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sonar_noise: Option<SonarNoise>,
    /// The sonar noise the model was trained under (`bc`, `dagger`: as trained here, or as
    /// their files under `models` record it; `None` for the baselines and for models trained
    /// clean). The sweep measures the models at every noise level on purpose, so a point under
    /// another noise than the model's own is a point, not an error; this says which those are.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trained_noise: Option<SonarNoise>,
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
    /// Microseconds per step over the point's episodes.
    #[serde(default)]
    pub us_per_step: Option<f64>,
}

/// What `lfdnav robustness --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustnessReport {
    /// The seed.
    pub seed: u64,
    /// The sonar range of the models.
    pub sonar_range: f32,
    /// The feature set the models read.
    pub features: lfdnav_core::memory::FeatureSet,
    /// Who labelled the states they learned from.
    pub teacher: lfdnav_core::teacher::Teacher,
    /// Validation routes per repeat.
    pub routes: usize,
    /// Every grid point: `bc`, `dagger`, `bug2`, then `replan` (the baselines only for the point
    /// robot); for each the σ sweep, the slip sweep, then the dropout sweep.
    pub points: Vec<Point>,
}

/// What drives the episodes of a grid point: a model, or a baseline that needs none.
enum Driver<'a> {
    Model(&'a Model),
    Baseline(Baseline),
}

/// Runs the sweep: every grid point (each σ without slip or dropout, each slip probability
/// without noise or dropout, each dropout probability without noise or slip) for the two models
/// and the sensor-only baselines Bug2 and the replanner, under the same episode seeds.
pub fn robustness(p: &RobustnessProtocol, progress: &dyn Progress) -> Result<RobustnessReport> {
    if p.repeats == 0 {
        bad_setting!("repeats", "must be at least 1");
    }
    let repeats = usize::try_from(p.repeats).unwrap_or(usize::MAX);
    crate::run::limits::check_count("repeats", repeats, crate::run::limits::MAX_REPEATS)?;
    for (name, values) in [("sigmas", &p.sigmas), ("slips", &p.slips), ("dropouts", &p.dropouts)] {
        if let Some(s) = values.iter().find(|s| !(0.0..=1.0).contains(*s)) {
            bad_setting!(name, "take values in 0..=1, got {s}");
        }
    }
    for m in &p.sonar_noise {
        crate::run::settings::check_sonar_noise("sonar_noise", m)?;
    }
    let train = p.train.check()?;
    let pair = load_or_train(p.models.as_deref(), &train, progress)?;
    let val = load_set(p.train.maps.as_deref(), ShippedSet::Validation, pair.sonar, &p.train.map_options())?;
    let mut drivers: Vec<(&str, Driver<'_>)> =
        vec![("bc", Driver::Model(&pair.behaviour_cloning)), ("dagger", Driver::Model(&pair.dagger))];
    // The baselines plan for the point robot the sonars measure: maps for a robot radius run
    // the models alone.
    if is_point_robot(&val) {
        drivers.push(("bug2", Driver::Baseline(Baseline::Bug2)));
        drivers.push(("replan", Driver::Baseline(Baseline::Replan)));
        drivers.push(("belief", Driver::Baseline(Baseline::Belief)));
    }
    let grid: Vec<(&str, f32, f32, f32, Option<SonarNoise>)> = p
        .sigmas
        .iter()
        .map(|&s| ("sigma", s, 0.0, 0.0, None))
        .chain(p.slips.iter().map(|&q| ("slip", 0.0, q, 0.0, None)))
        .chain(p.dropouts.iter().map(|&d| ("dropout", 0.0, 0.0, d, None)))
        .chain(p.sonar_noise.iter().map(|&m| ("noise", 0.0, 0.0, 0.0, Some(m))))
        .collect();
    progress.stage("grid points", (drivers.len() * grid.len()) as u64);
    let mut points = Vec::new();
    for (name, driver) in &drivers {
        for &(sweep, sigma, slip, dropout, model) in &grid {
            let mut results: Vec<EpisodeResult> = Vec::new();
            for k in 0..p.repeats {
                let config = EpisodeConfig {
                    noise_sigma: Some(sigma),
                    slip,
                    dropout,
                    sonar_noise: model.unwrap_or(SonarNoise::CLEAN),
                    seed: derive_seed(p.train.seed, k),
                    ..EpisodeConfig::default()
                };
                results.extend(match driver {
                    Driver::Model(m) => run_model_on(&val, *m, pair.features, &config)?,
                    Driver::Baseline(b) => run_baseline(&val, *b, &config)?,
                });
            }
            let s = Summary::from_results(&results);
            points.push(Point {
                model: name.to_string(),
                sweep: sweep.into(),
                sigma,
                slip,
                dropout,
                sonar_noise: model,
                trained_noise: match driver {
                    Driver::Model(_) => pair.noise.filter(|n| !n.is_clean()),
                    Driver::Baseline(_) => None,
                },
                episodes: s.episodes,
                tr: s.tr,
                collisions: s.collisions,
                loops: s.loops,
                step_limits: s.step_limits,
                us_per_step: us_per_step(&results),
            });
            progress.advance();
        }
    }
    progress.finish();
    Ok(RobustnessReport {
        seed: p.train.seed,
        sonar_range: pair.sonar.max_range,
        features: pair.features,
        teacher: p.train.teacher,
        routes: val.n_routes(),
        points,
    })
}

/// `robustness.csv`: one line per point.
pub fn points_csv(points: &[Point]) -> String {
    let models = points.iter().any(|p| p.sonar_noise.is_some());
    let mut csv =
        String::from("model,sweep,sigma,slip,dropout,episodes,tr,collisions,loops,step_limits,us_per_step");
    csv.push_str(if models { ",sonar_noise\n" } else { "\n" });
    for p in points {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}",
            p.model,
            p.sweep,
            p.sigma,
            p.slip,
            p.dropout,
            p.episodes,
            p.tr,
            p.collisions,
            p.loops,
            p.step_limits,
            p.us_per_step.map_or(String::new(), |v| format!("{v:.3}"))
        ));
        if models {
            csv.push_str(&format!(",\"{}\"", p.sonar_noise.map_or(String::new(), |m| m.to_string())));
        }
        csv.push('\n');
    }
    csv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_noise_model_is_refused_naming_sonar_noise_before_any_work() {
        let bad = lfdnav_core::SonarNoise { max: 0.6, rand: 0.6, ..lfdnav_core::SonarNoise::CLEAN };
        let p = RobustnessProtocol {
            sonar_noise: vec![lfdnav_core::SonarNoise::INDOOR, bad],
            ..Default::default()
        };
        let e = robustness(&p, &crate::experiments::NoProgress).unwrap_err().to_string();
        assert!(e.starts_with("sonar_noise "), "{e}");
        let t = DaggerProtocol {
            rollout_sigma: 0.1,
            sonar_noise: lfdnav_core::SonarNoise::INDOOR,
            ..Default::default()
        };
        let e = t.check().unwrap_err().to_string();
        assert!(e.starts_with("sonar_noise ") && e.contains("rollout_sigma"), "{e}");
        let t = DaggerProtocol { sonar_noise: bad, ..Default::default() };
        assert!(t.check().unwrap_err().to_string().starts_with("sonar_noise "));
        let e =
            serde_json::from_str::<DaggerProtocol>(r#"{"sonar_noise": "foggy"}"#).unwrap_err().to_string();
        assert!(e.contains("foggy"), "{e}");
    }

    #[test]
    fn grid_values_outside_0_1_are_refused_before_any_work() {
        for (p, name) in [
            (RobustnessProtocol { dropouts: vec![0.1, 1.5], ..Default::default() }, "dropouts"),
            (RobustnessProtocol { sigmas: vec![-0.1], ..Default::default() }, "sigmas"),
            (RobustnessProtocol { slips: vec![f32::NAN], ..Default::default() }, "slips"),
        ] {
            let e = robustness(&p, &crate::experiments::NoProgress).unwrap_err().to_string();
            assert!(e.starts_with(&format!("{name} take values in 0..=1")), "{e}");
        }
    }
}
