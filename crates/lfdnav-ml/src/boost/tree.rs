//! A compact arena of regression trees, shared by native gradient boosting and the XGBoost loader.
//!
//! Every node is 12 bytes ([`Node`]): a split threshold (or a leaf value), the split feature with a
//! default-direction bit (or the leaf bit), and the index of the left child; the right child is
//! always `left + 1`, and a leaf's `left` is its own index, so a leaf is a fixed point of the
//! descent step. Prediction is then branch-free: each tree takes exactly its depth in steps, and
//! eight trees are walked in lock-step to overlap their memory loads. All trees of an ensemble live in one `Vec<Node>`, so a prediction walks one
//! contiguous block of memory. The split rule is XGBoost's: `x < threshold` (compared as `f32`)
//! goes left, `NaN` goes to the default side.

use serde::{Deserialize, Serialize};

use crate::error::{MlError, Result};

/// Bit of `Node::feature` set on leaves.
pub const LEAF: u32 = 1 << 30;
/// Bit of `Node::feature` set when missing values (`NaN`) go left.
pub const DEFAULT_LEFT: u32 = 1 << 31;
/// Mask of the feature index in `Node::feature` (features below 2^30).
pub const FEATURE_MASK: u32 = LEAF - 1;

/// One node: a split (`feature` = index | [`DEFAULT_LEFT`]?, `value` = threshold, children `left`
/// and `left + 1`) or a leaf (`feature` = [`LEAF`], `value` = the leaf's output, `left` = its own
/// index).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// Threshold of a split, output of a leaf.
    pub value: f32,
    /// Split feature with the [`DEFAULT_LEFT`] bit, or [`LEAF`].
    pub feature: u32,
    /// Index of the left child (the right child is `left + 1`); a leaf's own index.
    pub left: u32,
}

impl Node {
    /// A leaf with output `value` at index `at`.
    pub fn leaf(value: f32, at: u32) -> Node {
        Node { value, feature: LEAF, left: at }
    }

    /// A split on `feature` at `threshold` with children `left`, `left + 1`.
    pub fn split(feature: u32, threshold: f32, default_left: bool, left: u32) -> Node {
        Node { value: threshold, feature: feature | if default_left { DEFAULT_LEFT } else { 0 }, left }
    }

    /// Whether this node is a leaf.
    #[inline]
    pub fn is_leaf(&self) -> bool {
        self.feature & LEAF != 0
    }
}

/// Where one tree lives in the arena and what it contributes to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TreeRef {
    /// Index of the root node; the tree's nodes are `root..` up to the next tree's root.
    pub root: u32,
    /// The output (class) this tree adds to.
    pub group: u32,
    /// Multiplier of the tree's leaf values (1 except for XGBoost's dart).
    pub weight: f32,
    /// Depth of the deepest leaf (descent steps from the root).
    pub depth: u32,
}

/// An ensemble of regression trees over `n_features` inputs adding into `n_groups` outputs.
///
/// Saved column by column (one array per field); files of version 1 (an object per node and per tree)
/// still load.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "ArenaRepr", into = "ArenaRepr")]
pub struct TreeArena {
    /// All nodes of all trees, tree after tree.
    pub nodes: Vec<Node>,
    /// The trees, in the order their outputs are summed.
    pub trees: Vec<TreeRef>,
}

/// The serialized form of a `TreeArena`, in one of two shapes (told apart by their fields).
///
/// Version 2 (written), one array per field: `value` and `feature` per node (`feature` -1 for a
/// leaf, `f` for a split on feature `f` whose missing values go right, `-2 - f` when they go
/// left), `left` per split node (in node order, relative to its tree's root; a leaf's `left` is
/// its own index), and `root`, `group`, `weight`, `depth` per tree. Version 1 (read): `nodes`, an
/// object `{value, feature, left}` per node, and `trees`, an object per tree.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct ArenaRepr {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    value: Option<Vec<f32>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    feature: Option<Vec<i64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    left: Option<Vec<u32>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    root: Option<Vec<u32>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    group: Option<Vec<u32>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    weight: Option<Vec<f32>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    depth: Option<Vec<u32>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    nodes: Option<Vec<Node>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    trees: Option<Vec<TreeRef>>,
}

impl From<TreeArena> for ArenaRepr {
    fn from(a: TreeArena) -> ArenaRepr {
        let mut left = Vec::new();
        let mut feature = Vec::with_capacity(a.nodes.len());
        let mut tree = 0;
        for (i, n) in a.nodes.iter().enumerate() {
            while tree + 1 < a.trees.len() && a.trees[tree + 1].root as usize <= i {
                tree += 1;
            }
            if n.is_leaf() {
                feature.push(-1);
            } else {
                let f = i64::from(n.feature & FEATURE_MASK);
                feature.push(if n.feature & DEFAULT_LEFT != 0 { -2 - f } else { f });
                left.push(n.left.wrapping_sub(a.trees.get(tree).map_or(0, |t| t.root)));
            }
        }
        ArenaRepr {
            value: Some(a.nodes.iter().map(|n| n.value).collect()),
            feature: Some(feature),
            left: Some(left),
            root: Some(a.trees.iter().map(|t| t.root).collect()),
            group: Some(a.trees.iter().map(|t| t.group).collect()),
            weight: Some(a.trees.iter().map(|t| t.weight).collect()),
            depth: Some(a.trees.iter().map(|t| t.depth).collect()),
            ..ArenaRepr::default()
        }
    }
}

impl TryFrom<ArenaRepr> for TreeArena {
    type Error = String;
    /// Rebuilds the arena (its structure is checked later, by [`TreeArena::validate`] with the
    /// model's feature and group counts).
    fn try_from(r: ArenaRepr) -> std::result::Result<TreeArena, String> {
        let field = |name: &str| format!("missing field `{name}`");
        if r.nodes.is_some() || r.trees.is_some() {
            if r.value.is_some() {
                return Err("both `nodes` (version 1) and `value` (version 2) are present".into());
            }
            let nodes = r.nodes.ok_or_else(|| field("nodes"))?;
            return Ok(TreeArena { nodes, trees: r.trees.ok_or_else(|| field("trees"))? });
        }
        let value = r.value.ok_or_else(|| field("value"))?;
        let feature = r.feature.ok_or_else(|| field("feature"))?;
        let left = r.left.ok_or_else(|| field("left"))?;
        let root = r.root.ok_or_else(|| field("root"))?;
        let group = r.group.ok_or_else(|| field("group"))?;
        let weight = r.weight.ok_or_else(|| field("weight"))?;
        let depth = r.depth.ok_or_else(|| field("depth"))?;
        if feature.len() != value.len() {
            return Err(format!("feature has {} entries, value has {}", feature.len(), value.len()));
        }
        for (name, len) in [("group", group.len()), ("weight", weight.len()), ("depth", depth.len())] {
            if len != root.len() {
                return Err(format!("{name} has {len} entries, root has {}", root.len()));
            }
        }
        let trees: Vec<TreeRef> = (0..root.len())
            .map(|t| TreeRef { root: root[t], group: group[t], weight: weight[t], depth: depth[t] })
            .collect();
        let mut nodes = Vec::with_capacity(value.len());
        let mut lefts = left.iter();
        let mut tree = 0;
        for (i, (&v, &f)) in value.iter().zip(&feature).enumerate() {
            while tree + 1 < root.len() && root[tree + 1] as usize <= i {
                tree += 1;
            }
            let base = root.get(tree).copied().unwrap_or(0);
            let node = if f == -1 {
                Node::leaf(v, i as u32)
            } else {
                let (index, default_left) = if f >= 0 { (f, false) } else { (-2 - f, true) };
                if !(0..i64::from(LEAF)).contains(&index) {
                    return Err(format!("feature[{i}]: {f} is out of range"));
                }
                let l = lefts.next().ok_or_else(|| format!("left: too few entries for node {i}"))?;
                Node::split(index as u32, v, default_left, base.wrapping_add(*l))
            };
            nodes.push(node);
        }
        if lefts.next().is_some() {
            return Err("left: more entries than split nodes".into());
        }
        Ok(TreeArena { nodes, trees })
    }
}

impl TreeArena {
    /// An empty arena.
    pub fn new() -> TreeArena {
        TreeArena::default()
    }

    /// Appends a tree whose nodes use indices relative to its own root (0 = root); they are
    /// shifted to absolute indices here (a leaf's `left` is set to its own index). The caller
    /// guarantees the structure (see [`TreeArena::validate`]); `depth` is computed.
    pub fn push_tree(&mut self, nodes: &[Node], group: u32, weight: f32) {
        let base = self.nodes.len() as u32;
        let mut depth = vec![0u32; nodes.len()];
        let mut max_depth = 0;
        for (i, n) in nodes.iter().enumerate() {
            if !n.is_leaf() {
                let d = depth[i] + 1;
                for c in [n.left as usize, n.left as usize + 1] {
                    if let Some(slot) = depth.get_mut(c) {
                        *slot = d;
                    }
                }
            } else {
                max_depth = max_depth.max(depth[i]);
            }
        }
        self.trees.push(TreeRef { root: base, group, weight, depth: max_depth });
        self.nodes.extend(
            nodes
                .iter()
                .enumerate()
                .map(|(i, n)| Node { left: if n.is_leaf() { base + i as u32 } else { n.left + base }, ..*n }),
        );
    }

    /// The nodes of tree `t`.
    pub fn tree_nodes(&self, t: usize) -> &[Node] {
        let start = self.trees[t].root as usize;
        let end = self.trees.get(t + 1).map_or(self.nodes.len(), |n| n.root as usize);
        &self.nodes[start..end]
    }

    /// One descent step from node `i`: `x < threshold` left, `NaN` to the default side, a leaf
    /// stays where it is. `value(f)` is feature `f` of the row (`NaN` when missing).
    /// `MAY_BE_NAN = false` skips the missing-value test (for rows without `NaN`).
    #[inline(always)]
    fn step<const MAY_BE_NAN: bool>(&self, i: usize, value: &impl Fn(u32) -> f32) -> usize {
        let n = self.nodes[i];
        let x = value(n.feature & FEATURE_MASK);
        let less = x < n.value;
        let right = if MAY_BE_NAN { !less & !(x.is_nan() & (n.feature & DEFAULT_LEFT != 0)) } else { !less };
        let split = n.feature & LEAF == 0;
        n.left as usize + usize::from(right & split)
    }

    /// The output of tree `t` for `row` (weight not applied). Features beyond the row's end are
    /// treated as missing.
    #[inline]
    pub fn tree_output(&self, t: usize, row: &[f32]) -> f32 {
        let value = |f: u32| row.get(f as usize).copied().unwrap_or(f32::NAN);
        let tr = self.trees[t];
        let mut i = tr.root as usize;
        for _ in 0..tr.depth {
            i = self.step::<true>(i, &value);
        }
        self.nodes[i].value
    }

    /// Adds every tree's weighted output to `out[group]`, tree after tree in `f32` (the order
    /// XGBoost sums in). Features beyond the row's end are missing; groups beyond `out` are
    /// ignored.
    ///
    /// ```
    /// use lfdnav_ml::boost::{Node, TreeArena};
    /// let mut a = TreeArena::new();
    /// // x0 < 1.5 → -1, else +1; NaN goes right (default_left = false).
    /// a.push_tree(&[Node::split(0, 1.5, false, 1), Node::leaf(-1.0, 1), Node::leaf(1.0, 2)], 0, 1.0);
    /// a.push_tree(&[Node::leaf(0.25, 0)], 1, 2.0);
    /// assert!(a.validate(1, 2).is_ok());
    /// let mut out = [0.0; 2];
    /// a.accumulate(&[1.0], &mut out);
    /// assert_eq!(out, [-1.0, 0.5]);
    /// let mut out = [0.0; 2];
    /// a.accumulate(&[f32::NAN], &mut out);
    /// assert_eq!(out, [1.0, 0.5]);
    /// ```
    #[inline]
    pub fn accumulate(&self, row: &[f32], out: &mut [f32]) {
        const PAD: usize = 64;
        if row.len() < PAD {
            // A NaN-padded copy: feature reads need no bounds branch (index clamped to the pad).
            let mut buf = [f32::NAN; PAD];
            buf[..row.len()].copy_from_slice(row);
            self.accumulate_with::<true>(&|f: u32| buf[(f as usize).min(PAD - 1)], out);
        } else {
            self.accumulate_with::<true>(&|f: u32| row.get(f as usize).copied().unwrap_or(f32::NAN), out);
        }
    }

    /// [`TreeArena::accumulate`] for a row that has every feature the trees read and no `NaN`
    /// (the caller checks, e.g. `row.len() >= n_features` of a validated model): it skips the
    /// missing-value test. Given a `NaN` anyway, that value goes right.
    #[inline]
    pub fn accumulate_complete(&self, row: &[f32], out: &mut [f32]) {
        const PAD: usize = 64;
        if row.len() < PAD {
            let mut buf = [0f32; PAD];
            buf[..row.len()].copy_from_slice(row);
            self.accumulate_with::<false>(&|f: u32| buf[(f as usize).min(PAD - 1)], out);
        } else {
            self.accumulate_with::<false>(&|f: u32| row.get(f as usize).copied().unwrap_or(f32::NAN), out);
        }
    }

    #[inline(always)]
    fn accumulate_with<const MAY_BE_NAN: bool>(&self, value: &impl Fn(u32) -> f32, out: &mut [f32]) {
        const LANES: usize = 8;
        let mut add = |tr: &TreeRef, i: usize| {
            let v = self.nodes[i].value;
            let v = if tr.weight == 1.0 { v } else { v * tr.weight };
            if let Some(o) = out.get_mut(tr.group as usize) {
                *o += v;
            }
        };
        let mut chunks = self.trees.chunks_exact(LANES);
        for chunk in &mut chunks {
            let mut idx = [0usize; LANES];
            let mut steps = 0;
            for (j, tr) in chunk.iter().enumerate() {
                idx[j] = tr.root as usize;
                steps = steps.max(tr.depth);
            }
            for _ in 0..steps {
                for i in idx.iter_mut() {
                    *i = self.step::<MAY_BE_NAN>(*i, value);
                }
            }
            for (tr, &i) in chunk.iter().zip(&idx) {
                add(tr, i);
            }
        }
        for tr in chunks.remainder() {
            let mut i = tr.root as usize;
            for _ in 0..tr.depth {
                i = self.step::<MAY_BE_NAN>(i, value);
            }
            add(tr, i);
        }
    }

    /// Checks the structure: roots increasing, each child index inside its tree and greater
    /// than its parent's (so no cycles), feature indices `< n_features`, groups `< n_groups`,
    /// finite values and weights, and every node reachable from its root exactly once.
    /// The message names the tree and node (`trees[3] node 7`).
    pub fn validate(&self, n_features: usize, n_groups: usize) -> std::result::Result<(), String> {
        let n = self.nodes.len();
        for (t, tr) in self.trees.iter().enumerate() {
            let start = tr.root as usize;
            let end = self.trees.get(t + 1).map_or(n, |x| x.root as usize);
            if start >= end || end > n {
                return Err(format!("trees[{t}]: root {start} does not start a non-empty node range"));
            }
            if tr.group as usize >= n_groups {
                return Err(format!("trees[{t}]: group {} is not below {n_groups}", tr.group));
            }
            if !tr.weight.is_finite() {
                return Err(format!("trees[{t}]: weight {} is not finite", tr.weight));
            }
            let mut seen = vec![false; end - start];
            let mut depth = vec![0u32; end - start];
            let mut max_depth = 0;
            seen[0] = true;
            for i in start..end {
                let node = self.nodes[i];
                let place = || format!("trees[{t}] node {}", i - start);
                if !node.value.is_finite() {
                    return Err(format!("{}: value {} is not finite", place(), node.value));
                }
                if !seen[i - start] {
                    return Err(format!("{}: not reachable from the root", place()));
                }
                if node.is_leaf() {
                    if node.left as usize != i || node.feature != LEAF {
                        return Err(format!(
                            "{}: a leaf must have feature {LEAF} and left = its index {i}",
                            place()
                        ));
                    }
                    max_depth = max_depth.max(depth[i - start]);
                    continue;
                }
                let f = (node.feature & FEATURE_MASK) as usize;
                if f >= n_features {
                    return Err(format!("{}: feature {f} is not below {n_features}", place()));
                }
                let l = node.left as usize;
                if l <= i || l + 1 >= end {
                    return Err(format!(
                        "{}: children {l}, {} are not after it inside the tree",
                        place(),
                        l + 1
                    ));
                }
                for c in [l, l + 1] {
                    if std::mem::replace(&mut seen[c - start], true) {
                        return Err(format!("{}: child {} has two parents", place(), c - start));
                    }
                    depth[c - start] = depth[i - start] + 1;
                }
            }
            if max_depth != tr.depth {
                return Err(format!("trees[{t}]: depth {} but its deepest leaf is at {max_depth}", tr.depth));
            }
        }
        Ok(())
    }

    /// [`TreeArena::validate`] as an [`MlError::InvalidModel`].
    pub fn check(&self, n_features: usize, n_groups: usize) -> Result<()> {
        self.validate(n_features, n_groups).map_err(|message| MlError::InvalidModel { path: None, message })
    }

    /// The largest depth (edges from the root to a leaf) over all trees.
    pub fn max_depth(&self) -> usize {
        self.trees.iter().map(|t| t.depth as usize).max().unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stump() -> TreeArena {
        let mut a = TreeArena::new();
        a.push_tree(&[Node::split(1, 0.5, true, 1), Node::leaf(-1.0, 1), Node::leaf(2.0, 2)], 0, 1.0);
        a.push_tree(&[Node::leaf(0.25, 0)], 1, 2.0);
        a
    }

    #[test]
    fn split_rule_is_strict_less_and_nan_default() {
        let a = stump();
        assert_eq!(a.tree_output(0, &[9.0, 0.4999]), -1.0);
        assert_eq!(a.tree_output(0, &[9.0, 0.5]), 2.0);
        assert_eq!(a.tree_output(0, &[9.0, f32::NAN]), -1.0);
        assert_eq!(a.tree_output(0, &[9.0]), -1.0);
        let mut out = [0.0; 2];
        a.accumulate(&[0.0, 1.0], &mut out);
        assert_eq!(out, [2.0, 0.5]);
        assert!(a.validate(2, 2).is_ok());
        assert_eq!(a.max_depth(), 1);
    }

    #[test]
    fn padded_and_wide_rows_agree_with_single_tree_walks() {
        let mut a = TreeArena::new();
        for t in 0..19u32 {
            let f = [0, 5, 63, 64, 70][t as usize % 5];
            let dl = t % 2 == 0;
            a.push_tree(
                &[
                    Node::split(f, t as f32 * 0.1, dl, 1),
                    Node::split((f + 1) % 71, 0.5, !dl, 3),
                    Node::leaf(t as f32, 2),
                    Node::leaf(-1.0, 3),
                    Node::leaf(2.5 + t as f32, 4),
                ],
                t % 3,
                if t == 4 { 0.5 } else { 1.0 },
            );
        }
        assert!(a.validate(71, 3).is_ok());
        for len in [3usize, 11, 63, 64, 65, 80] {
            let row: Vec<f32> = (0..len).map(|i| ((i * 7 % 13) as f32 * 0.17) - 0.3).collect();
            let mut want = [0f32; 3];
            for (t, tr) in a.trees.iter().enumerate() {
                want[tr.group as usize] += a.tree_output(t, &row) * tr.weight;
            }
            let mut got = [0f32; 3];
            a.accumulate(&row, &mut got);
            assert_eq!(got, want, "row length {len}");
            if len >= 71 {
                let mut fast = [0f32; 3];
                a.accumulate_complete(&row, &mut fast);
                assert_eq!(fast, want, "row length {len}");
            }
        }
    }

    #[test]
    fn validate_names_the_bad_node() {
        let a = stump();
        assert!(a.validate(1, 2).unwrap_err().contains("trees[0] node 0: feature 1"));
        assert!(a.validate(2, 1).unwrap_err().contains("trees[1]: group 1"));
        let mut b = a.clone();
        b.nodes[0].left = 0;
        assert!(b.validate(2, 2).unwrap_err().contains("trees[0] node 0: children"));
        let mut c = a.clone();
        c.nodes[1].value = f32::NAN;
        assert!(c.validate(2, 2).unwrap_err().contains("trees[0] node 1: value NaN"));
        let mut d = TreeArena::new();
        d.push_tree(&[Node::leaf(0.0, 0), Node::leaf(1.0, 1)], 0, 1.0);
        assert!(d.validate(1, 1).unwrap_err().contains("not reachable"));
    }
}
