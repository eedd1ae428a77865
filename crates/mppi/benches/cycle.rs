//! One MPPI cycle at Nav2's default batch and horizon, against the obstacles' count (BARN's
//! cylinders are 181 to 365 a world) and against `time_steps × batch_size`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mppi::{Mppi, MppiConfig};
use world::{DiffDrive, Drive, Observation, ObstacleState, RobotState, TargetState, Vec2, VelocityPlanner};

/// `n` cylinders of BARN's radius on a jittered grid ahead of the robot.
fn cylinders(n: usize) -> Vec<ObstacleState> {
    let mut rng = world::rng::SplitMix64(3);
    (0..n)
        .map(|_| ObstacleState {
            position: Vec2::new(rng.uniform(-2.2, 2.2), rng.uniform(0.8, 14.0)),
            velocity: Vec2::zeros(),
            radius: 0.075,
        })
        .collect()
}

/// The observation of one cycle at 16 Hz.
fn at<'a>(
    robot: RobotState,
    limits: &'a world::RobotParams,
    target: TargetState,
    obstacles: &'a [ObstacleState],
) -> Observation<'a> {
    Observation { step: 0, time: 0.0, dt: 0.0625, robot, limits, target, obstacles, field: None, path: &[] }
}

fn cycle(c: &mut Criterion) {
    let mut limits = world::RobotParams::report();
    limits.radius = 0.27;
    limits.v_max = 0.5;
    limits.a_max = 2.0;
    limits.drive = Drive::Differential(DiffDrive { reverse: false, ..DiffDrive::default() });
    let robot = RobotState {
        position: Vec2::zeros(),
        velocity: Vec2::new(0.0, 0.3),
        heading: std::f64::consts::FRAC_PI_2,
        yaw_rate: 0.0,
    };
    let target = TargetState { position: Vec2::new(0.0, 10.0), velocity: Vec2::zeros() };
    let mut group = c.benchmark_group("mppi/cycle");
    group.sample_size(20);
    for n in [0usize, 100, 300] {
        let obstacles = cylinders(n);
        let obs = at(robot, &limits, target, &obstacles);
        let mut planner = Mppi::new(MppiConfig::default());
        planner.reset(&obs);
        group.bench_with_input(BenchmarkId::new("obstacles", n), &n, |b, _| b.iter(|| planner.velocity(&obs)));
    }
    let obstacles = cylinders(300);
    for (steps, batch) in [(28, 1000), (56, 1000), (56, 2000), (112, 2000)] {
        let obs = at(robot, &limits, target, &obstacles);
        let mut planner = Mppi::new(MppiConfig { time_steps: steps, batch_size: batch, ..MppiConfig::default() });
        planner.reset(&obs);
        let id = BenchmarkId::new("steps_x_batch", format!("{steps}x{batch}"));
        group.bench_with_input(id, &steps, |b, _| b.iter(|| planner.velocity(&obs)));
    }
    group.finish();
}

criterion_group!(benches, cycle);
criterion_main!(benches);
