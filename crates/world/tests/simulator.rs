//! The simulator against closed-form motion, its limits, and swept collision detection.

use world::math::vec2;
use world::planner::{Command, Observation, Planner, StraightLine};
use world::sim::{Outcome, SimConfig, Simulator, Trace};
use world::{ObstacleSpec, Scenario, Vec2};

/// Commands the same force at every step.
struct Constant(Vec2);
impl world::PlannerInfo for Constant {
    fn name(&self) -> &str {
        "constant"
    }
}

impl Planner for Constant {
    fn reset(&mut self, _: &Observation<'_>) {}
    fn command(&mut self, _: &Observation<'_>) -> Command {
        Command::force(self.0)
    }
}

fn open_field() -> Scenario {
    let mut s = Scenario::report("open", vec![]);
    s.field = world::Field { left: -100.0, bottom: -100.0, right: 100.0, top: 100.0 };
    s.target.position = [90.0, 90.0];
    s
}

#[test]
fn constant_force_gives_closed_form_constant_acceleration_motion() {
    let mut s = open_field();
    s.robot.mass = 2.0;
    s.robot.inertia = Some([[2.0, 0.0], [0.0, 2.0]]);
    s.robot.body_force = [0.5, -0.25];
    s.robot.tau0 = Some(10.0);
    s.robot.a_max = 10.0;
    s.robot.v_max = 100.0;
    s.robot.velocity = [0.3, -0.2];
    s.max_steps = 64;
    let tau = vec2(3.0, 1.5);
    let a = (tau - vec2(0.5, -0.25)) / 2.0;
    let mut trace = Trace::new();
    let r = Simulator::run(&s, &mut Constant(tau), SimConfig::default(), &mut trace);
    assert_eq!(r.outcome, Outcome::TimedOut);
    assert_eq!(r.steps, 64);
    let v0 = vec2(0.3, -0.2);
    for rec in &trace.records {
        let t = rec.t;
        let p = v0 * t + a * (0.5 * t * t);
        let v = v0 + a * t;
        assert!((rec.position - p).norm() < 1e-12, "step {}: {:?} vs {:?}", rec.step, rec.position, p);
        assert!((rec.velocity - v).norm() < 1e-12);
        if rec.step > 0 {
            assert!((rec.acceleration - a).norm() < 1e-9);
            assert_eq!(rec.tau, tau);
        }
    }
    assert_eq!(trace.records.len(), 65);
}

#[test]
fn force_acceleration_and_speed_limits_hold() {
    let mut s = open_field();
    s.max_steps = 200;
    // Ask for 50 N: the world gives tau0 = 5 N, |a| = 5 m/s², and the speed stops at 4 m/s.
    let mut trace = Trace::new();
    Simulator::run(&s, &mut Constant(vec2(30.0, 40.0)), SimConfig::default(), &mut trace);
    let dir = vec2(0.6, 0.8);
    for rec in &trace.records[1..] {
        assert!((rec.tau.norm() - 5.0).abs() < 1e-12);
        assert!((rec.tau.normalize() - dir).norm() < 1e-12);
        assert!(rec.acceleration.norm() <= 5.0 * (1.0 + 1e-12));
        assert!(rec.velocity.norm() <= 4.0 * (1.0 + 1e-12));
    }
    // 4 m/s at 5 m/s² takes 0.8 s = 25.6 steps: capped from step 26 on.
    assert!(trace.records[25].velocity.norm() < 4.0);
    assert!((trace.records[26].velocity.norm() - 4.0).abs() < 1e-12);
    assert!((trace.records[100].velocity.norm() - 4.0).abs() < 1e-12);

    // An acceleration limit below tau0/m binds on its own.
    s.robot.a_max = 2.0;
    s.robot.tau0 = Some(5.0);
    Simulator::run(&s, &mut Constant(vec2(5.0, 0.0)), SimConfig::default(), &mut trace);
    assert!((trace.records[1].acceleration.norm() - 2.0).abs() < 1e-12);
}

#[test]
fn a_non_finite_command_is_counted_and_ignored() {
    let mut s = open_field();
    s.max_steps = 5;
    let mut trace = Trace::new();
    let r = Simulator::run(&s, &mut Constant(vec2(f64::NAN, 1.0)), SimConfig::default(), &mut trace);
    assert_eq!(r.invalid_commands, 5);
    assert!(trace.records.iter().all(|r| r.position == Vec2::zeros()));
}

/// A robot at rest, and an obstacle at 4 m/s that jumps over it between two samples.
fn crossing(offset: f64) -> Scenario {
    let mut s = Scenario::report("crossing", vec![ObstacleSpec::moving(0.93, 1.0 + offset, 4.0, 0.0, 0.01)]);
    s.robot.position = [1.0, 1.0];
    s.max_steps = 3;
    s
}

#[test]
fn a_fast_obstacle_crossing_between_samples_is_a_collision() {
    let s = crossing(0.005);
    let mut trace = Trace::new();
    let r = Simulator::run(&s, &mut Constant(Vec2::zeros()), SimConfig::default(), &mut trace);
    // Sampled clearances: 0.07 − 0.01 before, 0.055 − 0.01 after: both positive.
    assert!(trace.records[0].clearance.unwrap() > 0.05);
    assert!(trace.records[1].clearance.unwrap() > 0.04);
    assert_eq!(r.outcome, Outcome::Collided);
    assert_eq!(r.first_collision_step, Some(1));
    assert_eq!(r.steps, 1);
    assert!((r.min_clearance.unwrap() - (0.005 - 0.01)).abs() < 1e-12);

    // 0.02 m off the robot's line it passes at 0.01 m clearance: no collision.
    let r = Simulator::run(&crossing(0.02), &mut Constant(Vec2::zeros()), SimConfig::default(), &mut trace);
    assert_eq!(r.outcome, Outcome::TimedOut);
    assert!((r.min_clearance.unwrap() - 0.01).abs() < 1e-12);
}

#[test]
fn without_stop_on_collision_the_robot_drives_through_and_both_are_recorded() {
    let s = Scenario::report("through", vec![ObstacleSpec::fixed(2.0, 2.0, 0.5)]);
    let mut trace = Trace::new();
    let cfg = SimConfig { stop_on_collision: false, ..SimConfig::default() };
    let r = Simulator::run(&s, &mut StraightLine, cfg, &mut trace);
    assert!(r.reached && r.collided);
    assert_eq!(r.outcome, Outcome::Collided);
    let stopped = Simulator::run(&s, &mut StraightLine, SimConfig::default(), &mut trace);
    assert_eq!(stopped.outcome, Outcome::Collided);
    assert!(!stopped.reached);
    assert!(stopped.steps < r.steps);
    assert_eq!(stopped.first_collision_step, r.first_collision_step);
}

#[test]
fn the_straight_line_planner_reaches_an_open_target_and_the_rules_differ_by_one_step() {
    let s = Scenario::report("open", vec![]);
    let mut trace = Trace::new();
    let after = Simulator::run(&s, &mut StraightLine, SimConfig::default(), &mut trace);
    assert_eq!(after.outcome, Outcome::Reached);
    assert!(trace.records.last().unwrap().distance_to_target <= 0.1);
    assert!(trace.records[trace.records.len() - 2].distance_to_target > 0.1);
    let cfg = SimConfig { completion: world::CompletionRule::BeforeStep, ..SimConfig::default() };
    let before = Simulator::run(&s, &mut StraightLine, cfg, &mut trace);
    assert_eq!(before.steps, after.steps + 1);
}

#[test]
fn time_outside_the_field_is_recorded() {
    let mut s = Scenario::report("out", vec![]);
    s.target.position = [4.9, 0.0];
    s.robot.position = [0.0, 0.0];
    let mut trace = Trace::new();
    // Straight at a target on the bottom edge: the robot overshoots along the edge, never below it.
    let r = Simulator::run(&s, &mut StraightLine, SimConfig::default(), &mut trace);
    assert_eq!(r.time_outside_field, 0.0);
    // Pushed downwards, it leaves the field at once and stays out.
    s.max_steps = 32;
    let r = Simulator::run(&s, &mut Constant(vec2(0.0, -5.0)), SimConfig::default(), &mut trace);
    assert_eq!(r.time_outside_field, 1.0);
}

#[test]
fn a_moving_target_and_obstacles_advance_by_v_dt() {
    let mut s = Scenario::report("moving", vec![ObstacleSpec::moving(3.0, 1.0, -1.0, 0.5, 0.2)]);
    s.target.velocity = [-0.5, 0.0];
    s.max_steps = 10;
    let mut sim = Simulator::new(&s, &mut Constant(Vec2::zeros()), SimConfig::default());
    for _ in 0..10 {
        sim.step(&mut Constant(Vec2::zeros()));
    }
    let t = 10.0 / 32.0;
    assert!((sim.target().position - vec2(4.0 - 0.5 * t, 4.0)).norm() < 1e-12);
    assert!((sim.obstacles()[0].position - vec2(3.0 - t, 1.0 + 0.5 * t)).norm() < 1e-12);
    assert_eq!(sim.finished(), Some(Outcome::TimedOut));
}

#[test]
fn a_settling_window_runs_on_past_arrival_and_judges_contacts_in_it() {
    // An obstacle just beyond the target, in the straight-line planner's overshoot.
    let mut s = Scenario::report("settle", vec![ObstacleSpec::fixed(4.45, 4.45, 0.2)]);
    s.max_steps = 2000;
    let mut trace = Trace::new();
    let ends = Simulator::run(&s, &mut StraightLine, SimConfig::default(), &mut trace);
    assert_eq!(ends.outcome, Outcome::Reached);
    assert_eq!(ends.arrival_step, Some(ends.steps));
    let task = world::metrics::MetricsWorkspace::new().metrics(&trace, &ends, &s.robot.params());

    let cfg = SimConfig { settle_steps: 64, ..SimConfig::default() };
    let on = Simulator::run(&s, &mut StraightLine, cfg, &mut trace);
    assert!(on.reached && on.collided, "{on:?}");
    assert_eq!(on.outcome, Outcome::Collided);
    assert_eq!(on.arrival_step, ends.arrival_step);
    assert!(on.steps > ends.steps && on.steps <= ends.steps + 64);
    // The task's measures stop at the arrival; the clearance covers the window.
    let m = world::metrics::MetricsWorkspace::new().metrics(&trace, &on, &s.robot.params());
    assert_eq!(m.completion_time, task.completion_time);
    assert_eq!(m.path_length, task.path_length);
    assert!(m.min_clearance.unwrap() < 0.0 && task.min_clearance.unwrap() > 0.0);

    // With nothing in the way, the window runs out and the outcome is `Reached`.
    let open = Scenario { max_steps: 2000, ..Scenario::report("open", vec![]) };
    let r = Simulator::run(&open, &mut StraightLine, cfg, &mut trace);
    assert_eq!(r.outcome, Outcome::Reached);
    assert_eq!(r.steps, r.arrival_step.unwrap() + 64);
}
