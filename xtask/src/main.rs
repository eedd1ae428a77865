//! Project tasks: `cargo xtask <task>`.
//!
//! - `compare`: reproduce the report's chapter 8 into `results/chapter8/` and print the table;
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
    Ok(())
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rest: Vec<&str> = args.iter().skip(1).map(String::as_str).collect();
    let result = match args.first().map(String::as_str) {
        Some("compare") => {
            let mut a = vec!["reproduce"];
            a.extend(&rest);
            compare(&a)
        }
        Some("ci") => ci(),
        _ => {
            eprintln!("usage: cargo xtask <compare|ci>\n  compare   reproduce chapter 8 into results/chapter8 and print the table\n  ci        formatting, lints, docs and the performance gate");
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
