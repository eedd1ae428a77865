//! Nav2's optimizer (`nav2_mppi_controller/src/optimizer.cpp`): noised control sequences,
//! rolled out through the motion model, scored, softmax-weighted, smoothed and constrained.

use world::rng::SplitMix64;
use world::{Real, Vec2};

use crate::config::MppiConfig;

/// Velocity limits of the motion model (Nav2's `ControlConstraints`), in the model's axes: for
/// the unicycle `vx` along the heading and `wz`; for the holonomic robot `vx`, `vy` in the
/// world's axes (its heading plays no part).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Limits {
    pub vx_min: Real,
    pub vx_max: Real,
    pub vy_max: Real,
    pub wz_max: Real,
    pub ax_max: Real,
    pub ax_min: Real,
    pub az_max: Real,
}

/// Where the robot is and how fast it goes, in the model's axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    pub position: Vec2,
    pub yaw: Real,
    pub speed: [Real; 3],
}

/// The batch of `rows` samples of `cols` points each, time-major: point `k` of sample `r` at
/// [`Batch::at`]`(r, k) = k·rows + r`, so that one step of every sample is contiguous and the
/// rollout steps the samples side by side in vector registers.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    pub rows: usize,
    pub cols: usize,
    /// The velocities the model reaches from the noised controls (Nav2's `state.vx`, ...);
    /// the noised controls themselves (Nav2's `cvx`, `cvy`, `cwz`) are the sequence plus the
    /// optimizer's noise, added again where they are needed.
    pub v: [Vec<Real>; 3],
    pub x: Vec<Real>,
    pub y: Vec<Real>,
    pub yaw: Vec<Real>,
    /// Each sample's arc length from its first point to its last, m.
    pub length: Vec<Real>,
    /// Each sample's `Σ_t (u_noised − u)·u` on each sampled axis, for the control cost.
    pub control: [Vec<Real>; 3],
    pub costs: Vec<Real>,
}

impl Batch {
    /// Where point `k` of sample `r` is in each of the batch's arrays.
    #[inline]
    #[must_use]
    pub fn at(&self, r: usize, k: usize) -> usize {
        k * self.rows + r
    }
}

/// The optimizer's memory: the control sequence, its history, the noise and the batch.
#[derive(Debug, Clone)]
pub struct Optimizer {
    pub holonomic: bool,
    pub limits: Limits,
    /// The control sequence `(vx, vy, wz)`, `time_steps` long.
    pub sequence: [Vec<Real>; 3],
    /// The last four commands, for the smoothing filter.
    history: [[Real; 3]; 4],
    noise: [Vec<Real>; 3],
    pub batch: Batch,
    weights: Vec<Real>,
    /// The weighted mean of the noised controls, one axis at a time.
    mean: Vec<Real>,
    rng: SplitMix64,
    /// The axes sampled: `[vx, wz]` for the unicycle, `[vx, vy]` for the holonomic robot.
    axes: [usize; 2],
}

impl Default for Optimizer {
    fn default() -> Self {
        Optimizer {
            holonomic: false,
            limits: Limits::default(),
            sequence: Default::default(),
            history: [[0.0; 3]; 4],
            noise: Default::default(),
            batch: Batch::default(),
            weights: Vec::new(),
            mean: Vec::new(),
            rng: SplitMix64(0),
            axes: [0, 2],
        }
    }
}

impl Optimizer {
    /// Sizes every buffer for `config` and draws the first noise.
    pub fn reset(&mut self, config: &MppiConfig, holonomic: bool, limits: Limits) {
        let (b, t) = (config.batch_size, config.time_steps);
        self.holonomic = holonomic;
        self.limits = limits;
        self.axes = if holonomic { [0, 1] } else { [0, 2] };
        for s in &mut self.sequence {
            s.clear();
            s.resize(t, 0.0);
        }
        self.history = [[0.0; 3]; 4];
        let batch = &mut self.batch;
        batch.rows = b;
        batch.cols = t;
        for a in batch.v.iter_mut().chain([&mut batch.x, &mut batch.y, &mut batch.yaw]) {
            a.clear();
            a.resize(b * t, 0.0);
        }
        batch.costs.clear();
        batch.costs.resize(b, 0.0);
        batch.length.clear();
        batch.length.resize(b, 0.0);
        for c in &mut batch.control {
            c.clear();
            c.resize(b, 0.0);
        }
        self.weights.clear();
        self.weights.resize(b, 0.0);
        self.mean.clear();
        self.mean.resize(t, 0.0);
        for n in &mut self.noise {
            n.clear();
            n.resize(b * t, 0.0);
        }
        self.rng = SplitMix64(config.seed);
        self.draw_noise(config);
    }

    /// Zero control sequence and history (Nav2's `reset` after a failed cycle); the noise stays.
    pub fn clear_sequence(&mut self) {
        for s in &mut self.sequence {
            s.fill(0.0);
        }
        self.history = [[0.0; 3]; 4];
    }

    /// Gaussian noise on the sampled axes (`NoiseGenerator::generateNoisedControls`).
    pub fn draw_noise(&mut self, config: &MppiConfig) {
        let std = [config.vx_std, config.vy_std, config.wz_std];
        let (b, t) = (self.batch.rows, self.batch.cols);
        for axis in self.axes {
            let s = std[axis];
            let noise = &mut self.noise[axis];
            // Drawn sample by sample, each sample's steps in turn: the draws of a row-major
            // batch, whatever the layout.
            for r in 0..b {
                for k in 0..t {
                    noise[k * b + r] = s * self.rng.normal();
                }
            }
            // The held samples are the batch's last rows; drawn as the others, so a share of
            // zero leaves Nav2's batch as it was, bit for bit.
            for r in b - held_rows(config.held_noise_share, b)..b {
                for k in 1..t {
                    noise[k * b + r] = noise[r];
                }
            }
        }
    }

    /// The noised controls, their velocities through the motion model, and the trajectories
    /// from `state` (`generateNoisedTrajectories`). `first_dt`: the controller's period.
    /// Samples go in blocks of two (`LANES`), each step of a block's samples side by side: their
    /// chains are independent and their points contiguous, so they go in vector registers,
    /// and a block's controls, velocities and points pass through them once.
    pub fn roll_out(&mut self, config: &MppiConfig, state: &State, first_dt: Real, shift: bool) {
        self.pin_first(state, first_dt, shift);
        let dt = config.model_dt;
        let l = self.limits;
        let b = self.batch.rows;
        let Batch { v, x, y, yaw, length, control, cols, .. } = &mut self.batch;
        let mut out = Rollout {
            seq: &self.sequence,
            noise: &self.noise,
            v,
            control,
            x,
            y,
            yaw,
            length,
            b,
            t: *cols,
            state,
            dt,
            vx_window: (dt * l.ax_min, dt * l.ax_max),
            wz_step: dt * l.az_max,
        };
        let mut r0 = 0;
        // Whole blocks with the lanes known at compile time, then the rest one by one.
        while r0 + LANES <= b {
            if self.holonomic {
                out.holonomic::<LANES>(r0);
            } else {
                out.unicycle::<LANES>(r0);
            }
            r0 += LANES;
        }
        while r0 < b {
            if self.holonomic {
                out.holonomic::<1>(r0);
            } else {
                out.unicycle::<1>(r0);
            }
            r0 += 1;
        }
    }

    /// Makes the sequence's first control feasible from the current speed
    /// (`applyControlSequenceInterIterationConstraints`).
    fn pin_first(&mut self, state: &State, first_dt: Real, shift: bool) {
        let l = self.limits;
        for axis in self.axes {
            let now = state.speed[axis];
            self.sequence[axis][0] = if shift {
                now
            } else if axis == 2 {
                self.sequence[axis][0].clamp(now - first_dt * l.az_max, now + first_dt * l.az_max)
            } else {
                let (lo, hi) = accel_window(now, first_dt * l.ax_min, first_dt * l.ax_max);
                self.sequence[axis][0].clamp(lo, hi)
            };
        }
    }

    /// The softmax update (`updateControlSequence`): the control cost added to the critics',
    /// weights `exp(−(c − min)/T)` normalised, the new sequence their mean of the noised
    /// controls, smoothed and constrained.
    pub fn update(&mut self, config: &MppiConfig, state: &State, first_dt: Real, shift: bool) {
        let (b, t) = (self.batch.rows, self.batch.cols);
        let std = [config.vx_std, config.vy_std, config.wz_std];
        for axis in self.axes {
            if std[axis] <= 0.0 {
                continue;
            }
            let gamma = config.gamma / (std[axis] * std[axis]);
            for (cost, sum) in self.batch.costs.iter_mut().zip(&self.batch.control[axis]) {
                *cost += gamma * sum;
            }
        }
        softmax(&self.batch.costs, config.temperature, &mut self.weights);
        for axis in self.axes {
            let (seq, noise, mean) = (&mut self.sequence[axis], &self.noise[axis], &mut self.mean);
            mean.fill(0.0);
            // Each step's sum over the samples in their order, a cache line's block of samples
            // at a time so that a block's noise at a step is contiguous. A sample of weight
            // zero adds ±0 to a sum that started at +0: it changes nothing, so only blocks
            // that weigh nothing are skipped.
            const BLOCK: usize = 8;
            for (r0, w) in self.weights.chunks(BLOCK).enumerate() {
                if w.iter().all(|w| *w == 0.0) {
                    continue;
                }
                let r0 = r0 * BLOCK;
                for (k, (m, s)) in mean.iter_mut().zip(seq.iter()).enumerate().take(t) {
                    let noise = &noise[k * b + r0..k * b + r0 + w.len()];
                    for (w, n) in w.iter().zip(noise) {
                        *m += w * (s + n);
                    }
                }
            }
            seq.copy_from_slice(mean);
        }
        self.smooth(config.sgf_order, shift);
        self.constrain(state, first_dt, config.model_dt, shift);
    }

    /// The Savitzky-Golay filter of Nav2's `utils::savitskyGolayFilter` (nine points, the
    /// four last commands before the first), then the history moves on.
    fn smooth(&mut self, order: u8, shift: bool) {
        const QUADRATIC: [Real; 9] = [-21.0, 14.0, 39.0, 54.0, 59.0, 54.0, 39.0, 14.0, -21.0];
        let t = self.batch.cols;
        let n = t - 1;
        if order > 0 && n >= 20 {
            let filter: [Real; 9] = if order == 1 { [1.0 / 9.0; 9] } else { QUADRATIC.map(|c| c / 231.0) };
            for axis in self.axes {
                let seq = &mut self.sequence[axis];
                let mut window = [
                    self.history[0][axis],
                    self.history[1][axis],
                    self.history[2][axis],
                    self.history[3][axis],
                    seq[0],
                    seq[1],
                    seq[2],
                    seq[3],
                    seq[4],
                ];
                for idx in 0..n {
                    let next = if idx + 5 < n { seq[idx + 5] } else { seq[n] };
                    seq[idx] = window.iter().zip(&filter).map(|(a, c)| a * c).sum();
                    window.copy_within(1.., 0);
                    window[8] = next;
                }
            }
        }
        let offset = usize::from(shift);
        self.history.copy_within(1.., 0);
        self.history[3] = [self.sequence[0][offset], self.sequence[1][offset], self.sequence[2][offset]];
    }

    /// The sequence within the velocity limits and, from the current speed on, the
    /// acceleration limits (`applyControlSequenceConstraints`).
    fn constrain(&mut self, state: &State, first_dt: Real, dt: Real, shift: bool) {
        let l = self.limits;
        let t = self.batch.cols;
        for axis in self.axes {
            let (lo_v, hi_v) = match axis {
                0 => (l.vx_min, l.vx_max),
                1 => (-l.vy_max, l.vy_max),
                _ => (-l.wz_max, l.wz_max),
            };
            let seq = &mut self.sequence[axis];
            let mut last = state.speed[axis];
            if shift {
                seq[0] = last;
            }
            for (k, s) in seq.iter_mut().enumerate().take(t) {
                let step = if k == 0 { first_dt } else { dt };
                let v = s.clamp(lo_v, hi_v);
                *s = if axis == 2 {
                    v.clamp(last - step * l.az_max, last + step * l.az_max)
                } else {
                    let (lo, hi) = accel_window(last, step * l.ax_min, step * l.ax_max);
                    v.clamp(lo, hi)
                };
                last = *s;
            }
        }
    }

    /// The command: the sequence's first control, or its second when the sequence shifts
    /// (the first is "now").
    #[must_use]
    pub fn command(&self, shift: bool) -> [Real; 3] {
        let k = usize::from(shift);
        [self.sequence[0][k], self.sequence[1][k], self.sequence[2][k]]
    }

    /// Moves the sequence one place on, the last control repeated (`shiftControlSequence`).
    pub fn shift(&mut self) {
        for s in &mut self.sequence {
            s.copy_within(1.., 0);
            let n = s.len();
            s[n - 1] = s[n - 2];
        }
    }

    /// The softmax weights of the last update.
    #[must_use]
    pub fn weights(&self) -> &[Real] {
        &self.weights
    }
}

/// Rows stepped side by side in the rollout.
const LANES: usize = 2;

/// What [`Optimizer::roll_out`] reads (the sequence and its noise) and writes (the batch's
/// velocities and points), and the motion model's limits a model step.
struct Rollout<'a> {
    seq: &'a [Vec<Real>; 3],
    noise: &'a [Vec<Real>; 3],
    v: &'a mut [Vec<Real>; 3],
    control: &'a mut [Vec<Real>; 3],
    x: &'a mut [Real],
    y: &'a mut [Real],
    yaw: &'a mut [Real],
    length: &'a mut [Real],
    b: usize,
    t: usize,
    state: &'a State,
    dt: Real,
    /// How far `vx` (and the holonomic robot's `vy`) slows towards zero and speeds away from
    /// it in a step.
    vx_window: (Real, Real),
    /// How far `wz` changes in a step.
    wz_step: Real,
}

impl Rollout<'_> {
    /// Axis `axis`'s velocities at step `k` for samples `r0..r0 + N` (Nav2's
    /// `MotionModel::predict`): the first the current speed, each next the noised control
    /// before it within `window` of the velocity before it. `noised` holds the step's noised
    /// controls on return, for the next; `control` sums `(u_noised − u)·u` over the steps.
    #[inline]
    fn speeds<const N: usize>(
        &self,
        axis: usize,
        k: usize,
        r0: usize,
        lanes: &mut Lanes<N>,
        window: impl Fn(Real) -> (Real, Real),
    ) {
        let at = k * self.b + r0;
        let noise: &[Real; N] = self.noise[axis][at..at + N].try_into().expect("N lanes");
        let s = self.seq[axis][k];
        let Lanes { speed, noised, control } = lanes;
        for lane in 0..N {
            if k > 0 {
                let (lo, hi) = window(speed[lane]);
                speed[lane] = clamped(noised[lane], lo, hi);
            }
            noised[lane] = s + noise[lane];
            control[lane] += (noised[lane] - s) * s;
        }
    }

    /// Samples `r0..r0 + N` of the unicycle. The heading turns first, each step moves along
    /// the heading the step started with (`integrateStateVelocities`); a step's length is
    /// `|v|·dt`, the first point's not walked.
    #[inline]
    fn unicycle<const N: usize>(&mut self, r0: usize) {
        let (b, t, dt, st) = (self.b, self.t, self.dt, self.state);
        let (down, up) = self.vx_window;
        let dwz = self.wz_step;
        let (s0, c0) = st.yaw.sin_cos();
        let mut vx = Lanes::<N>::at(st.speed[0]);
        let mut wz = Lanes::<N>::at(st.speed[2]);
        let mut px = [st.position.x; N];
        let mut py = [st.position.y; N];
        let mut heading = [st.yaw; N];
        let mut sin = [s0; N];
        let mut cos = [c0; N];
        let mut walked = [0.0; N];
        for k in 0..t {
            self.speeds(0, k, r0, &mut vx, |last| accel_window(last, down, up));
            self.speeds(2, k, r0, &mut wz, |last| (last - dwz, last + dwz));
            let (vx, wz) = (&vx.speed, &wz.speed);
            let mut large = false;
            for lane in 0..N {
                let turn = wz[lane] * dt;
                heading[lane] += turn;
                let step = vx[lane] * dt;
                px[lane] += step * cos[lane];
                py[lane] += step * sin[lane];
                (sin[lane], cos[lane]) = turned_small(sin[lane], cos[lane], turn);
                large |= turn.abs() >= LARGE_TURN;
                if k > 0 {
                    walked[lane] += step.abs();
                }
            }
            if large {
                // Rare: a turn the series does not cover, its sine and cosine anew.
                for lane in 0..N {
                    if (wz[lane] * dt).abs() >= LARGE_TURN {
                        (sin[lane], cos[lane]) = heading[lane].sin_cos();
                    }
                }
            }
            let at = k * b + r0;
            self.v[0][at..at + N].copy_from_slice(vx);
            self.v[2][at..at + N].copy_from_slice(wz);
            self.x[at..at + N].copy_from_slice(&px);
            self.y[at..at + N].copy_from_slice(&py);
            self.yaw[at..at + N].copy_from_slice(&heading);
        }
        self.length[r0..r0 + N].copy_from_slice(&walked);
        self.control[0][r0..r0 + N].copy_from_slice(&vx.control);
        self.control[2][r0..r0 + N].copy_from_slice(&wz.control);
    }

    /// Samples `r0..r0 + N` of the holonomic robot: each step moves by `v·dt` in the world's
    /// axes; its length is the planar speed's.
    #[inline]
    fn holonomic<const N: usize>(&mut self, r0: usize) {
        let (b, t, dt, st) = (self.b, self.t, self.dt, self.state);
        let (down, up) = self.vx_window;
        let mut vx = Lanes::<N>::at(st.speed[0]);
        let mut vy = Lanes::<N>::at(st.speed[1]);
        let mut px = [st.position.x; N];
        let mut py = [st.position.y; N];
        let mut walked = [0.0; N];
        for k in 0..t {
            self.speeds(0, k, r0, &mut vx, |last| accel_window(last, down, up));
            self.speeds(1, k, r0, &mut vy, |last| accel_window(last, down, up));
            for lane in 0..N {
                let (dx, dy) = (vx.speed[lane] * dt, vy.speed[lane] * dt);
                px[lane] += dx;
                py[lane] += dy;
                if k > 0 {
                    walked[lane] += (dx * dx + dy * dy).sqrt();
                }
            }
            let at = k * b + r0;
            self.v[0][at..at + N].copy_from_slice(&vx.speed);
            self.v[1][at..at + N].copy_from_slice(&vy.speed);
            self.x[at..at + N].copy_from_slice(&px);
            self.y[at..at + N].copy_from_slice(&py);
            self.yaw[at..at + N].fill(st.yaw);
        }
        self.length[r0..r0 + N].copy_from_slice(&walked);
        self.control[0][r0..r0 + N].copy_from_slice(&vx.control);
        self.control[1][r0..r0 + N].copy_from_slice(&vy.control);
    }
}

/// One axis of a block of samples in the rollout: the velocities the model reached, the
/// noised controls of the step before, the control cost's sums.
struct Lanes<const N: usize> {
    speed: [Real; N],
    noised: [Real; N],
    control: [Real; N],
}

impl<const N: usize> Lanes<N> {
    fn at(speed: Real) -> Self {
        Lanes { speed: [speed; N], noised: [0.0; N], control: [0.0; N] }
    }
}

/// `x.clamp(lo, hi)` as selects the compiler can vectorise (`clamp` asserts `lo <= hi`).
#[inline]
fn clamped(x: Real, lo: Real, hi: Real) -> Real {
    let x = if x < lo { lo } else { x };
    if x > hi {
        hi
    } else {
        x
    }
}

/// The turn in one model step past which [`turned_small`]'s series is not used.
const LARGE_TURN: Real = 0.6;

/// `(sin, cos)` of the heading of `(s, c)` turned by `turn`, for a turn under
/// [`LARGE_TURN`]: the rotation by its Taylor series (to `turn⁹` and `turn⁸`: an error below
/// 10⁻¹³ a step for a turn under 0.2 rad and below 10⁻⁹ under 0.6, so that a rollout's 56
/// steps stay on the unit circle without renormalising). A rollout's point costs a few
/// multiplications instead of a sine and a cosine, and no branch, so the samples vectorise.
#[inline]
fn turned_small(s: Real, c: Real, turn: Real) -> (Real, Real) {
    // Multiplications by the reciprocals: a division each would cost more than the rest.
    const S: [Real; 4] = [1.0 / 6.0, 1.0 / 20.0, 1.0 / 42.0, 1.0 / 72.0];
    const C: [Real; 4] = [1.0 / 2.0, 1.0 / 12.0, 1.0 / 30.0, 1.0 / 56.0];
    let t2 = turn * turn;
    let sin_t = turn * (1.0 - t2 * S[0] * (1.0 - t2 * S[1] * (1.0 - t2 * S[2] * (1.0 - t2 * S[3]))));
    let cos_t = 1.0 - t2 * C[0] * (1.0 - t2 * C[1] * (1.0 - t2 * C[2] * (1.0 - t2 * C[3])));
    (s * cos_t + c * sin_t, c * cos_t - s * sin_t)
}

/// [`turned_small`], or for a larger turn the sine and cosine of `heading` itself.
#[cfg(test)]
fn turned(s: Real, c: Real, turn: Real, heading: Real) -> (Real, Real) {
    if turn.abs() >= LARGE_TURN {
        heading.sin_cos()
    } else {
        turned_small(s, c, turn)
    }
}

/// The speeds reachable from `v` over one step: slowing by `down` (negative) towards zero
/// and speeding up by `up` away from it, on either side of zero (Nav2's motion model).
#[inline]
fn accel_window(v: Real, down: Real, up: Real) -> (Real, Real) {
    if v > 0.0 {
        (v + down, v + up)
    } else {
        (v - up, v - down)
    }
}

/// `exp(−(c − min)/temperature)`, normalised to sum to one.
pub fn softmax(costs: &[Real], temperature: Real, out: &mut [Real]) {
    let min = costs.iter().copied().fold(Real::INFINITY, Real::min);
    let mut sum = 0.0;
    for (w, c) in out.iter_mut().zip(costs) {
        *w = (-(c - min) / temperature).exp();
        sum += *w;
    }
    if sum > 0.0 && sum.is_finite() {
        for w in out.iter_mut() {
            *w /= sum;
        }
    } else {
        // Costs that are not numbers: fall back to the plain mean.
        let n = out.len() as Real;
        out.fill(1.0 / n);
    }
}

/// How many of a batch of `rows` samples hold their noise (`MppiConfig::held_noise_share`).
fn held_rows(share: Real, rows: usize) -> usize {
    // A share in [0, 1] of a batch of at most 100 000 rows.
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss,
        reason = "validated in [0, 1], rows bounded"
    )]
    let held = (share * rows as Real).round() as usize;
    held.min(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_acceleration_window_slows_towards_zero_and_speeds_away_from_it() {
        assert_eq!(accel_window(0.4, -0.1, 0.2), (0.30000000000000004, 0.6000000000000001));
        assert_eq!(accel_window(-0.4, -0.1, 0.2), (-0.6000000000000001, -0.30000000000000004));
        assert_eq!(accel_window(0.0, -0.1, 0.2), (-0.2, 0.1));
    }

    #[test]
    fn a_turned_heading_is_the_sine_and_cosine_of_the_sum() {
        let (mut s, mut c) = 0.3f64.sin_cos();
        let mut h = 0.3;
        for k in 0..400 {
            let turn = 0.19 * ((k as Real) * 0.37).sin();
            h += turn;
            (s, c) = turned(s, c, turn, h);
            assert!((s - h.sin()).abs() < 1e-10 && (c - h.cos()).abs() < 1e-10, "step {k}");
        }
        assert_eq!(turned(0.0, 1.0, 0.7, 0.7), 0.7f64.sin_cos());
    }

    #[test]
    fn a_softmax_favours_the_cheapest() {
        let mut w = [0.0; 3];
        softmax(&[3.0, 1.0, 2.0], 0.3, &mut w);
        assert!((w.iter().sum::<Real>() - 1.0).abs() < 1e-12);
        assert!(w[1] > w[2] && w[2] > w[0]);
        softmax(&[Real::NAN, 1.0, 2.0], 0.3, &mut w);
        assert!((w.iter().sum::<Real>() - 1.0).abs() < 1e-12);
    }
}
