//! Model specs on the command line: `rf`, `xgb`, `ada`, `bag`, or a vote such as `hard:rf+xgb`,
//! and `--set key=value` hyper-parameters.

use std::collections::BTreeMap;
use std::fmt;

use crate::error::{invalid, Context, Error, Result};
use lfdnav_ml::learner::LearnerKind;

/// Parses a base learner's token in a spec: one of the paper's four ([`LearnerKind::PAPER`]).
fn parse_base(token: &str) -> Result<LearnerKind> {
    let token = token.trim().to_ascii_lowercase();
    match LearnerKind::PAPER.into_iter().find(|b| b.token() == token) {
        Some(b) => Ok(b),
        None if token == "bac" => invalid!("unknown learner `bac`: the paper's BAC (bagging) is `bag` here"),
        None => invalid!("unknown learner `{token}` (expected rf, xgb, ada or bag)"),
    }
}

/// Hard or soft voting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VoteKind {
    /// Majority of predicted labels.
    Hard,
    /// Mean of class probabilities.
    Soft,
}

impl VoteKind {
    /// `hard` or `soft`.
    pub fn as_str(self) -> &'static str {
        match self {
            VoteKind::Hard => "hard",
            VoteKind::Soft => "soft",
        }
    }
}

/// A parsed model spec.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum ModelSpec {
    /// One base learner.
    Base(LearnerKind),
    /// A vote over two or more distinct base learners.
    Vote {
        /// Hard or soft.
        kind: VoteKind,
        /// Members in the order given.
        members: Vec<LearnerKind>,
    },
}

/// The paper's 11 combinations, with its names, in its Table 3 order of names.
pub const PAPER_COMBINATIONS: [(&str, &[LearnerKind]); 11] = [
    ("RF-XGB", &[LearnerKind::RandomForest, LearnerKind::GradientBoosting]),
    ("RF-ADA", &[LearnerKind::RandomForest, LearnerKind::AdaBoost]),
    ("RF-BAG", &[LearnerKind::RandomForest, LearnerKind::Bagging]),
    ("XGB-ADA", &[LearnerKind::GradientBoosting, LearnerKind::AdaBoost]),
    ("XGB-BAG", &[LearnerKind::GradientBoosting, LearnerKind::Bagging]),
    ("ADA-BAG", &[LearnerKind::AdaBoost, LearnerKind::Bagging]),
    ("RF-XGB-ADA", &[LearnerKind::RandomForest, LearnerKind::GradientBoosting, LearnerKind::AdaBoost]),
    ("RF-XGB-BAG", &[LearnerKind::RandomForest, LearnerKind::GradientBoosting, LearnerKind::Bagging]),
    ("RF-ADA-BAG", &[LearnerKind::RandomForest, LearnerKind::AdaBoost, LearnerKind::Bagging]),
    ("XGB-ADA-BAG", &[LearnerKind::GradientBoosting, LearnerKind::AdaBoost, LearnerKind::Bagging]),
    (
        "RF-ADA-BAG-XGB",
        &[
            LearnerKind::RandomForest,
            LearnerKind::AdaBoost,
            LearnerKind::Bagging,
            LearnerKind::GradientBoosting,
        ],
    ),
];

impl ModelSpec {
    /// Parses `rf`, `hard:rf+xgb`, `soft:rf+xgb+ada+bag`, ...
    pub fn parse(s: &str) -> Result<Self> {
        let s = s.trim();
        match s.split_once(':') {
            None => Ok(ModelSpec::Base(parse_base(s).context_with(|| format!("model spec `{s}`"))?)),
            Some((kind, members)) => {
                let kind = match kind.trim().to_ascii_lowercase().as_str() {
                    "hard" => VoteKind::Hard,
                    "soft" => VoteKind::Soft,
                    other => invalid!("model spec `{s}`: unknown vote `{other}` (expected hard or soft)"),
                };
                let members = members
                    .split('+')
                    .map(parse_base)
                    .collect::<Result<Vec<_>>>()
                    .context_with(|| format!("model spec `{s}`"))?;
                ModelSpec::vote(kind, members).map_err(|e| Error::Invalid(format!("model spec `{s}`: {e}")))
            }
        }
    }

    /// The vote `kind` of `members` (in their order), checked as [`ModelSpec::parse`] checks a
    /// vote's text: two or more learners, each once.
    ///
    /// ```
    /// use lfdnav::ml::learner::LearnerKind;
    /// use lfdnav::spec::{ModelSpec, VoteKind};
    /// let v = ModelSpec::vote(VoteKind::Soft, vec![LearnerKind::RandomForest, LearnerKind::GradientBoosting]).unwrap();
    /// assert_eq!(v, ModelSpec::parse("soft:rf+xgb").unwrap());
    /// assert!(ModelSpec::vote(VoteKind::Hard, vec![LearnerKind::RandomForest, LearnerKind::RandomForest]).is_err());
    /// ```
    pub fn vote(kind: VoteKind, members: Vec<LearnerKind>) -> Result<Self> {
        if members.len() < 2 {
            invalid!("a vote needs at least two learners, e.g. {}:rf+xgb", kind.as_str());
        }
        let mut sorted = members.clone();
        sorted.sort();
        sorted.dedup();
        if sorted.len() != members.len() {
            invalid!("a learner appears twice");
        }
        Ok(ModelSpec::Vote { kind, members })
    }

    /// The 26 models of the paper: 4 base learners, then the 11 combinations hard, then soft.
    pub fn paper_models() -> Vec<ModelSpec> {
        let mut v: Vec<ModelSpec> = LearnerKind::PAPER.iter().map(|&b| ModelSpec::Base(b)).collect();
        for kind in [VoteKind::Hard, VoteKind::Soft] {
            for (_, members) in PAPER_COMBINATIONS {
                v.push(ModelSpec::Vote { kind, members: members.to_vec() });
            }
        }
        v
    }

    /// The base learners this spec needs.
    pub fn members(&self) -> Vec<LearnerKind> {
        match self {
            ModelSpec::Base(b) => vec![*b],
            ModelSpec::Vote { members, .. } => members.clone(),
        }
    }

    /// `base`, `hard` or `soft` (the `kind` field of results.json).
    pub fn kind(&self) -> &'static str {
        match self {
            ModelSpec::Base(_) => "base",
            ModelSpec::Vote { kind, .. } => kind.as_str(),
        }
    }

    /// The paper's name: `RF`, ..., or a combination name such as `RF-XGB` (the paper's own
    /// spelling when the member set is one of its 11; members joined by `-` otherwise).
    pub fn name(&self) -> String {
        match self {
            ModelSpec::Base(b) => b.paper_name().to_string(),
            ModelSpec::Vote { members, .. } => {
                let mut set = members.clone();
                set.sort();
                for (name, combo) in PAPER_COMBINATIONS {
                    let mut c = combo.to_vec();
                    c.sort();
                    if c == set {
                        return name.to_string();
                    }
                }
                members.iter().map(|b| b.paper_name()).collect::<Vec<_>>().join("-")
            }
        }
    }

    /// A file-name-safe identifier: `rf`, `hard_rf+xgb`.
    pub fn file_stem(&self) -> String {
        match self {
            ModelSpec::Base(b) => b.token().to_string(),
            ModelSpec::Vote { kind, members } => format!(
                "{}_{}",
                kind.as_str(),
                members.iter().map(|b| b.token()).collect::<Vec<_>>().join("+")
            ),
        }
    }
}

impl std::str::FromStr for ModelSpec {
    type Err = crate::Error;

    /// [`ModelSpec::parse`].
    fn from_str(s: &str) -> Result<Self> {
        ModelSpec::parse(s)
    }
}

impl fmt::Display for ModelSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelSpec::Base(b) => f.write_str(b.token()),
            ModelSpec::Vote { kind, members } => write!(
                f,
                "{}:{}",
                kind.as_str(),
                members.iter().map(|b| b.token()).collect::<Vec<_>>().join("+")
            ),
        }
    }
}

/// `--set` hyper-parameters, grouped by learner: `rf.n_estimators=200` applies to the forest,
/// an unqualified `max_depth=8` to every learner of the spec.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HyperParams {
    /// `(learner or None for all, key, value)` in the order given.
    pub entries: Vec<(Option<LearnerKind>, String, String)>,
}

impl HyperParams {
    /// Parses `key=value` / `learner.key=value` strings.
    pub fn parse(sets: &[String]) -> Result<Self> {
        let mut entries = Vec::new();
        for s in sets {
            let (k, v) = s.split_once('=').ok_or_else(|| {
                Error::setting("set", format!("`{s}`: expected KEY=VALUE, e.g. rf.n_estimators=200"))
            })?;
            let (learner, key) = match k.split_once('.') {
                Some((l, key)) => {
                    let base = parse_base(l).map_err(|e| Error::setting("set", format!("`{s}`: {e}")))?;
                    (Some(base), key)
                }
                None => (None, k),
            };
            let key = key.trim();
            if key.is_empty() || v.trim().is_empty() {
                return Err(Error::setting("set", format!("`{s}`: empty key or value")));
            }
            entries.push((learner, key.to_string(), v.trim().to_string()));
        }
        Ok(HyperParams { entries })
    }

    /// The `(key, value)` pairs that apply to `base`, in order.
    pub fn for_base(&self, base: LearnerKind) -> BTreeMap<String, String> {
        self.entries
            .iter()
            .filter(|(l, _, _)| l.is_none() || *l == Some(base))
            .map(|(_, k, v)| (k.clone(), v.clone()))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_specs() {
        assert_eq!(ModelSpec::parse("rf").unwrap(), ModelSpec::Base(LearnerKind::RandomForest));
        let v = ModelSpec::parse("soft:rf+xgb+ada+bag").unwrap();
        assert_eq!(v.name(), "RF-ADA-BAG-XGB");
        assert_eq!(v.kind(), "soft");
        assert_eq!(ModelSpec::parse("hard:xgb+rf").unwrap().name(), "RF-XGB");
        for bad in ["", "svm", "hard:rf", "hard:rf+rf", "avg:rf+xgb", "hard:rf+svm"] {
            assert!(ModelSpec::parse(bad).is_err(), "{bad} should be refused");
        }
    }

    #[test]
    fn paper_has_26_models_with_distinct_names_per_kind() {
        let all = ModelSpec::paper_models();
        assert_eq!(all.len(), 26);
        let mut keys: Vec<(String, &str)> = all.iter().map(|m| (m.name(), m.kind())).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), 26);
        for m in &all {
            assert_eq!(&ModelSpec::parse(&m.to_string()).unwrap(), m);
        }
    }

    #[test]
    fn hyper_params_group_by_learner() {
        let h = HyperParams::parse(&["rf.n_estimators=50".into(), "max_depth=4".into()]).unwrap();
        assert_eq!(h.for_base(LearnerKind::RandomForest).len(), 2);
        assert_eq!(h.for_base(LearnerKind::GradientBoosting).len(), 1);
        assert!(HyperParams::parse(&["novalue".into()]).is_err());
        assert!(HyperParams::parse(&["svm.c=1".into()]).is_err());
    }
}
