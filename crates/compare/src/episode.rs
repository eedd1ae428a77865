//! One episode: run it, measure it, and record what the figures need.

use world::metrics::{Metrics, MetricsWorkspace};
use world::{EpisodeResult, Ghost, Planner, Scenario, SimConfig, Simulator, Trace, Vec2};

use crate::planners::AnyPlanner;
use crate::table::Cell;

/// Runs an episode into `trace` (cleared first) and measures it.
pub fn run_episode(
    scenario: &Scenario,
    planner: &mut AnyPlanner,
    config: SimConfig,
    trace: &mut Trace,
    workspace: &mut MetricsWorkspace,
) -> (EpisodeResult, Metrics) {
    let result = Simulator::run(scenario, planner, config, trace);
    let metrics = workspace.metrics(trace, &result, &scenario.robot.params());
    (result, metrics)
}

/// An episode with everything needed to draw it.
#[derive(Debug, Clone)]
pub struct Recording {
    pub trace: Trace,
    pub result: EpisodeResult,
    pub metrics: Metrics,
    /// Obstacle centres at every recorded step (same length as the trace).
    pub obstacles: Vec<Vec<Vec2>>,
    /// Target position at every recorded step.
    pub target: Vec<Vec2>,
    /// Every distinct ghost or virtual obstacle the planner placed, in order of appearance.
    pub ghosts: Vec<Ghost>,
}

/// Runs an episode step by step, recording the world as it goes.
pub fn record_episode(scenario: &Scenario, planner: &mut AnyPlanner, config: SimConfig) -> Recording {
    let mut sim = Simulator::new(scenario, planner, config);
    let mut trace = Trace { dt: scenario.dt, records: vec![sim.initial_record()] };
    let mut obstacles = vec![sim.obstacles().iter().map(|o| o.position).collect::<Vec<_>>()];
    let mut target = vec![sim.target().position];
    let mut ghosts: Vec<Ghost> = Vec::new();
    while sim.finished().is_none() {
        trace.records.push(sim.step(planner));
        obstacles.push(sim.obstacles().iter().map(|o| o.position).collect());
        target.push(sim.target().position);
        for g in planner.ghosts() {
            let seen = ghosts.iter().any(|h| (h.position - g.position).norm() < 1e-9);
            if !seen && g.is_placed() {
                ghosts.push(*g);
            }
        }
    }
    let result = sim.result();
    let metrics = MetricsWorkspace::new().metrics(&trace, &result, &scenario.robot.params());
    Recording { trace, result, metrics, obstacles, target, ghosts }
}

/// The metric columns every results table carries, reached and collided beside the times.
pub const METRIC_COLUMNS: &[&str] = &[
    "outcome",
    "reached",
    "collided",
    "completion time s",
    "steps",
    "path length m",
    "average speed m/s",
    "min clearance m",
    "LDLJ",
    "SPARC",
    "speed peaks",
    "acceleration reversals",
    "time outside s",
];

/// The cells for [`METRIC_COLUMNS`].
#[must_use]
pub fn metric_cells(m: &Metrics) -> Vec<Cell> {
    vec![
        Cell::text(m.outcome.as_str()),
        Cell::Bool(m.reached),
        Cell::Bool(m.collided),
        Cell::opt(m.completion_time, 3),
        Cell::Int(m.steps),
        Cell::real(m.path_length, 3),
        Cell::real(m.average_speed, 3),
        Cell::opt(m.min_clearance, 3),
        Cell::opt(m.ldlj, 2),
        Cell::opt(m.sparc, 3),
        Cell::Int(u64::from(m.speed_peaks)),
        Cell::Int(u64::from(m.acceleration_reversals)),
        Cell::real(m.time_outside_field, 3),
    ]
}

/// A trace as CSV: one row per step.
#[must_use]
pub fn trace_csv(trace: &Trace) -> String {
    use std::fmt::Write as _;
    let mut out = String::from("step,t,x,y,vx,vy,ax,ay,tau_x,tau_y,speed,distance_to_target,clearance,flags\n");
    for r in &trace.records {
        let clearance = r.clearance.map(|c| c.to_string()).unwrap_or_default();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.step,
            r.t,
            r.position.x,
            r.position.y,
            r.velocity.x,
            r.velocity.y,
            r.acceleration.x,
            r.acceleration.y,
            r.tau.x,
            r.tau.y,
            r.velocity.norm(),
            r.distance_to_target,
            clearance,
            r.flags.0
        );
    }
    out
}
