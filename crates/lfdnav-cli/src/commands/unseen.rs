//! `lfdnav unseen`: TR per map family that nothing was tuned on — generated rooms joined by
//! doorways, generated corridor mazes, and MovingAI benchmark maps with their scenario queries —
//! beside the paper-style validation set, for the behaviour-cloning and the DAgger model
//! ([`lfdnav::experiments::unseen`]).

use std::path::Path;
use std::process::ExitCode;

use anyhow::Result;
use lfdnav::core::episode::EpisodeResult;
use lfdnav::core::episode::Summary;
use lfdnav::core::render::{write_render_png, RenderOptions, Trajectory, EXPERT_COLOUR, POLICY_COLOUR};
use lfdnav::experiments::unseen::{families_csv, maps_csv, unseen, Failure};

use crate::args::UnseenArgs;
use crate::output::{fmt_f, out, outln, print_json, write_atomic, Table};
use crate::plots::{grouped_bars, Series};
use crate::progress::Bars;

/// The outcome columns that end every table of `unseen`, and their cells for one summary.
const OUTCOME_COLUMNS: [&str; 6] = ["episodes", "TR %", "TP", "collision", "loop", "step limit"];

fn outcome_cells(s: &Summary) -> [String; 6] {
    [
        s.episodes.to_string(),
        fmt_f(s.tr, 2),
        s.tp.map(|v| fmt_f(v, 2)).unwrap_or_else(|| "-".into()),
        s.collisions.to_string(),
        s.loops.to_string(),
        s.step_limits.to_string(),
    ]
}

/// Draws a failing episode beside the expert's, and says which it is.
fn render_failure(path: &Path, f: &Failure, label: &str) -> Result<String> {
    let route = f.set.set.routes()[f.route].route;
    let grid = f.set.world_of(f.route).grid();
    let cells = |r: &EpisodeResult| r.trajectory.iter().map(|p| p.cell).collect::<Vec<_>>();
    let outcome = f.episode.outcome.name();
    write_render_png(
        path,
        grid,
        &[
            Trajectory::new(cells(&f.expert), EXPERT_COLOUR, "expert (A* on the true map)").dashed(),
            Trajectory::new(cells(&f.episode), POLICY_COLOUR, format!("{label}: {outcome}")),
        ],
        Some(route.start),
        Some(route.goal),
        &RenderOptions { title: Some(f.set.map_name(f.route).to_string()), ..RenderOptions::default() },
    )?;
    Ok(format!(
        "{} ({},{})→({},{}): {label} {outcome} after {} steps",
        f.set.map_name(f.route),
        route.start.x,
        route.start.y,
        route.goal.x,
        route.goal.y,
        f.episode.steps
    ))
}

/// Runs `lfdnav unseen`.
pub fn run(a: UnseenArgs) -> Result<ExitCode> {
    crate::guard::check_dir_out("--out", &a.out)?;
    let mut inputs: Vec<(&str, &Path)> =
        a.protocol.models.iter().map(|m| ("--models", m.as_path())).collect();
    inputs.extend(a.protocol.movingai.as_deref().map(|m| ("--movingai", m)));
    crate::guard::refuse_replacing_inputs("--out", &a.out, &inputs)?;
    // Written beside --out and swapped in whole at the end: the folder is always one run's.
    let stage = lfdnav::core::io::atomic::Staging::new(&a.out)?;
    let dir = stage.path();
    let protocol = crate::config::unseen_protocol(&a)?;
    let run = unseen(&protocol, &Bars::new(a.json))?;
    let (rows, map_rows) = (&run.rows, &run.maps);
    let mut rendered = Vec::new();
    if let Some(f) = &run.maze_failure {
        let what = render_failure(&dir.join("maze_failure.png"), f, "DAgger")?;
        rendered.push((a.out.join("maze_failure.png"), what));
    }
    let csv = families_csv(rows);
    write_atomic(&dir.join("unseen.csv"), |w| Ok(w.write_all(csv.as_bytes())?))?;
    let csv = maps_csv(map_rows);
    write_atomic(&dir.join("unseen_maps.csv"), |w| Ok(w.write_all(csv.as_bytes())?))?;
    let categories = run.families.clone();
    let series: Vec<Series> = [
        ("bc", "behaviour cloning"),
        ("dagger", "DAgger"),
        ("replan", "replan (sonars)"),
        ("bug2", "Bug2 (sonars)"),
    ]
    .iter()
    .filter(|(m, _)| rows.iter().any(|r| r.model == *m))
    .map(|(m, name)| Series {
        name: name.to_string(),
        values: rows.iter().filter(|r| r.model == *m).map(|r| r.summary.tr).collect(),
    })
    .collect();
    grouped_bars(&dir.join("unseen.png"), "TR per map family", "TR %", &categories, &series, Some(105.0))?;
    stage.commit()?;
    if a.json {
        let mut report = run.report();
        report["rendered"] = rendered
            .iter()
            .map(|(p, w)| serde_json::json!({"path": p, "episode": w}))
            .collect::<Vec<_>>()
            .into();
        print_json(&report)?;
    } else {
        outln!("sonar range {}; unseen maps from seed {}", run.sonar_range, run.seed);
        let mut t = Table::new(["family", "model"].into_iter().chain(OUTCOME_COLUMNS));
        for r in rows {
            t.row([r.family.clone(), r.model.clone()].into_iter().chain(outcome_cells(&r.summary)));
        }
        out!("{}", t.render());
        if !run.gaps.is_empty() {
            outln!("Gap to the replanning baseline (replan TR − model TR, points):");
            let mut t = Table::new(["family", "model", "TR %", "replan TR %", "gap"]);
            for g in &run.gaps {
                t.row([
                    g.family.clone(),
                    g.model.clone(),
                    format!("{:.2}", g.tr),
                    format!("{:.2}", g.replan_tr),
                    format!("{:+.2}", g.gap),
                ]);
            }
            out!("{}", t.render());
        }
        outln!("MovingAI per map:");
        let mut t = Table::new(["map", "model"].into_iter().chain(OUTCOME_COLUMNS));
        for r in map_rows.iter().filter(|r| r.family == "movingai") {
            t.row([r.map.clone(), r.model.clone()].into_iter().chain(outcome_cells(&r.summary)));
        }
        out!("{}", t.render());
        for (p, w) in &rendered {
            outln!("rendered {}: {w}", p.display());
        }
        outln!("wrote {}/{{unseen.csv,unseen_maps.csv,unseen.png}}", a.out.display());
    }
    Ok(ExitCode::SUCCESS)
}
