//! Learning environments in Rust, for Gymnasium: the benchmarks' worlds, under a benchmark's
//! condition and clock, stepped one action at a time instead of by a planner.
//!
//! An [`Env`] is one episode after another of an [`EnvSpec`]: `reset` draws a world (and,
//! with a trial variation, a trial of it) from its own seeded generator, `step` holds an
//! action for one control period and reports the reward, whether the episode ended and how.
//! A [`VecEnv`] steps many of them at once on rayon's threads, resetting each that ended on
//! its next step (Gymnasium's `NEXT_STEP` autoreset). Each environment draws only from its
//! own generator, so the same seeds give the same episodes whatever the thread count.
//!
//! The episode is the benchmark's own: the simulator, the scenario as the condition makes it,
//! the clock and the step limit are those of `compare barn|dynabarn`, and an action the
//! world cannot take is limited as the world limits a planner's (`|τ| ≤ τ0`; `v` and `ω`
//! within the drive's limits and rates). Driving an environment with the commands a planner
//! would give reproduces that planner's benchmark run ([`Env::observation`] is what the
//! planner would be given).
//!
//! The observation ([`Layout`]) is one `f32` row: the goal's offset, the velocity and yaw
//! rate, the heading's cosine and sine, then the `nearest` obstacles (exact sensing) or the
//! lidar's ranges. Vectors, and a force action, are in the robot's frame (x ahead, y to its
//! left), or in the world's axes ([`Axes`]).
//!
//! ```
//! use studies::gym::{Env, EnvSpec, Worlds};
//! use harness::random_fields::RandomFields;
//!
//! let spec = EnvSpec::new(Worlds::Random(RandomFields::preset(1000)));
//! let mut env = Env::new(std::sync::Arc::new(spec));
//! let mut obs = vec![0.0f32; env.layout().len()];
//! env.reset(Some(7), Default::default(), &mut obs).unwrap();
//! let step = env.step([1.0, 1.0], &mut obs);
//! assert!(step.reward.is_finite() && !step.truncated);
//! ```

mod env;
mod observe;
mod options;
mod vector;

use std::sync::Arc;

use harness::random_fields::RandomFields;
use serde::{Deserialize, Serialize};
use world::sensing::LidarSensing;

use crate::benchmarks::{Condition, RobotModel, SensingModel, TrialVariation, World};

pub use env::{Choice, Env, Status, Step};
pub use observe::{Layout, HEAD, OBSTACLE};
pub use options::{Benchmark, Options, WorldChoice};
pub use vector::VecEnv;

/// Where an environment's worlds come from.
#[derive(Debug, Clone)]
pub enum Worlds {
    /// A benchmark's worlds, as its condition runs them ([`EnvSpec::benchmark`]); `reset`
    /// draws one uniformly.
    Set(Arc<[World]>),
    /// A seeded family of random fields on the report's set-up; `reset` draws one of its
    /// `count` and makes it under the condition.
    Random(RandomFields),
}

/// The reward of a step: `progress` per metre the robot came nearer the goal, `time` per
/// second of the step, `arrival` once on arrival and `collision` once on the first contact.
/// A learner that wants another reward recomputes it from the step's terms ([`Step`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Reward {
    pub progress: f64,
    pub time: f64,
    pub arrival: f64,
    pub collision: f64,
}

impl Default for Reward {
    fn default() -> Self {
        Reward { progress: 1.0, time: -0.1, arrival: 10.0, collision: -10.0 }
    }
}

impl Reward {
    /// Checks the weights; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        for (name, w) in
            [("progress", self.progress), ("time", self.time), ("arrival", self.arrival), ("collision", self.collision)]
        {
            if !w.is_finite() {
                return Err(format!("reward.{name}: must be a finite number, got {w}"));
            }
        }
        Ok(())
    }
}

/// What an action is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionKind {
    /// A control force `(τx, τy)`, N: the holonomic robot's (world axes), or the Jackal's
    /// through the world's adapter (its frame).
    Force,
    /// The Jackal's `(v, ω)`, m/s and rad/s.
    Twist,
}

/// The axes an observation's vectors and a force action are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Axes {
    /// The robot's: x along its heading, y to its left (the holonomic robot's heading is
    /// where it faced the goal at the start, or under a lidar where it moves).
    #[default]
    Robot,
    /// The world's, centred on the robot.
    World,
}

impl std::str::FromStr for Axes {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "robot" => Ok(Axes::Robot),
            "world" => Ok(Axes::World),
            _ => Err(format!("frame: no frame is called {s:?} (robot, world)")),
        }
    }
}

/// An environment: its worlds, the condition and clock they run under, and what it gives
/// and takes.
#[derive(Debug, Clone)]
pub struct EnvSpec {
    pub worlds: Worlds,
    /// The robot, its sensing, top speed and control period. Applied to benchmark worlds by
    /// [`EnvSpec::benchmark`], to a random field at each reset.
    pub condition: Condition,
    pub clock: world::Clock,
    /// How a trial varies its world (the benchmark's, by default the challenge's).
    pub variation: TrialVariation,
    /// Whether a reset draws a trial `1..` of the drawn world; off, it runs the world as it
    /// is (trial 0) unless the reset names a trial.
    pub vary: bool,
    pub reward: Reward,
    pub action: ActionKind,
    pub axes: Axes,
    /// Obstacles in an exact observation, nearest first.
    pub nearest: usize,
}

impl EnvSpec {
    /// `worlds` on the holonomic robot with exact sensing, the episode's clock, trial 0.
    #[must_use]
    pub fn new(worlds: Worlds) -> EnvSpec {
        EnvSpec {
            worlds,
            condition: Condition::ideal(),
            clock: world::Clock::Episode,
            variation: TrialVariation::default(),
            vary: false,
            reward: Reward::default(),
            action: ActionKind::Force,
            axes: Axes::Robot,
            nearest: 16,
        }
    }

    /// A benchmark's worlds (those of `ids`, or every one) under `condition` on `clock`; the
    /// Jackal is commanded in `(v, ω)`.
    pub fn benchmark(
        worlds: &[World],
        ids: Option<&[u32]>,
        condition: &Condition,
        clock: world::Clock,
    ) -> anyhow::Result<EnvSpec> {
        let chosen: Vec<World> = match ids {
            None => worlds.to_vec(),
            Some(ids) => {
                let mut out = Vec::with_capacity(ids.len());
                for id in ids {
                    let w = worlds.iter().find(|w| w.id == *id).ok_or_else(|| {
                        harness::error::input(format!("worlds: there is no world {id} (worlds {})", span(worlds)))
                    })?;
                    out.push(w.clone());
                }
                out
            }
        };
        if chosen.is_empty() {
            return Err(harness::error::input("worlds: the environment has no world to run"));
        }
        let applied = condition.apply(&chosen);
        let action = if condition.robot == RobotModel::Jackal { ActionKind::Twist } else { ActionKind::Force };
        Ok(EnvSpec { condition: condition.clone(), clock, action, ..EnvSpec::new(Worlds::Set(applied.into())) })
    }

    /// What the observation holds.
    #[must_use]
    pub fn layout(&self) -> Layout {
        match self.condition.sensing {
            SensingModel::Exact => Layout::Obstacles(self.nearest),
            _ => Layout::Scan(LidarSensing::default().sensor.beams as usize),
        }
    }

    /// The action's bounds, `(low, high)`: the force within `±τ0` (the world then limits its
    /// norm to `τ0`), or `v` and `ω` within the drive's limits.
    #[must_use]
    pub fn action_bounds(&self) -> ([f64; 2], [f64; 2]) {
        let s = self.sample_scenario();
        let p = s.robot.params();
        match (self.action, s.robot.drive) {
            (ActionKind::Twist, world::Drive::Differential(d)) => {
                let low = if d.reverse { -p.v_max } else { 0.0 };
                ([low, -d.omega_max], [p.v_max, d.omega_max])
            }
            _ => ([-p.tau0, -p.tau0], [p.tau0, p.tau0]),
        }
    }

    /// Checks what a caller can get wrong; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        self.reward.validate()?;
        if self.nearest == 0 || self.nearest > 4096 {
            return Err(format!("nearest: must lie in 1..=4096, got {}", self.nearest));
        }
        if self.action == ActionKind::Twist && self.condition.robot != RobotModel::Jackal {
            return Err("action: a twist needs the jackal robot (the holonomic robot takes a force)".into());
        }
        self.variation.validate()?;
        match &self.worlds {
            // A random field's control period is checked against its own step, by the scenario.
            Worlds::Random(r) => {
                r.check("fields")?;
                r.check_limits("fields", &world::Limits::default())?;
                Condition { control_period: None, ..self.condition.clone() }.validate()?;
                self.sample_scenario().validate().map_err(|e| format!("fields: {e}"))?;
            }
            Worlds::Set(_) => self.condition.validate()?,
        }
        Ok(())
    }

    /// A scenario of the environment, as it runs (for bounds and sizes).
    fn sample_scenario(&self) -> world::Scenario {
        match &self.worlds {
            Worlds::Set(w) => w[0].scenario.clone(),
            Worlds::Random(r) => random_world(r, &self.condition, 0).scenario,
        }
    }
}

/// Field `i` of a random family as a world under `condition`.
fn random_world(r: &RandomFields, condition: &Condition, i: u64) -> World {
    let w = World { id: u32::try_from(i).unwrap_or(u32::MAX), scenario: r.generate(i), t_opt: 0.0 };
    condition.apply(std::slice::from_ref(&w)).pop().expect("one world in, one out")
}

fn span(worlds: &[World]) -> String {
    let lo = worlds.iter().map(|w| w.id).min().unwrap_or(0);
    let hi = worlds.iter().map(|w| w.id).max().unwrap_or(0);
    format!("{lo} to {hi}")
}
