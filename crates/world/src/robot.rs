//! The holonomic point robot: its physical limits and its state.

use serde::{Deserialize, Serialize};

use crate::math::{Mat2, Real, Vec2};

/// Position and velocity of the robot at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotState {
    pub position: Vec2,
    pub velocity: Vec2,
    /// Where the robot faces, rad (the x axis is 0). A differential-drive robot moves along
    /// it; a holonomic one faces the way it last moved. A lidar looks along it.
    pub heading: Real,
    /// `dθ/dt`, rad/s (a differential-drive robot's ω; zero for a holonomic robot).
    pub yaw_rate: Real,
}

impl RobotState {
    /// A state at `position` moving at `velocity`, facing the x axis.
    #[must_use]
    pub fn at(position: Vec2, velocity: Vec2) -> Self {
        RobotState { position, velocity, heading: 0.0, yaw_rate: 0.0 }
    }
}

/// How the robot moves.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Drive {
    /// The report's robot: a force in any direction (`M·a + N = τ`).
    #[default]
    Holonomic,
    /// A unicycle: speed along the heading and a turn rate, each with its own limits
    /// ([`crate::drive`]).
    Differential(DiffDrive),
}

impl Drive {
    #[must_use]
    pub fn is_holonomic(&self) -> bool {
        matches!(self, Drive::Holonomic)
    }
}

/// A differential-drive (unicycle) robot's limits beyond `v_max` and `a_max`, which bound its
/// speed `|v|` along the heading and `|dv/dt|`.
///
/// The defaults are a Clearpath Jackal's, from `jackal_control/config/control.yaml` of the
/// `jackal/jackal` ROS package (angular `max_velocity` 4.0 rad/s, `max_acceleration`
/// 25.0 rad/s²; its linear limits are 2.0 m/s and 20 m/s², which a scenario's `v_max` and
/// `a_max` carry).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DiffDrive {
    /// Largest turn rate `|ω|`, rad/s.
    pub omega_max: Real,
    /// Largest angular acceleration `|dω/dt|`, rad/s².
    pub alpha_max: Real,
    /// The distance ahead of the axle of the point whose velocity a planner's command sets
    /// (feedback linearisation, [`crate::drive`]), m.
    pub look_ahead: Real,
    /// Whether the robot may drive backwards (down to `−v_max`).
    pub reverse: bool,
    /// The adapter's turn-in-place angle, rad: where the wanted velocity is this far or more
    /// from the heading, the robot only turns; nearer, its speed along the heading fades in
    /// ([`crate::drive`]). `π` turns the fade off (plain feedback linearisation).
    pub turn_in_place: Real,
}

impl Default for DiffDrive {
    fn default() -> Self {
        DiffDrive { omega_max: 4.0, alpha_max: 25.0, look_ahead: 0.2, reverse: true, turn_in_place: 1.0 }
    }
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
    /// How the robot moves; a planner that can command `(v, ω)` itself reads it.
    pub drive: Drive,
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
            drive: Drive::Holonomic,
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
    /// Start heading, rad; default: towards the target's start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<Real>,
    /// How the robot moves (default holonomic).
    #[serde(default, skip_serializing_if = "Drive::is_holonomic")]
    pub drive: Drive,
    /// The controller's period, s: the planner (and the lidar feeding it) runs every
    /// `control_period`, a whole number of simulator steps, and the robot holds its last
    /// command in between. Default: every step (`dt`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_period: Option<Real>,
    /// The body's shape for collisions (default: the disc of `radius`); planners still see
    /// the disc ([`crate::footprint`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub footprint: Option<crate::footprint::Footprint>,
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
            drive: self.drive,
        }
    }

    /// The start state, facing `heading` or else towards `target`.
    #[must_use]
    pub fn start_state_towards(&self, target: Vec2) -> RobotState {
        let position = Vec2::from(self.position);
        let d = target - position;
        let heading = self.heading.unwrap_or(if d == Vec2::zeros() { 0.0 } else { d.y.atan2(d.x) });
        let mut velocity = Vec2::from(self.velocity);
        if let Drive::Differential(_) = self.drive {
            // A unicycle moves along its heading only.
            let e = Vec2::new(heading.cos(), heading.sin());
            velocity = e * velocity.dot(&e);
        }
        RobotState { position, velocity, heading, yaw_rate: 0.0 }
    }

    /// The start state, facing the x axis unless `heading` is given.
    #[must_use]
    pub fn start_state(&self) -> RobotState {
        let heading = self.heading.unwrap_or(0.0);
        RobotState { position: Vec2::from(self.position), velocity: Vec2::from(self.velocity), heading, yaw_rate: 0.0 }
    }
}
