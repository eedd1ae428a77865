#![doc = include_str!("../README.md")]
//!
//! ```
//! use dwa::{Dwa, DwaConfig};
//! use world::{ObstacleSpec, Outcome, Scenario, SimConfig, Simulator, Trace, VelocityControl};
//!
//! let mut scenario = Scenario::report("one obstacle", vec![ObstacleSpec::fixed(2.5, 2.4, 0.5)]);
//! scenario.robot.position = [0.5, 0.5];
//! scenario.target.position = [4.5, 4.5];
//! let mut planner = VelocityControl::new(Dwa::new(DwaConfig::default()));
//! let result = Simulator::run(&scenario, &mut planner, SimConfig::default(), &mut Trace::new());
//! assert_eq!(result.outcome, Outcome::Reached);
//! ```

mod rollout;
mod unicycle;

use serde::{Deserialize, Serialize};
use world::config::{self, ConfigError};
use world::{CommandFlags, FlagName, Observation, Ranges, Real, Vec2, VelocityCommand, VelocityPlanner};

pub use rollout::{closest_approach, first_contact, Rollout};
pub use unicycle::ARC_CHORDS;

/// The flags of this planner's steps.
pub mod flags {
    use world::CommandFlags;
    /// No sample was admissible; the least bad one was taken.
    pub const NO_ADMISSIBLE: CommandFlags = CommandFlags(1);
}

const FLAG_NAMES: &[FlagName] = &[(flags::NO_ADMISSIBLE, "no-admissible")];

/// Which samples a collision drops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Reject {
    /// Any contact within the horizon (PythonRobotics, ROS).
    Horizon,
    /// A contact the robot could not brake for (Fox et al. 1997).
    #[default]
    Braking,
}

/// What the speed term measures (crate README, *Score*).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SpeedTerm {
    /// `|v_stop − |v||/v_max`: any direction's speed counts (Fox et al.'s `v/v_max`, measured
    /// against the speed from which the robot can still stop at the target).
    Magnitude,
    /// The same, except that a sample moving away from the target (seen from where it would
    /// stop) costs `(v_stop + |v·ĝ|)/v_max`: speed away from the target is paid for, not
    /// rewarded. Past the target at speed, `magnitude` flies on round a wide circle.
    Progress,
    /// `progress` within the radius of a full-speed turn of the target (`v_max²/a_max`: from
    /// nearer, a robot flying past at full speed cannot turn back without leaving), and
    /// `magnitude` beyond it, where moving away from the target is what a detour needs. At
    /// BARN's 0.5 m/s and 2 m/s² that radius lies inside the success circle, so it is
    /// `magnitude` there.
    #[default]
    ProgressNear,
}

/// ROS's costmap cost in place of `1/d`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Inflation {
    /// Distance from the robot's centre to a surface within which cost is paid, m.
    pub radius: Real,
    /// The exponential's rate, 1/m.
    pub scaling: Real,
}

impl Default for Inflation {
    fn default() -> Self {
        Inflation { radius: 0.30, scaling: 10.0 }
    }
}

/// DWA's constants; the crate docs give each one's source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DwaConfig {
    pub window_time: Real,
    pub samples: u32,
    pub horizon: Real,
    pub heading_weight: Real,
    pub speed_weight: Real,
    pub clearance_weight: Real,
    pub clearance_range: Real,
    pub goal_weight: Real,
    pub path_weight: Real,
    #[serde(deserialize_with = "world::config::toggle::deserialize")]
    pub inflation: Option<Inflation>,
    pub safety_margin: Real,
    pub predict_obstacles: bool,
    pub reject: Reject,
    pub speed_term: SpeedTerm,
    /// For a differential-drive robot: sample `(v, ω)` on arcs (`true`, Fox et al.'s own
    /// setting) or a velocity in the plane, through the world's adapter (`false`).
    pub native_twist: bool,
    /// Samples of `v` and of `ω` in the window of a differential-drive robot.
    pub twist_samples: [u32; 2],
}

impl Default for DwaConfig {
    fn default() -> Self {
        DwaConfig {
            window_time: 0.0,
            samples: 18,
            horizon: 3.0,
            heading_weight: 0.15,
            speed_weight: 1.0,
            clearance_weight: 1.0,
            clearance_range: 2.0,
            goal_weight: 0.0,
            path_weight: 0.0,
            inflation: None,
            safety_margin: 0.0,
            predict_obstacles: true,
            reject: Reject::Braking,
            speed_term: SpeedTerm::ProgressNear,
            native_twist: true,
            twist_samples: [6, 20],
        }
    }
}

impl DwaConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::non_negative("window_time", self.window_time)?;
        if !(2..=200).contains(&self.samples) {
            return Err(ConfigError::new("samples", format!("must lie in [2, 200], got {}", self.samples)));
        }
        config::positive("horizon", self.horizon)?;
        for (name, w) in [
            ("heading_weight", self.heading_weight),
            ("speed_weight", self.speed_weight),
            ("clearance_weight", self.clearance_weight),
            ("goal_weight", self.goal_weight),
            ("path_weight", self.path_weight),
            ("safety_margin", self.safety_margin),
        ] {
            config::non_negative(name, w)?;
        }
        config::positive("clearance_range", self.clearance_range)?;
        if self.twist_samples.iter().any(|n| !(1..=200).contains(n)) {
            return Err(ConfigError::new(
                "twist_samples",
                format!("each must lie in [1, 200], got {:?}", self.twist_samples),
            ));
        }
        if let Some(i) = self.inflation {
            config::positive("inflation.radius", i.radius)?;
            config::non_negative("inflation.scaling", i.scaling)?;
        }
        Ok(())
    }
}

/// An obstacle near enough to matter this step, relative to the robot.
#[derive(Debug, Clone, Copy)]
struct Near {
    /// Robot minus obstacle centre, m.
    offset: Vec2,
    /// The obstacle's velocity over the rollout.
    velocity: Vec2,
    /// Contact distance: both radii and the safety margin.
    contact: Real,
    /// The obstacle's radius (for the clearance term, from the robot's centre).
    radius: Real,
    /// `|offset|` and `|velocity|`: no rollout of speed `v` over the horizon `T` brings the
    /// two centres nearer than `distance − (v + drift)·T`.
    distance: Real,
    drift: Real,
}

/// The largest drift, contact and radius among the gathered obstacles: with the obstacles in
/// order of distance, a rollout stops at the first one beyond which none can matter.
#[derive(Debug, Clone, Copy, Default)]
struct NearBounds {
    drift: Real,
    contact: Real,
    radius: Real,
}

/// A sample's motion, as the score reads it.
#[derive(Debug, Clone, Copy)]
struct Motion {
    /// Where the rollout ends.
    end: Vec2,
    /// Where the robot would stop, braking after one window, and which way it moves there.
    stop: Vec2,
    direction: Vec2,
    speed: Real,
}

/// What the planner chose in its last step, for tests and figures.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Choice {
    pub velocity: Vec2,
    pub cost: Real,
    /// Samples scored, and how many of them were admissible.
    pub samples: u32,
    pub admissible: u32,
}

/// The dynamic window approach.
#[derive(Debug, Clone)]
pub struct Dwa {
    config: DwaConfig,
    /// The control period, s (the simulator's step).
    step: Real,
    near: Vec<Near>,
    bounds: NearBounds,
    /// The speed term's per-step part, set with the obstacles.
    target: TargetTerms,
    last: Choice,
}

/// What the speed term reads of the target, the same for every sample of a step.
#[derive(Debug, Clone, Copy, Default)]
struct TargetTerms {
    /// The fastest speed from which the robot can still stop at the target, `v_stop`.
    wanted: Real,
    /// Whether speed away from the target is charged this step.
    progress: bool,
}

impl Dwa {
    #[must_use]
    pub fn new(config: DwaConfig) -> Self {
        Dwa {
            config,
            step: 0.0,
            near: Vec::new(),
            bounds: NearBounds::default(),
            target: TargetTerms::default(),
            last: Choice::default(),
        }
    }

    #[must_use]
    pub fn config(&self) -> &DwaConfig {
        &self.config
    }

    /// The last step's choice.
    #[must_use]
    pub fn last_choice(&self) -> Choice {
        self.last
    }

    /// The radius of the dynamic window, m/s.
    fn window(&self, obs: &Observation<'_>) -> Real {
        obs.limits.a_max * self.config.window_time.max(obs.dt)
    }

    /// Keeps the obstacles that a rollout can come within `clearance_range` of.
    fn gather(&mut self, obs: &Observation<'_>) {
        let c = &self.config;
        let p = obs.robot.position;
        let reach_robot = (obs.robot.velocity.norm() + self.window(obs)).min(obs.limits.v_max) * c.horizon;
        // Over the step the robot reaches the sample along a parabola that strays up to
        // ½·a_max·Δt² from the straight rollout.
        let curve = 0.5 * obs.limits.a_max * obs.dt * obs.dt;
        let range = c.clearance_range.max(c.inflation.map_or(0.0, |i| i.radius));
        self.near.clear();
        for o in obs.obstacles {
            let velocity = if c.predict_obstacles { o.velocity } else { Vec2::zeros() };
            let contact = o.radius + obs.limits.radius + c.safety_margin + curve;
            let reach = reach_robot + velocity.norm() * c.horizon + contact.max(o.radius + range);
            let offset = p - o.position;
            if offset.norm_squared() <= reach * reach {
                let (distance, drift) = (offset.norm(), velocity.norm());
                self.near.push(Near { offset, velocity, contact, radius: o.radius, distance, drift });
            }
        }
        // In place, so the step stays free of allocation; a rollout's result does not depend
        // on the order (each of its terms is a minimum).
        self.near.sort_unstable_by(|a, b| a.distance.total_cmp(&b.distance));
        self.bounds = self.near.iter().fold(NearBounds::default(), |b, n| NearBounds {
            drift: b.drift.max(n.drift),
            contact: b.contact.max(n.contact),
            radius: b.radius.max(n.radius),
        });
        // Fox et al.'s `v/v_max`, against the fastest speed from which the robot can still
        // stop at the target (else at speed it flies past the target and never turns back).
        let d = (obs.target.position - p).norm();
        self.target = TargetTerms {
            wanted: obs.limits.v_max.min((2.0 * obs.limits.a_max * d).sqrt()),
            progress: match c.speed_term {
                SpeedTerm::Magnitude => false,
                SpeedTerm::Progress => true,
                SpeedTerm::ProgressNear => d < obs.limits.v_max * obs.limits.v_max / obs.limits.a_max,
            },
        };
    }

    /// Rolls `v` out against the gathered obstacles.
    fn rollout(&self, v: Vec2) -> Rollout {
        let c = &self.config;
        // Fox's clearance (braking) reads the way to contact, not the closest approach.
        let surface = c.reject == Reject::Horizon || c.inflation.is_some();
        let mut r = Rollout::clear(c.clearance_range);
        let speed = v.norm();
        for n in &self.near {
            let b = &self.bounds;
            // (A skip per obstacle would cost a square root, as much as the closed form.)
            if r.unaffected(n.distance - (speed + b.drift) * c.horizon, b.contact, b.radius, surface) {
                break;
            }
            r.add_with(n.offset, v - n.velocity, n.contact, n.radius, c.horizon, surface);
        }
        r
    }

    /// The rollout of `v` against every obstacle of `obs`, as the planner judges it.
    #[must_use]
    pub fn rollout_of(&mut self, obs: &Observation<'_>, v: Vec2) -> Rollout {
        self.gather(obs);
        self.rollout(v)
    }

    /// Whether the planner drops a sample with this rollout.
    #[must_use]
    pub fn rejects(&self, rollout: &Rollout, speed: Real, a_max: Real) -> bool {
        match self.config.reject {
            Reject::Horizon => rollout.time_to_contact <= self.config.horizon,
            // One step to react, then braking at a_max.
            Reject::Braking => rollout.time_to_contact * speed <= speed * speed / (2.0 * a_max) + speed * self.step,
        }
    }

    fn score(&self, obs: &Observation<'_>, v: Vec2, rollout: &Rollout) -> Real {
        let c = &self.config;
        let end = obs.robot.position + v * c.horizon;
        // Fox et al.'s heading: seen from where the robot would stop, braking at a_max after
        // one window (the horizon's end overshoots a near target at speed).
        let stop = obs.robot.position + v * (c.window_time + v.norm() / (2.0 * obs.limits.a_max));
        self.score_motion(obs, Motion { end, stop, direction: v, speed: v.norm() }, rollout)
    }

    /// The score of a motion: where it ends, where and facing which way it would stop, and
    /// its speed.
    // Always inlined: called once per sample, a call with the motion spilled to the stack
    // costs the one-obstacle step a sixth more instructions (the perf gate's step/dwa/1).
    #[inline(always)]
    fn score_motion(&self, obs: &Observation<'_>, m: Motion, rollout: &Rollout) -> Real {
        let c = &self.config;
        let Motion { end, stop, direction, speed: v_norm } = m;
        let to_target = obs.target.position - end;
        let to_target_stop = obs.target.position - stop;
        // A robot at rest has no heading: a velocity of a few ulps must not count as one
        // pointing at the target.
        let moving = v_norm > 1e-9 * obs.limits.v_max;
        // The norms once, for the heading and the progress term both (the heading is
        // nalgebra's `angle`, written out so that its norms are shared).
        let toward = direction.dot(&to_target_stop);
        let norms = direction.norm() * to_target_stop.norm();
        let heading = if moving && to_target_stop.norm_squared() > 0.0 {
            if norms == 0.0 {
                0.0
            } else {
                (toward / norms).clamp(-1.0, 1.0).acos()
            }
        } else if to_target_stop.norm_squared() > 0.0 {
            std::f64::consts::FRAC_PI_2
        } else {
            0.0
        };
        let TargetTerms { wanted, progress } = self.target;
        let speed = if progress && toward < 0.0 {
            // Moving away: the speed away adds to the shortfall (`direction` is the velocity
            // of a holonomic sample, the unit heading of an arc's).
            let along = v_norm * toward / norms;
            (wanted - along) / obs.limits.v_max
        } else {
            (wanted - v_norm).abs() / obs.limits.v_max
        };
        let clearance = match c.inflation {
            // Fox et al.'s clearance is the way to the first contact; PythonRobotics' the
            // closest approach.
            None if c.reject == Reject::Braking => {
                let way = if rollout.time_to_contact.is_finite() {
                    rollout.time_to_contact * v_norm
                } else {
                    c.clearance_range
                };
                1.0 / way.clamp(1e-3, c.clearance_range)
            }
            None => 1.0 / rollout.surface_distance.max(1e-3),
            Some(i) => {
                let d = rollout.surface_distance;
                if d <= i.radius {
                    252.0 * (-i.scaling * (d - obs.limits.radius).max(0.0)).exp()
                } else {
                    0.0
                }
            }
        };
        let mut cost = c.heading_weight * heading + c.speed_weight * speed + c.clearance_weight * clearance;
        if c.goal_weight > 0.0 {
            cost += c.goal_weight * to_target.norm();
        }
        if c.path_weight > 0.0 && !obs.path.is_empty() {
            cost += c.path_weight * distance_to_polyline(end, obs.path);
        }
        cost
    }

    /// Scores the whole window and returns the choice (also kept as [`Dwa::last_choice`]).
    pub fn choose(&mut self, obs: &Observation<'_>) -> (Choice, bool) {
        self.step = obs.dt;
        self.gather(obs);
        let v0 = obs.robot.velocity;
        let w = self.window(obs);
        let v_max = obs.limits.v_max;
        let n = self.config.samples;
        let (lo, hi) = (v0.map(|x| (x - w).max(-v_max)), v0.map(|x| (x + w).min(v_max)));
        let braking = if v0.norm() > w { v0 * (1.0 - w / v0.norm()) } else { Vec2::zeros() };
        let mut best: Option<Choice> = None;
        // The least bad sample when none is admissible: latest contact, then fastest
        // separation.
        let mut fallback = (Real::NEG_INFINITY, Real::NEG_INFINITY, Vec2::zeros());
        let (mut samples, mut admissible) = (0, 0);
        let step = (hi - lo) / Real::from(n - 1);
        let grid = (0..n).flat_map(|i| (0..n).map(move |j| (i, j)));
        let extra = [clamp_speed(v0, v_max), braking];
        let candidates =
            grid.map(|(i, j)| Vec2::new(lo.x + step.x * Real::from(i), lo.y + step.y * Real::from(j))).chain(extra);
        for v in candidates {
            if (v - v0).norm_squared() > w * w * (1.0 + 1e-9) + 1e-18 || v.norm_squared() > v_max * v_max * (1.0 + 1e-9)
            {
                continue;
            }
            samples += 1;
            let r = self.rollout(v);
            if self.rejects(&r, v.norm(), obs.limits.a_max) {
                let key = (r.time_to_contact, r.separation_rate);
                if key.0 > fallback.0 || (key.0 == fallback.0 && key.1 > fallback.1) {
                    fallback = (key.0, key.1, v);
                }
                continue;
            }
            admissible += 1;
            let cost = self.score(obs, v, &r);
            if best.is_none_or(|b| cost < b.cost) {
                best = Some(Choice { velocity: v, cost, samples: 0, admissible: 0 });
            }
        }
        let found = best.is_some();
        let mut choice =
            best.unwrap_or(Choice { velocity: fallback.2, cost: Real::INFINITY, samples: 0, admissible: 0 });
        choice.samples = samples;
        choice.admissible = admissible;
        self.last = choice;
        (choice, found)
    }
}

fn clamp_speed(v: Vec2, v_max: Real) -> Vec2 {
    let s = v.norm();
    if s > v_max {
        v * (v_max / s)
    } else {
        v
    }
}

/// The distance from `p` to the polyline through `points`.
#[must_use]
pub fn distance_to_polyline(p: Vec2, points: &[Vec2]) -> Real {
    match points {
        [] => Real::INFINITY,
        [only] => (p - only).norm(),
        _ => points
            .windows(2)
            .map(|s| {
                let (a, b) = (s[0], s[1]);
                let ab = b - a;
                let l2 = ab.norm_squared();
                let t = if l2 > 0.0 { ((p - a).dot(&ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
                (a + ab * t - p).norm()
            })
            .fold(Real::INFINITY, Real::min),
    }
}

impl world::PlannerInfo for Dwa {
    fn name(&self) -> &str {
        "dwa"
    }

    fn ranges(&self) -> Ranges {
        Ranges { fixed_reach: None, influence: self.config.safety_margin }
    }

    fn flag_names(&self) -> &'static [FlagName] {
        FLAG_NAMES
    }

    /// Its admissible velocities are those that stop short of contact.
    fn plans_to_contact(&self) -> bool {
        true
    }
}

impl VelocityPlanner for Dwa {
    fn reset(&mut self, initial: &Observation<'_>) {
        self.near.clear();
        self.near.reserve(initial.obstacles.len());
        self.last = Choice::default();
    }

    fn velocity(&mut self, obs: &Observation<'_>) -> VelocityCommand {
        if let (world::Drive::Differential(d), true) = (obs.limits.drive, self.config.native_twist) {
            let (twist, _, found) = self.choose_twist(obs, &d);
            let flags = if found { CommandFlags::NONE } else { flags::NO_ADMISSIBLE };
            let velocity = world::drive::unit(obs.robot.heading) * twist.v;
            return VelocityCommand { velocity, flags, twist: Some(twist) };
        }
        let (choice, found) = self.choose(obs);
        let flags = if found { CommandFlags::NONE } else { flags::NO_ADMISSIBLE };
        VelocityCommand { velocity: choice.velocity, flags, twist: None }
    }
}

impl world::PlannerConfig for DwaConfig {
    fn validate(&self) -> Result<(), world::ConfigError> {
        DwaConfig::validate(self)
    }
    fn build(&self) -> Box<dyn world::Planner + Send> {
        Box::new(world::VelocityControl::new(Dwa::new(*self)))
    }
}
