//! An environment as its user asks for it (Gymnasium's keywords), checked and made into an
//! [`EnvSpec`]: the benchmark's files, its split, a condition of its entrants file or one of
//! the caller's own, the clock, the trials, the reward.

use std::path::PathBuf;

use harness::error::input;
use harness::random_fields::RandomFields;

use super::{ActionKind, EnvSpec, Reward, Worlds};
use crate::benchmarks::plan::{ArgStyle, Request};
use crate::benchmarks::{self, BenchmarkRobot, Condition, RobotModel, SensingModel};

/// Which environment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Benchmark {
    Barn,
    DynaBarn,
    RandomFields,
}

impl std::str::FromStr for Benchmark {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "barn" => Ok(Benchmark::Barn),
            "dynabarn" => Ok(Benchmark::DynaBarn),
            "random_fields" | "random-fields" => Ok(Benchmark::RandomFields),
            _ => Err(format!("benchmark: no environment is called {s:?} (barn, dynabarn, random_fields)")),
        }
    }
}

/// Which of a benchmark's worlds an environment draws from.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum WorldChoice {
    /// The worlds constants are chosen on (the entrants file's split): the default, so that
    /// what a learner is trained on is not what judges it.
    #[default]
    Tuning,
    /// The worlds that judge.
    Validation,
    All,
    Ids(Vec<u32>),
}

impl std::str::FromStr for WorldChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "tuning" | "train" => Ok(WorldChoice::Tuning),
            "validation" => Ok(WorldChoice::Validation),
            "all" => Ok(WorldChoice::All),
            _ => Err(format!("worlds: {s:?} is not a part (tuning, validation, all) nor a list of world numbers")),
        }
    }
}

/// The keywords of an environment.
#[derive(Debug, Clone)]
pub struct Options {
    pub benchmark: Benchmark,
    /// The checkout whose files are the defaults (`reference/benchmarks`, `bench-scenarios`).
    pub root: PathBuf,
    /// BARN's cylinders or DynaBARN's keyframes; BARN's optimal paths; the entrants file.
    pub worlds_file: Option<PathBuf>,
    pub paths_file: Option<PathBuf>,
    pub entrants: Option<PathBuf>,
    pub worlds: WorldChoice,
    /// A condition of the entrants file, by name (default `ideal`) ...
    pub condition: Option<String>,
    /// ... or one of the caller's own.
    pub robot: Option<String>,
    pub sensing: Option<String>,
    pub v_max: Option<f64>,
    pub control_period: Option<f64>,
    pub clock: Option<String>,
    pub body: Option<String>,
    pub vary: bool,
    pub reward: Reward,
    pub action: Option<String>,
    /// `robot` (the default) or `world`.
    pub frame: Option<String>,
    pub nearest: usize,
    /// The random family's fields over the sweeps' preset (JSON object).
    pub fields: Option<serde_json::Value>,
}

impl Options {
    /// The defaults of `benchmark` in the checkout at `root`.
    #[must_use]
    pub fn new(benchmark: Benchmark, root: PathBuf) -> Options {
        Options {
            benchmark,
            root,
            worlds_file: None,
            paths_file: None,
            entrants: None,
            worlds: WorldChoice::default(),
            condition: None,
            robot: None,
            sensing: None,
            v_max: None,
            control_period: None,
            clock: None,
            body: None,
            vary: false,
            reward: Reward::default(),
            action: None,
            frame: None,
            nearest: 16,
            fields: None,
        }
    }

    /// The environment these options describe; errors name the keyword.
    pub fn spec(&self) -> anyhow::Result<EnvSpec> {
        let mut spec = match self.benchmark {
            Benchmark::RandomFields => self.random_spec()?,
            _ => self.benchmark_spec()?,
        };
        spec.vary = self.vary;
        spec.reward = self.reward;
        spec.nearest = self.nearest;
        if let Some(a) = &self.action {
            spec.action = match a.as_str() {
                "force" => ActionKind::Force,
                "twist" => ActionKind::Twist,
                _ => return Err(input(format!("action: no action is called {a:?} (force, twist)"))),
            };
        }
        if let Some(f) = &self.frame {
            spec.axes = f.parse().map_err(input)?;
        }
        spec.validate().map_err(input)?;
        Ok(spec)
    }

    fn benchmark_spec(&self) -> anyhow::Result<EnvSpec> {
        let name = if self.benchmark == Benchmark::Barn { "barn" } else { "dynabarn" };
        let custom = self.robot.is_some() || self.sensing.is_some() || self.v_max.is_some();
        let request = Request {
            entrants: self.entrants.clone().unwrap_or_else(|| self.root.join(benchmarks::entrants::default_file(name))),
            planners: Vec::new(),
            settings: harness::settings::Settings::new(),
            conditions: match (&self.condition, custom || self.control_period.is_some()) {
                (Some(c), _) => vec![c.clone()],
                (None, true) => Vec::new(),
                (None, false) => vec!["ideal".into()],
            },
            robot: self.robot.clone(),
            sensing: self.sensing.clone(),
            v_max: self.v_max,
            control_period: self.control_period,
            trials: None,
            clock: self.clock.clone(),
            body: self.body.clone(),
            style: ArgStyle::Python,
        };
        let plan = request.plan().map_err(|e| input(format!("{e:#}").replacen("conditions: ", "condition: ", 1)))?;
        let condition = plan.conditions.into_iter().next().expect("a plan has a condition");
        let robot = BenchmarkRobot::default();
        let file = |given: &Option<PathBuf>, relative: &str| {
            given.clone().unwrap_or_else(|| benchmarks::default_file_in(&self.root, relative))
        };
        let worlds = match self.benchmark {
            Benchmark::Barn => benchmarks::load_barn(
                &file(&self.worlds_file, "barn/barn_circles.csv"),
                &file(&self.paths_file, "barn/barn_optimal_paths.csv"),
                &robot,
            )?,
            _ => benchmarks::load_dynabarn(&file(&self.worlds_file, "dynabarn/dynabarn_keyframes.csv"), &robot)?,
        };
        let ids: Option<Vec<u32>> = match (&self.worlds, plan.protocol.split) {
            (WorldChoice::All, _) | (WorldChoice::Tuning | WorldChoice::Validation, None) => None,
            (WorldChoice::Ids(ids), _) => Some(ids.clone()),
            (part, Some(split)) => {
                let parts = split.resolve(&worlds);
                let keep = *part == WorldChoice::Validation;
                Some(worlds.iter().map(|w| w.id).filter(|id| parts.is_validation(*id) == keep).collect())
            }
        };
        let mut spec = EnvSpec::benchmark(&worlds, ids.as_deref(), &condition, plan.protocol.clock.clock())?;
        spec.variation = plan.protocol.variation;
        Ok(spec)
    }

    fn random_spec(&self) -> anyhow::Result<EnvSpec> {
        for (given, name) in [
            (self.condition.is_some(), "condition"),
            (self.entrants.is_some(), "entrants"),
            (self.worlds_file.is_some(), "worlds_file"),
            (self.paths_file.is_some(), "paths_file"),
            (self.body.is_some(), "body"),
        ] {
            if given {
                return Err(input(format!("{name}: random fields have no benchmark files or conditions; give robot, sensing, v_max or control_period")));
            }
        }
        if self.worlds != WorldChoice::Tuning {
            return Err(input("worlds: random fields are drawn from their family (give fields={...} instead)"));
        }
        let mut family = serde_json::to_value(RandomFields::preset(1_000_000)).expect("a family serialises");
        if let Some(over) = &self.fields {
            let Some(over) = over.as_object() else {
                return Err(input("fields: must be a dict of the family's fields"));
            };
            for (k, v) in over {
                family[k] = v.clone();
            }
        }
        let family: RandomFields = serde_json::from_value(family).map_err(|e| input(format!("fields: {e}")))?;
        let mut c = Condition::ideal();
        c.name = "custom".into();
        if let Some(r) = &self.robot {
            c.robot = r.parse::<RobotModel>().map_err(|m| input(format!("robot: {m}")))?;
        }
        if let Some(s) = &self.sensing {
            c.sensing = s.parse::<SensingModel>().map_err(|m| input(format!("sensing: {m}")))?;
        }
        c.v_max = self.v_max;
        c.control_period = self.control_period;
        let clock = match self.clock.as_deref() {
            None => world::Clock::Episode,
            Some(s) => s.parse::<benchmarks::ClockChoice>().map_err(|m| input(format!("clock: {m}")))?.clock(),
        };
        let action = if c.robot == RobotModel::Jackal { ActionKind::Twist } else { ActionKind::Force };
        Ok(EnvSpec { condition: c, clock, action, ..EnvSpec::new(Worlds::Random(family)) })
    }
}
