//! A controller slower than the simulator (`robot.control_period`): the planner steps, and the
//! lidar scans for it, only every few steps; the robot holds the last command in between.

use world::sensing::LidarSensing;
use world::{
    Command, CommandFlags, Observation, ObstacleSpec, Planner, Real, Scenario, Sensing, SimConfig, Simulator, Trace,
    Vec2,
};

/// Records when it is asked, and asks for a different force each time, flagged.
#[derive(Default)]
struct Recorder {
    calls: Vec<(u64, Real, Real)>,
}

impl world::PlannerInfo for Recorder {
    fn name(&self) -> &str {
        "recorder"
    }
}

impl Planner for Recorder {
    fn reset(&mut self, _: &Observation<'_>) {}
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        self.calls.push((obs.step, obs.time, obs.dt));
        let k = self.calls.len() as Real;
        Command { tau: Vec2::new(0.1 * k, -0.05 * k), flags: CommandFlags(1), twist: None }
    }
}

fn open_field() -> Scenario {
    let mut s = Scenario::report("open", vec![]);
    s.field = world::Field { left: -100.0, bottom: -100.0, right: 100.0, top: 100.0 };
    s.target.position = [90.0, 90.0];
    s.max_steps = 40;
    s
}

#[test]
fn the_planner_steps_every_period_and_the_command_is_held_in_between() {
    let mut s = open_field();
    s.robot.control_period = Some(3.0 / 32.0);
    s.validate().expect("3 steps");
    assert_eq!(s.control_steps(), 3);
    let mut planner = Recorder::default();
    let mut trace = Trace::new();
    let r = Simulator::run(&s, &mut planner, SimConfig::default(), &mut trace);
    assert_eq!(r.steps, 40);
    let steps: Vec<u64> = planner.calls.iter().map(|c| c.0).collect();
    assert_eq!(steps, (0..40).step_by(3).collect::<Vec<_>>());
    for &(step, time, dt) in &planner.calls {
        assert_eq!(dt, 3.0 / 32.0, "the planner is told how long its command holds");
        assert_eq!(time, step as Real / 32.0);
    }
    // Record k is the state after step k, moved by the command of step k − 1.
    for rec in &trace.records[1..] {
        let call = (rec.step - 1) / 3 + 1;
        let k = call as Real;
        assert_eq!(rec.tau, Vec2::new(0.1 * k, -0.05 * k), "step {}", rec.step);
        let fresh = (rec.step - 1) % 3 == 0;
        assert_eq!(rec.flags, if fresh { CommandFlags(1) } else { CommandFlags::NONE }, "step {}", rec.step);
    }
}

#[test]
fn a_period_of_one_step_is_the_default() {
    let mut s = open_field();
    s.obstacles = vec![ObstacleSpec::fixed(5.0, 5.0, 1.0)];
    s.sensing = Sensing::Lidar(LidarSensing::default());
    let run = |s: &Scenario| {
        let mut trace = Trace::new();
        let mut planner = Recorder::default();
        Simulator::run(s, &mut planner, SimConfig::default(), &mut trace);
        (trace, planner.calls)
    };
    let default = run(&s);
    s.robot.control_period = Some(1.0 / 32.0);
    assert_eq!(run(&s), default);
    assert_eq!(default.1.len(), 40);
}

#[test]
fn the_lidar_scans_only_when_the_planner_steps() {
    let mut s = open_field();
    s.obstacles = vec![ObstacleSpec::fixed(3.0, 0.0, 0.5)];
    s.target.position = [90.0, 0.0];
    s.sensing = Sensing::Lidar(LidarSensing::default());
    s.robot.control_period = Some(4.0 / 32.0);
    let mut planner = Recorder::default();
    let mut sim = Simulator::new(&s, &mut planner, SimConfig::default());
    let mut scanned_from = sim.robot().position;
    for _ in 0..20 {
        sim.step(&mut planner);
        if sim.steps().is_multiple_of(4) {
            scanned_from = sim.robot().position;
        }
        let scan = sim.sensor().expect("a lidar").scan();
        assert_eq!(scan.origin, scanned_from, "step {}", sim.steps());
    }
    assert!(scanned_from.x > 0.0, "the robot moved, so the scans differ");
}

#[test]
fn a_period_that_is_not_a_whole_number_of_steps_is_refused() {
    let mut s = open_field();
    for bad in [0.05, 0.0, -1.0 / 32.0, 0.5 / 32.0, Real::NAN] {
        s.robot.control_period = Some(bad);
        let e = s.validate().expect_err("refused");
        assert_eq!(e.field(), Some("robot.control_period"), "{bad}: {e}");
    }
    // 1/16 s, read from a file.
    s.robot.control_period = Some(0.0625);
    let read = Scenario::from_json(&serde_json::to_string(&s).unwrap()).expect("valid");
    assert_eq!(read.control_steps(), 2);
}
