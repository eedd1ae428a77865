//! Instruction counts of fixed workloads under `valgrind --tool=callgrind`: repeatable for the
//! same binary and inputs whatever else the machine is doing, so a gate on them cannot be
//! fooled by a noisy machine (`cargo xtask perf`).
//!
//! Each benchmark runs its workload twice, with a small and a large count, and reports the
//! instructions per unit (step, episode) as the difference over the difference of counts, so
//! that process start-up cancels out.

use std::path::Path;
use std::process::Command;

use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};

/// One gated workload.
#[derive(Debug, Clone)]
pub struct Bench {
    pub name: String,
    /// Arguments of `perf-workload` before the count.
    pub args: Vec<String>,
    pub small: u64,
    pub large: u64,
    /// What one unit of the count is.
    pub unit: &'static str,
}

/// A measured workload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    pub name: String,
    pub unit: String,
    pub instructions_per_unit: f64,
    /// The workload's checksum at the large count.
    pub checksum: String,
}

/// The obstacle counts of the step benchmarks.
pub const STEP_OBSTACLES: [usize; 4] = [1, 10, 100, 300];

/// The registered planners whose step is not gated here, each with its reason.
pub const STEP_EXEMPT: &[(&str, &str)] = &[
    ("straight-line", "it computes one direction and avoids nothing"),
    ("spacetime", "a search over the cells round the robot: its step costs O(cells), not O(obstacles); criterion's spacetime group measures it"),
    ("mppi", "a cycle rolls out 2,000 sequences of 56 points (about 10⁸ instructions, too many to count 550 times under callgrind in CI); its cost is O(batch × horizon), O(obstacles) only in its costmap's stamping; criterion's mppi group measures it against both"),
];

/// Every registered planner and profile whose step the gate counts: the registry's, less
/// [`STEP_EXEMPT`], so that a new planner is gated from its first commit.
#[must_use]
pub fn gated_planners() -> Vec<String> {
    harness::registry::PlannerLabel::every()
        .iter()
        .map(ToString::to_string)
        .filter(|p| !STEP_EXEMPT.iter().any(|(e, _)| e == p))
        .collect()
}

/// The gated workloads; `scenarios` is the folder of the bundled scenarios.
#[must_use]
pub fn benches(scenarios: &Path) -> Vec<Bench> {
    // The report's planners run whole episodes too.
    let planners = ["mouton", "wilschut/as-printed", "wilschut/corrected"];
    let mut out = Vec::new();
    for p in gated_planners() {
        for n in STEP_OBSTACLES {
            out.push(Bench {
                name: format!("step/{p}/{n}"),
                args: vec!["step".into(), p.clone(), n.to_string()],
                small: 50,
                large: 550,
                unit: "step",
            });
        }
    }
    for p in planners {
        for s in ["ch8_1_one_obstacle", "ch8_2_2_three_obstacles", "mfile_move1_diag_headon"] {
            out.push(Bench {
                name: format!("episode/{p}/{s}"),
                args: vec![
                    "episode".into(),
                    p.into(),
                    scenarios.join(format!("{s}.json")).to_string_lossy().to_string(),
                ],
                small: 1,
                large: 3,
                unit: "episode",
            });
        }
    }
    // The whole sweep pipeline (`compare sweep` on one thread) around the as-printed profile.
    out.push(Bench {
        name: "sweep/wilschut/as-printed".into(),
        args: vec!["sweep".into(), "wilschut/as-printed".into()],
        small: 20,
        large: 80,
        unit: "episode",
    });
    // The same over short report-style episodes from scenario files, each listed many times:
    // what a sweep costs per file and per episode beside the planner.
    out.push(Bench {
        name: "files/wilschut/as-printed".into(),
        args: vec!["files".into(), "wilschut/as-printed".into()],
        small: 200,
        large: 1000,
        unit: "episode",
    });
    for p in planners {
        out.push(Bench {
            name: format!("fields/{p}"),
            args: vec!["fields".into(), p.into()],
            small: 5,
            large: 25,
            unit: "episode",
        });
    }
    out
}

/// Runs `exe args` under callgrind: its total instruction count and its standard output.
pub fn callgrind(exe: &Path, args: &[String]) -> anyhow::Result<(u64, String)> {
    let out = Command::new("valgrind")
        .args(["--tool=callgrind", "--callgrind-out-file=/dev/null"])
        .arg(exe)
        .args(args)
        .output()
        .context("running valgrind (install it: apt-get install valgrind)")?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        bail!("{} {} failed under valgrind: {stderr}", exe.display(), args.join(" "));
    }
    let collected = stderr
        .lines()
        .find_map(|l| l.split("Collected :").nth(1))
        .with_context(|| format!("no instruction count in valgrind's output: {stderr}"))?;
    let n = collected.trim().parse().with_context(|| format!("not a count: {collected}"))?;
    Ok((n, String::from_utf8_lossy(&out.stdout).trim().to_string()))
}

/// Measures one benchmark.
pub fn measure(exe: &Path, bench: &Bench) -> anyhow::Result<Measurement> {
    let with = |count: u64| {
        let mut a = bench.args.clone();
        a.push(count.to_string());
        callgrind(exe, &a)
    };
    let (small, _) = with(bench.small)?;
    let (large, checksum) = with(bench.large)?;
    let per_unit = (large as f64 - small as f64) / (bench.large - bench.small) as f64;
    Ok(Measurement { name: bench.name.clone(), unit: bench.unit.into(), instructions_per_unit: per_unit, checksum })
}

/// The cost per added obstacle at the high end over the cost per added obstacle at the low
/// end: `((y₄ − y₃)/(x₄ − x₃)) / ((y₃ − y₂)/(x₃ − x₂))` for the last three points. 1 for a
/// straight line; for a cost growing with the square of the obstacles, `(x₄ + x₃)/(x₃ + x₂)`
/// (3.6 for 10, 100, 300 obstacles).
#[must_use]
pub fn slope_ratio(points: &[(f64, f64)]) -> f64 {
    let n = points.len();
    let [(x2, y2), (x3, y3), (x4, y4)] = [points[n - 3], points[n - 2], points[n - 1]];
    ((y4 - y3) / (x4 - x3)) / ((y3 - y2) / (x3 - x2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slope_ratio_tells_a_line_from_a_parabola() {
        let line: Vec<(f64, f64)> = [1.0, 10.0, 100.0, 300.0].iter().map(|&x| (x, 500.0 + 40.0 * x)).collect();
        assert!((slope_ratio(&line) - 1.0).abs() < 1e-12);
        let quad: Vec<(f64, f64)> = [1.0, 10.0, 100.0, 300.0].iter().map(|&x| (x, 500.0 + 0.5 * x * x)).collect();
        assert!((slope_ratio(&quad) - 400.0 / 110.0).abs() < 1e-9);
    }
}

/// What a sweep costs per simulated step against what the planner alone costs in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipelineCost {
    /// Simulated steps of the larger sweep beyond the smaller.
    pub steps: u64,
    /// Instructions of the whole `compare sweep` process per step (start-up cancels out).
    pub per_step: f64,
    /// Instructions inside the planner's `command` per step.
    pub planner_per_step: f64,
}

impl PipelineCost {
    /// The whole pipeline over the bare planner.
    #[must_use]
    pub fn ratio(&self) -> f64 {
        self.per_step / self.planner_per_step
    }
}

/// The sweep of [`pipeline`]: report-style random fields (the report's 5 m field, 1 to 12
/// obstacles, a quarter of them moving) with the as-printed profile.
#[must_use]
pub fn pipeline_spec(count: u64) -> String {
    format!(
        r#"{{"name": "pipeline", "scenarios": [{{"random": {{"count": {count}, "seed": 2011, "obstacles": [1, 12], "moving_fraction": 0.25}}}}], "planners": ["wilschut/as-printed"]}}"#
    )
}

/// One `compare sweep` of `count` cells of `workload` on one thread under callgrind: total
/// instructions, instructions inside the planner's `command`, simulated steps.
fn pipeline_run(
    compare: &Path,
    dir: &Path,
    workload: crate::pipeline::Workload,
    count: u64,
) -> anyhow::Result<(u64, u64, u64)> {
    let spec = workload.sweep_file(dir, count)?;
    let out = dir.join(format!("pipeline-{count}"));
    let profile = dir.join(format!("callgrind-{count}.out"));
    let run = Command::new("valgrind")
        .args(["--tool=callgrind"])
        .arg(format!("--callgrind-out-file={}", profile.display()))
        .arg(compare)
        .args(["sweep", &spec.to_string_lossy(), "--threads", "1", "--quiet", "--out", &out.to_string_lossy()])
        .output()
        .context("running valgrind (install it: apt-get install valgrind)")?;
    let stderr = String::from_utf8_lossy(&run.stderr);
    if !run.status.success() {
        bail!("compare sweep failed under valgrind: {stderr}");
    }
    let total: u64 = stderr
        .lines()
        .find_map(|l| l.split("Collected :").nth(1))
        .with_context(|| format!("no instruction count in valgrind's output: {stderr}"))?
        .trim()
        .parse()?;
    let annotated = Command::new("callgrind_annotate").args(["--inclusive=yes", "--auto=no"]).arg(&profile).output()?;
    let text = String::from_utf8_lossy(&annotated.stdout);
    // The inclusive cost of the planner's `command` is the largest count on a line naming it
    // (the others are its parts, attributed to the files they were inlined from).
    let planner: u64 = text
        .lines()
        .filter(|l| l.contains("<apf_wilschut::Wilschut as world::planner::Planner>::command"))
        .filter_map(|l| l.split_whitespace().next()?.replace(',', "").parse::<u64>().ok())
        .max()
        .context("no planner command in callgrind_annotate's output")?;
    let episodes = std::fs::read_to_string(out.join("episodes.csv"))?;
    let mut lines = episodes.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let column = header.iter().position(|h| *h == "steps").context("episodes.csv has no steps column")?;
    let steps = lines.map(|l| l.split(',').nth(column).unwrap_or("0").parse::<u64>().unwrap_or(0)).sum();
    Ok((total, planner, steps))
}

/// The sweep pipeline's cost per step against the bare planner's, from two sweeps of `small`
/// and `large` cells of `workload` (the first cells of both are the same, so start-up, and
/// for files the first reading of each, cancel out).
pub fn pipeline(
    compare: &Path,
    dir: &Path,
    workload: crate::pipeline::Workload,
    small: u64,
    large: u64,
) -> anyhow::Result<PipelineCost> {
    let (t0, p0, s0) = pipeline_run(compare, dir, workload, small)?;
    let (t1, p1, s1) = pipeline_run(compare, dir, workload, large)?;
    let steps = s1 - s0;
    Ok(PipelineCost {
        steps,
        per_step: (t1 as f64 - t0 as f64) / steps as f64,
        planner_per_step: (p1 as f64 - p0 as f64) / steps as f64,
    })
}
