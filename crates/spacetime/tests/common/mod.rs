//! The world both test files drive in.

use world::{Field, ObstacleSpec, Scenario};

/// A corridor 12 m long: the robot (radius 0.27 m, 0.5 m/s, 2 m/s²) from (1, 2) to (11, 2),
/// arriving within 1 m, at most 60 s.
pub fn corridor(obstacles: Vec<ObstacleSpec>) -> Scenario {
    let mut s = Scenario::report("corridor", obstacles);
    s.field = Field { left: 0.0, bottom: 0.0, right: 12.0, top: 4.0 };
    s.robot.position = [1.0, 2.0];
    s.robot.radius = 0.27;
    s.robot.v_max = 0.5;
    s.robot.a_max = 2.0;
    s.robot.tau0 = Some(2.0);
    s.target.position = [11.0, 2.0];
    s.completion_tolerance = 1.0;
    s.max_steps = 32 * 60;
    s
}
