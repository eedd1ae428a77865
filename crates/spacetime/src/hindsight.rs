//! What a world allows: the earliest arrival of a robot that knows every obstacle's future.
//!
//! The search of [`crate::search`] runs over the whole field and the whole time limit, with
//! every obstacle where its motion (constant velocity, or DynaBARN's keyframes) puts it at
//! each layer. A robot with the same top speed and no knowledge of the future can do no
//! better, so the fraction of worlds this reaches bounds every planner's success. Two
//! readings bracket the grid's effect:
//!
//! - [`Bound::Optimistic`]: a cell is blocked only where the robot's disc overlaps an
//!   obstacle at the layer's instant, and a move reaches any cell of the square round the
//!   robot's reach at its top speed in the simulator, `v_max + ½·a_max·dt` (the simulator
//!   moves it by `v·dt + ½·a·dt²` before it clamps the speed), so no direction is slower than
//!   the robot and the diagonals are faster. Contacts between layers are not looked for, and
//!   arrival is a cell centre within half a cell's diagonal of the tolerance, so this may
//!   arrive where no robot could: an upper bound, up to the grid's resolution (a gap
//!   narrower than a cell may be missed). Its layers are one cell's travel apart (0.094 s
//!   for DynaBARN's robot).
//! - [`Bound::Conservative`]: a move reaches only the cells within the robot's reach, and the
//!   discs are inflated by what can happen between two layers (the obstacle's own motion for
//!   half a layer, the robot's for half a move; a full layer's motion where a keyframed
//!   obstacle jumps back to its first keyframe), plus a margin for a controller that follows
//!   the path. A path found here is free of contact at every instant, for a robot that moves
//!   at constant speed between cell centres.
//!
//! Neither reading knows the acceleration limit. [`Hindsight::path`] gives the path at the
//! layers' instants, and [`PathFollower`] drives the simulator's robot along it, which
//! is how the conservative reading is checked against the real dynamics and the swept
//! collision test.

use serde::{Deserialize, Serialize};
use world::{
    obstacle::keyframe_state, Motion, Observation, ObstacleSpec, Real, Scenario, Vec2, VelocityCommand, VelocityPlanner,
};

use crate::search::{Found, Lattice, Query, Search};

/// Which side of the grid's error to take; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Bound {
    Optimistic,
    Conservative,
}

/// The grid of the search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HindsightConfig {
    /// Cell width, m.
    pub cell: Real,
    /// Time between layers, s.
    pub layer_dt: Real,
    /// Added to every obstacle in the conservative reading, m: room for a controller that
    /// follows the path under the acceleration limit.
    pub tracking_margin: Real,
}

impl Default for HindsightConfig {
    fn default() -> Self {
        HindsightConfig { cell: 0.05, layer_dt: 0.1, tracking_margin: 0.1 }
    }
}

/// The answer for one world.
#[derive(Debug, Clone, PartialEq)]
pub struct Hindsight {
    /// When the robot first comes within the completion tolerance, s.
    pub arrival: Option<Real>,
    /// Positions at `0, Δt, 2Δt, …` up to the arrival (empty without one).
    pub path: Vec<Vec2>,
    pub layer_dt: Real,
}

/// The fastest an obstacle moves, m/s: exact for constant velocity, sampled 64 times per
/// keyframe interval with 5% added for a keyframed one.
#[must_use]
pub fn top_speed(spec: &ObstacleSpec) -> Real {
    match &spec.motion {
        Motion::ConstantVelocity { velocity } => Vec2::from(*velocity).norm(),
        Motion::Keyframes { period, keys, .. } => {
            let samples = 64 * keys.len().max(1);
            let fastest = (0..=samples)
                .map(|k| keyframe_state(keys, *period, *period * k as Real / samples as Real).1.norm())
                .fold(0.0, Real::max);
            1.05 * fastest
        }
    }
}

/// Where the obstacle is at `t`, and whether its motion jumps within `(t − dt, t]`.
fn obstacle_at(spec: &ObstacleSpec, t: Real, dt: Real) -> (Vec2, bool) {
    match &spec.motion {
        Motion::ConstantVelocity { velocity } => (Vec2::from(spec.centre) + Vec2::from(*velocity) * t, false),
        Motion::Keyframes { period, keys, phase } => {
            let t = t + phase;
            let jumped = (t - dt).div_euclid(*period) != t.div_euclid(*period);
            (keyframe_state(keys, *period, t).0, jumped)
        }
    }
}

/// The earliest arrival in `scenario` for a robot with its radius and top speed that knows
/// every obstacle's motion, and the path there.
#[must_use]
pub fn hindsight(scenario: &Scenario, bound: Bound, config: &HindsightConfig) -> Hindsight {
    let s = scenario;
    let cell = config.cell;
    let start = Vec2::from(s.robot.position);
    // A grid over the field (and the start), with the start on a cell centre.
    let f = &s.field;
    let (lo, hi) =
        (Vec2::new(f.left.min(start.x), f.bottom.min(start.y)), Vec2::new(f.right.max(start.x), f.top.max(start.y)));
    let origin = start - Vec2::new(((start.x - lo.x) / cell).floor() * cell, ((start.y - lo.y) / cell).floor() * cell);
    let lattice = Lattice {
        origin,
        cell,
        nx: ((hi.x - origin.x) / cell).floor() as usize + 1,
        ny: ((hi.y - origin.y) / cell).floor() as usize + 1,
    };
    let (dt, reach, moves, goal_radius) = match bound {
        Bound::Optimistic => {
            // The simulator moves the robot by up to `v_max·dt + ½·a_max·dt²` a step, so its
            // top speed is `v_max + ½·a_max·dt`. The layers are a whole number of cells at
            // that speed apart; a move reaches any cell of the square round that reach (in no
            // direction slower than the robot), and any cell centre within half a diagonal
            // of the tolerance arrives.
            let top = s.robot.v_max + 0.5 * s.robot.a_max * s.dt;
            let k = (config.layer_dt * top / cell).round().max(1.0);
            let reach = k * cell;
            (
                reach / top,
                reach,
                reach * std::f64::consts::SQRT_2,
                s.completion_tolerance + cell * std::f64::consts::FRAC_1_SQRT_2,
            )
        }
        Bound::Conservative => {
            // Moves within the disc of the reach (in no direction faster than the robot), and
            // arrival a cell inside the tolerance, so that a robot that follows the path with
            // a little lag still ends within it.
            let reach = s.robot.v_max * config.layer_dt;
            (config.layer_dt, reach, reach, (s.completion_tolerance - cell).max(0.0))
        }
    };
    let mut search = Search::new(lattice, moves);
    let speeds: Vec<Real> = s.obstacles.iter().map(top_speed).collect();
    let horizon = s.time_limit.unwrap_or(s.max_steps as Real * s.dt).min(s.max_steps as Real * s.dt);
    let query =
        Query { start, goal: Vec2::from(s.target.position), goal_radius, layers: (horizon / dt).floor() as usize };
    let words = (lattice.nx * lattice.ny).div_ceil(64);
    let mut layers: Vec<Vec<u64>> = Vec::new();
    let found = search.run_observed(
        &query,
        |layer, painter| {
            let t = layer as Real * dt;
            for (o, &v) in s.obstacles.iter().zip(&speeds) {
                let (p, jumped) = obstacle_at(o, t, dt);
                let radius = s.robot.radius + o.radius;
                match bound {
                    Bound::Optimistic => painter.disc(p, radius),
                    Bound::Conservative if jumped => {
                        let grown = radius + v * dt + 0.5 * reach + config.tracking_margin;
                        painter.disc(p, grown);
                        painter.disc(obstacle_at(o, t - dt, dt).0, grown);
                    }
                    Bound::Conservative => {
                        painter.disc(p, radius + 0.5 * v * dt + 0.5 * reach + config.tracking_margin)
                    }
                }
            }
        },
        |layer, reached| {
            debug_assert_eq!(layer, layers.len());
            let mut bits = vec![0u64; words];
            reached.for_each(|c| bits[c / 64] |= 1 << (c % 64));
            layers.push(bits);
        },
    );
    let Found::Arrived { layer, cell: end, .. } = found else {
        return Hindsight { arrival: None, path: Vec::new(), layer_dt: dt };
    };
    let cells = backtrack(&layers[..layer], end, lattice.nx, search.moves());
    Hindsight {
        arrival: Some(layer as Real * dt),
        path: cells.iter().map(|&c| lattice.centre(c)).collect(),
        layer_dt: dt,
    }
}

/// The cells from the start to `end`, one per layer: each a cell of the layer before that one
/// move reaches, keeping the previous move where it can (a smoother path to follow).
fn backtrack(layers: &[Vec<u64>], end: usize, nx: usize, moves: &[(isize, isize)]) -> Vec<usize> {
    let has = |bits: &[u64], c: isize| {
        c >= 0 && (c as usize / 64) < bits.len() && bits[c as usize / 64] >> (c as usize % 64) & 1 == 1
    };
    let mut path = vec![end];
    let mut last = (0, 0);
    let mut c = end as isize;
    for bits in layers.iter().rev() {
        let from = |m: (isize, isize)| c - m.0 - m.1 * nx as isize;
        let column_ok = |m: (isize, isize)| {
            let i = (c % nx as isize) - m.0;
            i >= 0 && i < nx as isize
        };
        let m = std::iter::once(last)
            .chain(moves.iter().copied())
            .find(|&m| column_ok(m) && has(bits, from(m)))
            .expect("a reached cell has a reached cell one move before it");
        c = from(m);
        last = m;
        path.push(c as usize);
    }
    path.reverse();
    path
}

/// Drives the robot along a [`Hindsight`] path: the path's velocity on the current layer
/// interval, plus a pull towards where the path is now.
#[derive(Debug, Clone)]
pub struct PathFollower {
    path: Vec<Vec2>,
    layer_dt: Real,
    /// The pull, 1/s.
    pub gain: Real,
}

impl PathFollower {
    #[must_use]
    pub fn new(h: &Hindsight) -> Self {
        PathFollower { path: h.path.clone(), layer_dt: h.layer_dt, gain: 4.0 }
    }

    /// Where the path is at `t`, and its velocity there.
    fn reference(&self, t: Real) -> (Vec2, Vec2) {
        let last = self.path.len().saturating_sub(1);
        let k = ((t / self.layer_dt).floor() as usize).min(last);
        if k >= last {
            return (self.path[last], Vec2::zeros());
        }
        let v = (self.path[k + 1] - self.path[k]) / self.layer_dt;
        (self.path[k] + v * (t - k as Real * self.layer_dt), v)
    }
}

impl world::PlannerInfo for PathFollower {
    fn name(&self) -> &str {
        "hindsight"
    }
}

impl VelocityPlanner for PathFollower {
    fn reset(&mut self, _initial: &Observation<'_>) {}
    fn velocity(&mut self, obs: &Observation<'_>) -> VelocityCommand {
        if self.path.is_empty() {
            return VelocityCommand::default();
        }
        if obs.time >= (self.path.len() - 1) as Real * self.layer_dt {
            // The path has ended within the tolerance: close in on the target.
            let to = obs.target.position - obs.robot.position;
            return VelocityCommand { velocity: to * self.gain, ..VelocityCommand::default() };
        }
        // Aim at where the path will be after this step, so the lag is one step's, not two.
        let (p, v) = self.reference(obs.time + obs.dt);
        VelocityCommand { velocity: v + (p - obs.robot.position) * self.gain, ..VelocityCommand::default() }
    }
}
