//! Lock-step driving: every episode of a set of jobs advances together, the policy asked once
//! per step for the actions of all episodes still running. A policy behind a costly call (a
//! Python model's `predict`) then pays that call once per step of the longest episode instead
//! of once per step of every episode, and the results equal one-at-a-time runs
//! ([`lfdnav_core::episode::evaluate`]): the same episode seeds ([`derive_seed`]`(config.seed,
//! i)`), the same step rule, the same outcomes and paths.

use std::time::{Duration, Instant};

use crate::error::{invalid, Result};
use crate::sim::reward::step_with_reward;
use lfdnav_core::episode::{
    derive_seed, Driver, Episode, EpisodeConfig, EpisodeJob, EpisodeResult, Outcome, Policy, StepContext,
};
use lfdnav_core::memory::{FeatureSet, MemoryNeeds, MAX_FEATURES};
use lfdnav_core::{Action, Pose, World};

/// The running episodes of one lock-step step, as a [`BatchPolicy`] sees them.
pub struct Batch<'a> {
    /// Their feature rows, row-major, `n_features` numbers each.
    pub rows: &'a [f32],
    /// Numbers per row (the feature set's length).
    pub n_features: usize,
    /// Their step contexts (pose, world, goal, memory...), in the order of the rows.
    pub contexts: &'a [StepContext<'a>],
    /// The index of each in the jobs.
    pub jobs: &'a [usize],
}

impl Batch<'_> {
    /// The number of running episodes.
    pub fn len(&self) -> usize {
        self.contexts.len()
    }

    /// Whether no episode runs (never, when a policy is asked).
    pub fn is_empty(&self) -> bool {
        self.contexts.is_empty()
    }
}

/// A policy that chooses the actions of many episodes in one call.
pub trait BatchPolicy {
    /// Pushes one action per running episode of `batch` onto `out` (empty on entry), in order.
    fn act_batch(&mut self, batch: &Batch<'_>, out: &mut Vec<Action>) -> Result<()>;

    /// Whether each episode's action depends only on its current observation or pose, so that
    /// loop detection applies ([`Policy::is_deterministic`]; default `true`).
    fn is_deterministic(&self) -> bool {
        true
    }

    /// The memory columns the policy reads from [`Batch::contexts`] beyond the rows' feature set
    /// ([`Policy::memory_needs`]); the episodes compute those and the set's. Default
    /// [`MemoryNeeds::ALL`].
    fn memory_needs(&self) -> MemoryNeeds {
        MemoryNeeds::ALL
    }
}

/// Any one-episode [`Policy`] (the expert, a native model's [`crate::policy::classifier_policy`])
/// as a batch policy: asked episode by episode. It must not keep per-episode state, since one
/// instance serves every episode ([`Policy::reset`] is not called).
pub struct EachEpisode<P>(pub P);

impl<P: Policy> BatchPolicy for EachEpisode<P> {
    fn act_batch(&mut self, batch: &Batch<'_>, out: &mut Vec<Action>) -> Result<()> {
        out.extend(batch.contexts.iter().map(|c| self.0.act(c)));
        Ok(())
    }

    fn is_deterministic(&self) -> bool {
        self.0.is_deterministic()
    }

    fn memory_needs(&self) -> MemoryNeeds {
        self.0.memory_needs()
    }
}

/// A policy of its own for every episode, made by `make` and reset on the episode's route when
/// its first step is asked: for policies that keep per-episode state (the replanner's sensed
/// map, Bug2's wall walk), which [`EachEpisode`] cannot serve.
///
/// ```
/// use lfdnav::prelude::*;
/// use lfdnav::core::baseline::ReplanPolicy;
/// use lfdnav::core::baseline::Baseline;
/// use lfdnav::evaluation::run_baseline;
/// use lfdnav::sim::lockstep::{drive_lockstep, PerEpisode};
/// let val = LoadedSet::shipped(ShippedSet::Validation, SonarConfig::default()).unwrap();
/// let config = EpisodeConfig::default();
/// let mut replan = PerEpisode::new(ReplanPolicy::new);
/// let (results, _) = drive_lockstep(&val.jobs(), &config, FeatureSet::Paper, &mut replan, false).unwrap();
/// let alone = run_baseline(&val, Baseline::Replan, &config).unwrap();
/// assert!(results.iter().zip(&alone).all(|(a, b)| a.same_run(b)));
/// ```
pub struct PerEpisode<F, P> {
    make: F,
    needs: MemoryNeeds,
    policies: std::collections::HashMap<usize, P>,
}

impl<F: FnMut() -> P, P: Policy> PerEpisode<F, P> {
    /// One policy per episode, each made by `make` (called once more here, to learn what its
    /// policies read: [`Policy::memory_needs`]).
    pub fn new(mut make: F) -> Self {
        let needs = make().memory_needs();
        PerEpisode { make, needs, policies: std::collections::HashMap::new() }
    }
}

impl<F: FnMut() -> P, P: Policy> BatchPolicy for PerEpisode<F, P> {
    fn act_batch(&mut self, batch: &Batch<'_>, out: &mut Vec<Action>) -> Result<()> {
        let make = &mut self.make;
        for (c, &job) in batch.contexts.iter().zip(batch.jobs) {
            let policy = self.policies.entry(job).or_insert_with(|| {
                let mut p = make();
                p.reset(c.route);
                p
            });
            out.push(policy.act(c));
        }
        Ok(())
    }

    /// `false`: a policy with per-episode state depends on the episode's history.
    fn is_deterministic(&self) -> bool {
        false
    }

    fn memory_needs(&self) -> MemoryNeeds {
        self.needs
    }
}

/// One episode recorded step by step, in the layout of imitation learning libraries'
/// trajectories: one more observation than actions (the state the last action led to).
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    /// The job's index.
    pub job: usize,
    /// Observations, row-major, `(actions.len() + 1) × n_features`.
    pub observations: Vec<f32>,
    /// Numbers per observation.
    pub n_features: usize,
    /// The action the policy chose at each step.
    pub actions: Vec<Action>,
    /// The action the wheels executed at each step (differs from `actions` only under slip).
    pub executed: Vec<Action>,
    /// The expert's action in each observed state but the last (the label a DAgger trainer
    /// aggregates; `None` where the goal is unreachable).
    pub expert_actions: Vec<Option<Action>>,
    /// The reward of each step ([`crate::sim::reward`]).
    pub rewards: Vec<f64>,
    /// The pose in each observed state.
    pub poses: Vec<Pose>,
    /// How the episode ended.
    pub outcome: Outcome,
}

impl Rollout {
    /// Whether the episode ended in a terminal state (goal or collision) rather than being cut
    /// short (step limit, loop): imitation's `Trajectory.terminal`.
    pub fn terminal(&self) -> bool {
        self.outcome.is_terminal()
    }
}

/// An episode under way, with its recording.
struct Running<'w> {
    episode: Episode<&'w World>,
    wall: Duration,
    rollout: Option<Rollout>,
}

/// Drives every job's episode in lock-step with `policy`, observing `features`; with `record`,
/// also returns each episode's [`Rollout`]. Each episode's wall time is its share of the steps it
/// took part in (a step's time divided among the episodes it advanced).
///
/// ```
/// use lfdnav::prelude::*;
/// use lfdnav::core::episode::{evaluate, ExpertPolicy};
/// use lfdnav::sim::lockstep::{drive_lockstep, EachEpisode};
/// let val = LoadedSet::shipped(ShippedSet::Validation, SonarConfig::default()).unwrap();
/// let config = EpisodeConfig::default();
/// let (results, rollouts) =
///     drive_lockstep(&val.jobs(), &config, FeatureSet::Paper, &mut EachEpisode(ExpertPolicy), true).unwrap();
/// let alone = evaluate(&val.jobs(), |_| ExpertPolicy, &config).unwrap();
/// assert!(results.iter().zip(&alone).all(|(a, b)| a.same_run(b)));
/// let r = &rollouts.unwrap()[0];
/// assert_eq!(r.observations.len(), (r.actions.len() + 1) * 11);
/// assert!(r.terminal());
/// ```
pub fn drive_lockstep<B: BatchPolicy + ?Sized>(
    jobs: &[EpisodeJob<'_>],
    config: &EpisodeConfig,
    features: FeatureSet,
    policy: &mut B,
    record: bool,
) -> Result<(Vec<EpisodeResult>, Option<Vec<Rollout>>)> {
    let n_features = features.len();
    let driver = Driver {
        deterministic: policy.is_deterministic(),
        reads: policy.memory_needs() | MemoryNeeds::of(features),
    };
    let mut running = jobs
        .iter()
        .enumerate()
        .map(|(i, job)| {
            let episode =
                Episode::new(job.world, &job.route, config, derive_seed(config.seed, i as u64), driver)?;
            let rollout = record.then(|| Rollout {
                job: i,
                observations: Vec::new(),
                n_features,
                actions: Vec::new(),
                executed: Vec::new(),
                expert_actions: Vec::new(),
                rewards: Vec::new(),
                poses: Vec::new(),
                outcome: Outcome::StepLimit,
            });
            Ok(Running { episode, wall: Duration::ZERO, rollout })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut rows = Vec::new();
    let mut actions = Vec::new();
    let mut active: Vec<usize> = (0..running.len()).filter(|&i| !running[i].episode.is_done()).collect();
    let mut buf = [0.0f32; MAX_FEATURES];
    while !active.is_empty() {
        let t0 = Instant::now();
        rows.clear();
        actions.clear();
        {
            let contexts: Vec<StepContext<'_>> =
                active.iter().map(|&i| running[i].episode.context()).collect();
            for c in &contexts {
                rows.extend_from_slice(features.fill(c.observation, c.memory, &mut buf));
            }
            let batch = Batch { rows: &rows, n_features, contexts: &contexts, jobs: &active };
            policy.act_batch(&batch, &mut actions)?;
        }
        if actions.len() != active.len() {
            invalid!("the policy gave {} actions for {} running episodes", actions.len(), active.len());
        }
        for (k, (&i, &action)) in active.iter().zip(&actions).enumerate() {
            let r = &mut running[i];
            let expert = r.episode.expert_action();
            let pose = r.episode.pose();
            let (report, reward) = step_with_reward(&mut r.episode, action)?;
            if let Some(rec) = &mut r.rollout {
                rec.observations.extend_from_slice(&rows[k * n_features..(k + 1) * n_features]);
                rec.actions.push(action);
                rec.executed.push(report.executed);
                rec.expert_actions.push(expert);
                rec.rewards.push(reward);
                rec.poses.push(pose);
            }
        }
        let share = t0.elapsed() / active.len() as u32;
        for &i in &active {
            running[i].wall += share;
        }
        active.retain(|&i| !running[i].episode.is_done());
    }
    let mut results = Vec::with_capacity(running.len());
    let mut rollouts = record.then(|| Vec::with_capacity(running.len()));
    for r in running {
        let (pose, outcome, observation, memory) =
            (r.episode.pose(), r.episode.outcome(), *r.episode.observation(), r.episode.memory());
        if let (Some(mut rec), Some(list)) = (r.rollout, rollouts.as_mut()) {
            rec.observations.extend_from_slice(features.fill(&observation, memory, &mut buf));
            rec.poses.push(pose);
            rec.outcome = outcome.unwrap_or(Outcome::StepLimit);
            list.push(rec);
        }
        results.push(r.episode.into_result(r.wall)?);
    }
    Ok((results, rollouts))
}
