//! Voting over fitted classifiers. (The paper's learners and its 11 combinations are named in the facade, `lfdnav::spec`.)
//!
//! - **Hard**: every member votes for its predicted class (with its weight); the class with the
//!   most votes wins, ties going to the lowest class index (scikit-learn's `argmax(bincount)`).
//!   `predict_proba` returns the (weighted) **vote fractions**.
//! - **Soft**: the weighted mean of the members' class probabilities; arg-max, ties to the
//!   lowest index.

use serde::{Deserialize, Serialize};

use super::check_members;
use crate::classifier::{with_proba_buffer, Classifier};
use crate::error::{MlError, Result};

/// Hard (majority of labels) or soft (mean of probabilities) voting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VotingMode {
    /// Majority of predicted labels.
    Hard,
    /// Mean of class probabilities.
    Soft,
}

/// A voting ensemble over fitted members `C` (`Box<dyn Classifier>` by default).
///
/// ```
/// use lfdnav_ml::{ensemble::{VotingClassifier, VotingMode}, tree::DecisionTreeParams};
/// use lfdnav_ml::{synth, Classifier, Fit};
/// let d = synth::blobs(200, 2, 2, 3.0, 1);
/// let members: Vec<Box<dyn Classifier>> = (1..4)
///     .map(|depth| {
///         let t = DecisionTreeParams::default().max_depth(Some(depth)).check().unwrap().fit(&d).unwrap();
///         Box::new(t) as Box<dyn Classifier>
///     })
///     .collect();
/// let vote = VotingClassifier::new(members, VotingMode::Hard, None).unwrap();
/// let mut p = [0f32; 2];
/// vote.predict_proba_row(d.features().row(0), &mut p);
/// assert!(p.iter().all(|&f| [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].iter().any(|v| (f - v).abs() < 1e-6)));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "VotingIn<C>", into = "VotingRepr<C>")]
#[serde(bound(
    serialize = "C: Serialize + Clone",
    deserialize = "C: serde::de::DeserializeOwned + Classifier"
))]
pub struct VotingClassifier<C = Box<dyn Classifier>> {
    members: Vec<C>,
    mode: VotingMode,
    weights: Vec<f32>,
    n_features: usize,
    n_classes: usize,
}

/// What [`VotingClassifier`] deserializes from (members parsed one by one, for error places).
#[derive(Deserialize)]
pub struct VotingIn<C> {
    mode: VotingMode,
    weights: Option<Vec<f32>>,
    members: super::Members<C, super::MembersField>,
}

impl<C: serde::de::DeserializeOwned + Classifier> TryFrom<VotingIn<C>> for VotingClassifier<C> {
    type Error = String;
    fn try_from(r: VotingIn<C>) -> std::result::Result<Self, String> {
        VotingRepr { mode: r.mode, weights: r.weights, members: r.members.0 }.try_into()
    }
}

/// Serialized form of [`VotingClassifier`].
#[derive(Serialize)]
pub struct VotingRepr<C> {
    mode: VotingMode,
    weights: Option<Vec<f32>>,
    members: Vec<C>,
}

impl<C: Clone> From<VotingClassifier<C>> for VotingRepr<C> {
    fn from(v: VotingClassifier<C>) -> Self {
        VotingRepr { mode: v.mode, weights: Some(v.weights), members: v.members }
    }
}

impl<C: Classifier> TryFrom<VotingRepr<C>> for VotingClassifier<C> {
    type Error = String;
    fn try_from(r: VotingRepr<C>) -> std::result::Result<Self, String> {
        let (n_features, n_classes) = check_members(&r.members)?;
        let weights = r.weights.unwrap_or_else(|| vec![1.0; r.members.len()]);
        if weights.len() != r.members.len() {
            return Err(format!("{} weights for {} members", weights.len(), r.members.len()));
        }
        if let Some(i) = weights.iter().position(|w| !w.is_finite() || *w < 0.0) {
            return Err(format!("weights[{i}]: must be finite and >= 0"));
        }
        if !weights.iter().any(|&w| w > 0.0) {
            return Err("all voting weights are zero".into());
        }
        Ok(VotingClassifier { members: r.members, mode: r.mode, weights, n_features, n_classes })
    }
}

/// One member's say in a vote on one row: its predicted class (hard voting) or its class
/// probabilities (soft voting).
///
/// [`VotingClassifier`] combines its members with [`Vote::add_to`] and [`finish_vote`]; callers
/// that already hold the members' outputs (for example, predictions cached for many ensembles
/// over the same members) combine them with the same two functions and get the same answer.
///
/// ```
/// use lfdnav_ml::ensemble::{finish_vote, Vote};
/// let mut acc = [0f32; 3];
/// Vote::Label(2).add_to(1.0, &mut acc);
/// Vote::Label(0).add_to(1.0, &mut acc);
/// finish_vote(&mut acc, 2.0);
/// assert_eq!(acc, [0.5, 0.0, 0.5]); // a tie: `argmax` picks class 0, as scikit-learn does
/// let mut acc = [0f32; 3];
/// Vote::Proba(&[0.2, 0.3, 0.5]).add_to(1.0, &mut acc);
/// Vote::Proba(&[0.6, 0.3, 0.1]).add_to(1.0, &mut acc);
/// finish_vote(&mut acc, 2.0);
/// assert_eq!(lfdnav_ml::classifier::argmax(&acc), 0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Vote<'a> {
    /// A hard vote for one class.
    Label(usize),
    /// A soft vote: one probability per class.
    Proba(&'a [f32]),
}

impl Vote<'_> {
    /// Adds this vote, times `weight`, to the running sums `acc` (one per class): `weight` to the
    /// voted class, or `weight · p` to every class. A label outside `acc` panics, like indexing.
    #[inline]
    pub fn add_to(self, weight: f32, acc: &mut [f32]) {
        match self {
            Vote::Label(class) => acc[class] += weight,
            Vote::Proba(p) => {
                for (a, &q) in acc.iter_mut().zip(p) {
                    *a += weight * q;
                }
            }
        }
    }
}

/// Turns the sums of [`Vote::add_to`] into vote fractions (hard) or mean probabilities (soft):
/// divides every entry by `total_weight`, the sum of the members' weights.
#[inline]
pub fn finish_vote(acc: &mut [f32], total_weight: f32) {
    acc.iter_mut().for_each(|a| *a /= total_weight);
}

impl<C: Classifier> VotingClassifier<C> {
    /// A voting ensemble; `weights` (one per member, >= 0, not all 0) default to 1 each.
    /// Errors: no members, members disagreeing on feature or class counts, bad weights.
    pub fn new(members: Vec<C>, mode: VotingMode, weights: Option<Vec<f32>>) -> Result<Self> {
        VotingRepr { mode, weights, members }.try_into().map_err(MlError::InvalidData)
    }
    /// The members.
    pub fn members(&self) -> &[C] {
        &self.members
    }
    /// Hard or soft.
    pub fn mode(&self) -> VotingMode {
        self.mode
    }
    /// The members' weights, one per member (1 each unless given).
    pub fn weights(&self) -> &[f32] {
        &self.weights
    }
}

impl<C: Classifier> Classifier for VotingClassifier<C> {
    fn n_features(&self) -> usize {
        self.n_features
    }
    fn n_classes(&self) -> usize {
        self.n_classes
    }
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for (m, &w) in self.members.iter().zip(&self.weights) {
            match self.mode {
                VotingMode::Hard => Vote::Label(m.predict_row(row)).add_to(w, out),
                VotingMode::Soft => with_proba_buffer(out.len(), |p| {
                    m.predict_proba_row(row, p);
                    Vote::Proba(p).add_to(w, out);
                }),
            }
        }
        finish_vote(out, self.weights.iter().sum());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A classifier that always returns fixed probabilities.
    struct Fixed(Vec<f32>);
    impl Classifier for Fixed {
        fn n_features(&self) -> usize {
            1
        }
        fn n_classes(&self) -> usize {
            self.0.len()
        }
        fn predict_proba_row(&self, _: &[f32], out: &mut [f32]) {
            out.copy_from_slice(&self.0);
        }
    }

    fn boxed(p: &[f32]) -> Box<dyn Classifier> {
        Box::new(Fixed(p.to_vec()))
    }

    #[test]
    fn hard_vote_ties_go_to_the_lowest_class() {
        let v = VotingClassifier::new(
            vec![boxed(&[0.0, 0.0, 1.0]), boxed(&[0.0, 1.0, 0.0])],
            VotingMode::Hard,
            None,
        )
        .unwrap();
        assert_eq!(v.predict_row(&[0.0]), 1);
        let mut p = [0f32; 3];
        v.predict_proba_row(&[0.0], &mut p);
        assert_eq!(p, [0.0, 0.5, 0.5]);
        // A weight breaks the tie.
        let w = VotingClassifier::new(
            vec![boxed(&[0.0, 0.0, 1.0]), boxed(&[0.0, 1.0, 0.0])],
            VotingMode::Hard,
            Some(vec![2.0, 1.0]),
        )
        .unwrap();
        assert_eq!(w.predict_row(&[0.0]), 2);
    }

    #[test]
    fn hard_and_soft_can_disagree() {
        let members = || vec![boxed(&[0.6, 0.4]), boxed(&[0.6, 0.4]), boxed(&[0.0, 1.0])];
        let hard = VotingClassifier::new(members(), VotingMode::Hard, None).unwrap();
        let soft = VotingClassifier::new(members(), VotingMode::Soft, None).unwrap();
        assert_eq!(hard.predict_row(&[0.0]), 0);
        assert_eq!(soft.predict_row(&[0.0]), 1);
        let mut p = [0f32; 2];
        soft.predict_proba_row(&[0.0], &mut p);
        assert!((p[0] - 0.4).abs() < 1e-6 && (p[1] - 0.6).abs() < 1e-6);
    }

    #[test]
    fn bad_members_and_weights_are_errors() {
        assert!(VotingClassifier::<Box<dyn Classifier>>::new(vec![], VotingMode::Soft, None).is_err());
        assert!(VotingClassifier::new(
            vec![boxed(&[1.0, 0.0]), boxed(&[1.0, 0.0, 0.0])],
            VotingMode::Soft,
            None
        )
        .is_err());
        assert!(VotingClassifier::new(vec![boxed(&[1.0, 0.0])], VotingMode::Soft, Some(vec![-1.0])).is_err());
        assert!(
            VotingClassifier::new(vec![boxed(&[1.0, 0.0])], VotingMode::Soft, Some(vec![1.0, 1.0])).is_err()
        );
    }
}

#[cfg(test)]
mod fitted_tests {
    use super::*;
    use crate::ensemble::{AdaBoostParams, BaggingParams, RandomForestParams};
    use crate::{synth, Fit};

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(8))]
        /// Every fitted ensemble, and hard and soft votes over them, give probabilities that sum
        /// to 1 on arbitrary rows.
        #[test]
        fn probabilities_sum_to_one(seed in 0u64..500, row in proptest::collection::vec(-8f32..8.0, 3)) {
            let d = synth::blobs(150, 3, 3, 2.0, seed);
            let members: Vec<Box<dyn Classifier>> = vec![
                Box::new(RandomForestParams::default().n_estimators(4).seed(seed).check().unwrap().fit(&d).unwrap()),
                Box::new(AdaBoostParams::stumps().n_estimators(6).check().unwrap().fit(&d).unwrap()),
                Box::new(BaggingParams::trees().n_estimators(3).seed(seed).check().unwrap().fit(&d).unwrap()),
            ];
            let mut p = [0f32; 3];
            for m in &members {
                m.predict_proba_row(&row, &mut p);
                proptest::prop_assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5, "{:?}", p);
            }
            for mode in [VotingMode::Hard, VotingMode::Soft] {
                let v = VotingClassifier::new(
                    members.iter().collect::<Vec<_>>(),
                    mode,
                    None,
                ).unwrap();
                v.predict_proba_row(&row, &mut p);
                proptest::prop_assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5, "{:?}", p);
                proptest::prop_assert_eq!(v.predict_row(&row), crate::classifier::argmax(&p));
            }
        }
    }
}
