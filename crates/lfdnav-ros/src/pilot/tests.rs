//! The tick state machine on a simulated differential drive: arrival, and every fault stopping
//! the robot with a reason.

use super::*;
use crate::controller::StepController;
use crate::msgs::{Header, Pose, PoseWithCovariance, Quaternion};
use crate::sensors::default_bearings;
use lfdnav::prelude::{fit_base, Dataset, FeatureSet, HyperParams, LearnerKind, MapFrame};

const CELL: f64 = 0.05;
const DT: f64 = 0.05;

/// A navigator whose model always predicts `action` (a class index), on a 20 × 20 frame of
/// 0.05 m cells, sonar range 10 cells (0.5 m).
fn navigator(action: u32) -> Navigator<'static> {
    let data = Dataset::new(vec![0.0; 11 * 2], 11, vec![action; 2], 8).unwrap();
    let model =
        fit_base(LearnerKind::Bagging, &data, &HyperParams::parse(&["n_estimators=1".into()]).unwrap(), 0)
            .unwrap();
    let frame = MapFrame::new(CELL, [0.0, 0.0, 0.0], 20, 20).unwrap();
    Navigator::owning(model, FeatureSet::Paper, 10.0).unwrap().with_frame(frame)
}

fn pilot(action: u32, map: Option<OccupancyGrid>) -> Pilot {
    let config = PilotConfig {
        controller: StepController::for_cell(CELL, 0.22, 2.84),
        reading_timeout: 0.5,
        odometry_timeout: 0.5,
        max_steps: 50,
        readings_source: "/scan".into(),
        odometry_source: "/odom".into(),
    };
    Pilot::new(navigator(action), map, SonarRing::new(default_bearings(), 0.0, 10.0 * CELL), config)
}

/// The centre of cell (x, y) of the frame (row 0 at the top: y metres grow upwards).
fn centre(x: i32, y: i32) -> (f64, f64) {
    ((x as f64 + 0.5) * CELL, (20.0 - y as f64 - 0.5) * CELL)
}

fn odometry(p: MetricPose) -> Odometry {
    let pose = Pose {
        position: crate::msgs::Point { x: p.x, y: p.y, z: 0.0 },
        orientation: Quaternion::from_yaw(p.yaw),
    };
    Odometry { pose: PoseWithCovariance { pose, ..Default::default() }, ..Default::default() }
}

fn goal(x: f64, y: f64) -> PoseStamped {
    PoseStamped {
        header: Header { frame_id: "map".into(), ..Header::default() },
        pose: Pose { position: crate::msgs::Point { x, y, z: 0.0 }, orientation: Quaternion::default() },
    }
}

/// A 360-ray scan reading `range` everywhere, reaching 3.5 m.
fn scan(range: f32) -> LaserScan {
    let inc = std::f64::consts::TAU / 360.0;
    LaserScan {
        angle_min: 0.0,
        angle_increment: inc as f32,
        angle_max: (inc * 359.0) as f32,
        range_min: 0.12,
        range_max: 3.5,
        ranges: vec![range; 360],
        ..LaserScan::default()
    }
}

/// A robot integrating the pilot's twists, sending a free scan and odometry every tick while
/// `sensing(t)` says so. Returns the pose, the events and the last velocity after `ticks`.
struct Run {
    pilot: Pilot,
    pose: MetricPose,
    t: f64,
    events: Vec<Event>,
    last: Velocity,
}

impl Run {
    fn new(pilot: Pilot, cell: (i32, i32), yaw: f64) -> Self {
        let (x, y) = centre(cell.0, cell.1);
        Run { pilot, pose: MetricPose::new(x, y, yaw), t: 0.0, events: Vec::new(), last: Velocity::ZERO }
    }

    fn ticks(&mut self, n: usize, scans: bool, odom: bool) {
        for _ in 0..n {
            if scans {
                self.pilot.on_scan("/scan", &scan(f32::INFINITY), self.t);
            }
            if odom {
                self.pilot.on_odometry(&odometry(self.pose), self.t);
            }
            let (v, events) = self.pilot.tick(self.t);
            self.events.extend(events);
            self.last = v;
            self.pose.yaw += v.angular * DT;
            self.pose.x += v.linear * self.pose.yaw.cos() * DT;
            self.pose.y += v.linear * self.pose.yaw.sin() * DT;
            self.t += DT;
        }
    }

    fn stopped(&self) -> Option<&Fault> {
        self.events.iter().find_map(|e| match e {
            Event::Stopped(f) => Some(f),
            _ => None,
        })
    }
}

#[test]
fn the_robot_drives_step_by_step_to_the_goal_and_stops_there() {
    let mut run = Run::new(pilot(0, None), (2, 5), 0.0);
    let (gx, gy) = centre(8, 5);
    run.pilot.on_goal(&goal(gx, gy));
    run.ticks(200, true, true);
    assert!(run.pilot.arrived(), "{:?}", run.events);
    assert_eq!(run.last, Velocity::ZERO);
    let steps: Vec<_> = run.events.iter().filter(|e| matches!(e, Event::Step(_))).collect();
    assert_eq!(steps.len(), 6);
    assert!(run.events.contains(&Event::Arrived { steps: 6 }), "{:?}", run.events);
    assert!((run.pose.x - gx).abs() < CELL / 2.0 && (run.pose.y - gy).abs() < CELL / 2.0, "{:?}", run.pose);
    // Standing at the goal: zero, tick after tick.
    run.ticks(5, true, true);
    assert_eq!(run.last, Velocity::ZERO);
}

#[test]
fn readings_that_stop_arriving_stop_the_robot_until_they_come_back() {
    let mut run = Run::new(pilot(0, None), (2, 5), 0.0);
    let (gx, gy) = centre(15, 5);
    run.pilot.on_goal(&goal(gx, gy));
    run.ticks(10, true, true);
    assert!(run.pose.x > centre(3, 5).0, "driving: {:?} {:?}", run.pose, run.events);
    run.ticks(12, false, true); // 0.6 s without a scan: past the 0.5 s timeout
    assert_eq!(run.last, Velocity::ZERO);
    let hold = run.events.iter().find_map(|e| match e {
        Event::Hold(why) => Some(why.clone()),
        _ => None,
    });
    let hold = hold.expect("a hold event");
    assert!(hold.starts_with("/scan: none for 0.5") && hold.ends_with("(timeout 0.5 s)"), "{hold}");
    let holds = run.events.iter().filter(|e| matches!(e, Event::Hold(_))).count();
    assert_eq!(holds, 1, "one hold logged while it lasts: {:?}", run.events);
    let x = run.pose.x;
    run.ticks(5, false, true);
    assert_eq!(run.pose.x, x, "the robot stays put");
    run.ticks(200, true, true);
    assert!(run.events.contains(&Event::Resumed));
    assert!(run.pilot.arrived(), "{:?}", run.events);
}

#[test]
fn odometry_that_stops_arriving_stops_the_robot() {
    let mut run = Run::new(pilot(0, None), (2, 5), 0.0);
    run.pilot.on_goal(&goal(centre(15, 5).0, centre(15, 5).1));
    run.ticks(5, true, true);
    run.ticks(12, true, false);
    assert_eq!(run.last, Velocity::ZERO);
    assert!(run.events.iter().any(|e| matches!(e, Event::Hold(w) if w.starts_with("/odom: none for"))));
}

#[test]
fn a_goal_outside_the_map_is_refused_and_the_robot_stays() {
    let mut run = Run::new(pilot(0, None), (2, 5), 0.0);
    run.pilot.on_goal(&goal(5.0, 0.3));
    run.ticks(3, true, true);
    assert_eq!(run.last, Velocity::ZERO);
    let fault = run.stopped().expect("stopped").to_string();
    assert!(
        fault.starts_with("goal refused: goal: (5 m, 0.3 m) is outside the map frame (20 x 20 cells)"),
        "{fault}"
    );
    // A good goal afterwards starts a trip.
    run.pilot.on_goal(&goal(centre(4, 5).0, centre(4, 5).1));
    run.ticks(100, true, true);
    assert!(run.pilot.arrived());
}

#[test]
fn a_goal_walled_off_or_on_an_obstacle_is_unreachable() {
    let mut map = OccupancyGrid::new(20, 20);
    for k in 0..3 {
        // A box around cell (15, 5) with its centre blocked too.
        for c in [Cell::new(14 + k, 4), Cell::new(14 + k, 6), Cell::new(14, 4 + k), Cell::new(16, 4 + k)] {
            map.set_blocked(c, true).unwrap();
        }
    }
    let mut run = Run::new(pilot(0, Some(map.clone())), (2, 5), 0.0);
    run.pilot.on_goal(&goal(centre(15, 5).0, centre(15, 5).1));
    run.ticks(3, true, true);
    assert_eq!(run.last, Velocity::ZERO);
    let fault = run.stopped().expect("stopped").to_string();
    assert!(fault.ends_with("has no path to it from the robot's cell on the map"), "{fault}");
    map.set_blocked(Cell::new(8, 5), true).unwrap();
    let mut run = Run::new(pilot(0, Some(map)), (2, 5), 0.0);
    run.pilot.on_goal(&goal(centre(8, 5).0, centre(8, 5).1));
    run.ticks(3, true, true);
    assert!(run
        .stopped()
        .expect("stopped")
        .to_string()
        .ends_with("is on an obstacle of the map, or within the robot's radius of one"));
    // A robot whose odometry puts it on an obstacle: not started.
    let mut map = OccupancyGrid::new(20, 20);
    map.set_blocked(Cell::new(2, 5), true).unwrap();
    let mut run = Run::new(pilot(0, Some(map)), (2, 5), 0.0);
    run.pilot.on_goal(&goal(centre(8, 5).0, centre(8, 5).1));
    run.ticks(3, true, true);
    assert_eq!(run.pilot.fault(), Some(&Fault::StartBlocked { x: 2, y: 5 }));
    assert_eq!(run.last, Velocity::ZERO);
}

#[test]
fn a_sensor_that_does_not_fit_the_model_stops_the_robot() {
    let mut run = Run::new(pilot(0, None), (2, 5), 0.0);
    run.pilot.on_goal(&goal(centre(15, 5).0, centre(15, 5).1));
    run.ticks(5, true, true);
    let mut short = scan(0.2);
    short.range_max = 0.3; // the model's sonars reach 0.5 m
    run.pilot.on_scan("/scan", &short, run.t);
    run.ticks(1, false, true);
    assert_eq!(run.last, Velocity::ZERO);
    let fault = run.stopped().expect("stopped").to_string();
    assert!(fault.starts_with("sensor layout: /scan: the sensor's max range 0.3 m is shorter"), "{fault}");
    assert!(matches!(run.pilot.fault(), Some(Fault::Layout(_))));
    run.ticks(5, true, true);
    assert_eq!(run.last, Velocity::ZERO, "stopped for good");
}

#[test]
fn malformed_messages_hold_the_robot_until_good_ones_come() {
    let mut run = Run::new(pilot(0, None), (2, 5), 0.0);
    run.pilot.on_goal(&goal(centre(15, 5).0, centre(15, 5).1));
    run.ticks(5, true, true);
    // A scan whose ray count does not match its angles.
    let mut bad = scan(1.0);
    bad.ranges.truncate(10);
    run.pilot.on_scan("/scan", &bad, run.t);
    run.ticks(1, false, true);
    assert_eq!(run.last, Velocity::ZERO);
    assert!(run
        .events
        .iter()
        .any(|e| matches!(e, Event::Hold(w) if w.starts_with("malformed message: /scan: not a scan"))));
    // A message DDS could not decode, on the odometry.
    run.ticks(3, true, true);
    run.pilot.on_malformed(Input::Odometry, "/odom", "CDR: unexpected end of data");
    run.ticks(1, true, false);
    assert_eq!(run.last, Velocity::ZERO);
    assert!(run.events.iter().any(
        |e| matches!(e, Event::Hold(w) if w == "/odom: malformed message (CDR: unexpected end of data)")
    ));
    // A pose that is not a number.
    run.ticks(2, true, true);
    run.pilot.on_odometry(&odometry(MetricPose::new(f64::NAN, 0.0, 0.0)), run.t);
    let (v, events) = run.pilot.tick(run.t);
    assert_eq!(v, Velocity::ZERO);
    assert!(events.iter().any(|e| matches!(e, Event::Hold(w) if w.contains("is not finite"))), "{events:?}");
    run.ticks(300, true, true);
    assert!(run.pilot.arrived(), "{:?}", run.events);
    // A goal that cannot be decoded ends a trip.
    run.pilot.on_goal(&goal(centre(2, 5).0, centre(2, 5).1));
    run.pilot.on_malformed(Input::Goal, "/goal_pose", "bad header");
    run.ticks(1, true, true);
    assert_eq!(
        run.pilot.fault(),
        Some(&Fault::MalformedGoal("/goal_pose: malformed message (bad header)".into()))
    );
}

#[test]
fn a_policy_that_never_gets_there_is_stopped_after_its_step_budget() {
    // Always Left90: the robot circles four cells forever.
    let mut run = Run::new(pilot(3, None), (5, 5), 0.0);
    run.pilot.on_goal(&goal(centre(15, 15).0, centre(15, 15).1));
    run.ticks(2000, true, true);
    assert_eq!(run.pilot.fault(), Some(&Fault::TooManySteps { steps: 50 }));
    assert_eq!(run.last, Velocity::ZERO);
}

#[test]
fn a_step_off_the_map_or_into_an_obstacle_is_not_taken() {
    // Always Forward towards the East edge; the goal is elsewhere.
    let mut run = Run::new(pilot(0, None), (17, 5), 0.0);
    run.pilot.on_goal(&goal(centre(2, 15).0, centre(2, 15).1));
    run.ticks(200, true, true);
    let fault = run.pilot.fault().expect("stopped").to_string();
    assert_eq!(fault, "step: Forward leads to cell (20, 5), outside the map; not taken");
    assert!((run.pose.x - centre(19, 5).0).abs() < CELL / 2.0, "{:?}", run.pose);
    assert_eq!(run.last, Velocity::ZERO);
    let mut map = OccupancyGrid::new(20, 20);
    map.set_blocked(Cell::new(7, 5), true).unwrap();
    let mut run = Run::new(pilot(0, Some(map)), (2, 5), 0.0);
    run.pilot.on_goal(&goal(centre(2, 15).0, centre(2, 15).1));
    run.ticks(200, true, true);
    let fault = run.pilot.fault().expect("stopped").to_string();
    assert_eq!(fault, "step: Forward leads to cell (7, 5), an obstacle of the map; not taken");
}
