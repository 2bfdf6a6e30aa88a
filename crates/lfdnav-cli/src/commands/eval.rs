//! `lfdnav eval`: every route of a map set with each model (or a baseline, `--policy`), TR/TE/TP
//! per model and the expert's.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use lfdnav::core::episode::{EpisodeConfig, EpisodeResult};
use lfdnav::core::render::{write_render_png, RenderOptions, Trajectory, EXPERT_COLOUR, POLICY_COLOUR};
use lfdnav::core::resample::{factor_between, fine_cell};
use lfdnav::core::robotmap::RobotMap;

use crate::args::EvalArgs;
use lfdnav::evaluation::{
    evaluation_record, model_identity, run_baseline, run_expert, run_model_on, run_model_sampled_on, scores,
};
use lfdnav::loaded::LoadedSet;
use lfdnav::model_file::load_policy_model;
use lfdnav::model_needs::{check_trained_noise, sonar_for};
use lfdnav::policy::ActionSampling;
use lfdnav::report::{ModelRecord, Scores};
use lfdnav::shipped::ShippedSet;

use crate::config::{map_options, map_set};
use crate::output::{fmt_f, out, outln, print_json, Table};

/// The model files named by `path`: the file itself, or every `*.json` in the folder, sorted.
pub fn model_files(path: &Path) -> Result<Vec<PathBuf>> {
    if path.is_dir() {
        let mut files: Vec<PathBuf> = std::fs::read_dir(path)
            .with_context(|| format!("cannot list {}", path.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "json") && p.is_file())
            .collect();
        files.sort();
        if files.is_empty() {
            bail!("{}: no model files (*.json) in this folder", path.display());
        }
        Ok(files)
    } else if path.exists() {
        Ok(vec![path.to_path_buf()])
    } else {
        bail!("{}: no such model file or folder", path.display())
    }
}

/// Name, kind and members for a model file ([`model_identity`] of its stem).
fn describe(path: &Path, model: &lfdnav::ml::persist::Model) -> (String, String, Vec<String>) {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    model_identity(Some(model), &stem)
}

/// The label each model's renders carry, in their legend and file names: the paper's name with
/// its vote kind (`hard RF-ADA` and `soft RF-ADA` are two models), and the model file's stem
/// after it where two files would still share one, so that no render replaces another.
fn render_labels(files: &[PathBuf], identities: &[(String, String, Vec<String>)]) -> Vec<String> {
    let label = |(name, kind, _): &(String, String, Vec<String>)| match kind.as_str() {
        "hard" | "soft" => format!("{kind} {name}"),
        _ => name.clone(),
    };
    let first: Vec<String> = identities.iter().map(label).collect();
    first
        .iter()
        .zip(files)
        .map(|(l, f)| {
            if first.iter().filter(|o| *o == l).count() > 1 {
                let stem = f.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                format!("{l} ({stem})")
            } else {
                l.clone()
            }
        })
        .collect()
}

/// The expert's line in a render's legend: what it knows, beside the policy's sensors.
const EXPERT_LABEL: &str = "expert (A* on the true map)";

/// Writes one PNG per episode: the policy's trajectory and the expert's, on the evaluated map
/// and, with `fine`, also on the fine map it was coarsened from.
fn render(
    dir: &Path,
    model_name: &str,
    set: &LoadedSet,
    results: &[EpisodeResult],
    expert: &[EpisodeResult],
    fine: Option<&RobotMap>,
) -> Result<()> {
    let safe: String =
        model_name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
    for (i, (r, e)) in results.iter().zip(expert).enumerate() {
        let route = set.set.routes()[i].route;
        let grid = set.worlds[set.set.routes()[i].map].obstacles();
        let map = set.map_name(i);
        let stem = Path::new(map).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let path = dir.join(format!("{safe}_{i:03}_{stem}.png"));
        let cells = |r: &EpisodeResult| r.trajectory.iter().map(|p| p.cell).collect::<Vec<_>>();
        let label = format!("{model_name}: {}", r.outcome.name());
        let opts = RenderOptions { title: Some(map.to_string()), ..RenderOptions::default() };
        write_render_png(
            &path,
            grid,
            &[
                Trajectory::new(cells(e), EXPERT_COLOUR, EXPERT_LABEL).dashed(),
                Trajectory::new(cells(r), POLICY_COLOUR, label),
            ],
            Some(route.start),
            Some(route.goal),
            &opts,
        )?;
        if let Some(fine) = fine {
            let coarse_frame = set.set.maps()[set.set.routes()[i].map].frame;
            let (Some(cf), Some(ff)) = (coarse_frame.as_ref(), fine.frame.as_ref()) else {
                bail!("--render-on needs maps with a resolution ({map} has none)");
            };
            let k = factor_between(cf, ff).with_context(|| format!("--render-on: map {map}"))?;
            let h = fine.map.height();
            let up = |cells: Vec<lfdnav::core::Cell>| {
                cells.into_iter().map(|c| fine_cell(c, h, k)).collect::<Vec<_>>()
            };
            write_render_png(
                dir.join(format!("{safe}_{i:03}_{stem}_fine.png")),
                &fine.map,
                &[
                    Trajectory::new(up(cells(e)), EXPERT_COLOUR, EXPERT_LABEL).dashed(),
                    Trajectory::new(
                        up(cells(r)),
                        POLICY_COLOUR,
                        format!("{model_name}: {}", r.outcome.name()),
                    ),
                ],
                Some(fine_cell(route.start, h, k)),
                Some(fine_cell(route.goal, h, k)),
                &RenderOptions { scale: 2, title: opts.title.clone(), ..RenderOptions::default() },
            )?;
        }
    }
    Ok(())
}

/// One row of `eval`: a model's record, with the file it was read from and the feature set it
/// reads (a baseline has neither), so that two models of one name are told apart.
#[derive(Debug, serde::Serialize)]
pub struct EvalRow {
    /// The model file, as named on the command line (inside the `--model` folder).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// The feature set the model reads (its file's record, or what its width implies).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub features: Option<String>,
    /// The scores.
    #[serde(flatten)]
    pub record: ModelRecord,
}

/// Prints a TR/TE/TP table of `rows` (after the expert's row), each named by its file and
/// feature set.
pub fn print_table(expert: &Scores, rows: &[EvalRow]) -> Result<()> {
    let mut t = Table::new([
        "file",
        "model",
        "kind",
        "features",
        "TR %",
        "TE s",
        "TP",
        "success",
        "collision",
        "loop",
        "step limit",
    ]);
    t.row([
        "-".to_string(),
        "expert".to_string(),
        "A*".to_string(),
        "true map".to_string(),
        fmt_f(expert.tr, 2),
        expert.te_s.map(|v| format!("{v:.5}")).unwrap_or("-".into()),
        expert.tp.map(|v| format!("{v:.2}")).unwrap_or("-".into()),
    ]);
    for row in rows {
        let r = &row.record;
        t.row([
            row.file.clone().unwrap_or_else(|| "-".into()),
            r.name.clone(),
            r.kind.clone(),
            row.features.clone().unwrap_or_else(|| "sonars".into()),
            fmt_f(r.tr, 2),
            r.te_s.map(|v| format!("{v:.5}")).unwrap_or("-".into()),
            r.tp.map(|v| format!("{v:.2}")).unwrap_or("-".into()),
            r.outcomes.success.to_string(),
            r.outcomes.collision.to_string(),
            r.outcomes.loops.to_string(),
            r.outcomes.step_limit.to_string(),
        ]);
    }
    out!("{}", t.render());
    Ok(())
}

/// Runs `lfdnav eval`.
pub fn run(a: EvalArgs) -> Result<ExitCode> {
    lfdnav::run::settings::check_sonar_noise("sonar_noise", &a.sonar_noise)?;
    if let Some(r) = &a.render {
        crate::guard::check_dir_out("--render", r)?;
        let mut inputs = vec![("--model", a.model.as_path())];
        inputs.extend(a.maps.as_deref().map(|m| ("--maps", m)));
        inputs.extend(a.render_on.as_deref().map(|m| ("--render-on", m)));
        crate::guard::refuse_replacing_inputs("--render", r, &inputs)?;
    }
    // The renders are written beside --render and swapped in whole at the end.
    let stage = a.render.as_deref().map(lfdnav::core::io::atomic::Staging::new).transpose()?;
    let sampling = a.sample_temperature.map(|t| ActionSampling::new(t, a.sample_floor)).transpose()?;
    let files = if a.policy.is_some() { vec![] } else { model_files(&a.model)? };
    let (mut models, mut needs, mut recorded, mut unrecorded, mut noise) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for f in &files {
        let p = load_policy_model(f)?;
        models.push(p.model);
        needs.push((f.as_path(), p.needs));
        noise.push((f.as_path(), p.needs, p.recorded));
        if p.recorded {
            recorded.push((f.as_path(), p.needs));
        } else {
            unrecorded.push(f.display().to_string());
        }
    }
    // The sonar range the models were trained with (a `--sonar-range` may only repeat it); a
    // file that records none (XGBoost's own JSON, an older file) is driven with the range asked
    // for, else the default, and says so.
    let sonar = sonar_for(&recorded, a.world.sonar_range)?;
    // A model is driven under the noise it was trained under unless --allow-noise-mismatch says
    // otherwise (checked before any episode).
    check_trained_noise(&noise, a.sonar_noise, a.allow_noise_mismatch)?;
    if !unrecorded.is_empty() && a.world.sonar_range.is_none() {
        eprintln!(
            "lfdnav: {} {} no sonar range: the default {} cells is assumed (give another with --sonar-range)",
            unrecorded.join(", "),
            if unrecorded.len() == 1 { "records" } else { "record" },
            sonar.max_range
        );
    }
    let set = map_set(
        a.maps.as_deref(),
        a.routes.as_deref(),
        ShippedSet::Validation,
        sonar,
        &map_options(&a.robot),
    )?;
    let fine = match &a.render_on {
        Some(p) => Some(RobotMap::load(p, &map_options(&a.robot))?),
        None => None,
    };
    let config = EpisodeConfig {
        seed: a.seed,
        sonar_noise: a.sonar_noise,
        goal_sight: a.goal_sight,
        ..EpisodeConfig::default()
    };
    let expert = run_expert(&set, &config)?;
    let identities: Vec<_> = files.iter().zip(&models).map(|(f, m)| describe(f, m)).collect();
    let labels = render_labels(&files, &identities);
    let record =
        |(name, kind, members): (String, String, Vec<String>), label: &str, results: Vec<EpisodeResult>| {
            if let Some(stage) = &stage {
                render(stage.path(), label, &set, &results, &expert, fine.as_ref())?;
            }
            anyhow::Ok(evaluation_record(&set, name, &kind, members, &results))
        };
    let mut records = Vec::new();
    if let Some(b) = a.policy {
        let results = run_baseline(&set, b, &config)?;
        let record = record((b.to_string(), "baseline".into(), vec![]), &b.to_string(), results)?;
        records.push(EvalRow { file: None, features: None, record });
    }
    let pb = crate::progress::bar(models.len() as u64, "models", false);
    for (((m, identity), label), (file, need)) in models.iter().zip(identities).zip(&labels).zip(&needs) {
        // The feature set its file records (or its width implies, for an older file).
        let results = match sampling {
            Some(s) => run_model_sampled_on(&set, m, need.features, &config, s)?,
            None => run_model_on(&set, m, need.features, &config)?,
        };
        records.push(EvalRow {
            file: Some(file.display().to_string()),
            features: Some(need.features.name().to_string()),
            record: record(identity, label, results)?,
        });
        pb.inc(1);
    }
    pb.finish_and_clear();
    if let Some(stage) = stage {
        stage.commit()?;
    }
    let expert_scores = scores(&expert);
    if a.json {
        print_json(&serde_json::json!({
            "lfdnav_version": env!("CARGO_PKG_VERSION"), "seed": a.seed, "episodes": set.set.routes().len(),
            "sonar_range": sonar.max_range, "sonar_noise": a.sonar_noise,
            "sample_temperature": a.sample_temperature, "sample_floor": sampling.map(|s| s.floor),
            "expert": expert_scores, "models": records,
        }))?;
    } else {
        let how = sampling
            .map(|s| {
                format!(" (actions drawn: temperature {}, floor {}, seed {})", s.temperature, s.floor, a.seed)
            })
            .unwrap_or_default();
        let maps = a.maps.as_ref().map_or("the shipped validation maps".into(), |m| m.display().to_string());
        let noise =
            if a.sonar_noise.is_clean() { String::new() } else { format!(", sonar noise {}", a.sonar_noise) };
        outln!(
            "{} episodes on {maps}, sonar range {} cells{noise}{how}",
            set.set.routes().len(),
            sonar.max_range
        );
        print_table(&expert_scores, &records)?;
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use clap::Parser;
    use lfdnav::core::baseline::Baseline;

    use crate::args::{Cli, Command};

    fn parse(args: &[&str]) -> Result<Option<Baseline>, clap::Error> {
        let cli = Cli::try_parse_from([&["lfdnav", "eval"], args].concat())?;
        match cli.command {
            Command::Eval(a) => Ok(a.policy),
            other => panic!("parsed as {other:?}"),
        }
    }

    #[test]
    fn policy_flag() {
        assert_eq!(parse(&[]).unwrap(), None);
        assert_eq!(parse(&["--policy", "bug2"]).unwrap(), Some(Baseline::Bug2));
        assert_eq!(parse(&["--policy", "replan", "--render", "r"]).unwrap(), Some(Baseline::Replan));
        assert_eq!(parse(&["--policy", "expert"]).unwrap(), Some(Baseline::Expert));
        for bad in [
            &["--policy", "bug3"][..],
            &["--policy", "bug2", "--model", "m.json"],
            &["--policy", "bug2", "--sample-temperature", "1"],
        ] {
            assert!(parse(bad).is_err(), "{bad:?}");
        }
    }

    /// `eval --model m.json` with `extra` flags, the model trained under `noise`.
    fn eval_model_trained_under(noise: lfdnav::core::SonarNoise, extra: &[&str]) -> anyhow::Result<()> {
        use lfdnav::prelude::*;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.json");
        let data = Dataset::new(vec![1.0; 22], 11, vec![0, 3], 8).unwrap();
        let model = fit_base(
            LearnerKind::RandomForest,
            &data,
            &HyperParams::parse(&["n_estimators=1".into()]).unwrap(),
            0,
        )
        .unwrap();
        let needs = lfdnav::model_needs::ModelNeeds::new(&SonarConfig::default(), FeatureSet::Paper)
            .trained_under(noise);
        lfdnav::model_file::save_policy_model(&model, &needs, &path).unwrap();
        let model_arg = path.display().to_string();
        let cli = Cli::try_parse_from([&["lfdnav", "eval", "--model", &model_arg, "--json"], extra].concat())
            .unwrap();
        let Command::Eval(a) = cli.command else { panic!("not eval") };
        super::run(a).map(|_| ())
    }

    #[test]
    fn a_model_trained_under_another_noise_is_refused_unless_allowed() {
        use lfdnav::core::SonarNoise;
        let e = eval_model_trained_under(SonarNoise::INDOOR, &["--sonar-noise", "harsh"]).unwrap_err();
        let text = format!("{e:#}");
        assert!(
            text.starts_with("sonar_noise harsh: ")
                && text.contains("m.json was trained under sonar noise indoor"),
            "{text}"
        );
        let e = eval_model_trained_under(SonarNoise::INDOOR, &[]).unwrap_err();
        assert!(format!("{e:#}").contains("trained under sonar noise indoor"), "{e:#}");
        eval_model_trained_under(SonarNoise::INDOOR, &["--sonar-noise", "harsh", "--allow-noise-mismatch"])
            .unwrap();
    }
}
