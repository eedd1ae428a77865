//! Scenarios: everything that defines one episode, stored as JSON.
//!
//! Two formats are read:
//! - the project's own ([`Scenario`], snake-case fields, unknown fields rejected);
//! - the appendix style of `shared/golden/scenarios` (the report's `Reality`, `Field`,
//!   `Target`, `Robot`, `Constants` and `Obstacles` arrays), see [`appendix`].
//!
//! [`Scenario::from_json`] tells them apart by their keys. Parsing is not I/O: callers hand
//! in the text and name the file in their own messages.

pub mod appendix;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::field::Field;
use crate::math::{Real, Vec2};
use crate::obstacle::{ObstacleSpec, TargetSpec};
use crate::robot::RobotSpec;

/// The completion tolerance the report uses (chapter 8: "within 0.1 m").
pub const DEFAULT_COMPLETION_TOLERANCE: Real = 0.1;

/// One episode's set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A short identifier, used in tables.
    pub name: String,
    /// What the scenario is and what the report says happens in it.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Where it comes from (report section, figure, benchmark world).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
    pub field: Field,
    /// Time step, s.
    pub dt: Real,
    /// Step limit.
    pub max_steps: u64,
    /// Optional time limit, s; the episode ends at whichever limit comes first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_limit: Option<Real>,
    /// The episode is reached when the robot is this close to the target, m.
    #[serde(default = "default_tolerance")]
    pub completion_tolerance: Real,
    pub robot: RobotSpec,
    pub target: TargetSpec,
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// What the planner perceives: the true obstacles (the default) or a lidar's scan.
    #[serde(default, skip_serializing_if = "crate::sensing::Sensing::is_exact")]
    pub sensing: crate::sensing::Sensing,
    /// Planner settings that belong to this set-up (for instance `alpha_v = 0` in chapter 8),
    /// by planner id: each a JSON overlay on that planner's configuration, checked when the
    /// planner is built. Command-line settings are applied after these.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub settings: BTreeMap<String, serde_json::Value>,
}

fn default_tolerance() -> Real {
    DEFAULT_COMPLETION_TOLERANCE
}

/// Limits that protect the machine from a scenario that would exhaust it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    pub max_obstacles: usize,
    pub max_steps: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits { max_obstacles: 100_000, max_steps: 10_000_000 }
    }
}

/// Why a scenario could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    #[error("the file is empty")]
    Empty,
    #[error("not valid JSON: {message} (line {line}, column {column})")]
    Syntax { message: String, line: usize, column: usize },
    #[error("field `{path}`: {message} (line {line}, column {column})")]
    Schema { path: String, message: String, line: usize, column: usize },
    #[error("field `{field}`: {problem}")]
    Invalid { field: String, problem: String },
}

impl ScenarioError {
    pub fn invalid(field: impl Into<String>, problem: impl Into<String>) -> Self {
        ScenarioError::Invalid { field: field.into(), problem: problem.into() }
    }

    /// The field the error is about, when there is one.
    #[must_use]
    pub fn field(&self) -> Option<&str> {
        match self {
            ScenarioError::Schema { path, .. } => Some(path),
            ScenarioError::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// Deserialises `text` as `T`, reporting the path of the offending field.
pub(crate) fn parse_json<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, ScenarioError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let parsed: Result<T, _> = serde_path_to_error::deserialize(&mut de);
    match parsed {
        Ok(v) => {
            de.end().map_err(|e| syntax(&e))?;
            Ok(v)
        }
        Err(e) => {
            let path = e.path().to_string();
            let inner = e.into_inner();
            if inner.is_syntax() || inner.is_eof() {
                return Err(syntax(&inner));
            }
            let message = strip_location(&inner.to_string());
            let path = if path == "." { "(top level)".to_string() } else { path };
            Err(ScenarioError::Schema { path, message, line: inner.line(), column: inner.column() })
        }
    }
}

fn syntax(e: &serde_json::Error) -> ScenarioError {
    ScenarioError::Syntax { message: strip_location(&e.to_string()), line: e.line(), column: e.column() }
}

/// serde_json appends " at line L column C"; we report the location in our own words.
fn strip_location(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

impl Scenario {
    /// The report's set-up (section 5 of `equations.md`): 5 m × 5 m field, `dt = 1/32` s,
    /// robot at rest at the origin with the report's limits, target at rest at (4, 4), and
    /// the given obstacles. 1000 steps.
    #[must_use]
    pub fn report(name: &str, obstacles: Vec<ObstacleSpec>) -> Scenario {
        Scenario {
            name: name.to_string(),
            description: String::new(),
            source: String::new(),
            field: Field::REPORT,
            dt: 1.0 / 32.0,
            max_steps: 1000,
            time_limit: None,
            completion_tolerance: DEFAULT_COMPLETION_TOLERANCE,
            robot: RobotSpec {
                position: [0.0, 0.0],
                velocity: [0.0, 0.0],
                radius: 0.0,
                mass: 1.0,
                inertia: None,
                body_force: [0.0, 0.0],
                v_max: 4.0,
                a_max: 5.0,
                tau0: None,
                heading: None,
                drive: crate::robot::Drive::Holonomic,
                control_period: None,
                footprint: None,
            },
            target: TargetSpec { position: [4.0, 4.0], velocity: [0.0, 0.0] },
            obstacles,
            sensing: crate::sensing::Sensing::Exact,
            settings: BTreeMap::new(),
        }
    }

    /// Reads either format from JSON text and validates it with the default [`Limits`].
    pub fn from_json(text: &str) -> Result<Scenario, ScenarioError> {
        Self::from_json_with(text, &Limits::default())
    }

    /// Reads either format and validates it against `limits`.
    pub fn from_json_with(text: &str, limits: &Limits) -> Result<Scenario, ScenarioError> {
        if text.trim().is_empty() {
            return Err(ScenarioError::Empty);
        }
        // The project's format read straight into the typed scenario, as nearly every file is:
        // one pass, no map of the keys, no path tracking. Anything else (the appendix format, or
        // a file with a mistake) takes the slow path below, which names the offending field.
        if let Ok(scenario) = serde_json::from_str::<Scenario>(text) {
            scenario.validate_with(limits)?;
            return Ok(scenario);
        }
        let keys: serde_json::Map<String, serde_json::Value> = match serde_json::from_str(text) {
            Ok(map) => map,
            Err(e) if e.is_data() => {
                return Err(ScenarioError::Schema {
                    path: "(top level)".into(),
                    message: "expected a JSON object".into(),
                    line: e.line(),
                    column: e.column(),
                })
            }
            Err(e) => return Err(syntax(&e)),
        };
        let scenario = if appendix::looks_like(&keys) {
            parse_json::<appendix::AppendixScenario>(text)?.into_scenario()?
        } else {
            parse_json::<Scenario>(text)?
        };
        scenario.validate_with(limits)?;
        Ok(scenario)
    }

    /// The scenario as pretty JSON in the project's own format, with arrays of numbers kept
    /// on one line (`"position": [0.0, 0.0]`).
    #[must_use]
    pub fn to_json_pretty(&self) -> String {
        let pretty = serde_json::to_string_pretty(self).expect("a scenario always serialises");
        let mut s = compact_number_arrays(&pretty);
        s.push('\n');
        s
    }

    /// Number of steps the episode may take: `max_steps`, or fewer if `time_limit` says so.
    #[must_use]
    pub fn step_limit(&self) -> u64 {
        match self.time_limit {
            Some(t) => self.max_steps.min((t / self.dt + 1e-9).floor() as u64),
            None => self.max_steps,
        }
    }

    /// Simulator steps per planner step: `robot.control_period / dt` (1 without a period).
    #[must_use]
    pub fn control_steps(&self) -> u64 {
        self.robot.control_period.map_or(1, |p| steps_in_period(p, self.dt).unwrap_or(1))
    }

    /// Checks every field with the default [`Limits`].
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.validate_with(&Limits::default())
    }

    /// Checks every field; the error names the first offending one.
    pub fn validate_with(&self, limits: &Limits) -> Result<(), ScenarioError> {
        use ScenarioError as E;
        if self.name.trim().is_empty() {
            return Err(E::invalid("name", "must not be empty"));
        }
        positive("dt", self.dt)?;
        if self.max_steps == 0 {
            return Err(E::invalid("max_steps", "must be at least 1"));
        }
        if self.max_steps > limits.max_steps {
            return Err(E::invalid(
                "max_steps",
                format!("{} exceeds the limit of {} steps", self.max_steps, limits.max_steps),
            ));
        }
        if let Some(t) = self.time_limit {
            positive("time_limit", t)?;
            if t < self.dt {
                return Err(E::invalid(
                    "time_limit",
                    format!("{t} s is shorter than one step (dt = {} s): the episode could not take a step", self.dt),
                ));
            }
        }
        positive("completion_tolerance", self.completion_tolerance)?;

        let f = &self.field;
        for (name, x) in
            [("field.left", f.left), ("field.bottom", f.bottom), ("field.right", f.right), ("field.top", f.top)]
        {
            finite(name, x)?;
        }
        if f.right <= f.left {
            return Err(E::invalid(
                "field.right",
                format!("must exceed field.left ({} <= {}): the field has no area", f.right, f.left),
            ));
        }
        if f.top <= f.bottom {
            return Err(E::invalid(
                "field.top",
                format!("must exceed field.bottom ({} <= {}): the field has no area", f.top, f.bottom),
            ));
        }

        let r = &self.robot;
        finite2("robot.position", r.position)?;
        finite2("robot.velocity", r.velocity)?;
        non_negative("robot.radius", r.radius)?;
        positive("robot.mass", r.mass)?;
        if let Some(m) = r.inertia {
            for (i, row) in m.iter().enumerate().filter(|(_, row)| !row.iter().all(|x| x.is_finite())) {
                finite2(&format!("robot.inertia[{i}]"), *row)?;
            }
            let sym = (m[0][1] - m[1][0]).abs() <= 1e-12 * (m[0][1].abs() + m[1][0].abs() + 1.0);
            // Sylvester's criterion: leading minors positive.
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            if !sym || m[0][0] <= 0.0 || det <= 0.0 {
                return Err(E::invalid("robot.inertia", "must be symmetric positive definite"));
            }
        }
        finite2("robot.body_force", r.body_force)?;
        positive("robot.v_max", r.v_max)?;
        positive("robot.a_max", r.a_max)?;
        if let Some(t) = r.tau0 {
            positive("robot.tau0", t)?;
        }
        validate_drive(r)?;
        validate_control_period(r, self.dt)?;
        self.sensing.validate().map_err(|e| E::invalid(format!("sensing.{}", e.field), e.problem))?;
        let start = Vec2::from(r.position);
        let speed = Vec2::from(r.velocity).norm();
        if speed > r.v_max * (1.0 + 1e-12) {
            return Err(E::invalid("robot.velocity", format!("start speed {speed} exceeds v_max {}", r.v_max)));
        }

        finite2("target.position", self.target.position)?;
        finite2("target.velocity", self.target.velocity)?;
        let target = Vec2::from(self.target.position);

        if self.obstacles.len() > limits.max_obstacles {
            return Err(E::invalid(
                "obstacles",
                format!("{} obstacles exceed the limit of {}", self.obstacles.len(), limits.max_obstacles),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            // The field's name is only formatted for an error: sweeps validate every scenario.
            let at = |what: &str| format!("obstacles[{i}].{what}");
            if !o.centre.iter().all(|c| c.is_finite()) {
                finite2(&at("centre"), o.centre)?;
            }
            if !(o.radius.is_finite() && o.radius > 0.0) {
                positive(&at("radius"), o.radius)?;
            }
            o.check_motion().map_err(|why| E::invalid(at("motion"), why))?;
        }

        if !f.contains(start) {
            return Err(E::invalid("robot.position", format!("({}, {}) lies outside the field", start.x, start.y)));
        }
        if !f.contains(target) {
            return Err(E::invalid("target.position", format!("({}, {}) lies outside the field", target.x, target.y)));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let c = Vec2::from(o.centre);
            let reach = o.radius + r.radius;
            if (start - c).norm() < reach {
                return Err(E::invalid(
                    "robot.position",
                    format!("the robot starts inside obstacles[{i}] (centre ({}, {}), radius {})", c.x, c.y, o.radius),
                ));
            }
            if (target - c).norm() < reach {
                return Err(E::invalid(
                    "target.position",
                    format!("the target lies inside obstacles[{i}] (centre ({}, {}), radius {})", c.x, c.y, o.radius),
                ));
            }
        }
        if (start - target).norm() <= self.completion_tolerance {
            return Err(E::invalid(
                "target.position",
                "lies within the completion tolerance of the start: the episode would be over before it began",
            ));
        }
        Ok(())
    }
}

/// Puts every array that holds only numbers (or arrays of numbers) on one line.
fn compact_number_arrays(pretty: &str) -> String {
    let bytes = pretty.as_bytes();
    let mut out = String::with_capacity(pretty.len());
    // Copies text through in slices, so that multi-byte characters pass unchanged.
    let mut copied = 0;
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'[' {
            if let Some(end) = number_array_end(bytes, i) {
                out.push_str(&pretty[copied..i]);
                let inner: String = pretty[i..=end].split_whitespace().collect::<Vec<_>>().join(" ");
                out.push_str(&inner.replace("[ ", "[").replace(" ]", "]"));
                i = end + 1;
                copied = i;
                continue;
            }
        }
        i += 1;
    }
    out.push_str(&pretty[copied..]);
    out
}

/// The index of the `]` closing the array that opens at `start`, if it holds only numbers
/// and nested arrays of numbers.
fn number_array_end(bytes: &[u8], start: usize) -> Option<usize> {
    let mut depth = 0usize;
    for (k, &b) in bytes.iter().enumerate().skip(start) {
        match b {
            b'[' => depth += 1,
            b']' => {
                depth -= 1;
                if depth == 0 {
                    return Some(k);
                }
            }
            b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E' | b',' | b' ' | b'\n' => {}
            _ => return None,
        }
    }
    None
}

/// The whole number of steps of `dt` that `period` spans (a `robot.control_period`), or why
/// it spans none.
pub fn steps_in_period(period: Real, dt: Real) -> Result<u64, String> {
    let steps = (period / dt).round();
    // A period read from decimal text (0.0625 for 1/16) is a whole number of steps within
    // rounding, not exactly.
    if !(steps >= 1.0 && (period / dt - steps).abs() <= 1e-6 && steps <= 1e6) {
        return Err(format!(
            "must be a whole number of steps (dt = {dt} s) from 1 to 10^6, got {period} s ({} steps)",
            period / dt
        ));
    }
    Ok(steps as u64)
}

fn validate_control_period(r: &RobotSpec, dt: Real) -> Result<(), ScenarioError> {
    if let Some(period) = r.control_period {
        positive("robot.control_period", period)?;
        steps_in_period(period, dt).map_err(|why| ScenarioError::invalid("robot.control_period", why))?;
    }
    Ok(())
}

/// The start heading and the differential drive's limits.
fn validate_drive(r: &RobotSpec) -> Result<(), ScenarioError> {
    if let Some(h) = r.heading {
        finite("robot.heading", h)?;
    }
    if let Some(f) = &r.footprint {
        f.check().map_err(|why| match why.split_once(": ") {
            Some((field, why)) => ScenarioError::invalid(format!("robot.footprint.{field}"), why),
            None => ScenarioError::invalid("robot.footprint", why),
        })?;
    }
    if let crate::robot::Drive::Differential(d) = &r.drive {
        positive("robot.drive.differential.omega_max", d.omega_max)?;
        positive("robot.drive.differential.alpha_max", d.alpha_max)?;
        positive("robot.drive.differential.look_ahead", d.look_ahead)?;
        let t = d.turn_in_place;
        if !(t > 0.0 && t <= std::f64::consts::PI) {
            return Err(ScenarioError::invalid(
                "robot.drive.differential.turn_in_place",
                format!("must lie in (0, π] rad, got {t}"),
            ));
        }
    }
    Ok(())
}

fn finite(field: &str, x: Real) -> Result<(), ScenarioError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ScenarioError::invalid(field, format!("must be finite, got {x}")))
    }
}

fn finite2(field: &str, v: [Real; 2]) -> Result<(), ScenarioError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(ScenarioError::invalid(field, format!("must be finite, got [{}, {}]", v[0], v[1])))
    }
}

fn positive(field: &str, x: Real) -> Result<(), ScenarioError> {
    finite(field, x)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::invalid(field, format!("must be positive, got {x}")))
    }
}

fn non_negative(field: &str, x: Real) -> Result<(), ScenarioError> {
    finite(field, x)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::invalid(field, format!("must be zero or positive, got {x}")))
    }
}
