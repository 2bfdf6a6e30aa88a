//! A scaler followed by a classifier, itself a [`Classifier`].

use serde::{Deserialize, Serialize};

use crate::classifier::{Classifier, Fit};
use crate::dataset::Dataset;
use crate::error::Result;
use crate::scale::{Scaler, ScalerKind};

/// Scales each row, then classifies it.
///
/// ```
/// use lfdnav_ml::{pipeline::Pipeline, scale::ScalerKind, tree::DecisionTreeParams, synth, Classifier};
/// let d = synth::blobs(200, 2, 2, 3.0, 1);
/// let p = Pipeline::fit(ScalerKind::Standard, &DecisionTreeParams::default().check().unwrap(), &d).unwrap();
/// assert_eq!(p.n_features(), 2);
/// let acc = lfdnav_ml::metrics::accuracy(d.labels(), &p.predict(d.features()).unwrap()).unwrap();
/// assert_eq!(acc, 1.0);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PipelineIn")]
#[serde(bound(deserialize = "C: serde::de::DeserializeOwned + Classifier"))]
pub struct Pipeline<C> {
    scaler: Scaler,
    classifier: C,
}

impl<C: Classifier> Pipeline<C> {
    /// A pipeline from a fitted scaler and a classifier fitted on scaled data.
    pub fn new(scaler: Scaler, classifier: C) -> Result<Self> {
        if scaler.n_features() != classifier.n_features() {
            return Err(crate::MlError::InvalidData(format!(
                "the scaler has {} features, the classifier {}",
                scaler.n_features(),
                classifier.n_features()
            )));
        }
        Ok(Pipeline { scaler, classifier })
    }

    /// Fits a scaler of `kind` on `data`, then `params` on the scaled data.
    pub fn fit<P: Fit<Model = C>>(kind: ScalerKind, params: &P, data: &Dataset) -> Result<Self> {
        let scaler = Scaler::fit(kind, data.features())?;
        let scaled = scaler.transform(data.features())?;
        let mut d = Dataset::new(scaled, data.n_features(), data.labels().to_vec(), data.n_classes())?;
        if let Some(w) = data.weights() {
            d = d.with_weights(w.to_vec())?;
        }
        Pipeline::new(scaler, params.fit(&d)?)
    }

    /// The scaler.
    pub fn scaler(&self) -> &Scaler {
        &self.scaler
    }
    /// The classifier.
    pub fn classifier(&self) -> &C {
        &self.classifier
    }
}

impl<C: Classifier> Classifier for Pipeline<C> {
    fn n_features(&self) -> usize {
        self.classifier.n_features()
    }
    fn n_classes(&self) -> usize {
        self.classifier.n_classes()
    }
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        let nf = row.len();
        let mut stack = [0f32; 64];
        let mut heap;
        let buf: &mut [f32] = if nf <= 64 {
            &mut stack[..nf]
        } else {
            heap = vec![0f32; nf];
            &mut heap
        };
        self.scaler.transform_row(row, buf);
        self.classifier.predict_proba_row(buf, out);
    }
}

/// What [`Pipeline`] deserializes from, before checks.
#[derive(Deserialize)]
pub struct PipelineIn {
    scaler: Scaler,
    classifier: serde_json::Value,
}

impl<C: serde::de::DeserializeOwned + Classifier> TryFrom<PipelineIn> for Pipeline<C> {
    type Error = String;
    fn try_from(r: PipelineIn) -> std::result::Result<Self, String> {
        let classifier = C::deserialize(r.classifier).map_err(|e| format!("classifier: {e}"))?;
        Pipeline::new(r.scaler, classifier).map_err(|e| e.to_string())
    }
}
