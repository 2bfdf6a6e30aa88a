//! `lfdnav expert`: A* on any map, one query or a whole MovingAI scenario file.

use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use lfdnav_core::expert::{AStar, StepGraph};
use lfdnav_core::Cell;
use serde::Serialize;

use crate::args::ExpertArgs;
use crate::output::{out, outln, print_json, Table};

/// Parses `X,Y`.
pub fn parse_cell(s: &str, flag: &str) -> Result<Cell> {
    let (x, y) = s.split_once(',').with_context(|| format!("{flag} `{s}`: expected X,Y"))?;
    let x: i32 = x.trim().parse().with_context(|| format!("{flag} `{s}`: X is not an integer"))?;
    let y: i32 = y.trim().parse().with_context(|| format!("{flag} `{s}`: Y is not an integer"))?;
    Ok(Cell::new(x, y))
}

#[derive(Serialize)]
struct QueryReport {
    sx: i32,
    sy: i32,
    gx: i32,
    gy: i32,
    length: Option<f64>,
    optimal: Option<f64>,
    matches: Option<bool>,
    path: Option<Vec<[i32; 2]>>,
}

/// Runs `lfdnav expert`.
pub fn run(a: ExpertArgs) -> Result<ExitCode> {
    let grid = lfdnav_core::io::load_map(&a.map)?;
    let graph = StepGraph::new(&grid);
    let mut search = AStar::new();
    if let Some(scen) = &a.scen {
        let entries = lfdnav_core::io::movingai::read_scen(scen)?;
        let mut reports = Vec::with_capacity(entries.len());
        let mut mismatches = 0;
        for (i, q) in entries.iter().enumerate() {
            if (q.width, q.height) != (grid.width(), grid.height()) {
                bail!(
                    "{}:{}: query is for a {}x{} map, {} is {}x{}",
                    scen.display(),
                    i + 2,
                    q.width,
                    q.height,
                    a.map.display(),
                    grid.width(),
                    grid.height()
                );
            }
            let length = search.search(&graph, q.start, q.goal).map(|p| p.length);
            let ok = length.is_some_and(|l| (l - q.optimal_length).abs() <= 1e-4 * q.optimal_length.max(1.0));
            mismatches += usize::from(!ok);
            reports.push(QueryReport {
                sx: q.start.x,
                sy: q.start.y,
                gx: q.goal.x,
                gy: q.goal.y,
                length,
                optimal: Some(q.optimal_length),
                matches: Some(ok),
                path: None,
            });
        }
        if a.json {
            print_json(&serde_json::json!({
                "map": a.map, "scen": scen, "queries": reports.len(), "mismatches": mismatches, "results": reports
            }))?;
        } else {
            let mut t = Table::new(["#", "start", "goal", "A* length", "optimal", "match"]);
            for (i, r) in reports.iter().enumerate() {
                t.row([
                    (i + 1).to_string(),
                    format!("{},{}", r.sx, r.sy),
                    format!("{},{}", r.gx, r.gy),
                    r.length.map(|l| format!("{l:.5}")).unwrap_or_else(|| "none".into()),
                    format!("{:.5}", r.optimal.unwrap_or(f64::NAN)),
                    if r.matches == Some(true) { "yes".into() } else { "NO".into() },
                ]);
            }
            out!("{}", t.render());
            outln!("{} queries, {mismatches} mismatches", reports.len());
        }
        return Ok(if mismatches == 0 { ExitCode::SUCCESS } else { ExitCode::from(1) });
    }
    let (Some(from), Some(to)) = (&a.from, &a.to) else {
        bail!("give --from X,Y --to X,Y, or --scen FILE.scen");
    };
    let (start, goal) = (parse_cell(from, "--from")?, parse_cell(to, "--to")?);
    for (c, flag) in [(start, "--from"), (goal, "--to")] {
        if !grid.contains(c) {
            bail!("{flag} {c} is outside the {}x{} map {}", grid.width(), grid.height(), a.map.display());
        }
        if grid.is_blocked(c) {
            bail!("{flag} {c} is an obstacle in {}", a.map.display());
        }
    }
    let path = search.search(&graph, start, goal);
    if a.json {
        print_json(&QueryReport {
            sx: start.x,
            sy: start.y,
            gx: goal.x,
            gy: goal.y,
            length: path.as_ref().map(|p| p.length),
            optimal: None,
            matches: None,
            path: path.as_ref().map(|p| p.cells.iter().map(|c| [c.x, c.y]).collect()),
        })?;
    } else {
        match &path {
            Some(p) => outln!("{start} -> {goal}: length {:.5}, {} steps", p.length, p.cells.len() - 1),
            None => outln!("{start} -> {goal}: no path"),
        }
    }
    Ok(if path.is_some() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
