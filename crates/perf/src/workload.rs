//! Fixed workloads for benchmarks and the instruction-count gate: planner steps in a
//! realistic state with a given number of obstacles, whole episodes of the bundled scenarios,
//! and a small sweep. Each returns a checksum of what it computed, so that a benchmark that
//! stops doing the work is caught.

use harness::episode::run_episode;
use harness::random_fields::RandomFields;
use harness::registry::{Blueprint, Layers, PlannerLabel};
use world::metrics::MetricsWorkspace;
use world::{Observation, ObstacleSpec, Planner, Scenario, SimConfig, Simulator, Trace, Vec2};

/// A scene with `n` obstacles around a robot in mid-course: at (2.5, 2.5), moving at
/// (1.5, 1.2) m/s towards the target at (4.5, 4.5) in a 5 m × 5 m field. The obstacles (radius
/// 0.1 m, every fifth one moving) lie on a golden-angle spiral filling the annulus 0.6 to 2.4 m
/// around the robot evenly, so that whatever `n`, about the same share of them is inside the
/// influence range and approached, and every repulsive term and the escape-force conditions
/// are evaluated.
#[must_use]
pub fn crowded_scenario(n: usize) -> Scenario {
    let centre = Vec2::new(2.5, 2.5);
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let (r_in, r_out) = (0.6f64, 2.4f64);
    let obstacles = (0..n)
        .map(|i| {
            // Equal-area radii: r² evenly spaced between the inner and outer radius.
            let u = (i as f64 + 0.5) / n as f64;
            let r = (r_in * r_in + u * (r_out * r_out - r_in * r_in)).sqrt();
            let a = i as f64 * golden;
            let p = centre + r * Vec2::new(a.cos(), a.sin());
            let (vx, vy) = if i % 5 == 4 { (0.2, -0.1) } else { (0.0, 0.0) };
            ObstacleSpec::moving(p.x, p.y, vx, vy, 0.1)
        })
        .collect();
    let mut s = Scenario::report(&format!("crowded-{n}"), obstacles);
    s.robot.position = [centre.x, centre.y];
    s.robot.velocity = [1.5, 1.2];
    s.target.position = [4.5, 4.5];
    s
}

/// The configuration of `label` with the scenario's own settings, resolved once, as the
/// harness does for every job of a study.
#[must_use]
pub fn blueprint_for(scenario: &Scenario, label: PlannerLabel) -> Blueprint {
    let layers = Layers::new().scenario(scenario, &scenario.name).expect("the bundled settings name planners");
    layers.resolve(label).expect("the bundled settings are valid")
}

/// A planner of `blueprint`, and the simulator's options for it.
#[must_use]
pub fn planner_for(blueprint: &Blueprint) -> (Box<dyn Planner + Send>, SimConfig) {
    (blueprint.build(), SimConfig { completion: blueprint.completion(), ..SimConfig::default() })
}

/// A planner reset on `scenario`, and the observation it is stepped on.
pub struct StepBench {
    pub scenario: Scenario,
    pub planner: Box<dyn Planner + Send>,
    params: world::RobotParams,
    obstacles: Vec<world::ObstacleState>,
}

impl std::fmt::Debug for StepBench {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StepBench")
            .field("scenario", &self.scenario.name)
            .field("planner", &self.planner.name())
            .finish()
    }
}

impl StepBench {
    #[must_use]
    pub fn new(label: PlannerLabel, obstacles: usize) -> Self {
        let scenario = crowded_scenario(obstacles);
        let (mut planner, config) = planner_for(&blueprint_for(&scenario, label));
        let sim = Simulator::new(&scenario, &mut planner, config);
        drop(sim);
        let params = scenario.robot.params();
        let obstacles = scenario.obstacles.iter().map(ObstacleSpec::initial_state).collect();
        StepBench { scenario, planner, params, obstacles }
    }

    /// `steps` planner commands on the initial observation (step counter advancing, so that
    /// the wall ghost and the ghost logs run), returning a checksum of the commands.
    pub fn run(&mut self, steps: u64) -> f64 {
        let mut checksum = 0.0;
        for k in 0..steps {
            let obs = Observation {
                step: k + 1,
                time: (k + 1) as f64 * self.scenario.dt,
                dt: self.scenario.dt,
                robot: self.scenario.robot.start_state(),
                limits: &self.params,
                target: self.scenario.target.initial_state(),
                obstacles: &self.obstacles,
                field: Some(&self.scenario.field),
                path: &[],
            };
            let c = std::hint::black_box(&mut self.planner).command(std::hint::black_box(&obs));
            checksum += c.tau.x + 2.0 * c.tau.y;
        }
        checksum
    }
}

/// A whole episode with metrics, a planner built from `blueprint`; the checksum is steps +
/// path length.
pub fn episode(scenario: &Scenario, blueprint: &Blueprint, trace: &mut Trace, ws: &mut MetricsWorkspace) -> f64 {
    let (mut planner, config) = planner_for(blueprint);
    let (_, m) = run_episode(scenario, &mut planner, config, trace, ws);
    m.steps as f64 + m.path_length
}

/// A whole episode, planner and simulator only (no metrics); the checksum is steps plus the
/// final distance to the target.
pub fn simulate(scenario: &Scenario, blueprint: &Blueprint, trace: &mut Trace) -> f64 {
    let (mut planner, config) = planner_for(blueprint);
    let r = Simulator::run(scenario, &mut planner, config, trace);
    r.steps as f64 + r.final_distance
}

/// The random-field family of the sweep preset, `count` fields.
#[must_use]
pub fn random_fields(count: u64) -> Vec<Scenario> {
    let spec = RandomFields::preset(count);
    (0..count).map(|i| spec.generate(i)).collect()
}

/// A whole `compare sweep` of `count` report-style random fields (1 to 12 obstacles, a quarter
/// moving) with one planner on one thread, files written: the pipeline around the planner
/// (trace, metrics, rows, summary) as a user runs it. The checksum is the total of the steps.
pub fn sweep(label: PlannerLabel, count: u64) -> anyhow::Result<f64> {
    let dir = std::env::temp_dir().join(format!("perf-workload-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let spec = dir.join("sweep.json");
    let text = crate::perfcount::pipeline_spec(count).replace("wilschut/as-printed", &label.to_string());
    std::fs::write(&spec, text)?;
    let steps = sweep_file(&spec, &dir.join("out"))?;
    std::fs::remove_dir_all(&dir)?;
    Ok(steps)
}

/// How many scenario files the file workloads write ([`file_sweep`]).
pub const FILE_SCENARIOS: u64 = 40;

/// The report-style scenario files of the file workloads: [`FILE_SCENARIOS`] random fields on
/// the report's set-up (1 to 6 obstacles, a quarter of them moving; episodes of about 100 steps),
/// written into `dir` as the project's scenario files.
#[must_use]
pub fn file_scenarios() -> Vec<Scenario> {
    let family =
        RandomFields { count: FILE_SCENARIOS, seed: 40, obstacles: [1, 6], ..RandomFields::preset(FILE_SCENARIOS) };
    (0..FILE_SCENARIOS).map(|i| family.generate(i)).collect()
}

/// Writes the [`file_scenarios`] into `dir`, and a sweep file of `count` cells for `label`
/// that lists them in turn (file `i % 40` at position `i`, so each is listed many times, as a
/// user's sweep over a folder of scenarios with repeats does). Returns the sweep file's path.
pub fn file_sweep(dir: &std::path::Path, label: PlannerLabel, count: u64) -> anyhow::Result<std::path::PathBuf> {
    std::fs::create_dir_all(dir)?;
    for (i, s) in file_scenarios().iter().enumerate() {
        std::fs::write(dir.join(format!("s{i:02}.json")), s.to_json_pretty())?;
    }
    let listed: Vec<String> = (0..count).map(|i| format!(r#"{{"file": "s{:02}.json"}}"#, i % FILE_SCENARIOS)).collect();
    let spec = format!(r#"{{"name": "files", "scenarios": [{}], "planners": ["{label}"]}}"#, listed.join(", "));
    let path = dir.join(format!("files-{count}.json"));
    std::fs::write(&path, spec)?;
    Ok(path)
}

/// A whole `compare sweep` on one thread, files written; the checksum is the total of the
/// steps in its `episodes.csv`.
fn sweep_file(spec: &std::path::Path, out: &std::path::Path) -> anyhow::Result<f64> {
    use studies::sweep::{RunOptions, Shard, Sweep, SweepLimits};
    let sweep = Sweep::load(spec, &SweepLimits::default())?;
    let opts = RunOptions {
        out: out.to_path_buf(),
        shard: Shard::ALL,
        threads: Some(1),
        resume: false,
        batch: 2048,
        progress: false,
        monitor: None,
    };
    studies::sweep::run(&sweep, &opts)?;
    let episodes = std::fs::read_to_string(out.join("episodes.csv"))?;
    let mut lines = episodes.lines();
    let column = lines.next().unwrap_or("").split(',').position(|h| h == "steps").unwrap_or(0);
    let steps: u64 = lines.filter_map(|l| l.split(',').nth(column)?.parse::<u64>().ok()).sum();
    Ok(steps as f64)
}

/// A whole `compare sweep` of `count` cells over the report-style scenario files of
/// [`file_sweep`] with one planner on one thread: short episodes, each file listed many times,
/// so that what a sweep costs per file and per episode shows beside the planner.
pub fn sweep_files(label: PlannerLabel, count: u64) -> anyhow::Result<f64> {
    let dir = std::env::temp_dir().join(format!("perf-workload-files-{}", std::process::id()));
    let spec = file_sweep(&dir, label, count)?;
    let steps = sweep_file(&spec, &dir.join("out"))?;
    std::fs::remove_dir_all(&dir)?;
    Ok(steps)
}

/// Every observation the planner of `blueprint` saw in an episode of `scenario`, recorded so
/// that its steps can be replayed alone.
#[derive(Debug, Clone)]
pub struct Recorded {
    pub scenario: Scenario,
    pub robots: Vec<world::RobotState>,
    pub targets: Vec<world::TargetState>,
    /// `obstacles[k * n .. (k + 1) * n]` at step `k`.
    pub obstacles: Vec<world::ObstacleState>,
}

/// Runs an episode and records what the planner saw at each step.
#[must_use]
pub fn record_observations(scenario: &Scenario, blueprint: &Blueprint) -> Recorded {
    let (mut planner, config) = planner_for(blueprint);
    let mut sim = Simulator::new(scenario, &mut planner, config);
    let mut rec =
        Recorded { scenario: scenario.clone(), robots: Vec::new(), targets: Vec::new(), obstacles: Vec::new() };
    while sim.finished().is_none() {
        let obs = sim.observation();
        rec.robots.push(obs.robot);
        rec.targets.push(obs.target);
        rec.obstacles.extend_from_slice(obs.obstacles);
        sim.step(&mut planner);
    }
    rec
}

/// The planner of `blueprint` alone, stepped through recorded episodes (each after a reset):
/// the same commands as in the episodes, without the simulator, metrics or rows. Returns the
/// steps taken and a checksum of the commands.
pub fn replay(blueprint: &Blueprint, episodes: &[Recorded]) -> (u64, f64) {
    let mut planner = blueprint.build();
    let (mut steps, mut checksum) = (0, 0.0);
    for e in episodes {
        let params = e.scenario.robot.params();
        let n = e.scenario.obstacles.len();
        let dt = e.scenario.dt;
        let observation = |k: usize| Observation {
            step: k as u64,
            time: k as f64 * dt,
            dt,
            robot: e.robots[k],
            limits: &params,
            target: e.targets[k],
            obstacles: &e.obstacles[k * n..(k + 1) * n],
            field: Some(&e.scenario.field),
            path: &[],
        };
        if e.robots.is_empty() {
            continue;
        }
        planner.reset(&observation(0));
        for k in 0..e.robots.len() {
            let c = std::hint::black_box(&mut planner).command(std::hint::black_box(&observation(k)));
            checksum += c.tau.x + 2.0 * c.tau.y;
            steps += 1;
        }
    }
    (steps, checksum)
}
