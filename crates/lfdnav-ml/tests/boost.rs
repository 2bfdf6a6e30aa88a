//! Native gradient boosting: known first round, accuracy against baselines, determinism
//! across thread counts, probability invariants, serde round trip and validation.

use lfdnav_ml::boost::{GradientBoosting, GradientBoostingParams};
use lfdnav_ml::{Classifier, Dataset, Fit, MlError};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Gaussian-ish blobs: `k` classes in `d` dimensions with overlapping clusters and noise.
fn blobs(n: usize, d: usize, k: usize, seed: u64) -> Dataset {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let centers: Vec<Vec<f32>> =
        (0..k).map(|_| (0..d).map(|_| rng.random_range(-2.0..2.0)).collect()).collect();
    let mut x = Vec::with_capacity(n * d);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        let c = rng.random_range(0..k);
        for (j, &center) in centers[c].iter().enumerate() {
            let noise: f32 = (0..4).map(|_| rng.random_range(-1.0f32..1.0)).sum();
            x.push(center + noise * 0.6 + if j == 0 { (x.len() % 3) as f32 * 0.1 } else { 0.0 });
        }
        y.push(c as u32);
    }
    Dataset::new(x, d, y, k).unwrap()
}

fn accuracy(model: &dyn Classifier, data: &Dataset) -> f64 {
    let pred = model.predict(data.features()).unwrap();
    pred.iter().zip(data.labels()).filter(|(p, l)| **p == **l as usize).count() as f64 / data.n_rows() as f64
}

#[test]
fn first_round_leaves_are_newton_steps() {
    // Two classes, one feature; 0.5 base margins → p = 0.5, g = p - y = ±0.5, h = 2·0.25 = 0.5.
    // Rows 0..4 class 0, rows 4..8 class 1: the stump splits at 4.0 and the class-1 tree's
    // leaves are −G/(H+λ)·eta = −(4·0.5)/(4·0.5+1)·0.3 = −0.2 (left) and +0.2 (right).
    let x: Vec<f32> = (0..8).map(|i| i as f32).collect();
    let y = vec![0, 0, 0, 0, 1, 1, 1, 1];
    let data = Dataset::new(x, 1, y, 2).unwrap();
    let params =
        GradientBoostingParams { n_rounds: 1, max_depth: 1, min_child_weight: 0.0, ..Default::default() };
    let model = params.check().unwrap().fit(&data).unwrap();
    let arena = model.arena();
    assert_eq!(arena.trees.len(), 2);
    let t1 = arena.tree_nodes(1);
    assert_eq!(t1.len(), 3);
    assert_eq!(t1[0].value, 4.0);
    assert!((t1[1].value + 0.2).abs() < 1e-6, "{}", t1[1].value);
    assert!((t1[2].value - 0.2).abs() < 1e-6, "{}", t1[2].value);
    let t0 = arena.tree_nodes(0);
    assert!((t0[1].value - 0.2).abs() < 1e-6 && (t0[2].value + 0.2).abs() < 1e-6);
    let mut m = [0f32; 2];
    model.predict_margin_row(&[6.0], &mut m);
    assert!((m[0] - 0.3).abs() < 1e-6 && (m[1] - 0.7).abs() < 1e-6);
}

#[test]
fn sample_weights_enter_the_gradients() {
    // Weight 3 on the class-1 rows: G = 4·(0.5·3)... right leaf of the class-1 tree is
    // −(4·(−0.5)·3)/(4·0.5·3+1)·0.3 = 6/7·0.3.
    let x: Vec<f32> = (0..8).map(|i| i as f32).collect();
    let data = Dataset::new(x, 1, vec![0, 0, 0, 0, 1, 1, 1, 1], 2)
        .unwrap()
        .with_weights(vec![1.0, 1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 3.0])
        .unwrap();
    let params =
        GradientBoostingParams { n_rounds: 1, max_depth: 1, min_child_weight: 0.0, ..Default::default() };
    let model = params.check().unwrap().fit(&data).unwrap();
    let right = model.arena().tree_nodes(1)[2].value;
    assert!((right - 6.0 / 7.0 * 0.3).abs() < 1e-6, "{right}");
}

#[test]
fn boosting_beats_a_stump_and_the_majority_on_held_out_data() {
    let all = blobs(4000, 6, 4, 1);
    let train = all.select(&(0..3000).collect::<Vec<_>>());
    let test = all.select(&(3000..4000).collect::<Vec<_>>());
    let counts = (0..4).map(|c| test.labels().iter().filter(|&&l| l == c).count()).max().unwrap();
    let majority = counts as f64 / test.n_rows() as f64;
    let stump = GradientBoostingParams { n_rounds: 1, max_depth: 2, ..Default::default() };
    let stump = stump.check().unwrap().fit(&train).unwrap();
    let full = GradientBoostingParams { n_rounds: 60, max_depth: 4, ..Default::default() };
    let full = full.check().unwrap().fit(&train).unwrap();
    let (a_major, a_stump, a_full) = (majority, accuracy(&stump, &test), accuracy(&full, &test));
    assert!(a_full > a_stump + 0.03, "boosting {a_full} vs one shallow round {a_stump}");
    assert!(a_full > a_major + 0.2, "boosting {a_full} vs majority {a_major}");
    let sampled = GradientBoostingParams {
        n_rounds: 60,
        max_depth: 4,
        subsample: 0.6,
        colsample_bytree: 0.7,
        seed: 3,
        ..Default::default()
    };
    let a_sampled = accuracy(&sampled.check().unwrap().fit(&train).unwrap(), &test);
    assert!(
        a_sampled > a_stump + 0.03 && (a_sampled - a_full).abs() < 0.05,
        "sampled {a_sampled} vs {a_full}"
    );
}

#[test]
fn same_seed_gives_bit_identical_models_with_one_and_two_threads() {
    let data = blobs(2000, 5, 3, 9);
    let params = GradientBoostingParams {
        n_rounds: 8,
        subsample: 0.7,
        colsample_bytree: 0.6,
        seed: 42,
        ..Default::default()
    }
    .check()
    .unwrap();
    let fit_with = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| params.fit(&data).unwrap())
    };
    let (a, b) = (fit_with(1), fit_with(2));
    assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
    assert_eq!(a, b);
    let other = GradientBoostingParams { seed: 43, ..params.params().clone() }.check().unwrap();
    assert_ne!(other.fit(&data).unwrap(), a, "the seed matters when sampling");
}

#[test]
fn serde_round_trip_and_validate() {
    let data = blobs(500, 3, 3, 2);
    let model =
        GradientBoostingParams { n_rounds: 5, ..Default::default() }.check().unwrap().fit(&data).unwrap();
    let json = serde_json::to_string(&model).unwrap();
    let back: GradientBoosting = serde_json::from_str(&json).unwrap();
    back.validate().unwrap();
    assert_eq!(back, model);
    assert_eq!(model.n_rounds(), 5);
    // A child index pointing backwards (the root split's, relative to its tree) is refused with
    // the tree and node.
    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    v["arena"]["left"][0] = serde_json::json!(0);
    let broken: GradientBoosting = serde_json::from_value(v).unwrap();
    match broken.validate() {
        Err(MlError::InvalidModel { message, .. }) => {
            assert!(message.contains("trees[0] node 0"), "{message}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_params_name_the_parameter() {
    for (p, name) in [
        (GradientBoostingParams { n_rounds: 0, ..Default::default() }, "n_rounds"),
        (GradientBoostingParams { max_depth: 0, ..Default::default() }, "max_depth"),
        (GradientBoostingParams { lambda: -1.0, ..Default::default() }, "lambda"),
        (GradientBoostingParams { gamma: f32::NAN, ..Default::default() }, "gamma"),
        (GradientBoostingParams { subsample: 1.5, ..Default::default() }, "subsample"),
        (GradientBoostingParams { colsample_bytree: 0.0, ..Default::default() }, "colsample_bytree"),
        (GradientBoostingParams { max_bins: 300, ..Default::default() }, "max_bins"),
        (GradientBoostingParams { min_child_weight: -0.1, ..Default::default() }, "min_child_weight"),
    ] {
        match p.check() {
            Err(MlError::InvalidParam { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn gamma_and_depth_limit_the_trees() {
    let data = blobs(800, 4, 3, 5);
    let deep = GradientBoostingParams { n_rounds: 3, max_depth: 3, ..Default::default() };
    let deep = deep.check().unwrap().fit(&data).unwrap();
    assert_eq!(deep.arena().max_depth(), 3);
    let pruned = GradientBoostingParams { n_rounds: 3, max_depth: 3, gamma: 1e6, ..Default::default() };
    let pruned = pruned.check().unwrap().fit(&data).unwrap();
    assert_eq!(pruned.arena().max_depth(), 0, "no split gains a million");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    #[test]
    fn probabilities_sum_to_one(seed in 0u64..1000, k in 2usize..6, row in proptest::collection::vec(-5f32..5.0, 3)) {
        let data = blobs(200, 3, k, seed);
        let model = GradientBoostingParams { n_rounds: 4, max_depth: 3, seed, ..Default::default() }
            .check().unwrap().fit(&data).unwrap();
        let mut p = vec![0f32; k];
        model.predict_proba_row(&row, &mut p);
        prop_assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        prop_assert!(p.iter().all(|v| (0.0..=1.0).contains(v)));
        let mut with_nan = row.clone();
        with_nan[1] = f32::NAN;
        model.predict_proba_row(&with_nan, &mut p);
        prop_assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
}
