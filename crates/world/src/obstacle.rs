//! Circular obstacles and the moving target.

use serde::{Deserialize, Serialize};

use crate::math::{Real, Vec2};

/// Where an obstacle is and how fast it moves, at one instant. This is what a planner sees.
///
/// Kept small and flat (five reals) so that the per-step loops over obstacles stream through
/// memory.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObstacleState {
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius: Real,
}

/// How an obstacle moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// Straight line at constant velocity (zero for a static obstacle). Positions advance by
    /// `v·dt` each step, as the report's `Movement` does.
    ConstantVelocity { velocity: [Real; 2] },
    /// A looping keyframed trajectory (DynaBARN's animated cylinders): `keys` are
    /// `[t, x, y]` with `t` rising from 0 to at most `period`; the position follows a
    /// Catmull-Rom spline through them in time and the velocity is its derivative. At the end
    /// of a period the obstacle starts again from the first keyframe (it may jump).
    /// `phase`, s (default 0), is how far into its loop the obstacle is at `t = 0`: a run
    /// that starts later on the same animation (a benchmark trial) sees it at `t + phase`.
    Keyframes {
        period: Real,
        keys: Vec<[Real; 3]>,
        #[serde(default, skip_serializing_if = "is_zero")]
        phase: Real,
    },
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if passes a reference
fn is_zero(x: &Real) -> bool {
    *x == 0.0
}

/// Catmull-Rom interpolation of keyframes in time: position and velocity at `t`.
///
/// Tangents are the finite differences of the neighbouring keyframes over their time span
/// (one-sided at the ends); each segment is a cubic Hermite curve.
#[must_use]
pub fn keyframe_state(keys: &[[Real; 3]], period: Real, t: Real) -> (Vec2, Vec2) {
    let n = keys.len();
    let at = |i: usize| Vec2::new(keys[i][1], keys[i][2]);
    if n == 1 {
        return (at(0), Vec2::zeros());
    }
    let t = if period > 0.0 { t.rem_euclid(period) } else { t };
    // The segment [t_i, t_{i+1}] holding t (the last one beyond the last keyframe).
    let i = match keys.iter().position(|k| k[0] > t) {
        Some(0) => 0,
        Some(j) => j - 1,
        None => n - 2,
    }
    .min(n - 2);
    let tangent = |j: usize| -> Vec2 {
        let (a, b) = if j == 0 {
            (0, 1)
        } else if j == n - 1 {
            (n - 2, n - 1)
        } else {
            (j - 1, j + 1)
        };
        let span = keys[b][0] - keys[a][0];
        if span > 0.0 {
            (at(b) - at(a)) / span
        } else {
            Vec2::zeros()
        }
    };
    let span = keys[i + 1][0] - keys[i][0];
    if span <= 0.0 {
        return (at(i + 1), Vec2::zeros());
    }
    let s = ((t - keys[i][0]) / span).clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    let (p0, p1, m0, m1) = (at(i), at(i + 1), tangent(i) * span, tangent(i + 1) * span);
    let position =
        p0 * (2.0 * s3 - 3.0 * s2 + 1.0) + m0 * (s3 - 2.0 * s2 + s) + p1 * (-2.0 * s3 + 3.0 * s2) + m1 * (s3 - s2);
    let velocity = (p0 * (6.0 * s2 - 6.0 * s)
        + m0 * (3.0 * s2 - 4.0 * s + 1.0)
        + p1 * (-6.0 * s2 + 6.0 * s)
        + m1 * (3.0 * s2 - 2.0 * s))
        / span;
    (position, velocity)
}

impl Default for Motion {
    fn default() -> Self {
        Motion::ConstantVelocity { velocity: [0.0, 0.0] }
    }
}

/// A circular obstacle as a scenario file gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Centre at `t = 0`, m.
    pub centre: [Real; 2],
    /// Radius, m.
    pub radius: Real,
    /// Default: static.
    #[serde(default)]
    pub motion: Motion,
}

impl ObstacleSpec {
    /// A static obstacle.
    #[must_use]
    pub fn fixed(x: Real, y: Real, radius: Real) -> Self {
        ObstacleSpec { centre: [x, y], radius, motion: Motion::default() }
    }

    /// An obstacle moving at constant velocity.
    #[must_use]
    pub fn moving(x: Real, y: Real, vx: Real, vy: Real, radius: Real) -> Self {
        ObstacleSpec { centre: [x, y], radius, motion: Motion::ConstantVelocity { velocity: [vx, vy] } }
    }

    /// A keyframed obstacle; its `centre` is its position at `t = 0`.
    #[must_use]
    pub fn keyframed(period: Real, keys: Vec<[Real; 3]>, radius: Real) -> Self {
        let (p, _) = keyframe_state(&keys, period, 0.0);
        ObstacleSpec { centre: [p.x, p.y], radius, motion: Motion::Keyframes { period, keys, phase: 0.0 } }
    }

    /// The same obstacle `phase` seconds further into its loop at `t = 0` (a keyframed one;
    /// any other is returned as it is): its `centre` moves with it.
    #[must_use]
    pub fn with_phase(mut self, shift: Real) -> Self {
        if let Motion::Keyframes { period, keys, phase } = &mut self.motion {
            *phase = (*phase + shift).rem_euclid(*period);
            let (p, _) = keyframe_state(keys, *period, *phase);
            self.centre = [p.x, p.y];
        }
        self
    }

    /// The state at `t = 0`.
    #[must_use]
    pub fn initial_state(&self) -> ObstacleState {
        match &self.motion {
            Motion::ConstantVelocity { velocity } => ObstacleState {
                position: Vec2::from(self.centre),
                velocity: Vec2::from(*velocity),
                radius: self.radius,
            },
            Motion::Keyframes { period, keys, phase } => {
                let (position, velocity) = keyframe_state(keys, *period, *phase);
                ObstacleState { position, velocity, radius: self.radius }
            }
        }
    }

    /// Advances `state` by one step of `dt`, to time `t` (the simulator calls this after the
    /// robot moved). Returns `false` when the motion over the step was not continuous (a
    /// keyframed obstacle starting its loop again), so that it is not swept.
    #[inline]
    pub fn advance(&self, state: &mut ObstacleState, dt: Real, t: Real) -> bool {
        match &self.motion {
            Motion::ConstantVelocity { .. } => {
                state.position += state.velocity * dt;
                true
            }
            Motion::Keyframes { period, keys, phase } => {
                let t = t + phase;
                let (position, velocity) = keyframe_state(keys, *period, t);
                state.position = position;
                state.velocity = velocity;
                *period <= 0.0 || (t - dt).div_euclid(*period) == t.div_euclid(*period)
            }
        }
    }

    /// Whether the motion is well formed: finite numbers, and for keyframes a positive period
    /// and at least one keyframe, with times rising within the period. The error says what.
    pub(crate) fn check_motion(&self) -> Result<(), String> {
        match &self.motion {
            Motion::ConstantVelocity { velocity } => {
                if velocity.iter().all(|c| c.is_finite()) {
                    Ok(())
                } else {
                    Err("must hold finite numbers".into())
                }
            }
            Motion::Keyframes { period, keys, phase } => {
                if !(period.is_finite() && *period > 0.0) {
                    return Err(format!("period must be positive, got {period}"));
                }
                if !(phase.is_finite() && (0.0..*period).contains(phase)) {
                    return Err(format!("phase must lie in [0, period), got {phase}"));
                }
                if keys.is_empty() {
                    return Err("needs at least one keyframe".into());
                }
                if keys.iter().flatten().any(|x| !x.is_finite()) {
                    return Err("keyframes must hold finite numbers".into());
                }
                if keys.windows(2).any(|w| w[1][0] < w[0][0]) || keys[0][0] < 0.0 || keys[keys.len() - 1][0] > *period {
                    return Err("keyframe times must rise from 0 to at most the period".into());
                }
                Ok(())
            }
        }
    }
}

/// Target position and velocity at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TargetState {
    pub position: Vec2,
    pub velocity: Vec2,
}

/// The target as a scenario file gives it: it moves at constant velocity (report section 7.7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    pub position: [Real; 2],
    #[serde(default)]
    pub velocity: [Real; 2],
}

impl TargetSpec {
    #[must_use]
    pub fn initial_state(&self) -> TargetState {
        TargetState { position: Vec2::from(self.position), velocity: Vec2::from(self.velocity) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KEYS: [[Real; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [3.0, 1.0, 2.0], [4.0, -1.0, 2.0]];

    #[test]
    fn the_spline_passes_through_its_keyframes() {
        for k in &KEYS[..3] {
            let (p, _) = keyframe_state(&KEYS, 5.0, k[0]);
            assert!((p - Vec2::new(k[1], k[2])).norm() < 1e-12, "{k:?}: {p:?}");
        }
        let (p, _) = keyframe_state(&KEYS, 5.0, 4.0);
        assert!((p - Vec2::new(-1.0, 2.0)).norm() < 1e-12);
    }

    #[test]
    fn the_velocity_is_the_derivative_of_the_position() {
        let h = 1e-6;
        for i in 1..80 {
            let t = i as Real * 0.05;
            let (_, v) = keyframe_state(&KEYS, 5.0, t);
            let fd = (keyframe_state(&KEYS, 5.0, t + h).0 - keyframe_state(&KEYS, 5.0, t - h).0) / (2.0 * h);
            assert!((v - fd).norm() < 1e-5, "t = {t}: {v:?} vs {fd:?}");
        }
        // Continuous through a keyframe (C¹ spline).
        let (_, a) = keyframe_state(&KEYS, 5.0, 1.0 - 1e-9);
        let (_, b) = keyframe_state(&KEYS, 5.0, 1.0 + 1e-9);
        assert!((a - b).norm() < 1e-6);
    }

    #[test]
    fn the_trajectory_loops_and_advance_reports_the_jump() {
        let spec = ObstacleSpec::keyframed(5.0, KEYS.to_vec(), 0.5);
        let (p, _) = keyframe_state(&KEYS, 5.0, 6.5);
        let (q, _) = keyframe_state(&KEYS, 5.0, 1.5);
        assert_eq!(p, q);
        let mut state = spec.initial_state();
        assert!(spec.advance(&mut state, 0.25, 4.9));
        assert!(!spec.advance(&mut state, 0.25, 5.1), "crossing the period is a jump");
        assert!(spec.check_motion().is_ok());
        let bad =
            ObstacleSpec { motion: Motion::Keyframes { period: 1.0, keys: KEYS.to_vec(), phase: 0.0 }, ..spec.clone() };
        assert!(bad.check_motion().is_err());
    }

    /// A trial's phase: the obstacle starts `phase` into its loop and then moves as the
    /// unshifted one does `phase` later, jumps included.
    #[test]
    fn a_phase_is_a_later_start_on_the_same_loop() {
        let plain = ObstacleSpec::keyframed(5.0, KEYS.to_vec(), 0.5);
        let shifted = plain.clone().with_phase(6.25);
        assert_eq!(shifted.motion, Motion::Keyframes { period: 5.0, keys: KEYS.to_vec(), phase: 1.25 });
        assert!(shifted.check_motion().is_ok());
        let (mut a, mut b) = (plain.initial_state(), shifted.initial_state());
        assert_eq!(Vec2::from(shifted.centre), b.position);
        let dt = 0.25;
        // Bring the unshifted one to t = 1.25.
        for k in 1..=5 {
            plain.advance(&mut a, dt, k as Real * dt);
        }
        assert_eq!(a, b);
        for k in 1..40 {
            let ja = plain.advance(&mut a, dt, 1.25 + k as Real * dt);
            let jb = shifted.advance(&mut b, dt, k as Real * dt);
            assert_eq!((a, ja), (b, jb), "step {k}");
        }
        let out_of_range =
            ObstacleSpec { motion: Motion::Keyframes { period: 5.0, keys: KEYS.to_vec(), phase: 5.0 }, ..plain };
        assert_eq!(out_of_range.check_motion().unwrap_err(), "phase must lie in [0, period), got 5");
        // Unshifted, the file reads and writes as before.
        let json = serde_json::to_string(&ObstacleSpec::keyframed(5.0, vec![[0.0, 1.0, 2.0]], 0.5)).unwrap();
        assert!(!json.contains("phase"), "{json}");
    }
}
