//! Seeded synthetic classification data for tests, examples and benchmarks.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::dataset::Dataset;

/// `n_rows` rows of `n_features` features in `n_classes` classes: each class is a Gaussian blob
/// (unit spread) around a random centre in `[-spread, spread]^n_features`, so classes overlap
/// more as `spread` shrinks. Deterministic in `seed`.
///
/// ```
/// let d = lfdnav_ml::synth::blobs(100, 3, 4, 2.0, 7);
/// assert_eq!((d.n_rows(), d.n_features(), d.n_classes()), (100, 3, 4));
/// assert_eq!(d, lfdnav_ml::synth::blobs(100, 3, 4, 2.0, 7));
/// ```
pub fn blobs(n_rows: usize, n_features: usize, n_classes: usize, spread: f32, seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let centres: Vec<f32> = (0..n_classes * n_features).map(|_| rng.random_range(-spread..=spread)).collect();
    let mut features = Vec::with_capacity(n_rows * n_features);
    let mut labels = Vec::with_capacity(n_rows);
    for _ in 0..n_rows {
        let c = rng.random_range(0..n_classes);
        for f in 0..n_features {
            // Sum of uniforms: a cheap, bounded, roughly Gaussian offset with unit variance.
            let g: f32 = (0..4).map(|_| rng.random_range(-1.0f32..1.0)).sum::<f32>() * 0.866;
            features.push(centres[c * n_features + f] + g);
        }
        labels.push(c as u32);
    }
    Dataset::new(features, n_features, labels, n_classes).expect("finite synthetic data")
}

/// Splits `data` into (train, test) with the first `train_fraction` of a seeded shuffle as train.
pub fn train_test_split(data: &Dataset, train_fraction: f64, seed: u64) -> (Dataset, Dataset) {
    let mut idx: Vec<usize> = (0..data.n_rows()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in (1..idx.len()).rev() {
        idx.swap(i, rng.random_range(0..=i));
    }
    let cut = ((data.n_rows() as f64 * train_fraction).round() as usize).clamp(1, data.n_rows() - 1);
    (data.select(&idx[..cut]), data.select(&idx[cut..]))
}
