//! The appendix-style scenario format of `shared/golden/scenarios`.
//!
//! These files hold the parameter arrays of the report's `Algorithm()` (appendix A.6) as plain
//! numbers, so that anyone holding the report's arrays can run them:
//!
//! | key | layout |
//! |---|---|
//! | `Reality` | `[dt, step0]` |
//! | `Field` | `[L, B, R, U]` |
//! | `Target` | `[x, y, vx, vy]` |
//! | `Robot` | `[x, y, vx, vy, a_app, D_moved, NX, NY, v_max, a_max, mass]` |
//! | `Constants` | `[m, n, k, alpha_p, alpha_v, eta, rho_R, rho_0, a_max]` |
//! | `Obstacles` | rows `[x, y, vx, vy, radius, penalty]` |
//! | `MaxSteps`, `StopTol` | step limit (150) and completion tolerance (0.1) |
//! | `EscapeBase`, `EscapeFlipAsPrinted`, `UseHessian` | the oracle's knobs |
//!
//! Missing arrays take the printed defaults, as the oracle's `run_scenario.m` does. The robot
//! becomes a point (radius 0) with the printed `M = inv(eye(2))` (the identity, whatever the
//! mass), `N = 0` and `τ0 = mass · a_max` as `Movement` computes it. `Constants` and the knobs
//! become settings for the `wilschut` planner.

use serde::Deserialize;

use super::{Scenario, ScenarioError};
use crate::field::Field;
use crate::math::Real;
use crate::obstacle::{ObstacleSpec, TargetSpec};
use crate::robot::RobotSpec;
use serde_json::{json, Map, Value};

/// Keys that only the appendix format has.
const MARKERS: [&str; 5] = ["Reality", "Constants", "Obstacles", "Robot", "Target"];

/// Whether a parsed top-level object is in the appendix format.
pub(crate) fn looks_like(keys: &serde_json::Map<String, serde_json::Value>) -> bool {
    MARKERS.iter().any(|k| keys.contains_key(*k))
}

/// The names the `wilschut` planner gives to the entries of `Constants`, in order.
pub const CONSTANT_KEYS: [&str; 9] = ["m", "n", "k", "alpha_p", "alpha_v", "eta", "rho_r", "rho_0", "a_max"];

/// A scenario file as `run_scenario.m` reads it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)] // the fields are the report's array names (`Robot`, `Obstacles`), as the files spell them
pub struct AppendixScenario {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub source: String,
    #[serde(default = "d_reality")]
    pub Reality: [Real; 2],
    #[serde(default = "d_field")]
    pub Field: [Real; 4],
    #[serde(default = "d_target")]
    pub Target: [Real; 4],
    #[serde(default = "d_robot")]
    pub Robot: [Real; 11],
    #[serde(default = "d_constants")]
    pub Constants: [Real; 9],
    /// Only used by expressions in the printed code; the numbers here are already evaluated.
    #[serde(default)]
    pub VO: Option<Real>,
    pub Obstacles: Vec<[Real; 6]>,
    #[serde(default = "d_max_steps")]
    pub MaxSteps: u64,
    #[serde(default = "d_stop_tol")]
    pub StopTol: Real,
    #[serde(default)]
    pub EscapeBase: Option<Real>,
    #[serde(default)]
    pub EscapeFlipAsPrinted: Option<bool>,
    #[serde(default)]
    pub UseHessian: Option<bool>,
}

fn d_reality() -> [Real; 2] {
    [1.0 / 32.0, 0.0]
}
fn d_field() -> [Real; 4] {
    [0.0, 0.0, 5.0, 5.0]
}
fn d_target() -> [Real; 4] {
    [4.0, 4.0, 0.0, 0.0]
}
fn d_robot() -> [Real; 11] {
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 4.0, 5.0, 1.0]
}
fn d_constants() -> [Real; 9] {
    [2.0, 2.0, 2.0, 10.0, 20f64.sqrt(), 1.0, 0.5, 1.0, 5.0]
}
fn d_max_steps() -> u64 {
    150
}
fn d_stop_tol() -> Real {
    0.1
}

impl AppendixScenario {
    /// Converts to the project's format. The step counter `Reality[1]` must be 0.
    pub fn into_scenario(self) -> Result<Scenario, ScenarioError> {
        if self.Reality[1] != 0.0 {
            return Err(ScenarioError::invalid("Reality[1]", "the step counter must start at 0"));
        }
        let [x, y, vx, vy, _a, _dist, _nx, _ny, v_max, a_max, mass] = self.Robot;
        let mut wilschut = Map::new();
        for (key, value) in CONSTANT_KEYS.iter().zip(self.Constants) {
            wilschut.insert((*key).to_string(), json!(value));
        }
        let mut escape = Map::new();
        if let Some(b) = self.EscapeBase {
            escape.insert("weight_base".into(), json!(b));
        }
        if let Some(f) = self.EscapeFlipAsPrinted {
            escape.insert("flip_as_printed".into(), json!(f));
        }
        if !escape.is_empty() {
            wilschut.insert("escape".into(), Value::Object(escape));
        }
        if let Some(h) = self.UseHessian {
            wilschut.insert("hessian".into(), json!(h));
        }
        let mut settings = std::collections::BTreeMap::new();
        settings.insert("wilschut".to_string(), Value::Object(wilschut));
        let [l, b, r, u] = self.Field;
        Ok(Scenario {
            name: if self.name.is_empty() { "appendix".into() } else { self.name },
            description: self.source,
            source: "report appendix A.6 (Algorithm() parameter arrays)".into(),
            field: Field { left: l, bottom: b, right: r, top: u },
            dt: self.Reality[0],
            max_steps: self.MaxSteps,
            time_limit: None,
            completion_tolerance: self.StopTol,
            robot: RobotSpec {
                position: [x, y],
                velocity: [vx, vy],
                radius: 0.0,
                mass,
                // The printed `M = inv(eye(2,2))` is the identity, whatever the mass.
                inertia: Some([[1.0, 0.0], [0.0, 1.0]]),
                body_force: [0.0, 0.0],
                v_max,
                a_max,
                tau0: Some(mass * a_max),
                heading: None,
                drive: crate::robot::Drive::Holonomic,
                control_period: None,
                footprint: None,
            },
            target: TargetSpec {
                position: [self.Target[0], self.Target[1]],
                velocity: [self.Target[2], self.Target[3]],
            },
            obstacles: self
                .Obstacles
                .iter()
                .map(|&[x, y, vx, vy, radius, _penalty]| ObstacleSpec::moving(x, y, vx, vy, radius))
                .collect(),
            sensing: crate::sensing::Sensing::Exact,
            settings,
        })
    }
}
