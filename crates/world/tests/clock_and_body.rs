//! The BARN challenge's clock, a controller that comes up late, and a body that is not a disc.

use world::metrics::MetricsWorkspace;
use world::planner::StraightLine;
use world::{
    Clock, Command, DiffDrive, Drive, Footprint, Observation, ObstacleSpec, Outcome, Planner, PlannerInfo, Real,
    Scenario, SimConfig, Simulator, Trace, Twist, Vec2,
};

/// A benchmark-like open world: from rest at the origin to a goal 6 m along x, success
/// within 1 m, steps of 1/32 s, 0.5 m/s.
fn open_world() -> Scenario {
    let mut s = Scenario::report("open", vec![]);
    s.field = world::Field { left: -2.0, bottom: -2.0, right: 8.0, top: 2.0 };
    s.dt = 1.0 / 32.0;
    s.max_steps = 3200;
    s.robot.position = [0.0, 0.0];
    s.robot.v_max = 0.5;
    s.robot.a_max = 2.0;
    s.target.position = [6.0, 0.0];
    s.completion_tolerance = 1.0;
    s
}

fn run(s: &Scenario, config: SimConfig) -> (world::EpisodeResult, world::metrics::Metrics, Trace) {
    let mut trace = Trace::new();
    let result = Simulator::run(s, &mut StraightLine, config, &mut trace);
    let metrics = MetricsWorkspace::new().metrics(&trace, &result, &s.robot.params());
    (result, metrics, trace)
}

/// `run.py`'s rule, applied by hand to a trace: the clock starts at the first state 0.1 m
/// from the start; arrival is the first check `start + 0.1·j` whose state (the last step at
/// or before it) is within 1 m.
fn challenge_time_by_hand(trace: &Trace) -> Real {
    let dt = trace.dt;
    let p0 = trace.records[0].position;
    let start = trace.records.iter().position(|r| (r.position - p0).norm() >= 0.1).unwrap() as Real * dt;
    (0..)
        .map(|j| (j, start + Real::from(j) * 0.1))
        .find(|&(_, at)| {
            let step = ((at / dt) + 1e-9).floor() as usize;
            trace.records.get(step).is_some_and(|r| r.distance_to_target <= 1.0)
        })
        .map(|(j, _)| Real::from(j) * 0.1)
        .unwrap()
}

#[test]
fn the_challenge_clock_starts_at_the_first_tenth_of_a_metre_and_checks_every_tenth_of_a_second() {
    let s = open_world();
    let (episode, m_episode, _) = run(&s, SimConfig::default());
    let challenge_config = SimConfig { clock: Clock::CHALLENGE, ..SimConfig::default() };
    let (challenge, m_challenge, trace) = run(&s, challenge_config);
    assert_eq!((episode.outcome, challenge.outcome), (Outcome::Reached, Outcome::Reached));
    let t_episode = m_episode.completion_time.unwrap();
    let t_challenge = m_challenge.completion_time.unwrap();
    assert_eq!(t_challenge, challenge_time_by_hand(&trace));
    assert_eq!(challenge.clocked_arrival, Some(t_challenge));
    // A whole number of checks; the clock started late (0.1 m from rest at 2 m/s² takes
    // about 0.3 s) and the check can come up to 0.1 s after the robot crossed the circle.
    let checks = t_challenge / 0.1;
    assert!((checks - checks.round()).abs() < 1e-9, "{t_challenge}");
    let start = challenge.clock_start_step.unwrap() as Real * s.dt;
    assert!(start > 0.25 && start < 0.4, "{start}");
    assert!(t_challenge + start >= t_episode - 1e-9 && t_challenge + start < t_episode + 0.1 + s.dt, "{t_challenge}");
    // The episode ran on to the check: the arrival step is the check's.
    assert!(challenge.arrival_step.unwrap() >= episode.arrival_step.unwrap());
}

#[test]
fn waiting_at_the_start_is_free_on_the_challenge_clock_and_charged_on_the_episode_clock() {
    let s = open_world();
    let delay = 40; // 1.25 s
    let time = |clock: Clock, control_delay_steps: u64| {
        run(&s, SimConfig { clock, control_delay_steps, ..SimConfig::default() }).1.completion_time.unwrap()
    };
    assert_eq!(time(Clock::Episode, delay), time(Clock::Episode, 0) + 1.25);
    assert_eq!(time(Clock::CHALLENGE, delay), time(Clock::CHALLENGE, 0));
    // The robot stays where it is until its controller comes up.
    let (_, _, trace) = run(&s, SimConfig { control_delay_steps: delay, ..SimConfig::default() });
    assert!(trace.records[..=delay as usize]
        .iter()
        .all(|r| r.position == Vec2::zeros() && r.velocity == Vec2::zeros()));
    assert!(trace.records[delay as usize + 1].velocity.norm() > 0.0);
}

#[test]
fn on_the_challenge_clock_the_limit_counts_from_the_start_of_motion() {
    let mut s = open_world();
    // 2 s of waiting and a 3 s limit: the episode clock times out, the challenge's does not
    // start counting until the robot moves, and then it has 3 s too few to arrive.
    s.max_steps = 96;
    let delay = SimConfig { control_delay_steps: 64, ..SimConfig::default() };
    let (episode, ..) = run(&s, delay);
    let (challenge, ..) = run(&s, SimConfig { clock: Clock::CHALLENGE, ..delay });
    assert_eq!((episode.outcome, episode.steps), (Outcome::TimedOut, 96));
    let started = challenge.clock_start_step.unwrap();
    assert!(started > 64);
    assert_eq!((challenge.outcome, challenge.steps), (Outcome::TimedOut, started + 96));
}

/// Drives a unicycle at a fixed twist.
struct Drive_(Twist);
impl PlannerInfo for Drive_ {
    fn name(&self) -> &str {
        "twist"
    }
}
impl Planner for Drive_ {
    fn reset(&mut self, _: &Observation<'_>) {}
    fn command(&mut self, _: &Observation<'_>) -> Command {
        Command { twist: Some(self.0), ..Command::force(Vec2::zeros()) }
    }
}

/// A Jackal facing +x at the origin among `obstacles`, driven at `twist`.
fn jackal(obstacles: Vec<ObstacleSpec>, body: bool, twist: Twist) -> world::EpisodeResult {
    let mut s = open_world();
    s.robot.radius = 0.27;
    s.robot.v_max = 2.0;
    s.robot.heading = Some(0.0);
    s.robot.drive = Drive::Differential(DiffDrive { reverse: false, ..DiffDrive::default() });
    s.robot.footprint = body.then(Footprint::jackal);
    s.obstacles = obstacles;
    s.max_steps = 160;
    Simulator::run(&s, &mut Drive_(twist), SimConfig::default(), &mut Trace::new())
}

#[test]
fn the_jackal_s_body_hits_what_its_disc_misses_and_misses_what_it_hits() {
    let still = Twist { v: 0.0, omega: 0.0 };
    // A thin post 0.285 m out at the bearing of a wheel's outer corner: outside the 0.27 m
    // disc, inside the wheel.
    let corner = Vec2::new(0.229, 0.207_795).normalize() * 0.285;
    let post = || vec![ObstacleSpec::fixed(corner.x, corner.y, 0.005)];
    assert!(!jackal(post(), false, still).collided);
    let hit = jackal(post(), true, still);
    assert_eq!((hit.outcome, hit.first_collision_step), (Outcome::Collided, Some(0)));
    assert!(hit.min_clearance.unwrap() < 0.0);
    // A post 0.25 m to the side, between the wheels: inside the disc, clear of the body; its
    // nearest point is a front wheel's inner rear corner, (0.033, 0.2078).
    let beside = || vec![ObstacleSpec::fixed(0.0, 0.25, 0.005)];
    assert!(jackal(beside(), false, still).collided);
    let clear = jackal(beside(), true, still);
    assert!(!clear.collided);
    let corner_gap = (0.131_f64 - 0.098).hypot(0.25 - (0.375_59 / 2.0 + 0.02));
    assert!((clear.min_clearance.unwrap() - (corner_gap - 0.005)).abs() < 1e-12, "{:?}", clear.min_clearance);
}

#[test]
fn the_body_is_swept_along_the_step_not_only_sampled_at_its_end() {
    // A post crossing in front of the chassis at 2 m/s, 0.22 m ahead (past the chassis'
    // front, 0.21 m, inside the wheels' reach, 0.229 m): 6.25 cm a step, it is never inside a
    // wheel (4 cm wide) at a step's end, yet it passes through both.
    let still = Twist { v: 0.0, omega: 0.0 };
    let crossing = ObstacleSpec::moving(0.22, 0.34, 0.0, -2.0, 0.001);
    let footprint = Footprint::jackal();
    let ends_clear = (0..12).all(|k| {
        let y = 0.34 - 2.0 * Real::from(k) / 32.0;
        footprint.distance(Vec2::zeros(), 0.0, Vec2::new(0.22, y)) > 0.001
    });
    assert!(ends_clear, "the samples at the steps' ends miss the body");
    let r = jackal(vec![crossing], true, still);
    assert_eq!(r.outcome, Outcome::Collided);
    // Turning on the spot beside a post that only the sweep of a corner reaches: it starts
    // 0.2 m ahead and 0.26 m to the left, clear of the body, and a corner swings through it.
    let spin = Twist { v: 0.0, omega: 1.5 };
    let p = Vec2::new(0.12, 0.27);
    assert!(footprint.distance(Vec2::zeros(), 0.0, p) > 0.0 && p.norm() < footprint.circumradius());
    let r = jackal(vec![ObstacleSpec::fixed(p.x, p.y, 0.001)], true, spin);
    assert_eq!(r.outcome, Outcome::Collided, "{r:?}");
}
