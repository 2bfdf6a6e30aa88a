//! Classification metrics, as scikit-learn computes them: accuracy, the confusion matrix, and
//! precision / recall / F1 averaged over classes (`macro` or `weighted`, `zero_division=0`).
//!
//! As in scikit-learn, the averages run over the classes that occur in `y_true` or `y_pred`.

use crate::error::{MlError, Result};

/// A class label: `u32` (as in [`Dataset`](crate::Dataset)) or `usize` (as predicted).
pub trait Label: Copy {
    /// The label as an index.
    fn index(self) -> usize;
}
impl Label for u32 {
    fn index(self) -> usize {
        self as usize
    }
}
impl Label for usize {
    fn index(self) -> usize {
        self
    }
}

fn check_lengths(a: usize, b: usize) -> Result<()> {
    if a != b {
        return Err(MlError::InvalidData(format!("{a} true labels but {b} predictions")));
    }
    if a == 0 {
        return Err(MlError::InvalidData("no labels".into()));
    }
    Ok(())
}

/// Fraction of equal labels.
///
/// ```
/// assert_eq!(lfdnav_ml::metrics::accuracy(&[0u32, 1, 2, 2], &[0usize, 1, 1, 2]).unwrap(), 0.75);
/// ```
pub fn accuracy<T: Label, P: Label>(y_true: &[T], y_pred: &[P]) -> Result<f64> {
    check_lengths(y_true.len(), y_pred.len())?;
    let ok = y_true.iter().zip(y_pred).filter(|(t, p)| t.index() == p.index()).count();
    Ok(ok as f64 / y_true.len() as f64)
}

/// `n_classes × n_classes` counts: row = true class, column = predicted class.
///
/// ```
/// let m = lfdnav_ml::metrics::confusion_matrix(&[0u32, 1, 1], &[0usize, 0, 1], 2).unwrap();
/// assert_eq!(m, vec![vec![1, 0], vec![1, 1]]);
/// ```
pub fn confusion_matrix<T: Label, P: Label>(
    y_true: &[T],
    y_pred: &[P],
    n_classes: usize,
) -> Result<Vec<Vec<u64>>> {
    check_lengths(y_true.len(), y_pred.len())?;
    let mut m = vec![vec![0u64; n_classes]; n_classes];
    for (i, (t, p)) in y_true.iter().zip(y_pred).enumerate() {
        let (t, p) = (t.index(), p.index());
        if t >= n_classes || p >= n_classes {
            return Err(MlError::InvalidData(format!("row {i}: label {t} or prediction {p} >= {n_classes}")));
        }
        m[t][p] += 1;
    }
    Ok(m)
}

/// How per-class scores are averaged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Average {
    /// Unweighted mean over classes.
    Macro,
    /// Mean weighted by each class's support (its count in `y_true`).
    Weighted,
}

/// Averaged precision, recall and F1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scores {
    /// Precision `tp / (tp + fp)`.
    pub precision: f64,
    /// Recall `tp / (tp + fn)`.
    pub recall: f64,
    /// F1 `2 tp / (2 tp + fp + fn)`.
    pub f1: f64,
}

/// Precision, recall and F1 over the classes present in `y_true` or `y_pred`, with 0 for a
/// zero denominator (scikit-learn's `zero_division=0`).
///
/// ```
/// use lfdnav_ml::metrics::{precision_recall_f1, Average};
/// let s = precision_recall_f1(&[0u32, 0, 1, 1], &[0usize, 1, 1, 1], 2, Average::Macro).unwrap();
/// assert!((s.precision - (1.0 + 2.0 / 3.0) / 2.0).abs() < 1e-12);
/// assert!((s.recall - 0.75).abs() < 1e-12);
/// ```
pub fn precision_recall_f1<T: Label, P: Label>(
    y_true: &[T],
    y_pred: &[P],
    n_classes: usize,
    average: Average,
) -> Result<Scores> {
    let m = confusion_matrix(y_true, y_pred, n_classes)?;
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 0.0 };
    let (mut p_sum, mut r_sum, mut f_sum, mut w_sum) = (0.0, 0.0, 0.0, 0.0);
    for c in 0..n_classes {
        let tp = m[c][c] as f64;
        let support: f64 = m[c].iter().sum::<u64>() as f64;
        let predicted: f64 = m.iter().map(|row| row[c]).sum::<u64>() as f64;
        if support == 0.0 && predicted == 0.0 {
            continue;
        }
        let w = match average {
            Average::Macro => 1.0,
            Average::Weighted => support,
        };
        p_sum += w * ratio(tp, predicted);
        r_sum += w * ratio(tp, support);
        f_sum += w * ratio(2.0 * tp, predicted + support);
        w_sum += w;
    }
    Ok(Scores { precision: ratio(p_sum, w_sum), recall: ratio(r_sum, w_sum), f1: ratio(f_sum, w_sum) })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values from scikit-learn 1.x on y_true = [0,1,2,0,1,2,2], y_pred = [0,2,1,0,0,2,2]
    /// (labels 3 of n_classes = 4 absent: excluded from the averages).
    #[test]
    fn matches_sklearn() {
        let t = [0u32, 1, 2, 0, 1, 2, 2];
        let p = [0usize, 2, 1, 0, 0, 2, 2];
        let m = precision_recall_f1(&t, &p, 4, Average::Macro).unwrap();
        // per class: p = [2/3, 0, 2/3], r = [1, 0, 2/3], f1 = [0.8, 0, 2/3]
        assert!((m.precision - 4.0 / 9.0).abs() < 1e-12);
        assert!((m.recall - 5.0 / 9.0).abs() < 1e-12);
        assert!((m.f1 - (0.8 + 2.0 / 3.0) / 3.0).abs() < 1e-12);
        let w = precision_recall_f1(&t, &p, 4, Average::Weighted).unwrap();
        assert!((w.precision - (2.0 * 2.0 / 3.0 + 3.0 * 2.0 / 3.0) / 7.0).abs() < 1e-12);
        assert!((w.recall - 4.0 / 7.0).abs() < 1e-12);
        assert!((w.f1 - (2.0 * 0.8 + 3.0 * 2.0 / 3.0) / 7.0).abs() < 1e-12);
    }

    #[test]
    fn errors_on_bad_input() {
        assert!(accuracy(&[0u32], &[0usize, 1]).is_err());
        assert!(accuracy::<u32, usize>(&[], &[]).is_err());
        assert!(confusion_matrix(&[5u32], &[0usize], 2).is_err());
    }
}
