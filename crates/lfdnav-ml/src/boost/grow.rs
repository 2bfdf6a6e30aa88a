//! Growing one regression tree on gradient pairs with histograms (depth-wise, like XGBoost's
//! `hist` method with `grow_policy = depthwise`).
//!
//! Per level, each node to split gets the best (feature, bin) by the second-order gain; the
//! rows of a split node are partitioned in place inside one index buffer (no per-node
//! allocation), the histogram of the smaller child is built from its rows and the larger child's
//! is the parent's minus it. Everything runs sequentially inside one tree, so the sums are
//! taken in a fixed order and the tree is the same for any number of threads.

use prefetch_index::prefetch_index;

use super::bins::BinnedMatrix;
use super::tree::Node;

/// A gradient and hessian of one row (already multiplied by the row's weight).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GradPair {
    /// First derivative of the loss.
    pub grad: f32,
    /// Second derivative of the loss.
    pub hess: f32,
}

/// The split-search settings of one tree.
#[derive(Debug, Clone, Copy)]
pub struct GrowParams {
    /// Maximum depth.
    pub max_depth: usize,
    /// L2 penalty on leaf weights.
    pub lambda: f64,
    /// Minimum gain to split.
    pub gamma: f64,
    /// Minimum hessian sum per child.
    pub min_child_weight: f64,
    /// Leaf shrinkage.
    pub learning_rate: f64,
}

/// XGBoost's minimal useful gain (`kRtEps`).
const MIN_GAIN: f64 = 1e-6;

/// The (gradient, hessian) sums of one feature's 256 bins: a `u8` code indexes a bin with no
/// bounds check. Padded by one cache line, so that the same bin of two features is not a
/// multiple of 4 KiB apart (the CPU would take a store to one and a load of the other for a
/// dependency).
#[derive(Clone, Copy)]
#[repr(C)]
struct FeatureHist {
    bins: [[f64; 2]; 256],
    _pad: [[f64; 2]; 4],
}

const EMPTY: FeatureHist = FeatureHist { bins: [[0.0; 2]; 256], _pad: [[0.0; 2]; 4] };

/// One histogram per feature. Only the first `cuts[f].len() + 1` bins of feature `f` are
/// written and read.
type Hist = Vec<FeatureHist>;

/// A grown tree: nodes with relative child indices and, per leaf, the range of `rows` it holds.
pub struct GrownTree {
    /// Nodes, root first; children of a split at `left`, `left + 1`.
    pub nodes: Vec<Node>,
    /// `(start, end, leaf_value)` for every leaf above the last level: rows `rows[start..end]`
    /// fall in it.
    pub leaves: Vec<(usize, usize, f32)>,
    /// The splits whose children are both leaves at the maximum depth: their rows are not
    /// partitioned (nothing below needs them grouped).
    pub last_splits: Vec<LastSplit>,
    /// The row indices the tree was grown on, grouped by leaf (by last split under it).
    pub rows: Vec<u32>,
}

/// A split just above the maximum depth: rows `rows[start..end]` reach it, and a row goes to
/// the `left` leaf when its code of `feature` is `<= bin`, else to the `right` one.
#[derive(Debug, Clone, Copy)]
pub struct LastSplit {
    /// First row (into [`GrownTree::rows`]).
    pub start: usize,
    /// One past the last row.
    pub end: usize,
    /// Split feature.
    pub feature: usize,
    /// Largest bin code that goes left.
    pub bin: u8,
    /// Value of the left leaf.
    pub left: f32,
    /// Value of the right leaf.
    pub right: f32,
}

impl GrownTree {
    /// Calls `add(row, value)` once for every grown-on row with the value of the leaf it falls
    /// in.
    pub fn for_each_row_value(&self, data: &BinnedMatrix, mut add: impl FnMut(usize, f32)) {
        for &(s, e, v) in &self.leaves {
            for &r in &self.rows[s..e] {
                add(r as usize, v);
            }
        }
        for ls in &self.last_splits {
            let col = data.column(ls.feature);
            let prefetch = |r: usize| prefetch_index(col, r);
            visit_prefetched(&self.rows[ls.start..ls.end], prefetch, |r| {
                add(r, if col[r] <= ls.bin { ls.left } else { ls.right });
            });
        }
    }
}

struct Pending {
    node: usize,
    start: usize,
    end: usize,
    hist: Hist,
    g: f64,
    h: f64,
}

struct Split {
    feature: usize,
    bin: usize,
    gain: f64,
    gl: f64,
    hl: f64,
}

#[inline]
fn score(g: f64, h: f64, lambda: f64) -> f64 {
    g * g / (h + lambda)
}

/// Which rows a histogram sums: a node's row indices, or every row of the matrix in order (the
/// root of a tree grown on all rows).
#[derive(Clone, Copy)]
enum HistRows<'a> {
    /// These rows, in this order.
    Listed(&'a [u32]),
    /// Rows `0..n_rows`: read in place, with no index and no prefetch.
    All,
}

/// Whether `rows` is `0, 1, ..., n_rows - 1`: every row of the matrix, in order.
fn is_every_row(rows: &[u32], n_rows: usize) -> bool {
    rows.len() == n_rows && rows.iter().enumerate().all(|(i, &r)| r as usize == i)
}

/// Sets `hist` to the sums of the gradients of `rows` (one histogram per feature). Each bin adds
/// its rows' pairs in the order of `rows`, whichever loop runs, so the sums are the same.
fn build_hist(hist: &mut Hist, data: &BinnedMatrix, grads: &[GradPair], rows: HistRows<'_>) {
    for (h, cuts) in hist.iter_mut().zip(&data.cuts) {
        h.bins[..=cuts.len()].fill([0.0; 2]);
    }
    // The loop for a fixed feature count is unrolled, its feature histograms at fixed offsets.
    macro_rules! by_width {
        ($($nf:literal),*) => {
            match (data.n_features, rows) {
                $(($nf, HistRows::Listed(rows)) => add_rows::<$nf>(
                    (&mut hist[..]).try_into().expect("one histogram per feature"), &data.codes, grads, rows),
                ($nf, HistRows::All) => add_every_row::<$nf>(
                    (&mut hist[..]).try_into().expect("one histogram per feature"), &data.codes, grads),)*
                (_, HistRows::Listed(rows)) => add_rows_any(hist, data, grads, rows),
                (_, HistRows::All) => {
                    let every: Vec<u32> = (0..data.n_rows as u32).collect();
                    add_rows_any(hist, data, grads, &every)
                }
            }
        };
    }
    by_width!(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16);
}

/// Rows ahead of the current one whose data the loops over a node's rows prefetch (its rows are
/// scattered over the training set below the root).
const AHEAD: usize = 16;

/// Calls `visit(row)` for every row of `rows` in order, after prefetching (with `prefetch(row)`)
/// the data of the row [`AHEAD`] places later.
#[inline(always)]
fn visit_prefetched(rows: &[u32], mut prefetch: impl FnMut(usize), mut visit: impl FnMut(usize)) {
    let ahead = rows.get(AHEAD..).unwrap_or(&[]);
    for (&r, &next) in rows.iter().zip(ahead) {
        prefetch(next as usize);
        visit(r as usize);
    }
    for &r in &rows[ahead.len()..] {
        visit(r as usize);
    }
}

/// [`build_hist`]'s loop for `NF` features.
#[inline(never)]
fn add_rows<const NF: usize>(hist: &mut [FeatureHist; NF], codes: &[u8], grads: &[GradPair], rows: &[u32]) {
    let prefetch = |r: usize| {
        prefetch_index(codes, r * NF);
        prefetch_index(grads, r);
    };
    visit_prefetched(rows, prefetch, |r| {
        let gp = grads[r];
        let (g, h) = (gp.grad as f64, gp.hess as f64);
        let row: &[u8; NF] = codes[r * NF..r * NF + NF].try_into().expect("NF codes");
        for (fh, &c) in hist.iter_mut().zip(row) {
            let b = &mut fh.bins[c as usize];
            b[0] += g;
            b[1] += h;
        }
    });
}

/// [`add_rows`] over every row of the matrix in order: the codes and pairs are read
/// sequentially, with no row index and no prefetch (the hardware's streams serve them).
#[inline(never)]
fn add_every_row<const NF: usize>(hist: &mut [FeatureHist; NF], codes: &[u8], grads: &[GradPair]) {
    for (row, gp) in codes.chunks_exact(NF).zip(grads) {
        let (g, h) = (gp.grad as f64, gp.hess as f64);
        for (fh, &c) in hist.iter_mut().zip(row) {
            let b = &mut fh.bins[c as usize];
            b[0] += g;
            b[1] += h;
        }
    }
}

/// [`build_hist`]'s loop for any feature count.
fn add_rows_any(hist: &mut Hist, data: &BinnedMatrix, grads: &[GradPair], rows: &[u32]) {
    let nf = data.n_features;
    for &r in rows {
        let r = r as usize;
        let gp = grads[r];
        let (g, h) = (gp.grad as f64, gp.hess as f64);
        for (fh, &c) in hist.iter_mut().zip(&data.codes[r * nf..r * nf + nf]) {
            let b = &mut fh.bins[c as usize];
            b[0] += g;
            b[1] += h;
        }
    }
}

fn best_split(p: &Pending, data: &BinnedMatrix, features: &[usize], gp: &GrowParams) -> Option<Split> {
    let parent = score(p.g, p.h, gp.lambda);
    let mut best: Option<Split> = None;
    for &f in features {
        let n_bins = data.cuts[f].len() + 1;
        let hist = &p.hist[f].bins[..n_bins];
        let (mut gl, mut hl) = (0.0, 0.0);
        for (b, bin) in hist[..n_bins - 1].iter().enumerate() {
            if bin[1] == 0.0 && bin[0] == 0.0 {
                // An empty bin: the split after it equals the one before it, which won any tie.
                continue;
            }
            gl += bin[0];
            hl += bin[1];
            let (gr, hr) = (p.g - gl, p.h - hl);
            if hl < gp.min_child_weight || hr < gp.min_child_weight {
                continue;
            }
            let gain = score(gl, hl, gp.lambda) + score(gr, hr, gp.lambda) - parent;
            if best.as_ref().is_none_or(|s| gain > s.gain) {
                best = Some(Split { feature: f, bin: b, gain, gl, hl });
            }
        }
    }
    best.filter(|s| s.gain > MIN_GAIN && s.gain > gp.gamma)
}

/// Moves the rows of `rows` whose code in `col` is `<= bin` to the front, keeping the order on
/// both sides (branch-free); returns how many went left. `scratch` holds at least `rows.len()`
/// slots. Not inlined: alone, the loop keeps its pointers and counters in registers.
#[inline(never)]
fn partition(rows: &mut [u32], scratch: &mut [u32], col: &[u8], bin: u8) -> usize {
    let n = rows.len();
    let scratch = &mut scratch[..n];
    let mut n_left = 0;
    for i in 0..n {
        let r = rows[i];
        if let Some(&next) = rows.get(i + AHEAD) {
            prefetch_index(col, next as usize);
        }
        // `n_left <= i`: only already-read slots are overwritten; `i - n_left` rows went right.
        rows[n_left] = r;
        scratch[i - n_left] = r;
        n_left += usize::from(col[r as usize] <= bin);
    }
    rows[n_left..].copy_from_slice(&scratch[..n - n_left]);
    n_left
}

/// [`partition`] of every row of the matrix in order (`rows` holds `0..rows.len()`): the codes
/// are read in place, with no gather and no prefetch; the result is [`partition`]'s.
#[inline(never)]
fn partition_every_row(rows: &mut [u32], scratch: &mut [u32], col: &[u8], bin: u8) -> usize {
    let n = rows.len();
    let scratch = &mut scratch[..n];
    let mut n_left = 0;
    for (i, &code) in col[..n].iter().enumerate() {
        rows[n_left] = i as u32;
        scratch[i - n_left] = i as u32;
        n_left += usize::from(code <= bin);
    }
    rows[n_left..].copy_from_slice(&scratch[..n - n_left]);
    n_left
}

/// Grows one tree on `rows` (consumed and returned reordered) using only `features`.
pub fn grow_tree(
    data: &BinnedMatrix,
    grads: &[GradPair],
    mut rows: Vec<u32>,
    features: &[usize],
    gp: &GrowParams,
) -> GrownTree {
    let empty_hist = || vec![EMPTY; data.n_features];
    let mut pool: Vec<Hist> = Vec::new();
    let mut scratch = vec![0u32; rows.len()];
    let mut root_hist = empty_hist();
    let every_row = is_every_row(&rows, data.n_rows);
    build_hist(&mut root_hist, data, grads, if every_row { HistRows::All } else { HistRows::Listed(&rows) });
    // The root's sums from its histogram (every row is in one bin of feature 0).
    let (g, h) =
        root_hist[0].bins[..=data.cuts[0].len()].iter().fold((0.0, 0.0), |(g, h), b| (g + b[0], h + b[1]));
    let mut nodes = vec![Node::leaf(0.0, 0)];
    let mut leaves = Vec::new();
    let mut last_splits = Vec::new();
    let end = rows.len();
    let mut level = vec![Pending { node: 0, start: 0, end, hist: root_hist, g, h }];
    let leaf_value = |g: f64, h: f64| (-g / (h + gp.lambda) * gp.learning_rate) as f32;
    for depth in 0..=gp.max_depth {
        let mut next = Vec::with_capacity(level.len() * 2);
        for mut p in level.drain(..) {
            let split = if depth < gp.max_depth { best_split(&p, data, features, gp) } else { None };
            let Some(s) = split else {
                nodes[p.node] = Node::leaf(leaf_value(p.g, p.h), p.node as u32);
                leaves.push((p.start, p.end, nodes[p.node].value));
                pool.push(p.hist);
                continue;
            };
            let left = nodes.len();
            nodes[p.node] = Node::split(s.feature as u32, data.cuts[s.feature][s.bin], true, left as u32);
            let (gr, hr) = (p.g - s.gl, p.h - s.hl);
            if depth + 1 == gp.max_depth {
                // The children are leaves: their values come from the sums, and their rows need
                // no partition.
                let (vl, vr) = (leaf_value(s.gl, s.hl), leaf_value(gr, hr));
                nodes.push(Node::leaf(vl, left as u32));
                nodes.push(Node::leaf(vr, left as u32 + 1));
                last_splits.push(LastSplit {
                    start: p.start,
                    end: p.end,
                    feature: s.feature,
                    bin: s.bin as u8,
                    left: vl,
                    right: vr,
                });
                pool.push(p.hist);
                continue;
            }
            let (seg, col) = (&mut rows[p.start..p.end], data.column(s.feature));
            let n_left = if depth == 0 && every_row {
                partition_every_row(seg, &mut scratch, col, s.bin as u8)
            } else {
                partition(seg, &mut scratch, col, s.bin as u8)
            };
            nodes.push(Node::leaf(0.0, left as u32));
            nodes.push(Node::leaf(0.0, left as u32 + 1));
            let mid = p.start + n_left;
            let (small_start, small_end, small_is_left) =
                if n_left <= p.end - mid { (p.start, mid, true) } else { (mid, p.end, false) };
            let mut small = pool.pop().unwrap_or_else(empty_hist);
            build_hist(&mut small, data, grads, HistRows::Listed(&rows[small_start..small_end]));
            for ((a, b), cuts) in p.hist.iter_mut().zip(&small).zip(&data.cuts) {
                for (a, b) in a.bins[..=cuts.len()].iter_mut().zip(&b.bins) {
                    a[0] -= b[0];
                    a[1] -= b[1];
                }
            }
            let (lh, rh) = if small_is_left { (small, p.hist) } else { (p.hist, small) };
            next.push(Pending { node: left, start: p.start, end: mid, hist: lh, g: s.gl, h: s.hl });
            next.push(Pending { node: left + 1, start: mid, end: p.end, hist: rh, g: gr, h: hr });
        }
        level = next;
        if level.is_empty() {
            break;
        }
    }
    GrownTree { nodes, leaves, last_splits, rows }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A matrix of `n` random rows over `nf` features of `bins` codes each (cuts `0, 1, ...`),
    /// with random gradient pairs.
    fn random_matrix(n: usize, nf: usize, bins: u8, seed: u64) -> (BinnedMatrix, Vec<GradPair>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let codes: Vec<u8> = (0..n * nf).map(|_| rng.random_range(0..bins)).collect();
        let columns = (0..nf).flat_map(|f| (0..n).map(|r| codes[r * nf + f]).collect::<Vec<_>>()).collect();
        let cuts = vec![(1..bins).map(f32::from).collect(); nf];
        let grads = (0..n)
            .map(|_| GradPair { grad: rng.random_range(-1.0..1.0), hess: rng.random_range(1e-6..0.25) })
            .collect();
        (BinnedMatrix { cuts, codes, columns, n_rows: n, n_features: nf }, grads)
    }

    /// The same matrix with one more row at the end: growing on its first `n` rows takes the
    /// listed path, on the original the every-row one.
    fn with_extra_row(m: &BinnedMatrix, grads: &[GradPair]) -> (BinnedMatrix, Vec<GradPair>) {
        let (n, nf) = (m.n_rows, m.n_features);
        let mut codes = m.codes.clone();
        codes.extend(std::iter::repeat_n(0u8, nf));
        let columns = (0..nf).flat_map(|f| (0..=n).map(|r| codes[r * nf + f]).collect::<Vec<_>>()).collect();
        let mut g = grads.to_vec();
        g.push(GradPair { grad: 0.5, hess: 0.5 });
        (BinnedMatrix { cuts: m.cuts.clone(), codes, columns, n_rows: n + 1, n_features: nf }, g)
    }

    #[test]
    fn every_row_histograms_and_partitions_equal_the_listed_ones() {
        // 11 features (the paper's), 3 and 20 (the loop for any count).
        for (nf, bins, seed) in [(11, 255, 1), (3, 7, 2), (20, 40, 3)] {
            let (m, grads) = random_matrix(3_000, nf, bins, seed);
            let every: Vec<u32> = (0..m.n_rows as u32).collect();
            assert!(is_every_row(&every, m.n_rows) && !is_every_row(&every[1..], m.n_rows));
            let (mut a, mut b) = (vec![EMPTY; nf], vec![EMPTY; nf]);
            build_hist(&mut a, &m, &grads, HistRows::All);
            build_hist(&mut b, &m, &grads, HistRows::Listed(&every));
            for (ha, hb) in a.iter().zip(&b) {
                let bits = |h: &FeatureHist| h.bins.map(|b| b.map(f64::to_bits));
                assert_eq!(bits(ha), bits(hb), "{nf} features");
            }
            for f in 0..nf {
                let (mut ra, mut rb) = (every.clone(), every.clone());
                let mut scratch = vec![0u32; every.len()];
                let na = partition_every_row(&mut ra, &mut scratch, m.column(f), bins / 2);
                let nb = partition(&mut rb, &mut scratch, m.column(f), bins / 2);
                assert_eq!((na, &ra), (nb, &rb), "{nf} features, feature {f}");
            }
        }
    }

    #[test]
    fn a_tree_on_every_row_is_the_tree_on_the_same_rows_listed() {
        let gp =
            GrowParams { max_depth: 6, lambda: 1.0, gamma: 0.0, min_child_weight: 1.0, learning_rate: 0.3 };
        for (nf, bins, seed) in [(11, 200, 4), (5, 16, 5)] {
            let (m, grads) = random_matrix(5_000, nf, bins, seed);
            let (longer, longer_grads) = with_extra_row(&m, &grads);
            let features: Vec<usize> = (0..nf).collect();
            let every: Vec<u32> = (0..m.n_rows as u32).collect();
            let a = grow_tree(&m, &grads, every.clone(), &features, &gp);
            let b = grow_tree(&longer, &longer_grads, every, &features, &gp);
            assert!(a.nodes.len() > 15, "the tree splits");
            assert_eq!(a.nodes, b.nodes);
            assert_eq!(a.rows, b.rows);
        }
    }
}
