//! Fixed workloads for benchmarks and the instruction-count gate: planner steps in a
//! realistic state with a given number of obstacles, whole episodes of the bundled scenarios,
//! and a small sweep. Each returns a checksum of what it computed, so that a benchmark that
//! stops doing the work is caught.

use world::metrics::MetricsWorkspace;
use world::{Observation, ObstacleSpec, Planner, Scenario, Settings, SimConfig, Simulator, Trace, Vec2};

use crate::episode::run_episode;
use crate::planners::{AnyPlanner, PlannerSpec};

/// A scene with `n` obstacles around a robot in mid-course: at (2, 2), moving at (1.5, 1.2)
/// m/s towards the target at (4, 4). With up to 10 obstacles they sit on a ring 1.2 m away
/// (radius 0.3 m); with more, on a jittered grid over the field (radius 0.075 m, BARN's
/// cylinders), every fifth one moving. Many are inside the influence range and approached,
/// so every repulsive term and the escape-force conditions are evaluated.
#[must_use]
pub fn crowded_scenario(n: usize) -> Scenario {
    let centre = Vec2::new(2.0, 2.0);
    let mut obstacles = Vec::with_capacity(n);
    if n <= 10 {
        for i in 0..n {
            let a = i as f64 / n as f64 * std::f64::consts::TAU + 0.3;
            obstacles.push(ObstacleSpec::fixed(centre.x + 1.2 * a.cos(), centre.y + 1.2 * a.sin(), 0.3));
        }
    } else {
        let side = (n as f64).sqrt().ceil() as usize + 1;
        let mut k = 0usize;
        'grid: for i in 0..side {
            for j in 0..side {
                let jitter = ((i * 31 + j * 17) % 7) as f64 * 0.01;
                let p = Vec2::new(
                    0.3 + 4.4 * (i as f64 + 0.5) / side as f64 + jitter,
                    0.3 + 4.4 * (j as f64 + 0.5) / side as f64 - jitter,
                );
                if (p - centre).norm() < 0.3 || (p - Vec2::new(4.0, 4.0)).norm() < 0.3 || p.norm() < 0.3 {
                    continue;
                }
                let (vx, vy) = if k % 5 == 0 { (0.2, -0.1) } else { (0.0, 0.0) };
                obstacles.push(ObstacleSpec::moving(p.x, p.y, vx, vy, 0.075));
                k += 1;
                if k == n {
                    break 'grid;
                }
            }
        }
    }
    let mut s = Scenario::report(&format!("crowded-{n}"), obstacles);
    s.robot.position = [centre.x, centre.y];
    s.robot.velocity = [1.5, 1.2];
    s
}

/// A planner reset on `scenario`, and the observation it is stepped on.
#[derive(Debug)]
pub struct StepBench {
    pub scenario: Scenario,
    pub planner: AnyPlanner,
    params: world::RobotParams,
    obstacles: Vec<world::ObstacleState>,
}

impl StepBench {
    #[must_use]
    pub fn new(spec: PlannerSpec, obstacles: usize) -> Self {
        let scenario = crowded_scenario(obstacles);
        let mut planner = spec.build(&scenario, &Settings::new()).expect("default settings");
        let sim = Simulator::new(&scenario, &mut planner, SimConfig::default());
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
pub fn episode(scenario: &Scenario, spec: PlannerSpec, trace: &mut Trace, ws: &mut MetricsWorkspace) -> f64 {
    let mut planner = spec.build(scenario, &Settings::new()).expect("default settings");
    let (_, m) = run_episode(scenario, &mut planner, SimConfig::default(), trace, ws);
    m.steps as f64 + m.path_length
}

/// The random-field family of the sweep preset, `count` fields.
#[must_use]
pub fn random_fields(count: u64) -> Vec<Scenario> {
    let spec = crate::sweep::RandomFields {
        count,
        seed: 2011,
        obstacles: [3, 12],
        radius: [0.2, 0.6],
        moving_fraction: 0.25,
        speed: [0.5, 2.0],
        clearance: 0.3,
        max_steps: 1000,
    };
    (0..count).map(|i| spec.generate(i)).collect()
}
