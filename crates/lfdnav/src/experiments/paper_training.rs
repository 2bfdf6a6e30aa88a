//! The paper's training figures (its accuracy, precision and fit times where its text gives
//! them) and `training.csv`, which sets each model's held-out metrics beside them.

use crate::training::Trained;

/// One of the paper's training figures (its text, section "Results"), where it gives one.
#[derive(Debug, Clone, Copy)]
pub struct PaperTraining {
    /// The model's name (`RF`, `RF-XGB`, ...).
    pub name: &'static str,
    /// `base`, `hard` or `soft`.
    pub kind: &'static str,
    /// Accuracy %.
    pub accuracy: Option<f64>,
    /// Precision % (the paper does not say how it is averaged).
    pub precision: Option<f64>,
    /// Fit seconds on the paper's machine.
    pub fit_s: Option<f64>,
}

const fn paper(
    name: &'static str,
    kind: &'static str,
    accuracy: Option<f64>,
    precision: Option<f64>,
    fit_s: Option<f64>,
) -> PaperTraining {
    PaperTraining { name, kind, accuracy, precision, fit_s }
}

/// The paper's training figures: RF and XGB accuracy, the best and worst soft and hard
/// precision, RF's fit time.
pub const PAPER_TRAINING: [PaperTraining; 6] = [
    paper("RF", "base", Some(95.4), None, Some(2.36)),
    paper("XGB", "base", Some(95.2), None, None),
    paper("RF-XGB", "soft", None, Some(96.0), None),
    paper("ADA-BAG", "soft", None, Some(82.0), None),
    paper("RF-XGB-ADA", "hard", None, Some(95.6), None),
    paper("ADA-BAG", "hard", None, Some(73.5), None),
];

/// The paper's accuracy %, precision % and fit seconds of a model, where it gives them.
pub fn paper_training(name: &str, kind: &str) -> (Option<f64>, Option<f64>, Option<f64>) {
    PAPER_TRAINING
        .iter()
        .find(|r| r.name == name && r.kind == kind)
        .map_or((None, None, None), |r| (r.accuracy, r.precision, r.fit_s))
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
}

/// `training.csv`: each model's held-out metrics (precision, recall and F1 as macro averages,
/// with the support-weighted precision and F1 beside them), its fit seconds, and the paper's
/// values where it gives them (empty elsewhere).
pub fn training_csv(trained: &[Trained]) -> String {
    let mut s = String::from(
        "model,kind,members,accuracy,precision_macro,recall_macro,f1_macro,precision_weighted,f1_weighted,fit_s,\
         paper_accuracy,paper_precision,paper_fit_s\n",
    );
    for t in trained {
        let m = &t.metrics;
        let (name, kind) = (t.spec.name(), t.spec.kind());
        let (pa, pp, pf) = paper_training(&name, kind);
        s.push_str(&format!(
            "{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{},{},{}\n",
            name,
            kind,
            t.spec.members().iter().map(|b| b.token()).collect::<Vec<_>>().join("+"),
            m.accuracy,
            m.macro_precision,
            m.macro_recall,
            m.macro_f1,
            m.precision,
            m.f1,
            t.fit_s,
            opt(pa),
            opt(pp),
            opt(pf),
        ));
    }
    s
}
