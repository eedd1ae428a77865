//! `Env` and `VecEnv`: the learning environments of `studies::gym`, for the Python package's
//! `potential_fields.gym` (Gymnasium's `Env` and `VectorEnv` round them). A vector's step
//! runs on rayon's threads with the GIL released, writing straight into numpy's arrays.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, PoisonError};

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use studies::gym::{self, Benchmark, Choice, EnvSpec, Options, Reward, Step, WorldChoice};

use crate::episode::to_json;
use crate::stepping::PyObservation;
use crate::{to_py, Kind};

fn bad(message: String) -> PyErr {
    to_py(&harness::error::input(message), Kind::Input)
}

/// The keywords an environment takes besides its benchmark and root.
const KEYWORDS: &[&str] = &[
    "worlds",
    "worlds_file",
    "paths_file",
    "entrants",
    "condition",
    "robot",
    "sensing",
    "v_max",
    "control_period",
    "clock",
    "body",
    "vary",
    "reward",
    "action",
    "nearest",
    "fields",
];

/// One keyword's value, or a message naming it and what it takes.
fn value<'py, T: FromPyObjectOwned<'py>>(key: &str, v: &Bound<'py, PyAny>, what: &str) -> PyResult<T> {
    v.extract::<T>().map_err(|_| {
        bad(format!("{key}: must be {what}, got {}", v.repr().map_or_else(|_| "?".into(), |r| r.to_string())))
    })
}

/// The keywords of an environment as [`Options`], then its spec; a keyword given as `None`
/// is not given.
fn options(benchmark: &str, root: PathBuf, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<EnvSpec> {
    let benchmark: Benchmark = benchmark.parse().map_err(bad)?;
    let mut o = Options::new(benchmark, root);
    for (k, v) in kwargs.into_iter().flat_map(|d| d.iter()) {
        let key: String = k.extract()?;
        if v.is_none() && KEYWORDS.contains(&key.as_str()) {
            continue;
        }
        let text = "a string";
        match key.as_str() {
            "worlds" => {
                o.worlds = match v.extract::<String>() {
                    Ok(s) => s.parse().map_err(bad)?,
                    Err(_) => WorldChoice::Ids(value(
                        &key,
                        &v,
                        "\"tuning\", \"validation\", \"all\" or a list of world numbers",
                    )?),
                }
            }
            "worlds_file" => o.worlds_file = Some(value(&key, &v, "a path")?),
            "paths_file" => o.paths_file = Some(value(&key, &v, "a path")?),
            "entrants" => o.entrants = Some(value(&key, &v, "a path")?),
            "condition" => o.condition = Some(value(&key, &v, text)?),
            "robot" => o.robot = Some(value(&key, &v, text)?),
            "sensing" => o.sensing = Some(value(&key, &v, text)?),
            "v_max" => o.v_max = Some(value(&key, &v, "a number")?),
            "control_period" => o.control_period = Some(value(&key, &v, "a number")?),
            "clock" => o.clock = Some(value(&key, &v, text)?),
            "body" => o.body = Some(value(&key, &v, text)?),
            "vary" => o.vary = value(&key, &v, "True or False")?,
            "action" => o.action = Some(value(&key, &v, text)?),
            "frame" => o.frame = Some(value(&key, &v, text)?),
            "nearest" => o.nearest = value(&key, &v, "a whole number")?,
            "reward" => {
                let json = to_json(&v, "reward")?;
                o.reward = serde_json::from_value::<Reward>(json).map_err(|e| bad(format!("reward: {e}")))?;
            }
            "fields" => o.fields = Some(to_json(&v, "fields")?),
            _ => return Err(bad(format!("{key}: not a keyword of the environments ({})", KEYWORDS.join(", ")))),
        }
    }
    o.spec().map_err(|e| to_py(&e, Kind::Input))
}

/// What an environment tells Python about its spaces: the observation's `(name, shape)`
/// parts in row order, the action's low and high bounds, and the lidar's longest range.
type Description = (Vec<(&'static str, Vec<usize>)>, [f64; 2], [f64; 2], f64);

fn describe(spec: &EnvSpec) -> Description {
    let (low, high) = spec.action_bounds();
    (spec.layout().parts(), low, high, world::sensing::LidarSensing::default().sensor.range_max)
}

fn world_ids(spec: &EnvSpec) -> Option<Vec<u32>> {
    match &spec.worlds {
        gym::Worlds::Set(w) => Some(w.iter().map(|w| w.id).collect()),
        gym::Worlds::Random(_) => None,
    }
}

/// One step's report as Gymnasium's `info`.
fn info<'py>(py: Python<'py>, s: &Step) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("world", s.world)?;
    d.set_item("trial", s.trial)?;
    d.set_item("status", s.status.as_str())?;
    d.set_item("distance", s.distance)?;
    d.set_item("elapsed", s.elapsed)?;
    d.set_item("progress", s.progress)?;
    d.set_item("duration", s.duration)?;
    d.set_item("time", s.time)?;
    Ok(d)
}

/// One environment: `reset(seed, world, trial)`, `step(action)`.
#[pyclass(name = "Env", module = "potential_fields._core", frozen)]
pub struct PyEnv {
    inner: Mutex<gym::Env>,
}

impl std::fmt::Debug for PyEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PyEnv").finish_non_exhaustive()
    }
}

impl PyEnv {
    fn env(&self) -> MutexGuard<'_, gym::Env> {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

#[pymethods]
impl PyEnv {
    /// `benchmark` (`barn`, `dynabarn`, `random_fields`) in the checkout at `root`, with the
    /// keywords of `potential_fields.gym`.
    #[new]
    #[pyo3(signature = (benchmark, *, root, **kwargs))]
    fn new(benchmark: &str, root: PathBuf, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let spec = options(benchmark, root, kwargs)?;
        Ok(PyEnv { inner: Mutex::new(gym::Env::new(std::sync::Arc::new(spec))) })
    }

    /// `(parts, action_low, action_high, range_max)`: the observation's `(name, shape)`
    /// parts in row order, the action's bounds, and the lidar's longest range.
    fn describe(&self) -> Description {
        describe(self.env().spec())
    }

    /// The numbers of the worlds it draws from (`None`: a random family).
    #[getter]
    fn world_ids(&self) -> Option<Vec<u32>> {
        world_ids(self.env().spec())
    }

    /// Starts an episode: `(row, info)`.
    #[pyo3(signature = (seed = None, world = None, trial = None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
        world: Option<u32>,
        trial: Option<u32>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let mut env = self.env();
        let mut row = vec![0.0f32; env.layout().len()];
        let step = env.reset(seed, Choice { world, trial }, &mut row).map_err(|e| to_py(&e, Kind::Input))?;
        Ok((PyArray1::from_vec(py, row), info(py, &step)?))
    }

    /// Holds `action` for a control period: `(row, reward, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)] // Gymnasium's five-tuple
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>)> {
        let a = action.as_slice().map_err(|_| PyValueError::new_err("action: expected a contiguous float64 array"))?;
        let [x, y] = <[f64; 2]>::try_from(a)
            .map_err(|_| PyValueError::new_err(format!("action: expected 2 numbers, got {}", a.len())))?;
        let mut env = self.env();
        if env.simulator().is_none() {
            return Err(pyo3::exceptions::PyRuntimeError::new_err("step: call reset() first"));
        }
        let mut row = vec![0.0f32; env.layout().len()];
        let s = env.step([x, y], &mut row);
        Ok((PyArray1::from_vec(py, row), s.reward, s.terminated, s.truncated, info(py, &s)?))
    }

    /// What a planner would be given now, as an `Observation` (`None` before a reset).
    fn observation(&self) -> Option<PyObservation> {
        self.env().observation().map(|o| PyObservation::from_view(&o))
    }

    /// The robot's true position and heading now, and the episode's steps of the simulator.
    fn state(&self) -> Option<((f64, f64), f64, u64)> {
        let env = self.env();
        env.simulator().map(|s| ((s.robot().position.x, s.robot().position.y), s.robot().heading, s.steps()))
    }
}

/// `num_envs` environments stepped together on rayon's threads.
#[pyclass(name = "VecEnv", module = "potential_fields._core", frozen)]
pub struct PyVecEnv {
    inner: Mutex<VecState>,
}

#[derive(Debug)]
struct VecState {
    vec: gym::VecEnv,
    steps: Vec<Step>,
    actions: Vec<[f64; 2]>,
}

impl std::fmt::Debug for PyVecEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PyVecEnv").finish_non_exhaustive()
    }
}

impl PyVecEnv {
    fn state(&self) -> MutexGuard<'_, VecState> {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The vector's reports as Gymnasium's `info`: one array per key.
fn infos<'py>(py: Python<'py>, steps: &[Step]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&Step) -> f64| PyArray1::from_iter(py, steps.iter().map(f));
    d.set_item("world", PyArray1::from_iter(py, steps.iter().map(|s| s.world)))?;
    d.set_item("trial", PyArray1::from_iter(py, steps.iter().map(|s| s.trial)))?;
    d.set_item("status", PyArray1::from_iter(py, steps.iter().map(|s| s.status.code())))?;
    d.set_item("distance", col(|s| s.distance))?;
    d.set_item("elapsed", col(|s| s.elapsed))?;
    d.set_item("progress", col(|s| s.progress))?;
    d.set_item("duration", col(|s| s.duration))?;
    d.set_item("time", col(|s| s.time.unwrap_or(f64::NAN)))?;
    Ok(d)
}

type VecStep<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyDict>,
);

#[pymethods]
impl PyVecEnv {
    /// `num_envs` environments of `benchmark` on `threads` threads (default every core).
    #[new]
    #[pyo3(signature = (benchmark, *, root, num_envs, threads = None, **kwargs))]
    fn new(
        benchmark: &str,
        root: PathBuf,
        num_envs: usize,
        threads: Option<usize>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let spec = options(benchmark, root, kwargs)?;
        let vec = gym::VecEnv::new(spec, num_envs, threads).map_err(|e| to_py(&e, Kind::Input))?;
        let steps = vec![Step::default(); num_envs];
        Ok(PyVecEnv { inner: Mutex::new(VecState { vec, steps, actions: vec![[0.0; 2]; num_envs] }) })
    }

    fn describe(&self) -> Description {
        describe(self.state().vec.envs()[0].spec())
    }

    #[getter]
    fn world_ids(&self) -> Option<Vec<u32>> {
        world_ids(self.state().vec.envs()[0].spec())
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.state().vec.len()
    }

    /// Resets every environment (`i` with `seed + i`): `(rows, info)`.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>)> {
        let mut guard = self.state();
        let VecState { vec, steps, .. } = &mut *guard;
        let obs = PyArray2::<f32>::zeros(py, [vec.len(), vec.width()], false);
        {
            let mut rw = obs.readwrite();
            let rows = rw.as_slice_mut().expect("a new array is contiguous");
            py.detach(|| vec.reset(seed, rows, steps)).map_err(|e| to_py(&e, Kind::Input))?;
        }
        Ok((obs, infos(py, steps)?))
    }

    /// Steps every environment with its row of `actions` (shape `(num_envs, 2)`), resetting
    /// each whose episode ended on the step before: `(rows, rewards, terminated, truncated,
    /// info)`.
    fn step<'py>(&self, py: Python<'py>, actions: PyReadonlyArray2<'py, f64>) -> PyResult<VecStep<'py>> {
        let mut guard = self.state();
        let VecState { vec, steps, actions: held } = &mut *guard;
        let shape = actions.shape();
        if shape != [vec.len(), 2] {
            return Err(PyValueError::new_err(format!("actions: expected shape ({}, 2), got {:?}", vec.len(), shape)));
        }
        let view = actions.as_array();
        for (slot, row) in held.iter_mut().zip(view.rows()) {
            *slot = [row[0], row[1]];
        }
        let obs = PyArray2::<f32>::zeros(py, [vec.len(), vec.width()], false);
        {
            let mut rw = obs.readwrite();
            let rows = rw.as_slice_mut().expect("a new array is contiguous");
            py.detach(|| vec.step(held, rows, steps)).map_err(|e| to_py(&e, Kind::Input))?;
        }
        let rewards = PyArray1::from_iter(py, steps.iter().map(|s| s.reward));
        let terminated = PyArray1::from_iter(py, steps.iter().map(|s| s.terminated));
        let truncated = PyArray1::from_iter(py, steps.iter().map(|s| s.truncated));
        Ok((obs, rewards, terminated, truncated, infos(py, steps)?))
    }
}
