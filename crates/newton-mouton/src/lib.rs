#![doc = include_str!("../README.md")]

mod config;
mod field;
mod ghosts;
mod velocity;

pub use config::{MoutonConfig, ProximityMeasure, VelocityCap};
pub use field::{
    is_positive_definite, newton_direction, positive_definite_correction, Barrier, BarrierShape, TargetFunction,
};
pub use ghosts::virtual_obstacle;
pub use velocity::{velocity_change, VelocityCase};

use ::ghosts::{Ghost, GhostRule, PositionLog, StuckGhosts, WallGhost};
use world::planner::{Command, CommandFlags};
use world::{FlagName, Marker, MarkerKind, Mat2, Observation, Planner, Ranges, Real, Vec2};

/// The flags of this planner's steps in a trace.
pub mod flags {
    use world::CommandFlags;
    /// A local-minimum ghost obstacle is active.
    pub const GHOST: CommandFlags = CommandFlags(4);
    /// A virtual obstacle stands in for a moving one.
    pub const VIRTUAL_OBSTACLE: CommandFlags = CommandFlags(8);
    /// No Newton direction (an exact equilibrium, or arithmetic overflow in an extreme
    /// state): the robot brakes or holds still.
    pub const EQUILIBRIUM: CommandFlags = CommandFlags(16);
}

const FLAG_NAMES: &[FlagName] =
    &[(flags::GHOST, "ghost"), (flags::VIRTUAL_OBSTACLE, "virtual-obstacle"), (flags::EQUILIBRIUM, "equilibrium")];

/// What the planner decided in its last step, for plots and tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    /// The (unit) Newton direction, zero when undefined.
    pub direction: Vec2,
    /// The speed cap in force.
    pub v_cap: Real,
    pub case: VelocityCase,
    /// Sum of the real obstacles' penalty factors.
    pub total_penalty: Real,
}

impl Default for Diagnostics {
    fn default() -> Self {
        Diagnostics { direction: Vec2::zeros(), v_cap: 0.0, case: VelocityCase::Intersection, total_penalty: 0.0 }
    }
}

/// Mouton's Newton-direction planner.
#[derive(Debug, Clone)]
pub struct Mouton {
    config: MoutonConfig,
    /// Penalty factor of each real obstacle.
    penalties: Vec<Real>,
    /// Virtual obstacle standing in for each moving obstacle (radius = its combined radius).
    virtuals: Vec<Option<Vec2>>,
    wall_ghost: WallGhost,
    stuck_ghosts: StuckGhosts,
    log: PositionLog,
    /// Every ghost and virtual obstacle, refreshed each step, for [`world::PlannerInfo::markers`].
    ghost_view: Vec<Marker>,
    diagnostics: Diagnostics,
    /// `cos θ_c`, computed once per episode.
    critical_cos: Real,
}

impl Mouton {
    #[must_use]
    pub fn new(config: MoutonConfig) -> Self {
        let critical_cos = config.critical_angle.cos();
        Mouton {
            config,
            penalties: Vec::new(),
            virtuals: Vec::new(),
            wall_ghost: WallGhost::default(),
            stuck_ghosts: StuckGhosts::default(),
            log: PositionLog::default(),
            ghost_view: Vec::new(),
            diagnostics: Diagnostics::default(),
            critical_cos,
        }
    }

    #[must_use]
    pub fn config(&self) -> &MoutonConfig {
        &self.config
    }

    #[must_use]
    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diagnostics
    }

    /// The penalty factor of each real obstacle.
    #[must_use]
    pub fn penalties(&self) -> &[Real] {
        &self.penalties
    }

    /// The local-minimum ghosts placed so far (weight 0 once decayed).
    #[must_use]
    pub fn stuck_ghosts(&self) -> &[Ghost] {
        &self.stuck_ghosts.ghosts
    }

    /// The relevance criteria (14), (15) and proximity, and the penalty factor (16) or its
    /// decay, for every real obstacle. An obstacle with a virtual obstacle standing in for it
    /// this step is rated insignificant. Returns the sum of the penalty factors and the
    /// surface clearance of the nearest significant obstacle.
    fn update_penalties(&mut self, obs: &Observation<'_>) -> (Real, Real) {
        let frame = Frame::of(obs);
        let (mut total, mut nearest) = (0.0, Real::INFINITY);
        for ((penalty, virt), o) in self.penalties.iter_mut().zip(&self.virtuals).zip(obs.obstacles) {
            let reach = o.radius + obs.limits.radius;
            if virt.is_some() {
                *penalty = 0.0;
                continue;
            }
            match relevance(&self.config, self.critical_cos, &frame, o.position, o.velocity, reach) {
                Some(factor) => *penalty = factor,
                None => *penalty = (*penalty - self.config.penalty_decay).max(0.0),
            }
            if *penalty > 0.0 {
                total += *penalty;
                nearest = nearest.min((o.position - frame.p).norm() - reach);
            }
        }
        (total, nearest)
    }

    /// Each barrier of the total field (17): significant real obstacles, virtual obstacles,
    /// the local-minimum ghosts and the wall ghost.
    fn for_each_barrier(&self, obs: &Observation<'_>, mut f: impl FnMut(Barrier)) {
        let r = obs.limits.radius;
        let shape = self.config.barrier;
        for (penalty, o) in self.penalties.iter().zip(obs.obstacles) {
            if *penalty > 0.0 {
                f(Barrier { centre: o.position, reach: o.radius + r, weight: *penalty, shape });
            }
        }
        for (virt, o) in self.virtuals.iter().zip(obs.obstacles) {
            if let Some(c) = virt {
                f(Barrier { centre: *c, reach: o.radius + r, weight: 1.0, shape });
            }
        }
        for g in &self.stuck_ghosts.ghosts {
            if g.weight > 0.0 && g.is_placed() {
                let reach = g.radius + r;
                let weight = if self.config.ghost_penalty {
                    let frame = Frame::of(obs);
                    let rated = relevance(&self.config, self.critical_cos, &frame, g.position, Vec2::zeros(), reach);
                    g.weight * rated.unwrap_or(0.0)
                } else {
                    g.weight
                };
                if weight > 0.0 {
                    f(Barrier { centre: g.position, reach, weight, shape });
                }
            }
        }
        let g = &self.wall_ghost.ghost;
        if g.weight > 0.0 && g.is_placed() {
            f(Barrier { centre: g.position, reach: g.radius + r, weight: g.weight, shape });
        }
    }

    /// The field's gradient and Hessian at the robot, or the direction straight out of the
    /// barrier the robot is inside of.
    fn direction(&self, obs: &Observation<'_>) -> Option<Vec2> {
        let p = obs.robot.position;
        let target = TargetFunction::frozen_at(p, obs.target.position, self.config.target_weight_exponent);
        let (mut g, mut h) = target.gradient_hessian(p);
        let mut inside: Option<(Real, Vec2)> = None;
        self.for_each_barrier(obs, |b| match b.gradient_hessian(p) {
            Some((bg, bh)) => {
                g += bg;
                h += bh;
            }
            None => {
                let depth = b.margin(p);
                if inside.is_none_or(|(d, _)| depth < d) {
                    inside = Some((depth, p - b.centre));
                }
            }
        });
        if let Some((_, out)) = inside {
            return (out.norm() > 0.0).then(|| out.normalize());
        }
        newton_direction(g, symmetrise(h), self.config.hessian_margin).map(|n| n.normalize())
    }

    /// The lowered speed limit near significant obstacles (20), from the surface clearance of
    /// the nearest significant or virtual obstacle. Ghosts do not count: they are not there to
    /// be hit, and capping at them stalls the robot among its own ghosts.
    fn velocity_cap(&self, obs: &Observation<'_>, nearest: Real) -> Real {
        let v_max = obs.limits.v_max;
        if !nearest.is_finite() {
            return v_max;
        }
        match self.config.velocity_cap {
            VelocityCap::StoppingDistance => {
                // The speed from which braking at a_max, one Δv per step with the trapezoidal
                // position update, stops before the surface seen one step ahead:
                // v²/(2a) + v·dt/2 ≤ d − |v|·dt.
                let a = obs.limits.a_max;
                let half_step = 0.5 * a * obs.dt;
                let ahead = (nearest - obs.robot.velocity.norm() * obs.dt).max(0.0);
                v_max.min(-half_step + (half_step * half_step + 2.0 * a * ahead).sqrt())
            }
            VelocityCap::Linear { full_speed_distance } => v_max * (nearest.max(0.0) / full_speed_distance).min(1.0),
            VelocityCap::Off => v_max,
        }
    }

    fn refresh_ghost_view(&mut self, obs: &Observation<'_>) {
        self.ghost_view.clear();
        for (virt, o) in self.virtuals.iter().zip(obs.obstacles) {
            if let Some(c) = virt {
                self.ghost_view.push(Marker { kind: MarkerKind::VirtualObstacle, position: *c, radius: o.radius });
            }
        }
        for g in self.stuck_ghosts.ghosts.iter().chain(std::iter::once(&self.wall_ghost.ghost)) {
            if g.is_placed() && g.weight > 0.0 {
                self.ghost_view.push(Marker { kind: MarkerKind::Ghost, position: g.position, radius: g.radius });
            }
        }
    }
}

/// What the relevance criteria need of the robot, computed once per step.
#[derive(Debug, Clone, Copy)]
struct Frame {
    p: Vec2,
    v: Vec2,
    rho_t: Real,
    n_rt: Vec2,
}

impl Frame {
    fn of(obs: &Observation<'_>) -> Frame {
        let p = obs.robot.position;
        let to_target = obs.target.position - p;
        let rho_t = to_target.norm();
        let n_rt = if rho_t > 0.0 { to_target / rho_t } else { Vec2::zeros() };
        Frame { p, v: obs.robot.velocity, rho_t, n_rt }
    }
}

/// The relevance criteria (14), (15) and proximity for a disc at `centre` moving at
/// `velocity`: its penalty factor (16) when one holds, `None` when none does.
#[inline]
fn relevance(
    c: &MoutonConfig,
    critical_cos: Real,
    f: &Frame,
    centre: Vec2,
    velocity: Vec2,
    reach: Real,
) -> Option<Real> {
    let d = centre - f.p;
    let rho_s = d.norm();
    let n_ro = if rho_s > 0.0 { d / rho_s } else { Vec2::zeros() };
    // cos(asin(x)) = √(1 − x²).
    let cone_cos = || {
        let x = reach / rho_s.max(reach);
        (1.0 - x * x).sqrt()
    };
    let obstruction_cos = if c.collision_cone { cone_cos() } else { critical_cos };
    let obstruction = n_ro.dot(&f.n_rt) > obstruction_cos && rho_s < f.rho_t;
    let clearance = rho_s - reach;
    let proximity = match c.proximity_measure {
        ProximityMeasure::Surface => clearance < c.proximity_range,
        ProximityMeasure::Centre => rho_s < c.proximity_range,
    };
    let relevant = obstruction || proximity || {
        let risk_cos = if c.collision_cone || c.risk_cone { cone_cos() } else { critical_cos };
        let rel = f.v - velocity;
        let rel_speed = rel.norm();
        rel_speed > 0.0 && rel.dot(&n_ro) / rel_speed > risk_cos
    };
    relevant.then(|| (-c.penalty_sharpness * clearance.max(0.0)).exp())
}

fn symmetrise(h: Mat2) -> Mat2 {
    (h + h.transpose()) * 0.5
}

impl Default for Mouton {
    fn default() -> Self {
        Mouton::new(MoutonConfig::default())
    }
}

impl world::PlannerInfo for Mouton {
    fn name(&self) -> &str {
        "mouton"
    }

    /// Mouton draws its proximity range around each obstacle's own reach.
    fn ranges(&self) -> Ranges {
        Ranges { fixed_reach: None, influence: self.config.proximity_range }
    }

    fn markers(&self, visit: &mut dyn FnMut(Marker)) {
        self.ghost_view.iter().copied().for_each(visit);
    }

    fn flag_names(&self) -> &'static [FlagName] {
        FLAG_NAMES
    }
}

impl Planner for Mouton {
    fn reset(&mut self, initial: &Observation<'_>) {
        let n = initial.obstacles.len();
        self.penalties.clear();
        self.penalties.resize(n, 0.0);
        self.virtuals.clear();
        self.virtuals.resize(n, None);
        self.wall_ghost = WallGhost::default();
        self.stuck_ghosts.reset(self.config.max_ghosts);
        // `as` saturates: a window of 1e300 steps becomes u64::MAX, which the log strides over.
        self.log.reset((self.config.stuck_window / initial.dt).round().max(1.0) as u64);
        self.ghost_view.clear();
        self.ghost_view.reserve(n + self.config.max_ghosts + 1);
        self.diagnostics = Diagnostics::default();
        self.critical_cos = self.config.critical_angle.cos();
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let c = self.config.clone();
        let p = obs.robot.position;
        let v = obs.robot.velocity;
        let mut flags = CommandFlags::NONE;

        if c.wall_ghost && obs.step > 0 {
            self.wall_ghost.update(&obs.robot, obs.field);
        }
        let mut nearest_virtual = Real::INFINITY;
        for (virt, o) in self.virtuals.iter_mut().zip(obs.obstacles) {
            let reach = o.radius + obs.limits.radius;
            *virt = if c.virtual_obstacles && o.velocity != Vec2::zeros() {
                virtual_obstacle(p, v, o.position, o.velocity, reach, c.virtual_fraction, c.virtual_shift * reach)
                    // A virtual obstacle on top of the robot (a robot at rest is its own
                    // predicted contact point) would push nowhere: the real one counts then.
                    .filter(|virt| (virt - p).norm() > reach)
            } else {
                None
            };
            if let Some(c) = virt {
                flags.insert(flags::VIRTUAL_OBSTACLE);
                nearest_virtual = nearest_virtual.min((*c - p).norm() - reach);
            }
        }
        let (total_penalty, nearest_significant) = self.update_penalties(obs);

        self.log.push(p);
        if c.ghosts {
            let rule = GhostRule {
                stuck_distance: c.stuck_distance,
                radius: c.ghost_radius,
                weight: c.ghost_weight,
                decay: c.ghost_decay,
                spacing: c.ghost_spacing,
            };
            self.stuck_ghosts.update(p, self.log.oldest(), total_penalty > 0.0, &rule);
            if self.stuck_ghosts.active() {
                flags.insert(flags::GHOST);
            }
        }

        let dv_max = obs.limits.a_max * obs.dt;
        let v_cap = self.velocity_cap(obs, nearest_significant.min(nearest_virtual));
        let (dv, case, direction) = match self.direction(obs) {
            Some(n) => {
                let (dv, case) = velocity_change(v, n, dv_max, v_cap);
                (dv, case, n)
            }
            None => {
                // No direction (an exact equilibrium): brake.
                flags.insert(flags::EQUILIBRIUM);
                let speed = v.norm();
                let dv = if speed > 0.0 { -(dv_max.min(speed)) * v / speed } else { Vec2::zeros() };
                (dv, VelocityCase::Decelerate, Vec2::zeros())
            }
        };
        self.diagnostics = Diagnostics { direction, v_cap, case, total_penalty };
        self.refresh_ghost_view(obs);

        // The force that gives exactly this velocity change in one step: M·Δv/dt + N.
        let mut tau = obs.limits.inertia * (dv / obs.dt) + obs.limits.body_force;
        if !(tau.x.is_finite() && tau.y.is_finite()) {
            // Only in states far outside any real use (coordinates or limits near the range of
            // f64) does the arithmetic overflow; the robot then holds still rather than hand the
            // world a NaN.
            flags.insert(flags::EQUILIBRIUM);
            tau = Vec2::zeros();
        }
        Command { tau, flags, twist: None }
    }
}

impl world::PlannerConfig for MoutonConfig {
    fn validate(&self) -> Result<(), world::ConfigError> {
        MoutonConfig::validate(self)
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(Mouton::new(self.clone()))
    }
}
