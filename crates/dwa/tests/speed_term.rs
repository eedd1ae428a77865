//! The speed term: past the target at speed, `magnitude` keeps its speed and flies on round
//! a wide circle; `progress` pays for speed away from the target and turns back;
//! `progress-near`, the default, is `progress` within a full-speed turn's radius of the
//! target and `magnitude` beyond it.

use dwa::{Dwa, DwaConfig, SpeedTerm};
use world::{Outcome, Scenario, SimConfig, Simulator, Trace, VelocityControl};

/// An empty field; the robot 0.3 m past the target, moving away from it at 2 m/s.
fn overshoot() -> Scenario {
    let mut s = Scenario::report("past the target", vec![]);
    s.target.position = [2.0, 2.0];
    s.robot.position = [2.3, 2.0];
    s.robot.velocity = [2.0, 0.0];
    s.max_steps = 320;
    s
}

fn run(term: SpeedTerm) -> (Outcome, f64, f64) {
    let s = overshoot();
    let mut p = VelocityControl::new(Dwa::new(DwaConfig { speed_term: term, ..DwaConfig::default() }));
    let mut trace = Trace::new();
    let r = Simulator::run(&s, &mut p, SimConfig::default(), &mut trace);
    let farthest = trace.records.iter().map(|x| x.distance_to_target).fold(0.0, f64::max);
    (r.outcome, r.arrival_step.map_or(f64::INFINITY, |k| k as f64 * s.dt), farthest)
}

#[test]
fn progress_turns_back_to_the_target_magnitude_flies_on() {
    // Measured: progress arrives at 1.97 s, never more than 0.74 m away; magnitude at 6.28 s,
    // after a loop 8 m out (its v_stop grows with the distance, and speed counts in any
    // direction).
    let (outcome, arrival, farthest) = run(SpeedTerm::Progress);
    assert_eq!(outcome, Outcome::Reached);
    assert!(arrival < 2.5 && farthest < 1.0, "progress: arrival {arrival} s, {farthest} m out");
    let (_, arrival, farthest) = run(SpeedTerm::Magnitude);
    assert!(arrival > 5.0 && farthest > 5.0, "magnitude: arrival {arrival} s, {farthest} m out");
    // 0.3 m out lies well within the 3.2 m of a full-speed turn (4 m/s, 5 m/s²).
    let (outcome, arrival, farthest) = run(SpeedTerm::ProgressNear);
    assert_eq!(outcome, Outcome::Reached);
    assert!(arrival < 2.5 && farthest < 1.0, "progress-near: arrival {arrival} s, {farthest} m out");
    assert_eq!(DwaConfig::default().speed_term, SpeedTerm::ProgressNear);
}

/// The velocities of the first ten steps of `s` with the speed term `term`.
fn first_steps(s: &Scenario, term: SpeedTerm) -> Vec<world::Vec2> {
    let mut p = VelocityControl::new(Dwa::new(DwaConfig { speed_term: term, ..DwaConfig::default() }));
    let mut sim = Simulator::new(s, &mut p, SimConfig::default());
    (0..10).map(|_| sim.step(&mut p).velocity).collect()
}

#[test]
fn beyond_a_full_speed_turn_of_the_target_progress_near_is_magnitude() {
    // 5.5 m from the target (a full-speed turn takes 3.2 m), moving away from it at 1 m/s,
    // as on a detour.
    let mut s = overshoot();
    s.robot.position = [7.5, 2.0];
    s.robot.velocity = [1.0, 0.0];
    let magnitude = first_steps(&s, SpeedTerm::Magnitude);
    assert_eq!(first_steps(&s, SpeedTerm::ProgressNear), magnitude);
    // `progress` does pay for that speed: the comparison can fail.
    assert_ne!(first_steps(&s, SpeedTerm::Progress), magnitude);
}

#[test]
fn toward_the_target_the_two_terms_agree() {
    // A robot heading for the target from afar: no sample moves away, the choices are equal.
    let mut s = overshoot();
    s.robot.position = [0.0, 2.0];
    let magnitude = first_steps(&s, SpeedTerm::Magnitude);
    assert_eq!(first_steps(&s, SpeedTerm::Progress), magnitude);
    assert_eq!(first_steps(&s, SpeedTerm::ProgressNear), magnitude);
}
