//! `lfdnav robustness`: TR of the behaviour-cloning and the DAgger model on the validation routes
//! and of Bug2 and the replanner beside them, under sonar noise, actuation slip and sonar dropout
//! ([`lfdnav::experiments::robustness`]).

use std::process::ExitCode;

use anyhow::Result;
use lfdnav::experiments::robustness::{points_csv, robustness, RobustnessReport};
use lfdnav::experiments::robustness_seeds::{robustness_seeds, summary_md};
use lfdnav::experiments::seeds::parse_seeds;

use crate::args::RobustnessArgs;
use crate::config::robustness_protocol;
use crate::output::{
    command_line, fmt_f, out, outln, print_json, print_written, write_atomic, write_seeds_run, Table,
};
use crate::plots::{lines, Series};
use crate::progress::Bars;

/// Runs `lfdnav robustness`: one sweep into `--out`, or with `--seeds` each seed's into
/// `--out/seed-S/` and the summary over the seeds into `--out`.
pub fn run(a: RobustnessArgs) -> Result<ExitCode> {
    crate::guard::check_dir_out("--out", &a.out)?;
    let inputs: Vec<(&str, &std::path::Path)> =
        a.protocol.models.iter().map(|m| ("--models", m.as_path())).collect();
    crate::guard::refuse_replacing_inputs("--out", &a.out, &inputs)?;
    let seeds = a.seeds.as_deref().map(parse_seeds).transpose()?;
    let protocol = robustness_protocol(&a)?;
    // Written beside --out and swapped in whole at the end: the folder is always one run's.
    let stage = lfdnav::core::io::atomic::Staging::new(&a.out)?;
    let dir = stage.path();
    let Some(seeds) = seeds else {
        let report = robustness(&protocol, &Bars::new(a.json))?;
        write_sweep(dir, &report, &a)?;
        stage.commit()?;
        if a.json {
            print_json(&report)?;
        } else {
            print_table(&report, &a)?;
            outln!(
                "wrote {}/{{robustness.csv,robustness_sigma.png,robustness_slip.png,robustness_dropout.png}}",
                a.out.display()
            );
        }
        return Ok(ExitCode::SUCCESS);
    };
    let run = robustness_seeds(&protocol, &seeds, &Bars::new(a.json))?;
    let md = summary_md(&run.summary, &command_line());
    write_seeds_run(dir, &seeds, &run, &md, |seed_dir, report| write_sweep(seed_dir, report, &a))?;
    stage.commit()?;
    print_written(a.json, &run.summary, &md, &a.out, "{summary.md,summary.json,seed-S/}")?;
    Ok(ExitCode::SUCCESS)
}

/// Writes one sweep's `robustness.csv` and its three plots into `dir`.
fn write_sweep(dir: &std::path::Path, report: &RobustnessReport, a: &RobustnessArgs) -> Result<()> {
    let points = &report.points;
    let csv = points_csv(points);
    write_atomic(&dir.join("robustness.csv"), |w| Ok(w.write_all(csv.as_bytes())?))?;
    for (sweep, label, xs) in [
        ("sigma", "sonar noise σ (fraction of range)", &a.protocol.sigmas),
        ("slip", "actuation slip probability p", &a.protocol.slips),
        (
            "dropout",
            "sonar dropout probability p (a lost reading reads as the full range)",
            &a.protocol.dropouts,
        ),
    ] {
        let xs: Vec<f64> = xs.iter().map(|&x| x as f64).collect();
        let series: Vec<Series> = [
            ("bc", "behaviour cloning"),
            ("dagger", "DAgger"),
            ("bug2", "Bug2 (sonars only)"),
            ("replan", "replanning on the sensed map"),
            ("belief", "replanning on the belief map"),
        ]
        .iter()
        .map(|(model, name)| Series {
            name: name.to_string(),
            values: points.iter().filter(|p| p.model == *model && p.sweep == sweep).map(|p| p.tr).collect(),
        })
        .filter(|s| !s.values.is_empty())
        .collect();
        lines(
            &dir.join(format!("robustness_{sweep}.png")),
            &format!("TR on the validation routes against {sweep}"),
            label,
            "TR %",
            &xs,
            &series,
        )?;
    }
    Ok(())
}

/// Prints one sweep's points as a table.
fn print_table(report: &RobustnessReport, a: &RobustnessArgs) -> Result<()> {
    outln!(
        "{} validation routes × {} repeat(s), sonar range {}",
        report.routes,
        a.protocol.repeats,
        report.sonar_range
    );
    let mut t = Table::new([
        "model",
        "sigma",
        "slip",
        "dropout",
        "TR %",
        "collision",
        "loop",
        "step limit",
        "us/step",
    ]);
    for p in &report.points {
        t.row([
            p.model.clone(),
            p.sigma.to_string(),
            p.slip.to_string(),
            p.dropout.to_string(),
            fmt_f(p.tr, 2),
            p.collisions.to_string(),
            p.loops.to_string(),
            p.step_limits.to_string(),
            p.us_per_step.map_or("-".into(), |v| fmt_f(v, 2)),
        ]);
    }
    out!("{}", t.render());
    Ok(())
}
