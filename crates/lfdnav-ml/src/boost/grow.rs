//! Growing one regression tree on gradient pairs with histograms (depth-wise, like XGBoost's
//! `hist` method with `grow_policy = depthwise`).
//!
//! Per level, each node to split gets the best (feature, bin) by the second-order gain; the
//! rows of a split node are partitioned in place inside one index buffer (no per-node
//! allocation), the histogram of the smaller child is built from its rows and the larger child's
//! is the parent's minus it. Everything runs sequentially inside one tree, so the sums are
//! taken in a fixed order and the tree is the same for any number of threads.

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

/// Per feature, the (gradient, hessian) sums of its 256 bins: a `u8` code indexes a bin with no
/// bounds check.
type Hist = Vec<[[f64; 2]; 256]>;

/// A grown tree: nodes with relative child indices and, per leaf, the range of `rows` it holds.
pub struct GrownTree {
    /// Nodes, root first; children of a split at `left`, `left + 1`.
    pub nodes: Vec<Node>,
    /// `(start, end, leaf_value)` for every leaf: rows `rows[start..end]` fall in it.
    pub leaves: Vec<(usize, usize, f32)>,
    /// The row indices the tree was grown on, grouped by leaf.
    pub rows: Vec<u32>,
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

/// Adds the gradients of `rows` into `hist` (one 256-bin histogram per feature).
fn build_hist(hist: &mut Hist, data: &BinnedMatrix, grads: &[GradPair], rows: &[u32]) {
    hist.iter_mut().for_each(|f| *f = [[0.0; 2]; 256]);
    let nf = data.n_features;
    for &r in rows {
        let r = r as usize;
        let gp = grads[r];
        let (g, h) = (gp.grad as f64, gp.hess as f64);
        for (bins, &c) in hist.iter_mut().zip(&data.codes[r * nf..r * nf + nf]) {
            let b = &mut bins[c as usize];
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
        let hist = &p.hist[f][..n_bins];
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

/// Moves the rows of `rows` whose code of `feature` is `<= bin` to the front, keeping the order
/// on both sides (branch-free); returns how many went left.
fn partition(
    rows: &mut [u32],
    scratch: &mut Vec<u32>,
    data: &BinnedMatrix,
    feature: usize,
    bin: u8,
) -> usize {
    let col = &data.columns[feature * data.n_rows..(feature + 1) * data.n_rows];
    scratch.clear();
    scratch.resize(rows.len(), 0);
    let (mut n_left, mut n_right) = (0, 0);
    for i in 0..rows.len() {
        let r = rows[i];
        let left = col[r as usize] <= bin;
        // `n_left <= i`: only already-read slots are overwritten.
        rows[n_left] = r;
        scratch[n_right] = r;
        n_left += usize::from(left);
        n_right += usize::from(!left);
    }
    rows[n_left..].copy_from_slice(&scratch[..n_right]);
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
    let empty_hist = || vec![[[0.0; 2]; 256]; data.n_features];
    let mut pool: Vec<Hist> = Vec::new();
    let mut scratch = Vec::with_capacity(rows.len() / 2);
    let mut root_hist = empty_hist();
    build_hist(&mut root_hist, data, grads, &rows);
    let (mut g, mut h) = (0.0, 0.0);
    for &r in &rows {
        g += grads[r as usize].grad as f64;
        h += grads[r as usize].hess as f64;
    }
    let mut nodes = vec![Node::leaf(0.0, 0)];
    let mut leaves = Vec::new();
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
                if !p.hist.is_empty() {
                    pool.push(p.hist);
                }
                continue;
            };
            let n_left = partition(&mut rows[p.start..p.end], &mut scratch, data, s.feature, s.bin as u8);
            let left = nodes.len();
            nodes[p.node] = Node::split(s.feature as u32, data.cuts[s.feature][s.bin], true, left as u32);
            nodes.push(Node::leaf(0.0, left as u32));
            nodes.push(Node::leaf(0.0, left as u32 + 1));
            let mid = p.start + n_left;
            let (gr, hr) = (p.g - s.gl, p.h - s.hl);
            if depth + 1 == gp.max_depth {
                // The children will be leaves: they need their row ranges and sums, not histograms.
                pool.push(p.hist);
                next.push(Pending {
                    node: left,
                    start: p.start,
                    end: mid,
                    hist: Vec::new(),
                    g: s.gl,
                    h: s.hl,
                });
                next.push(Pending { node: left + 1, start: mid, end: p.end, hist: Vec::new(), g: gr, h: hr });
                continue;
            }
            let (small_start, small_end, small_is_left) =
                if n_left <= p.end - mid { (p.start, mid, true) } else { (mid, p.end, false) };
            let mut small = pool.pop().unwrap_or_else(empty_hist);
            build_hist(&mut small, data, grads, &rows[small_start..small_end]);
            for (a, b) in p.hist.iter_mut().flatten().zip(small.iter().flatten()) {
                a[0] -= b[0];
                a[1] -= b[1];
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
    GrownTree { nodes, leaves, rows }
}
