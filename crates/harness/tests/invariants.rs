//! Invariants under property tests: random scenarios with moving obstacles and targets and
//! extreme but valid parameters, degenerate states, and the bounded versions of the fuzz
//! targets (`fuzz/`), with the fuzzers' findings kept as regression cases.

use harness::registry::{Blueprint, PlannerLabel};
use proptest::prelude::*;
use world::{ObstacleSpec, Outcome, Planner, Scenario, SimConfig, Simulator, Trace};

/// Every registered planner and profile.
fn all() -> Vec<PlannerLabel> {
    PlannerLabel::every()
}

mod common {
    include!("common/fuzz_step.rs");
}

/// A random but valid scenario: any field, any limits within wide ranges, moving obstacles,
/// a moving target.
fn scenario_strategy() -> impl Strategy<Value = Scenario> {
    let limits =
        (0.005f64..0.2, 0.2f64..20.0, 0.2f64..50.0, 0.1f64..10.0, 0.0f64..0.4, 0.3f64..1.0, -0.5f64..0.5, 0.0f64..0.3);
    let geometry =
        (1.0f64..30.0, 1.0f64..30.0, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, -2.0f64..2.0, -2.0f64..2.0);
    let obstacles =
        proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.05f64..1.0, -3.0f64..3.0, -3.0f64..3.0), 0..9);
    (limits, geometry, obstacles).prop_map(|(l, g, obs)| {
        let (dt, v_max, a_max, mass, radius, inertia_ratio, coupling, body) = l;
        let (w, h, sx, sy, tx, ty, tvx, tvy) = g;
        let mut s = Scenario::report("random", vec![]);
        s.field = world::Field { left: -w / 2.0, bottom: -h / 2.0, right: w / 2.0, top: h / 2.0 };
        s.dt = dt;
        s.max_steps = 200;
        s.robot.v_max = v_max;
        s.robot.a_max = a_max;
        s.robot.mass = mass;
        s.robot.radius = radius;
        // A symmetric positive definite M: diagonal (m, r·m), coupling below √(r)·m.
        let off = coupling * inertia_ratio.sqrt() * mass * 0.9;
        s.robot.inertia = Some([[mass, off], [off, inertia_ratio * mass]]);
        s.robot.body_force = [body * mass * a_max, -0.5 * body * mass * a_max];
        s.robot.tau0 = Some(mass * a_max * 1.5);
        s.robot.position = [s.field.left + sx * w, s.field.bottom + sy * h];
        s.target.position = [s.field.left + tx * w, s.field.bottom + ty * h];
        s.target.velocity = [tvx, tvy];
        s.obstacles = obs
            .into_iter()
            .map(|(x, y, r, vx, vy)| ObstacleSpec::moving(s.field.left + x * w, s.field.bottom + y * h, vx, vy, r))
            .collect();
        s
    })
}

fn check_trace(spec: PlannerLabel, s: &Scenario, trace: &Trace, r: &world::EpisodeResult) -> Result<(), TestCaseError> {
    let p = s.robot.params();
    for rec in &trace.records {
        let values = [
            rec.t,
            rec.position.x,
            rec.position.y,
            rec.velocity.x,
            rec.velocity.y,
            rec.acceleration.x,
            rec.acceleration.y,
            rec.tau.x,
            rec.tau.y,
            rec.distance_to_target,
        ];
        prop_assert!(values.iter().all(|x| x.is_finite()), "{spec}: non-finite value at step {}: {rec:?}", rec.step);
        prop_assert!(rec.clearance.is_none_or(f64::is_finite));
        prop_assert!(
            rec.velocity.norm() <= p.v_max * (1.0 + 1e-9),
            "{spec}: speed {} above {}",
            rec.velocity.norm(),
            p.v_max
        );
        prop_assert!(
            rec.acceleration.norm() <= p.a_max * (1.0 + 1e-9),
            "{spec}: acceleration {} above {}",
            rec.acceleration.norm(),
            p.a_max
        );
        prop_assert!(rec.tau.norm() <= p.tau0 * (1.0 + 1e-9));
    }
    prop_assert_eq!(r.steps as usize + 1, trace.records.len());
    prop_assert_eq!(r.invalid_commands, 0, "{}: the planner returned non-finite commands", spec);
    match r.outcome {
        Outcome::Reached => prop_assert!(r.reached && !r.collided),
        Outcome::Collided => prop_assert!(r.collided),
        Outcome::TimedOut => prop_assert!(!r.reached && !r.collided && r.steps == s.step_limit()),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, .. ProptestConfig::default() })]

    #[test]
    fn traces_are_finite_limited_and_repeatable(s in scenario_strategy(), pick in any::<usize>()) {
        prop_assume!(s.validate().is_ok());
        // The report's planners (and the trivial one) on every case; each other registered
        // planner on its share of the cases, in turn, so that a new planner is held to the
        // invariants too without multiplying the test's time by the registry's size.
        let (report, others): (Vec<PlannerLabel>, Vec<PlannerLabel>) = all().into_iter().partition(|l| {
            ["mouton", "wilschut", "straight-line"].contains(&l.id.as_str())
        });
        for spec in report.into_iter().chain(others.get(pick % others.len().max(1)).copied()) {
            let blueprint = Blueprint::default_for(spec);
            let sim = SimConfig { completion: blueprint.completion(), ..SimConfig::default() };
            let mut trace = Trace::new();
            let r = Simulator::run(&s, &mut blueprint.build(), sim, &mut trace);
            check_trace(spec, &s, &trace, &r)?;
            // The same inputs give the same trace, bit for bit.
            let mut again = Trace::new();
            Simulator::run(&s, &mut blueprint.build(), sim, &mut again);
            prop_assert!(trace == again, "{}: two runs differ", spec);
        }
    }

    #[test]
    fn planner_steps_are_finite_on_arbitrary_states(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        common::check_planner_step(&bytes);
    }

    #[test]
    fn planner_steps_are_finite_on_arbitrary_numbers(numbers in proptest::collection::vec(-1e6f64..1e6, 16..60)) {
        let bytes: Vec<u8> = numbers.iter().flat_map(|x| x.to_le_bytes()).collect();
        common::check_planner_step(&bytes);
    }

    #[test]
    fn scenario_parsing_never_panics(edits in proptest::collection::vec((0usize..2000, any::<u8>()), 0..8)) {
        let good = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../bench-scenarios/ch8_1_one_obstacle.json")).unwrap();
        let mut bytes = good.into_bytes();
        for (at, b) in edits {
            if !bytes.is_empty() {
                let i = at % bytes.len();
                bytes[i] = b;
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(s) = Scenario::from_json(&text) {
            prop_assert!(s.validate().is_ok());
            prop_assert_eq!(Scenario::from_json(&s.to_json_pretty()).unwrap(), s);
        }
    }
}

#[test]
fn fuzzer_findings_stay_fixed() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fuzz_regressions");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        common::check_planner_step(&std::fs::read(&path).unwrap());
        n += 1;
    }
    assert!(n >= 2);
}

/// Every planner and profile on one hand-made observation.
fn commands_on(obs: &world::Observation<'_>) -> Vec<(String, world::Command)> {
    let mut out = Vec::new();
    for spec in all() {
        for hessian in [false, true] {
            let settings =
                harness::settings::Settings::from_assignments(&[format!("wilschut.hessian={hessian}")]).unwrap();
            let mut p = spec.resolve(settings.overlays(spec.id)).unwrap().build();
            p.reset(obs);
            out.push((format!("{spec} hessian={hessian}"), p.command(obs)));
        }
    }
    out
}

#[test]
fn degenerate_states_give_finite_commands() {
    use world::{Field, Observation, ObstacleState, RobotParams, RobotState, TargetState, Vec2};
    let limits = RobotParams::report();
    let field = Field::REPORT;
    let obstacle = ObstacleState { position: Vec2::new(2.0, 2.0), velocity: Vec2::new(0.5, 0.0), radius: 0.5 };
    let base = Observation {
        step: 5,
        time: 5.0 / 32.0,
        dt: 1.0 / 32.0,
        robot: RobotState { position: Vec2::new(1.0, 1.0), velocity: Vec2::new(1.0, 1.0), ..RobotState::default() },
        limits: &limits,
        target: TargetState { position: Vec2::new(4.0, 4.0), velocity: Vec2::zeros() },
        obstacles: std::slice::from_ref(&obstacle),
        field: Some(&field),
        path: &[],
    };
    let on_boundary = Observation {
        robot: RobotState { position: Vec2::new(1.5, 2.0), velocity: Vec2::new(1.0, 0.0), ..RobotState::default() },
        ..base
    };
    let same_velocity = Observation {
        robot: RobotState { position: Vec2::new(1.0, 2.0), velocity: Vec2::new(0.5, 0.0), ..RobotState::default() },
        ..base
    };
    let at_target = Observation {
        robot: RobotState { position: Vec2::new(4.0, 4.0), velocity: Vec2::zeros(), ..RobotState::default() },
        step: 0,
        obstacles: &[],
        ..base
    };
    let on_centre = Observation {
        robot: RobotState { position: Vec2::new(2.0, 2.0), velocity: Vec2::new(1.0, 1.0), ..RobotState::default() },
        ..base
    };
    // The attraction and a repulsion in exact balance on the symmetry line, at rest.
    let pocket = [
        ObstacleState { position: Vec2::new(2.1, 1.5), velocity: Vec2::zeros(), radius: 0.5 },
        ObstacleState { position: Vec2::new(1.5, 2.1), velocity: Vec2::zeros(), radius: 0.5 },
    ];
    let symmetric = Observation {
        robot: RobotState { position: Vec2::new(1.2, 1.2), velocity: Vec2::zeros(), ..RobotState::default() },
        obstacles: &pocket,
        ..base
    };
    for (name, obs) in [
        ("on the boundary", on_boundary),
        ("zero relative velocity", same_velocity),
        ("target reached at step 0", at_target),
        ("on an obstacle's centre", on_centre),
        ("symmetric rest", symmetric),
    ] {
        for (planner, c) in commands_on(&obs) {
            assert!(c.tau.x.is_finite() && c.tau.y.is_finite(), "{name}, {planner}: {:?}", c.tau);
        }
    }
}
