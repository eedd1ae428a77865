//! The hindsight bound: arrival times worked out by hand, a crossing obstacle dodged by a
//! path that keeps clear at every layer and that the simulator's robot follows without
//! contact, and the two readings in order.

use proptest::prelude::*;
use spacetime::hindsight::top_speed;
use spacetime::{hindsight, Bound, HindsightConfig, PathFollower};
use world::planner::StraightLine;
use world::{Field, ObstacleSpec, Outcome, Real, Scenario, SimConfig, Simulator, Trace, Vec2, VelocityControl};

mod common;
use common::corridor;

#[test]
fn an_empty_world_is_crossed_in_the_straight_line_time() {
    let s = corridor(vec![]);
    let config = HindsightConfig::default();
    // Conservative: the goal is a cell inside the tolerance, x ≥ 11 − 0.95, 9.05 m away,
    // which at 0.05 m a layer is 181 layers of 0.1 s.
    let h = hindsight(&s, Bound::Conservative, &config);
    assert_eq!(h.arrival, Some(18.1));
    assert_eq!(h.path.len(), 182);
    assert_eq!(h.path[0], Vec2::new(1.0, 2.0));
    let end = *h.path.last().unwrap();
    assert!((end - Vec2::new(11.0, 2.0)).norm() <= 0.95 + 1e-9, "{end}");
    // Optimistic: any cell centre within 1 + 0.035 m, the first at x = 10, 9 m away: 180
    // layers, each a cell's travel at the simulator's top speed, 0.5 + ½·2/32 = 0.53125 m/s.
    let h = hindsight(&s, Bound::Optimistic, &config);
    let layer = 0.05 / 0.53125;
    assert!((h.arrival.unwrap() - 180.0 * layer).abs() < 1e-9, "{:?}", h.arrival);
    assert!((h.layer_dt - layer).abs() < 1e-15);
    // No robot of the simulator beats it: the straight line, at full force from the start.
    let r = Simulator::run(&s, &mut StraightLine, SimConfig::default(), &mut Trace::new());
    assert_eq!(r.outcome, Outcome::Reached);
    assert!(r.arrival_step.unwrap() as Real * s.dt >= h.arrival.unwrap(), "{:?} steps", r.arrival_step);
}

/// An obstacle (radius 0.5 m, 1.5 m/s) that crosses the corridor where and when a robot
/// driving straight at full speed would be.
fn crossing() -> Scenario {
    // The robot reaches x = 6 after about 10.25 s; the obstacle crosses y = 2 at x = 6 then.
    corridor(vec![ObstacleSpec::moving(6.0, 2.0 - 1.5 * 10.25, 0.0, 1.5, 0.5)])
}

#[test]
fn a_crossing_obstacle_is_dodged_by_a_path_that_keeps_clear() {
    let s = crossing();
    let mut straight = StraightLine;
    let blind = Simulator::run(&s, &mut straight, SimConfig::default(), &mut Trace::new());
    assert_eq!(blind.outcome, Outcome::Collided, "the straight line must meet the obstacle");

    let config = HindsightConfig::default();
    let h = hindsight(&s, Bound::Conservative, &config);
    assert!(h.arrival.is_some());
    let o = &s.obstacles[0];
    let speed = top_speed(o);
    for (k, p) in h.path.iter().enumerate() {
        let t = k as Real * config.layer_dt;
        let centre = Vec2::from(o.centre) + Vec2::new(0.0, 1.5) * t;
        // Clear of the obstacle by the grown radius at every layer.
        let clear = s.robot.radius + o.radius + 0.5 * speed * config.layer_dt + config.tracking_margin;
        assert!((p - centre).norm() >= clear - 1e-9, "layer {k}: {} from the obstacle", (p - centre).norm());
    }
    let mut follower = VelocityControl::new(PathFollower::new(&h));
    let r = Simulator::run(&s, &mut follower, SimConfig::default(), &mut Trace::new());
    assert_eq!(r.outcome, Outcome::Reached);
    assert!(r.min_clearance.unwrap() > 0.0, "{:?}", r.min_clearance);
    let free = hindsight(&corridor(vec![]), Bound::Conservative, &config).arrival.unwrap();
    assert!(h.arrival.unwrap() > free, "the dodge costs time: {:?} vs {free}", h.arrival);
}

#[test]
fn an_obstacle_faster_than_the_robot_on_its_only_way_blocks_arrival() {
    // A one-lane corridor (0.6 m wide for a 0.54 m robot) with an obstacle coming down it
    // head-on at twice the robot's speed: no way past.
    let mut s = corridor(vec![ObstacleSpec::moving(11.0, 2.0, -1.0, 0.0, 0.25)]);
    s.field = Field { left: 0.0, bottom: 1.7, right: 12.0, top: 2.3 };
    for bound in [Bound::Optimistic, Bound::Conservative] {
        let h = hindsight(&s, bound, &HindsightConfig::default());
        assert_eq!(h.arrival, None, "{bound:?}");
        assert!(h.path.is_empty());
    }
}

#[test]
fn a_keyframed_obstacle_moves_as_its_spline_says() {
    let o = ObstacleSpec::keyframed(4.0, vec![[0.0, 0.0, 0.0], [2.0, 2.0, 0.0], [4.0, 4.0, 0.0]], 0.5);
    // 1 m/s along x throughout (the spline through evenly spaced keys is a straight line).
    assert!((top_speed(&o) - 1.05).abs() < 1e-9, "{}", top_speed(&o));
    assert!((top_speed(&ObstacleSpec::moving(0.0, 0.0, 3.0, 4.0, 0.1)) - 5.0).abs() < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// The optimistic reading never arrives later than the conservative one, and it arrives
    /// whenever the conservative one does.
    #[test]
    fn the_optimistic_reading_is_never_later(
        obstacles in prop::collection::vec((2.0..10.0f64, 0.5..3.5f64, -1.5..1.5f64, -1.5..1.5f64, 0.1..0.5f64), 0..6),
    ) {
        let s = corridor(obstacles.iter().map(|&(x, y, vx, vy, r)| ObstacleSpec::moving(x, y, vx, vy, r)).collect());
        let config = HindsightConfig::default();
        let o = hindsight(&s, Bound::Optimistic, &config).arrival;
        let c = hindsight(&s, Bound::Conservative, &config).arrival;
        if let Some(c) = c {
            prop_assert!(o.is_some_and(|o| o <= c + 1e-9), "optimistic {:?}, conservative {}", o, c);
        }
    }
}
