//! ORCA's velocity lies outside every obstacle's velocity obstacle whenever its linear
//! program is feasible, which it is whenever the current velocity is outside them all (the
//! current velocity then satisfies every half-plane).

use orca::{Orca, OrcaConfig};
use proptest::prelude::*;
use world::{Field, Observation, ObstacleState, RobotParams, RobotState, TargetState, Vec2, VelocityPlanner};

/// Whether relative velocity `w` brings the robot within `contact` of an obstacle at offset
/// `d` (obstacle minus robot) within `horizon`: the truncated velocity obstacle.
fn in_velocity_obstacle(d: Vec2, w: Vec2, contact: f64, horizon: f64) -> bool {
    let ww = w.norm_squared();
    let t = if ww > 0.0 { (d.dot(&w) / ww).clamp(0.0, horizon) } else { 0.0 };
    (d - w * t).norm() < contact
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn the_velocity_avoids_every_velocity_obstacle(
        obstacles in proptest::collection::vec(
            (-4.0..4.0f64, -4.0..4.0f64, -1.0..1.0f64, -1.0..1.0f64, 0.1..0.5f64)
                .prop_map(|(x, y, vx, vy, r)| ObstacleState { position: Vec2::new(x, y), velocity: Vec2::new(vx, vy), radius: r }),
            1..8),
        vx in -2.0..2.0f64, vy in -2.0..2.0f64,
    ) {
        let limits = RobotParams { radius: 0.2, ..RobotParams::report() };
        let config = OrcaConfig::default();
        let v0 = Vec2::new(vx, vy);
        let contact = |o: &ObstacleState| o.radius + limits.radius;
        prop_assume!(obstacles.iter().all(|o| o.position.norm() > contact(o) + 0.05));
        let outside = |v: Vec2, margin: f64| obstacles.iter().all(|o| !in_velocity_obstacle(o.position, v - o.velocity, contact(o) - margin, config.time_horizon));
        // Feasible: the current velocity is outside every velocity obstacle, with room.
        prop_assume!(outside(v0, -0.02));
        let field = Field::REPORT;
        let obs = Observation {
            step: 1, time: 0.0, dt: 1.0 / 32.0,
            robot: RobotState { position: Vec2::zeros(), velocity: v0, ..RobotState::default() },
            limits: &limits,
            target: TargetState { position: Vec2::new(6.0, 1.0), velocity: Vec2::zeros() },
            obstacles: &obstacles, field: Some(&field), path: &[],
        };
        let mut orca = Orca::new(config);
        orca.reset(&obs);
        let v = orca.velocity(&obs).velocity;
        prop_assert!(v.norm() <= limits.v_max * (1.0 + 1e-5));
        // dodgy_2d works in f32: a millimetre of slack.
        prop_assert!(outside(v, 1e-3), "{v} enters a velocity obstacle (from {v0})");
    }
}

#[test]
fn with_no_obstacle_the_robot_goes_at_the_preferred_velocity() {
    let limits = RobotParams::report();
    let field = Field::REPORT;
    let obs = Observation {
        step: 0,
        time: 0.0,
        dt: 1.0 / 32.0,
        robot: RobotState::default(),
        limits: &limits,
        target: TargetState { position: Vec2::new(3.0, 4.0), velocity: Vec2::zeros() },
        obstacles: &[],
        field: Some(&field),
        path: &[],
    };
    let v = Orca::new(OrcaConfig::default()).avoiding_velocity(&obs);
    assert!((v - Vec2::new(2.4, 3.2)).norm() < 1e-5, "{v}");
}
