//! The settings of the episode runner: [`EpisodeConfig`] and its [`StepLimit`] rule.

use crate::error::{Error, Result};
use crate::observe::GoalSight;
use crate::sonar_noise::SonarNoise;
use crate::world::World;

/// How many steps an episode may take.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum StepLimit {
    /// `max(floor, ceil(factor × optimal steps))`, where optimal steps is the step count of an
    /// optimal path from the start; when the goal is unreachable, `factor × (W + H)` stands in
    /// for it.
    Auto {
        /// Multiple of the optimal number of steps (default 4, as in the paper, `docs/paper.md`).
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
    /// Stop with [`Outcome::Loop`](super::Outcome::Loop) when the same (cell, heading) is reached twice (default on).
    /// Applied only when it is sound: the policy reports [`Policy::is_deterministic`](crate::policy::Policy::is_deterministic), the
    /// sensors are noise-free and there is no slip — then the robot would repeat the same cycle
    /// forever.
    pub loop_detection: bool,
    /// Sonar noise σ as a fraction of R; `None` = the world's [`crate::SonarConfig::noise_sigma`].
    pub noise_sigma: Option<f32>,
    /// Seed of the sonar noise and the actuation slip; episode `i` of [`evaluate`](super::evaluate) uses
    /// [`derive_seed`](super::derive_seed)`(seed, i)`.
    pub seed: u64,
    /// Actuation slip: the probability (0..=1) that the executed action is a random neighbour of
    /// the chosen one (heading offset ±1, i.e. ±45°, each with probability `slip / 2`). Default 0.
    /// Drawn from its own generator (seeded from the episode seed), so the sonar noise of a run
    /// does not change with `slip`, and `slip = 0` draws nothing.
    #[serde(default)]
    pub slip: f32,
    /// Sonar dropout: the probability (0..=1) that each of the 8 readings of a step is lost and
    /// reads as the full range R (an echo that never came back). Default 0. Drawn from its own
    /// generator, so the noise and slip of a run do not change with it. A shorthand for
    /// [`SonarNoise::max`].
    #[serde(default)]
    pub dropout: f32,
    /// The sonar noise model ([`SonarNoise`], the beam model's mixture; default
    /// [`SonarNoise::CLEAN`]). `noise_sigma` and `dropout` are shorthands for its `hit_sigma`
    /// and `max`: a shorthand and the same part of the model may not both be set
    /// ([`EpisodeConfig::sonar_noise_in`]).
    #[serde(default)]
    pub sonar_noise: SonarNoise,
    /// How DG is defined ([`GoalSight`]): the paper's line of sight on the true map (the
    /// default, then not written) or from the readings alone, as a robot computes it (DG then
    /// reads the noisy readings).
    #[serde(default, skip_serializing_if = "GoalSight::is_line")]
    pub goal_sight: GoalSight,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig {
            step_limit: StepLimit::default(),
            loop_detection: true,
            noise_sigma: None,
            seed: 0,
            slip: 0.0,
            dropout: 0.0,
            sonar_noise: SonarNoise::CLEAN,
            goal_sight: GoalSight::Line,
        }
    }
}

impl EpisodeConfig {
    /// The sonar noise of an episode in `world`: [`EpisodeConfig::sonar_noise`] with the
    /// shorthands folded in — `noise_sigma` (or the world's [`crate::SonarConfig::noise_sigma`]
    /// when `None`) as its `hit_sigma`, `dropout` as its `max` — checked. Errors when a shorthand
    /// and the part of the model it stands for are both set, or a value is out of range.
    ///
    /// ```
    /// use lfdnav_core::episode::EpisodeConfig;
    /// use lfdnav_core::sonar_noise::SonarNoise;
    /// use lfdnav_core::{OccupancyGrid, SonarConfig, World};
    /// let world = World::new(OccupancyGrid::new(5, 5), SonarConfig::default()).unwrap();
    /// let c = EpisodeConfig { noise_sigma: Some(0.1), dropout: 0.2, ..EpisodeConfig::default() };
    /// assert_eq!(c.sonar_noise_in(&world).unwrap(), SonarNoise::gaussian(0.1).with_dropout(0.2));
    /// let c = EpisodeConfig { sonar_noise: SonarNoise::INDOOR, ..EpisodeConfig::default() };
    /// assert_eq!(c.sonar_noise_in(&world).unwrap(), SonarNoise::INDOOR);
    /// let both = EpisodeConfig { dropout: 0.1, ..c };
    /// assert!(both.sonar_noise_in(&world).unwrap_err().to_string().contains("both"));
    /// ```
    pub fn sonar_noise_in(&self, world: &World) -> Result<SonarNoise> {
        let sigma = self.noise_sigma.unwrap_or(world.sonar_config().noise_sigma);
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(Error::Invalid(format!("sonar noise sigma must be finite and >= 0, got {sigma}")));
        }
        if !(0.0..=1.0).contains(&self.dropout) {
            return Err(Error::Invalid(format!(
                "sonar dropout must be a probability in 0..=1, got {}",
                self.dropout
            )));
        }
        let mut model = self.sonar_noise;
        if sigma > 0.0 {
            if model.hit_sigma > 0.0 {
                return Err(Error::Invalid(format!(
                    "sonar noise sigma {sigma} and sonar noise {model} both set the hit sigma: give one"
                )));
            }
            model.hit_sigma = sigma;
        }
        if self.dropout > 0.0 {
            if model.max > 0.0 {
                return Err(Error::Invalid(format!(
                    "sonar dropout {} and sonar noise {model} both set the missed echoes: give one",
                    self.dropout
                )));
            }
            model.max = self.dropout;
        }
        model.check()?;
        Ok(model)
    }
}
