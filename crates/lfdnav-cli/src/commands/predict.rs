//! `lfdnav predict`: actions (and probabilities) for the rows of a CSV.

use std::io::Write;
use std::process::ExitCode;

use anyhow::Result;
use lfdnav::ml::{Classifier, FeaturesView};

use crate::args::PredictArgs;
use crate::output::write_atomic;
use lfdnav::model_file::load_policy_model;
use lfdnav::table::read_table;

/// Runs `lfdnav predict`.
pub fn run(a: PredictArgs) -> Result<ExitCode> {
    if let Some(out) = &a.out {
        crate::guard::check_file_out("--out", out)?;
        crate::guard::refuse_overwriting_inputs("--out", out, &[("--model", &a.model), ("--data", &a.data)])?;
    }
    // A navigation policy (the class-count rule of eval), with what it needs: its feature set
    // says which columns to read, its sonar range how far a reading may reach.
    let lfdnav::model_file::PolicyFile { model, needs, .. } = load_policy_model(&a.model)?;
    let set = needs.features;
    let table = read_table(&a.data, false, set)?;
    table.check_readings_within(
        needs.sonar_range,
        &a.data,
        &format!("the sonar range of {} cells {} was trained with", needs.sonar_range, a.model.display()),
    )?;
    let x = FeaturesView::new(&table.features, set.len())?;
    let k = model.n_classes();
    let actions = model.predict(x)?;
    let proba = if a.proba { model.predict_proba(x)? } else { Vec::new() };
    let write = |w: &mut dyn Write| -> Result<()> {
        let mut header: Vec<String> =
            if a.proba { (0..k).map(|c| format!("p{c}")).collect() } else { vec![] };
        header.push("action".into());
        writeln!(w, "{}", header.join(","))?;
        for (i, action) in actions.iter().enumerate() {
            if a.proba {
                for p in &proba[i * k..(i + 1) * k] {
                    write!(w, "{p},")?;
                }
            }
            writeln!(w, "{action}")?;
        }
        Ok(())
    };
    match &a.out {
        Some(path) => write_atomic(path, write)?,
        None => {
            let mut out = std::io::BufWriter::new(std::io::stdout().lock());
            write(&mut out)?;
            out.flush()?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
