#![doc = include_str!("../README.md")]
//!
//! ```
//! use guidance::{Guided, GuidanceConfig};
//! use world::planner::StraightLine;
//! use world::{ObstacleSpec, Outcome, Scenario, SimConfig, Simulator, Trace};
//!
//! // A wall across the straight line: the straight-line planner hits it, guided it goes round.
//! let wall = (0..25).map(|k| ObstacleSpec::fixed(1.0 + 0.1 * k as f64, 2.5, 0.1)).collect();
//! let mut scenario = Scenario::report("wall", wall);
//! scenario.robot.v_max = 0.5;
//! scenario.max_steps = 2000;
//! scenario.robot.position = [2.0, 0.5];
//! scenario.target.position = [2.0, 4.5];
//! let plain = Simulator::run(&scenario, &mut StraightLine, SimConfig::default(), &mut Trace::new());
//! assert_eq!(plain.outcome, Outcome::Collided);
//! let mut guided = Guided::new(StraightLine, GuidanceConfig { look_ahead: 0.3, clearance: 0.2, ..GuidanceConfig::default() });
//! let result = Simulator::run(&scenario, &mut guided, SimConfig::default(), &mut Trace::new());
//! assert_eq!(result.outcome, Outcome::Reached);
//! ```

mod grid;

use serde::{Deserialize, Serialize};
use world::config::{self, ConfigError};
use world::{Command, Observation, Planner, PlannerInfo, Real, TargetState, Vec2};

pub use grid::{Cell, Grid};

/// Guidance's constants; the crate docs give each one's reason.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuidanceConfig {
    pub resolution: Real,
    pub clearance: Real,
    pub look_ahead: Real,
    pub stray_distance: Real,
    pub replan_period: Real,
    pub margin: Real,
    /// A* gives up after expanding this many cells (no path: the real target is given).
    pub max_expansions: u32,
    /// Keep every obstacle at rest that was ever perceived on the grid: a map built as the
    /// robot goes, for a planner that sees only what a lidar sees now. The path is then also
    /// checked against the map at every replanning period. Off by default (with exact
    /// obstacles it changes nothing but the cost).
    pub remember: bool,
    /// Without the arena's rectangle (a robot under a lidar is not told it), the grid covers
    /// the robot and the target grown by this much, m; a robot that leaves it is covered
    /// afresh.
    pub unknown_margin: Real,
}

impl Default for GuidanceConfig {
    fn default() -> Self {
        GuidanceConfig {
            resolution: 0.1,
            clearance: 0.05,
            look_ahead: 1.0,
            stray_distance: 0.5,
            replan_period: 1.0,
            margin: 1.0,
            max_expansions: 250_000,
            remember: false,
            unknown_margin: 5.0,
        }
    }
}

impl GuidanceConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::within("resolution", self.resolution, 0.01, 1.0)?;
        config::non_negative("clearance", self.clearance)?;
        config::positive("look_ahead", self.look_ahead)?;
        config::positive("stray_distance", self.stray_distance)?;
        config::positive("replan_period", self.replan_period)?;
        config::non_negative("margin", self.margin)?;
        config::non_negative("unknown_margin", self.unknown_margin)?;
        if self.max_expansions == 0 {
            return Err(ConfigError::new("max_expansions", "must be at least 1, got 0"));
        }
        Ok(())
    }
}

/// A polyline with its arc length at every vertex.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Path {
    pub points: Vec<Vec2>,
    /// `lengths[k]`: arc length from the first point to point `k`.
    pub lengths: Vec<Real>,
}

impl Path {
    fn clear(&mut self) {
        self.points.clear();
        self.lengths.clear();
    }

    fn push(&mut self, p: Vec2) {
        let s = match (self.points.last(), self.lengths.last()) {
            (Some(q), Some(l)) => l + (p - q).norm(),
            _ => 0.0,
        };
        self.points.push(p);
        self.lengths.push(s);
    }

    #[must_use]
    pub fn length(&self) -> Real {
        self.lengths.last().copied().unwrap_or(0.0)
    }

    /// The point at arc length `s` (clamped), and the segment it lies on.
    #[must_use]
    pub fn at(&self, s: Real) -> (Vec2, usize) {
        let n = self.points.len();
        if n < 2 {
            return (self.points.first().copied().unwrap_or_default(), 0);
        }
        let s = s.clamp(0.0, self.length());
        let k = self.lengths.partition_point(|l| *l <= s).clamp(1, n - 1) - 1;
        let span = self.lengths[k + 1] - self.lengths[k];
        let f = if span > 0.0 { (s - self.lengths[k]) / span } else { 0.0 };
        (self.points[k] + (self.points[k + 1] - self.points[k]) * f, k)
    }

    /// The projection of `p` on segments `from..`, as far as arc length `until`: its arc
    /// length and distance.
    #[must_use]
    pub fn project(&self, p: Vec2, from: usize, until: Real) -> (Real, Real) {
        let mut best = (self.lengths.get(from).copied().unwrap_or(0.0), Real::INFINITY);
        for k in from..self.points.len().saturating_sub(1) {
            if self.lengths[k] > until {
                break;
            }
            let (a, b) = (self.points[k], self.points[k + 1]);
            let ab = b - a;
            let l2 = ab.norm_squared();
            let t = if l2 > 0.0 { ((p - a).dot(&ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
            let d = (a + ab * t - p).norm();
            if d < best.1 {
                best = (self.lengths[k] + t * l2.sqrt(), d);
            }
        }
        best
    }
}

/// Why the guidance last planned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Replans {
    /// Plans made, and of those, how many found no path.
    pub planned: u32,
    pub failed: u32,
    /// Times the path was checked against the obstacles as they are now (among moving
    /// obstacles, or with a map), one a replanning period at most.
    pub checked: u32,
}

/// A planner guided along a global path; see the crate docs.
#[derive(Debug, Clone)]
pub struct Guided<P> {
    inner: P,
    config: GuidanceConfig,
    name: String,
    grid: Grid,
    path: Path,
    /// Arc length of the robot's progress along the path.
    progress: Real,
    /// When the path was last planned, or last checked against the obstacles, s.
    checked_at: Real,
    moving_obstacles: bool,
    /// The world could not be covered by a grid: no guidance.
    uncovered: bool,
    replans: Replans,
    cells: Vec<Vec2>,
}

/// The most cells of a guidance grid (1 MB of flags), at most 4,096 a side; larger worlds
/// get coarser cells.
const MAX_CELLS: Real = 1.0e6;

impl<P: Planner> Guided<P> {
    pub fn new(inner: P, config: GuidanceConfig) -> Self {
        let name = format!("{}+guided", inner.name());
        Guided {
            inner,
            config,
            name,
            grid: Grid::default(),
            path: Path::default(),
            progress: 0.0,
            checked_at: 0.0,
            moving_obstacles: false,
            uncovered: false,
            replans: Replans::default(),
            cells: Vec::new(),
        }
    }

    /// The path being followed now.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The robot's progress along it, m.
    #[must_use]
    pub fn progress(&self) -> Real {
        self.progress
    }

    #[must_use]
    pub fn replans(&self) -> Replans {
        self.replans
    }

    #[must_use]
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    fn cover(&mut self, obs: &Observation<'_>) {
        let m = self.config.margin;
        let (p, t) = (obs.robot.position, obs.target.position);
        let (low, high) = match obs.field {
            Some(f) => (
                Vec2::new(f.left.min(p.x).min(t.x) - m, f.bottom.min(p.y).min(t.y) - m),
                Vec2::new(f.right.max(p.x).max(t.x) + m, f.top.max(p.y).max(t.y) + m),
            ),
            None => {
                let grow = m + self.config.unknown_margin;
                (
                    Vec2::new(p.x.min(t.x) - grow, p.y.min(t.y) - grow),
                    Vec2::new(p.x.max(t.x) + grow, p.y.max(t.y) + grow),
                )
            }
        };
        // A world too large for the resolution gets coarser cells, so that the grid stays
        // within MAX_CELLS; one that cannot be covered at all gets no guidance.
        let size = high - low;
        let area = size.x * size.y;
        let side = size.x.max(size.y) / 4_096.0;
        let resolution = self.config.resolution.max((area / MAX_CELLS).sqrt()).max(side);
        if !(resolution.is_finite() && size.x.is_finite() && size.y.is_finite()) {
            self.grid.reshape(Vec2::zeros(), Vec2::zeros(), 1.0);
            self.uncovered = true;
            return;
        }
        self.uncovered = false;
        self.grid.reshape(low, high, resolution);
    }

    /// Marks the grid and plans from the robot to the target.
    fn plan(&mut self, obs: &Observation<'_>) {
        // A moving target (or a robot) that left the grid: cover the world again.
        let (r, t) = (self.grid.cell_of(obs.robot.position), self.grid.cell_of(obs.target.position));
        let inside = self.grid.contains(r) && self.grid.contains(t);
        if !(self.uncovered || inside) {
            self.cover(obs);
        }
        if self.uncovered {
            self.path.clear();
            return;
        }
        self.grid.mark(obs.obstacles, obs.limits.radius + self.config.clearance);
        self.replans.planned += 1;
        self.checked_at = obs.time;
        self.progress = 0.0;
        self.path.clear();
        let (start, goal) = (self.grid.cell_of(obs.robot.position), self.grid.cell_of(obs.target.position));
        // A start or goal buried deeper than a metre (or four cells) in obstacles has no path.
        let rings = ((1.0 / self.grid.resolution).ceil() as i32).clamp(4, 64);
        let cells = match (self.grid.nearest_free(start, rings), self.grid.nearest_free(goal, rings)) {
            (Some(s), Some(g)) => self.grid.astar(s, g, self.config.max_expansions),
            _ => None,
        };
        let Some(cells) = cells else {
            self.replans.failed += 1;
            return;
        };
        self.cells.clear();
        self.cells.push(obs.robot.position);
        self.cells.extend(cells.iter().map(|c| self.grid.centre(*c)));
        self.cells.push(obs.target.position);
        self.shorten();
    }

    /// Keeps the vertices that line-of-sight cannot skip. The robot and the target may lie in
    /// blocked cells (hugging an obstacle), so the first and last hops are always kept.
    fn shorten(&mut self) {
        let n = self.cells.len();
        self.path.push(self.cells[0]);
        let mut k = 1.min(n - 1);
        self.path.push(self.cells[k]);
        while k + 2 < n {
            let mut far = k + 1;
            while far + 2 < n && self.grid.line_is_free(self.cells[k], self.cells[far + 1]) {
                far += 1;
            }
            k = far;
            self.path.push(self.cells[k]);
        }
        if n > 1 && k + 1 < n {
            self.path.push(self.cells[n - 1]);
        }
    }

    /// Whether to plan again now.
    fn must_replan(&mut self, obs: &Observation<'_>, distance: Real) -> bool {
        let due = obs.time - self.checked_at >= self.config.replan_period - 1e-9;
        if self.path.points.len() < 2 {
            return due;
        }
        let end = self.path.points[self.path.points.len() - 1];
        if distance > self.config.stray_distance || (end - obs.target.position).norm() > self.config.stray_distance {
            return true;
        }
        if !(due && (self.moving_obstacles || self.config.remember)) {
            return false;
        }
        // A path found clear is checked again a period later, not at every step after.
        self.checked_at = obs.time;
        self.replans.checked += 1;
        self.blocked_ahead(obs)
    }

    /// Whether the grid of the obstacles as they are now blocks the path ahead.
    fn blocked_ahead(&mut self, obs: &Observation<'_>) -> bool {
        self.grid.mark(obs.obstacles, obs.limits.radius + self.config.clearance);
        let (here, from) = self.path.at(self.progress);
        let points = &self.path.points;
        let next = (from + 1).min(points.len() - 1);
        // The last hop ends at the target, which may sit in a blocked cell.
        let last = points.len() - 1;
        (next < last && !self.grid.line_is_free(here, points[next]))
            || (next..last.saturating_sub(1)).any(|k| !self.grid.line_is_free(points[k], points[k + 1]))
    }

    /// The carrot and the stretch of path up to it; `None` when the real target is the one.
    fn carrot(&mut self, obs: &Observation<'_>) -> Option<(Vec2, usize, usize)> {
        let (_, seg) = self.path.at(self.progress);
        let until = self.progress + self.config.look_ahead + self.config.stray_distance;
        let (s, d) = self.path.project(obs.robot.position, seg, until);
        if self.must_replan(obs, d) {
            self.plan(obs);
        } else {
            self.progress = self.progress.max(s);
        }
        let ahead = self.progress + self.config.look_ahead;
        if self.path.points.len() < 2 || ahead >= self.path.length() {
            return None;
        }
        let (carrot, k) = self.path.at(ahead);
        Some((carrot, self.path.at(self.progress).1, k))
    }
}

impl<P: Planner> PlannerInfo for Guided<P> {
    fn name(&self) -> &str {
        &self.name
    }

    fn inner(&self) -> Option<&dyn PlannerInfo> {
        Some(&self.inner)
    }
}

impl<P: Planner> Planner for Guided<P> {
    fn reset(&mut self, initial: &Observation<'_>) {
        self.replans = Replans::default();
        self.moving_obstacles = initial.obstacles.iter().any(|o| o.velocity != Vec2::zeros());
        self.grid.set_memory(self.config.remember);
        self.cover(initial);
        self.plan(initial);
        self.inner.reset(initial);
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        // Keyframed obstacles may start at rest.
        self.moving_obstacles |= obs.obstacles.iter().any(|o| o.velocity != Vec2::zeros());
        if self.config.remember {
            self.grid.remember(obs.obstacles, obs.limits.radius + self.config.clearance);
        }
        match self.carrot(obs) {
            None => {
                let path = if self.path.points.len() >= 2 {
                    let (_, from) = self.path.at(self.progress);
                    &self.path.points[from..]
                } else {
                    &[]
                };
                self.inner.command(&Observation { path, ..*obs })
            }
            Some((carrot, from, to)) => {
                let target = TargetState { position: carrot, velocity: Vec2::zeros() };
                let path = &self.path.points[from..=(to + 1).min(self.path.points.len() - 1)];
                self.inner.command(&Observation { target, path, ..*obs })
            }
        }
    }
}

impl world::WrapperConfig for GuidanceConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        GuidanceConfig::validate(self)
    }
    fn wrap(&self, inner: Box<dyn Planner + Send>) -> Box<dyn Planner + Send> {
        Box::new(Guided::new(inner, *self))
    }
}

#[cfg(test)]
mod tests;
