//! `lfdnav reproduce`: the whole paper in one run — demonstrations on the training maps, the 26
//! models, their held-out metrics and fit times, 80 validation episodes each — and the tables,
//! `results.json` and figures in `--out`.

use std::path::Path;
use std::process::ExitCode;

use anyhow::Result;
use lfdnav::experiments::reproduce::{ReproduceRun, ReproduceSets};
use lfdnav::experiments::reproduce_into::{reproduce_into, RunOutputs, RunWriter};
use lfdnav::experiments::seeds::SeedsSummary;
use lfdnav::report::{paper_tr, DaggerRecord, ModelRecord, PAPER_TABLE2, PAPER_TABLE3};
use lfdnav::tiers::Tier;

use crate::args::ReproduceArgs;
use crate::commands::reproduce_figures::figures;
use crate::config::reproduce_protocol;
use crate::output::{command_line, fmt_f, out, outln, print_json, Table};
use crate::plots::{lines, Series};
use crate::progress::Bars;

fn dagger_label(r: &DaggerRecord) -> String {
    if r.model.kind == "base" {
        r.model.name.clone()
    } else {
        format!("{} {}", r.model.kind, r.model.name)
    }
}

/// `dagger_rounds.png`: TR against round.
fn dagger_figure(out: &Path, runs: &[DaggerRecord]) -> Result<()> {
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

/// What the command adds to a run's outputs: each seed's figures (and `dagger_rounds.png`).
struct Figures;

impl RunWriter for Figures {
    fn command(&self) -> String {
        command_line()
    }

    fn seed_files(&mut self, dir: &Path, sets: &ReproduceSets, run: &ReproduceRun) -> lfdnav::Result<()> {
        let to_lib = |e: anyhow::Error| lfdnav::Error::Invalid(format!("{e:#}"));
        figures(dir, run, sets).map_err(to_lib)?;
        if !run.results.dagger.is_empty() {
            dagger_figure(dir, &run.results.dagger).map_err(to_lib)?;
        }
        Ok(())
    }
}

/// Runs `lfdnav reproduce`: one seed into `--out`, or with `--seeds` each seed into
/// `--out/seed-S/` and the summary over the seeds into `--out` ([`reproduce_into`]).
pub fn run(a: ReproduceArgs) -> Result<ExitCode> {
    // Checked (every text setting parsed) before any work.
    let protocol = reproduce_protocol(&a)?.check()?;
    crate::guard::check_dir_out("--out", &a.out)?;
    let inputs: Vec<(&str, &Path)> = a.protocol.maps.iter().map(|m| ("--maps", m.as_path())).collect();
    crate::guard::refuse_replacing_inputs("--out", &a.out, &inputs)?;
    let outputs = RunOutputs { out: &a.out, resume: a.resume, save_models: a.save_models.as_deref() };
    let written = reproduce_into(&protocol, &outputs, &mut Figures, &Bars::new(a.json))?;
    match written.single {
        Some(mut run) => print_run(&a, &mut run),
        None => print_summary(&a, written.summary),
    }
}

/// Prints the summary of a multi-seed run.
fn print_summary(a: &ReproduceArgs, summary: SeedsSummary) -> Result<ExitCode> {
    let out = &a.out;
    if a.json {
        print_json(&summary)?;
        return Ok(ExitCode::SUCCESS);
    }
    outln!(
        "{} seeds ({}), {} validation episodes per model and seed{}; TR % mean ± 95 % half-width over the seeds (Student t), \
         pooled over the episodes [Wilson 95 %]\n",
        summary.seeds.len(),
        seed_list(&summary.seeds),
        summary.episodes,
        if summary.extra_validation_episodes > 0 {
            format!(", {} on the extra validation maps", summary.extra_validation_episodes)
        } else {
            String::new()
        }
    );
    let mut head = vec!["model".to_string(), "TR %".into(), "pooled [Wilson]".into(), "paper".into()];
    head.extend(Tier::ALL.iter().map(|t| t.name().to_string()));
    if summary.extra_validation_episodes > 0 {
        head.push("extra TR %".into());
    }
    let mut t = Table::new(head);
    for m in std::iter::once(&summary.expert)
        .chain(&summary.baselines)
        .chain(&summary.models)
        .chain(&summary.dagger)
    {
        let v = &m.validation;
        let mut row = vec![
            if m.kind == "base" || m.kind == "expert" {
                m.name.clone()
            } else {
                format!("{} {}", m.kind, m.name)
            },
            format!("{:.2} ± {:.2}", v.all.tr.mean, v.all.tr.half_width()),
            format!(
                "{:.2} [{:.1}, {:.1}]",
                v.all.tr_pooled.rate, v.all.tr_pooled.wilson95[0], v.all.tr_pooled.wilson95[1]
            ),
            paper_tr(&m.name, &m.kind).map(|p| format!("{p}")).unwrap_or_default(),
        ];
        row.extend(Tier::ALL.iter().map(|&tier| {
            v.tiers
                .get(tier)
                .map(|x| format!("{:.1} ± {:.1}", x.tr.mean, x.tr.half_width()))
                .unwrap_or_default()
        }));
        if summary.extra_validation_episodes > 0 {
            row.push(
                m.extra_validation
                    .as_ref()
                    .map(|x| format!("{:.2} ± {:.2}", x.all.tr.mean, x.all.tr.half_width()))
                    .unwrap_or_default(),
            );
        }
        t.row(row);
    }
    out!("{}", t.render());
    for (label, c) in [("selected", &summary.selected), ("best (optimistic)", &summary.best_optimistic)] {
        if let Some(c) = c {
            let extra = c
                .extra_validation_tr
                .map(|x| format!("; extra validation {:.2} ± {:.2} %", x.mean, x.half_width()))
                .unwrap_or_default();
            outln!(
                "\n{label}: TR {:.2} ± {:.2} % (pooled {:.2} % [{:.1}, {:.1}]){extra}; paper's best 87.5 %\n  {}\n  chosen: {}",
                c.tr.mean,
                c.tr.half_width(),
                c.tr_pooled.rate,
                c.tr_pooled.wilson95[0],
                c.tr_pooled.wilson95[1],
                c.rule,
                c.per_seed.iter().map(|(s, m)| format!("{s}: {m}")).collect::<Vec<_>>().join(", ")
            );
        }
    }
    outln!("total {:.1} s; wrote {}", summary.total_s, out.display());
    Ok(ExitCode::SUCCESS)
}

/// `0..10` for consecutive seeds, else the list.
fn seed_list(seeds: &[u64]) -> String {
    match (seeds.first(), seeds.last()) {
        (Some(&a), Some(&b)) if seeds.windows(2).all(|w| w[1] == w[0] + 1) && seeds.len() > 1 => {
            format!("{a}..={b}")
        }
        _ => seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(", "),
    }
}

/// Prints a one-seed run.
fn print_run(a: &ReproduceArgs, run: &mut ReproduceRun) -> Result<ExitCode> {
    let (results, records, timing) = (&run.results, &run.results.models, &run.timing);
    if a.json {
        print_json(&results)?;
        return Ok(ExitCode::SUCCESS);
    }
    outln!(
        "{} demonstration rows from {} training routes (models fitted on {}, metrics on the held-out {}, \
         class weights {}); {} validation episodes per model\n",
        run.rows,
        run.training_routes,
        run.train_rows,
        run.test_rows,
        results.class_weight.as_deref().unwrap_or("none"),
        results.episodes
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
    for (name, p) in PAPER_TABLE3 {
        let find = |k: &str| records.iter().find(|r| r.kind == k && r.name == name);
        let (h, s) = (find("hard"), find("soft"));
        t3.row([
            name.to_string(),
            h.map(|r| fmt_f(r.tr, 2)).unwrap_or_default(),
            format!("{}", p[0]),
            s.map(|r| fmt_f(r.tr, 2)).unwrap_or_default(),
            format!("{}", p[3]),
            h.and_then(|r| r.tp).map(|v| format!("{v:.2}")).unwrap_or("-".into()),
            s.and_then(|r| r.tp).map(|v| format!("{v:.2}")).unwrap_or("-".into()),
        ]);
    }
    out!("{}", t3.render());
    if records.iter().any(|r| r.tiers.is_some()) {
        outln!("\nTR % per tier (validation episodes; the paper reports the tiers together)");
        let mut head = vec!["model".to_string()];
        head.extend(Tier::ALL.iter().map(|t| t.name().to_string()));
        let mut t = Table::new(head);
        let tier_cells = |tiers: Option<&lfdnav::tiers::Tiers>| {
            Tier::ALL.map(|tier| tiers.and_then(|x| x.get(tier)).map(|x| fmt_f(x.tr, 2)).unwrap_or_default())
        };
        let mut row = vec!["expert".to_string()];
        row.extend(tier_cells(results.expert_tiers.as_ref()));
        t.row(row);
        for r in results.baselines.iter().chain(records) {
            let mut row =
                vec![if r.kind == "base" { r.name.clone() } else { format!("{} {}", r.kind, r.name) }];
            row.extend(tier_cells(r.tiers.as_ref()));
            t.row(row);
        }
        out!("{}", t.render());
    }
    let mut diffs: Vec<(f64, String)> = records
        .iter()
        .filter_map(|r| paper_tr(&r.name, &r.kind).map(|p| (r.tr - p, format!("{} {}", r.kind, r.name))))
        .collect();
    diffs.sort_by(|x, y| y.0.abs().partial_cmp(&x.0.abs()).unwrap_or(std::cmp::Ordering::Equal));
    outln!("\nWhere ours differ most from the paper (TR points):");
    for (d, n) in diffs.iter().take(5) {
        outln!("  {n:<22} {d:+.2}");
    }
    if !results.dagger.is_empty() {
        print_dagger(&results.dagger, records)?;
    }
    if let Some(c) = &results.selected {
        outln!(
            "\nselected: {} {} TR {:.2}% (selection TR {:.2}% on {} episodes; paper's best 87.5%)",
            c.kind,
            c.name,
            c.tr,
            c.selection_tr.unwrap_or(f64::NAN),
            results.selection_episodes
        );
    }
    for b in &results.baselines {
        outln!(
            "sensor-only baseline {}: TR {:.2}%, TP {}",
            b.name,
            b.tr,
            b.tp.map(|v| format!("{v:.2}")).unwrap_or("-".into())
        );
    }
    let r = &records[run.best];
    outln!(
        "best (optimistic, chosen on these episodes): {} {} TR {:.2}%; expert TR {:.2}%",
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
