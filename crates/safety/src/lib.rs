#![doc = include_str!("../README.md")]

pub mod barrier;
pub mod qp;

use std::sync::Mutex;

use serde::{Deserialize, Serialize};
use world::config::{self, ConfigError};
use world::math::clamp_norm;
use world::planner::{Command, CommandFlags};
use world::{FlagName, Mat2, Observation, Planner, PlannerInfo, Real, RobotParams, Vec2};

use crate::qp::HalfPlane;

/// Which barrier each obstacle gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BarrierKind {
    /// The braking-distance barrier for every obstacle.
    #[default]
    Braking,
    /// The collision-cone barrier for every obstacle.
    CollisionCone,
    /// The braking barrier for obstacles at rest, the collision cone for moving ones (which
    /// the robot may have to dodge rather than outrun).
    Mixed,
}

/// When the barrier condition is imposed: how the filter treats the simulator's sampling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Condition {
    /// `h` one step ahead, the acceleration held over the step, projected on the direction
    /// from the obstacle at the step's end: `h(t + dt) ≥ (1 − γ dt) h(t)`, solved exactly
    /// (`barrier::one_step`).
    /// Needs only the margin `½ (a_max + b) dt²`, and a cushion `v_obstacle dt` for obstacles
    /// that turn within a step. Braking barrier only: the cone and mixed
    /// barriers keep the continuous condition.
    #[default]
    OneStep,
    /// The continuous condition `ḣ ≥ −γ h` at the sample (the form of Wang, Ames &
    /// Egerstedt), with the top-speed margin `(v_max + v_obstacle) dt + ½ a_max dt²` (the
    /// filter's only condition before stop 27).
    Continuous,
}

/// Whether the inner planner sees the robot grown by the filter's safety margin.
///
/// A planner that plans right up to contact (DWA) and sees the true discs drives into the
/// margin; the filter takes the approach out of its command, and the robot stalls on the
/// margin's edge. Seeing the grown robot, it plans round the discs the filter keeps it out
/// of. A potential-field planner keeps its distance by its own repulsion, and growing the
/// robot only stiffens its field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InnerMargin {
    /// As the planner declares ([`world::PlannerInfo::plans_to_contact`]): DWA, ORCA and the space-time
    /// search see the grown robot, the potential fields the true one.
    #[default]
    AsDeclared,
    Always,
    Never,
}

/// The filter's constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SafetyConfig {
    /// The barrier (crate README).
    pub barrier: BarrierKind,
    /// Collision-cone barrier: obstacles whose closest approach is further ahead than this
    /// give no constraint, s.
    pub horizon: Real,
    /// `γ` of the barrier condition `ḣ ≥ −γ h` (one step ahead, `h' ≥ (1 − γ dt) h`), 1/s:
    /// how fast the robot may use up its braking margin. Larger lets it pass closer; it must
    /// stay well below `1/dt`.
    pub gamma: Real,
    /// How the barrier condition meets the sampling (crate README, *The guarantee*).
    pub condition: Condition,
    /// The safety distance beyond contact, m. `None`: the sampled-data margin the condition
    /// needs, `½ (a_max + b) dt² + v_obstacle dt` for the one-step braking condition and
    /// `(v_max + v_obstacle) dt + ½ a_max dt²` otherwise, with the fastest obstacle seen so far.
    pub margin: Option<Real>,
    /// The share of `a_max` the barrier counts on for braking. The rest is kept in hand:
    /// it absorbs what the held acceleration does between samples, and leaves the robot
    /// room to steer while it brakes.
    pub braking_share: Real,
    /// At most this many binding constraints are solved exactly, the tightest first.
    pub max_constraints: usize,
    /// Whether the inner planner sees the robot grown by the safety margin (crate README,
    /// *The inner planner*).
    pub inner_margin: InnerMargin,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        SafetyConfig {
            barrier: BarrierKind::Braking,
            horizon: 3.0,
            gamma: 8.0,
            condition: Condition::OneStep,
            margin: None,
            braking_share: 0.8,
            max_constraints: 24,
            inner_margin: InnerMargin::AsDeclared,
        }
    }
}

impl SafetyConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::positive("gamma", self.gamma)?;
        config::positive("horizon", self.horizon)?;
        config::within("braking_share", self.braking_share, 0.01, 1.0)?;
        if let Some(m) = self.margin {
            config::non_negative("margin", m)?;
        }
        if !(1..=256).contains(&self.max_constraints) {
            return Err(ConfigError::new(
                "max_constraints",
                format!("must be between 1 and 256, got {}", self.max_constraints),
            ));
        }
        Ok(())
    }
}

/// What the filter did in its last step, for tests and plots.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Diagnostics {
    /// Obstacles whose constraint could bind this step.
    pub binding: usize,
    /// The smallest barrier value over the obstacles, m/s.
    pub min_barrier: Real,
    pub feasible: bool,
    pub active: bool,
}

/// Any planner behind the safety filter (`+safe`).
#[derive(Debug, Clone)]
pub struct Safe<P> {
    inner: P,
    config: SafetyConfig,
    name: String,
    planes: Vec<HalfPlane>,
    /// The fastest obstacle seen this episode, m/s (for the sampled-data margin).
    fastest: Real,
    inverse_inertia: Mat2,
    /// The radius of the disc of accelerations the force limit allows in every direction.
    reach: Real,
    flag_names: &'static [FlagName],
    /// The limits the inner planner sees: the world's, with the robot grown by the margin.
    inner_limits: Option<RobotParams>,
    diagnostics: Diagnostics,
    /// 1; −1 plants the defect the tests must catch (the barrier's sign flipped).
    sign: Real,
}

impl<P: Planner> Safe<P> {
    pub fn new(inner: P, config: SafetyConfig) -> Self {
        let name = format!("{}+safe", inner.name());
        let flag_names = with_safety_names(inner.flag_names());
        Safe {
            inner,
            config,
            name,
            planes: Vec::new(),
            fastest: 0.0,
            inverse_inertia: Mat2::identity(),
            reach: 0.0,
            flag_names,
            inner_limits: None,
            diagnostics: Diagnostics::default(),
            sign: 1.0,
        }
    }

    #[must_use]
    pub fn inner(&self) -> &P {
        &self.inner
    }

    #[must_use]
    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diagnostics
    }

    /// Flips the barrier's sign: a planted defect, for tests that must catch it.
    #[doc(hidden)]
    pub fn plant_sign_defect(&mut self) {
        self.sign = -1.0;
    }

    /// The safety distance beyond the combined radius, m.
    fn margin(&self, obs: &Observation<'_>) -> Real {
        let (a_max, dt) = (obs.limits.a_max, obs.dt);
        let sampled = if self.one_step() {
            // The guarantee's own margin, and a cushion of one step of the fastest obstacle's
            // motion for obstacles whose velocity changes within a step (which the guarantee
            // assumes they do not; DynaBARN's do): zero among obstacles at rest.
            0.5 * (1.0 + self.config.braking_share) * a_max * dt * dt + self.fastest * dt
        } else {
            (obs.limits.v_max + self.fastest) * dt + 0.5 * a_max * dt * dt
        };
        self.config.margin.unwrap_or(sampled)
    }

    /// Every obstacle gets the one-step braking condition.
    fn one_step(&self) -> bool {
        self.config.condition == Condition::OneStep && self.config.barrier == BarrierKind::Braking
    }

    /// The acceleration the world would give the inner command (its force limit, inertia and
    /// acceleration limit), zero for a non-finite command.
    fn nominal(&self, obs: &Observation<'_>, tau: Vec2) -> Vec2 {
        if !(tau.x.is_finite() && tau.y.is_finite()) {
            return Vec2::zeros();
        }
        let tau = clamp_norm(tau, obs.limits.tau0);
        clamp_norm(self.inverse_inertia * (tau - obs.limits.body_force), obs.limits.a_max)
    }

    /// Keeps the fastest obstacle speed seen, which the margin needs.
    fn watch_speeds(&mut self, obs: &Observation<'_>) {
        for o in obs.obstacles {
            self.fastest = self.fastest.max(o.velocity.norm());
        }
    }

    /// Sets the limits the inner planner sees (`inner_margin`): the world's, with the
    /// robot grown by the margin. False when it is to see the world's own.
    fn grow_inner_limits(&mut self, obs: &Observation<'_>) -> bool {
        let grow = match self.config.inner_margin {
            InnerMargin::AsDeclared => self.inner.plans_to_contact(),
            InnerMargin::Always => true,
            InnerMargin::Never => false,
        };
        if !grow {
            return false;
        }
        let margin = self.margin(obs);
        let limits = self.inner_limits.get_or_insert_with(|| obs.limits.clone());
        limits.clone_from(obs.limits);
        limits.radius += margin;
        true
    }

    /// The inner planner's command, on the observation it is meant to see.
    fn inner_command(&mut self, obs: &Observation<'_>) -> Command {
        if !self.grow_inner_limits(obs) {
            return self.inner.command(obs);
        }
        let limits = self.inner_limits.as_ref().unwrap_or(obs.limits);
        self.inner.command(&Observation { limits, ..*obs })
    }

    /// Collects the constraints that can bind, the tightest `max_constraints` of them.
    fn gather(&mut self, obs: &Observation<'_>, a0: Vec2) -> Real {
        self.planes.clear();
        let margin = self.margin(obs);
        let (p, v) = (obs.robot.position, obs.robot.velocity);
        let braking = self.config.braking_share * obs.limits.a_max;
        let mut min_h = Real::INFINITY;
        for o in obs.obstacles {
            let distance = o.radius + obs.limits.radius + margin;
            let cone = match self.config.barrier {
                BarrierKind::Braking => false,
                BarrierKind::CollisionCone => true,
                BarrierKind::Mixed => o.velocity != Vec2::zeros(),
            };
            let (gamma, sign) = (self.config.gamma, self.sign);
            let constraint = if cone {
                barrier::cone_constraint(p, v, o, distance, braking, gamma, self.config.horizon, sign)
            } else if self.config.condition == Condition::OneStep {
                barrier::one_step(p, v, o, distance, braking, gamma * obs.dt, obs.dt, sign)
            } else {
                barrier::constraint(p, v, o, distance, braking, gamma, sign)
            };
            let Some((h, plane)) = constraint else {
                continue;
            };
            min_h = min_h.min(h);
            if !barrier::slack_everywhere(&plane, self.reach) {
                self.planes.push(plane);
            }
        }
        let k = self.config.max_constraints;
        if self.planes.len() > k {
            self.planes.select_nth_unstable_by(k - 1, |a, b| a.slack(a0).total_cmp(&b.slack(a0)));
            self.planes.truncate(k);
        }
        min_h
    }
}

/// The inner planner's flag names with the filter's, made once per distinct list.
fn with_safety_names(inner: &'static [FlagName]) -> &'static [FlagName] {
    type Cache = Vec<(usize, &'static [FlagName])>;
    static CACHE: Mutex<Cache> = Mutex::new(Vec::new());
    let mut cache = CACHE.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let key = inner.as_ptr() as usize;
    if let Some((_, names)) = cache.iter().find(|(k, _)| *k == key) {
        return names;
    }
    let mut names: Vec<FlagName> = inner.to_vec();
    names.extend(CommandFlags::SAFETY_NAMES);
    // One small list per planner kind, for the life of the program.
    let names: &'static [FlagName] = Box::leak(names.into_boxed_slice());
    cache.push((key, names));
    names
}

impl<P: Planner> PlannerInfo for Safe<P> {
    fn name(&self) -> &str {
        &self.name
    }

    fn inner(&self) -> Option<&dyn PlannerInfo> {
        Some(&self.inner)
    }

    fn flag_names(&self) -> &'static [FlagName] {
        self.flag_names
    }
}

impl<P: Planner> Planner for Safe<P> {
    fn reset(&mut self, initial: &Observation<'_>) {
        self.planes.clear();
        self.planes.reserve(initial.obstacles.len());
        self.fastest = 0.0;
        self.watch_speeds(initial);
        self.inner_limits = None;
        if !self.grow_inner_limits(initial) {
            self.inner.reset(initial);
        } else {
            let limits = self.inner_limits.as_ref().unwrap_or(initial.limits);
            self.inner.reset(&Observation { limits, ..*initial });
        }
        let m = initial.limits.inertia;
        self.inverse_inertia = m.try_inverse().unwrap_or_else(Mat2::identity);
        let largest = m.singular_values().max();
        let force = (initial.limits.tau0 - initial.limits.body_force.norm()).max(0.0);
        self.reach = if largest > 0.0 { initial.limits.a_max.min(force / largest) } else { 0.0 };
        self.diagnostics = Diagnostics::default();
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        self.watch_speeds(obs);
        let command = self.inner_command(obs);
        let a0 = self.nominal(obs, command.tau);
        let min_barrier = self.gather(obs, a0);
        if self.planes.is_empty() {
            self.diagnostics = Diagnostics { binding: 0, min_barrier, feasible: true, active: false };
            return command;
        }
        let solution = qp::solve(a0, self.reach, &self.planes);
        let mut flags = command.flags;
        let active = (solution.acceleration - a0).norm() > 1e-12;
        if active {
            flags.insert(CommandFlags::SAFETY_ACTIVE);
        }
        if !solution.feasible {
            flags.insert(CommandFlags::SAFETY_INFEASIBLE);
        }
        self.diagnostics = Diagnostics { binding: self.planes.len(), min_barrier, feasible: solution.feasible, active };
        if !active {
            return Command { flags, ..command };
        }
        Command { tau: obs.limits.inertia * solution.acceleration + obs.limits.body_force, flags, twist: None }
    }
}

impl world::WrapperConfig for SafetyConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        SafetyConfig::validate(self)
    }
    fn wrap(&self, inner: Box<dyn Planner + Send>) -> Box<dyn Planner + Send> {
        Box::new(Safe::new(inner, *self))
    }
}

#[cfg(test)]
mod tests;
