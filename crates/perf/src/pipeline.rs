//! The sweep pipeline against the bare planner, in wall-clock time: a whole `compare sweep`
//! process on one thread, and the layers inside it measured apart on the same episodes (the
//! planner alone, replayed over the observations it saw; with the simulator; with the metrics).
//! The instruction counts of the same comparison are [`crate::perfcount::pipeline`].

use std::path::Path;
use std::time::Instant;

use harness::random_fields::RandomFields;
use harness::registry::{Blueprint, PlannerLabel};
use world::metrics::MetricsWorkspace;
use world::Trace;

use crate::workload::{episode, record_observations, replay, simulate};

/// Seconds per simulated step of each layer, cumulative.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PipelineTimes {
    pub steps: u64,
    /// The planner's `command` alone.
    pub planner: f64,
    /// Planner and simulator (trace included).
    pub simulator: f64,
    /// And the metrics.
    pub metrics: f64,
    /// The whole `compare sweep` process: generation, rows, summary, files, start-up too.
    pub sweep: f64,
}

impl PipelineTimes {
    /// The whole sweep over the bare planner.
    #[must_use]
    pub fn ratio(&self) -> f64 {
        self.sweep / self.planner
    }
}

/// The best of `runs` timings of `f`, s.
fn best_of(runs: usize, mut f: impl FnMut() -> anyhow::Result<()>) -> anyhow::Result<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..runs {
        let start = Instant::now();
        f()?;
        best = best.min(start.elapsed().as_secs_f64());
    }
    Ok(best)
}

/// Times the pipeline on the sweep of [`crate::perfcount::pipeline_spec`] with `count` fields.
pub fn times(compare: &Path, dir: &Path, count: u64) -> anyhow::Result<PipelineTimes> {
    let spec = dir.join("pipeline-time.json");
    std::fs::write(&spec, crate::perfcount::pipeline_spec(count))?;
    let sweep = best_of(3, || {
        let status = std::process::Command::new(compare)
            .args(["sweep", &spec.to_string_lossy(), "--threads", "1", "--quiet", "--out"])
            .arg(dir.join("pipeline-time"))
            .status()?;
        anyhow::ensure!(status.success(), "compare sweep failed");
        Ok(())
    })?;
    let family = RandomFields { obstacles: [1, 12], ..RandomFields::preset(count) };
    let blueprint = Blueprint::default_for(PlannerLabel::AS_PRINTED);
    let scenarios: Vec<_> = (0..count).map(|i| family.generate(i)).collect();
    let recorded: Vec<_> = scenarios.iter().map(|s| record_observations(s, &blueprint)).collect();
    let mut steps = 0;
    let planner = best_of(5, || {
        steps = std::hint::black_box(replay(&blueprint, &recorded)).0;
        Ok(())
    })?;
    let simulator = best_of(3, || {
        let mut trace = Trace::new();
        std::hint::black_box(scenarios.iter().map(|s| simulate(s, &blueprint, &mut trace)).sum::<f64>());
        Ok(())
    })?;
    let metrics = best_of(3, || {
        let (mut trace, mut ws) = (Trace::new(), MetricsWorkspace::new());
        std::hint::black_box(scenarios.iter().map(|s| episode(s, &blueprint, &mut trace, &mut ws)).sum::<f64>());
        Ok(())
    })?;
    let per = |t: f64| t / steps as f64;
    Ok(PipelineTimes {
        steps,
        planner: per(planner),
        simulator: per(simulator),
        metrics: per(metrics),
        sweep: per(sweep),
    })
}
