//! A single-row layout of a forest whose splits use few distinct thresholds: four levels a
//! cache line instead of three, with every split a byte.
//!
//! A forest fitted here bins each feature once (at most 256 bins), so all its trees split a
//! feature at no more than 255 distinct thresholds `T_f[0] < T_f[1] < …`. A split
//! `x_f <= T_f[r]` is then stored as the byte `r`, and a row is ranked once per prediction,
//! `b_f = #{r : T_f[r] < x_f}` (all of them for a `NaN`): the row goes right exactly when
//! `b_f > r`. With at most 64 features the row's ranks are four 16-byte tables (one with at most
//! 16 features).
//!
//! Every 64-byte block holds a complete four-level subtree: its 15 splits in
//! heap order as 15 feature bytes and 15 rank bytes (stored with the sign bit flipped, as the
//! row's ranks are, so that a signed byte compare is the unsigned `b_f > r`), then its 16
//! exits as in [`BlockedForest`](super::BlockedForest): 16-bit masks of the continuing and
//! the mixed exits, the first child block and mixed row, and a class byte per exit. A descent
//! of a fully grown tree touches a quarter as many lines as it has levels instead of a third.
//! A byte shuffle (SSSE3, run in the AVX2 context) looks up the row's ranks for all 15
//! splits — with more than 16 features, one shuffle in each of the four tables and two byte
//! blends by the feature's bits 4 and 5 —, one compare and a byte-mask move give their 15
//! decisions, and the exit is two table lookups (the top three levels' exit, then the fourth
//! level's split below it).
//!
//! This is the forest's fast layout, built only for CPUs with AVX2 (x86-64 level v3), because
//! only the SIMD lookup makes it faster than the float blocks of
//! [`BlockedForest`](super::BlockedForest), which are the one path of every other CPU and forest
//! (measured: `docs/benchmarks.md`, "Forest single row" and "Inference layouts and model files").
//!
//! Predictions are bit-identical to the arena walk: the same decisions, and the same `f32`
//! additions in tree order.

#![cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]

use prefetch_index::prefetch_index;
#[cfg(target_arch = "x86_64")]
use pulp::{bytemuck::cast, x86::V3};

use super::block_layout::{
    add_leaf, descend_lanes, exit_step, impl_tree_block, lay_out_tree, Step, BLOCK_LANES, MIXED, ROW_LANES,
};
use super::{DecisionTree, LEAF};
use crate::kernel::Kernel;
use crate::three_levels::exit_of;

/// Split levels per block.
const LEVELS: usize = 4;
/// Split slots per block (the sixteenth byte is unused).
#[cfg(test)]
const SLOTS: usize = (1 << LEVELS) - 1;
/// Exits per block.
const EXITS: usize = 1 << LEVELS;
/// Most features (a row's ranks are four 16-byte shuffle tables; a feature is looked up in the
/// table of its bits 4 and 5).
pub const MAX_FEATURES: usize = 64;
/// Most features whose ranks are one shuffle table (one shuffle a block instead of four).
const NARROW_FEATURES: usize = 16;
/// Most distinct thresholds of one feature (a rank is a byte).
pub const MAX_FEATURE_THRESHOLDS: usize = 255;
/// The sign bit of a byte: ranks are stored and compared with it flipped.
const SIGN: u8 = 0x80;

/// One cache line of a tree: see the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
struct RankedBlock {
    /// Split features, heap order.
    features: [u8; EXITS],
    /// Split threshold ranks `r ^ 0x80`, heap order (`b_f > r` goes right).
    ranks: [u8; EXITS],
    /// Class of each pure-leaf exit, [`MIXED`] for a mixed one (unused for continuing exits).
    leaves: [u8; EXITS],
    /// Bit `e` set: exit `e` continues in a child block.
    child_mask: u16,
    /// Bit `e` set: exit `e` is a mixed leaf.
    mixed_mask: u16,
    /// Index of the first child block.
    first_child: u32,
    /// Row of the mixed-distribution table of this block's first mixed exit.
    first_mixed: u32,
}

impl RankedBlock {
    const EMPTY: RankedBlock = RankedBlock {
        features: [0; EXITS],
        ranks: [SIGN; EXITS],
        leaves: [0; EXITS],
        child_mask: 0,
        mixed_mask: 0,
        first_child: 0,
        first_mixed: 0,
    };
}

impl_tree_block!(RankedBlock);

/// A forest's trees in ranked four-level blocks: see the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct RankedBlocks {
    kernel: Kernel,
    /// `starts[f]..starts[f + 1]`: feature `f`'s sorted distinct thresholds in `thresholds`.
    starts: Vec<usize>,
    thresholds: Vec<f32>,
    blocks: Vec<RankedBlock>,
    roots: Vec<u32>,
    mixed: Vec<f32>,
    n_classes: usize,
}

impl RankedBlocks {
    /// Lays out `trees` (at least one, all with the first one's feature and class counts) for
    /// `kernel`, or `None` when the kernel is [`Kernel::Portable`] or does not run on this CPU,
    /// there are more than
    /// [`MAX_FEATURES`] features or 254 classes, a feature has more than
    /// [`MAX_FEATURE_THRESHOLDS`] distinct thresholds, a threshold is `NaN`, or an arena is
    /// malformed (callers then keep another layout).
    pub fn build(trees: &[DecisionTree], kernel: Kernel) -> Option<RankedBlocks> {
        let first = trees.first()?;
        let (k, nf) = (first.n_classes, first.n_features);
        if kernel == Kernel::Portable
            || !kernel.is_supported()
            || trees.iter().any(|t| t.n_classes != k || t.n_features != nf)
            || nf == 0
            || nf > MAX_FEATURES
            || k == 0
            || k >= MIXED as usize
        {
            return None;
        }
        // Each feature's distinct thresholds, kept sorted by insertion (a forest's splits repeat
        // a few hundred bin edges, so this is a binary search a split); distinct by `<`, so
        // 0.0 and -0.0 share a rank, as they split alike.
        let mut per_feature: Vec<Vec<f32>> = vec![Vec::new(); nf];
        for node in trees.iter().flat_map(|t| &t.nodes).filter(|n| n.feature != LEAF) {
            if node.threshold.is_nan() {
                return None;
            }
            let t = per_feature.get_mut(node.feature as usize)?;
            let at = t.partition_point(|&c| c < node.threshold);
            if t.get(at) != Some(&node.threshold) {
                if t.len() == MAX_FEATURE_THRESHOLDS {
                    return None;
                }
                t.insert(at, node.threshold);
            }
        }
        let mut starts = Vec::with_capacity(nf + 1);
        let mut thresholds = Vec::new();
        for t in &per_feature {
            starts.push(thresholds.len());
            thresholds.extend_from_slice(t);
        }
        starts.push(thresholds.len());
        let mut f = RankedBlocks {
            kernel,
            starts,
            thresholds,
            blocks: Vec::new(),
            roots: Vec::new(),
            mixed: Vec::new(),
            n_classes: k,
        };
        for t in trees {
            f.roots.push(u32::try_from(f.blocks.len()).ok()?);
            f.push_tree(t)?;
        }
        let mixed_rows = f.mixed.len() / k;
        (u32::try_from(f.blocks.len()).is_ok() && u32::try_from(k + mixed_rows).is_ok()).then_some(f)
    }

    /// Appends `tree`'s blocks ([`lay_out_tree`]).
    fn push_tree(&mut self, tree: &DecisionTree) -> Option<()> {
        let (starts, thresholds) = (&self.starts, &self.thresholds);
        lay_out_tree(tree, &mut self.blocks, &mut self.mixed, |block: &mut RankedBlock, s, node| {
            let f = node.feature as usize;
            let ts = thresholds.get(*starts.get(f)?..*starts.get(f + 1)?)?;
            block.features[s] = node.feature as u8;
            block.ranks[s] = ts.partition_point(|&c| c < node.threshold) as u8 ^ SIGN;
            Some(())
        })
    }

    /// The kernel the splits are decided by.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Number of 64-byte blocks of all trees.
    pub fn n_blocks(&self) -> usize {
        self.blocks.len()
    }

    /// Number of trees.
    pub fn n_trees(&self) -> usize {
        self.roots.len()
    }

    /// Whether a row's ranks are one shuffle table (at most 16 features).
    #[inline(always)]
    fn is_narrow(&self) -> bool {
        self.starts.len() - 1 <= NARROW_FEATURES
    }

    /// The ranks of `row` (its first `n_features` values) with the sign bit flipped: entry `f`
    /// is `#{r : T_f[r] < x_f}` (all of them for a `NaN`); unused entries are never looked up.
    #[inline(always)]
    fn rank_row(&self, row: &[f32]) -> [u8; MAX_FEATURES] {
        let n_features = self.starts.len() - 1;
        let mut ranks = [SIGN; MAX_FEATURES];
        for ((b, &x), w) in ranks.iter_mut().zip(&row[..n_features]).zip(self.starts.windows(2)) {
            let ts = &self.thresholds[w[0]..w[1]];
            let below = if x.is_nan() { ts.len() } else { ts.partition_point(|&c| c < x) };
            *b = below as u8 ^ SIGN;
        }
        ranks
    }

    /// Adds every tree's class distribution for `row` to `out` (length `n_classes`), tree after
    /// tree, bit-identical to summing [`DecisionTree::proba_of`] over the trees. `row` must have
    /// the features the trees were built for (a shorter one panics).
    ///
    /// `ROW_LANES` trees are walked at once; the leaves found are added in tree order
    /// afterwards.
    pub fn accumulate_row(&self, row: &[f32], out: &mut [f32]) {
        let ranks = self.rank_row(row);
        #[cfg(target_arch = "x86_64")]
        {
            let simd = simd();
            if self.is_narrow() {
                simd.vectorize(
                    #[inline(always)]
                    || self.accumulate_row_with(Ssse3Exit(simd), &ranks, out),
                )
            } else {
                simd.vectorize(
                    #[inline(always)]
                    || self.accumulate_row_with(WideExit(simd), &ranks, out),
                )
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        unreachable!("RankedBlocks are built only for x86-64 CPUs with AVX2 ({ranks:?}, {out:?})")
    }

    /// Adds every tree's class distributions for each row of `rows` (row-major, `n_features`
    /// wide) to `out` (row-major, `n_classes` wide): each row is ranked once, then tree-major,
    /// `BLOCK_LANES` rows walking the same tree at once. Each row's sums are made in tree order,
    /// bit-identical to [`RankedBlocks::accumulate_row`].
    pub fn accumulate_block(&self, rows: &[f32], out: &mut [f32]) {
        let nf = self.starts.len() - 1;
        let ranks: Vec<[u8; MAX_FEATURES]> = rows.chunks_exact(nf).map(|r| self.rank_row(r)).collect();
        debug_assert_eq!(out.len(), ranks.len() * self.n_classes);
        #[cfg(target_arch = "x86_64")]
        {
            let simd = simd();
            if self.is_narrow() {
                simd.vectorize(
                    #[inline(always)]
                    || self.accumulate_block_with(Ssse3Exit(simd), &ranks, out),
                )
            } else {
                simd.vectorize(
                    #[inline(always)]
                    || self.accumulate_block_with(WideExit(simd), &ranks, out),
                )
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        unreachable!("RankedBlocks are built only for x86-64 CPUs with AVX2 ({ranks:?}, {out:?})")
    }

    #[inline(always)]
    fn accumulate_row_with(&self, exit: impl Exit, ranks: &[u8; MAX_FEATURES], out: &mut [f32]) {
        const WINDOW: usize = 256;
        let mut leaves = [0u32; WINDOW];
        for window in self.roots.chunks(WINDOW) {
            self.descend::<ROW_LANES>(
                window.len(),
                |t| window[t],
                |_| ranks,
                exit,
                |t, leaf| leaves[t] = leaf,
            );
            for &leaf in &leaves[..window.len()] {
                add_leaf(leaf, &self.mixed, self.n_classes, out);
            }
        }
    }

    #[inline(always)]
    fn accumulate_block_with(&self, exit: impl Exit, ranks: &[[u8; MAX_FEATURES]], out: &mut [f32]) {
        let k = self.n_classes;
        for &root in &self.roots {
            self.descend::<BLOCK_LANES>(
                ranks.len(),
                |_| root,
                |r| &ranks[r],
                exit,
                |r, leaf| add_leaf(leaf, &self.mixed, k, &mut out[r * k..(r + 1) * k]),
            );
        }
    }

    /// Walks `n` jobs `L` at a time ([`descend_lanes`]): job `j` descends from block `root(j)`
    /// with the row ranks `ranks(j)`, leaving each block by `exit`.
    #[inline(always)]
    fn descend<'r, const L: usize>(
        &self,
        n: usize,
        root: impl Fn(usize) -> u32,
        ranks: impl Fn(usize) -> &'r [u8; MAX_FEATURES],
        exit: impl Exit,
        found: impl FnMut(usize, u32),
    ) {
        let k = self.n_classes;
        descend_lanes::<L>(
            n,
            root,
            // Inlined into the SIMD context, so that the exit's intrinsics are too.
            #[inline(always)]
            |j: usize, b: u32| -> Step {
                let block = &self.blocks[b as usize];
                let e = exit.exit(ranks(j), block) & (EXITS - 1);
                let children = (u32::from(block.child_mask), block.first_child);
                exit_step(e, children, block.leaves[e], (u32::from(block.mixed_mask), block.first_mixed), k)
            },
            |b| prefetch_index(&self.blocks, b as usize),
            found,
        );
    }
}

/// The AVX2 context the layout was built for ([`RankedBlocks::build`] refuses CPUs without it).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn simd() -> V3 {
    V3::try_new().expect("RankedBlocks are built only for CPUs with AVX2")
}

/// How the layout finds the exit (0..16) by which a row of ranks leaves a block.
trait Exit: Copy {
    fn exit(self, ranks: &[u8; MAX_FEATURES], block: &RankedBlock) -> usize;
}

/// All 15 decisions at once of a forest of at most 16 features: a byte shuffle, a compare and
/// a byte-mask move (SSSE3, run in the x86-64-v3 context).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Ssse3Exit(V3);

#[cfg(target_arch = "x86_64")]
impl Exit for Ssse3Exit {
    #[inline(always)]
    fn exit(self, ranks: &[u8; MAX_FEATURES], block: &RankedBlock) -> usize {
        use std::arch::x86_64::__m128i;
        let simd = self.0;
        let table: [__m128i; MAX_FEATURES / 16] = cast(*ranks);
        let b = simd.ssse3._mm_shuffle_epi8(table[0], cast::<_, __m128i>(block.features));
        decisions_exit(simd, b, block)
    }
}

/// All 15 decisions at once of a forest of up to 64 features: a byte shuffle in each of the
/// four 16-byte rank tables (by the feature's low four bits), two byte blends by its bits 4 and
/// 5 (each moved to the byte's sign bit, which the blend reads), then as [`Ssse3Exit`].
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct WideExit(V3);

#[cfg(target_arch = "x86_64")]
impl Exit for WideExit {
    #[inline(always)]
    fn exit(self, ranks: &[u8; MAX_FEATURES], block: &RankedBlock) -> usize {
        use std::arch::x86_64::__m128i;
        let simd = self.0;
        let table: [__m128i; MAX_FEATURES / 16] = cast(*ranks);
        // Features are below 64, so no index byte has its sign bit (which zeroes a shuffle's byte).
        let f = cast::<_, __m128i>(block.features);
        let (r0, r1) = (simd.ssse3._mm_shuffle_epi8(table[0], f), simd.ssse3._mm_shuffle_epi8(table[1], f));
        let (r2, r3) = (simd.ssse3._mm_shuffle_epi8(table[2], f), simd.ssse3._mm_shuffle_epi8(table[3], f));
        // A 16-bit shift by 3 (by 2) moves each byte's bit 4 (bit 5) to its bit 7: bits that cross
        // into the next byte land below bit 7, which the blend ignores.
        let (bit4, bit5) = (simd.sse2._mm_slli_epi16::<3>(f), simd.sse2._mm_slli_epi16::<2>(f));
        let low = simd.sse4_1._mm_blendv_epi8(r0, r1, bit4);
        let high = simd.sse4_1._mm_blendv_epi8(r2, r3, bit4);
        let b = simd.sse4_1._mm_blendv_epi8(low, high, bit5);
        decisions_exit(simd, b, block)
    }
}

/// The exit of `block` for the looked-up ranks `b` of its 15 splits: a signed compare with the
/// split ranks (both stored with the sign bit flipped) and a byte-mask move.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn decisions_exit(simd: V3, b: std::arch::x86_64::__m128i, block: &RankedBlock) -> usize {
    use std::arch::x86_64::__m128i;
    let right = simd.sse2._mm_cmpgt_epi8(b, cast::<_, __m128i>(block.ranks));
    exit_of_decisions(simd.sse2._mm_movemask_epi8(right) as u64)
}

/// The exit (0..16) of a four-level block whose splits decide `decisions` (bit `s` set: split
/// `s` goes right): the top three levels' exit `e`, then split `7 + e` of the fourth level.
#[inline(always)]
fn exit_of_decisions(decisions: u64) -> usize {
    let e = exit_of(decisions);
    2 * e + (decisions >> (7 + e) & 1) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::{BlockedForest, DecisionTreeParams, MaxFeatures};
    use crate::{synth, Fit};

    /// Trees fitted on the same rows, so that they share each feature's bins (as a forest's
    /// trees do): at most 255 thresholds per feature.
    fn forest(n_trees: usize, nf: usize, seed: u64) -> (Vec<DecisionTree>, crate::Dataset) {
        let d = synth::blobs(700, nf, 4, 0.8, seed);
        let trees = (0..n_trees)
            .map(|t| {
                let p = DecisionTreeParams::default()
                    .max_features(MaxFeatures::Count(2.min(nf)))
                    .min_samples_leaf(1 + t % 3)
                    .seed(seed + t as u64);
                p.check().unwrap().fit(&d).unwrap()
            })
            .collect();
        (trees, d)
    }

    #[test]
    fn a_block_is_one_cache_line() {
        assert_eq!(std::mem::size_of::<RankedBlock>(), 64);
        assert_eq!(std::mem::align_of::<RankedBlock>(), 64);
    }

    #[test]
    fn the_four_level_exit_equals_a_walk() {
        for d in 0u64..1 << 16 {
            let mut s = 0usize;
            for _ in 0..LEVELS {
                s = 2 * s + 1 + (d >> s & 1) as usize;
            }
            assert_eq!(exit_of_decisions(d), s - SLOTS, "decisions {d:#b}");
        }
    }

    /// The layout (for every SIMD kernel the CPU runs) equals the arena walk and the float
    /// blocks bit for bit, single row and batch, on the data, on thresholds exactly, beyond the
    /// range, with ±0, ±inf and NaN features.
    #[test]
    fn ranked_blocks_equal_the_arena_walk() {
        for (nf, seed) in [(5, 1), (16, 2), (1, 3), (17, 6), (38, 7), (64, 8)] {
            let (trees, d) = forest(23, nf, seed);
            // Every rank table a row of `nf` features has is looked up by some split.
            for table in 0..nf.div_ceil(16) {
                let used = |n: &crate::tree::Node| !n.is_leaf() && n.feature as usize / 16 == table;
                assert!(trees.iter().any(|t| t.nodes().iter().any(used)), "{nf} features, table {table}");
            }
            let blocked = BlockedForest::build_with(&trees, Kernel::Portable).unwrap();
            assert!(blocked.ranked_blocks().is_none());
            let thresholds: Vec<f32> =
                trees.iter().flat_map(|t| t.nodes()).filter(|n| !n.is_leaf()).map(|n| n.threshold).collect();
            assert!(RankedBlocks::build(&trees, Kernel::Portable).is_none(), "no portable byte walk");
            for kernel in Kernel::supported().into_iter().filter(|&k| k != Kernel::Portable) {
                let ranked = RankedBlocks::build(&trees, kernel).unwrap();
                assert_eq!(ranked.kernel(), kernel);
                assert!(ranked.n_blocks() < blocked.n_blocks(), "four levels a block");
                let (mut rows, mut wants) = (Vec::new(), Vec::new());
                for r in 0..d.n_rows() {
                    let mut row = d.features().row(r).to_vec();
                    match r % 5 {
                        0 => row[r % nf] = f32::NAN,
                        1 => row[r % nf] = thresholds[r % thresholds.len()],
                        2 => row[r % nf] = [f32::INFINITY, f32::NEG_INFINITY, -0.0, 0.0, 9.0][r % 5],
                        _ => {}
                    }
                    let (mut want, mut float, mut got) = ([0.25f32; 4], [0.25f32; 4], [0.25f32; 4]);
                    for t in &trees {
                        for (o, &p) in want.iter_mut().zip(t.proba_of(&row)) {
                            *o += p;
                        }
                    }
                    blocked.accumulate_row(&row, &mut float);
                    ranked.accumulate_row(&row, &mut got);
                    assert_eq!(want.map(f32::to_bits), float.map(f32::to_bits), "{nf} features, row {r}");
                    assert_eq!(
                        want.map(f32::to_bits),
                        got.map(f32::to_bits),
                        "{kernel:?}, {nf} features, row {r}"
                    );
                    rows.extend_from_slice(&row);
                    wants.extend_from_slice(&want);
                }
                // The batch walk gives the same sums (from 0.25, as above).
                let mut batch = vec![0.25f32; wants.len()];
                ranked.accumulate_block(&rows, &mut batch);
                assert_eq!(
                    batch.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    wants.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                );
            }
        }
    }

    #[test]
    fn forests_beyond_the_byte_limits_are_refused() {
        let kernel = Kernel::detect();
        if kernel == Kernel::Portable {
            return; // No layout to build on this CPU.
        }
        let (trees, _) = forest(3, 65, 4);
        assert!(RankedBlocks::build(&trees, kernel).is_none(), "65 features");
        assert!(RankedBlocks::build(&[], kernel).is_none());
        // 256 distinct thresholds on one feature: 256 stumps.
        let d = crate::Dataset::new(
            (0..512).map(|i| i as f32).collect(),
            1,
            (0..512).map(|i| (i % 2) as u32).collect(),
            2,
        )
        .unwrap();
        let stumps: Vec<DecisionTree> = (0..256)
            .map(|t| {
                let p = DecisionTreeParams::default().max_depth(Some(1));
                p.check().unwrap().fit(&d.select(&[2 * t, 2 * t + 1])).unwrap()
            })
            .collect();
        let distinct: std::collections::BTreeSet<u32> =
            stumps.iter().map(|t| t.nodes()[0].threshold.to_bits()).collect();
        assert_eq!(distinct.len(), 256);
        assert!(RankedBlocks::build(&stumps, kernel).is_none(), "256 thresholds");
        assert!(RankedBlocks::build(&stumps[..255], kernel).is_some());
        let (small, _) = forest(2, 4, 5);
        assert!(RankedBlocks::build(&small, kernel).is_some());
        let mut small_nan = small.clone();
        let split = small_nan[0].nodes.iter().position(|n| !n.is_leaf()).unwrap();
        small_nan[0].nodes[split].threshold = f32::NAN;
        assert!(RankedBlocks::build(&small_nan, kernel).is_none(), "a NaN threshold");
    }
}
