//! The speed term: past the target at speed, `magnitude` keeps its speed and flies on round
//! a wide circle; `progress` pays for speed away from the target and turns back.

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
}

#[test]
fn toward_the_target_the_two_terms_agree() {
    // A robot heading for the target from afar: no sample moves away, the choices are equal.
    let mut s = overshoot();
    s.robot.position = [0.0, 2.0];
    let choose = |term| {
        let mut p = VelocityControl::new(Dwa::new(DwaConfig { speed_term: term, ..DwaConfig::default() }));
        let mut trace = Trace::new();
        let mut sim = Simulator::new(&s, &mut p, SimConfig::default());
        for _ in 0..10 {
            trace.records.push(sim.step(&mut p));
        }
        trace.records.iter().map(|r| r.velocity).collect::<Vec<_>>()
    };
    assert_eq!(choose(SpeedTerm::Progress), choose(SpeedTerm::Magnitude));
}
