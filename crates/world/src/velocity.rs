//! Velocity-level planners (DWA, ORCA) and the one adapter that turns their velocity
//! command into the control force the simulator takes.
//!
//! A [`VelocityPlanner`] says which velocity it wants; [`VelocityControl`] wraps it into a
//! [`Planner`] by tracking that velocity over a time constant `T`:
//!
//! 1. `a* = (v_cmd − v)/T`, where `T ≥ dt` (`T = dt`, the default, is dead-beat: the robot
//!    has the commanded velocity after one step when the limits allow it);
//! 2. `a*` is scaled down, keeping its direction, to `|a*| ≤ a_max`;
//! 3. `τ = M·a* + N`, and `a*` is scaled down further until `|τ| ≤ τ0`.
//!
//! Scaling before the world's own limits keeps the direction of the acceleration: the world
//! clamps `|τ|`, which with a body force `N ≠ 0` would turn the acceleration. The commanded
//! velocity itself is clamped to `v_max` first, as the world would clamp the speed.
//!
//! A velocity that is not finite counts as a request to stop, and a force that overflows as
//! none.
//!
//! Every velocity-level planner in the toolkit goes through this adapter, so that their
//! differences are the planners' own.

use crate::math::{clamp_norm, Real, Vec2};
use crate::planner::{Command, CommandFlags, Observation, Planner, PlannerInfo};
use crate::robot::RobotParams;

/// A planner's output for one step, at the velocity level.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VelocityCommand {
    /// The velocity the planner wants, m/s.
    pub velocity: Vec2,
    pub flags: CommandFlags,
    /// For a differential-drive robot, the `(v, ω)` the planner chose itself; `None` lets the
    /// world's adapter take `velocity` ([`crate::drive`]).
    pub twist: Option<crate::drive::Twist>,
}

/// A planner that commands a velocity; see the module docs for how it reaches the robot.
pub trait VelocityPlanner: PlannerInfo {
    /// Clears episode state for the episode that starts at `initial`.
    fn reset(&mut self, initial: &Observation<'_>);
    /// The velocity for this step.
    fn velocity(&mut self, obs: &Observation<'_>) -> VelocityCommand;
}

/// The force that takes the robot from `velocity` towards `wanted` over `time_constant`
/// (at least one step), within the robot's acceleration and force limits.
#[must_use]
pub fn tracking_force(params: &RobotParams, velocity: Vec2, wanted: Vec2, time_constant: Real, dt: Real) -> Vec2 {
    let tau = track(params, velocity, wanted, time_constant, dt);
    // A state too extreme to compute in (overflow) gets no force, as the world would give.
    if tau.x.is_finite() && tau.y.is_finite() {
        tau
    } else {
        Vec2::zeros()
    }
}

fn track(params: &RobotParams, velocity: Vec2, wanted: Vec2, time_constant: Real, dt: Real) -> Vec2 {
    // A planner that could not compute a velocity asks to stop.
    let wanted = if wanted.x.is_finite() && wanted.y.is_finite() { wanted } else { Vec2::zeros() };
    let wanted = clamp_norm(wanted, params.v_max);
    let t = time_constant.max(dt);
    let a = clamp_norm((wanted - velocity) / t, params.a_max);
    let ma = params.inertia * a;
    let n = params.body_force;
    let tau = ma + n;
    if tau.norm_squared() <= params.tau0 * params.tau0 {
        return tau;
    }
    // The largest s in [0, 1] with |s·M·a + N| ≤ τ0: the positive root of
    // s²|Ma|² + 2s(Ma·N) + |N|² − τ0² = 0 (none when |N| > τ0: then the world's clamp decides).
    let (qa, qb, qc) = (ma.norm_squared(), ma.dot(&n), n.norm_squared() - params.tau0 * params.tau0);
    let disc = qb * qb - qa * qc;
    if qa <= 0.0 || qc > 0.0 || disc < 0.0 {
        return tau;
    }
    let s = ((-qb + disc.sqrt()) / qa).clamp(0.0, 1.0);
    ma * s + n
}

/// A [`VelocityPlanner`] as a [`Planner`], through [`tracking_force`].
#[derive(Debug, Clone)]
pub struct VelocityControl<P> {
    pub inner: P,
    /// The tracking time constant `T`, s (at least one step).
    pub time_constant: Real,
}

impl<P> VelocityControl<P> {
    /// Dead-beat tracking (`T = dt`).
    pub fn new(inner: P) -> Self {
        VelocityControl { inner, time_constant: 0.0 }
    }
}

impl<P: VelocityPlanner> PlannerInfo for VelocityControl<P> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn inner(&self) -> Option<&dyn PlannerInfo> {
        Some(&self.inner)
    }
}

impl<P: VelocityPlanner> Planner for VelocityControl<P> {
    fn reset(&mut self, initial: &Observation<'_>) {
        self.inner.reset(initial);
    }
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let want = self.inner.velocity(obs);
        let tau = tracking_force(obs.limits, obs.robot.velocity, want.velocity, self.time_constant, obs.dt);
        Command { tau, flags: want.flags, twist: want.twist }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Mat2;
    use crate::planner::{Marker, MarkerKind};

    /// A velocity planner that says something of itself through every method.
    struct Talkative;
    impl PlannerInfo for Talkative {
        fn name(&self) -> &str {
            "talkative"
        }
        fn ranges(&self) -> crate::Ranges {
            crate::Ranges { fixed_reach: Some(0.5), influence: 1.5 }
        }
        fn markers(&self, visit: &mut dyn FnMut(Marker)) {
            visit(Marker { kind: MarkerKind::Ghost, position: Vec2::new(1.0, 2.0), radius: 0.5 });
        }
        fn flag_names(&self) -> &'static [crate::FlagName] {
            &[(CommandFlags(1), "first")]
        }
        fn plans_to_contact(&self) -> bool {
            true
        }
    }
    impl VelocityPlanner for Talkative {
        fn reset(&mut self, _: &Observation<'_>) {}
        fn velocity(&mut self, _: &Observation<'_>) -> VelocityCommand {
            VelocityCommand::default()
        }
    }

    #[test]
    fn the_adapter_answers_as_the_planner_it_wraps_without_forwarding_by_hand() {
        let adapted = VelocityControl::new(Talkative);
        assert_eq!(adapted.name(), "talkative");
        assert_eq!(adapted.ranges(), Talkative.ranges());
        assert_eq!(adapted.flag_names(), Talkative.flag_names());
        assert!(adapted.plans_to_contact());
        let mut seen = Vec::new();
        adapted.markers(&mut |m| seen.push(m));
        assert_eq!(seen.len(), 1);
        assert_eq!(seen[0].position, Vec2::new(1.0, 2.0));
        // And through a box, as the registry hands planners out.
        let boxed: Box<dyn Planner + Send> = Box::new(adapted);
        assert!(boxed.plans_to_contact() && boxed.flag_names().len() == 1);
    }

    #[test]
    fn dead_beat_tracking_reaches_a_reachable_velocity_in_one_step() {
        let p = RobotParams::report();
        let dt = 1.0 / 32.0;
        let v = Vec2::new(1.0, 0.0);
        let want = Vec2::new(1.1, 0.05);
        let tau = tracking_force(&p, v, want, 0.0, dt);
        assert!(((v + tau * dt) - want).norm() < 1e-12);
        // Out of reach: full force, in the direction of the velocity error.
        let tau = tracking_force(&p, v, Vec2::new(-3.0, 0.0), 0.0, dt);
        assert!((tau - Vec2::new(-5.0, 0.0)).norm() < 1e-12);
        // Beyond v_max the wanted velocity is clamped first.
        let tau = tracking_force(&p, Vec2::new(4.0, 0.0), Vec2::new(9.0, 0.0), 0.0, dt);
        assert!(tau.norm() < 1e-12);
    }

    #[test]
    fn a_body_force_does_not_turn_the_acceleration() {
        let mut p = RobotParams::report();
        p.body_force = Vec2::new(0.0, -2.0);
        p.inertia = Mat2::new(2.0, 0.0, 0.0, 1.0);
        p.tau0 = 4.0;
        let tau = tracking_force(&p, Vec2::zeros(), Vec2::new(3.0, 0.0), 0.0, 1.0 / 32.0);
        assert!((tau.norm() - 4.0).abs() < 1e-9, "{tau}");
        let a = p.inertia.try_inverse().unwrap() * (tau - p.body_force);
        assert!(a.y.abs() < 1e-12 && a.x > 0.0, "{a}");
    }
}
