//! `lfdnav demos`: the expert's demonstrations on a map set, as CSV.

use std::process::ExitCode;

use anyhow::{Context, Result};
use lfdnav::core::demos::{write_demos_csv, DemoOptions};
use lfdnav::core::Action;
use lfdnav::dataset::action_counts;
use lfdnav::shipped::ShippedSet;

use crate::args::DemosArgs;
use crate::config::{demo_options, map_options, map_set, sonar_config};
use crate::output::{out, outln, print_json, Table};

/// Runs `lfdnav demos`.
pub fn run(a: DemosArgs) -> Result<ExitCode> {
    let t0 = std::time::Instant::now();
    let options = map_options(&a.robot);
    crate::guard::check_file_out("--out", &a.out)?;
    let routes_file =
        a.routes.clone().or_else(|| a.maps.as_ref().map(|m| m.join(lfdnav::core::mapset::ROUTES_FILE)));
    if let Some(r) = &routes_file {
        crate::guard::refuse_overwriting_inputs("--out", &a.out, &[("routes file", r)])?;
    }
    let demo =
        DemoOptions { goal_sight: a.goal_sight, ..demo_options(&a.demo, a.seed, a.teacher, a.sonar_noise)? };
    let set = map_set(
        a.maps.as_deref(),
        a.routes.as_deref(),
        ShippedSet::Train,
        sonar_config(&a.world)?,
        &options,
    )?;
    let rows = set.demonstrations(&demo)?;
    write_demos_csv(&a.out, &rows).with_context(|| format!("cannot write {}", a.out.display()))?;
    let counts = action_counts(&rows);
    if a.json {
        print_json(&serde_json::json!({
            "out": a.out, "teacher": a.teacher, "rows": rows.len(), "routes": set.set.routes().len(), "maps": set.set.maps().len(),
            "action_counts": Action::NAMES.iter().zip(counts).map(|(n, c)| (n.to_string(), c)).collect::<std::collections::BTreeMap<_, _>>(),
            "seconds": t0.elapsed().as_secs_f64(),
        }))?;
    } else {
        outln!(
            "{} rows from {} routes on {} maps, labelled by the {} teacher -> {} ({:.2} s)",
            rows.len(),
            set.set.routes().len(),
            set.set.maps().len(),
            a.teacher,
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
