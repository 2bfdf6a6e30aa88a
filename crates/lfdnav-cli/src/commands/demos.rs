//! `lfdnav demos`: the expert's demonstrations on a map set, as CSV.

use std::process::ExitCode;

use anyhow::{Context, Result};
use lfdnav_core::demos::{expert_demonstrations_with, write_demos_csv, DemoOptions, DemoRow, DemoSource};
use lfdnav_core::{Action, Route};

use crate::args::DemosArgs;
use crate::output::{out, outln, print_json, Table};
use crate::worlds::{demo_options, sonar_config, LoadedSet};

/// Demonstrations of every route of a loaded set, rows in route-file order per map.
pub fn demonstrations(set: &LoadedSet, options: &DemoOptions) -> Result<Vec<DemoRow>> {
    let per_map: Vec<Vec<Route>> = (0..set.set.maps().len())
        .map(|m| set.set.routes().iter().filter(|r| r.map == m).map(|r| r.route).collect())
        .collect();
    let sources: Vec<DemoSource<'_>> = set
        .set
        .maps()
        .iter()
        .zip(&set.worlds)
        .zip(&per_map)
        .map(|((m, w), routes)| DemoSource { map: &m.name, world: w, routes })
        .collect();
    Ok(expert_demonstrations_with(&sources, options)?)
}

/// Runs `lfdnav demos`.
pub fn run(a: DemosArgs) -> Result<ExitCode> {
    let t0 = std::time::Instant::now();
    let set = LoadedSet::load(&a.maps, a.routes.as_deref(), sonar_config(&a.world)?)?;
    let rows = demonstrations(&set, &demo_options(&a.demo, a.seed)?)?;
    write_demos_csv(&a.out, &rows).with_context(|| format!("cannot write {}", a.out.display()))?;
    let mut counts = [0usize; 8];
    for r in &rows {
        counts[r.action.index()] += 1;
    }
    if a.json {
        print_json(&serde_json::json!({
            "out": a.out, "rows": rows.len(), "routes": set.set.routes().len(), "maps": set.set.maps().len(),
            "action_counts": Action::NAMES.iter().zip(counts).map(|(n, c)| (n.to_string(), c)).collect::<std::collections::BTreeMap<_, _>>(),
            "seconds": t0.elapsed().as_secs_f64(),
        }))?;
    } else {
        outln!(
            "{} rows from {} routes on {} maps -> {} ({:.2} s)",
            rows.len(),
            set.set.routes().len(),
            set.set.maps().len(),
            a.out.display(),
            t0.elapsed().as_secs_f64()
        );
        let mut t = Table::new(["action", "rows", "share %"]);
        for (n, c) in Action::NAMES.iter().zip(counts) {
            t.row([
                n.to_string(),
                c.to_string(),
                format!("{:.1}", 100.0 * c as f64 / rows.len().max(1) as f64),
            ]);
        }
        out!("{}", t.render());
    }
    Ok(ExitCode::SUCCESS)
}
