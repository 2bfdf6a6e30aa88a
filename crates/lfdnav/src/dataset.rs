//! Demonstration rows as an ml [`Dataset`]: the features of a [`FeatureSet`] and the expert's
//! action as the label.

use crate::error::{invalid, Result};
use crate::N_ACTIONS;
use lfdnav_core::demos::DemoRow;
use lfdnav_core::memory::FeatureSet;
use lfdnav_ml::Dataset;

/// The rows of `rows` as a data set on the features of `set`, in order. Every set but the
/// paper's needs each row's [`DemoRow::memory`], and the sets beyond `memory` its recall
/// ([`FeatureSet::first_missing`]): a row without them is an error naming the row and the column.
pub fn rows_dataset(rows: &[DemoRow], set: FeatureSet) -> Result<Dataset> {
    let mut features = Vec::with_capacity(rows.len() * set.len());
    let mut labels = Vec::with_capacity(rows.len());
    for r in rows {
        if let Some(column) = set.first_missing(r.memory.as_ref()) {
            invalid!(
                "map {} route {} step {}: the row has no {column} column, which the {set} feature set \
                 needs (demonstrations recorded before it existed: rerun `lfdnav demos`)",
                r.map,
                r.route,
                r.step
            );
        }
        set.extend_row(&r.features, r.memory.unwrap_or_default(), &mut features);
        labels.push(r.label.index() as u32);
    }
    Ok(Dataset::new(features, set.len(), labels, N_ACTIONS)?)
}

/// How many rows carry each label (action), in [`lfdnav_core::Action::ALL`] order.
pub fn action_counts(rows: &[DemoRow]) -> [usize; N_ACTIONS] {
    let mut counts = [0usize; N_ACTIONS];
    for r in rows {
        counts[r.label.index()] += 1;
    }
    counts
}

/// `rows.dataset(set)`: [`rows_dataset`] as a method of a slice of rows.
pub trait RowsDataset {
    /// The rows as a data set on the features of `set`.
    fn dataset(&self, set: FeatureSet) -> Result<Dataset>;
}

impl RowsDataset for [DemoRow] {
    fn dataset(&self, set: FeatureSet) -> Result<Dataset> {
        rows_dataset(self, set)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lfdnav_core::{Action, MemoryState};

    #[test]
    fn rows_become_a_dataset_in_order() {
        let memory = Some(MemoryState { prev: Some(Action::Right45), visits: 2, recall: None });
        let row = |a: Action, x: f32| DemoRow {
            map: "m".into(),
            route: 0,
            step: 0,
            features: [x; 11],
            memory,
            label: a,
        };
        let rows = [row(Action::Left90, 1.0), row(Action::Back, 2.5)];
        let d = rows.dataset(FeatureSet::Paper).unwrap();
        assert_eq!((d.n_rows(), d.n_features(), d.n_classes()), (2, 11, 8));
        assert_eq!(d.labels(), &[3, 7]);
        assert_eq!(d.features().row(1), &[2.5; 11]);
        let d = rows_dataset(&rows, FeatureSet::Memory).unwrap();
        assert_eq!(d.n_features(), 13);
        assert_eq!(&d.features().row(1)[10..], &[2.5, 1.0, 2.0]);
        let old = DemoRow { memory: None, ..row(Action::Back, 1.0) };
        assert_eq!(rows_dataset(std::slice::from_ref(&old), FeatureSet::Paper).unwrap().n_features(), 11);
        let e = rows_dataset(&[old], FeatureSet::Memory).unwrap_err().to_string();
        assert!(e.contains("map m route 0 step 0: the row has no prev column, which the memory"), "{e}");
        let e = rows_dataset(&rows, FeatureSet::Frontier).unwrap_err().to_string();
        assert!(e.contains("no u1 column, which the frontier feature set needs"), "{e}");
        let recall = lfdnav_core::memory::Recall { stall: 6, ..Default::default() };
        let full = DemoRow {
            memory: memory.map(|m| MemoryState { recall: Some(recall), ..m }),
            ..row(Action::Back, 1.0)
        };
        let d = rows_dataset(&[full], FeatureSet::Stall).unwrap();
        assert_eq!(d.features().row(0)[11..], [6.0]);
    }
}
