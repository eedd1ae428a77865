//! Under the costmap a planner gets what a robot's stack hands it: occupied cells at rest,
//! tracked movers with their velocities, and not the arena's rectangle.

use world::sensing::{LidarSensing, PerceptionConfig, Representation, StackConfig};
use world::{
    Command, Observation, ObstacleSpec, ObstacleState, Outcome, Planner, Real, Scenario, Sensing, SimConfig, Simulator,
    Trace, Vec2,
};

/// Records what it is given each step and stands still.
#[derive(Default)]
struct Spy {
    fields: Vec<bool>,
    seen: Vec<Vec<ObstacleState>>,
}

impl world::PlannerInfo for Spy {
    fn name(&self) -> &str {
        "spy"
    }
}

impl Planner for Spy {
    fn reset(&mut self, obs: &Observation<'_>) {
        self.fields.push(obs.field.is_some());
    }
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        self.fields.push(obs.field.is_some());
        self.seen.push(obs.obstacles.to_vec());
        Command::default()
    }
}

fn scenario(obstacles: Vec<ObstacleSpec>, field_known: Option<bool>) -> Scenario {
    let mut s = Scenario::report("stack", obstacles);
    s.field = world::Field { left: -10.0, bottom: -10.0, right: 10.0, top: 10.0 };
    s.robot.position = [0.0, 0.0];
    s.target.position = [8.0, 0.0];
    s.dt = 1.0 / 16.0;
    let perception = PerceptionConfig {
        representation: Representation::Costmap(StackConfig::default()),
        ..PerceptionConfig::default()
    };
    s.sensing = Sensing::Lidar(LidarSensing { perception, field_known, ..LidarSensing::default() });
    s
}

fn run(s: &Scenario, steps: u64) -> Spy {
    let mut spy = Spy::default();
    let mut trace = Trace::new();
    let result = Simulator::run(s, &mut spy, SimConfig { max_steps: Some(steps), ..SimConfig::default() }, &mut trace);
    assert_eq!(result.outcome, Outcome::TimedOut);
    spy
}

#[test]
fn a_planner_is_not_given_the_field_under_the_costmap_unless_the_condition_says_so() {
    let s = scenario(vec![ObstacleSpec::fixed(2.0, 0.0, 0.3)], None);
    assert!(!s.sensing.field_known());
    assert!(run(&s, 5).fields.iter().all(|&f| !f), "never the field");
    let told = scenario(vec![ObstacleSpec::fixed(2.0, 0.0, 0.3)], Some(true));
    assert!(run(&told, 5).fields.iter().all(|&f| f));
    // The circles pipeline keeps the field, as before there was a choice.
    let mut circles = told.clone();
    if let Sensing::Lidar(l) = &mut circles.sensing {
        *l = LidarSensing::default();
    }
    assert!(circles.sensing.field_known());
}

#[test]
fn a_post_arrives_as_its_cells_and_a_mover_as_one_tracked_disc() {
    // A post at rest 2 m ahead and a 0.5 m cylinder crossing 5 m ahead at 0.5 m/s.
    let post = ObstacleSpec::fixed(2.0, 1.0, 0.075);
    let mover = ObstacleSpec::moving(5.0, -2.0, 0.0, 0.5, 0.5);
    let s = scenario(vec![post, mover], None);
    let spy = run(&s, 60);
    let last = spy.seen.last().unwrap();
    let t = 60.0 / 16.0;
    let truth = Vec2::new(5.0, -2.0 + 0.5 * t);
    let movers: Vec<&ObstacleState> = last.iter().filter(|o| o.velocity != Vec2::zeros()).collect();
    assert_eq!(movers.len(), 1, "{movers:?}");
    // The last observation was sensed one step before the end.
    let sensed = Vec2::new(5.0, -2.0 + 0.5 * (t - 1.0 / 16.0));
    assert!((movers[0].position - sensed).norm() < 0.1, "{:?} vs {truth:?}", movers[0].position);
    assert!((movers[0].velocity - Vec2::new(0.0, 0.5)).norm() < 0.1, "{:?}", movers[0].velocity);
    assert!(movers[0].radius >= 0.45 && movers[0].radius < 0.7, "{}", movers[0].radius);
    // The mover's returns are not cells: every disc at rest is on the post's face.
    let cells: Vec<&ObstacleState> = last.iter().filter(|o| o.velocity == Vec2::zeros()).collect();
    assert!(cells.len() >= 2, "the post's face is a few cells");
    for c in cells {
        let gap: Real = (c.position - Vec2::new(2.0, 1.0)).norm() - 0.075;
        assert!(gap.abs() < 0.04, "{c:?}");
        assert_eq!(c.radius, 0.069);
    }
}
