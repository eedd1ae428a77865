//! `potential_fields._core`: the Rust half of the Python package `potential_fields`.
//!
//! The Python half (`python/potential_fields/`) wraps these classes and functions with keyword
//! arguments, numpy arrays and pandas DataFrames; this half is thin on purpose. Every call goes
//! through the same crates as the `compare` binary (`harness` for planners and settings,
//! `studies` for sweeps and benchmarks), so that an episode run from Python is the episode
//! `compare run` runs, bit for bit.
//!
//! - `scenario`: `Scenario`, read and written in the project's JSON or the appendix style;
//! - `episode`: `run`, one recorded episode as numpy columns;
//! - `stepping`: `Planner`, `Observation` and `Command`, for a loop of the caller's own;
//! - `gym`: `Env` and `VecEnv`, the learning environments of `studies::gym` (a vector's
//!   step on every core with the GIL released);
//! - `batch`: `sweep` and `benchmark`, run on every core with the GIL released, their
//!   progress polled from the calling thread.
//!
//! Errors: bad input becomes `InputError` (a `ValueError`), with `ScenarioError` and
//! `SettingsError` below it, carrying the message `compare` prints (`docs/errors.md`); a run
//! stopped by Ctrl-C raises `KeyboardInterrupt`; anything else is a `RuntimeError`. Nothing
//! panics across the boundary: the crates below return errors, and pyo3 turns a panic into
//! `PanicException` should one happen.

mod batch;
mod episode;
mod gym;
mod scenario;
mod stepping;

use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    potential_fields,
    InputError,
    PyValueError,
    "Bad input: a file, a field or a setting that the user can fix. The message names the file and the field."
);
create_exception!(potential_fields, ScenarioError, InputError, "A scenario that cannot be read or is not valid.");
create_exception!(
    potential_fields,
    SettingsError,
    InputError,
    "An unknown planner, or a setting it does not have or cannot take."
);

/// Which Python exception bad input becomes.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Input,
    Scenario,
    Settings,
}

/// An error of the crates below as a Python exception of `kind` (for bad input), with the
/// message `compare` prints after `error: `.
fn to_py(e: &anyhow::Error, kind: Kind) -> PyErr {
    let message = format!("{e:#}");
    if e.chain().any(|c| c.downcast_ref::<harness::executor::Interrupted>().is_some()) {
        return PyKeyboardInterrupt::new_err(message);
    }
    if !harness::error::is_input_error(e) {
        return PyRuntimeError::new_err(message);
    }
    match kind {
        Kind::Input => InputError::new_err(message),
        Kind::Scenario => ScenarioError::new_err(message),
        Kind::Settings => SettingsError::new_err(message),
    }
}

/// The limits hint in Python's terms (`compare` names its flags instead).
fn with_hint(e: anyhow::Error) -> anyhow::Error {
    let text = format!("{e:#}");
    if text.contains("(raise it with --max-cells)") {
        return harness::error::input(text.replace("--max-cells", "max_cells="));
    }
    harness::error::with_limit_hint(e, "max_obstacles=", "max_steps_limit=")
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SettingsError", py.get_type::<SettingsError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<episode::PyEpisodeData>()?;
    m.add_class::<stepping::PyPlanner>()?;
    m.add_class::<stepping::PyObservation>()?;
    m.add_class::<stepping::PyCommand>()?;
    m.add_class::<gym::PyEnv>()?;
    m.add_class::<gym::PyVecEnv>()?;
    m.add_function(wrap_pyfunction!(episode::run, m)?)?;
    m.add_function(wrap_pyfunction!(episode::planners, m)?)?;
    m.add_function(wrap_pyfunction!(episode::trace_columns, m)?)?;
    m.add_function(wrap_pyfunction!(episode::planner_config, m)?)?;
    m.add_function(wrap_pyfunction!(episode::replay, m)?)?;
    m.add_function(wrap_pyfunction!(episode::mcap, m)?)?;
    m.add_function(wrap_pyfunction!(batch::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(batch::benchmark, m)?)?;
    m.add_function(wrap_pyfunction!(batch::benchmark_file, m)?)?;
    Ok(())
}
