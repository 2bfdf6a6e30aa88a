//! How an episode's sonars read: the exact observation through the episode's [`SonarNoise`].

use rand_chacha::ChaCha8Rng;

use crate::observe::{sonar_dg, GoalSight, Observation, DG};
use crate::robot::Pose;
use crate::sonar_noise::SonarNoise;
use crate::world::{GoalInfo, World};

/// How an episode's sonars read: its [`SonarNoise`], each part drawn from a generator of its own
/// ([`SonarNoise::apply`]), and how DG is defined ([`GoalSight`]).
#[derive(Debug, Clone)]
pub(super) struct Sensors {
    pub(super) noise: SonarNoise,
    pub(super) goal_sight: GoalSight,
    pub(super) hit_rng: ChaCha8Rng,
    pub(super) kind_rng: ChaCha8Rng,
    pub(super) outlier_rng: ChaCha8Rng,
}

impl Sensors {
    /// The observation at `pose` through the noise model (exact, drawing nothing, when clean);
    /// with [`GoalSight::Sonar`], DG from the readings as noised.
    pub(super) fn read(&mut self, world: &World, goal: &GoalInfo, pose: Pose) -> Observation {
        let mut o = world.observe(pose, goal);
        let range = world.sonar_config().max_range;
        if !self.noise.is_clean() {
            self.noise.apply(
                &mut o.0[..8],
                range,
                &mut self.hit_rng,
                &mut self.kind_rng,
                &mut self.outlier_rng,
            );
        }
        if self.goal_sight == GoalSight::Sonar && pose.cell != goal.view.goal() {
            o.0[DG] = sonar_dg(o.gr(), o.dr(), o.sonars(), range) as f32;
        }
        o
    }
}
