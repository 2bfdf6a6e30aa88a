//! The portable inference layout of a forest: CART trees in cache-line blocks of three levels,
//! built once from their arenas (at fit or load time), walked by single rows and batches.
//!
//! A forest that fits the four-level byte layout ([`RankedBlocks`]: at most 64 features and
//! 255 distinct thresholds a feature, which every forest fitted here meets) on a CPU with AVX2
//! walks that instead, and these float blocks are then not built. They are the one path of
//! every other forest: a CPU without AVX2, more features or thresholds, a forest from a file
//! edited by hand.
//!
//! A fully grown tree of a large forest is about twenty levels deep, and its nodes lie far apart
//! in memory, so a descent is a chain of dependent loads, each a likely cache (and TLB) miss. This
//! layout cuts the chain to one load per three levels:
//!
//! * Every 64-byte, line-aligned block (`Block`) holds a complete three-level subtree: 7 splits
//!   (`f32` thresholds, `u16` features) in heap order (slot `s` has children `2s + 1` and
//!   `2s + 2`) and its 8 exits. One line load, then three comparisons in the L1 cache, take a
//!   row three levels down.
//! * An exit either continues in a child block or is a leaf. The child blocks of a block are
//!   stored next to each other, so one index (`first_child`) and a bit mask of the continuing exits
//!   find the next block: `first_child + popcount(child_mask & below(exit))`.
//! * A leaf exit holds its class when the leaf is pure (probability 1 for one class below 255, 0
//!   elsewhere, which is what most fully grown trees end in), or says "mixed": its distribution
//!   is then a row of one contiguous `f32` table, found the same way from `first_mixed` and a mask.
//! * A split slot below a leaf that sits less than three levels into a block is a placeholder
//!   (feature 0, threshold 0) whose exits all hold that leaf, so every descent through a block is
//!   the same three comparisons.
//! * Several trees (for one row) or several rows (through one tree) are walked in lock-step, a
//!   block per step each, and each lane prefetches its next block as soon as it knows it: by the
//!   time the lane's turn comes round again the line is (usually) in the cache, so 16 lanes keep
//!   16 loads in flight without the processor's reorder window having to hold them.
//!
//! Against the 8-byte depth-first node layout this replaced (left child next, right child far), a
//! descent of a fully grown tree touches about a third as many cache lines as it has levels,
//! instead of about half, which is why a single row is faster (measured: `docs/benchmarks.md`,
//! "Forest single row").
//!
//! Predictions are bit-identical to the plain arena walk: the same `x <= threshold` test (a `NaN`
//! feature goes right in both), and the same `f32` additions in the same tree order (adding 1 for a
//! pure leaf's class equals adding its distribution, whose other entries are `+0`).

use prefetch_index::prefetch_index;

use super::block_layout::{
    add_leaf, descend_lanes, exit_step, impl_tree_block, lay_out_tree, Step, BLOCK_LANES, ROW_LANES,
};
use super::ranked_blocks::RankedBlocks;
use super::DecisionTree;
use crate::kernel::Kernel;

/// Split levels per block.
const LEVELS: usize = 3;
/// Split slots per block.
const SLOTS: usize = (1 << LEVELS) - 1;
/// Exits per block.
const EXITS: usize = 1 << LEVELS;
/// Most features (a split's feature is a `u16`).
pub const MAX_FEATURES: usize = 1 << u16::BITS;

/// One cache line of a tree: see the [module docs](self).
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Block {
    /// Split thresholds, heap order (`x <= threshold` goes left).
    thresholds: [f32; SLOTS],
    /// Split features, heap order.
    features: [u16; SLOTS],
    /// Bit `e` set: exit `e` continues in a child block.
    child_mask: u16,
    /// Index of the first child block.
    first_child: u32,
    /// Class of each pure-leaf exit, [`MIXED`] for a mixed one (unused for continuing exits).
    leaves: [u8; EXITS],
    /// Row of the mixed-distribution table of this block's first mixed exit.
    first_mixed: u32,
    /// Bit `e` set: exit `e` is a mixed leaf.
    mixed_mask: u16,
}

impl Block {
    const EMPTY: Block = Block {
        thresholds: [0.0; SLOTS],
        features: [0; SLOTS],
        child_mask: 0,
        first_child: 0,
        leaves: [0; EXITS],
        first_mixed: 0,
        mixed_mask: 0,
    };

    /// The exit (0..8) by which `row` leaves the block: three comparisons.
    #[inline(always)]
    fn exit(&self, row: &[f32]) -> usize {
        let mut s = 0;
        for _ in 0..LEVELS {
            // Left is `x <= t`, so a NaN feature goes right, as in the arena walk.
            let left = row[usize::from(self.features[s])] <= self.thresholds[s];
            s = 2 * s + 2 - usize::from(left);
        }
        s - SLOTS
    }
}

impl PartialEq for Block {
    /// Bitwise on the thresholds.
    fn eq(&self, other: &Self) -> bool {
        self.thresholds.map(f32::to_bits) == other.thresholds.map(f32::to_bits)
            && self.features == other.features
            && self.child_mask == other.child_mask
            && self.first_child == other.first_child
            && self.leaves == other.leaves
            && self.first_mixed == other.first_mixed
            && self.mixed_mask == other.mixed_mask
    }
}

impl_tree_block!(Block);

/// The blocked layout of a list of trees with the same class count.
///
/// ```
/// use lfdnav_ml::{tree::{BlockedForest, DecisionTreeParams}, Classifier, Dataset, Fit};
/// let d = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 1, vec![0, 0, 1, 1], 2).unwrap();
/// let tree = DecisionTreeParams::default().check().unwrap().fit(&d).unwrap();
/// let blocked = BlockedForest::build(std::slice::from_ref(&tree)).unwrap();
/// let mut p = [0f32; 2];
/// blocked.accumulate_row(&[2.6], &mut p);
/// assert_eq!(p, [0.0, 1.0]);
/// assert_eq!(blocked.n_blocks(), 1);
/// ```
#[derive(Clone, PartialEq)]
pub struct BlockedForest {
    blocks: Vec<Block>,
    roots: Vec<u32>,
    mixed: Vec<f32>,
    n_classes: usize,
    n_features: usize,
    /// The four-level byte layout, used instead of the float blocks (then empty) when the
    /// forest fits it and the CPU has AVX2.
    ranked: Option<RankedBlocks>,
}

impl std::fmt::Debug for BlockedForest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BlockedForest")
            .field("n_trees", &self.roots.len())
            .field("n_blocks", &self.blocks.len())
            .field("n_mixed_leaves", &(self.mixed.len() / self.n_classes.max(1)))
            .field("n_classes", &self.n_classes)
            .field("n_features", &self.n_features)
            .finish()
    }
}

impl BlockedForest {
    /// Lays out `trees` (at least one; all with the first one's feature and class counts): the
    /// four-level byte layout when the CPU has AVX2 and the forest fits it, else the float
    /// blocks. `None` only when they do not fit the float blocks either (more than
    /// [`MAX_FEATURES`] features, 2^32 blocks or mixed rows) or an arena is malformed — callers
    /// then keep the plain arena walk.
    pub fn build(trees: &[DecisionTree]) -> Option<BlockedForest> {
        Self::build_with(trees, Kernel::detect())
    }

    /// [`BlockedForest::build`] for `kernel`: the four-level byte layout when `kernel` is a SIMD
    /// one (it must run on this CPU) and the forest fits it, else the float blocks
    /// ([`Kernel::Portable`] always gives the float blocks, the layout of a CPU without AVX2).
    pub fn build_with(trees: &[DecisionTree], kernel: Kernel) -> Option<BlockedForest> {
        let first = trees.first()?;
        let (k, nf) = (first.n_classes, first.n_features);
        if trees.iter().any(|t| t.n_classes != k || t.n_features != nf)
            || nf == 0
            || nf > MAX_FEATURES
            || k == 0
        {
            return None;
        }
        let mut f = BlockedForest {
            blocks: Vec::new(),
            roots: Vec::new(),
            mixed: Vec::new(),
            n_classes: k,
            n_features: nf,
            ranked: None,
        };
        if kernel != Kernel::Portable {
            f.ranked = RankedBlocks::build(trees, kernel);
            if f.ranked.is_some() {
                return Some(f);
            }
        }
        for t in trees {
            f.roots.push(u32::try_from(f.blocks.len()).ok()?);
            f.push_tree(t)?;
        }
        let mixed_rows = f.mixed.len() / k;
        (u32::try_from(f.blocks.len()).is_ok() && u32::try_from(k + mixed_rows).is_ok()).then_some(f)
    }

    /// The four-level byte layout predictions walk, if the forest has it (see
    /// [`ranked_blocks`](super::ranked_blocks)); else they walk the float blocks.
    pub fn ranked_blocks(&self) -> Option<&RankedBlocks> {
        self.ranked.as_ref()
    }

    /// Appends `tree`'s blocks ([`lay_out_tree`]).
    fn push_tree(&mut self, tree: &DecisionTree) -> Option<()> {
        let nf = self.n_features;
        lay_out_tree(tree, &mut self.blocks, &mut self.mixed, |block: &mut Block, s, node| {
            if node.feature as usize >= nf {
                return None;
            }
            block.features[s] = node.feature as u16;
            block.thresholds[s] = node.threshold;
            Some(())
        })
    }

    /// Number of trees.
    pub fn n_trees(&self) -> usize {
        self.ranked.as_ref().map_or(self.roots.len(), RankedBlocks::n_trees)
    }

    /// Number of 64-byte blocks of all trees, in the layout predictions walk.
    pub fn n_blocks(&self) -> usize {
        self.ranked.as_ref().map_or(self.blocks.len(), RankedBlocks::n_blocks)
    }

    /// Number of classes.
    pub fn n_classes(&self) -> usize {
        self.n_classes
    }

    /// Number of features.
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// Takes `row` through block `b`: three comparisons, then the exit's child block or leaf.
    #[inline(always)]
    fn step(&self, b: u32, row: &[f32]) -> Step {
        let block = &self.blocks[b as usize];
        let exit = block.exit(row);
        let leaf = block.leaves[exit];
        let children = (u32::from(block.child_mask), block.first_child);
        exit_step(exit, children, leaf, (u32::from(block.mixed_mask), block.first_mixed), self.n_classes)
    }

    /// Adds the class distribution of `leaf` (a [`Step::Leaf`] payload) to `out`.
    #[inline(always)]
    fn add_leaf(&self, leaf: u32, out: &mut [f32]) {
        add_leaf(leaf, &self.mixed, self.n_classes, out);
    }

    /// Walks `n` jobs (job `j` descends from block `root(j)` with row `row(j)`) `L` at a time
    /// ([`descend_lanes`]).
    #[inline(always)]
    fn descend_jobs<'r, const L: usize>(
        &self,
        n: usize,
        root: impl Fn(usize) -> u32,
        row: impl Fn(usize) -> &'r [f32],
        found: impl FnMut(usize, u32),
    ) {
        let step = |j: usize, b: u32| self.step(b, row(j));
        descend_lanes::<L>(n, root, step, |b| prefetch_index(&self.blocks, b as usize), found);
    }

    /// Adds every tree's class distribution for `row` to `out` (length `n_classes`), tree after
    /// tree, exactly as summing [`DecisionTree::proba_of`] over the trees does. `row` must have
    /// `n_features` values (a shorter one panics, like the arena walk).
    ///
    /// `ROW_LANES` trees are walked at once (a lane whose tree is done takes the next tree); the
    /// leaves found are added in tree order afterwards.
    pub fn accumulate_row(&self, row: &[f32], out: &mut [f32]) {
        if let Some(ranked) = &self.ranked {
            return ranked.accumulate_row(row, out);
        }
        let row = &row[..self.n_features];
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
    /// wide) to `out` (row-major, `n_classes` wide): tree-major, `BLOCK_LANES` rows walking the
    /// same tree at once, so one tree's blocks stay in cache across the batch. Each row's sums are
    /// made in tree order, bit-identical to [`BlockedForest::accumulate_row`].
    pub fn accumulate_block(&self, rows: &[f32], out: &mut [f32]) {
        if let Some(ranked) = &self.ranked {
            return ranked.accumulate_block(rows, out);
        }
        let (nf, k) = (self.n_features, self.n_classes);
        let n = rows.len() / nf;
        debug_assert_eq!(out.len(), n * k);
        for &root in &self.roots {
            self.descend_jobs::<BLOCK_LANES>(
                n,
                |_| root,
                |r| -> &[f32] { &rows[r * nf..(r + 1) * nf] },
                |r, leaf| self.add_leaf(leaf, &mut out[r * k..(r + 1) * k]),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::block_layout::pure_class;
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
    fn a_block_is_one_cache_line() {
        assert_eq!(std::mem::size_of::<Block>(), 64);
        assert_eq!(std::mem::align_of::<Block>(), 64);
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
        // 21 trees (more than the lanes, and a tail); min_samples_leaf > 1 makes mixed leaves.
        let (trees, d) = forest(21, 3);
        let b = BlockedForest::build(&trees).unwrap();
        // The float blocks (whichever layout `build` chose, the two must agree).
        let fb = BlockedForest::build_with(&trees, Kernel::Portable).unwrap();
        assert!(!fb.mixed.is_empty());
        assert_eq!((b.n_trees(), fb.n_trees()), (21, 21));
        // Deep trees take several blocks each, and fewer blocks than splits.
        let splits: usize = trees.iter().map(|t| t.nodes().iter().filter(|n| !n.is_leaf()).count()).sum();
        assert!(fb.n_blocks() > 21 && fb.n_blocks() < splits, "{} blocks, {splits} splits", fb.n_blocks());
        let mut block = vec![0f32; d.n_rows() * 4];
        b.accumulate_block(d.features().as_slice(), &mut block);
        for r in 0..d.n_rows() {
            let row = d.features().row(r);
            let want = plain(&trees, row, 4);
            let (mut got, mut float) = ([0f32; 4], [0f32; 4]);
            b.accumulate_row(row, &mut got);
            fb.accumulate_row(row, &mut float);
            assert_eq!(want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), got.map(f32::to_bits));
            assert_eq!(float.map(f32::to_bits), got.map(f32::to_bits));
            assert_eq!(&block[r * 4..r * 4 + 4], &got[..]);
        }
    }

    /// More than 64 features (beyond the byte layout): the float blocks, equal to the arena
    /// walk, also with a NaN feature.
    #[test]
    fn wide_rows_match_the_arena() {
        let d = synth::blobs(500, 70, 3, 0.9, 8);
        let trees: Vec<DecisionTree> = (0..20)
            .map(|t| {
                let p = DecisionTreeParams::default().max_features(MaxFeatures::Count(4)).seed(t);
                p.check().unwrap().fit(&d).unwrap()
            })
            .collect();
        let b = BlockedForest::build(&trees).unwrap();
        assert!(b.ranked_blocks().is_none());
        assert!(trees.iter().any(|t| t.nodes().iter().any(|n| !n.is_leaf() && n.feature >= 64)));
        for r in 0..d.n_rows() {
            let mut row = d.features().row(r).to_vec();
            if r % 7 == 0 {
                row[r % 70] = f32::NAN;
            }
            let want = plain(&trees, &row, 3);
            let mut got = [0f32; 3];
            b.accumulate_row(&row, &mut got);
            assert_eq!(
                want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                got.map(f32::to_bits),
                "row {r}"
            );
        }
    }

    /// Beyond 256 features (`u16` feature indices) and 255 classes (every leaf of a class from
    /// 255 on is a mixed one).
    #[test]
    fn many_features_and_classes_match_the_arena() {
        let (n, nf, k) = (600usize, 300usize, 300usize);
        let x: Vec<f32> = (0..n * nf).map(|i| ((i * 7919 % 1009) as f32 * 0.37).sin()).collect();
        let y: Vec<u32> = (0..n as u32).map(|r| r / 2).collect();
        let d = crate::Dataset::new(x, nf, y, k).unwrap();
        let trees: Vec<DecisionTree> = (0..3)
            .map(|t| {
                let p = DecisionTreeParams::default().max_features(MaxFeatures::Count(40)).seed(t);
                p.check().unwrap().fit(&d).unwrap()
            })
            .collect();
        assert!(trees.iter().any(|t| t.nodes().iter().any(|n| !n.is_leaf() && n.feature >= 256)));
        let b = BlockedForest::build(&trees).unwrap();
        assert!(b.ranked_blocks().is_none());
        for r in 0..n {
            let want = plain(&trees, d.features().row(r), k);
            let mut got = vec![0f32; k];
            b.accumulate_row(d.features().row(r), &mut got);
            assert_eq!(want, got, "row {r}");
        }
    }

    #[test]
    fn a_single_leaf_tree_is_one_block() {
        let d = crate::Dataset::new(vec![0.0, 1.0], 1, vec![1, 1], 3).unwrap();
        let tree = DecisionTreeParams::default().check().unwrap().fit(&d).unwrap();
        let b = BlockedForest::build(&[tree.clone(), tree]).unwrap();
        assert_eq!(b.n_blocks(), 2);
        let mut p = [0f32; 3];
        b.accumulate_row(&[f32::NAN], &mut p);
        assert_eq!(p, [0.0, 2.0, 0.0]);
    }

    #[test]
    fn mismatched_or_malformed_trees_are_refused() {
        let (mut trees, _) = forest(2, 4);
        assert!(BlockedForest::build(&[]).is_none());
        let mut cyclic = trees[0].clone();
        let last = cyclic.nodes.len() - 1;
        let split = cyclic.nodes.iter().position(|n| !n.is_leaf()).unwrap();
        cyclic.nodes[split].left = split as u32; // a split that is its own child
        assert!(BlockedForest::build(&[cyclic.clone()]).is_none());
        cyclic.nodes[split].left = last as u32 + 7; // out of range
        assert!(BlockedForest::build(&[cyclic]).is_none());
        trees[1].n_classes = 5;
        assert!(BlockedForest::build(&trees).is_none());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Both layouts (whichever `build` chose and the float blocks) equal the arena walk bit
        /// for bit, single row and batch, for random rows (outside the training range, on
        /// thresholds, NaN, ±0, ±inf).
        #[test]
        fn blocked_equals_arena_on_random_rows(
            seed in 0u64..500,
            rows in proptest::collection::vec(proptest::collection::vec(-4f32..4.0, 5), 1..40),
            nan_at in 0usize..10,
            on_threshold in 0usize..10,
            special_at in 0usize..10,
            special in 0usize..4,
        ) {
            let (trees, _) = forest(18, seed);
            let b = BlockedForest::build(&trees).unwrap();
            let fb = BlockedForest::build_with(&trees, Kernel::Portable).unwrap();
            let mut flat: Vec<f32> = rows.concat();
            if nan_at < flat.len() {
                flat[nan_at] = f32::NAN;
            }
            if special_at < flat.len() {
                flat[special_at] = [f32::INFINITY, f32::NEG_INFINITY, 0.0, -0.0][special];
            }
            if on_threshold < flat.len() {
                let n = trees[0].nodes()[0];
                flat[on_threshold - on_threshold % 5 + n.feature as usize] = n.threshold;
            }
            let mut block = vec![0f32; rows.len() * 4];
            b.accumulate_block(&flat, &mut block);
            for (r, row) in flat.chunks(5).enumerate() {
                let want = plain(&trees, row, 4);
                let (mut got, mut float) = ([0f32; 4], [0f32; 4]);
                b.accumulate_row(row, &mut got);
                fb.accumulate_row(row, &mut float);
                proptest::prop_assert_eq!(want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    got.map(f32::to_bits).to_vec());
                proptest::prop_assert_eq!(float.map(f32::to_bits), got.map(f32::to_bits));
                proptest::prop_assert_eq!(&block[r * 4..r * 4 + 4], &got[..]);
            }
        }
    }
}
