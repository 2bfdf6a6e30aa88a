//! `lfdnav train`: one model spec, or the paper's 26 with `--all`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};
use lfdnav::core::memory::FeatureSet;
use lfdnav::ml::synth::train_test_split;

use crate::args::TrainArgs;
use crate::config::sonar_config;
use lfdnav::model_file::save_policy_model;
use lfdnav::model_needs::ModelNeeds;
use lfdnav::spec::{HyperParams, ModelSpec};
use lfdnav::table::read_table;
use lfdnav::training::train_all;

use crate::output::{fmt_f, out, outln, print_json, Table};

/// Runs `lfdnav train`.
pub fn run(a: TrainArgs) -> Result<ExitCode> {
    let specs = match (&a.model, a.all) {
        (Some(s), false) => vec![ModelSpec::parse(s)?],
        (None, true) => ModelSpec::paper_models(),
        _ => bail!("give --model SPEC or --all"),
    };
    let hyper = HyperParams::parse(&a.set)?;
    if !(0.0 < a.test_fraction && a.test_fraction < 1.0) {
        bail!("--test-fraction must lie strictly between 0 and 1, not {}", a.test_fraction);
    }
    let set: FeatureSet = a.features;
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from(if a.all { "models" } else { "model.json" }));
    if a.all {
        crate::guard::check_dir_out("--out", &out)?;
    } else {
        crate::guard::check_file_out("--out", &out)?;
    }
    let mut inputs = vec![("--data", a.data.as_path())];
    inputs.extend(a.test.as_deref().map(|t| ("--test", t)));
    crate::guard::refuse_overwriting_inputs("--out", &out, &inputs)?;
    let sonar = sonar_config(&a.world)?;
    let needs = ModelNeeds::new(&sonar, set);
    // Demonstrations sensed with a longer range than the one recorded are refused.
    let limit = format!("--sonar-range {}", sonar.max_range);
    let read = |path: &std::path::Path| -> Result<_> {
        let table = read_table(path, true, set)?;
        table.check_readings_within(sonar.max_range, path, &limit)?;
        Ok(table.dataset(path)?)
    };
    let data = read(&a.data)?;
    let (train, test) = match &a.test {
        Some(t) => (data, read(t)?),
        None => {
            if data.n_rows() < 2 {
                bail!("{}: need at least 2 rows to hold some out", a.data.display());
            }
            train_test_split(&data, 1.0 - a.test_fraction, a.seed)
        }
    };
    let trained = train_all(&specs, &train, &test, &hyper, a.seed)?;
    let mut written = Vec::new();
    for t in &trained {
        let path = if a.all { out.join(format!("{}.json", t.spec.file_stem())) } else { out.clone() };
        save_policy_model(&t.model, &needs, &path)?;
        written.push(path);
    }
    if a.json {
        let rows: Vec<_> = trained
            .iter()
            .zip(&written)
            .map(|(t, p)| {
                serde_json::json!({
                    "name": t.spec.name(), "kind": t.spec.kind(), "spec": t.spec.to_string(),
                    "members": t.spec.members().iter().map(|b| b.token()).collect::<Vec<_>>(),
                    "fit_s": t.fit_s, "accuracy": t.metrics.accuracy, "precision": t.metrics.precision,
                    "recall": t.metrics.recall, "f1": t.metrics.f1, "macro_f1": t.metrics.macro_f1, "path": p,
                })
            })
            .collect();
        print_json(&serde_json::json!({
            "features": set, "sonar_range": sonar.max_range, "train_rows": train.n_rows(), "test_rows": test.n_rows(), "seed": a.seed, "models": rows
        }))?;
    } else {
        outln!(
            "trained on {} rows ({} features: {}; sonar range {} cells), scored on {} held-out rows",
            train.n_rows(),
            set,
            set.names().join(","),
            sonar.max_range,
            test.n_rows()
        );
        let mut table = Table::new([
            "model",
            "kind",
            "fit s",
            "accuracy %",
            "precision % (weighted)",
            "recall % (weighted)",
            "F1 % (weighted)",
            "file",
        ]);
        for (t, p) in trained.iter().zip(&written) {
            table.row([
                t.spec.name(),
                t.spec.kind().to_string(),
                fmt_f(t.fit_s, 3),
                fmt_f(t.metrics.accuracy, 2),
                fmt_f(t.metrics.precision, 2),
                fmt_f(t.metrics.recall, 2),
                fmt_f(t.metrics.f1, 2),
                p.display().to_string(),
            ]);
        }
        out!("{}", table.render());
        outln!("(precision, recall and F1 are weighted by class support)");
    }
    Ok(ExitCode::SUCCESS)
}
