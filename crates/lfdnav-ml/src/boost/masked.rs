//! Boosting's fast inference layout: shallow trees over few features with byte ranks, every
//! split of a tree decided at once by SIMD byte compares into one 64-bit mask, and the tree's
//! leaf then found by two table lookups on that mask.
//!
//! Histogram boosting gives at most 255 distinct thresholds per feature, so a threshold's rank
//! `r` within its feature (`T_f[0] < T_f[1] < …`) fits a byte, and so does a row's rank
//! `b_f = #{r : T_f[r] <= x_f}` (all of them for a `NaN`): the split `x_f < T_f[r]` sends the
//! row right exactly when `b_f > r`. With at most 16 features the row's ranks are one 16-byte
//! table.
//!
//! Every tree is laid out as a complete tree of depth 6, built straight from the arena: a leaf
//! above depth 6 is padded (the split slots below it are dummies, feature 0 and rank 0, and the
//! leaves under it all hold its value, so whichever way a row goes it gets that value). Its 63
//! splits are 63 byte slots, one 64-byte block of feature indices beside one of ranks, in an
//! order made for the lookup: slots 0..7 hold the top three levels (breadth-first), and slots
//! `7 + 7i .. 14 + 7i` the three-level subtree below the `i`-th split of level 3. A byte shuffle
//! looks up `b_f` for all 64 slots, a signed byte compare (both sides stored with the sign bit
//! flipped) gives the 64 decisions, and their sign bits are the tree's mask `m` (bit `s` set:
//! slot `s` sends the row right). Then, with `EXIT[t]` the exit (0..8) that a three-level
//! subtree's 7 decisions `t` lead to (the crate's `three_levels` table),
//! `i = EXIT[m & 127]`, `j = EXIT[(m >> (7 + 7i)) & 127]`, and the leaf is `8i + j` (one table,
//! `SUBTREE`, holds both `8i` and `7 + 7i`): no walk, no dependent load into the tree. The 64
//! leaves of a tree hold its weight already applied (`v * w` rounded once at build time, as the
//! arena walk rounds it at every prediction; `v` itself when `w == 1`).
//!
//! The layout is built only for CPUs with AVX2 (x86-64 level v3), through `pulp`'s safe
//! dispatch (so the crate keeps `forbid(unsafe_code)`): AVX-512 computes the mask with one
//! 64-byte shuffle and one compare into a mask register, AVX2 with two 32-byte shuffles,
//! compares and byte-mask moves; AVX-512 is taken where present because it is the faster kernel
//! (measured: `docs/benchmarks.md`, "Boosting single row: masked trees against the ranked walk").
//! Any other CPU or model (deeper trees, more features or thresholds) walks the arena
//! ([`TreeArena::accumulate_complete`]), as rows with missing values always do: the sums here are
//! bit-identical to it, tree after tree in `f32`, a `NaN` going right.

#![cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]

#[cfg(target_arch = "x86_64")]
use pulp::{
    bytemuck::cast,
    x86::{V3, V4},
};

use super::tree::{TreeArena, FEATURE_MASK};
use crate::three_levels::{exit_of, EXIT};

/// The deepest trees laid out this way (every tree is padded to this depth).
pub const MAX_DEPTH: u32 = 6;
/// Most output groups (the sums are a fixed-size array during the walk).
pub const MAX_GROUPS: usize = 64;
/// Most features (a row's ranks are one 16-byte shuffle table).
pub const MAX_FEATURES: usize = 16;
/// Most distinct thresholds of one feature (a rank is a byte).
pub const MAX_FEATURE_THRESHOLDS: usize = 255;

/// Byte slots of a block: the 63 splits of a depth-6 tree and one unused.
const SLOTS: usize = 64;
/// Leaves of a depth-6 tree.
const LEAVES: usize = 64;
/// The sign bit of a byte: ranks are stored and compared with it flipped.
const SIGN: u8 = 0x80;

/// The slot of split `p` (breadth-first from 1) of a depth-6 tree: the top three levels in
/// slots 0..7, then the three-level subtree below level-3 split `8 + i` in `7 + 7i ..`.
const fn slot(p: usize) -> usize {
    let level = (usize::BITS - 1 - p.leading_zeros()) as usize;
    if level < 3 {
        p - 1
    } else {
        let below = level - 3;
        let i = (p >> below) - 8;
        // `p`'s position (from 1) within its subtree.
        let q = (1 << below) | (p & ((1 << below) - 1));
        7 + 7 * i + q - 1
    }
}

/// `SLOT[p]` is [`slot`]`(p)` for `p` in 1..64.
#[cfg(test)]
const SLOT: [u8; SLOTS] = {
    let mut t = [0u8; SLOTS];
    let mut p = 1;
    while p < SLOTS {
        t[p] = slot(p) as u8;
        p += 1;
    }
    t
};

/// `SUBTREE[t]`, for the top three levels' decisions `t`: the first leaf below the level-3
/// split they lead to, `8i` for `i = EXIT[t]`, in the high byte, and the first slot of its
/// subtree, `7 + 7i`, in the low byte.
const SUBTREE: [u16; 128] = {
    let mut t = [0u16; 128];
    let mut decisions = 0;
    while decisions < 128 {
        let i = EXIT[decisions] as u16;
        t[decisions] = (8 * i) << 8 | (7 + 7 * i);
        decisions += 1;
    }
    t
};

/// The leaf (0..64) of a depth-6 tree whose slots decide `mask`.
#[inline(always)]
fn leaf_of(mask: u64) -> usize {
    let subtree = SUBTREE[(mask & 127) as usize];
    // A shift by the low byte (at most 56): `>>` of a `u64` by `n & 63` is one instruction.
    let below = (mask >> (subtree & 63)) & 127;
    usize::from(subtree >> 8) + exit_of(below)
}

/// One tree's split slots: feature indices and flipped ranks, two aligned cache lines.
#[derive(Debug, Clone, PartialEq)]
#[repr(C, align(64))]
struct SplitBlock {
    features: [u8; SLOTS],
    /// `r ^ 0x80`, so that a signed compare with `b_f ^ 0x80` is the unsigned `b_f > r`.
    ranks: [u8; SLOTS],
}

use crate::kernel::Kernel;

/// Trees decided by byte masks: see the [module docs](self).
///
/// ```
/// use lfdnav_ml::boost::{MaskedTrees, Node, TreeArena};
/// use lfdnav_ml::kernel::Kernel;
/// let mut a = TreeArena::new();
/// // x1 < 0.5 → (x0 < 2 → 1, else 2), else 3; and a lone leaf 0.25 for group 1.
/// a.push_tree(
///     &[Node::split(1, 0.5, false, 1), Node::split(0, 2.0, false, 3), Node::leaf(3.0, 2),
///       Node::leaf(1.0, 3), Node::leaf(2.0, 4)], 0, 1.0);
/// a.push_tree(&[Node::leaf(0.25, 0)], 1, 1.0);
/// assert!(MaskedTrees::build(&a, 2, 2, Kernel::Portable).is_none(), "SIMD only");
/// for kernel in Kernel::supported().into_iter().filter(|&k| k != Kernel::Portable) {
///     let m = MaskedTrees::build(&a, 2, 2, kernel).unwrap();
///     let mut out = [0f32; 2];
///     m.accumulate(&[5.0, 0.0], &mut out);
///     assert_eq!(out, [2.0, 0.25]);
/// }
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MaskedTrees {
    kernel: Kernel,
    /// `starts[f]..starts[f + 1]`: feature `f`'s sorted distinct thresholds in `thresholds`.
    starts: Vec<usize>,
    thresholds: Vec<f32>,
    blocks: Vec<SplitBlock>,
    /// 64 per tree: the leaf values times the tree's weight.
    leaves: Vec<f32>,
    groups: Vec<u8>,
}

impl MaskedTrees {
    /// Lays out `arena` (over `n_features` inputs and `n_groups` outputs) for `kernel`, or
    /// `None` when the kernel is [`Kernel::Portable`] or does not run on this CPU, the arena is
    /// empty or not valid ([`TreeArena::validate`]), its trees are deeper than [`MAX_DEPTH`],
    /// there are more than [`MAX_FEATURES`] features, a feature has more than
    /// [`MAX_FEATURE_THRESHOLDS`] distinct thresholds, or a tree's group is [`MAX_GROUPS`] or
    /// more (callers then walk the arena).
    pub fn build(
        arena: &TreeArena,
        n_features: usize,
        n_groups: usize,
        kernel: Kernel,
    ) -> Option<MaskedTrees> {
        if kernel == Kernel::Portable
            || !kernel.is_supported()
            || arena.trees.is_empty()
            || n_features > MAX_FEATURES
            || arena.validate(n_features, n_groups).is_err()
            || arena.max_depth() > MAX_DEPTH as usize
            || arena.trees.iter().any(|t| t.group as usize >= MAX_GROUPS)
        {
            return None;
        }
        let (starts, thresholds) = sorted_thresholds(arena, n_features);
        if starts.windows(2).any(|w| w[1] - w[0] > MAX_FEATURE_THRESHOLDS) {
            return None;
        }
        let mut blocks = Vec::with_capacity(arena.trees.len());
        let mut leaves = Vec::with_capacity(arena.trees.len() * LEAVES);
        for tree in &arena.trees {
            // Slot 63 and dummies (below a shallow leaf) keep feature 0 and rank 0: the leaves
            // below a dummy are all the same.
            let mut block = SplitBlock { features: [0; SLOTS], ranks: [SIGN; SLOTS] };
            let mut values = [0f32; LEAVES];
            // (arena index, position breadth-first from 1, level)
            let mut stack = vec![(tree.root as usize, 1usize, 0u32)];
            while let Some((i, p, level)) = stack.pop() {
                let node = arena.nodes[i];
                if node.is_leaf() {
                    // The depth-6 leaves under position `p`: a run of 2^(6 - level).
                    let run = 1usize << (MAX_DEPTH - level);
                    let v = if tree.weight == 1.0 { node.value } else { node.value * tree.weight };
                    values[p * run - LEAVES..][..run].fill(v);
                } else {
                    let f = (node.feature & FEATURE_MASK) as usize;
                    let r = rank_of(&thresholds[starts[f]..starts[f + 1]], node.value);
                    block.features[slot(p)] = f as u8;
                    block.ranks[slot(p)] = r as u8 ^ SIGN;
                    let l = node.left as usize;
                    stack.push((l, 2 * p, level + 1));
                    stack.push((l + 1, 2 * p + 1, level + 1));
                }
            }
            blocks.push(block);
            leaves.extend_from_slice(&values);
        }
        Some(MaskedTrees {
            kernel,
            starts,
            thresholds,
            blocks,
            leaves,
            groups: arena.trees.iter().map(|t| t.group as u8).collect(),
        })
    }

    /// The kernel the trees are decided by.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Adds every tree's weighted output for `row` to `out[group]` (groups beyond `out` are
    /// ignored), tree after tree, bit-identical to [`TreeArena::accumulate_complete`]. `row`
    /// must have the features the trees were built for (a shorter one panics); a `NaN` goes
    /// right.
    #[inline(never)]
    pub fn accumulate(&self, row: &[f32], out: &mut [f32]) {
        let n_features = self.starts.len() - 1;
        let row = &row[..n_features];
        // The row's ranks with the sign bit flipped; unused entries are never looked up.
        let mut ranks = [SIGN; MAX_FEATURES];
        for ((b, &x), w) in ranks.iter_mut().zip(row).zip(self.starts.windows(2)) {
            *b = thresholds_at_or_below(&self.thresholds[w[0]..w[1]], x) as u8 ^ SIGN;
        }
        // The sums in a fixed-size copy (indices masked, no bounds checks); groups beyond
        // `out` add into slots that are not copied back.
        let mut sums = [0f32; MAX_GROUPS];
        let m = out.len().min(MAX_GROUPS);
        sums[..m].copy_from_slice(&out[..m]);
        match self.kernel {
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 if let Some(simd) = V4::try_new() => self.walk_avx512(simd, &ranks, &mut sums),
            #[cfg(target_arch = "x86_64")]
            _ if let Some(simd) = V3::try_new() => self.walk_avx2(simd, &ranks, &mut sums),
            _ => unreachable!("MaskedTrees are built only for x86-64 CPUs with AVX2"),
        }
        out[..m].copy_from_slice(&sums[..m]);
    }

    /// Every tree's block, leaves and group.
    #[inline(always)]
    fn trees(&self) -> impl Iterator<Item = (&SplitBlock, &[f32; LEAVES], u8)> {
        let leaves =
            self.leaves.chunks_exact(LEAVES).map(|l| <&[f32; LEAVES]>::try_from(l).expect("64 leaves"));
        self.blocks.iter().zip(leaves).zip(&self.groups).map(|((b, l), &g)| (b, l, g))
    }

    /// The walk deciding a tree's 63 slots at once with AVX2.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn walk_avx2(&self, simd: V3, ranks: &[u8; MAX_FEATURES], sums: &mut [f32; MAX_GROUPS]) {
        use std::arch::x86_64::{__m128i, __m256i};
        simd.vectorize(
            #[inline(always)]
            || {
                let avx2 = simd.avx2;
                // The row's ranks in both 128-bit lanes: a shuffle looks up within its lane.
                let table = avx2._mm256_broadcastsi128_si256(cast::<_, __m128i>(*ranks));
                let decide = |features: __m256i, ranks: __m256i| {
                    let b = avx2._mm256_shuffle_epi8(table, features);
                    avx2._mm256_movemask_epi8(avx2._mm256_cmpgt_epi8(b, ranks)) as u32
                };
                for (block, leaves, g) in self.trees() {
                    let [f0, f1] = cast::<_, [__m256i; 2]>(block.features);
                    let [r0, r1] = cast::<_, [__m256i; 2]>(block.ranks);
                    let mask = u64::from(decide(f0, r0)) | u64::from(decide(f1, r1)) << 32;
                    sums[usize::from(g) & (MAX_GROUPS - 1)] += leaves[leaf_of(mask) & (LEAVES - 1)];
                }
            },
        )
    }

    /// The walk deciding a tree's 63 slots at once with AVX-512.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn walk_avx512(&self, simd: V4, ranks: &[u8; MAX_FEATURES], sums: &mut [f32; MAX_GROUPS]) {
        use std::arch::x86_64::{__m128i, __m512i};
        simd.vectorize(
            #[inline(always)]
            || {
                // The row's ranks in all four 128-bit lanes: a shuffle looks up within its lane.
                let table = simd.avx512f._mm512_broadcast_i32x4(cast::<_, __m128i>(*ranks));
                for (block, leaves, g) in self.trees() {
                    let b = simd.avx512bw._mm512_shuffle_epi8(table, cast::<_, __m512i>(block.features));
                    let mask = simd.avx512bw._mm512_cmpgt_epi8_mask(b, cast::<_, __m512i>(block.ranks));
                    sums[usize::from(g) & (MAX_GROUPS - 1)] += leaves[leaf_of(mask) & (LEAVES - 1)];
                }
            },
        )
    }
}

/// Every feature's distinct split thresholds in `arena`, sorted and concatenated: feature `f`'s
/// are `thresholds[starts[f]..starts[f + 1]]` (`starts` has `n_features + 1` entries).
fn sorted_thresholds(arena: &TreeArena, n_features: usize) -> (Vec<usize>, Vec<f32>) {
    let mut per_feature: Vec<Vec<f32>> = vec![Vec::new(); n_features];
    for node in arena.nodes.iter().filter(|n| !n.is_leaf()) {
        per_feature[(node.feature & FEATURE_MASK) as usize].push(node.value);
    }
    let mut starts = Vec::with_capacity(n_features + 1);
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
fn rank_of(ts: &[f32], threshold: f32) -> usize {
    ts.partition_point(|&c| c < threshold)
}

/// How many of one feature's sorted thresholds `ts` send `x` right (`T <= x`; all of them for
/// a `NaN`).
#[inline(always)]
fn thresholds_at_or_below(ts: &[f32], x: f32) -> usize {
    if x.is_nan() {
        ts.len()
    } else {
        ts.partition_point(|&c| c <= x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boost::test_trees::{random_row, random_tree};
    use crate::boost::{Node, TreeArena};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The SIMD kernels this CPU runs (none without AVX2: then nothing here is built).
    fn kernels() -> Vec<Kernel> {
        Kernel::supported().into_iter().filter(|&k| k != Kernel::Portable).collect()
    }

    /// The slots are a bijection from splits 1..64 onto slots 0..63, and the two lookups give
    /// the leaf a split-by-split walk reaches, for random masks.
    #[test]
    fn slots_and_lookups_agree_with_a_walk() {
        let mut seen = [false; SLOTS];
        for p in 1..SLOTS {
            assert!(!std::mem::replace(&mut seen[usize::from(SLOT[p])], true), "slot of split {p} taken");
        }
        assert!(!seen[SLOTS - 1], "slot 63 is unused");
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..5000 {
            let mask: u64 = rng.random();
            let mut p = 1;
            for _ in 0..MAX_DEPTH {
                p = 2 * p + (mask >> SLOT[p] & 1) as usize;
            }
            assert_eq!(leaf_of(mask), p - LEAVES, "mask {mask:#x}");
        }
    }

    #[test]
    /// Every kernel equals the arena walk bit for bit, on rows on and between the thresholds,
    /// beyond them, with ±0, ±inf and NaN features, for weighted trees of depths 0 to 6.
    fn masked_layout_equals_the_arena_walk_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        // 255 levels: a feature's thresholds may reach the byte limit exactly.
        let levels: Vec<f32> = (0..253).map(|i| (i as f32 - 126.0) * 0.01).chain([0.0, -0.0, 9.5]).collect();
        for (nf, max_depth, n_trees) in [
            (5u32, 6u32, 53usize),
            (16, 6, 170),
            (1, 6, 300),
            (3, 0, 4),
            (2, 1, 40),
            (11, 5, 37),
            (16, 3, 33),
        ] {
            let mut a = TreeArena::new();
            for t in 0..n_trees {
                let w = if t % 7 == 3 { 0.3 } else { 1.0 };
                a.push_tree(
                    &random_tree(&mut rng, nf, max_depth, 0.85, |r| levels[r.random_range(0..levels.len())]),
                    (t % 5) as u32,
                    w,
                );
            }
            assert!(MaskedTrees::build(&a, nf as usize, 5, Kernel::Portable).is_none());
            for kernel in kernels() {
                let m = MaskedTrees::build(&a, nf as usize, 5, kernel).unwrap();
                assert_eq!(m.kernel(), kernel);
                for _ in 0..300 {
                    let row = random_row(&mut rng, nf, &levels, 1.5);
                    // Four groups of five: trees of group 4 are ignored, as the arena walk does.
                    let (mut want, mut got) = ([0.5f32; 4], [0.5f32; 4]);
                    a.accumulate_complete(&row, &mut want);
                    m.accumulate(&row, &mut got);
                    assert_eq!(
                        want.map(f32::to_bits),
                        got.map(f32::to_bits),
                        "{kernel:?}, {nf} features, depth {max_depth}"
                    );
                }
            }
        }
    }

    #[test]
    fn layouts_beyond_the_byte_limits_are_refused() {
        let Some(&kernel) = kernels().first() else {
            return; // No layout to build on this CPU.
        };
        let complete = |nf: usize, thresholds: &[f32], depth: u32, group: u32| {
            let mut a = TreeArena::new();
            for &t in thresholds {
                // A chain of `depth` splits on feature `nf - 1` at `t`.
                let mut chain = Vec::new();
                for d in 0..depth as usize {
                    let base = chain.len() as u32;
                    chain.push(Node::split(nf as u32 - 1, t + d as f32 * 1e-3, false, base + 1));
                    chain.push(Node::leaf(d as f32, base + 1));
                }
                let last = chain.len() as u32;
                chain.push(Node::leaf(-1.0, last));
                a.push_tree(&chain, group, 1.0);
            }
            (a, nf, group as usize + 1)
        };
        let build =
            |(a, nf, groups): (TreeArena, usize, usize), kernel| MaskedTrees::build(&a, nf, groups, kernel);
        let many: Vec<f32> = (0..MAX_FEATURE_THRESHOLDS).map(|i| i as f32).collect();
        assert!(build(complete(16, &many, 1, 0), kernel).is_some());
        assert!(build(complete(16, &[0.5], 6, 0), kernel).is_some());
        let mut too_many = many.clone();
        too_many.push(1000.0);
        assert!(build(complete(16, &too_many, 1, 0), kernel).is_none(), "256 thresholds");
        assert!(build(complete(17, &[0.5], 1, 0), kernel).is_none(), "17 features");
        assert!(build(complete(2, &[0.5], 7, 0), kernel).is_none(), "depth 7");
        let groups = MAX_GROUPS as u32;
        assert!(build(complete(2, &[0.5], 1, groups), kernel).is_none(), "group 64");
        // The 255-threshold feature still ranks every value right.
        let m = build(complete(1, &many, 1, 0), kernel).unwrap();
        let mut out = [0f32];
        m.accumulate(&[100.5], &mut out);
        // Thresholds 0..=100 send 100.5 right (-1.0), the other 154 left (0.0).
        assert_eq!(out[0], -101.0);
    }
}
