//! The seam between the episode runner and whatever drives the robot: [`Policy`] (a state →
//! action map), the [`StepContext`] it chooses from, and the policies the core crate itself
//! provides — the A\* expert ([`ExpertPolicy`]) and a policy on the row of a feature set
//! ([`FeaturePolicy`], the one rule every learned model drives by).
//!
//! This file sits below both [`crate::episode`] (which runs policies and re-exports these items
//! under its own path) and [`crate::memory`] (whose [`MemoryState`] a context carries), so neither
//! of those imports the other's policy code.

use crate::memory::{FeatureSet, MemoryNeeds, MemoryState, MAX_FEATURES};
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
    /// visits and the rest of [`crate::memory`] — the columns of the driver's
    /// [`Policy::memory_needs`] (the others read 0). Only policies on a feature set other than
    /// [`crate::memory::FeatureSet::Paper`] read it.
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

    /// The memory columns [`StepContext::memory`] must hold for this policy; the episode
    /// computes only those (the others read 0). Default [`MemoryNeeds::ALL`]: a policy that does
    /// not say may read anything. A policy that reads no memory says [`MemoryNeeds::NONE`] and
    /// its episodes do no memory work.
    fn memory_needs(&self) -> MemoryNeeds {
        MemoryNeeds::ALL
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
    fn memory_needs(&self) -> MemoryNeeds {
        (**self).memory_needs()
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
    fn memory_needs(&self) -> MemoryNeeds {
        (**self).memory_needs()
    }
}

/// What an episode must know of whoever chooses its actions ([`crate::Episode::new`]): whether
/// the choice is a deterministic function of the observation or pose (then loop detection
/// applies), and which memory columns it reads (the episode computes only those).
///
/// ```
/// use lfdnav_core::memory::{FeatureSet, MemoryNeeds};
/// use lfdnav_core::policy::{Driver, ExpertPolicy, FeaturePolicy};
/// use lfdnav_core::Action;
/// assert_eq!(Driver::of(&ExpertPolicy), Driver::deterministic().reading(MemoryNeeds::NONE));
/// let sensed = FeaturePolicy::new(FeatureSet::Sensed, |_: &[f32]| Action::Forward);
/// assert_eq!(Driver::of(&sensed), Driver::stochastic().reading(MemoryNeeds::of(FeatureSet::Sensed)));
/// assert_eq!(Driver::deterministic().reads, MemoryNeeds::ALL);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Driver {
    /// Whether the action depends only on the current observation or pose ([`Policy::is_deterministic`]).
    pub deterministic: bool,
    /// The memory columns it reads ([`Policy::memory_needs`]).
    pub reads: MemoryNeeds,
}

impl Driver {
    /// A deterministic driver that may read every memory column.
    pub const fn deterministic() -> Self {
        Driver { deterministic: true, reads: MemoryNeeds::ALL }
    }

    /// A driver whose action may depend on the history or chance, and that may read every
    /// memory column.
    pub const fn stochastic() -> Self {
        Driver { deterministic: false, reads: MemoryNeeds::ALL }
    }

    /// This driver, reading only the columns of `reads`.
    pub const fn reading(self, reads: MemoryNeeds) -> Self {
        Driver { reads, ..self }
    }

    /// The driver `policy` is.
    pub fn of<P: Policy + ?Sized>(policy: &P) -> Self {
        Driver { deterministic: policy.is_deterministic(), reads: policy.memory_needs() }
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

    fn memory_needs(&self) -> MemoryNeeds {
        MemoryNeeds::NONE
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

    /// The action on the row of `observation` and `memory` ([`FeatureSet::fill`]): what
    /// [`Policy::act`] does with a step's context, for a caller that has no world (a robot's
    /// own navigator).
    ///
    /// ```
    /// use lfdnav_core::memory::{FeatureSet, MemoryState};
    /// use lfdnav_core::policy::FeaturePolicy;
    /// use lfdnav_core::{Action, Observation};
    /// let mut p = FeaturePolicy::new(FeatureSet::Memory, |row: &[f32]| {
    ///     if row[12] > 0.0 { Action::Left90 } else { Action::Forward }
    /// });
    /// let seen = MemoryState { visits: 1, ..MemoryState::default() };
    /// assert_eq!(p.act_on(&Observation::default(), MemoryState::default()), Action::Forward);
    /// assert_eq!(p.act_on(&Observation::default(), seen), Action::Left90);
    /// ```
    pub fn act_on(&mut self, observation: &Observation, memory: MemoryState) -> Action {
        let mut buf = [0.0; MAX_FEATURES];
        let row = self.set.fill(observation, memory, &mut buf);
        (self.predict)(row)
    }
}

impl<F: FnMut(&[f32]) -> Action> Policy for FeaturePolicy<F> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        self.act_on(ctx.observation, ctx.memory)
    }

    fn is_deterministic(&self) -> bool {
        self.set.is_memoryless()
    }

    fn memory_needs(&self) -> MemoryNeeds {
        MemoryNeeds::of(self.set)
    }
}
