//! DWA never picks a sample that its own rollout says collides, checked against an
//! independent, densely sampled rollout.

use dwa::{Dwa, DwaConfig, Reject};
use proptest::prelude::*;
use world::{Field, Observation, ObstacleState, RobotParams, RobotState, TargetState, Vec2};

/// The first time in `[0, horizon]`, sampled every millisecond, at which the robot at
/// constant velocity `v` touches an obstacle moving at its own velocity.
fn sampled_contact(p: Vec2, v: Vec2, obstacles: &[ObstacleState], reach: f64, horizon: f64) -> Option<f64> {
    let n = (horizon * 1000.0) as u32;
    (0..=n)
        .map(|k| f64::from(k) / 1000.0)
        .find(|t| obstacles.iter().any(|o| ((p + v * *t) - (o.position + o.velocity * *t)).norm() < o.radius + reach))
}

fn scene() -> impl Strategy<Value = (Vec2, Vec2, Vec<ObstacleState>)> {
    let obstacle =
        (-3.0..3.0f64, -3.0..3.0f64, -1.0..1.0f64, -1.0..1.0f64, 0.1..0.6f64).prop_map(|(x, y, vx, vy, r)| {
            ObstacleState { position: Vec2::new(x, y), velocity: Vec2::new(vx, vy), radius: r }
        });
    (-1.0..1.0f64, -1.0..1.0f64, -2.0..2.0f64, -2.0..2.0f64, proptest::collection::vec(obstacle, 1..8))
        .prop_map(|(px, py, vx, vy, obs)| (Vec2::new(px, py), Vec2::new(vx, vy), obs))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn the_choice_is_admissible_by_an_independent_rollout((p, v0, obstacles) in scene(), braking in any::<bool>()) {
        // Only robots that are not in contact already.
        prop_assume!(obstacles.iter().all(|o| (p - o.position).norm() > o.radius + 0.3));
        let limits = RobotParams { radius: 0.2, ..RobotParams::report() };
        let field = Field::REPORT;
        let obs = Observation {
            step: 3, time: 0.1, dt: 1.0 / 32.0,
            robot: RobotState { position: p, velocity: v0, ..RobotState::default() },
            limits: &limits,
            target: TargetState { position: Vec2::new(4.0, 4.0), velocity: Vec2::zeros() },
            obstacles: &obstacles, field: Some(&field), path: &[],
        };
        let reject = if braking { Reject::Braking } else { Reject::Horizon };
        let config = DwaConfig { reject, ..DwaConfig::default() };
        let mut dwa = Dwa::new(config);
        let (choice, found) = dwa.choose(&obs);
        prop_assert!(choice.samples > 100);
        if found {
            let v = choice.velocity;
            let contact = sampled_contact(p, v, &obstacles, limits.radius, config.horizon);
            match reject {
                Reject::Horizon => prop_assert!(contact.is_none(), "{v} touches at {contact:?}"),
                Reject::Braking => {
                    let speed = v.norm();
                    let stop = speed * speed / (2.0 * limits.a_max) + speed * obs.dt;
                    if let Some(t) = contact {
                        prop_assert!(speed * t > stop - 1e-3, "{v}: contact after {} m, stops in {stop} m", speed * t);
                    }
                }
            }
        } else {
            // Flagged: no sample was admissible, and the rollout agrees about the chosen one.
            let r = dwa.rollout_of(&obs, choice.velocity);
            prop_assert!(dwa.rejects(&r, choice.velocity.norm(), limits.a_max));
        }
    }
}

#[test]
fn a_wall_ahead_makes_the_fast_samples_inadmissible() {
    let limits = RobotParams::report();
    let field = Field::REPORT;
    let wall: Vec<ObstacleState> = (0..40)
        .map(|k| ObstacleState {
            position: Vec2::new(1.1, -2.0 + 0.1 * f64::from(k)),
            velocity: Vec2::zeros(),
            radius: 0.1,
        })
        .collect();
    let obs = Observation {
        step: 0,
        time: 0.0,
        dt: 1.0 / 32.0,
        robot: RobotState { position: Vec2::zeros(), velocity: Vec2::new(3.0, 0.0), ..RobotState::default() },
        limits: &limits,
        target: TargetState { position: Vec2::new(4.0, 0.0), velocity: Vec2::zeros() },
        obstacles: &wall,
        field: Some(&field),
        path: &[],
    };
    let mut dwa = Dwa::new(DwaConfig::default());
    let (choice, found) = dwa.choose(&obs);
    // At 3 m/s the robot needs 0.99 m to stop (a step to react, then a_max) and has 1 m:
    // the faster samples of the window are dropped, the slower ones kept.
    assert!(found && choice.admissible < choice.samples, "{choice:?}");
    let near: Vec<ObstacleState> =
        wall.iter().map(|o| ObstacleState { position: o.position - Vec2::new(0.5, 0.0), ..*o }).collect();
    let (choice, found) = dwa.choose(&Observation { obstacles: &near, ..obs });
    // 0.5 m left: no sample can stop in time; the least bad one is flagged.
    assert!(!found && choice.admissible == 0, "{choice:?}");
}
