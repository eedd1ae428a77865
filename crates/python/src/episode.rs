//! `run`: one episode, recorded, as numpy columns; the registry's planners and their settings.

use harness::episode::{record_episode, Recording};
use harness::registry::{resolve_for_scenario, Blueprint, PlannerId, PlannerLabel, WrapperId};
use harness::settings::Settings;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyString, PyTuple};
use reports::columns::{MetricRow, TraceKind, Value, METRIC_KEYS, TRACE_COLUMNS};
use world::SimConfig;

use crate::scenario::PyScenario;
use crate::{to_py, Kind};

/// A planner label from the name and the keywords that amend it (`profile`, `guided`, `safe`).
pub(crate) fn label(planner: &str, profile: Option<&str>, guided: bool, safe: bool) -> PyResult<PlannerLabel> {
    let bad = |m: String| to_py(&harness::error::input(m), Kind::Settings);
    let mut label = PlannerLabel::parse(planner).map_err(|m| bad(format!("planner: {m}")))?;
    if let Some(p) = profile {
        let amended = PlannerLabel::parse(&format!("{}/{p}", label.id)).map_err(|m| bad(format!("profile: {m}")))?;
        label.profile = amended.profile;
    }
    // The keywords name wrappers by their suffixes; a label may name any registered one.
    for (suffix, wanted) in [("guided", guided), ("safe", safe)] {
        if let Some(w) = WrapperId::parse(suffix).filter(|_| wanted) {
            label = label.with(w);
        }
    }
    Ok(label)
}

/// A Python value as JSON: dicts, lists and tuples, strings, booleans, None, and numbers
/// (numpy's scalars included, through `__index__` or `__float__`).
pub(crate) fn to_json(v: &Bound<'_, PyAny>, at: &str) -> PyResult<serde_json::Value> {
    use serde_json::Value;
    let bad = || to_py(&harness::error::input(format!("settings: `{at}`: cannot be a setting: {v}")), Kind::Settings);
    if v.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_string()));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (k, item) in d.iter() {
            let key: String = k.extract().map_err(|_| bad())?;
            let path = if at.is_empty() { key.clone() } else { format!("{at}.{key}") };
            map.insert(key, to_json(&item, &path)?);
        }
        return Ok(Value::Object(map));
    }
    if v.cast::<PyList>().is_ok() || v.cast::<PyTuple>().is_ok() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        return items.iter().map(|i| to_json(i, at)).collect::<PyResult<Vec<_>>>().map(Value::Array);
    }
    if v.hasattr("__index__")? {
        let i: i64 = v.call_method0("__index__")?.extract()?;
        return Ok(Value::from(i));
    }
    if v.hasattr("__float__")? {
        let x: f64 = v.call_method0("__float__")?.extract()?;
        return serde_json::Number::from_f64(x).map(Value::Number).ok_or_else(bad);
    }
    Err(bad())
}

/// Settings from a dict (keys dotted paths or nested, `{"escape.gain": 1.5}` or
/// `{"escape": {"gain": 1.5}}`, led by a planner id or not) and keyword arguments over it.
pub(crate) fn settings(dict: Option<&Bound<'_, PyDict>>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Settings> {
    let mut out = Settings::new();
    for d in [dict, kwargs].into_iter().flatten() {
        let value = to_json(d.as_any(), "")?;
        let s = Settings::from_json(&value)
            .map_err(|m| to_py(&harness::error::input(format!("settings: {m}")), Kind::Settings))?;
        out.extend(&s);
    }
    Ok(out)
}

/// The checked configuration of `label` with `extra` over the defaults (no scenario).
pub(crate) fn blueprint(label: PlannerLabel, extra: &Settings) -> PyResult<Blueprint> {
    harness::registry::Layers::new().with(extra, "settings").resolve(label).map_err(|e| to_py(&e, Kind::Settings))
}

/// A recorded episode; the Python `Episode` reads its columns and metrics once.
#[pyclass(name = "EpisodeData", module = "potential_fields._core", frozen)]
#[derive(Debug)]
pub struct PyEpisodeData {
    recording: Recording,
    label: String,
    scenario: String,
    /// The scenario it ran, for replays.
    world: std::sync::Arc<world::Scenario>,
}

/// Every real of the metrics as the tables have it: `None` where a table shows no value.
fn metrics_dict<'py>(py: Python<'py>, rec: &Recording) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let row = MetricRow::from(&rec.metrics);
    let m = &rec.metrics;
    // The tables' columns, under their Python keys; then what only the episode has.
    for (key, value) in METRIC_KEYS.iter().zip(row.values()) {
        match value {
            Value::Text(t) => d.set_item(key, t)?,
            Value::Flag(b) => d.set_item(key, b)?,
            Value::Count(i) => d.set_item(key, i)?,
            Value::Real(x) => d.set_item(key, x)?,
        }
    }
    d.set_item("final_distance", m.final_distance)?;
    d.set_item("mean_abs_acceleration", m.mean_abs_acceleration)?;
    d.set_item("rms_jerk", m.rms_jerk)?;
    d.set_item("first_collision_step", rec.result.first_collision_step)?;
    d.set_item("arrival_step", rec.result.arrival_step)?;
    d.set_item("invalid_commands", rec.result.invalid_commands)?;
    Ok(d)
}

#[pymethods]
impl PyEpisodeData {
    /// The trace's columns as numpy arrays (one row per recorded step, step 0 first), the
    /// values `compare run --trace` writes: `clearance` is NaN where there is no obstacle.
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.recording.trace.records;
        let d = PyDict::new(py);
        for c in TRACE_COLUMNS {
            let values = r.iter().map(|s| (c.value)(s));
            // Counts and bits are whole numbers, as `compare run --trace` writes them.
            match c.kind {
                TraceKind::Count => {
                    d.set_item(c.name, PyArray1::from_vec(py, values.map(|v| v.unwrap_or(0.0) as u64).collect()))?
                }
                TraceKind::Bits => {
                    d.set_item(c.name, PyArray1::from_vec(py, values.map(|v| v.unwrap_or(0.0) as u8).collect()))?
                }
                TraceKind::Real => {
                    d.set_item(c.name, PyArray1::from_vec(py, values.map(|v| v.unwrap_or(f64::NAN)).collect()))?
                }
            }
        }
        Ok(d)
    }

    /// Obstacle centres at every recorded step, shape `(steps, obstacles, 2)`.
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let rows: Vec<Vec<Vec<f64>>> =
            self.recording.obstacles.iter().map(|step| step.iter().map(|p| vec![p.x, p.y]).collect()).collect();
        let n = self.recording.obstacles.first().map_or(0, Vec::len);
        if n == 0 {
            return Ok(PyArray3::zeros(py, [rows.len(), 0, 2], false));
        }
        PyArray3::from_vec3(py, &rows).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    }

    /// The target's position at every recorded step, shape `(steps, 2)`.
    fn target<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows: Vec<Vec<f64>> = self.recording.target.iter().map(|p| vec![p.x, p.y]).collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    }

    /// Where the robot faced at every recorded step, rad: a differential drive's heading, or
    /// the way a holonomic robot last moved.
    fn headings<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.recording.headings.clone())
    }

    /// What the planner was given at every recorded step under a lidar, one `(k, 3)` array of
    /// `(x, y, radius)` a step (points have radius 0); an empty list under exact sensing.
    fn perceived<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f64>>>> {
        let error = |e: numpy::FromVecError| pyo3::exceptions::PyRuntimeError::new_err(e.to_string());
        self.recording
            .perceived
            .iter()
            .map(|step| {
                if step.is_empty() {
                    return Ok(PyArray2::zeros(py, [0, 3], false));
                }
                let rows: Vec<Vec<f64>> = step.iter().map(|&(c, r)| vec![c.x, c.y, r]).collect();
                PyArray2::from_vec2(py, &rows).map_err(error)
            })
            .collect()
    }

    /// Every metric of the results tables (`None` where a table shows no value), and the
    /// episode's counts.
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        metrics_dict(py, &self.recording)
    }

    /// `(bit, name)` of every flag the planner sets, the safety filter's two included.
    fn flag_names(&self) -> Vec<(u8, &'static str)> {
        self.recording.flag_names.iter().map(|(f, n)| (f.0, *n)).collect()
    }

    /// `(kind, x, y, radius)` of every ghost or virtual obstacle the planner placed.
    fn markers(&self) -> Vec<Marker> {
        self.recording.markers.iter().copied().map(marker).collect()
    }

    #[getter]
    fn planner(&self) -> &str {
        &self.label
    }

    /// The scenario the episode ran.
    #[getter]
    fn scenario_object(&self) -> PyScenario {
        PyScenario { inner: self.world.clone(), source: None }
    }

    #[getter]
    fn scenario(&self) -> &str {
        &self.scenario
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.recording.trace.dt
    }
}

/// A ghost or virtual obstacle as Python sees it: `(kind, x, y, radius)`.
pub(crate) type Marker = (&'static str, f64, f64, f64);

pub(crate) fn marker(m: world::Marker) -> Marker {
    let kind = match m.kind {
        world::MarkerKind::Ghost => "ghost",
        world::MarkerKind::VirtualObstacle => "virtual",
    };
    (kind, m.position.x, m.position.y, m.radius)
}

/// Runs one episode of `scenario` with `planner`, as `compare run` does: the scenario's own
/// settings for the planner first, then `settings`. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (scenario, planner, *, profile = None, guided = false, safe = false, settings = None,
                    max_steps = None, stop_on_collision = true, settle = None, **kwargs))]
#[allow(clippy::too_many_arguments)] // Python's keyword arguments, one each
pub fn run(
    py: Python<'_>,
    scenario: &PyScenario,
    planner: &str,
    profile: Option<&str>,
    guided: bool,
    safe: bool,
    settings: Option<&Bound<'_, PyDict>>,
    max_steps: Option<u64>,
    stop_on_collision: bool,
    settle: Option<f64>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyEpisodeData> {
    let label = label(planner, profile, guided, safe)?;
    let extra = self::settings(settings, kwargs)?;
    let sc = scenario.inner.clone();
    let blueprint = resolve_for_scenario(label, &sc, &scenario.source(), &extra, "settings")
        .map_err(|e| to_py(&e, Kind::Settings))?;
    let bad = |m: String| to_py(&harness::error::input(m), Kind::Input);
    if max_steps == Some(0) {
        return Err(bad("max_steps: must be at least 1".into()));
    }
    let settle_steps = match settle {
        Some(t) if !(t.is_finite() && t >= 0.0) => {
            return Err(bad(format!("settle: must be a non-negative number of seconds, got {t}")))
        }
        Some(t) => (t / sc.dt).round() as u64,
        None => 0,
    };
    let config = SimConfig {
        stop_on_collision,
        max_steps,
        completion: blueprint.completion(),
        settle_steps,
        ..SimConfig::default()
    };
    let recording = py.detach(|| record_episode(&sc, &mut blueprint.build(), config));
    Ok(PyEpisodeData { recording, label: label.to_string(), scenario: sc.name.clone(), world: sc.clone() })
}

/// Writes the replay page of `episodes` (of one scenario, played in lock-step) to `path`, as
/// `compare replay` does; returns its size in bytes.
#[pyfunction]
#[pyo3(signature = (path, episodes, *, title = None))]
pub fn replay(
    path: std::path::PathBuf,
    episodes: Vec<PyRef<'_, PyEpisodeData>>,
    title: Option<&str>,
) -> PyResult<usize> {
    let first = one_scenario(&episodes, "replay", "a replay plays one")?;
    let runs: Vec<reports::replay::ReplayRun<'_>> =
        episodes.iter().map(|e| reports::replay::ReplayRun { label: &e.label, recording: &e.recording }).collect();
    let names: Vec<&str> = episodes.iter().map(|e| e.label.as_str()).collect();
    let title = title.map_or_else(|| format!("{} — {}", first.scenario, names.join(", ")), str::to_string);
    let html = reports::replay::replay_html(&first.world, &runs, &title).map_err(|e| to_py(&e, Kind::Input))?;
    harness::io::write_atomic(&path, html.as_bytes()).map_err(|e| to_py(&e, Kind::Input))?;
    Ok(html.len())
}

/// The first of `episodes`, all of one scenario: an input error for `what` otherwise (`holds`
/// says why one is needed).
fn one_scenario<'a>(episodes: &'a [PyRef<'_, PyEpisodeData>], what: &str, holds: &str) -> PyResult<&'a PyEpisodeData> {
    let bad = |m: String| to_py(&harness::error::input(m), Kind::Input);
    let Some(first) = episodes.first() else {
        return Err(bad(format!("{what}: give at least one episode")));
    };
    if let Some(other) = episodes.iter().find(|e| *e.world != *first.world) {
        return Err(bad(format!(
            "{what}: the episodes ran different scenarios ({:?} and {:?}): {holds}",
            first.scenario, other.scenario
        )));
    }
    Ok(first)
}

/// Writes the MCAP file of `episodes` (of one scenario) to `path`, as `compare run --mcap`
/// does; returns its size in bytes.
#[pyfunction]
pub fn mcap(path: std::path::PathBuf, episodes: Vec<PyRef<'_, PyEpisodeData>>) -> PyResult<usize> {
    let first = one_scenario(&episodes, "to_mcap", "an MCAP file holds one")?;
    let runs: Vec<reports::mcap::McapRun<'_>> =
        episodes.iter().map(|e| reports::mcap::McapRun { label: &e.label, recording: &e.recording }).collect();
    let bytes = reports::mcap::episodes_mcap(&first.world, &runs).map_err(|e| to_py(&e, Kind::Input))?;
    harness::io::write_atomic(&path, &bytes).map_err(|e| to_py(&e, Kind::Input))?;
    Ok(bytes.len())
}

/// The trace's columns, in order: what `Episode.COLUMNS` lists.
#[pyfunction]
pub fn trace_columns() -> Vec<&'static str> {
    TRACE_COLUMNS.iter().map(|c| c.name).collect()
}

/// Every registered planner: `(id, profiles)`.
#[pyfunction]
pub fn planners() -> Vec<(&'static str, Vec<&'static str>)> {
    PlannerId::all().iter().map(|id| (id.as_str(), id.profiles().to_vec())).collect()
}

/// A planner's configuration with `settings` applied, as JSON: what `compare planners ID
/// --set ...` prints. Raises `SettingsError` for an unknown planner or setting.
#[pyfunction]
#[pyo3(signature = (planner, *, profile = None, guided = false, safe = false, settings = None, **kwargs))]
pub fn planner_config(
    planner: &str,
    profile: Option<&str>,
    guided: bool,
    safe: bool,
    settings: Option<&Bound<'_, PyDict>>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    let label = label(planner, profile, guided, safe)?;
    let b = blueprint(label, &self::settings(settings, kwargs)?)?;
    Ok(serde_json::to_string_pretty(&b.config()).expect("a configuration serialises"))
}
