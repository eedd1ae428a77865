//! Ghost obstacles: virtual obstacles a planner places itself (report sections 3.1, 3.2, 2.6).
//!
//! The wall ghost is L. Mouton's `FieldGhosts`/`WallGhost` (appendix A.6, p. 63), used by both
//! planners in the report's code. It is here, in `world`, so that both planner crates share one
//! copy, written to follow the printed code operation for operation.

use crate::field::Field;
use crate::math::{scaled_norm, Real, Vec2};
use crate::robot::RobotState;

/// A virtual obstacle: position, radius and weight (the report's `GhostObstacles` row
/// `[x y r w]`). A ghost with weight `0` has no effect in a planner that honours weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ghost {
    pub position: Vec2,
    pub radius: Real,
    pub weight: Real,
}

impl Ghost {
    /// The row the report initialises: position NaN, radius and weight zero.
    pub const UNSET: Ghost = Ghost { position: Vec2::new(Real::NAN, Real::NAN), radius: 0.0, weight: 0.0 };

    /// Whether the ghost has a position (NaN until first placed).
    #[must_use]
    pub fn is_placed(&self) -> bool {
        self.position.x.is_finite() && self.position.y.is_finite()
    }
}

/// The wall ghost: a small obstacle 0.1 m beyond the point where the robot's velocity ray
/// leaves the field, committed only while it lies within 1 m of the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallGhost {
    pub ghost: Ghost,
}

impl Default for WallGhost {
    fn default() -> Self {
        WallGhost { ghost: Ghost::UNSET }
    }
}

impl WallGhost {
    /// Distance beyond the wall at which the ghost sits, m.
    pub const OFFSET: Real = 0.1;
    /// Radius given to a committed ghost, m.
    pub const RADIUS: Real = 0.1;
    /// Range within which a candidate is committed, m.
    pub const RANGE: Real = 1.0;
    /// Weight lost per step while no candidate is in range.
    pub const DECAY: Real = 0.05;

    /// One step of `WallGhost`. The appendix calls it from the second step on
    /// (`FieldGhosts` skips step 0); callers keep that rule.
    ///
    /// Every wall whose crossing lies ahead (`ttc > 0`) and inside the wall's extent proposes a
    /// candidate; later walls in the order left, bottom, right, top overwrite earlier ones. A
    /// robot at rest proposes none (`ttc` is `±∞` or NaN, and every test fails, as in MATLAB).
    pub fn update(&mut self, robot: &RobotState, field: &Field) {
        let previous = self.ghost.position;
        let p = robot.position;
        let candidate = Self::candidate(robot, field).unwrap_or(self.ghost.position);
        self.ghost.position = candidate;
        if scaled_norm(candidate - p) < Self::RANGE {
            self.ghost.radius = Self::RADIUS;
            self.ghost.weight = (1.0 / scaled_norm(p - candidate)).min(1.0);
        } else {
            self.ghost.position = previous;
            self.ghost.weight = (self.ghost.weight - Self::DECAY).max(0.0);
        }
    }

    /// The candidate position: 0.1 m beyond the point where the velocity ray leaves the
    /// field, or `None` when no wall is ahead (a robot at rest).
    #[must_use]
    pub fn candidate(robot: &RobotState, field: &Field) -> Option<Vec2> {
        let bounds = field.as_lbru();
        let (p, v) = (robot.position, robot.velocity);
        let mut candidate = None;
        for (n, &wall) in bounds.iter().enumerate() {
            // The report's loop runs n = 1..4; odd n are the vertical walls x = L, x = R.
            let vertical = n % 2 == 0;
            // `ttc > 0` needs the gap to the wall and the velocity towards it to have the same
            // strict sign (a zero or NaN velocity component gives ±∞ or NaN, and then the
            // crossing point fails the extent test): the division is done only then.
            let (gap, speed) = if vertical { (wall - p.x, v.x) } else { (wall - p.y, v.y) };
            if !((gap > 0.0 && speed > 0.0) || (gap < 0.0 && speed < 0.0)) {
                continue;
            }
            if vertical {
                let ttc = (wall - p.x) / v.x;
                let y = p.y + ttc * v.y;
                if ttc > 0.0 && y > field.bottom && y < field.top {
                    candidate = Some(Vec2::new(wall, y) + unit_direction(v) * Self::OFFSET);
                }
            } else {
                let ttc = (wall - p.y) / v.y;
                let x = p.x + ttc * v.x;
                if ttc > 0.0 && x > field.left && x < field.right {
                    candidate = Some(Vec2::new(x, wall) + unit_direction(v) * Self::OFFSET);
                }
            }
        }
        candidate
    }
}

/// The appendix's `UnitDirection`: `v / |v|`, zeros for a zero vector.
fn unit_direction(v: Vec2) -> Vec2 {
    let n = scaled_norm(v);
    if n == 0.0 {
        Vec2::zeros()
    } else {
        v / n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    fn at(p: Vec2, v: Vec2) -> RobotState {
        RobotState { position: p, velocity: v }
    }

    #[test]
    fn ray_to_the_right_wall_gives_a_candidate_beyond_it() {
        // equations.md section 9: from (2.5, 2.5) with v = (1, 0) the candidate is (5.1, 2.5).
        let robot = at(vec2(2.5, 2.5), vec2(1.0, 0.0));
        assert_eq!(WallGhost::candidate(&robot, &Field::REPORT), Some(vec2(5.1, 2.5)));
        // It is 2.6 m away, so it is not committed and the ghost keeps its (unset) position.
        let mut g = WallGhost::default();
        g.update(&at(vec2(2.5, 2.5), vec2(1.0, 0.0)), &Field::REPORT);
        assert!(!g.ghost.is_placed());
        assert_eq!(g.ghost.weight, 0.0);

        // From 0.5 m before the wall the same ray commits it, radius 0.1, weight min(1, 1/0.6).
        let mut g = WallGhost::default();
        g.update(&at(vec2(4.5, 2.5), vec2(1.0, 0.0)), &Field::REPORT);
        assert_eq!(g.ghost.position, vec2(5.1, 2.5));
        assert_eq!(g.ghost.radius, 0.1);
        assert_eq!(g.ghost.weight, 1.0);

        // Committed at 0.8 m: weight min(1, 1/0.8) = 1; at 0.95 m the weight is still 1.
        let mut g = WallGhost::default();
        g.update(&at(vec2(4.3, 2.5), vec2(2.0, 0.0)), &Field::REPORT);
        assert!((g.ghost.position - vec2(5.1, 2.5)).norm() < 1e-15);
        assert_eq!(g.ghost.weight, 1.0);
    }

    #[test]
    fn exactly_one_wall_is_hit_and_the_candidate_follows_the_velocity() {
        let mut g = WallGhost::default();
        g.update(&at(vec2(2.0, 4.6), vec2(0.3, 1.0)), &Field::REPORT);
        // Top wall at x = 2 + 0.4·0.3 = 2.12, plus 0.1 along v.
        let u = vec2(0.3, 1.0).normalize();
        let expect = vec2(2.12, 5.0) + u * 0.1;
        assert!((g.ghost.position - expect).norm() < 1e-12, "{:?}", g.ghost.position);
        assert!((g.ghost.weight - (1.0f64 / (expect - vec2(2.0, 4.6)).norm()).min(1.0)).abs() < 1e-12);
    }

    #[test]
    fn an_uncommitted_candidate_keeps_the_old_place_and_decays_the_weight() {
        let mut g = WallGhost::default();
        g.update(&at(vec2(4.5, 2.5), vec2(1.0, 0.0)), &Field::REPORT);
        let placed = g.ghost.position;
        g.update(&at(vec2(2.0, 2.5), vec2(-1.0, 0.0)), &Field::REPORT);
        assert_eq!(g.ghost.position, placed);
        assert!((g.ghost.weight - 0.95).abs() < 1e-15);
        for _ in 0..30 {
            g.update(&at(vec2(2.0, 2.5), vec2(-1.0, 0.0)), &Field::REPORT);
        }
        assert_eq!(g.ghost.weight, 0.0);
    }

    #[test]
    fn a_robot_at_rest_proposes_nothing() {
        assert_eq!(WallGhost::candidate(&at(vec2(4.9, 2.5), Vec2::zeros()), &Field::REPORT), None);
        let mut g = WallGhost::default();
        g.update(&at(vec2(4.9, 2.5), Vec2::zeros()), &Field::REPORT);
        assert!(!g.ghost.is_placed());
    }
}
