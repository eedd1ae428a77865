//! The `spacetime` planner in the simulator: it dodges what a straight line meets, it says
//! when its way is doomed, it holds its command between plans, and it refuses bad constants.

use spacetime::planner::DOOMED;
use spacetime::{hindsight, Bound, HindsightConfig, SpaceTime, SpaceTimeConfig};
use world::planner::StraightLine;
use world::{
    Observation, ObstacleSpec, Outcome, Planner, Scenario, SimConfig, Simulator, Trace, VelocityControl,
    VelocityPlanner,
};

mod common;
use common::corridor;

fn run(s: &Scenario, p: &mut dyn Planner) -> (world::EpisodeResult, Trace) {
    let mut trace = Trace::new();
    let r = Simulator::run(s, p, SimConfig::default(), &mut trace);
    (r, trace)
}

#[test]
fn it_dodges_obstacles_a_straight_line_meets() {
    // Crossing at 1.5 m/s where and when the straight line is; head-on at 1 m/s; from behind
    // at 1 m/s.
    for obstacle in [
        ObstacleSpec::moving(6.0, 2.0 - 1.5 * 10.25, 0.0, 1.5, 0.5),
        ObstacleSpec::moving(11.5, 2.0, -1.0, 0.0, 0.5),
        ObstacleSpec::moving(-3.0, 2.0, 1.0, 0.0, 0.5),
    ] {
        let s = corridor(vec![obstacle.clone()]);
        let (blind, _) = run(&s, &mut StraightLine);
        assert_eq!(blind.outcome, Outcome::Collided, "{obstacle:?}: the straight line must meet it");
        let (r, trace) = run(&s, &mut VelocityControl::new(SpaceTime::new(SpaceTimeConfig::default())));
        assert_eq!(r.outcome, Outcome::Reached, "{obstacle:?}");
        assert!(trace.records.iter().all(|k| k.flags.0 == 0), "{obstacle:?}: flagged while it had a free way");
        // No planner beats the bound of a robot that knows the future.
        let bound = hindsight(&s, Bound::Optimistic, &HindsightConfig::default()).arrival.unwrap();
        let arrival = r.arrival_step.unwrap() as f64 * s.dt;
        assert!(arrival >= bound, "{obstacle:?}: arrived at {arrival} s, the bound says {bound} s");
    }
}

#[test]
fn a_way_blocked_everywhere_is_flagged_doomed_before_the_contact() {
    // Eight cylinders closing in from 3 m at 2 m/s: no way out for a 0.5 m/s robot.
    let ring = (0..8)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_4 * f64::from(k);
            let (s, c) = a.sin_cos();
            ObstacleSpec::moving(6.0 + 3.0 * c, 2.0 + 3.0 * s, -2.0 * c, -2.0 * s, 0.5)
        })
        .collect();
    let mut s = corridor(ring);
    s.robot.position = [6.0, 2.0];
    let (r, trace) = run(&s, &mut VelocityControl::new(SpaceTime::new(SpaceTimeConfig::default())));
    assert_eq!(r.outcome, Outcome::Collided);
    let first_doomed = trace.records.iter().position(|k| k.flags.0 & DOOMED.0 != 0).expect("never flagged doomed");
    assert!(first_doomed < trace.records.len() - 1, "flagged only at the contact");
}

/// The planner, with every velocity it commands written down.
struct Recorded(SpaceTime, Vec<world::Vec2>);

impl world::PlannerInfo for Recorded {
    fn name(&self) -> &str {
        self.0.name()
    }
}

impl VelocityPlanner for Recorded {
    fn reset(&mut self, initial: &Observation<'_>) {
        self.0.reset(initial);
    }
    fn velocity(&mut self, obs: &Observation<'_>) -> world::VelocityCommand {
        let v = self.0.velocity(obs);
        self.1.push(v.velocity);
        v
    }
}

#[test]
fn between_plans_the_last_command_holds() {
    let s = corridor(vec![ObstacleSpec::moving(4.0, 0.0, 0.0, 0.5, 0.5)]);
    let config = SpaceTimeConfig { replan_every: 4, ..SpaceTimeConfig::default() };
    let mut p = VelocityControl::new(Recorded(SpaceTime::new(config), Vec::new()));
    let mut sim = Simulator::new(&s, &mut p, SimConfig::default());
    for _ in 0..200 {
        sim.step(&mut p);
    }
    let commands = &p.inner.1;
    assert_eq!(commands.len(), 200);
    let mut changes = 0;
    for k in 1..commands.len() {
        if k % 4 != 0 {
            assert_eq!(commands[k], commands[k - 1], "step {k}");
        } else {
            changes += usize::from(commands[k] != commands[k - 1]);
        }
    }
    assert!(changes > 0, "the command never changed at a plan");
}

#[test]
fn bad_constants_are_refused_by_name() {
    let bad = [
        (SpaceTimeConfig { replan_every: 0, ..SpaceTimeConfig::default() }, "replan_every"),
        (SpaceTimeConfig { horizon: 0.1, ..SpaceTimeConfig::default() }, "horizon"),
        (SpaceTimeConfig { cell: 0.0, ..SpaceTimeConfig::default() }, "cell"),
        (SpaceTimeConfig { margin: f64::NAN, ..SpaceTimeConfig::default() }, "margin"),
    ];
    assert!(SpaceTimeConfig::default().validate().is_ok());
    for (config, field) in bad {
        let e = config.validate().expect_err(field);
        assert!(e.to_string().contains(field), "{e}");
    }
}

/// Pinned against a cylinder on its left with another coming at 2 m/s from the right, along
/// the line through both, and margins so wide that no way lasts the horizon: fleeing the
/// nearest surface runs into the one coming (at 1.4 s); evading looks at the next two seconds
/// and steps off its track.
#[test]
fn with_no_way_through_it_evades_what_comes_rather_than_fleeing_what_is_near() {
    use spacetime::planner::FLEE;
    use spacetime::LastResort;
    let mut s = corridor(vec![ObstacleSpec::fixed(5.3, 2.0, 0.3), ObstacleSpec::moving(9.0, 2.0, -2.0, 0.0, 0.3)]);
    s.robot.position = [5.9, 2.0];
    s.target.position = [5.9, 0.5];
    s.completion_tolerance = 0.2;
    s.max_steps = 32 * 4;
    let run_with = |last_resort| {
        let config = SpaceTimeConfig { last_resort, margin: 0.5, ..SpaceTimeConfig::default() };
        run(&s, &mut VelocityControl::new(SpaceTime::new(config)))
    };
    let (fled, trace) = run_with(LastResort::Flee);
    assert_eq!(fled.outcome, Outcome::Collided);
    assert!(trace.records.iter().any(|k| k.flags.0 & FLEE.0 != 0));
    let (evaded, trace) = run_with(LastResort::Evade);
    assert_ne!(evaded.outcome, Outcome::Collided);
    assert!(trace.records.iter().any(|k| k.flags.0 & FLEE.0 != 0), "the search found a way itself");
}
