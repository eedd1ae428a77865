//! The braking-distance barrier of one obstacle and the half-plane of accelerations that
//! keep it (`equations` in the crate README).
//!
//! With `Δp = p − pᵢ`, `d = |Δp|`, `n = Δp/d`, `Δv = v − vᵢ`, `v_n = nᵀΔv` (negative when
//! closing) and the gap `s = d − Dᵢ` to the safety distance `Dᵢ = Rᵢ + r + δ`:
//!
//! `h = √(2 a_max s) + v_n`
//!
//! is non-negative exactly when braking at `a_max` straight away from the obstacle stops the
//! approach before the gap closes (Wang, Ames & Egerstedt 2017, eq. 9, for an obstacle that
//! does not brake). For an obstacle at constant velocity,
//!
//! `ḣ = a_max v_n / √(2 a_max s) + (|Δv|² − v_n²)/d + nᵀa`,
//!
//! affine in the robot's acceleration `a`, and the condition `ḣ ≥ −γ h` is the half-plane
//! `nᵀa ≥ −γ h − a_max v_n/√(2 a_max s) − (|Δv|² − v_n²)/d`. Inside the safety distance
//! (`s ≤ 0`) the barrier is the radial speed `h = v_n`: the robot must stop closing.

use world::{ObstacleState, Real, Vec2};

use crate::qp::HalfPlane;

/// The barrier's value and its half-plane, or `None` when the robot is on the obstacle's
/// centre (no direction). `braking` is the deceleration the barrier counts on.
#[inline]
#[must_use]
pub fn constraint(
    p: Vec2,
    v: Vec2,
    o: &ObstacleState,
    safety_distance: Real,
    braking: Real,
    gamma: Real,
    sign: Real,
) -> Option<(Real, HalfPlane)> {
    let dp = p - o.position;
    let d = dp.norm();
    if d <= 0.0 || !d.is_finite() {
        return None;
    }
    let n = dp / d;
    // `sign` is 1; the tests plant a defect with −1: the relative velocity read the wrong way
    // round, so that an approaching obstacle looks like a receding one.
    let dv = sign * (v - o.velocity);
    let v_n = n.dot(&dv);
    let turning = ((dv.norm_squared() - v_n * v_n) / d).max(0.0);
    let s = d - safety_distance;
    let (h, bound) = if s > 0.0 {
        let root = (2.0 * braking * s).sqrt();
        let h = root + v_n;
        (h, -gamma * h - braking * v_n / root - turning)
    } else {
        (v_n, -gamma * v_n - turning)
    };
    Some((h, HalfPlane { normal: n, bound }))
}

/// The half-plane holds for every acceleration of the disc `|a| ≤ r`: the obstacle cannot
/// matter this step.
#[inline]
#[must_use]
pub fn slack_everywhere(h: &HalfPlane, r: Real) -> bool {
    h.bound <= -r
}

#[cfg(test)]
mod tests {
    use super::*;
    use world::math::vec2;

    fn obstacle(x: Real, y: Real, vx: Real, vy: Real) -> ObstacleState {
        ObstacleState { position: vec2(x, y), velocity: vec2(vx, vy), radius: 0.5 }
    }

    fn h_at(p: Vec2, v: Vec2, o: &ObstacleState) -> Real {
        constraint(p, v, o, 0.6, 5.0, 4.0, 1.0).unwrap().0
    }

    #[test]
    fn the_half_plane_is_the_barrier_condition_by_finite_differences() {
        // ḣ along the motion (p += v dt + ½ a dt², v += a dt, obstacle at constant velocity)
        // equals the affine form nᵀa + (the rest), for any a.
        let o = obstacle(2.0, 1.0, -0.5, 0.3);
        let (p, v) = (vec2(0.0, 0.2), vec2(1.5, 0.4));
        let (h, plane) = constraint(p, v, &o, 0.6, 5.0, 4.0, 1.0).unwrap();
        for a in [vec2(0.0, 0.0), vec2(3.0, -1.0), vec2(-2.0, 4.0)] {
            let e = 1e-6;
            let moved = ObstacleState { position: o.position + o.velocity * e, ..o };
            let h1 = h_at(p + v * e + a * (0.5 * e * e), v + a * e, &moved);
            let h_dot = (h1 - h) / e;
            // The half-plane's slack is ḣ + γh.
            let slack = plane.slack(a);
            assert!((slack - (h_dot + 4.0 * h)).abs() < 1e-4, "a {a:?}: slack {slack} vs ḣ+γh {}", h_dot + 4.0 * h);
        }
    }

    #[test]
    fn a_far_obstacle_cannot_matter_a_near_closing_one_does() {
        let far = obstacle(10.0, 0.0, 0.0, 0.0);
        let (_, plane) = constraint(vec2(0.0, 0.0), vec2(1.0, 0.0), &far, 0.6, 5.0, 4.0, 1.0).unwrap();
        assert!(slack_everywhere(&plane, 5.0));
        let near = obstacle(1.5, 0.0, -1.0, 0.0);
        let (h, plane) = constraint(vec2(0.0, 0.0), vec2(3.0, 0.0), &near, 0.6, 5.0, 4.0, 1.0).unwrap();
        assert!(h < 0.0, "closing at 4 m/s with 0.9 m to go cannot stop: h {h}");
        assert!(!slack_everywhere(&plane, 5.0));
        // The half-plane asks for braking: away from the obstacle (−x).
        assert!(plane.normal.x < 0.0);
    }
}
