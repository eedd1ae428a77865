//! `cargo xtask python` and `cargo xtask browser`: the Python package and the replay page tested.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::bail;

use crate::*;

/// Builds the Python package from the checkout into `target/python-venv` (made if missing) with
/// its test dependencies, and runs its tests against the `compare` binary of the same checkout.
pub(crate) fn python(pytest_args: &[&str]) -> anyhow::Result<()> {
    let py = python_env()?;
    let mut c = Command::new(&py);
    c.current_dir(root()).args(["-m", "pytest", "-q", "crates/python/tests"]).args(pytest_args);
    run(c)
}

/// The virtual environment of `cargo xtask python`, with the package of this checkout (and its
/// test dependencies) installed, and the `compare` binary built; returns its interpreter.
pub(crate) fn python_env() -> anyhow::Result<PathBuf> {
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
pub(crate) fn browser(pytest_args: &[&str]) -> anyhow::Result<()> {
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
