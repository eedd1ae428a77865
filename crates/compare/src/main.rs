//! The `compare` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use compare::error::{exit_code, input};
use compare::planners::{PlannerKind, PlannerSpec};
use compare::table::{Cell, Exporter, Markdown, Table};
use compare::{episode, io, plot};
use world::{Limits, SettingValue, Settings, SimConfig};

#[derive(Debug, Parser)]
#[command(name = "compare", version, about = "Run, sweep and compare the potential-field planners of Wilschut (2011).")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one episode and print its metrics.
    Run(RunArgs),
    /// Regenerate the bundled scenarios (bench-scenarios/) from the report's arrays.
    Scenarios(ScenariosArgs),
    /// Reproduce the report's chapter 7 and 8 experiments: table, claims and figures.
    Reproduce(ReproduceArgs),
    /// Run a parameter sweep: every scenario × planner × axis value, in parallel.
    Sweep(SweepArgs),
    /// Join the outputs of the shards of one sweep into the output of a single run.
    Merge(MergeArgs),
    /// Run the planners on the BARN worlds (static clutter), with the challenge's rules.
    Barn(BarnArgs),
    /// Run the planners on the DynaBARN worlds (moving obstacles), with the challenge's rules.
    Dynabarn(DynabarnArgs),
}

#[derive(Debug, clap::Args)]
struct BenchmarkOptions {
    /// Where to write the tables and figures.
    #[arg(long)]
    out: Option<PathBuf>,
    /// A setting for every entrant, `key=value` (repeatable), `planner.key` or bare.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<String>,
    /// Run only these entrants (`mouton`, `wilschut/as-printed`, `wilschut/corrected`,
    /// or an entrant's full name such as `wilschut/corrected+barn`).
    #[arg(long = "planner")]
    planners: Vec<String>,
    /// Do not print the overall table.
    #[arg(long)]
    quiet: bool,
    /// Also write every world as a scenario file into this folder (for `compare run`).
    #[arg(long, value_name = "DIR")]
    export_scenarios: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
struct BarnArgs {
    /// The worlds' cylinders, CSV with columns world,x,y,r.
    #[arg(long)]
    worlds: Option<PathBuf>,
    /// The optimal paths, CSV with columns world,path_length_m,optimal_time_s.
    #[arg(long)]
    paths: Option<PathBuf>,
    #[command(flatten)]
    options: BenchmarkOptions,
}

#[derive(Debug, clap::Args)]
struct DynabarnArgs {
    /// The obstacles' keyframes, CSV with columns world,obstacle,plugin,r,duration_s,t,x,y.
    #[arg(long)]
    keyframes: Option<PathBuf>,
    #[command(flatten)]
    options: BenchmarkOptions,
}

fn benchmark(name: &str, worlds: &[compare::benchmarks::World], options: &BenchmarkOptions) -> anyhow::Result<()> {
    let extra = parse_settings(&options.settings)?;
    let mut entrants = compare::benchmarks::entrants(name);
    if !options.planners.is_empty() {
        entrants.retain(|e| options.planners.iter().any(|p| *p == e.label() || *p == e.spec.label()));
        if entrants.is_empty() {
            return Err(input(format!("--planner: no entrant is called {}", options.planners.join(", "))));
        }
    }
    for e in &mut entrants {
        e.settings.extend(extra.clone());
    }
    let out = options.out.clone().unwrap_or_else(|| PathBuf::from("results/benchmarks").join(name));
    io::prepare_output_dir(&out)?;
    if let Some(dir) = &options.export_scenarios {
        io::prepare_output_dir(dir)?;
        for w in worlds {
            io::write_atomic(&dir.join(format!("{}.json", w.scenario.name)), w.scenario.to_json_pretty().as_bytes())?;
        }
    }
    let overall = compare::benchmarks::run_and_write(name, worlds, &entrants, &out)?;
    if !options.quiet {
        print!("{overall}");
    }
    Ok(())
}

#[derive(Debug, clap::Args)]
struct SweepArgs {
    /// The sweep file (JSON); see the README for its format.
    spec: PathBuf,
    /// Output folder; default results/sweeps/<name>.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Run only part K of N of the cells (cells i with i mod N = K-1), for job arrays.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Continue a sweep that was interrupted, from its manifest.
    #[arg(long)]
    resume: bool,
    /// Cells per batch: rows are flushed and the manifest updated after each.
    #[arg(long, default_value_t = 2048)]
    batch: u64,
    /// Refuse sweeps with more cells than this.
    #[arg(long, default_value_t = 20_000_000)]
    max_cells: u64,
    /// Refuse scenarios with more obstacles than this.
    #[arg(long, default_value_t = 100_000)]
    max_obstacles: usize,
    /// Refuse scenarios with a step limit above this.
    #[arg(long, default_value_t = 10_000_000)]
    max_steps_limit: u64,
    /// Do not print the summary.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, clap::Args)]
struct MergeArgs {
    /// Where to write the merged output.
    #[arg(long)]
    out: PathBuf,
    /// The shard output folders, in any order.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
}

fn sweep(args: &SweepArgs) -> anyhow::Result<()> {
    use compare::sweep::{RunOptions, Shard, Sweep, SweepLimits};
    let limits = SweepLimits {
        scenario: Limits { max_obstacles: args.max_obstacles, max_steps: args.max_steps_limit },
        max_cells: args.max_cells,
    };
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?.unwrap_or(Shard::ALL);
    if args.threads == Some(0) {
        return Err(input("--threads: must be at least 1"));
    }
    let sweep = Sweep::load(&args.spec, &limits).map_err(with_limit_hint)?;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("results/sweeps").join(&sweep.name));
    let opts = RunOptions {
        out: out.clone(),
        shard,
        threads: args.threads,
        resume: args.resume,
        batch: args.batch,
        progress: true,
    };
    let outcome = compare::sweep::run(&sweep, &opts)?;
    if !args.quiet {
        print!("{}", outcome.summary);
        eprintln!(
            "{} episodes in {}{}",
            outcome.cells,
            out.display(),
            if outcome.resumed_from > 0 { format!(" (resumed after {})", outcome.resumed_from) } else { String::new() }
        );
    }
    Ok(())
}

#[derive(Debug, clap::Args)]
struct ReproduceArgs {
    /// The bundled scenarios.
    #[arg(long, default_value = "bench-scenarios")]
    scenarios: PathBuf,
    /// Where to write table.md, table.csv, claims.md and figures/.
    #[arg(long, default_value = "results/chapter8")]
    out: PathBuf,
    /// Do not print the table.
    #[arg(long)]
    quiet: bool,
}

fn reproduce(args: &ReproduceArgs) -> anyhow::Result<()> {
    io::prepare_output_dir(&args.out)?;
    let rows = compare::reproduce::run_all(&args.scenarios)?;
    let md = compare::reproduce::write(&rows, &args.out, &args.scenarios)?;
    if !args.quiet {
        print!("{md}");
        let claims = compare::claims::evaluate(&rows);
        let total: usize = claims.iter().map(|c| c.judgements.len()).sum();
        let passed =
            claims.iter().flat_map(|c| &c.judgements).filter(|j| j.verdict == compare::claims::Verdict::Pass).count();
        println!("\n{passed} of {total} claim judgements pass; see {}", args.out.join("claims.md").display());
    }
    Ok(())
}

#[derive(Debug, clap::Args)]
struct ScenariosArgs {
    /// The golden scenarios (appendix-style JSON).
    #[arg(long, default_value = "reference/golden/scenarios")]
    golden: PathBuf,
    /// Where to write them.
    #[arg(long, default_value = "bench-scenarios")]
    out: PathBuf,
}

#[derive(Debug, clap::Args)]
struct RunArgs {
    /// A scenario file, in the project's format or the appendix style of reference/golden.
    scenario: PathBuf,
    /// Which planner.
    #[arg(long, value_parser = ["mouton", "wilschut"])]
    planner: String,
    /// Wilschut's profile.
    #[arg(long, value_parser = ["as-printed", "corrected"], default_value = "corrected")]
    profile: String,
    /// A planner setting, `key=value` (repeatable); see the planner crates' docs for keys.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<String>,
    /// Override the scenario's step limit.
    #[arg(long)]
    max_steps: Option<u64>,
    /// Drive on through obstacles instead of ending the episode at the first contact.
    #[arg(long)]
    no_stop_on_collision: bool,
    /// Write the per-step trace here, as CSV.
    #[arg(long, value_name = "FILE.csv")]
    trace: Option<PathBuf>,
    /// Write the episode's figure into this folder, as SVG.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    /// Refuse scenarios with more obstacles than this.
    #[arg(long, default_value_t = 100_000)]
    max_obstacles: usize,
    /// Refuse scenarios with a step limit above this.
    #[arg(long, default_value_t = 10_000_000)]
    max_steps_limit: u64,
}

/// Adds the flag that raises a limit to a message that names it.
fn with_limit_hint(e: anyhow::Error) -> anyhow::Error {
    let text = format!("{e:#}");
    let hint = if text.contains("obstacles exceed the limit") {
        " (raise it with --max-obstacles)"
    } else if text.contains("steps") && text.contains("exceeds the limit") {
        " (raise it with --max-steps-limit)"
    } else {
        return e;
    };
    input(format!("{text}{hint}"))
}

fn parse_settings(pairs: &[String]) -> anyhow::Result<Settings> {
    let mut out = Settings::new();
    for p in pairs {
        let (k, v) = p.split_once('=').ok_or_else(|| input(format!("--set {p:?}: expected KEY=VALUE")))?;
        out.insert(k.trim().to_string(), SettingValue::parse(v));
    }
    Ok(out)
}

fn run(args: &RunArgs) -> anyhow::Result<()> {
    let limits = Limits { max_obstacles: args.max_obstacles, max_steps: args.max_steps_limit };
    let scenario = io::read_scenario(&args.scenario, &limits).map_err(with_limit_hint)?;
    let kind = PlannerKind::parse(&args.planner).expect("clap checked the name");
    let profile =
        (kind == PlannerKind::Wilschut).then(|| apf_wilschut::Profile::parse(&args.profile).expect("clap checked"));
    let spec = PlannerSpec { kind, profile };
    let extra = parse_settings(&args.settings)?;
    spec.check_settings(&extra).map_err(|e| input(format!("--set: {e}")))?;
    spec.build(&scenario, &world::Settings::new())
        .map_err(|e| input(format!("{}: field `settings.{}`: {e}", args.scenario.display(), kind.as_str())))?;
    let mut planner = spec.build(&scenario, &extra).map_err(|e| input(format!("--set: {e}")))?;
    if args.max_steps == Some(0) {
        return Err(input("--max-steps: must be at least 1"));
    }
    // Every output place is checked before the episode runs, so that a bad one leaves nothing.
    if let Some(path) = &args.trace {
        io::check_output_file(path)?;
    }
    if let Some(dir) = &args.plot {
        io::prepare_output_dir(dir)?;
    }
    let config =
        SimConfig { stop_on_collision: !args.no_stop_on_collision, max_steps: args.max_steps, ..SimConfig::default() };
    let ranges = planner.drawing_ranges();
    let rec = episode::record_episode(&scenario, &mut planner, config);

    let mut table = Table::new(format!("{} with {spec}", scenario.name), &["metric", "value"]);
    for (name, cell) in episode::METRIC_COLUMNS.iter().zip(episode::metric_cells(&rec.metrics)) {
        table.push(vec![Cell::text(*name), cell]);
    }
    print!("{}", Markdown { heading: 0 }.render(&table));

    if let Some(path) = &args.trace {
        io::write_atomic(path, episode::trace_csv(&rec.trace).as_bytes())?;
    }
    if let Some(dir) = &args.plot {
        let ranges = plot::Ranges { fixed_reach: ranges.0, influence: ranges.1 };
        let svg =
            plot::episode_figure(&scenario, &[(&spec.label(), &rec, ranges)], &format!("{} — {spec}", scenario.name))?;
        let file = dir.join(format!("{}__{}.svg", scenario.name, spec.label().replace('/', "_")));
        io::write_atomic(&file, svg.as_bytes()).with_context(|| "writing the figure")?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result =
        match &cli.command {
            Command::Run(a) => run(a),
            Command::Reproduce(a) => reproduce(a),
            Command::Sweep(a) => sweep(a),
            Command::Barn(a) => {
                let robot = compare::benchmarks::BenchmarkRobot::default();
                let circles =
                    a.worlds.clone().unwrap_or_else(|| compare::benchmarks::default_file("barn/barn_circles.csv"));
                let paths =
                    a.paths.clone().unwrap_or_else(|| compare::benchmarks::default_file("barn/barn_optimal_paths.csv"));
                compare::benchmarks::load_barn(&circles, &paths, &robot).and_then(|w| benchmark("barn", &w, &a.options))
            }
            Command::Dynabarn(a) => {
                let robot = compare::benchmarks::BenchmarkRobot::default();
                let keys = a
                    .keyframes
                    .clone()
                    .unwrap_or_else(|| compare::benchmarks::default_file("dynabarn/dynabarn_keyframes.csv"));
                compare::benchmarks::load_dynabarn(&keys, &robot).and_then(|w| benchmark("dynabarn", &w, &a.options))
            }
            Command::Merge(a) => compare::sweep::merge(&a.out, &a.shards)
                .map(|n| eprintln!("merged {n} episodes into {}", a.out.display())),
            Command::Scenarios(a) => compare::bench::write_all(&a.golden, &a.out)
                .map(|n| println!("wrote {n} scenarios to {}", a.out.display())),
        };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_code(&e) as u8)
        }
    }
}
