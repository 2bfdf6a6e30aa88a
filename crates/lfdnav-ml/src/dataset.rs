//! Tabular data: a row-major `f32` feature matrix, class labels `0..n_classes`, optional weights.

use crate::error::{MlError, Result};

/// A borrowed row-major matrix of `f32` features: `n_rows` rows of `n_features` values.
#[derive(Debug, Clone, Copy)]
pub struct FeaturesView<'a> {
    data: &'a [f32],
    n_rows: usize,
    n_features: usize,
}

impl<'a> FeaturesView<'a> {
    /// A view of `data` as rows of `n_features` values. Errors when the length is not a multiple
    /// of `n_features` or `n_features` is 0.
    ///
    /// ```
    /// let v = lfdnav_ml::FeaturesView::new(&[1.0, 2.0, 3.0, 4.0], 2).unwrap();
    /// assert_eq!(v.n_rows(), 2);
    /// assert_eq!(v.row(1), &[3.0, 4.0]);
    /// ```
    pub fn new(data: &'a [f32], n_features: usize) -> Result<Self> {
        if n_features == 0 {
            return Err(MlError::InvalidData("n_features must be at least 1".into()));
        }
        if !data.len().is_multiple_of(n_features) {
            return Err(MlError::InvalidData(format!(
                "{} values do not make whole rows of {n_features} features",
                data.len()
            )));
        }
        Ok(FeaturesView { data, n_rows: data.len() / n_features, n_features })
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// Number of features (columns).
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// Row `i` (panics when `i >= n_rows`, like slice indexing).
    #[inline]
    pub fn row(&self, i: usize) -> &'a [f32] {
        &self.data[i * self.n_features..(i + 1) * self.n_features]
    }

    /// Value at row `i`, feature `j`.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f32 {
        self.data[i * self.n_features + j]
    }

    /// The underlying row-major slice.
    pub fn as_slice(&self) -> &'a [f32] {
        self.data
    }

    /// Iterator over the rows.
    pub fn rows(&self) -> impl ExactSizeIterator<Item = &'a [f32]> + 'a + use<'a> {
        self.data.chunks_exact(self.n_features)
    }
}

/// A training set: features, labels in `0..n_classes`, and optional non-negative sample weights.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    features: Vec<f32>,
    n_features: usize,
    labels: Vec<u32>,
    n_classes: usize,
    weights: Option<Vec<f32>>,
}

impl Dataset {
    /// A data set from row-major `features`, one label per row, and the number of classes.
    ///
    /// Errors: ragged features, a label count that differs from the row count, a label
    /// `>= n_classes`, `n_classes` outside `1..=`[`MAX_CLASSES`](crate::MAX_CLASSES), a
    /// non-finite feature value, or no rows.
    ///
    /// ```
    /// let d = lfdnav_ml::Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![0, 0, 1, 1], 2).unwrap();
    /// assert_eq!(d.n_rows(), 4);
    /// assert!(lfdnav_ml::Dataset::new(vec![0.0], 1, vec![5], 2).is_err());
    /// let huge = lfdnav_ml::Dataset::new(vec![0.0], 1, vec![0], 1 << 40).unwrap_err().to_string();
    /// assert!(huge.contains("n_classes must be in 1..=4096"), "{huge}");
    /// ```
    pub fn new(features: Vec<f32>, n_features: usize, labels: Vec<u32>, n_classes: usize) -> Result<Self> {
        let view = FeaturesView::new(&features, n_features)?;
        if view.n_rows() == 0 {
            return Err(MlError::InvalidData("the data set has no rows".into()));
        }
        if labels.len() != view.n_rows() {
            return Err(MlError::InvalidData(format!("{} labels for {} rows", labels.len(), view.n_rows())));
        }
        if n_classes == 0 || n_classes > crate::MAX_CLASSES {
            return Err(MlError::InvalidData(format!(
                "n_classes must be in 1..={}, got {n_classes}",
                crate::MAX_CLASSES
            )));
        }
        if let Some((i, &l)) = labels.iter().enumerate().find(|&(_, &l)| l as usize >= n_classes) {
            return Err(MlError::InvalidData(format!(
                "row {i}: label {l} is not below n_classes = {n_classes}"
            )));
        }
        if let Some(k) = features.iter().position(|v| !v.is_finite()) {
            return Err(MlError::InvalidData(format!(
                "row {}, feature {}: value {} is not finite",
                k / n_features,
                k % n_features,
                features[k]
            )));
        }
        Ok(Dataset { features, n_features, labels, n_classes, weights: None })
    }

    /// The same data with per-row sample weights (finite, non-negative, not all zero).
    pub fn with_weights(mut self, weights: Vec<f32>) -> Result<Self> {
        if weights.len() != self.labels.len() {
            return Err(MlError::InvalidData(format!(
                "{} weights for {} rows",
                weights.len(),
                self.labels.len()
            )));
        }
        if let Some(i) = weights.iter().position(|w| !w.is_finite() || *w < 0.0) {
            return Err(MlError::InvalidData(format!(
                "row {i}: weight {} is not finite and >= 0",
                weights[i]
            )));
        }
        if weights.iter().all(|&w| w == 0.0) {
            return Err(MlError::InvalidData("all sample weights are zero".into()));
        }
        self.weights = Some(weights);
        Ok(self)
    }

    /// Per-row weights that balance the classes, scikit-learn's `class_weight="balanced"` raised to
    /// `power`: a row of class `c` weighs `(n / (k · n_c))^power`, with `n` rows, `n_c` of class
    /// `c` and `k` classes present. `power = 1` gives every present class the same total weight;
    /// `0 < power < 1` goes part of the way. Existing weights are ignored.
    ///
    /// ```
    /// use lfdnav_ml::Dataset;
    /// let d = Dataset::new(vec![0.0; 4], 1, vec![0, 0, 0, 1], 2).unwrap();
    /// let w = d.balanced_class_weights(1.0);
    /// assert!((w[0] - 4.0 / 6.0).abs() < 1e-6 && (w[3] - 2.0).abs() < 1e-6);
    /// ```
    pub fn balanced_class_weights(&self, power: f64) -> Vec<f32> {
        let mut counts = vec![0usize; self.n_classes];
        for &l in &self.labels {
            counts[l as usize] += 1;
        }
        let present = counts.iter().filter(|&&c| c > 0).count().max(1) as f64;
        let n = self.labels.len() as f64;
        let per_class: Vec<f32> = counts
            .iter()
            .map(|&c| if c == 0 { 0.0 } else { (n / (present * c as f64)).powf(power) as f32 })
            .collect();
        self.labels.iter().map(|&l| per_class[l as usize]).collect()
    }

    /// The features as a view.
    pub fn features(&self) -> FeaturesView<'_> {
        FeaturesView { data: &self.features, n_rows: self.labels.len(), n_features: self.n_features }
    }

    /// Labels, one per row.
    pub fn labels(&self) -> &[u32] {
        &self.labels
    }

    /// Sample weights, when given.
    pub fn weights(&self) -> Option<&[f32]> {
        self.weights.as_deref()
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.labels.len()
    }

    /// Number of features.
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// Number of classes.
    pub fn n_classes(&self) -> usize {
        self.n_classes
    }

    /// The rows whose indices are listed, as a new data set (weights carried along).
    pub fn select(&self, rows: &[usize]) -> Dataset {
        let mut features = Vec::with_capacity(rows.len() * self.n_features);
        for &r in rows {
            features.extend_from_slice(self.features().row(r));
        }
        Dataset {
            features,
            n_features: self.n_features,
            labels: rows.iter().map(|&r| self.labels[r]).collect(),
            n_classes: self.n_classes,
            weights: self.weights.as_ref().map(|w| rows.iter().map(|&r| w[r]).collect()),
        }
    }
}
