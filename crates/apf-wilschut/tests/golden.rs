//! The as-printed profile against the report's own code, run in Octave (`reference/golden`).
//!
//! For each of the 29 golden scenarios: every position and velocity of the first 150 steps
//! within 1e-9 of the trace, and the 1000-step runs ending the same way (reached or not,
//! same step count, collided or not). The largest deviation over the whole runs is printed.

use std::path::{Path, PathBuf};

use apf_wilschut::{Profile, Wilschut, WilschutConfig};
use world::{CompletionRule, Scenario, SimConfig, Simulator, Trace};

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reference/golden")
}

#[derive(Debug, serde::Deserialize)]
struct GoldenRow {
    step: u64,
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
}

#[derive(Debug, serde::Deserialize)]
struct SummaryRow {
    scenario: String,
    max_steps: u64,
    reached: u8,
    steps: u64,
    collided: u8,
    collided_swept: u8,
}

fn planner_for(s: &Scenario) -> Wilschut {
    // The scenario's settings over the printed profile, as the harness lays them.
    let mut cfg: WilschutConfig = serde_json::from_value(s.settings["wilschut"].clone()).unwrap();
    cfg.profile = Profile::AsPrinted;
    assert_eq!(cfg.profile, Profile::AsPrinted);
    Wilschut::new(cfg)
}

fn run(s: &Scenario, max_steps: u64) -> (world::EpisodeResult, Trace) {
    let mut planner = planner_for(s);
    let mut trace = Trace::new();
    let cfg = SimConfig {
        stop_on_collision: false,
        completion: CompletionRule::BeforeStep,
        max_steps: Some(max_steps),
        settle_steps: 0,
        ..SimConfig::default()
    };
    let r = Simulator::run(s, &mut planner, cfg, &mut trace);
    (r, trace)
}

#[test]
fn as_printed_matches_every_golden_trace() {
    let dir = golden_dir();
    let mut summary: Vec<SummaryRow> =
        csv::Reader::from_path(dir.join("results/summary.csv")).unwrap().deserialize().map(Result::unwrap).collect();
    summary.sort_by(|a, b| (&a.scenario, a.max_steps).cmp(&(&b.scenario, b.max_steps)));
    assert_eq!(summary.len(), 58);

    let mut failures = Vec::new();
    let mut worst_150 = (0.0f64, String::new());
    let mut worst_all = (0.0f64, String::new());
    let mut identical = 0;
    for row in &summary {
        let text = std::fs::read_to_string(dir.join(format!("scenarios/{}.json", row.scenario))).unwrap();
        let scenario = Scenario::from_json(&text).unwrap();
        let (result, trace) = run(&scenario, row.max_steps);
        let golden: Vec<GoldenRow> =
            csv::Reader::from_path(dir.join(format!("results/{}__max{}.csv", row.scenario, row.max_steps)))
                .unwrap()
                .deserialize()
                .map(Result::unwrap)
                .collect();
        let label = format!("{} (max {})", row.scenario, row.max_steps);
        let sampled_collision = trace.records.iter().any(|r| r.clearance.is_some_and(|c| c < 0.0));
        if result.reached != (row.reached == 1) || result.steps != row.steps || sampled_collision != (row.collided == 1)
        {
            failures.push(format!(
                "{label}: ours reached={} steps={} collided={}, golden reached={} steps={} collided={}",
                result.reached, result.steps, sampled_collision, row.reached, row.steps, row.collided
            ));
        }
        if result.collided != (row.collided_swept == 1) {
            eprintln!(
                "note {label}: swept collision ours={} golden (linear sweep)={}",
                result.collided, row.collided_swept
            );
        }
        let mut run_dev = 0.0f64;
        for (ours, g) in trace.records.iter().zip(&golden) {
            assert_eq!(ours.step, g.step);
            let dev = [
                (ours.position.x - g.x).abs(),
                (ours.position.y - g.y).abs(),
                (ours.velocity.x - g.vx).abs(),
                (ours.velocity.y - g.vy).abs(),
            ]
            .into_iter()
            .fold(0.0, f64::max);
            run_dev = run_dev.max(dev);
            if dev > worst_all.0 {
                worst_all = (dev, format!("{label} step {}", g.step));
            }
            if g.step <= 150 {
                if dev > worst_150.0 {
                    worst_150 = (dev, format!("{label} step {}", g.step));
                }
                if dev > 1e-9 {
                    failures.push(format!("{label} step {}: deviation {dev:e}", g.step));
                    break;
                }
            }
        }
        if run_dev == 0.0 && trace.records.len() == golden.len() {
            identical += 1;
        }
    }
    eprintln!("{identical} of {} runs are bit-identical to the golden traces", summary.len());
    eprintln!("largest deviation in the first 150 steps: {:e} ({})", worst_150.0, worst_150.1);
    eprintln!("largest deviation over the whole runs:    {:e} ({})", worst_all.0, worst_all.1);
    assert!(failures.is_empty(), "{} mismatches:\n{}", failures.len(), failures.join("\n"));
}
