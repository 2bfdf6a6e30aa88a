//! [`Episode`]: one episode step by step, the only implementation of the step rule (slip,
//! collision, goal, loop detection, step limit, sonar noise, memory tracking), and the
//! [`StepReport`] of each step.

use std::time::Duration;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::config::EpisodeConfig;
use super::outcome::{EpisodeResult, Outcome};
use super::seeds::{derive_seed, DROPOUT_STREAM, OUTLIER_STREAM, SLIP_STREAM};
use super::sensors::Sensors;
use super::slip::slipped;
use crate::error::{Error, Result};
use crate::memory::{MemoryMap, MemoryState, MemoryTracker, TrackerSettings};
use crate::observe::Observation;
use crate::policy::{Driver, StepContext};
use crate::robot::{step, Action, Heading, Pose, StepOutcome};
use crate::route::Route;
use crate::world::{GoalInfo, World};

/// What one [`Episode::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The action the driver chose.
    pub chosen: Action,
    /// The action executed: `chosen`, or its neighbour ([`slipped`]) when the wheels slipped.
    pub executed: Action,
    /// The length of the step taken (1 or √2); `None` when it collided (the robot did not move).
    pub length: Option<f64>,
    /// How the episode ended with this step; `None` while it goes on.
    pub outcome: Option<Outcome>,
}

/// One episode, step by step: the robot on one route of one world under an [`EpisodeConfig`].
///
/// This is the step rule of every episode ([`run_episode`](super::run_episode) drives one with a [`Policy`](crate::policy::Policy)):
///
/// 1. with probability [`EpisodeConfig::slip`] the executed action is a random neighbour of the
///    chosen one ([`slipped`]);
/// 2. a step into an obstacle, off the map or across a corner ends the episode with
///    [`Outcome::Collision`] (the robot stays, the step is not counted);
/// 3. otherwise the robot moves; then, in this order: entering the goal is [`Outcome::Success`]; reaching a
///    (cell, heading) for the second time is [`Outcome::Loop`] when loop detection applies (see
///    [`Episode::new`]); having taken the step limit's number of steps is [`Outcome::StepLimit`];
/// 4. the sensors read the new pose ([`Episode::observation`], with sonar noise if σ > 0), and
///    the [`MemoryTracker`] records the *chosen* action, the new pose and that reading.
///
/// An episode that starts on its goal has already succeeded; one with a step limit of 0 has
/// already hit it. The sonar noise is drawn from a ChaCha8 generator seeded with the episode
/// seed, the slip from another seeded with [`derive_seed`]`(seed, SLIP_STREAM)`, so the noise of
/// a run does not change with the slip, and a seed gives the same episode for the same actions.
///
/// `W` is how the episode holds its world: `&World`, or any owner that dereferences to one (the
/// Python bindings keep the worlds of a map set behind an `Arc`).
///
/// ```
/// use lfdnav_core::episode::{Driver, Episode, EpisodeConfig, Outcome};
/// use lfdnav_core::{Action, Cell, OccupancyGrid, Route, SonarConfig, World};
/// let world = World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap();
/// let route = Route::new(Cell::new(1, 1), Cell::new(4, 1)); // facing East, the goal ahead
/// let mut ep = Episode::new(&world, &route, &EpisodeConfig::default(), 0, Driver::deterministic()).unwrap();
/// assert_eq!((ep.observation().dr(), ep.memory().visits), (3.0, 0));
/// let r = ep.step(Action::Forward).unwrap();
/// assert_eq!((r.length, r.outcome), (Some(1.0), None));
/// ep.step(Action::Back).unwrap(); // back to the start cell, now facing West
/// assert_eq!((ep.pose().cell, ep.memory().visits), (Cell::new(1, 1), 1));
/// ep.step(Action::Back).unwrap();
/// // Back at (2, 1) facing East for the second time: a deterministic policy would cycle.
/// assert_eq!(ep.outcome(), Some(Outcome::Loop));
/// assert_eq!((ep.steps(), ep.path_length(), ep.trajectory().len()), (3, 3.0, 4));
/// assert!(ep.step(Action::Forward).is_err()); // the episode has ended
/// ```
#[derive(Debug, Clone)]
pub struct Episode<W> {
    world: W,
    route: Route,
    sensors: Sensors,
    slip: f32,
    limit: usize,
    optimal_length: Option<f64>,
    detect_loops: bool,
    slip_rng: ChaCha8Rng,
    visited: Vec<u64>,
    pose: Pose,
    observation: Observation,
    memory: MemoryTracker,
    trajectory: Vec<Pose>,
    path_length: f64,
    steps: usize,
    outcome: Option<Outcome>,
}

/// The allocations an [`Episode`] can hand to the next one ([`Episode::restart`]).
#[derive(Debug)]
struct Buffers {
    memory: MemoryTracker,
    trajectory: Vec<Pose>,
    visited: Vec<u64>,
}

impl<W: std::ops::Deref<Target = World>> Episode<W> {
    /// An episode on `route` in `world` at its start pose, with the sonar noise and slip
    /// streams seeded by `seed` (episode `i` of [`evaluate`](super::evaluate) uses [`derive_seed`]`(config.seed, i)`),
    /// for the driver `driver` ([`Driver::of`] a policy).
    ///
    /// The driver's `deterministic` says whether its action is a deterministic function of
    /// the observation or pose ([`Policy::is_deterministic`](crate::policy::Policy::is_deterministic)): loop detection applies only when it
    /// is, [`EpisodeConfig::loop_detection`] is on, the sonar noise σ is 0 and there is no slip —
    /// only then does a repeated (cell, heading) mean the robot would repeat the same cycle
    /// forever. Its `reads` says which memory columns to compute ([`Episode::memory`]).
    ///
    /// Errors when the start or goal lies outside the map, the start is blocked, the noise σ is
    /// negative or not finite, or the slip is not a probability.
    pub fn new(world: W, route: &Route, config: &EpisodeConfig, seed: u64, driver: Driver) -> Result<Self> {
        Self::check(&world, route, config)?;
        Self::with_buffers(world, route, config, seed, driver, None)
    }

    /// Replaces this episode by [`Episode::new`]`(world, route, config, seed, driver)`,
    /// reusing its buffers (the memory counts and sensed map, the trajectory, the loop bits), so a simulator that
    /// runs many short episodes does not allocate and clear a map-sized array for each. On an
    /// error this episode is left as it was.
    ///
    /// ```
    /// use lfdnav_core::episode::{Driver, Episode, EpisodeConfig};
    /// use lfdnav_core::{Action, Cell, OccupancyGrid, Route, SonarConfig, World};
    /// let world = World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap();
    /// let (a, b) = (Route::new(Cell::new(1, 1), Cell::new(8, 1)), Route::new(Cell::new(2, 5), Cell::new(8, 8)));
    /// let mut ep = Episode::new(&world, &a, &EpisodeConfig::default(), 0, Driver::deterministic()).unwrap();
    /// ep.step(Action::Forward).unwrap();
    /// ep.restart(&world, &b, &EpisodeConfig::default(), 3, Driver::deterministic()).unwrap();
    /// let fresh = Episode::new(&world, &b, &EpisodeConfig::default(), 3, Driver::deterministic()).unwrap();
    /// assert_eq!((ep.pose(), ep.steps(), ep.memory()), (fresh.pose(), 0, fresh.memory()));
    /// assert_eq!(ep.trajectory(), fresh.trajectory());
    /// assert!(ep.restart(&world, &Route::new(Cell::new(20, 1), Cell::new(8, 8)), &EpisodeConfig::default(), 3, Driver::deterministic()).is_err());
    /// assert_eq!(ep.steps(), 0); // unchanged by the failed restart
    /// ```
    pub fn restart(
        &mut self,
        world: W,
        route: &Route,
        config: &EpisodeConfig,
        seed: u64,
        driver: Driver,
    ) -> Result<()> {
        Self::check(&world, route, config)?;
        let buffers = Buffers {
            memory: std::mem::replace(&mut self.memory, MemoryTracker::empty()),
            trajectory: std::mem::take(&mut self.trajectory),
            visited: std::mem::take(&mut self.visited),
        };
        *self = Self::with_buffers(world, route, config, seed, driver, Some(buffers))?;
        Ok(())
    }

    /// The checks of [`Episode::new`] that can fail.
    fn check(world: &W, route: &Route, config: &EpisodeConfig) -> Result<()> {
        let grid = world.grid();
        world.goal(route.goal)?;
        if grid.index(route.start).is_none() {
            return Err(Error::OutOfBounds {
                x: route.start.x as i64,
                y: route.start.y as i64,
                width: grid.width(),
                height: grid.height(),
            });
        }
        if grid.is_blocked(route.start) {
            return Err(Error::Invalid(format!(
                "route start ({}, {}) is an obstacle",
                route.start.x, route.start.y
            )));
        }
        config.sonar_noise_in(world)?;
        if !(0.0..=1.0).contains(&config.slip) {
            return Err(Error::Invalid(format!("slip must be a probability in 0..=1, got {}", config.slip)));
        }
        Ok(())
    }

    /// [`Episode::new`] once [`Episode::check`] has passed, with the buffers of an earlier
    /// episode when given (its memory tracker still on that episode, whose cells the trajectory
    /// holds).
    fn with_buffers(
        world: W,
        route: &Route,
        config: &EpisodeConfig,
        seed: u64,
        driver: Driver,
        buffers: Option<Buffers>,
    ) -> Result<Self> {
        let grid = world.grid();
        let goal = world.goal(route.goal)?;
        let start_index = grid.index(route.start).unwrap_or_default();
        let optimal_length = goal.field.cost(route.start);
        let limit = config.step_limit.resolve(goal.field.steps(route.start), grid.width(), grid.height());
        let noise = config.sonar_noise_in(&world)?;
        let slip = config.slip;
        let detect_loops = config.loop_detection && noise.is_clean() && slip == 0.0 && driver.deterministic;
        let pose = world.start_pose(route);
        let mut sensors = Sensors {
            noise,
            goal_sight: config.goal_sight,
            hit_rng: ChaCha8Rng::seed_from_u64(seed),
            kind_rng: ChaCha8Rng::seed_from_u64(derive_seed(seed, DROPOUT_STREAM)),
            outlier_rng: ChaCha8Rng::seed_from_u64(derive_seed(seed, OUTLIER_STREAM)),
        };
        let observation = sensors.read(&world, goal, pose);
        let range = world.sonar_config().max_range;
        let (width, height) = (grid.width(), grid.height());
        // `check` has checked the noise model.
        let tracking = TrackerSettings { needs: driver.reads, max_range: range, noise };
        let (memory, mut trajectory, mut visited) = match buffers {
            Some(Buffers { mut memory, trajectory, visited }) => {
                let cells = trajectory.iter().map(|p| p.cell);
                memory.restart(&tracking, width, height, pose, &observation, cells);
                (memory, trajectory, visited)
            }
            None => (
                MemoryTracker::with_settings(&tracking, width, height, pose, &observation),
                Vec::new(),
                Vec::new(),
            ),
        };
        visited.clear();
        if detect_loops {
            visited.resize((width * height * Heading::COUNT).div_ceil(64), 0);
        }
        trajectory.clear();
        trajectory.push(pose);
        let outcome = if pose.cell == route.goal {
            Some(Outcome::Success)
        } else if limit == 0 {
            Some(Outcome::StepLimit)
        } else {
            None
        };
        let mut episode = Episode {
            route: *route,
            sensors,
            slip,
            limit,
            optimal_length,
            detect_loops,
            slip_rng: ChaCha8Rng::seed_from_u64(derive_seed(seed, SLIP_STREAM)),
            visited,
            pose,
            observation,
            memory,
            trajectory,
            path_length: 0.0,
            steps: 0,
            outcome,
            world,
        };
        if detect_loops {
            episode.mark(start_index, pose);
        }
        Ok(episode)
    }

    /// Marks `pose` (in the cell with row-major index `index`) visited; whether it was before.
    fn mark(&mut self, index: usize, pose: Pose) -> bool {
        let bit = index * Heading::COUNT + pose.heading.index() as usize;
        let seen = self.visited[bit / 64] & (1 << (bit % 64)) != 0;
        self.visited[bit / 64] |= 1 << (bit % 64);
        seen
    }

    /// Takes one step with the action the driver `chosen` (see [`Episode`] for the rule).
    /// Errors when the episode has already ended.
    pub fn step(&mut self, chosen: Action) -> Result<StepReport> {
        if let Some(o) = self.outcome {
            return Err(Error::Invalid(format!("the episode has ended ({o}); start a new one")));
        }
        let mut executed = chosen;
        if self.slip > 0.0 && self.slip_rng.random::<f32>() < self.slip {
            executed = slipped(self.pose, chosen, self.slip_rng.random_bool(0.5));
        }
        let (length, outcome) = match step(self.world.grid(), self.pose, executed) {
            StepOutcome::Collision => (None, Some(Outcome::Collision)),
            StepOutcome::Moved { pose, length } => {
                self.pose = pose;
                self.path_length += length;
                self.steps += 1;
                self.trajectory.push(pose);
                let outcome = if pose.cell == self.route.goal {
                    Some(Outcome::Success)
                } else if self.detect_loops
                    && self
                        .mark(pose.cell.y as usize * self.world.grid().width() + pose.cell.x as usize, pose)
                {
                    Some(Outcome::Loop)
                } else if self.steps >= self.limit {
                    Some(Outcome::StepLimit)
                } else {
                    None
                };
                let world = &*self.world;
                let goal = world.goal(self.route.goal)?;
                self.observation = self.sensors.read(world, goal, pose);
                self.memory.record(chosen, pose, &self.observation);
                (Some(length), outcome)
            }
        };
        self.outcome = outcome;
        Ok(StepReport { chosen, executed, length, outcome })
    }

    /// What a policy may look at before the next step: the current observation, pose, memory
    /// and step index, with the world, the goal's cache and the route.
    pub fn context(&self) -> StepContext<'_> {
        StepContext {
            observation: &self.observation,
            pose: self.pose,
            world: &self.world,
            goal: self.goal(),
            route: &self.route,
            step: self.steps,
            memory: self.memory.state(),
        }
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The goal's cached view and cost-to-go field.
    pub fn goal(&self) -> &GoalInfo {
        // `new` checked that the goal lies on the map, so the look-up cannot fail.
        self.world.goal(self.route.goal).expect("the goal was checked when the episode was created")
    }

    /// The route.
    pub fn route(&self) -> &Route {
        &self.route
    }

    /// The sensors' reading at the current pose (noisy if σ > 0), drawn when the robot arrived.
    pub fn observation(&self) -> &Observation {
        &self.observation
    }

    /// The episode's memory at the current step (previous chosen action, earlier visits, and
    /// the rest of [`crate::memory`]): the columns its driver reads (`Driver::reads`); the
    /// others read 0.
    pub fn memory(&self) -> MemoryState {
        self.memory.state()
    }

    /// The map this episode's readings have sensed so far (its memory tracker's, which the
    /// `r1..r8` and `u1..u8` memory columns are read from: a belief map under sonar noise);
    /// `None` when its driver reads neither ([`crate::memory::MemoryNeeds::senses`]).
    pub fn sensed(&self) -> Option<&MemoryMap> {
        self.memory.sensed()
    }

    /// The robot's true pose.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Steps taken (a colliding step is not counted).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The step limit of this episode.
    pub fn step_limit(&self) -> usize {
        self.limit
    }

    /// Sum of the step lengths (1 or √2) of the steps taken.
    pub fn path_length(&self) -> f64 {
        self.path_length
    }

    /// The optimal length of the route, `None` when the goal is unreachable.
    pub fn optimal_length(&self) -> Option<f64> {
        self.optimal_length
    }

    /// Poses visited, the start pose first.
    pub fn trajectory(&self) -> &[Pose] {
        &self.trajectory
    }

    /// How the episode ended, `None` while it goes on.
    pub fn outcome(&self) -> Option<Outcome> {
        self.outcome
    }

    /// Whether the episode has ended.
    pub fn is_done(&self) -> bool {
        self.outcome.is_some()
    }

    /// Whether loop detection applies to this episode (see [`Episode::new`]).
    pub fn detects_loops(&self) -> bool {
        self.detect_loops
    }

    /// The A\* expert's action at the current pose ([`ExpertPolicy`](crate::policy::ExpertPolicy)), `None` at the goal or
    /// where the goal is unreachable.
    pub fn expert_action(&self) -> Option<Action> {
        self.goal().field.expert_action(self.pose)
    }

    /// The record of the ended episode, with `wall_time` (its trajectory copied); errors while
    /// it goes on.
    pub fn result(&self, wall_time: Duration) -> Result<EpisodeResult> {
        let outcome = self.outcome.ok_or_else(|| Error::Invalid("the episode has not ended yet".into()))?;
        Ok(EpisodeResult {
            outcome,
            steps: self.steps,
            path_length: self.path_length,
            optimal_length: self.optimal_length,
            wall_time,
            trajectory: self.trajectory.clone(),
        })
    }

    /// The record of the ended episode, with `wall_time`; errors while it goes on.
    pub fn into_result(self, wall_time: Duration) -> Result<EpisodeResult> {
        let outcome = self.outcome.ok_or_else(|| Error::Invalid("the episode has not ended yet".into()))?;
        Ok(EpisodeResult {
            outcome,
            steps: self.steps,
            path_length: self.path_length,
            optimal_length: self.optimal_length,
            wall_time,
            trajectory: self.trajectory,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::StepLimit;
    use crate::grid::{Cell, OccupancyGrid};
    use crate::sonar::SonarConfig;

    #[test]
    fn dropout_reads_lost_sonars_as_the_full_range_and_is_seeded() {
        let mut g = OccupancyGrid::new(20, 20);
        g.fill_rect(0, 9, 19, 9, true);
        let w = World::new(g, SonarConfig::default()).unwrap();
        let route = Route::new(Cell::new(3, 5), Cell::new(16, 5));
        let read = |dropout: f32, seed: u64| {
            let cfg = EpisodeConfig { dropout, ..EpisodeConfig::default() };
            *Episode::new(&w, &route, &cfg, seed, Driver::deterministic()).unwrap().observation()
        };
        let clean = read(0.0, 0);
        assert!(clean.sonars().iter().any(|&d| d < 10.0), "the wall is in range");
        // All lost: every reading is the range; the goal features are untouched.
        let all = read(1.0, 0);
        assert!(all.sonars().iter().all(|&d| d == 10.0));
        assert_eq!(all.0[8..], clean.0[8..]);
        // Some lost, the same ones for the same seed; the rest read as without dropout.
        let half = read(0.5, 3);
        assert_eq!(half, read(0.5, 3));
        for (h, c) in half.sonars().iter().zip(clean.sonars()) {
            assert!(h == c || *h == 10.0);
        }
        // Loop detection does not apply under dropout, and a probability outside 0..=1 is refused.
        let cfg = EpisodeConfig { dropout: 0.1, ..EpisodeConfig::default() };
        assert!(!Episode::new(&w, &route, &cfg, 0, Driver::deterministic()).unwrap().detects_loops());
        for bad in [-0.1, 1.5, f32::NAN] {
            let cfg = EpisodeConfig { dropout: bad, ..EpisodeConfig::default() };
            let e = Episode::new(&w, &route, &cfg, 0, Driver::deterministic()).unwrap_err().to_string();
            assert!(e.contains("sonar dropout must be a probability in 0..=1"), "{e}");
        }
    }

    #[test]
    fn episode_edges() {
        let w = World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap();
        let cfg = EpisodeConfig::default();
        // Starting on the goal: already a success, no step allowed.
        let here = Route::new(Cell::new(3, 3), Cell::new(3, 3));
        let mut ep = Episode::new(&w, &here, &cfg, 0, Driver::deterministic()).unwrap();
        assert_eq!((ep.outcome(), ep.steps(), ep.expert_action()), (Some(Outcome::Success), 0, None));
        assert!(ep.step(Action::Forward).is_err());
        // A step limit of 0: already at the limit.
        let route = Route::new(Cell::new(1, 1), Cell::new(8, 1));
        let none = EpisodeConfig { step_limit: StepLimit::Fixed(0), ..cfg };
        assert_eq!(
            Episode::new(&w, &route, &none, 0, Driver::deterministic()).unwrap().outcome(),
            Some(Outcome::StepLimit)
        );
        // A running episode has no result yet.
        let ep = Episode::new(&w, &route, &cfg, 0, Driver::deterministic()).unwrap();
        assert_eq!((ep.step_limit(), ep.optimal_length(), ep.detects_loops()), (64, Some(7.0), true));
        assert_eq!(ep.expert_action(), Some(Action::Forward));
        assert!(ep.into_result(Duration::ZERO).is_err());
        // Loop detection only for a deterministic driver with noise-free sensors and no slip.
        assert!(!Episode::new(&w, &route, &cfg, 0, Driver::stochastic()).unwrap().detects_loops());
        let noisy = EpisodeConfig { noise_sigma: Some(0.01), ..cfg };
        assert!(!Episode::new(&w, &route, &noisy, 0, Driver::deterministic()).unwrap().detects_loops());
        // Bad settings and routes are errors.
        for bad in [f32::NAN, -0.1] {
            let c = EpisodeConfig { noise_sigma: Some(bad), ..cfg };
            assert!(Episode::new(&w, &route, &c, 0, Driver::deterministic()).is_err(), "sigma {bad}");
        }
        let blocked = {
            let mut g = OccupancyGrid::new(10, 10);
            g.set_blocked(Cell::new(1, 1), true).unwrap();
            World::new(g, SonarConfig::default()).unwrap()
        };
        assert!(Episode::new(&blocked, &route, &cfg, 0, Driver::deterministic()).is_err());
        let off = Route::new(Cell::new(-1, 1), Cell::new(8, 1));
        assert!(Episode::new(&w, &off, &cfg, 0, Driver::deterministic()).is_err());
        // The world may be held by any owner that dereferences to it.
        let shared =
            std::sync::Arc::new(World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap());
        let mut ep = Episode::new(shared.clone(), &route, &cfg, 0, Driver::deterministic()).unwrap();
        while !ep.is_done() {
            ep.step(ep.expert_action().unwrap()).unwrap();
        }
        assert_eq!((ep.outcome(), ep.steps()), (Some(Outcome::Success), 7));
    }
}
