//! An immutable inference layout of a [`TreeArena`] of shallow trees, built once (at fit or load
//! time) for fast prediction of rows without missing values.
//!
//! Every tree is stored as a *complete* binary tree of the arena's largest depth `D`: its `2^D - 1`
//! splits in breadth-first order from 1 (node `p` has children `2p` and `2p + 1`, so no child
//! index is stored; slot 0 is unused), 8 bytes each (`f32` threshold, `u32` feature), and its
//! `2^D` leaf values as `f32` in one contiguous slab: after `D` steps a row is at `2^D + leaf`. A leaf above depth `D` is padded: the splits below it are dummies and
//! all `2^(D - d)` leaves under it hold its value, so whatever way a row goes it gets that
//! value. A prediction is then exactly `D` branch-free steps per tree, and `LANES` trees are
//! walked in lock-step so that their loads overlap.
//!
//! The split rule is the arena's for a row without `NaN`: `x < threshold` goes left; the outputs
//! are added tree after tree in `f32` with the same weights and groups, so the sums are
//! bit-identical to [`TreeArena::accumulate_complete`].

use super::tree::{TreeArena, FEATURE_MASK};

/// The deepest trees laid out this way (`2^D` leaves per tree).
pub const MAX_DEPTH: u32 = 10;
/// Trees walked in lock-step.
const LANES: usize = 16;

/// One split of a complete tree.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
struct Split {
    threshold: f32,
    feature: u32,
}

/// An arena's trees as complete binary trees of one depth: see the [module docs](self).
///
/// ```
/// use lfdnav_ml::boost::{CompleteTrees, Node, TreeArena};
/// let mut a = TreeArena::new();
/// // x1 < 0.5 → (x0 < 2 → 1, else 2), else 3; and a lone leaf 0.25 for group 1.
/// a.push_tree(
///     &[Node::split(1, 0.5, false, 1), Node::split(0, 2.0, false, 3), Node::leaf(3.0, 2),
///       Node::leaf(1.0, 3), Node::leaf(2.0, 4)], 0, 1.0);
/// a.push_tree(&[Node::leaf(0.25, 0)], 1, 1.0);
/// let c = CompleteTrees::build(&a, 2, 2).unwrap();
/// assert_eq!(c.depth(), 2);
/// let mut out = [0f32; 2];
/// c.accumulate(&[5.0, 0.0], &mut out);
/// assert_eq!(out, [2.0, 0.25]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CompleteTrees {
    depth: u32,
    n_features: usize,
    splits: Vec<Split>,
    /// Parallel to `splits`: whether the slot holds a split of the arena (not slot 0 nor a
    /// dummy below a shallow leaf).
    real: Vec<bool>,
    leaves: Vec<f32>,
    groups: Vec<u32>,
    weights: Vec<f32>,
}

impl CompleteTrees {
    /// Lays out `arena` (over `n_features` inputs and `n_groups` outputs), or `None` when it is
    /// not valid ([`TreeArena::validate`]), has no trees, or is deeper than [`MAX_DEPTH`] —
    /// callers then keep the arena walk.
    pub fn build(arena: &TreeArena, n_features: usize, n_groups: usize) -> Option<CompleteTrees> {
        if arena.trees.is_empty() || arena.validate(n_features, n_groups).is_err() {
            return None;
        }
        let depth = arena.max_depth() as u32;
        if depth > MAX_DEPTH {
            return None;
        }
        let width = 1usize << depth;
        let n_trees = arena.trees.len();
        let mut c = CompleteTrees {
            depth,
            n_features,
            splits: vec![Split { threshold: 0.0, feature: 0 }; n_trees * width],
            real: vec![false; n_trees * width],
            leaves: vec![0.0; n_trees * width],
            groups: arena.trees.iter().map(|t| t.group).collect(),
            weights: arena.trees.iter().map(|t| t.weight).collect(),
        };
        for (t, tr) in arena.trees.iter().enumerate() {
            let splits = &mut c.splits[t * width..(t + 1) * width];
            let leaves = &mut c.leaves[t * width..(t + 1) * width];
            let real = &mut c.real[t * width..(t + 1) * width];
            // (arena index, complete position from 1, level)
            let mut stack = vec![(tr.root as usize, 1usize, 0u32)];
            while let Some((i, pos, level)) = stack.pop() {
                let node = arena.nodes[i];
                if node.is_leaf() {
                    // The leaves under `pos` at depth `depth`: a run of 2^(depth - level).
                    let run = 1usize << (depth - level);
                    let first = pos * run - width;
                    leaves[first..first + run].iter_mut().for_each(|v| *v = node.value);
                } else {
                    splits[pos] = Split { threshold: node.value, feature: node.feature & FEATURE_MASK };
                    real[pos] = true;
                    let l = node.left as usize;
                    stack.push((l, 2 * pos, level + 1));
                    stack.push((l + 1, 2 * pos + 1, level + 1));
                }
            }
        }
        Some(c)
    }

    /// The common depth `D` of the complete trees.
    pub fn depth(&self) -> u32 {
        self.depth
    }

    /// Number of features the trees were built for.
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// Every tree's `2^D` split slots in order, `Some((threshold, feature))` for a split of the
    /// arena, `None` for slot 0 and the dummies below a shallow leaf (whichever way a dummy
    /// sends a row, the row gets the leaf's value).
    pub(super) fn splits(&self) -> impl Iterator<Item = Option<(f32, u32)>> + '_ {
        self.splits.iter().zip(&self.real).map(|(s, &real)| real.then_some((s.threshold, s.feature)))
    }

    /// Every tree's `2^D` leaf values in order (unweighted).
    pub(super) fn leaves(&self) -> &[f32] {
        &self.leaves
    }

    /// Every tree's weight.
    pub(super) fn weights(&self) -> &[f32] {
        &self.weights
    }

    /// Every tree's output group.
    pub(super) fn groups(&self) -> &[u32] {
        &self.groups
    }

    /// Adds every tree's weighted output for `row` to `out[group]` (groups beyond `out` are
    /// ignored), tree after tree, bit-identical to [`TreeArena::accumulate_complete`]. `row`
    /// must have the `n_features` values given to [`CompleteTrees::build`] (a shorter one
    /// panics); a `NaN` goes right.
    // Not inlined: callers get the same code for the walk whatever they are.
    #[inline(never)]
    pub fn accumulate(&self, row: &[f32], out: &mut [f32]) {
        const PAD: usize = 64;
        if self.n_features <= PAD {
            // A fixed-size copy: feature reads need no bounds check (indices are masked).
            let mut buf = [0f32; PAD];
            buf[..self.n_features].copy_from_slice(&row[..self.n_features]);
            self.accumulate_with(|f| buf[f as usize & (PAD - 1)], out);
        } else {
            self.accumulate_with(|f| row[f as usize], out);
        }
    }

    #[inline(always)]
    fn accumulate_with(&self, value: impl Fn(u32) -> f32, out: &mut [f32]) {
        macro_rules! by_depth {
            ($($d:literal),*) => {
                match self.depth {
                    $($d => self.walk::<{ 1 << $d }>(&value, out),)*
                    _ => unreachable!("build() refuses depths above MAX_DEPTH"),
                }
            };
        }
        by_depth!(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10);
    }

    /// The walk for trees of `N = 2^D` slots: fixed-size views, so that the masked indices
    /// need no bounds checks.
    #[inline(always)]
    fn walk<const N: usize>(&self, value: &impl Fn(u32) -> f32, out: &mut [f32]) {
        let depth = N.trailing_zeros();
        let mut add = |t: usize, leaf: usize| {
            let v = self.leaves[t * N + leaf];
            let w = self.weights[t];
            let v = if w == 1.0 { v } else { v * w };
            if let Some(o) = out.get_mut(self.groups[t] as usize) {
                *o += v;
            }
        };
        let step = |tree: &[Split; N], p: usize| {
            let s = tree[p & (N - 1)];
            2 * p + goes_right(value(s.feature), s.threshold)
        };
        let mut chunks = self.splits.chunks_exact(LANES * N);
        for (g, chunk) in (&mut chunks).enumerate() {
            let trees: [&[Split; N]; LANES] =
                std::array::from_fn(|j| chunk[j * N..(j + 1) * N].try_into().expect("N splits"));
            let mut pos = [1usize; LANES];
            for _ in 0..depth {
                for (p, tree) in pos.iter_mut().zip(trees) {
                    *p = step(tree, *p);
                }
            }
            for (j, &p) in pos.iter().enumerate() {
                add(g * LANES + j, p & (N - 1));
            }
        }
        let done = (self.splits.len() - chunks.remainder().len()) / N;
        for (t, tree) in chunks.remainder().chunks_exact(N).enumerate() {
            let tree: &[Split; N] = tree.try_into().expect("N splits");
            let mut p = 1;
            for _ in 0..depth {
                p = step(tree, p);
            }
            add(done + t, p & (N - 1));
        }
    }
}

/// 1 when `x` goes right of `threshold` (`x < threshold` fails, also for `NaN`), else 0.
#[inline(always)]
fn goes_right(x: f32, threshold: f32) -> usize {
    usize::from(x.partial_cmp(&threshold) != Some(std::cmp::Ordering::Less))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boost::test_trees::random_tree;
    use crate::boost::Node;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn complete_layout_equals_the_arena_walk_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for (nf, max_depth, n_trees) in [(5u32, 6u32, 53usize), (70, 3, 17), (3, 0, 4), (2, 1, 40)] {
            let mut a = TreeArena::new();
            for t in 0..n_trees {
                let w = if t % 7 == 3 { 0.5 } else { 1.0 };
                a.push_tree(
                    &random_tree(&mut rng, nf, max_depth, 0.75, |r| r.random_range(-1f32..1.0)),
                    (t % 4) as u32,
                    w,
                );
            }
            let c = CompleteTrees::build(&a, nf as usize, 4).unwrap();
            assert_eq!(c.depth() as usize, a.max_depth());
            for _ in 0..300 {
                let row: Vec<f32> = (0..nf).map(|_| rng.random_range(-1.2f32..1.2)).collect();
                let (mut want, mut got) = ([0f32; 4], [0f32; 4]);
                a.accumulate_complete(&row, &mut want);
                c.accumulate(&row, &mut got);
                assert_eq!(want.map(f32::to_bits), got.map(f32::to_bits), "{nf} features, depth {max_depth}");
            }
        }
    }

    #[test]
    fn invalid_or_too_deep_arenas_are_refused() {
        let mut a = TreeArena::new();
        a.push_tree(&[Node::split(3, 0.0, false, 1), Node::leaf(1.0, 1), Node::leaf(2.0, 2)], 0, 1.0);
        assert!(CompleteTrees::build(&a, 2, 1).is_none(), "feature 3 of 2");
        assert!(CompleteTrees::build(&TreeArena::new(), 2, 1).is_none());
        let mut deep = TreeArena::new();
        // A chain: split d's children are (leaf, split d + 1); the last split ends in two leaves.
        let mut chain = Vec::new();
        for d in 0..=MAX_DEPTH as usize {
            let base = chain.len() as u32;
            chain.push(Node::split(0, d as f32, false, base + 1));
            chain.push(Node::leaf(d as f32, base + 1));
        }
        let last = chain.len() as u32;
        chain.push(Node::leaf(-1.0, last));
        deep.push_tree(&chain, 0, 1.0);
        assert!(deep.validate(1, 1).is_ok());
        assert!(deep.max_depth() > MAX_DEPTH as usize);
        assert!(CompleteTrees::build(&deep, 1, 1).is_none());
    }
}
