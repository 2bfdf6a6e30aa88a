//! Fit and predict benchmarks of lfdnav-ml's trees and forests, with smartcore's random forest
//! and linfa-trees' decision tree as peers on the same data.
//!
//! `cargo bench -p lfdnav-ml --bench trees`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use lfdnav_ml::ensemble::RandomForestParams;
use lfdnav_ml::tree::DecisionTreeParams;
use lfdnav_ml::{synth, Classifier, Dataset, Fit};

/// 11 features, 8 classes, overlapping: like the robot demonstrations.
fn data(n: usize) -> Dataset {
    synth::blobs(n, 11, 8, 1.5, 42)
}

fn fit(c: &mut Criterion) {
    let mut g = c.benchmark_group("fit");
    g.sample_size(10);
    for n in [5_000usize, 20_000] {
        let d = data(n);
        let rf = RandomForestParams::default().check().unwrap();
        g.bench_with_input(BenchmarkId::new("lfdnav_forest_100", n), &d, |b, d| {
            b.iter(|| rf.fit(d).unwrap())
        });
        let tree = DecisionTreeParams::default().check().unwrap();
        g.bench_with_input(BenchmarkId::new("lfdnav_tree", n), &d, |b, d| b.iter(|| tree.fit(d).unwrap()));
    }
    // Peers on the smaller set and with 10 trees only: they are far slower (smartcore's 100-tree
    // forest takes about a minute per fit here).
    let d = data(5_000);
    let rf10 = RandomForestParams::default().n_estimators(10).check().unwrap();
    g.bench_function(BenchmarkId::new("lfdnav_forest_10", 5_000), |b| b.iter(|| rf10.fit(&d).unwrap()));
    let rows: Vec<Vec<f32>> = d.features().rows().map(|r| r.to_vec()).collect();
    let x = smartcore::linalg::basic::matrix::DenseMatrix::from_2d_vec(&rows).unwrap();
    let y: Vec<u32> = d.labels().to_vec();
    g.bench_function(BenchmarkId::new("smartcore_forest_10", 5_000), |b| {
        b.iter(|| {
            smartcore::ensemble::random_forest_classifier::RandomForestClassifier::fit(
                &x,
                &y,
                smartcore::ensemble::random_forest_classifier::RandomForestClassifierParameters::default()
                    .with_n_trees(10),
            )
            .unwrap()
        })
    });
    let lx = ndarray::Array2::from_shape_vec((d.n_rows(), 11), d.features().as_slice().to_vec()).unwrap();
    let ly = ndarray::Array1::from_iter(d.labels().iter().map(|&l| l as usize));
    let ld = linfa::Dataset::new(lx, ly);
    g.bench_function(BenchmarkId::new("linfa_trees_tree", 5_000), |b| {
        use linfa::traits::Fit as _;
        b.iter(|| linfa_trees::DecisionTree::params().fit(&ld).unwrap())
    });
    g.finish();
}

fn predict(c: &mut Criterion) {
    let d = data(20_000);
    let rf = RandomForestParams::default().check().unwrap().fit(&d).unwrap();
    let mut g = c.benchmark_group("predict");
    let mut i = 0;
    g.bench_function("forest_100_single_row", |b| {
        b.iter(|| {
            i = (i + 1) % d.n_rows();
            rf.predict_row(std::hint::black_box(d.features().row(i)))
        })
    });
    // The arena walk the blocked layout replaced (the same sums, bit for bit).
    let mut out = [0f32; 8];
    g.bench_function("forest_100_single_row_arena_walk", |b| {
        b.iter(|| {
            i = (i + 1) % d.n_rows();
            out = [0f32; 8];
            rf.accumulate_row_plain(std::hint::black_box(d.features().row(i)), &mut out);
            std::hint::black_box(out[0])
        })
    });
    g.throughput(criterion::Throughput::Elements(d.n_rows() as u64));
    g.bench_function("forest_100_batch_20k", |b| b.iter(|| rf.predict(d.features()).unwrap()));
    g.finish();
}

criterion_group!(benches, fit, predict);
criterion_main!(benches);
