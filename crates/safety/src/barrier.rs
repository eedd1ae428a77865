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

/// The robot relative to one obstacle: `Δp`, `d`, the direction `n` from the obstacle,
/// `Δv` and its radial part `v_n`.
struct Approach {
    dp: Vec2,
    d: Real,
    n: Vec2,
    dv: Vec2,
    v_n: Real,
}

impl Approach {
    /// `None` when the robot is on the obstacle's centre (no direction).
    #[inline]
    fn new(p: Vec2, v: Vec2, o: &ObstacleState, sign: Real) -> Option<Approach> {
        let dp = p - o.position;
        let d = dp.norm();
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let n = dp / d;
        // `sign` is 1; the tests plant a defect with −1: the relative velocity read the wrong
        // way round, so that an approaching obstacle looks like a receding one.
        let dv = sign * (v - o.velocity);
        Some(Approach { dp, d, n, dv, v_n: n.dot(&dv) })
    }
}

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
    let Approach { d, n, dv, v_n, .. } = Approach::new(p, v, o, sign)?;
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

/// The braking barrier's condition one step ahead. With the acceleration `a` held over the
/// step of length `dt`, the relative position at the step's end is `q + ½ a dt²`, `q = Δp +
/// Δv dt`; the filter projects on the direction `m = q/|q|` the next sample will see (so that
/// motion past the obstacle counts, as the continuous condition's `(|Δv|² − v_n²)/d` does):
/// the gap and radial speed then move to `s' = |q| − D + ½ a_m dt²` and `v' = mᵀΔv + a_m dt`
/// (`a_m = mᵀa`), and the filter asks `h' = √(2 b s') + v' ≥ (1 − γ dt) h` with `s' ≥ 0`.
/// A projection is a lower bound of the distance (`|x| ≥ mᵀx`), and `h'` grows with `a_m`, so
/// the condition is exactly a half-plane `a_m ≥ a*`, found in closed form: with `u = v'`,
/// `s' = |q| − D + ½ (u − mᵀΔv) dt`, and below `u = c = (1 − γ dt) h` the condition squares
/// to `u² − (2c + b dt) u + c² − 2b (|q| − D) + b mᵀΔv dt ≤ 0`, whose smaller root is the
/// least `u` (or `s' ≥ 0` binds first). `decay` is `γ dt`. Inside the safety distance the
/// barrier is `h = v_n`, and the condition `v_n' ≥ (1 − γ dt) v_n`.
///
/// Unlike the continuous condition, it cannot be met by an acceleration that is only good
/// for an instant: near `s = 0` the square root's slope is unbounded, and `ḣ ≥ −γ h` there
/// lets a held push carry the robot a step past the braking curve.
#[allow(clippy::too_many_arguments)] // The geometry, the limits, the gain and the step, each used once.
#[inline]
#[must_use]
pub fn one_step(
    p: Vec2,
    v: Vec2,
    o: &ObstacleState,
    safety_distance: Real,
    braking: Real,
    decay: Real,
    dt: Real,
    sign: Real,
) -> Option<(Real, HalfPlane)> {
    let Approach { dp, d, n, dv, v_n } = Approach::new(p, v, o, sign)?;
    let s = d - safety_distance;
    if s <= 0.0 {
        return Some((v_n, HalfPlane { normal: n, bound: -decay * v_n / dt }));
    }
    let h = (2.0 * braking * s).sqrt() + v_n;
    let q = dp + dv * dt;
    let reach = q.norm();
    // Landing on the centre: no direction at the step's end; today's is as good a bound.
    let m = if reach > 1e-12 * d { q / reach } else { n };
    let (gap, v_m) = (m.dot(&q) - safety_distance, m.dot(&dv));
    let target = (1.0 - decay) * h;
    let stays_out = v_m - 2.0 * gap / dt;
    let least = if stays_out >= target {
        stays_out
    } else {
        // f(u) = √(2b s'(u)) + u rises from `stays_out` below the target to at least the
        // target at u = target, so the root lies between and the discriminant is not negative.
        let bdt = braking * dt;
        let discriminant = 4.0 * target * bdt + bdt * bdt + 8.0 * braking * gap - 4.0 * braking * v_m * dt;
        0.5 * ((2.0 * target + bdt) - discriminant.max(0.0).sqrt())
    };
    Some((h, HalfPlane { normal: m, bound: (least - v_m) / dt }))
}

/// The collision-cone barrier (Tayal et al., *Control barrier functions in dynamic UAVs for
/// kinematic obstacle avoidance: a collision cone approach*, ACC 2024): with the cone of
/// half-angle `φ`, `cos φ = √(d² − D²)/d`,
///
/// `h = ΔpᵀΔv + d |Δv| cos φ = ΔpᵀΔv + √(d² − D²) |Δv|`
///
/// is non-negative exactly when the relative velocity points outside the cone: at constant
/// velocities the robot misses the obstacle, whatever their speeds. The robot can dodge an
/// obstacle faster than itself, which braking cannot. Its derivative is affine in `a` with
/// coefficient `c = Δp + √(d² − D²) Δv/|Δv|`; the half-plane is `cᵀa ≥ −γh − |Δv|² −
/// ΔpᵀΔv |Δv|/√(d² − D²)`, scaled to a unit normal. Obstacles whose closest approach lies more
/// than `horizon` seconds ahead, or behind, give no constraint. Inside the safety distance it
/// falls back to the braking barrier's `h = v_n`.
#[allow(clippy::too_many_arguments)] // The geometry, the limits and the two gains, each used once.
#[inline]
#[must_use]
pub fn cone_constraint(
    p: Vec2,
    v: Vec2,
    o: &ObstacleState,
    safety_distance: Real,
    braking: Real,
    gamma: Real,
    horizon: Real,
    sign: Real,
) -> Option<(Real, HalfPlane)> {
    let dp = p - o.position;
    let d = dp.norm();
    let dv = sign * (v - o.velocity);
    let speed = dv.norm();
    let inside = d * d - safety_distance * safety_distance;
    if inside <= 0.0 || speed < 1e-9 || !d.is_finite() {
        return constraint(p, v, o, safety_distance, braking, gamma, sign);
    }
    // Time of the closest approach at constant velocities.
    let t_closest = -dp.dot(&dv) / (speed * speed);
    if !(0.0..=horizon).contains(&t_closest) {
        return Some((Real::INFINITY, HalfPlane { normal: Vec2::new(1.0, 0.0), bound: Real::NEG_INFINITY }));
    }
    let root = inside.sqrt();
    let h = dp.dot(&dv) + root * speed;
    let c = dp + dv * (root / speed);
    let norm = c.norm();
    if norm <= 0.0 {
        return None;
    }
    let rest = -gamma * h - speed * speed - dp.dot(&dv) * speed / root;
    Some((h, HalfPlane { normal: c / norm, bound: rest / norm }))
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
    fn the_cone_half_plane_is_its_barrier_condition_by_finite_differences() {
        let o = obstacle(2.0, 1.0, -1.5, 0.3);
        let (p, v) = (vec2(0.0, 0.2), vec2(0.5, 1.1));
        let cone = |p: Vec2, v: Vec2, o: &ObstacleState| cone_constraint(p, v, o, 0.6, 5.0, 4.0, 10.0, 1.0).unwrap();
        let (h, plane) = cone(p, v, &o);
        assert!(h < 0.0, "heading into the cone: h {h}");
        // The ratio is the same |c| for every a: check two.
        let ratio = |a: Vec2| {
            let e = 1e-6;
            let moved = ObstacleState { position: o.position + o.velocity * e, ..o };
            let h1 = cone(p + v * e + a * (0.5 * e * e), v + a * e, &moved).0;
            ((h1 - h) / e + 4.0 * h) / plane.slack(a)
        };
        // (ḣ + γh) is |c| times the unit half-plane's slack, for any a.
        let r = ratio(vec2(1.0, 2.0));
        assert!(r > 0.0, "{r}");
        for a in [vec2(0.0, 0.0), vec2(-3.0, 0.5), vec2(2.0, -4.0)] {
            assert!((ratio(a) - r).abs() < 1e-3 * r, "a {a:?}: {} vs {r}", ratio(a));
        }
        // Receding, or meeting beyond the horizon: no constraint.
        let behind = obstacle(-2.0, 0.0, -1.0, 0.0);
        assert!(slack_everywhere(&cone(vec2(0.0, 0.0), vec2(1.0, 0.0), &behind).1, 5.0));
    }

    /// The one-step barrier along the half-plane's normal `m`, from the step's own formulas:
    /// the projected gap and radial speed after one step of acceleration `a`.
    fn h_after(p: Vec2, v: Vec2, o: &ObstacleState, m: Vec2, a: Vec2, b: Real, dt: Real) -> Option<Real> {
        let end = p + v * dt + a * (0.5 * dt * dt) - (o.position + o.velocity * dt);
        let s1 = m.dot(&end) - 0.6;
        (s1 >= 0.0).then(|| (2.0 * b * s1).sqrt() + m.dot(&(v + a * dt - o.velocity)))
    }

    #[test]
    fn the_one_step_bound_is_the_least_radial_acceleration_that_keeps_the_barrier() {
        let (b, decay, dt) = (4.0, 0.25, 1.0 / 32.0);
        let cases = [
            (vec2(1.2, 0.0), vec2(0.0, 0.0), vec2(3.0, 0.4)),    // closing fast, far
            (vec2(0.62, 0.0), vec2(0.0, 0.0), vec2(0.7, 0.0)),   // closing, near the distance
            (vec2(0.605, 0.0), vec2(0.0, 0.0), vec2(-0.3, 1.0)), // receding at 5 mm: s' binds
            (vec2(1.0, 1.0), vec2(-0.5, 0.3), vec2(0.2, 0.9)),   // a moving obstacle
        ];
        for (o_pos, o_vel, v) in cases {
            let o = ObstacleState { position: o_pos, velocity: o_vel, radius: 0.5 };
            let p = vec2(0.0, 0.0);
            let (h, plane) = one_step(p, v, &o, 0.6, b, decay, dt, 1.0).unwrap();
            let n = (p - o.position).normalize();
            let (s, v_n) = ((p - o.position).norm() - 0.6, n.dot(&(v - o.velocity)));
            assert!((h - ((2.0 * b * s).sqrt() + v_n)).abs() < 1e-12);
            let target = (1.0 - decay) * h;
            // On the bound's line (any tangential part) the condition holds, with equality
            // unless s' ≥ 0 binds; a little below it, it fails.
            let m = plane.normal;
            for t in [0.0, 1.5, -2.0] {
                let a = m * plane.bound + vec2(-m.y, m.x) * t;
                let at = h_after(p, v, &o, m, a, b, dt).expect("s' ≥ 0 at the bound");
                assert!(at >= target - 1e-9, "{o_pos:?}: h' {at} below {target}");
                let below = h_after(p, v, &o, m, a - m * 1e-3, b, dt);
                assert!(below.is_none_or(|h1| h1 < target), "{o_pos:?}: holds below the bound");
            }
        }
    }

    #[test]
    fn on_the_braking_curve_the_one_step_condition_asks_for_the_braking_itself() {
        // h = 0: braking at b keeps h = 0 over the step exactly, so the bound is b.
        let (b, dt) = (4.0, 1.0 / 32.0);
        let s: Real = 0.3;
        let o = ObstacleState { position: vec2(s + 0.6, 0.0), velocity: vec2(0.0, 0.0), radius: 0.5 };
        let v = vec2((2.0 * b * s).sqrt(), 0.0);
        let (h, plane) = one_step(vec2(0.0, 0.0), v, &o, 0.6, b, 0.25, dt, 1.0).unwrap();
        assert!(h.abs() < 1e-12);
        assert!((plane.bound - b).abs() < 1e-9, "bound {}", plane.bound);
        // The continuous condition agrees here.
        let (_, cont) = constraint(vec2(0.0, 0.0), v, &o, 0.6, b, 8.0, 1.0).unwrap();
        assert!((cont.bound - b).abs() < 1e-9);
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
