//! DAgger (dataset aggregation): train a policy on a teacher's demonstrations, let it drive, ask
//! the teacher what it should have done in every state it reached, add those labelled states to
//! the data and train again. The teacher is [`DaggerConfig::teacher`]: the A\* expert by default,
//! or the replanner on the sensed map ([`Teacher::Replan`]).
//!
//! Behaviour cloning only ever sees states on the teacher's paths; one wrong step puts the robot
//! in a state it has never seen. Both teachers answer at any pose — the expert from the goal's
//! cost-to-go field ([`crate::CostToGo::expert_action`]), the replanner as a *shadow*: one
//! replanner per episode sees every step's observation and pose whoever drives, so its label is
//! what it would do given the robot's actual history ([`crate::teacher`]) — so DAgger labels
//! exactly those states.
//!
//! * Round 0 is behaviour cloning: the teacher drives every training route (β = 1) and every
//!   state it visits is a row, exactly the rows of [`crate::demos::teacher_demonstrations`]
//!   ([`crate::expert_demonstrations`] for the expert), as long as the teacher reaches each goal
//!   within the episode's step limit.
//! * Round `i ≥ 1`: every rollout route is driven by the β mixture ([`rollouts()`]): at each
//!   step a coin (a ChaCha8 generator seeded per round and route) executes the teacher's action
//!   with probability β_i ([`BetaSchedule`]), the current policy's otherwise. Every visited state —
//!   the state a collision happened from included, and then the episode ends — is labelled with
//!   the teacher's action and appended to the aggregated data ([`Aggregate`]); the trainer is
//!   called on all of it. Every row also records the episode's memory
//!   ([`crate::memory::MemoryState`]: the action the mixture returned at the previous step, true
//!   visit counts), so the trainer may use [`crate::memory::FeatureSet::Memory`].
//! * The rollout routes of rounds ≥ 1 are those of fresh maps ([`FreshMaps`], generated anew every
//!   round) by default, or the training routes themselves with [`DaggerConfig::fresh_maps`]
//!   `None`. [`DaggerConfig::episode`] may perturb those rollouts (slip, sonar noise) so that the
//!   teacher labels recoveries.
//! * The crate knows no machine learning: a caller-supplied `train` closure fits a model on
//!   `&[DemoRow]`, a `policy` closure turns a model into a [`Policy`], and a `validate` closure
//!   scores each round's model (typically TR on a validation set, as a [`Summary`]).
//!
//! Everything is seeded: the same seed gives the same rows for any number of rayon threads.
//!
//! # Defaults: the best measured setting
//!
//! [`DaggerConfig::default`] is the setting measured best on the shipped 600-map training set: 2
//! rounds of `constant:0.5` on 20 fresh maps per category with 20 routes each, because more rounds
//! did not raise validation TR beyond the noise of its 80 episodes (measured, per seed and round:
//! `docs/experiments.md`, "Why the loops stay: failure analysis (600-map set)" and "Fresh maps
//! every round (60-map set)"). Why constant β: [`beta`]; why fresh maps: [`fresh`].
//!
//! Rollout slip and sonar noise ([`DaggerConfig::episode`]) stay, off by default, because they
//! make the model robust to noise without raising clean validation TR (measured:
//! `docs/experiments.md`, "Rollouts on the training routes (60-map set)" and "Robustness").
//!
//! Expert takeover, exploration restarts and segments are not options: they were measured and
//! showed no gain (`docs/experiments.md`, "Why the loops stay" and "Exploration restarts and
//! segments").

pub mod beta;
pub mod fresh;
mod mixture;
pub mod record;
pub mod rollouts;

#[cfg(test)]
mod tests;

use std::time::Instant;

pub use beta::{BetaSchedule, DEFAULT_BETA};
pub use fresh::{FreshMaps, DEFAULT_FRESH_MAPS, DEFAULT_FRESH_ROUTES};
pub use record::{Aggregate, DaggerRun, RoundRecord, RowOrigin};
pub use rollouts::{rollouts, Rollouts};

use crate::demos::{DemoRow, DemoSource};
use crate::episode::{derive_seed, EpisodeConfig, Policy, Summary};
use crate::error::Error;
use crate::sonar::SonarConfig;
use crate::teacher::Teacher;

/// DAgger rounds after behaviour cloning of the best measured setting (see the module docs).
pub const DEFAULT_ITERATIONS: usize = 2;

/// Settings of a DAgger run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DaggerConfig {
    /// DAgger rounds after behaviour cloning (0 = behaviour cloning only).
    pub iterations: usize,
    /// The β schedule.
    pub beta: BetaSchedule,
    /// How the rollouts of rounds ≥ 1 run (step limit, loop detection, noise, slip). Round 0 is
    /// always the teacher's clean demonstration (no noise, no slip). Slip here is a way to push the
    /// robot off the teacher's paths so that the teacher labels recoveries.
    pub episode: EpisodeConfig,
    /// Seed of the mixture coins (and, through the episode seeds, of noise and slip).
    pub seed: u64,
    /// Roll out rounds ≥ 1 on newly generated maps ([`FreshMaps::default`] by default); `None`
    /// rolls out on the training routes every round.
    pub fresh_maps: Option<FreshMaps>,
    /// Who drives round 0 and the β share of every rollout, and labels every visited state
    /// ([`Teacher::Expert`] by default; [`crate::teacher`]).
    pub teacher: Teacher,
}

impl Default for DaggerConfig {
    /// The best measured setting (see the module docs): [`DEFAULT_ITERATIONS`] rounds of
    /// [`DEFAULT_BETA`] on [`FreshMaps::default`], clean rollouts, seed 0, the expert teacher.
    ///
    /// ```
    /// use lfdnav_core::dagger::{BetaSchedule, DaggerConfig, FreshMaps};
    /// let c = DaggerConfig::default();
    /// assert_eq!((c.iterations, c.beta), (2, BetaSchedule::Constant(0.5)));
    /// assert_eq!(c.fresh_maps, Some(FreshMaps { maps_per_category: 20, routes_per_map: 20, narrow_maps: 0 }));
    /// assert_eq!((c.episode.slip, c.episode.noise_sigma), (0.0, None));
    /// ```
    fn default() -> Self {
        DaggerConfig {
            iterations: DEFAULT_ITERATIONS,
            beta: DEFAULT_BETA,
            episode: EpisodeConfig::default(),
            seed: 0,
            fresh_maps: Some(FreshMaps::default()),
            teacher: Teacher::Expert,
        }
    }
}

/// Runs DAgger on the training routes `sources`.
///
/// * `train(rows)` fits a model on the aggregated rows (called once per round, on all rows so
///   far);
/// * `policy(model)` makes a fresh (boxed) policy from a model (called once per rollout episode,
///   from several threads);
/// * `validate(round, model)` scores a round's model, e.g. by [`crate::episode::evaluate`] on a
///   validation set.
///
/// ```
/// use lfdnav_core::dagger::{run_dagger, BetaSchedule, DaggerConfig};
/// use lfdnav_core::demos::DemoSource;
/// use lfdnav_core::episode::{ExpertPolicy, Summary};
/// use lfdnav_core::{Action, Cell, OccupancyGrid, Route, SonarConfig, World};
/// // A "model" that is just the number of rows it saw, and a policy that always goes forward.
/// struct Forward;
/// impl lfdnav_core::Policy for Forward {
///     fn act(&mut self, _: &lfdnav_core::StepContext<'_>) -> Action { Action::Forward }
/// }
/// let world = World::new(OccupancyGrid::new(12, 12), SonarConfig::default()).unwrap();
/// let routes = [Route::new(Cell::new(1, 1), Cell::new(10, 1)), Route::new(Cell::new(1, 1), Cell::new(10, 10))];
/// let sources = [DemoSource { map: "open", world: &world, routes: &routes }];
/// // Roll out on the training routes themselves, with the learner alone.
/// let config = DaggerConfig {
///     iterations: 2,
///     beta: BetaSchedule::Constant(0.0),
///     fresh_maps: None,
///     ..DaggerConfig::default()
/// };
/// let run = run_dagger(&sources, &config, |rows| Ok::<_, lfdnav_core::Error>(rows.len()), |_| Box::new(Forward),
///     |_, _| Ok(Summary::from_results(&[]))).unwrap();
/// assert_eq!(run.rounds.len(), 3);
/// assert_eq!(run.behaviour_cloning, 9 + 9); // the expert's two optimal paths
/// assert!(run.model > run.behaviour_cloning); // learner-visited states were added
/// assert!(run.rounds.windows(2).all(|w| w[1].rows > w[0].rows));
/// ```
pub fn run_dagger<M, E, T, F, V>(
    sources: &[DemoSource<'_>],
    config: &DaggerConfig,
    mut train: T,
    policy: F,
    mut validate: V,
) -> std::result::Result<DaggerRun<M>, E>
where
    M: Clone + Sync,
    E: From<Error>,
    T: FnMut(&[DemoRow]) -> std::result::Result<M, E>,
    F: for<'m> Fn(&'m M) -> Box<dyn Policy + 'm> + Sync,
    V: FnMut(usize, &M) -> std::result::Result<Summary, E>,
{
    config.beta.check()?;
    let mut data = Aggregate::default();
    let mut rounds = Vec::with_capacity(config.iterations + 1);
    let mut current: Option<M> = None;
    let mut behaviour_cloning: Option<M> = None;
    for round in 0..=config.iterations {
        let beta = config.beta.beta(round, config.iterations);
        let t0 = Instant::now();
        let round_seed = derive_seed(config.seed, round as u64);
        let done = match &current {
            None => {
                let clean = EpisodeConfig {
                    slip: 0.0,
                    noise_sigma: Some(0.0),
                    dropout: 0.0,
                    sonar_noise: crate::SonarNoise::CLEAN,
                    ..config.episode
                };
                rollouts(sources, None, 1.0, config.teacher, &clean, round_seed)?
            }
            Some(m) => {
                let make = || policy(m);
                match &config.fresh_maps {
                    None => {
                        rollouts(sources, Some(&make), beta, config.teacher, &config.episode, round_seed)?
                    }
                    Some(fresh) => {
                        let sonar =
                            sources.first().map_or_else(SonarConfig::default, |s| *s.world.sonar_config());
                        let maps = fresh.generate(config.seed, round, sonar)?;
                        let fresh_sources: Vec<DemoSource> = maps
                            .iter()
                            .map(|(name, world, routes)| DemoSource { map: name, world, routes })
                            .collect();
                        rollouts(
                            &fresh_sources,
                            Some(&make),
                            beta,
                            config.teacher,
                            &config.episode,
                            round_seed,
                        )?
                    }
                }
            }
        };
        // The rollouts were this model's last use: free it before the next fit (the round-0
        // model lives on in `behaviour_cloning`), so at most one round's model is held while
        // fitting the next.
        drop(current.take());
        let rollout_s = t0.elapsed().as_secs_f64();
        let new_rows = done.rows.len();
        let outcomes = done.outcomes;
        data.origins.extend(done.origins.into_iter().map(|o| RowOrigin { round, ..o }));
        data.rows.extend(done.rows);
        let t1 = Instant::now();
        let model = train(&data.rows)?;
        let fit_s = t1.elapsed().as_secs_f64();
        let validation = validate(round, &model)?;
        rounds.push(RoundRecord {
            round,
            beta,
            new_rows,
            rows: data.rows.len(),
            rollout_s,
            fit_s,
            rollouts: Summary::from_outcomes(&outcomes),
            validation,
        });
        if round == 0 {
            behaviour_cloning = Some(model.clone());
        }
        current = Some(model);
    }
    let model = current.ok_or_else(|| Error::Invalid("DAgger ran no round".into()))?;
    let behaviour_cloning = behaviour_cloning.unwrap_or_else(|| model.clone());
    Ok(DaggerRun { rounds, data, behaviour_cloning, model })
}
