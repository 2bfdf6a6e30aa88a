//! Random boosting trees and rows for the layout tests of [`super::masked`].

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::Node;

/// A random tree of depth at most `max_depth` over `nf` features (relative indices): each node
/// splits with probability `p_split` on a random feature at a threshold drawn by `threshold`;
/// leaves hold random values in `[-2, 2)`.
pub(super) fn random_tree(
    rng: &mut ChaCha8Rng,
    nf: u32,
    max_depth: u32,
    p_split: f64,
    mut threshold: impl FnMut(&mut ChaCha8Rng) -> f32,
) -> Vec<Node> {
    let mut nodes = vec![Node::leaf(0.0, 0)];
    let mut stack = vec![(0usize, 0u32)];
    while let Some((i, d)) = stack.pop() {
        if d < max_depth && rng.random_bool(p_split) {
            let l = nodes.len() as u32;
            let feature = rng.random_range(0..nf);
            nodes[i] = Node::split(feature, threshold(rng), false, l);
            nodes.push(Node::leaf(0.0, 0));
            nodes.push(Node::leaf(0.0, 0));
            stack.push((l as usize, d + 1));
            stack.push((l as usize + 1, d + 1));
        } else {
            nodes[i] = Node::leaf(rng.random_range(-2f32..2.0), i as u32);
        }
    }
    nodes
}

/// A random row of `nf` features for trees whose thresholds come from `levels`: values that hit
/// thresholds exactly (4 in 10), signed zeros, infinities and `NaN`s (1 in 10), and values in
/// `(-spread, spread)` between and beyond them.
pub(super) fn random_row(rng: &mut ChaCha8Rng, nf: u32, levels: &[f32], spread: f32) -> Vec<f32> {
    (0..nf)
        .map(|_| match rng.random_range(0..10) {
            0..=3 => levels[rng.random_range(0..levels.len())],
            4 => [0.0, -0.0, f32::INFINITY, f32::NEG_INFINITY, f32::NAN][rng.random_range(0..5)],
            _ => rng.random_range(-spread..spread),
        })
        .collect()
}
