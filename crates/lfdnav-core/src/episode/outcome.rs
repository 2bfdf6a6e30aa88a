//! How an episode ended ([`Outcome`]) and the record of one episode ([`EpisodeResult`]).

use std::time::Duration;

use crate::error::{Error, Result};
use crate::robot::Pose;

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

impl Outcome {
    /// The number of outcomes (4).
    pub const COUNT: usize = 4;

    /// Every outcome, in declaration order (the order of [`Outcome::NAMES`] and [`Outcome::index`]).
    pub const ALL: [Outcome; Outcome::COUNT] =
        [Outcome::Success, Outcome::Collision, Outcome::Loop, Outcome::StepLimit];

    /// The names of [`Outcome::ALL`]: `success`, `collision`, `loop`, `step_limit` (the strings of
    /// the command line's JSON and of the Python package).
    pub const NAMES: [&'static str; Outcome::COUNT] = ["success", "collision", "loop", "step_limit"];

    /// The position in [`Outcome::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The name: `success`, `collision`, `loop` or `step_limit`.
    ///
    /// ```
    /// use lfdnav_core::Outcome;
    /// assert_eq!(Outcome::StepLimit.name(), "step_limit");
    /// assert_eq!("loop".parse::<Outcome>().unwrap(), Outcome::Loop);
    /// assert!("timeout".parse::<Outcome>().is_err());
    /// assert!(Outcome::ALL.iter().enumerate().all(|(i, o)| o.index() == i));
    /// ```
    pub const fn name(self) -> &'static str {
        Self::NAMES[self.index()]
    }

    /// Whether the episode reached an end state of the task (success or collision) rather than
    /// being cut off by the runner (loop detection, step limit) — Gymnasium's `terminated` as
    /// opposed to `truncated`.
    pub const fn is_terminal(self) -> bool {
        matches!(self, Outcome::Success | Outcome::Collision)
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Outcome {
    type Err = Error;

    /// Parses one of [`Outcome::NAMES`].
    fn from_str(s: &str) -> Result<Self> {
        crate::error::by_name("outcome", s, &Outcome::ALL, Outcome::name)
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcome_names() {
        assert_eq!(Outcome::NAMES, ["success", "collision", "loop", "step_limit"]);
        for (i, o) in Outcome::ALL.into_iter().enumerate() {
            assert_eq!(o.index(), i);
            assert_eq!(o.to_string().parse::<Outcome>().unwrap(), o);
            assert_eq!(o.is_terminal(), matches!(o, Outcome::Success | Outcome::Collision));
        }
        // The serde form is unchanged (the variant names).
        assert_eq!(serde_json::to_string(&Outcome::StepLimit).unwrap(), "\"StepLimit\"");
        let e = "crash".parse::<Outcome>().unwrap_err().to_string();
        assert!(e.contains("success, collision, loop, step_limit"), "{e}");
    }
}
