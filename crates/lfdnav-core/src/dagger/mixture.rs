//! The β mixture that drives a rollout: at each step a seeded coin executes the teacher's action
//! with probability β, the learner's otherwise, and every visited state is recorded with the
//! teacher's label. The teacher ([`Labeller`]) sees every step whoever drives, so the replanner's
//! label is what it would do given the robot's actual history.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::demos::DemoRow;
use crate::episode::{Policy, StepContext};
use crate::robot::{Action, Pose};
use crate::route::Route;
use crate::teacher::Labeller;

/// The learner/teacher mixture of one rollout episode, recording every state it is asked about
/// with the teacher's label (the state a collision happened from included).
pub(super) struct Mixture<P> {
    /// The learner; `None` = the teacher alone (β = 1).
    pub(super) learner: Option<P>,
    /// The teacher, labelling every state.
    pub(super) teacher: Labeller,
    /// Probability that the teacher's action is executed at a step.
    pub(super) beta: f64,
    /// The coin, seeded per round and route.
    pub(super) coin: ChaCha8Rng,
    /// Map name of the recorded rows.
    pub(super) map: String,
    /// Route index of the recorded rows.
    pub(super) route: usize,
    /// The visited states with the teacher's labels.
    pub(super) rows: Vec<DemoRow>,
    /// The true pose of each row.
    pub(super) poses: Vec<Pose>,
}

impl<P> Mixture<P> {
    /// A mixture of `learner` and `teacher` at probability `beta`, recording rows of `map`,
    /// route `route`.
    pub(super) fn new(
        learner: Option<P>,
        teacher: Labeller,
        beta: f64,
        coin: ChaCha8Rng,
        map: String,
        route: usize,
    ) -> Self {
        Mixture { learner, teacher, beta, coin, map, route, rows: Vec::new(), poses: Vec::new() }
    }
}

impl<P: Policy> Policy for Mixture<P> {
    fn act(&mut self, ctx: &StepContext<'_>) -> Action {
        let label = self.teacher.label(ctx);
        if let Some(a) = label {
            self.rows.push(DemoRow {
                map: self.map.clone(),
                route: self.route,
                step: ctx.step,
                features: ctx.observation.0,
                memory: Some(ctx.memory),
                label: a,
            });
            self.poses.push(ctx.pose);
        }
        let teacher_action = label.unwrap_or(Action::Forward);
        let use_teacher = match &self.learner {
            None => true,
            Some(_) if self.beta >= 1.0 => true,
            Some(_) if self.beta <= 0.0 => false,
            Some(_) => self.coin.random_bool(self.beta),
        };
        match (&mut self.learner, use_teacher) {
            (Some(l), false) => l.act(ctx),
            _ => teacher_action,
        }
    }

    fn reset(&mut self, route: &Route) {
        self.teacher.reset(route);
        if let Some(l) = &mut self.learner {
            l.reset(route);
        }
    }

    fn is_deterministic(&self) -> bool {
        match &self.learner {
            None => self.teacher.is_deterministic(),
            Some(l) if self.beta <= 0.0 => l.is_deterministic(),
            Some(_) => self.beta >= 1.0 && self.teacher.is_deterministic(),
        }
    }
}
