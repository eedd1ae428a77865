//! The holonomic point robot: its physical limits and its state.

use serde::{Deserialize, Serialize};

use crate::math::{Mat2, Real, Vec2};

/// Position and velocity of the robot at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotState {
    pub position: Vec2,
    pub velocity: Vec2,
}

/// The robot's body and actuator limits (report section 4.4, eqs. 54-57).
///
/// The dynamics are `M·a + N = τ`: `inertia` is `M`, `body_force` is `N` (friction, gravity
/// components and the like, constant here), `tau0` bounds `|τ|`. `a_max` bounds `|a|` on top
/// of that; with `M = m·I`, `N = 0` and `tau0 = m·a_max` the two limits coincide, as in the
/// report.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotParams {
    /// Radius of the robot's disc, m. The report's robot is a point (`0`); its obstacles carry
    /// the combined radius.
    pub radius: Real,
    /// Mass, kg.
    pub mass: Real,
    /// Inertia matrix `M`, kg. Symmetric positive definite.
    pub inertia: Mat2,
    /// Body force `N`, N.
    pub body_force: Vec2,
    /// Speed limit, m/s.
    pub v_max: Real,
    /// Acceleration limit, m/s².
    pub a_max: Real,
    /// Largest control force the actuators can give, N.
    pub tau0: Real,
}

impl RobotParams {
    /// The report's robot (section 6.4): a 1 kg point, `M = I`, `N = 0`, `v_max` 4 m/s,
    /// `a_max` 5 m/s², `τ0` 5 N.
    #[must_use]
    pub fn report() -> Self {
        RobotParams {
            radius: 0.0,
            mass: 1.0,
            inertia: Mat2::identity(),
            body_force: Vec2::zeros(),
            v_max: 4.0,
            a_max: 5.0,
            tau0: 5.0,
        }
    }
}

/// The robot as a scenario file gives it: limits plus the start state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Start position, m.
    pub position: [Real; 2],
    /// Start velocity, m/s (default at rest).
    #[serde(default)]
    pub velocity: [Real; 2],
    pub radius: Real,
    pub mass: Real,
    /// `M` as rows; default `mass · I`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<[[Real; 2]; 2]>,
    /// `N`; default zero.
    #[serde(default)]
    pub body_force: [Real; 2],
    pub v_max: Real,
    pub a_max: Real,
    /// Default `mass · a_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau0: Option<Real>,
}

impl RobotSpec {
    #[must_use]
    pub fn params(&self) -> RobotParams {
        let inertia = match self.inertia {
            Some([[a, b], [c, d]]) => Mat2::new(a, b, c, d),
            None => Mat2::identity() * self.mass,
        };
        RobotParams {
            radius: self.radius,
            mass: self.mass,
            inertia,
            body_force: Vec2::from(self.body_force),
            v_max: self.v_max,
            a_max: self.a_max,
            tau0: self.tau0.unwrap_or(self.mass * self.a_max),
        }
    }

    #[must_use]
    pub fn start_state(&self) -> RobotState {
        RobotState { position: Vec2::from(self.position), velocity: Vec2::from(self.velocity) }
    }
}
