#![doc = include_str!("../README.md")]
//!
//! ```
//! use mppi::{Mppi, MppiConfig};
//! use world::{ObstacleSpec, Outcome, Scenario, SimConfig, Simulator, Trace, VelocityControl};
//!
//! let mut scenario = Scenario::report("one obstacle", vec![ObstacleSpec::fixed(2.2, 1.9, 0.4)]);
//! scenario.robot.v_max = 1.0;
//! let config = MppiConfig { batch_size: 400, ..MppiConfig::default() };
//! let mut planner = VelocityControl::new(Mppi::new(config));
//! let result = Simulator::run(&scenario, &mut planner, SimConfig::default(), &mut Trace::new());
//! assert_eq!(result.outcome, Outcome::Reached);
//! ```

mod clearance;
mod config;
mod critics;
mod optimizer;
mod path;

use world::{
    CommandFlags, Drive, FlagName, Observation, ObstacleState, Ranges, Real, Vec2, VelocityCommand, VelocityPlanner,
};

pub use clearance::{inflation_cost, Clearance, CostTable};
pub use config::{
    Constraint, Cost, Critics, Goal, GoalAngle, Inflation, Moving, MppiConfig, Obstacles, PathAlign, PathAngle,
    PathFollow, PreferForward,
};
pub use critics::{score, Scene, Scratch};
pub use optimizer::{softmax, Batch, Limits, Optimizer, State};
pub use path::LocalPath;

/// The flags of this planner's steps.
pub mod flags {
    use world::CommandFlags;
    /// Every sample collided: the sequence was reset and optimised again (Nav2's fallback).
    pub const FALLBACK: CommandFlags = CommandFlags(1);
    /// Every sample collided after the fallback too; the least bad solution was taken.
    pub const NO_VALID: CommandFlags = CommandFlags(2);
}

const FLAG_NAMES: &[FlagName] = &[(flags::FALLBACK, "fallback"), (flags::NO_VALID, "no-valid-control")];

/// Nav2's MPPI controller behind the `VelocityPlanner` boundary.
#[derive(Debug, Clone)]
pub struct Mppi {
    config: MppiConfig,
    optimizer: Optimizer,
    path: LocalPath,
    clearance: Clearance,
    cost_table: CostTable,
    movers: Vec<ObstacleState>,
    straight: [Vec2; 2],
    scratch: Scratch,
    /// The last command, in the model's axes (Nav2 predicts the speed towards it).
    last_command: [Real; 3],
}

impl Mppi {
    #[must_use]
    pub fn new(config: MppiConfig) -> Mppi {
        Mppi {
            config,
            optimizer: Optimizer::default(),
            path: LocalPath::default(),
            clearance: Clearance::default(),
            cost_table: CostTable::default(),
            movers: Vec::new(),
            straight: [Vec2::zeros(); 2],
            scratch: Scratch::default(),
            last_command: [0.0; 3],
        }
    }

    #[must_use]
    pub fn config(&self) -> &MppiConfig {
        &self.config
    }

    /// The optimizer after the last cycle: its batch (trajectories, costs), sequence, weights.
    #[must_use]
    pub fn optimizer(&self) -> &Optimizer {
        &self.optimizer
    }

    /// The local path of the last cycle.
    #[must_use]
    pub fn local_path(&self) -> &LocalPath {
        &self.path
    }

    /// The motion model's limits for the robot `obs` describes.
    #[must_use]
    pub fn limits(&self, obs: &Observation<'_>) -> Limits {
        let p = obs.limits;
        let ax = self.config.ax_max.unwrap_or(p.a_max);
        match p.drive {
            Drive::Differential(d) => Limits {
                vx_min: self.config.vx_min.unwrap_or(if d.reverse { -0.35 } else { 0.0 }).max(-p.v_max),
                vx_max: p.v_max,
                vy_max: 0.0,
                wz_max: self.config.wz_max.min(d.omega_max),
                ax_max: ax,
                ax_min: -ax,
                az_max: self.config.az_max.min(d.alpha_max),
            },
            Drive::Holonomic => Limits {
                vx_min: -p.v_max,
                vx_max: p.v_max,
                vy_max: p.v_max,
                wz_max: 0.0,
                ax_max: ax,
                ax_min: -ax,
                az_max: 0.0,
            },
        }
    }

    /// The robot now, its speed predicted one period towards the last command (Nav2's
    /// `prepare`, closed loop).
    fn state(&self, obs: &Observation<'_>, holonomic: bool) -> State {
        let l = self.optimizer.limits;
        let r = obs.robot;
        let dt = obs.dt;
        let c = self.last_command;
        if holonomic {
            let near = |now: Real, cmd: Real| cmd.clamp(now - dt * l.ax_max, now + dt * l.ax_max);
            State { position: r.position, yaw: 0.0, speed: [near(r.velocity.x, c[0]), near(r.velocity.y, c[1]), 0.0] }
        } else {
            let v = r.velocity.dot(&world::drive::unit(r.heading));
            State {
                position: r.position,
                yaw: r.heading,
                speed: [
                    c[0].clamp(v + dt * l.ax_min, v + dt * l.ax_max),
                    0.0,
                    c[2].clamp(r.yaw_rate - dt * l.az_max, r.yaw_rate + dt * l.az_max),
                ],
            }
        }
    }

    /// The costmap's reach round the robot: the horizon at top speed, and the inflation.
    fn grid_half(&self, v_max: Real) -> Real {
        let c = &self.config;
        let inflation = c.critics.cost.inflation.inflation_radius.max(c.critics.obstacles.inflation.inflation_radius);
        // Bounded: an absurd top speed must not ask for an absurd grid (beyond 25 m the
        // trajectories read free space).
        (1.25 * v_max * c.time_steps as Real * c.model_dt + inflation + 0.5).clamp(1.0, 25.0)
    }

    /// One cycle: the local path and costmap, the optimisation (and Nav2's one retry from a
    /// cleared sequence when every sample collides), the command.
    fn cycle(&mut self, obs: &Observation<'_>) -> ([Real; 3], CommandFlags) {
        let holonomic = !matches!(obs.limits.drive, Drive::Differential(_));
        let state = self.state(obs, holonomic);
        let c = self.config;
        let shift = (obs.dt - c.model_dt).abs() < 1e-6;
        self.straight = [obs.robot.position, obs.target.position];
        let global: &[Vec2] = if obs.path.len() >= 2 { obs.path } else { &self.straight };
        self.path.build(obs.robot.position, global, c.path_resolution, c.prune_distance);
        let moving = c.critics.moving;
        let is_mover = |o: &ObstacleState| moving.enabled && o.velocity.norm() >= moving.min_speed;
        self.movers.clear();
        self.movers.extend(obs.obstacles.iter().filter(|o| is_mover(o)));
        let reach = c.critics.cost.inflation.inflation_radius.max(c.critics.obstacles.inflation.inflation_radius);
        self.clearance.stamp(obs.robot.position, obs.obstacles, reach, &self.cost_table, |o| !is_mover(o));
        let radius = obs.limits.radius;
        let (clearance, movers) = (&self.clearance, &self.movers);
        self.path.mark(|p| {
            clearance.at(p.x, p.y) > radius && movers.iter().all(|m| (m.position - p).norm() - m.radius > radius)
        });
        let scene = Scene {
            state,
            holonomic,
            limits: self.optimizer.limits,
            model_dt: c.model_dt,
            robot_radius: radius,
            clearance: &self.clearance,
            costs: &self.cost_table,
            movers: &self.movers,
            mover_steps: c.critics.moving.steps_seen(c.time_steps, c.model_dt),
            mover_growth: c.critics.moving.growth,
            later_collisions_cheaper: c.critics.moving.later_collisions_cheaper,
            path: &self.path,
            goal: obs.target.position,
        };
        let mut flags = CommandFlags::NONE;
        for attempt in 0..2 {
            let mut failed = false;
            for _ in 0..c.iteration_count {
                if c.regenerate_noises {
                    self.optimizer.draw_noise(&c);
                }
                self.optimizer.roll_out(&c, &state, obs.dt, shift);
                let mut costs = std::mem::take(&mut self.optimizer.batch.costs);
                failed = score(&c.critics, &scene, &self.optimizer.batch, &mut self.scratch, &mut costs);
                self.optimizer.batch.costs = costs;
                self.optimizer.update(&c, &state, obs.dt, shift);
            }
            if !failed {
                break;
            }
            if attempt == 0 {
                flags = flags::FALLBACK;
                self.optimizer.clear_sequence();
            } else {
                flags = flags::NO_VALID;
            }
        }
        let command = self.optimizer.command(shift);
        self.last_command = command;
        if shift {
            self.optimizer.shift();
        }
        (command, flags)
    }
}

impl world::PlannerInfo for Mppi {
    fn name(&self) -> &str {
        "mppi"
    }

    fn ranges(&self) -> Ranges {
        Ranges { fixed_reach: None, influence: self.config.critics.cost.inflation.inflation_radius }
    }

    fn flag_names(&self) -> &'static [FlagName] {
        FLAG_NAMES
    }

    /// Its samples are judged in collision at contact with the robot's disc.
    fn plans_to_contact(&self) -> bool {
        true
    }
}

impl VelocityPlanner for Mppi {
    fn reset(&mut self, initial: &Observation<'_>) {
        let holonomic = !matches!(initial.limits.drive, Drive::Differential(_));
        let limits = self.limits(initial);
        self.optimizer.reset(&self.config, holonomic, limits);
        self.path.reserve(self.config.prune_distance, self.config.path_resolution);
        self.clearance.reserve(self.grid_half(initial.limits.v_max), self.config.costmap_resolution);
        self.movers.clear();
        self.movers.reserve(initial.obstacles.len() + 64);
        self.scratch.reserve(self.config.batch_size);
        let inflation = self.config.critics.cost.inflation;
        self.cost_table.build(initial.limits.radius, inflation.inflation_radius, inflation.cost_scaling_factor);
        self.last_command = [0.0; 3];
    }

    fn velocity(&mut self, obs: &Observation<'_>) -> VelocityCommand {
        let (c, flags) = self.cycle(obs);
        match obs.limits.drive {
            Drive::Differential(_) => VelocityCommand {
                velocity: world::drive::unit(obs.robot.heading) * c[0],
                flags,
                twist: Some(world::Twist { v: c[0], omega: c[2] }),
            },
            Drive::Holonomic => VelocityCommand { velocity: Vec2::new(c[0], c[1]), flags, twist: None },
        }
    }
}

impl world::PlannerConfig for MppiConfig {
    fn validate(&self) -> Result<(), world::ConfigError> {
        MppiConfig::validate(self)
    }
    fn build(&self) -> Box<dyn world::Planner + Send> {
        Box::new(world::VelocityControl::new(Mppi::new(*self)))
    }
}
