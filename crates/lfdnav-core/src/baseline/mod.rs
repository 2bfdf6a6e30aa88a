//! Sensor-only baselines: what a roboticist would drive the robot with instead of a learned
//! policy, under the same episode runner ([`crate::episode`]: same sonars, step limit and
//! outcomes).
//!
//! Both use only what the robot senses and where the goal is — the pose (odometry), the route's
//! goal cell and the sonar readings of [`crate::episode::StepContext::observation`] — plus
//! geometry that reveals no obstacle (the map's size, the sonar's maximum range and the cells a
//! ray passes, [`crate::sonar::ray_cells`]). Neither reads the world's occupancy grid, the goal's
//! cost-to-go field or the expert.
//!
//! * [`Bug2Policy`] ([`bug2`]): head along the start–goal line, follow a wall (left hand) on a hit
//!   until the line is met again closer to the goal. Its walks can be as long as an obstacle's
//!   perimeter, the map border included, so the step limit cuts some short; the module docs say
//!   where and why, and how the grid walk keeps it from missing the line.
//! * [`ReplanPolicy`] ([`replan`]): keep a [`SensedMap`] ([`sensed`]) of what the sonars have
//!   shown, plan A\* on it with unknown cells taken as free, replan when the sonars reveal an
//!   obstacle on the plan. Complete: it reaches every reachable goal, given the steps.
//!
//! Both depend on their history, so they report [`crate::episode::Policy::is_deterministic`]
//! `false`: loop detection does not apply, an episode that circles ends at the step limit. With
//! noise-free sensors neither ever collides: every step they take is one the sonars have just
//! proved legal. They plan for the point robot of the grid the sonars measure; a world built for a
//! robot radius ([`crate::World::with_robot`]) steps on its configuration space, which the sonars
//! do not show, so they are meant for radius 0.
//!
//! ```
//! use lfdnav_core::baseline::{Bug2Policy, ReplanPolicy};
//! use lfdnav_core::episode::{evaluate, EpisodeConfig, EpisodeJob, Outcome};
//! use lfdnav_core::{Cell, OccupancyGrid, Route, SonarConfig, World};
//! let mut g = OccupancyGrid::new(53, 53);
//! g.fill_rect(10, 10, 40, 12, true);
//! let world = World::new(g, SonarConfig::default()).unwrap();
//! let jobs = [EpisodeJob { world: &world, route: Route::new(Cell::new(25, 2), Cell::new(25, 50)) }];
//! let bug = evaluate(&jobs, |_| Bug2Policy::new(), &EpisodeConfig::default()).unwrap();
//! let replan = evaluate(&jobs, |_| ReplanPolicy::new(), &EpisodeConfig::default()).unwrap();
//! assert_eq!((bug[0].outcome, replan[0].outcome), (Outcome::Success, Outcome::Success));
//! ```

pub mod belief;
pub mod bug2;
mod choice;
pub mod replan;
pub mod sensed;

#[cfg(test)]
mod reference;
#[cfg(test)]
mod tests;

pub use belief::{BeliefMap, BeliefParams};
pub use bug2::Bug2Policy;
pub use choice::Baseline;
pub use replan::{BeliefReplanPolicy, BeliefSettings, ReplanPolicy, Replanner, SonarMap};
pub use sensed::{Sensed, SensedMap};
