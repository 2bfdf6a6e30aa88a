//! `lfdnav regimes`: family × map size × sonar noise → TR, TP and µs/step for the planners and
//! the learned policies of `lfdnav dagger --out` folders ([`lfdnav::experiments::regimes`]).

use std::process::ExitCode;

use anyhow::Result;
use lfdnav::experiments::regimes::{regimes, regimes_csv, regimes_md, RegimesReport};
use lfdnav::experiments::regimes_seeds::{regimes_seeds, summary_md};
use lfdnav::experiments::seeds::parse_seeds;

use crate::args::RegimesArgs;
use crate::output::{command_line, print_written, write_atomic, write_json, write_seeds_run};
use crate::progress::Bars;

/// Runs `lfdnav regimes`.
pub fn run(a: RegimesArgs) -> Result<ExitCode> {
    crate::guard::check_dir_out("--out", &a.out)?;
    let protocol = crate::config::regimes_protocol(&a);
    let seeds = a.seeds.as_deref().map(parse_seeds).transpose()?;
    // Written beside --out and swapped in whole at the end: the folder is always one run's.
    let stage = lfdnav::core::io::atomic::Staging::new(&a.out)?;
    let dir = stage.path();
    let command = command_line();
    let Some(seeds) = seeds else {
        let report = regimes(&protocol, &Bars::new(a.json))?;
        let md = write_tables(dir, &report, &command)?;
        stage.commit()?;
        print_written(a.json, &report, &md, &a.out, "{regimes.md,regimes.csv,regimes.json}")?;
        return Ok(ExitCode::SUCCESS);
    };
    let run = regimes_seeds(&protocol, &seeds, &Bars::new(a.json))?;
    let md = summary_md(&run.summary, &command);
    write_seeds_run(dir, &seeds, &run, &md, |seed_dir, report| {
        write_tables(seed_dir, report, &command).map(drop)
    })?;
    stage.commit()?;
    print_written(a.json, &run.summary, &md, &a.out, "{summary.md,summary.json,seed-S/}")?;
    Ok(ExitCode::SUCCESS)
}

/// Writes one run's `regimes.md`, `regimes.csv` and `regimes.json` into `dir`; the markdown.
fn write_tables(dir: &std::path::Path, report: &RegimesReport, command: &str) -> Result<String> {
    let csv = regimes_csv(&report.rows);
    write_atomic(&dir.join("regimes.csv"), |w| Ok(w.write_all(csv.as_bytes())?))?;
    let md = regimes_md(report, command);
    write_atomic(&dir.join("regimes.md"), |w| Ok(w.write_all(md.as_bytes())?))?;
    write_json(&dir.join("regimes.json"), report)?;
    Ok(md)
}
