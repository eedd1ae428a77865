//! `spacetime`: a receding-horizon search over space and time among predicted obstacles.
//!
//! Every `replan_every` steps the planner lays a grid round the robot (the robot on its centre
//! cell), predicts every obstacle at constant velocity over the horizon, and runs
//! [`crate::search`]: the cells the robot can reach at each layer without touching an
//! obstacle's disc, grown by the robot's radius, by `margin + growth·t` for the prediction
//! error at time `t` ahead, and by half a layer of the obstacle's motion. Waiting, stepping
//! back and slipping through a gap that opens later are all moves of that search; nothing is
//! special-cased.
//!
//! The command is the velocity of the first move towards the goal, or, when the horizon does
//! not reach it, towards the reachable cell of the last layer nearest the goal. When every way
//! is blocked before the horizon (flag `doomed`) it searches again with the obstacles at their
//! bare size (flag `relaxed` when that way lasts longer); when still no way lasts, it *evades*
//! (flag `flee`): of a fan of velocities, it takes the one that keeps clear of the predicted
//! obstacles longest over the next two seconds, looked at every 0.05 s rather than in the
//! grid's 0.4 s layers ([`LastResort`]).
//!
//! With `replay` on, an obstacle that has come round its loop is predicted by replaying its
//! own history ([`crate::replay`]) instead of at constant velocity. With `observe_first`, the
//! robot first stands where it started, watching (flag `watching`), wherever standing stays
//! clear over the horizon, and else takes the way that stays free nearest that place; the
//! watch ends early once every obstacle is replayed.
//!
//! Cost per plan: the grid's cells × the moves × the layers, plus the painted discs; nothing
//! is allocated after `reset`. It is not O(obstacles): the grid dominates.

use serde::{Deserialize, Serialize};
use world::config::{self, ConfigError};
use world::{CommandFlags, FlagName, Observation, ObstacleState, Ranges, Real, Vec2, VelocityCommand, VelocityPlanner};

use crate::replay::{Replay, ReplayConfig};
use crate::search::{Found, Lattice, Query, Search};

/// The planner's constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpaceTimeConfig {
    /// Cell width, m.
    pub cell: Real,
    /// Time between layers, s.
    pub layer_dt: Real,
    /// How far ahead the search looks, s.
    pub horizon: Real,
    /// Added to every obstacle's radius, m.
    pub margin: Real,
    /// Added per second of prediction, m/s: constant velocity drifts from a curved track.
    pub growth: Real,
    /// Plan every this many steps; in between, the last command holds.
    pub replan_every: u32,
    /// Predict the obstacles that repeat their motion by replaying it ([`crate::replay`]);
    /// off by default: constant velocity for every obstacle.
    #[serde(deserialize_with = "world::config::toggle::deserialize")]
    pub replay: Option<ReplayConfig>,
    /// Stand and watch for this long first, s, wherever standing stays clear over the
    /// horizon (flag `watching`); 0 by default. With `replay`, the time to learn the
    /// obstacles' motion before setting out.
    pub observe_first: Real,
    /// What the planner does when no way lasts the horizon, even with the obstacles bare
    /// ([`LastResort`]).
    pub last_resort: LastResort,
}

/// What the planner does when no way lasts the horizon (the search is doomed or trapped).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LastResort {
    /// Of a fan of velocities, the one whose run keeps clear of the predicted obstacles
    /// longest over the next two seconds, looked at every 0.05 s (flag `flee`): finer than the
    /// grid's layers, whose discs carry half a layer of each obstacle's motion.
    #[default]
    Evade,
    /// The way the grid found blocked last; with none, straight away from the nearest
    /// obstacle's surface at full speed (flag `flee`). The planner's rule before stop 29.
    Flee,
}

impl Default for SpaceTimeConfig {
    fn default() -> Self {
        SpaceTimeConfig {
            cell: 0.1,
            layer_dt: 0.4,
            horizon: 4.0,
            margin: 0.05,
            growth: 0.05,
            replan_every: 1,
            replay: None,
            observe_first: 0.0,
            last_resort: LastResort::Evade,
        }
    }
}

impl SpaceTimeConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::within("cell", self.cell, 1e-3, 10.0)?;
        config::within("layer_dt", self.layer_dt, 1e-3, 10.0)?;
        config::within("horizon", self.horizon, self.layer_dt, 60.0)?;
        config::within("margin", self.margin, 0.0, 10.0)?;
        config::within("growth", self.growth, 0.0, 10.0)?;
        if !(1..=1000).contains(&self.replan_every) {
            return Err(ConfigError::new("replan_every", format!("must lie in [1, 1000], got {}", self.replan_every)));
        }
        config::within("observe_first", self.observe_first, 0.0, 1e6)?;
        self.replay.as_ref().map_or(Ok(()), ReplayConfig::validate)
    }
}

/// The grid is at most this many cells a side (160,801 cells): a horizon beyond it is cut.
const MAX_SIDE: usize = 401;
/// A move reaches at most this many cells (about 200 moves): a robot faster than that for
/// the cell and the layer is planned for as if it were that slow.
const MAX_MOVE_CELLS: Real = 8.0;

/// The last resort `evade` looks this far ahead, in samples this far apart (2 s), over this
/// many directions (every 15°).
const EVADE_SAMPLES: usize = 40;
const EVADE_DT: Real = 0.05;
const EVADE_DIRECTIONS: usize = 24;

pub const DOOMED: CommandFlags = CommandFlags(1);
pub const RELAXED: CommandFlags = CommandFlags(2);
pub const FLEE: CommandFlags = CommandFlags(4);
pub const WATCHING: CommandFlags = CommandFlags(8);

const FLAG_NAMES: &[FlagName] = &[(DOOMED, "doomed"), (RELAXED, "relaxed"), (FLEE, "flee"), (WATCHING, "watching")];

/// The planner; see the module docs.
#[derive(Debug)]
pub struct SpaceTime {
    config: SpaceTimeConfig,
    search: Option<Search>,
    half: usize,
    last: VelocityCommand,
    replay: Option<Replay>,
    /// Where the robot stood at the start: where it watches from.
    home: Vec2,
    /// The obstacles' predicted centres at the evasion's samples, `[sample · n + obstacle]`.
    evade_buffer: Vec<Vec2>,
}

impl SpaceTime {
    #[must_use]
    pub fn new(config: SpaceTimeConfig) -> Self {
        SpaceTime {
            config,
            search: None,
            half: 0,
            last: VelocityCommand::default(),
            replay: config.replay.map(Replay::new),
            home: Vec2::zeros(),
            evade_buffer: Vec::new(),
        }
    }

    #[must_use]
    pub fn config(&self) -> &SpaceTimeConfig {
        &self.config
    }

    fn layers(&self) -> usize {
        (self.config.horizon / self.config.layer_dt).round().max(1.0) as usize
    }

    /// Searches with the obstacles grown by `scale` times the margins, towards the target,
    /// or, while watching, for the way that stays free nearest where the robot started.
    fn plan(&mut self, obs: &Observation<'_>, scale: Real, watching: bool) -> Found {
        let c = self.config;
        let layers = self.layers();
        let half = self.half;
        let p = obs.robot.position;
        let search = self.search.as_mut().expect("reset before velocity");
        search.relocate(p - Vec2::new(half as Real * c.cell, half as Real * c.cell));
        let reach = (half as Real + 1.0) * c.cell;
        let horizon = layers as Real * c.layer_dt;
        let robot_radius = obs.limits.radius;
        // A negative radius is never arrived in: the search keeps the way that lasts the
        // whole horizon.
        let (goal, goal_radius) = if watching { (self.home, -1.0) } else { (obs.target.position, c.cell) };
        let query = Query { start: p, goal, goal_radius, layers };
        let replay = self.replay.as_ref();
        search.run(&query, |layer, painter| {
            let t = layer as Real * c.layer_dt;
            for (i, o) in obs.obstacles.iter().enumerate() {
                let speed = o.velocity.norm();
                let at = predicted(replay, &c, i, o, t);
                let grown = at.grown(robot_radius, o, speed, &c, scale, t);
                // Only what can come near the grid within the horizon (a replayed obstacle
                // may speed up: it is judged where it is predicted to be).
                let gap = (o.position - p).norm() - grown - speed * horizon;
                if !at.replayed && gap > reach * std::f64::consts::SQRT_2 {
                    continue;
                }
                painter.disc(at.centre, grown);
            }
        })
    }

    /// Whether standing where the robot is stays clear of every predicted obstacle over the
    /// horizon, with the margins.
    fn standing_is_clear(&self, obs: &Observation<'_>) -> bool {
        let c = self.config;
        let p = obs.robot.position;
        (0..=self.layers()).all(|layer| {
            let t = layer as Real * c.layer_dt;
            obs.obstacles.iter().enumerate().all(|(i, o)| {
                let at = predicted(self.replay.as_ref(), &c, i, o, t);
                (at.centre - p).norm() > at.grown(obs.limits.radius, o, o.velocity.norm(), &c, 1.0, t)
            })
        })
    }

    /// The last resort `evade`: of velocities every 15° at full and half speed, and standing,
    /// each reached at `a_max` from the present one and then held, the one that keeps the
    /// robot's disc clear of every predicted obstacle (bare: no margins) for the most of the
    /// next `EVADE_SAMPLES · EVADE_DT` seconds; on a tie, the one with the largest clearance.
    fn evade(&mut self, obs: &Observation<'_>) -> Vec2 {
        let c = self.config;
        let n = obs.obstacles.len();
        self.evade_buffer.resize(n * EVADE_SAMPLES, Vec2::zeros());
        for k in 0..EVADE_SAMPLES {
            let t = (k + 1) as Real * EVADE_DT;
            for (i, o) in obs.obstacles.iter().enumerate() {
                self.evade_buffer[k * n + i] = predicted(self.replay.as_ref(), &c, i, o, t).centre;
            }
        }
        let (p, v0, l) = (obs.robot.position, obs.robot.velocity, obs.limits);
        let mut best = (Vec2::zeros(), 0usize, Real::NEG_INFINITY);
        for m in 0..=2 * EVADE_DIRECTIONS {
            let wanted = if m == 0 {
                Vec2::zeros()
            } else {
                let speed = if m <= EVADE_DIRECTIONS { l.v_max } else { 0.5 * l.v_max };
                let a = std::f64::consts::TAU * (m % EVADE_DIRECTIONS) as Real / EVADE_DIRECTIONS as Real;
                Vec2::new(a.cos(), a.sin()) * speed
            };
            let change = wanted - v0;
            let ramp = if l.a_max > 0.0 { change.norm() / l.a_max } else { 0.0 };
            let (mut lasted, mut clearance) = (EVADE_SAMPLES, Real::INFINITY);
            for k in 0..EVADE_SAMPLES {
                let t = (k + 1) as Real * EVADE_DT;
                let r = t.min(ramp);
                let at = p + v0 * r + change * (0.5 * r * r / ramp.max(Real::MIN_POSITIVE)) + wanted * (t - r);
                let gap = obs.obstacles.iter().enumerate().fold(Real::INFINITY, |g, (i, o)| {
                    g.min((self.evade_buffer[k * n + i] - at).norm() - o.radius - l.radius)
                });
                clearance = clearance.min(gap);
                if gap <= 0.0 {
                    lasted = k;
                    break;
                }
            }
            if lasted > best.1 || (lasted == best.1 && clearance > best.2) {
                best = (wanted, lasted, clearance);
            }
        }
        best.0
    }

    fn flee(obs: &Observation<'_>) -> Vec2 {
        let p = obs.robot.position;
        let nearest = obs
            .obstacles
            .iter()
            .min_by(|a, b| ((a.position - p).norm() - a.radius).total_cmp(&((b.position - p).norm() - b.radius)));
        match nearest {
            Some(o) if (p - o.position).norm() > 0.0 => (p - o.position).normalize() * obs.limits.v_max,
            _ => Vec2::zeros(),
        }
    }
}

/// Where an obstacle is predicted some time ahead, and how its disc grows per second of
/// prediction.
struct Predicted {
    centre: Vec2,
    growth: Real,
    replayed: bool,
}

impl Predicted {
    /// The disc that blocks the robot's centre `t` ahead: the robot's radius, the margins
    /// (`scale` times), and half a layer of the obstacle's motion.
    fn grown(
        &self,
        robot_radius: Real,
        o: &ObstacleState,
        speed: Real,
        c: &SpaceTimeConfig,
        scale: Real,
        t: Real,
    ) -> Real {
        robot_radius + o.radius + scale * (c.margin + self.growth * t) + 0.5 * speed * c.layer_dt
    }
}

/// Where obstacle `i` is predicted `t` ahead: replayed where a lag holds for it, else at
/// constant velocity.
fn predicted(replay: Option<&Replay>, c: &SpaceTimeConfig, i: usize, o: &ObstacleState, t: Real) -> Predicted {
    match replay.and_then(|r| r.predict(i, o.position, t).map(|at| (at, r.config().growth))) {
        Some((centre, growth)) => Predicted { centre, growth, replayed: true },
        None => Predicted { centre: o.position + o.velocity * t, growth: c.growth, replayed: false },
    }
}

/// How long a search's way stays free: the horizon's layers beat any doomed one.
fn depth(found: Found) -> usize {
    match found {
        Found::Arrived { .. } | Found::Horizon { .. } => usize::MAX,
        Found::Doomed { layer, .. } => layer,
        Found::Trapped => 0,
    }
}

impl world::PlannerInfo for SpaceTime {
    fn name(&self) -> &str {
        "spacetime"
    }

    fn ranges(&self) -> Ranges {
        Ranges { fixed_reach: None, influence: self.config.margin }
    }

    fn flag_names(&self) -> &'static [FlagName] {
        FLAG_NAMES
    }

    /// Its search keeps the robot's disc out of the obstacles' swept discs, to contact.
    fn plans_to_contact(&self) -> bool {
        true
    }
}

impl VelocityPlanner for SpaceTime {
    fn reset(&mut self, initial: &Observation<'_>) {
        let c = self.config;
        let reach = initial.limits.v_max * c.horizon;
        // `as` saturates: a non-finite or huge reach is cut to the largest grid.
        self.half = ((reach / c.cell).ceil() as usize).saturating_add(1).min(MAX_SIDE / 2);
        let side = 2 * self.half + 1;
        let lattice = Lattice { origin: initial.robot.position, cell: c.cell, nx: side, ny: side };
        let reach = (initial.limits.v_max * c.layer_dt).min(MAX_MOVE_CELLS * c.cell);
        self.search = Some(match self.search.take() {
            Some(s) => s.renewed(lattice, reach),
            None => Search::new(lattice, reach),
        });
        self.last = VelocityCommand::default();
        self.home = initial.robot.position;
        self.evade_buffer.clear();
        self.evade_buffer.reserve(initial.obstacles.len() * EVADE_SAMPLES);
        let horizon = self.layers() as Real * c.layer_dt;
        if let Some(r) = &mut self.replay {
            r.reset(initial.obstacles.len(), initial.dt, horizon);
        }
    }

    fn velocity(&mut self, obs: &Observation<'_>) -> VelocityCommand {
        if let Some(r) = &mut self.replay {
            r.observe(obs.obstacles);
        }
        if !obs.step.is_multiple_of(u64::from(self.config.replan_every)) {
            return self.last;
        }
        // Watching ends early once every obstacle is replayed.
        let learnt = self.replay.as_ref().is_some_and(|r| r.replayed() == obs.obstacles.len());
        let watching = obs.time < self.config.observe_first && !learnt;
        if watching && obs.robot.velocity == Vec2::zeros() && self.standing_is_clear(obs) {
            self.last = VelocityCommand { velocity: Vec2::zeros(), flags: WATCHING, twist: None };
            return self.last;
        }
        // Else it searches for the way nearest home that lasts (a search's first move is the
        // boldest that reaches a cell, so it is not asked when standing will do).
        let mut flags = if watching { WATCHING } else { CommandFlags::NONE };
        let mut found = self.plan(obs, 1.0, watching);
        if matches!(found, Found::Trapped | Found::Doomed { .. }) {
            // The margins leave no way through: look again with the obstacles at their bare
            // size, and keep whichever way stays free longer.
            // A `Found` carries its own first move, and both plans lay the grid at the same
            // place, so the one kept needs no second search.
            let bare = self.plan(obs, 0.0, watching);
            if depth(bare) > depth(found) {
                flags = CommandFlags(flags.0 | RELAXED.0);
                found = bare;
            }
        }
        if matches!(found, Found::Doomed { .. }) {
            flags = CommandFlags(flags.0 | DOOMED.0);
        }
        // No way lasts the horizon: `evade` leaves the grid for a finer look at the next two
        // seconds; `flee` takes the way blocked last, or flees when there is none.
        let evading =
            self.config.last_resort == LastResort::Evade && matches!(found, Found::Doomed { .. } | Found::Trapped);
        let search = self.search.as_ref().expect("reset before velocity");
        let velocity = match found.first() {
            _ if evading => {
                flags = CommandFlags(flags.0 | FLEE.0);
                self.evade(obs)
            }
            Some(cell) => (search.lattice().centre(cell) - obs.robot.position) / self.config.layer_dt,
            None => {
                flags = CommandFlags(flags.0 | FLEE.0);
                Self::flee(obs)
            }
        };
        self.last = VelocityCommand { velocity, flags, twist: None };
        self.last
    }
}

impl world::PlannerConfig for SpaceTimeConfig {
    fn validate(&self) -> Result<(), world::ConfigError> {
        SpaceTimeConfig::validate(self)
    }
    fn build(&self) -> Box<dyn world::Planner + Send> {
        Box::new(world::VelocityControl::new(SpaceTime::new(*self)))
    }
}
