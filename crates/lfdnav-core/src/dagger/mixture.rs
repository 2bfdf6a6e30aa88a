//! The β mixture that drives a rollout: at each step a seeded coin executes the expert's action
//! with probability β, the learner's otherwise, and every visited state is recorded with the
//! expert's label.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::demos::DemoRow;
use crate::episode::{Policy, StepContext};
use crate::robot::{Action, Pose};
use crate::route::Route;

/// The learner/expert mixture of one rollout episode, recording every state it is asked about
/// with the expert's label (the state a collision happened from included).
pub(super) struct Mixture<P> {
    /// The learner; `None` = the expert alone (β = 1).
    pub(super) learner: Option<P>,
    /// Probability that the expert's action is executed at a step.
    pub(super) beta: f64,
    /// The coin, seeded per round and route.
    pub(super) coin: ChaCha8Rng,
    /// Map name of the recorded rows.
    pub(super) map: String,
    /// Route index of the recorded rows.
    pub(super) route: usize,
    /// The visited states with the expert's labels.
    pub(super) rows: Vec<DemoRow>,
    /// The true pose of each row.
    pub(super) poses: Vec<Pose>,
}

impl<P> Mixture<P> {
    /// A mixture of `learner` and the expert at probability `beta`, recording rows of `map`,
    /// route `route`.
    pub(super) fn new(learner: Option<P>, beta: f64, coin: ChaCha8Rng, map: String, route: usize) -> Self {
        Mixture { learner, beta, coin, map, route, rows: Vec::new(), poses: Vec::new() }
    }
}

impl<P: Policy> Policy for Mixture<P> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        let expert = ctx.goal.field.expert_action(ctx.pose);
        if let Some(a) = expert {
            self.rows.push(DemoRow {
                map: self.map.clone(),
                route: self.route,
                step: ctx.step,
                features: ctx.observation.0,
                memory: Some(ctx.memory),
                action: a,
            });
            self.poses.push(ctx.pose);
        }
        let expert_action = expert.unwrap_or(Action::Forward);
        let use_expert = match &self.learner {
            None => true,
            Some(_) if self.beta >= 1.0 => true,
            Some(_) if self.beta <= 0.0 => false,
            Some(_) => self.coin.random_bool(self.beta),
        };
        match (&mut self.learner, use_expert) {
            (Some(l), false) => l.act(ctx),
            _ => expert_action,
        }
    }

    fn reset(&mut self, route: &Route) {
        if let Some(l) = &mut self.learner {
            l.reset(route);
        }
    }

    fn is_deterministic(&self) -> bool {
        match &self.learner {
            None => true,
            Some(l) if self.beta <= 0.0 => l.is_deterministic(),
            Some(_) => self.beta >= 1.0,
        }
    }
}
