//! What a benchmark run is asked for, checked before any world is read: the entrants, the
//! settings over them, and the conditions. The `compare` binary and the Python package ask
//! alike; only the names of the options in messages differ ([`ArgStyle`]).

use std::path::PathBuf;

use harness::error::input;
use harness::settings::Settings;

use super::conditions::{Condition, RobotModel, SensingModel};
use super::entrants::{self, Entrant};
use super::protocol::{BodyChoice, ClockChoice, Protocol};

/// How messages name the options: `--robot` on the command line, `robot` in Python.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArgStyle {
    Cli,
    Python,
}

impl ArgStyle {
    /// The name of the option the command line calls `flag` (`--v-max`: `v_max` in Python;
    /// the repeatable flags are plural keywords there: `--condition` is `conditions`).
    #[must_use]
    pub fn name(self, flag: &str) -> String {
        match (self, flag) {
            (ArgStyle::Cli, _) => flag.to_string(),
            (ArgStyle::Python, "--set") => "settings".into(),
            (ArgStyle::Python, "--condition") => "conditions".into(),
            (ArgStyle::Python, "--planner") => "planners".into(),
            (ArgStyle::Python, _) => flag.trim_start_matches("--").replace('-', "_"),
        }
    }
}

/// A benchmark run as asked for.
#[derive(Debug, Clone)]
pub struct Request {
    /// The entrants file.
    pub entrants: PathBuf,
    /// Only these entrants (labels), or every one.
    pub planners: Vec<String>,
    /// Settings over every entrant.
    pub settings: Settings,
    /// Only these of the file's conditions, or every one.
    pub conditions: Vec<String>,
    /// A condition of the caller's own instead (`custom`): robot, sensing, top speed and the
    /// controller's period.
    pub robot: Option<String>,
    pub sensing: Option<String>,
    pub v_max: Option<f64>,
    pub control_period: Option<f64>,
    /// Trials per world for every chosen entrant, over the file's.
    pub trials: Option<u32>,
    /// The clock (`challenge`, `episode`), over the file's.
    pub clock: Option<String>,
    /// The Jackal's body (`footprint`, `disc`), over every condition's.
    pub body: Option<String>,
    pub style: ArgStyle,
}

/// The entrants and conditions of a checked request.
#[derive(Debug, Clone)]
pub struct Plan {
    pub entrants: Vec<Entrant>,
    pub conditions: Vec<Condition>,
    pub protocol: Protocol,
}

impl Request {
    /// Checks everything the request names: the entrants file, the entrants, the settings
    /// (on every chosen entrant) and the conditions.
    pub fn plan(&self) -> anyhow::Result<Plan> {
        let custom = self.custom_condition()?;
        let n = |flag: &str| self.style.name(flag);
        let clock: Option<ClockChoice> =
            self.clock.as_deref().map(str::parse).transpose().map_err(|m| input(format!("{}: {m}", n("--clock"))))?;
        let body: Option<BodyChoice> =
            self.body.as_deref().map(str::parse).transpose().map_err(|m| input(format!("{}: {m}", n("--body"))))?;
        if self.trials == Some(0) {
            return Err(input(format!("{}: must be at least 1", n("--trials"))));
        }
        let (all, conditions, mut protocol) = entrants::load_with_conditions(&self.entrants)?;
        let mut conditions = match custom {
            Some(c) => vec![c],
            None => self.chosen_conditions(conditions)?,
        };
        if let Some(clock) = clock {
            protocol.clock = clock;
        }
        protocol.trials_override = self.trials;
        if let Some(body) = body {
            conditions.iter_mut().for_each(|c| c.body = body);
        }
        let set = self.style.name("--set");
        let mut chosen = entrants::select(all, &self.planners)?;
        for e in &mut chosen {
            e.settings.extend(&self.settings);
            e.blueprint().map_err(|err| input(format!("{set}: {err:#}")))?;
        }
        // A condition runs only the entrants it names; a run where none of them is chosen
        // would write nothing.
        if conditions.iter().all(|c| c.chosen(&chosen).next().is_none()) {
            let names: Vec<&str> = conditions.iter().map(|c| c.name.as_str()).collect();
            return Err(input(format!(
                "{}: no chosen entrant runs under {} (a condition runs the entrants it names; {}, {}, {} and {} run any)",
                self.style.name("--planner"),
                names.join(", "),
                self.style.name("--robot"),
                self.style.name("--sensing"),
                self.style.name("--v-max"),
                self.style.name("--control-period"),
            )));
        }
        Ok(Plan { entrants: chosen, conditions, protocol })
    }

    /// The condition that `robot`, `sensing`, `v_max` and `control_period` describe, if any.
    fn custom_condition(&self) -> anyhow::Result<Option<Condition>> {
        if self.robot.is_none() && self.sensing.is_none() && self.v_max.is_none() && self.control_period.is_none() {
            return Ok(None);
        }
        let n = |flag: &str| self.style.name(flag);
        if !self.conditions.is_empty() {
            let (c, r, s, v, p) = (n("--condition"), n("--robot"), n("--sensing"), n("--v-max"), n("--control-period"));
            return Err(input(format!("{c}: cannot be combined with {r}, {s}, {v} or {p}")));
        }
        let robot: RobotModel = self
            .robot
            .as_deref()
            .unwrap_or("holonomic")
            .parse()
            .map_err(|m| input(format!("{}: {m}", n("--robot"))))?;
        let sensing: SensingModel = self
            .sensing
            .as_deref()
            .unwrap_or("exact")
            .parse()
            .map_err(|m| input(format!("{}: {m}", n("--sensing"))))?;
        if let Some(v) = self.v_max.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(input(format!("{}: must be a positive number of m/s, got {v}", n("--v-max"))));
        }
        if let Some(p) = self.control_period {
            super::conditions::check_control_period(p).map_err(|m| {
                input(format!("{}: {}", n("--control-period"), m.trim_start_matches("control_period: ")))
            })?;
        }
        let mut c = Condition::ideal();
        c.robot = robot;
        c.sensing = sensing;
        c.v_max = self.v_max;
        c.control_period = self.control_period;
        // Written straight into the output folder, like the ideal condition.
        c.name = "custom".into();
        Ok(Some(c))
    }

    /// The conditions of the file to run: all, or those named.
    fn chosen_conditions(&self, file: Vec<Condition>) -> anyhow::Result<Vec<Condition>> {
        if self.conditions.is_empty() {
            return Ok(file);
        }
        self.conditions
            .iter()
            .map(|n| {
                file.iter().find(|c| c.name == *n).cloned().ok_or_else(|| {
                    let names: Vec<&str> = file.iter().map(|c| c.name.as_str()).collect();
                    let flag = self.style.name("--condition");
                    input(format!("{flag}: no condition is called {n:?} ({})", names.join(", ")))
                })
            })
            .collect()
    }
}
