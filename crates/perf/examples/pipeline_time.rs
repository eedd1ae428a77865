//! `cargo run --release -p perf --example pipeline_time -- [fields|files [CELLS]]`: wall-clock
//! time per step of a whole `compare sweep` process on one thread against the as-printed planner
//! alone, and the layers in between (`perf::pipeline`).

fn main() -> anyhow::Result<()> {
    let workload = perf::pipeline::Workload::parse(&std::env::args().nth(1).unwrap_or_else(|| "fields".into()))?;
    let count: u64 = std::env::args().nth(2).map_or(Ok(20_000), |a| a.parse())?;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::temp_dir().join(format!("perf-pipeline-time-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let t = perf::pipeline::times(&root.join("target/release/compare"), &dir, workload, count)?;
    let ns = |x: f64| x * 1e9;
    println!(
        "{} steps: planner {:.0} ns, + simulator {:.0} ns, + metrics {:.0} ns, + sweep {:.0} ns per step: {:.2}× the planner",
        t.steps,
        ns(t.planner),
        ns(t.simulator - t.planner),
        ns(t.metrics - t.simulator),
        ns(t.sweep - t.metrics),
        t.ratio()
    );
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
