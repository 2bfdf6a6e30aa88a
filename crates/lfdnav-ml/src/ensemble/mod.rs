//! Ensembles of classifiers: bagging and random forests, AdaBoost (SAMME), and voting.
//!
//! Every stochastic step draws from a seed derived from the ensemble's seed and the member's
//! index ([`derive_seed`]), so results are bit-identical for any number of rayon threads.

pub mod adaboost;
pub mod bagging;
pub mod forest;
pub mod voting;

pub use adaboost::{AdaBoostClassifier, AdaBoostParams, AdaBoostValidParams};
pub use bagging::{BaggingClassifier, BaggingParams, BaggingValidParams};
pub use forest::{RandomForestClassifier, RandomForestParams, RandomForestValidParams};
pub use voting::{finish_vote, Vote, VotingClassifier, VotingMode};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A well-mixed seed for member `index` of an ensemble seeded with `seed` (SplitMix64).
///
/// ```
/// use lfdnav_ml::ensemble::derive_seed;
/// assert_eq!(derive_seed(7, 3), derive_seed(7, 3));
/// assert_ne!(derive_seed(7, 3), derive_seed(7, 4));
/// ```
pub fn derive_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// How often each of `n` rows is drawn by a bootstrap sample of `n` draws with replacement.
///
/// ```
/// let c = lfdnav_ml::ensemble::bootstrap_counts(1000, 1);
/// assert_eq!(c.iter().sum::<u32>(), 1000);
/// ```
pub fn bootstrap_counts(n: usize, seed: u64) -> Vec<u32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut counts = vec![0u32; n];
    for _ in 0..n {
        counts[rng.random_range(0..n)] += 1;
    }
    counts
}

/// Adds `member`'s class probabilities of `row`, times `weight`, to `acc`, without allocating
/// for up to 64 classes.
#[inline]
pub(crate) fn add_proba<C: crate::Classifier + ?Sized>(
    member: &C,
    row: &[f32],
    weight: f32,
    acc: &mut [f32],
) {
    crate::classifier::with_proba_buffer(acc.len(), |buf| {
        member.predict_proba_row(row, buf);
        for (a, &p) in acc.iter_mut().zip(buf.iter()) {
            *a += weight * p;
        }
    })
}

/// Errors unless every member has the first one's feature and class counts.
pub(crate) fn check_members<C: crate::Classifier>(
    members: &[C],
) -> std::result::Result<(usize, usize), String> {
    let first = members.first().ok_or("the ensemble has no members")?;
    let (nf, nc) = (first.n_features(), first.n_classes());
    for (i, m) in members.iter().enumerate() {
        if m.n_features() != nf || m.n_classes() != nc {
            return Err(format!(
                "members[{i}] has {} features and {} classes, members[0] has {nf} and {nc}",
                m.n_features(),
                m.n_classes()
            ));
        }
    }
    Ok((nf, nc))
}

/// A JSON array of ensemble members, deserialized one member at a time straight from the input
/// (no intermediate `serde_json::Value` tree, so a large forest loads in about its own size); an
/// error names the failing member as `F::NAME[i]`.
#[derive(Debug)]
pub struct Members<M, F>(pub Vec<M>, std::marker::PhantomData<F>);

/// The field name a [`Members`] array is reported under.
pub trait MemberField {
    /// `estimators`, `members`, ...
    const NAME: &'static str;
}

/// Marks an `estimators` array.
#[derive(Debug)]
pub struct EstimatorsField;
impl MemberField for EstimatorsField {
    const NAME: &'static str = "estimators";
}

/// Marks a `members` array.
#[derive(Debug)]
pub struct MembersField;
impl MemberField for MembersField {
    const NAME: &'static str = "members";
}

impl<'de, M: serde::Deserialize<'de>, F: MemberField> serde::Deserialize<'de> for Members<M, F> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Seq<M, F>(std::marker::PhantomData<(M, F)>);
        impl<'de, M: serde::Deserialize<'de>, F: MemberField> serde::de::Visitor<'de> for Seq<M, F> {
            type Value = Members<M, F>;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "an array of {}", F::NAME)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
                loop {
                    match seq.next_element::<M>() {
                        Ok(Some(m)) => out.push(m),
                        Ok(None) => return Ok(Members(out, std::marker::PhantomData)),
                        Err(e) => {
                            return Err(serde::de::Error::custom(format_args!(
                                "{}[{}]: {e}",
                                F::NAME,
                                out.len()
                            )))
                        }
                    }
                }
            }
        }
        d.deserialize_seq(Seq(std::marker::PhantomData))
    }
}
