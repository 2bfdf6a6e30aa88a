//! Rows a tree cannot tell apart: the same bin code of every feature and the same class.
//!
//! A tree sees a row only through its codes, its class and its weight, so rows alike in the
//! first two can be grown as one row that carries their summed weight and their count. Expert
//! demonstrations repeat themselves (routes of one map share goals and corridors): on the
//! shipped training maps 410,716 rows form 308,048 groups, and a bootstrap sample of them
//! leaves about 201,000 groups with a positive weight instead of about 260,000 rows.

use std::collections::HashMap;

use super::binning::BinnedFeatures;
use crate::error::{MlError, Result};

/// A partition of a data set's rows into groups of alike rows, numbered in order of their
/// first row.
///
/// ```
/// use lfdnav_ml::tree::{AlikeRows, BinnedFeatures};
/// use lfdnav_ml::Dataset;
/// // Rows 0 and 2 have the same features and class; row 1 differs in a feature.
/// let data = Dataset::new(vec![1.0, 1.0, 1.0, 2.0, 1.0, 1.0], 2, vec![0, 1, 0], 2)?;
/// let alike = AlikeRows::new(&BinnedFeatures::new(data.features(), 256), data.labels())?;
/// assert!(AlikeRows::new(&BinnedFeatures::new(data.features(), 256), &[0]).is_err());
/// assert_eq!(alike.n_groups(), 2);
/// assert_eq!((alike.group_of(0), alike.group_of(1), alike.group_of(2)), (0, 1, 0));
/// assert_eq!((alike.first_row(0), alike.first_row(1)), (0, 1));
/// # Ok::<(), lfdnav_ml::MlError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct AlikeRows {
    /// The group of each row.
    group: Vec<u32>,
    /// The first row of each group.
    first: Vec<u32>,
}

impl AlikeRows {
    /// Groups the rows of `binned` with their `labels`. Errors unless there is one label a row.
    pub fn new(binned: &BinnedFeatures, labels: &[u32]) -> Result<Self> {
        let (n, nf) = (binned.n_rows(), binned.n_features());
        if labels.len() != n {
            return Err(MlError::InvalidData(format!("{} labels for {n} binned rows", labels.len())));
        }
        // Each row's key, row-major: its codes, then its class.
        let width = nf + 4;
        let mut keys = vec![0u8; n * width];
        for (f, column) in (0..nf).map(|f| (f, binned.column(f))) {
            for (i, &code) in column.iter().enumerate() {
                keys[i * width + f] = code;
            }
        }
        for (i, &label) in labels.iter().enumerate() {
            keys[i * width + nf..(i + 1) * width].copy_from_slice(&label.to_le_bytes());
        }
        let mut index: HashMap<&[u8], u32> = HashMap::with_capacity(n);
        let mut first = Vec::new();
        let group = keys
            .chunks_exact(width)
            .enumerate()
            .map(|(i, key)| {
                *index.entry(key).or_insert_with(|| {
                    first.push(i as u32);
                    (first.len() - 1) as u32
                })
            })
            .collect();
        Ok(AlikeRows { group, first })
    }

    /// Number of groups.
    pub fn n_groups(&self) -> usize {
        self.first.len()
    }

    /// Number of rows grouped.
    pub fn n_rows(&self) -> usize {
        self.group.len()
    }

    /// The group of row `r`.
    #[inline]
    pub fn group_of(&self, r: usize) -> usize {
        self.group[r] as usize
    }

    /// The first row of group `g` (all its rows have that row's codes and class).
    #[inline]
    pub fn first_row(&self, g: usize) -> usize {
        self.first[g] as usize
    }

    /// Each row's group.
    pub fn groups(&self) -> &[u32] {
        &self.group
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Dataset;

    #[test]
    fn rows_share_a_group_exactly_when_their_codes_and_class_agree() {
        // 40 rows, features of 10 and 4 distinct values, 4 bins: many rows share their bins
        // without sharing their values.
        let features: Vec<f32> = (0..40).flat_map(|i| [(i % 10) as f32, (i / 10) as f32]).collect();
        let labels: Vec<u32> = (0..40).map(|i| (i / 3 % 2) as u32).collect();
        let data = Dataset::new(features, 2, labels, 2).unwrap();
        let binned = BinnedFeatures::new(data.features(), 4);
        let alike = AlikeRows::new(&binned, data.labels()).unwrap();
        let key = |r: usize| (binned.code(r, 0), binned.code(r, 1), data.labels()[r]);
        let mut merged_values = false;
        for i in 0..40 {
            for j in 0..40 {
                assert_eq!(alike.group_of(i) == alike.group_of(j), key(i) == key(j), "rows {i}, {j}");
                merged_values |= key(i) == key(j) && data.features().row(i) != data.features().row(j);
            }
            assert_eq!(key(alike.first_row(alike.group_of(i))), key(i));
            assert!(alike.first_row(alike.group_of(i)) <= i);
        }
        assert!(merged_values, "some group holds rows with different values");
        assert!(alike.n_groups() < 40);
    }
}
