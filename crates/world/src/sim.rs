//! The simulator: dynamics, obstacle and target motion, outcomes, and the trace.
//!
//! One step (the report's `Movement`):
//! 1. the planner commands `τ`; the world limits `|τ| ≤ τ0` (a non-finite command counts
//!    as zero force and is recorded);
//! 2. `a = M⁻¹(τ − N)`, limited to `|a| ≤ a_max`;
//! 3. `p += v·dt + ½·a·dt²`, `v += a·dt`, and the speed is clamped to `v_max`;
//! 4. obstacles and target move;
//! 5. collision is checked over the whole step, then completion.

use crate::collision::RelativeMotion;
use crate::drive::{self, Twist};
use crate::field::Field;
use crate::math::{clamp_norm, is_finite, scaled_norm, Mat2, Real, Vec2};
use crate::obstacle::{ObstacleSpec, ObstacleState, TargetState};
use crate::planner::{Command, CommandFlags, CompletionRule, Observation, Planner};
use crate::robot::{DiffDrive, Drive, RobotParams, RobotState};
use crate::scenario::Scenario;
use crate::sensing::{Sensing, Sensor};

/// How the robot's centre moves over one step.
#[derive(Debug, Clone, Copy)]
enum StepPath {
    /// The holonomic robot: constant acceleration.
    Parabola(Vec2),
    /// The unicycle: an arc from `heading` at `twist`.
    Arc(Real, Twist),
}

/// The body's motion over one step.
#[derive(Clone, Copy)]
struct BodyMotion {
    path: StepPath,
    p0: Vec2,
    v0: Vec2,
    h0: Real,
    h1: Real,
    dt: Real,
    /// How far the centre can move over the step.
    sweep: Real,
}

impl BodyMotion {
    /// The pose `u` of the way through the step (`turn`: the heading's change).
    fn pose(&self, u: Real, turn: Real) -> (Vec2, Real) {
        let t = u * self.dt;
        match self.path {
            StepPath::Parabola(acc) => (self.p0 + self.v0 * t + acc * (0.5 * t * t), self.h0 + turn * u),
            StepPath::Arc(heading, twist) => drive::integrate(self.p0, heading, twist, t),
        }
    }
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    Reached,
    Collided,
    TimedOut,
}

impl Outcome {
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Reached => "reached",
            Outcome::Collided => "collided",
            Outcome::TimedOut => "timed_out",
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Simulator options that are not part of the physical scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// End the episode at the first contact (the default, and the BARN rule). Off, the robot
    /// drives on through obstacles, as the report's code does, and the contact is recorded.
    pub stop_on_collision: bool,
    /// When completion is tested; the report's own loop tests before the move.
    pub completion: CompletionRule,
    /// Overrides the scenario's step limit.
    pub max_steps: Option<u64>,
    /// Steps the episode runs on after the robot first arrives (0: it ends on arrival, the
    /// chapter 8 rule). The report watches its chapter 7 runs past arrival; a contact in the
    /// window makes the outcome `Collided`. The step limit still applies.
    pub settle_steps: u64,
    /// How the task's time is measured and arrival tested ([`Clock`]).
    pub clock: Clock,
    /// Steps before the planner first commands (a controller that comes up late): the robot
    /// stays at rest and the world moves on. Default 0.
    pub control_delay_steps: u64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            stop_on_collision: true,
            completion: CompletionRule::AfterStep,
            max_steps: None,
            settle_steps: 0,
            clock: Clock::Episode,
            control_delay_steps: 0,
        }
    }
}

/// How an episode's time is measured and its arrival tested.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Clock {
    /// From the episode's start; arrival tested as [`SimConfig::completion`] says (every step).
    #[default]
    Episode,
    /// The BARN challenge's `run.py`: the clock starts at the first step the robot is
    /// `start_distance` from where it started (waiting at the start is free), arrival is
    /// tested only every `check_period` from then, on the state at that instant, and the
    /// time is the check's; the step limit counts from the clock's start. A contact at any
    /// time up to the arrival check fails the run, as `run.py`'s collision count does.
    Challenge { start_distance: Real, check_period: Real },
}

impl Clock {
    /// `run.py`'s: 0.1 m of motion, a check every 0.1 s.
    pub const CHALLENGE: Clock = Clock::Challenge { start_distance: 0.1, check_period: 0.1 };
}

/// The state after one step (or the initial state, `step == 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord {
    pub step: u64,
    pub t: Real,
    pub position: Vec2,
    pub velocity: Vec2,
    /// The acceleration that took the previous state to this one, `Δv/dt` (zero at step 0).
    /// It includes the effect of the speed clamp.
    pub acceleration: Vec2,
    /// The control force applied, after the `τ0` limit.
    pub tau: Vec2,
    pub distance_to_target: Real,
    /// Smallest surface-to-surface distance to a real obstacle at this instant, `None` when
    /// there is no obstacle.
    pub clearance: Option<Real>,
    pub flags: CommandFlags,
}

/// Every step of an episode.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub dt: Real,
    pub records: Vec<StepRecord>,
}

impl Trace {
    #[must_use]
    pub fn new() -> Self {
        Trace::default()
    }

    /// Empties the trace but keeps its memory, for reuse across episodes.
    pub fn clear(&mut self) {
        self.records.clear();
    }

    pub fn speeds(&self) -> impl Iterator<Item = Real> + '_ {
        self.records.iter().map(|r| r.velocity.norm())
    }
}

/// What the simulator concluded about an episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeResult {
    pub outcome: Outcome,
    pub steps: u64,
    pub reached: bool,
    pub collided: bool,
    pub first_collision_step: Option<u64>,
    /// Smallest surface clearance over the whole episode, swept between samples.
    pub min_clearance: Option<Real>,
    /// Time the robot spent outside the field, s (post-step samples).
    pub time_outside_field: Real,
    /// Commands that were not finite and were replaced by zero force.
    pub invalid_commands: u64,
    pub final_distance: Real,
    /// The step at which the robot first came within the completion tolerance: the end of
    /// the task, which is `steps` unless the episode ran on for a settling window.
    pub arrival_step: Option<u64>,
    /// Under [`Clock::Challenge`]: the step its clock started, and the time of arrival on it.
    pub clock_start_step: Option<u64>,
    pub clocked_arrival: Option<Real>,
}

/// An upper bound of how far an obstacle moves in one step (continuous motion).
fn step_sweep_bound(o: &ObstacleSpec, dt: Real) -> Real {
    match &o.motion {
        crate::obstacle::Motion::ConstantVelocity { velocity } => Vec2::from(*velocity).norm() * dt * (1.0 + 1e-9),
        // The hodograph of a Hermite segment with finite-difference tangents stays within five
        // times the largest keyframe-to-keyframe speed.
        crate::obstacle::Motion::Keyframes { keys, .. } => {
            let speed = keys
                .windows(2)
                .filter(|w| w[1][0] > w[0][0])
                .map(|w| ((w[1][1] - w[0][1]).hypot(w[1][2] - w[0][2])) / (w[1][0] - w[0][0]))
                .fold(0.0, Real::max);
            5.0 * speed * dt + 1e-12
        }
    }
}

/// A simulator's memory kept from one episode to the next, so that a worker running many
/// episodes allocates for the simulator only while its scenes grow ([`Simulator::run_with`]).
#[derive(Debug, Clone, Default)]
pub struct SimBuffers {
    obstacles: Vec<ObstacleState>,
    obstacle_sweep: Vec<Real>,
}

/// A running episode.
///
/// Most users call [`Simulator::run`]; stepping by hand gives access to the world state
/// between steps (for plots of moving obstacles, for instance).
#[derive(Debug, Clone)]
pub struct Simulator<'s> {
    scenario: &'s Scenario,
    params: RobotParams,
    inverse_inertia: Mat2,
    rule: CompletionRule,
    config: SimConfig,
    limit: u64,
    robot: RobotState,
    target: TargetState,
    obstacles: Vec<ObstacleState>,
    /// An upper bound of how far each obstacle moves in one step.
    obstacle_sweep: Vec<Real>,
    step: u64,
    finished: Option<Outcome>,
    reached: bool,
    arrival_step: Option<u64>,
    first_collision_step: Option<u64>,
    min_clearance: Option<Real>,
    outside_steps: u64,
    invalid_commands: u64,
    /// The distance to the target at the current state.
    distance: Real,
    drive: Drive,
    /// The lidar and its perception, when the planner sees only a scan.
    sensor: Option<Box<Sensor>>,
    /// Steps per planner step (`robot.control_period`), the step of the next planner step
    /// (a counter, not a division per step), and the command held in between.
    control_steps: u64,
    next_control: u64,
    held: Command,
    /// The body for collisions, when it is not the disc, and its circumradius.
    footprint: Option<(&'s crate::footprint::Footprint, Real)>,
    /// Under [`Clock::Challenge`]: the step the clock started and the next check's number.
    clock_start: Option<u64>,
    next_check: u64,
    clocked_arrival: Option<Real>,
    /// The step limit as configured (under the challenge's clock it counts from its start).
    base_limit: u64,
}

impl<'s> Simulator<'s> {
    /// Starts an episode of `scenario` and resets `planner` on its initial observation.
    ///
    /// The scenario is assumed valid ([`Scenario::validate`]).
    pub fn new<P: Planner + ?Sized>(scenario: &'s Scenario, planner: &mut P, config: SimConfig) -> Self {
        Simulator::new_in(scenario, planner, config, SimBuffers::default())
    }

    /// [`Simulator::new`] in the memory of an earlier episode's simulator
    /// ([`Simulator::into_buffers`]).
    pub fn new_in<P: Planner + ?Sized>(
        scenario: &'s Scenario,
        planner: &mut P,
        config: SimConfig,
        buffers: SimBuffers,
    ) -> Self {
        let SimBuffers { mut obstacles, mut obstacle_sweep } = buffers;
        obstacles.clear();
        obstacles.extend(scenario.obstacles.iter().map(ObstacleSpec::initial_state));
        obstacle_sweep.clear();
        obstacle_sweep.extend(scenario.obstacles.iter().map(|o| step_sweep_bound(o, scenario.dt)));
        let params = scenario.robot.params();
        let inverse_inertia = params.inertia.try_inverse().unwrap_or_else(Mat2::identity);
        let limit = config.max_steps.unwrap_or_else(|| scenario.step_limit());
        // A controller that is not up yet holds the robot at rest (a zero twist for a unicycle).
        let held = if config.control_delay_steps > 0 {
            Command { twist: Some(Twist::default()), ..Command::force(Vec2::zeros()) }
        } else {
            Command::force(Vec2::zeros())
        };
        let mut sim = Simulator {
            scenario,
            params,
            inverse_inertia,
            rule: config.completion,
            config,
            limit,
            robot: scenario.robot.start_state_towards(Vec2::from(scenario.target.position)),
            target: scenario.target.initial_state(),
            obstacles,
            obstacle_sweep,
            step: 0,
            finished: None,
            reached: false,
            arrival_step: None,
            first_collision_step: None,
            min_clearance: None,
            outside_steps: 0,
            invalid_commands: 0,
            distance: 0.0,
            drive: scenario.robot.drive,
            sensor: match &scenario.sensing {
                Sensing::Exact => None,
                Sensing::Lidar(s) => Some(Box::new(Sensor::new(s))),
            },
            control_steps: scenario.control_steps(),
            next_control: config.control_delay_steps,
            held,
            footprint: scenario.robot.footprint.as_ref().map(|f| (f, f.circumradius())),
            clock_start: None,
            next_check: 0,
            clocked_arrival: None,
            base_limit: limit,
        };
        sim.sense();
        planner.reset(&sim.observation());
        sim.distance = sim.distance_to_target();
        sim.min_clearance = sim.clearance();
        if sim.rule == CompletionRule::AfterStep
            && sim.config.clock == Clock::Episode
            && sim.distance_to_target() <= scenario.completion_tolerance
        {
            sim.reached = true;
            sim.arrival_step = Some(0);
            if config.settle_steps == 0 {
                sim.finished = Some(Outcome::Reached);
            }
        }
        if sim.min_clearance.is_some_and(|c| c < 0.0) {
            sim.first_collision_step = Some(0);
            if config.stop_on_collision {
                sim.finished = Some(Outcome::Collided);
            }
        }
        sim
    }

    /// What the planner sees now.
    #[must_use]
    pub fn observation(&self) -> Observation<'_> {
        Observation {
            step: self.step,
            time: self.step as Real * self.scenario.dt,
            dt: self.control_period(),
            robot: self.robot,
            limits: &self.params,
            target: self.target,
            obstacles: match &self.sensor {
                Some(sensor) => sensor.perceived(),
                None => &self.obstacles,
            },
            field: self.scenario.sensing.field_known().then_some(&self.scenario.field),
            path: &[],
        }
    }

    #[must_use]
    pub fn robot(&self) -> RobotState {
        self.robot
    }
    #[must_use]
    pub fn target(&self) -> TargetState {
        self.target
    }
    /// The true obstacles (what a planner is given may differ: [`Simulator::sensor`]).
    #[must_use]
    pub fn obstacles(&self) -> &[ObstacleState] {
        &self.obstacles
    }
    /// The lidar and what it perceived last, when the scenario senses by lidar.
    #[must_use]
    pub fn sensor(&self) -> Option<&Sensor> {
        self.sensor.as_deref()
    }

    /// Scans the world as it is now, when there is a lidar.
    fn sense(&mut self) {
        let period = self.control_period();
        if let Some(sensor) = &mut self.sensor {
            sensor.sense(self.robot.position, self.robot.heading, &self.obstacles, period);
        }
    }

    /// The time between planner steps, s: the step's `dt` times [`Scenario::control_steps`].
    #[must_use]
    pub fn control_period(&self) -> Real {
        self.scenario.dt * self.control_steps as Real
    }

    /// Whether the planner steps (and the lidar scans for it) at the current state.
    fn controls_now(&self) -> bool {
        self.step == self.next_control
    }

    /// Whether the next [`Simulator::step`] asks the planner for a command: a loop that
    /// commands from outside (a learning environment) steps until this holds again.
    #[must_use]
    pub fn awaits_command(&self) -> bool {
        self.controls_now()
    }
    #[must_use]
    pub fn params(&self) -> &RobotParams {
        &self.params
    }
    #[must_use]
    pub fn field(&self) -> &Field {
        &self.scenario.field
    }
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// `Some` once the episode is over.
    #[must_use]
    pub fn finished(&self) -> Option<Outcome> {
        self.finished
    }

    /// The record of the current state, as it stands before any step is taken.
    #[must_use]
    pub fn initial_record(&self) -> StepRecord {
        StepRecord {
            step: self.step,
            t: self.step as Real * self.scenario.dt,
            position: self.robot.position,
            velocity: self.robot.velocity,
            acceleration: Vec2::zeros(),
            tau: Vec2::zeros(),
            distance_to_target: self.distance_to_target(),
            clearance: self.clearance(),
            flags: CommandFlags::NONE,
        }
    }

    fn distance_to_target(&self) -> Real {
        scaled_norm(self.target.position - self.robot.position)
    }

    fn clearance(&self) -> Option<Real> {
        let p = self.robot.position;
        let r = self.params.radius;
        match self.footprint {
            Some((f, _)) => self
                .obstacles
                .iter()
                .map(|o| f.distance(p, self.robot.heading, o.position) - o.radius)
                .min_by(Real::total_cmp),
            None => self.obstacles.iter().map(|o| (o.position - p).norm() - o.radius - r).min_by(Real::total_cmp),
        }
    }

    /// Takes one step. Call only while [`Simulator::finished`] is `None`.
    pub fn step<P: Planner + ?Sized>(&mut self, planner: &mut P) -> StepRecord {
        let dt = self.scenario.dt;
        // Between planner steps the robot holds the last command; its flags belong to the
        // planner step that raised them.
        let command = if self.controls_now() {
            self.held = planner.command(&self.observation());
            self.next_control += self.control_steps;
            self.held
        } else {
            Command { flags: CommandFlags::NONE, ..self.held }
        };
        // Before the move, robot and target are where the last record left them.
        let pre_distance = self.distance;

        let mut tau = command.tau;
        if !is_finite(tau) {
            self.invalid_commands += 1;
            tau = Vec2::zeros();
        }
        let tau = clamp_norm(tau, self.params.tau0);
        let p0 = self.robot.position;
        let v0 = self.robot.velocity;
        let h0 = self.robot.heading;
        let (path, robot_sweep) = match self.drive {
            Drive::Holonomic => {
                let acc = clamp_norm(self.inverse_inertia * (tau - self.params.body_force), self.params.a_max);
                self.move_holonomic(acc, dt);
                // How far the relative position can move over the step, apart from the
                // obstacle's own motion: |v₀|·dt + ½|a|·dt².
                (StepPath::Parabola(acc), v0.norm() * dt + 0.5 * acc.norm() * dt * dt)
            }
            Drive::Differential(d) => {
                let twist = self.move_unicycle(&d, tau, command.twist, dt);
                (StepPath::Arc(self.robot.heading - twist.omega * dt, twist), twist.v.abs() * dt)
            }
        };
        let v1 = self.robot.velocity;

        // Swept clearance over the step, against each obstacle's motion during it, and the
        // clearance at the new sample. Both loops over obstacles work in squared distances and
        // take a square root only for an obstacle that can lower the minimum found so far.
        let motion = BodyMotion { path, p0, v0, h0, h1: self.robot.heading, dt, sweep: robot_sweep };
        let step_min = self.min_clearance.unwrap_or(Real::INFINITY);
        let (step_min, sample_min) = match self.footprint {
            Some((body, body_reach)) => self.move_obstacles_past_body(body, body_reach, &motion, step_min),
            None => self.move_obstacles_past_disc(&motion, step_min),
        };
        if !self.obstacles.is_empty() {
            self.min_clearance = Some(step_min);
        }
        self.target.position += self.target.velocity * dt;
        self.step += 1;
        if self.controls_now() {
            self.sense();
        }

        let record = StepRecord {
            step: self.step,
            t: self.step as Real * dt,
            position: self.robot.position,
            velocity: self.robot.velocity,
            acceleration: (v1 - v0) / dt,
            tau,
            distance_to_target: self.distance_to_target(),
            clearance: (!self.obstacles.is_empty()).then_some(sample_min),
            flags: command.flags,
        };
        self.distance = record.distance_to_target;
        if !self.scenario.field.contains(self.robot.position) {
            self.outside_steps += 1;
        }
        if step_min < 0.0 && self.first_collision_step.is_none() {
            self.first_collision_step = Some(self.step);
        }
        let done_reaching = match self.config.clock {
            Clock::Episode => match self.rule {
                CompletionRule::AfterStep => record.distance_to_target <= self.scenario.completion_tolerance,
                CompletionRule::BeforeStep => pre_distance <= self.scenario.completion_tolerance,
            },
            Clock::Challenge { start_distance, check_period } => {
                self.challenge_check(start_distance, check_period, record.distance_to_target)
            }
        };
        if done_reaching && !self.reached {
            self.reached = true;
            self.arrival_step = Some(self.step);
        }
        let settled = self.arrival_step.is_some_and(|a| self.step >= a.saturating_add(self.config.settle_steps));
        if self.first_collision_step.is_some() && self.config.stop_on_collision {
            self.finished = Some(Outcome::Collided);
        } else if settled || (self.reached && self.step >= self.limit) {
            self.finished =
                Some(if self.first_collision_step.is_some() { Outcome::Collided } else { Outcome::Reached });
        } else if self.step >= self.limit {
            self.finished =
                Some(if self.first_collision_step.is_some() { Outcome::Collided } else { Outcome::TimedOut });
        }
        record
    }

    /// The challenge clock's step ([`Clock::Challenge`]): starts it once the robot has moved
    /// `start_distance`, then tests arrival at each check that falls within this step's
    /// instant `[k·dt, (k+1)·dt)`. Returns whether a check found the robot arrived.
    fn challenge_check(&mut self, start_distance: Real, check_period: Real, distance: Real) -> bool {
        let dt = self.scenario.dt;
        if self.clock_start.is_none()
            && (self.robot.position - Vec2::from(self.scenario.robot.position)).norm() >= start_distance
        {
            self.clock_start = Some(self.step);
            self.limit = self.step.saturating_add(self.base_limit);
        }
        let Some(start) = self.clock_start else { return false };
        let mut arrived = false;
        loop {
            let at = start as Real * dt + self.next_check as Real * check_period;
            if at >= (self.step + 1) as Real * dt {
                break;
            }
            if !arrived && !self.reached && distance <= self.scenario.completion_tolerance {
                arrived = true;
                self.clocked_arrival = Some(self.next_check as Real * check_period);
            }
            self.next_check += 1;
        }
        arrived
    }

    /// Moves the obstacles over a step against the disc: the smallest surface distance to
    /// each obstacle over the whole step, exactly (to rounding), and at the step's end.
    /// Returns the episode's minimum so far and the end sample's.
    #[inline]
    fn move_obstacles_past_disc(&mut self, m: &BodyMotion, mut step_min: Real) -> (Real, Real) {
        let BodyMotion { path, p0, v0, dt, sweep: robot_sweep, .. } = *m;
        let reach = self.params.radius;
        let p1 = self.robot.position;
        let mut sample_min = Real::INFINITY;
        for ((state, spec), sweep) in self.obstacles.iter_mut().zip(&self.scenario.obstacles).zip(&self.obstacle_sweep)
        {
            let c0 = state.position;
            let continuous = spec.advance(state, dt, (self.step + 1) as Real * dt);
            let moved = if continuous { state.position - c0 } else { Vec2::zeros() };
            let combined = state.radius + reach;
            let start = (c0 - p0).norm_squared();
            // Lower bound of the distance over the step: |a| − |Δc| − robot_sweep.
            let slack = step_min + combined + robot_sweep + sweep;
            if continuous && slack > 0.0 && start < slack * slack {
                match path {
                    StepPath::Parabola(acc) => {
                        let motion = RelativeMotion::new(p0, v0, acc, c0, moved / dt, dt);
                        if motion.chord_lower_bound() - combined < step_min {
                            step_min = step_min.min(motion.min_distance() - combined);
                        }
                    }
                    StepPath::Arc(heading, twist) => {
                        // The arc departs from its chord by at most its sagitta, |v|·dt·|ω·dt|/8.
                        let chord = RelativeMotion::new(p0, (p1 - p0) / dt, Vec2::zeros(), c0, moved / dt, dt);
                        let sagitta = (twist.v * dt * twist.omega * dt).abs() / 8.0;
                        if chord.chord_lower_bound() - sagitta - combined < step_min {
                            let d = drive::arc_min_distance(p0, heading, twist, c0, moved / dt, dt);
                            step_min = step_min.min(d - combined);
                        }
                    }
                }
            }
            let end = (state.position - p1).norm_squared();
            let bound = sample_min + combined;
            if !(bound > 0.0 && end >= bound * bound) {
                sample_min = sample_min.min(end.sqrt() - combined);
            }
        }
        (step_min, sample_min)
    }

    /// Moves the obstacles over a step against a body that is not a disc: the smallest
    /// signed distance from the body to each obstacle, sampled along the step at least every
    /// centimetre of relative motion (so a graze shallower than about half a centimetre can
    /// pass unseen), and at the step's end. Returns the episode's minimum so far and the
    /// end sample's.
    fn move_obstacles_past_body(
        &mut self,
        body: &crate::footprint::Footprint,
        body_reach: Real,
        m: &BodyMotion,
        mut step_min: Real,
    ) -> (Real, Real) {
        const SPACING: Real = 0.01;
        let p1 = self.robot.position;
        let turn = (m.h1 - m.h0 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        let mut sample_min = Real::INFINITY;
        let t1 = (self.step + 1) as Real * m.dt;
        for ((state, spec), sweep) in self.obstacles.iter_mut().zip(&self.scenario.obstacles).zip(&self.obstacle_sweep)
        {
            let c0 = state.position;
            let continuous = spec.advance(state, m.dt, t1);
            let moved = if continuous { state.position - c0 } else { Vec2::zeros() };
            let combined = state.radius + body_reach;
            let relative = m.sweep + sweep + body_reach * turn.abs();
            let slack = step_min + combined + relative;
            if continuous && slack > 0.0 && (c0 - m.p0).norm_squared() < slack * slack {
                let n = (relative / SPACING).ceil().clamp(1.0, 1024.0) as u64;
                for i in 0..=n {
                    let u = i as Real / n as Real;
                    let (p, h) = m.pose(u, turn);
                    step_min = step_min.min(body.distance(p, h, c0 + moved * u) - state.radius);
                }
            }
            if (state.position - p1).norm() - combined < sample_min {
                sample_min = sample_min.min(body.distance(p1, m.h1, state.position) - state.radius);
            }
        }
        (step_min, sample_min)
    }

    /// The report's `Movement` for the holonomic robot: constant acceleration over the step,
    /// then the speed clamp. With a lidar the robot faces the way it moves.
    fn move_holonomic(&mut self, acc: Vec2, dt: Real) {
        let p0 = self.robot.position;
        let v0 = self.robot.velocity;
        let displacement = v0 * dt + (0.5 * acc) * (dt * dt);
        let mut v1 = v0 + acc * dt;
        let speed = scaled_norm(v1);
        if speed >= self.params.v_max {
            v1 = (v1 / speed) * self.params.v_max;
        }
        self.robot.position = p0 + displacement;
        self.robot.velocity = v1;
        if self.sensor.is_some() && v1 != Vec2::zeros() {
            self.robot.heading = v1.y.atan2(v1.x);
        }
    }

    /// The unicycle's step ([`crate::drive`]): the planner's twist, or the adapter's for its
    /// force, within the limits, then the exact arc. Returns the twist applied.
    fn move_unicycle(&mut self, d: &DiffDrive, tau: Vec2, twist: Option<Twist>, dt: Real) -> Twist {
        let heading = self.robot.heading;
        let e = drive::unit(heading);
        let current = Twist { v: self.robot.velocity.dot(&e), omega: self.robot.yaw_rate };
        let wanted = twist.unwrap_or_else(|| {
            drive::twist_for_force(&self.params, &self.inverse_inertia, d, heading, self.robot.velocity, tau, dt)
        });
        let applied = drive::limit(current, wanted, d, self.params.v_max, self.params.a_max, dt);
        let (p1, h1) = drive::integrate(self.robot.position, heading, applied, dt);
        self.robot.position = p1;
        self.robot.heading = h1;
        self.robot.velocity = drive::unit(h1) * applied.v;
        self.robot.yaw_rate = applied.omega;
        applied
    }

    /// The result so far (final once [`Simulator::finished`] is `Some`).
    #[must_use]
    pub fn result(&self) -> EpisodeResult {
        EpisodeResult {
            outcome: self.finished.unwrap_or(Outcome::TimedOut),
            steps: self.step,
            reached: self.reached,
            collided: self.first_collision_step.is_some(),
            first_collision_step: self.first_collision_step,
            min_clearance: self.min_clearance,
            time_outside_field: self.outside_steps as Real * self.scenario.dt,
            invalid_commands: self.invalid_commands,
            final_distance: self.distance_to_target(),
            arrival_step: self.arrival_step,
            clock_start_step: self.clock_start,
            clocked_arrival: self.clocked_arrival,
        }
    }

    /// Runs to the end, appending every state (the initial one first) to `trace`.
    pub fn run_to_end<P: Planner + ?Sized>(&mut self, planner: &mut P, trace: &mut Trace) -> EpisodeResult {
        trace.dt = self.scenario.dt;
        trace.records.push(self.initial_record());
        while self.finished.is_none() {
            let record = self.step(planner);
            trace.records.push(record);
        }
        self.result()
    }

    /// Runs a whole episode of `scenario` with `planner`, filling `trace` (cleared first).
    pub fn run<P: Planner + ?Sized>(
        scenario: &Scenario,
        planner: &mut P,
        config: SimConfig,
        trace: &mut Trace,
    ) -> EpisodeResult {
        Simulator::run_with(scenario, planner, config, trace, &mut SimBuffers::default())
    }

    /// [`Simulator::run`] in `buffers`, which keep the simulator's memory for the next episode.
    pub fn run_with<P: Planner + ?Sized>(
        scenario: &Scenario,
        planner: &mut P,
        config: SimConfig,
        trace: &mut Trace,
        buffers: &mut SimBuffers,
    ) -> EpisodeResult {
        trace.clear();
        let mut sim = Simulator::new_in(scenario, planner, config, std::mem::take(buffers));
        let result = sim.run_to_end(planner, trace);
        *buffers = sim.into_buffers();
        result
    }

    /// The simulator's memory, for the next episode's ([`Simulator::new_in`]).
    #[must_use]
    pub fn into_buffers(self) -> SimBuffers {
        SimBuffers { obstacles: self.obstacles, obstacle_sweep: self.obstacle_sweep }
    }
}
