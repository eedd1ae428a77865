//! Metrics of an episode: completion, path, clearance and smoothness.
//!
//! Smoothness follows Balasubramanian, Melendez-Calderon, Roby-Brami & Burdet (2015), *On the
//! analysis of movement smoothness*, J. NeuroEng. Rehabil. 12:112: the spectral arc length
//! (SPARC) and the log dimensionless jerk (LDLJ) of the speed profile, with the authors'
//! reference parameters (zero padding 4, cut-off 10 Hz, amplitude threshold 0.05). Closer to
//! zero is smoother for both.
//!
//! Beside them, the discontinuities the report describes (sections 7.2 and 8.1) are counted
//! directly: speed peaks, and acceleration reversals, where the robot swings from near its
//! full acceleration to near full deceleration within one or two steps.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};

use crate::math::Real;
use crate::robot::RobotParams;
use crate::sim::{EpisodeResult, Outcome, Trace};

/// Everything measured of one episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    pub outcome: Outcome,
    pub reached: bool,
    pub collided: bool,
    pub steps: u64,
    /// `steps · dt` when reached, s.
    pub completion_time: Option<Real>,
    /// Length of the path driven, m.
    pub path_length: Real,
    /// Path length over elapsed time, m/s.
    pub average_speed: Real,
    /// Smallest surface clearance to a real obstacle over the episode (swept), m.
    pub min_clearance: Option<Real>,
    pub time_outside_field: Real,
    /// Distance to the target at the end, m.
    pub final_distance: Real,
    pub ldlj: Option<Real>,
    pub sparc: Option<Real>,
    pub speed_peaks: u32,
    pub mean_abs_acceleration: Real,
    pub rms_jerk: Real,
    pub acceleration_reversals: u32,
    /// Steps on which a safety filter found no command that keeps every barrier
    /// ([`crate::CommandFlags::SAFETY_INFEASIBLE`]), over the whole episode.
    pub infeasible_steps: u32,
}

/// Knobs of the smoothness measures, with the published defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothnessConfig {
    /// SPARC zero-padding level (the FFT length is `2^(ceil(log2 n) + pad)`).
    pub sparc_padding: u32,
    /// SPARC cut-off frequency, Hz.
    pub sparc_cutoff: Real,
    /// SPARC amplitude threshold (fraction of the peak magnitude).
    pub sparc_threshold: Real,
    /// A speed peak counts when the speed then falls this fraction of the largest speed below it.
    pub peak_prominence: Real,
    /// Fraction of `a_max` that counts as "full" acceleration for reversals.
    pub reversal_level: Real,
}

impl Default for SmoothnessConfig {
    fn default() -> Self {
        SmoothnessConfig {
            sparc_padding: 4,
            sparc_cutoff: 10.0,
            sparc_threshold: 0.05,
            peak_prominence: 0.02,
            reversal_level: 0.9,
        }
    }
}

/// Reusable buffers and FFT plans, so that a sweep does not re-plan for every episode.
pub struct MetricsWorkspace {
    planner: RealFftPlanner<Real>,
    plan: Option<(usize, Arc<dyn RealToComplex<Real>>)>,
    signal: Vec<Real>,
    spectrum: Vec<Complex<Real>>,
    scratch: Vec<Complex<Real>>,
    speeds: Vec<Real>,
    acceleration_norms: Vec<Real>,
    config: SmoothnessConfig,
}

impl std::fmt::Debug for MetricsWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MetricsWorkspace").field("config", &self.config).finish_non_exhaustive()
    }
}

impl Default for MetricsWorkspace {
    fn default() -> Self {
        Self::with_config(SmoothnessConfig::default())
    }
}

impl MetricsWorkspace {
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    #[must_use]
    pub fn with_config(config: SmoothnessConfig) -> Self {
        MetricsWorkspace {
            planner: RealFftPlanner::new(),
            plan: None,
            signal: Vec::new(),
            spectrum: Vec::new(),
            scratch: Vec::new(),
            speeds: Vec::new(),
            acceleration_norms: Vec::new(),
            config,
        }
    }

    /// SPARC of `speed` sampled at `fs` Hz; `None` for a profile that never moves.
    pub fn sparc(&mut self, speed: &[Real], fs: Real) -> Option<Real> {
        let c = self.config;
        if speed.len() < 2 || !speed.iter().any(|s| *s != 0.0) {
            return None;
        }
        let bits = (speed.len() as f64).log2().ceil() as u32 + c.sparc_padding;
        let nfft = 1usize << bits;
        let fft = match &self.plan {
            Some((n, f)) if *n == nfft => Arc::clone(f),
            _ => {
                let f = self.planner.plan_fft_forward(nfft);
                self.plan = Some((nfft, Arc::clone(&f)));
                f
            }
        };
        // A real-input FFT of the zero-padded profile: bins 0..=nfft/2; the others mirror them.
        self.signal.clear();
        self.signal.extend_from_slice(speed);
        self.signal.resize(nfft, 0.0);
        self.spectrum.resize(nfft / 2 + 1, Complex::new(0.0, 0.0));
        self.scratch.resize(fft.get_scratch_len(), Complex::new(0.0, 0.0));
        fft.process_with_scratch(&mut self.signal, &mut self.spectrum, &mut self.scratch)
            .expect("buffer sizes match the plan");

        let half = &self.spectrum;
        let magnitude_sq = |k: usize| half[if k <= nfft / 2 { k } else { nfft - k }].norm_sqr();
        let peak = half.iter().map(Complex::norm_sqr).fold(0.0, Real::max).sqrt();
        if peak <= 0.0 {
            return None;
        }
        let df = fs / nfft as Real;
        // Bins up to the cut-off: f = k·df <= fc.
        let last_bin = ((c.sparc_cutoff / df).floor() as usize).min(nfft - 1);
        let mag = |k: usize| magnitude_sq(k).sqrt() / peak;
        // A bin whose squared magnitude is clearly below (threshold · peak)² is below the
        // threshold whatever the rounding of the square root and the division, so the exact
        // test is made only near the threshold: the same bins, without a root for each.
        let level = c.sparc_threshold * peak;
        let clearly_below = if level > 0.0 { level * level * (1.0 - 1e-9) } else { Real::NEG_INFINITY };
        let above = |k: usize| magnitude_sq(k) >= clearly_below && mag(k) >= c.sparc_threshold;
        let lo = (0..=last_bin).find(|&k| above(k))?;
        let hi = (lo..=last_bin).rev().find(|&k| above(k))?;
        if hi == lo {
            return Some(0.0);
        }
        let span = (hi - lo) as Real * df;
        let dfn = df / span;
        let mut arc = 0.0;
        let mut previous = mag(lo);
        for k in lo + 1..=hi {
            let m = mag(k);
            let dm = m - previous;
            arc += (dfn * dfn + dm * dm).sqrt();
            previous = m;
        }
        Some(-arc)
    }

    /// Metrics of a finished episode. The task's measures (time, path, speeds, smoothness)
    /// run from the start to the arrival, when the episode ran on past it for a settling
    /// window ([`crate::SimConfig::settle_steps`]); the outcome, collision, clearance and
    /// time outside the field cover the whole episode.
    pub fn metrics(&mut self, trace: &Trace, result: &EpisodeResult, limits: &RobotParams) -> Metrics {
        let dt = trace.dt;
        let task_steps = result.arrival_step.unwrap_or(result.steps);
        let recs = &trace.records[..trace.records.len().min(task_steps as usize + 1)];
        let path_length: Real = recs.windows(2).map(|w| (w[1].position - w[0].position).norm()).sum();
        let elapsed = task_steps as Real * dt;
        self.speeds.clear();
        self.speeds.extend(recs.iter().map(|r| r.velocity.norm()));
        let speeds = std::mem::take(&mut self.speeds);
        let sparc = self.sparc(&speeds, 1.0 / dt);
        let ldlj = log_dimensionless_jerk(&speeds, 1.0 / dt);
        let speed_peaks = count_peaks(&speeds, self.config.peak_prominence);
        self.speeds = speeds;

        let moving = recs.get(1..).unwrap_or(&[]);
        // Each acceleration's magnitude once; the mean and the reversals read them.
        let mut norms = std::mem::take(&mut self.acceleration_norms);
        norms.clear();
        norms.extend(moving.iter().map(|r| r.acceleration.norm()));
        let mean_abs_acceleration =
            if moving.is_empty() { 0.0 } else { norms.iter().sum::<Real>() / moving.len() as Real };
        let rms_jerk = if moving.len() < 2 {
            0.0
        } else {
            let sum: Real =
                moving.windows(2).map(|w| ((w[1].acceleration - w[0].acceleration) / dt).norm_squared()).sum();
            (sum / (moving.len() - 1) as Real).sqrt()
        };
        let level = self.config.reversal_level * limits.a_max;
        let mut acceleration_reversals = 0;
        let mut last_counted: Option<usize> = None;
        for k in 1..moving.len() {
            let (a, na) = (moving[k].acceleration, norms[k]);
            if na < level {
                continue;
            }
            let reversed = (1..=2).filter(|j| *j <= k).any(|j| {
                let (b, nb) = (moving[k - j].acceleration, norms[k - j]);
                nb >= level && a.dot(&b) < -0.5 * na * nb
            });
            if reversed && last_counted.is_none_or(|l| k > l + 2) {
                acceleration_reversals += 1;
                last_counted = Some(k);
            }
        }
        self.acceleration_norms = norms;
        Metrics {
            outcome: result.outcome,
            reached: result.reached,
            collided: result.collided,
            steps: result.steps,
            completion_time: result.reached.then_some(result.clocked_arrival.unwrap_or(elapsed)),
            path_length,
            average_speed: if elapsed > 0.0 { path_length / elapsed } else { 0.0 },
            min_clearance: result.min_clearance,
            time_outside_field: result.time_outside_field,
            final_distance: result.final_distance,
            ldlj,
            sparc,
            speed_peaks,
            mean_abs_acceleration,
            rms_jerk,
            acceleration_reversals,
            infeasible_steps: trace
                .records
                .iter()
                .filter(|r| r.flags.contains(crate::planner::CommandFlags::SAFETY_INFEASIBLE))
                .count() as u32,
        }
    }
}

/// The dimensionless jerk of a speed profile (negative; closer to zero is smoother).
#[must_use]
pub fn dimensionless_jerk(speed: &[Real], fs: Real) -> Option<Real> {
    let peak = speed.iter().fold(0.0, |m: Real, s| m.max(s.abs()));
    if speed.len() < 3 || peak <= 0.0 {
        return None;
    }
    let dt = 1.0 / fs;
    let duration = speed.len() as Real * dt;
    let sum: Real = speed.windows(3).map(|w| ((w[2] - 2.0 * w[1] + w[0]) / (dt * dt)).powi(2)).sum();
    let scale = duration.powi(3) / (peak * peak);
    Some(-scale * sum * dt)
}

/// The log dimensionless jerk, `−ln|DJ|`.
#[must_use]
pub fn log_dimensionless_jerk(speed: &[Real], fs: Real) -> Option<Real> {
    dimensionless_jerk(speed, fs).filter(|dj| *dj != 0.0).map(|dj| -dj.abs().ln())
}

/// Speed peaks with hysteresis: a local maximum counts once the profile has risen at least
/// `prominence · max(speed)` above the preceding trough and then fallen as far below it.
#[must_use]
pub fn count_peaks(speed: &[Real], prominence: Real) -> u32 {
    let top = speed.iter().fold(0.0, |m: Real, s| m.max(*s));
    let h = prominence * top;
    let Some(&first) = speed.first() else {
        return 0;
    };
    if h <= 0.0 {
        return 0;
    }
    let mut peaks = 0;
    let mut trough = first;
    let mut crest = first;
    let mut rising = false;
    for &s in speed {
        if rising {
            crest = crest.max(s);
            if s < crest - h {
                peaks += 1;
                rising = false;
                trough = s;
            }
        } else {
            trough = trough.min(s);
            if s > trough + h {
                rising = true;
                crest = s;
            }
        }
    }
    peaks
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gaussian_speed() -> Vec<Real> {
        (0..200).map(|i| -1.0 + i as Real / 100.0).map(|t| (-5.0 * t * t).exp()).collect()
    }

    #[test]
    fn published_test_vectors() {
        // Balasubramanian et al. (2015) reference code on exp(−5t²), 100 Hz, t ∈ [−1, 1).
        let s = gaussian_speed();
        let mut ws = MetricsWorkspace::new();
        let sparc = ws.sparc(&s, 100.0).unwrap();
        assert!((sparc - -1.41403).abs() < 5e-6, "SPARC {sparc}");
        let dj = dimensionless_jerk(&s, 100.0).unwrap();
        assert!((dj - -335.74684).abs() < 5e-5, "DJ {dj}");
        let ldlj = log_dimensionless_jerk(&s, 100.0).unwrap();
        assert!((ldlj - -5.81636).abs() < 5e-6, "LDLJ {ldlj}");
    }

    /// SPARC from a plain DFT over every bin, as the reference code computes it.
    fn naive_sparc(speed: &[Real], fs: Real) -> Real {
        let nfft = 1usize << ((speed.len() as f64).log2().ceil() as u32 + 4);
        let mag: Vec<Real> = (0..nfft)
            .map(|k| {
                let (mut re, mut im) = (0.0, 0.0);
                for (j, s) in speed.iter().enumerate() {
                    let a = -2.0 * std::f64::consts::PI * (j * k) as Real / nfft as Real;
                    re += s * a.cos();
                    im += s * a.sin();
                }
                (re * re + im * im).sqrt()
            })
            .collect();
        let peak = mag.iter().copied().fold(0.0, Real::max);
        let df = fs / nfft as Real;
        let sel: Vec<usize> = (0..nfft).filter(|&k| k as Real * df <= 10.0 && mag[k] / peak >= 0.05).collect();
        let (lo, hi) = (sel[0], *sel.last().unwrap());
        let span = (hi - lo) as Real * df;
        -(lo..hi).map(|k| ((df / span).powi(2) + ((mag[k + 1] - mag[k]) / peak).powi(2)).sqrt()).sum::<Real>()
    }

    #[test]
    fn the_real_fft_agrees_with_a_plain_dft_also_above_nyquist() {
        // fs = 8 Hz: the 10 Hz cut-off lies above Nyquist, where the spectrum mirrors.
        let speed: Vec<Real> =
            (0..40).map(|i| 1.0 + 0.5 * (i as Real * 0.7).sin() + 0.2 * (i as Real * 2.9).cos()).collect();
        let mut ws = MetricsWorkspace::new();
        for fs in [8.0, 32.0] {
            let fast = ws.sparc(&speed, fs).unwrap();
            let slow = naive_sparc(&speed, fs);
            assert!((fast - slow).abs() < 1e-9, "fs {fs}: {fast} vs {slow}");
        }
    }

    #[test]
    fn a_rougher_profile_scores_lower() {
        let smooth = gaussian_speed();
        let rough: Vec<Real> = smooth.iter().enumerate().map(|(i, s)| s + 0.05 * ((i as Real) * 0.15).sin()).collect();
        let mut ws = MetricsWorkspace::new();
        assert!(ws.sparc(&rough, 100.0).unwrap() < ws.sparc(&smooth, 100.0).unwrap());
        assert!(log_dimensionless_jerk(&rough, 100.0).unwrap() < log_dimensionless_jerk(&smooth, 100.0).unwrap());
    }

    #[test]
    fn peaks_are_counted_with_hysteresis() {
        assert_eq!(count_peaks(&gaussian_speed(), 0.02), 1);
        let four: Vec<Real> =
            (0..400).map(|i| ((i as Real) / 400.0 * 4.0 * std::f64::consts::PI).sin().abs()).collect();
        assert_eq!(count_peaks(&four, 0.02), 4);
        // Ripples smaller than the prominence do not count.
        let flat: Vec<Real> = (0..100).map(|i| 1.0 + 0.001 * ((i % 2) as Real)).collect();
        assert_eq!(count_peaks(&flat, 0.02), 0);
        assert_eq!(count_peaks(&[0.0; 10], 0.02), 0);
    }

    #[test]
    fn silent_profiles_have_no_smoothness() {
        let mut ws = MetricsWorkspace::new();
        assert_eq!(ws.sparc(&[0.0; 50], 32.0), None);
        assert_eq!(dimensionless_jerk(&[0.0; 50], 32.0), None);
    }
}
