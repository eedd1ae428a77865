//! The behaviours the report attributes to Mouton's planner, measured.

use newton_mouton::{Mouton, MoutonConfig};
use world::{ObstacleSpec, Outcome, Scenario, SimConfig, Simulator, Trace};

fn run(s: &Scenario) -> (world::EpisodeResult, Trace) {
    run_with(s, MoutonConfig::default())
}

fn run_with(s: &Scenario, c: MoutonConfig) -> (world::EpisodeResult, Trace) {
    let mut trace = Trace::new();
    let r = Simulator::run(s, &mut Mouton::new(c), SimConfig::default(), &mut trace);
    (r, trace)
}

fn one(x: f64, y: f64) -> Scenario {
    Scenario::report("one", vec![ObstacleSpec::fixed(x, y, 0.5)])
}

#[test]
fn it_cannot_pass_an_obstacle_on_the_line_but_passes_one_shifted_by_5_cm() {
    // Report 8.1.
    let (on_line, _) = run(&one(1.5, 1.5));
    assert_eq!(on_line.outcome, Outcome::TimedOut);
    assert!(on_line.final_distance > 3.0, "{}", on_line.final_distance);
    let (shifted, _) = run(&one(1.5, 1.45));
    assert_eq!(shifted.outcome, Outcome::Reached);
    assert!(shifted.steps < 200);
}

#[test]
fn it_accelerates_to_its_cap_and_oscillates_around_the_target() {
    // Report 3.2 remark and 5.1: undamped. No obstacle; the episode never completes.
    let mut s = Scenario::report("open", vec![]);
    s.completion_tolerance = 1e-9;
    s.max_steps = 320;
    let (_, trace) = run(&s);
    let top = trace.records.iter().map(|r| r.velocity.norm()).fold(0.0, f64::max);
    assert!((top - 4.0).abs() < 1e-9, "top speed {top}");
    // After the first pass the distance keeps swinging: count the passes through 0.2 m.
    let mut passes = 0;
    for w in trace.records.windows(2) {
        if (w[0].distance_to_target > 0.2) != (w[1].distance_to_target > 0.2) {
            passes += 1;
        }
    }
    let tail = &trace.records[trace.records.len() - 64..];
    let swing = tail.iter().map(|r| r.distance_to_target).fold(0.0, f64::max);
    assert!(passes >= 6, "{passes} crossings of 0.2 m");
    assert!(swing > 0.2, "still swinging {swing} m away in the last 2 s");
}

fn pocket_two() -> Scenario {
    Scenario::report("two", vec![ObstacleSpec::fixed(2.1, 1.5, 0.5), ObstacleSpec::fixed(1.5, 2.1, 0.5)])
}

fn pocket_three() -> Scenario {
    Scenario::report(
        "three",
        vec![
            ObstacleSpec::fixed(1.5, 2.4, 0.5),
            ObstacleSpec::fixed(2.4, 1.5, 0.5),
            ObstacleSpec::fixed(2.3, 2.3, 0.5),
        ],
    )
}

#[test]
fn it_escapes_the_pockets_through_ghosts_slowly() {
    // Report 8.2: Mouton enters the minimum, waits for ghosts, escapes; >4× slower than
    // Wilschut's 82 and 90 steps (as printed, golden traces).
    for (s, wilschut_steps) in [(pocket_two(), 82u64), (pocket_three(), 90)] {
        let (r, trace) = run(&s);
        assert_eq!(r.outcome, Outcome::Reached, "{}", s.name);
        let ghost_steps = trace.records.iter().filter(|x| x.flags.contains(newton_mouton::flags::GHOST)).count();
        assert!(ghost_steps > 32, "{}: ghosts in only {ghost_steps} steps", s.name);
        assert!(r.steps > 2 * wilschut_steps, "{}: {} steps", s.name, r.steps);
    }
    // The ghosts are what frees it from the three-obstacle pocket; from the two-obstacle one
    // it also wanders out without them, but more slowly (measured: 330 against 233 steps).
    let (r, _) = run_with(&pocket_three(), MoutonConfig { ghosts: false, ..MoutonConfig::default() });
    assert_eq!(r.outcome, Outcome::TimedOut);
    let (with, _) = run(&pocket_two());
    let (without, _) = run_with(&pocket_two(), MoutonConfig { ghosts: false, ..MoutonConfig::default() });
    assert!(without.steps > with.steps, "{} vs {}", without.steps, with.steps);
    let (three, _) = run(&pocket_three());
    assert!(three.steps > 4 * 90, "8.2.2: {} steps, report: over four times Wilschut's", three.steps);
}

#[test]
fn a_ghost_appears_after_one_second_of_being_stuck() {
    let (_, trace) = run(&pocket_two());
    let first_ghost = trace.records.iter().position(|r| r.flags.contains(newton_mouton::flags::GHOST)).unwrap();
    // The robot needs 1 s of log; the first ghost comes after at least 32 steps.
    assert!(first_ghost >= 32, "ghost at step {first_ghost}");
    // Before it, the robot had entered the pocket and stopped making progress.
    let before = &trace.records[first_ghost - 32..first_ghost];
    let moved = (before.last().unwrap().position - before[0].position).norm();
    assert!(moved < 1.0, "moved {moved} m in the second before the ghost");
}

#[test]
fn it_does_not_avoid_a_head_on_obstacle_at_full_speed() {
    // Report 3.3 and 8.3: the virtual obstacle moves as the robot reacts.
    let s = 8f64.sqrt();
    let head_on = Scenario::report("head-on", vec![ObstacleSpec::moving(7.1, 7.0, -s, -s, 0.5)]);
    let (r, _) = run(&head_on);
    assert_eq!(r.outcome, Outcome::Collided);
}

#[test]
fn it_cannot_settle_on_a_target_inside_an_influence_zone() {
    // Report 5.1 and 8.4: the barrier moves the minimum off the target.
    let (r, trace) = run(&one(4.0, 3.2));
    assert_ne!(r.outcome, Outcome::Reached);
    let tail = &trace.records[trace.records.len() - 320..];
    assert!(tail.iter().all(|x| x.distance_to_target > 0.1), "it came within 0.1 m in the last 10 s");
}
