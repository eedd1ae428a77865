//! Running cargo and the `compare` binary from the workspace root.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context};

pub(crate) fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

pub(crate) fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(root());
    c
}

pub(crate) fn run(mut c: Command) -> anyhow::Result<()> {
    let shown = format!("{c:?}");
    eprintln!("xtask: {shown}");
    let status = c.status().with_context(|| format!("starting {shown}"))?;
    if !status.success() {
        bail!("{shown} failed ({status})");
    }
    Ok(())
}

/// Runs the `compare` binary, built in release mode, with `args`.
pub(crate) fn compare(args: &[&str]) -> anyhow::Result<()> {
    let mut c = cargo();
    c.args(["run", "--quiet", "--release", "-p", "compare", "--"]).args(args);
    run(c)
}
