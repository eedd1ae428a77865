//! Mouton's virtual obstacles for moving obstacles (report 3.3), reconstructed from the
//! report's prose (`equations.md` 3.9). His ghosts for local minima (report 3.1) are in
//! the `ghosts` crate, shared with Wilschut's planner, which can use them as a fallback.

use world::{Real, Vec2};

/// Where Mouton puts the virtual obstacle for a moving one, or `None` if no collision is
/// predicted.
///
/// Straight-line prediction: the first time `t_c > 0` at which the obstacle disc (radius
/// `reach`, robot included) touches the robot's centre. The virtual obstacle goes a fraction
/// `fraction` of the way to the robot's position then, shifted sideways by `shift` towards
/// the side the obstacle will be on.
#[must_use]
pub fn virtual_obstacle(
    p: Vec2,
    v: Vec2,
    obstacle: Vec2,
    obstacle_v: Vec2,
    reach: Real,
    fraction: Real,
    shift: Real,
) -> Option<Vec2> {
    let dp = obstacle - p;
    let dv = obstacle_v - v;
    // |dp + dv t|² = reach²  →  a t² + b t + c = 0
    let a = dv.norm_squared();
    let b = 2.0 * dp.dot(&dv);
    let c = dp.norm_squared() - reach * reach;
    if a == 0.0 {
        return None;
    }
    let disc = b * b - 4.0 * a * c;
    // Already in contact (c ≤ 0), or the paths never come within reach: nothing to predict.
    if c <= 0.0 || disc < 0.0 {
        return None;
    }
    let t_c = (-b - disc.sqrt()) / (2.0 * a);
    if t_c <= 0.0 {
        return None;
    }
    let contact = p + v * t_c;
    let obstacle_then = obstacle + obstacle_v * t_c;
    let side = obstacle_then - contact;
    let heading = if v.norm() > 0.0 { v.normalize() } else { Vec2::zeros() };
    let lateral = side - side.dot(&heading) * heading;
    let lateral = if lateral.norm() > 1e-12 { lateral.normalize() } else { Vec2::zeros() };
    Some(p + fraction * (contact - p) + shift * lateral)
}

#[cfg(test)]
mod tests {
    use super::*;
    use world::math::vec2;

    #[test]
    fn the_virtual_obstacle_sits_between_robot_and_contact_shifted_to_the_obstacle_side() {
        // Robot along +x at 2 m/s; obstacle coming down from above, crossing x = 2 at t = 1.
        let p = vec2(0.0, 0.0);
        let v = vec2(2.0, 0.0);
        let o = vec2(2.0, 2.0);
        let vo = vec2(0.0, -2.0);
        let virt = virtual_obstacle(p, v, o, vo, 0.5, 0.5, 0.25).unwrap();
        // Contact when the gap closes to 0.5: before t = 1, with the obstacle above the robot.
        assert!(virt.x > 0.0 && virt.x < 1.0, "{virt:?}");
        assert!(virt.y > 0.0, "shifted towards the obstacle's side: {virt:?}");
        // Diverging: no prediction.
        assert!(virtual_obstacle(p, v, vec2(-2.0, 0.0), vec2(-1.0, 0.0), 0.5, 0.5, 0.25).is_none());
        // Head-on, on the line: no lateral shift.
        let virt = virtual_obstacle(p, v, vec2(5.0, 0.0), vec2(-2.0, 0.0), 0.5, 0.5, 0.25).unwrap();
        assert!(virt.y.abs() < 1e-12 && (virt.x - 0.5 * 2.0 * 1.125).abs() < 1e-12, "{virt:?}");
    }
}
