//! `lfdnav regimes`: family × map size × sonar noise → TR, TP and µs/step for the planners and
//! the learned policies of `lfdnav dagger --out` folders ([`lfdnav::protocols::regimes`]).

use std::process::ExitCode;

use anyhow::Result;
use lfdnav::protocols::regimes::{regimes, regimes_csv, regimes_md, RegimesReport};
use lfdnav::protocols::regimes_seeds::{regimes_per_seed, summarise, summary_md};
use lfdnav::protocols::seeds::parse_seeds;

use crate::args::RegimesArgs;
use crate::output::{command_line, outln, print_json, write_atomic, write_json};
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
        return finish(&a, &report, &md, "{regimes.md,regimes.csv,regimes.json}");
    };
    let runs = regimes_per_seed(&protocol, &seeds, &Bars::new(a.json))?;
    for (seed, report) in seeds.iter().zip(&runs) {
        let seed_dir = dir.join(format!("seed-{seed}"));
        std::fs::create_dir_all(&seed_dir)?;
        write_tables(&seed_dir, report, &command)?;
    }
    let summary = summarise(&runs, &seeds)?;
    let md = summary_md(&summary, &command);
    write_atomic(&dir.join("summary.md"), |w| Ok(w.write_all(md.as_bytes())?))?;
    write_json(&dir.join("summary.json"), &summary)?;
    stage.commit()?;
    finish(&a, &summary, &md, "{summary.md,summary.json,seed-S/}")
}

/// Prints what was written: the JSON of `report` with `--json`, else the table `md` and the
/// files (`written`, under `--out`).
fn finish(a: &RegimesArgs, report: &impl serde::Serialize, md: &str, written: &str) -> Result<ExitCode> {
    if a.json {
        print_json(report)?;
    } else {
        outln!("{md}");
        outln!("wrote {}/{written}", a.out.display());
    }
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
