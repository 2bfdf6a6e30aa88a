//! [`Baseline`]: the navigators that need no model, by name — the ones `lfdnav eval --policy`,
//! the protocols and Python's `evaluate(policy=...)` drive.

use crate::error::{Error, Result};

/// A navigator that needs no model: the A\* expert, or one of the sensor-only baselines of
/// [`crate::baseline`]. Serialised and parsed by its lowercase name ([`Baseline::name`]).
///
/// A [`crate::teacher::Teacher`] labels with one of them: [`crate::teacher::Teacher::baseline`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Baseline {
    /// The A\* expert on the true map ([`crate::policy::ExpertPolicy`]).
    Expert,
    /// Bug2 on the sonars ([`super::Bug2Policy`]).
    Bug2,
    /// A\* replanning on the sensed map ([`super::ReplanPolicy`]), which believes every echo.
    Replan,
    /// A\* replanning on the log-odds belief map ([`super::BeliefReplanPolicy`]), which weighs the
    /// echoes by the episode's sonar noise (with clean sonars it acts as [`Baseline::Replan`]).
    Belief,
}

impl Baseline {
    /// Every baseline, in declaration order.
    pub const ALL: [Baseline; 4] = [Baseline::Expert, Baseline::Bug2, Baseline::Replan, Baseline::Belief];

    /// The name: `expert`, `bug2`, `replan` or `belief`.
    ///
    /// ```
    /// use lfdnav_core::baseline::Baseline;
    /// assert_eq!(Baseline::Bug2.name(), "bug2");
    /// assert_eq!("replan".parse::<Baseline>().unwrap(), Baseline::Replan);
    /// assert!("bug1".parse::<Baseline>().is_err());
    /// ```
    pub const fn name(self) -> &'static str {
        match self {
            Baseline::Expert => "expert",
            Baseline::Bug2 => "bug2",
            Baseline::Replan => "replan",
            Baseline::Belief => "belief",
        }
    }
}

impl std::fmt::Display for Baseline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Baseline {
    type Err = Error;

    /// Parses one of the names of [`Baseline::name`] (surrounding spaces ignored); any other
    /// text is an [`Error::Invalid`] that quotes it and lists the valid names.
    fn from_str(s: &str) -> Result<Self> {
        crate::error::by_name("baseline", s, &Baseline::ALL, Baseline::name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baseline_names() {
        for b in Baseline::ALL {
            assert_eq!(b.to_string().parse::<Baseline>().unwrap(), b);
            assert_eq!(serde_json::to_string(&b).unwrap(), format!("\"{b}\""));
        }
        assert_eq!(" bug2 ".parse::<Baseline>().unwrap(), Baseline::Bug2);
        let e = "astar".parse::<Baseline>().unwrap_err().to_string();
        assert!(e.contains("expert, bug2, replan"), "{e}");
    }
}
