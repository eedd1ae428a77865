//! `cargo xtask perf [--bless]`: the instruction-count gate against `results/perf-baseline.json`.

use anyhow::{bail, Context};

use crate::*;

/// The instruction-count gate: every workload of `perf::perfcount` under callgrind,
/// against `results/perf-baseline.json`. Fails when a workload grows by more than 5% or its
/// checksum changes; `--bless` records the current counts as the baseline.
pub(crate) fn perf(bless: bool) -> anyhow::Result<()> {
    use perf::perfcount::{self, Measurement};
    let mut c = cargo();
    c.args(["build", "--quiet", "--release", "-p", "perf", "--bin", "perf-workload"]);
    run(c)?;
    let exe = root().join("target/release/perf-workload");
    let benches = perfcount::benches(&root().join("bench-scenarios"));
    // Two valgrind runs at a time: the counts do not depend on what else runs.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<std::sync::Mutex<Option<anyhow::Result<Measurement>>>> =
        benches.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(b) = benches.get(i) else { break };
                *results[i].lock().expect("not poisoned") = Some(perfcount::measure(&exe, b));
            });
        }
    });
    let measured: Vec<Measurement> = results
        .into_iter()
        .map(|m| m.into_inner().expect("not poisoned").expect("every bench ran"))
        .collect::<anyhow::Result<_>>()?;
    let path = root().join("results/perf-baseline.json");
    if bless {
        std::fs::write(&path, serde_json::to_string_pretty(&measured)? + "\n")?;
        eprintln!("xtask perf: wrote {} baselines to {}", measured.len(), path.display());
        return Ok(());
    }
    let baseline: Vec<Measurement> =
        serde_json::from_str(&std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?)?;
    let mut failures = Vec::new();
    println!("{:<52} {:>14} {:>14} {:>8}", "workload", "baseline", "now", "change");
    for m in &measured {
        let Some(b) = baseline.iter().find(|b| b.name == m.name) else {
            failures.push(format!("{}: no baseline (run cargo xtask perf --bless)", m.name));
            continue;
        };
        let change = m.instructions_per_unit / b.instructions_per_unit - 1.0;
        println!(
            "{:<52} {:>14.0} {:>14.0} {:>+7.2}%",
            m.name,
            b.instructions_per_unit,
            m.instructions_per_unit,
            100.0 * change
        );
        if change > 0.05 {
            failures.push(format!(
                "{}: {:.0} instructions per {} against {:.0}: {:+.1}%",
                m.name,
                m.instructions_per_unit,
                m.unit,
                b.instructions_per_unit,
                100.0 * change
            ));
        }
        if m.checksum != b.checksum {
            failures.push(format!(
                "{}: checksum {} against {}: the workload no longer computes the same thing",
                m.name, m.checksum, b.checksum
            ));
        }
    }
    if !failures.is_empty() {
        bail!("performance gate failed:\n  {}", failures.join("\n  "));
    }
    eprintln!("xtask perf: {} workloads within 5% of the baseline", measured.len());
    Ok(())
}
