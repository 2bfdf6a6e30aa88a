//! Quantile binning: each feature's values become `u8` bin codes (at most 256 bins).
//!
//! Bin `b` of a feature holds the values in `[cuts[b-1], cuts[b])`; the cuts are values that
//! occur in the data, so "code ≤ b" is exactly "`x < cuts[b]`" and a histogram split becomes a
//! tree threshold with no rounding.

use rayon::prelude::*;

use crate::dataset::FeaturesView;

/// Cut points of every feature and the binned training matrix.
#[derive(Debug, Clone)]
pub struct BinnedMatrix {
    /// `cuts[f]`: increasing thresholds; feature `f` has `cuts[f].len() + 1` bins.
    pub cuts: Vec<Vec<f32>>,
    /// Row-major `n_rows × n_features` bin codes (histogram building reads whole rows).
    pub codes: Vec<u8>,
    /// The same codes feature-major, `n_features × n_rows` (partitioning reads one feature).
    pub columns: Vec<u8>,
    /// Number of rows.
    pub n_rows: usize,
    /// Number of features.
    pub n_features: usize,
}

/// Up to `max_bins - 1` cut points of one feature at (unweighted) quantiles of its values.
pub fn quantile_cuts(values: &mut [f32], max_bins: usize) -> Vec<f32> {
    values.sort_unstable_by(f32::total_cmp);
    let mut distinct: Vec<f32> = Vec::new();
    for &v in values.iter() {
        if distinct.last() != Some(&v) {
            distinct.push(v);
        }
    }
    if distinct.len() <= max_bins {
        return distinct[1.min(distinct.len())..].to_vec();
    }
    let n = values.len();
    let mut cuts: Vec<f32> = Vec::with_capacity(max_bins - 1);
    for k in 1..max_bins {
        let c = values[k * n / max_bins];
        if c > values[0] && cuts.last().is_none_or(|&l| c > l) {
            cuts.push(c);
        }
    }
    cuts
}

/// The bin code of `x` given a feature's cuts: the number of cuts `<= x`.
#[inline]
pub fn bin_of(cuts: &[f32], x: f32) -> u8 {
    cuts.partition_point(|&c| c <= x) as u8
}

impl BinnedMatrix {
    /// Bins every feature of `x` into at most `max_bins` (≤ 256) quantile bins.
    pub fn new(x: FeaturesView<'_>, max_bins: usize) -> BinnedMatrix {
        let nf = x.n_features();
        let cuts: Vec<Vec<f32>> = (0..nf)
            .into_par_iter()
            .map(|f| {
                let mut col: Vec<f32> = x.rows().map(|r| r[f]).collect();
                quantile_cuts(&mut col, max_bins.min(256))
            })
            .collect();
        let mut codes = vec![0u8; x.n_rows() * nf];
        codes.par_chunks_mut(nf * 1024).enumerate().for_each(|(c, chunk)| {
            for (i, out) in chunk.chunks_exact_mut(nf).enumerate() {
                let row = x.row(c * 1024 + i);
                for f in 0..nf {
                    out[f] = bin_of(&cuts[f], row[f]);
                }
            }
        });
        let n = x.n_rows();
        let mut columns = vec![0u8; n * nf];
        columns.par_chunks_mut(n.max(1)).enumerate().for_each(|(f, col)| {
            for (r, c) in col.iter_mut().enumerate() {
                *c = codes[r * nf + f];
            }
        });
        BinnedMatrix { cuts, codes, columns, n_rows: n, n_features: nf }
    }

    /// The codes of feature `f`, one per row.
    #[inline]
    pub fn column(&self, f: usize) -> &[u8] {
        &self.columns[f * self.n_rows..(f + 1) * self.n_rows]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn few_distinct_values_get_one_bin_each() {
        let mut v = vec![3.0, 1.0, 2.0, 1.0, 3.0];
        let cuts = quantile_cuts(&mut v, 256);
        assert_eq!(cuts, vec![2.0, 3.0]);
        assert_eq!(bin_of(&cuts, 1.0), 0);
        assert_eq!(bin_of(&cuts, 2.0), 1);
        assert_eq!(bin_of(&cuts, 3.0), 2);
    }

    #[test]
    fn many_values_are_capped_and_code_matches_threshold() {
        let mut v: Vec<f32> = (0..10_000).map(|i| (i as f32 * 0.37).sin()).collect();
        let orig = v.clone();
        let cuts = quantile_cuts(&mut v, 16);
        assert!(cuts.len() <= 15 && cuts.len() >= 10);
        assert!(cuts.windows(2).all(|w| w[0] < w[1]));
        for &x in &orig {
            let b = bin_of(&cuts, x) as usize;
            for (k, &c) in cuts.iter().enumerate() {
                assert_eq!(b <= k, x < c);
            }
        }
    }
}
