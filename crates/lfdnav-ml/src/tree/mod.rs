//! CART decision tree classifier on a flat node arena.
//!
//! Features are binned once into at most 256 quantile bins ([`binning`]); splits are searched on
//! bin histograms ([`grow`](self)), and each split is stored as a raw `f32` threshold with the rule
//! **`x <= threshold` goes left**. Nodes live in one `Vec<Node>` with `u32` child indices
//! (children are allocated in pairs after their parent, so a child index is always larger than
//! its parent's); leaf class distributions live in one flat `Vec<f32>`.

pub mod alike;
pub mod binning;
mod block_layout;
pub mod blocked;
mod flat;
mod grow;
pub mod params;
pub mod ranked_blocks;

use serde::{Deserialize, Serialize};

pub use alike::AlikeRows;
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
///
/// Predictions walk a compact copy of the arena in walk order (the private `tree/flat.rs`), built once, at the
/// first prediction (a forest, which walks its own layout, never builds it); it is derived, not
/// saved, and a tree whose arena does not fit it walks the arena.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(try_from = "TreeRepr", into = "TreeRepr")]
pub struct DecisionTree {
    nodes: Vec<Node>,
    values: Vec<f32>,
    n_features: usize,
    n_classes: usize,
    flat: std::sync::OnceLock<Option<flat::FlatTree>>,
}

impl PartialEq for DecisionTree {
    /// Trees are equal when their arenas and distributions are (the walk order is derived).
    fn eq(&self, other: &Self) -> bool {
        self.nodes == other.nodes
            && self.values == other.values
            && self.n_features == other.n_features
            && self.n_classes == other.n_classes
    }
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
    /// A tree of these parts (the walk order is built at its first prediction).
    pub(crate) fn from_parts(
        nodes: Vec<Node>,
        values: Vec<f32>,
        n_features: usize,
        n_classes: usize,
    ) -> Self {
        DecisionTree { nodes, values, n_features, n_classes, flat: std::sync::OnceLock::new() }
    }
    /// The walk-order layout, built at the first call.
    #[inline]
    fn flat(&self) -> Option<&flat::FlatTree> {
        self.flat.get_or_init(|| flat::FlatTree::build(self)).as_ref()
    }
    /// Index of the leaf `row` falls into.
    #[inline]
    pub fn leaf_of(&self, row: &[f32]) -> usize {
        match self.flat() {
            Some(f) => f.leaf_of(row),
            None => self.leaf_of_arena(row),
        }
    }
    /// Index of the leaf `row` falls into, by walking the arena: the reference the walk-order
    /// layout equals.
    #[inline]
    pub fn leaf_of_arena(&self, row: &[f32]) -> usize {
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
    /// The arg-max of the leaf's distribution (recorded per leaf in the walk order).
    fn predict_row(&self, row: &[f32]) -> usize {
        match self.flat() {
            Some(f) => f.class_of(row),
            None => crate::classifier::argmax(self.proba_of(row)),
        }
    }
}

/// Data prepared once for tree fitting (and shared by the trees of an ensemble): the binned
/// features and the groups of rows alike in their codes and class, which are grown as one row.
#[derive(Debug, Clone)]
pub struct PreparedBins {
    bins: BinnedFeatures,
    alike: AlikeRows,
}

impl PreparedBins {
    /// Bins `data`'s features into at most `max_bins` bins and groups its alike rows.
    pub fn new(data: &Dataset, max_bins: usize) -> Result<Self> {
        let bins = BinnedFeatures::new(data.features(), max_bins);
        let alike = AlikeRows::new(&bins, data.labels())?;
        Ok(PreparedBins { bins, alike })
    }

    /// The binned features.
    pub fn bins(&self) -> &BinnedFeatures {
        &self.bins
    }

    /// The groups of rows alike to a tree.
    pub fn alike(&self) -> &AlikeRows {
        &self.alike
    }
}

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
    type Prepared = PreparedBins;
    fn prepare(&self, data: &Dataset) -> Result<PreparedBins> {
        PreparedBins::new(data, self.max_bins())
    }
    fn fit_weighted(
        &self,
        prepared: &PreparedBins,
        data: &Dataset,
        weights: &[f32],
        seed: u64,
    ) -> Result<DecisionTree> {
        check_weights(weights, data.n_rows())?;
        let bins = &prepared.bins;
        if bins.n_rows() != data.n_rows()
            || bins.n_features() != data.n_features()
            || prepared.alike.n_rows() != data.n_rows()
        {
            return Err(crate::MlError::InvalidData(
                "the prepared bins do not belong to this data set".into(),
            ));
        }
        Ok(grow::grow(&self.with_seed(seed), prepared, data.labels(), weights, data.n_classes()))
    }
}

/// The serialized form of a tree, in one of two shapes (told apart by their fields).
///
/// Version 2 (written): the nodes in preorder (left subtree first), one integer each in `nodes`:
/// a split is `g >= 0`, the index of its threshold in the tree's table `thresholds` (each
/// feature's sorted distinct thresholds, `thresholds[f]`, concatenated: `g` names the feature
/// and the threshold); a leaf is `-1 - c` for a pure leaf of class `c` (probability exactly 1
/// for `c`, `+0` elsewhere) or `-1 - n_classes - m` for row `m` of `mixed`, the tree's distinct
/// other distributions (`n_classes` values each). The children of a split are implicit (the
/// next node and the node after its left subtree) and so are the leaf indices: the arena is
/// rebuilt in the order a fit makes it (children allocated in pairs, leaves numbered in
/// preorder), so a fitted tree reads back equal.
///
/// Version 1 (read): parallel node arrays `feature` (-1 marks a leaf, whose `left` is its index
/// in `leaves`), `threshold`, `left`, `right`, and one probability vector per leaf.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct TreeRepr {
    n_features: usize,
    n_classes: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    thresholds: Option<Vec<Vec<f32>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    nodes: Option<Vec<i64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    mixed: Option<Vec<f32>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    feature: Option<Vec<i64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    threshold: Option<Vec<f32>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    left: Option<Vec<u32>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    right: Option<Vec<u32>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    leaves: Option<Vec<Vec<f32>>>,
}

impl From<DecisionTree> for TreeRepr {
    fn from(t: DecisionTree) -> TreeRepr {
        let k = t.n_classes.max(1);
        // Each feature's distinct thresholds (by bits, so that -0.0 and 0.0 both stay exact).
        let mut per_feature: Vec<Vec<f32>> = vec![Vec::new(); t.n_features];
        for n in t.nodes.iter().filter(|n| !n.is_leaf()) {
            per_feature[n.feature as usize].push(n.threshold);
        }
        for ts in &mut per_feature {
            ts.sort_unstable_by(f32::total_cmp);
            ts.dedup_by(|a, b| a.to_bits() == b.to_bits());
        }
        let mut starts = Vec::with_capacity(t.n_features);
        let mut total = 0i64;
        for ts in &per_feature {
            starts.push(total);
            total += ts.len() as i64;
        }
        let mut mixed: Vec<f32> = Vec::new();
        let mut mixed_rows: std::collections::HashMap<Vec<u32>, i64> = std::collections::HashMap::new();
        let mut codes = Vec::with_capacity(t.nodes.len());
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let n = t.nodes[i];
            if n.is_leaf() {
                let proba = t.leaf_proba(n.left as usize);
                let code = match block_layout::pure_class(proba) {
                    Some(c) => c as i64,
                    None => {
                        let key: Vec<u32> = proba.iter().map(|v| v.to_bits()).collect();
                        let next = mixed_rows.len() as i64;
                        let m = *mixed_rows.entry(key).or_insert_with(|| {
                            mixed.extend_from_slice(proba);
                            next
                        });
                        k as i64 + m
                    }
                };
                codes.push(-1 - code);
            } else {
                let ts = &per_feature[n.feature as usize];
                let r = ts.binary_search_by(|c| c.total_cmp(&n.threshold)).expect("collected above");
                codes.push(starts[n.feature as usize] + r as i64);
                stack.push(n.right as usize);
                stack.push(n.left as usize);
            }
        }
        TreeRepr {
            n_features: t.n_features,
            n_classes: t.n_classes,
            thresholds: Some(per_feature),
            nodes: Some(codes),
            mixed: Some(mixed),
            ..TreeRepr::default()
        }
    }
}

impl TryFrom<TreeRepr> for DecisionTree {
    type Error = String;
    fn try_from(r: TreeRepr) -> std::result::Result<DecisionTree, String> {
        if r.n_features == 0 || r.n_classes == 0 {
            return Err("n_features and n_classes must be at least 1".into());
        }
        if r.n_classes > crate::MAX_CLASSES {
            return Err(format!("n_classes {} is more than {}", r.n_classes, crate::MAX_CLASSES));
        }
        match (r.nodes.is_some(), r.feature.is_some()) {
            (true, false) => from_preorder(r),
            (false, true) => from_arrays(r),
            (true, true) => Err("both `nodes` (version 2) and `feature` (version 1) are present".into()),
            (false, false) => Err("missing field `nodes`".into()),
        }
    }
}

/// Rebuilds a tree from its version-2 form (see [`TreeRepr`]).
fn from_preorder(r: TreeRepr) -> std::result::Result<DecisionTree, String> {
    let (nf, k) = (r.n_features, r.n_classes);
    let codes = r.nodes.unwrap_or_default();
    let thresholds = r.thresholds.ok_or("missing field `thresholds`")?;
    let mixed = r.mixed.unwrap_or_default();
    if thresholds.len() != nf {
        return Err(format!("thresholds: {} features, expected {nf}", thresholds.len()));
    }
    // (feature, threshold) of every split code.
    let mut table: Vec<(u32, f32)> = Vec::new();
    for (f, ts) in thresholds.iter().enumerate() {
        for (j, &t) in ts.iter().enumerate() {
            if !t.is_finite() {
                return Err(format!("thresholds[{f}][{j}]: {t} is not finite"));
            }
            table.push((f as u32, t));
        }
    }
    if !mixed.len().is_multiple_of(k) {
        return Err(format!("mixed: {} values, not a multiple of {k} classes", mixed.len()));
    }
    if mixed.iter().any(|v| !v.is_finite() || *v < 0.0) {
        return Err("mixed: probabilities must be finite and >= 0".into());
    }
    if let Some(j) = mixed.chunks(k).position(|p| !sums_to_one(p)) {
        return Err(format!(
            "mixed[{j}]: probabilities sum to {}, not 1",
            mixed[j * k..(j + 1) * k].iter().sum::<f32>()
        ));
    }
    let n_mixed = mixed.len() / k;
    if codes.is_empty() {
        return Err("the tree has no nodes".into());
    }
    let mut nodes = vec![Node::leaf(0)];
    let mut values: Vec<f32> = Vec::new();
    let mut stack = vec![0usize];
    for (i, &code) in codes.iter().enumerate() {
        let id = stack.pop().ok_or_else(|| format!("nodes[{i}]: the tree ended before this node"))?;
        if code >= 0 {
            let &(feature, threshold) = table.get(code as usize).ok_or_else(|| {
                format!("nodes[{i}]: threshold {code} is out of range ({} thresholds)", table.len())
            })?;
            let left = nodes.len() as u32;
            nodes.push(Node::leaf(0));
            nodes.push(Node::leaf(0));
            nodes[id] = Node { feature, threshold, left, right: left + 1 };
            stack.push(left as usize + 1);
            stack.push(left as usize);
        } else {
            let leaf = (-1 - code) as usize;
            let index = (values.len() / k) as u32;
            if leaf < k {
                values.extend((0..k).map(|c| if c == leaf { 1.0 } else { 0.0 }));
            } else if leaf - k < n_mixed {
                values.extend_from_slice(&mixed[(leaf - k) * k..(leaf - k + 1) * k]);
            } else {
                return Err(format!(
                    "nodes[{i}]: leaf {code} is out of range ({k} classes, {n_mixed} mixed leaves)"
                ));
            }
            nodes[id] = Node::leaf(index);
        }
    }
    if !stack.is_empty() {
        return Err(format!("nodes: {} nodes end the tree before all its leaves", codes.len()));
    }
    Ok(DecisionTree::from_parts(nodes, values, nf, k))
}

/// Reads a tree of version 1 (see [`TreeRepr`]).
fn from_arrays(r: TreeRepr) -> std::result::Result<DecisionTree, String> {
    let feature = r.feature.unwrap_or_default();
    let n = feature.len();
    if n == 0 {
        return Err("the tree has no nodes".into());
    }
    let (threshold, left, right) = (
        r.threshold.ok_or("missing field `threshold`")?,
        r.left.ok_or("missing field `left`")?,
        r.right.ok_or("missing field `right`")?,
    );
    let leaves = r.leaves.ok_or("missing field `leaves`")?;
    for (name, len) in [("threshold", threshold.len()), ("left", left.len()), ("right", right.len())] {
        if len != n {
            return Err(format!("{name} has {len} entries, feature has {n}"));
        }
    }
    let mut nodes = Vec::with_capacity(n);
    // Every node but the root is the child of exactly one node: a tree, not a graph that shares
    // subtrees (which the version-2 writer would unfold into another, possibly huge, tree).
    let mut has_parent = vec![false; n];
    for i in 0..n {
        let (f, thr, l, rt) = (feature[i], threshold[i], left[i], right[i]);
        if f == -1 {
            if l as usize >= leaves.len() {
                return Err(format!(
                    "nodes[{i}].left: leaf index {l} is out of range ({} leaves)",
                    leaves.len()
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
            if std::mem::replace(&mut has_parent[c as usize], true) {
                return Err(format!(
                    "nodes[{i}].{name}: node {c} already has a parent (a tree node has one)"
                ));
            }
        }
        nodes.push(Node { feature: f as u32, threshold: thr, left: l, right: rt });
    }
    if let Some(orphan) = (1..n).find(|&i| !has_parent[i]) {
        return Err(format!("nodes[{orphan}] is not reached from the root (no node has it as a child)"));
    }
    let mut values = Vec::with_capacity(leaves.len() * r.n_classes);
    for (j, p) in leaves.iter().enumerate() {
        if p.len() != r.n_classes {
            return Err(format!("leaves[{j}]: {} probabilities, expected {}", p.len(), r.n_classes));
        }
        if p.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err(format!("leaves[{j}]: probabilities must be finite and >= 0"));
        }
        if !sums_to_one(p) {
            return Err(format!("leaves[{j}]: probabilities sum to {}, not 1", p.iter().sum::<f32>()));
        }
        values.extend_from_slice(p);
    }
    Ok(DecisionTree::from_parts(nodes, values, r.n_features, r.n_classes))
}

/// Whether a leaf's class probabilities sum to 1 (within 1e-3: they are stored as `f32`).
fn sums_to_one(p: &[f32]) -> bool {
    (p.iter().map(|&v| f64::from(v)).sum::<f64>() - 1.0).abs() <= 1e-3
}

#[cfg(test)]
mod tests;
