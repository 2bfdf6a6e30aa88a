//! The `lfdnav` command: parses arguments, resolves a validated configuration, calls the library
//! crates and reports. No algorithm lives here.

mod args;
mod commands;
mod config;
mod guard;

/// The most worker threads `--threads` takes: beyond this, spawning them costs more than any
/// machine gains (results never depend on the count).
const MAX_THREADS: usize = 1024;
mod output;
mod plots;
mod progress;
mod signals;

use std::process::ExitCode;

use clap::{CommandFactory, Parser};

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    if let Err(e) = signals::install() {
        eprintln!("lfdnav: error: {e:#}");
        return ExitCode::from(2);
    }
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            // A closed pipe (`lfdnav predict ... | head`) is not an error: every print to stdout
            // (`output::out!`, `outln!`, `print_json`) returns it as `BrokenPipe`.
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) {
                return ExitCode::SUCCESS;
            }
            let lines = error_lines(&e);
            eprintln!("lfdnav: error: {}", lines[0]);
            for cause in &lines[1..] {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(2)
        }
    }
}

/// A setting's flag: `beta_schedule` → `--beta-schedule`.
fn flag(setting: &str) -> String {
    format!("--{}", setting.replace('_', "-"))
}

/// The lines of an error chain, outermost first; the library's errors name their settings as
/// flags ([`lfdnav::Error::render_parts`]), as do the world's setting errors.
fn error_lines(e: &anyhow::Error) -> Vec<String> {
    let mut lines = Vec::new();
    for cause in e.chain() {
        if let Some(lib) = cause.downcast_ref::<lfdnav::Error>() {
            lines.extend(lib.render_parts(&flag));
            break;
        }
        if let Some(lfdnav::core::Error::Setting { setting, message }) = cause.downcast_ref() {
            lines.push(lfdnav::error::SettingError::new(*setting, message.clone()).spelled(&flag));
            break;
        }
        lines.push(cause.to_string());
    }
    lines
}

fn run(cli: args::Cli) -> anyhow::Result<ExitCode> {
    progress::set_quiet(cli.quiet);
    if let Some(n) = cli.threads {
        anyhow::ensure!(
            (1..=MAX_THREADS).contains(&n),
            "--threads {n}: give 1 to {MAX_THREADS} (this machine has {} cores; results do not depend on it)",
            std::thread::available_parallelism().map_or(1, |c| c.get())
        );
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global()?;
    }
    match cli.command {
        args::Command::Completions(a) => {
            // Generated into memory, then written: a closed stdout is an error, not a panic.
            let mut script = Vec::new();
            clap_complete::generate(a.shell, &mut args::Cli::command(), "lfdnav", &mut script);
            std::io::Write::write_all(&mut std::io::stdout().lock(), &script)?;
            Ok(ExitCode::SUCCESS)
        }
        args::Command::Maps(c) => commands::maps::run(c),
        args::Command::Expert(a) => commands::expert::run(a),
        args::Command::Demos(a) => commands::demos::run(a),
        args::Command::Train(a) => commands::train::run(a),
        args::Command::Predict(a) => commands::predict::run(a),
        args::Command::Eval(a) => commands::eval::run(a),
        args::Command::Reproduce(a) => commands::reproduce::run(a),
        args::Command::Dagger(a) => commands::dagger::run(a),
        args::Command::Robustness(a) => commands::robustness::run(a),
        args::Command::Unseen(a) => commands::unseen::run(a),
        args::Command::Regimes(a) => commands::regimes::run(a),
    }
}
