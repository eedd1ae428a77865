//! Prediction by replay: a looping obstacle is predicted to within centimetres once it has
//! come round, an obstacle that never repeats is left to constant velocity, a lag is dropped
//! when the motion changes; the planner watches first, and stops watching once it has learnt.

use spacetime::planner::WATCHING;
use spacetime::{Replay, ReplayConfig, SpaceTime, SpaceTimeConfig};
use world::{ObstacleSpec, ObstacleState, Outcome, Real, SimConfig, Simulator, Trace, Vec2, VelocityControl};

mod common;
use common::corridor;

const DT: Real = 1.0 / 32.0;
const HORIZON: Real = 4.0;

/// A loop through four keyframes with a period that is no whole number of steps.
fn looping() -> ObstacleSpec {
    let keys = vec![[0.0, 0.0, 0.0], [2.6, 3.0, 0.0], [5.1, 3.0, 2.0], [7.7, 0.0, 2.0]];
    ObstacleSpec::keyframed(10.13, keys, 0.5)
}

/// Feeds `spec`'s states for `seconds` into `replay`; returns the states it went through.
fn feed(replay: &mut Replay, spec: &ObstacleSpec, seconds: Real) -> Vec<ObstacleState> {
    let mut state = spec.initial_state();
    let mut states = vec![state];
    replay.observe(&[state]);
    for k in 1..=(seconds / DT).round() as u32 {
        spec.advance(&mut state, DT, Real::from(k) * DT);
        states.push(state);
        replay.observe(&[state]);
    }
    states
}

#[test]
fn a_looping_obstacle_is_replayed_to_within_centimetres_where_constant_velocity_is_metres_off() {
    let spec = looping();
    let mut replay = Replay::new(ReplayConfig::default());
    replay.reset(1, DT, HORIZON);
    // Less than a loop and the horizon: nothing to replay yet.
    feed(&mut replay, &spec, 8.0);
    assert_eq!(replay.replayed(), 0);

    let mut replay = Replay::new(ReplayConfig::default());
    replay.reset(1, DT, HORIZON);
    let states = feed(&mut replay, &spec, 30.0);
    assert_eq!(replay.replayed(), 1, "after nearly three loops the lag must hold");
    let now = *states.last().unwrap();
    let (mut worst_replay, mut worst_cv): (Real, Real) = (0.0, 0.0);
    for ahead in [0.5, 1.0, 2.0, 3.0, HORIZON] {
        let truth = spec.initial_state();
        let mut truth_state = truth;
        spec.advance(&mut truth_state, DT, 30.0 + ahead);
        let predicted = replay.predict(0, now.position, ahead).expect("within the horizon");
        worst_replay = worst_replay.max((predicted - truth_state.position).norm());
        worst_cv = worst_cv.max((now.position + now.velocity * ahead - truth_state.position).norm());
    }
    // The lag is a whole number of steps; the period is not: off by up to half a step of
    // the obstacle's motion (about 1.2 m/s here), and the spline's own drift within it.
    assert!(worst_replay < 0.05, "replay {worst_replay} m off");
    assert!(worst_cv > 1.0, "constant velocity only {worst_cv} m off: the test shows nothing");
    // Further ahead than one recurrence (10.13 s), the history holds nothing to replay.
    assert!(replay.predict(0, now.position, 9.5).is_some());
    assert!(replay.predict(0, now.position, 10.5).is_none());
}

#[test]
fn an_obstacle_on_a_straight_line_never_repeats_and_one_at_rest_stays_put() {
    let mut replay = Replay::new(ReplayConfig::default());
    replay.reset(1, DT, HORIZON);
    feed(&mut replay, &ObstacleSpec::moving(0.0, 0.0, 0.7, 0.2, 0.5), 40.0);
    assert_eq!(replay.replayed(), 0);

    let mut replay = Replay::new(ReplayConfig::default());
    replay.reset(1, DT, HORIZON);
    feed(&mut replay, &ObstacleSpec::fixed(3.0, 1.0, 0.5), 3.0);
    assert_eq!(replay.replayed(), 0, "a lag shorter than min_lag and the horizon is no recurrence");
    feed(&mut replay, &ObstacleSpec::fixed(3.0, 1.0, 0.5), 8.0);
    assert_eq!(replay.replayed(), 1);
    assert_eq!(replay.predict(0, Vec2::new(3.0, 1.0), 2.0), Some(Vec2::new(3.0, 1.0)));
}

#[test]
fn a_lag_is_dropped_when_the_motion_changes_and_the_histories_restart_with_new_obstacles() {
    let spec = looping();
    let mut replay = Replay::new(ReplayConfig::default());
    replay.reset(1, DT, HORIZON);
    let states = feed(&mut replay, &spec, 30.0);
    assert_eq!(replay.replayed(), 1);
    // The obstacle leaves its loop along its tangent: within a few steps its state no
    // longer matches the loop's, and no other lag is found.
    let mut off = *states.last().unwrap();
    off.velocity *= 1.5;
    for _ in 0..32 {
        off.position += off.velocity * DT;
        replay.observe(&[off]);
    }
    assert_eq!(replay.replayed(), 0);
    assert!(replay.predict(0, off.position, 1.0).is_none());

    // Two obstacles where there was one: nothing learnt about the first holds.
    let mut replay = Replay::new(ReplayConfig::default());
    replay.reset(1, DT, HORIZON);
    let states = feed(&mut replay, &spec, 30.0);
    let last = *states.last().unwrap();
    replay.observe(&[last, last]);
    assert_eq!(replay.replayed(), 0);
}

#[test]
fn bad_constants_are_refused_by_name() {
    let c = SpaceTimeConfig {
        replay: Some(ReplayConfig { min_lag: 200.0, ..ReplayConfig::default() }),
        ..SpaceTimeConfig::default()
    };
    assert!(c.validate().unwrap_err().to_string().contains("replay.min_lag"));
    let c = SpaceTimeConfig { observe_first: -1.0, ..SpaceTimeConfig::default() };
    assert!(c.validate().unwrap_err().to_string().contains("observe_first"));
    let c: SpaceTimeConfig = serde_json::from_str(r#"{"replay": {"growth": 0.02}, "observe_first": 15}"#).unwrap();
    assert_eq!(c.replay.unwrap().growth, 0.02);
    assert_eq!(c.replay.unwrap().min_lag, ReplayConfig::default().min_lag);
    let c: SpaceTimeConfig = serde_json::from_str(r#"{"replay": true}"#).unwrap();
    assert_eq!(c.replay, Some(ReplayConfig::default()));
}

/// The first step at which the robot has moved, and the steps flagged `watching`.
fn watch(config: SpaceTimeConfig, obstacles: Vec<ObstacleSpec>) -> (Outcome, usize, usize) {
    let s = corridor(obstacles);
    let mut trace = Trace::new();
    let mut planner = VelocityControl::new(SpaceTime::new(config));
    let r = Simulator::run(&s, &mut planner, SimConfig::default(), &mut trace);
    let start = trace.records[0].position;
    let moved = trace.records.iter().position(|k| (k.position - start).norm() > 1e-9).unwrap();
    let watching = trace.records.iter().filter(|k| k.flags.contains(WATCHING)).count();
    (r.outcome, moved, watching)
}

#[test]
fn the_planner_watches_first_and_stops_watching_once_every_obstacle_is_replayed() {
    let aside = || vec![ObstacleSpec::fixed(6.0, 3.6, 0.2)];
    // Without replay it watches the whole time it was given, standing still, then goes.
    let (outcome, moved, watching) =
        watch(SpaceTimeConfig { observe_first: 10.0, ..SpaceTimeConfig::default() }, aside());
    assert_eq!(outcome, Outcome::Reached);
    assert_eq!(watching, 320);
    assert!((320..=322).contains(&moved), "moved at step {moved}");

    // With replay the obstacle at rest is learnt once its lag can cover the horizon (5 s
    // and 4 s: the longer), and the watch ends there, long before its 30 s.
    let config =
        SpaceTimeConfig { observe_first: 30.0, replay: Some(ReplayConfig::default()), ..SpaceTimeConfig::default() };
    let (outcome, moved, watching) = watch(config, aside());
    assert_eq!(outcome, Outcome::Reached);
    assert!((160..=170).contains(&watching), "watched {watching} steps");
    assert!(moved >= watching && moved <= watching + 2, "moved at step {moved}");

    // Watching where an obstacle will come, it steps out of the way and back.
    let (outcome, _, watching) = watch(
        SpaceTimeConfig { observe_first: 10.0, ..SpaceTimeConfig::default() },
        vec![ObstacleSpec::moving(1.0, -8.0, 0.0, 1.5, 0.4)],
    );
    assert_eq!(outcome, Outcome::Reached);
    assert_eq!(watching, 320);
}
