//! Bad input, units, and the memory across ticks.

use super::*;
use crate::fit::fit_base;
use crate::spec::HyperParams;
use lfdnav_core::Heading;
use lfdnav_ml::learner::LearnerKind;
use lfdnav_ml::persist::Model;
use lfdnav_ml::Dataset;

/// A one-tree bagger of `n` features that always predicts class `class`.
fn constant(n: usize, class: u32) -> Model {
    let data = Dataset::new(vec![0.0; n * 2], n, vec![class; 2], 8).unwrap();
    fit_base(LearnerKind::Bagging, &data, &HyperParams::parse(&["n_estimators=1".into()]).unwrap(), 0)
        .unwrap()
}

fn east(x: i32, y: i32) -> Pose {
    Pose::new(Cell::new(x, y), Heading::new(0).unwrap())
}

#[test]
fn bad_readings_name_the_argument_and_change_nothing() {
    let mut nav = Navigator::owning(constant(13, 0), FeatureSet::Memory, 10.0).unwrap();
    assert_eq!(nav.act(&[1.0; 8], east(0, 0)).unwrap_err(), NavigatorError::NotReset);
    nav.reset(east(0, 0), Cell::new(5, 0)).unwrap();
    for (readings, index) in [
        (vec![1.0; 7], None),
        (vec![1.0; 9], None),
        (vec![1.0, -0.1, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0], Some(1)),
        (vec![1.0, 1.0, f32::NAN, 1.0, 1.0, 1.0, 1.0, 1.0], Some(2)),
        (vec![10.01, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0], Some(0)),
        (vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, f32::INFINITY], Some(7)),
    ] {
        let e = nav.act(&readings, east(0, 0)).unwrap_err();
        assert_eq!(e.argument(), "readings", "{e}");
        assert!(e.to_string().starts_with("readings: "), "{e}");
        match index {
            Some(i) => assert!(matches!(e, NavigatorError::Reading { index, .. } if index == i), "{e}"),
            None => assert!(matches!(e, NavigatorError::ReadingCount { .. }), "{e}"),
        }
    }
    // Nothing was recorded: the first good tick is still the first.
    assert_eq!(nav.act(&[10.0; 8], east(0, 0)).unwrap(), Action::Forward);
    assert_eq!((nav.memory().prev, nav.memory().visits), (None, 0));
    assert_eq!(nav.act(&[10.0; 8], east(1, 0)).unwrap(), Action::Forward);
    assert_eq!(nav.memory().prev, Some(Action::Forward));
}

#[test]
fn bad_poses_and_goals_name_the_argument() {
    let frame = MapFrame::new(0.5, [0.0, 0.0, 0.0], 10, 8).unwrap();
    let mut nav = Navigator::owning(constant(11, 0), FeatureSet::Paper, 10.0).unwrap().with_frame(frame);
    let arg = |r: std::result::Result<(), NavigatorError>| r.unwrap_err().argument();
    assert_eq!(arg(nav.reset(east(3, 3), Cell::new(3, 3))), "goal");
    assert!(matches!(nav.reset(east(3, 3), Cell::new(3, 3)), Err(NavigatorError::GoalAtStart { .. })));
    assert_eq!(arg(nav.reset(east(10, 3), Cell::new(3, 3))), "start");
    assert_eq!(arg(nav.reset(east(3, 3), Cell::new(3, 8))), "goal");
    assert_eq!(arg(nav.reset(east(-1, 3), Cell::new(3, 3))), "start");
    assert_eq!(arg(nav.reset_metres(MetricPose::new(1.0, 1.0, f64::NAN), (3.0, 1.0))), "start.yaw");
    assert_eq!(arg(nav.reset_metres(MetricPose::new(f64::NAN, 1.0, 0.0), (3.0, 1.0))), "start");
    assert_eq!(arg(nav.reset_metres(MetricPose::new(1.0, 1.0, 0.0), (5.5, 1.0))), "goal");
    assert_eq!(arg(nav.reset_metres(MetricPose::new(1.0, 1.0, 0.0), (1.2, 1.2))), "goal");
    nav.reset(east(3, 3), Cell::new(6, 3)).unwrap();
    let e = nav.act(&[1.0; 8], east(4, 3)).unwrap_err();
    assert!(matches!(e, NavigatorError::NotAtStart { .. }), "{e}");
    nav.act(&[1.0; 8], east(3, 3)).unwrap();
    assert_eq!(nav.act(&[1.0; 8], east(3, 8)).unwrap_err().argument(), "pose");
    let e = nav.act_metres(&[0.5; 8], MetricPose::new(1.0, 4.5, 0.0)).unwrap_err();
    assert_eq!(e.argument(), "pose", "{e}");
    assert!(e.to_string().contains("outside the map frame (10 x 8 cells)"), "{e}");
    assert_eq!(
        nav.act_metres(&[0.5; 8], MetricPose::new(1.0, 1.0, f64::INFINITY)).unwrap_err().argument(),
        "pose.yaw"
    );
    // 10 cells at 0.5 m: the range is 5 m.
    let e = nav
        .act_metres(&[0.5, 0.5, 0.5, 5.01, 0.5, 0.5, 0.5, 0.5], MetricPose::new(2.0, 2.0, 0.0))
        .unwrap_err();
    assert!(e.to_string().starts_with("readings: d4 = 5.01 m") && e.to_string().contains("range 5 m"), "{e}");
    // Without a frame: no metres, and cells far out are refused.
    let mut bare = Navigator::owning(constant(11, 0), FeatureSet::Paper, 10.0).unwrap();
    assert_eq!(
        bare.reset_metres(MetricPose::new(0.0, 0.0, 0.0), (1.0, 1.0)).unwrap_err(),
        NavigatorError::NoFrame
    );
    assert_eq!(arg(bare.reset(east(0, 0), Cell::new(i32::MAX, 0))), "goal");
    assert!(
        bare.reset(east(-500, 7), Cell::new(300, -40)).is_ok(),
        "negative cells are fine without a frame"
    );
}

#[test]
fn models_the_navigator_cannot_serve_are_refused() {
    let e = Navigator::owning(constant(11, 0), FeatureSet::Full, 10.0).unwrap_err().to_string();
    assert!(e.starts_with("model: the model takes 11 features, but the full feature set has 38"), "{e}");
    for range in [0.0, -2.0, f32::NAN, f32::INFINITY] {
        let e = Navigator::owning(constant(11, 0), FeatureSet::Paper, range).unwrap_err().to_string();
        assert!(e.starts_with("sonar_range: "), "{range}: {e}");
    }
    let data = Dataset::new(vec![0.0; 11 * 9], 11, (0..9).collect(), 9).unwrap();
    let nine =
        fit_base(LearnerKind::Bagging, &data, &HyperParams::parse(&["n_estimators=1".into()]).unwrap(), 0)
            .unwrap();
    let e = Navigator::owning(nine, FeatureSet::Paper, 10.0).unwrap_err().to_string();
    assert!(e.starts_with("model: it has 9 classes"), "{e}");
    // A file that is no model, and a 19-feature file that does not record its set.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.json");
    std::fs::write(&path, "{}").unwrap();
    assert!(Navigator::from_file(&path).is_err());
    crate::model_file::save_model(&constant(19, 0), &path).unwrap();
    let e = Navigator::from_file(&path).unwrap_err().to_string();
    assert!(e.contains("sensed and frontier"), "{e}");
    // A file that records its set and range: the navigator takes both.
    let needs = crate::model_needs::ModelNeeds::new(
        &lfdnav_core::SonarConfig { max_range: 6.0, ..Default::default() },
        FeatureSet::Frontier,
    );
    crate::model_file::save_policy_model(&constant(19, 0), &needs, &path).unwrap();
    let nav = Navigator::from_file(&path).unwrap();
    assert_eq!((nav.features(), nav.sonar_range()), (FeatureSet::Frontier, 6.0));
}

#[test]
fn dg_is_read_from_the_sonar_towards_the_goal() {
    let mut nav = Navigator::owning(constant(11, 0), FeatureSet::Paper, 10.0).unwrap();
    nav.reset(east(0, 0), Cell::new(0, -4)).unwrap(); // 4 cells North: GR 2, sonar 3
    let mut d = [10.0; 8];
    nav.act(&d, east(0, 0)).unwrap();
    assert_eq!((nav.observation().gr(), nav.observation().dg(), nav.observation().dr()), (2, 3, 4.0));
    d[2] = 3.5; // an echo before the goal
    nav.reset(east(0, 0), Cell::new(0, -4)).unwrap();
    nav.act(&d, east(0, 0)).unwrap();
    assert_eq!(nav.observation().dg(), 0);
}

/// The navigator, fed only the readings and poses, against the project's episode runner on the
/// shipped validation routes (DG by the readings on both sides): the same observation and the
/// same action at every step, for a memoryless model and one on every memory column, with clean
/// and with noisy sonars (the navigator told the noise, so its memory is a belief map too).
#[test]
fn the_navigator_acts_as_the_episode_runner_on_the_validation_routes() {
    use crate::dataset::RowsDataset;
    use crate::loaded::LoadedSet;
    use crate::shipped::ShippedSet;
    use lfdnav_core::demos::DemoOptions;
    use lfdnav_core::episode::{Driver, Episode, EpisodeConfig, Policy};
    use lfdnav_core::{GoalSight, SonarNoise};

    let sonar = lfdnav_core::SonarConfig::default();
    let validation = LoadedSet::shipped(ShippedSet::Validation, sonar).unwrap();
    let sighted = DemoOptions { goal_sight: GoalSight::Sonar, ..DemoOptions::default() };
    let rows = validation.demonstrations(&sighted).unwrap();
    let params = HyperParams::parse(&["n_estimators=3".into()]).unwrap();
    let (mut steps, mut regrown) = (0usize, 0usize);
    for (set, noise) in [
        (FeatureSet::Paper, SonarNoise::CLEAN),
        (FeatureSet::Full, SonarNoise::CLEAN),
        (FeatureSet::Full, SonarNoise::gaussian(0.1)),
    ] {
        let model = fit_base(LearnerKind::Bagging, &rows.dataset(set).unwrap(), &params, 0).unwrap();
        let config =
            EpisodeConfig { goal_sight: GoalSight::Sonar, sonar_noise: noise, ..EpisodeConfig::default() };
        for (i, job) in validation.jobs().iter().enumerate() {
            let world = job.world;
            let frame = MapFrame::new(1.0, [0.0; 3], world.grid().width(), world.grid().height()).unwrap();
            let nav = Navigator::new(&model, set, sonar.max_range).unwrap().with_sonar_noise(noise).unwrap();
            let mut nav = nav.with_frame(frame);
            let mut policy = crate::policy::classifier_policy_on(&model, set).unwrap();
            let mut ep = Episode::new(world, &job.route, &config, i as u64, Driver::of(&policy)).unwrap();
            nav.reset(ep.pose(), job.route.goal).unwrap();
            while !ep.is_done() {
                let chosen = policy.act(&ep.context());
                let acted = nav.act(ep.observation().sonars(), ep.pose()).unwrap();
                assert_eq!(nav.observation(), *ep.observation(), "{set} route {i} step {}", ep.steps());
                assert_eq!(nav.memory(), ep.memory(), "{set} route {i} step {}", ep.steps());
                assert_eq!(acted, chosen, "{set} route {i} step {}", ep.steps());
                ep.step(chosen).unwrap();
                steps += 1;
            }
            let memory = nav.trip.as_ref().and_then(|t| t.memory.as_ref()).unwrap();
            regrown += memory.extent().1;
        }
    }
    assert!(steps > 3 * 80 * 20 && regrown > 80, "{steps} steps, {regrown} regrowths");
}
