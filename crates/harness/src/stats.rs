//! Streaming summary statistics: constant memory per group, whatever the number of episodes,
//! and deterministic for a given order of values.

use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::rng::SplitMix64;

/// Values kept for the median: exact up to this many, a seeded reservoir sample beyond.
pub const RESERVOIR: usize = 65_536;

/// Mean, variance (Welford), and a median from a bounded reservoir.
#[derive(Debug, Clone)]
pub struct Summary {
    n: u64,
    mean: f64,
    m2: f64,
    sample: Vec<f64>,
    rng: SplitMix64,
}

/// The statistics of one metric over a group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    pub n: u64,
    pub mean: f64,
    pub median: f64,
    /// 95% confidence interval of the mean (Student's t); equal to the mean for n = 1.
    pub ci_low: f64,
    pub ci_high: f64,
}

impl Summary {
    /// `seed` decorrelates the reservoirs of different groups and metrics.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Summary { n: 0, mean: 0.0, m2: 0.0, sample: Vec::new(), rng: SplitMix64(seed ^ 0x9E37_79B9_7F4A_7C15) }
    }

    pub fn push(&mut self, x: f64) {
        if !x.is_finite() {
            return;
        }
        self.n += 1;
        let delta = x - self.mean;
        self.mean += delta / self.n as f64;
        self.m2 += delta * (x - self.mean);
        if self.sample.len() < RESERVOIR {
            self.sample.push(x);
        } else {
            // Algorithm R: keep each of the n values with probability RESERVOIR/n.
            let j = self.rng.next_u64() % self.n;
            if (j as usize) < RESERVOIR {
                self.sample[j as usize] = x;
            }
        }
    }

    pub fn push_opt(&mut self, x: Option<f64>) {
        if let Some(x) = x {
            self.push(x);
        }
    }

    #[must_use]
    pub fn count(&self) -> u64 {
        self.n
    }

    /// `None` with no values.
    #[must_use]
    pub fn stats(&self) -> Option<Stats> {
        if self.n == 0 {
            return None;
        }
        let mut sorted = self.sample.clone();
        sorted.sort_by(f64::total_cmp);
        let k = sorted.len();
        let median = if k % 2 == 1 { sorted[k / 2] } else { 0.5 * (sorted[k / 2 - 1] + sorted[k / 2]) };
        let (ci_low, ci_high) = if self.n >= 2 {
            let sd = (self.m2 / (self.n - 1) as f64).sqrt();
            let t = StudentsT::new(0.0, 1.0, (self.n - 1) as f64).map(|d| d.inverse_cdf(0.975)).unwrap_or(1.96);
            let half = t * sd / (self.n as f64).sqrt();
            (self.mean - half, self.mean + half)
        } else {
            (self.mean, self.mean)
        };
        Some(Stats { n: self.n, mean: self.mean, median, ci_low, ci_high })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_samples_are_exact() {
        let mut s = Summary::new(1);
        for x in [3.0, 1.0, 2.0, 10.0] {
            s.push(x);
        }
        let st = s.stats().unwrap();
        assert_eq!(st.n, 4);
        assert_eq!(st.mean, 4.0);
        assert_eq!(st.median, 2.5);
        // sd = sqrt(((1)^2 + 3^2 + 2^2 + 6^2)/3) = sqrt(50/3); t(0.975, 3) = 3.182446
        let half = 3.182446305284263 * (50.0f64 / 3.0).sqrt() / 2.0;
        assert!((st.ci_high - (4.0 + half)).abs() < 1e-9, "{st:?}");
        assert!((st.ci_low - (4.0 - half)).abs() < 1e-9);
        assert!(Summary::new(0).stats().is_none());
        let mut one = Summary::new(0);
        one.push(7.0);
        assert_eq!(one.stats().unwrap().ci_low, 7.0);
    }

    #[test]
    fn large_samples_estimate_the_median_in_bounded_memory() {
        let mut s = Summary::new(9);
        for i in 0..300_000u64 {
            s.push(((i * 7919) % 300_000) as f64);
        }
        let st = s.stats().unwrap();
        assert_eq!(s.sample.len(), RESERVOIR);
        assert!((st.median - 150_000.0).abs() < 3000.0, "{}", st.median);
        assert!((st.mean - 149_999.5).abs() < 1e-6);
    }
}
