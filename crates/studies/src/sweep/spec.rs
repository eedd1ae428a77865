//! The sweep file.

use std::path::PathBuf;

use harness::random_fields::RandomFields;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use world::{Scenario, Vec2};

/// A sweep file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    pub name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    pub scenarios: Vec<ScenarioSource>,
    /// Planner labels (`mouton`, `wilschut/as-printed`; `wilschut` alone: corrected).
    pub planners: Vec<String>,
    /// Settings for every cell, keyed `planner.path` or bare (for every planner).
    #[serde(default = "crate::spec::no_settings")]
    pub settings: Value,
    #[serde(default)]
    pub axes: Vec<AxisSpec>,
    /// Overrides every scenario's step limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u64>,
    /// End an episode at the first contact (default true).
    #[serde(default = "yes")]
    pub stop_on_collision: bool,
}

fn yes() -> bool {
    true
}

/// Where scenarios come from.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum ScenarioSource {
    /// A scenario file, relative to the sweep file.
    File(PathBuf),
    /// Every file matching a pattern, relative to the sweep file, in sorted order.
    Glob(String),
    /// Seeded random obstacle fields on the report's set-up.
    Random(RandomFields),
}

/// One parameter axis: a key and its values.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// A planner setting (`wilschut.alpha_v`, `mouton.critical_angle`, or bare), or a
    /// scenario parameter `scenario.NAME` ([`ScenarioParameter`]).
    pub key: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<Value>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<RangeSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomSpec>,
}

/// `from`, `from + step`, ... up to `to` inclusive.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    pub from: f64,
    pub to: f64,
    pub step: f64,
}

/// `count` values drawn uniformly from `[low, high)` with `seed`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomSpec {
    pub count: u32,
    pub low: f64,
    pub high: f64,
    pub seed: u64,
}

/// A scenario parameter a sweep axis can vary (`scenario.v_max`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScenarioParameter {
    /// The time step, s.
    Dt,
    /// The robot's speed limit, m/s.
    VMax,
    /// The robot's acceleration limit, m/s² (and `τ0 = M · a_max` with it).
    AMax,
    /// Every obstacle moved sideways off the start-target line, to the right of the direction
    /// of travel for positive offsets, m.
    ObstacleOffset,
    /// Every obstacle's radius, m.
    ObstacleRadius,
    CompletionTolerance,
    MaxSteps,
}

impl ScenarioParameter {
    /// Reads the name after `scenario.`; the error lists the names known.
    pub fn parse(name: &str) -> Result<ScenarioParameter, String> {
        serde_json::from_value(Value::String(name.to_string())).map_err(|e| e.to_string())
    }

    /// Sets the parameter to `x`.
    pub fn apply(self, s: &mut Scenario, x: f64) {
        match self {
            ScenarioParameter::Dt => s.dt = x,
            ScenarioParameter::VMax => s.robot.v_max = x,
            ScenarioParameter::AMax => {
                s.robot.a_max = x;
                s.robot.tau0 = Some(s.robot.mass * x);
            }
            ScenarioParameter::ObstacleOffset => {
                let start = Vec2::from(s.robot.position);
                let dir =
                    (Vec2::from(s.target.position) - start).try_normalize(0.0).unwrap_or_else(|| Vec2::new(1.0, 0.0));
                let side = Vec2::new(dir.y, -dir.x);
                for o in &mut s.obstacles {
                    o.centre = [o.centre[0] + x * side.x, o.centre[1] + x * side.y];
                }
            }
            ScenarioParameter::ObstacleRadius => s.obstacles.iter_mut().for_each(|o| o.radius = x),
            ScenarioParameter::CompletionTolerance => s.completion_tolerance = x,
            ScenarioParameter::MaxSteps => s.max_steps = x.max(0.0) as u64,
        }
    }
}
