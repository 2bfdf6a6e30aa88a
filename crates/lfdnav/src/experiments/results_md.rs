//! `results.md`: a run's headline, the paper's Tables 2 and 3 with our means and 95 % intervals
//! beside the paper's values, TR per tier and on the extra validation maps — written by the tool,
//! so that no figure in the README or the docs is typed by hand.

use std::fmt::Write;

use crate::experiments::seeds::{ModelSummary, ScoreSummary, SeedsSummary};
use crate::experiments::stats::SeedInterval;
use crate::report::{paper_tr, PAPER_TABLE2, PAPER_TABLE3};
use crate::tiers::Tier;

/// `mean ± half-width` over several seeds, the value alone for one.
fn pm(i: &SeedInterval, digits: usize) -> String {
    match i.ci95 {
        Some(_) => format!("{:.digits$} ± {:.digits$}", i.mean, i.half_width()),
        None => format!("{:.digits$}", i.mean),
    }
}

fn opt_pm(i: Option<&SeedInterval>, digits: usize) -> String {
    i.map(|i| pm(i, digits)).unwrap_or_else(|| "–".into())
}

fn pooled(x: &ScoreSummary) -> String {
    let p = &x.tr_pooled;
    format!("{:.2} [{:.1}, {:.1}]", p.rate, p.wilson95[0], p.wilson95[1])
}

fn label(m: &ModelSummary) -> String {
    match m.kind.as_str() {
        "base" | "expert" => m.name.clone(),
        "baseline" => format!("baseline {}", m.name),
        "dagger" => format!("DAgger {}", m.name),
        k => format!("{k} {}", m.name),
    }
}

/// The markdown of `s`; `command` is the command line that made it (printed with the tables).
/// `protocols::seeds`' tests check a rendering by hand.
pub fn results_md(s: &SeedsSummary, command: &str) -> String {
    let mut o = String::new();
    let n = s.seeds.len();
    let seeds = if n == 1 { format!("seed {}", s.seeds[0]) } else { format!("{n} seeds") };
    let _ = writeln!(o, "# Results\n\n`{command}`: {seeds}, lfdnav {}.\n", s.lfdnav_version);
    let _ = writeln!(
        o,
        "TR is the success rate over {} validation episodes per model and seed{}; with several seeds a value \
         is the mean over the seeds ± the half-width of its Student-t 95 % interval, and \"pooled\" is TR over \
         every episode of every seed with its Wilson 95 % interval. TE (seconds) and TP (cells) are over the \
         successful episodes.\n",
        s.episodes,
        if s.extra_validation_episodes > 0 {
            format!(" (and {} on the extra validation maps, reported apart)", s.extra_validation_episodes)
        } else {
            String::new()
        }
    );
    let _ = writeln!(o, "## Headline\n");
    if let Some(c) = &s.selected {
        let extra = c
            .extra_validation_tr
            .map(|x| format!(", on the extra validation maps {} %", pm(&x, 2)))
            .unwrap_or_default();
        let _ = writeln!(
            o,
            "- **Selected model** ({}): validation TR **{} %** (pooled {:.2} % [{:.1}, {:.1}]){extra}; the paper's best is 87.5 %.",
            c.rule,
            pm(&c.tr, 2),
            c.tr_pooled.rate,
            c.tr_pooled.wilson95[0],
            c.tr_pooled.wilson95[1],
        );
        let picks: Vec<String> = c.per_seed.iter().map(|(seed, m)| format!("{seed}: {m}")).collect();
        let _ = writeln!(o, "  Chosen per seed: {}.", picks.join(", "));
    }
    if let Some(c) = &s.best_optimistic {
        let _ = writeln!(
            o,
            "- Best on the validation episodes themselves (optimistic: chosen on the episodes it is reported on): TR {} %.",
            pm(&c.tr, 2)
        );
    }
    let e = &s.expert.validation.all;
    let _ = writeln!(
        o,
        "- The A* expert (the full map): TR {} %, TP {}.",
        pm(&e.tr, 2),
        opt_pm(e.tp.as_ref(), 2)
    );
    for b in &s.baselines {
        let v = &b.validation.all;
        let extra = b
            .extra_validation
            .as_ref()
            .map(|x| format!(", on the extra validation maps {} %", pm(&x.all.tr, 2)))
            .unwrap_or_default();
        let _ = writeln!(
            o,
            "- Sensor-only baseline {} (the robot's sonars and the goal's position only): TR {} %, TP {}{extra}.",
            b.name,
            pm(&v.tr, 2),
            opt_pm(v.tp.as_ref(), 2)
        );
    }
    let _ = writeln!(o);

    let find = |name: &str, kind: &str| s.models.iter().find(|m| m.name == name && m.kind == kind);
    let _ = writeln!(o, "## Table 2: base models\n");
    let _ = writeln!(o, "| model | TR % | paper | pooled TR % [Wilson] | TE s | paper | TP | paper |");
    let _ = writeln!(o, "|---|---|---|---|---|---|---|---|");
    for (name, label, ptr, pte, ptp) in PAPER_TABLE2 {
        if let Some(m) = find(name, "base") {
            let v = &m.validation.all;
            let _ = writeln!(
                o,
                "| {label} | {} | {ptr} | {} | {} | {pte} | {} | {ptp} |",
                pm(&v.tr, 2),
                pooled(v),
                opt_pm(v.te_s.as_ref(), 4),
                opt_pm(v.tp.as_ref(), 2)
            );
        }
    }
    let _ = writeln!(o, "\n## Table 3: voting\n");
    let _ = writeln!(
        o,
        "| combination | hard TR % | paper | soft TR % | paper | hard TP | paper | soft TP | paper |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|---|---|---|---|");
    for (name, p) in PAPER_TABLE3 {
        let cell = |kind: &str, tp: bool| {
            find(name, kind)
                .map(|m| {
                    let v = &m.validation.all;
                    if tp {
                        opt_pm(v.tp.as_ref(), 2)
                    } else {
                        pm(&v.tr, 2)
                    }
                })
                .unwrap_or_default()
        };
        let _ = writeln!(
            o,
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} |",
            cell("hard", false),
            p[0],
            cell("soft", false),
            p[3],
            cell("hard", true),
            p[2],
            cell("soft", true),
            p[5]
        );
    }

    let _ = writeln!(o, "\n## TR % per tier\n");
    let extra = s.extra_validation_episodes > 0;
    let mut head = String::from("| model | all | paper |");
    let mut rule = String::from("|---|---|---|");
    for t in Tier::ALL {
        head.push_str(&format!(" {} |", t.name()));
        rule.push_str("---|");
    }
    if extra {
        head.push_str(" extra validation | extra easy | extra medium | extra hard |");
        rule.push_str("---|---|---|---|");
    }
    let _ = writeln!(o, "{head}\n{rule}");
    for m in std::iter::once(&s.expert).chain(&s.baselines).chain(&s.models).chain(&s.dagger) {
        let v = &m.validation;
        let mut row = format!(
            "| {} | {} | {} |",
            label(m),
            pm(&v.all.tr, 2),
            paper_tr(&m.name, &m.kind).map(|p| p.to_string()).unwrap_or_default()
        );
        for t in Tier::ALL {
            row.push_str(&format!(" {} |", opt_pm(v.tiers.get(t).map(|x| &x.tr), 1)));
        }
        if extra {
            match &m.extra_validation {
                Some(x) => {
                    row.push_str(&format!(" {} |", pm(&x.all.tr, 2)));
                    for t in [Tier::Easy, Tier::Medium, Tier::Hard] {
                        row.push_str(&format!(" {} |", opt_pm(x.tiers.get(t).map(|x| &x.tr), 1)));
                    }
                }
                None => row.push_str(" | | | |"),
            }
        }
        let _ = writeln!(o, "{row}");
    }
    let _ = writeln!(
        o,
        "\nThe paper's tiers: 13 easy, 13 medium and 13 hard maps and the empty map, two routes each."
    );
    o
}
