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
//! is blocked before the horizon the planner takes the way blocked last (flag `doomed`); when
//! no move at all is free it searches again with the obstacles at their bare size (flag
//! `relaxed`), and failing that moves straight away from the nearest obstacle (flag `flee`).
//!
//! Cost per plan: the grid's cells × the moves × the layers, plus the painted discs; nothing
//! is allocated after `reset`. It is not O(obstacles): the grid dominates.

use serde::{Deserialize, Serialize};
use world::config::{self, ConfigError};
use world::{CommandFlags, FlagName, Observation, Ranges, Real, Vec2, VelocityCommand, VelocityPlanner};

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
}

impl Default for SpaceTimeConfig {
    fn default() -> Self {
        SpaceTimeConfig { cell: 0.1, layer_dt: 0.4, horizon: 4.0, margin: 0.05, growth: 0.05, replan_every: 1 }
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
        Ok(())
    }
}

/// The grid is at most this many cells a side (160,801 cells): a horizon beyond it is cut.
const MAX_SIDE: usize = 401;
/// A move reaches at most this many cells (about 200 moves): a robot faster than that for
/// the cell and the layer is planned for as if it were that slow.
const MAX_MOVE_CELLS: Real = 8.0;

pub const DOOMED: CommandFlags = CommandFlags(1);
pub const RELAXED: CommandFlags = CommandFlags(2);
pub const FLEE: CommandFlags = CommandFlags(4);

const FLAG_NAMES: &[FlagName] = &[(DOOMED, "doomed"), (RELAXED, "relaxed"), (FLEE, "flee")];

/// The planner; see the module docs.
#[derive(Debug)]
pub struct SpaceTime {
    config: SpaceTimeConfig,
    search: Option<Search>,
    half: usize,
    last: VelocityCommand,
}

impl SpaceTime {
    #[must_use]
    pub fn new(config: SpaceTimeConfig) -> Self {
        SpaceTime { config, search: None, half: 0, last: VelocityCommand::default() }
    }

    #[must_use]
    pub fn config(&self) -> &SpaceTimeConfig {
        &self.config
    }

    fn layers(&self) -> usize {
        (self.config.horizon / self.config.layer_dt).round().max(1.0) as usize
    }

    /// Searches with the obstacles grown by `scale` times the margins.
    fn plan(&mut self, obs: &Observation<'_>, scale: Real) -> Found {
        let c = self.config;
        let layers = self.layers();
        let half = self.half;
        let p = obs.robot.position;
        let search = self.search.as_mut().expect("reset before velocity");
        search.relocate(p - Vec2::new(half as Real * c.cell, half as Real * c.cell));
        let reach = (half as Real + 1.0) * c.cell;
        let horizon = layers as Real * c.layer_dt;
        let robot_radius = obs.limits.radius;
        let query = Query { start: p, goal: obs.target.position, goal_radius: c.cell, layers };
        search.run(&query, |layer, painter| {
            let t = layer as Real * c.layer_dt;
            for o in obs.obstacles {
                let speed = o.velocity.norm();
                let grown = robot_radius + o.radius + scale * (c.margin + c.growth * t) + 0.5 * speed * c.layer_dt;
                // Only what can come near the grid within the horizon.
                let gap = (o.position - p).norm() - grown - speed * horizon;
                if gap > reach * std::f64::consts::SQRT_2 {
                    continue;
                }
                painter.disc(o.position + o.velocity * t, grown);
            }
        })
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

/// How long a search's way stays free: the horizon's layers beat any doomed one.
fn depth(found: Found) -> usize {
    match found {
        Found::Arrived { .. } | Found::Horizon { .. } => usize::MAX,
        Found::Doomed { layer, .. } => layer,
        Found::Trapped => 0,
    }
}

impl VelocityPlanner for SpaceTime {
    fn name(&self) -> &str {
        "spacetime"
    }

    fn reset(&mut self, initial: &Observation<'_>) {
        let c = self.config;
        let reach = initial.limits.v_max * c.horizon;
        // `as` saturates: a non-finite or huge reach is cut to the largest grid.
        self.half = ((reach / c.cell).ceil() as usize).saturating_add(1).min(MAX_SIDE / 2);
        let side = 2 * self.half + 1;
        let lattice = Lattice { origin: initial.robot.position, cell: c.cell, nx: side, ny: side };
        let reach = (initial.limits.v_max * c.layer_dt).min(MAX_MOVE_CELLS * c.cell);
        self.search = Some(Search::new(lattice, reach));
        self.last = VelocityCommand::default();
    }

    fn velocity(&mut self, obs: &Observation<'_>) -> VelocityCommand {
        if obs.step % u64::from(self.config.replan_every) != 0 {
            return self.last;
        }
        let mut flags = CommandFlags::NONE;
        let mut found = self.plan(obs, 1.0);
        if matches!(found, Found::Trapped | Found::Doomed { .. }) {
            // The margins leave no way through: look again with the obstacles at their bare
            // size, and keep whichever way stays free longer.
            // A `Found` carries its own first move, and both plans lay the grid at the same
            // place, so the one kept needs no second search.
            let bare = self.plan(obs, 0.0);
            if depth(bare) > depth(found) {
                flags = RELAXED;
                found = bare;
            }
        }
        if matches!(found, Found::Doomed { .. }) {
            flags = CommandFlags(flags.0 | DOOMED.0);
        }
        let search = self.search.as_ref().expect("reset before velocity");
        let velocity = match found.first() {
            Some(cell) => (search.lattice().centre(cell) - obs.robot.position) / self.config.layer_dt,
            None => {
                flags = CommandFlags(flags.0 | FLEE.0);
                Self::flee(obs)
            }
        };
        self.last = VelocityCommand { velocity, flags, twist: None };
        self.last
    }

    fn ranges(&self) -> Ranges {
        Ranges { fixed_reach: None, influence: self.config.margin }
    }

    fn flag_names(&self) -> &'static [FlagName] {
        FLAG_NAMES
    }
}
