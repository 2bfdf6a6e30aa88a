//! `lfdnav dagger`: behaviour cloning on the training maps, then DAgger rounds; TR on the
//! validation maps per round ([`lfdnav::experiments::dagger`]).

use std::process::ExitCode;

use anyhow::Result;
use lfdnav::core::dagger::RoundRecord;
use lfdnav::experiments::dagger::{dagger, rounds_csv};
use lfdnav::model_file::save_policy_model;

use crate::args::DaggerArgs;
use crate::config::dagger_protocol;
use crate::output::{fmt_f, out, outln, print_json, write_atomic, write_json, Table};
use crate::plots::{lines, Series};
use crate::progress::Bars;

/// Prints the per-round table.
pub fn print_rounds(rounds: &[RoundRecord]) -> Result<()> {
    let mut t = Table::new([
        "round",
        "beta",
        "rows",
        "new rows",
        "rollout s",
        "fit s",
        "train TR %",
        "val TR %",
        "collision",
        "loop",
        "step limit",
    ]);
    for r in rounds {
        t.row([
            r.round.to_string(),
            fmt_f(r.beta, 4),
            r.rows.to_string(),
            r.new_rows.to_string(),
            fmt_f(r.rollout_s, 2),
            fmt_f(r.fit_s, 2),
            fmt_f(r.rollouts.tr, 2),
            fmt_f(r.validation.tr, 2),
            r.validation.collisions.to_string(),
            r.validation.loops.to_string(),
            r.validation.step_limits.to_string(),
        ]);
    }
    out!("{}", t.render());
    Ok(())
}

/// Runs `lfdnav dagger`.
pub fn run(a: DaggerArgs) -> Result<ExitCode> {
    // Checked (every text setting parsed) before any work.
    let protocol = dagger_protocol(&a.train, &a.world, a.seed)?.check()?;
    if let Some(out) = &a.out {
        crate::guard::check_dir_out("--out", out)?;
        let inputs: Vec<(&str, &std::path::Path)> =
            a.train.maps.iter().map(|m| ("--maps", m.as_path())).collect();
        crate::guard::refuse_replacing_inputs("--out", out, &inputs)?;
    }
    // Written beside --out and swapped in whole at the end: the folder is always one run's.
    let stage = a.out.as_deref().map(lfdnav::core::io::atomic::Staging::new).transpose()?;
    let trained = dagger(&protocol, &Bars::new(a.json))?;
    let rounds = &trained.run.rounds;
    let meta = trained.report(&protocol);
    if let Some(stage) = stage {
        let dir = stage.path();
        let needs = trained.needs();
        save_policy_model(&trained.run.model, &needs, &dir.join("model.json"))?;
        save_policy_model(
            &trained.run.behaviour_cloning,
            &trained.behaviour_cloning_needs(),
            &dir.join("bc.json"),
        )?;
        if let Some(d) = &trained.distilled {
            save_policy_model(&d.model, &needs, &dir.join("distilled.json"))?;
        }
        let csv = rounds_csv(rounds);
        write_atomic(&dir.join("rounds.csv"), |w| Ok(w.write_all(csv.as_bytes())?))?;
        write_json(&dir.join("dagger.json"), &meta)?;
        if a.save_data {
            lfdnav::core::demos::write_demos_csv(&dir.join("data.csv"), &trained.run.data.rows)?;
        }
        let xs: Vec<f64> = rounds.iter().map(|r| r.round as f64).collect();
        let series = [
            Series { name: "validation TR".into(), values: rounds.iter().map(|r| r.validation.tr).collect() },
            Series {
                name: "training rollouts TR (mixture)".into(),
                values: rounds.iter().map(|r| r.rollouts.tr).collect(),
            },
        ];
        lines(
            &dir.join("rounds.png"),
            &format!("DAgger {}: TR against round", trained.spec.name()),
            "round (0 = behaviour cloning)",
            "TR %",
            &xs,
            &series,
        )?;
        stage.commit()?;
    }
    if a.json {
        print_json(&meta)?;
    } else {
        outln!(
            "DAgger {} ({}), beta {}, {} features, validation {}",
            trained.spec.name(),
            trained.spec,
            trained.beta,
            trained.features,
            a.train
                .maps
                .as_ref()
                .map_or("the shipped validation maps".into(), |m| m.join("validation").display().to_string())
        );
        print_rounds(rounds)?;
        let us = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.2}"));
        if let Some(d) = trained.distilled.as_ref().map(|d| &d.record) {
            outln!(
            "distilled tree (depth {}, {} leaves, {:.1} % agreement): validation TR {:.2} %, {} us/step (the final model {} us/step)",
            d.max_depth,
            d.leaves,
            d.agreement,
            d.tr,
            us(d.us_per_step),
            us(d.big_us_per_step)
        );
        }
        if let Some(dir) = &a.out {
            outln!(
                "wrote {}/{{model.json,bc.json,distilled.json,rounds.csv,rounds.png,dagger.json}}",
                dir.display()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
