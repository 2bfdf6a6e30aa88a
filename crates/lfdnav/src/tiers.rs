//! The paper's tiers — easy, medium, hard and the empty map — and the scores of a set of episodes
//! per tier.
//!
//! A map's tier is read from its name: the first `_`-separated word of its file stem that names
//! a tier (`easy_01.png`, `sel_hard_07.png`, `empty.png`). Maps whose names name no tier (a
//! user's own folder) are counted in no tier.

use serde::{Deserialize, Serialize};

use crate::loaded::LoadedSet;
use lfdnav_core::episode::{EpisodeResult, Summary};

/// One of the paper's tiers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Tier {
    /// Few, small obstacles.
    Easy,
    /// More and larger obstacles.
    Medium,
    /// Many obstacles.
    Hard,
    /// The empty map.
    Empty,
}

impl Tier {
    /// The tiers in the paper's order.
    pub const ALL: [Tier; 4] = [Tier::Easy, Tier::Medium, Tier::Hard, Tier::Empty];

    /// `easy`, `medium`, `hard`, `empty`.
    pub fn name(self) -> &'static str {
        match self {
            Tier::Easy => "easy",
            Tier::Medium => "medium",
            Tier::Hard => "hard",
            Tier::Empty => "empty",
        }
    }

    /// The tier a map's name names, if any.
    ///
    /// ```
    /// use lfdnav::tiers::Tier;
    /// assert_eq!(Tier::of_map("easy_01.png"), Some(Tier::Easy));
    /// assert_eq!(Tier::of_map("sel_hard_007.png"), Some(Tier::Hard));
    /// assert_eq!(Tier::of_map("empty.png"), Some(Tier::Empty));
    /// assert_eq!(Tier::of_map("sub/medium_3.map"), Some(Tier::Medium));
    /// assert_eq!(Tier::of_map("depot.yaml"), None);
    /// assert_eq!(Tier::of_map("uneasy_1.png"), None);
    /// ```
    pub fn of_map(name: &str) -> Option<Tier> {
        let file = name.rsplit(['/', '\\']).next().unwrap_or(name);
        let stem = file.split('.').next().unwrap_or(file);
        stem.split('_').find_map(|w| Tier::ALL.into_iter().find(|t| t.name() == w))
    }
}

/// TR, TE and TP of a set of episodes with the counts behind TR (so that rates can be pooled).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpisodeScores {
    /// Episodes.
    pub episodes: usize,
    /// Successful episodes.
    pub successes: usize,
    /// Success rate, percent.
    pub tr: f64,
    /// Mean wall time of the successful episodes, seconds (`None` without a success).
    pub te_s: Option<f64>,
    /// Mean path length of the successful episodes, cells (`None` without a success).
    pub tp: Option<f64>,
}

impl EpisodeScores {
    /// The scores of `results`.
    pub fn of(results: &[EpisodeResult]) -> EpisodeScores {
        let s = Summary::from_results(results);
        EpisodeScores { episodes: s.episodes, successes: s.successes, tr: s.tr, te_s: s.te, tp: s.tp }
    }
}

/// One value per tier (a tier without episodes is absent): [`Tiers`] of one run's scores, or
/// their summaries over seeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PerTier<T> {
    /// The easy maps.
    #[serde(default = "none", skip_serializing_if = "Option::is_none")]
    pub easy: Option<T>,
    /// The medium maps.
    #[serde(default = "none", skip_serializing_if = "Option::is_none")]
    pub medium: Option<T>,
    /// The hard maps.
    #[serde(default = "none", skip_serializing_if = "Option::is_none")]
    pub hard: Option<T>,
    /// The empty map.
    #[serde(default = "none", skip_serializing_if = "Option::is_none")]
    pub empty: Option<T>,
}

fn none<T>() -> Option<T> {
    None
}

impl<T> Default for PerTier<T> {
    fn default() -> Self {
        PerTier { easy: None, medium: None, hard: None, empty: None }
    }
}

impl<T> PerTier<T> {
    /// The value of tier `t`.
    pub fn get(&self, t: Tier) -> Option<&T> {
        match t {
            Tier::Easy => self.easy.as_ref(),
            Tier::Medium => self.medium.as_ref(),
            Tier::Hard => self.hard.as_ref(),
            Tier::Empty => self.empty.as_ref(),
        }
    }

    /// The tiers' values from `f` of each tier.
    pub fn from_fn(mut f: impl FnMut(Tier) -> Option<T>) -> Self {
        PerTier { easy: f(Tier::Easy), medium: f(Tier::Medium), hard: f(Tier::Hard), empty: f(Tier::Empty) }
    }

    /// Whether no tier has a value.
    pub fn is_empty(&self) -> bool {
        Tier::ALL.iter().all(|&t| self.get(t).is_none())
    }
}

/// Scores per tier of one set of episodes.
pub type Tiers = PerTier<EpisodeScores>;

impl Tiers {
    /// The scores per tier of `results`, the episodes of `set`'s routes in route order.
    pub fn of(set: &LoadedSet, results: &[EpisodeResult]) -> Tiers {
        let tiers: Vec<Option<Tier>> = (0..set.n_routes()).map(|i| Tier::of_map(set.map_name(i))).collect();
        PerTier::from_fn(|t| {
            let mine: Vec<EpisodeResult> =
                results.iter().zip(&tiers).filter(|&(_, &x)| x == Some(t)).map(|(r, _)| r.clone()).collect();
            (!mine.is_empty()).then(|| EpisodeScores::of(&mine))
        })
    }
}

/// The scores of a set of episodes, over all of them and per tier.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SetScores {
    /// Over every episode.
    #[serde(flatten)]
    pub all: EpisodeScores,
    /// Per tier.
    pub tiers: Tiers,
}

impl SetScores {
    /// The scores of `results`, the episodes of `set`'s routes in route order.
    pub fn of(set: &LoadedSet, results: &[EpisodeResult]) -> SetScores {
        SetScores { all: EpisodeScores::of(results), tiers: Tiers::of(set, results) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shipped::ShippedSet;

    #[test]
    fn the_shipped_validation_set_has_26_episodes_per_obstacle_tier_and_2_empty() {
        let set = LoadedSet::shipped(ShippedSet::Validation, lfdnav_core::SonarConfig::default()).unwrap();
        let expert = crate::evaluation::run_expert(&set, &Default::default()).unwrap();
        let tiers = Tiers::of(&set, &expert);
        let counts: Vec<usize> = Tier::ALL.iter().map(|&t| tiers.get(t).unwrap().episodes).collect();
        assert_eq!(counts, [26, 26, 26, 2]);
        assert!(Tier::ALL.iter().all(|&t| tiers.get(t).unwrap().tr == 100.0));
        let all = EpisodeScores::of(&expert);
        let tp: f64 =
            Tier::ALL.iter().map(|&t| tiers.get(t).map(|s| s.tp.unwrap() * s.episodes as f64).unwrap()).sum();
        assert!((tp / 80.0 - all.tp.unwrap()).abs() < 1e-9, "the tiers' path lengths pool to the set's");
    }
}
