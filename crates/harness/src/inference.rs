//! Intervals and paired tests for benchmark results: what a reviewer asks of a table of
//! success rates and scores. Every function is deterministic; the bootstrap's resampler is
//! seeded.
//!
//! - [`wilson`]: a 95% interval of a success rate over runs (Wilson's score interval).
//! - [`bootstrap_mean`]: a 95% percentile interval of a mean over worlds.
//! - [`mcnemar`]: the exact McNemar test on paired successes (a binomial test on the
//!   discordant pairs).
//! - [`sign_test`] and [`wilcoxon`]: paired tests on scores, world by world.

use statrs::distribution::{ContinuousCDF, Normal};

use crate::rng::SplitMix64;

/// The 97.5% quantile of the standard normal, for 95% two-sided intervals.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Resamples of [`bootstrap_mean`].
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// A closed interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    pub low: f64,
    pub high: f64,
}

impl Interval {
    /// `0.912–0.961` at `decimals` places (an en dash and no comma, so that a CSV field
    /// needs no quotes).
    #[must_use]
    pub fn show(&self, decimals: usize) -> String {
        format!("{:.decimals$}–{:.decimals$}", self.low, self.high)
    }

    #[must_use]
    pub fn contains(&self, x: f64) -> bool {
        self.low <= x && x <= self.high
    }
}

/// Wilson's score interval for `successes` of `runs` at 95% (`None` without runs).
#[must_use]
pub fn wilson(successes: u64, runs: u64) -> Option<Interval> {
    if runs == 0 {
        return None;
    }
    let n = runs as f64;
    let p = successes as f64 / n;
    let z2 = Z95 * Z95;
    let denominator = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denominator;
    let half = Z95 / denominator * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Some(Interval { low: (centre - half).max(0.0), high: (centre + half).min(1.0) })
}

/// The 95% percentile bootstrap interval of the mean of `values` (one per world): the 2.5%
/// and 97.5% quantiles of the means of [`BOOTSTRAP_RESAMPLES`] resamples with replacement,
/// drawn from `seed` (`None` without values).
#[must_use]
pub fn bootstrap_mean(values: &[f64], seed: u64) -> Option<Interval> {
    if values.is_empty() {
        return None;
    }
    let n = values.len();
    let mut rng = SplitMix64(seed);
    let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| (0..n).map(|_| values[(rng.next_u64() % n as u64) as usize]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let at = |q: f64| means[((q * BOOTSTRAP_RESAMPLES as f64).floor() as usize).min(BOOTSTRAP_RESAMPLES - 1)];
    Some(Interval { low: at(0.025), high: at(0.975) })
}

/// The two-sided exact binomial test of `k` of `n` at one half: the probability of a split
/// at least as uneven (1 for `n = 0`).
#[must_use]
pub fn binomial_two_sided(k: u64, n: u64) -> f64 {
    if n == 0 {
        return 1.0;
    }
    let low = k.min(n - k);
    // Σ_{i ≤ low} C(n, i) / 2ⁿ, in logarithms so that large n does not overflow.
    let ln_choose = |i: u64| {
        statrs::function::gamma::ln_gamma(n as f64 + 1.0)
            - statrs::function::gamma::ln_gamma(i as f64 + 1.0)
            - statrs::function::gamma::ln_gamma((n - i) as f64 + 1.0)
    };
    let tail: f64 = (0..=low).map(|i| (ln_choose(i) - n as f64 * std::f64::consts::LN_2).exp()).sum();
    (2.0 * tail).min(1.0)
}

/// A paired comparison of successes: runs only A succeeded in, only B, and the exact
/// McNemar p value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct McNemar {
    pub only_a: u64,
    pub only_b: u64,
    pub p: f64,
}

/// The exact McNemar test on paired runs `(a succeeded, b succeeded)`.
#[must_use]
pub fn mcnemar(pairs: impl IntoIterator<Item = (bool, bool)>) -> McNemar {
    let (mut only_a, mut only_b) = (0, 0);
    for (a, b) in pairs {
        match (a, b) {
            (true, false) => only_a += 1,
            (false, true) => only_b += 1,
            _ => {}
        }
    }
    McNemar { only_a, only_b, p: binomial_two_sided(only_a, only_a + only_b) }
}

/// A paired comparison of scores world by world: worlds where A scored more, where B did,
/// ties, and the test's p value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Paired {
    pub a_better: u64,
    pub b_better: u64,
    pub ties: u64,
    pub p: f64,
}

/// The sign test on paired scores `(a, b)`: ties dropped, the rest a binomial at one half.
#[must_use]
pub fn sign_test(pairs: &[(f64, f64)]) -> Paired {
    let a_better = pairs.iter().filter(|(a, b)| a > b).count() as u64;
    let b_better = pairs.iter().filter(|(a, b)| b > a).count() as u64;
    let ties = pairs.len() as u64 - a_better - b_better;
    Paired { a_better, b_better, ties, p: binomial_two_sided(a_better, a_better + b_better) }
}

/// The Wilcoxon signed-rank test on paired scores `(a, b)`, two-sided. Zero differences are
/// dropped (Wilcoxon's rule); tied magnitudes share their mean rank. Exact (the
/// distribution of the rank sum counted by dynamic programming) for up to 50 differences
/// without tied magnitudes; otherwise the normal approximation with the tie correction and a
/// continuity correction.
#[must_use]
pub fn wilcoxon(pairs: &[(f64, f64)]) -> Paired {
    let signs = sign_test(pairs);
    let mut d: Vec<f64> = pairs.iter().map(|(a, b)| a - b).filter(|x| *x != 0.0).collect();
    let n = d.len();
    if n == 0 {
        return Paired { p: 1.0, ..signs };
    }
    d.sort_by(|x, y| x.abs().total_cmp(&y.abs()));
    // Mean ranks over runs of equal magnitude; W+ and the tie correction Σ(t³ − t).
    let (mut w_plus, mut ties_term, mut i) = (0.0, 0.0, 0);
    while i < n {
        let mut j = i;
        while j + 1 < n && d[j + 1].abs() == d[i].abs() {
            j += 1;
        }
        let rank = (i + j) as f64 / 2.0 + 1.0;
        let t = (j - i + 1) as f64;
        ties_term += t * t * t - t;
        w_plus += d[i..=j].iter().filter(|x| **x > 0.0).count() as f64 * rank;
        i = j + 1;
    }
    let p = if ties_term == 0.0 && n <= 50 {
        exact_signed_rank_p(n, w_plus.round() as usize)
    } else {
        let nf = n as f64;
        let mean = nf * (nf + 1.0) / 4.0;
        let variance = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - ties_term / 48.0;
        if variance <= 0.0 {
            1.0
        } else {
            let z = ((w_plus - mean).abs() - 0.5).max(0.0) / variance.sqrt();
            let normal = Normal::new(0.0, 1.0).expect("a standard normal");
            (2.0 * (1.0 - normal.cdf(z))).min(1.0)
        }
    };
    Paired { p, ..signs }
}

/// The two-sided exact p value of a signed-rank sum `w` over ranks 1..=n.
fn exact_signed_rank_p(n: usize, w: usize) -> f64 {
    let top = n * (n + 1) / 2;
    // counts[s]: subsets of {1..n} summing to s, as f64 (2⁵⁰ is exact in a double).
    let mut counts = vec![0.0_f64; top + 1];
    counts[0] = 1.0;
    for k in 1..=n {
        for s in (k..=top).rev() {
            counts[s] += counts[s - k];
        }
    }
    let total = 2f64.powi(n as i32);
    let low: f64 = counts[..=w.min(top)].iter().sum::<f64>() / total;
    let high: f64 = counts[w.min(top)..].iter().sum::<f64>() / total;
    (2.0 * low.min(high)).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values from SciPy (`stats.binomtest`; `stats.wilcoxon` with
    /// `method="exact"`, and `"approx"` with `correction=True`) and Wilson's formula.
    #[test]
    fn known_values() {
        // Wilson, 8 of 10: [0.4902, 0.9433]; 0 of 20: [0, 0.1611].
        let w = wilson(8, 10).unwrap();
        assert!((w.low - 0.490_162).abs() < 1e-5 && (w.high - 0.943_318).abs() < 1e-5, "{w:?}");
        let w = wilson(0, 20).unwrap();
        assert!(w.low == 0.0 && (w.high - 0.161_125).abs() < 1e-5, "{w:?}");
        assert!(wilson(0, 0).is_none());
        // binomtest(2, 12): p = 0.03857.
        assert!((binomial_two_sided(2, 12) - 0.038_574).abs() < 1e-5);
        assert_eq!(binomial_two_sided(5, 10), 1.0);
        assert_eq!(binomial_two_sided(0, 0), 1.0);
        // McNemar: 1 pair only A, 7 only B, 10 both, 2 neither: binomtest(1, 8) = 0.0703.
        let pairs =
            [(true, false)].into_iter().chain([(false, true); 7]).chain([(true, true); 10]).chain([(false, false); 2]);
        let m = mcnemar(pairs);
        assert_eq!((m.only_a, m.only_b), (1, 7));
        assert!((m.p - 0.070_312_5).abs() < 1e-9);
        // Differences 1..=10 with -3 and -7: W+ = 45, exact p = 0.08398 (43 subsets of
        // 1..10 sum to at most 10: twice 43 over 1024).
        let pairs: Vec<(f64, f64)> =
            (1..=10).map(|k| if k == 3 || k == 7 { (0.0, f64::from(k)) } else { (f64::from(k), 0.0) }).collect();
        let w = wilcoxon(&pairs);
        assert_eq!((w.a_better, w.b_better, w.ties), (8, 2, 0));
        assert!((w.p - 86.0 / 1024.0).abs() < 1e-12, "{}", w.p);
        // With ties and zeros the normal approximation: differences 1,1,1,2,2,0,-1: n = 6,
        // ranks 2.5 ×4 (the four of magnitude 1), 5.5 ×2; W+ = 7.5 + 11 = 18.5, mean 10.5,
        // variance 22.75 − (60 + 6)/48 = 21.375, z = (8 − 0.5)/4.6233 = 1.6222, p = 0.1048.
        let pairs = [(1.0, 0.0), (1.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 0.0), (0.0, 0.0), (0.0, 1.0)];
        let w = wilcoxon(&pairs);
        assert_eq!((w.a_better, w.b_better, w.ties), (5, 1, 1));
        assert!((w.p - 0.104_76).abs() < 1e-4, "{}", w.p);
        assert_eq!(wilcoxon(&[(0.5, 0.5)]).p, 1.0);
    }

    #[test]
    fn the_bootstrap_interval_holds_the_mean_and_repeats() {
        let values: Vec<f64> = (0..40).map(|k| f64::from(k % 7) / 7.0).collect();
        let mean = values.iter().sum::<f64>() / 40.0;
        let a = bootstrap_mean(&values, 7).unwrap();
        assert!(a.contains(mean) && a.high - a.low > 0.05 && a.high - a.low < 0.3, "{a:?}");
        assert_eq!(bootstrap_mean(&values, 7), Some(a));
        assert_ne!(bootstrap_mean(&values, 8), Some(a));
        assert_eq!(bootstrap_mean(&[0.25; 5], 1), Some(Interval { low: 0.25, high: 0.25 }));
        assert!(bootstrap_mean(&[], 1).is_none());
        assert_eq!(a.show(2), format!("{:.2}–{:.2}", a.low, a.high));
    }
}
