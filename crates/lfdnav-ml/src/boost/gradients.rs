//! The softmax loss's gradient pairs of one boosting round, for every row and class.
//!
//! Row `r` with margins `m_c` gets `p_c = exp(m_c - max) / sum`, then per class the gradient
//! `(p_c - y_c) w_r` and the hessian `max(2 p_c (1 - p_c), 1e-16) w_r` (`y_c` = 1 for the row's
//! label). Rather than one row at a time (a softmax over a strided gather of `n_classes` margins
//! and `n_classes` calls of the C library's `expf`), rows are taken in tiles and each step runs
//! over a whole tile of one class, on contiguous slices, with [`exp_f32`], a polynomial `exp`
//! written so that the compiler vectorises it. Tiles of rows are independent, so they run in
//! parallel and the result does not depend on the number of threads.

use rayon::prelude::*;

use super::grow::GradPair;

/// XGBoost's floor of the softmax hessian.
pub const MIN_HESS: f32 = 1e-16;

/// Rows per parallel task.
const CHUNK: usize = 4096;
/// Rows per tile inside a task (the tile's exponentials stay in the L1 cache).
const TILE: usize = 256;

/// `e^x` in `f32`, within 2 units in the last place of the exact value for `x` in
/// `[-87, 88]`; `x` outside is clamped to that range (so `e^-1000` gives `1.65e-38`, not 0) and
/// `NaN` gives `NaN`. Branch-free, so loops over slices of it vectorise.
///
/// The reduction is `x = n ln 2 + r` with `|r| <= ln 2 / 2` (`n` rounded by adding 1.5 · 2^23,
/// `ln 2` split in two parts so that `n ln 2` is exact), `e^r` a degree-7 polynomial (the
/// Taylor series' first two terms exact, the rest a minimax fit), and `2^n` made from its bits.
///
/// ```
/// use lfdnav_ml::boost::exp_f32;
/// for x in [-20.0f32, -1.0, -0.25, 0.0, 0.5, 3.0] {
///     let want = (x as f64).exp();
///     assert!(((exp_f32(x) as f64 - want) / want).abs() < 2.5e-7, "{x}");
/// }
/// assert_eq!(exp_f32(0.0), 1.0);
/// ```
#[inline(always)]
pub fn exp_f32(x: f32) -> f32 {
    const ROUND: f32 = 12_582_912.0; // 1.5 * 2^23: adding it rounds to an integer.
    const LN2_HI: f32 = 355.0 / 512.0; // exact times any n below 2^14
    const LN2_LO: f32 = -2.121_944_4e-4; // ln 2 - LN2_HI
    let x = x.clamp(-87.0, 88.0);
    let t = x * std::f32::consts::LOG2_E + ROUND;
    let n = t - ROUND;
    let k = t.to_bits() as i32 - ROUND.to_bits() as i32;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    let p = ((((1.987_569_1e-4 * r + 1.398_199_9e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r
        + 1.666_666_5e-1)
        * r
        + 0.5;
    let y = p * (r * r) + r + 1.0;
    // `k` is in [-126, 127] after the clamp, so `2^k` is a normal number.
    y * f32::from_bits(((k + 127) << 23) as u32)
}

/// Fills `grads[c][r]` with class `c`'s gradient pair of row `r` (see the [module docs](self)),
/// given `margins[c][r]`, the rows' labels and optional weights. All vectors have one entry per
/// row; there must be at least one class.
pub fn softmax_gradients(
    margins: &[Vec<f32>],
    labels: &[u32],
    weights: Option<&[f32]>,
    grads: &mut [Vec<GradPair>],
) {
    let n = labels.len();
    // Each task gets its rows' slice of every class's gradients.
    let mut tasks: Vec<Vec<&mut [GradPair]>> = (0..n.div_ceil(CHUNK)).map(|_| Vec::new()).collect();
    for class_grads in grads.iter_mut() {
        for (task, part) in tasks.iter_mut().zip(class_grads[..n].chunks_mut(CHUNK)) {
            task.push(part);
        }
    }
    tasks.into_par_iter().enumerate().for_each(|(t, mut parts)| {
        let k = parts.len();
        let mut exps = vec![0f32; k * TILE];
        let start = t * CHUNK;
        let len = parts[0].len();
        for tile in (0..len).step_by(TILE) {
            let rows = start + tile..start + (tile + TILE).min(len);
            let outs = parts.iter_mut().map(|p| &mut p[tile..tile + rows.len()]);
            let w = weights.map(|w| &w[rows.clone()]);
            let margins = margins.iter().map(|m| &m[rows.clone()]);
            softmax_tile(margins, &labels[rows.clone()], w, &mut exps, outs);
        }
    });
}

/// One tile of at most [`TILE`] rows: `exps` is scratch of `n_classes * TILE` values.
#[inline(always)]
fn softmax_tile<'a, 'm>(
    margins: impl Iterator<Item = &'m [f32]> + Clone,
    labels: &[u32],
    weights: Option<&[f32]>,
    exps: &mut [f32],
    outs: impl Iterator<Item = &'a mut [GradPair]>,
) {
    let len = labels.len();
    let mut max = [f32::NEG_INFINITY; TILE];
    for m in margins.clone() {
        for (a, &b) in max[..len].iter_mut().zip(m) {
            *a = a.max(b);
        }
    }
    let mut sum = [0f32; TILE];
    for (m, e) in margins.zip(exps.chunks_exact_mut(TILE)) {
        for (((e, s), &m), &mx) in e[..len].iter_mut().zip(&mut sum[..len]).zip(m).zip(&max[..len]) {
            *e = exp_f32(m - mx);
            *s += *e;
        }
    }
    let mut w = [1f32; TILE];
    if let Some(weights) = weights {
        w[..len].copy_from_slice(weights);
    }
    for (c, (out, e)) in outs.zip(exps.chunks_exact(TILE)).enumerate() {
        let rows = out.iter_mut().zip(&e[..len]).zip(&sum[..len]).zip(labels).zip(&w[..len]);
        for ((((o, &e), &s), &label), &w) in rows {
            let p = e / s;
            let y = if label as usize == c { 1.0 } else { 0.0 };
            *o = GradPair { grad: (p - y) * w, hess: (2.0 * p * (1.0 - p)).max(MIN_HESS) * w };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_is_within_two_ulp_over_its_range() {
        let mut worst = 0f64;
        let mut x = -87.0f32;
        while x <= 88.0 {
            let want = (x as f64).exp();
            let got = exp_f32(x) as f64;
            // One ulp of the exact value, as an f32.
            let ulp = (want as f32).to_bits();
            let ulp = (f32::from_bits(ulp + 1) - f32::from_bits(ulp)) as f64;
            worst = worst.max((got - want).abs() / ulp);
            x += 0.000_37;
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
        assert_eq!(exp_f32(-1000.0), exp_f32(-87.0));
        assert!(exp_f32(-1000.0) > 0.0);
        assert!(exp_f32(f32::NAN).is_nan());
    }

    /// The tiled, vectorised pairs equal a row-by-row softmax with the same `exp` bit for bit,
    /// and the exact-`exp` ones within rounding, for sizes that leave partial tiles and chunks.
    #[test]
    fn gradients_match_a_row_by_row_softmax() {
        for (n, k, weighted) in [(1usize, 1usize, false), (300, 3, true), (CHUNK + TILE + 5, 8, false)] {
            let margins: Vec<Vec<f32>> = (0..k)
                .map(|c| (0..n).map(|r| ((r * 31 + c * 17) % 23) as f32 * 0.4 - 4.0).collect())
                .collect();
            let labels: Vec<u32> = (0..n).map(|r| (r * 7 % k) as u32).collect();
            let w: Vec<f32> = (0..n).map(|r| 0.5 + (r % 3) as f32).collect();
            let weights = weighted.then_some(&w[..]);
            let mut grads = vec![vec![GradPair::default(); n]; k];
            softmax_gradients(&margins, &labels, weights, &mut grads);
            for r in 0..n {
                let mx = (0..k).map(|c| margins[c][r]).fold(f32::NEG_INFINITY, f32::max);
                let e: Vec<f32> = (0..k).map(|c| exp_f32(margins[c][r] - mx)).collect();
                let exact: Vec<f64> = (0..k).map(|c| ((margins[c][r] - mx) as f64).exp()).collect();
                let s: f32 = e.iter().sum();
                let se: f64 = exact.iter().sum();
                let wr = if weighted { w[r] } else { 1.0 };
                for c in 0..k {
                    let y = if labels[r] as usize == c { 1.0 } else { 0.0 };
                    let p = e[c] / s;
                    let want =
                        GradPair { grad: (p - y) * wr, hess: (2.0 * p * (1.0 - p)).max(MIN_HESS) * wr };
                    assert_eq!(grads[c][r], want, "n {n}, row {r}, class {c}");
                    let pe = exact[c] / se;
                    assert!((grads[c][r].grad as f64 - (pe - y as f64) * wr as f64).abs() < 1e-6);
                }
            }
        }
    }
}
