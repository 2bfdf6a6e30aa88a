//! Intervals for the numbers a run reports: a mean over seeds with its Student-t 95 % interval
//! ([`SeedInterval`]), and a success rate pooled over episodes with its Wilson 95 % interval
//! ([`PooledRate`]).
//!
//! Over seeds, the spread of a model's TR mixes the split, the learners' randomness and the
//! episodes; the t interval says where the mean over such seeds lies. Pooled over every episode
//! of every seed, TR is a proportion of successes and the Wilson interval (which, unlike the
//! normal approximation, stays inside [0, 100] near 100 %) says how well the episodes pin it.

use serde::{Deserialize, Serialize};

/// The two-sided 95 % point of the standard normal distribution.
pub const Z95: f64 = 1.959_963_984_540_054;

/// A mean over seeds: `mean`, the sample standard deviation `sd` and the Student-t 95 % interval
/// `ci95` (both `None` with fewer than two values).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SeedInterval {
    /// The mean.
    pub mean: f64,
    /// The sample standard deviation (n − 1 in the denominator).
    pub sd: Option<f64>,
    /// `[low, high]`: `mean ∓ t(0.975, n − 1) · sd / √n`.
    pub ci95: Option<[f64; 2]>,
    /// How many values.
    pub n: usize,
}

impl SeedInterval {
    /// The interval of `values`; `None` when there are none (or one is not finite).
    ///
    /// ```
    /// use lfdnav::experiments::stats::SeedInterval;
    /// let i = SeedInterval::of(&[85.0, 87.5, 90.0]).unwrap();
    /// assert_eq!((i.mean, i.sd), (87.5, Some(2.5)));
    /// let [lo, hi] = i.ci95.unwrap(); // 87.5 ∓ 4.3027 · 2.5 / √3
    /// assert!((lo - 81.2896).abs() < 1e-3 && (hi - 93.7104).abs() < 1e-3);
    /// assert_eq!(SeedInterval::of(&[80.0]).unwrap().ci95, None);
    /// assert!(SeedInterval::of(&[]).is_none());
    /// ```
    pub fn of(values: &[f64]) -> Option<SeedInterval> {
        if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        if n < 2 {
            return Some(SeedInterval { mean, sd: None, ci95: None, n });
        }
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let sd = var.sqrt();
        let half = t_half_width(sd, n);
        Some(SeedInterval { mean, sd: Some(sd), ci95: Some([mean - half, mean + half]), n })
    }

    /// [`SeedInterval::of`] for a quantity that lies in `[low, high]` (a time, a length: `[0, ∞)`;
    /// a rate in percent: `[0, 100]`): the interval is clipped to that range, as the quantity's
    /// mean over seeds cannot leave it either. [`SeedInterval::half_width`] stays the t interval's.
    ///
    /// ```
    /// use lfdnav::experiments::stats::SeedInterval;
    /// let te = SeedInterval::within(&[0.0001, 0.0002, 0.004], 0.0, f64::INFINITY).unwrap();
    /// assert_eq!(te.ci95.unwrap()[0], 0.0); // mean − t·sd/√n would be below zero
    /// let tr = SeedInterval::within(&[100.0, 100.0, 95.0], 0.0, 100.0).unwrap();
    /// assert_eq!(tr.ci95.unwrap()[1], 100.0);
    /// assert!(tr.half_width() > 100.0 - tr.mean);
    /// ```
    pub fn within(values: &[f64], low: f64, high: f64) -> Option<SeedInterval> {
        let mut i = Self::of(values)?;
        i.ci95 = i.ci95.map(|[lo, hi]| [lo.clamp(low, high), hi.clamp(low, high)]);
        Some(i)
    }

    /// [`SeedInterval::within`] `[0, ∞)`: times, lengths, counts.
    pub fn non_negative(values: &[f64]) -> Option<SeedInterval> {
        Self::within(values, 0.0, f64::INFINITY)
    }

    /// [`SeedInterval::within`] `[0, 100]`: a rate in percent.
    pub fn percent(values: &[f64]) -> Option<SeedInterval> {
        Self::within(values, 0.0, 100.0)
    }

    /// Half the width of the Student-t interval, `t(0.975, n − 1) · sd / √n` (0 without one); the
    /// `±` of a report, before any clipping to the quantity's range.
    pub fn half_width(&self) -> f64 {
        match (self.ci95, self.sd) {
            (Some(_), Some(sd)) => t_half_width(sd, self.n),
            _ => 0.0,
        }
    }
}

/// A cell of a table over seeds: the success rates `tr` (percent, one per seed) as an interval
/// clipped to `[0, 100]` (a NaN mean with `n` 0 when there are none or one is not finite), and the
/// mean of the µs per step `us` when every seed has one.
///
/// ```
/// use lfdnav::experiments::stats::rate_over_seeds;
/// let (tr, us) = rate_over_seeds(&[90.0, 95.0], &[Some(2.0), Some(4.0)]);
/// assert_eq!((tr.mean, tr.n, us), (92.5, 2, Some(3.0)));
/// assert_eq!(rate_over_seeds(&[90.0, 95.0], &[Some(2.0), None]).1, None);
/// assert!(rate_over_seeds(&[], &[]).0.mean.is_nan());
/// ```
pub fn rate_over_seeds(tr: &[f64], us: &[Option<f64>]) -> (SeedInterval, Option<f64>) {
    let interval =
        SeedInterval::percent(tr).unwrap_or(SeedInterval { mean: f64::NAN, sd: None, ci95: None, n: 0 });
    let timed: Vec<f64> = us.iter().flatten().copied().collect();
    let mean_us = (timed.len() == us.len() && !timed.is_empty())
        .then(|| timed.iter().sum::<f64>() / timed.len() as f64);
    (interval, mean_us)
}

/// `t(0.975, n − 1) · sd / √n`.
fn t_half_width(sd: f64, n: usize) -> f64 {
    student_t_quantile(0.975, (n - 1) as f64) * sd / (n as f64).sqrt()
}

/// A success rate pooled over episodes, percent, with its Wilson 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PooledRate {
    /// Successes over all the episodes, percent.
    pub rate: f64,
    /// `[low, high]`, percent.
    pub wilson95: [f64; 2],
    /// Successes.
    pub successes: usize,
    /// Episodes.
    pub episodes: usize,
}

impl PooledRate {
    /// `successes` of `episodes` (`None` without episodes or with more successes than episodes).
    ///
    /// ```
    /// use lfdnav::experiments::stats::PooledRate;
    /// let r = PooledRate::of(70, 80).unwrap();
    /// assert_eq!(r.rate, 87.5);
    /// let [lo, hi] = r.wilson95;
    /// assert!((lo - 78.4972).abs() < 1e-3 && (hi - 93.0664).abs() < 1e-3, "{lo} {hi}");
    /// assert_eq!(PooledRate::of(10, 10).unwrap().wilson95[1], 100.0);
    /// ```
    pub fn of(successes: usize, episodes: usize) -> Option<PooledRate> {
        if episodes == 0 || successes > episodes {
            return None;
        }
        let n = episodes as f64;
        let p = successes as f64 / n;
        let z2 = Z95 * Z95;
        let denom = 1.0 + z2 / n;
        let centre = (p + z2 / (2.0 * n)) / denom;
        let half = Z95 / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
        // Exactly 0 and 100 at the ends (rounding would leave 99.999...).
        let low = if successes == 0 { 0.0 } else { (100.0 * (centre - half)).max(0.0) };
        let high = if successes == episodes { 100.0 } else { (100.0 * (centre + half)).min(100.0) };
        Some(PooledRate { rate: 100.0 * p, wilson95: [low, high], successes, episodes })
    }
}

/// The `p` quantile (0 < p < 1) of Student's t distribution with `df` > 0 degrees of freedom,
/// by bisection on its distribution function.
///
/// ```
/// use lfdnav::experiments::stats::student_t_quantile;
/// // Tables: t(0.975; 1) = 12.706, t(0.975; 2) = 4.303, t(0.975; 9) = 2.262, t(0.975; 29) = 2.045.
/// for (df, t) in [(1.0, 12.7062), (2.0, 4.3027), (9.0, 2.2622), (29.0, 2.0452)] {
///     assert!((student_t_quantile(0.975, df) - t).abs() < 1e-3, "{df}");
/// }
/// assert!((student_t_quantile(0.5, 4.0)).abs() < 1e-9);
/// ```
pub fn student_t_quantile(p: f64, df: f64) -> f64 {
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        return -student_t_quantile(1.0 - p, df);
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while student_t_cdf(hi, df) < p && hi < 1e12 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Student's t distribution function at `t` with `df` degrees of freedom.
fn student_t_cdf(t: f64, df: f64) -> f64 {
    let tail = 0.5 * regularized_beta(df / (df + t * t), df / 2.0, 0.5);
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The regularised incomplete beta function I_x(a, b), by its continued fraction (modified
/// Lentz), using the symmetry I_x(a, b) = 1 − I_{1−x}(b, a) where the fraction converges slowly.
fn regularized_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_fraction(x, a, b) / a
    } else {
        1.0 - ln_front.exp() * beta_fraction(1.0 - x, b, a) / b
    }
}

/// The continued fraction of the incomplete beta function.
fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    d = if d.abs() < TINY { TINY } else { d };
    d = 1.0 / d;
    let mut h = d;
    for m in 1..500 {
        let m = m as f64;
        let m2 = 2.0 * m;
        for num in [
            m * (b - m) * x / ((a + m2 - 1.0) * (a + m2)),
            -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0)),
        ] {
            d = 1.0 + num * d;
            d = if d.abs() < TINY { TINY } else { d };
            c = 1.0 + num / c;
            c = if c.abs() < TINY { TINY } else { c };
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, nine coefficients; relative error below 1e-13).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let sum = G[1..].iter().enumerate().fold(G[0], |s, (i, g)| s + g / (x + 1.0 + i as f64));
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_gamma_matches_factorials_and_half_integers() {
        for (x, v) in [(1.0, 0.0), (5.0, 24f64.ln()), (0.5, std::f64::consts::PI.sqrt().ln())] {
            assert!((ln_gamma(x) - v).abs() < 1e-12, "{x}");
        }
    }

    #[test]
    fn t_with_many_degrees_of_freedom_is_the_normal() {
        assert!((student_t_quantile(0.975, 1e6) - Z95).abs() < 1e-4);
        // One degree of freedom is the Cauchy distribution: tan(π (p − 1/2)).
        let cauchy = (std::f64::consts::PI * 0.4).tan();
        assert!((student_t_quantile(0.9, 1.0) - cauchy).abs() < 1e-9);
    }

    #[test]
    fn intervals_by_hand() {
        // Seeds 80, 85, 90, 95: mean 87.5, sd √(250/3) = 6.4550, t(0.975; 3) = 3.1824,
        // half-width 3.1824 · 6.4550 / 2 = 10.2713.
        let i = SeedInterval::of(&[80.0, 85.0, 90.0, 95.0]).unwrap();
        assert!((i.sd.unwrap() - 6.454_972).abs() < 1e-5);
        assert!((i.half_width() - 10.2713).abs() < 1e-3, "{}", i.half_width());
        // 0 of 80: Wilson's upper end is z²/(n + z²) = 3.8415 / 83.8415 = 4.58 %.
        let r = PooledRate::of(0, 80).unwrap();
        assert_eq!(r.wilson95[0], 0.0);
        assert!((r.wilson95[1] - 4.5818).abs() < 1e-3, "{:?}", r.wilson95);
        assert!(PooledRate::of(3, 2).is_none() && PooledRate::of(0, 0).is_none());
        assert!(SeedInterval::of(&[1.0, f64::NAN]).is_none());
    }
}
