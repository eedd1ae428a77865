//! Project tasks: `cargo xtask <task>`, one module each; `main` only reads the command line
//! (with clap: an unknown task or flag is an error, exit code 2) and dispatches.
//!
//! - `compare`: reproduce the report's chapter 8 into `results/chapter8/` and print the table;
//! - `sweeps`: run the sweep presets into `results/sweeps/`;
//! - `benchmarks [--neighbourhood]`: BARN and DynaBARN into `results/benchmarks/` (or only the
//!   best reactive BARN entrant, plain and behind the filter, at nine wall margins, and the
//!   best DynaBARN entrant at 45 sets of horizon, margin and growth);
//! - `perf [--bless]`: the instruction-count gate;
//! - `readme`: every generated table spliced again into the README and `docs/` from
//!   `results/`;
//! - `bench`: criterion benchmarks and timed measurements into `results/performance.md`;
//! - `ci`: what CI runs after the tests: formatting, lints, docs, the toolchain promise, the
//!   tidy checks and the performance gate;
//! - `python [PYTEST ARGS]`: the Python package built into a virtual environment
//!   (`target/python-venv`) and its pytest tests run;
//! - `browser [PYTEST ARGS]`: the replay page tested in headless Chromium (Playwright).

mod bench;
mod benchmarks;
mod ci;
mod gate;
mod python;
mod readme;
mod sweeps;
mod util;

pub(crate) use bench::*;
pub(crate) use benchmarks::*;
pub(crate) use gate::*;
pub(crate) use python::*;
pub(crate) use readme::*;
pub(crate) use sweeps::*;
pub(crate) use util::*;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(name = "cargo xtask", about = "The project's tasks", bin_name = "cargo xtask")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Debug, Subcommand)]
enum Task {
    /// Reproduce chapter 8 into results/chapter8, print the table, and splice the README.
    Compare {
        /// Passed on to `compare reproduce`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Run the sweep presets of bench-scenarios/sweeps into results/sweeps.
    Sweeps,
    /// BARN and DynaBARN, every entrant under every condition, into results/benchmarks.
    Benchmarks {
        /// Only the neighbourhoods: the best reactive BARN entrant at nine wall margins, and
        /// the best DynaBARN entrant at 45 sets of horizon, margin and growth.
        #[arg(long)]
        neighbourhood: bool,
    },
    /// Splice every generated table into the README and docs/ from results/ (runs nothing).
    Readme,
    /// Criterion benchmarks and timed measurements into results/performance.md.
    Bench {
        /// Reuse the criterion results already in target/criterion.
        #[arg(long)]
        skip_criterion: bool,
    },
    /// Instruction counts of fixed workloads against results/perf-baseline.json.
    Perf {
        /// Record the counts as the new baseline.
        #[arg(long)]
        bless: bool,
    },
    /// Formatting, lints, docs, the toolchain promise, the tidy checks and the performance gate.
    Ci,
    /// Build the Python package into target/python-venv and run its pytest tests.
    Python {
        /// Passed on to pytest.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        pytest_args: Vec<String>,
    },
    /// Test the replay page in headless Chromium (Playwright).
    Browser {
        /// Passed on to pytest.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        pytest_args: Vec<String>,
    },
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let strs = |v: &[String]| -> Vec<String> { v.to_vec() };
    let result = match &cli.task {
        Task::Compare { args } => {
            let mut a = vec!["reproduce"];
            a.extend(args.iter().map(String::as_str));
            compare(&a).and_then(|()| update_readme())
        }
        Task::Ci => ci::ci(),
        Task::Readme => splice_all(),
        Task::Sweeps => sweeps(),
        Task::Perf { bless } => perf(*bless),
        Task::Bench { skip_criterion } => bench(*skip_criterion),
        Task::Benchmarks { neighbourhood: true } => neighbourhoods(),
        Task::Benchmarks { neighbourhood: false } => benchmarks(),
        Task::Python { pytest_args } => python(&strs(pytest_args).iter().map(String::as_str).collect::<Vec<_>>()),
        Task::Browser { pytest_args } => browser(&strs(pytest_args).iter().map(String::as_str).collect::<Vec<_>>()),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
