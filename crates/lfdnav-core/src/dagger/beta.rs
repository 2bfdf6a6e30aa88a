//! The β schedule: how the probability that the teacher's action is executed falls with the round.
//!
//! The default, [`DEFAULT_BETA`] (`constant:0.5`), is the schedule measured best: it holds the TR
//! plateau, while a decaying β lets the loops grow because its rollouts become pure learner runs
//! whose labels conflict at states that look alike (measured: `docs/experiments.md`, "Fresh maps
//! every round (60-map set)").

use crate::error::{Error, Result};

/// How β (the probability that the teacher's action is executed) falls with the round `i ≥ 1`.
/// Round 0 always has β = 1 (the teacher's demonstrations).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum BetaSchedule {
    /// β_i = p for every round `i ≥ 1`.
    Constant(f64),
    /// β_i = 1 − i / (N + 1) over N rounds: falls evenly, never quite 0 before the end.
    Linear,
    /// β_i = p^i.
    Exponential(f64),
}

/// The β of the best measured setting, [`BetaSchedule::Constant`] 0.5 (see the module docs).
pub const DEFAULT_BETA: BetaSchedule = BetaSchedule::Constant(0.5);

impl Default for BetaSchedule {
    /// [`DEFAULT_BETA`], `constant:0.5`.
    ///
    /// ```
    /// use lfdnav_core::dagger::BetaSchedule;
    /// assert_eq!(BetaSchedule::default().to_string(), "constant:0.5");
    /// ```
    fn default() -> Self {
        DEFAULT_BETA
    }
}

impl BetaSchedule {
    /// β of round `round` out of `rounds` DAgger rounds (round 0 = 1).
    ///
    /// ```
    /// use lfdnav_core::dagger::BetaSchedule;
    /// assert_eq!(BetaSchedule::Constant(0.3).beta(0, 5), 1.0);
    /// assert_eq!(BetaSchedule::Constant(0.3).beta(2, 5), 0.3);
    /// assert_eq!(BetaSchedule::Exponential(0.5).beta(3, 5), 0.125);
    /// assert_eq!(BetaSchedule::Linear.beta(1, 3), 0.75);
    /// assert_eq!(BetaSchedule::Linear.beta(3, 3), 0.25);
    /// ```
    pub fn beta(&self, round: usize, rounds: usize) -> f64 {
        if round == 0 {
            return 1.0;
        }
        match *self {
            BetaSchedule::Constant(p) => p,
            BetaSchedule::Linear => 1.0 - round as f64 / (rounds as f64 + 1.0),
            BetaSchedule::Exponential(p) => p.powi(round as i32),
        }
    }

    /// Checks that the parameter is a probability.
    pub fn check(&self) -> Result<()> {
        match *self {
            BetaSchedule::Constant(p) | BetaSchedule::Exponential(p) if !(0.0..=1.0).contains(&p) => {
                Err(Error::Invalid(format!("beta schedule parameter must lie in 0..=1, got {p}")))
            }
            _ => Ok(()),
        }
    }
}

impl std::fmt::Display for BetaSchedule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BetaSchedule::Constant(p) => write!(f, "constant:{p}"),
            BetaSchedule::Linear => write!(f, "linear"),
            BetaSchedule::Exponential(p) => write!(f, "exp:{p}"),
        }
    }
}

impl std::str::FromStr for BetaSchedule {
    type Err = Error;

    /// Parses `constant:P`, `linear` or `exp:P`.
    ///
    /// ```
    /// use lfdnav_core::dagger::BetaSchedule;
    /// assert_eq!("exp:0.5".parse::<BetaSchedule>().unwrap(), BetaSchedule::Exponential(0.5));
    /// assert_eq!("linear".parse::<BetaSchedule>().unwrap(), BetaSchedule::Linear);
    /// assert!("constant:2".parse::<BetaSchedule>().is_err());
    /// assert!("sigmoid".parse::<BetaSchedule>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        let bad = || Error::Invalid(format!("beta schedule {s:?}: expected constant:P, linear or exp:P"));
        let (name, arg) = match s.split_once(':') {
            Some((n, a)) => (n.trim(), Some(a.trim().parse::<f64>().map_err(|_| bad())?)),
            None => (s.trim(), None),
        };
        let schedule = match (name, arg) {
            ("constant", Some(p)) => BetaSchedule::Constant(p),
            ("linear", None) => BetaSchedule::Linear,
            ("exp", Some(p)) => BetaSchedule::Exponential(p),
            _ => return Err(bad()),
        };
        schedule.check()?;
        Ok(schedule)
    }
}
