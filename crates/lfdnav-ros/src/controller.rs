//! [`StepController`]: how a differential drive follows one navigator step — turn in place to
//! face the target cell, then drive to it steering on the way, slowing down near it, the speeds
//! within the robot's limits. A step is done when the robot has reached (or passed) the target
//! along the target heading.

use lfdnav::MetricPose;

/// A planar velocity: what `/cmd_vel` carries for a differential drive.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Velocity {
    /// Forward, m/s.
    pub linear: f64,
    /// Counter-clockwise, rad/s.
    pub angular: f64,
}

impl Velocity {
    /// Standing still.
    pub const ZERO: Velocity = Velocity { linear: 0.0, angular: 0.0 };
}

/// What the controller says at one tick of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// Still under way: drive at this velocity.
    Driving(Velocity),
    /// The target is reached: stop and ask the navigator for the next step.
    Reached,
}

/// The gains and limits of the step follower (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepController {
    /// The fastest forward speed, m/s (TurtleBot3 burger: 0.22).
    pub max_linear: f64,
    /// The fastest turn, rad/s (TurtleBot3 burger: 2.84).
    pub max_angular: f64,
    /// The step is done when the target is at most this far ahead along its heading, metres.
    pub tolerance: f64,
    /// Facing further off than this the robot turns in place, radians.
    pub turn_in_place: f64,
    /// The turn rate per radian of heading error, 1/s.
    pub angular_gain: f64,
    /// Within this distance of the target the speed falls (to a fifth of `max_linear`), metres.
    pub slow_down: f64,
}

impl StepController {
    /// A follower for steps of `cell` metres at the given speed limits: tolerance a tenth of a
    /// cell, turning in place beyond 0.15 rad, slowing down within half a cell.
    pub fn for_cell(cell: f64, max_linear: f64, max_angular: f64) -> Self {
        StepController {
            max_linear,
            max_angular,
            tolerance: cell / 10.0,
            turn_in_place: 0.15,
            angular_gain: 3.0,
            slow_down: cell / 2.0,
        }
    }

    /// The velocity that takes the robot at `pose` to `target` (its cell centre and heading), or
    /// [`Progress::Reached`]. The robot steers onto the line through the target along its
    /// heading (aiming half a slow-down distance ahead, so it neither weaves nor circles the
    /// target point).
    pub fn steer(&self, pose: MetricPose, target: MetricPose) -> Progress {
        let (cos, sin) = (target.yaw.cos(), target.yaw.sin());
        let (dx, dy) = (target.x - pose.x, target.y - pose.y);
        let ahead = dx * cos + dy * sin;
        if ahead <= self.tolerance {
            return Progress::Reached;
        }
        // The robot's offset to the left of the target line.
        let left = dx * sin - dy * cos;
        let wanted = target.yaw - (left / (self.slow_down / 2.0)).atan();
        let error = wrap_angle(wanted - pose.yaw);
        let angular = (self.angular_gain * error).clamp(-self.max_angular, self.max_angular);
        if error.abs() > self.turn_in_place {
            return Progress::Driving(Velocity { linear: 0.0, angular });
        }
        let scale = (ahead / self.slow_down).clamp(0.2, 1.0);
        Progress::Driving(Velocity { linear: self.max_linear * scale * error.cos(), angular })
    }
}

/// `angle` in (−π, π].
pub fn wrap_angle(angle: f64) -> f64 {
    let a = angle.rem_euclid(std::f64::consts::TAU);
    if a > std::f64::consts::PI {
        a - std::f64::consts::TAU
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    const C: StepController = StepController {
        max_linear: 0.22,
        max_angular: 2.84,
        tolerance: 0.005,
        turn_in_place: 0.15,
        angular_gain: 3.0,
        slow_down: 0.05,
    };

    /// Integrates a differential drive following `target` from `pose`; the ticks it took.
    fn follow(mut pose: MetricPose, target: MetricPose, dt: f64) -> (MetricPose, usize) {
        for tick in 0..10_000 {
            match C.steer(pose, target) {
                Progress::Reached => return (pose, tick),
                Progress::Driving(v) => {
                    assert!(v.linear >= 0.0 && v.linear <= C.max_linear + 1e-12, "{v:?}");
                    assert!(v.angular.abs() <= C.max_angular + 1e-12, "{v:?}");
                    pose.yaw += v.angular * dt;
                    pose.x += v.linear * pose.yaw.cos() * dt;
                    pose.y += v.linear * pose.yaw.sin() * dt;
                }
            }
        }
        panic!("the step never ended");
    }

    #[test]
    fn it_turns_in_place_first_then_drives_to_the_cell() {
        let target = MetricPose::new(0.025, 0.075, FRAC_PI_2); // the cell North of (0.025, 0.025)
        match C.steer(MetricPose::new(0.025, 0.025, 0.0), target) {
            Progress::Driving(v) => assert_eq!((v.linear, v.angular), (0.0, 2.84)),
            p => panic!("{p:?}"),
        }
        let (end, ticks) = follow(MetricPose::new(0.025, 0.025, 0.0), target, 0.02);
        assert!((end.x - 0.025).abs() < 0.01 && (end.y - 0.075).abs() < 0.006, "{end:?}");
        assert!(wrap_angle(end.yaw - FRAC_PI_2).abs() < 0.2, "{end:?}");
        assert!(ticks < 100, "{ticks}");
    }

    #[test]
    fn a_diagonal_step_and_a_turn_around_arrive_too() {
        let s = 0.05;
        for (yaw0, target) in [
            (0.0, MetricPose::new(s, s, FRAC_PI_4)),
            (0.0, MetricPose::new(-s, 0.0, PI)),
            (FRAC_PI_2, MetricPose::new(s, -s, -FRAC_PI_4)),
        ] {
            let (end, _) = follow(MetricPose::new(0.0, 0.0, yaw0), target, 0.02);
            assert!((end.x - target.x).hypot(end.y - target.y) < 0.012, "{target:?} {end:?}");
        }
    }

    #[test]
    fn a_robot_past_its_target_has_reached_it() {
        let target = MetricPose::new(1.0, 0.0, 0.0);
        assert_eq!(C.steer(MetricPose::new(1.01, 0.002, 0.0), target), Progress::Reached);
        assert!(matches!(C.steer(MetricPose::new(0.9, 0.0, 0.0), target), Progress::Driving(_)));
    }

    #[test]
    fn angles_wrap_to_a_half_turn_either_side() {
        assert!((wrap_angle(3.0 * PI / 2.0) + FRAC_PI_2).abs() < 1e-12);
        assert!((wrap_angle(-3.0 * PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_angle(0.5), 0.5);
    }
}
