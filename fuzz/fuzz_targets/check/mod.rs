//! The check both model targets make of an accepted model.
use lfdnav_ml::Classifier;

/// Models wider than this are not predicted (a fuzzed header may claim any width; the row would
/// only be memory).
const MAX_CHECKED_FEATURES: usize = 1 << 16;

/// The probabilities `model` predicts on a fixed row of its width, checked to be finite, in
/// `[0, 1]` and to sum to 1 (within `1e-3`); `None` for a model wider than
/// [`MAX_CHECKED_FEATURES`].
pub fn distribution(model: &dyn Classifier) -> Option<Vec<f32>> {
    let n = model.n_features();
    if n > MAX_CHECKED_FEATURES {
        return None;
    }
    let row: Vec<f32> = (0..n).map(|i| ((i as f32) * 0.37).sin() * 10.0).collect();
    let mut out = vec![0.0f32; model.n_classes()];
    model.predict_proba_row(&row, &mut out);
    assert!(out.iter().all(|p| p.is_finite() && (0.0..=1.0).contains(p)), "{out:?}");
    let sum: f32 = out.iter().sum();
    assert!((sum - 1.0).abs() < 1e-3, "sum {sum}: {out:?}");
    Some(out)
}
