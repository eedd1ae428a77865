//! Project tasks: `cargo xtask <task>`.
//!
//! - `compare`: reproduce the report's chapter 8 into `results/chapter8/` and print the table;
//! - `sweeps`: run the sweep presets into `results/sweeps/`;
//! - `benchmarks [--neighbourhood]`: BARN and DynaBARN into `results/benchmarks/` (or only the
//!   best reactive BARN entrant, plain and behind the filter, at nine wall margins, and the
//!   best DynaBARN entrant at 45 sets of horizon, margin and growth);
//! - `perf [--bless]`: the instruction-count gate;
//! - `bench`: criterion benchmarks and timed measurements into `results/performance.md`;
//! - `ci`: what CI runs after the tests: formatting, lints, docs, and the performance gate;
//! - `python [PYTEST ARGS]`: the Python package built into a virtual environment
//!   (`target/python-venv`) and its pytest tests run;
//! - `browser [PYTEST ARGS]`: the replay page tested in headless Chromium (Playwright).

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
    let table = std::fs::read_to_string(root().join("results/chapter8/chapter8.md"))?;
    let claims = std::fs::read_to_string(root().join("results/chapter8/claims.md"))?;
    let count = claims.lines().find(|l| l.contains("judgements pass")).unwrap_or("").trim().to_string();
    splice_readme("chapter8", &format!("{table}\n{count} (`results/chapter8/claims.md`)\n"))?;
    let summary = std::fs::read_to_string(root().join("results/chapter8/summary.md"))?;
    splice_readme("chapter8-summary", &summary)?;
    let others = std::fs::read_to_string(root().join("results/chapter8/others.md"))?;
    splice_readme("chapter8-others", &others)
}

/// The random-fields summary, with the columns that compare planners, for the README.
fn random_fields_table(out: &str, safety: bool) -> anyhow::Result<String> {
    let text = std::fs::read_to_string(root().join(out).join("summary.md"))?;
    let rows: Vec<Vec<String>> = text
        .lines()
        .filter(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect();
    let Some(header) = rows.first() else { bail!("{out}/summary.md holds no table") };
    let wanted = [
        "planner",
        "profile",
        "episodes",
        "reached %",
        "collided %",
        "timed out %",
        "infeasible safety %",
        "collided, always feasible %",
        "completion time s: mean [95% CI]",
        "path length m: mean",
        "min clearance m: median",
        "SPARC: mean",
    ];
    // The safety columns only where a filter ran.
    let wanted: Vec<&str> = wanted.into_iter().filter(|w| safety || !w.contains("feasible")).collect();
    let index: Vec<usize> = wanted
        .iter()
        .map(|w| header.iter().position(|h| h == w).with_context(|| format!("summary.md has no column {w:?}")))
        .collect::<anyhow::Result<_>>()?;
    let pick =
        |r: &Vec<String>| index.iter().map(|&i| r.get(i).cloned().unwrap_or_default()).collect::<Vec<_>>().join(" | ");
    let mut md = format!("| {} |\n|{}\n", pick(header), "---|".repeat(wanted.len()));
    for r in rows.iter().skip(2) {
        md.push_str(&format!("| {} |\n", pick(r)));
    }
    Ok(md)
}

/// Replaces the README's text between `<!-- {marker}:begin -->` and `<!-- {marker}:end -->`.
fn splice_readme(marker: &str, text: &str) -> anyhow::Result<()> {
    let readme_path = root().join("README.md");
    let readme = std::fs::read_to_string(&readme_path)?;
    let (begin, end) = (format!("<!-- {marker}:begin -->"), format!("<!-- {marker}:end -->"));
    let (Some(a), Some(b)) = (readme.find(&begin), readme.find(&end)) else {
        bail!("README.md has no {begin} ... {end} markers");
    };
    let updated = format!("{}{begin}\n{text}{}", &readme[..a], &readme[b..]);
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
        match name.as_str() {
            "random_fields" => splice_readme("random-fields", &random_fields_table(&out, false)?)?,
            "random_fields_safe" => splice_readme("random-fields-safe", &random_fields_table(&out, true)?)?,
            _ => {}
        }
    }
    Ok(())
}

/// The instruction-count gate: every workload of `perf::perfcount` under callgrind,
/// against `results/perf-baseline.json`. Fails when a workload grows by more than 5% or its
/// checksum changes; `--bless` records the current counts as the baseline.
fn perf(bless: bool) -> anyhow::Result<()> {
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

/// Median of a criterion benchmark, ns; `None` if it has not been run.
fn criterion_median(id: &str) -> Option<f64> {
    let path = root().join("target/criterion").join(id).join("new/estimates.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    v["median"]["point_estimate"].as_f64()
}

/// Wall time and peak resident memory of a command, with GNU time when it is there.
fn timed(cmd: &[&str]) -> anyhow::Result<(f64, Option<u64>)> {
    let gnu_time = Path::new("/usr/bin/time").exists();
    let mut c = if gnu_time {
        let mut c = Command::new("/usr/bin/time");
        c.args(["-f", "XTASK-RSS %M"]).args(cmd);
        c
    } else {
        let mut c = Command::new(cmd[0]);
        c.args(&cmd[1..]);
        c
    };
    c.current_dir(root());
    let start = std::time::Instant::now();
    let out = c.output().with_context(|| format!("running {cmd:?}"))?;
    let secs = start.elapsed().as_secs_f64();
    if !out.status.success() {
        bail!("{cmd:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    let rss = String::from_utf8_lossy(&out.stderr)
        .lines()
        .find_map(|l| l.strip_prefix("XTASK-RSS ").and_then(|x| x.trim().parse().ok()));
    Ok((secs, rss))
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// What the timed sections need: the binaries and a scratch folder.
struct BenchContext {
    compare_bin: String,
    workload_bin: String,
    tmp: PathBuf,
}

impl BenchContext {
    fn tmp(&self, name: &str) -> String {
        self.tmp.join(name).to_string_lossy().to_string()
    }
}

fn verdict(ok: bool) -> &'static str {
    if ok {
        "met"
    } else {
        "**missed**"
    }
}

/// `cargo xtask bench`: runs the criterion benchmarks and the timed measurements, and writes
/// `results/performance.md` with every target and its measured value.
fn bench(skip_criterion: bool) -> anyhow::Result<()> {
    if !skip_criterion {
        let mut c = cargo();
        c.args(["bench", "-p", "perf", "--bench", "planners", "--bench", "baselines"]);
        run(c)?;
    }
    let mut c = cargo();
    c.args(["build", "--quiet", "--release", "-p", "compare", "-p", "perf", "--bins"]);
    run(c)?;
    let ctx = BenchContext {
        compare_bin: root().join("target/release/compare").to_string_lossy().to_string(),
        workload_bin: root().join("target/release/perf-workload").to_string_lossy().to_string(),
        tmp: std::env::temp_dir().join(format!("xtask-bench-{}", std::process::id())),
    };
    std::fs::create_dir_all(&ctx.tmp)?;
    let mut md = String::new();
    bench_header(&mut md)?;
    bench_steps(&mut md)?;
    bench_safety(&mut md)?;
    bench_lidar(&mut md)?;
    bench_spacetime(&mut md)?;
    bench_baselines(&mut md)?;
    bench_episodes(&mut md)?;
    bench_sweeps(&mut md, &ctx)?;
    bench_pipeline(&mut md, &ctx)?;
    bench_python(&mut md)?;
    bench_octave(&mut md, &ctx)?;
    std::fs::write(root().join("results/performance.md"), &md)?;
    let _ = std::fs::remove_dir_all(&ctx.tmp);
    print!("{md}");
    Ok(())
}

/// The machine, the compiler, the commit.
fn bench_header(md: &mut String) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    let sh = |cmd: &[&str]| -> String {
        Command::new(cmd[0])
            .args(&cmd[1..])
            .current_dir(root())
            .output()
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
            .unwrap_or_default()
    };
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_default();
    let mem = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .next()
                .map(|l| l.split_whitespace().nth(1).unwrap_or("0").parse::<u64>().unwrap_or(0) / 1024 / 1024)
        })
        .unwrap_or(0);
    writeln!(md, "# Performance\n\nGenerated by `cargo xtask bench`; do not edit. Times are wall-clock on a shared, noisy machine:\nread them as the order of magnitude; the instruction counts (`results/perf-baseline.json`, gated\nby `cargo xtask perf` in CI) are the repeatable measure.\n")?;
    writeln!(
        md,
        "- machine: {cpu}, {} cores, {mem} GiB",
        std::thread::available_parallelism().map_or(0, std::num::NonZero::get)
    )?;
    writeln!(md, "- compiler: {}", sh(&["rustc", "--version"]))?;
    writeln!(md, "- commit: {}", sh(&["git", "rev-parse", "--short", "HEAD"]))?;
    writeln!(md, "- date: {}\n", sh(&["date", "-u", "+%Y-%m-%d %H:%M UTC"]))?;

    Ok(())
}

/// DWA and ORCA against the figures they are held to (`perf/benches/baselines.rs`).
fn bench_baselines(md: &mut String) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    let us = |x: Option<f64>| x.map_or("-".to_string(), |ns| format!("{:.2} µs", ns / 1000.0));
    writeln!(md, "\n## DWA and ORCA against their published figures (criterion median)\n")?;
    // PythonRobotics' dynamic_window_approach.py: 25.6 ms a control step on this kind of machine.
    let python_ns = 25.6e6;
    let dwa = criterion_median("dwa/pythonrobotics-window/15");
    let speedup = dwa.map(|d| python_ns / d);
    writeln!(md, "DWA on PythonRobotics' window and horizon (about 320 samples, 3 s, 15 point obstacles): ours\n{} a step, PythonRobotics' 25.6 ms: {} faster (target at least 500×: {}). With our defaults\n(18 × 18 grid): {}.\n",
        us(dwa), speedup.map_or("-".into(), |x| format!("{x:.0}×")), verdict(speedup.is_some_and(|x| x >= 500.0)), us(criterion_median("dwa/defaults/15")))?;
    writeln!(md, "ORCA: our planner's step (neighbours gathered, converted to `f32`, the preferred velocity)\nagainst `dodgy_2d`'s bare query on the same agents, every obstacle a neighbour. Published for\n`dodgy_2d`: 1.5 µs a query at 20 obstacles, 23 µs at 300 (another scene: the count of active\nconstraints decides).\n\n| obstacles | dodgy_2d query | our step | added | target |\n|---:|---:|---:|---:|---|")?;
    for n in [20, 300] {
        let bare = criterion_median(&format!("orca/dodgy_2d-query/{n}"));
        let ours = criterion_median(&format!("orca/planner-step/{n}"));
        let added = bare.zip(ours).map(|(b, o)| o / b - 1.0);
        writeln!(
            md,
            "| {n} | {} | {} | {} | under 10%: {} |",
            us(bare),
            us(ours),
            added.map_or("-".into(), |a| format!("{:+.1}%", 100.0 * a)),
            verdict(added.is_some_and(|a| a < 0.10))
        )?;
    }
    writeln!(md)?;
    Ok(())
}

/// The lidar's scan and its perception in a BARN world.
fn bench_lidar(md: &mut String) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    // Criterion keeps a benchmark `group/name/parameter` in the folder `group/name_parameter`.
    let scan = criterion_median("lidar/scan-720_barn-1");
    let exact = criterion_median("lidar/exact-720_barn-1");
    let perceive = criterion_median("lidar/perceive-circles_barn-1");
    let us = |x: Option<f64>| x.map_or("-".into(), |ns| format!("{:.2} µs", ns / 1000.0));
    writeln!(md, "\n## The lidar (criterion median)\n\nBARN world 1 from its start, facing the goal: 301 cylinders, 720 beams over 270°, noise on.\n")?;
    writeln!(md, "| what | time | target | |\n|---|---:|---|---|")?;
    writeln!(md, "| one scan | {} | ≤ 20 µs | {} |", us(scan), verdict(scan.is_some_and(|t| t <= 20_000.0)))?;
    writeln!(md, "| of which the exact casting (no noise) | {} | | |", us(exact))?;
    writeln!(md, "| its perception (clusters, circles, tracks) | {} | | |", us(perceive))?;
    if let (Some(scan), Some(exact)) = (scan, exact) {
        writeln!(
            md,
            "\nThe noise costs {:.1} µs of the scan: one ziggurat normal per return (Marsaglia & Tsang 2000;\n\
             about 99% of draws are one 64-bit draw, a table look-up and a comparison). The casting tries\n\
             near obstacles first and skips beams they already stopped.",
            (scan - exact) / 1000.0
        )?;
    }
    Ok(())
}

/// The safety filter's cost per step: the straight-line planner behind it against plain.
fn bench_safety(md: &mut String) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    writeln!(md, "\n## The safety filter (criterion median)\n\nOne step among `n` obstacles of the same crowded scenario; the filter's cost is the\ndifference between the straight-line planner behind it and plain.\n")?;
    writeln!(md, "| n | straight-line | straight-line+safe | the filter | wilschut/corrected+safe | target | |\n|---:|---:|---:|---:|---:|---|---|")?;
    for (n, target) in [(10, 5_000.0), (300, 50_000.0)] {
        let plain = criterion_median(&format!("safety/straight-line/{n}"));
        let safe = criterion_median(&format!("safety/straight-line+safe/{n}"));
        let wilschut = criterion_median(&format!("safety/wilschut_corrected+safe/{n}"));
        let filter = safe.zip(plain).map(|(a, b)| a - b);
        let cell = |x: Option<f64>| {
            x.map_or(
                "-".into(),
                |ns| if ns < 1000.0 { format!("{ns:.0} ns") } else { format!("{:.2} µs", ns / 1000.0) },
            )
        };
        writeln!(
            md,
            "| {n} | {} | {} | {} | {} | ≤ {:.0} µs | {} |",
            cell(plain),
            cell(safe),
            cell(filter),
            cell(wilschut),
            target / 1000.0,
            verdict(filter.is_some_and(|f| f <= target))
        )?;
    }
    Ok(())
}

/// `spacetime`'s plan among DynaBARN's moving cylinders.
fn bench_spacetime(md: &mut String) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    writeln!(md, "\n## `spacetime` (criterion median)\n\nOne plan of the space-time planner, ten seconds into DynaBARN world 1 (6 moving cylinders and\nthe walls), with its defaults (a grid of 43 × 43 cells of 0.1 m, 10 layers of 0.4 s, 13\nmoves) and on the grid of `spacetime+replay+watch` (83 × 83 cells of 0.05 m, 49 moves); a\nstep whose way is doomed plans twice.\n")?;
    writeln!(md, "| grid | plan | |\n|---|---:|---|")?;
    for (grid, id) in [("0.1 m (default)", "spacetime/plan_dynabarn-1"), ("0.05 m", "spacetime/plan-fine_dynabarn-1")] {
        let plan = criterion_median(id);
        writeln!(
            md,
            "| {grid} | {} | no target set |",
            plan.map_or("-".into(), |ns| format!("{:.1} µs", ns / 1000.0))
        )?;
    }
    Ok(())
}

/// One planner step at 1 to 300 obstacles.
fn bench_steps(md: &mut String) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    // Step targets.
    writeln!(md, "## One planner step (criterion median)\n\nA robot in mid-course among `n` obstacles, many inside the influence range and approached\n(`perf::workload::crowded_scenario`).\n")?;
    writeln!(md, "| planner | 1 | 10 | 100 | 300 | target | |\n|---|---:|---:|---:|---:|---|---|")?;
    let baseline: Vec<perf::perfcount::Measurement> = serde_json::from_str(
        &std::fs::read_to_string(root().join("results/perf-baseline.json")).unwrap_or_else(|_| "[]".into()),
    )
    .unwrap_or_default();
    for (label, dir, target10, target300) in [
        ("wilschut/corrected", "wilschut_corrected", Some(150.0), Some(3000.0)),
        ("wilschut/as-printed", "wilschut_as-printed", Some(300.0), None),
        ("mouton", "mouton", Some(300.0), None),
        ("dwa", "dwa", None, None),
        ("orca", "orca", None, None),
        ("khatib", "khatib", None, None),
    ] {
        let t: Vec<Option<f64>> =
            [1, 10, 100, 300].iter().map(|n| criterion_median(&format!("step/{dir}/{n}"))).collect();
        let cell = |x: Option<f64>| {
            x.map_or(
                "-".into(),
                |ns| if ns < 1000.0 { format!("{ns:.0} ns") } else { format!("{:.2} µs", ns / 1000.0) },
            )
        };
        let ok10 = target10.is_none_or(|tt| t[1].is_some_and(|x| x <= tt));
        let ok300 = target300.is_none_or(|tt| t[3].is_some_and(|x| x <= tt));
        let (target, shown) = match (target10, target300) {
            (Some(a), Some(tt)) => {
                (format!("≤ {a:.0} ns at 10, ≤ {:.0} µs at 300", tt / 1000.0), verdict(ok10 && ok300))
            }
            (Some(a), None) => (format!("≤ {a:.0} ns at 10"), verdict(ok10 && ok300)),
            // The other planners are held to their published figures (below).
            _ => ("-".to_string(), "-"),
        };
        writeln!(
            md,
            "| {label} | {} | {} | {} | {} | {target} | {shown} |",
            cell(t[0]),
            cell(t[1]),
            cell(t[2]),
            cell(t[3])
        )?;
    }
    writeln!(md, "\nInstructions per step (callgrind; the linearity test fits these):\n\n| planner | 1 | 10 | 100 | 300 | per added obstacle (100 → 300) |\n|---|---:|---:|---:|---:|---:|")?;
    for label in ["wilschut/corrected", "wilschut/as-printed", "mouton", "dwa", "orca", "khatib"] {
        let ins: Vec<Option<f64>> = [1, 10, 100, 300]
            .iter()
            .map(|n| baseline.iter().find(|m| m.name == format!("step/{label}/{n}")).map(|m| m.instructions_per_unit))
            .collect();
        let cell = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.0}"));
        let slope = match (ins[2], ins[3]) {
            (Some(a), Some(b)) => format!("{:.0}", (b - a) / 200.0),
            _ => "-".into(),
        };
        writeln!(
            md,
            "| {label} | {} | {} | {} | {} | {slope} |",
            cell(ins[0]),
            cell(ins[1]),
            cell(ins[2]),
            cell(ins[3])
        )?;
    }

    Ok(())
}

/// Whole episodes of the bundled scenarios.
fn bench_episodes(md: &mut String) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    writeln!(md, "\n## Whole episodes (criterion median)\n\n| scenario | mouton | wilschut/as-printed | wilschut/corrected |\n|---|---:|---:|---:|")?;
    for s in ["ch8_1_one_obstacle", "ch8_2_2_three_obstacles", "mfile_move1_diag_headon"] {
        let t: Vec<String> = ["mouton", "wilschut_as-printed", "wilschut_corrected"]
            .iter()
            .map(|p| {
                criterion_median(&format!("episode/{p}/{s}")).map_or("-".into(), |ns| format!("{:.1} µs", ns / 1000.0))
            })
            .collect();
        writeln!(md, "| {s} | {} | {} | {} |", t[0], t[1], t[2])?;
    }

    Ok(())
}

/// Sweep throughput, speed-up and memory.
fn bench_sweeps(md: &mut String, ctx: &BenchContext) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    let (compare_bin, tmp_s) = (ctx.compare_bin.as_str(), |n: &str| ctx.tmp(n));
    // Sweeps.
    let one = criterion_median("sweep/random-fields-3000-episodes/1");
    let two = criterion_median("sweep/random-fields-3000-episodes/2");
    writeln!(md, "\n## Sweeps\n")?;
    if let (Some(a), Some(b)) = (one, two) {
        let eff = a / b;
        writeln!(md, "- 3,000 random-field episodes (criterion, files written): {:.0} episodes/s on 1 thread, {:.0} on 2, a speed-up of {eff:.2}×.\n  A sweep this small spends a fixed part alone: the last batch's write and fsync, the summary, the renames.", 3000.0 / (a * 1e-9), 3000.0 / (b * 1e-9))?;
    }
    // The target is the report's planners over the preset's 1,000 fields; the preset itself
    // holds every planner, each also guided.
    let preset = "bench-scenarios/sweeps/random_fields.json";
    let mut spec: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(root().join(preset))?)?;
    let all_planners = spec["planners"].as_array().map_or(0, Vec::len);
    spec["planners"] = serde_json::json!(["mouton", "wilschut/as-printed", "wilschut/corrected"]);
    let report_spec = tmp_s("random_fields_report.json");
    std::fs::write(&report_spec, serde_json::to_string(&spec)?)?;
    let time_of = |file: &str, out: &str| -> anyhow::Result<f64> {
        let runs: Vec<f64> = (0..3)
            .map(|_| timed(&[compare_bin, "sweep", file, "--out", &tmp_s(out), "--quiet"]).map(|x| x.0))
            .collect::<anyhow::Result<_>>()?;
        Ok(median(runs))
    };
    let t_report = time_of(&report_spec, "preset-report")?;
    let t_preset = time_of(preset, "preset")?;
    writeln!(md, "- the 1,000-field random sweep preset with the report's planners and profiles (3,000 episodes): {t_report:.2} s (target < 5 s: {}); the whole preset ({all_planners} planners, {} episodes): {t_preset:.2} s", verdict(t_report < 5.0), all_planners * 1000)?;
    let e4 = "bench-scenarios/perf/sweep_1e4.json";
    let runs: Vec<(f64, Option<u64>)> = (0..3)
        .map(|_| timed(&[compare_bin, "sweep", e4, "--out", &tmp_s("e4"), "--quiet"]))
        .collect::<anyhow::Result<_>>()?;
    let t4 = median(runs.iter().map(|r| r.0).collect());
    let m4 = runs[0].1;
    let singles: Vec<f64> = (0..3)
        .map(|_| timed(&[compare_bin, "sweep", e4, "--out", &tmp_s("e4one"), "--quiet", "--threads", "1"]).map(|x| x.0))
        .collect::<anyhow::Result<_>>()?;
    let t4_one = median(singles);
    writeln!(md, "- 10,002 episodes on 1 thread {t4_one:.2} s, on 2 threads {t4:.2} s: parallel speed-up {:.2}× (target ≥ 1.8×: {})", t4_one / t4, verdict(t4_one / t4 >= 1.8))?;
    let (t6, m6) =
        timed(&[compare_bin, "sweep", "bench-scenarios/perf/sweep_1e6.json", "--out", &tmp_s("e6"), "--quiet"])?;
    let kb = |m: Option<u64>| m.map_or("not measured".into(), |k| format!("{:.1} MB", k as f64 / 1024.0));
    writeln!(md, "- 10,002 episodes (`bench-scenarios/perf/sweep_1e4.json`): peak resident memory {}", kb(m4))?;
    writeln!(md, "- 1,000,002 episodes (`bench-scenarios/perf/sweep_1e6.json`): {t6:.1} s (target < 60 s: {}), peak resident memory {}", verdict(t6 < 60.0), kb(m6))?;
    writeln!(md, "  Memory is bounded, not quite flat: each summary group keeps at most 65,536 values per metric for its median\n  (3 groups × 8 metrics × 512 KB = 12.6 MB at most), reached from about 200,000 episodes on; beyond that it\n  stays put whatever the number of episodes. Rows are streamed to disk.")?;

    Ok(())
}

/// The sweep pipeline against the bare planner: time per step of each layer, and instructions.
fn bench_pipeline(md: &mut String, ctx: &BenchContext) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    let compare = Path::new(&ctx.compare_bin);
    // Timed in the release build of perf-workload: xtask itself is not optimised.
    let out = Command::new(&ctx.workload_bin).args(["pipeline-times", "-", "20000"]).output()?;
    if !out.status.success() {
        bail!("perf-workload pipeline-times failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    let json = stdout.lines().find(|l| l.starts_with('{')).context("no timings from perf-workload")?;
    let t: perf::pipeline::PipelineTimes = serde_json::from_str(json)?;
    let ns = |x: f64| x * 1e9;
    writeln!(md, "\n## The sweep pipeline against the bare planner\n")?;
    writeln!(md, "A `compare sweep` of the as-printed profile over 20,000 report-style random fields (the report's 5 m\nfield, 1 to 12 obstacles, a quarter of them moving; {} steps), one thread, the whole process, against\nthe planner alone replayed over the observations of the same episodes (`perf::pipeline`):\n", t.steps)?;
    writeln!(md, "| layer | ns per step |\n|---|---:|")?;
    writeln!(md, "| the planner's `command` alone | {:.0} |", ns(t.planner))?;
    writeln!(md, "| + the simulator (dynamics, swept collisions, trace) | {:.0} |", ns(t.simulator - t.planner))?;
    writeln!(
        md,
        "| + the metrics (SPARC's padded FFT, LDLJ, peaks, reversals) | {:.0} |",
        ns(t.metrics - t.simulator)
    )?;
    writeln!(
        md,
        "| + the sweep (field generation, rows, summary, files, start-up) | {:.0} |",
        ns(t.sweep - t.metrics)
    )?;
    writeln!(md, "| **the whole sweep** | **{:.0}** |\n", ns(t.sweep))?;
    writeln!(
        md,
        "The whole sweep costs {:.2}× the bare planner step (target ≤ 2×: {}).",
        t.ratio(),
        verdict(t.ratio() <= 2.0)
    )?;
    match perf::perfcount::pipeline(compare, &ctx.tmp, 100, 400) {
        Ok(c) => writeln!(md, "In instructions (callgrind, start-up cancelled by two sweeps of 100 and 400 fields): {:.0} per step for\nthe whole process against {:.0} inside the planner's `command`, {:.2}×; callgrind counts the 16 KB zero fill of\nSPARC's padded FFT input (`rep stosb`) as 16,000 instructions, about 200 per step, which take a few nanoseconds.", c.per_step, c.planner_per_step, c.ratio())?,
        Err(e) => writeln!(md, "In instructions: not measured ({e:#}).")?,
    }
    Ok(())
}

/// The report's own code in Octave against the as-printed profile.
fn bench_octave(md: &mut String, ctx: &BenchContext) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    let workload_bin = ctx.workload_bin.as_str();
    // The report's own code.
    writeln!(md, "\n## Against the report's own code (GNU Octave)\n")?;
    if Command::new("octave-cli").arg("--version").output().is_ok() {
        let names = ["ch8_1_one_obstacle", "ch8_2_2_three_obstacles_w20", "mfile_random", "mfile_move1_diag_headon"];
        let script = format!(
            "addpath('reference/golden/wilschut'); names = {{{}}}; for i = 1:numel(names), f = ['reference/golden/scenarios/' names{{i}} '.json']; S = run_scenario(f, '', 'Quiet', true); tic; for r = 1:5, S = run_scenario(f, '', 'Quiet', true); end; t = toc; printf('%s %d %.9g\\n', names{{i}}, S.steps, t / (5 * S.steps)); end",
            names.iter().map(|n| format!("'{n}'")).collect::<Vec<_>>().join(" ")
        );
        let out = Command::new("octave-cli")
            .args(["--no-gui", "-q", "--no-history", "--eval", &script])
            .current_dir(root())
            .output()?;
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        writeln!(md, "The same golden scenarios (printed `MaxSteps` = 150), the report's code in Octave against the as-printed\nprofile here (many repetitions), time per step. \"Here\" is the planner and the simulator\n(`perf-workload simulate`), like Octave's loop; \"with metrics\" adds this project's per-episode metrics\n(SPARC's FFT among them), which the report's code does not compute.\n\n| scenario | steps | Octave | here | ratio | here, with metrics | ratio |\n|---|---:|---:|---:|---:|---:|---:|")?;
        let mut ratios = Vec::new();
        for line in text.lines() {
            let parts: Vec<&str> = line.split_whitespace().collect();
            let [name, steps, secs] = parts[..] else { continue };
            let (steps, octave): (f64, f64) = (steps.parse()?, secs.parse()?);
            let file = format!("reference/golden/scenarios/{name}.json");
            let reps = 4000;
            let per_step = |what: &str| -> anyhow::Result<f64> {
                let runs: Vec<f64> = (0..3)
                    .map(|_| timed(&[workload_bin, what, "wilschut/as-printed", &file, &reps.to_string()]).map(|x| x.0))
                    .collect::<anyhow::Result<_>>()?;
                Ok(median(runs) / (f64::from(reps) * steps))
            };
            let (ours, with_metrics) = (per_step("simulate")?, per_step("episode")?);
            ratios.push(octave / ours);
            writeln!(
                md,
                "| {name} | {steps} | {:.0} µs | {:.0} ns | {:.0}× | {:.0} ns | {:.0}× |",
                octave * 1e6,
                ours * 1e9,
                octave / ours,
                with_metrics * 1e9,
                octave / with_metrics
            )?;
        }
        if !ratios.is_empty() {
            let worst = ratios.iter().copied().fold(f64::INFINITY, f64::min);
            writeln!(md, "\nOctave's time includes `run_scenario`'s reading of the JSON file, a small share of a 100-step run; it\nvaries by up to 1.7× between runs of this command. Smallest ratio, planner and simulator: {worst:.0}×\n(target ≥ 5,000×: {}).", verdict(worst >= 5000.0))?;
            if worst < 5000.0 {
                writeln!(md, "\nWhat bounds it (callgrind and perf): the as-printed profile must reproduce Octave's arithmetic bit for\nbit, so each step pays for glibc's `pow` (where a square cannot be proven equal to `x*x`), `acos`, `cos`\nand `log` in the escape conditions, and the scaled two-norm with its divisions, about 110 instructions\nper obstacle against 62 for the corrected profile; the simulator's step (swept collision test, trace\nrecord) adds about as much again on these small scenes. The runs furthest from the target are those\nwhere the escape force is on most steps (the trapped `w20` pocket).")?;
            }
        }
    } else {
        writeln!(md, "`octave-cli` is not installed (`apt-get install octave`): not measured.")?;
    }
    Ok(())
}

fn benchmarks() -> anyhow::Result<()> {
    for name in ["barn", "dynabarn"] {
        let out = format!("results/benchmarks/{name}");
        compare(&[name, "--out", &out])?;
        let overall = std::fs::read_to_string(root().join(&out).join("overall.md"))?;
        // The file's own heading would break the README's outline; the README has its own.
        let table: String = overall.lines().skip_while(|l| !l.starts_with('|')).map(|l| format!("{l}\n")).collect();
        splice_readme(name, &table)?;
        let side = std::fs::read_to_string(root().join(&out).join("conditions.md"))?;
        let table: String = side.lines().skip_while(|l| !l.starts_with('|')).map(|l| format!("{l}\n")).collect();
        splice_readme(&format!("{name}-conditions"), &table)?;
    }
    barn_neighbourhood()?;
    dynabarn_neighbourhood()?;
    // What DynaBARN's worlds allow a robot that knows the obstacles' future.
    let out = "results/benchmarks/dynabarn";
    compare(&["dynabarn", "--hindsight", "--out", out, "--quiet"])?;
    let bound = std::fs::read_to_string(root().join(out).join("hindsight.md"))?;
    let table: String = bound.lines().skip_while(|l| !l.starts_with('|')).map(|l| format!("{l}\n")).collect();
    splice_readme("dynabarn-hindsight", &table)?;
    Ok(())
}

/// The best reactive BARN entrant plain and behind the safety filter, at its own wall margin
/// and at eight neighbours 0.1 mm apart: Wilschut's adaptive repulsion is chaotic in BARN's
/// traps (a 2 mm/s change of one step's velocity decides some worlds), so one margin's
/// success is one draw. Writes `results/benchmarks/barn/neighbourhood.md` and the README's
/// table: each margin's success and collisions, the means, and the worlds only one of the two
/// reached, paired.
fn barn_neighbourhood() -> anyhow::Result<()> {
    const PLAIN: &str = "wilschut/corrected+tuned+adaptive";
    const SAFE: &str = "wilschut/corrected+safe+tuned+adaptive";
    let margins = ["0.0296", "0.0297", "0.0298", "0.0299", "0.03", "0.0301", "0.0302", "0.0303", "0.0304"];
    let mut md = String::from("| wall margin m | plain success | plain collision | +safe success | +safe collision | reached plain only | reached +safe only |\n|---|---:|---:|---:|---:|---:|---:|\n");
    let (mut sums, mut only) = ([0.0; 4], [0usize; 2]);
    for m in margins {
        let out = format!("target/barn-neighbourhood/{m}");
        let set = format!("wilschut.safety_margin={m}");
        compare(&[
            "barn",
            "--condition",
            "ideal",
            "--planner",
            PLAIN,
            "--planner",
            SAFE,
            "--set",
            &set,
            "--out",
            &out,
            "--quiet",
        ])?;
        let worlds = std::fs::read_to_string(root().join(&out).join("worlds.csv"))?;
        // world,planner,variant,outcome,reached,collided,…: no field holds a comma.
        let mut runs: std::collections::BTreeMap<(String, bool), (bool, bool)> = Default::default();
        for line in worlds.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let safe = match format!("{}+{}", f[1], f[2]).as_str() {
                "wilschut/corrected+tuned+adaptive" => false,
                "wilschut/corrected+safe+tuned+adaptive" => true,
                other => bail!("{out}/worlds.csv: unexpected entrant {other}"),
            };
            runs.insert((f[0].to_string(), safe), (f[4] == "1", f[5] == "1"));
        }
        let share = |safe: bool, pick: fn(&(bool, bool)) -> bool| {
            let mine: Vec<_> = runs.iter().filter(|((_, s), _)| *s == safe).map(|(_, r)| r).collect();
            mine.iter().filter(|r| pick(r)).count() as f64 / mine.len().max(1) as f64
        };
        let row = [share(false, |r| r.0), share(false, |r| r.1), share(true, |r| r.0), share(true, |r| r.1)];
        let mut row_only = [0usize; 2];
        for ((world, safe), r) in &runs {
            if !safe && runs.get(&(world.clone(), true)).is_some_and(|s| r.0 != s.0) {
                row_only[usize::from(!r.0)] += 1;
            }
        }
        md.push_str(&format!(
            "| {m} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |\n",
            row[0], row[1], row[2], row[3], row_only[0], row_only[1]
        ));
        for k in 0..4 {
            sums[k] += row[k];
        }
        only[0] += row_only[0];
        only[1] += row_only[1];
    }
    let n = margins.len() as f64;
    md.push_str(&format!(
        "| mean | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |\n",
        sums[0] / n,
        sums[1] / n,
        sums[2] / n,
        sums[3] / n,
        only[0],
        only[1]
    ));
    write_neighbourhood("barn", "the best reactive entrant, plain and behind the filter, at nine wall margins", &md)
}

/// Writes a neighbourhood table, titled, into `results/benchmarks/NAME/neighbourhood.md`
/// (whole or not at all) and splices it into the README between `NAME-neighbourhood` markers.
fn write_neighbourhood(name: &str, title: &str, md: &str) -> anyhow::Result<()> {
    let path = root().join(format!("results/benchmarks/{name}/neighbourhood.md"));
    let tmp = path.with_extension("md.tmp");
    std::fs::write(&tmp, format!("# {name}: {title}\n\n{md}"))?;
    std::fs::rename(&tmp, &path)?;
    splice_readme(&format!("{name}-neighbourhood"), md)
}

/// The best DynaBARN entrant, `spacetime+replay+watch`, at 45 sets of its horizon, margin and
/// growth around its own (4 s, 0.05 m, 0.05 m/s), to tell a plateau from one draw. Writes
/// `results/benchmarks/dynabarn/neighbourhood.md` and the README's table: the worlds reached
/// (even- and odd-numbered apart) at each set, and the worlds no set reaches.
fn dynabarn_neighbourhood() -> anyhow::Result<()> {
    const ENTRANT: &str = "spacetime+replay+watch";
    let (horizons, margins, growths) = (["2.4", "2.8", "3.2", "3.6", "4"], ["0", "0.05", "0.1"], ["0", "0.05", "0.1"]);
    let columns: Vec<(&str, &str)> = margins.iter().flat_map(|&m| growths.iter().map(move |&g| (m, g))).collect();
    let mut md = String::from("| horizon s |");
    for (m, g) in &columns {
        md.push_str(&format!(" margin {m}, growth {g} |"));
    }
    md.push_str(&format!("\n|---:|{}\n", "---:|".repeat(columns.len())));
    let (mut total, mut sets, mut lowest, mut highest) = (0usize, 0usize, usize::MAX, 0usize);
    let mut never: Option<std::collections::BTreeSet<u32>> = None;
    for h in horizons {
        md.push_str(&format!("| {h} |"));
        for (m, g) in &columns {
            let out = format!("target/dynabarn-neighbourhood/{h}_{m}_{g}");
            let mut args = vec!["dynabarn", "--condition", "ideal", "--planner", ENTRANT, "--out", &out, "--quiet"];
            let set =
                [format!("spacetime.horizon={h}"), format!("spacetime.margin={m}"), format!("spacetime.growth={g}")];
            for s in &set {
                args.extend(["--set", s.as_str()]);
            }
            compare(&args)?;
            let worlds = std::fs::read_to_string(root().join(&out).join("worlds.csv"))?;
            // world,planner,variant,outcome,…: no field holds a comma.
            let (mut even, mut odd, mut failed) = (0usize, 0usize, std::collections::BTreeSet::new());
            for line in worlds.lines().skip(1) {
                let f: Vec<&str> = line.split(',').collect();
                let world: u32 = f[0].parse().with_context(|| format!("{out}/worlds.csv: world {:?}", f[0]))?;
                match (f[3] == "reached", world.is_multiple_of(2)) {
                    (true, true) => even += 1,
                    (true, false) => odd += 1,
                    (false, _) => {
                        failed.insert(world);
                    }
                }
            }
            md.push_str(&format!(" {} ({even}/{odd}) |", even + odd));
            never = Some(match never {
                None => failed,
                Some(n) => n.intersection(&failed).copied().collect(),
            });
            (total, sets) = (total + even + odd, sets + 1);
            (lowest, highest) = (lowest.min(even + odd), highest.max(even + odd));
        }
        md.push('\n');
    }
    let never: Vec<String> = never.unwrap_or_default().iter().map(u32::to_string).collect();
    md.push_str(&format!(
        "\nWorlds reached of 40 (even-numbered / odd-numbered, of 20 each): {lowest} to {highest}, mean {:.1} over {sets} sets. Reached under none: {}.\n",
        total as f64 / sets as f64,
        if never.is_empty() { "none".to_string() } else { never.join(", ") }
    ));
    write_neighbourhood("dynabarn", &format!("{ENTRANT} at 45 sets of horizon, margin and growth"), &md)
}

/// Builds the Python package from the checkout into `target/python-venv` (made if missing) with
/// its test dependencies, and runs its tests against the `compare` binary of the same checkout.
fn python(pytest_args: &[&str]) -> anyhow::Result<()> {
    let py = python_env()?;
    let mut c = Command::new(&py);
    c.current_dir(root()).args(["-m", "pytest", "-q", "crates/python/tests"]).args(pytest_args);
    run(c)
}

/// The virtual environment of `cargo xtask python`, with the package of this checkout (and its
/// test dependencies) installed, and the `compare` binary built; returns its interpreter.
fn python_env() -> anyhow::Result<PathBuf> {
    let venv = root().join("target/python-venv");
    let py = venv.join("bin/python");
    if !py.exists() {
        let interpreter = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
        let mut c = Command::new(interpreter);
        c.arg("-m").arg("venv").arg(&venv);
        run(c)?;
    }
    let mut c = cargo();
    c.args(["build", "--release", "--quiet", "-p", "compare"]);
    run(c)?;
    // The package's own build back end (maturin) builds the Rust half, as `pip install` would for
    // a user; `[test]` brings pytest, pandas, tqdm and mypy (its stubtest checks the stubs).
    let mut c = Command::new(&py);
    c.current_dir(root()).args(["-m", "pip", "install", "--quiet", "./crates/python[test]"]);
    run(c)?;
    Ok(py)
}

/// The replay page in a real browser: Debian's Chromium driven by Playwright
/// (`crates/reports/tests/browser`), from the virtual environment of `cargo xtask python`.
fn browser(pytest_args: &[&str]) -> anyhow::Result<()> {
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    if !Path::new(&chromium).exists() {
        bail!("{chromium}: no Chromium here (apt-get install chromium, or set CHROMIUM)");
    }
    let py = python_env()?;
    // Playwright drives the system's Chromium (`executable_path`): it downloads no browser.
    let mut c = Command::new(&py);
    c.current_dir(root()).args(["-m", "pip", "install", "--quiet", "playwright>=1.40", "pillow>=10"]);
    run(c)?;
    let mut c = Command::new(&py);
    c.current_dir(root()).env("CHROMIUM", &chromium);
    c.args(["-m", "pytest", "-q", "-p", "no:cacheprovider", "crates/reports/tests/browser"]).args(pytest_args);
    run(c)
}

/// What calling the core from Python costs: `crates/python/bench/overhead.py`.
fn bench_python(md: &mut String) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    writeln!(md, "\n## Python\n")?;
    let measured = python_env().and_then(|py| {
        let out = Command::new(py).current_dir(root()).arg("crates/python/bench/overhead.py").output()?;
        anyhow::ensure!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        Ok(serde_json::from_slice::<serde_json::Value>(&out.stdout)?)
    });
    let v = match measured {
        Ok(v) => v,
        Err(e) => {
            writeln!(md, "Not measured: the package did not build or run here ({e:#}).")?;
            return Ok(());
        }
    };
    let f = |x: &serde_json::Value| x.as_f64().unwrap_or(f64::NAN);
    writeln!(
        md,
        "`crates/python/bench/overhead.py` (Python {}, numpy {}): a planner step called from Python \
         (`Planner.command(observation)`, 20,000 calls, best of 7) against the same step called from \
         Rust in a loop (`Planner._repeat`); the observation updated in place each step with the \
         robot's state (`update(step, position, velocity)`), and with the obstacles too (an `(n, 5)` \
         float64 array).\n",
        v["python"].as_str().unwrap_or("?"),
        v["numpy"].as_str().unwrap_or("?")
    )?;
    writeln!(md, "| planner | obstacles | Rust step | `command` from Python | + state update | + obstacles update | overhead of `command` (target < 2 µs) |")?;
    writeln!(md, "|---|---:|---:|---:|---:|---:|---:|")?;
    for s in v["steps"].as_array().into_iter().flatten() {
        let (rust, cmd) = (f(&s["rust_ns"]), f(&s["command_ns"]));
        writeln!(
            md,
            "| {} | {} | {:.0} ns | {:.0} ns | {:.0} ns | {:.0} ns | {:.0} ns: {} |",
            s["planner"].as_str().unwrap_or("?"),
            s["obstacles"],
            rust,
            cmd,
            f(&s["update_state_ns"]),
            f(&s["update_all_ns"]),
            cmd - rust,
            verdict(cmd - rust < 2000.0)
        )?;
    }
    let w = &v["sweep"];
    let (cli, py) = (f(&w["cli_s"]), f(&w["python_s"]));
    writeln!(
        md,
        "\nA sweep (`{}`, {} episodes on {} threads, best of 3): `compare sweep` {cli:.2} s, \
         `potential_fields.sweep` {py:.2} s ({:+.1}%, the DataFrames' reading included); the two \
         `episodes.csv` are {}.",
        w["spec"].as_str().unwrap_or("?"),
        w["episodes"],
        w["threads"],
        (py / cli - 1.0) * 100.0,
        if w["identical"].as_bool() == Some(true) { "byte-identical" } else { "**different**" }
    )?;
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
        Some("bench") => bench(rest.contains(&"--skip-criterion")),
        Some("benchmarks") if rest == ["--neighbourhood"] => {
            barn_neighbourhood().and_then(|()| dynabarn_neighbourhood())
        }
        Some("benchmarks") => benchmarks(),
        Some("python") => python(&rest),
        Some("browser") => browser(&rest),
        _ => {
            eprintln!("usage: cargo xtask <compare|sweeps|benchmarks|perf [--bless]|bench|ci|python|browser>\n  compare   reproduce chapter 8 into results/chapter8 and print the table\n  sweeps    run the sweep presets of bench-scenarios/sweeps into results/sweeps\n  benchmarks  BARN and DynaBARN, every planner and profile, into results/benchmarks\n            (--neighbourhood: only the best reactive BARN entrant at nine wall margins, and the best\n            DynaBARN entrant at 45 sets of horizon, margin and growth)\n  bench     criterion benchmarks and timed measurements into results/performance.md\n  perf      instruction counts of fixed workloads against results/perf-baseline.json (--bless: record)\n  ci        formatting, lints, docs and the performance gate\n  python    build the Python package into target/python-venv and run its pytest tests\n  browser   test the replay page in headless Chromium (Playwright)");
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
