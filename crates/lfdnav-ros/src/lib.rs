//! The ROS 2 navigator node's logic, with no DDS in it: the messages it speaks ([`msgs`]), the
//! sonar ring it reads from `Range` and `LaserScan` messages ([`sensors`]), the step follower that
//! turns a navigator command and odometry into a twist ([`controller`]) and the tick state machine
//! with its fault handling ([`pilot`]). The `lfdnav-ros` binary adds the DDS plumbing
//! (`ros2-client`) and the flags; `docs/ros2.md` says how to run it.

pub mod controller;
pub mod msgs;
pub mod pilot;
pub mod sensors;

pub use controller::{StepController, Velocity};
pub use pilot::{Event, Fault, Input, Pilot, PilotConfig};
pub use sensors::{ReadingError, SonarRing};
