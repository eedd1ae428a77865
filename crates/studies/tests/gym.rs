//! The learning environments: they are the benchmark (a planner's commands, fed in as actions,
//! give its benchmark run to the bit), they repeat from a seed whatever the thread count, and
//! their rewards, observations and resets say what they claim.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use harness::random_fields::RandomFields;
use studies::benchmarks::{self, entrants, BenchmarkRobot, Condition, Entrant, Protocol};
use studies::gym::{Axes, Choice, Env, EnvSpec, Layout, Status, Step, VecEnv, Worlds};
use world::{Planner, Vec2};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn barn() -> Vec<benchmarks::World> {
    let dir = root().join("reference/benchmarks/barn");
    benchmarks::load_barn(
        &dir.join("barn_circles.csv"),
        &dir.join("barn_optimal_paths.csv"),
        &BenchmarkRobot::default(),
    )
    .unwrap()
}

/// The BARN entrants file's condition called `name` and its protocol.
fn condition(name: &str) -> (Condition, Protocol) {
    let (_, conditions, protocol) =
        entrants::load_with_conditions(&root().join(entrants::default_file("barn"))).unwrap();
    (conditions.into_iter().find(|c| c.name == name).unwrap(), protocol)
}

/// Drives `env` on `world` with `planner`'s commands as actions, as a learner would: the
/// planner reads [`Env::observation`], the action is its twist or its force.
fn drive(env: &mut Env, world: u32, planner: &mut dyn Planner, twist: bool) -> (Step, Vec<Vec2>) {
    let mut row = vec![0.0; env.layout().len()];
    env.reset(None, Choice { world: Some(world), trial: Some(0) }, &mut row).unwrap();
    planner.reset(&env.observation().unwrap());
    let mut positions = vec![env.simulator().unwrap().robot().position];
    let axes = env.spec().axes;
    loop {
        let c = planner.command(&env.observation().unwrap());
        let action = if twist {
            let t = c.twist.expect("the Jackal's DWA commands a twist");
            [t.v, t.omega]
        } else if axes == Axes::Robot {
            // The world's force in the robot's frame.
            let h = env.simulator().unwrap().robot().heading;
            let (s, k) = h.sin_cos();
            [k * c.tau.x + s * c.tau.y, -s * c.tau.x + k * c.tau.y]
        } else {
            [c.tau.x, c.tau.y]
        };
        let step = env.step(action, &mut row);
        positions.push(env.simulator().unwrap().robot().position);
        if step.terminated || step.truncated {
            return (step, positions);
        }
    }
}

/// The environment against the benchmark's own run of `dwa` under `name`, on `ids`, its force
/// actions in the world's axes (in the robot's, the turn there and back may round a bit away).
fn same_as_the_benchmark(name: &str, ids: &[u32]) {
    let worlds = barn();
    let (c, protocol) = condition(name);
    let mut spec = EnvSpec::benchmark(&worlds, Some(ids), &c, protocol.clock.clock()).unwrap();
    spec.axes = Axes::World;
    let twist = spec.action == studies::gym::ActionKind::Twist;
    let mut env = Env::new(Arc::new(spec));
    let entrant = Entrant::plain(harness::registry::PlannerLabel::parse("dwa").unwrap());
    let applied = c.apply(&worlds);
    let mut reached = 0;
    for &id in ids {
        let w = applied.iter().find(|w| w.id == id).unwrap();
        let bench = benchmarks::record(w, &entrant, &protocol, 0).unwrap();
        let mut planner = entrant.blueprint().unwrap().build();
        let (step, positions) = drive(&mut env, id, &mut planner, twist);
        let expected: Vec<Vec2> = bench.trace.records.iter().map(|r| r.position).collect();
        let period = (c.control_period.unwrap_or(w.scenario.dt) / w.scenario.dt).round() as usize;
        reached += usize::from(step.status == Status::Reached);
        assert_eq!(step.status.as_str(), bench.metrics.outcome.as_str(), "{name}, world {id}");
        assert_eq!(step.time, bench.metrics.completion_time, "{name}, world {id}: the time");
        // The environment sees the robot once a control period; the trace every step.
        let sampled: Vec<Vec2> = expected.iter().step_by(period).copied().collect();
        assert_eq!(positions[..positions.len() - 1], sampled[..positions.len() - 1], "{name}, world {id}");
        assert_eq!(positions.last(), expected.last(), "{name}, world {id}: where it ended");
    }
    assert!(reached >= 2, "{name}: the comparison covers arrivals and their times");
}

#[test]
fn driving_the_ideal_environment_with_dwa_is_the_benchmarks_dwa_run() {
    same_as_the_benchmark("ideal", &[1, 2, 3]);
}

#[test]
fn in_the_robots_frame_dwa_reaches_where_and_when_it_does_in_the_benchmark() {
    let worlds = barn();
    let ids = [2, 3, 4];
    let spec = EnvSpec::benchmark(&worlds, Some(&ids), &Condition::ideal(), world::Clock::CHALLENGE).unwrap();
    assert_eq!(spec.axes, Axes::Robot);
    let mut env = Env::new(Arc::new(spec));
    let entrant = Entrant::plain(harness::registry::PlannerLabel::parse("dwa").unwrap());
    let protocol = Protocol::default();
    for id in ids {
        let bench = benchmarks::record(worlds.iter().find(|w| w.id == id).unwrap(), &entrant, &protocol, 0).unwrap();
        let (step, positions) = drive(&mut env, id, &mut entrant.blueprint().unwrap().build(), false);
        assert_eq!((step.status.as_str(), step.time), (bench.metrics.outcome.as_str(), bench.metrics.completion_time));
        let end = bench.trace.records.last().unwrap().position;
        assert!((positions.last().unwrap() - end).norm() < 1e-6, "world {id}");
    }
}

#[test]
fn driving_the_challenge_environment_with_dwa_is_the_benchmarks_dwa_run() {
    // The Jackal, its noisy lidar, the planner at 16 Hz: each action is held for two steps.
    same_as_the_benchmark("challenge", &[1, 5, 7]);
}

fn random_spec() -> EnvSpec {
    EnvSpec::new(Worlds::Random(RandomFields::preset(1000)))
}

/// Episodes of `vec` from `seed` with actions that depend on the observation: every row and
/// report of `steps` steps.
fn rollout(vec: &mut VecEnv, seed: u64, steps: usize) -> (Vec<f32>, Vec<Step>) {
    let n = vec.len();
    let mut obs = vec![0.0; n * vec.width()];
    let mut out = vec![Step::default(); n];
    vec.reset(Some(seed), &mut obs, &mut out).unwrap();
    let (mut all_obs, mut all_steps) = (obs.clone(), out.clone());
    for k in 0..steps {
        let actions: Vec<[f64; 2]> = obs
            .chunks(vec.width())
            .map(|row| [f64::from(row[0]) * 2.0 - f64::from(row[7]), f64::from(row[1]) + (k % 3) as f64 * 0.5])
            .collect();
        vec.step(&actions, &mut obs, &mut out).unwrap();
        all_obs.extend_from_slice(&obs);
        all_steps.extend_from_slice(&out);
    }
    (all_obs, all_steps)
}

#[test]
fn a_vector_of_environments_repeats_from_a_seed_whatever_the_thread_count() {
    let one = rollout(&mut VecEnv::new(random_spec(), 6, Some(1)).unwrap(), 11, 400);
    let two = rollout(&mut VecEnv::new(random_spec(), 6, Some(2)).unwrap(), 11, 400);
    assert_eq!(one.0, two.0);
    assert_eq!(one.1, two.1);
    let other = rollout(&mut VecEnv::new(random_spec(), 6, Some(2)).unwrap(), 12, 400);
    assert_ne!(one.0, other.0, "another seed, other worlds");
    // Episodes ended and the environments started new ones.
    assert!(one.1.iter().filter(|s| s.terminated || s.truncated).count() >= 6);
}

#[test]
fn an_environment_that_ended_starts_a_new_episode_on_its_next_step() {
    let mut vec = VecEnv::new(random_spec(), 3, Some(1)).unwrap();
    let (_, steps) = rollout(&mut vec, 5, 600);
    let n = vec.len();
    let mut seen = 0;
    for (k, s) in steps.iter().enumerate().skip(n) {
        if s.terminated || s.truncated {
            if let Some(next) = steps.get(k + n) {
                seen += 1;
                assert_eq!(next.reward, 0.0, "the reset step pays nothing");
                assert_eq!(next.status, Status::Running);
                assert_eq!(next.elapsed, 0.0, "a new episode's clock starts at 0");
            }
        }
    }
    assert!(seen > 0);
}

#[test]
fn the_rewards_terms_add_up_over_an_episode() {
    let spec = random_spec();
    let w = spec.reward;
    let mut env = Env::new(Arc::new(spec));
    let mut row = vec![0.0; env.layout().len()];
    let first = env.reset(Some(3), Choice { world: Some(4), trial: None }, &mut row).unwrap();
    let (mut total, mut progress, mut duration) = (0.0, 0.0, 0.0);
    let last = loop {
        // Straight at the goal with the whole force: the report's field, few obstacles.
        let g = Vec2::new(f64::from(row[0]), f64::from(row[1]));
        let s = env.step((g / g.norm() * 10.0).into(), &mut row);
        total += s.reward;
        progress += s.progress;
        duration += s.duration;
        if s.terminated || s.truncated {
            break s;
        }
    };
    assert!((progress - (first.distance - last.distance)).abs() < 1e-9);
    assert!((duration - last.elapsed).abs() < 1e-9);
    let end = match last.status {
        Status::Reached => w.arrival,
        Status::Collided => w.collision,
        _ => 0.0,
    };
    assert!((total - (w.progress * progress + w.time * duration + end)).abs() < 1e-9, "{total}");
    // After the end nothing moves and nothing is paid.
    let again = env.step([1.0, 0.0], &mut row);
    assert_eq!((again.reward, again.status, again.elapsed), (0.0, last.status, last.elapsed));
}

#[test]
fn an_exact_observation_is_the_goal_and_the_nearest_obstacles_in_order() {
    let worlds = barn();
    let spec = EnvSpec::benchmark(&worlds, Some(&[1]), &Condition::ideal(), world::Clock::CHALLENGE).unwrap();
    let Layout::Obstacles(k) = spec.layout() else { panic!("exact sensing lists obstacles") };
    let mut env = Env::new(Arc::new(spec));
    let mut row = vec![0.0; env.layout().len()];
    env.reset(Some(0), Choice::default(), &mut row).unwrap();
    // The robot faces the goal at the start: it lies 10 m straight ahead.
    assert!((row[0] - 10.0).abs() < 1e-6 && row[1].abs() < 1e-6, "{:?}", &row[..2]);
    let mut spec = env.spec().clone();
    spec.axes = Axes::World;
    let mut env = Env::new(Arc::new(spec));
    env.reset(Some(0), Choice::default(), &mut row).unwrap();
    assert_eq!(&row[..2], &[0.0, 10.0], "in the world's axes, the goal 10 m north");
    let sim = env.simulator().unwrap();
    let p = sim.robot().position;
    let mut d: Vec<f64> = sim.obstacles().iter().map(|o| (o.position - p).norm() - o.radius).collect();
    d.sort_by(f64::total_cmp);
    for (j, want) in d.iter().take(k).enumerate() {
        let o = &row[7 + 5 * j..12 + 5 * j];
        let got = f64::from(o[0]).hypot(f64::from(o[1])) - f64::from(o[2]);
        assert!((got - want).abs() < 1e-5, "row {j}: {got} against {want}");
    }
}

#[test]
fn a_lidar_observation_is_the_scan_in_the_robots_frame() {
    let worlds = barn();
    let (c, protocol) = condition("challenge");
    let spec = EnvSpec::benchmark(&worlds, Some(&[2]), &c, protocol.clock.clock()).unwrap();
    assert_eq!(spec.layout(), Layout::Scan(720));
    let mut env = Env::new(Arc::new(spec));
    let mut row = vec![0.0; env.layout().len()];
    env.reset(Some(0), Choice::default(), &mut row).unwrap();
    // The Jackal faces the goal: it is straight ahead.
    assert!((row[0] - 10.0).abs() < 1e-5 && row[1].abs() < 1e-5, "{:?}", &row[..2]);
    let scan = &env.simulator().unwrap().sensor().unwrap().scan().ranges;
    for (got, r) in row[7..].iter().zip(scan) {
        assert_eq!(*got, if r.is_finite() { *r as f32 } else { 30.0 });
    }
    assert!(row[7..].iter().any(|r| *r < 5.0), "the scan sees the cylinders");
}

#[test]
fn a_reset_that_names_a_missing_world_says_which() {
    let worlds = barn();
    let spec = EnvSpec::benchmark(&worlds, Some(&[1, 2]), &Condition::ideal(), world::Clock::CHALLENGE).unwrap();
    let mut env = Env::new(Arc::new(spec));
    let mut row = vec![0.0; env.layout().len()];
    let e = env.reset(None, Choice { world: Some(3), trial: None }, &mut row).unwrap_err();
    assert_eq!(format!("{e:#}"), "world: 3 is not one of this environment's 2 worlds (1 to 2)");
    let e = EnvSpec::benchmark(&worlds, Some(&[6]), &Condition::ideal(), world::Clock::CHALLENGE).unwrap_err();
    assert!(format!("{e:#}").starts_with("worlds: there is no world 6"), "{e:#}");
}

#[test]
fn a_varied_reset_draws_trials_and_a_named_one_repeats() {
    let worlds = barn();
    let mut spec = EnvSpec::benchmark(&worlds, Some(&[1, 2, 3]), &Condition::ideal(), world::Clock::CHALLENGE).unwrap();
    spec.vary = true;
    let mut env = Env::new(Arc::new(spec));
    let mut row = vec![0.0; env.layout().len()];
    let a = env.reset(Some(9), Choice::default(), &mut row).unwrap();
    let start_a = env.simulator().unwrap().robot().position;
    assert!(a.trial > 0);
    let b = env.reset(None, Choice { world: Some(a.world), trial: Some(a.trial) }, &mut row).unwrap();
    assert_eq!((a.world, a.trial), (b.world, b.trial));
    assert_eq!(env.simulator().unwrap().robot().position, start_a);
    assert_ne!(start_a, Vec2::new(-2.25, 3.0), "a trial moves the start");
}
