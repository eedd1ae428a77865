#![doc = include_str!("../README.md")]
//!
//! ```
//! use orca::{Orca, OrcaConfig};
//! use world::{ObstacleSpec, Outcome, Scenario, SimConfig, Simulator, Trace, VelocityControl};
//!
//! let mut scenario = Scenario::report("one obstacle", vec![ObstacleSpec::fixed(2.8, 2.0, 0.5)]);
//! scenario.robot.position = [0.5, 0.5];
//! scenario.target.position = [4.5, 4.5];
//! let mut planner = VelocityControl::new(Orca::new(OrcaConfig::default()));
//! let result = Simulator::run(&scenario, &mut planner, SimConfig::default(), &mut Trace::new());
//! assert_eq!(result.outcome, Outcome::Reached);
//! ```

use std::borrow::Cow;

use dodgy_2d::{Agent, AvoidanceOptions, Obstacle};
use serde::{Deserialize, Serialize};
use world::config::{self, ConfigError};
use world::{Observation, Ranges, Real, Vec2, VelocityCommand, VelocityPlanner};

/// ORCA's constants; the crate docs give each one's source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrcaConfig {
    /// How far ahead collisions with neighbours count, s.
    pub time_horizon: Real,
    /// Neighbours are obstacles whose surface is this close to the robot's, m.
    pub neighbour_distance: Real,
    /// At most this many (the nearest).
    pub max_neighbours: u32,
    /// Added to every obstacle's radius, m.
    pub safety_margin: Real,
}

impl Default for OrcaConfig {
    fn default() -> Self {
        OrcaConfig { time_horizon: 5.0, neighbour_distance: 15.0, max_neighbours: 10, safety_margin: 0.0 }
    }
}

impl OrcaConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::within("time_horizon", self.time_horizon, 1e-3, 1e3)?;
        config::positive("neighbour_distance", self.neighbour_distance)?;
        if !(1..=1000).contains(&self.max_neighbours) {
            return Err(ConfigError::new(
                "max_neighbours",
                format!("must lie in [1, 1000], got {}", self.max_neighbours),
            ));
        }
        config::non_negative("safety_margin", self.safety_margin)
    }
}

/// The largest magnitude (m, m/s, s, and its inverse for the step) ORCA hands to `dodgy_2d`:
/// its `f32` linear programs square these, and beyond this they overflow into NaN, on which
/// `dodgy_2d` panics.
pub const IN_RANGE: f64 = 1e6;

/// ORCA with the robot as the only responsive agent.
#[derive(Debug, Clone)]
pub struct Orca {
    config: OrcaConfig,
    /// Candidate neighbours: (surface distance, obstacle index).
    candidates: Vec<(Real, u32)>,
    neighbours: Vec<Cow<'static, Agent>>,
}

/// The velocity ORCA wants the robot to go at to reach `target` (see the crate docs).
#[must_use]
pub fn preferred_velocity(obs: &Observation<'_>) -> Vec2 {
    let to = obs.target.position - obs.robot.position;
    let d = to.norm();
    if d <= 0.0 {
        return obs.target.velocity;
    }
    let v_max = obs.limits.v_max;
    // Far from the target (the common case) the braking speed exceeds v_max: no square root.
    let braking2 = 2.0 * obs.limits.a_max * d;
    let speed = if braking2 >= v_max * v_max { v_max } else { braking2.sqrt() };
    to * (speed / d) + obs.target.velocity
}

/// An obstacle at `offset` from the robot as a non-responsive agent.
#[inline]
fn agent(mut offset: Vec2, o: &world::ObstacleState, robot_velocity: Vec2, margin: Real) -> Agent {
    if offset == Vec2::zeros() && o.velocity == robot_velocity {
        // dodgy_2d would draw a random direction here.
        offset.x = 1e-6;
    }
    Agent {
        position: glam(offset),
        velocity: glam(o.velocity),
        radius: (o.radius + margin) as f32,
        avoidance_responsibility: 0.0,
    }
}

fn glam(v: Vec2) -> dodgy_2d::Vec2 {
    #[allow(clippy::cast_possible_truncation, reason = "dodgy_2d works in f32")]
    dodgy_2d::Vec2::new(v.x as f32, v.y as f32)
}

impl Orca {
    #[must_use]
    pub fn new(config: OrcaConfig) -> Self {
        Orca { config, candidates: Vec::new(), neighbours: Vec::new() }
    }

    #[must_use]
    pub fn config(&self) -> &OrcaConfig {
        &self.config
    }

    /// The obstacles ORCA avoids this step, as agents relative to the robot.
    /// Returns whether every neighbour's radius and velocity lie within the range `dodgy_2d`
    /// can take (see [`IN_RANGE`]).
    fn gather(&mut self, obs: &Observation<'_>) -> bool {
        let c = &self.config;
        let p = obs.robot.position;
        let reach = obs.limits.radius + c.neighbour_distance;
        let margin = c.safety_margin;
        self.neighbours.clear();
        // One pass: every obstacle within reach becomes an agent (squared distances, no square
        // root); only when there are more than `max_neighbours` are the nearest picked.
        let v = obs.robot.velocity;
        self.neighbours.extend(obs.obstacles.iter().filter_map(|o| {
            let offset = o.position - p;
            let r = reach + o.radius;
            (offset.norm_squared() <= r * r).then(|| Cow::Owned(agent(offset, o, v, margin)))
        }));
        let k = c.max_neighbours as usize;
        if self.neighbours.len() <= k {
            return self.neighbours_in_range();
        }
        self.candidates.clear();
        for (i, o) in obs.obstacles.iter().enumerate() {
            let d = (o.position - p).norm();
            if d <= reach + o.radius {
                self.candidates.push((d - o.radius, i as u32));
            }
        }
        // The k nearest by surface distance, then back in index order: the order of the
        // constraints changes the linear program's tie-breaks.
        self.candidates.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        self.candidates.truncate(k);
        self.candidates.sort_unstable_by_key(|&(_, i)| i);
        self.neighbours.clear();
        for &(_, i) in &self.candidates {
            let o = &obs.obstacles[i as usize];
            self.neighbours.push(Cow::Owned(agent(o.position - p, o, obs.robot.velocity, margin)));
        }
        self.neighbours_in_range()
    }

    /// Whether every neighbour's radius and velocity lie within a quarter of [`IN_RANGE`]
    /// (an infinite `f32`, from a value past its range, fails too).
    fn neighbours_in_range(&self) -> bool {
        let limit = (0.25 * IN_RANGE) as f32;
        self.neighbours.iter().all(|a| a.radius <= limit && a.velocity.x.abs() <= limit && a.velocity.y.abs() <= limit)
    }

    /// ORCA's velocity for this observation; zero (a request to stop) for a state beyond
    /// what `dodgy_2d`'s `f32` arithmetic can take (see [`IN_RANGE`]).
    pub fn avoiding_velocity(&mut self, obs: &Observation<'_>) -> Vec2 {
        let neighbours_in_range = self.gather(obs);
        let ok = |x: f64| x.is_finite() && x.abs() <= IN_RANGE;
        let v = obs.robot.velocity;
        let robot_ok = ok(v.x) && ok(v.y) && ok(obs.limits.v_max) && ok(obs.limits.radius) && obs.dt >= 1.0 / IN_RANGE;
        let preferred = preferred_velocity(obs);
        // Offsets are within the reach plus a radius, so bounding the reach, the radii and the
        // velocities bounds every number an agent holds.
        let reach = obs.limits.radius + self.config.neighbour_distance;
        let agents_ok = neighbours_in_range && reach <= 0.5 * IN_RANGE;
        if !(robot_ok && agents_ok && ok(preferred.x) && ok(preferred.y) && ok(obs.dt)) {
            return Vec2::zeros();
        }
        let robot = Agent {
            position: dodgy_2d::Vec2::ZERO,
            velocity: glam(obs.robot.velocity),
            radius: obs.limits.radius as f32,
            avoidance_responsibility: 1.0,
        };
        let options = AvoidanceOptions {
            obstacle_margin: 0.0,
            time_horizon: self.config.time_horizon as f32,
            obstacle_time_horizon: self.config.time_horizon as f32,
        };
        let no_polygons: &[Cow<'_, Obstacle>] = &[];
        let v = robot.compute_avoiding_velocity(
            &self.neighbours,
            no_polygons,
            glam(preferred),
            obs.limits.v_max as f32,
            obs.dt as f32,
            &options,
        );
        Vec2::new(Real::from(v.x), Real::from(v.y))
    }

    /// The neighbours of the last step (relative to the robot), for tests.
    pub fn neighbours(&self) -> impl Iterator<Item = &Agent> {
        self.neighbours.iter().map(|c| &**c)
    }
}

impl world::PlannerInfo for Orca {
    fn name(&self) -> &str {
        "orca"
    }

    fn ranges(&self) -> Ranges {
        Ranges { fixed_reach: None, influence: self.config.safety_margin }
    }

    /// Its velocity obstacles are cones of contact.
    fn plans_to_contact(&self) -> bool {
        true
    }
}

impl VelocityPlanner for Orca {
    fn reset(&mut self, initial: &Observation<'_>) {
        let k = (self.config.max_neighbours as usize).min(initial.obstacles.len());
        self.candidates.clear();
        self.candidates.reserve(initial.obstacles.len());
        self.neighbours.clear();
        self.neighbours.reserve(k);
    }

    fn velocity(&mut self, obs: &Observation<'_>) -> VelocityCommand {
        VelocityCommand { velocity: self.avoiding_velocity(obs), flags: world::CommandFlags::NONE, twist: None }
    }
}

impl world::PlannerConfig for OrcaConfig {
    fn validate(&self) -> Result<(), world::ConfigError> {
        OrcaConfig::validate(self)
    }
    fn build(&self) -> Box<dyn world::Planner + Send> {
        Box::new(world::VelocityControl::new(Orca::new(*self)))
    }
}
