//! Circular obstacles and the moving target.

use serde::{Deserialize, Serialize};

use crate::math::{Real, Vec2};

/// Where an obstacle is and how fast it moves, at one instant. This is what a planner sees.
///
/// Kept small and flat (five reals) so that the per-step loops over obstacles stream through
/// memory.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObstacleState {
    pub position: Vec2,
    pub velocity: Vec2,
    pub radius: Real,
}

/// How an obstacle moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// Straight line at constant velocity (zero for a static obstacle). Positions advance by
    /// `v·dt` each step, as the report's `Movement` does.
    ConstantVelocity { velocity: [Real; 2] },
}

impl Default for Motion {
    fn default() -> Self {
        Motion::ConstantVelocity { velocity: [0.0, 0.0] }
    }
}

/// A circular obstacle as a scenario file gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Centre at `t = 0`, m.
    pub centre: [Real; 2],
    /// Radius, m.
    pub radius: Real,
    /// Default: static.
    #[serde(default)]
    pub motion: Motion,
}

impl ObstacleSpec {
    /// A static obstacle.
    #[must_use]
    pub fn fixed(x: Real, y: Real, radius: Real) -> Self {
        ObstacleSpec { centre: [x, y], radius, motion: Motion::default() }
    }

    /// An obstacle moving at constant velocity.
    #[must_use]
    pub fn moving(x: Real, y: Real, vx: Real, vy: Real, radius: Real) -> Self {
        ObstacleSpec { centre: [x, y], radius, motion: Motion::ConstantVelocity { velocity: [vx, vy] } }
    }

    /// The state at `t = 0`.
    #[must_use]
    pub fn initial_state(&self) -> ObstacleState {
        let velocity = match self.motion {
            Motion::ConstantVelocity { velocity } => Vec2::from(velocity),
        };
        ObstacleState { position: Vec2::from(self.centre), velocity, radius: self.radius }
    }

    /// Advances `state` by one step of `dt` (the simulator calls this after the robot moved).
    #[inline]
    pub fn advance(&self, state: &mut ObstacleState, dt: Real) {
        match self.motion {
            Motion::ConstantVelocity { .. } => state.position += state.velocity * dt,
        }
    }

    /// Every number in the spec, for validation.
    pub(crate) fn motion_is_finite(&self) -> bool {
        match self.motion {
            Motion::ConstantVelocity { velocity } => velocity.iter().all(|c| c.is_finite()),
        }
    }
}

/// Target position and velocity at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TargetState {
    pub position: Vec2,
    pub velocity: Vec2,
}

/// The target as a scenario file gives it: it moves at constant velocity (report section 7.7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    pub position: [Real; 2],
    #[serde(default)]
    pub velocity: [Real; 2],
}

impl TargetSpec {
    #[must_use]
    pub fn initial_state(&self) -> TargetState {
        TargetState { position: Vec2::from(self.position), velocity: Vec2::from(self.velocity) }
    }
}
