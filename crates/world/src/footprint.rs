//! The robot's body as an oriented shape, for collisions: a union of boxes in the robot's
//! frame (x forward, y to the left). Planners keep planning with the disc of
//! `robot.radius`; only the simulator's contact test and clearance read the footprint.
//!
//! The Jackal's ([`Footprint::jackal`]) is its URDF's collision geometry seen from above
//! (`jackal_description/urdf/jackal.urdf.xacro` in `jackal/jackal`, commit c6ab6ca): the
//! chassis box, 0.420 × 0.310 m about the base link, and four wheels, cylinders of radius
//! 0.098 m and width 0.040 m with their axles across the robot at `(±wheelbase/2,
//! ±track/2)`, wheelbase 0.262 m and track 0.37559 m. The wheels stick out past the chassis
//! at the sides (to 0.208 m) and at the ends (to 0.229 m); the farthest corner is 0.309 m
//! from the centre, where the 0.27 m disc reaches.

use serde::{Deserialize, Serialize};

use crate::math::{Real, Vec2};

/// One box of a footprint: its centre and half sizes in the robot's frame, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyBox {
    pub centre: [Real; 2],
    /// Half its length (along x) and half its width (along y).
    pub half_extents: [Real; 2],
}

/// The robot's body: a union of boxes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Footprint {
    pub boxes: Vec<BodyBox>,
}

impl Footprint {
    /// The Jackal's chassis and wheels (module documentation).
    #[must_use]
    pub fn jackal() -> Footprint {
        const WHEELBASE: Real = 0.262;
        const TRACK: Real = 0.37559;
        const WHEEL_RADIUS: Real = 0.098;
        const WHEEL_WIDTH: Real = 0.040;
        let chassis = BodyBox { centre: [0.0, 0.0], half_extents: [0.420 / 2.0, 0.310 / 2.0] };
        let wheel = |x: Real, y: Real| BodyBox { centre: [x, y], half_extents: [WHEEL_RADIUS, WHEEL_WIDTH / 2.0] };
        let (x, y) = (WHEELBASE / 2.0, TRACK / 2.0);
        Footprint { boxes: vec![chassis, wheel(x, y), wheel(x, -y), wheel(-x, y), wheel(-x, -y)] }
    }

    /// The farthest any point of the body is from the robot's centre, m.
    #[must_use]
    pub fn circumradius(&self) -> Real {
        self.boxes.iter().map(|b| (Vec2::from(b.centre).abs() + Vec2::from(b.half_extents)).norm()).fold(0.0, Real::max)
    }

    /// The signed distance from the body, at `position` facing `heading`, to `point`:
    /// positive outside, negative inside.
    #[must_use]
    pub fn distance(&self, position: Vec2, heading: Real, point: Vec2) -> Real {
        let (sin, cos) = heading.sin_cos();
        let d = point - position;
        let local = Vec2::new(cos * d.x + sin * d.y, -sin * d.x + cos * d.y);
        self.boxes.iter().map(|b| box_distance(b, local)).fold(Real::INFINITY, Real::min)
    }

    /// Checks the boxes: at least one, finite centres, positive half sizes.
    pub(crate) fn check(&self) -> Result<(), String> {
        if self.boxes.is_empty() {
            return Err("needs at least one box".into());
        }
        for (i, b) in self.boxes.iter().enumerate() {
            if !b.centre.iter().all(|c| c.is_finite()) {
                return Err(format!("boxes[{i}].centre: must hold finite numbers"));
            }
            if !b.half_extents.iter().all(|h| h.is_finite() && *h > 0.0) {
                return Err(format!("boxes[{i}].half_extents: must be positive"));
            }
        }
        Ok(())
    }
}

/// The signed distance from a box to a point in the robot's frame.
#[inline]
fn box_distance(b: &BodyBox, local: Vec2) -> Real {
    let q = (local - Vec2::from(b.centre)).abs() - Vec2::from(b.half_extents);
    let outside = Vec2::new(q.x.max(0.0), q.y.max(0.0)).norm();
    outside + q.x.max(q.y).min(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_jackal_is_its_urdf_seen_from_above() {
        let f = Footprint::jackal();
        assert!(f.check().is_ok());
        // The outer corner of a wheel: (0.131 + 0.098, 0.187795 + 0.02).
        let corner = Vec2::new(0.229, 0.207795);
        assert!((f.circumradius() - corner.norm()).abs() < 1e-12);
        assert!(f.circumradius() > 0.30 && f.circumradius() < 0.31, "{}", f.circumradius());
        // Facing +x at the origin: the chassis' front face is 0.21 m ahead, a wheel's outer
        // face 0.2078 m to the side, and a point beyond a corner is outside by its offset.
        let at = |x: Real, y: Real| f.distance(Vec2::zeros(), 0.0, Vec2::new(x, y));
        assert!((at(0.5, 0.0) - 0.29).abs() < 1e-12);
        let inner_corner = (0.131_f64 - 0.098).hypot(0.5 - 0.207795);
        assert!((at(0.0, 0.5) - inner_corner).abs() < 1e-12, "between the wheels: their inner corners");
        assert!((at(0.0, 0.16) - 0.005).abs() < 1e-12, "close in between the wheels: the chassis' side");
        assert!((at(0.131, 0.5) - (0.5 - 0.207795)).abs() < 1e-12, "beside a wheel its outer face");
        assert!((at(0.329, 0.307795) - (0.1_f64.hypot(0.1))).abs() < 1e-12);
        assert!((at(0.0, 0.0) + 0.155).abs() < 1e-12, "inside: minus the depth");
        // Turned a quarter, the front faces +y.
        let turned = f.distance(Vec2::new(1.0, 1.0), std::f64::consts::FRAC_PI_2, Vec2::new(1.0, 1.5));
        assert!((turned - 0.29).abs() < 1e-12, "{turned}");
        // The 0.27 m disc misses the corners: a point 0.29 m out at the corner's bearing
        // touches the body but is outside the disc.
        let bearing = corner.normalize() * 0.29;
        assert!(at(bearing.x, bearing.y) < 0.0 && bearing.norm() > 0.27);
    }

    #[test]
    fn bad_footprints_are_named() {
        assert_eq!(Footprint { boxes: vec![] }.check().unwrap_err(), "needs at least one box");
        let flat = Footprint { boxes: vec![BodyBox { centre: [0.0, 0.0], half_extents: [0.1, 0.0] }] };
        assert_eq!(flat.check().unwrap_err(), "boxes[0].half_extents: must be positive");
    }
}
