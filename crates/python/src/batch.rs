//! Sweeps and benchmarks from Python: the same runs as `compare sweep` and `compare barn`,
//! on a worker thread with the GIL released, while the calling thread reports progress and
//! watches for Ctrl-C.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

use harness::executor::Monitor;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use studies::benchmarks::plan::{ArgStyle, Request};
use studies::benchmarks::{self, BenchmarkRobot};
use studies::sweep::{RunOptions, Shard, Sweep, SweepLimits};

use crate::episode::settings;
use crate::{to_py, with_hint, Kind};

/// `(condition, folder)` of every condition a benchmark run wrote.
type Folders = Vec<(String, PathBuf)>;

/// How often the calling thread wakes to report progress and look for Ctrl-C.
const POLL: Duration = Duration::from_millis(100);

/// Runs `work` on its own thread while this one, with the GIL released between polls, calls
/// `progress(done, total)` and checks for signals. A signal or an exception from the callback
/// stops the run at the next job (a sweep keeps every batch it finished) and is raised here.
fn run_polled<T: Send>(
    py: Python<'_>,
    monitor: &Arc<Monitor>,
    total: impl Fn() -> u64,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce() -> anyhow::Result<T> + Send,
) -> PyResult<anyhow::Result<T>> {
    std::thread::scope(|scope| {
        let (tx, rx) = mpsc::channel();
        // A receiver is not `Sync`; the lock lets the GIL-free closure below borrow it.
        let rx = std::sync::Mutex::new(rx);
        let worker = scope.spawn(move || {
            let out = work();
            let _ = tx.send(());
            out
        });
        let mut raised = None;
        loop {
            let finished = py.detach(|| rx.lock().is_ok_and(|r| r.recv_timeout(POLL).is_ok()));
            let polled = py.check_signals().and_then(|()| match progress {
                Some(cb) => cb.call1((monitor.done(), total())).map(drop),
                None => Ok(()),
            });
            if let Err(e) = polled {
                monitor.stop();
                raised = Some(e);
                break;
            }
            if finished {
                break;
            }
        }
        let joined = py.detach(|| worker.join());
        match raised {
            Some(e) => Err(e),
            None => joined.map_err(|_| PyRuntimeError::new_err("the run's thread panicked")),
        }
    })
}

/// Where a benchmark file lies by default in the checkout at `root`: `compare`'s own rule
/// (the vendored copy under `reference/benchmarks`, else `../shared/benchmarks`).
#[pyfunction]
pub fn benchmark_file(root: PathBuf, relative: &str) -> PathBuf {
    benchmarks::default_file_in(&root, relative)
}

/// Runs a sweep into `out`: the file at `path`, or the sweep given as JSON `text` (its paths
/// relative to `base`). Returns `(cells, resumed_from)`.
#[pyfunction]
#[pyo3(signature = (out, *, path = None, text = None, base = None, threads = None, resume = false, batch = 2048,
                    shard = None, max_cells = 20_000_000, max_obstacles = None, max_steps_limit = None,
                    progress = None))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one each
pub fn sweep(
    py: Python<'_>,
    out: PathBuf,
    path: Option<PathBuf>,
    text: Option<&str>,
    base: Option<PathBuf>,
    threads: Option<usize>,
    resume: bool,
    batch: u64,
    shard: Option<&str>,
    max_cells: u64,
    max_obstacles: Option<usize>,
    max_steps_limit: Option<u64>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<(u64, u64)> {
    let fail = |e: anyhow::Error| to_py(&with_hint(e), Kind::Input);
    let d = world::Limits::default();
    let scenario = world::Limits {
        max_obstacles: max_obstacles.unwrap_or(d.max_obstacles),
        max_steps: max_steps_limit.unwrap_or(d.max_steps),
    };
    let limits = SweepLimits { scenario, max_cells };
    if threads == Some(0) {
        return Err(fail(harness::error::input("threads: must be at least 1")));
    }
    // Shard::parse names the command line's flag; here it is the keyword.
    let shard = shard
        .map(|k| Shard::parse(k).map_err(|e| harness::error::input(format!("{e:#}").replacen("--shard", "shard", 1))))
        .transpose()
        .map_err(fail)?
        .unwrap_or(Shard::ALL);
    let sweep = match (&path, text) {
        (Some(p), None) => py.detach(|| Sweep::load(p, &limits)),
        (None, Some(t)) => {
            let base = base.unwrap_or_else(|| PathBuf::from("."));
            py.detach(|| Sweep::from_json(t, Path::new("<sweep>"), &base, &limits))
        }
        _ => Err(harness::error::input("sweep: give either a path or the sweep itself")),
    }
    .map_err(fail)?;
    let monitor = Arc::new(Monitor::default());
    let total = shard.cells(sweep.cells());
    let opts = RunOptions { out, shard, threads, resume, batch, progress: false, monitor: Some(monitor.clone()) };
    let outcome = run_polled(py, &monitor, || total, progress, || studies::sweep::run(&sweep, &opts))?.map_err(fail)?;
    Ok((outcome.cells, outcome.resumed_from))
}

/// Runs BARN (`name = "barn"`: `worlds` the cylinders CSV, `paths` the optimal paths CSV) or
/// DynaBARN (`"dynabarn"`: `worlds` the keyframes CSV) under the entrants file's conditions, as
/// `compare barn|dynabarn` does, into `out`. Returns the ideal condition's overall table and the
/// conditions side by side (empty when one condition ran), as Markdown, and `(condition,
/// folder)` of every condition that ran.
#[pyfunction]
#[pyo3(signature = (name, *, worlds, entrants, out, paths = None, planners = Vec::new(), settings = None,
                    conditions = Vec::new(), robot = None, sensing = None, v_max = None,
                    control_period = None, trials = None, clock = None, body = None, threads = None,
                    progress = None))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one each
pub fn benchmark(
    py: Python<'_>,
    name: &str,
    worlds: PathBuf,
    entrants: PathBuf,
    out: PathBuf,
    paths: Option<PathBuf>,
    planners: Vec<String>,
    settings: Option<&Bound<'_, pyo3::types::PyDict>>,
    conditions: Vec<String>,
    robot: Option<String>,
    sensing: Option<String>,
    v_max: Option<f64>,
    control_period: Option<f64>,
    trials: Option<u32>,
    clock: Option<String>,
    body: Option<String>,
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<(String, String, Folders)> {
    let fail = |e: anyhow::Error| to_py(&e, Kind::Input);
    if threads == Some(0) {
        return Err(fail(harness::error::input("threads: must be at least 1")));
    }
    let request = Request {
        entrants,
        planners,
        settings: self::settings(settings, None)?,
        conditions,
        robot,
        sensing,
        v_max,
        control_period,
        trials,
        clock,
        body,
        style: ArgStyle::Python,
    };
    let plan = request.plan().map_err(fail)?;
    let robot = BenchmarkRobot::default();
    let loaded = py.detach(|| match (name, &paths) {
        ("barn", Some(p)) => benchmarks::load_barn(&worlds, p, &robot),
        ("barn", None) => Err(harness::error::input("barn: needs `paths`, the optimal paths CSV")),
        ("dynabarn", _) => benchmarks::load_dynabarn(&worlds, &robot),
        _ => Err(harness::error::input(format!("benchmark: unknown benchmark {name:?} (known: barn, dynabarn)"))),
    });
    let worlds = loaded.map_err(fail)?;
    harness::io::prepare_output_dir(&out).map_err(fail)?;
    // Every chosen condition's episodes, for the progress bar.
    let parts = plan.protocol.split.map(|s| s.resolve(&worlds));
    let per_condition = |c: &benchmarks::Condition| {
        benchmarks::episode_count(
            &worlds,
            &benchmarks::entrants_under(c, &plan.entrants, &plan.protocol),
            parts.as_ref(),
        )
    };
    let total: u64 = plan.conditions.iter().map(per_condition).sum();
    // Where each condition that has entrants writes its tables.
    let folders: Vec<(String, PathBuf)> =
        plan.conditions.iter().filter(|c| per_condition(c) > 0).map(|c| (c.name.clone(), c.folder(&out))).collect();
    let monitor = Arc::new(Monitor::default());
    let options = harness::executor::Options { threads, monitor: Some(monitor.clone()), ..Default::default() };
    let work =
        || benchmarks::run_conditions(name, &worlds, &plan.entrants, &plan.conditions, &plan.protocol, &out, &options);
    let (overall, side_by_side) = run_polled(py, &monitor, || total, progress, work)?.map_err(fail)?;
    Ok((overall, side_by_side, folders))
}
