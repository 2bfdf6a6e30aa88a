//! Raw command-line arguments (clap). Parsing only: `config.rs` turns these into validated
//! configurations once parsing has finished.
//!
//! The top level is here ([`Cli`], [`Command`]); each group of subcommands has a module of its
//! own: `maps` (`lfdnav maps ...`), `expert` (`expert`, `demos`), `models` (`train`, `predict`,
//! `eval`) and `protocols` (`reproduce`, `dagger`, `robustness`, `unseen`, `regimes`), over the
//! flag groups several of them share (`shared`: world, robot, demonstrations).

use clap::{Args, Parser, Subcommand};

mod expert;
#[cfg(test)]
mod help_snapshots;
mod maps;
mod models;
mod protocols;
mod shared;

pub use expert::{DemosArgs, ExpertArgs};
pub use maps::MapsCommand;
pub use models::{EvalArgs, PredictArgs, TrainArgs};
pub use protocols::{DaggerArgs, RegimesArgs, ReproduceArgs, RobustnessArgs, UnseenArgs};
pub use shared::{DemoArgs, RobotArgs, WorldArgs};

/// lfdnav: teach a mobile robot to navigate by learning from an A* expert's demonstrations.
///
/// Every command works on the shipped `maps/` with no further arguments, takes `--seed`, prints
/// a human table by default and JSON with `--json`.
#[derive(Debug, Parser)]
#[command(name = "lfdnav", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// Worker threads for parallel work (default: all cores). Results do not depend on it.
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,

    /// Hide progress bars (they are shown only on a terminal anyway).
    #[arg(long, short, global = true)]
    pub quiet: bool,

    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Generate or render maps.
    #[command(subcommand)]
    Maps(MapsCommand),
    /// Run the A* expert on a map: one query, or every query of a MovingAI scenario file.
    Expert(ExpertArgs),
    /// Record the expert's demonstrations (state, action) on a map set as CSV.
    Demos(DemosArgs),
    /// Train a model (or the paper's 26 with --all) on demonstration CSV.
    Train(TrainArgs),
    /// Predict actions for the rows of a CSV with a saved model.
    Predict(PredictArgs),
    /// Drive every route of a map set with one or more models; report TR/TE/TP.
    Eval(EvalArgs),
    /// Reproduce the paper in one run: demos, 26 models, 80 validation episodes each, tables, plots.
    Reproduce(ReproduceArgs),
    /// DAgger: behaviour cloning, then rounds of driving, expert labelling and retraining.
    Dagger(DaggerArgs),
    /// TR of a behaviour-cloning and a DAgger model, and of Bug2 and the replanner, under sonar
    /// noise, actuation slip and sonar dropout.
    Robustness(RobustnessArgs),
    /// TR on map families nothing was tuned on: rooms, mazes and MovingAI benchmark maps.
    Unseen(UnseenArgs),
    /// Where learning wins: TR, TP and µs/step of the planners and learned policies per map
    /// family, map size and sonar noise, in one table.
    Regimes(RegimesArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) to stdout.
    Completions(CompletionsArgs),
}

/// `lfdnav completions`
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell.
    pub shell: clap_complete::Shell,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;
    use lfdnav::experiments::dagger::DaggerProtocol;
    use lfdnav::experiments::reproduce::ReproduceProtocol;
    use lfdnav::experiments::robustness::RobustnessProtocol;
    use lfdnav::experiments::unseen::UnseenProtocol;

    #[test]
    fn every_default_is_the_protocol_s() {
        let cli = Cli::try_parse_from(["lfdnav", "dagger"]).unwrap();
        let Command::Dagger(a) = cli.command else { panic!("not dagger") };
        let p = crate::config::dagger_protocol(&a.train, &a.world, 0).unwrap();
        assert_eq!(p, DaggerProtocol::default());
        let cli = Cli::try_parse_from(["lfdnav", "reproduce"]).unwrap();
        let Command::Reproduce(r) = cli.command else { panic!("not reproduce") };
        assert_eq!(crate::config::reproduce_protocol(&r).unwrap(), ReproduceProtocol::default());
        let cli = Cli::try_parse_from(["lfdnav", "robustness"]).unwrap();
        let Command::Robustness(r) = cli.command else { panic!("not robustness") };
        assert_eq!(crate::config::robustness_protocol(&r).unwrap(), RobustnessProtocol::default());
        let cli = Cli::try_parse_from(["lfdnav", "unseen"]).unwrap();
        let Command::Unseen(u) = cli.command else { panic!("not unseen") };
        assert_eq!(crate::config::unseen_protocol(&u).unwrap(), UnseenProtocol::default());
        let cli = Cli::try_parse_from(["lfdnav", "train", "--model", "rf"]).unwrap();
        let Command::Train(t) = cli.command else { panic!("not train") };
        assert_eq!(t.test_fraction, ReproduceProtocol::default().test_fraction);
    }

    #[test]
    fn typed_settings_are_refused_by_clap_naming_the_flag() {
        for (args, flag) in [
            (&["lfdnav", "dagger", "--beta-schedule", "sigmoid"][..], "--beta-schedule"),
            (&["lfdnav", "dagger", "--features", "both"][..], "--features"),
            (&["lfdnav", "dagger", "--model", "nn"][..], "--model"),
            (&["lfdnav", "dagger", "--robot-radius", "-1"][..], "--robot-radius"),
            (&["lfdnav", "dagger", "--unknown", "maybe"][..], "--unknown"),
            (&["lfdnav", "reproduce", "--class-weight", "heavy"][..], "--class-weight"),
            (&["lfdnav", "reproduce", "--dagger-beta", "constant:2"][..], "--dagger-beta"),
            (&["lfdnav", "dagger", "--teacher", "oracle"][..], "--teacher"),
            (&["lfdnav", "demos", "--teacher", "oracle"][..], "--teacher"),
            (&["lfdnav", "reproduce", "--dagger-teacher", "oracle"][..], "--dagger-teacher"),
            (&["lfdnav", "unseen", "--features", "everything"][..], "--features"),
            (&["lfdnav", "maps", "generate", "--size", "big"][..], "--size"),
            (&["lfdnav", "eval", "--sonar-noise", "foggy"][..], "--sonar-noise"),
            (&["lfdnav", "dagger", "--sonar-noise", "hit_sigma=-1"][..], "--sonar-noise"),
            (&["lfdnav", "robustness", "--sonar-noise", "max=nan"][..], "--sonar-noise"),
            (&["lfdnav", "robustness", "--rollout-noise", "loud"][..], "--rollout-noise"),
            (&["lfdnav", "regimes", "--sonar-noise", "mist"][..], "--sonar-noise"),
        ] {
            let e = Cli::try_parse_from(args).unwrap_err().to_string();
            assert!(e.contains(flag), "{args:?}: {e}");
        }
    }

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn every_option_has_help() {
        fn walk(cmd: &clap::Command) {
            for arg in cmd.get_arguments() {
                let id = arg.get_id().as_str();
                if id == "help" || id == "version" {
                    continue;
                }
                assert!(arg.get_help().is_some(), "{} --{id} has no help", cmd.get_name());
            }
            for sub in cmd.get_subcommands() {
                assert!(sub.get_about().is_some(), "subcommand {} has no about", sub.get_name());
                walk(sub);
            }
        }
        walk(&Cli::command());
    }
}
