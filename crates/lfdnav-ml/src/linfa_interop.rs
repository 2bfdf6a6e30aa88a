//! linfa interop (crate feature `linfa`): linfa's `Fit` for our checked tree and forest
//! parameters over linfa datasets (`f32` records, `usize` targets, optional weights), and
//! `PredictInplace` for the fitted models.
//!
//! ```
//! use linfa::prelude::*;
//! use lfdnav_ml::tree::DecisionTreeParams;
//! let x = ndarray::array![[0.0f32], [1.0], [2.0], [3.0]];
//! let y = ndarray::array![0usize, 0, 1, 1];
//! let data = linfa::Dataset::new(x.clone(), y);
//! let tree = DecisionTreeParams::default().check().unwrap().fit(&data).unwrap();
//! assert_eq!(tree.predict(&x).to_vec(), vec![0, 0, 1, 1]);
//! ```

use linfa::dataset::{AsSingleTargets, DatasetBase};
use linfa::traits::PredictInplace;
use ndarray::{Array1, ArrayBase, Data, Ix2};

use crate::classifier::Classifier;
use crate::ensemble::{RandomForestClassifier, RandomForestValidParams};
use crate::error::{MlError, Result};
use crate::tree::{DecisionTree, DecisionTreeValidParams};
use crate::Dataset;

/// Our [`Dataset`] from a linfa dataset: classes `0..=max(target)`.
pub fn to_dataset<D, T>(data: &DatasetBase<ArrayBase<D, Ix2>, T>) -> Result<Dataset>
where
    D: Data<Elem = f32>,
    T: AsSingleTargets<Elem = usize>,
{
    let x = data.records();
    let features: Vec<f32> = x.rows().into_iter().flat_map(|r| r.to_vec()).collect();
    let targets = data.as_single_targets();
    let labels: Vec<u32> = targets.iter().map(|&t| t as u32).collect();
    let n_classes = targets.iter().copied().max().map_or(1, |m| m + 1);
    let d = Dataset::new(features, x.ncols(), labels, n_classes)?;
    match data.weights() {
        Some(w) => d.with_weights(w.to_vec()),
        None => Ok(d),
    }
}

fn predict_into<C: Classifier, D: Data<Elem = f32>>(model: &C, x: &ArrayBase<D, Ix2>, y: &mut Array1<usize>) {
    for (row, out) in x.rows().into_iter().zip(y.iter_mut()) {
        *out = match row.as_slice() {
            Some(s) => model.predict_row(s),
            None => model.predict_row(&row.to_vec()),
        };
    }
}

macro_rules! linfa_impls {
    ($params:ty, $model:ty) => {
        impl<D, T> linfa::traits::Fit<ArrayBase<D, Ix2>, T, MlError> for $params
        where
            D: Data<Elem = f32>,
            T: AsSingleTargets<Elem = usize>,
        {
            type Object = $model;
            fn fit(&self, data: &DatasetBase<ArrayBase<D, Ix2>, T>) -> Result<$model> {
                crate::Fit::fit(self, &to_dataset(data)?)
            }
        }

        impl<D: Data<Elem = f32>> PredictInplace<ArrayBase<D, Ix2>, Array1<usize>> for $model {
            /// Predicts every row (rows must have the model's feature count; extra targets are
            /// left untouched).
            fn predict_inplace(&self, x: &ArrayBase<D, Ix2>, y: &mut Array1<usize>) {
                predict_into(self, x, y)
            }
            fn default_target(&self, x: &ArrayBase<D, Ix2>) -> Array1<usize> {
                Array1::zeros(x.nrows())
            }
        }
    };
}

linfa_impls!(DecisionTreeValidParams, DecisionTree);
linfa_impls!(RandomForestValidParams, RandomForestClassifier);

#[cfg(test)]
mod tests {
    use linfa::prelude::*;

    use crate::ensemble::RandomForestParams;
    use crate::synth;

    #[test]
    fn forest_through_linfa_matches_native_fit() {
        let d = synth::blobs(500, 3, 3, 2.0, 9);
        let x = ndarray::Array2::from_shape_vec((500, 3), d.features().as_slice().to_vec()).unwrap();
        let y = ndarray::Array1::from_iter(d.labels().iter().map(|&l| l as usize));
        let ld = linfa::Dataset::new(x.clone(), y.clone());
        let p = RandomForestParams::default().n_estimators(8).seed(4).check().unwrap();
        let via_linfa = p.fit(&ld).unwrap();
        let native = crate::Fit::fit(&p, &d).unwrap();
        assert_eq!(via_linfa, native);
        let pred = via_linfa.predict(&x);
        let acc = pred.iter().zip(y.iter()).filter(|(a, b)| a == b).count() as f64 / 500.0;
        assert!(acc > 0.9, "{acc}");
    }
}
