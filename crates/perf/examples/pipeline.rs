//! `cargo run --release -p perf --example pipeline -- [fields|files [SMALL LARGE]]`: the sweep
//! pipeline's instructions per step against the bare planner's (callgrind), as in
//! `results/performance.md`.

fn main() -> anyhow::Result<()> {
    let workload = perf::pipeline::Workload::parse(&std::env::args().nth(1).unwrap_or_else(|| "fields".into()))?;
    let args: Vec<u64> = std::env::args().skip(2).map(|a| a.parse()).collect::<Result<_, _>>()?;
    let (small, large) = match args[..] {
        [s, l] => (s, l),
        _ => (100, 400),
    };
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::temp_dir().join(format!("perf-pipeline-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let cost = perf::perfcount::pipeline(&root.join("target/release/compare"), &dir, workload, small, large)?;
    println!(
        "{} steps: {:.0} instructions per step, {:.0} in the planner: {:.2}×",
        cost.steps,
        cost.per_step,
        cost.planner_per_step,
        cost.ratio()
    );
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
