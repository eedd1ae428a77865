//! Mouton's ghost obstacles for local minima (report 3.1) and virtual obstacles for moving
//! obstacles (report 3.3). Both are reconstructed from the report's prose (`equations.md`
//! 3.7 and 3.9); the surviving `FieldGhosts` keeps only the wall ghost.

use world::{Ghost, Real, Vec2};

/// A fixed-size log of recent positions, reaching a window of steps back. Long windows (a
/// tiny `dt`) are logged every `stride`-th step, so that the log never holds more than
/// [`PositionLog::MAX_ENTRIES`] positions.
#[derive(Debug, Clone, Default)]
pub(crate) struct PositionLog {
    ring: Vec<Vec2>,
    next: usize,
    filled: usize,
    stride: u64,
    pushes: u64,
}

impl PositionLog {
    pub(crate) const MAX_ENTRIES: u64 = 4096;

    /// Room for `window` steps back, allocated once.
    pub(crate) fn reset(&mut self, window: u64) {
        let window = window.max(1);
        self.stride = window.div_ceil(Self::MAX_ENTRIES);
        let entries = (window / self.stride) as usize + 1;
        self.ring.clear();
        self.ring.resize(entries, Vec2::zeros());
        self.next = 0;
        self.filled = 0;
        self.pushes = 0;
    }

    pub(crate) fn push(&mut self, p: Vec2) {
        if self.ring.is_empty() {
            return;
        }
        self.pushes += 1;
        if (self.pushes - 1) % self.stride != 0 {
            return;
        }
        self.ring[self.next] = p;
        self.next = (self.next + 1) % self.ring.len();
        self.filled = (self.filled + 1).min(self.ring.len());
    }

    /// The position `window` steps ago, once the log reaches back that far.
    pub(crate) fn oldest(&self) -> Option<Vec2> {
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
pub(crate) struct StuckGhosts {
    /// Live ghosts only: a ghost whose weight has decayed to zero is dropped.
    pub(crate) ghosts: Vec<Ghost>,
    capacity: usize,
}

/// Constants of the ghost rule, from the config.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GhostRule {
    pub(crate) stuck_distance: Real,
    pub(crate) radius: Real,
    pub(crate) weight: Real,
    pub(crate) decay: Real,
    pub(crate) spacing: Real,
}

impl StuckGhosts {
    pub(crate) fn reset(&mut self, capacity: usize) {
        self.ghosts.clear();
        self.ghosts.reserve(capacity);
        self.capacity = capacity;
    }

    /// One step: `back` is the position one window ago (if the log reaches back that far),
    /// `significant` whether any obstacle has a non-zero penalty. Returns whether the robot
    /// counts as stuck.
    pub(crate) fn update(&mut self, p: Vec2, back: Option<Vec2>, significant: bool, rule: &GhostRule) -> bool {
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

    pub(crate) fn active(&self) -> bool {
        self.ghosts.iter().any(|g| g.weight > 0.0)
    }
}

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
