//! SplitMix64 (Steele, Lea & Flood 2014), the one generator behind every seeded choice: the
//! lidar's noise here, and the harness's random fields, sweep axes and reservoir samples.
//! Small, fast, and the same on every platform, so that a seed names the same draws forever.

/// The generator's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number drawn uniformly from `[low, high)`, from the top 53 bits.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        low + (high - low) * u
    }

    /// A standard normal draw: Marsaglia & Tsang's ziggurat ("The Ziggurat Method for
    /// Generating Random Variables", J. Stat. Softw. 5(8), 2000) with 256 layers. About 99% of
    /// draws take one `next_u64`, a table look-up and a comparison; Box-Muller's logarithm,
    /// square root and sine-cosine cost several times as much, and the lidar draws one per
    /// return.
    pub fn normal(&mut self) -> f64 {
        let z = ziggurat();
        loop {
            let bits = self.next_u64();
            let layer = (bits & 0xff) as usize;
            // The top 52 bits, as a number in [−1, 1): the sign and the place in the layer.
            let u = 2.0 * ((bits >> 12) as f64 / (1u64 << 52) as f64) - 1.0;
            let x = u * z.x[layer];
            if x.abs() < z.x[layer + 1] {
                return x;
            }
            if layer == 0 {
                return self.normal_tail(u < 0.0);
            }
            // Between the layer's rectangle and the curve: accept under the density.
            let y = z.f[layer + 1] + (z.f[layer] - z.f[layer + 1]) * self.uniform(0.0, 1.0);
            if y < (-0.5 * x * x).exp() {
                return x;
            }
        }
    }

    /// A draw from the normal's tail beyond the base layer's edge (Marsaglia 1964).
    fn normal_tail(&mut self, negative: bool) -> f64 {
        loop {
            // 1 − u lies in (0, 1], so the logarithms are finite.
            let x = (1.0 - self.uniform(0.0, 1.0)).ln() / ZIGGURAT_R;
            let y = (1.0 - self.uniform(0.0, 1.0)).ln();
            if -2.0 * y >= x * x {
                return if negative { x - ZIGGURAT_R } else { ZIGGURAT_R - x };
            }
        }
    }
}

/// The right edge of the ziggurat's base layer and the area of every layer, for 256 layers
/// (Marsaglia & Tsang 2000, section 2).
const ZIGGURAT_R: f64 = 3.654_152_885_361_009;
const ZIGGURAT_V: f64 = 4.928_673_233_99e-3;

/// Layer `i` spans `[0, x[i]]` at heights `f[i]` to `f[i + 1]`; `x[0]` is the base layer's
/// width with its tail folded in (`v / f(r)`), `x[256] = 0`.
struct Ziggurat {
    x: [f64; 257],
    f: [f64; 257],
}

fn ziggurat() -> &'static Ziggurat {
    static TABLES: std::sync::OnceLock<Ziggurat> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let density = |x: f64| (-0.5 * x * x).exp();
        let mut x = [0.0; 257];
        x[0] = ZIGGURAT_V / density(ZIGGURAT_R);
        x[1] = ZIGGURAT_R;
        for i in 1..255 {
            x[i + 1] = (-2.0 * (ZIGGURAT_V / x[i] + density(x[i])).ln()).sqrt();
        }
        let f = x.map(density);
        Ziggurat { x, f }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_sequence() {
        // The first outputs for seed 0 of the reference implementation (Vigna's splitmix64.c).
        let mut r = SplitMix64(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        let x = SplitMix64(7).uniform(2.0, 3.0);
        assert!((2.0..3.0).contains(&x));
    }

    use statrs::distribution::ContinuousCDF;

    /// The normal CDF, from statrs.
    fn phi(x: f64) -> f64 {
        0.5 * statrs::function::erf::erfc(-x / std::f64::consts::SQRT_2)
    }

    #[test]
    fn ziggurat_tables_close_the_layers() {
        let z = ziggurat();
        // Every layer has the same area v; the top one reaches the density's peak.
        for i in 1..255 {
            let area = z.x[i] * (z.f[i + 1] - z.f[i]);
            assert!((area - ZIGGURAT_V).abs() < 1e-12, "layer {i}: {area}");
        }
        assert!(z.x[255] > 0.0 && z.x[255] < 0.3, "{}", z.x[255]);
        assert_eq!(z.x[256], 0.0);
        assert!((z.x[255] * (1.0 - z.f[255]) - ZIGGURAT_V).abs() < 1e-9);
    }

    #[test]
    fn normal_draws_follow_the_normal_distribution() {
        let mut r = SplitMix64(42);
        let n = 1_000_000;
        let mut draws: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        let var = draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
        // Kolmogorov-Smirnov: at the 0.1% level D stays below 1.95/√n.
        draws.sort_by(f64::total_cmp);
        let d = draws
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                let c = phi(x);
                (c - i as f64 / n as f64).abs().max(((i + 1) as f64 / n as f64 - c).abs())
            })
            .fold(0.0, f64::max);
        assert!(d < 1.95 / (n as f64).sqrt(), "KS distance {d}");
        // Pearson's χ² over 100 bins of [−4, 4] and the two tails beyond, at the 0.1% level.
        // (KS alone misses a ziggurat that accepts every wedge draw; this catches it.)
        let edges: Vec<f64> = (0..=100).map(|i| -4.0 + 0.08 * f64::from(i)).collect();
        let mut counts = vec![0usize; edges.len() + 1];
        for x in &draws {
            counts[edges.partition_point(|e| e <= x)] += 1;
        }
        let cdf = |k: usize| {
            if k == 0 {
                0.0
            } else if k > edges.len() {
                1.0
            } else {
                phi(edges[k - 1])
            }
        };
        let chi2: f64 = (0..counts.len())
            .map(|k| {
                let expected = (cdf(k + 1) - cdf(k)) * n as f64;
                (counts[k] as f64 - expected).powi(2) / expected
            })
            .sum();
        let critical = statrs::distribution::ChiSquared::new((counts.len() - 1) as f64).unwrap().inverse_cdf(0.999);
        assert!(chi2 < critical, "χ² {chi2} against {critical}");
        // The tail beyond the base layer (about 2.6e-4 of the mass) is drawn too, and as often.
        let tail = draws.iter().filter(|x| x.abs() > ZIGGURAT_R).count() as f64 / n as f64;
        let expected = 2.0 * (1.0 - phi(ZIGGURAT_R));
        assert!((tail - expected).abs() < 4.0 * (expected / n as f64).sqrt(), "tail {tail} vs {expected}");
        // And the wedges beside the layers: the mass within one σ.
        let within = draws.iter().filter(|x| x.abs() < 1.0).count() as f64 / n as f64;
        assert!((within - (2.0 * phi(1.0) - 1.0)).abs() < 0.004, "{within}");
    }
}
