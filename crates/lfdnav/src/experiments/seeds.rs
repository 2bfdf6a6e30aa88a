//! `lfdnav reproduce --seeds`: the whole pipeline once per seed — the split, every learner and
//! the episodes reseeded, the maps and their sonar tables loaded once — and a summary over the
//! seeds: every model's TR, TE and TP as a mean with its Student-t interval, TR pooled over all
//! episodes with its Wilson interval, the same per tier and on the extra validation maps.

use std::collections::HashSet;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::error::{bad_setting, invalid, Error, Result};
use crate::experiments::reproduce::{reproduce_on, CheckedReproduce, ReproduceRun, ReproduceSets, SeedCache};
use crate::experiments::stats::{PooledRate, SeedInterval};
use crate::experiments::Progress;
use crate::report::{Choice, ModelRecord, Results};
use crate::tiers::{EpisodeScores, PerTier, Tier, Tiers};

/// The most seeds one run takes.
pub const MAX_SEEDS: usize = 10_000;

/// The seeds of `--seeds`: `N` (seeds 0 to N − 1), `A..B` (A to B − 1) or `A..=B`.
///
/// ```
/// use lfdnav::experiments::seeds::parse_seeds;
/// assert_eq!(parse_seeds("3").unwrap(), [0, 1, 2]);
/// assert_eq!(parse_seeds("5..8").unwrap(), [5, 6, 7]);
/// assert_eq!(parse_seeds("5..=6").unwrap(), [5, 6]);
/// for bad in ["0", "8..5", "x", "1..", "99999999"] {
///     assert!(parse_seeds(bad).unwrap_err().to_string().starts_with("seeds "), "{bad}");
/// }
/// ```
pub fn parse_seeds(text: &str) -> Result<Vec<u64>> {
    let t = text.trim();
    let num = |s: &str| s.trim().parse::<u64>().ok();
    let range = if let Some((a, b)) = t.split_once("..=") {
        num(a).zip(num(b)).and_then(|(a, b)| b.checked_add(1).map(|b| (a, b)))
    } else if let Some((a, b)) = t.split_once("..") {
        num(a).zip(num(b))
    } else {
        num(t).map(|n| (0, n))
    };
    let Some((a, b)) = range else {
        bad_setting!("seeds", "{text:?}: give a count N, a range A..B (B excluded) or A..=B");
    };
    if b <= a || b - a > MAX_SEEDS as u64 {
        bad_setting!("seeds", "{text:?}: give between 1 and {MAX_SEEDS} seeds");
    }
    Ok((a..b).collect())
}

/// A set of episodes summarised over seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScoreSummary {
    /// TR over seeds, percent.
    pub tr: SeedInterval,
    /// TE over the seeds with a success, seconds.
    pub te_s: Option<SeedInterval>,
    /// TP over the seeds with a success, cells.
    pub tp: Option<SeedInterval>,
    /// TR pooled over every episode of every seed, with its Wilson interval.
    pub tr_pooled: PooledRate,
}

impl ScoreSummary {
    /// The summary of one set's scores, one per seed (`None` without any).
    pub fn of(per_seed: &[EpisodeScores]) -> Option<ScoreSummary> {
        let values =
            |f: fn(&EpisodeScores) -> Option<f64>| -> Vec<f64> { per_seed.iter().filter_map(f).collect() };
        let tr = SeedInterval::percent(&values(|s| Some(s.tr)))?;
        let successes = per_seed.iter().map(|s| s.successes).sum();
        let episodes = per_seed.iter().map(|s| s.episodes).sum();
        Some(ScoreSummary {
            tr,
            te_s: SeedInterval::non_negative(&values(|s| s.te_s)),
            tp: SeedInterval::non_negative(&values(|s| s.tp)),
            tr_pooled: PooledRate::of(successes, episodes)?,
        })
    }
}

/// Per tier, summarised over seeds.
pub type TierSummaries = PerTier<ScoreSummary>;

/// The summary per tier of one [`Tiers`] per seed.
fn tier_summaries(per_seed: &[Tiers]) -> TierSummaries {
    PerTier::from_fn(|t| {
        ScoreSummary::of(&per_seed.iter().filter_map(|x| x.get(t).copied()).collect::<Vec<_>>())
    })
}

/// A set's summary over seeds, overall and per tier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetSummary {
    /// Over every episode of the set.
    #[serde(flatten)]
    pub all: ScoreSummary,
    /// Per tier.
    pub tiers: TierSummaries,
}

/// One model (or the expert) over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelSummary {
    /// The paper's name.
    pub name: String,
    /// `base`, `hard`, `soft`, `expert`, or `dagger` for a DAgger row.
    pub kind: String,
    /// Base learner tokens.
    pub members: Vec<String>,
    /// On the validation episodes (the paper's 80 by default).
    #[serde(flatten)]
    pub validation: SetSummary,
    /// TR on the selection episodes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selection_tr: Option<SeedInterval>,
    /// On the extra validation maps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extra_validation: Option<SetSummary>,
    /// For a row whose model differs by seed (DAgger's best vote): each seed's `(seed, "kind name")`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub per_seed: Vec<(u64, String)>,
}

/// A chosen model (selected, or the optimistic best) over the seeds: which model each seed chose
/// and how the chosen models scored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChoiceSummary {
    /// How each seed chose.
    pub rule: String,
    /// Each seed's choice: `(seed, "kind name")`.
    pub per_seed: Vec<(u64, String)>,
    /// The chosen models' validation TR over the seeds.
    pub tr: SeedInterval,
    /// Their TR pooled over the validation episodes of every seed.
    pub tr_pooled: PooledRate,
    /// Their TR on the extra validation maps over the seeds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extra_validation_tr: Option<SeedInterval>,
}

/// `summary.json`: every model over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedsSummary {
    /// The version of lfdnav that ran.
    pub lfdnav_version: String,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Validation episodes per model and seed.
    pub episodes: usize,
    /// Selection episodes per model and seed.
    pub selection_episodes: usize,
    /// Extra validation episodes per model and seed.
    pub extra_validation_episodes: usize,
    /// The expert.
    pub expert: ModelSummary,
    /// The 26 models, in the paper's order.
    pub models: Vec<ModelSummary>,
    /// The sensor-only baselines.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub baselines: Vec<ModelSummary>,
    /// The DAgger rows.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dagger: Vec<ModelSummary>,
    /// The model each seed selected on the selection episodes, reported on the validation ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selected: Option<ChoiceSummary>,
    /// The model with each seed's highest validation TR: optimistic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_optimistic: Option<ChoiceSummary>,
    /// Seconds of the whole run.
    pub total_s: f64,
}

impl SeedsSummary {
    /// The summary of one [`Results`] per seed (all from the same protocol).
    pub fn of(runs: &[Results]) -> Result<SeedsSummary> {
        let Some(first) = runs.first() else { invalid!("no runs to summarise") };
        let model = |pick: &dyn Fn(&Results) -> Option<&ModelRecord>,
                     name: &str,
                     kind: &str|
         -> Result<ModelSummary> {
            let recs: Vec<&ModelRecord> = runs.iter().filter_map(pick).collect();
            if recs.len() != runs.len() {
                invalid!("{kind} {name}: in {} of {} runs", recs.len(), runs.len());
            }
            Ok(model_summary(name, kind, &recs[0].members, &recs))
        };
        let models = first
            .models
            .iter()
            .map(|m| {
                model(&|r| r.models.iter().find(|x| x.name == m.name && x.kind == m.kind), &m.name, &m.kind)
            })
            .collect::<Result<Vec<_>>>()?;
        let baselines = first
            .baselines
            .iter()
            .map(|m| model(&|r| r.baselines.iter().find(|x| x.name == m.name), &m.name, &m.kind))
            .collect::<Result<Vec<_>>>()?;
        // DAgger rows by their place (`--dagger-models`): the best vote may differ by seed.
        let dagger = (0..first.dagger.len())
            .map(|i| {
                let recs: Vec<&ModelRecord> =
                    runs.iter().filter_map(|r| r.dagger.get(i).map(|d| &d.model)).collect();
                if recs.len() != runs.len() {
                    invalid!("DAgger row {i}: in {} of {} runs", recs.len(), runs.len());
                }
                let same = recs.iter().all(|m| m.name == recs[0].name && m.kind == recs[0].kind);
                if same {
                    let m = recs[0];
                    let name =
                        if m.kind == "base" { m.name.clone() } else { format!("{} {}", m.kind, m.name) };
                    return Ok(model_summary(&name, "dagger", &m.members, &recs));
                }
                let mut m = model_summary("best vote", "dagger", &[], &recs);
                m.per_seed =
                    runs.iter().zip(&recs).map(|(r, x)| (r.seed, format!("{} {}", x.kind, x.name))).collect();
                Ok(m)
            })
            .collect::<Result<Vec<_>>>()?;
        let expert_scores: Vec<EpisodeScores> = runs
            .iter()
            .map(|r| {
                let s = r.expert;
                let successes = (s.tr / 100.0 * r.episodes as f64).round() as usize;
                EpisodeScores { episodes: r.episodes, successes, tr: s.tr, te_s: s.te_s, tp: s.tp }
            })
            .collect();
        let expert_tiers: Vec<Tiers> = runs.iter().filter_map(|r| r.expert_tiers).collect();
        let expert_extra: Vec<_> = runs.iter().filter_map(|r| r.expert_extra_validation).collect();
        let expert = ModelSummary {
            name: "expert".into(),
            kind: "expert".into(),
            members: Vec::new(),
            validation: SetSummary {
                all: ScoreSummary::of(&expert_scores).expect("at least one run"),
                tiers: tier_summaries(&expert_tiers),
            },
            selection_tr: None,
            per_seed: Vec::new(),
            extra_validation: set_summary(&expert_extra.iter().map(|x| (x.all, x.tiers)).collect::<Vec<_>>()),
        };
        Ok(SeedsSummary {
            lfdnav_version: env!("CARGO_PKG_VERSION").into(),
            seeds: runs.iter().map(|r| r.seed).collect(),
            episodes: first.episodes,
            selection_episodes: first.selection_episodes,
            extra_validation_episodes: first.extra_validation_episodes,
            expert,
            models,
            baselines,
            dagger,
            selected: choice_summary(runs, |r| r.selected.as_ref()),
            best_optimistic: choice_summary(runs, |r| r.best_optimistic.as_ref()),
            total_s: 0.0,
        })
    }
}

fn set_summary(per_seed: &[(EpisodeScores, Tiers)]) -> Option<SetSummary> {
    let all = ScoreSummary::of(&per_seed.iter().map(|x| x.0).collect::<Vec<_>>())?;
    Some(SetSummary { all, tiers: tier_summaries(&per_seed.iter().map(|x| x.1).collect::<Vec<_>>()) })
}

fn model_summary(name: &str, kind: &str, members: &[String], recs: &[&ModelRecord]) -> ModelSummary {
    let validation: Vec<(EpisodeScores, Tiers)> = recs
        .iter()
        .map(|r| {
            let o = &r.outcomes;
            let episodes = o.success + o.collision + o.loops + o.step_limit;
            let all = EpisodeScores { episodes, successes: o.success, tr: r.tr, te_s: r.te_s, tp: r.tp };
            (all, r.tiers.unwrap_or_default())
        })
        .collect();
    let selection: Vec<f64> = recs.iter().filter_map(|r| r.selection_tr).collect();
    let extra: Vec<(EpisodeScores, Tiers)> =
        recs.iter().filter_map(|r| r.extra_validation.map(|x| (x.all, x.tiers))).collect();
    ModelSummary {
        name: name.into(),
        kind: kind.into(),
        members: members.to_vec(),
        validation: set_summary(&validation).expect("one record per run"),
        selection_tr: SeedInterval::percent(&selection),
        extra_validation: set_summary(&extra),
        per_seed: Vec::new(),
    }
}

fn choice_summary(runs: &[Results], pick: impl Fn(&Results) -> Option<&Choice>) -> Option<ChoiceSummary> {
    let chosen: Vec<(&Results, &Choice)> = runs.iter().filter_map(|r| pick(r).map(|c| (r, c))).collect();
    if chosen.len() != runs.len() {
        return None;
    }
    let (successes, episodes) = chosen.iter().fold((0, 0), |(s, e), (r, c)| {
        let rec = r.models.iter().find(|m| m.name == c.name && m.kind == c.kind);
        (s + rec.map_or(0, |m| m.outcomes.success), e + r.episodes)
    });
    let extra: Vec<f64> = chosen.iter().filter_map(|(_, c)| c.extra_validation_tr).collect();
    Some(ChoiceSummary {
        rule: chosen[0].1.rule.clone(),
        per_seed: chosen.iter().map(|(r, c)| (r.seed, format!("{} {}", c.kind, c.name))).collect(),
        tr: SeedInterval::percent(&chosen.iter().map(|(_, c)| c.tr).collect::<Vec<_>>())?,
        tr_pooled: PooledRate::of(successes, episodes)?,
        extra_validation_tr: SeedInterval::percent(&extra),
    })
}

/// Checks the seeds of a multi-seed run: at least one, at most [`MAX_SEEDS`], each once; an
/// error names `seeds`.
///
/// ```
/// use lfdnav::experiments::seeds::check_seeds;
/// assert!(check_seeds(&[0, 1, 2]).is_ok());
/// assert!(check_seeds(&[]).unwrap_err().to_string().starts_with("seeds 0: give between 1 and"));
/// assert_eq!(check_seeds(&[3, 1, 3]).unwrap_err().to_string(), "seeds 3: given twice; give each seed once");
/// ```
pub fn check_seeds(seeds: &[u64]) -> Result<()> {
    if seeds.is_empty() || seeds.len() > MAX_SEEDS {
        return Err(Error::setting(
            "seeds",
            format!("{}: give between 1 and {MAX_SEEDS} seeds", seeds.len()),
        ));
    }
    let mut seen = HashSet::new();
    if let Some(s) = seeds.iter().find(|s| !seen.insert(**s)) {
        return Err(Error::setting("seeds", format!("{s}: given twice; give each seed once")));
    }
    Ok(())
}

/// Runs the pipeline for every seed of `p.seeds` (or `p.seed` alone when empty), the maps loaded
/// once; hands each seed's run to `each` (which writes its outputs) and returns the summary. The
/// seeds of `done` (records of an interrupted run, [`crate::run::journal`]) are not run again: their
/// records enter the summary as they are.
pub fn reproduce_seeds(
    p: &CheckedReproduce,
    done: &[(u64, Results)],
    progress: &dyn Progress,
    each: &mut dyn FnMut(&ReproduceSets, ReproduceRun) -> Result<()>,
) -> Result<SeedsSummary> {
    let t_all = Instant::now();
    let seeds = if p.seeds.is_empty() { vec![p.seed] } else { p.seeds.clone() };
    progress.stage("loading maps", 0);
    let t = Instant::now();
    let sets = ReproduceSets::load(p)?;
    let load_s = t.elapsed().as_secs_f64();
    progress.finish();
    let mut cache = SeedCache::default();
    let mut results = Vec::with_capacity(seeds.len());
    for (k, &seed) in seeds.iter().enumerate() {
        if seeds.len() > 1 {
            progress.note(&format!("seed {seed} ({} of {})", k + 1, seeds.len()));
        }
        if let Some((_, record)) = done.iter().find(|(s, _)| *s == seed) {
            progress.note(&format!("seed {seed}: reused from the journal"));
            results.push(record.clone());
            continue;
        }
        let mut run = reproduce_on(p, &sets, seed, &mut cache, progress)?;
        if k == 0 {
            run.timing.load_s = load_s;
            run.timing.paper_s += load_s;
        }
        results.push(run.results.clone());
        each(&sets, run)?;
    }
    let mut summary = SeedsSummary::of(&results)?;
    summary.total_s = t_all.elapsed().as_secs_f64();
    Ok(summary)
}

/// `summary.csv`: one line per model, set and tier (`all` first), with the intervals.
pub fn summary_csv(s: &SeedsSummary) -> String {
    let mut out = String::from(
        "model,kind,members,set,tier,seeds,tr_mean,tr_sd,tr_ci95_low,tr_ci95_high,tr_pooled,tr_wilson95_low,\
tr_wilson95_high,episodes,te_s_mean,te_s_ci95_low,te_s_ci95_high,tp_mean,tp_ci95_low,tp_ci95_high\n",
    );
    let f = |v: Option<f64>, d: usize| v.map(|x| format!("{x:.d$}")).unwrap_or_default();
    let interval = |i: Option<&SeedInterval>, d: usize| {
        let lo = i.and_then(|i| i.ci95).map(|c| c[0]);
        let hi = i.and_then(|i| i.ci95).map(|c| c[1]);
        format!("{},{},{}", f(i.map(|i| i.mean), d), f(lo, d), f(hi, d))
    };
    let mut line = |m: &ModelSummary, set: &str, tier: &str, x: &ScoreSummary| {
        out.push_str(&format!(
            "{},{},{},{set},{tier},{},{:.4},{},{},{},{:.4},{:.4},{:.4},{},{},{}\n",
            m.name,
            m.kind,
            m.members.join("+"),
            x.tr.n,
            x.tr.mean,
            f(x.tr.sd, 4),
            f(x.tr.ci95.map(|c| c[0]), 4),
            f(x.tr.ci95.map(|c| c[1]), 4),
            x.tr_pooled.rate,
            x.tr_pooled.wilson95[0],
            x.tr_pooled.wilson95[1],
            x.tr_pooled.episodes,
            interval(x.te_s.as_ref(), 6),
            interval(x.tp.as_ref(), 4),
        ));
    };
    for m in std::iter::once(&s.expert).chain(&s.models).chain(&s.baselines).chain(&s.dagger) {
        for (set, summary) in
            [("validation", Some(&m.validation)), ("extra_validation", m.extra_validation.as_ref())]
        {
            let Some(summary) = summary else { continue };
            line(m, set, "all", &summary.all);
            for t in Tier::ALL {
                if let Some(x) = summary.tiers.get(t) {
                    line(m, set, t.name(), x);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{OutcomeCounts, Scores};

    fn results(seed: u64, tr: f64, successes: usize) -> Results {
        let rec = ModelRecord {
            name: "RF".into(),
            kind: "base".into(),
            members: vec!["rf".into()],
            fit_s: None,
            us_per_step: None,
            accuracy: None,
            precision: None,
            recall: None,
            f1: None,
            tr,
            te_s: Some(0.1),
            tp: Some(70.0 + seed as f64),
            outcomes: OutcomeCounts {
                success: successes,
                collision: 80 - successes,
                loops: 0,
                step_limit: 0,
            },
            tiers: None,
            selection_tr: Some(tr),
            extra_validation: None,
            episodes: None,
        };
        let choice = Choice {
            name: "RF".into(),
            kind: "base".into(),
            rule: "r".into(),
            selection_tr: Some(tr),
            tr,
            extra_validation_tr: None,
        };
        Results {
            lfdnav_version: String::new(),
            seed,
            episodes: 80,
            test_fraction: None,
            class_weight: None,
            expert: Scores { tr: 100.0, te_s: None, tp: Some(60.0) },
            models: vec![rec],
            baselines: vec![],
            dagger: vec![],
            expert_tiers: None,
            selection_episodes: 120,
            selected: Some(choice.clone()),
            best_optimistic: Some(choice),
            extra_validation_episodes: 0,
            expert_extra_validation: None,
        }
    }

    #[test]
    fn a_dagger_row_whose_model_differs_by_seed_is_summarised_by_its_place() {
        let mut runs = [results(0, 85.0, 68), results(1, 87.5, 70)];
        for (r, name) in runs.iter_mut().zip(["RF-BAG", "RF-ADA"]) {
            let mut model = r.models[0].clone();
            model.name = name.into();
            model.kind = "soft".into();
            r.dagger.push(crate::report::DaggerRecord {
                spec: format!("soft:{name}"),
                beta_schedule: "constant:0.5".into(),
                teacher: Default::default(),
                rounds: vec![],
                model,
            });
        }
        let s = SeedsSummary::of(&runs).unwrap();
        assert_eq!(s.dagger.len(), 1);
        assert_eq!((s.dagger[0].name.as_str(), s.dagger[0].validation.all.tr.mean), ("best vote", 86.25));
        assert_eq!(s.dagger[0].per_seed, [(0, "soft RF-BAG".to_string()), (1, "soft RF-ADA".into())]);
        runs[1].dagger.clear();
        assert!(SeedsSummary::of(&runs).unwrap_err().to_string().contains("DAgger row 0: in 1 of 2 runs"));
    }

    #[test]
    fn the_summary_of_three_seeds_by_hand() {
        // TR 85, 87.5, 90 (68, 70, 72 of 80): mean 87.5, sd 2.5, t(0.975; 2) = 4.3027,
        // half-width 6.2104; pooled 210 / 240 = 87.5 %.
        let runs = [results(0, 85.0, 68), results(1, 87.5, 70), results(2, 90.0, 72)];
        let s = SeedsSummary::of(&runs).unwrap();
        let rf = &s.models[0].validation.all;
        assert_eq!((rf.tr.mean, rf.tr.sd), (87.5, Some(2.5)));
        assert!((rf.tr.half_width() - 6.2104).abs() < 1e-3);
        assert_eq!((rf.tr_pooled.successes, rf.tr_pooled.episodes, rf.tr_pooled.rate), (210, 240, 87.5));
        assert_eq!(rf.tp.unwrap().mean, 71.0);
        let sel = s.selected.clone().unwrap();
        assert_eq!(sel.per_seed, [(0, "base RF".to_string()), (1, "base RF".into()), (2, "base RF".into())]);
        assert_eq!(sel.tr_pooled.successes, 210);
        assert_eq!(s.expert.validation.all.tr_pooled.successes, 240);
        let md = crate::experiments::results_md::results_md(&s, "lfdnav reproduce --seeds 3");
        assert!(
            md.contains(
                "| Random forest | 87.50 ± 6.21 | 77.5 | 87.50 [82.7, 91.1] | 0.1000 ± 0.0000 | 0.27 |"
            ),
            "{md}"
        );
        assert!(md.contains("validation TR **87.50 ± 6.21 %**"), "{md}");
        let one = crate::experiments::results_md::results_md(
            &SeedsSummary::of(&runs[..1]).unwrap(),
            "lfdnav reproduce",
        );
        assert!(one.contains("| Random forest | 85.00 | 77.5 |"), "{one}");
        let csv = summary_csv(&s);
        assert!(
            csv.lines()
                .nth(2)
                .unwrap()
                .starts_with("RF,base,rf,validation,all,3,87.5000,2.5000,81.2897,93.7103,87.5000"),
            "{csv}"
        );
    }
    #[test]
    fn intervals_stay_inside_the_range_of_their_quantity() {
        // TR 95, 100, 100: mean + t·sd/√n is above 100; TE 0.0001, 0.0002, 0.004 s: mean − t·sd/√n
        // is below zero. Both are clipped; the report's ± stays the t interval's.
        let mut runs = [results(0, 95.0, 76), results(1, 100.0, 80), results(2, 100.0, 80)];
        for (r, te) in runs.iter_mut().zip([0.0001, 0.0002, 0.004]) {
            r.models[0].te_s = Some(te);
        }
        let s = SeedsSummary::of(&runs).unwrap();
        let rf = &s.models[0].validation.all;
        assert_eq!(rf.tr.ci95.unwrap()[1], 100.0);
        assert!(rf.tr.half_width() > 100.0 - rf.tr.mean);
        assert_eq!(rf.te_s.unwrap().ci95.unwrap()[0], 0.0);
        assert!(s.selected.as_ref().unwrap().tr.ci95.unwrap()[1] <= 100.0);
        let csv = summary_csv(&s);
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        for line in csv.lines().skip(1) {
            for (name, v) in header.iter().zip(line.split(',')) {
                if name.ends_with("_low") || name.ends_with("_high") {
                    let v: f64 = v.parse().unwrap_or(0.0);
                    assert!(v >= 0.0 && (!name.starts_with("tr_") || v <= 100.0), "{name} = {v}: {line}");
                }
            }
        }
    }
}
