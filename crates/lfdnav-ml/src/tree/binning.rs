//! Quantile binning: every feature value becomes a `u8` bin code once, before any tree grows.
//!
//! Bin `b` of a feature holds the values `x` with `edges[b-1] < x <= edges[b]` (the last bin is
//! unbounded above), so "code `<= b`" is exactly "`x <= edges[b]`": a split found on codes is a
//! threshold on raw values. A feature with at most `max_bins` distinct values gets one bin per
//! value, with edges at the midpoints between neighbours (exact CART splits); otherwise the edges
//! are quantiles of the values.

use crate::dataset::FeaturesView;

/// Per-feature bin edges and the column-major `u8` codes of a feature matrix.
#[derive(Debug, Clone)]
pub struct BinnedFeatures {
    /// `edges[f]`: ascending split thresholds of feature `f` (at most 255).
    edges: Vec<Vec<f32>>,
    /// Column-major codes: `n_rows` codes of feature 0, then of feature 1, ...
    codes: Vec<u8>,
    n_rows: usize,
    n_features: usize,
}

/// The largest `f32` in `[lo, hi)` near their midpoint (`lo < hi`).
fn midpoint(lo: f32, hi: f32) -> f32 {
    let m = ((lo as f64 + hi as f64) / 2.0) as f32;
    if m >= hi {
        lo
    } else {
        m
    }
}

/// Edges of one feature from its values.
fn feature_edges(mut values: Vec<f32>, max_bins: usize) -> Vec<f32> {
    values.sort_unstable_by(|a, b| a.total_cmp(b));
    let mut distinct = values.clone();
    distinct.dedup();
    if distinct.len() <= max_bins {
        return distinct.windows(2).map(|w| midpoint(w[0], w[1])).collect();
    }
    let n = values.len();
    let mut edges: Vec<f32> = Vec::with_capacity(max_bins - 1);
    for q in 1..max_bins {
        let pos = q * n / max_bins;
        let (lo, hi) = (values[pos - 1], values[pos]);
        // Edge between the values just below and at the quantile; identical neighbours mean a
        // heavy value: cut just above it.
        let e = if lo < hi {
            midpoint(lo, hi)
        } else {
            match values[pos..].iter().find(|&&v| v > lo) {
                Some(&next) => midpoint(lo, next),
                None => continue,
            }
        };
        if edges.last().is_none_or(|&last| e > last) {
            edges.push(e);
        }
    }
    edges
}

/// The bin code of `x` for ascending `edges`: the number of edges below `x`.
#[inline]
pub fn bin_code(edges: &[f32], x: f32) -> u8 {
    edges.partition_point(|&e| e < x) as u8
}

impl BinnedFeatures {
    /// Bins every feature of `x` into at most `max_bins` (2..=256) bins. Edges come from at most
    /// 200,000 evenly spaced rows (all rows of smaller sets).
    pub fn new(x: FeaturesView<'_>, max_bins: usize) -> Self {
        let max_bins = max_bins.clamp(2, 256);
        let (n, nf) = (x.n_rows(), x.n_features());
        let stride = n.div_ceil(200_000).max(1);
        use rayon::prelude::*;
        let edges: Vec<Vec<f32>> = (0..nf)
            .into_par_iter()
            .map(|f| feature_edges((0..n).step_by(stride).map(|i| x.get(i, f)).collect(), max_bins))
            .collect();
        let mut codes = vec![0u8; n * nf];
        codes.par_chunks_mut(n.max(1)).enumerate().for_each(|(f, column)| {
            for (i, code) in column.iter_mut().enumerate() {
                *code = bin_code(&edges[f], x.get(i, f));
            }
        });
        BinnedFeatures { edges, codes, n_rows: n, n_features: nf }
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }
    /// Number of features.
    pub fn n_features(&self) -> usize {
        self.n_features
    }
    /// Ascending edges of feature `f`.
    pub fn edges(&self, f: usize) -> &[f32] {
        &self.edges[f]
    }
    /// Code of row `i`, feature `f`.
    #[inline]
    pub fn code(&self, i: usize, f: usize) -> u8 {
        self.codes[f * self.n_rows + i]
    }
    /// The codes of feature `f`, one per row: a tree's pass over a node's rows for one feature
    /// reads this one column (a set of 32k rows keeps it in L1), not a stride through all of
    /// them.
    #[inline]
    pub fn column(&self, f: usize) -> &[u8] {
        &self.codes[f * self.n_rows..(f + 1) * self.n_rows]
    }
    /// Number of bins of feature `f` (edges + 1).
    pub fn n_bins(&self, f: usize) -> usize {
        self.edges[f].len() + 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn few_distinct_values_get_exact_midpoints() {
        let data = [3.0f32, 1.0, 2.0, 1.0, 3.0];
        let b = BinnedFeatures::new(FeaturesView::new(&data, 1).unwrap(), 256);
        assert_eq!(b.edges(0), &[1.5, 2.5]);
        let codes: Vec<u8> = (0..5).map(|i| b.code(i, 0)).collect();
        assert_eq!(codes, vec![2, 0, 1, 0, 2]);
    }

    #[test]
    fn code_le_b_iff_value_le_edge() {
        let data: Vec<f32> = (0..5000).map(|i| ((i * 7919) % 1013) as f32 * 0.37 - 50.0).collect();
        let b = BinnedFeatures::new(FeaturesView::new(&data, 1).unwrap(), 64);
        assert!(b.n_bins(0) <= 64);
        for (i, &x) in data.iter().enumerate() {
            for (e_idx, &e) in b.edges(0).iter().enumerate() {
                assert_eq!(b.code(i, 0) as usize <= e_idx, x <= e);
            }
        }
    }

    #[test]
    fn quantile_bins_are_balanced() {
        let data: Vec<f32> = (0..10_000).map(|i| i as f32).collect();
        let b = BinnedFeatures::new(FeaturesView::new(&data, 1).unwrap(), 100);
        let mut counts = vec![0usize; b.n_bins(0)];
        for i in 0..data.len() {
            counts[b.code(i, 0) as usize] += 1;
        }
        assert_eq!(counts.len(), 100);
        assert!(counts.iter().all(|&c| c == 100), "{counts:?}");
    }
}
