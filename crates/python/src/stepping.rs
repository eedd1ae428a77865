//! A planner in a loop of the caller's own: `Planner.reset(observation)` and
//! `Planner.command(observation)`, with the observation kept on the Rust side and updated in
//! place from numpy arrays, so that a step costs a lock and the planner's own work.

use std::sync::Mutex;

use numpy::{PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use world::{Field, FlagName, Observation, ObstacleState, Planner, RobotParams, RobotState, TargetState, Vec2};

use crate::episode::{blueprint, label, settings};
use crate::scenario::PyScenario;
use crate::{to_py, Kind};

/// What a planner may know at one step: the robot's state and limits, the target, the
/// obstacles (centre, radius, velocity), the field and the clock.
///
/// Make one from a scenario (`Observation(scenario)`: its start, its limits, its field) or from
/// keywords alone (the report's robot and field), then `update(...)` it each step. Obstacles
/// are a float64 array of shape `(n, 3)` (x, y, radius: at rest) or `(n, 5)` (x, y, radius,
/// vx, vy); they are read from the array's buffer into storage that is reused, so a step
/// allocates nothing once the largest count has been seen.
#[pyclass(name = "Observation", module = "potential_fields._core")]
#[derive(Debug, Clone)]
pub struct PyObservation {
    step: u64,
    time: Option<f64>,
    dt: f64,
    robot: RobotState,
    limits: RobotParams,
    target: TargetState,
    obstacles: Vec<ObstacleState>,
    /// The arena, when the robot is told it (not under a costmap condition).
    field: Option<Field>,
}

impl PyObservation {
    fn view(&self) -> Observation<'_> {
        Observation {
            step: self.step,
            time: self.time.unwrap_or(self.step as f64 * self.dt),
            dt: self.dt,
            robot: self.robot,
            limits: &self.limits,
            target: self.target,
            obstacles: &self.obstacles,
            field: self.field.as_ref(),
            path: &[],
        }
    }

    fn from_scenario(s: &world::Scenario) -> Self {
        PyObservation {
            step: 0,
            time: None,
            dt: s.dt,
            robot: s.robot.start_state_towards(Vec2::from(s.target.position)),
            limits: s.robot.params(),
            target: s.target.initial_state(),
            obstacles: s.obstacles.iter().map(world::ObstacleSpec::initial_state).collect(),
            field: s.sensing.field_known().then_some(s.field),
        }
    }

    /// A copy of what a simulator gives its planner (a learning environment's, for a planner
    /// driving it from Python).
    pub(crate) fn from_view(o: &Observation<'_>) -> Self {
        PyObservation {
            step: o.step,
            time: Some(o.time),
            dt: o.dt,
            robot: o.robot,
            limits: o.limits.clone(),
            target: o.target,
            obstacles: o.obstacles.to_vec(),
            field: o.field.copied(),
        }
    }

    fn set_obstacles(&mut self, array: &Bound<'_, PyAny>) -> PyResult<()> {
        let bad = || {
            PyValueError::new_err(
                "obstacles: expected a float64 array of shape (n, 3) or (n, 5): x, y, radius[, vx, vy]",
            )
        };
        let owned;
        let array = match array.cast::<numpy::PyArray2<f64>>() {
            Ok(a) => a,
            Err(_) => {
                let numpy = array.py().import("numpy")?;
                owned = numpy.call_method1("asarray", (array, "float64"))?;
                owned.cast::<numpy::PyArray2<f64>>().map_err(|_| bad())?
            }
        };
        let ro: PyReadonlyArray2<'_, f64> = array.try_readonly().map_err(|_| bad())?;
        let shape = ro.shape();
        let (n, width) = (shape[0], shape[1]);
        if width != 3 && width != 5 {
            return Err(bad());
        }
        let view = ro.as_array();
        self.obstacles.clear();
        for row in view.rows() {
            let velocity = if width == 5 { Vec2::new(row[3], row[4]) } else { Vec2::zeros() };
            self.obstacles.push(ObstacleState { position: Vec2::new(row[0], row[1]), velocity, radius: row[2] });
        }
        debug_assert_eq!(self.obstacles.len(), n);
        Ok(())
    }
}

#[pymethods]
impl PyObservation {
    #[new]
    #[pyo3(signature = (scenario = None, *, position = None, velocity = None, target = None, target_velocity = None,
                        obstacles = None, step = 0, time = None, dt = None, heading = None, yaw_rate = None))]
    #[allow(clippy::too_many_arguments)] // Python's keyword arguments, one each
    fn new(
        scenario: Option<&PyScenario>,
        position: Option<[f64; 2]>,
        velocity: Option<[f64; 2]>,
        target: Option<[f64; 2]>,
        target_velocity: Option<[f64; 2]>,
        obstacles: Option<&Bound<'_, PyAny>>,
        step: u64,
        time: Option<f64>,
        dt: Option<f64>,
        heading: Option<f64>,
        yaw_rate: Option<f64>,
    ) -> PyResult<Self> {
        let mut o = match scenario {
            Some(s) => PyObservation::from_scenario(&s.inner),
            None => PyObservation::from_scenario(&world::Scenario::report("python", Vec::new())),
        };
        if let Some(dt) = dt {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(PyValueError::new_err(format!("dt: must be positive, got {dt}")));
            }
            o.dt = dt;
        }
        o.update(Some(step), position, velocity, target, target_velocity, obstacles, time, heading, yaw_rate)?;
        Ok(o)
    }

    /// Sets what changed since the last step; what is not given stays as it was.
    #[pyo3(signature = (step = None, position = None, velocity = None, target = None, target_velocity = None,
                        obstacles = None, time = None, heading = None, yaw_rate = None))]
    #[allow(clippy::too_many_arguments)] // Python's keyword arguments, one each
    fn update(
        &mut self,
        step: Option<u64>,
        position: Option<[f64; 2]>,
        velocity: Option<[f64; 2]>,
        target: Option<[f64; 2]>,
        target_velocity: Option<[f64; 2]>,
        obstacles: Option<&Bound<'_, PyAny>>,
        time: Option<f64>,
        heading: Option<f64>,
        yaw_rate: Option<f64>,
    ) -> PyResult<()> {
        if let Some(s) = step {
            self.step = s;
        }
        if let Some(p) = position {
            self.robot.position = Vec2::from(p);
        }
        if let Some(v) = velocity {
            self.robot.velocity = Vec2::from(v);
        }
        if let Some(t) = target {
            self.target.position = Vec2::from(t);
        }
        if let Some(v) = target_velocity {
            self.target.velocity = Vec2::from(v);
        }
        if let Some(h) = heading {
            self.robot.heading = h;
        }
        if let Some(w) = yaw_rate {
            self.robot.yaw_rate = w;
        }
        self.time = time.or(self.time.filter(|_| step.is_none()));
        if let Some(a) = obstacles {
            self.set_obstacles(a)?;
        }
        Ok(())
    }

    #[getter]
    fn step(&self) -> u64 {
        self.step
    }
    /// `step · dt` unless a time was given.
    #[getter]
    fn time(&self) -> f64 {
        self.view().time
    }
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }
    #[getter]
    fn position(&self) -> (f64, f64) {
        (self.robot.position.x, self.robot.position.y)
    }
    #[getter]
    fn velocity(&self) -> (f64, f64) {
        (self.robot.velocity.x, self.robot.velocity.y)
    }
    #[getter]
    fn target(&self) -> (f64, f64) {
        (self.target.position.x, self.target.position.y)
    }
    /// `(x, y, radius, vx, vy)` of every obstacle.
    #[getter]
    fn obstacles(&self) -> Vec<(f64, f64, f64, f64, f64)> {
        self.obstacles.iter().map(|o| (o.position.x, o.position.y, o.radius, o.velocity.x, o.velocity.y)).collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "Observation(step={}, position=({}, {}), velocity=({}, {}), target=({}, {}), {} obstacles)",
            self.step,
            self.robot.position.x,
            self.robot.position.y,
            self.robot.velocity.x,
            self.robot.velocity.y,
            self.target.position.x,
            self.target.position.y,
            self.obstacles.len()
        )
    }
}

/// A planner's output for one step: the control force `tau` (N) and the step's flags; a
/// differential-drive command `(v, omega)` for a planner that commands one itself.
#[pyclass(name = "Command", module = "potential_fields._core", frozen)]
#[derive(Debug, Clone, Copy)]
pub struct PyCommand {
    #[pyo3(get)]
    tau_x: f64,
    #[pyo3(get)]
    tau_y: f64,
    /// The flag bits (see `Planner.flag_names`).
    #[pyo3(get)]
    flags: u8,
    /// `(v, omega)`, or `None` when the world's adapter is to turn `tau` into one.
    #[pyo3(get)]
    twist: Option<(f64, f64)>,
    names: &'static [FlagName],
}

impl PyCommand {
    fn of(c: world::Command, names: &'static [FlagName]) -> Self {
        PyCommand { tau_x: c.tau.x, tau_y: c.tau.y, flags: c.flags.0, twist: c.twist.map(|t| (t.v, t.omega)), names }
    }
}

#[pymethods]
impl PyCommand {
    /// `(tau_x, tau_y)`, N.
    #[getter]
    fn tau(&self) -> (f64, f64) {
        (self.tau_x, self.tau_y)
    }

    /// The names of the flags set this step (`["escape"]`).
    #[getter]
    fn flag_names(&self) -> Vec<&'static str> {
        self.names.iter().filter(|(f, _)| world::CommandFlags(self.flags).contains(*f)).map(|(_, n)| *n).collect()
    }

    fn __repr__(&self) -> String {
        format!("Command(tau=({}, {}), flags={}, twist={:?})", self.tau_x, self.tau_y, self.flags, self.twist)
    }
}

/// A planner of the registry, to be stepped by the caller: `reset(observation)` at the start of
/// an episode, then `command(observation)` at every step.
#[pyclass(name = "Planner", module = "potential_fields._core", frozen)]
pub struct PyPlanner {
    label: String,
    config: String,
    /// The planner keeps episode state between steps; the lock makes it safe to share the
    /// object between Python threads (one step at a time).
    inner: Mutex<Box<dyn Planner + Send>>,
    names: &'static [FlagName],
}

impl std::fmt::Debug for PyPlanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PyPlanner").field("label", &self.label).finish_non_exhaustive()
    }
}

impl PyPlanner {
    fn planner(&self) -> std::sync::MutexGuard<'_, Box<dyn Planner + Send>> {
        self.inner.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

#[pymethods]
impl PyPlanner {
    #[new]
    #[pyo3(signature = (planner, *, profile = None, guided = false, safe = false, settings = None, scenario = None,
                        **kwargs))]
    fn new(
        planner: &str,
        profile: Option<&str>,
        guided: bool,
        safe: bool,
        settings: Option<&Bound<'_, PyDict>>,
        scenario: Option<&PyScenario>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let label = label(planner, profile, guided, safe)?;
        let extra = self::settings(settings, kwargs)?;
        let b = match scenario {
            Some(s) => harness::registry::resolve_for_scenario(label, &s.inner, &s.source(), &extra, "settings")
                .map_err(|e| to_py(&e, Kind::Settings))?,
            None => blueprint(label, &extra)?,
        };
        let inner = b.build();
        let names = inner.flag_names();
        let config = serde_json::to_string_pretty(&b.config()).expect("a configuration serialises");
        Ok(PyPlanner { label: label.to_string(), config, inner: Mutex::new(inner), names })
    }

    /// Starts an episode at `observation`: clears the planner's state and sizes its buffers.
    fn reset(&self, observation: PyRef<'_, PyObservation>) {
        self.planner().reset(&observation.view());
    }

    /// The command for this step.
    fn command(&self, observation: PyRef<'_, PyObservation>) -> PyCommand {
        PyCommand::of(self.planner().command(&observation.view()), self.names)
    }

    /// Calls `command(observation)` `n` times from Rust and returns the last command: the Rust
    /// step alone, against which `bench/step_overhead.py` measures what a call from Python
    /// adds. The planner's state moves on as in `n` steps on one observation.
    fn _repeat(&self, observation: PyRef<'_, PyObservation>, n: u64) -> Option<PyCommand> {
        let view = observation.view();
        let mut planner = self.planner();
        let mut last = None;
        for _ in 0..n {
            last = Some(std::hint::black_box(planner.command(std::hint::black_box(&view))));
        }
        last.map(|c| PyCommand::of(c, self.names))
    }

    /// The planner's label (`wilschut/corrected+safe`).
    #[getter]
    fn name(&self) -> &str {
        &self.label
    }

    /// The planner's configuration, with every setting applied, as JSON.
    #[getter]
    fn config(&self) -> &str {
        &self.config
    }

    /// `(bit, name)` of every flag the planner sets.
    #[getter]
    fn flag_names(&self) -> Vec<(u8, &'static str)> {
        self.names.iter().map(|(f, n)| (f.0, *n)).collect()
    }

    /// `(kind, x, y, radius)` of every ghost or virtual obstacle the planner holds now.
    fn markers(&self) -> Vec<crate::episode::Marker> {
        let mut out = Vec::new();
        self.planner().markers(&mut |m| out.push(crate::episode::marker(m)));
        out
    }

    fn __repr__(&self) -> String {
        format!("Planner({:?})", self.label)
    }
}
