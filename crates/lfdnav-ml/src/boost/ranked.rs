//! The [`CompleteTrees`] layout with every threshold replaced by its *rank*: 2 bytes a split
//! instead of 8, and one byte load in place of a float comparison at each step.
//!
//! At build time every feature's distinct split thresholds are sorted, `T_f[0] < T_f[1] < …`,
//! and concatenated into one table; a split `x_f < T_f[r]` is stored as the `u16` position
//! `g = start_f + r` of its threshold in that table. A prediction first *ranks the row*: for
//! each feature, `b_f = #{r : T_f[r] <= x_f}` (a binary search; a `NaN` counts as above every
//! threshold), and it writes a `bool` table `right[g] = true` for `g - start_f < b_f` (a
//! per-thread table of `2^16` bytes, so that a `u16` indexes it without a check; each row
//! rewrites the model's entries). Then `x_f < T_f[r]` ⇔ `b_f <= r` ⇔ `!right[g]`, so every
//! step is `p = 2p + right[node[p]]` (a `bool` is 0 or 1, so the compiler knows that `p` stays
//! inside the tree and the step needs no mask), with the outcome of the float comparison, including a
//! `NaN` going right: the sums are bit-identical to [`CompleteTrees::accumulate`] (and so to
//! [`TreeArena::accumulate_complete`](super::TreeArena::accumulate_complete)).
//!
//! A tree of depth 6 is then 128 bytes of splits (two cache lines) beside its 64 leaves, which
//! hold the tree's weight already applied (`v * w` rounded once at build time, as the walk of
//! [`CompleteTrees`] would round it at every prediction; `v` itself when `w == 1`). The sums
//! are kept in a fixed-size array during the walk (at most [`MAX_GROUPS`] groups).

use super::complete::CompleteTrees;

/// Most distinct thresholds over all features (the size of the per-row table).
pub const MAX_THRESHOLDS: usize = 1 << 16;
/// Most output groups.
pub const MAX_GROUPS: usize = 64;

thread_local! {
    /// Each thread's table of a row's decisions (`right[g]` is 0 or 1), reused from row to
    /// row: a row rewrites the entries of the model it is walked through.
    static RIGHT: std::cell::RefCell<Box<[bool; MAX_THRESHOLDS]>> =
        std::cell::RefCell::new(Box::new([false; MAX_THRESHOLDS]));
}
/// Trees walked in lock-step.
const LANES: usize = 16;

/// Trees with ranked thresholds: see the [module docs](self).
///
/// ```
/// use lfdnav_ml::boost::{CompleteTrees, Node, RankedTrees, TreeArena};
/// let mut a = TreeArena::new();
/// // x1 < 0.5 → (x0 < 2 → 1, else 2), else 3; and a lone leaf 0.25 for group 1.
/// a.push_tree(
///     &[Node::split(1, 0.5, false, 1), Node::split(0, 2.0, false, 3), Node::leaf(3.0, 2),
///       Node::leaf(1.0, 3), Node::leaf(2.0, 4)], 0, 1.0);
/// a.push_tree(&[Node::leaf(0.25, 0)], 1, 1.0);
/// let r = RankedTrees::build(&CompleteTrees::build(&a, 2, 2).unwrap()).unwrap();
/// let mut out = [0f32; 2];
/// r.accumulate(&[5.0, 0.0], &mut out);
/// assert_eq!(out, [2.0, 0.25]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RankedTrees {
    depth: u32,
    n_features: usize,
    /// `starts[f]..starts[f + 1]`: feature `f`'s sorted distinct thresholds in `thresholds`.
    starts: Vec<usize>,
    thresholds: Vec<f32>,
    /// `2^depth` per tree (slot 0 unused): the table position of each split's threshold.
    splits: Vec<u16>,
    /// `2^depth` per tree: the leaf values times the tree's weight.
    leaves: Vec<f32>,
    groups: Vec<u8>,
}

impl RankedTrees {
    /// Ranks the thresholds of `complete`, or `None` when its features hold more than
    /// [`MAX_THRESHOLDS`] distinct thresholds in all or a tree's group is [`MAX_GROUPS`] or
    /// more (callers then keep the float walk).
    pub fn build(complete: &CompleteTrees) -> Option<RankedTrees> {
        let (starts, thresholds) = sorted_thresholds(complete);
        if thresholds.len() > MAX_THRESHOLDS || complete.groups().iter().any(|&g| g as usize >= MAX_GROUPS) {
            return None;
        }
        let splits = complete
            .splits()
            .map(|split| match split {
                Some((threshold, feature)) => {
                    let f = feature as usize;
                    (starts[f] + rank_of(&thresholds[starts[f]..starts[f + 1]], threshold)) as u16
                }
                // Any position: the leaves below a dummy are all the same.
                None => 0,
            })
            .collect();
        Some(RankedTrees {
            depth: complete.depth(),
            n_features: complete.n_features(),
            starts,
            thresholds,
            splits,
            leaves: weighted_leaves(complete),
            groups: complete.groups().iter().map(|&g| g as u8).collect(),
        })
    }

    /// The common depth of the trees.
    pub fn depth(&self) -> u32 {
        self.depth
    }

    /// Number of distinct thresholds over all features.
    pub fn n_thresholds(&self) -> usize {
        self.thresholds.len()
    }

    /// Adds every tree's weighted output for `row` to `out[group]` (groups beyond `out` are
    /// ignored), tree after tree, bit-identical to [`CompleteTrees::accumulate`]. `row` must
    /// have the `n_features` values the trees were built for (a shorter one panics); a `NaN`
    /// goes right.
    #[inline(never)]
    pub fn accumulate(&self, row: &[f32], out: &mut [f32]) {
        RIGHT.with_borrow_mut(|right| {
            self.rank_row(row, right);
            // The sums in a fixed-size copy (indices masked, no bounds checks); groups beyond
            // `out` add into slots that are not copied back.
            let mut sums = [0f32; MAX_GROUPS];
            let m = out.len().min(MAX_GROUPS);
            sums[..m].copy_from_slice(&out[..m]);
            macro_rules! by_depth {
                ($($d:literal),*) => {
                    match self.depth {
                        $($d => self.walk::<{ 1 << $d }, { LANES << $d }>(right, &mut sums),)*
                        _ => unreachable!("CompleteTrees refuses depths above its MAX_DEPTH"),
                    }
                };
            }
            by_depth!(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10);
            out[..m].copy_from_slice(&sums[..m]);
        })
    }

    /// Sets `right[start_f + r]` to whether `row[f]` goes right of threshold `T_f[r]`, for every
    /// threshold (the rest of the table is not read).
    #[inline(always)]
    fn rank_row(&self, row: &[f32], right: &mut [bool; MAX_THRESHOLDS]) {
        let row = &row[..self.n_features];
        for ((&x, &s), &e) in row.iter().zip(&self.starts).zip(&self.starts[1..]) {
            let above = thresholds_at_or_below(&self.thresholds[s..e], x);
            let (r, l) = right[s..e].split_at_mut(above);
            r.fill(true);
            l.fill(false);
        }
    }

    /// The walk for trees of `N = 2^D` slots, `M = LANES * N` (fixed-size views, so that the
    /// masked indices need no bounds checks).
    #[inline(always)]
    fn walk<const N: usize, const M: usize>(
        &self,
        right: &[bool; MAX_THRESHOLDS],
        sums: &mut [f32; MAX_GROUPS],
    ) {
        let depth = N.trailing_zeros();
        let go = |g: u16| usize::from(right[g as usize]);
        let mut add =
            |g: u8, leaf: &[f32; N], p: usize| sums[g as usize & (MAX_GROUPS - 1)] += leaf[p & (N - 1)];
        let mut chunks = self.splits.chunks_exact(M);
        let mut leaf_chunks = self.leaves.chunks_exact(M);
        let mut group_chunks = self.groups.chunks_exact(LANES);
        for ((chunk, leaves), groups) in (&mut chunks).zip(&mut leaf_chunks).zip(&mut group_chunks) {
            let chunk: &[u16; M] = chunk.try_into().expect("LANES trees");
            let leaves: &[f32; M] = leaves.try_into().expect("LANES trees");
            let groups: &[u8; LANES] = groups.try_into().expect("LANES trees");
            let mut pos = [1usize; LANES];
            for _ in 0..depth {
                for (j, p) in pos.iter_mut().enumerate() {
                    *p = 2 * *p + go(chunk[j * N + *p]);
                }
            }
            for (j, &p) in pos.iter().enumerate() {
                let leaf: &[f32; N] = leaves[j * N..(j + 1) * N].try_into().expect("N leaves");
                add(groups[j], leaf, p);
            }
        }
        let rest = chunks.remainder().chunks_exact(N).zip(leaf_chunks.remainder().chunks_exact(N));
        for ((tree, leaves), &g) in rest.zip(group_chunks.remainder()) {
            let tree: &[u16; N] = tree.try_into().expect("N splits");
            let mut p = 1;
            for _ in 0..depth {
                p = 2 * p + go(tree[p & (N - 1)]);
            }
            add(g, leaves.try_into().expect("N leaves"), p);
        }
    }
}

/// Every feature's distinct split thresholds of `complete` (its real splits), sorted and
/// concatenated:
/// feature `f`'s are `thresholds[starts[f]..starts[f + 1]]` (`starts` has `n_features + 1`
/// entries).
pub(super) fn sorted_thresholds(complete: &CompleteTrees) -> (Vec<usize>, Vec<f32>) {
    let mut per_feature: Vec<Vec<f32>> = vec![Vec::new(); complete.n_features()];
    for (threshold, feature) in complete.splits().flatten() {
        per_feature[feature as usize].push(threshold);
    }
    let mut starts = Vec::with_capacity(per_feature.len() + 1);
    let mut thresholds = Vec::new();
    for t in &mut per_feature {
        // Distinct by `<` (so 0.0 and -0.0 share a rank): thresholds are finite.
        t.sort_unstable_by(f32::total_cmp);
        t.dedup_by(|a, b| a == b);
        starts.push(thresholds.len());
        thresholds.extend_from_slice(t);
    }
    starts.push(thresholds.len());
    (starts, thresholds)
}

/// The rank of `threshold` among one feature's sorted distinct thresholds `ts`: the number of
/// them below it (its position when it is one of them).
pub(super) fn rank_of(ts: &[f32], threshold: f32) -> usize {
    ts.partition_point(|&c| c < threshold)
}

/// How many of one feature's sorted thresholds `ts` send `x` right (`T <= x`; all of them for
/// a `NaN`).
#[inline(always)]
pub(super) fn thresholds_at_or_below(ts: &[f32], x: f32) -> usize {
    if x.is_nan() {
        ts.len()
    } else {
        ts.partition_point(|&c| c <= x)
    }
}

/// Every tree's `2^D` leaf values times its weight (`v * w` rounded once, as the walk of
/// [`CompleteTrees`] rounds it; `v` itself when `w == 1`).
pub(super) fn weighted_leaves(complete: &CompleteTrees) -> Vec<f32> {
    let width = 1usize << complete.depth();
    complete
        .leaves()
        .chunks_exact(width)
        .zip(complete.weights())
        .flat_map(|(tree, &w)| tree.iter().map(move |&v| if w == 1.0 { v } else { v * w }))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boost::test_trees::{random_row, random_tree};
    use crate::boost::{Node, TreeArena};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn ranked_layout_equals_the_float_walks_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let levels: Vec<f32> = (0..40).map(|i| (i as f32 - 20.0) * 0.06).chain([0.0, -0.0]).collect();
        for (nf, max_depth, n_trees) in
            [(5u32, 6u32, 53usize), (70, 3, 17), (3, 0, 4), (2, 1, 40), (11, 6, 160)]
        {
            let mut a = TreeArena::new();
            for t in 0..n_trees {
                let w = if t % 7 == 3 { 0.3 } else { 1.0 };
                a.push_tree(
                    // Thresholds from `levels`, so that trees share them, as histogram trees do.
                    &random_tree(&mut rng, nf, max_depth, 0.8, |r| levels[r.random_range(0..levels.len())]),
                    (t % 5) as u32,
                    w,
                );
            }
            let c = CompleteTrees::build(&a, nf as usize, 5).unwrap();
            let r = RankedTrees::build(&c).unwrap();
            assert_eq!(r.depth(), c.depth());
            for _ in 0..300 {
                let row = random_row(&mut rng, nf, &levels, 1.3);
                // Four groups of five: trees of group 4 are ignored, as the float walks do.
                let (mut want, mut float, mut got) = ([0.5f32; 4], [0.5f32; 4], [0.5f32; 4]);
                a.accumulate_complete(&row, &mut want);
                c.accumulate(&row, &mut float);
                r.accumulate(&row, &mut got);
                assert_eq!(want.map(f32::to_bits), float.map(f32::to_bits));
                assert_eq!(want.map(f32::to_bits), got.map(f32::to_bits), "{nf} features, depth {max_depth}");
            }
        }
    }

    #[test]
    fn too_many_distinct_thresholds_are_refused() {
        // Stumps on one feature with `n` distinct thresholds 0, 1, …
        let stumps = |n: usize| {
            let mut a = TreeArena::new();
            for t in 0..n {
                a.push_tree(
                    &[Node::split(0, t as f32, false, 1), Node::leaf(1.0, 1), Node::leaf(2.0, 2)],
                    0,
                    1.0,
                );
            }
            CompleteTrees::build(&a, 1, 1).unwrap()
        };
        assert!(RankedTrees::build(&stumps(MAX_THRESHOLDS + 1)).is_none());
        let mut many_groups = TreeArena::new();
        many_groups.push_tree(&[Node::leaf(1.0, 0)], MAX_GROUPS as u32, 1.0);
        assert!(RankedTrees::build(&CompleteTrees::build(&many_groups, 1, MAX_GROUPS + 1).unwrap()).is_none());
        let r = RankedTrees::build(&stumps(MAX_THRESHOLDS)).unwrap();
        assert_eq!(r.n_thresholds(), MAX_THRESHOLDS);
        let mut out = [0f32];
        r.accumulate(&[100.5], &mut out);
        // Thresholds 0..=100 send 100.5 right (2.0), the rest left (1.0).
        assert_eq!(out[0], 101.0 * 2.0 + (MAX_THRESHOLDS - 101) as f32);
    }
}
