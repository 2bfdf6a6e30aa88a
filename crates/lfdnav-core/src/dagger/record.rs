//! What a DAgger run keeps: the aggregated rows with their origins, and one record per round.

use crate::demos::DemoRow;
use crate::episode::Summary;
use crate::robot::Pose;

/// Where an aggregated row came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowOrigin {
    /// The round whose rollouts visited the state (0 = the teacher's demonstrations).
    pub round: usize,
    /// The true pose of the robot in that state.
    pub pose: Pose,
}

/// The aggregated data: rows (features + the teacher's label) and, for each row, where it came from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Aggregate {
    /// Every labelled state so far, round by round, in source/route/step order within a round.
    pub rows: Vec<DemoRow>,
    /// `origins[k]` describes `rows[k]`.
    pub origins: Vec<RowOrigin>,
}

/// What one round did.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RoundRecord {
    /// Round index (0 = behaviour cloning).
    pub round: usize,
    /// β of the round's rollouts.
    pub beta: f64,
    /// Rows added by this round's rollouts.
    pub new_rows: usize,
    /// Aggregated rows the round's model was trained on.
    pub rows: usize,
    /// Wall time of the rollouts, seconds.
    pub rollout_s: f64,
    /// Wall time of the trainer, seconds.
    pub fit_s: f64,
    /// How the round's training rollouts ended (with the mixture policy).
    pub rollouts: Summary,
    /// The caller's score of the round's model.
    pub validation: Summary,
}

/// The result of [`super::run_dagger`].
#[derive(Debug, Clone)]
pub struct DaggerRun<M> {
    /// One record per round, round 0 first.
    pub rounds: Vec<RoundRecord>,
    /// The aggregated data the final model was trained on.
    pub data: Aggregate,
    /// The round-0 (behaviour-cloning) model.
    pub behaviour_cloning: M,
    /// The final round's model.
    pub model: M,
}
