//! An immutable inference layout of a list of CART trees, built once from their arenas (at fit or
//! load time) for fast single-row and batch prediction of forests.
//!
//! * Every node is 8 bytes ([`CompactNode`]): an `f32` threshold and one `u32` packing the split
//!   feature (low `feature_bits` bits) with the absolute index of the right child (high bits).
//! * The trees are laid out one after the other, each depth-first: a split's left child is the
//!   next node, so descending left walks forwards through the same cache lines.
//! * A leaf has a NaN threshold whose payload bits say what it holds: a class `c < n_classes` for
//!   a pure leaf (probability 1 for `c`, 0 elsewhere, which is what most fully grown trees end
//!   in), or `n_classes + r` for row `r` of a contiguous `f32` table of mixed distributions. Its
//!   packed word points at itself with feature 0, so `x <= NaN` being false sends a leaf to
//!   itself: a descent step is the same branch-free select at splits and leaves, and several
//!   trees (or rows) are walked in lock-step until all have reached their leaves, which overlaps
//!   their memory loads.
//!
//! Predictions are bit-identical to the plain arena walk: the same `x <= threshold` test (a `NaN`
//! feature goes right in both), and the same `f32` additions in the same tree order (adding 1 for a
//! pure leaf's class equals adding its distribution, whose other entries are `+0`).

use super::{DecisionTree, LEAF};

/// Bit pattern of a quiet NaN; a leaf's threshold is this ORed with its payload.
const NAN_BITS: u32 = 0x7FC0_0000;
/// Mask of the payload bits of a leaf's threshold.
const PAYLOAD_MASK: u32 = (1 << 22) - 1;
/// Trees walked at once for one row.
const ROW_LANES: usize = 8;
/// Rows walked at once through one tree in a batch.
const BLOCK_LANES: usize = 16;

/// One node: see the [module docs](self).
#[derive(Debug, Clone, Copy)]
#[repr(C)]
pub struct CompactNode {
    threshold: f32,
    packed: u32,
}

impl PartialEq for CompactNode {
    /// Bitwise: leaves' NaN thresholds compare equal when their payloads are.
    fn eq(&self, other: &Self) -> bool {
        self.threshold.to_bits() == other.threshold.to_bits() && self.packed == other.packed
    }
}

/// The compact layout of a list of trees with the same class count.
///
/// ```
/// use lfdnav_ml::{tree::{CompactForest, DecisionTreeParams}, Classifier, Dataset, Fit};
/// let d = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![0, 0, 1, 1], 2).unwrap();
/// let tree = DecisionTreeParams::default().check().unwrap().fit(&d).unwrap();
/// let compact = CompactForest::build(std::slice::from_ref(&tree)).unwrap();
/// let mut p = [0f32; 2];
/// compact.accumulate_row(&[2.6], &mut p);
/// assert_eq!(p, [0.0, 1.0]);
/// ```
#[derive(Clone, PartialEq)]
pub struct CompactForest {
    nodes: Vec<CompactNode>,
    roots: Vec<u32>,
    mixed: Vec<f32>,
    n_classes: usize,
    n_features: usize,
    feature_bits: u32,
}

impl std::fmt::Debug for CompactForest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CompactForest")
            .field("n_trees", &self.roots.len())
            .field("n_nodes", &self.nodes.len())
            .field("n_mixed_leaves", &(self.mixed.len() / self.n_classes.max(1)))
            .field("n_classes", &self.n_classes)
            .field("n_features", &self.n_features)
            .finish()
    }
}

impl CompactForest {
    /// Lays out `trees` (at least one; all with the first one's feature and class counts), or
    /// `None` when they do not fit the packing (feature and node indices sharing 32 bits, at
    /// most 2^22 leaf payloads) — callers then keep the plain arena walk.
    pub fn build(trees: &[DecisionTree]) -> Option<CompactForest> {
        let first = trees.first()?;
        let (k, nf) = (first.n_classes, first.n_features);
        if trees.iter().any(|t| t.n_classes != k || t.n_features != nf) || nf == 0 || k == 0 {
            return None;
        }
        let feature_bits = usize::BITS - (nf - 1).leading_zeros();
        let total: usize = k + trees.iter().map(|t| t.nodes.len()).sum::<usize>();
        if feature_bits >= 32 || (total as u64) >= (1u64 << (32 - feature_bits)) {
            return None;
        }
        let mut f = CompactForest {
            nodes: Vec::with_capacity(total),
            roots: Vec::with_capacity(trees.len()),
            mixed: Vec::new(),
            n_classes: k,
            n_features: nf,
            feature_bits,
        };
        // The shared pure leaves, node c for class c (see `push_tree`).
        for c in 0..k {
            f.nodes.push(CompactNode {
                threshold: f32::from_bits(NAN_BITS | c as u32),
                packed: (c as u32) << feature_bits,
            });
        }
        for t in trees {
            f.roots.push(f.nodes.len() as u32);
            f.push_tree(t)?;
        }
        Some(f)
    }

    /// Appends `tree` depth-first (pre-order, left subtree first). A right child that is a pure
    /// leaf of class `c` is not stored: its parent points at the shared leaf node `c` (one
    /// cache line for all of them, instead of a far jump to a leaf of its own).
    fn push_tree(&mut self, tree: &DecisionTree) -> Option<()> {
        let k = self.n_classes;
        // (arena index, compact index of the parent whose right child this is)
        let mut stack: Vec<(u32, Option<usize>)> = vec![(0, None)];
        while let Some((old, parent)) = stack.pop() {
            let at = self.nodes.len();
            let node = *tree.nodes.get(old as usize)?;
            let proba = || tree.values.get(node.left as usize * k..(node.left as usize + 1) * k);
            let pure = if node.feature == LEAF { pure_class(proba()?) } else { None };
            if let Some(p) = parent {
                let right = pure.unwrap_or(at) as u32;
                self.nodes[p].packed |= right << self.feature_bits;
                if pure.is_some() {
                    continue;
                }
            }
            if node.feature == LEAF {
                let proba = proba()?;
                let payload = match pure {
                    Some(c) => c,
                    None => {
                        let r = k + self.mixed.len() / k;
                        self.mixed.extend_from_slice(proba);
                        r
                    }
                };
                if payload > PAYLOAD_MASK as usize {
                    return None;
                }
                self.nodes.push(CompactNode {
                    threshold: f32::from_bits(NAN_BITS | payload as u32),
                    packed: (at as u32) << self.feature_bits,
                });
            } else {
                self.nodes.push(CompactNode { threshold: node.threshold, packed: node.feature });
                stack.push((node.right, Some(at)));
                stack.push((node.left, None));
            }
        }
        Some(())
    }

    /// Number of trees.
    pub fn n_trees(&self) -> usize {
        self.roots.len()
    }

    /// Number of classes.
    pub fn n_classes(&self) -> usize {
        self.n_classes
    }

    /// Number of features.
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// One descent step from node `i` (a leaf stays where it is).
    #[inline(always)]
    fn step(&self, i: u32, row: &[f32]) -> u32 {
        let n = self.nodes[i as usize];
        let x = row[(n.packed & ((1 << self.feature_bits) - 1)) as usize];
        let right = n.packed >> self.feature_bits;
        // A select, not a branch: the comparison is unpredictable.
        let left_mask = 0u32.wrapping_sub(u32::from(x <= n.threshold));
        right ^ ((right ^ (i + 1)) & left_mask)
    }

    /// Whether node `i` is a leaf.
    #[inline(always)]
    fn is_leaf(&self, i: u32) -> bool {
        self.nodes[i as usize].threshold.is_nan()
    }

    /// Adds the class distribution of leaf node `i` to `out`.
    #[inline(always)]
    fn add_leaf(&self, i: u32, out: &mut [f32]) {
        let payload = (self.nodes[i as usize].threshold.to_bits() & PAYLOAD_MASK) as usize;
        let k = self.n_classes;
        if payload < k {
            out[payload] += 1.0;
        } else {
            let r = payload - k;
            for (o, &p) in out.iter_mut().zip(&self.mixed[r * k..(r + 1) * k]) {
                *o += p;
            }
        }
    }

    /// Descends from node `i` to its leaf.
    #[inline(always)]
    fn descend(&self, mut i: u32, row: &[f32]) -> u32 {
        while !self.is_leaf(i) {
            i = self.step(i, row);
        }
        i
    }

    /// Walks `n` jobs (job `j` descends from node `root(j)` with row `row(j)`) `L` at a
    /// time: a lane whose job reaches its leaf hands it to `found(j, leaf)` and takes the next
    /// job at once, so that many independent loads stay in flight until the last jobs.
    #[inline(always)]
    fn descend_jobs<'r, const L: usize>(
        &self,
        n: usize,
        root: impl Fn(usize) -> u32,
        row: impl Fn(usize) -> &'r [f32],
        mut found: impl FnMut(usize, u32),
    ) {
        if n < L {
            (0..n).for_each(|j| found(j, self.descend(root(j), row(j))));
            return;
        }
        let mut node: [u32; L] = std::array::from_fn(&root);
        let mut job: [usize; L] = std::array::from_fn(|j| j);
        let mut rows: [&[f32]; L] = std::array::from_fn(&row);
        let (mut next, mut done) = (L, 0);
        // A lane without work parks on a leaf (the first job's) under the job number `n`.
        let park = self.descend(root(0), row(0));
        while done < n {
            for j in 0..L {
                let i = node[j];
                if self.is_leaf(i) {
                    if job[j] < n {
                        found(job[j], i);
                        done += 1;
                    }
                    if next < n {
                        (job[j], node[j], rows[j]) = (next, root(next), row(next));
                        next += 1;
                    } else {
                        (job[j], node[j]) = (n, park);
                    }
                } else {
                    node[j] = self.step(i, rows[j]);
                }
            }
        }
    }

    /// Adds every tree's class distribution for `row` to `out` (length `n_classes`), tree after
    /// tree, exactly as summing [`DecisionTree::proba_of`] over the trees does. `row` must have
    /// `n_features` values (a shorter one panics, like the arena walk).
    ///
    /// `ROW_LANES` trees are walked at once (a lane whose tree is done takes the next tree); the
    /// leaves found are added in tree order afterwards.
    pub fn accumulate_row(&self, row: &[f32], out: &mut [f32]) {
        const WINDOW: usize = 256;
        let mut leaves = [0u32; WINDOW];
        for window in self.roots.chunks(WINDOW) {
            self.descend_jobs::<ROW_LANES>(window.len(), |t| window[t], |_| row, |t, leaf| leaves[t] = leaf);
            for &leaf in &leaves[..window.len()] {
                self.add_leaf(leaf, out);
            }
        }
    }

    /// Adds every tree's class distributions for each row of `rows` (row-major, `n_features`
    /// wide) to `out` (row-major, `n_classes` wide): tree-major, `BLOCK_LANES` rows walking the same
    /// tree at once, so one tree's nodes stay in cache across the block. Each row's sums are
    /// made in tree order, bit-identical to [`CompactForest::accumulate_row`].
    pub fn accumulate_block(&self, rows: &[f32], out: &mut [f32]) {
        let (nf, k) = (self.n_features, self.n_classes);
        let n = rows.len() / nf;
        debug_assert_eq!(out.len(), n * k);
        for &root in &self.roots {
            self.descend_jobs::<BLOCK_LANES>(
                n,
                |_| root,
                |r| &rows[r * nf..(r + 1) * nf],
                |r, leaf| self.add_leaf(leaf, &mut out[r * k..(r + 1) * k]),
            );
        }
    }
}

/// The class of a pure distribution (exactly one entry `1.0`, every other `+0.0`).
fn pure_class(proba: &[f32]) -> Option<usize> {
    let c = proba.iter().position(|&p| p.to_bits() == 1f32.to_bits())?;
    proba.iter().enumerate().all(|(j, &p)| j == c || p.to_bits() == 0).then_some(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::{DecisionTreeParams, MaxFeatures};
    use crate::{synth, Fit};

    fn forest(n_trees: usize, seed: u64) -> (Vec<DecisionTree>, crate::Dataset) {
        let d = synth::blobs(600, 5, 4, 0.8, seed);
        let trees = (0..n_trees)
            .map(|t| {
                let p = DecisionTreeParams::default()
                    .max_features(MaxFeatures::Count(2))
                    .min_samples_leaf(1 + t % 4)
                    .seed(seed + t as u64);
                p.check().unwrap().fit(&d.select(&(t..600).step_by(2).collect::<Vec<_>>())).unwrap()
            })
            .collect();
        (trees, d)
    }

    fn plain(trees: &[DecisionTree], row: &[f32], k: usize) -> Vec<f32> {
        let mut out = vec![0f32; k];
        for t in trees {
            for (o, &p) in out.iter_mut().zip(t.proba_of(row)) {
                *o += p;
            }
        }
        out
    }

    #[test]
    fn pure_class_needs_one_exact_one() {
        assert_eq!(pure_class(&[0.0, 1.0, 0.0]), Some(1));
        assert_eq!(pure_class(&[0.5, 0.5]), None);
        assert_eq!(pure_class(&[-0.0, 1.0]), None);
        assert_eq!(pure_class(&[1.0, 1.0]), None);
    }

    #[test]
    fn mixed_leaves_and_remainder_trees_match_the_arena() {
        // 21 trees (more than the lanes, and a tail); min_samples_leaf > 1 makes
        // mixed leaves.
        let (trees, d) = forest(21, 3);
        let c = CompactForest::build(&trees).unwrap();
        assert!(!c.mixed.is_empty());
        assert_eq!(c.n_trees(), 21);
        let mut block = vec![0f32; d.n_rows() * 4];
        c.accumulate_block(d.features().as_slice(), &mut block);
        for r in 0..d.n_rows() {
            let row = d.features().row(r);
            let want = plain(&trees, row, 4);
            let mut got = [0f32; 4];
            c.accumulate_row(row, &mut got);
            assert_eq!(want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), got.map(f32::to_bits));
            assert_eq!(&block[r * 4..r * 4 + 4], &got[..]);
        }
    }

    #[test]
    fn mismatched_trees_are_refused() {
        let (mut trees, _) = forest(2, 4);
        trees[1].n_classes = 5;
        assert!(CompactForest::build(&trees).is_none());
        assert!(CompactForest::build(&[]).is_none());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// The compact walk equals the arena walk bit for bit, for random rows (outside the
        /// training range, on thresholds, NaN).
        #[test]
        fn compact_equals_arena_on_random_rows(
            seed in 0u64..500,
            rows in proptest::collection::vec(proptest::collection::vec(-4f32..4.0, 5), 1..40),
            nan_at in 0usize..10,
        ) {
            let (trees, _) = forest(18, seed);
            let c = CompactForest::build(&trees).unwrap();
            let mut flat: Vec<f32> = rows.concat();
            if nan_at < flat.len() {
                flat[nan_at] = f32::NAN;
            }
            let mut block = vec![0f32; rows.len() * 4];
            c.accumulate_block(&flat, &mut block);
            for (r, row) in flat.chunks(5).enumerate() {
                let want = plain(&trees, row, 4);
                let mut got = [0f32; 4];
                c.accumulate_row(row, &mut got);
                proptest::prop_assert_eq!(want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    got.map(f32::to_bits).to_vec());
                proptest::prop_assert_eq!(&block[r * 4..r * 4 + 4], &got[..]);
            }
        }
    }
}
