//! The seam between the episode runner and whatever drives the robot: [`Policy`] (a state →
//! action map), the [`StepContext`] it chooses from, and the policies the core crate itself
//! provides — the A\* expert ([`ExpertPolicy`]) and a policy on the row of a feature set
//! ([`FeaturePolicy`], the one rule every learned model drives by).
//!
//! This file sits below both [`crate::episode`] (which runs policies and re-exports these items
//! under its own path) and [`crate::memory`] (whose [`MemoryState`] a context carries), so neither
//! of those imports the other's policy code.

use crate::memory::{FeatureSet, MemoryState, MAX_FEATURES};
use crate::observe::Observation;
use crate::robot::{Action, Pose};
use crate::route::Route;
use crate::world::{GoalInfo, World};

/// Everything a policy may look at when choosing an action.
#[derive(Debug, Clone, Copy)]
pub struct StepContext<'a> {
    /// The 11-number state (possibly with sonar noise). All a learned policy on the paper's
    /// features should use (a memory policy also reads [`StepContext::memory`]).
    pub observation: &'a Observation,
    /// The true pose of the robot.
    pub pose: Pose,
    /// The world the episode runs in.
    pub world: &'a World,
    /// The goal's cached view and cost-to-go field.
    pub goal: &'a GoalInfo,
    /// The route being driven.
    pub route: &'a Route,
    /// The 0-based index of the step about to be taken.
    pub step: usize,
    /// The episode's history so far: the previous chosen action, the current cell's earlier
    /// visits and the rest of [`crate::memory`] (always with its recall). Only policies on a
    /// feature set other than [`crate::memory::FeatureSet::Paper`] read it.
    pub memory: MemoryState,
}

/// A state → action map driven by the episode runner.
pub trait Policy {
    /// The action to take in `ctx`.
    fn act(&mut self, ctx: &StepContext<'_>) -> Action;

    /// Called once before the first step of each episode. Default: nothing.
    fn reset(&mut self, _route: &Route) {}

    /// Whether the action depends only on the current observation/pose, deterministically. Loop
    /// detection is applied only to such policies (default `true`).
    fn is_deterministic(&self) -> bool {
        true
    }
}

impl<P: Policy + ?Sized> Policy for &mut P {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        (**self).act(ctx)
    }
    fn reset(&mut self, route: &Route) {
        (**self).reset(route)
    }
    fn is_deterministic(&self) -> bool {
        (**self).is_deterministic()
    }
}

impl<P: Policy + ?Sized> Policy for Box<P> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        (**self).act(ctx)
    }
    fn reset(&mut self, route: &Route) {
        (**self).reset(route)
    }
    fn is_deterministic(&self) -> bool {
        (**self).is_deterministic()
    }
}

/// The A\* expert as a policy: the action of [`crate::CostToGo::expert_action`] (the smallest turn
/// onto an optimal path). Where the goal is unreachable it answers [`Action::Forward`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ExpertPolicy;

impl Policy for ExpertPolicy {
    #[inline]
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        ctx.goal.field.expert_action(ctx.pose).unwrap_or(Action::Forward)
    }
}

/// A policy that predicts from the row of a [`FeatureSet`]: `predict(row)` maps the row
/// (observation, then for [`FeatureSet::Memory`] the context's [`MemoryState`]) to an action.
///
/// It reports [`Policy::is_deterministic`] only for [`FeatureSet::Paper`]: with memory its action
/// depends on the history, so loop detection is off and a cycle ends at the step limit.
///
/// ```
/// use lfdnav_core::episode::{run_episode, EpisodeConfig, Outcome, Policy};
/// use lfdnav_core::memory::FeatureSet;
/// use lfdnav_core::policy::FeaturePolicy;
/// use lfdnav_core::{Action, Cell, OccupancyGrid, Route, SonarConfig, World};
/// let world = World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap();
/// let route = Route::new(Cell::new(1, 1), Cell::new(8, 1));
/// // Back and forth, unless memory says the robot has been here before or went forward last.
/// let back = |row: &[f32]| {
///     if row.len() == 13 && (row[11] == 0.0 || row[12] >= 1.0) { Action::Forward } else { Action::Back }
/// };
/// let mut paper = FeaturePolicy::new(FeatureSet::Paper, back);
/// let r = run_episode(&world, &route, &mut paper, &EpisodeConfig::default(), 0).unwrap();
/// assert_eq!(r.outcome, Outcome::Loop);
/// let mut memory = FeaturePolicy::new(FeatureSet::Memory, back);
/// assert!(!memory.is_deterministic());
/// let r = run_episode(&world, &route, &mut memory, &EpisodeConfig::default(), 0).unwrap();
/// assert_eq!(r.outcome, Outcome::Success); // the visit count broke the cycle
/// assert_eq!(r.steps, 2 + 7);
/// ```
#[derive(Debug, Clone)]
pub struct FeaturePolicy<F> {
    set: FeatureSet,
    predict: F,
}

impl<F: FnMut(&[f32]) -> Action> FeaturePolicy<F> {
    /// A policy on the rows of `set`.
    pub fn new(set: FeatureSet, predict: F) -> Self {
        FeaturePolicy { set, predict }
    }

    /// The feature set it predicts from.
    pub fn features(&self) -> FeatureSet {
        self.set
    }
}

impl<F: FnMut(&[f32]) -> Action> Policy for FeaturePolicy<F> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        let mut buf = [0.0; MAX_FEATURES];
        let row = self.set.fill(ctx.observation, ctx.memory, &mut buf);
        (self.predict)(row)
    }

    fn is_deterministic(&self) -> bool {
        self.set.is_memoryless()
    }
}
