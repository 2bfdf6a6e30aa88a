//! A robot of your own driven by a trained policy: its own grid world, its own sonar ray casting
//! and its own motion — no lfdnav simulator on the robot's side — and `lfdnav::Navigator`
//! choosing each step from the eight readings, the pose and the goal, in metres and radians.
//!
//! `cargo run --release -p lfdnav --example own_robot [MODEL_FILE]`: with no file, a paper-features
//! forest is trained first on the shipped training maps, its DG read from the sonars as the
//! navigator reads it (`docs/navigator.md`).

use lfdnav::core::demos::DemoOptions;
use lfdnav::prelude::*;
use lfdnav::GoalSight;

/// The robot's world: 0.1 m cells, `#` an obstacle. Its own, not an lfdnav map.
const WORLD: [&str; 12] = [
    "..............................",
    "..............................",
    "..........#######.............",
    "................#.............",
    "................#.....#####...",
    "......###.......#.............",
    "......###.....................",
    "......###..........######.....",
    "..............................",
    "..###.........................",
    "..............................",
    "..............................",
];
const CELL: f64 = 0.1; // metres

/// Whether the point (x, y) in metres (y up) is an obstacle or off the world.
fn blocked(x: f64, y: f64) -> bool {
    let (col, row) = ((x / CELL).floor(), WORLD.len() as f64 - 1.0 - (y / CELL).floor());
    if col < 0.0 || row < 0.0 || col >= WORLD[0].len() as f64 || row >= WORLD.len() as f64 {
        return true;
    }
    WORLD[row as usize].as_bytes()[col as usize] == b'#'
}

/// The robot's sonar: march along `yaw` from (x, y) to the first obstacle, at most `range` m.
fn sonar(x: f64, y: f64, yaw: f64, range: f64) -> f64 {
    let mut t = 0.0;
    while t < range && !blocked(x + t * yaw.cos(), y + t * yaw.sin()) {
        t += CELL / 1000.0;
    }
    t.min(range)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // --- lfdnav: a navigator from a model file, or a forest trained here.
    let mut nav = match std::env::args().nth(1) {
        Some(path) => Navigator::from_file(path)?,
        None => {
            let sonar = SonarConfig::default();
            let train = LoadedSet::shipped(ShippedSet::Train, sonar)?;
            let demos = DemoOptions { goal_sight: GoalSight::Sonar, ..DemoOptions::default() };
            let data = train.demonstrations(&demos)?.dataset(FeatureSet::Paper)?;
            let forest = fit_base(LearnerKind::RandomForest, &data, &HyperParams::default(), 0)?;
            Navigator::owning(forest, FeatureSet::Paper, sonar.max_range)?
        }
    };
    let frame = MapFrame::new(CELL, [0.0, 0.0, 0.0], WORLD[0].len(), WORLD.len())?;
    nav = nav.with_frame(frame);
    let range = CELL * nav.sonar_range() as f64;
    // --- the robot: start bottom-left facing East (yaw 0), goal top-right.
    let (mut x, mut y, mut yaw) = (0.15, 0.15, 0.0);
    let goal = (2.75, 1.05);
    nav.reset_metres(MetricPose::new(x, y, yaw), goal)?;
    for tick in 0..200 {
        // Eight readings, sonar k looking k·45° to the left of the heading.
        let readings: Vec<f64> =
            (0..8).map(|k| sonar(x, y, yaw + k as f64 * std::f64::consts::FRAC_PI_4, range)).collect();
        let command = nav.act_metres(&readings, MetricPose::new(x, y, yaw))?;
        let target = command.metric.expect("a navigator with a frame gives metres");
        // The robot's own motion rule: drive to the target cell's centre unless it is blocked.
        assert!(!blocked(target.x, target.y), "tick {tick}: {:?} into an obstacle", command.action);
        (x, y, yaw) = (target.x, target.y, target.yaw);
        if ((x - goal.0).abs() < CELL / 2.0) && ((y - goal.1).abs() < CELL / 2.0) {
            println!("arrived at ({x:.2} m, {y:.2} m) after {} ticks", tick + 1);
            return Ok(());
        }
    }
    panic!("the robot did not reach the goal in 200 ticks");
}
