//! The program a robotics user writes: the expert's demonstrations on the shipped training maps,
//! a random forest fitted on them, and the paper's 80 validation episodes driven by it.
//!
//! `cargo run --release -p lfdnav --example navigate`

use lfdnav::prelude::*;

fn main() -> Result<(), lfdnav::Error> {
    let sonar = SonarConfig::default();
    let train = LoadedSet::shipped(ShippedSet::Train, sonar)?;
    let validation = LoadedSet::shipped(ShippedSet::Validation, sonar)?;
    let data = train.demonstrations(&DemoOptions::default())?.dataset(FeatureSet::Paper)?;
    let forest = fit_base(LearnerKind::RandomForest, &data, &HyperParams::default(), 0)?;
    let summary = validation.drive(&forest, &EpisodeConfig::default())?.summary();
    println!("random forest: TR {:.2} % on {} episodes", summary.tr, summary.episodes);
    assert!(summary.tr >= 85.0, "the forest scored {:.2} %", summary.tr);
    Ok(())
}
