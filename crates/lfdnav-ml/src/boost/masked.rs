//! Shallow trees over few features with byte ranks: every split of a tree is decided at once
//! by SIMD byte compares into one 64-bit mask, and the tree's leaf is then found by two table
//! lookups on that mask.
//!
//! [`RankedTrees`](super::RankedTrees) walks a row through a tree by two dependent loads a
//! level (the split's threshold position, then the row's decision there). Histogram boosting
//! gives at most 255 distinct thresholds per feature, so a threshold's rank `r` within its
//! feature fits a byte, and so does a row's rank `b_f = #{r : T_f[r] <= x_f}`: the split
//! `x_f < T_f[r]` sends the row right exactly when `b_f > r`. With at most 16 features the
//! row's ranks are one 16-byte table.
//!
//! Every tree is laid out as a complete tree of depth 6 (a shallower one is padded as
//! [`CompleteTrees`] pads a shallow leaf: the splits below are dummies, the 64 leaves repeat
//! its values). Its 63 splits are 63 byte slots, one 64-byte block of feature indices beside
//! one of ranks, in an order made for the lookup: slots 0..7 hold the top three levels
//! (breadth-first), and slots `7 + 7i .. 14 + 7i` the three-level subtree below the `i`-th
//! split of level 3. A byte shuffle looks up `b_f` for all 64 slots, a signed byte compare
//! (both sides stored with the sign bit flipped) gives the 64 decisions, and their sign bits
//! are the tree's mask `m` (bit `s` set: slot `s` sends the row right). Then, with `EXIT[t]`
//! the exit (0..8) that a three-level subtree's 7 decisions `t` lead to
//! (the crate's `three_levels` table), `i = EXIT[m & 127]`, `j = EXIT[(m >> (7 + 7i)) & 127]`, and the leaf is `8i + j` (one
//! table, `SUBTREE`, holds both `8i` and `7 + 7i`): no walk, no dependent load into the tree.
//!
//! The [`Kernel`] is chosen at run time, the fastest the CPU has, through `pulp`'s safe
//! dispatch (so the crate keeps `forbid(unsafe_code)`): AVX-512 computes the mask with one
//! 64-byte shuffle and one compare into a mask register, AVX2 with two 32-byte shuffles,
//! compares and byte-mask moves, and the portable kernel makes the 6 decisions on the row's
//! path one by one. Both add the trees' weighted leaves tree after tree, so the sums are bit-identical
//! to [`CompleteTrees::accumulate`] (and so to
//! [`TreeArena::accumulate_complete`](super::TreeArena::accumulate_complete)), a `NaN` going
//! right.

#[cfg(target_arch = "x86_64")]
use pulp::{
    bytemuck::cast,
    x86::{V3, V4},
};

use super::complete::CompleteTrees;
use super::ranked::{rank_of, sorted_thresholds, thresholds_at_or_below, weighted_leaves, MAX_GROUPS};
use crate::three_levels::{exit_of, EXIT};

/// The deepest trees laid out this way (every tree is padded to this depth).
pub const MAX_DEPTH: u32 = 6;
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

pub use crate::kernel::Kernel;

/// Trees decided by byte masks: see the [module docs](self).
///
/// ```
/// use lfdnav_ml::boost::{CompleteTrees, MaskedTrees, Node, TreeArena};
/// use lfdnav_ml::boost::masked::Kernel;
/// let mut a = TreeArena::new();
/// // x1 < 0.5 → (x0 < 2 → 1, else 2), else 3; and a lone leaf 0.25 for group 1.
/// a.push_tree(
///     &[Node::split(1, 0.5, false, 1), Node::split(0, 2.0, false, 3), Node::leaf(3.0, 2),
///       Node::leaf(1.0, 3), Node::leaf(2.0, 4)], 0, 1.0);
/// a.push_tree(&[Node::leaf(0.25, 0)], 1, 1.0);
/// let c = CompleteTrees::build(&a, 2, 2).unwrap();
/// for kernel in Kernel::supported() {
///     let m = MaskedTrees::build(&c, kernel).unwrap();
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
    /// Lays out `complete` for `kernel`, or `None` when the kernel does not run on this CPU,
    /// the trees are deeper than [`MAX_DEPTH`], there are more than [`MAX_FEATURES`] features,
    /// a feature has more than [`MAX_FEATURE_THRESHOLDS`] distinct thresholds, or a tree's
    /// group is [`MAX_GROUPS`] or more (callers then keep another layout).
    pub fn build(complete: &CompleteTrees, kernel: Kernel) -> Option<MaskedTrees> {
        let depth = complete.depth();
        if !kernel.is_supported()
            || depth > MAX_DEPTH
            || complete.n_features() > MAX_FEATURES
            || complete.groups().iter().any(|&g| g as usize >= MAX_GROUPS)
        {
            return None;
        }
        let (starts, thresholds) = sorted_thresholds(complete);
        if starts.windows(2).any(|w| w[1] - w[0] > MAX_FEATURE_THRESHOLDS) {
            return None;
        }
        let width = 1usize << depth;
        let splits: Vec<Option<(f32, u32)>> = complete.splits().collect();
        let blocks = splits
            .chunks_exact(width)
            .map(|tree| {
                // Slot 63, slot 0's split and dummies (also the levels below a shallower tree)
                // keep feature 0 and rank 0: the leaves below a dummy are all the same.
                let mut block = SplitBlock { features: [0; SLOTS], ranks: [SIGN; SLOTS] };
                // Split `p` of a depth-`depth` tree is split `p` of its depth-6 padding.
                for (p, &(threshold, feature)) in
                    tree.iter().enumerate().filter_map(|(p, s)| s.as_ref().map(|s| (p, s)))
                {
                    let f = feature as usize;
                    let r = rank_of(&thresholds[starts[f]..starts[f + 1]], threshold);
                    block.features[slot(p)] = feature as u8;
                    block.ranks[slot(p)] = r as u8 ^ SIGN;
                }
                block
            })
            .collect();
        // Leaf `l` of a depth-`depth` tree covers the depth-6 leaves `l * run .. (l + 1) * run`.
        let run = LEAVES >> depth;
        let leaves = weighted_leaves(complete).iter().flat_map(|&v| std::iter::repeat_n(v, run)).collect();
        Some(MaskedTrees {
            kernel,
            starts,
            thresholds,
            blocks,
            leaves,
            groups: complete.groups().iter().map(|&g| g as u8).collect(),
        })
    }

    /// The kernel the trees are decided by.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Adds every tree's weighted output for `row` to `out[group]` (groups beyond `out` are
    /// ignored), tree after tree, bit-identical to [`CompleteTrees::accumulate`]. `row` must
    /// have the features the trees were built for (a shorter one panics); a `NaN` goes right.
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
            Kernel::Avx2 if let Some(simd) = V3::try_new() => self.walk_avx2(simd, &ranks, &mut sums),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 if let Some(simd) = V4::try_new() => self.walk_avx512(simd, &ranks, &mut sums),
            _ => self.walk_portable(&ranks, &mut sums),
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

    /// The walk deciding the 6 splits on the row's path one at a time.
    #[inline(always)]
    fn walk_portable(&self, ranks: &[u8; MAX_FEATURES], sums: &mut [f32; MAX_GROUPS]) {
        for (block, leaves, g) in self.trees() {
            let mut p = 1usize;
            for _ in 0..MAX_DEPTH {
                let s = usize::from(SLOT[p & (SLOTS - 1)]) & (SLOTS - 1);
                let b = ranks[usize::from(block.features[s]) & (MAX_FEATURES - 1)] as i8;
                p = 2 * p + usize::from(b > block.ranks[s] as i8);
            }
            sums[usize::from(g) & (MAX_GROUPS - 1)] += leaves[p & (LEAVES - 1)];
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boost::test_trees::{random_row, random_tree};
    use crate::boost::{Node, TreeArena};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn kernels() -> Vec<Kernel> {
        Kernel::supported()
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
    fn masked_layout_equals_the_float_walks_bit_for_bit() {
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
            let c = CompleteTrees::build(&a, nf as usize, 5).unwrap();
            for kernel in kernels() {
                let m = MaskedTrees::build(&c, kernel).unwrap();
                assert_eq!(m.kernel(), kernel);
                for _ in 0..300 {
                    let row = random_row(&mut rng, nf, &levels, 1.5);
                    // Four groups of five: trees of group 4 are ignored, as the float walks do.
                    let (mut want, mut got) = ([0.5f32; 4], [0.5f32; 4]);
                    c.accumulate(&row, &mut want);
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
            CompleteTrees::build(&a, nf, group as usize + 1).unwrap()
        };
        let many: Vec<f32> = (0..MAX_FEATURE_THRESHOLDS).map(|i| i as f32).collect();
        let kernel = Kernel::Portable;
        assert!(MaskedTrees::build(&complete(16, &many, 1, 0), kernel).is_some());
        assert!(MaskedTrees::build(&complete(16, &[0.5], 6, 0), kernel).is_some());
        let mut too_many = many.clone();
        too_many.push(1000.0);
        assert!(MaskedTrees::build(&complete(16, &too_many, 1, 0), kernel).is_none(), "256 thresholds");
        assert!(MaskedTrees::build(&complete(17, &[0.5], 1, 0), kernel).is_none(), "17 features");
        assert!(MaskedTrees::build(&complete(2, &[0.5], 7, 0), kernel).is_none(), "depth 7");
        let groups = MAX_GROUPS as u32;
        assert!(MaskedTrees::build(&complete(2, &[0.5], 1, groups), kernel).is_none(), "group 64");
        // The 255-threshold feature still ranks every value right.
        let m = MaskedTrees::build(&complete(1, &many, 1, 0), kernel).unwrap();
        let mut out = [0f32];
        m.accumulate(&[100.5], &mut out);
        // Thresholds 0..=100 send 100.5 right (-1.0), the other 154 left (0.0).
        assert_eq!(out[0], -101.0);
    }
}
