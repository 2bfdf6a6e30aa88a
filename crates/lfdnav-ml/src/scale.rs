//! Feature scalers: min-max to `[0, 1]` and standardisation to zero mean, unit variance
//! (scikit-learn's `MinMaxScaler` and `StandardScaler`; a constant feature gets scale 1).
//! Non-finite values are errors that name the row and feature.

use serde::{Deserialize, Serialize};

use crate::dataset::FeaturesView;
use crate::error::{MlError, Result};

fn check_finite(x: FeaturesView<'_>) -> Result<()> {
    if let Some(k) = x.as_slice().iter().position(|v| !v.is_finite()) {
        let nf = x.n_features();
        return Err(MlError::InvalidData(format!(
            "row {}, feature {}: value {} is not finite",
            k / nf,
            k % nf,
            x.as_slice()[k]
        )));
    }
    if x.n_rows() == 0 {
        return Err(MlError::InvalidData("no rows to fit a scaler on".into()));
    }
    Ok(())
}

/// Which scaler to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScalerKind {
    /// [`Scaler`] with `(x - min) / (max - min)`.
    MinMax,
    /// [`Scaler`] with `(x - mean) / std` (population std).
    Standard,
}

/// A fitted affine per-feature scaler `x' = (x - offset) * scale`.
///
/// ```
/// use lfdnav_ml::{scale::{Scaler, ScalerKind}, FeaturesView};
/// let x = FeaturesView::new(&[0.0, 10.0, 2.0, 10.0, 4.0, 10.0], 2).unwrap();
/// let s = Scaler::fit(ScalerKind::MinMax, x).unwrap();
/// assert_eq!(s.transform(x).unwrap(), vec![0.0, 0.0, 0.5, 0.0, 1.0, 0.0]);
/// assert!(Scaler::fit(ScalerKind::Standard, FeaturesView::new(&[f32::NAN], 1).unwrap()).is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ScalerRepr")]
pub struct Scaler {
    kind: ScalerKind,
    offset: Vec<f32>,
    scale: Vec<f32>,
}

impl Scaler {
    /// Fits a scaler of `kind` on `x`.
    pub fn fit(kind: ScalerKind, x: FeaturesView<'_>) -> Result<Scaler> {
        check_finite(x)?;
        let nf = x.n_features();
        let n = x.n_rows() as f64;
        let (mut offset, mut scale) = (Vec::with_capacity(nf), Vec::with_capacity(nf));
        for f in 0..nf {
            let col = (0..x.n_rows()).map(|i| x.get(i, f) as f64);
            let (o, range) = match kind {
                ScalerKind::MinMax => {
                    let (lo, hi) =
                        col.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
                    (lo, hi - lo)
                }
                ScalerKind::Standard => {
                    let mean = col.clone().sum::<f64>() / n;
                    let var = col.map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
                    (mean, var.sqrt())
                }
            };
            offset.push(o as f32);
            scale.push(if range > 0.0 { (1.0 / range) as f32 } else { 1.0 });
        }
        Ok(Scaler { kind, offset, scale })
    }

    /// The kind of scaler.
    pub fn kind(&self) -> ScalerKind {
        self.kind
    }
    /// Number of features.
    pub fn n_features(&self) -> usize {
        self.offset.len()
    }

    /// Scales one row into `out` (both of length `n_features`; no checks, no allocation).
    #[inline]
    pub fn transform_row(&self, row: &[f32], out: &mut [f32]) {
        for (((o, &x), &m), &s) in out.iter_mut().zip(row).zip(&self.offset).zip(&self.scale) {
            *o = (x - m) * s;
        }
    }

    /// Scales every row. Errors on a width mismatch or a non-finite value.
    pub fn transform(&self, x: FeaturesView<'_>) -> Result<Vec<f32>> {
        crate::classifier::check_width(self.n_features(), x)?;
        check_finite(x)?;
        let mut out = vec![0f32; x.as_slice().len()];
        for (row, o) in x.rows().zip(out.chunks_mut(self.n_features())) {
            self.transform_row(row, o);
        }
        Ok(out)
    }
}

/// What [`Scaler`] deserializes from, before checks.
#[derive(Deserialize)]
struct ScalerRepr {
    kind: ScalerKind,
    offset: Vec<f32>,
    scale: Vec<f32>,
}

impl TryFrom<ScalerRepr> for Scaler {
    type Error = String;
    fn try_from(r: ScalerRepr) -> std::result::Result<Scaler, String> {
        if r.offset.len() != r.scale.len() || r.offset.is_empty() {
            return Err(format!("offset has {} values, scale {}", r.offset.len(), r.scale.len()));
        }
        if let Some(i) = r.offset.iter().position(|v| !v.is_finite()) {
            return Err(format!("offset[{i}] is not finite"));
        }
        if let Some(i) = r.scale.iter().position(|v| !v.is_finite()) {
            return Err(format!("scale[{i}] is not finite"));
        }
        Ok(Scaler { kind: r.kind, offset: r.offset, scale: r.scale })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_scaler_gives_zero_mean_unit_variance() {
        let data: Vec<f32> = (0..100).flat_map(|i| [i as f32, 5.0, (i * i) as f32]).collect();
        let x = FeaturesView::new(&data, 3).unwrap();
        let s = Scaler::fit(ScalerKind::Standard, x).unwrap();
        let t = s.transform(x).unwrap();
        for f in [0, 2] {
            let col: Vec<f64> = t.iter().skip(f).step_by(3).map(|&v| v as f64).collect();
            let mean = col.iter().sum::<f64>() / 100.0;
            let var = col.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 100.0;
            assert!(mean.abs() < 1e-5 && (var - 1.0).abs() < 1e-4, "{mean} {var}");
        }
        assert!(t.iter().skip(1).step_by(3).all(|&v| v == 0.0), "constant feature maps to 0");
        assert!(s.transform(FeaturesView::new(&[1.0, f32::INFINITY, 2.0], 3).unwrap()).is_err());
        assert!(s.transform(FeaturesView::new(&[1.0, 2.0], 2).unwrap()).is_err());
    }
}
