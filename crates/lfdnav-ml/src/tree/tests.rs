use super::*;
use crate::synth;

fn accuracy(model: &dyn Classifier, d: &Dataset) -> f64 {
    let pred = model.predict(d.features()).unwrap();
    pred.iter().zip(d.labels()).filter(|&(p, &l)| *p == l as usize).count() as f64 / d.n_rows() as f64
}

/// Distinct integer points labelled by an arbitrary function: separable by axis-aligned cuts.
fn grid_data() -> Dataset {
    let mut f = Vec::new();
    let mut l = Vec::new();
    for x in 0..30 {
        for y in 0..30 {
            f.extend_from_slice(&[x as f32, y as f32 * 0.5]);
            l.push(((x * 7 + y * 13) % 5 == 0) as u32 + ((x ^ y) % 3 == 0) as u32);
        }
    }
    Dataset::new(f, 2, l, 3).unwrap()
}

#[test]
fn full_tree_fits_separable_data_exactly() {
    let d = grid_data();
    let t = DecisionTreeParams::default().check().unwrap().fit(&d).unwrap();
    assert_eq!(accuracy(&t, &d), 1.0);
    let e = DecisionTreeParams::default().criterion(Criterion::Entropy).check().unwrap().fit(&d).unwrap();
    assert_eq!(accuracy(&e, &d), 1.0);
}

#[test]
fn min_samples_leaf_and_max_depth_are_respected() {
    let d = synth::blobs(2000, 4, 3, 1.0, 1);
    for msl in [1, 5, 40] {
        let t = DecisionTreeParams::default().min_samples_leaf(msl).check().unwrap().fit(&d).unwrap();
        let mut per_leaf = vec![0usize; t.n_leaves()];
        for r in d.features().rows() {
            per_leaf[t.leaf_of(r)] += 1;
        }
        assert!(per_leaf.iter().all(|&c| c >= msl), "msl {msl}: {:?}", per_leaf.iter().min());
    }
    let t = DecisionTreeParams::default().max_depth(Some(3)).check().unwrap().fit(&d).unwrap();
    assert!(t.depth() <= 3 && t.n_leaves() <= 8);
    let stump = DecisionTreeParams::default().max_depth(Some(1)).check().unwrap().fit(&d).unwrap();
    assert_eq!((stump.depth(), stump.n_leaves()), (1, 2));
}

#[test]
fn integer_weights_equal_duplicated_rows() {
    let d = synth::blobs(300, 3, 3, 1.0, 2);
    let weights: Vec<f32> = (0..300).map(|i| (i % 3) as f32).collect();
    let rows: Vec<usize> = (0..300).flat_map(|i| std::iter::repeat_n(i, i % 3)).collect();
    let p = DecisionTreeParams::default().check().unwrap();
    let weighted = p.fit(&d.clone().with_weights(weights).unwrap()).unwrap();
    let duplicated = p.fit(&d.select(&rows)).unwrap();
    // Rows of weight 0 only add bin edges between training values: the same partitions.
    for &i in &rows {
        let r = d.features().row(i);
        assert_eq!(weighted.proba_of(r), duplicated.proba_of(r));
    }
}

#[test]
fn leaf_probabilities_are_class_fractions() {
    let d = Dataset::new(vec![0.0, 0.0, 0.0, 1.0], 1, vec![0, 1, 1, 2], 3).unwrap();
    let t = DecisionTreeParams::default().check().unwrap().fit(&d).unwrap();
    assert_eq!(t.proba_of(&[0.0]), &[1.0 / 3.0, 2.0 / 3.0, 0.0]);
    assert_eq!(t.proba_of(&[5.0]), &[0.0, 0.0, 1.0]);
    assert_eq!(t.predict_row(&[0.0]), 1);
}

#[test]
fn feature_sampling_is_seeded() {
    let d = synth::blobs(1000, 8, 4, 1.0, 3);
    let p = DecisionTreeParams::default().max_features(MaxFeatures::Sqrt);
    let a = p.clone().seed(1).check().unwrap().fit(&d).unwrap();
    let b = p.clone().seed(1).check().unwrap().fit(&d).unwrap();
    let c = p.seed(2).check().unwrap().fit(&d).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn invalid_params_are_rejected() {
    assert!(DecisionTreeParams::default().min_samples_split(1).check().is_err());
    assert!(DecisionTreeParams::default().max_depth(Some(0)).check().is_err());
    assert!(DecisionTreeParams::default().max_bins(1).check().is_err());
    assert!(DecisionTreeParams::default().max_features(MaxFeatures::Fraction(1.5)).check().is_err());
    assert!(DecisionTreeParams::default().max_features(MaxFeatures::Count(0)).check().is_err());
}

#[test]
fn serde_round_trip_and_bad_child() {
    let d = synth::blobs(200, 2, 2, 1.0, 4);
    let t = DecisionTreeParams::default().check().unwrap().fit(&d).unwrap();
    let json = serde_json::to_string(&t).unwrap();
    let back: DecisionTree = serde_json::from_str(&json).unwrap();
    assert_eq!(back, t);
    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    v["nodes"][0] = serde_json::json!(1_000_000);
    let err = serde_json::from_value::<DecisionTree>(v).unwrap_err().to_string();
    assert!(err.contains("nodes[0]: threshold 1000000 is out of range"), "{err}");
}

/// `grid_data` with row `i` repeated `1 + i % 3` times (the copies after all the originals),
/// and the same rows once each weighted by their copies.
fn duplicated_and_weighted() -> (Dataset, Dataset) {
    let d = grid_data();
    let copies = |i: usize| 1 + i % 3;
    let (mut f, mut l) = (Vec::new(), Vec::new());
    for round in 0..3 {
        for i in (0..d.n_rows()).filter(|&i| copies(i) > round) {
            f.extend_from_slice(d.features().row(i));
            l.push(d.labels()[i]);
        }
    }
    let duplicated = Dataset::new(f, 2, l, 3).unwrap();
    let weights = (0..d.n_rows()).map(|i| copies(i) as f32).collect();
    (duplicated, d.with_weights(weights).unwrap())
}

#[test]
fn repeated_rows_grow_the_tree_their_summed_weights_grow() {
    // Repeated rows are grown as one group; the tree is the one of the rows weighted by their
    // copies, with the random feature draws (one feature a node) in the same order.
    let (duplicated, weighted) = duplicated_and_weighted();
    for seed in 0..4 {
        let p = DecisionTreeParams::default().max_features(MaxFeatures::Count(1)).seed(seed).check().unwrap();
        let (a, b) = (p.fit(&duplicated).unwrap(), p.fit(&weighted).unwrap());
        assert_eq!(a, b, "seed {seed}");
        assert!(a.n_leaves() > 10);
    }
}

#[test]
fn min_samples_leaf_counts_repeated_rows_one_by_one() {
    let (duplicated, _) = duplicated_and_weighted();
    let t = DecisionTreeParams::default().min_samples_leaf(4).check().unwrap().fit(&duplicated).unwrap();
    let mut per_leaf = vec![0usize; t.n_leaves()];
    for r in duplicated.features().rows() {
        per_leaf[t.leaf_of(r)] += 1;
    }
    assert!(per_leaf.iter().all(|&c| c >= 4), "{:?}", per_leaf.iter().min());
    // Some leaf holds fewer than 4 distinct rows: the repeats counted.
    let distinct = grid_data();
    let mut distinct_per_leaf = vec![0usize; t.n_leaves()];
    for r in distinct.features().rows() {
        distinct_per_leaf[t.leaf_of(r)] += 1;
    }
    assert!(distinct_per_leaf.iter().any(|&c| c < 4));
}
