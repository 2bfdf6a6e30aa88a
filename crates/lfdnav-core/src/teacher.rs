//! Who drives the demonstrations and labels the states a learner is trained on: the full-map A\*
//! expert, or the replanner on the sensed map.
//!
//! * [`Teacher::Expert`] (the default, the paper's): the action of an optimal path on the true
//!   map ([`crate::CostToGo::expert_action`]). It knows every cell of the map, including those the
//!   robot's sonars never reached, so two states the robot cannot tell apart may get different
//!   labels.
//! * [`Teacher::Replan`]: the action of the replanner, A\* on what the sonars have shown along
//!   the robot's own history (unknown cells free): [`BeliefReplanPolicy`] on the log-odds belief
//!   map built for the episode's sonar noise ([`Teacher::labeller_under`]), which with clean
//!   sonars acts exactly as [`crate::baseline::ReplanPolicy`] on the sensed map. Its label at a
//!   state depends only on that history (the poses and readings so far), so a learner with the
//!   right features can imitate it exactly.
//!
//! A teacher is so one of the model-free navigators of [`crate::baseline::Baseline`] put to
//! labelling ([`Teacher::baseline`]: the `expert` and `belief` baselines), spelled `expert` and
//! `replan` where a teacher is chosen.
//!
//! A [`Labeller`] is one episode's teacher. It must see every step of the episode in order,
//! whoever executes the action, because the replanner's label depends on everything sensed so
//! far: in a DAgger rollout driven by the learner it is a *shadow* replanner that updates its
//! sensed map from each step's [`StepContext`] and answers what it would do there.
//!
//! ```
//! use lfdnav_core::teacher::Teacher;
//! assert_eq!(Teacher::default(), Teacher::Expert);
//! assert_eq!("replan".parse::<Teacher>().unwrap(), Teacher::Replan);
//! assert_eq!(Teacher::Replan.to_string(), "replan");
//! let e = "oracle".parse::<Teacher>().unwrap_err().to_string();
//! assert!(e.contains("\"oracle\"") && e.contains("expert, replan"), "{e}");
//! ```

use crate::baseline::{Baseline, BeliefReplanPolicy, BeliefSettings};
use crate::episode::{Policy, StepContext};
use crate::error::{Error, Result};
use crate::robot::Action;
use crate::route::Route;
use crate::sonar_noise::SonarNoise;

/// The teacher of demonstrations and DAgger labels (module docs). Serialised and parsed by its
/// lowercase name ([`Teacher::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Teacher {
    /// The A\* expert on the true map (the paper's teacher): [`Baseline::Expert`].
    #[default]
    Expert,
    /// The replanner on what the sonars have shown ([`BeliefReplanPolicy`]):
    /// [`Baseline::Belief`], which with clean sonars acts as [`Baseline::Replan`].
    Replan,
}

impl Teacher {
    /// Every teacher, in the order their names are listed.
    pub const ALL: [Teacher; 2] = [Teacher::Expert, Teacher::Replan];

    /// The name `expert` or `replan`, as parsed and serialised.
    pub fn name(self) -> &'static str {
        match self {
            Teacher::Expert => "expert",
            Teacher::Replan => "replan",
        }
    }

    /// The baseline navigator whose action this teacher's label is: a teacher is the choice of
    /// a baseline that can label every state, [`Baseline::Expert`] or [`Baseline::Belief`].
    ///
    /// ```
    /// use lfdnav_core::baseline::Baseline;
    /// use lfdnav_core::teacher::Teacher;
    /// assert_eq!(Teacher::Expert.baseline(), Baseline::Expert);
    /// assert_eq!(Teacher::Replan.baseline(), Baseline::Belief);
    /// ```
    pub const fn baseline(self) -> Baseline {
        match self {
            Teacher::Expert => Baseline::Expert,
            Teacher::Replan => Baseline::Belief,
        }
    }

    /// A fresh teacher for one episode with clean sonars (knowing nothing of it yet).
    pub fn labeller(self) -> Labeller {
        self.labeller_on(BeliefSettings::default())
    }

    /// A fresh teacher for one episode whose sonars err as `noise` does: the replanner weighs
    /// its readings on a belief map built for that noise ([`BeliefSettings::tuned`]). A noise
    /// that is not valid is an error naming its key.
    pub fn labeller_under(self, noise: SonarNoise) -> crate::Result<Labeller> {
        Ok(self.labeller_on(BeliefSettings::tuned(noise)?))
    }

    /// A fresh teacher whose replanner reads a belief map of `settings`.
    fn labeller_on(self, settings: BeliefSettings) -> Labeller {
        match self {
            Teacher::Expert => Labeller::Expert,
            Teacher::Replan => Labeller::Replan(Box::new(BeliefReplanPolicy::on(settings))),
        }
    }
}

impl std::fmt::Display for Teacher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Teacher {
    type Err = Error;

    /// Parses a teacher's name (surrounding spaces ignored); any other text is an
    /// [`Error::Invalid`] that quotes it and lists the valid names.
    fn from_str(s: &str) -> Result<Self> {
        crate::error::by_name("teacher", s, &Teacher::ALL, Teacher::name)
    }
}

/// One episode's teacher ([`Teacher::labeller`]): call [`Labeller::reset`] before the episode
/// and [`Labeller::label`] at every one of its steps, in order.
#[derive(Debug, Clone)]
pub enum Labeller {
    /// The A\* expert: a lookup in the goal's cost-to-go field, no state.
    Expert,
    /// A replanner that follows the episode (the shadow replanner of a rollout).
    Replan(Box<BeliefReplanPolicy>),
}

impl Labeller {
    /// The teacher's action in the state of `ctx`, after taking in this step's observation.
    /// `None` when the teacher has no answer: the goal is unreachable from the robot's cell on
    /// the true map (expert) or on the replanner's map (with noise-free sonars that map only
    /// blocks what is blocked, so that too means unreachable).
    ///
    /// ```
    /// use lfdnav_core::episode::{Driver, Episode, EpisodeConfig};
    /// use lfdnav_core::teacher::Teacher;
    /// use lfdnav_core::{Action, Cell, OccupancyGrid, Route, SonarConfig, World};
    /// let world = World::new(OccupancyGrid::new(10, 10), SonarConfig::default()).unwrap();
    /// let route = Route::new(Cell::new(1, 1), Cell::new(8, 1));
    /// let ep = Episode::new(&world, &route, &EpisodeConfig::default(), 0, Driver::stochastic()).unwrap();
    /// for teacher in Teacher::ALL {
    ///     let mut labeller = teacher.labeller();
    ///     labeller.reset(&route);
    ///     assert_eq!(labeller.label(&ep.context()), Some(Action::Forward));
    /// }
    /// ```
    pub fn label(&mut self, ctx: &StepContext<'_>) -> Option<Action> {
        match self {
            Labeller::Expert => ctx.goal.field.expert_action(ctx.pose),
            Labeller::Replan(replan) => {
                let action = replan.act(ctx);
                (!replan.plan().is_empty()).then_some(action)
            }
        }
    }

    /// Forgets the previous episode; called once before the first step of each episode.
    pub fn reset(&mut self, route: &Route) {
        if let Labeller::Replan(replan) = self {
            replan.reset(route);
        }
    }

    /// Whether the label depends only on the current pose (the expert) rather than on the
    /// episode's history (the replanner); an episode driven by the teacher alone gets loop
    /// detection only in the first case.
    pub fn is_deterministic(&self) -> bool {
        matches!(self, Labeller::Expert)
    }
}

#[cfg(test)]
mod tests {
    use crate::policy::Driver;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::baseline::{Sensed, SensedMap};
    use crate::episode::{Episode, EpisodeConfig, StepLimit};
    use crate::grid::{Cell, OccupancyGrid};
    use crate::robot::{step, Pose, StepOutcome};
    use crate::sonar::SonarConfig;
    use crate::world::World;

    /// The labels `teacher` gives along the history `actions` from `route`'s start in `world`,
    /// with the sonar readings and pose of every step.
    fn labels_along(
        world: &World,
        route: &Route,
        actions: &[Action],
        teacher: Teacher,
    ) -> Vec<(Option<Action>, Vec<f32>, Pose)> {
        let config =
            EpisodeConfig { step_limit: StepLimit::Fixed(actions.len() + 1), ..EpisodeConfig::default() };
        let mut ep = Episode::new(world, route, &config, 0, Driver::stochastic()).unwrap();
        let mut labeller = teacher.labeller();
        labeller.reset(route);
        let mut out = Vec::new();
        for &a in actions {
            let ctx = ep.context();
            out.push((labeller.label(&ctx), ctx.observation.sonars().to_vec(), ctx.pose));
            ep.step(a).unwrap();
        }
        out
    }

    /// A history of `n` legal actions from `route`'s start in `world`: a random walk that prefers
    /// going forward, so it travels and senses a growing part of the map.
    fn random_history(world: &World, route: &Route, n: usize, rng: &mut ChaCha8Rng) -> Vec<Action> {
        let mut pose = world.start_pose(route);
        let mut actions = Vec::new();
        while actions.len() < n && pose.cell != route.goal {
            let mut choice =
                if rng.random_bool(0.7) { Action::Forward } else { Action::ALL[rng.random_range(0..8)] };
            for _ in 0..16 {
                if let StepOutcome::Moved { .. } = step(world.grid(), pose, choice) {
                    break;
                }
                choice = Action::ALL[rng.random_range(0..8)];
            }
            match step(world.grid(), pose, choice) {
                StepOutcome::Moved { pose: next, .. } => {
                    pose = next;
                    actions.push(choice);
                }
                StepOutcome::Collision => break,
            }
        }
        actions
    }

    /// The sensed map after the history `actions` (what the robot knows at its end).
    fn sensed_after(world: &World, route: &Route, actions: &[Action]) -> SensedMap {
        let goal = world.goal(route.goal).unwrap();
        let mut map = SensedMap::new(world.grid().width(), world.grid().height());
        let mut pose = world.start_pose(route);
        for &a in actions {
            map.update(pose, world.observe(pose, goal).sonars(), world.sonar_config().max_range);
            if let StepOutcome::Moved { pose: next, .. } = step(world.grid(), pose, a) {
                pose = next;
            }
        }
        map
    }

    /// The hand-made case: the same history along the top row of two maps that differ only
    /// beyond the sonars' reach (a wall across the map in one, none in the other). The replanner
    /// labels both alike; the expert, who knows the wall, does not.
    #[test]
    fn worlds_alike_where_sensed_get_the_same_replan_labels() {
        let mut walled = OccupancyGrid::new(53, 53);
        walled.fill_rect(30, 0, 30, 44, true);
        let open = World::new(OccupancyGrid::new(53, 53), SonarConfig::default()).unwrap();
        let walled = World::new(walled, SonarConfig::default()).unwrap();
        let route = Route::new(Cell::new(2, 3), Cell::new(50, 3));
        let history = vec![Action::Forward; 10];
        let known = sensed_after(&walled, &route, &history);
        assert!((0..53).all(|y| known.get(Cell::new(30, y)) == Sensed::Unknown));
        let a = labels_along(&walled, &route, &history, Teacher::Replan);
        let b = labels_along(&open, &route, &history, Teacher::Replan);
        assert_eq!(a, b);
        assert!(a.iter().all(|(l, _, _)| *l == Some(Action::Forward)));
        let expert_a = labels_along(&walled, &route, &history, Teacher::Expert);
        let expert_b = labels_along(&open, &route, &history, Teacher::Expert);
        assert!(expert_b.iter().all(|(l, _, _)| *l == Some(Action::Forward)));
        assert!(expert_a.iter().any(|(l, _, _)| *l != Some(Action::Forward)), "the expert knows the wall");
    }

    /// Random maps and random histories: a second map that differs from the first only in cells
    /// neither sensed nor next to a sensed cell by the end of the history gives the same sonar
    /// readings (checked) and the same replan labels at every step; over all cases the expert's
    /// labels differ somewhere.
    #[test]
    fn replan_labels_depend_only_on_what_was_sensed() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (mut cases, mut expert_differs, mut steps) = (0, 0, 0);
        while cases < 40 {
            let mut g = OccupancyGrid::new(45, 45);
            for _ in 0..rng.random_range(10..40) {
                let (x, y) = (rng.random_range(0..45), rng.random_range(0..45));
                g.fill_rect(x, y, x + rng.random_range(0..8), y + rng.random_range(0..3), true);
            }
            let (s, t) = (
                Cell::new(rng.random_range(0..45), rng.random_range(0..45)),
                Cell::new(rng.random_range(0..45), rng.random_range(0..45)),
            );
            if s == t || !g.is_reachable(s, t) {
                continue;
            }
            let world = World::new(g.clone(), SonarConfig::default()).unwrap();
            let route = Route::new(s, t);
            let history = random_history(&world, &route, rng.random_range(5..60), &mut rng);
            let known = sensed_after(&world, &route, &history);
            // Neither sensed nor next to a sensed cell: no reading along the history reached it
            // (the step after a ray's last legal one has its three cells next to a free one).
            let far = |c: Cell| {
                (-1..=1).all(|dy| {
                    (-1..=1).all(|dx| {
                        let n = c.offset(dx, dy);
                        !g.contains(n) || known.get(n) == Sensed::Unknown
                    })
                })
            };
            let mut other = g.clone();
            let mut changed = 0;
            for c in g.iter_cells() {
                if c != t && far(c) && rng.random_bool(0.3) {
                    other.set_blocked(c, !g.is_blocked(c)).unwrap();
                    changed += 1;
                }
            }
            if changed == 0 || !other.is_reachable(s, t) {
                continue;
            }
            let other = World::new(other, SonarConfig::default()).unwrap();
            let a = labels_along(&world, &route, &history, Teacher::Replan);
            let b = labels_along(&other, &route, &history, Teacher::Replan);
            for (x, y) in a.iter().zip(&b) {
                assert_eq!((&x.1, x.2), (&y.1, y.2), "the premise: the same readings along the history");
            }
            assert_eq!(a, b, "replan labels along the same history");
            let ea = labels_along(&world, &route, &history, Teacher::Expert);
            let eb = labels_along(&other, &route, &history, Teacher::Expert);
            expert_differs += (ea != eb) as usize;
            steps += history.len();
            cases += 1;
        }
        assert!(steps > 500, "{steps} steps");
        assert!(expert_differs > 0, "the expert's labels never differed");
    }

    #[test]
    fn teachers_parse_print_and_serialise_by_name() {
        for t in Teacher::ALL {
            assert_eq!(t.to_string().parse::<Teacher>().unwrap(), t);
            assert_eq!(serde_json::to_string(&t).unwrap(), format!("\"{t}\""));
            assert_eq!(serde_json::from_str::<Teacher>(&format!("\"{t}\"")).unwrap(), t);
        }
        assert_eq!(" expert ".parse::<Teacher>().unwrap(), Teacher::Expert);
        let e = "Replan!".parse::<Teacher>().unwrap_err().to_string();
        assert_eq!(e, "teacher \"Replan!\": expected one of expert, replan");
        assert!(!e.contains("--"), "no flag named: {e}");
        assert!(serde_json::from_str::<Teacher>("\"oracle\"").is_err());
    }
}
