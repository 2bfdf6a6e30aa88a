//! Episodes: a [`Policy`] drives the robot along one route of one [`World`] until it succeeds,
//! collides, loops or runs out of steps; [`Summary`] turns many episodes into the paper's TR, TE
//! and TP.
//!
//! * A learned policy uses only [`StepContext::observation`]; the expert (and later a DAgger-style
//!   learner/expert mixture) also reads the pose, the world and the goal's cost-to-go field from
//!   the same context.
//! * [`run_episode`] times the whole episode (policy inference included).
//! * [`evaluate`] runs many (world, route) episodes in parallel with rayon; each episode gets a
//!   fresh policy from a factory and a seed derived from [`EpisodeConfig::seed`] and its index, so
//!   the results (except wall times) are identical for any number of threads.

use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::memory::{MemoryState, MemoryTracker};
use crate::observe::Observation;
use crate::robot::{step, Action, Pose, StepOutcome};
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
    /// The episode's history so far: the previous chosen action and the current cell's earlier
    /// visits ([`crate::memory`]). Only policies on [`crate::memory::FeatureSet::Memory`] read it.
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

/// How many steps an episode may take.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum StepLimit {
    /// `max(floor, ceil(factor × optimal steps))`, where optimal steps is the step count of an
    /// optimal path from the start; when the goal is unreachable, `factor × (W + H)` stands in
    /// for it.
    Auto {
        /// Multiple of the optimal number of steps (default 4, as in PAPER.md).
        factor: f64,
        /// Lower bound (default 64 ≈ the width of a 53×53 validation map), so that a short route
        /// still leaves room for a detour or two.
        floor: usize,
    },
    /// A fixed number of steps.
    Fixed(usize),
}

impl Default for StepLimit {
    fn default() -> Self {
        StepLimit::Auto { factor: 4.0, floor: 64 }
    }
}

impl StepLimit {
    /// The limit for an episode whose optimal path has `optimal_steps` steps (`None` =
    /// unreachable) on a `width`×`height` map.
    ///
    /// ```
    /// use lfdnav_core::episode::StepLimit;
    /// assert_eq!(StepLimit::default().resolve(Some(46), 53, 53), 184);
    /// assert_eq!(StepLimit::default().resolve(Some(3), 53, 53), 64);
    /// assert_eq!(StepLimit::Fixed(10).resolve(Some(46), 53, 53), 10);
    /// ```
    pub fn resolve(&self, optimal_steps: Option<usize>, width: usize, height: usize) -> usize {
        match *self {
            StepLimit::Fixed(n) => n,
            StepLimit::Auto { factor, floor } => {
                let base = optimal_steps.unwrap_or(width + height) as f64;
                ((factor * base).ceil() as usize).max(floor)
            }
        }
    }
}

/// Settings of the episode runner.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeConfig {
    /// The step limit rule (default 4× optimal steps, at least 64).
    pub step_limit: StepLimit,
    /// Stop with [`Outcome::Loop`] when the same (cell, heading) is reached twice (default on).
    /// Applied only when it is sound: the policy reports [`Policy::is_deterministic`], the
    /// sensors are noise-free and there is no slip — then the robot would repeat the same cycle
    /// forever.
    pub loop_detection: bool,
    /// Sonar noise σ as a fraction of R; `None` = the world's [`crate::SonarConfig::noise_sigma`].
    pub noise_sigma: Option<f32>,
    /// Seed of the sonar noise and the actuation slip; episode `i` of [`evaluate`] uses
    /// [`derive_seed`]`(seed, i)`.
    pub seed: u64,
    /// Actuation slip: the probability (0..=1) that the executed action is a random neighbour of
    /// the chosen one (heading offset ±1, i.e. ±45°, each with probability `slip / 2`). Default 0.
    /// Drawn from its own generator (seeded from the episode seed), so the sonar noise of a run
    /// does not change with `slip`, and `slip = 0` draws nothing.
    #[serde(default)]
    pub slip: f32,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig {
            step_limit: StepLimit::default(),
            loop_detection: true,
            noise_sigma: None,
            seed: 0,
            slip: 0.0,
        }
    }
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Outcome {
    /// The robot entered the goal cell.
    Success,
    /// A step hit an obstacle, left the map or cut a corner.
    Collision,
    /// The same (cell, heading) was reached twice (deterministic policy, noise-free sensors).
    Loop,
    /// The step limit was reached.
    StepLimit,
}

/// The record of one episode.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeResult {
    /// How it ended.
    pub outcome: Outcome,
    /// Steps taken (a colliding step is not counted).
    pub steps: usize,
    /// Sum of the step lengths (1 or √2) of the steps taken.
    pub path_length: f64,
    /// Optimal length of the route, `None` when the goal is unreachable.
    pub optimal_length: Option<f64>,
    /// Wall time of the whole episode, policy inference included.
    pub wall_time: Duration,
    /// Poses visited, the start pose first.
    pub trajectory: Vec<Pose>,
}

impl EpisodeResult {
    /// Whether two results agree in everything but wall time.
    pub fn same_run(&self, other: &EpisodeResult) -> bool {
        self.outcome == other.outcome
            && self.steps == other.steps
            && self.path_length == other.path_length
            && self.optimal_length == other.optimal_length
            && self.trajectory == other.trajectory
    }
}

/// Runs one episode of `policy` on `route` in `world`, drawing sonar noise (if any) from a
/// ChaCha8 generator seeded with `seed`, and actuation slip (if any) from another seeded with
/// [`derive_seed`]`(seed, SLIP_STREAM)`.
///
/// Errors when the start or goal lies outside the map, the start is blocked, or
/// [`EpisodeConfig::slip`] is not a probability.
///
/// ```
/// use lfdnav_core::episode::{run_episode, EpisodeConfig, ExpertPolicy, Outcome};
/// use lfdnav_core::{Cell, OccupancyGrid, Route, SonarConfig, World};
/// let mut g = OccupancyGrid::new(53, 53);
/// g.fill_rect(20, 0, 22, 40, true);
/// let world = World::new(g, SonarConfig::default()).unwrap();
/// let route = Route::new(Cell::new(2, 2), Cell::new(48, 48));
/// let r = run_episode(&world, &route, &mut ExpertPolicy, &EpisodeConfig::default(), 0).unwrap();
/// assert_eq!(r.outcome, Outcome::Success);
/// assert!((r.path_length - r.optimal_length.unwrap()).abs() < 1e-9);
/// assert_eq!(r.trajectory.last().unwrap().cell, Cell::new(48, 48));
/// ```
pub fn run_episode<P: Policy + ?Sized>(
    world: &World,
    route: &Route,
    policy: &mut P,
    config: &EpisodeConfig,
    seed: u64,
) -> Result<EpisodeResult> {
    let t0 = Instant::now();
    let grid = world.grid();
    let goal = world.goal(route.goal)?;
    let start_index = grid.index(route.start).ok_or(Error::OutOfBounds {
        x: route.start.x as i64,
        y: route.start.y as i64,
        width: grid.width(),
        height: grid.height(),
    })?;
    if grid.is_blocked(route.start) {
        return Err(Error::Invalid(format!(
            "route start ({}, {}) is an obstacle",
            route.start.x, route.start.y
        )));
    }
    let optimal_length = goal.field.cost(route.start);
    let limit = config.step_limit.resolve(goal.field.steps(route.start), grid.width(), grid.height());
    let sigma = config.noise_sigma.unwrap_or(world.sonar_config().noise_sigma);
    let slip = config.slip;
    if !(0.0..=1.0).contains(&slip) {
        return Err(Error::Invalid(format!("slip must be a probability in 0..=1, got {slip}")));
    }
    let detect_loops = config.loop_detection && sigma == 0.0 && slip == 0.0 && policy.is_deterministic();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut slip_rng = ChaCha8Rng::seed_from_u64(derive_seed(seed, SLIP_STREAM));
    let mut visited =
        if detect_loops { vec![0u64; (grid.width() * grid.height() * 8).div_ceil(64)] } else { vec![] };

    policy.reset(route);
    let mut pose = world.start_pose(route);
    let mut memory = MemoryTracker::new(grid.width(), grid.height(), pose.cell);
    let mut trajectory = vec![pose];
    let mut path_length = 0.0;
    let mut steps = 0;
    fn mark(visited: &mut [u64], index: usize, pose: Pose) -> bool {
        let bit = index * 8 + pose.heading.index() as usize;
        let seen = visited[bit / 64] & (1 << (bit % 64)) != 0;
        visited[bit / 64] |= 1 << (bit % 64);
        seen
    }
    if detect_loops {
        mark(&mut visited, start_index, pose);
    }
    let outcome = loop {
        if pose.cell == route.goal {
            break Outcome::Success;
        }
        if steps >= limit {
            break Outcome::StepLimit;
        }
        let observation = if sigma > 0.0 {
            world.observe_noisy(pose, goal, sigma, &mut rng)
        } else {
            world.observe(pose, goal)
        };
        let ctx = StepContext {
            observation: &observation,
            pose,
            world,
            goal,
            route,
            step: steps,
            memory: memory.state(),
        };
        let chosen = policy.act(&ctx);
        let mut action = chosen;
        if slip > 0.0 && slip_rng.random::<f32>() < slip {
            action = slipped(pose, action, slip_rng.random_bool(0.5));
        }
        match step(grid, pose, action) {
            StepOutcome::Collision => break Outcome::Collision,
            StepOutcome::Moved { pose: next, length } => {
                pose = next;
                memory.record(chosen, pose.cell);
                path_length += length;
                steps += 1;
                trajectory.push(pose);
                if detect_loops && pose.cell != route.goal {
                    let index = pose.cell.y as usize * grid.width() + pose.cell.x as usize;
                    if mark(&mut visited, index, pose) {
                        break Outcome::Loop;
                    }
                }
            }
        }
    };
    Ok(EpisodeResult { outcome, steps, path_length, optimal_length, wall_time: t0.elapsed(), trajectory })
}

/// The stream index under which [`run_episode`] derives the seed of its slip generator from the
/// episode seed.
pub const SLIP_STREAM: u64 = 0x5111_9000;

/// The action executed instead of `action` at `pose` when the wheels slip: its neighbour one
/// heading step (45°) to the left (`left`) or to the right.
///
/// ```
/// use lfdnav_core::episode::slipped;
/// use lfdnav_core::{Action, Cell, Heading, Pose};
/// let p = Pose::new(Cell::new(3, 3), Heading::new(0).unwrap());
/// assert_eq!(slipped(p, Action::Forward, true), Action::Left45);
/// assert_eq!(slipped(p, Action::Forward, false), Action::Right45);
/// assert_eq!(slipped(p, Action::Back, true), Action::Right135);
/// ```
pub fn slipped(pose: Pose, action: Action, left: bool) -> Action {
    let target = pose.heading.turned(action.heading_offset() + if left { 1 } else { -1 });
    Action::turning(pose.heading, target)
}

/// The seed of item `index` derived from `seed` (SplitMix64 of both), so that parallel work is
/// reproducible whatever the scheduling.
///
/// ```
/// use lfdnav_core::episode::derive_seed;
/// assert_eq!(derive_seed(7, 3), derive_seed(7, 3));
/// assert_ne!(derive_seed(7, 3), derive_seed(7, 4));
/// ```
pub fn derive_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One episode to run: a world and a route on it.
#[derive(Debug, Clone, Copy)]
pub struct EpisodeJob<'a> {
    /// The world.
    pub world: &'a World,
    /// The route.
    pub route: Route,
}

/// Runs every job in parallel (rayon), each with a fresh policy `make_policy(job index)` and noise
/// seed [`derive_seed`]`(config.seed, index)`. Results come back in job order and, apart from wall
/// times, do not depend on the number of threads. The first error (in job order) is returned.
pub fn evaluate<P, F>(
    jobs: &[EpisodeJob<'_>],
    make_policy: F,
    config: &EpisodeConfig,
) -> Result<Vec<EpisodeResult>>
where
    P: Policy,
    F: Fn(usize) -> P + Sync,
{
    jobs.par_iter()
        .enumerate()
        .map(|(i, job)| {
            let mut policy = make_policy(i);
            run_episode(job.world, &job.route, &mut policy, config, derive_seed(config.seed, i as u64))
        })
        .collect()
}

/// The paper's validation metrics over a set of episodes, plus outcome counts.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Number of episodes.
    pub episodes: usize,
    /// Episodes that reached the goal.
    pub successes: usize,
    /// Episodes that ended in a collision.
    pub collisions: usize,
    /// Episodes stopped by loop detection.
    pub loops: usize,
    /// Episodes that hit the step limit.
    pub step_limits: usize,
    /// TR = successes / episodes × 100 (0 for no episodes).
    pub tr: f64,
    /// TE = mean wall time of the successful episodes, seconds (`None` without successes).
    pub te: Option<f64>,
    /// TP = mean path length of the successful episodes, cells (`None` without successes).
    pub tp: Option<f64>,
}

impl Summary {
    /// Summarises `results`.
    ///
    /// ```
    /// use lfdnav_core::episode::{EpisodeResult, Outcome, Summary};
    /// let ep = |outcome, len| EpisodeResult {
    ///     outcome, steps: 1, path_length: len, optimal_length: Some(1.0),
    ///     wall_time: std::time::Duration::from_millis(2), trajectory: vec![],
    /// };
    /// let s = Summary::from_results(&[ep(Outcome::Success, 10.0), ep(Outcome::Success, 20.0),
    ///     ep(Outcome::Collision, 3.0), ep(Outcome::Loop, 5.0)]);
    /// assert_eq!((s.tr, s.tp), (50.0, Some(15.0)));
    /// assert_eq!((s.collisions, s.loops, s.step_limits), (1, 1, 0));
    /// assert!((s.te.unwrap() - 0.002).abs() < 1e-12);
    /// ```
    pub fn from_results(results: &[EpisodeResult]) -> Self {
        let outcomes: Vec<Outcome> = results.iter().map(|r| r.outcome).collect();
        let ok: Vec<&EpisodeResult> = results.iter().filter(|r| r.outcome == Outcome::Success).collect();
        let mean = |f: &dyn Fn(&EpisodeResult) -> f64| {
            (!ok.is_empty()).then(|| ok.iter().map(|r| f(r)).sum::<f64>() / ok.len() as f64)
        };
        Summary {
            te: mean(&|r| r.wall_time.as_secs_f64()),
            tp: mean(&|r| r.path_length),
            ..Summary::from_outcomes(&outcomes)
        }
    }

    /// Summarises episodes known only by their outcomes: TR and the counts, with TE and TP
    /// `None`.
    ///
    /// ```
    /// use lfdnav_core::episode::{Outcome, Summary};
    /// let s = Summary::from_outcomes(&[Outcome::Success, Outcome::Loop, Outcome::Success, Outcome::StepLimit]);
    /// assert_eq!((s.episodes, s.successes, s.loops, s.step_limits, s.tr), (4, 2, 1, 1, 50.0));
    /// assert_eq!((s.te, s.tp), (None, None));
    /// ```
    pub fn from_outcomes(outcomes: &[Outcome]) -> Self {
        let count = |o| outcomes.iter().filter(|&&x| x == o).count();
        let successes = count(Outcome::Success);
        Summary {
            episodes: outcomes.len(),
            successes,
            collisions: count(Outcome::Collision),
            loops: count(Outcome::Loop),
            step_limits: count(Outcome::StepLimit),
            tr: if outcomes.is_empty() { 0.0 } else { successes as f64 / outcomes.len() as f64 * 100.0 },
            te: None,
            tp: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Cell, OccupancyGrid};
    use crate::sonar::SonarConfig;
    use rand::{Rng, SeedableRng};

    /// Always the same action.
    struct Constant(Action);
    impl Policy for Constant {
        fn act(&mut self, _: &StepContext<'_>) -> Action {
            self.0
        }
    }

    /// Random actions, guided by the sonar readings so that noise changes the run.
    struct Wander(ChaCha8Rng);
    impl Policy for Wander {
        fn act(&mut self, ctx: &StepContext<'_>) -> Action {
            if ctx.observation.0[0] > 2.0 && self.0.random_bool(0.7) {
                Action::Forward
            } else {
                Action::ALL[self.0.random_range(0..8)]
            }
        }
        fn is_deterministic(&self) -> bool {
            false
        }
    }

    fn world(seed: u64) -> World {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut g = OccupancyGrid::new(30, 30);
        for _ in 0..12 {
            let (x, y) = (rng.random_range(0..28), rng.random_range(0..28));
            g.fill_rect(x, y, x + rng.random_range(0..4), y + rng.random_range(0..4), true);
        }
        g.fill_rect(0, 0, 2, 2, false);
        g.fill_rect(27, 27, 29, 29, false);
        World::with_cast_method(g, SonarConfig::default(), crate::sonar::CastMethod::GridMarch).unwrap()
    }

    #[test]
    fn outcomes() {
        let w = World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap();
        let cfg = EpisodeConfig::default();
        let route = Route { start: Cell::new(1, 1), goal: Cell::new(8, 1), heading: None };
        // Facing the goal, forward succeeds in 7 steps.
        let r = run_episode(&w, &route, &mut Constant(Action::Forward), &cfg, 0).unwrap();
        assert_eq!((r.outcome, r.steps, r.path_length), (Outcome::Success, 7, 7.0));
        // Turning left 90° on the top row leaves the map at once (the colliding step is not counted).
        let top = Route { start: Cell::new(1, 0), ..route };
        let r = run_episode(&w, &top, &mut Constant(Action::Left90), &cfg, 0).unwrap();
        assert_eq!((r.outcome, r.steps, r.trajectory.len()), (Outcome::Collision, 0, 1));
        // Back and forth between two cells: back at the start pose after 2 steps.
        let r = run_episode(&w, &route, &mut Constant(Action::Back), &cfg, 0).unwrap();
        assert_eq!((r.outcome, r.steps), (Outcome::Loop, 2));
        // Turning left 90° every step circles a 2x2 square: a loop after 4 steps.
        let r = run_episode(&w, &route, &mut Constant(Action::Left90), &cfg, 0).unwrap();
        assert_eq!((r.outcome, r.steps), (Outcome::Loop, 4));
        let no_loops = EpisodeConfig { loop_detection: false, step_limit: StepLimit::Fixed(9), ..cfg };
        let r = run_episode(&w, &route, &mut Constant(Action::Left90), &no_loops, 0).unwrap();
        assert_eq!((r.outcome, r.steps, r.trajectory.len()), (Outcome::StepLimit, 9, 10));
        // Bad routes are errors.
        let out = Route::new(Cell::new(1, 1), Cell::new(10, 1));
        assert!(run_episode(&w, &out, &mut ExpertPolicy, &cfg, 0).is_err());
    }

    #[test]
    fn expert_succeeds_optimally() {
        let w = world(3);
        let route = Route::new(Cell::new(1, 1), Cell::new(28, 28));
        let r = run_episode(&w, &route, &mut ExpertPolicy, &EpisodeConfig::default(), 0).unwrap();
        assert_eq!(r.outcome, Outcome::Success);
        assert!((r.path_length - r.optimal_length.unwrap()).abs() < 1e-9);
    }

    #[test]
    fn parallel_evaluation_is_thread_count_independent() {
        let worlds: Vec<World> = (0..3).map(world).collect();
        let mut jobs = Vec::new();
        for w in &worlds {
            for (s, g) in [((1, 1), (28, 28)), ((28, 28), (1, 1)), ((1, 28), (28, 1))] {
                if w.grid().is_free(Cell::new(s.0, s.1)) && w.grid().is_free(Cell::new(g.0, g.1)) {
                    jobs.push(EpisodeJob {
                        world: w,
                        route: Route::new(Cell::new(s.0, s.1), Cell::new(g.0, g.1)),
                    });
                }
            }
        }
        let cfg = EpisodeConfig { noise_sigma: Some(0.05), seed: 11, ..EpisodeConfig::default() };
        let run = |threads| {
            rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
                evaluate(&jobs, |i| Wander(ChaCha8Rng::seed_from_u64(derive_seed(5, i as u64))), &cfg)
                    .unwrap()
            })
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one.len(), jobs.len());
        assert!(one.iter().zip(&two).all(|(a, b)| a.same_run(b)));
        let again = run(2);
        assert!(two.iter().zip(&again).all(|(a, b)| a.same_run(b)));
        let s = Summary::from_results(&one);
        assert_eq!(s.successes + s.collisions + s.loops + s.step_limits, s.episodes);
        // The expert succeeds everywhere reachable.
        let expert = evaluate(&jobs, |_| ExpertPolicy, &EpisodeConfig::default()).unwrap();
        for (job, r) in jobs.iter().zip(&expert) {
            let reachable = job.world.grid().is_reachable(job.route.start, job.route.goal);
            assert_eq!(r.outcome == Outcome::Success, reachable);
        }
    }

    #[test]
    fn slip_is_seeded_and_zero_slip_changes_nothing() {
        let w = world(4);
        let route = Route::new(Cell::new(1, 1), Cell::new(28, 28));
        let base = EpisodeConfig::default();
        let expert = run_episode(&w, &route, &mut ExpertPolicy, &base, 9).unwrap();
        // slip = 0: the same run whatever the seed, loop detection still on for a deterministic policy.
        let zero = EpisodeConfig { slip: 0.0, ..base };
        assert!(run_episode(&w, &route, &mut ExpertPolicy, &zero, 123).unwrap().same_run(&expert));
        let r = run_episode(&w, &route, &mut Constant(Action::Back), &zero, 5).unwrap();
        assert_eq!(r.outcome, Outcome::Loop);
        // slip > 0: reproducible per seed, different across seeds, and loop detection is off.
        let slippy = EpisodeConfig { slip: 0.3, step_limit: StepLimit::Fixed(200), ..base };
        let runs: Vec<EpisodeResult> =
            (0..6).map(|s| run_episode(&w, &route, &mut ExpertPolicy, &slippy, s).unwrap()).collect();
        for (s, r) in runs.iter().enumerate() {
            let again = run_episode(&w, &route, &mut ExpertPolicy, &slippy, s as u64).unwrap();
            assert!(r.same_run(&again));
        }
        assert!(runs.iter().any(|r| !r.same_run(&expert)), "slip 0.3 never changed the expert's path");
        assert!(runs.windows(2).any(|p| !p[0].same_run(&p[1])));
        let r = run_episode(&w, &route, &mut Constant(Action::Back), &slippy, 5).unwrap();
        assert_ne!(r.outcome, Outcome::Loop);
        // Every executed step differs from the chosen one by at most one heading step.
        let open = World::new(OccupancyGrid::new(40, 40), SonarConfig::default()).unwrap();
        let far = Route {
            start: Cell::new(2, 20),
            goal: Cell::new(39, 0),
            heading: Some(crate::Heading::new(0).unwrap()),
        };
        let all_slip = EpisodeConfig { slip: 1.0, step_limit: StepLimit::Fixed(30), ..base };
        let r = run_episode(&open, &far, &mut Constant(Action::Forward), &all_slip, 3).unwrap();
        for p in r.trajectory.windows(2) {
            let turn = (p[1].heading.index() as i32 - p[0].heading.index() as i32).rem_euclid(8);
            assert!(turn == 1 || turn == 7, "slip 1 must always turn by 45°, turned {turn}");
        }
        // Out-of-range slip is an error.
        let bad = EpisodeConfig { slip: 1.5, ..base };
        assert!(run_episode(&w, &route, &mut ExpertPolicy, &bad, 0).is_err());
    }
}
