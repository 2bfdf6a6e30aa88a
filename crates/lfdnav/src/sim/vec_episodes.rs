//! [`VecEpisodes`]: `N` environments stepped together, each on its own seeded stream of routes,
//! with Gymnasium's three autoreset modes.

use std::str::FromStr;
use std::sync::Arc;

use rayon::prelude::*;

use crate::error::{invalid, Error, Result};
use crate::loaded::LoadedSet;
use crate::sim::reward::step_with_reward;
use crate::sim::{RouteStream, SharedWorld};
use lfdnav_core::episode::{Driver, Episode, EpisodeConfig, Outcome};
use lfdnav_core::memory::{FeatureSet, MemoryNeeds, MAX_FEATURES};
use lfdnav_core::{Action, Cell, MapRoute, Pose, World};

/// Environments per rayon task: below twice this a step runs on the calling thread, because a
/// step of one environment is so cheap that waking the pool for every call costs more than it
/// saves below about a thousand environments (measured: `docs/benchmarks.md`, "Python").
const MIN_ENVS_PER_TASK: usize = 512;

/// What happens to an environment whose episode ended, as Gymnasium 1.x defines it
/// (`gymnasium.vector.AutoresetMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Autoreset {
    /// The next `step` resets it (its action is ignored) and reports the first observation of
    /// the new episode with reward 0 (Gymnasium's default).
    #[default]
    NextStep,
    /// It is reset within the step that ended it: the step reports the new episode's first
    /// observation, and the ended one's last observation and outcome in [`EnvSlot::ended`].
    SameStep,
    /// It stays ended until reset explicitly ([`VecEpisodes::reset`] with a mask); stepping it is
    /// an error.
    Disabled,
}

impl Autoreset {
    /// Gymnasium's names (`AutoresetMode.value`), in the order of the variants.
    pub const NAMES: [&'static str; 3] = ["NextStep", "SameStep", "Disabled"];

    /// Gymnasium's name of the mode.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

impl FromStr for Autoreset {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "NextStep" | "next_step" => Ok(Autoreset::NextStep),
            "SameStep" | "same_step" => Ok(Autoreset::SameStep),
            "Disabled" | "disabled" => Ok(Autoreset::Disabled),
            _ => Err(Error::Invalid(format!(
                "autoreset mode {s:?}: expected one of {}",
                Self::NAMES.join(", ")
            ))),
        }
    }
}

/// The end of an episode that [`Autoreset::SameStep`] replaced within the same step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ended {
    /// The last observation of the ended episode.
    pub observation: [f32; MAX_FEATURES],
    /// How it ended.
    pub outcome: Outcome,
    /// Its route (index into the set's routes).
    pub route: usize,
    /// Its steps.
    pub steps: usize,
    /// Its path length (cells).
    pub path_length: f64,
}

/// What one environment reports after a reset or a step (the arrays of a vector step are
/// columns of these).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvSlot {
    /// The observation (the first `features.len()` numbers are used).
    pub observation: [f32; MAX_FEATURES],
    /// The step's reward ([`crate::sim::reward`]); 0 after a reset.
    pub reward: f64,
    /// The episode ended on the goal or a collision.
    pub terminated: bool,
    /// The episode ended at the step limit or a detected loop.
    pub truncated: bool,
    /// The expert's action at the current pose (`None` at the goal or when it is unreachable).
    pub expert_action: Option<Action>,
    /// The action the wheels executed (`None` after a reset).
    pub executed_action: Option<Action>,
    /// The robot's pose.
    pub pose: Pose,
    /// The route's goal.
    pub goal: Cell,
    /// The map's index in the set.
    pub map: usize,
    /// The route's index in the set.
    pub route: usize,
    /// Steps taken in this episode.
    pub steps: usize,
    /// The episode's step limit.
    pub max_steps: usize,
    /// Path length so far (cells).
    pub path_length: f64,
    /// The optimal path length of the route (`None` when the goal is unreachable).
    pub optimal_length: Option<f64>,
    /// How the current episode ended (`None` while it runs).
    pub outcome: Option<Outcome>,
    /// With [`Autoreset::SameStep`], the episode this step ended (and replaced).
    pub ended: Option<Ended>,
}

/// One environment.
#[derive(Debug)]
struct Env {
    stream: RouteStream,
    episode: Episode<SharedWorld>,
    route: usize,
    /// NextStep: the episode ended, the next step resets.
    pending_reset: bool,
    slot: EnvSlot,
}

/// What every environment shares: the worlds, the routes and the rules.
#[derive(Debug)]
struct Shared {
    worlds: Arc<Vec<World>>,
    routes: Vec<MapRoute>,
    config: EpisodeConfig,
    features: FeatureSet,
}

impl Shared {
    /// The world of route `route`.
    fn world(&self, route: usize) -> Result<SharedWorld> {
        let map = self.routes[route].map;
        SharedWorld::new(self.worlds.clone(), map)
            .ok_or_else(|| Error::Invalid(format!("route {route} names map {map} of {}", self.worlds.len())))
    }

    /// What the episodes know of their driver: the agent's actions are taken as a deterministic
    /// policy's (loop detection applies as in `NavEnv`), and only the memory columns of the
    /// observed feature set are computed.
    fn driver(&self) -> Driver {
        Driver::deterministic().reading(MemoryNeeds::of(self.features))
    }

    /// The environment's first episode, from its stream.
    fn start(&self, stream: &mut RouteStream) -> Result<(Episode<SharedWorld>, usize)> {
        let (route, seed) = stream.next_episode(self.routes.len());
        Ok((
            Episode::new(self.world(route)?, &self.routes[route].route, &self.config, seed, self.driver())?,
            route,
        ))
    }

    /// Restarts `episode` on the environment's next episode from its stream (on `route` when
    /// given), reusing its buffers; returns the route.
    fn restart(
        &self,
        episode: &mut Episode<SharedWorld>,
        stream: &mut RouteStream,
        route: Option<usize>,
    ) -> Result<usize> {
        let (drawn, seed) = stream.next_episode(self.routes.len());
        let route = route.unwrap_or(drawn);
        episode.restart(self.world(route)?, &self.routes[route].route, &self.config, seed, self.driver())?;
        Ok(route)
    }

    /// The slot of `episode` after a reset (`executed`, `reward` unset) or a step.
    fn slot(&self, episode: &Episode<SharedWorld>, route: usize) -> EnvSlot {
        let mut observation = [0.0; MAX_FEATURES];
        self.features.fill(episode.observation(), episode.memory(), &mut observation);
        let outcome = episode.outcome();
        EnvSlot {
            observation,
            reward: 0.0,
            terminated: outcome.is_some_and(Outcome::is_terminal),
            truncated: outcome.is_some_and(|o| !o.is_terminal()),
            expert_action: episode.expert_action(),
            executed_action: None,
            pose: episode.pose(),
            goal: episode.route().goal,
            map: self.routes[route].map,
            route,
            steps: episode.steps(),
            max_steps: episode.step_limit(),
            path_length: episode.path_length(),
            optimal_length: episode.optimal_length(),
            outcome,
            ended: None,
        }
    }
}

/// `N` environments over the routes of a loaded map set, stepped together (in parallel when
/// there are enough of them): the engine of `lfdnav.VecNavEnv`.
///
/// Environment `i` runs the episodes of its own [`RouteStream`], seeded `seed + i` at every
/// seeded [`VecEpisodes::reset`], so its trajectories depend neither on the number of
/// environments nor on the number of threads; environment 0 of a vector seeded `s` runs the
/// episodes of a single environment seeded `s`.
///
/// ```
/// use lfdnav::prelude::*;
/// use lfdnav::sim::{Autoreset, VecEpisodes};
/// let val = LoadedSet::shipped(ShippedSet::Validation, SonarConfig::default()).unwrap();
/// let mut envs = VecEpisodes::new(&val, 4, EpisodeConfig::default(), FeatureSet::Paper, Autoreset::NextStep).unwrap();
/// envs.reset(Some(3), None).unwrap();
/// let first = envs.slots()[1].observation;
/// // The expert's actions drive every environment to its goal.
/// for _ in 0..500 {
///     let actions: Vec<Action> = envs.slots().iter().map(|s| s.expert_action.unwrap_or(Action::Forward)).collect();
///     envs.step(&actions).unwrap();
///     assert!(envs.slots().iter().all(|s| !s.terminated || s.outcome == Some(Outcome::Success)));
/// }
/// let mut one = VecEpisodes::new(&val, 2, EpisodeConfig::default(), FeatureSet::Paper, Autoreset::NextStep).unwrap();
/// one.reset(Some(3), None).unwrap();
/// assert_eq!(one.slots()[1].observation, first); // env 1 is env 1, however many there are
/// ```
#[derive(Debug)]
pub struct VecEpisodes {
    shared: Shared,
    autoreset: Autoreset,
    envs: Vec<Env>,
    slots: Vec<EnvSlot>,
}

impl VecEpisodes {
    /// `num_envs` environments (at least 1) over the routes of `set` (at least one), each
    /// episode under `config` (its `seed` is not read: each environment's stream seeds its
    /// episodes), observing `features`. The environments start reset with seeds `0..num_envs`.
    pub fn new(
        set: &LoadedSet,
        num_envs: usize,
        config: EpisodeConfig,
        features: FeatureSet,
        autoreset: Autoreset,
    ) -> Result<Self> {
        if num_envs == 0 {
            invalid!("num_envs must be at least 1");
        }
        if set.n_routes() == 0 {
            invalid!("the map set has no routes");
        }
        let shared =
            Shared { worlds: set.worlds.clone(), routes: set.set.routes().to_vec(), config, features };
        let envs = (0..num_envs)
            .map(|i| {
                let mut stream = RouteStream::new(i as u64);
                let (episode, route) = shared.start(&mut stream)?;
                let slot = shared.slot(&episode, route);
                Ok(Env { stream, episode, route, pending_reset: false, slot })
            })
            .collect::<Result<Vec<_>>>()?;
        let slots = envs.iter().map(|e| e.slot).collect();
        Ok(VecEpisodes { shared, autoreset, envs, slots })
    }

    /// The number of environments.
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// The feature set observed.
    pub fn features(&self) -> FeatureSet {
        self.shared.features
    }

    /// The autoreset mode.
    pub fn autoreset(&self) -> Autoreset {
        self.autoreset
    }

    /// The number of routes the environments draw from.
    pub fn n_routes(&self) -> usize {
        self.shared.routes.len()
    }

    /// Starts a new episode in every environment (or in those where `mask` is true): with
    /// `seed`, environment `i`'s stream restarts from seed `seed + i` (wrapping); without, each
    /// stream goes on.
    pub fn reset(&mut self, seed: Option<u64>, mask: Option<&[bool]>) -> Result<()> {
        self.reset_routes(seed, mask, None)
    }

    /// [`VecEpisodes::reset`], every reset environment on route `route` (an index into the
    /// set's routes) instead of a drawn one; the streams still advance.
    pub fn reset_routes(
        &mut self,
        seed: Option<u64>,
        mask: Option<&[bool]>,
        route: Option<usize>,
    ) -> Result<()> {
        if let Some(m) = mask
            && m.len() != self.envs.len()
        {
            invalid!("reset mask of {} entries for {} environments", m.len(), self.envs.len());
        }
        if let Some(r) = route.filter(|&r| r >= self.shared.routes.len()) {
            invalid!("route {r} of {}", self.shared.routes.len());
        }
        let shared = &self.shared;
        for (i, env) in self.envs.iter_mut().enumerate() {
            if mask.is_some_and(|m| !m[i]) {
                continue;
            }
            if let Some(s) = seed {
                env.stream = RouteStream::new(s.wrapping_add(i as u64));
            }
            let r = shared.restart(&mut env.episode, &mut env.stream, route)?;
            env.slot = shared.slot(&env.episode, r);
            (env.route, env.pending_reset) = (r, false);
        }
        self.collect_slots();
        Ok(())
    }

    /// Steps every environment with its action (one per environment), following the autoreset
    /// mode; [`VecEpisodes::slots`] then holds what each reports. Errors, before any
    /// environment moves, when the number of actions is wrong or (autoreset disabled) an ended
    /// environment is stepped.
    pub fn step(&mut self, actions: &[Action]) -> Result<()> {
        if actions.len() != self.envs.len() {
            invalid!("{} actions for {} environments", actions.len(), self.envs.len());
        }
        if self.autoreset == Autoreset::Disabled
            && let Some(i) = self.envs.iter().position(|e| e.episode.is_done())
        {
            invalid!("environment {i} has ended and autoreset is disabled: reset it first (a reset mask)");
        }
        let (shared, mode) = (&self.shared, self.autoreset);
        self.envs
            .par_iter_mut()
            .with_min_len(MIN_ENVS_PER_TASK)
            .zip(actions.par_iter())
            .try_for_each(|(env, &action)| env.advance(shared, mode, action))?;
        self.collect_slots();
        Ok(())
    }

    /// Whether environment `i` ignores its action at the next [`VecEpisodes::step`]: its episode
    /// ended at the last step under [`Autoreset::NextStep`], so the next step resets it (an
    /// action fed back from its last report, such as an expert action of −1, is not read).
    pub fn ignores_next_action(&self, i: usize) -> bool {
        self.envs.get(i).is_some_and(|e| e.pending_reset)
    }

    /// What each environment reports after the last reset or step, in environment order.
    pub fn slots(&self) -> &[EnvSlot] {
        &self.slots
    }

    /// Environment `i`'s current episode.
    pub fn episode(&self, i: usize) -> Option<&Episode<SharedWorld>> {
        self.envs.get(i).map(|e| &e.episode)
    }

    fn collect_slots(&mut self) {
        self.slots.clear();
        self.slots.extend(self.envs.iter().map(|e| e.slot));
    }
}

impl Env {
    /// One step of this environment under autoreset `mode`.
    fn advance(&mut self, shared: &Shared, mode: Autoreset, action: Action) -> Result<()> {
        if self.pending_reset {
            self.route = shared.restart(&mut self.episode, &mut self.stream, None)?;
            self.slot = shared.slot(&self.episode, self.route);
            self.pending_reset = false;
            return Ok(());
        }
        let (report, reward) = step_with_reward(&mut self.episode, action)?;
        let mut slot = shared.slot(&self.episode, self.route);
        slot.reward = reward;
        slot.executed_action = Some(report.executed);
        if let Some(outcome) = report.outcome {
            match mode {
                Autoreset::NextStep => self.pending_reset = true,
                Autoreset::Disabled => {}
                Autoreset::SameStep => {
                    let ended = Ended {
                        observation: slot.observation,
                        outcome,
                        route: self.route,
                        steps: slot.steps,
                        path_length: slot.path_length,
                    };
                    self.route = shared.restart(&mut self.episode, &mut self.stream, None)?;
                    let fresh = shared.slot(&self.episode, self.route);
                    slot = EnvSlot {
                        reward,
                        terminated: slot.terminated,
                        truncated: slot.truncated,
                        executed_action: slot.executed_action,
                        ended: Some(ended),
                        ..fresh
                    };
                }
            }
        }
        self.slot = slot;
        Ok(())
    }
}
