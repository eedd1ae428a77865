//! Fixed workloads for the instruction-count gate (`cargo xtask perf`), one per invocation:
//!
//! ```text
//! perf-workload step PLANNER OBSTACLES STEPS
//! perf-workload episode PLANNER SCENARIO.json REPEATS     (with metrics)
//! perf-workload simulate PLANNER SCENARIO.json REPEATS    (planner and simulator only)
//! perf-workload fields PLANNER COUNT
//! perf-workload sweep PLANNER COUNT                       (the whole sweep pipeline, 1 thread)
//! perf-workload files PLANNER COUNT                       (the same over 40 scenario files listed in turn)
//! perf-workload pipeline-times fields|files COUNT         (perf::pipeline, timed; prints JSON)
//! ```
//!
//! Each prints a checksum of what it computed, so that a workload that stops doing its work
//! is caught, not just one that does it more slowly.

use std::path::Path;
use std::process::ExitCode;

use harness::registry::PlannerLabel;
use perf::workload::{self, StepBench};
use world::metrics::MetricsWorkspace;
use world::{Limits, Trace};

fn run(args: &[String]) -> anyhow::Result<f64> {
    let arg = |i: usize| args.get(i).map(String::as_str).ok_or_else(|| anyhow::anyhow!("missing argument {i}"));
    let spec = if arg(0)? == "pipeline-times" {
        PlannerLabel::AS_PRINTED
    } else {
        PlannerLabel::parse(arg(1)?).map_err(|e| anyhow::anyhow!(e))?
    };
    match arg(0)? {
        "step" => {
            let mut bench = StepBench::new(spec, arg(2)?.parse()?);
            Ok(bench.run(arg(3)?.parse()?))
        }
        "episode" => {
            let scenario = harness::io::read_scenario(Path::new(arg(2)?), &Limits::default())?;
            let (mut trace, mut ws) = (Trace::new(), MetricsWorkspace::new());
            let repeats: u64 = arg(3)?.parse()?;
            let blueprint = workload::blueprint_for(&scenario, spec);
            Ok((0..repeats).map(|_| workload::episode(&scenario, &blueprint, &mut trace, &mut ws)).sum())
        }
        "simulate" => {
            let scenario = harness::io::read_scenario(Path::new(arg(2)?), &Limits::default())?;
            let mut trace = Trace::new();
            let repeats: u64 = arg(3)?.parse()?;
            let blueprint = workload::blueprint_for(&scenario, spec);
            Ok((0..repeats).map(|_| workload::simulate(&scenario, &blueprint, &mut trace)).sum())
        }
        "fields" => {
            let (mut trace, mut ws) = (Trace::new(), MetricsWorkspace::new());
            let fields = workload::random_fields(arg(2)?.parse()?);
            let blueprint = harness::registry::Blueprint::default_for(spec);
            Ok(fields.iter().map(|s| workload::episode(s, &blueprint, &mut trace, &mut ws)).sum())
        }
        "sweep" => workload::sweep(spec, arg(2)?.parse()?),
        "files" => workload::sweep_files(spec, arg(2)?.parse()?),
        "pipeline-times" => {
            // Timed here, in a release build, next to the `compare` binary it runs.
            let exe = std::env::current_exe()?;
            let compare = exe.with_file_name("compare");
            let dir = std::env::temp_dir().join(format!("perf-pipeline-times-{}", std::process::id()));
            std::fs::create_dir_all(&dir)?;
            let workload = perf::pipeline::Workload::parse(arg(1)?)?;
            let t = perf::pipeline::times(&compare, &dir, workload, arg(2)?.parse()?)?;
            std::fs::remove_dir_all(&dir)?;
            println!("{}", serde_json::to_string(&t)?);
            Ok(t.steps as f64)
        }
        other => anyhow::bail!("unknown workload {other:?}"),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(checksum) => {
            println!("checksum={checksum:.9e}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}\nusage: perf-workload step|episode|simulate|fields|sweep|files PLANNER ARG COUNT");
            ExitCode::from(2)
        }
    }
}
