//! The four-case velocity change of report section 3.2, Figure 3.4 (`equations.md` 3.6).
//!
//! Given the current velocity `v`, the Newton direction `N̂`, the largest change per step
//! `Δv_max = a_max·dt` (eq. 21) and the speed cap (eq. 22), pick the change `Δv`:
//!
//! - **A**, decelerate: `N̂` points more than 90° away from `v`: brake at full rate along `−v̂`;
//! - **A'**, over the cap but no need to turn: the smallest change back to the cap along `N̂`;
//! - **B**, no intersection: `N̂`'s line is out of reach this step: move towards it at full
//!   rate, perpendicular to it;
//! - **C**, intersection: the largest speed along `N̂` the step allows;
//! - **D**, C would exceed the cap: the cap along `N̂` (or the nearest reachable speed along it).

use world::{Real, Vec2};

/// Which case of Figure 3.4 was taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VelocityCase {
    Decelerate,
    OverCap,
    NoIntersection,
    Intersection,
    AtCap,
}

/// `x` shortened to length `max` if longer.
fn clip(x: Vec2, max: Real) -> Vec2 {
    let n = x.norm();
    if n > max {
        x * (max / n)
    } else {
        x
    }
}

/// The velocity change for one step. `direction` must be a unit vector.
#[must_use]
pub fn velocity_change(v: Vec2, direction: Vec2, dv_max: Real, v_cap: Real) -> (Vec2, VelocityCase) {
    let speed = v.norm();
    let s = v.dot(&direction);
    if s < 0.0 {
        return (-(dv_max.min(speed)) * (v / speed), VelocityCase::Decelerate);
    }
    if speed > v_cap {
        return (clip(v_cap * direction - v, dv_max), VelocityCase::OverCap);
    }
    let v_perp = v - s * direction;
    let h = v_perp.norm();
    if h > dv_max {
        return (-dv_max * (v_perp / h), VelocityCase::NoIntersection);
    }
    let reach = (dv_max * dv_max - h * h).sqrt();
    let (s_plus, s_minus) = (s + reach, s - reach);
    if s_plus <= v_cap {
        return (s_plus * direction - v, VelocityCase::Intersection);
    }
    let s_new = if s_minus <= v_cap { v_cap } else { s_minus };
    (s_new * direction - v, VelocityCase::AtCap)
}

#[cfg(test)]
mod tests {
    use super::*;
    use world::math::vec2;

    const DV: Real = 5.0 / 32.0;

    fn check(v: Vec2, n: Vec2, cap: Real, expect: VelocityCase) -> Vec2 {
        let (dv, case) = velocity_change(v, n, DV, cap);
        assert_eq!(case, expect, "v={v:?} n={n:?}");
        assert!(dv.norm() <= DV * (1.0 + 1e-12), "|Δv| = {} > {DV}", dv.norm());
        let new = v + dv;
        if v.norm() <= cap {
            assert!(new.norm() <= cap * (1.0 + 1e-12), "|v'| = {} above cap {cap}", new.norm());
        } else {
            assert!(new.norm() < v.norm(), "over the cap and not slowing");
        }
        dv
    }

    #[test]
    fn decelerate_when_the_direction_points_back() {
        let v = vec2(2.0, 0.0);
        let dv = check(v, vec2(-0.6, 0.8), 4.0, VelocityCase::Decelerate);
        assert!((dv - vec2(-DV, 0.0)).norm() < 1e-15);
        // Slower than one step's change: stop dead.
        let dv = check(vec2(0.1, 0.0), vec2(-1.0, 0.0), 4.0, VelocityCase::Decelerate);
        assert!((vec2(0.1, 0.0) + dv).norm() < 1e-15);
    }

    #[test]
    fn over_the_cap_the_smallest_change_back_to_it() {
        let v = vec2(3.0, 0.0);
        let dv = check(v, vec2(1.0, 0.0), 2.95, VelocityCase::OverCap);
        assert!((v + dv - vec2(2.95, 0.0)).norm() < 1e-12);
        // Too far over for one step: full rate towards the cap point.
        let dv = check(v, vec2(1.0, 0.0), 2.0, VelocityCase::OverCap);
        assert!((dv - vec2(-DV, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn no_intersection_moves_perpendicular_to_the_direction() {
        let v = vec2(0.0, 2.0);
        let n = vec2(1.0, 0.0);
        let dv = check(v, n, 4.0, VelocityCase::NoIntersection);
        assert!((dv - vec2(0.0, -DV)).norm() < 1e-15);
    }

    #[test]
    fn intersection_takes_the_largest_speed_along_the_direction() {
        let v = vec2(1.0, 0.05);
        let n = vec2(1.0, 0.0);
        let dv = check(v, n, 4.0, VelocityCase::Intersection);
        let new = v + dv;
        assert!(new.y.abs() < 1e-15);
        assert!((new.x - (1.0 + (DV * DV - 0.0025f64).sqrt())).abs() < 1e-12);
        assert!((dv.norm() - DV).abs() < 1e-12);
        // From rest: full rate along the direction.
        let dv = check(Vec2::zeros(), vec2(0.6, 0.8), 4.0, VelocityCase::Intersection);
        assert!((dv - DV * vec2(0.6, 0.8)).norm() < 1e-15);
    }

    #[test]
    fn at_the_limit_travel_along_the_direction_at_the_cap() {
        let v = vec2(3.95, 0.02);
        let n = vec2(1.0, 0.0);
        let dv = check(v, n, 4.0, VelocityCase::AtCap);
        assert!((v + dv - vec2(4.0, 0.0)).norm() < 1e-12);
    }
}
