//! Demonstrations under sonar noise on the shipped validation maps: the replanner teacher may
//! lose its way (the belief replanner can believe the goal cut off); that ends the run with its
//! rows kept, never the whole collection.

use lfdnav::core::demos::DemoOptions;
use lfdnav::core::teacher::Teacher;
use lfdnav::loaded::LoadedSet;
use lfdnav::shipped::ShippedSet;
use lfdnav::{SonarConfig, SonarNoise};

#[test]
fn a_teacher_that_loses_its_way_under_noise_ends_its_run_not_the_collection() {
    let validation = LoadedSet::shipped(ShippedSet::Validation, SonarConfig::default()).unwrap();
    let noisy =
        DemoOptions { teacher: Teacher::Replan, sonar_noise: SonarNoise::INDOOR, ..DemoOptions::default() };
    let rows = validation.demonstrations(&noisy).unwrap();
    assert_eq!(rows, validation.demonstrations(&noisy).unwrap(), "seeded");
    // Every route has rows, and the noise changed the runs.
    let routes: std::collections::HashSet<(&str, usize)> =
        rows.iter().map(|r| (r.map.as_str(), r.route)).collect();
    assert_eq!(routes.len(), 80);
    let clean = validation
        .demonstrations(&DemoOptions { teacher: Teacher::Replan, ..DemoOptions::default() })
        .unwrap();
    assert_ne!(rows.len(), clean.len());
}
