//! `cargo bench --bench baselines`: the new planners against the published figures they are
//! held to.
//!
//! - DWA on PythonRobotics' window and horizon: its `dynamic_window_approach.py` scores
//!   4 × 80 = 320 (v, ω) samples over a 3 s horizon against 13-15 point obstacles (25.6 ms a
//!   control step on this kind of machine); ours scores a 20 × 20 grid of planar velocities
//!   (314 inside the window's disc, plus two) over 3 s against 15.
//! - ORCA: `dodgy_2d`'s own query on the same agents, beside our planner's step (which also
//!   gathers the neighbours and converts them), at 20 and 300 obstacles, every obstacle a
//!   neighbour.

use std::borrow::Cow;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use dwa::{Dwa, DwaConfig};
use orca::{Orca, OrcaConfig};
use world::{Field, Observation, ObstacleState, RobotParams, RobotState, TargetState, Vec2, VelocityPlanner};

/// `n` obstacles on a jittered ring round the robot, some moving.
fn obstacles(n: usize, radius: f64) -> Vec<ObstacleState> {
    (0..n)
        .map(|k| {
            let a = k as f64 * 2.399_963; // the golden angle
            let r = 1.5 + 6.0 * (k as f64 / n as f64);
            let v = if k % 4 == 0 { Vec2::new(0.3, -0.2) } else { Vec2::zeros() };
            ObstacleState { position: Vec2::new(r * a.cos(), r * a.sin()), velocity: v, radius }
        })
        .collect()
}

fn observation<'a>(limits: &'a RobotParams, field: &'a Field, obs: &'a [ObstacleState]) -> Observation<'a> {
    Observation {
        step: 1,
        time: 0.0,
        dt: 1.0 / 32.0,
        robot: RobotState { position: Vec2::zeros(), velocity: Vec2::new(0.5, 0.3), ..RobotState::default() },
        limits,
        target: TargetState { position: Vec2::new(10.0, 10.0), velocity: Vec2::zeros() },
        obstacles: obs,
        field: Some(field),
        path: &[],
    }
}

fn dwa_pythonrobotics_window(c: &mut Criterion) {
    // PythonRobotics' robot: 1 m/s, 0.2 m/s² over its 0.1 s step, a 1 m radius; point obstacles.
    let limits = RobotParams { radius: 1.0, v_max: 1.0, a_max: 0.2, tau0: 0.2, ..RobotParams::report() };
    let field = Field::REPORT;
    let obs = obstacles(15, 0.0);
    let mut g = c.benchmark_group("dwa");
    for (name, config) in [
        ("pythonrobotics-window", DwaConfig { samples: 20, window_time: 0.1, horizon: 3.0, ..DwaConfig::default() }),
        ("defaults", DwaConfig::default()),
    ] {
        let mut dwa = Dwa::new(config);
        let o = observation(&limits, &field, &obs);
        dwa.reset(&o);
        g.bench_function(BenchmarkId::new(name, 15), |b| b.iter(|| dwa.velocity(std::hint::black_box(&o))));
    }
    g.finish();
}

fn orca_against_dodgy(c: &mut Criterion) {
    let limits = RobotParams { radius: 0.2, ..RobotParams::report() };
    let field = Field::REPORT;
    let mut g = c.benchmark_group("orca");
    for n in [20usize, 300] {
        let obs = obstacles(n, 0.2);
        let o = observation(&limits, &field, &obs);
        let config = OrcaConfig { max_neighbours: n as u32, neighbour_distance: 100.0, ..OrcaConfig::default() };
        let mut orca = Orca::new(config);
        orca.reset(&o);
        g.bench_function(BenchmarkId::new("planner-step", n), |b| b.iter(|| orca.velocity(std::hint::black_box(&o))));
        // The bare query, on the neighbours our step built.
        orca.velocity(&o);
        let neighbours: Vec<Cow<'static, dodgy_2d::Agent>> = orca.neighbours().cloned().map(Cow::Owned).collect();
        let robot = dodgy_2d::Agent {
            position: dodgy_2d::Vec2::ZERO,
            velocity: dodgy_2d::Vec2::new(0.5, 0.3),
            radius: 0.2,
            avoidance_responsibility: 1.0,
        };
        let options =
            dodgy_2d::AvoidanceOptions { obstacle_margin: 0.0, time_horizon: 5.0, obstacle_time_horizon: 5.0 };
        let preferred = dodgy_2d::Vec2::new(2.8, 2.8);
        g.bench_function(BenchmarkId::new("dodgy_2d-query", n), |b| {
            b.iter(|| {
                robot.compute_avoiding_velocity(
                    std::hint::black_box(&neighbours),
                    &[],
                    preferred,
                    4.0,
                    1.0 / 32.0,
                    &options,
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, dwa_pythonrobotics_window, orca_against_dodgy);
criterion_main!(benches);
