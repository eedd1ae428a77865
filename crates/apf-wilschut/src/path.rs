//! Repulsion from the path a moving obstacle is about to sweep (corrected profile, beyond
//! the report).
//!
//! Ge & Cui's repulsion reacts to an obstacle once the robot's braking distance reaches it.
//! Against an obstacle four times faster than the robot that is too late: braking against
//! the relative velocity means running ahead of it along its own track, and it catches up.
//! What saves the robot is leaving the strip the obstacle will sweep in the next seconds,
//! sideways, before it arrives. This term is a potential on that strip:
//!
//! ```text
//! U_path = η_path · ρ_t^k · ω(τ) · φ(ℓ)      (this module: η_path · ω · φ; `ρ_t^k` is applied by the caller)
//! τ = (p − p_i)·û_i              how far ahead of the obstacle the robot is, along its motion
//! ℓ = (p − p_i)·û_i⊥             how far beside its track
//! ω(τ) = S((τ + b)/b)  on −b < τ < 0,   1 − S(τ/L)  on 0 ≤ τ < L,   0 elsewhere
//! φ(ℓ) = (1 − |ℓ|/W)²  for |ℓ| < W,     0 elsewhere
//! S(x) = x²(3 − 2x),   L = |v_i| · horizon,   b = ρ_R,i,   W = ρ_R,i + width
//! ```
//!
//! `ω` and `φ` are C¹, so the force `−∇_p U_path` is continuous except on the track's centre
//! line, where `φ` has its peak and the push picks the left side of the motion (any fixed
//! choice would do; this one is deterministic). The term depends on the robot's position
//! only, so its velocity gradient is zero. Obstacles slower than `min_speed` (and
//! ghosts, which do not move) sweep no path.

use crate::config::WilschutConfig;
use world::math::perp_ccw;
use world::{Real, Vec2};

/// The sweep of one obstacle at one instant.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SweptPath {
    pub position: Vec2,
    pub velocity: Vec2,
    /// Combined radius `ρ_R` of the obstacle and the robot.
    pub reach: Real,
}

/// The constants of the term.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PathShape {
    pub eta: Real,
    pub horizon: Real,
    pub width: Real,
    pub min_speed: Real,
}

fn smoothstep(x: Real) -> (Real, Real) {
    (x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x))
}

impl PathShape {
    /// The term's constants, when the option is on.
    #[inline]
    pub(crate) fn of(cfg: &WilschutConfig) -> Option<PathShape> {
        cfg.swept_path.map(|p| PathShape { eta: p.eta, horizon: p.horizon, width: p.width, min_speed: p.min_speed })
    }

    /// `(U_path, −∇_p U_path)` of one obstacle at robot position `p`; `None` outside its
    /// strip, where both are zero.
    #[inline]
    pub(crate) fn evaluate(&self, path: &SweptPath, p: Vec2) -> Option<(Real, Vec2)> {
        let speed = path.velocity.norm();
        if speed < self.min_speed || speed == 0.0 {
            return None;
        }
        let along = path.velocity / speed;
        let beside = perp_ccw(along);
        let r = p - path.position;
        let tau = r.dot(&along);
        let ell = r.dot(&beside);
        let length = speed * self.horizon;
        let back = path.reach;
        let width = path.reach + self.width;
        let offset = ell.abs();
        if offset >= width || tau <= -back || tau >= length {
            return None;
        }
        let (omega, d_omega) = if tau < 0.0 {
            let (s, ds) = smoothstep((tau + back) / back);
            (s, ds / back)
        } else {
            let (s, ds) = smoothstep(tau / length);
            (1.0 - s, -ds / length)
        };
        let gap = 1.0 - offset / width;
        let phi = gap * gap;
        let side = if ell < 0.0 { -1.0 } else { 1.0 };
        let d_phi = -2.0 * gap / width * side;
        let value = self.eta * omega * phi;
        let gradient = self.eta * (d_omega * phi * along + omega * d_phi * beside);
        Some((value, -gradient))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use world::math::vec2;

    const SHAPE: PathShape = PathShape { eta: 2.0, horizon: 3.0, width: 1.0, min_speed: 0.1 };

    fn heading_east() -> SweptPath {
        SweptPath { position: vec2(0.0, 0.0), velocity: vec2(2.0, 0.0), reach: 0.5 }
    }

    #[test]
    fn the_push_is_sideways_ahead_of_the_obstacle_and_nil_outside_its_strip() {
        let path = heading_east();
        // 2 m ahead (τ/L = 1/3), 0.3 m to the left of the track.
        let (u, f) = SHAPE.evaluate(&path, vec2(2.0, 0.3)).unwrap();
        let omega = 1.0 - (1.0f64 / 9.0) * (3.0 - 2.0 / 3.0);
        let gap = 1.0 - 0.3 / 1.5;
        assert!((u - 2.0 * omega * gap * gap).abs() < 1e-12);
        assert!(f.y > 0.0, "pushed further left: {f:?}");
        assert!(f.x > 0.0 && f.x < f.y, "the along-track part is smaller: {f:?}");
        // Mirror image on the right.
        let (_, g) = SHAPE.evaluate(&path, vec2(2.0, -0.3)).unwrap();
        assert!((g.y + f.y).abs() < 1e-12 && (g.x - f.x).abs() < 1e-12);
        // Beyond the horizon, behind the obstacle, outside the strip, or a slow obstacle.
        for p in [vec2(6.01, 0.0), vec2(-0.51, 0.0), vec2(2.0, 1.51)] {
            assert_eq!(SHAPE.evaluate(&path, p), None, "at {p:?}");
        }
        let slow = SweptPath { velocity: vec2(0.05, 0.0), ..path };
        assert_eq!(SHAPE.evaluate(&slow, vec2(0.5, 0.0)), None);
    }

    #[test]
    fn the_force_is_the_negative_gradient_off_the_centre_line() {
        let path = SweptPath { position: vec2(1.0, -2.0), velocity: vec2(-0.7, 1.1), reach: 0.6 };
        let h = 1e-6;
        let mut checked = 0;
        for i in 0..400 {
            let p = vec2(-3.0 + 0.013 * f64::from(i), -2.5 + 0.011 * f64::from(i * 7 % 400));
            let (_, f) = SHAPE.evaluate(&path, p).unwrap_or_default();
            let u = |q: Vec2| SHAPE.evaluate(&path, q).map_or(0.0, |e| e.0);
            let g = vec2(
                (u(p + vec2(h, 0.0)) - u(p - vec2(h, 0.0))) / (2.0 * h),
                (u(p + vec2(0.0, h)) - u(p - vec2(0.0, h))) / (2.0 * h),
            );
            let ell = (p - path.position).dot(&perp_ccw(path.velocity.normalize()));
            if ell.abs() < 1e-3 {
                continue;
            }
            assert!((f + g).norm() < 1e-6 * (1.0 + f.norm()), "at {p:?}: force {f:?}, gradient {g:?}");
            if f != Vec2::zeros() {
                checked += 1;
            }
        }
        assert!(checked > 50, "only {checked} points with a force");
    }
}
