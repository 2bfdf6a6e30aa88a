//! The reward of a step, for learners that optimise one (the Gymnasium environments):
//! [`GOAL_REWARD`] on entering the goal cell, [`COLLISION_REWARD`] on a collision, otherwise the
//! progress along the expert's cost-to-go (cost before − cost after, in cells) minus
//! [`STEP_COST`].

use std::ops::Deref;

use crate::error::Result;
use lfdnav_core::episode::{Episode, Outcome, StepReport};
use lfdnav_core::{Action, World};

/// Reward for entering the goal cell.
pub const GOAL_REWARD: f64 = 10.0;
/// Reward for a collision.
pub const COLLISION_REWARD: f64 = -10.0;
/// Cost of every step that neither reaches the goal nor collides.
pub const STEP_COST: f64 = 0.01;

/// Takes one step of `episode` with `action` and returns its report and reward. Errors when
/// the episode has already ended.
///
/// ```
/// use lfdnav::core::episode::{Driver, Episode, EpisodeConfig};
/// use lfdnav::core::{Action, Cell, OccupancyGrid, Route, SonarConfig, World};
/// use lfdnav::sim::reward::{step_with_reward, GOAL_REWARD, STEP_COST};
/// let world = World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap();
/// let route = Route::new(Cell::new(1, 1), Cell::new(3, 1));
/// let mut ep = Episode::new(&world, &route, &EpisodeConfig::default(), 0, Driver::deterministic()).unwrap();
/// let (_, r) = step_with_reward(&mut ep, Action::Forward).unwrap();
/// assert!((r - (1.0 - STEP_COST)).abs() < 1e-12); // one cell closer
/// assert_eq!(step_with_reward(&mut ep, Action::Forward).unwrap().1, GOAL_REWARD);
/// ```
pub fn step_with_reward<W: Deref<Target = World>>(
    episode: &mut Episode<W>,
    action: Action,
) -> Result<(StepReport, f64)> {
    let cost = |e: &Episode<W>| e.goal().field.cost(e.pose().cell);
    let before = cost(episode).unwrap_or(0.0);
    let report = episode.step(action)?;
    let reward = match report.outcome {
        Some(Outcome::Success) => GOAL_REWARD,
        Some(Outcome::Collision) => COLLISION_REWARD,
        _ => before - cost(episode).unwrap_or(before) - STEP_COST,
    };
    Ok((report, reward))
}
