//! Ghost obstacles: virtual obstacles a planner places itself (report sections 3.1, 3.2, 2.6).
//!
//! The wall ghost is L. Mouton's `FieldGhosts`/`WallGhost` (appendix A.6, p. 63), used by both
//! planners in the report's code. It is here, in a crate of its own, so that both planner crates share one
//! copy, written to follow the printed code operation for operation.

use world::field::Field;
use world::math::{scaled_norm, Real, Vec2};
use world::robot::RobotState;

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
    ///
    /// Without a field (a robot that is not told the walls) no candidate is ever proposed,
    /// and a ghost already placed fades as if none were in range.
    pub fn update(&mut self, robot: &RobotState, field: Option<&Field>) {
        let Some(field) = field else {
            self.ghost.weight = (self.ghost.weight - Self::DECAY).max(0.0);
            return;
        };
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

/// A fixed-size log of recent positions, reaching a window of steps back. Long windows (a
/// tiny `dt`) are logged every `stride`-th step, so that the log never holds more than
/// [`PositionLog::MAX_ENTRIES`] positions.
#[derive(Debug, Clone, Default)]
pub struct PositionLog {
    ring: Vec<Vec2>,
    next: usize,
    filled: usize,
    stride: u64,
    pushes: u64,
}

impl PositionLog {
    pub const MAX_ENTRIES: u64 = 4096;

    /// Room for `window` steps back, allocated once.
    pub fn reset(&mut self, window: u64) {
        let window = window.max(1);
        self.stride = window.div_ceil(Self::MAX_ENTRIES);
        let entries = (window / self.stride) as usize + 1;
        self.ring.clear();
        self.ring.resize(entries, Vec2::zeros());
        self.next = 0;
        self.filled = 0;
        self.pushes = 0;
    }

    pub fn push(&mut self, p: Vec2) {
        if self.ring.is_empty() {
            return;
        }
        self.pushes += 1;
        if !(self.pushes - 1).is_multiple_of(self.stride) {
            return;
        }
        self.ring[self.next] = p;
        self.next = (self.next + 1) % self.ring.len();
        self.filled = (self.filled + 1).min(self.ring.len());
    }

    /// The position `window` steps ago, once the log reaches back that far.
    pub fn oldest(&self) -> Option<Vec2> {
        (self.filled == self.ring.len() && !self.ring.is_empty()).then(|| self.ring[self.next % self.ring.len()])
    }
}

/// The local-minimum ghosts: while the robot is stuck, a ghost goes at its position of one
/// window ago, unless one already stands near there; the ghosts keep their weight while the
/// robot stays stuck and decay once it is free.
///
/// The report describes "a ghost obstacle ... in its old position"; one ghost that follows
/// the robot round only rocks it back and forth in a pocket, so ghosts accumulate here (up to
/// a fixed number) and fill the minimum, which is how they push the robot "onwards and out"
/// and also how they "create extra local minima ... and slow the robot" (report 3.1).
#[derive(Debug, Clone, Default)]
pub struct StuckGhosts {
    /// Live ghosts only: a ghost whose weight has decayed to zero is dropped.
    pub ghosts: Vec<Ghost>,
    capacity: usize,
}

/// Constants of the ghost rule, from the config.
#[derive(Debug, Clone, Copy)]
pub struct GhostRule {
    pub stuck_distance: Real,
    pub radius: Real,
    pub weight: Real,
    pub decay: Real,
    pub spacing: Real,
}

impl StuckGhosts {
    pub fn reset(&mut self, capacity: usize) {
        self.ghosts.clear();
        self.ghosts.reserve(capacity);
        self.capacity = capacity;
    }

    /// One step: `back` is the position one window ago (if the log reaches back that far),
    /// `significant` whether any obstacle has a non-zero penalty. Returns whether the robot
    /// counts as stuck.
    pub fn update(&mut self, p: Vec2, back: Option<Vec2>, significant: bool, rule: &GhostRule) -> bool {
        let stuck = match back {
            Some(b) => significant && (p - b).norm() < rule.stuck_distance,
            None => false,
        };
        if !stuck {
            for g in &mut self.ghosts {
                g.weight = (g.weight - rule.decay).max(0.0);
            }
            self.ghosts.retain(|g| g.weight > 0.0);
            return false;
        }
        let b = back.expect("stuck implies a logged position");
        // A ghost on top of the robot would push nowhere; one next to another adds little.
        let clear_of_robot = (b - p).norm() > rule.radius + rule.spacing;
        let crowded = self.ghosts.iter().any(|g| g.weight > 0.0 && (g.position - b).norm() < rule.spacing);
        if clear_of_robot && !crowded && self.capacity > 0 {
            let ghost = Ghost { position: b, radius: rule.radius, weight: rule.weight };
            if self.ghosts.len() < self.capacity {
                self.ghosts.push(ghost);
            } else if let Some(weakest) = self.ghosts.iter_mut().min_by(|a, b| a.weight.total_cmp(&b.weight)) {
                // Full: the weakest (the first of equals, the oldest) makes way.
                *weakest = ghost;
            }
        }
        true
    }

    pub fn active(&self) -> bool {
        self.ghosts.iter().any(|g| g.weight > 0.0)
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
    use world::math::vec2;

    fn at(p: Vec2, v: Vec2) -> RobotState {
        RobotState { position: p, velocity: v, ..RobotState::default() }
    }

    #[test]
    fn ray_to_the_right_wall_gives_a_candidate_beyond_it() {
        // equations.md section 9: from (2.5, 2.5) with v = (1, 0) the candidate is (5.1, 2.5).
        let robot = at(vec2(2.5, 2.5), vec2(1.0, 0.0));
        assert_eq!(WallGhost::candidate(&robot, &Field::REPORT), Some(vec2(5.1, 2.5)));
        // It is 2.6 m away, so it is not committed and the ghost keeps its (unset) position.
        let mut g = WallGhost::default();
        g.update(&at(vec2(2.5, 2.5), vec2(1.0, 0.0)), Some(&Field::REPORT));
        assert!(!g.ghost.is_placed());
        assert_eq!(g.ghost.weight, 0.0);

        // From 0.5 m before the wall the same ray commits it, radius 0.1, weight min(1, 1/0.6).
        let mut g = WallGhost::default();
        g.update(&at(vec2(4.5, 2.5), vec2(1.0, 0.0)), Some(&Field::REPORT));
        assert_eq!(g.ghost.position, vec2(5.1, 2.5));
        assert_eq!(g.ghost.radius, 0.1);
        assert_eq!(g.ghost.weight, 1.0);

        // Committed at 0.8 m: weight min(1, 1/0.8) = 1; at 0.95 m the weight is still 1.
        let mut g = WallGhost::default();
        g.update(&at(vec2(4.3, 2.5), vec2(2.0, 0.0)), Some(&Field::REPORT));
        assert!((g.ghost.position - vec2(5.1, 2.5)).norm() < 1e-15);
        assert_eq!(g.ghost.weight, 1.0);
    }

    #[test]
    fn exactly_one_wall_is_hit_and_the_candidate_follows_the_velocity() {
        let mut g = WallGhost::default();
        g.update(&at(vec2(2.0, 4.6), vec2(0.3, 1.0)), Some(&Field::REPORT));
        // Top wall at x = 2 + 0.4·0.3 = 2.12, plus 0.1 along v.
        let u = vec2(0.3, 1.0).normalize();
        let expect = vec2(2.12, 5.0) + u * 0.1;
        assert!((g.ghost.position - expect).norm() < 1e-12, "{:?}", g.ghost.position);
        assert!((g.ghost.weight - (1.0f64 / (expect - vec2(2.0, 4.6)).norm()).min(1.0)).abs() < 1e-12);
    }

    #[test]
    fn an_uncommitted_candidate_keeps_the_old_place_and_decays_the_weight() {
        let mut g = WallGhost::default();
        g.update(&at(vec2(4.5, 2.5), vec2(1.0, 0.0)), Some(&Field::REPORT));
        let placed = g.ghost.position;
        g.update(&at(vec2(2.0, 2.5), vec2(-1.0, 0.0)), Some(&Field::REPORT));
        assert_eq!(g.ghost.position, placed);
        assert!((g.ghost.weight - 0.95).abs() < 1e-15);
        for _ in 0..30 {
            g.update(&at(vec2(2.0, 2.5), vec2(-1.0, 0.0)), Some(&Field::REPORT));
        }
        assert_eq!(g.ghost.weight, 0.0);
    }

    #[test]
    fn a_robot_at_rest_proposes_nothing() {
        assert_eq!(WallGhost::candidate(&at(vec2(4.9, 2.5), Vec2::zeros()), &Field::REPORT), None);
        let mut g = WallGhost::default();
        g.update(&at(vec2(4.9, 2.5), Vec2::zeros()), Some(&Field::REPORT));
        assert!(!g.ghost.is_placed());
    }

    #[test]
    fn a_huge_window_is_logged_with_a_stride_in_bounded_memory() {
        let mut log = PositionLog::default();
        log.reset(u64::MAX / 2);
        assert!(log.ring.len() as u64 <= PositionLog::MAX_ENTRIES + 1);
        log.push(vec2(1.0, 1.0));
        assert_eq!(log.oldest(), None);
    }

    #[test]
    fn the_log_reaches_back_one_window() {
        let mut log = PositionLog::default();
        log.reset(3);
        for i in 0..3 {
            log.push(vec2(i as f64, 0.0));
            assert_eq!(log.oldest(), None);
        }
        log.push(vec2(3.0, 0.0));
        assert_eq!(log.oldest(), Some(vec2(0.0, 0.0)));
        log.push(vec2(4.0, 0.0));
        assert_eq!(log.oldest(), Some(vec2(1.0, 0.0)));
    }

    const RULE: GhostRule = GhostRule { stuck_distance: 1.0, radius: 0.1, weight: 1.0, decay: 0.05, spacing: 0.25 };

    #[test]
    fn ghosts_appear_when_stuck_and_decay_when_free() {
        let mut g = StuckGhosts::default();
        g.reset(2);
        assert!(!g.update(vec2(1.0, 1.0), None, true, &RULE));
        assert!(!g.active());
        assert!(g.update(vec2(1.0, 1.0), Some(vec2(1.5, 1.1)), true, &RULE));
        assert_eq!(g.ghosts.len(), 1);
        assert_eq!(g.ghosts[0].position, vec2(1.5, 1.1));
        // Near an existing ghost: no second one; far enough: a second.
        g.update(vec2(1.0, 1.0), Some(vec2(1.55, 1.1)), true, &RULE);
        assert_eq!(g.ghosts.len(), 1);
        g.update(vec2(1.0, 1.0), Some(vec2(0.5, 1.0)), true, &RULE);
        assert_eq!(g.ghosts.len(), 2);
        // Too close to the robot to push it: none.
        g.update(vec2(1.0, 1.0), Some(vec2(1.0, 3.0)), true, &RULE);
        g.update(vec2(1.0, 3.0), Some(vec2(1.05, 3.0)), true, &RULE);
        assert!(g.ghosts.iter().all(|x| x.position != vec2(1.05, 3.0)));
        // Not stuck without a significant obstacle: the ghosts decay, and are dropped at zero.
        let w = g.ghosts[0].weight;
        assert!(!g.update(vec2(1.0, 1.0), Some(vec2(1.5, 1.1)), false, &RULE));
        assert!((g.ghosts[0].weight - (w - 0.05)).abs() < 1e-15);
        for _ in 0..30 {
            g.update(vec2(1.0, 1.0), None, false, &RULE);
        }
        assert!(g.ghosts.is_empty());
    }
}
