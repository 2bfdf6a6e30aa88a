//! CART decision tree classifier on a flat node arena.
//!
//! Features are binned once into at most 256 quantile bins ([`binning`]); splits are searched on
//! bin histograms ([`grow`](self)), and each split is stored as a raw `f32` threshold with the rule
//! **`x <= threshold` goes left**. Nodes live in one `Vec<Node>` with `u32` child indices
//! (children are allocated in pairs after their parent, so a child index is always larger than
//! its parent's); leaf class distributions live in one flat `Vec<f32>`.

pub mod binning;
pub mod blocked;
mod grow;
pub mod params;
pub mod ranked_blocks;

use serde::{Deserialize, Serialize};

pub use binning::BinnedFeatures;
pub use blocked::BlockedForest;
pub use params::{Criterion, DecisionTreeParams, DecisionTreeValidParams, MaxFeatures};

use crate::classifier::{check_weights, Classifier, Fit, WeightedFit};
use crate::dataset::Dataset;
use crate::error::Result;

/// The `feature` of a leaf node.
pub const LEAF: u32 = u32::MAX;

/// One node of the arena. Internal: `row[feature] <= threshold` → `left`, else `right`. Leaf:
/// `feature == LEAF` and `left` is the leaf's index into the class distributions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// Feature index, or [`LEAF`].
    pub feature: u32,
    /// Split threshold (unused in a leaf).
    pub threshold: f32,
    /// Left child, or the leaf index in a leaf.
    pub left: u32,
    /// Right child (0 in a leaf).
    pub right: u32,
}

impl Node {
    fn leaf(index: u32) -> Node {
        Node { feature: LEAF, threshold: 0.0, left: index, right: 0 }
    }
    /// Whether this node is a leaf.
    pub fn is_leaf(&self) -> bool {
        self.feature == LEAF
    }
}

/// A fitted CART tree.
///
/// ```
/// use lfdnav_ml::{tree::DecisionTreeParams, Classifier, Dataset, Fit};
/// let d = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![0, 0, 1, 1], 2).unwrap();
/// let tree = DecisionTreeParams::default().check().unwrap().fit(&d).unwrap();
/// assert_eq!(tree.predict_row(&[0.4]), 0);
/// assert_eq!(tree.predict_row(&[2.6]), 1);
/// assert_eq!(tree.nodes()[0].threshold, 1.5);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TreeRepr", into = "TreeRepr")]
pub struct DecisionTree {
    nodes: Vec<Node>,
    values: Vec<f32>,
    n_features: usize,
    n_classes: usize,
}

impl DecisionTree {
    /// The node arena; the root is node 0.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }
    /// Number of leaves.
    pub fn n_leaves(&self) -> usize {
        self.values.len() / self.n_classes.max(1)
    }
    /// Depth of the deepest leaf (a lone root leaf has depth 0).
    pub fn depth(&self) -> usize {
        let mut depth = vec![0usize; self.nodes.len()];
        let mut max = 0;
        for (i, n) in self.nodes.iter().enumerate() {
            if !n.is_leaf() {
                depth[n.left as usize] = depth[i] + 1;
                depth[n.right as usize] = depth[i] + 1;
                max = max.max(depth[i] + 1);
            }
        }
        max
    }
    /// Class distribution of leaf `leaf`.
    pub fn leaf_proba(&self, leaf: usize) -> &[f32] {
        &self.values[leaf * self.n_classes..(leaf + 1) * self.n_classes]
    }
    /// Index of the leaf `row` falls into.
    #[inline]
    pub fn leaf_of(&self, row: &[f32]) -> usize {
        let mut node = self.nodes[0];
        while node.feature != LEAF {
            let next = if row[node.feature as usize] <= node.threshold { node.left } else { node.right };
            node = self.nodes[next as usize];
        }
        node.left as usize
    }
    /// Class distribution of the leaf `row` falls into (no copy).
    #[inline]
    pub fn proba_of(&self, row: &[f32]) -> &[f32] {
        self.leaf_proba(self.leaf_of(row))
    }
}

impl Classifier for DecisionTree {
    fn n_features(&self) -> usize {
        self.n_features
    }
    fn n_classes(&self) -> usize {
        self.n_classes
    }
    fn predict_proba_row(&self, row: &[f32], out: &mut [f32]) {
        out.copy_from_slice(self.proba_of(row));
    }
    /// The arg-max of the leaf's distribution, read in place (no copy).
    fn predict_row(&self, row: &[f32]) -> usize {
        crate::classifier::argmax(self.proba_of(row))
    }
}

/// Data prepared once for tree fitting: the binned features.
pub type PreparedBins = BinnedFeatures;

impl Fit for DecisionTreeValidParams {
    type Model = DecisionTree;
    fn fit(&self, data: &Dataset) -> Result<DecisionTree> {
        let prepared = self.prepare(data)?;
        let ones;
        let weights = match data.weights() {
            Some(w) => w,
            None => {
                ones = vec![1f32; data.n_rows()];
                &ones
            }
        };
        self.fit_weighted(&prepared, data, weights, self.seed())
    }
}

impl WeightedFit for DecisionTreeValidParams {
    type Prepared = BinnedFeatures;
    fn prepare(&self, data: &Dataset) -> Result<BinnedFeatures> {
        Ok(BinnedFeatures::new(data.features(), self.max_bins()))
    }
    fn fit_weighted(
        &self,
        prepared: &BinnedFeatures,
        data: &Dataset,
        weights: &[f32],
        seed: u64,
    ) -> Result<DecisionTree> {
        check_weights(weights, data.n_rows())?;
        if prepared.n_rows() != data.n_rows() || prepared.n_features() != data.n_features() {
            return Err(crate::MlError::InvalidData(
                "the prepared bins do not belong to this data set".into(),
            ));
        }
        Ok(grow::grow(&self.with_seed(seed), prepared, data.labels(), weights, data.n_classes()))
    }
}

/// The serialized form of a tree: parallel node arrays (`feature` -1 marks a leaf, whose `left`
/// is its index in `leaves`) and one probability vector per leaf.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct TreeRepr {
    n_features: usize,
    n_classes: usize,
    feature: Vec<i64>,
    threshold: Vec<f32>,
    left: Vec<u32>,
    right: Vec<u32>,
    leaves: Vec<Vec<f32>>,
}

impl From<DecisionTree> for TreeRepr {
    fn from(t: DecisionTree) -> TreeRepr {
        TreeRepr {
            n_features: t.n_features,
            n_classes: t.n_classes,
            feature: t.nodes.iter().map(|n| if n.is_leaf() { -1 } else { n.feature as i64 }).collect(),
            threshold: t.nodes.iter().map(|n| n.threshold).collect(),
            left: t.nodes.iter().map(|n| n.left).collect(),
            right: t.nodes.iter().map(|n| n.right).collect(),
            leaves: t.values.chunks(t.n_classes.max(1)).map(|c| c.to_vec()).collect(),
        }
    }
}

impl TryFrom<TreeRepr> for DecisionTree {
    type Error = String;
    fn try_from(r: TreeRepr) -> std::result::Result<DecisionTree, String> {
        let n = r.feature.len();
        if n == 0 {
            return Err("the tree has no nodes".into());
        }
        if r.n_features == 0 || r.n_classes == 0 {
            return Err("n_features and n_classes must be at least 1".into());
        }
        for (name, len) in
            [("threshold", r.threshold.len()), ("left", r.left.len()), ("right", r.right.len())]
        {
            if len != n {
                return Err(format!("{name} has {len} entries, feature has {n}"));
            }
        }
        let mut nodes = Vec::with_capacity(n);
        for i in 0..n {
            let (f, thr, l, rt) = (r.feature[i], r.threshold[i], r.left[i], r.right[i]);
            if f == -1 {
                if l as usize >= r.leaves.len() {
                    return Err(format!(
                        "nodes[{i}].left: leaf index {l} is out of range ({} leaves)",
                        r.leaves.len()
                    ));
                }
                nodes.push(Node::leaf(l));
                continue;
            }
            if f < 0 || f as usize >= r.n_features {
                return Err(format!("nodes[{i}].feature: {f} is out of range ({} features)", r.n_features));
            }
            if !thr.is_finite() {
                return Err(format!("nodes[{i}].threshold: {thr} is not finite"));
            }
            for (name, c) in [("left", l), ("right", rt)] {
                if c as usize >= n || c as usize <= i {
                    return Err(format!(
                        "nodes[{i}].{name}: child {c} is out of range (must be in {}..{n})",
                        i + 1
                    ));
                }
            }
            nodes.push(Node { feature: f as u32, threshold: thr, left: l, right: rt });
        }
        let mut values = Vec::with_capacity(r.leaves.len() * r.n_classes);
        for (j, p) in r.leaves.iter().enumerate() {
            if p.len() != r.n_classes {
                return Err(format!("leaves[{j}]: {} probabilities, expected {}", p.len(), r.n_classes));
            }
            if p.iter().any(|v| !v.is_finite() || *v < 0.0) {
                return Err(format!("leaves[{j}]: probabilities must be finite and >= 0"));
            }
            values.extend_from_slice(p);
        }
        Ok(DecisionTree { nodes, values, n_features: r.n_features, n_classes: r.n_classes })
    }
}

#[cfg(test)]
mod tests;
