//! Fixed workloads for benchmarks and the instruction-count gate: planner steps in a
//! realistic state with a given number of obstacles, whole episodes of the bundled scenarios,
//! and a small sweep. Each returns a checksum of what it computed, so that a benchmark that
//! stops doing the work is caught.

use harness::episode::run_episode;
use harness::random_fields::RandomFields;
use harness::registry::{Blueprint, PlannerLabel};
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

/// The planner of `label` with the scenario's own settings, and the simulator's options for it.
#[must_use]
pub fn planner_for(scenario: &Scenario, label: PlannerLabel) -> (Box<dyn Planner + Send>, SimConfig) {
    let blueprint: Blueprint =
        label.resolve(scenario.settings.get(label.id.as_str())).expect("the bundled settings are valid");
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
        let (mut planner, config) = planner_for(&scenario, label);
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
                field: &self.scenario.field,
            };
            let c = std::hint::black_box(&mut self.planner).command(std::hint::black_box(&obs));
            checksum += c.tau.x + 2.0 * c.tau.y;
        }
        checksum
    }
}

/// A whole episode with metrics; the checksum is steps + path length.
pub fn episode(scenario: &Scenario, label: PlannerLabel, trace: &mut Trace, ws: &mut MetricsWorkspace) -> f64 {
    let (mut planner, config) = planner_for(scenario, label);
    let (_, m) = run_episode(scenario, &mut planner, config, trace, ws);
    m.steps as f64 + m.path_length
}

/// A whole episode, planner and simulator only (no metrics); the checksum is steps plus the
/// final distance to the target.
pub fn simulate(scenario: &Scenario, label: PlannerLabel, trace: &mut Trace) -> f64 {
    let (mut planner, config) = planner_for(scenario, label);
    let r = Simulator::run(scenario, &mut planner, config, trace);
    r.steps as f64 + r.final_distance
}

/// The random-field family of the sweep preset, `count` fields.
#[must_use]
pub fn random_fields(count: u64) -> Vec<Scenario> {
    let spec = RandomFields::preset(count);
    (0..count).map(|i| spec.generate(i)).collect()
}
