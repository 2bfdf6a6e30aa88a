//! `lfdnav reproduce`: the whole paper in one run — demonstrations on the training maps, the 26
//! models, their held-out metrics and fit times, 80 validation episodes each — and the tables,
//! `results.json` and figures in `--out`.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use lfdnav_core::episode::{EpisodeConfig, EpisodeResult};
use lfdnav_ml::synth::train_test_split;
use lfdnav_ml::Dataset;

use crate::args::{DaggerTrainArgs, ReproduceArgs};
use crate::commands::demos::demonstrations;
use crate::evaluation::{model_record, run_expert, run_model, scores};
use crate::output::{fmt_f, out, outln, print_json, write_atomic, write_json, Table};
use crate::plots::{grouped_bars, lines, trajectory_sheet, Series, TrajectoryPanel};
use crate::report::{
    paper_tr, table2_csv, table3_csv, DaggerRecord, DaggerRoundRecord, ModelRecord, OutcomeCounts, Results,
    PAPER_TABLE2, PAPER_TABLE3,
};
use crate::spec::{HyperParams, ModelSpec};
use crate::training::{train_all, ClassWeight, Trained};
use crate::worlds::{demo_options, sonar_config, LoadedSet};

/// Where the time went, seconds.
#[derive(Debug, Default, serde::Serialize)]
struct Timing {
    load_s: f64,
    demos_s: f64,
    fit_s: f64,
    episodes_s: f64,
    /// Everything above: the paper's pipeline.
    paper_s: f64,
    /// The DAgger runs beyond the paper.
    dagger_s: f64,
    outputs_s: f64,
    total_s: f64,
}

fn to_dataset(rows: &[lfdnav_core::DemoRow]) -> Result<Dataset> {
    let features: Vec<f32> = rows.iter().flat_map(|r| r.features).collect();
    let labels: Vec<u32> = rows.iter().map(|r| r.action.index() as u32).collect();
    Ok(Dataset::new(features, lfdnav_core::FEATURE_NAMES.len(), labels, crate::data::N_ACTIONS)?)
}

/// The training-metric figures (paper Figures 6–8) and TR per model.
fn figures(out: &Path, trained: &[Trained], records: &[ModelRecord]) -> Result<()> {
    let metric_series = |ts: &[&Trained]| {
        vec![
            Series { name: "accuracy".into(), values: ts.iter().map(|t| t.metrics.accuracy).collect() },
            Series { name: "precision".into(), values: ts.iter().map(|t| t.metrics.precision).collect() },
            Series { name: "recall".into(), values: ts.iter().map(|t| t.metrics.recall).collect() },
            Series { name: "F1".into(), values: ts.iter().map(|t| t.metrics.f1).collect() },
        ]
    };
    let label = |t: &Trained| {
        if t.spec.kind() == "base" {
            t.spec.name()
        } else {
            format!("{} {}", t.spec.kind(), t.spec.name())
        }
    };
    let base: Vec<&Trained> = trained.iter().filter(|t| t.spec.kind() == "base").collect();
    let votes: Vec<&Trained> = trained.iter().filter(|t| t.spec.kind() != "base").collect();
    grouped_bars(
        &out.join("fig6_training_base.png"),
        "Training metrics of the base models (held-out split)",
        "%",
        &base.iter().map(|t| label(t)).collect::<Vec<_>>(),
        &metric_series(&base),
        Some(100.0),
    )?;
    grouped_bars(
        &out.join("fig7_training_votes.png"),
        "Training metrics of the voting ensembles (held-out split)",
        "%",
        &votes.iter().map(|t| label(t)).collect::<Vec<_>>(),
        &metric_series(&votes),
        Some(100.0),
    )?;
    grouped_bars(
        &out.join("fig8_training_times.png"),
        "Training time (votes: sum of their members')",
        "seconds",
        &trained.iter().map(label).collect::<Vec<_>>(),
        &[Series { name: "fit seconds".into(), values: trained.iter().map(|t| t.fit_s).collect() }],
        None,
    )?;
    let names: Vec<String> = records
        .iter()
        .map(|r| if r.kind == "base" { r.name.clone() } else { format!("{} {}", r.kind, r.name) })
        .collect();
    grouped_bars(
        &out.join("tr_per_model.png"),
        "Success rate TR on the 80 validation episodes",
        "TR %",
        &names,
        &[
            Series { name: "lfdnav".into(), values: records.iter().map(|r| r.tr).collect() },
            Series {
                name: "paper".into(),
                values: records.iter().map(|r| paper_tr(&r.name, &r.kind).unwrap_or(f64::NAN)).collect(),
            },
        ],
        Some(100.0),
    )?;
    Ok(())
}

/// Figure 9: trajectories of the best model and the expert on a few validation maps.
fn trajectory_figure(
    out: &Path,
    val: &LoadedSet,
    best: &str,
    results: &[EpisodeResult],
    expert: &[EpisodeResult],
) -> Result<()> {
    let wanted = ["easy_01.png", "medium_01.png", "hard_01.png", "empty.png"];
    let mut panels = Vec::new();
    for (i, r) in val.set.routes().iter().enumerate() {
        let name = val.map_name(i);
        if !wanted.contains(&name) || panels.iter().any(|p: &TrajectoryPanel| p.title.starts_with(name)) {
            continue;
        }
        let grid = val.worlds[r.map].grid();
        let cells = |e: &EpisodeResult| e.trajectory.iter().map(|p| (p.cell.x, p.cell.y)).collect::<Vec<_>>();
        panels.push(TrajectoryPanel {
            title: format!("{name} ({})", crate::evaluation::outcome_name(results[i].outcome)),
            width: grid.width(),
            height: grid.height(),
            blocked: grid.cells().to_vec(),
            paths: vec![(best.to_string(), cells(&results[i])), ("expert (A*)".into(), cells(&expert[i]))],
            goal: (r.route.goal.x, r.route.goal.y),
        });
    }
    trajectory_sheet(
        &out.join("fig9_trajectories.png"),
        &format!("Trajectories of {best} and the expert"),
        &panels,
        2,
    )
}

/// The specs DAgger runs on: RF, XGB and the best behaviour-cloning vote (highest TR, the first
/// in the paper's order on ties).
fn dagger_specs(records: &[ModelRecord]) -> Result<Vec<ModelSpec>> {
    let mut specs = vec![ModelSpec::parse("rf")?, ModelSpec::parse("xgb")?];
    let best_vote =
        records.iter().enumerate().filter(|(_, r)| r.kind != "base").max_by(|x, y| {
            x.1.tr.partial_cmp(&y.1.tr).unwrap_or(std::cmp::Ordering::Equal).then(y.0.cmp(&x.0))
        });
    if let Some((_, r)) = best_vote {
        specs.push(ModelSpec::parse(&format!("{}:{}", r.kind, r.members.join("+")))?);
    }
    Ok(specs)
}

/// Beyond the paper: `a.dagger_rounds` DAgger rounds for each of [`dagger_specs`], validated on
/// the same 80 episodes.
fn dagger_rows(
    a: &ReproduceArgs,
    records: &[ModelRecord],
    bc: &[Trained],
    train_set: &LoadedSet,
    val: &LoadedSet,
    config: &EpisodeConfig,
) -> Result<Vec<DaggerRecord>> {
    if a.dagger_rounds == 0 {
        return Ok(Vec::new());
    }
    let mut rows = Vec::new();
    for spec in dagger_specs(records)? {
        let t = DaggerTrainArgs {
            model: spec.to_string(),
            iterations: a.dagger_rounds,
            beta_schedule: a.dagger_beta.clone(),
            set: sets_for(&spec, &a.set)?,
            rollout_slip: 0.0,
            rollout_sigma: 0.0,
            features: "paper".into(),
            fresh_maps: a.dagger_fresh_maps,
            fresh_routes: lfdnav_core::dagger::DEFAULT_FRESH_ROUTES,
            fresh_narrow: 0,
            maps: a.maps.clone(),
        };
        // Round 0 is the behaviour-cloning row's own model (fitted on the training split, 95 % by default).
        let initial = bc.iter().find(|b| b.spec == spec).map(|b| b.model.clone());
        let trained =
            crate::commands::dagger::train_loaded(spec.clone(), &t, train_set, val, a.seed, a.json, initial)
                .with_context(|| format!("DAgger of {spec}"))?;
        let results = run_model(val, &trained.run.model, config)?;
        let mut model = model_record(
            spec.name(),
            spec.kind(),
            spec.members().iter().map(|b| b.token().to_string()).collect(),
            &results,
        );
        model.fit_s = trained.run.rounds.last().map(|r| r.fit_s);
        let rounds = trained
            .run
            .rounds
            .iter()
            .map(|r| DaggerRoundRecord {
                round: r.round,
                beta: r.beta,
                rows: r.rows,
                fit_s: r.fit_s,
                tr: r.validation.tr,
                outcomes: OutcomeCounts::from(&r.validation),
            })
            .collect();
        rows.push(DaggerRecord {
            spec: spec.to_string(),
            beta_schedule: trained.beta.to_string(),
            rounds,
            model,
        });
    }
    Ok(rows)
}

/// The `--set` entries that apply to a member of `spec` (the paper's run has all four learners;
/// a DAgger run of one of them must not be handed the others' keys).
fn sets_for(spec: &ModelSpec, sets: &[String]) -> Result<Vec<String>> {
    let members = spec.members();
    let parsed = HyperParams::parse(sets)?;
    // `parse` keeps one entry per string, in order.
    Ok(sets
        .iter()
        .zip(&parsed.entries)
        .filter(|(_, (learner, key, _))| match learner {
            Some(l) => members.contains(l),
            None => {
                members.iter().any(|&b| crate::models::learner_kind(b).defaults().contains_key(key.as_str()))
            }
        })
        .map(|(s, _)| s.clone())
        .collect())
}

fn dagger_label(r: &DaggerRecord) -> String {
    if r.model.kind == "base" {
        r.model.name.clone()
    } else {
        format!("{} {}", r.model.kind, r.model.name)
    }
}

/// `dagger.csv` (one line per run and round) and `dagger_rounds.png` (TR against round).
fn dagger_outputs(out: &Path, runs: &[DaggerRecord]) -> Result<()> {
    write_atomic(&out.join("dagger.csv"), |w| {
        writeln!(w, "model,kind,members,round,beta,rows,fit_s,tr,success,collision,loop,step_limit")?;
        for d in runs {
            let m = &d.model;
            for r in &d.rounds {
                let o = &r.outcomes;
                writeln!(
                    w,
                    "{},{},{},{},{},{},{:.3},{},{},{},{},{}",
                    m.name,
                    m.kind,
                    m.members.join("+"),
                    r.round,
                    r.beta,
                    r.rows,
                    r.fit_s,
                    r.tr,
                    o.success,
                    o.collision,
                    o.loops,
                    o.step_limit
                )?;
            }
        }
        Ok(())
    })?;
    let n = runs.iter().map(|d| d.rounds.len()).max().unwrap_or(0);
    let xs: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let series: Vec<Series> = runs
        .iter()
        .map(|d| Series {
            name: dagger_label(d),
            values: (0..n).map(|i| d.rounds.get(i).map_or(f64::NAN, |r| r.tr)).collect(),
        })
        .collect();
    lines(
        &out.join("dagger_rounds.png"),
        "DAgger: validation TR against round (0 = behaviour cloning)",
        "DAgger round",
        "TR %",
        &xs,
        &series,
    )
}

/// The DAgger rows beside the behaviour-cloning ones.
fn print_dagger(runs: &[DaggerRecord], records: &[ModelRecord]) -> Result<()> {
    outln!("\nBeyond the paper: DAgger ({} rounds, validation TR % per round)", runs[0].rounds.len() - 1);
    let n = runs.iter().map(|d| d.rounds.len()).max().unwrap_or(0);
    let mut head = vec!["model".to_string(), "BC row TR".to_string()];
    head.extend((0..n).map(|i| format!("round {i}")));
    head.extend(["success", "collision", "loop", "step limit"].map(String::from));
    let mut t = Table::new(head);
    for d in runs {
        let m = &d.model;
        let bc = records.iter().find(|r| r.name == m.name && r.kind == m.kind).map(|r| r.tr);
        let mut row = vec![dagger_label(d), bc.map(|v| fmt_f(v, 2)).unwrap_or_default()];
        row.extend((0..n).map(|i| d.rounds.get(i).map(|r| fmt_f(r.tr, 2)).unwrap_or_default()));
        let o = &m.outcomes;
        row.extend([o.success, o.collision, o.loops, o.step_limit].map(|v| v.to_string()));
        t.row(row);
    }
    out!("{}", t.render());
    outln!(
        "(round 0 is the behaviour-cloning row's model; rounds ≥ 1 add the rollouts' states to all the demonstrations)"
    );
    Ok(())
}

/// The share of the demonstration rows the models are fitted on, given `--test-fraction`
/// (strictly between 0 and 1).
fn train_fraction(test_fraction: f64) -> Result<f64> {
    if !(test_fraction > 0.0 && test_fraction < 1.0) {
        bail!("--test-fraction {test_fraction}: must be strictly between 0 and 1");
    }
    Ok(1.0 - test_fraction)
}

/// Runs `lfdnav reproduce`.
pub fn run(a: ReproduceArgs) -> Result<ExitCode> {
    let t_all = Instant::now();
    let mut timing = Timing::default();
    // Checked before any work: the DAgger rows come last.
    let _: lfdnav_core::dagger::BetaSchedule = a.dagger_beta.parse().context("--dagger-beta")?;
    HyperParams::parse(&a.set)?;
    let class_weight: ClassWeight = a.class_weight.parse().context("--class-weight")?;
    let train_fraction = train_fraction(a.test_fraction)?;
    let sonar = sonar_config(&a.world)?;
    let t = Instant::now();
    let train_set = LoadedSet::load(&a.maps.join("train"), None, sonar)?;
    let val = LoadedSet::load(&a.maps.join("validation"), None, sonar)?;
    timing.load_s = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let rows = demonstrations(&train_set, &demo_options(&a.demo, a.seed)?)?;
    let data = to_dataset(&rows)?;
    timing.demos_s = t.elapsed().as_secs_f64();

    let (train, test) = train_test_split(&data, train_fraction, a.seed);
    let train = class_weight.apply(train)?;
    let specs = ModelSpec::paper_models();
    let t = Instant::now();
    let hyper = HyperParams::parse(&a.set)?;
    let trained = train_all(&specs, &train, &test, &hyper, a.seed)?;
    timing.fit_s = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let config = EpisodeConfig { seed: a.seed, ..EpisodeConfig::default() };
    let expert = run_expert(&val, &config)?;
    let pb = crate::progress::bar(trained.len() as u64, "episodes", false);
    let mut all_results = Vec::new();
    let mut records = Vec::new();
    for tm in &trained {
        let results = run_model(&val, &tm.model, &config)?;
        let mut rec = model_record(
            tm.spec.name(),
            tm.spec.kind(),
            tm.spec.members().iter().map(|b| b.token().to_string()).collect(),
            &results,
        );
        rec.fit_s = Some(tm.fit_s);
        rec.accuracy = Some(tm.metrics.accuracy);
        rec.precision = Some(tm.metrics.precision);
        rec.recall = Some(tm.metrics.recall);
        rec.f1 = Some(tm.metrics.f1);
        records.push(rec);
        all_results.push(results);
        pb.inc(1);
    }
    pb.finish_and_clear();
    timing.episodes_s = t.elapsed().as_secs_f64();
    timing.paper_s = t_all.elapsed().as_secs_f64();

    let t = Instant::now();
    let dagger_runs = dagger_rows(&a, &records, &trained, &train_set, &val, &config)?;
    timing.dagger_s = t.elapsed().as_secs_f64();

    let t = Instant::now();
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let results = Results {
        lfdnav_version: env!("CARGO_PKG_VERSION").into(),
        seed: a.seed,
        episodes: val.set.routes().len(),
        test_fraction: Some(a.test_fraction),
        class_weight: Some(class_weight.to_string()),
        expert: scores(&expert),
        models: records.clone(),
        dagger: dagger_runs.clone(),
    };
    write_json(&a.out.join("results.json"), &results)?;
    write_atomic(&a.out.join("table2.csv"), |w| Ok(w.write_all(table2_csv(&records).as_bytes())?))?;
    write_atomic(&a.out.join("table3.csv"), |w| Ok(w.write_all(table3_csv(&records).as_bytes())?))?;
    write_atomic(&a.out.join("training.csv"), |w| {
        writeln!(w, "model,kind,members,accuracy,precision,recall,f1,macro_f1,fit_s")?;
        for t in &trained {
            let m = &t.metrics;
            writeln!(
                w,
                "{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4}",
                t.spec.name(),
                t.spec.kind(),
                t.spec.members().iter().map(|b| b.token()).collect::<Vec<_>>().join("+"),
                m.accuracy,
                m.precision,
                m.recall,
                m.f1,
                m.macro_f1,
                t.fit_s
            )?;
        }
        Ok(())
    })?;
    figures(&a.out, &trained, &records)?;
    if !dagger_runs.is_empty() {
        dagger_outputs(&a.out, &dagger_runs)?;
    }
    let best = records
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.tr.partial_cmp(&y.1.tr).unwrap_or(std::cmp::Ordering::Equal).then(y.0.cmp(&x.0)))
        .map(|(i, _)| i)
        .unwrap_or(0);
    let best_name = format!("{} {}", records[best].kind, records[best].name);
    trajectory_figure(&a.out, &val, &best_name, &all_results[best], &expert)?;
    timing.outputs_s = t.elapsed().as_secs_f64();
    timing.total_s = t_all.elapsed().as_secs_f64();
    write_json(&a.out.join("timing.json"), &timing)?;

    if a.json {
        print_json(&results)?;
        return Ok(ExitCode::SUCCESS);
    }
    outln!(
        "{} demonstration rows from {} training routes (models fitted on {}, metrics on the held-out {}, \
         class weights {class_weight}); {} validation episodes per model\n",
        rows.len(),
        train_set.set.routes().len(),
        train.n_rows(),
        test.n_rows(),
        val.set.routes().len()
    );
    outln!("Table 2 (base models): ours | paper");
    let mut t2 =
        Table::new(["model", "TR %", "paper TR", "TE s", "paper TE", "TP", "paper TP", "acc %", "fit s"]);
    for (name, label, ptr, pte, ptp) in PAPER_TABLE2 {
        if let Some(r) = records.iter().find(|r| r.kind == "base" && r.name == name) {
            t2.row([
                label.to_string(),
                fmt_f(r.tr, 2),
                format!("{ptr}"),
                r.te_s.map(|v| format!("{v:.4}")).unwrap_or("-".into()),
                format!("{pte}"),
                r.tp.map(|v| format!("{v:.2}")).unwrap_or("-".into()),
                format!("{ptp}"),
                fmt_f(r.accuracy.unwrap_or(f64::NAN), 2),
                fmt_f(r.fit_s.unwrap_or(f64::NAN), 3),
            ]);
        }
    }
    out!("{}", t2.render());
    outln!("\nTable 3 (voting): ours | paper");
    let mut t3 = Table::new(["combination", "hard TR", "paper", "soft TR", "paper", "hard TP", "soft TP"]);
    for (name, label, p) in PAPER_TABLE3 {
        let find = |k: &str| records.iter().find(|r| r.kind == k && r.name == name);
        let (h, s) = (find("hard"), find("soft"));
        t3.row([
            label.to_string(),
            h.map(|r| fmt_f(r.tr, 2)).unwrap_or_default(),
            format!("{}", p[0]),
            s.map(|r| fmt_f(r.tr, 2)).unwrap_or_default(),
            format!("{}", p[3]),
            h.and_then(|r| r.tp).map(|v| format!("{v:.2}")).unwrap_or("-".into()),
            s.and_then(|r| r.tp).map(|v| format!("{v:.2}")).unwrap_or("-".into()),
        ]);
    }
    out!("{}", t3.render());
    let mut diffs: Vec<(f64, String)> = records
        .iter()
        .filter_map(|r| paper_tr(&r.name, &r.kind).map(|p| (r.tr - p, format!("{} {}", r.kind, r.name))))
        .collect();
    diffs.sort_by(|x, y| y.0.abs().partial_cmp(&x.0.abs()).unwrap_or(std::cmp::Ordering::Equal));
    outln!("\nWhere ours differ most from the paper (TR points):");
    for (d, n) in diffs.iter().take(5) {
        outln!("  {n:<22} {d:+.2}");
    }
    if !dagger_runs.is_empty() {
        print_dagger(&dagger_runs, &records)?;
    }
    let r = &records[best];
    outln!(
        "\nbest: {} {} TR {:.2}% (paper's best 87.5%); expert TR {:.2}%",
        r.kind,
        r.name,
        r.tr,
        results.expert.tr
    );
    outln!(
        "time: load {:.2} s, demos {:.2} s, fit {:.2} s, episodes {:.2} s (the paper's pipeline {:.2} s); \
         DAgger {:.2} s, outputs {:.2} s, total {:.2} s",
        timing.load_s,
        timing.demos_s,
        timing.fit_s,
        timing.episodes_s,
        timing.paper_s,
        timing.dagger_s,
        timing.outputs_s,
        timing.total_s
    );
    outln!("wrote {}", a.out.display());
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn test_fraction_must_leave_rows_on_both_sides() {
        assert!((train_fraction(0.05).unwrap() - 0.95).abs() < 1e-12);
        for bad in [0.0, 1.0, -0.1, 1.5, f64::NAN] {
            let e = train_fraction(bad).unwrap_err().to_string();
            assert!(e.contains("--test-fraction"), "{bad}: {e}");
        }
    }

    #[test]
    fn reproduce_defaults_to_the_95_5_split_and_unit_weights() {
        use clap::Parser;
        let cli = crate::args::Cli::try_parse_from(["lfdnav", "reproduce"]).unwrap();
        let crate::args::Command::Reproduce(a) = cli.command else { panic!("not reproduce") };
        assert_eq!(a.test_fraction, 0.05);
        assert_eq!(a.class_weight.parse::<ClassWeight>().unwrap(), ClassWeight::None);
    }
}
