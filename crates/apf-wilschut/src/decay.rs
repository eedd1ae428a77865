//! The decaying repulsion of report section 7.2 / `equations.md` section 2.8.
//!
//! The Ge & Cui repulsion switches off the moment the robot stops approaching an obstacle
//! (`v_RO` changes sign), which puts a bump in the speed profile. The report replaces the
//! switched-off force by `F_rep(t*)·λ^j`, `j` steps after the last approaching step `t*`,
//! until the robot leaves the influence zone. The report's decay law is lost; this is the
//! plausible form of `equations.md`. It is not the gradient of any potential.

use world::{Real, Vec2};

/// Per-obstacle memory of the last active repulsion.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct DecaySlot {
    /// The repulsive force at the last step it was active.
    last_force: Vec2,
    /// Steps since then; 0 while the repulsion is active or after the zone was left.
    steps_since: u32,
    was_active: bool,
}

impl DecaySlot {
    /// Records this step's state of one obstacle and returns the decaying force to add.
    ///
    /// `active`: the repulsion is on this step, with force `force`; `in_zone`: the robot is
    /// still within the influence range (ignoring the braking distance).
    pub(crate) fn update(&mut self, active: bool, force: Vec2, in_zone: bool, factor: Real) -> Vec2 {
        if active {
            self.last_force = force;
            self.was_active = true;
            self.steps_since = 0;
            return Vec2::zeros();
        }
        if !in_zone || !self.was_active {
            *self = DecaySlot::default();
            return Vec2::zeros();
        }
        self.steps_since += 1;
        self.last_force * factor.powi(self.steps_since as i32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use world::math::vec2;

    #[test]
    fn the_force_decays_geometrically_until_the_zone_is_left() {
        let mut s = DecaySlot::default();
        let f = vec2(-2.0, 1.0);
        assert_eq!(s.update(true, f, true, 0.5), Vec2::zeros());
        assert_eq!(s.update(false, Vec2::zeros(), true, 0.5), f * 0.5);
        assert_eq!(s.update(false, Vec2::zeros(), true, 0.5), f * 0.25);
        assert_eq!(s.update(false, Vec2::zeros(), false, 0.5), Vec2::zeros());
        // Never active: nothing to decay.
        assert_eq!(s.update(false, Vec2::zeros(), true, 0.5), Vec2::zeros());
    }
}
