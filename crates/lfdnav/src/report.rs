//! What the commands report: the `results.json` schema, and the paper's own numbers for the
//! tables that set ours beside them.

use serde::{Deserialize, Serialize};

pub use crate::tiers::{EpisodeScores, SetScores, Tiers};

/// TR/TE/TP of a set of episodes (TE and TP are `null` in JSON when no episode succeeded).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Scores {
    /// Success rate in percent.
    pub tr: f64,
    /// Mean wall time of the successful episodes, seconds.
    pub te_s: Option<f64>,
    /// Mean path length of the successful episodes, cells.
    pub tp: Option<f64>,
}

/// Outcome counts of a set of episodes.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq, Eq)]
pub struct OutcomeCounts {
    /// Reached the goal.
    pub success: usize,
    /// Hit an obstacle or the border (or cut a corner).
    pub collision: usize,
    /// Revisited a (cell, heading) with a deterministic policy: would cycle forever.
    #[serde(rename = "loop")]
    pub loops: usize,
    /// Ran out of steps.
    pub step_limit: usize,
}

impl From<&lfdnav_core::episode::Summary> for OutcomeCounts {
    fn from(s: &lfdnav_core::episode::Summary) -> Self {
        OutcomeCounts {
            success: s.successes,
            collision: s.collisions,
            loops: s.loops,
            step_limit: s.step_limits,
        }
    }
}

/// One episode of `lfdnav eval --json`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct EpisodeRecord {
    /// Map file, relative to the map folder.
    pub map: String,
    /// Start column.
    pub sx: i32,
    /// Start row.
    pub sy: i32,
    /// Goal column.
    pub gx: i32,
    /// Goal row.
    pub gy: i32,
    /// `success`, `collision`, `loop` or `step_limit`.
    pub outcome: String,
    /// Steps taken.
    pub steps: usize,
    /// Path length (1 per straight step, √2 per diagonal).
    pub length: f64,
    /// The A\* expert's optimal path length of the route (`None`: the goal is unreachable).
    #[serde(default)]
    pub optimal_length: Option<f64>,
    /// Wall time of the episode, inference included.
    pub time_s: f64,
    /// Start and goal `[sx, sy, gx, gy]` in metres in the map frame (maps with a resolution).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub endpoints_m: Option<[f64; 4]>,
    /// Path length in metres (maps with a resolution).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
}

/// One model's entry in `results.json` / `eval --json`.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct ModelRecord {
    /// The paper's name (`RF`, `RF-XGB`, ...) or the file stem for other models.
    pub name: String,
    /// `base`, `hard`, `soft` (or `xgboost` for an imported XGBoost model).
    pub kind: String,
    /// Base learner tokens (`rf`, `xgb`, `ada`, `bag`).
    pub members: Vec<String>,
    /// Fit seconds (for a vote: the sum of its members').
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit_s: Option<f64>,
    /// Held-out accuracy, percent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<f64>,
    /// Held-out precision, support-weighted (scikit-learn's `average="weighted"`), percent;
    /// `training.csv` has the macro averages too.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub precision: Option<f64>,
    /// Held-out recall, support-weighted: equal to the accuracy by construction, percent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recall: Option<f64>,
    /// Held-out F1, support-weighted, percent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f1: Option<f64>,
    /// Success rate, percent.
    pub tr: f64,
    /// Mean wall time of successful episodes.
    pub te_s: Option<f64>,
    /// Mean path length of successful episodes.
    pub tp: Option<f64>,
    /// Microseconds per step over all the episodes (wall time over steps, the episode step and
    /// the policy's inference included; [`crate::evaluation::us_per_step`]).
    #[serde(default)]
    pub us_per_step: Option<f64>,
    /// Outcome counts.
    pub outcomes: OutcomeCounts,
    /// TR, TE and TP per tier of the episodes (maps whose names name a tier).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tiers: Option<Tiers>,
    /// TR on the selection episodes ([`Results::selected`] is chosen by it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selection_tr: Option<f64>,
    /// The scores on the extra validation maps (`--validation-maps`), apart from the paper's 80.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extra_validation: Option<SetScores>,
    /// Every episode (only in `eval --json`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub episodes: Option<Vec<EpisodeRecord>>,
}

/// A model chosen among the 26 by a rule: its name and the rule.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Choice {
    /// The paper's name.
    pub name: String,
    /// `base`, `hard` or `soft`.
    pub kind: String,
    /// How it was chosen.
    pub rule: String,
    /// Its TR on the selection episodes.
    pub selection_tr: Option<f64>,
    /// Its TR on the validation episodes.
    pub tr: f64,
    /// Its TR on the extra validation maps (when asked for).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extra_validation_tr: Option<f64>,
}

/// `results.json` as `lfdnav reproduce` writes it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Results {
    /// The version of lfdnav that made the file.
    pub lfdnav_version: String,
    /// The seed.
    pub seed: u64,
    /// Episodes per model.
    pub episodes: usize,
    /// The fraction of the demonstrations held out for the training metrics (`--test-fraction`);
    /// the models were fitted on the rest. Absent in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test_fraction: Option<f64>,
    /// The class weights of the training rows (`--class-weight`: `none`, `balanced`, ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub class_weight: Option<String>,
    /// The expert's own scores.
    pub expert: Scores,
    /// The 26 models (and any extra rows).
    pub models: Vec<ModelRecord>,
    /// The sensor-only baselines (`bug2`, `replan`; kind `baseline`) on the same episodes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub baselines: Vec<ModelRecord>,
    /// Beyond the paper: DAgger runs beside the behaviour-cloning rows (absent when none ran).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dagger: Vec<DaggerRecord>,
    /// The expert's scores per tier.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expert_tiers: Option<Tiers>,
    /// Episodes of the selection set (generated paper-style maps with the paper's two routes,
    /// seeds apart from training and validation); 0 when none ran.
    #[serde(default)]
    pub selection_episodes: usize,
    /// The model with the highest TR on the selection episodes (the first in the paper's order
    /// on ties), reported on the validation episodes: the honest "best".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selected: Option<Choice>,
    /// The model with the highest TR on the validation episodes themselves: optimistic, since it
    /// is chosen on the episodes it is reported on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_optimistic: Option<Choice>,
    /// Episodes of the extra validation maps (`--validation-maps`); 0 when none ran.
    #[serde(default)]
    pub extra_validation_episodes: usize,
    /// The expert on the extra validation maps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expert_extra_validation: Option<SetScores>,
}

/// One round of a DAgger run, as `results.json` records it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct DaggerRoundRecord {
    /// 0 = behaviour cloning on all the demonstrations.
    pub round: usize,
    /// Probability that the expert's action was executed in this round's rollouts.
    pub beta: f64,
    /// Aggregated rows the round's model was fitted on.
    pub rows: usize,
    /// Fit seconds of the round's model.
    pub fit_s: f64,
    /// Validation success rate, percent.
    pub tr: f64,
    /// Validation outcome counts.
    pub outcomes: OutcomeCounts,
}

/// A DAgger run of one model spec in `lfdnav reproduce`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct DaggerRecord {
    /// The spec trained (`rf`, `xgb`, `soft:rf+bag`, ...).
    pub spec: String,
    /// The β schedule.
    pub beta_schedule: String,
    /// Who labelled the states (`expert` in files from before teachers were recorded).
    #[serde(default)]
    pub teacher: lfdnav_core::teacher::Teacher,
    /// Every round, round 0 first.
    pub rounds: Vec<DaggerRoundRecord>,
    /// The final round's model on the validation episodes (`fit_s`: its last fit).
    pub model: ModelRecord,
}

/// The paper's Table 2 (base models): name, TR %, TE s, TP.
pub const PAPER_TABLE2: [(&str, &str, f64, f64, f64); 4] = [
    ("XGB", "XGBoost", 75.0, 0.45, 60.16),
    ("ADA", "AdaBoost", 71.25, 0.89, 77.80),
    ("BAG", "Bagging", 3.75, 1.54, 57.0),
    ("RF", "Random forest", 77.5, 0.27, 65.7),
];

/// The paper's Table 3 (voting): the combination's name (lfdnav's, [`crate::spec::PAPER_COMBINATIONS`];
/// `docs/paper.md` gives the paper's own labels), then hard TR, TE, TP and soft TR, TE, TP.
pub const PAPER_TABLE3: [(&str, [f64; 6]); 11] = [
    ("RF-ADA", [82.50, 1.76, 81.34, 83.75, 1.52, 68.77]),
    ("RF-BAG", [8.75, 1.72, 58.85, 40.0, 2.44, 59.96]),
    ("RF-XGB", [87.50, 1.82, 71.98, 85.0, 1.7, 66.7]),
    ("XGB-ADA", [78.75, 2.19, 74.52, 75.0, 1.8, 60.16]),
    ("XGB-BAG", [6.25, 2.42, 58.2, 62.5, 3.04, 58.84]),
    ("ADA-BAG", [8.75, 3.02, 61.0, 40.0, 2.6, 65.11]),
    ("RF-ADA-BAG", [38.75, 3.18, 65.19, 51.25, 3.00, 60.04]),
    ("RF-XGB-ADA", [85.0, 3.05, 64.45, 82.5, 3.18, 67.69]),
    ("RF-XGB-BAG", [63.75, 4.08, 59.96, 78.75, 4.07, 57.88]),
    ("XGB-ADA-BAG", [37.5, 4.21, 60.1, 62.5, 4.28, 58.7]),
    ("RF-ADA-BAG-XGB", [87.5, 5.98, 66.02, 81.25, 5.37, 58.84]),
];

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}")).unwrap_or_default()
}

/// A metric of Tables 2 and 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Success rate, percent.
    Tr,
    /// Mean time of the successful episodes, seconds.
    Te,
    /// Mean path length of the successful episodes, cells.
    Tp,
}

impl Metric {
    /// Digits the tables print this metric with.
    pub fn digits(self) -> usize {
        match self {
            Metric::Tr | Metric::Tp => 2,
            Metric::Te => 4,
        }
    }
}

/// A record's value of `metric`, as the tables print it (empty when it has none).
fn record_cell(models: &[ModelRecord], name: &str, kind: &str, metric: Metric) -> String {
    let m = models.iter().find(|m| m.name == name && m.kind == kind);
    let v = m.and_then(|m| match metric {
        Metric::Tr => Some(m.tr),
        Metric::Te => m.te_s,
        Metric::Tp => m.tp,
    });
    opt(v, metric.digits())
}

/// `dagger.csv`: one line per DAgger run and round (`model,kind,members,round,beta,rows,fit_s,
/// tr,success,collision,loop,step_limit`).
pub fn dagger_csv(runs: &[DaggerRecord]) -> String {
    let mut csv =
        String::from("model,kind,members,round,beta,rows,fit_s,tr,success,collision,loop,step_limit\n");
    for d in runs {
        let m = &d.model;
        for r in &d.rounds {
            let o = &r.outcomes;
            csv.push_str(&format!(
                "{},{},{},{},{},{},{:.3},{},{},{},{},{}\n",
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
            ));
        }
    }
    csv
}

/// `table2.csv`: rows TR, TE, TP; for each base model our value and the paper's.
pub fn table2_csv(models: &[ModelRecord]) -> String {
    table2_csv_with(&|name, kind, metric| record_cell(models, name, kind, metric))
}

/// `table2.csv` with our cells from `cell(name, kind, metric)` (one run's value, or a mean with
/// its interval over seeds).
pub fn table2_csv_with(cell: &dyn Fn(&str, &str, Metric) -> String) -> String {
    let mut s = String::from("metric");
    for (_, label, ..) in PAPER_TABLE2 {
        s.push_str(&format!(",{label},{label} (paper)"));
    }
    s.push('\n');
    for (row, idx, metric) in [("TR", 0usize, Metric::Tr), ("TE (s)", 1, Metric::Te), ("TP", 2, Metric::Tp)] {
        s.push_str(row);
        for (name, _, tr, te, tp) in PAPER_TABLE2 {
            let paper = [tr, te, tp][idx];
            s.push_str(&format!(",{},{paper}", cell(name, "base", metric)));
        }
        s.push('\n');
    }
    s
}

/// `table3.csv`: one row per combination, hard then soft TR/TE/TP, each beside the paper's.
pub fn table3_csv(models: &[ModelRecord]) -> String {
    table3_csv_with(&|name, kind, metric| record_cell(models, name, kind, metric))
}

/// `table3.csv` with our cells from `cell(name, kind, metric)`.
pub fn table3_csv_with(cell: &dyn Fn(&str, &str, Metric) -> String) -> String {
    let mut s = String::from(
        "combination,hard TR,hard TR (paper),hard TE,hard TE (paper),hard TP,hard TP (paper),\
soft TR,soft TR (paper),soft TE,soft TE (paper),soft TP,soft TP (paper)\n",
    );
    for (name, paper) in PAPER_TABLE3 {
        s.push_str(name);
        for (k, kind) in ["hard", "soft"].iter().enumerate() {
            for (i, metric) in [Metric::Tr, Metric::Te, Metric::Tp].into_iter().enumerate() {
                s.push_str(&format!(",{},{}", cell(name, kind, metric), paper[k * 3 + i]));
            }
        }
        s.push('\n');
    }
    s
}

/// The paper's TR for a model (by our name and kind), when the paper reports it.
pub fn paper_tr(name: &str, kind: &str) -> Option<f64> {
    match kind {
        "base" => PAPER_TABLE2.iter().find(|r| r.0 == name).map(|r| r.2),
        "hard" => PAPER_TABLE3.iter().find(|r| r.0 == name).map(|r| r.1[0]),
        "soft" => PAPER_TABLE3.iter().find(|r| r.0 == name).map(|r| r.1[3]),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(name: &str, kind: &str, tr: f64) -> ModelRecord {
        ModelRecord {
            name: name.into(),
            kind: kind.into(),
            members: vec![],
            fit_s: None,
            us_per_step: None,
            accuracy: None,
            precision: None,
            recall: None,
            f1: None,
            tr,
            te_s: Some(0.01),
            tp: Some(70.0),
            outcomes: OutcomeCounts::default(),
            tiers: None,
            selection_tr: None,
            extra_validation: None,
            episodes: None,
        }
    }

    #[test]
    fn tables_put_paper_beside_ours() {
        let models = vec![record("RF", "base", 90.0), record("RF-XGB", "hard", 50.0)];
        let t2 = table2_csv(&models);
        let lines: Vec<&str> = t2.lines().collect();
        assert_eq!(lines.len(), 4);
        assert!(lines[1].starts_with("TR,,75,,71.25,,3.75,90.00,77.5"), "{}", lines[1]);
        let t3 = table3_csv(&models);
        let rf_xgb = t3.lines().find(|l| l.starts_with("RF-XGB,")).unwrap();
        assert!(rf_xgb.starts_with("RF-XGB,50.00,87.5,0.0100,1.82,70.00,71.98,,85,"), "{rf_xgb}");
        assert_eq!(t3.lines().count(), 12);
        assert_eq!(paper_tr("RF-ADA-BAG-XGB", "hard"), Some(87.5));
    }

    #[test]
    fn loop_field_is_named_loop() {
        let j = serde_json::to_value(OutcomeCounts { loops: 3, ..Default::default() }).unwrap();
        assert_eq!(j["loop"], 3);
    }
}
