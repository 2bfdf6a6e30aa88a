//! The object-safe [`Classifier`] trait every fitted model implements, and [`Fit`] for
//! checked hyper-parameters.

use crate::dataset::{Dataset, FeaturesView};
use crate::error::{MlError, Result};

/// Checked hyper-parameters that can be fitted to a [`Dataset`].
pub trait Fit {
    /// The fitted model.
    type Model;
    /// Fits a model; errors propagate from every base learner.
    fn fit(&self, data: &Dataset) -> Result<Self::Model>;
}

/// A fitted multi-class classifier over `n_features` `f32` features and classes `0..n_classes`.
///
/// Object-safe, so that voting can hold `Box<dyn Classifier>`. The single-row methods do not
/// allocate; the batch methods run over rows in parallel (rayon) and give the same results for
/// any thread count.
pub trait Classifier: Send + Sync {
    /// Number of input features.
    fn n_features(&self) -> usize;

    /// Number of classes.
    fn n_classes(&self) -> usize;

    /// Class probabilities of one row into `out` (length `n_classes`); they sum to 1.
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]);

    /// The predicted class of one row: by default the arg-max of the probabilities (ties to the
    /// lowest class index). Allocates only for more than 64 classes.
    fn predict_row(&self, row: &[f32]) -> usize {
        with_proba_buffer(self.n_classes(), |buf| {
            self.predict_proba_row(row, buf);
            argmax(buf)
        })
    }

    /// Predicted classes of every row.
    fn predict(&self, x: FeaturesView<'_>) -> Result<Vec<usize>> {
        check_width(self.n_features(), x)?;
        use rayon::prelude::*;
        Ok((0..x.n_rows()).into_par_iter().map(|i| self.predict_row(x.row(i))).collect())
    }

    /// Class probabilities of every row, row-major (`n_rows × n_classes`).
    fn predict_proba(&self, x: FeaturesView<'_>) -> Result<Vec<f32>> {
        check_width(self.n_features(), x)?;
        use rayon::prelude::*;
        let k = self.n_classes();
        let mut out = vec![0f32; x.n_rows() * k];
        out.par_chunks_mut(k.max(1)).enumerate().for_each(|(i, o)| self.predict_proba_row(x.row(i), o));
        Ok(out)
    }
}

/// Runs `f` on a zeroed scratch buffer of `k` probabilities: on the stack for up to 64 classes
/// (so single-row prediction does not allocate), on the heap beyond.
#[inline]
pub(crate) fn with_proba_buffer<R>(k: usize, f: impl FnOnce(&mut [f32]) -> R) -> R {
    if k <= 64 {
        let mut stack = [0f32; 64];
        f(&mut stack[..k])
    } else {
        f(&mut vec![0f32; k])
    }
}

/// Errors unless `x` has `n_features` columns.
pub fn check_width(n_features: usize, x: FeaturesView<'_>) -> Result<()> {
    if x.n_features() != n_features {
        return Err(MlError::InvalidData(format!(
            "the model expects {n_features} features, the data has {}",
            x.n_features()
        )));
    }
    Ok(())
}

/// Index of the largest value; ties go to the lowest index (scikit-learn's rule).
///
/// ```
/// assert_eq!(lfdnav_ml::classifier::argmax(&[0.2, 0.4, 0.4]), 1);
/// ```
pub fn argmax(values: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        if v > values[best] {
            best = i;
        }
    }
    best
}

/// A learner that fits on per-row weights over data prepared once: the seam that bagging, random
/// forests and AdaBoost are generic over.
///
/// `prepare` does the per-data-set work (binning features, for trees) a single time; every
/// `fit_weighted` then reuses it with other weights (bootstrap counts, boosting weights; 0 means
/// "row absent") and a seed of its own.
pub trait WeightedFit: Fit {
    /// What `prepare` computes once per data set.
    type Prepared: Send + Sync;
    /// Per-data-set work shared by every weighted fit.
    fn prepare(&self, data: &Dataset) -> Result<Self::Prepared>;
    /// Fits on `data` with `weights` (one per row, finite, >= 0, not all 0; they replace the data
    /// set's own weights) and `seed` in place of the parameters' seed.
    fn fit_weighted(
        &self,
        prepared: &Self::Prepared,
        data: &Dataset,
        weights: &[f32],
        seed: u64,
    ) -> Result<Self::Model>;
}

impl<C: Classifier + ?Sized> Classifier for Box<C> {
    fn n_features(&self) -> usize {
        (**self).n_features()
    }
    fn n_classes(&self) -> usize {
        (**self).n_classes()
    }
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        (**self).predict_proba_row(row, out)
    }
    fn predict_row(&self, row: &[f32]) -> usize {
        (**self).predict_row(row)
    }
    fn predict(&self, x: FeaturesView<'_>) -> Result<Vec<usize>> {
        (**self).predict(x)
    }
    fn predict_proba(&self, x: FeaturesView<'_>) -> Result<Vec<f32>> {
        (**self).predict_proba(x)
    }
}

impl<C: Classifier + ?Sized> Classifier for &C {
    fn n_features(&self) -> usize {
        (**self).n_features()
    }
    fn n_classes(&self) -> usize {
        (**self).n_classes()
    }
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        (**self).predict_proba_row(row, out)
    }
    fn predict_row(&self, row: &[f32]) -> usize {
        (**self).predict_row(row)
    }
    fn predict(&self, x: FeaturesView<'_>) -> Result<Vec<usize>> {
        (**self).predict(x)
    }
    fn predict_proba(&self, x: FeaturesView<'_>) -> Result<Vec<f32>> {
        (**self).predict_proba(x)
    }
}

/// Checks a weight vector given to [`WeightedFit::fit_weighted`].
pub fn check_weights(weights: &[f32], n_rows: usize) -> Result<()> {
    if weights.len() != n_rows {
        return Err(MlError::InvalidData(format!("{} weights for {n_rows} rows", weights.len())));
    }
    if let Some(i) = weights.iter().position(|w| !w.is_finite() || *w < 0.0) {
        return Err(MlError::InvalidData(format!("row {i}: weight {} is not finite and >= 0", weights[i])));
    }
    if !weights.iter().any(|&w| w > 0.0) {
        return Err(MlError::InvalidData("all sample weights are zero".into()));
    }
    Ok(())
}

/// Adapts any [`Fit`] to [`WeightedFit`], so that bagging and AdaBoost can wrap it: each
/// weighted fit copies the rows of positive weight with their weights attached and fits on them.
/// The per-member seed is not passed on (the base learner keeps its own seed); learners with a
/// native `WeightedFit` (trees) avoid the copy and use the seed.
///
/// ```
/// use lfdnav_ml::classifier::Reweighted;
/// use lfdnav_ml::ensemble::{AdaBoostParams, BaggingParams};
/// use lfdnav_ml::{synth, Classifier, Fit};
/// let d = synth::blobs(300, 2, 3, 3.0, 2);
/// let ada = AdaBoostParams::stumps().n_estimators(5).check().unwrap();
/// let bag = BaggingParams::new(Reweighted(ada)).n_estimators(3).check().unwrap().fit(&d).unwrap();
/// assert_eq!(bag.estimators().len(), 3);
/// assert_eq!(bag.n_classes(), 3);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Reweighted<P>(pub P);

impl<P: Fit> Fit for Reweighted<P> {
    type Model = P::Model;
    fn fit(&self, data: &Dataset) -> Result<P::Model> {
        self.0.fit(data)
    }
}

impl<P: Fit> WeightedFit for Reweighted<P> {
    type Prepared = ();
    fn prepare(&self, _: &Dataset) -> Result<()> {
        Ok(())
    }
    fn fit_weighted(&self, _: &(), data: &Dataset, weights: &[f32], _seed: u64) -> Result<P::Model> {
        check_weights(weights, data.n_rows())?;
        let rows: Vec<usize> = (0..data.n_rows()).filter(|&i| weights[i] > 0.0).collect();
        let subset = data.select(&rows).with_weights(rows.iter().map(|&i| weights[i]).collect())?;
        self.0.fit(&subset)
    }
}
