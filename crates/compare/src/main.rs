//! The `compare` command line: a thin layer over the studies, the harness and the reports.

mod limits;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use harness::error::{exit_code, input};
use harness::registry::{Blueprint, PlannerId, PlannerLabel};
use harness::settings::Settings;
use harness::{episode, io};
use reports::columns::{metric_cells, trace_csv, METRIC_COLUMNS};
use reports::plot;
use reports::replay::{replay_html, ReplayRun};
use reports::table::{Cell, Exporter, Markdown, Table};
use studies::benchmarks::plan::{ArgStyle, Plan, Request};
use studies::benchmarks::{self, entrants, BenchmarkRobot};
use studies::chapter8::{self, claims};
use world::SimConfig;

use limits::LimitArgs;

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
    /// List the registered planners, or print one's configuration with its settings applied.
    Planners(PlannersArgs),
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
    /// Write an interactive replay of planners on a scenario (or of one cell of a sweep): one
    /// self-contained HTML file that opens from disk in any current browser.
    Replay(ReplayArgs),
}

/// Reads a planner label, listing the known ones when it is not.
fn planner_label(text: &str) -> Result<PlannerLabel, String> {
    PlannerLabel::parse(text)
}

#[derive(Debug, clap::Args)]
struct PlannersArgs {
    /// Print this planner's configuration (JSON) with the settings applied.
    #[arg(value_parser = planner_label)]
    planner: Option<PlannerLabel>,
    /// A setting, `key=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<String>,
}

fn planners(args: &PlannersArgs) -> anyhow::Result<()> {
    let Some(label) = args.planner else {
        for id in PlannerId::all() {
            let profiles = id.profiles();
            let shown =
                if profiles.is_empty() { String::new() } else { format!(" (profiles: {})", profiles.join(", ")) };
            println!("{id}{shown}");
        }
        return Ok(());
    };
    let settings = Settings::from_assignments(&args.settings).map_err(|e| input(format!("--set {e}")))?;
    let blueprint = harness::registry::Layers::new().with(&settings, "--set").resolve(label)?;
    println!("{}", serde_json::to_string_pretty(&blueprint.config())?);
    Ok(())
}

#[derive(Debug, clap::Args)]
struct BenchmarkOptions {
    /// Where to write the tables and figures.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The entrants file (default: bench-scenarios/studies/BENCHMARK_entrants.json).
    #[arg(long)]
    entrants: Option<PathBuf>,
    /// A setting for every entrant, `key=value` (repeatable), `planner.key` or bare.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<String>,
    /// Run only these entrants (an entrant's label such as `wilschut/corrected+tuned`, or a
    /// planner label, which also runs a registered planner that no entrant names).
    #[arg(long = "planner")]
    planners: Vec<String>,
    /// Do not print the overall table.
    #[arg(long)]
    quiet: bool,
    /// Also write every world as a scenario file into this folder (for `compare run`).
    #[arg(long, value_name = "DIR")]
    export_scenarios: Option<PathBuf>,
    /// Run only these of the entrants file's conditions (repeatable; `ideal` is the
    /// holonomic disc with exact obstacles). Default: every condition.
    #[arg(long = "condition", value_name = "NAME")]
    conditions: Vec<String>,
    /// Run one condition of your own instead: the robot (holonomic, jackal) ...
    #[arg(long, value_name = "MODEL")]
    robot: Option<String>,
    /// ... what the planners perceive (exact, lidar, lidar-points, lidar-costmap) ...
    #[arg(long, value_name = "MODEL")]
    sensing: Option<String>,
    /// ... the top speed, m/s (default 0.5, the published baseline's) ...
    #[arg(long, value_name = "M/S")]
    v_max: Option<f64>,
    /// ... and how often the planner (and the lidar feeding it) runs, s: a whole number of
    /// 1/32 s steps, the command held in between (default every step; 0.0625 is 16 Hz).
    #[arg(long, value_name = "S")]
    control_period: Option<f64>,
    /// Run every chosen entrant this many times per world (over the entrants file's
    /// `trials`): trial 0 is the world as it is, the others vary the start, the lidar's
    /// noise, DynaBARN's obstacle phase and a start delay, each from a seed of (world, trial).
    #[arg(long, value_name = "K")]
    trials: Option<u32>,
    /// How runs are timed: challenge (the default: from the first 0.1 m of motion, arrival
    /// checked every 0.1 s, as the challenge's run.py) or episode (from the start, every step).
    #[arg(long, value_name = "CLOCK")]
    clock: Option<String>,
    /// What collisions are checked against on the Jackal: footprint (the default: its chassis
    /// and wheels) or disc (the 0.27 m disc the planners plan with).
    #[arg(long, value_name = "BODY")]
    body: Option<String>,
    /// Run only this world (its number), for `--replay` or `--mcap`.
    #[arg(long, value_name = "N")]
    world: Option<u32>,
    /// With `--replay` or `--mcap`: the trial to record (default 0, the world as it is).
    #[arg(long, value_name = "K", default_value_t = 0)]
    trial: u32,
    /// Write an interactive replay of every chosen entrant on `--world N` (under the first
    /// chosen condition) instead of the tables.
    #[arg(long, value_name = "FILE.html")]
    replay: Option<PathBuf>,
    /// Write every chosen entrant's episode on `--world N` (under the first chosen condition)
    /// as an MCAP file for Foxglove instead of the tables (with `--replay`, both).
    #[arg(long, value_name = "FILE.mcap")]
    mcap: Option<PathBuf>,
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
    /// Instead of the entrants, write what each world allows a robot that knows every
    /// obstacle's future (`hindsight.md`, `hindsight-worlds.md` and their CSVs).
    #[arg(long)]
    hindsight: bool,
    #[command(flatten)]
    options: BenchmarkOptions,
}

/// The entrants and conditions of a benchmark run, checked before any world is read.
fn plan_benchmark(name: &str, options: &BenchmarkOptions) -> anyhow::Result<Plan> {
    let recorded = options.replay.is_some() || options.mcap.is_some();
    match (options.world, recorded) {
        (Some(_), false) => return Err(input("--world: only with --replay FILE.html or --mcap FILE.mcap")),
        (_, false) if options.trial > 0 => {
            return Err(input("--trial: only with --replay FILE.html or --mcap FILE.mcap"))
        }
        (None, true) if options.replay.is_some() => return Err(input("--replay: name the world with --world N")),
        (None, true) => return Err(input("--mcap: name the world with --world N")),
        _ => {}
    }
    for path in options.replay.iter().chain(&options.mcap) {
        io::check_output_file(path)?;
    }
    let settings = Settings::from_assignments(&options.settings).map_err(|e| input(format!("--set {e}")))?;
    Request {
        entrants: options.entrants.clone().unwrap_or_else(|| entrants::default_file(name)),
        planners: options.planners.clone(),
        settings,
        conditions: options.conditions.clone(),
        robot: options.robot.clone(),
        sensing: options.sensing.clone(),
        v_max: options.v_max,
        control_period: options.control_period,
        trials: options.trials,
        clock: options.clock.clone(),
        body: options.body.clone(),
        style: ArgStyle::Cli,
    }
    .plan()
}

/// `--world N --replay FILE` or `--mcap FILE`: every chosen entrant of the first chosen
/// condition on world N, recorded into one replay or one MCAP file (or both).
fn benchmark_replay(
    name: &str,
    worlds: &[benchmarks::World],
    plan: &Plan,
    world: u32,
    options: &BenchmarkOptions,
) -> anyhow::Result<()> {
    let trial = options.trial;
    let w = worlds.iter().find(|w| w.id == world).ok_or_else(|| {
        let (lo, hi) = (worlds.first().map_or(0, |w| w.id), worlds.last().map_or(0, |w| w.id));
        input(format!("--world: {name} has no world {world} (worlds {lo} to {hi})"))
    })?;
    let c = &plan.conditions[0];
    let entrants: Vec<&entrants::Entrant> = c.chosen(&plan.entrants).collect();
    if entrants.is_empty() {
        return Err(input(format!("--planner: no chosen entrant runs under the condition {}", c.name)));
    }
    let adapted = c.apply(std::slice::from_ref(w)).remove(0);
    let runs = entrants
        .iter()
        .map(|e| Ok((e.label(), benchmarks::record(&adapted, e, &plan.protocol, trial)?)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let scenario = match plan.protocol.variation.trial(&adapted, trial)? {
        Some(t) => t.scenario,
        None => adapted.scenario,
    };
    let title = if trial == 0 {
        format!("{name} world {world}, {}", c.name)
    } else {
        format!("{name} world {world} trial {trial}, {}", c.name)
    };
    if let Some(path) = &options.mcap {
        write_mcap(path, &scenario, &runs)?;
    }
    match &options.replay {
        Some(path) => write_replay(path, &scenario, &runs, &title),
        None => Ok(()),
    }
}

fn benchmark(name: &str, worlds: &[benchmarks::World], options: &BenchmarkOptions, plan: Plan) -> anyhow::Result<()> {
    if let Some(world) = options.world {
        return benchmark_replay(name, worlds, &plan, world, options);
    }
    let Plan { entrants: chosen, conditions, protocol } = plan;
    let out = options.out.clone().unwrap_or_else(|| PathBuf::from("results/benchmarks").join(name));
    io::prepare_output_dir(&out)?;
    if let Some(dir) = &options.export_scenarios {
        io::prepare_output_dir(dir)?;
        for w in worlds {
            io::write_atomic(&dir.join(format!("{}.json", w.scenario.name)), w.scenario.to_json_pretty().as_bytes())?;
        }
        io::settle_outputs(dir, &format!("{name}-scenarios"))?;
    }
    let run = harness::executor::Options {
        progress: (!options.quiet).then(|| name.to_string()),
        ..harness::executor::Options::default()
    };
    let (overall, side_by_side) =
        benchmarks::run_conditions(name, worlds, &chosen, &conditions, &protocol, &out, &run)?;
    if !options.quiet {
        print!("{overall}");
        if conditions.len() > 1 {
            print!("\n{side_by_side}");
        }
    }
    Ok(())
}

#[derive(Debug, clap::Args)]
struct SweepArgs {
    /// The sweep file (JSON); see the README for its format.
    spec: PathBuf,
    /// Output folder; default results/sweeps/NAME.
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
    #[command(flatten)]
    limits: LimitArgs,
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
    use studies::sweep::{RunOptions, Shard, Sweep, SweepLimits};
    let limits = SweepLimits { scenario: args.limits.limits(), max_cells: args.max_cells };
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?.unwrap_or(Shard::ALL);
    if args.threads == Some(0) {
        return Err(input("--threads: must be at least 1"));
    }
    let sweep = Sweep::load(&args.spec, &limits).map_err(limits::with_hint)?;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("results/sweeps").join(&sweep.name));
    let opts = RunOptions {
        out: out.clone(),
        shard,
        threads: args.threads,
        resume: args.resume,
        batch: args.batch,
        progress: true,
        monitor: None,
    };
    let outcome = studies::sweep::run(&sweep, &opts)?;
    if !args.quiet {
        print!("{}", outcome.summary);
        let resumed =
            if outcome.resumed_from > 0 { format!(" (resumed after {})", outcome.resumed_from) } else { String::new() };
        eprintln!("{} episodes in {}{resumed}", outcome.cells, out.display());
    }
    Ok(())
}

#[derive(Debug, clap::Args)]
struct ReproduceArgs {
    /// The bundled scenarios.
    #[arg(long, default_value = "bench-scenarios")]
    scenarios: PathBuf,
    /// The study file (default: SCENARIOS/studies/chapter8.json).
    #[arg(long)]
    study: Option<PathBuf>,
    /// Where to write table.md, table.csv, claims.md and figures/.
    #[arg(long, default_value = "results/chapter8")]
    out: PathBuf,
    /// Do not print the table.
    #[arg(long)]
    quiet: bool,
    /// Skip judging the claims under every reading of Mouton's reconstruction (the study
    /// file's `readings`): `claims.md` then has no sensitivity table.
    #[arg(long)]
    no_readings: bool,
}

fn reproduce(args: &ReproduceArgs) -> anyhow::Result<()> {
    let file = args.study.clone().unwrap_or_else(|| chapter8::default_file(&args.scenarios));
    let (study, spec) = chapter8::Study::load_with_spec(&file, &args.scenarios)?;
    io::prepare_output_dir(&args.out)?;
    let options = harness::executor::Options {
        progress: (!args.quiet).then(|| "chapter 8".to_string()),
        ..harness::executor::Options::default()
    };
    let rows = study.run(&options)?;
    let readings = match (&spec.readings, args.no_readings) {
        (Some(r), false) => Some(
            chapter8::readings::run(&spec, r, &args.scenarios, &rows, &options)
                .map_err(|e| harness::error::input_in(&file, format!("{e:#}")))?,
        ),
        _ => None,
    };
    let md = chapter8::write(&rows, readings.as_ref(), &args.out, &args.scenarios)?;
    io::settle_outputs(&args.out, "reproduce")?;
    if !args.quiet {
        print!("{md}");
        let (passed, total) = claims::tally(&claims::evaluate(&rows));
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

/// The flags `run` and `replay` share: how the episodes run.
#[derive(Debug, clap::Args)]
struct EpisodeArgs {
    /// A planner setting, `key=value` (repeatable): a dotted path into the planner's
    /// configuration (`escape.gain=0.2`; `compare planners ID` prints them all).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<String>,
    /// Override the scenario's step limit.
    #[arg(long)]
    max_steps: Option<u64>,
    /// Drive on through obstacles instead of ending the episode at the first contact.
    #[arg(long)]
    no_stop_on_collision: bool,
}

#[derive(Debug, clap::Args)]
struct RunArgs {
    /// A scenario file, in the project's format or the appendix style of reference/golden.
    scenario: PathBuf,
    /// Which planner: an id, or an id and profile (`wilschut/as-printed`); see `compare planners`.
    #[arg(long, value_parser = planner_label)]
    planner: PlannerLabel,
    /// The profile, for planners that have them (the same as `--planner ID/PROFILE`).
    #[arg(long)]
    profile: Option<String>,
    /// Guide the planner along a global path (the same as `--planner ID+guided`); its
    /// settings are `guidance.*`.
    #[arg(long)]
    guided: bool,
    #[command(flatten)]
    episode: EpisodeArgs,
    /// Also write the episode as an interactive replay (one HTML file).
    #[arg(long, value_name = "FILE.html")]
    replay: Option<PathBuf>,
    /// Also write the episode as an MCAP file for Foxglove (the scene, the pose, the lidar and
    /// what the planner perceived, the commands, the flags and the metrics).
    #[arg(long, value_name = "FILE.mcap")]
    mcap: Option<PathBuf>,
    /// Run on for this many seconds past the arrival, judging contacts in the window (the
    /// report watches its chapter 7 runs past arrival); time, path and smoothness stay those
    /// of the task, up to the arrival.
    #[arg(long, value_name = "SECONDS")]
    settle: Option<f64>,
    /// Write the per-step trace here, as CSV.
    #[arg(long, value_name = "FILE.csv")]
    trace: Option<PathBuf>,
    /// Write the episode's figure into this folder, as SVG.
    #[arg(long, value_name = "DIR")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    limits: LimitArgs,
}

/// The planner of `compare run`: the scenario's settings, then `--set`, each checked alone
/// first so that the error names where the bad setting came from.
fn run_blueprint(args: &RunArgs, scenario: &world::Scenario) -> anyhow::Result<(PlannerLabel, Blueprint)> {
    let mut label = match &args.profile {
        Some(p) => {
            PlannerLabel::parse(&format!("{}/{p}", args.planner.id)).map_err(|e| input(format!("--profile: {e}")))?
        }
        None => args.planner,
    };
    if args.guided {
        label = label.with(harness::registry::WrapperId::GUIDED);
    }
    for w in args.planner.wrappers() {
        label = label.with(w);
    }
    let extra = Settings::from_assignments(&args.episode.settings).map_err(|e| input(format!("--set {e}")))?;
    let source = args.scenario.display().to_string();
    let blueprint = harness::registry::resolve_for_scenario(label, scenario, &source, &extra, "--set")?;
    Ok((label, blueprint))
}

fn run(args: &RunArgs) -> anyhow::Result<()> {
    let scenario = io::read_scenario(&args.scenario, &args.limits.limits()).map_err(limits::with_hint)?;
    let (label, blueprint) = run_blueprint(args, &scenario)?;
    if args.episode.max_steps == Some(0) {
        return Err(input("--max-steps: must be at least 1"));
    }
    let settle_steps = match args.settle {
        Some(t) if !(t.is_finite() && t >= 0.0) => {
            return Err(input(format!("--settle: must be a non-negative number of seconds, got {t}")))
        }
        Some(t) => (t / scenario.dt).round() as u64,
        None => 0,
    };
    // Every output place is checked before the episode runs, so that a bad one leaves nothing.
    if let Some(path) = &args.trace {
        io::check_output_file(path)?;
    }
    if let Some(dir) = &args.plot {
        io::prepare_output_dir(dir)?;
    }
    for path in args.replay.iter().chain(&args.mcap) {
        io::check_output_file(path)?;
    }
    let config = SimConfig {
        stop_on_collision: !args.episode.no_stop_on_collision,
        max_steps: args.episode.max_steps,
        completion: blueprint.completion(),
        settle_steps,
        ..SimConfig::default()
    };
    let rec = episode::record_episode(&scenario, &mut blueprint.build(), config);

    let mut table = Table::new(format!("{} with {label}", scenario.name), &["metric", "value"]);
    for (name, cell) in METRIC_COLUMNS.iter().zip(metric_cells(&rec.metrics)) {
        table.push(vec![Cell::text(*name), cell]);
    }
    print!("{}", Markdown { heading: 0 }.render(&table));
    if let Some(path) = &args.trace {
        io::write_atomic(path, trace_csv(&rec.trace).as_bytes())?;
    }
    if let Some(dir) = &args.plot {
        let name = label.to_string();
        let svg =
            plot::episode_figure(&scenario, &[(&name, &rec, rec.ranges)], &format!("{} — {label}", scenario.name))?;
        let file = dir.join(format!("{}__{}.svg", scenario.name, name.replace('/', "_")));
        io::write_atomic(&file, svg.as_bytes()).with_context(|| "writing the figure")?;
    }
    let runs = [(label.to_string(), rec)];
    if let Some(path) = &args.mcap {
        write_mcap(path, &scenario, &runs)?;
    }
    if let Some(path) = &args.replay {
        write_replay(path, &scenario, &runs, &format!("{} — {label}", scenario.name))?;
    }
    Ok(())
}

/// Writes the MCAP file of `runs` (label, recording) on `scenario` to `path`, atomically.
fn write_mcap(
    path: &std::path::Path,
    scenario: &world::Scenario,
    runs: &[(String, harness::episode::Recording)],
) -> anyhow::Result<()> {
    let runs: Vec<reports::mcap::McapRun<'_>> =
        runs.iter().map(|(l, r)| reports::mcap::McapRun { label: l, recording: r }).collect();
    let bytes = reports::mcap::episodes_mcap(scenario, &runs)?;
    io::write_atomic(path, &bytes)?;
    eprintln!("wrote the MCAP file {} ({} KB)", path.display(), bytes.len().div_ceil(1024));
    Ok(())
}

/// Writes the replay of `runs` (label, recording) on `scenario` to `path`, atomically.
fn write_replay(
    path: &std::path::Path,
    scenario: &world::Scenario,
    runs: &[(String, harness::episode::Recording)],
    title: &str,
) -> anyhow::Result<()> {
    let runs: Vec<ReplayRun<'_>> = runs.iter().map(|(l, r)| ReplayRun { label: l, recording: r }).collect();
    let html = replay_html(scenario, &runs, title)?;
    io::write_atomic(path, html.as_bytes())?;
    eprintln!("wrote the replay {} ({} KB)", path.display(), html.len().div_ceil(1024));
    Ok(())
}

#[derive(Debug, clap::Args)]
struct ReplayArgs {
    /// A scenario file, in the project's format or the appendix style (or `--sweep` and `--cell`).
    scenario: Option<PathBuf>,
    /// A planner to replay (repeatable: they replay in lock-step); see `compare planners`.
    #[arg(long = "planner", value_parser = planner_label)]
    planners: Vec<PlannerLabel>,
    #[command(flatten)]
    episode: EpisodeArgs,
    /// Replay one episode of this sweep file (with `--cell`, the `cell` column of its
    /// `episodes.csv`) instead of a scenario.
    #[arg(long, value_name = "SWEEP.json")]
    sweep: Option<PathBuf>,
    /// The sweep's cell to replay.
    #[arg(long)]
    cell: Option<u64>,
    /// The replay file to write.
    #[arg(long, value_name = "FILE.html")]
    out: PathBuf,
    #[command(flatten)]
    limits: LimitArgs,
}

fn replay(args: &ReplayArgs) -> anyhow::Result<()> {
    if let Some(spec) = &args.sweep {
        return replay_cell(args, spec);
    }
    let Some(path) = &args.scenario else {
        return Err(input("replay: name a scenario file, or a sweep with --sweep and --cell"));
    };
    if args.cell.is_some() {
        return Err(input("--cell: only with --sweep"));
    }
    if args.planners.is_empty() {
        return Err(input("--planner: name at least one planner to replay"));
    }
    if args.episode.max_steps == Some(0) {
        return Err(input("--max-steps: must be at least 1"));
    }
    let scenario = io::read_scenario(path, &args.limits.limits()).map_err(limits::with_hint)?;
    let extra = Settings::from_assignments(&args.episode.settings).map_err(|e| input(format!("--set {e}")))?;
    let source = path.display().to_string();
    let blueprints = args
        .planners
        .iter()
        .map(|l| harness::registry::resolve_for_scenario(*l, &scenario, &source, &extra, "--set"))
        .collect::<anyhow::Result<Vec<_>>>()?;
    io::check_output_file(&args.out)?;
    let runs: Vec<(String, harness::episode::Recording)> = args
        .planners
        .iter()
        .zip(&blueprints)
        .map(|(label, b)| {
            let config = SimConfig {
                stop_on_collision: !args.episode.no_stop_on_collision,
                max_steps: args.episode.max_steps,
                completion: b.completion(),
                settle_steps: 0,
                ..SimConfig::default()
            };
            (label.to_string(), episode::record_episode(&scenario, &mut b.build(), config))
        })
        .collect();
    let names: Vec<&str> = runs.iter().map(|(l, _)| l.as_str()).collect();
    write_replay(&args.out, &scenario, &runs, &format!("{} — {}", scenario.name, names.join(", ")))
}

/// The replay of one cell of a sweep: its scenario (axes applied) and its planner.
fn replay_cell(args: &ReplayArgs, spec: &std::path::Path) -> anyhow::Result<()> {
    use studies::sweep::{Sweep, SweepLimits};
    if args.scenario.is_some() || !args.planners.is_empty() || !args.episode.settings.is_empty() {
        return Err(input("--sweep: the cell names its scenario, planner and settings; give no other"));
    }
    let cell = args.cell.ok_or_else(|| input("--sweep: name the episode with --cell N (the cell column)"))?;
    let limits = SweepLimits { scenario: args.limits.limits(), max_cells: u64::MAX };
    let sweep = Sweep::load(spec, &limits).map_err(limits::with_hint)?;
    let job = sweep.cell_job(cell).map_err(|e| harness::error::input_in(spec, format!("--cell: {e:#}")))?;
    io::check_output_file(&args.out)?;
    let b = &job.planner;
    let config =
        SimConfig { completion: b.completion(), max_steps: args.episode.max_steps.or(job.sim.max_steps), ..job.sim };
    let rec = episode::record_episode(&job.scenario, &mut b.build(), config);
    let label = b.label().to_string();
    let title = format!("sweep {}, cell {cell}: {} — {label}", sweep.name, job.scenario.name);
    write_replay(&args.out, &job.scenario, &[(label, rec)], &title)
}

fn barn(a: &BarnArgs) -> anyhow::Result<()> {
    let robot = BenchmarkRobot::default();
    let circles = a.worlds.clone().unwrap_or_else(|| benchmarks::default_file("barn/barn_circles.csv"));
    let paths = a.paths.clone().unwrap_or_else(|| benchmarks::default_file("barn/barn_optimal_paths.csv"));
    let plan = plan_benchmark("barn", &a.options)?;
    benchmarks::load_barn(&circles, &paths, &robot).and_then(|w| benchmark("barn", &w, &a.options, plan))
}

fn dynabarn(a: &DynabarnArgs) -> anyhow::Result<()> {
    let robot = BenchmarkRobot::default();
    let keys = a.keyframes.clone().unwrap_or_else(|| benchmarks::default_file("dynabarn/dynabarn_keyframes.csv"));
    if a.hindsight {
        return dynabarn_hindsight(&keys, &robot, &a.options);
    }
    let plan = plan_benchmark("dynabarn", &a.options)?;
    benchmarks::load_dynabarn(&keys, &robot).and_then(|w| benchmark("dynabarn", &w, &a.options, plan))
}

/// `compare dynabarn --hindsight`: the bound of `studies::benchmarks::hindsight`.
fn dynabarn_hindsight(keys: &std::path::Path, robot: &BenchmarkRobot, o: &BenchmarkOptions) -> anyhow::Result<()> {
    let chosen = [
        ("--entrants", o.entrants.is_some()),
        ("--set", !o.settings.is_empty()),
        ("--planner", !o.planners.is_empty()),
        ("--export-scenarios", o.export_scenarios.is_some()),
        ("--condition", !o.conditions.is_empty()),
        ("--robot", o.robot.is_some()),
        ("--sensing", o.sensing.is_some()),
        ("--v-max", o.v_max.is_some()),
        ("--world", o.world.is_some()),
        ("--replay", o.replay.is_some()),
    ];
    if let Some((flag, _)) = chosen.iter().find(|c| c.1) {
        return Err(input(format!("{flag}: not with --hindsight, which runs no entrant")));
    }
    let out = o.out.clone().unwrap_or_else(|| PathBuf::from("results/benchmarks/dynabarn"));
    let worlds = benchmarks::load_dynabarn(keys, robot)?;
    io::prepare_output_dir(&out)?;
    let table =
        benchmarks::hindsight::run_and_write(&worlds, &benchmarks::hindsight::HindsightConfig::default(), &out)?;
    io::settle_outputs(&out, "dynabarn-hindsight")?;
    if !o.quiet {
        print!("{table}");
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Run(a) => run(a),
        Command::Planners(a) => planners(a),
        Command::Reproduce(a) => reproduce(a),
        Command::Sweep(a) => sweep(a),
        Command::Barn(a) => barn(a),
        Command::Dynabarn(a) => dynabarn(a),
        Command::Replay(a) => replay(a),
        Command::Merge(a) => {
            studies::sweep::merge(&a.out, &a.shards).map(|n| eprintln!("merged {n} episodes into {}", a.out.display()))
        }
        Command::Scenarios(a) => studies::bundled::write_all(&a.golden, &a.out)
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
