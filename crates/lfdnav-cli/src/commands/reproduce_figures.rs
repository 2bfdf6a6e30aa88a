//! The figures of `lfdnav reproduce` (the paper's Figures 1–2 and 5–9, and TR per model), its
//! `training.csv` with the paper's values beside ours, and `--save-models`.
//!
//! Models appear in the order of the paper's tables: the base models as in Table 2
//! ([`PAPER_TABLE2`]), the votes as in Table 3 ([`PAPER_TABLE3`]), hard then soft, each under the
//! label the tables print. Precision, recall and F1 are macro averages over the 8 actions (every
//! action counts the same): the support-weighted recall equals the accuracy by construction.

use std::path::Path;

use anyhow::{Context, Result};
use lfdnav::core::episode::{EpisodeResult, Outcome};
use lfdnav::core::robot::Pose;
use lfdnav::experiments::paper_training::paper_training;
use lfdnav::experiments::reproduce::{ReproduceRun, ReproduceSets};
use lfdnav::loaded::LoadedSet;
use lfdnav::report::{paper_tr, ModelRecord, PAPER_TABLE2, PAPER_TABLE3};
use lfdnav::tiers::Tier;
use lfdnav::training::Trained;
use plotters::style::RGBColor;

use crate::plots::{
    bar_chart, map_sheet, percent_range, sensing_figure, BarChart, BarPanel, MapMarker, MapPanel, MapPath,
    Mark, MeanLines, SensingScene, Series, PALETTE,
};

/// The indices of the models in the tables' order, with their labels: base models, hard votes,
/// soft votes (models the tables do not name follow, under their own names).
struct Order {
    base: Vec<(usize, String)>,
    hard: Vec<(usize, String)>,
    soft: Vec<(usize, String)>,
}

impl Order {
    fn of(trained: &[Trained]) -> Order {
        let find = |name: &str, kind: &str| {
            trained.iter().position(|t| t.spec.name() == name && t.spec.kind() == kind)
        };
        let mut used = vec![false; trained.len()];
        let mut take = |names: Vec<&str>, kind: &str| -> Vec<(usize, String)> {
            names
                .into_iter()
                .filter_map(|name| find(name, kind).map(|i| (i, name.to_string())))
                .inspect(|(i, _)| used[*i] = true)
                .collect()
        };
        let mut base = take(PAPER_TABLE2.iter().map(|r| r.0).collect(), "base");
        let mut hard = take(PAPER_TABLE3.iter().map(|r| r.0).collect(), "hard");
        let mut soft = take(PAPER_TABLE3.iter().map(|r| r.0).collect(), "soft");
        for (i, t) in trained.iter().enumerate().filter(|(i, _)| !used[*i]) {
            let entry = (i, t.spec.name());
            match t.spec.kind() {
                "hard" => hard.push(entry),
                "soft" => soft.push(entry),
                _ => base.push(entry),
            }
        }
        Order { base, hard, soft }
    }
}

/// The label of record `r` in titles: `RF`, `hard RF-XGB`.
fn record_label(r: &ModelRecord) -> String {
    if r.kind == "base" {
        r.name.clone()
    } else {
        format!("{} {}", r.kind, r.name)
    }
}

/// Writes every figure of a run into `out`.
pub fn figures(out: &Path, run: &ReproduceRun, sets: &ReproduceSets) -> Result<()> {
    let order = Order::of(&run.trained);
    training_figures(out, &run.trained, &order)?;
    tr_figure(out, &run.results.models, &order)?;
    tier_figure(out, &run.results, &order)?;
    maps_figure(out, &sets.validation)?;
    let chosen = run.selected.unwrap_or(run.best);
    let how =
        if run.selected.is_some() { "selected on the selection maps" } else { "best on these episodes" };
    let label = format!("{} ({how})", record_label(&run.results.models[chosen]));
    trajectory_figure(out, &sets.validation, &label, &run.episodes[chosen], &run.expert)?;
    sensing(out, &sets.validation, &run.expert)?;
    Ok(())
}

const MACRO: &str = "macro average over the 8 actions";

/// Figures 6–8: the base models' four metrics, the votes' precision and F1, the fit times.
fn training_figures(out: &Path, trained: &[Trained], order: &Order) -> Result<()> {
    // Figure 6: one group per metric, one bar per base model; the mean over the four models of
    // each metric across its group.
    type Pick = fn(&Trained) -> f64;
    let metrics: [(&str, Pick); 4] = [
        ("accuracy", |t| t.metrics.accuracy),
        ("precision", |t| t.metrics.macro_precision),
        ("recall", |t| t.metrics.macro_recall),
        ("F1", |t| t.metrics.macro_f1),
    ];
    let base_series: Vec<Series> = order
        .base
        .iter()
        .map(|(i, label)| Series {
            name: label.clone(),
            values: metrics.iter().map(|(_, f)| f(&trained[*i])).collect(),
        })
        .collect();
    let base_paper: Vec<Series> = order
        .base
        .iter()
        .map(|(i, label)| {
            let (acc, prec, _) = paper_training(&trained[*i].spec.name(), "base");
            Series {
                name: label.clone(),
                values: vec![acc.unwrap_or(f64::NAN), prec.unwrap_or(f64::NAN), f64::NAN, f64::NAN],
            }
        })
        .collect();
    let range = percent_range(base_series.iter().flat_map(|s| s.values.clone()));
    bar_chart(
        &out.join("fig6_training_base.png"),
        &BarChart {
            title: "Fig. 6: training metrics of the base models (held-out rows)".into(),
            value_desc: format!(
                "% — precision, recall, F1: {MACRO}; axis from {:.0} to {:.0} %",
                range.0, range.1
            ),
            range,
            panels: vec![BarPanel {
                title: "base models".into(),
                categories: metrics.iter().map(|(n, _)| n.to_string()).collect(),
                series: base_series,
                paper: base_paper,
            }],
            means: MeanLines::PerCategory,
            digits: 1,
            paper_label: "the paper's accuracy".into(),
        },
    )?;
    // Figure 7: precision and F1 of the 22 votes, hard above soft; the mean of each metric over
    // the 11 votes of a kind as a dashed line.
    let vote_panel = |kind: &str, rows: &[(usize, String)]| BarPanel {
        title: format!("{kind} voting"),
        categories: rows.iter().map(|(_, l)| l.clone()).collect(),
        series: vec![
            Series {
                name: "precision".into(),
                values: rows.iter().map(|(i, _)| trained[*i].metrics.macro_precision).collect(),
            },
            Series {
                name: "F1".into(),
                values: rows.iter().map(|(i, _)| trained[*i].metrics.macro_f1).collect(),
            },
        ],
        paper: vec![Series {
            name: "precision".into(),
            values: rows
                .iter()
                .map(|(i, _)| paper_training(&trained[*i].spec.name(), kind).1.unwrap_or(f64::NAN))
                .collect(),
        }],
    };
    let panels = vec![vote_panel("hard", &order.hard), vote_panel("soft", &order.soft)];
    let range = percent_range(panels.iter().flat_map(|p| p.series.iter().flat_map(|s| s.values.clone())));
    bar_chart(
        &out.join("fig7_training_votes.png"),
        &BarChart {
            title: "Fig. 7: precision and F1 of the 22 voting ensembles (held-out rows)".into(),
            value_desc: format!("% — {MACRO}; axis from {:.0} to {:.0} %", range.0, range.1),
            range,
            panels,
            means: MeanLines::PerSeries,
            digits: 1,
            paper_label: "the paper's precision (it does not say how it averages)".into(),
        },
    )?;
    // Figure 8: fit seconds of the 26 models.
    let time_panel = |title: &str, rows: &[(usize, String)]| BarPanel {
        title: title.into(),
        categories: rows.iter().map(|(_, l)| l.clone()).collect(),
        series: vec![Series {
            name: "fit seconds".into(),
            values: rows.iter().map(|(i, _)| trained[*i].fit_s).collect(),
        }],
        paper: vec![Series {
            name: "fit seconds".into(),
            values: rows
                .iter()
                .map(|(i, _)| {
                    let t = &trained[*i];
                    paper_training(&t.spec.name(), t.spec.kind()).2.unwrap_or(f64::NAN)
                })
                .collect(),
        }],
    };
    let panels = vec![
        time_panel("base models", &order.base),
        time_panel("hard voting (the sum of the members' fits)", &order.hard),
        time_panel("soft voting (the sum of the members' fits)", &order.soft),
    ];
    let max = trained.iter().map(|t| t.fit_s).chain([2.36]).fold(0.0, f64::max);
    bar_chart(
        &out.join("fig8_training_times.png"),
        &BarChart {
            title: "Fig. 8: training time of the 26 models".into(),
            value_desc: "fit seconds (this machine; the paper's RF: 2.36 s on an Intel i3-2348M)".into(),
            range: (0.0, (max * 1.08).max(0.01)),
            panels,
            means: MeanLines::None,
            digits: 2,
            paper_label: "the paper's fit time (its machine)".into(),
        },
    )?;
    Ok(())
}

/// `tr_per_tier.png`: TR of every model (and of the sensor-only baselines) per tier of the
/// validation episodes; nothing when the maps' names name no tier.
fn tier_figure(out: &Path, results: &lfdnav::report::Results, order: &Order) -> Result<()> {
    let records = &results.models;
    if records.iter().all(|r| r.tiers.is_none()) {
        return Ok(());
    }
    let tier_series = |rows: &[&ModelRecord]| -> Vec<Series> {
        Tier::ALL
            .iter()
            .map(|&t| Series {
                name: t.name().into(),
                values: rows
                    .iter()
                    .map(|r| r.tiers.as_ref().and_then(|x| x.get(t)).map_or(f64::NAN, |x| x.tr))
                    .collect(),
            })
            .collect()
    };
    let panel = |title: &str, rows: Vec<&ModelRecord>| BarPanel {
        title: title.into(),
        categories: rows.iter().map(|r| record_label(r)).collect(),
        series: tier_series(&rows),
        paper: Vec::new(),
    };
    let pick = |idx: &[(usize, String)]| idx.iter().map(|(i, _)| &records[*i]).collect::<Vec<_>>();
    let counts = Tier::ALL
        .iter()
        .filter_map(|&t| records[0].tiers.as_ref()?.get(t).map(|x| format!("{} {}", t.name(), x.episodes)))
        .collect::<Vec<_>>()
        .join(", ")
        + " episodes";
    let mut panels = Vec::new();
    if !results.baselines.is_empty() {
        panels.push(panel("sensor-only baselines (no learning)", results.baselines.iter().collect()));
    }
    panels.push(panel("base models", pick(&order.base)));
    panels.push(panel("hard voting", pick(&order.hard)));
    panels.push(panel("soft voting", pick(&order.soft)));
    bar_chart(
        &out.join("tr_per_tier.png"),
        &BarChart {
            title: format!("Success rate TR per tier of the validation maps ({counts})"),
            value_desc: "TR %, axis from 0 to 100 %".into(),
            range: (0.0, 100.0),
            panels,
            means: MeanLines::None,
            digits: 0,
            paper_label: String::new(),
        },
    )
}

/// `tr_per_model.png`: TR of every model on the validation episodes beside the paper's.
fn tr_figure(out: &Path, records: &[ModelRecord], order: &Order) -> Result<()> {
    let panel = |title: &str, rows: &[(usize, String)]| BarPanel {
        title: title.into(),
        categories: rows.iter().map(|(_, l)| l.clone()).collect(),
        series: vec![
            Series { name: "lfdnav".into(), values: rows.iter().map(|(i, _)| records[*i].tr).collect() },
            Series {
                name: "paper".into(),
                values: rows
                    .iter()
                    .map(|(i, _)| paper_tr(&records[*i].name, &records[*i].kind).unwrap_or(f64::NAN))
                    .collect(),
            },
        ],
        paper: Vec::new(),
    };
    bar_chart(
        &out.join("tr_per_model.png"),
        &BarChart {
            title: "Success rate TR on the validation episodes (Tables 2 and 3)".into(),
            value_desc: "TR %, axis from 0 to 100 %".into(),
            range: (0.0, 100.0),
            panels: vec![
                panel("base models", &order.base),
                panel("hard voting", &order.hard),
                panel("soft voting", &order.soft),
            ],
            means: MeanLines::None,
            digits: 1,
            paper_label: String::new(),
        },
    )
}

fn blocked_of(set: &LoadedSet, map: usize) -> (usize, usize, Vec<bool>) {
    let g = set.worlds[map].grid();
    (g.width(), g.height(), g.cells().to_vec())
}

const START: RGBColor = RGBColor(0, 150, 0);
const GOAL: RGBColor = RGBColor(214, 39, 40);
const ROBOT: RGBColor = RGBColor(20, 60, 160);
const EXPERT: RGBColor = RGBColor(255, 140, 0);

/// Figure 5: the first validation map of each tier, the routes on it marked (start, goal).
fn maps_figure(out: &Path, val: &LoadedSet) -> Result<()> {
    let maps = val.set.maps();
    let mut chosen: Vec<(String, usize)> = Tier::ALL
        .iter()
        .filter_map(|&t| {
            maps.iter().position(|m| Tier::of_map(&m.name) == Some(t)).map(|i| (t.name().to_string(), i))
        })
        .collect();
    if chosen.is_empty() {
        // A set whose maps name no tier: its first maps.
        chosen = (0..maps.len().min(4)).map(|i| ("map".to_string(), i)).collect();
    }
    let colours = [(START, GOAL), (PALETTE[4], PALETTE[1])];
    let panels: Vec<MapPanel> = chosen
        .iter()
        .map(|(tier, m)| {
            let (width, height, blocked) = blocked_of(val, *m);
            let mut markers = Vec::new();
            for (k, r) in val.set.routes().iter().filter(|r| r.map == *m).enumerate() {
                let (s, g) = colours[k % colours.len()];
                markers.push(MapMarker {
                    cell: (r.route.start.x, r.route.start.y),
                    mark: Mark::Dot(s),
                    label: format!("S{}", k + 1),
                });
                markers.push(MapMarker {
                    cell: (r.route.goal.x, r.route.goal.y),
                    mark: Mark::Bar(g),
                    label: format!("G{}", k + 1),
                });
            }
            MapPanel {
                title: format!("{tier}: {}", maps[*m].name),
                width,
                height,
                blocked,
                paths: Vec::new(),
                markers,
                note: String::new(),
            }
        })
        .collect();
    // The legend names the routes of the first map drawn (the paper's two on its maps).
    let first = chosen.first().map(|c| c.1);
    let routes: Vec<_> = val.set.routes().iter().filter(|r| Some(r.map) == first).collect();
    let mut legend = Vec::new();
    for (k, r) in routes.iter().enumerate().take(colours.len()) {
        let (s, g) = colours[k];
        let (a, b) = (r.route.start, r.route.goal);
        legend.push((format!("S{}: start of route {} ({}, {})", k + 1, k + 1, a.x, a.y), Mark::Dot(s)));
        legend.push((format!("G{}: its goal ({}, {})", k + 1, b.x, b.y), Mark::Bar(g)));
    }
    legend.push(("obstacle".into(), Mark::Bar(RGBColor(40, 40, 40))));
    map_sheet(
        &out.join("fig5_validation_maps.png"),
        "Fig. 5: a validation map of each tier and its routes",
        &panels,
        4,
        &legend,
    )
}

fn cells(e: &EpisodeResult) -> Vec<(i32, i32)> {
    e.trajectory.iter().map(|p| (p.cell.x, p.cell.y)).collect()
}

fn outcome_text(e: &EpisodeResult) -> String {
    match e.outcome {
        Outcome::Success => format!("success, path {:.1}", e.path_length),
        Outcome::Collision => format!("collision at step {}", e.steps + 1),
        Outcome::Loop => format!("loop after {} steps", e.steps),
        Outcome::StepLimit => format!("step limit ({} steps)", e.steps),
    }
}

/// Figure 9: per tier one success and one failure of `model`, with the expert's path on the same
/// route (wide and light underneath, the robot's thin on top).
fn trajectory_figure(
    out: &Path,
    val: &LoadedSet,
    model: &str,
    results: &[EpisodeResult],
    expert: &[EpisodeResult],
) -> Result<()> {
    let routes = val.set.routes();
    let tier_of = |i: usize| Tier::of_map(val.map_name(i));
    let mut groups: Vec<(String, Vec<usize>)> = Tier::ALL
        .iter()
        .map(|&t| {
            (t.name().to_string(), (0..routes.len()).filter(|&i| tier_of(i) == Some(t)).collect::<Vec<_>>())
        })
        .filter(|(_, v)| !v.is_empty())
        .collect();
    if groups.is_empty() {
        groups.push(("all maps".into(), (0..routes.len()).collect()));
    }
    let route_no = |i: usize| routes[..i].iter().filter(|r| r.map == routes[i].map).count() + 1;
    let mut panels = Vec::new();
    for (tier, idx) in &groups {
        for want_success in [true, false] {
            let pick =
                idx.iter().copied().find(|&i| (results[i].outcome == Outcome::Success) == want_success);
            let Some(i) = pick else {
                let what = if want_success { "no success" } else { "no failure" };
                panels.push(MapPanel {
                    title: format!("{tier}: {what}"),
                    width: 0,
                    height: 0,
                    blocked: Vec::new(),
                    paths: Vec::new(),
                    markers: Vec::new(),
                    note: format!("{what} of this model on the {} {tier} episodes", idx.len()),
                });
                continue;
            };
            let r = &routes[i].route;
            let (width, height, blocked) = blocked_of(val, routes[i].map);
            let robot = cells(&results[i]);
            let mut markers = vec![
                MapMarker { cell: (r.start.x, r.start.y), mark: Mark::Dot(START), label: String::new() },
                MapMarker { cell: (r.goal.x, r.goal.y), mark: Mark::Bar(GOAL), label: String::new() },
            ];
            if !want_success && let Some(&end) = robot.last() {
                markers.push(MapMarker { cell: end, mark: Mark::Cross(BLACK_RGB), label: String::new() });
            }
            let name = val.map_name(i).trim_end_matches(".png");
            panels.push(MapPanel {
                title: format!("{tier}: {name} route {}: {}", route_no(i), outcome_text(&results[i])),
                width,
                height,
                blocked,
                paths: vec![
                    MapPath { cells: cells(&expert[i]), colour: EXPERT, alpha: 0.45, width: 10 },
                    MapPath { cells: robot, colour: ROBOT, alpha: 1.0, width: 2 },
                ],
                markers,
                note: String::new(),
            });
        }
    }
    map_sheet(
        &out.join("fig9_trajectories.png"),
        &format!("Fig. 9: {model} on the validation maps, a success and a failure per tier"),
        &panels,
        2,
        &[
            ("robot (the model)".into(), Mark::Line(ROBOT, 1.0, 2)),
            ("expert (A*)".into(), Mark::Line(EXPERT, 0.45, 10)),
            ("start".into(), Mark::Dot(START)),
            ("goal".into(), Mark::Bar(GOAL)),
            ("where the failed episode ended".into(), Mark::Cross(BLACK_RGB)),
        ],
    )
}

const BLACK_RGB: RGBColor = RGBColor(0, 0, 0);

/// Figures 1–2: what the robot senses from one pose of the expert's validation drives: the pose
/// on a medium or hard map (else any) where a sonar sees the goal and the most sonars read an
/// obstacle within range, observed by the library's own [`lfdnav::core::World::observe`].
fn sensing(out: &Path, val: &LoadedSet, expert: &[EpisodeResult]) -> Result<()> {
    let routes = val.set.routes();
    // (score, route, pose): a sonar that sees the goal first, then more sonars on an obstacle
    // (up to 6), then a medium or hard map, then a goal at least 4 cells away; the first such
    // pose on ties.
    type Score = (bool, usize, bool, bool);
    let mut best: Option<(Score, usize, Pose)> = None;
    for (i, e) in expert.iter().enumerate() {
        let world = val.world_of(i);
        let goal = routes[i].route.goal;
        let info =
            world.goal(goal).with_context(|| format!("goal of route {} of {}", i + 1, val.map_name(i)))?;
        let hard = matches!(Tier::of_map(val.map_name(i)), Some(Tier::Medium | Tier::Hard));
        for &pose in e.trajectory.iter().filter(|p| p.cell != goal) {
            let o = world.observe(pose, info);
            let r = world.sonar_config().max_range;
            let near = o.sonars().iter().filter(|&&d| d < r).count();
            let score = (o.dg() != 0, near.min(6), hard, o.dr() >= 4.0);
            if best.as_ref().is_none_or(|b| score > b.0) {
                best = Some((score, i, pose));
            }
        }
    }
    let Some((_, i, pose)) = best else {
        return Ok(());
    };
    let world = val.world_of(i);
    let goal = routes[i].route.goal;
    let o = world.observe(pose, world.goal(goal)?);
    let g = world.grid();
    let mut rays = [(0.0, 0.0f32); 8];
    for (k, ray) in rays.iter_mut().enumerate() {
        *ray = (pose.heading.turned(k as i32).angle(), o.sonars()[k]);
    }
    sensing_figure(
        &out.join("fig1_2_sensing.png"),
        &SensingScene {
            title: format!(
                "Figs. 1–2: what the robot senses at ({}, {}) facing {} on {} (route {})",
                pose.cell.x,
                pose.cell.y,
                pose.heading.name(),
                val.map_name(i),
                routes[..i].iter().filter(|r| r.map == routes[i].map).count() + 1
            ),
            width: g.width(),
            height: g.height(),
            blocked: g.cells().to_vec(),
            robot: (pose.cell.x, pose.cell.y),
            heading: pose.heading.angle(),
            rays,
            max_range: world.sonar_config().max_range,
            goal: (goal.x, goal.y),
            gr: o.gr(),
            dg: o.dg(),
            dr: o.dr(),
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use lfdnav::ml::Dataset;
    use lfdnav::spec::{HyperParams, ModelSpec};
    use lfdnav::training::train_all;

    fn trained() -> Vec<Trained> {
        let n = 300;
        let x: Vec<f32> = (0..n * 11).map(|i| ((i * 7919) % 1000) as f32 / 100.0).collect();
        let y: Vec<u32> = (0..n).map(|i| ((x[i * 11] + x[i * 11 + 3]) as u32) % 8).collect();
        let data = Dataset::new(x, 11, y, 8).unwrap();
        let hyper = HyperParams::parse(&["n_estimators=2".to_string()]).unwrap();
        train_all(&ModelSpec::paper_models(), &data, &data, &hyper, 0).unwrap()
    }

    #[test]
    fn models_follow_the_tables_and_the_csv_carries_the_papers_values() {
        let t = trained();
        let order = Order::of(&t);
        let labels = |v: &[(usize, String)]| v.iter().map(|(_, l)| l.clone()).collect::<Vec<_>>();
        assert_eq!(labels(&order.base), ["XGB", "ADA", "BAG", "RF"]);
        let table3: Vec<String> = PAPER_TABLE3.iter().map(|r| r.0.to_string()).collect();
        assert_eq!(labels(&order.hard), table3);
        assert_eq!(labels(&order.soft), table3);
        assert!(order.hard.iter().all(|(i, _)| t[*i].spec.kind() == "hard"));

        let csv = lfdnav::experiments::paper_training::training_csv(&t);
        let mut lines = csv.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(&head[10..], ["paper_accuracy", "paper_precision", "paper_fit_s"]);
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), 26);
        let row =
            |name: &str, kind: &str| rows.iter().find(|r| r[0] == name && r[1] == kind).unwrap().clone();
        assert_eq!(&row("RF", "base")[10..], ["95.4", "", "2.36"]);
        assert_eq!(&row("RF-XGB-ADA", "hard")[10..], ["", "95.6", ""]);
        assert_eq!(&row("RF-BAG", "soft")[10..], ["", "", ""]);
        // Macro precision and recall are what their columns say.
        let rf = t.iter().find(|t| t.spec.name() == "RF").unwrap();
        assert_eq!(row("RF", "base")[4], format!("{:.4}", rf.metrics.macro_precision));
        assert_eq!(row("RF", "base")[5], format!("{:.4}", rf.metrics.macro_recall));
    }

    #[test]
    fn saved_models_load_back_with_their_needs() {
        use lfdnav::experiments::reproduce_files::save_models;
        let dir = tempfile::tempdir().unwrap();
        let models = dir.path().join("models");
        let t = trained();
        let needs = lfdnav::model_needs::ModelNeeds::new(
            &lfdnav::core::SonarConfig { max_range: 7.0, ..Default::default() },
            lfdnav::core::memory::FeatureSet::Paper,
        );
        save_models(&models, &t[..2], &needs).unwrap();
        for x in &t[..2] {
            let path = models.join(format!("{}.json", x.spec.file_stem()));
            let p = lfdnav::model_file::load_policy_model(&path).unwrap();
            assert_eq!((p.needs, p.recorded), (needs, true));
        }
    }
}
