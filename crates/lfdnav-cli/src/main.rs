//! The `lfdnav` command: parses arguments, resolves a validated configuration, calls the library
//! crates and reports. No algorithm lives here.

mod args;
mod commands;
mod data;
mod evaluation;
mod models;
mod output;
mod plots;
mod progress;
mod report;
mod spec;
mod training;
mod worlds;

use std::process::ExitCode;

use clap::{CommandFactory, Parser};

/// `println!` panics when stdout is a closed pipe (`lfdnav demos | head -1`); that is the reader's
/// choice, not an error: exit quietly instead of printing a panic.
fn exit_quietly_on_closed_stdout() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.starts_with("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    exit_quietly_on_closed_stdout();
    let cli = args::Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            // A closed pipe (`lfdnav predict ... | head`) is not an error.
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) {
                return ExitCode::SUCCESS;
            }
            eprintln!("lfdnav: error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(2)
        }
    }
}

fn run(cli: args::Cli) -> anyhow::Result<ExitCode> {
    if let Some(n) = cli.threads {
        anyhow::ensure!(n >= 1, "--threads must be at least 1");
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global()?;
    }
    match cli.command {
        args::Command::Completions(a) => {
            clap_complete::generate(a.shell, &mut args::Cli::command(), "lfdnav", &mut std::io::stdout());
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
    }
}
