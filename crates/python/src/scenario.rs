//! `Scenario`: a checked scenario, shared (not copied) with every run that uses it.

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::prelude::*;
use world::{Limits, Scenario};

use crate::{to_py, with_hint, Kind};

/// A validated scenario: the field, the robot, the target, the obstacles and how they move,
/// what the planner perceives, and the planner settings that belong to the set-up.
///
/// Read one with `Scenario.load(path)` (the project's JSON or the appendix style of
/// `reference/golden`) or `Scenario.from_json(text)`; build one in code with
/// `potential_fields.Scenario.build(...)`. A scenario is immutable: change its JSON and read
/// it again.
#[pyclass(name = "Scenario", module = "potential_fields._core", frozen)]
#[derive(Debug, Clone)]
pub struct PyScenario {
    pub(crate) inner: Arc<Scenario>,
    /// The file it was read from, which messages about its settings name.
    pub(crate) source: Option<String>,
}

impl PyScenario {
    fn new(s: Scenario, source: Option<String>) -> Self {
        PyScenario { inner: Arc::new(s), source }
    }

    /// What messages about the scenario's own settings name: its file, or its name.
    pub(crate) fn source(&self) -> String {
        self.source.clone().unwrap_or_else(|| format!("scenario {:?}", self.inner.name))
    }
}

fn limits(max_obstacles: Option<usize>, max_steps_limit: Option<u64>) -> Limits {
    let d = Limits::default();
    Limits {
        max_obstacles: max_obstacles.unwrap_or(d.max_obstacles),
        max_steps: max_steps_limit.unwrap_or(d.max_steps),
    }
}

#[pymethods]
impl PyScenario {
    /// Reads and validates a scenario file. Raises `ScenarioError` naming the file and the
    /// field, with the message of `compare run` (`docs/errors.md`).
    #[staticmethod]
    #[pyo3(signature = (path, *, max_obstacles = None, max_steps_limit = None))]
    fn load(path: PathBuf, max_obstacles: Option<usize>, max_steps_limit: Option<u64>) -> PyResult<Self> {
        let scenario = harness::io::read_scenario_unchecked(&path, &limits(max_obstacles, max_steps_limit))
            .map_err(|e| to_py(&with_hint(e), Kind::Scenario))?;
        // The file's settings for planners are settings, as everywhere.
        harness::registry::check_scenario_settings(&scenario, &path.display().to_string())
            .map_err(|e| to_py(&e, Kind::Settings))?;
        Ok(PyScenario::new(scenario, Some(path.display().to_string())))
    }

    /// Reads and validates a scenario from JSON text; `source` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, *, source = None, max_obstacles = None, max_steps_limit = None))]
    fn from_json(
        text: &str,
        source: Option<&str>,
        max_obstacles: Option<usize>,
        max_steps_limit: Option<u64>,
    ) -> PyResult<Self> {
        let scenario = Scenario::from_json_with(text, &limits(max_obstacles, max_steps_limit)).map_err(|e| {
            let e = match source {
                Some(s) => harness::error::input(format!("{s}: {e}")),
                None => harness::error::input(e.to_string()),
            };
            to_py(&with_hint(e), Kind::Scenario)
        })?;
        harness::registry::check_scenario_settings(&scenario, source.unwrap_or(""))
            .map_err(|e| to_py(&e, Kind::Settings))?;
        Ok(PyScenario::new(scenario, source.map(str::to_string)))
    }

    /// A scenario from a dict of the project's JSON format (or the appendix style), checked
    /// as a file is.
    #[staticmethod]
    #[pyo3(signature = (data, *, max_obstacles = None, max_steps_limit = None))]
    fn from_dict(
        data: &Bound<'_, pyo3::types::PyDict>,
        max_obstacles: Option<usize>,
        max_steps_limit: Option<u64>,
    ) -> PyResult<Self> {
        let value = crate::episode::to_json(data.as_any(), "")?;
        let text = serde_json::to_string_pretty(&value).expect("JSON values serialise");
        Self::from_json(&text, None, max_obstacles, max_steps_limit)
    }

    /// The report's set-up (a 5 m x 5 m field, dt = 1/32 s, the report's robot at rest at the
    /// origin, the target at (4, 4), 1,000 steps) with no obstacle: the base that
    /// `potential_fields.scenario(...)` edits.
    #[staticmethod]
    fn report(name: &str) -> Self {
        PyScenario::new(Scenario::report(name, Vec::new()), None)
    }

    /// The scenario as a dict of the project's JSON format.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.to_json(false),))
    }

    /// The scenario in the project's JSON format (appendix-style files come out converted).
    #[pyo3(signature = (*, pretty = true))]
    fn to_json(&self, pretty: bool) -> String {
        if pretty {
            self.inner.to_json_pretty()
        } else {
            serde_json::to_string(&*self.inner).expect("a scenario always serialises")
        }
    }

    /// Writes the scenario as JSON, atomically (a reader sees the old file or the new one).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        harness::io::write_atomic(&path, self.inner.to_json_pretty().as_bytes()).map_err(|e| to_py(&e, Kind::Input))
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }

    /// Time step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }

    /// The step limit (the smaller of `max_steps` and `time_limit / dt`).
    #[getter]
    fn step_limit(&self) -> u64 {
        self.inner.step_limit()
    }

    /// `(left, bottom, right, top)`, m.
    #[getter]
    fn field(&self) -> (f64, f64, f64, f64) {
        let f = &self.inner.field;
        (f.left, f.bottom, f.right, f.top)
    }

    #[getter]
    fn obstacle_count(&self) -> usize {
        self.inner.obstacles.len()
    }

    fn __eq__(&self, other: &PyScenario) -> bool {
        *self.inner == *other.inner
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, {} obstacles, dt={}, step_limit={})",
            self.inner.name,
            self.inner.obstacles.len(),
            self.inner.dt,
            self.inner.step_limit()
        )
    }
}
