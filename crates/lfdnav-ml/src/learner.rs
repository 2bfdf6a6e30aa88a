//! Learners by name with string-keyed hyper-parameters: the one place that turns
//! `("rf", {"n_estimators": "200"})` into checked parameters and a fitted [`Model`].
//!
//! Front ends (the `lfdnav` command's `--set key=value`, Python's `set_params`) use this instead
//! of knowing every builder. Unknown keys and unparsable values are
//! [`MlError::InvalidParam`] naming the key.

use std::collections::BTreeMap;
use std::str::FromStr;

use crate::boost::GradientBoostingParams;
use crate::classifier::Fit;
use crate::dataset::Dataset;
use crate::ensemble::{AdaBoostParams, BaggingParams, RandomForestParams};
use crate::error::{MlError, Result};
use crate::persist::Model;
use crate::tree::{Criterion, DecisionTreeParams, MaxFeatures};

/// A learner by name: the paper's four base learners ([`LearnerKind::PAPER`]) and a single tree.
///
/// The one list of learners: the model specs of `lfdnav` (`rf`, `hard:rf+xgb`) name the paper's
/// four, and Python's estimators and `--set` keys all five. The discriminants are fixed (the
/// paper's four first, in its Table 2 order) because a base learner's seed derives from them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LearnerKind {
    /// A random forest (`rf`, the paper's RF).
    RandomForest = 0,
    /// Native histogram gradient boosting with second-order splits (`xgb`, the paper's XGB; not
    /// a model trained by XGBoost itself, which [`crate::xgboost`] loads).
    GradientBoosting = 1,
    /// AdaBoost SAMME over shallow trees (`ada`, the paper's ADA).
    AdaBoost = 2,
    /// Bagging of full trees (`bag`, the paper's BAG, its "BAC").
    Bagging = 3,
    /// A CART decision tree (`tree`; not one of the paper's learners).
    DecisionTree = 4,
}

impl LearnerKind {
    /// Every kind, in the order their tokens are listed: `tree`, `rf`, `ada`, `bag`, `xgb`.
    pub const ALL: [LearnerKind; 5] = [
        LearnerKind::DecisionTree,
        LearnerKind::RandomForest,
        LearnerKind::AdaBoost,
        LearnerKind::Bagging,
        LearnerKind::GradientBoosting,
    ];

    /// The paper's four base learners, in its Table 2 order of names RF, XGB, ADA, BAG.
    pub const PAPER: [LearnerKind; 4] = [
        LearnerKind::RandomForest,
        LearnerKind::GradientBoosting,
        LearnerKind::AdaBoost,
        LearnerKind::Bagging,
    ];

    /// The short name: `tree`, `rf`, `ada`, `bag`, `xgb`.
    ///
    /// ```
    /// use lfdnav_ml::learner::LearnerKind;
    /// assert_eq!(LearnerKind::GradientBoosting.token(), "xgb");
    /// assert_eq!("RF".parse::<LearnerKind>().unwrap(), LearnerKind::RandomForest);
    /// ```
    pub fn token(self) -> &'static str {
        match self {
            LearnerKind::DecisionTree => "tree",
            LearnerKind::RandomForest => "rf",
            LearnerKind::AdaBoost => "ada",
            LearnerKind::Bagging => "bag",
            LearnerKind::GradientBoosting => "xgb",
        }
    }

    /// The name in the paper's tables: `RF`, `XGB`, `ADA`, `BAG` (and `TREE` for the tree, which
    /// the paper does not use).
    pub fn paper_name(self) -> &'static str {
        match self {
            LearnerKind::DecisionTree => "TREE",
            LearnerKind::RandomForest => "RF",
            LearnerKind::AdaBoost => "ADA",
            LearnerKind::Bagging => "BAG",
            LearnerKind::GradientBoosting => "XGB",
        }
    }

    /// The hyper-parameters this learner takes, with their defaults as strings (scikit-learn's
    /// defaults for the trees, XGBoost's for boosting).
    ///
    /// ```
    /// use lfdnav_ml::learner::LearnerKind;
    /// let d = LearnerKind::RandomForest.defaults();
    /// assert_eq!(d["n_estimators"], "100");
    /// assert_eq!(d["max_features"], "sqrt");
    /// ```
    pub fn defaults(self) -> BTreeMap<&'static str, String> {
        let tree = |max_depth: &str, max_features: &str| {
            BTreeMap::from([
                ("criterion", "gini".to_string()),
                ("max_depth", max_depth.to_string()),
                ("min_samples_split", "2".to_string()),
                ("min_samples_leaf", "1".to_string()),
                ("max_features", max_features.to_string()),
                ("max_bins", "256".to_string()),
            ])
        };
        match self {
            LearnerKind::DecisionTree => tree("none", "all"),
            LearnerKind::RandomForest => {
                let mut m = tree("none", "sqrt");
                m.insert("n_estimators", "100".into());
                m.insert("bootstrap", "true".into());
                m
            }
            LearnerKind::AdaBoost => {
                let mut m = tree("1", "all");
                m.insert("n_estimators", "50".into());
                m.insert("learning_rate", "1".into());
                m
            }
            LearnerKind::Bagging => {
                let mut m = tree("none", "all");
                m.insert("n_estimators", "10".into());
                m.insert("bootstrap", "true".into());
                m
            }
            LearnerKind::GradientBoosting => {
                let d = GradientBoostingParams::default();
                BTreeMap::from([
                    ("n_estimators", d.n_rounds.to_string()),
                    ("learning_rate", d.learning_rate.to_string()),
                    ("max_depth", d.max_depth.to_string()),
                    ("lambda", d.lambda.to_string()),
                    ("gamma", d.gamma.to_string()),
                    ("min_child_weight", d.min_child_weight.to_string()),
                    ("subsample", d.subsample.to_string()),
                    ("colsample_bytree", d.colsample_bytree.to_string()),
                    ("max_bins", d.max_bins.to_string()),
                    ("base_score", d.base_score.to_string()),
                ])
            }
        }
    }
}

impl FromStr for LearnerKind {
    type Err = MlError;
    fn from_str(s: &str) -> Result<Self> {
        LearnerKind::ALL.into_iter().find(|k| k.token() == s.trim().to_ascii_lowercase()).ok_or_else(|| {
            MlError::InvalidParam {
                name: "learner".into(),
                message: format!("unknown learner `{s}` (expected tree, rf, ada, bag or xgb)"),
            }
        })
    }
}

fn bad(key: &str, value: &str, what: &str) -> MlError {
    MlError::InvalidParam { name: key.into(), message: format!("`{value}` is not {what}") }
}

fn num<T: FromStr>(key: &str, value: &str, what: &str) -> Result<T> {
    value.trim().parse().map_err(|_| bad(key, value, what))
}

fn flag(key: &str, value: &str) -> Result<bool> {
    match value.trim().to_ascii_lowercase().as_str() {
        "true" | "1" | "yes" => Ok(true),
        "false" | "0" | "no" => Ok(false),
        _ => Err(bad(key, value, "a boolean (true/false)")),
    }
}

fn depth(key: &str, value: &str) -> Result<Option<usize>> {
    match value.trim().to_ascii_lowercase().as_str() {
        "none" | "null" | "" => Ok(None),
        v => num(key, v, "a depth (a whole number or none)").map(Some),
    }
}

fn max_features(key: &str, value: &str) -> Result<MaxFeatures> {
    let v = value.trim().to_ascii_lowercase();
    Ok(match v.as_str() {
        "all" | "none" | "null" => MaxFeatures::All,
        "sqrt" => MaxFeatures::Sqrt,
        "log2" => MaxFeatures::Log2,
        _ if v.contains('.') => {
            MaxFeatures::Fraction(num(key, &v, "all, sqrt, log2, a count or a fraction")?)
        }
        _ => MaxFeatures::Count(num(key, &v, "all, sqrt, log2, a count or a fraction")?),
    })
}

fn criterion(key: &str, value: &str) -> Result<Criterion> {
    match value.trim().to_ascii_lowercase().as_str() {
        "gini" => Ok(Criterion::Gini),
        "entropy" | "log_loss" => Ok(Criterion::Entropy),
        _ => Err(bad(key, value, "gini or entropy")),
    }
}

/// Applies one tree key; `Ok(false)` when the key is not a tree key.
fn tree_key(t: &mut DecisionTreeParams, key: &str, value: &str) -> Result<bool> {
    let v = t.clone();
    *t = match key {
        "criterion" => v.criterion(criterion(key, value)?),
        "max_depth" => v.max_depth(depth(key, value)?),
        "min_samples_split" => v.min_samples_split(num(key, value, "a whole number")?),
        "min_samples_leaf" => v.min_samples_leaf(num(key, value, "a whole number")?),
        "max_features" => v.max_features(max_features(key, value)?),
        "max_bins" => v.max_bins(num(key, value, "a whole number")?),
        _ => return Ok(false),
    };
    Ok(true)
}

fn unknown(kind: LearnerKind, key: &str) -> MlError {
    let known: Vec<&str> = kind.defaults().into_keys().collect();
    let hint = closest(key, &known).map(|k| format!("did you mean `{k}`? ")).unwrap_or_default();
    MlError::InvalidParam {
        name: key.into(),
        message: format!(
            "`{}` takes no parameter `{key}` ({hint}it takes: {})",
            kind.token(),
            known.join(", ")
        ),
    }
}

/// The name of `known` closest to `key` by edit distance, when it is close enough to be a typo:
/// at most 2 edits, and at most a third of the key's length (the "did you mean" of an unknown
/// hyper-parameter).
///
/// ```
/// use lfdnav_ml::learner::closest;
/// assert_eq!(closest("n_estimator", &["max_depth", "n_estimators"]), Some("n_estimators"));
/// assert_eq!(closest("colour", &["max_depth", "n_estimators"]), None);
/// ```
pub fn closest<'a>(key: &str, known: &[&'a str]) -> Option<&'a str> {
    let limit = 2.min(key.chars().count().div_ceil(3));
    known.iter().map(|k| (edit_distance(key, k), *k)).filter(|&(d, _)| d <= limit).min().map(|(_, k)| k)
}

/// Levenshtein distance between `a` and `b` (insertions, deletions, substitutions of characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (diagonal + usize::from(ca != cb)).min(row[j] + 1).min(row[j + 1] + 1);
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// Fits learner `kind` with hyper-parameters `params` (missing keys keep their defaults) and
/// `seed`, returning the fitted model. Errors: an unknown key, an unparsable or out-of-range value
/// (from the learner's own `check()`), or bad data.
///
/// ```
/// use std::collections::BTreeMap;
/// use lfdnav_ml::{learner::{fit_learner, LearnerKind}, Classifier, Dataset};
/// let d = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![0, 0, 1, 1], 2).unwrap();
/// let params = BTreeMap::from([("n_estimators".to_string(), "5".to_string())]);
/// let m = fit_learner(LearnerKind::RandomForest, &params, 7, &d).unwrap();
/// assert_eq!(m.n_classes(), 2);
/// let bad = BTreeMap::from([("n_trees".to_string(), "5".to_string())]);
/// assert!(fit_learner(LearnerKind::RandomForest, &bad, 7, &d).unwrap_err().to_string().contains("n_trees"));
/// ```
pub fn fit_learner(
    kind: LearnerKind,
    params: &BTreeMap<String, String>,
    seed: u64,
    data: &Dataset,
) -> Result<Model> {
    match kind {
        LearnerKind::DecisionTree => {
            let mut t = DecisionTreeParams::default();
            for (k, v) in params {
                if !tree_key(&mut t, k, v)? {
                    return Err(unknown(kind, k));
                }
            }
            Ok(t.seed(seed).check()?.fit(data)?.into())
        }
        LearnerKind::RandomForest => {
            let mut tree = DecisionTreeParams::default().max_features(MaxFeatures::Sqrt);
            let mut rf = RandomForestParams::default();
            for (k, v) in params {
                if tree_key(&mut tree, k, v)? {
                    continue;
                }
                rf = match k.as_str() {
                    "n_estimators" => rf.n_estimators(num(k, v, "a whole number")?),
                    "bootstrap" => rf.bootstrap(flag(k, v)?),
                    _ => return Err(unknown(kind, k)),
                };
            }
            let tp = tree.check()?;
            let rf = rf
                .criterion(tp.criterion())
                .max_depth(tp.max_depth())
                .min_samples_split(tp.min_samples_split())
                .min_samples_leaf(tp.min_samples_leaf())
                .max_features(tp.max_features())
                .max_bins(tp.max_bins())
                .seed(seed);
            Ok(rf.check()?.fit(data)?.into())
        }
        LearnerKind::AdaBoost | LearnerKind::Bagging => {
            let mut tree = DecisionTreeParams::default();
            if kind == LearnerKind::AdaBoost {
                tree = tree.max_depth(Some(1));
            }
            let mut n_estimators = None;
            let mut extra = None;
            for (k, v) in params {
                if tree_key(&mut tree, k, v)? {
                    continue;
                }
                match (kind, k.as_str()) {
                    (_, "n_estimators") => n_estimators = Some(num::<usize>(k, v, "a whole number")?),
                    (LearnerKind::AdaBoost, "learning_rate") => {
                        extra = Some(num::<f64>(k, v, "a number")?);
                    }
                    (LearnerKind::Bagging, "bootstrap") => extra = Some(f64::from(u8::from(flag(k, v)?))),
                    _ => return Err(unknown(kind, k)),
                }
            }
            let base = tree.check()?;
            if kind == LearnerKind::AdaBoost {
                let mut p = AdaBoostParams::new(base).seed(seed);
                if let Some(n) = n_estimators {
                    p = p.n_estimators(n);
                }
                if let Some(lr) = extra {
                    p = p.learning_rate(lr);
                }
                Ok(p.check()?.fit(data)?.into())
            } else {
                let mut p = BaggingParams::new(base).seed(seed);
                if let Some(n) = n_estimators {
                    p = p.n_estimators(n);
                }
                if let Some(b) = extra {
                    p = p.bootstrap(b != 0.0);
                }
                Ok(p.check()?.fit(data)?.into())
            }
        }
        LearnerKind::GradientBoosting => {
            let mut p = GradientBoostingParams { seed, ..Default::default() };
            for (k, v) in params {
                match k.as_str() {
                    "n_estimators" | "n_rounds" => p.n_rounds = num(k, v, "a whole number")?,
                    "learning_rate" | "eta" => p.learning_rate = num(k, v, "a number")?,
                    "max_depth" => p.max_depth = num(k, v, "a whole number")?,
                    "lambda" | "reg_lambda" => p.lambda = num(k, v, "a number")?,
                    "gamma" | "min_split_loss" => p.gamma = num(k, v, "a number")?,
                    "min_child_weight" => p.min_child_weight = num(k, v, "a number")?,
                    "subsample" => p.subsample = num(k, v, "a number")?,
                    "colsample_bytree" => p.colsample_bytree = num(k, v, "a number")?,
                    "max_bins" => p.max_bins = num(k, v, "a whole number")?,
                    "base_score" => p.base_score = num(k, v, "a number")?,
                    _ => return Err(unknown(kind, k)),
                }
            }
            Ok(p.check()?.fit(data)?.into())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Classifier;

    fn data() -> Dataset {
        let x: Vec<f32> = (0..200).flat_map(|i| [i as f32, (i % 7) as f32]).collect();
        let y: Vec<u32> = (0..200).map(|i| u32::from(i >= 100) + u32::from(i % 7 == 0)).collect();
        Dataset::new(x, 2, y, 3).unwrap()
    }

    #[test]
    fn every_default_is_accepted_back() {
        let d = data();
        for kind in LearnerKind::ALL {
            let params: BTreeMap<String, String> =
                kind.defaults().into_iter().map(|(k, v)| (k.to_string(), v)).collect();
            let m = fit_learner(kind, &params, 1, &d).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
            assert_eq!((m.n_features(), m.n_classes()), (2, 3));
        }
    }

    #[test]
    fn bad_values_name_the_key() {
        let d = data();
        for (kind, k, v) in [
            (LearnerKind::RandomForest, "n_estimators", "many"),
            (LearnerKind::RandomForest, "n_estimators", "0"),
            (LearnerKind::AdaBoost, "learning_rate", "-1"),
            (LearnerKind::GradientBoosting, "subsample", "2"),
            (LearnerKind::Bagging, "learning_rate", "0.1"),
            (LearnerKind::DecisionTree, "criterion", "mse"),
        ] {
            let p = BTreeMap::from([(k.to_string(), v.to_string())]);
            let e = fit_learner(kind, &p, 0, &d).unwrap_err().to_string();
            assert!(e.contains(k), "{kind:?} {k}={v}: {e}");
        }
    }

    #[test]
    fn an_unknown_key_suggests_the_closest_known_one() {
        let d = data();
        let fit = |kind, k: &str| {
            let p = BTreeMap::from([(k.to_string(), "10".to_string())]);
            fit_learner(kind, &p, 0, &d).unwrap_err().to_string()
        };
        let e = fit(LearnerKind::RandomForest, "n_estimator");
        assert!(e.contains("did you mean `n_estimators`?"), "{e}");
        let e = fit(LearnerKind::GradientBoosting, "max_dept");
        assert!(e.contains("did you mean `max_depth`?"), "{e}");
        // Nothing near: the list of keys alone.
        let e = fit(LearnerKind::RandomForest, "colour");
        assert!(!e.contains("did you mean") && e.contains("it takes: "), "{e}");
        assert_eq!(super::edit_distance("kitten", "sitting"), 3);
        assert_eq!(super::closest("ab", &["abc", "xyz"]), Some("abc"));
        assert_eq!(super::closest("a", &["xyz"]), None);
    }

    #[test]
    fn params_change_the_model() {
        let d = data();
        let small = BTreeMap::from([("n_estimators".to_string(), "3".to_string())]);
        let a = fit_learner(LearnerKind::GradientBoosting, &small, 0, &d).unwrap();
        let b = fit_learner(LearnerKind::GradientBoosting, &BTreeMap::new(), 0, &d).unwrap();
        assert_ne!(a, b);
    }
}
