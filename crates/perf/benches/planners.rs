//! `cargo bench`: one planner step with 1, 10, 100 and 300 obstacles, whole episodes of the
//! bundled scenarios, and sweep throughput on 1 and 2 threads, for each planner and profile.

use std::path::Path;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use harness::registry::{Layers, PlannerLabel, WrapperId};
use perf::workload::{self, StepBench};
use studies::sweep::{RunOptions, Shard, Sweep, SweepLimits};
use world::metrics::MetricsWorkspace;
use world::{Limits, Trace};

fn steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    // Every registered planner and profile but the trivial one.
    for spec in PlannerLabel::every().into_iter().filter(|l| *l != PlannerLabel::STRAIGHT_LINE) {
        for n in [1usize, 10, 100, 300] {
            let mut bench = StepBench::new(spec, n);
            g.bench_with_input(BenchmarkId::new(spec.to_string(), n), &n, |b, _| b.iter(|| bench.run(1)));
        }
    }
    g.finish();
}

/// The safety filter's cost: the straight-line planner plain and behind the filter, among
/// 10 and 300 obstacles (the difference is the filter).
fn safety(c: &mut Criterion) {
    let mut g = c.benchmark_group("safety");
    for spec in [
        PlannerLabel::STRAIGHT_LINE,
        PlannerLabel::STRAIGHT_LINE.with(WrapperId::SAFE),
        PlannerLabel::CORRECTED.with(WrapperId::SAFE),
    ] {
        for n in [10usize, 300] {
            let mut bench = StepBench::new(spec, n);
            g.bench_with_input(BenchmarkId::new(spec.to_string(), n), &n, |b, _| b.iter(|| bench.run(1)));
        }
    }
    g.finish();
}

/// The lidar in a BARN world: one scan of 720 beams from the start (the whole cluttered field
/// ahead, 301 cylinders), and its perception as tracked circles.
fn lidar(c: &mut Criterion) {
    use world::sensing::{Lidar, LidarConfig, Perception, PerceptionConfig, Scan};
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reference/benchmarks/barn");
    let robot = studies::benchmarks::BenchmarkRobot::default();
    let worlds =
        studies::benchmarks::load_barn(&root.join("barn_circles.csv"), &root.join("barn_optimal_paths.csv"), &robot)
            .unwrap();
    let w = &worlds[0];
    let obstacles: Vec<world::ObstacleState> = w.scenario.obstacles.iter().map(|o| o.initial_state()).collect();
    let start = world::Vec2::from(w.scenario.robot.position);
    let heading = std::f64::consts::FRAC_PI_2;
    let mut g = c.benchmark_group("lidar");
    let mut lidar = Lidar::new(LidarConfig::default());
    let mut scan = Scan::default();
    g.bench_function(format!("scan-720/barn-{}", w.id), |b| {
        b.iter(|| lidar.scan(start, heading, &obstacles, &mut scan))
    });
    g.bench_function(format!("exact-720/barn-{}", w.id), |b| {
        b.iter(|| lidar.exact(start, heading, &obstacles, &mut scan))
    });
    lidar.scan(start, heading, &obstacles, &mut scan);
    let mut perception = Perception::new(PerceptionConfig::default());
    let mut out = Vec::new();
    g.bench_function(format!("perceive-circles/barn-{}", w.id), |b| {
        b.iter(|| perception.perceive(&scan, 1.0 / 32.0, &mut out))
    });
    g.finish();
}

/// `spacetime` among DynaBARN's moving cylinders: one plan from the state ten seconds into
/// world 1 (the benchmark robot at 0.5 m/s), every step planning: with the planner's defaults
/// (cells of 0.1 m), and on the grid of `spacetime+replay+watch` (0.05 m).
fn spacetime(c: &mut Criterion) {
    use world::{Planner, SimConfig, Simulator};
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reference/benchmarks/dynabarn");
    let robot = studies::benchmarks::BenchmarkRobot::default();
    let worlds = studies::benchmarks::load_dynabarn(&root.join("dynabarn_keyframes.csv"), &robot).unwrap();
    let w = &worlds[0];
    let mut g = c.benchmark_group("spacetime");
    for (name, settings) in [("plan", serde_json::json!({})), ("plan-fine", serde_json::json!({ "cell": 0.05 }))] {
        // The world's own settings for the planner first, as `workload::blueprint_for` takes them.
        let label = PlannerLabel::SPACETIME;
        let layers = Layers::new().scenario(&w.scenario, &w.scenario.name).expect("the world's settings name planners");
        let blueprint = layers.with_overlay(label.id, &settings, "bench").resolve(label).expect("valid settings");
        let mut planner = blueprint.build();
        let mut sim = Simulator::new(&w.scenario, &mut *planner, SimConfig::default());
        for _ in 0..320 {
            sim.step(&mut *planner);
        }
        let obs = sim.observation();
        g.bench_function(format!("{name}/dynabarn-{}", w.id), |b| b.iter(|| planner.command(&obs)));
    }
    g.finish();
}

fn episodes(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench-scenarios");
    let mut g = c.benchmark_group("episode");
    g.sample_size(30);
    for name in ["ch8_1_one_obstacle", "ch8_2_2_three_obstacles", "mfile_move1_diag_headon"] {
        let scenario = harness::io::read_scenario(&dir.join(format!("{name}.json")), &Limits::default()).unwrap();
        for spec in [PlannerLabel::MOUTON, PlannerLabel::AS_PRINTED, PlannerLabel::CORRECTED] {
            let mut trace = Trace::new();
            let mut ws = MetricsWorkspace::new();
            let blueprint = workload::blueprint_for(&scenario, spec);
            g.bench_function(BenchmarkId::new(spec.to_string(), name), |b| {
                b.iter(|| workload::episode(&scenario, &blueprint, &mut trace, &mut ws))
            });
        }
    }
    g.finish();
}

fn sweeps(c: &mut Criterion) {
    let tmp = std::env::temp_dir().join(format!("perf-bench-{}", std::process::id()));
    let spec_path = tmp.join("spec.json");
    std::fs::create_dir_all(&tmp).unwrap();
    std::fs::write(
        &spec_path,
        r#"{"name": "bench", "scenarios": [{"random": {"count": 1000, "seed": 2011, "obstacles": [3, 12], "moving_fraction": 0.25}}],
            "planners": ["mouton", "wilschut/as-printed", "wilschut/corrected"]}"#,
    )
    .unwrap();
    let sweep = Sweep::load(&spec_path, &SweepLimits::default()).unwrap();
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.throughput(Throughput::Elements(sweep.cells()));
    for threads in [1usize, 2] {
        let out = tmp.join(format!("out{threads}"));
        g.bench_function(BenchmarkId::new("random-fields-3000-episodes", threads), |b| {
            b.iter(|| {
                let opts = RunOptions {
                    out: out.clone(),
                    shard: Shard::ALL,
                    threads: Some(threads),
                    resume: false,
                    batch: 2048,
                    progress: false,
                    monitor: None,
                };
                studies::sweep::run(&sweep, &opts).unwrap()
            })
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&tmp);
}

criterion_group!(benches, steps, safety, lidar, spacetime, episodes, sweeps);
criterion_main!(benches);
