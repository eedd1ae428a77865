//! Project tasks: `cargo xtask <task>`.
//!
//! - `compare`: reproduce the report's chapter 8 into `results/chapter8/` and print the table;
//! - `sweeps`: run the sweep presets into `results/sweeps/`;
//! - `perf [--bless]`: the instruction-count gate;
//! - `ci`: what CI runs after the tests: formatting, lints, docs, and the performance gate.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(root());
    c
}

fn run(mut c: Command) -> anyhow::Result<()> {
    let shown = format!("{c:?}");
    eprintln!("xtask: {shown}");
    let status = c.status().with_context(|| format!("starting {shown}"))?;
    if !status.success() {
        bail!("{shown} failed ({status})");
    }
    Ok(())
}

/// Runs the `compare` binary, built in release mode, with `args`.
fn compare(args: &[&str]) -> anyhow::Result<()> {
    let mut c = cargo();
    c.args(["run", "--quiet", "--release", "-p", "compare", "--"]).args(args);
    run(c)
}

/// Puts `results/chapter8/chapter8.md` and the claims count into the README, between its
/// markers, so that the README shows the numbers the code produces now.
fn update_readme() -> anyhow::Result<()> {
    let readme_path = root().join("README.md");
    let readme = std::fs::read_to_string(&readme_path)?;
    let table = std::fs::read_to_string(root().join("results/chapter8/chapter8.md"))?;
    let claims = std::fs::read_to_string(root().join("results/chapter8/claims.md"))?;
    let count = claims.lines().find(|l| l.contains("judgements pass")).unwrap_or("").trim().to_string();
    let (begin, end) = ("<!-- chapter8:begin -->", "<!-- chapter8:end -->");
    let (Some(a), Some(b)) = (readme.find(begin), readme.find(end)) else {
        bail!("README.md has no {begin} ... {end} markers");
    };
    let updated = format!("{}{begin}\n{table}\n{count} (`results/chapter8/claims.md`)\n{}", &readme[..a], &readme[b..]);
    if updated != readme {
        std::fs::write(&readme_path, updated)?;
    }
    Ok(())
}

/// Runs every sweep preset of `bench-scenarios/sweeps` into `results/sweeps/<preset>`.
fn sweeps() -> anyhow::Result<()> {
    let dir = root().join("bench-scenarios/sweeps");
    let mut presets: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    presets.sort();
    for p in presets {
        let name = p.file_stem().expect("a file name").to_string_lossy().to_string();
        let out = format!("results/sweeps/{name}");
        let spec = p.to_string_lossy().to_string();
        compare(&["sweep", &spec, "--out", &out, "--quiet"])?;
    }
    Ok(())
}

/// The instruction-count gate: every workload of `compare::perfcount` under callgrind,
/// against `results/perf-baseline.json`. Fails when a workload grows by more than 5% or its
/// checksum changes; `--bless` records the current counts as the baseline.
fn perf(bless: bool) -> anyhow::Result<()> {
    use compare::perfcount::{self, Measurement};
    let mut c = cargo();
    c.args(["build", "--quiet", "--release", "-p", "compare", "--bin", "perf-workload"]);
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

fn ci() -> anyhow::Result<()> {
    let mut c = cargo();
    c.args(["fmt", "--all", "--", "--check"]);
    run(c)?;
    let mut c = cargo();
    c.args(["clippy", "--workspace", "--all-targets", "--quiet", "--", "-D", "warnings"]);
    run(c)?;
    let mut c = cargo();
    c.args(["doc", "--workspace", "--no-deps", "--quiet"]).env("RUSTDOCFLAGS", "-D warnings");
    run(c)?;
    perf(false)
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rest: Vec<&str> = args.iter().skip(1).map(String::as_str).collect();
    let result = match args.first().map(String::as_str) {
        Some("compare") => {
            let mut a = vec!["reproduce"];
            a.extend(&rest);
            compare(&a).and_then(|()| update_readme())
        }
        Some("ci") => ci(),
        Some("sweeps") => sweeps(),
        Some("perf") => perf(rest.contains(&"--bless")),
        _ => {
            eprintln!("usage: cargo xtask <compare|sweeps|perf [--bless]|ci>\n  compare   reproduce chapter 8 into results/chapter8 and print the table\n  sweeps    run the sweep presets of bench-scenarios/sweeps into results/sweeps\n  perf      instruction counts of fixed workloads against results/perf-baseline.json (--bless: record)\n  ci        formatting, lints, docs and the performance gate");
            return std::process::ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
