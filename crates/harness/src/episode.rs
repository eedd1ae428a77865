//! One episode: run it, measure it, and record what the figures need.

use world::metrics::{Metrics, MetricsWorkspace};
use world::{EpisodeResult, Marker, Planner, Ranges, Real, Scenario, SimConfig, Simulator, Trace, Vec2};

/// Runs an episode into `trace` (cleared first) and measures it.
pub fn run_episode<P: Planner + ?Sized>(
    scenario: &Scenario,
    planner: &mut P,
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
    /// Where the robot faced at every recorded step, rad.
    pub headings: Vec<Real>,
    /// What the planner was given at every recorded step, as `(centre, radius)`, when it sensed
    /// by lidar: the perceived circles or points, not the true obstacles. Empty otherwise.
    pub perceived: Vec<Vec<(Vec2, Real)>>,
    /// Every lidar scan the planner's perception was handed, in order, when it sensed by lidar.
    pub scans: Vec<RecordedScan>,
    /// Every distinct ghost or virtual obstacle the planner placed, in order of appearance.
    pub markers: Vec<Marker>,
    /// When each marker was held: `(marker, first step, last step)`, in order of appearance;
    /// a marker that vanishes and comes back has a span for each stay (for replays).
    pub marker_spans: Vec<(Marker, u64, u64)>,
    /// What the planner draws around obstacles.
    pub ranges: Ranges,
    /// The names of the flags the planner sets, for traces and the measures built on them.
    pub flag_names: &'static [world::FlagName],
}

/// A lidar scan as it was taken, for exports (MCAP's `foxglove.LaserScan`).
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedScan {
    /// The record (of the trace) whose state the scan was taken in.
    pub step: u64,
    /// Where the sensor was and where the robot faced, m and rad.
    pub origin: Vec2,
    pub heading: Real,
    /// The first beam's angle from the heading, and the spacing, rad.
    pub first: Real,
    pub spacing: Real,
    /// Each beam's range, m (`INFINITY`: no return); single precision, as a lidar's driver
    /// reports them, to keep a long episode's recording small.
    pub ranges: Vec<f32>,
}

impl Recording {
    /// Steps whose flags include the one the planner calls `name` (`"ghost"`).
    pub fn flagged(&self, name: &str) -> impl Iterator<Item = &world::StepRecord> + '_ {
        let bit = self.flag_names.iter().find(|(_, n)| *n == name).map(|(f, _)| *f);
        self.trace.records.iter().filter(move |r| bit.is_some_and(|b| r.flags.contains(b)))
    }
}

/// Runs an episode step by step, recording the world as it goes.
pub fn record_episode<P: Planner + ?Sized>(scenario: &Scenario, planner: &mut P, config: SimConfig) -> Recording {
    let mut sim = Simulator::new(scenario, planner, config);
    let mut trace = Trace { dt: scenario.dt, records: vec![sim.initial_record()] };
    let mut obstacles = vec![sim.obstacles().iter().map(|o| o.position).collect::<Vec<_>>()];
    let mut target = vec![sim.target().position];
    let mut headings = vec![sim.robot().heading];
    let mut perceived = Vec::new();
    let mut scans: Vec<RecordedScan> = Vec::new();
    let mut scans_seen = 0;
    let mut perceive = |sim: &Simulator<'_>| {
        if let Some(sensor) = sim.sensor() {
            perceived.push(sensor.perceived().iter().map(|o| (o.position, o.radius)).collect());
            // A scan is taken at each planner step: the ones between hold the last.
            if sensor.scans() != scans_seen {
                scans_seen = sensor.scans();
                let scan = sensor.scan();
                scans.push(RecordedScan {
                    step: sim.steps(),
                    origin: scan.origin,
                    heading: scan.heading,
                    first: scan.first,
                    spacing: scan.spacing,
                    #[allow(clippy::cast_possible_truncation)] // single precision on purpose (see the field)
                    ranges: scan.ranges.iter().map(|r| *r as f32).collect(),
                });
            }
        }
    };
    perceive(&sim);
    let mut markers: Vec<Marker> = Vec::new();
    let mut spans: Vec<(Marker, u64, u64)> = Vec::new();
    // The spans held at the last step, and at this one.
    let (mut held, mut holding): (Vec<usize>, Vec<usize>) = (Vec::new(), Vec::new());
    let same = |a: &Marker, b: &Marker| a.kind == b.kind && (a.position - b.position).norm() < 1e-9;
    while sim.finished().is_none() {
        let record = sim.step(planner);
        let step = record.step;
        trace.records.push(record);
        obstacles.push(sim.obstacles().iter().map(|o| o.position).collect());
        target.push(sim.target().position);
        headings.push(sim.robot().heading);
        perceive(&sim);
        holding.clear();
        planner.markers(&mut |m| {
            if !markers.iter().any(|h| (h.position - m.position).norm() < 1e-9) {
                markers.push(m);
            }
            // Held on from the last step: its span goes on; otherwise a new stay begins.
            match held.iter().copied().find(|&i| same(&spans[i].0, &m)) {
                Some(i) => {
                    spans[i].2 = step;
                    holding.push(i);
                }
                None => {
                    spans.push((m, step, step));
                    holding.push(spans.len() - 1);
                }
            }
        });
        std::mem::swap(&mut held, &mut holding);
    }
    let result = sim.result();
    let metrics = MetricsWorkspace::new().metrics(&trace, &result, &scenario.robot.params());
    Recording {
        trace,
        result,
        metrics,
        obstacles,
        target,
        headings,
        perceived,
        scans,
        markers,
        marker_spans: spans,
        ranges: planner.ranges(),
        flag_names: planner.flag_names(),
    }
}
