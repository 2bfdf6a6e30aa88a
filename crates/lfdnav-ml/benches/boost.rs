//! Gradient boosting: fit time and single-row predict latency (100 rounds × 8 classes,
//! depth 6 — the paper's XGB configuration): the ranked layout predictions walk, the float walk
//! of the complete trees and the arena walk.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use lfdnav_ml::boost::GradientBoostingParams;
use lfdnav_ml::{Classifier, Dataset, Fit};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` rows of 11 features, 8 classes: a noisy arg-max of random linear scores.
fn synthetic(n: usize, seed: u64) -> Dataset {
    let (d, k) = (11, 8);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let w: Vec<f32> = (0..d * k).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut x = Vec::with_capacity(n * d);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        let row: Vec<f32> = (0..d).map(|_| rng.random_range(-3.0..3.0)).collect();
        let best = (0..k)
            .map(|c| (0..d).map(|j| row[j] * w[j * k + c]).sum::<f32>() + rng.random_range(-0.5..0.5))
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap()
            .0;
        x.extend(row);
        y.push(best as u32);
    }
    Dataset::new(x, d, y, k).unwrap()
}

fn bench_boost(c: &mut Criterion) {
    let data = synthetic(20_000, 1);
    let mut g = c.benchmark_group("boost");
    g.sample_size(10);
    let fit20 = GradientBoostingParams { n_rounds: 20, ..Default::default() }.check().unwrap();
    g.bench_function("fit_20k_rows_20_rounds_8_classes_depth6", |b| {
        b.iter(|| fit20.fit(black_box(&data)).unwrap())
    });
    let model = GradientBoostingParams::default().check().unwrap().fit(&data).unwrap();
    let rows = synthetic(256, 2);
    let mut out = [0f32; 8];
    let mut i = 0;
    g.sample_size(50);
    g.bench_function("predict_row_100_rounds_8_classes_depth6", |b| {
        b.iter(|| {
            i = (i + 1) % rows.n_rows();
            model.predict_proba_row(black_box(rows.features().row(i)), &mut out);
            black_box(out[0])
        })
    });
    // The portable fallback (CPUs without AVX2, models beyond the masked layout's limits): the
    // arena walk, the same sums bit for bit.
    g.bench_function("predict_row_100_rounds_8_classes_depth6_arena_walk", |b| {
        b.iter(|| {
            i = (i + 1) % rows.n_rows();
            out = [0f32; 8];
            model.arena().accumulate_complete(black_box(rows.features().row(i)), &mut out);
            black_box(out[0])
        })
    });
    g.finish();
}

criterion_group!(benches, bench_boost);
criterion_main!(benches);
