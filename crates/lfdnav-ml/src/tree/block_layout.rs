//! The block layout both blocked forests share: a tree cut into blocks of a few split levels,
//! each exit of a block leading to a child block, a pure leaf or a row of mixed probabilities
//! ([`Step`]), the one routine that lays a tree out in blocks of any [`TreeBlock`] type
//! ([`lay_out_tree`]), and the lane walks and leaf sums over them. [`super::blocked`] (three
//! levels a cache line) and [`super::ranked_blocks`] (four levels, byte ranks) each define their
//! block type and use these.

use super::{DecisionTree, Node, LEAF};

/// The `leaves` entry of an exit that is a mixed leaf (classes from 255 on are always mixed).
pub(crate) const MIXED: u8 = u8::MAX;
/// Trees walked at once for one row.
pub(crate) const ROW_LANES: usize = 16;
/// Rows walked at once through one tree in a batch.
pub(crate) const BLOCK_LANES: usize = 16;

/// Where one descent step through a block leads.
pub(crate) enum Step {
    /// Into the child block with this index.
    Block(u32),
    /// To a leaf: a class `c < n_classes` (pure), or `n_classes + r` for row `r` of the mixed
    /// table.
    Leaf(u32),
}

/// Where exit `exit` of a block leads: `children` is the block's `(child mask, first child)`,
/// `leaf` the exit's pure class or [`MIXED`], `mixed` the block's `(mixed mask, first mixed
/// row)`, `k` the class count.
#[inline(always)]
pub(crate) fn exit_step(exit: usize, children: (u32, u32), leaf: u8, mixed: (u32, u32), k: usize) -> Step {
    let below = (1u32 << exit) - 1;
    if children.0 >> exit & 1 == 1 {
        Step::Block(children.1 + (children.0 & below).count_ones())
    } else if leaf == MIXED {
        Step::Leaf(k as u32 + mixed.1 + (mixed.0 & below).count_ones())
    } else {
        Step::Leaf(u32::from(leaf))
    }
}

/// Adds the class distribution of `leaf` (a [`Step::Leaf`] payload: a class below `k`, else
/// `k` + a row of the `mixed` table) to `out`.
#[inline(always)]
pub(crate) fn add_leaf(leaf: u32, mixed: &[f32], k: usize, out: &mut [f32]) {
    let leaf = leaf as usize;
    if leaf < k {
        out[leaf] += 1.0;
    } else {
        let r = leaf - k;
        for (o, &p) in out.iter_mut().zip(&mixed[r * k..(r + 1) * k]) {
            *o += p;
        }
    }
}

/// Walks `n` jobs `L` at a time, job `j` descending from block `root(j)` by `step(j, block)`,
/// a block per lane per step: a lane that moves to a block prefetches it (`prefetch(block)`),
/// and a lane whose job reaches its leaf hands it to `found(j, leaf)` and takes the next job
/// at once, so that many independent loads stay in flight until the last jobs.
#[inline(always)]
pub(crate) fn descend_lanes<const L: usize>(
    n: usize,
    root: impl Fn(usize) -> u32,
    mut step: impl FnMut(usize, u32) -> Step,
    mut prefetch: impl FnMut(u32),
    mut found: impl FnMut(usize, u32),
) {
    if n < L {
        for j in 0..n {
            let mut b = root(j);
            let leaf = loop {
                match step(j, b) {
                    Step::Block(next) => b = next,
                    Step::Leaf(leaf) => break leaf,
                }
            };
            found(j, leaf);
        }
        return;
    }
    let mut block: [u32; L] = std::array::from_fn(&root);
    let mut job: [usize; L] = std::array::from_fn(|j| j);
    let (mut next, mut active) = (L, L);
    while active > 0 {
        for j in 0..L {
            if job[j] == n {
                continue;
            }
            match step(job[j], block[j]) {
                Step::Block(b) => {
                    block[j] = b;
                    prefetch(b);
                }
                Step::Leaf(leaf) => {
                    found(job[j], leaf);
                    if next < n {
                        (job[j], block[j]) = (next, root(next));
                        prefetch(block[j]);
                        next += 1;
                    } else {
                        job[j] = n;
                        active -= 1;
                    }
                }
            }
        }
    }
}

/// The exit fields of a block: bit `e` of `child_mask` set when exit `e` continues in a child
/// block, of `mixed_mask` when it is a mixed leaf, and `leaves[e]` its class ([`MIXED`] for a
/// mixed leaf).
pub(crate) struct ExitsMut<'a> {
    pub(crate) child_mask: &'a mut u16,
    pub(crate) mixed_mask: &'a mut u16,
    pub(crate) leaves: &'a mut [u8],
}

/// Implements [`TreeBlock`] for a block type with the fields `child_mask`, `mixed_mask`
/// (`u16`), `leaves`, `first_child` and `first_mixed`, an associated `EMPTY`, and the module's
/// `LEVELS`.
macro_rules! impl_tree_block {
    ($block:ty) => {
        impl $crate::tree::block_layout::TreeBlock for $block {
            const LEVELS: usize = LEVELS;
            const EMPTY: $block = <$block>::EMPTY;

            fn exits_mut(&mut self) -> $crate::tree::block_layout::ExitsMut<'_> {
                $crate::tree::block_layout::ExitsMut {
                    child_mask: &mut self.child_mask,
                    mixed_mask: &mut self.mixed_mask,
                    leaves: &mut self.leaves,
                }
            }

            fn set_firsts(&mut self, first_child: u32, first_mixed: u32) {
                (self.first_child, self.first_mixed) = (first_child, first_mixed);
            }
        }
    };
}
pub(crate) use impl_tree_block;

/// A block type of a forest layout, as [`lay_out_tree`] fills it.
pub(crate) trait TreeBlock: Copy {
    /// Split levels per block (at most 4): `2^LEVELS - 1` splits in heap order, `2^LEVELS` exits.
    const LEVELS: usize;
    /// A block with no split and no exit set.
    const EMPTY: Self;
    /// The block's exit fields.
    fn exits_mut(&mut self) -> ExitsMut<'_>;

    /// Records where exit `e` leads (for a `Child`, only that it continues).
    fn set_exit(&mut self, e: usize, exit: &BlockExit) {
        let x = self.exits_mut();
        match *exit {
            BlockExit::Child(_) => *x.child_mask |= 1 << e,
            BlockExit::Leaf(c) => x.leaves[e] = c,
            BlockExit::Mixed => {
                x.leaves[e] = MIXED;
                *x.mixed_mask |= 1 << e;
            }
        }
    }

    /// Records the index of the first child block and the mixed-table row of the first mixed
    /// exit.
    fn set_firsts(&mut self, first_child: u32, first_mixed: u32);
}

/// Appends `tree`'s blocks to `blocks` (its mixed leaves' distributions to `mixed`): a block's
/// children contiguously, then each child's subtree in turn (depth first, left first).
/// `split(block, slot, node)` records the arena split `node` at heap slot `slot` (`None`
/// refuses the tree). A slot below a leaf that sits less than `LEVELS` into a block is left
/// empty and all exits below it hold that leaf, so every descent through a block makes the same
/// number of decisions. `None` also for a malformed arena (an index out of range, a cycle) or
/// more than 2^32 blocks or mixed rows.
pub(crate) fn lay_out_tree<B: TreeBlock>(
    tree: &DecisionTree,
    blocks: &mut Vec<B>,
    mixed: &mut Vec<f32>,
    mut split: impl FnMut(&mut B, usize, &Node) -> Option<()>,
) -> Option<()> {
    const MAX_HEAP: usize = 31;
    let (slots, exits) = ((1 << B::LEVELS) - 1, 1 << B::LEVELS);
    debug_assert!(slots + exits <= MAX_HEAP);
    let k = tree.n_classes;
    let start = blocks.len();
    blocks.push(B::EMPTY);
    // (block index, arena node at its root)
    let mut stack: Vec<(usize, u32)> = vec![(start, 0)];
    while let Some((at, root)) = stack.pop() {
        // A malformed arena (a cycle) would make blocks without end; a tree has fewer blocks
        // than splits.
        if blocks.len() - start > tree.nodes.len() {
            return None;
        }
        let mut block = B::EMPTY;
        // The arena node at each heap position of the block (splits, then exits).
        let mut heap = [0u32; MAX_HEAP];
        heap[0] = root;
        for s in 0..slots {
            let node = *tree.nodes.get(heap[s] as usize)?;
            if node.feature == LEAF {
                (heap[2 * s + 1], heap[2 * s + 2]) = (heap[s], heap[s]);
            } else {
                split(&mut block, s, &node)?;
                (heap[2 * s + 1], heap[2 * s + 2]) = (node.left, node.right);
            }
        }
        let first_mixed = u32::try_from(mixed.len() / k).ok()?;
        let (mut children, mut n_children) = ([0u32; 16], 0);
        visit_exits(tree, &heap[slots..slots + exits], mixed, |e, exit| {
            if let BlockExit::Child(a) = exit {
                children[n_children] = a;
                n_children += 1;
            }
            block.set_exit(e, &exit);
        })?;
        let first = blocks.len();
        block.set_firsts(u32::try_from(first).ok()?, first_mixed);
        blocks.resize(first + n_children, B::EMPTY);
        stack.extend(children[..n_children].iter().enumerate().rev().map(|(r, &a)| (first + r, a)));
        blocks[at] = block;
    }
    Some(())
}

/// Where an exit of a block leads, as the block builders see it.
pub(crate) enum BlockExit {
    /// Into a child block rooted at this arena node.
    Child(u32),
    /// To a pure leaf of this class.
    Leaf(u8),
    /// To a mixed leaf, whose distribution was appended to the mixed table.
    Mixed,
}

/// Calls `on(e, exit)` for each exit `e` of a block, `exits[e]` being the arena node it reaches,
/// in order, appending each mixed leaf's distribution to `mixed` (`None` for a node or leaf
/// index out of range).
pub(crate) fn visit_exits(
    tree: &DecisionTree,
    exits: &[u32],
    mixed: &mut Vec<f32>,
    mut on: impl FnMut(usize, BlockExit),
) -> Option<()> {
    let k = tree.n_classes;
    for (e, &a) in exits.iter().enumerate() {
        let node = *tree.nodes.get(a as usize)?;
        if node.feature != LEAF {
            on(e, BlockExit::Child(a));
            continue;
        }
        let leaf = node.left as usize;
        let proba = tree.values.get(leaf * k..(leaf + 1) * k)?;
        match pure_class(proba).filter(|&c| c < MIXED as usize) {
            Some(c) => on(e, BlockExit::Leaf(c as u8)),
            None => {
                mixed.extend_from_slice(proba);
                on(e, BlockExit::Mixed);
            }
        }
    }
    Some(())
}

/// The class of a pure distribution (exactly one entry `1.0`, every other `+0.0`).
pub(crate) fn pure_class(proba: &[f32]) -> Option<usize> {
    let c = proba.iter().position(|&p| p.to_bits() == 1f32.to_bits())?;
    proba.iter().enumerate().all(|(j, &p)| j == c || p.to_bits() == 0).then_some(c)
}
