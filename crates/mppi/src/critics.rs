//! The critics (`nav2_mppi_controller/src/critics/`), each adding its cost to every sample.
//! Each reads the batch and what the cycle knows ([`Scene`]); the heading critics (goal
//! angle, path angle, prefer forward) do not apply to the holonomic robot, which has none.

use world::{ObstacleState, Real, Vec2};

use crate::clearance::{Clearance, CostTable, INSCRIBED};
use crate::config::Critics;
use crate::optimizer::{Batch, Limits, State};
use crate::path::LocalPath;

/// What the critics know of one cycle.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    pub state: State,
    pub holonomic: bool,
    pub limits: Limits,
    pub model_dt: Real,
    pub robot_radius: Real,
    pub clearance: &'a Clearance,
    /// The cost critic's inflation, tabulated.
    pub costs: &'a CostTable,
    /// The moving obstacles, where they are now; each point sees them where they will be.
    pub movers: &'a [ObstacleState],
    /// How many of a sample's first points see the movers (`Moving::steps_seen`).
    pub mover_steps: usize,
    /// How fast, m/s, a mover's disc grows with the look-ahead (`Moving::growth`).
    pub mover_growth: Real,
    /// Whether a later collision costs less (`Moving::later_collisions_cheaper`).
    pub later_collisions_cheaper: bool,
    pub path: &'a LocalPath,
    pub goal: Vec2,
}

impl Scene<'_> {
    /// The distance from the robot's centre at point `k` (`(k + 1)·model_dt` ahead) to the
    /// nearest surface.
    #[inline]
    fn distance(&self, x: Real, y: Real, k: usize) -> Real {
        let mut d = self.clearance.at(x, y);
        if k < self.mover_steps {
            let t = (k + 1) as Real * self.model_dt;
            let grown = self.mover_growth * t;
            for m in self.movers {
                let c = m.position + m.velocity * t;
                let dx = x - c.x;
                let dy = y - c.y;
                let radius = m.radius + grown;
                let reach = d + radius;
                let sq = dx * dx + dy * dy;
                if sq < reach * reach {
                    d = d.min(sq.sqrt() - radius);
                }
            }
        }
        d
    }

    /// What a sample whose first collision is at point `j` of `cols` costs, `base` the
    /// critic's `collision_cost`.
    #[inline]
    fn collision_cost(&self, base: Real, j: usize, cols: usize) -> Real {
        if self.later_collisions_cheaper {
            base * (2.0 - (j + 1) as Real / cols as Real)
        } else {
            base
        }
    }
}

/// `√(x² + y²)`: `hypot`'s care for overflow costs several times as much, and these are
/// metres.
#[inline]
fn norm(x: Real, y: Real) -> Real {
    (x * x + y * y).sqrt()
}

fn powered(x: Real, power: u32) -> Real {
    if power > 1 {
        x.powi(power as i32)
    } else {
        x
    }
}

/// The signed difference `to − from`, in `(−π, π]`.
#[inline]
fn angle_between(from: Real, to: Real) -> Real {
    let d = (to - from).rem_euclid(std::f64::consts::TAU);
    if d > std::f64::consts::PI {
        d - std::f64::consts::TAU
    } else {
        d
    }
}

/// Scores the batch with every enabled critic into `costs`; returns whether every sample
/// collides (Nav2's `fail_flag`).
pub fn score(critics: &Critics, scene: &Scene<'_>, batch: &Batch, scratch: &mut Scratch, costs: &mut [Real]) -> bool {
    costs.fill(0.0);
    let mut furthest = None;
    constraint(critics, scene, batch, scratch, costs);
    let mut all_collide = false;
    if critics.cost.enabled {
        all_collide |= cost(critics, scene, batch, costs);
    }
    if critics.obstacles.enabled {
        all_collide |= obstacles(critics, scene, batch, scratch, costs);
    }
    goal(critics, scene, batch, costs);
    goal_angle(critics, scene, batch, costs);
    path_align(critics, scene, batch, &mut furthest, costs);
    path_follow(critics, scene, batch, &mut furthest, costs);
    path_angle(critics, scene, batch, &mut furthest, costs);
    prefer_forward(critics, scene, batch, scratch, costs);
    all_collide
}

/// `ConstraintCritic`: speeds past the limits, integrated. Each sample's sum in the order of
/// its steps, the samples side by side.
fn constraint(c: &Critics, s: &Scene<'_>, b: &Batch, scratch: &mut Scratch, costs: &mut [Real]) {
    let k = &c.constraint;
    if !k.enabled {
        return;
    }
    let (n, l) = (b.rows, s.limits);
    let sums = &mut scratch.raw;
    sums.fill(0.0);
    for step in 0..b.cols {
        let vx = &b.v[0][step * n..(step + 1) * n];
        if s.holonomic {
            let vy = &b.v[1][step * n..(step + 1) * n];
            for ((sum, vx), vy) in sums.iter_mut().zip(vx).zip(vy) {
                *sum += (vx - l.vx_max).max(0.0) + (l.vx_min - vx).max(0.0);
                *sum += (vy.abs() - l.vy_max).max(0.0);
            }
        } else {
            for (sum, vx) in sums.iter_mut().zip(vx) {
                *sum += (vx - l.vx_max).max(0.0) + (l.vx_min - vx).max(0.0);
            }
        }
    }
    for (cost, sum) in costs.iter_mut().zip(sums.iter()) {
        *cost += powered(sum * s.model_dt * k.cost_weight, k.cost_power);
    }
}

/// `CostCritic`: the inflated cost of every `trajectory_point_step`-th point; a collision
/// costs `collision_cost`. Returns whether every sample collides.
fn cost(c: &Critics, s: &Scene<'_>, b: &Batch, costs: &mut [Real]) -> bool {
    let k = &c.cost;
    let near_goal = s.path.length < k.near_goal_distance;
    let strided = (b.cols - 1) / k.trajectory_point_step + 1;
    let weight = k.cost_weight / 254.0 / strided as Real;
    let mut all_collide = true;
    for (r, total) in costs.iter_mut().enumerate() {
        let (traj, collided) = if s.movers.is_empty() {
            static_trajectory_cost(k, s, b, r, near_goal)
        } else {
            trajectory_cost(k, s, b, r, near_goal)
        };
        all_collide &= collided;
        *total += powered(traj * weight, k.cost_power);
    }
    all_collide
}

/// One sample's cost and whether it collides, each point's distance to the nearest surface,
/// the moving obstacles' included, through the cost table.
fn trajectory_cost(k: &crate::config::Cost, s: &Scene<'_>, b: &Batch, r: usize, near_goal: bool) -> (Real, bool) {
    let mut traj = 0.0;
    for j in (0..b.cols).step_by(k.trajectory_point_step) {
        let i = b.at(r, j);
        let d = s.distance(b.x[i], b.y[i], j);
        if d > k.inflation.inflation_radius {
            continue;
        }
        let pose_cost = s.costs.cost(d);
        if pose_cost < 1.0 {
            continue;
        }
        if pose_cost >= INSCRIBED {
            return (s.collision_cost(k.collision_cost, j, b.cols), true);
        }
        traj += point_cost(k, pose_cost, near_goal);
    }
    (traj, false)
}

/// [`trajectory_cost`] when nothing moves: each point reads its cell's cost, and no branch
/// but the grid's edge (a collision anywhere decides the sample at the end, as an early
/// return would: the points after it add nothing that counts).
fn static_trajectory_cost(
    k: &crate::config::Cost,
    s: &Scene<'_>,
    b: &Batch,
    r: usize,
    near_goal: bool,
) -> (Real, bool) {
    let (mut traj, mut collided) = (0.0, false);
    for j in (0..b.cols).step_by(k.trajectory_point_step) {
        let i = b.at(r, j);
        let pose_cost = s.clearance.cost_at(b.x[i], b.y[i]);
        collided |= pose_cost >= INSCRIBED;
        // Adding zero leaves a sum that starts at +0 as it is: the same sum as skipping.
        traj += if pose_cost < 1.0 { 0.0 } else { point_cost(k, pose_cost, near_goal) };
    }
    if collided {
        (k.collision_cost, true)
    } else {
        (traj, false)
    }
}

/// What one point below the inscribed cost adds: `critical_cost` near a collision, else its
/// cost, except near the goal.
#[inline]
fn point_cost(k: &crate::config::Cost, pose_cost: Real, near_goal: bool) -> Real {
    if pose_cost >= k.near_collision_cost {
        k.critical_cost
    } else if near_goal {
        0.0
    } else {
        pose_cost
    }
}

/// `ObstaclesCritic`: near collisions inside `collision_margin_distance` and a repulsion
/// inside the inflation, normalised against the batch's least; a collision costs
/// `collision_cost`. `raw` and `repulsion` are scratch, a value per sample. Returns whether
/// every sample collides.
fn obstacles(c: &Critics, s: &Scene<'_>, b: &Batch, scratch: &mut Scratch, costs: &mut [Real]) -> bool {
    let k = &c.obstacles;
    let radius = k.inflation.inflation_radius;
    let near_goal = s.path.length < k.near_goal_distance;
    let t = b.cols;
    let mut all_collide = true;
    for (r, (raw_out, rep_out)) in scratch.raw.iter_mut().zip(scratch.repulsion.iter_mut()).enumerate() {
        let (mut raw, mut repulsion, mut collided) = (0.0, 0.0, None);
        for j in 0..t {
            let i = b.at(r, j);
            let d = s.distance(b.x[i], b.y[i], j);
            if d > radius {
                continue;
            }
            if d <= s.robot_radius {
                collided = Some(j);
                break;
            }
            let to_object = d - s.robot_radius;
            if to_object < k.collision_margin_distance {
                raw += k.collision_margin_distance - to_object;
            }
            if !near_goal {
                repulsion += radius - to_object;
            }
        }
        all_collide &= collided.is_some();
        *raw_out = collided.map_or(raw, |j| s.collision_cost(k.collision_cost, j, t));
        *rep_out = repulsion;
    }
    let least = scratch.repulsion.iter().copied().fold(Real::INFINITY, Real::min);
    for ((total, raw), rep) in costs.iter_mut().zip(&scratch.raw).zip(&scratch.repulsion) {
        let term = k.critical_weight * raw + k.repulsion_weight * (rep - least) / t as Real;
        *total += powered(term, k.cost_power);
    }
    all_collide
}

/// Per-sample scratch for the critics that need the whole batch before they score.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    pub raw: Vec<Real>,
    pub repulsion: Vec<Real>,
}

impl Scratch {
    pub fn reserve(&mut self, rows: usize) {
        for v in [&mut self.raw, &mut self.repulsion] {
            v.clear();
            v.resize(rows, 0.0);
        }
    }
}

/// `GoalCritic`: the mean distance to the goal, near it.
fn goal(c: &Critics, s: &Scene<'_>, b: &Batch, costs: &mut [Real]) {
    let k = &c.goal;
    if !k.enabled || s.path.length > k.threshold_to_consider {
        return;
    }
    let t = b.cols;
    for (r, cost) in costs.iter_mut().enumerate() {
        let mut sum = 0.0;
        for k in 0..t {
            let i = b.at(r, k);
            sum += norm(b.x[i] - s.goal.x, b.y[i] - s.goal.y);
        }
        *cost += powered(sum / t as Real * k.cost_weight, k.cost_power);
    }
}

/// `GoalAngleCritic`: the mean heading error against the path's last direction, near the goal.
fn goal_angle(c: &Critics, s: &Scene<'_>, b: &Batch, costs: &mut [Real]) {
    let k = &c.goal_angle;
    if !k.enabled || s.holonomic || s.path.length > k.threshold_to_consider || s.path.is_empty() {
        return;
    }
    let goal_yaw = *s.path.yaws.last().expect("a path has a point");
    let t = b.cols;
    for (r, cost) in costs.iter_mut().enumerate() {
        let sum: Real = (0..t).map(|k| angle_between(goal_yaw, b.yaw[b.at(r, k)]).abs()).sum();
        *cost += powered(sum / t as Real * k.cost_weight, k.cost_power);
    }
}

/// The furthest path point any sample reaches (`findPathFurthestReachedPoint`): for each,
/// the path point nearest its end among those within its arc length.
fn furthest_reached(s: &Scene<'_>, b: &Batch) -> usize {
    let path = s.path;
    let n = path.len();
    let t = b.cols;
    let mut best = 0;
    for r in 0..b.rows {
        let length = b.length[r];
        let reach = path.lengths.partition_point(|l| *l < length).min(n - 1);
        let last = b.at(r, t - 1);
        let end = Vec2::new(b.x[last], b.y[last]);
        let mut nearest = (Real::INFINITY, 0);
        for (j, p) in path.points[..=reach].iter().enumerate() {
            let d = (p - end).norm_squared();
            if d < nearest.0 {
                nearest = (d, j);
            }
        }
        best = best.max(nearest.1);
        if best == n - 1 {
            break;
        }
    }
    best
}

/// `PathAlignCritic`: the mean distance of each sample's points to the path point at the same
/// arc length, once the samples track the path and it is not blocked.
fn path_align(c: &Critics, s: &Scene<'_>, b: &Batch, furthest: &mut Option<usize>, costs: &mut [Real]) {
    let k = &c.path_align;
    if !k.enabled || s.path.length < k.threshold_to_consider || s.path.len() < 2 {
        return;
    }
    let reached = *furthest.get_or_insert_with(|| furthest_reached(s, b));
    if reached < k.offset_from_furthest {
        return;
    }
    let invalid = s.path.valid[..reached].iter().filter(|v| !**v).count() as Real;
    if invalid / reached as Real > k.max_path_occupancy_ratio && invalid > 2.0 {
        return;
    }
    let lengths = &s.path.lengths[..reached];
    let t = b.cols;
    for (r, cost) in costs.iter_mut().enumerate() {
        let (mut sum, mut samples, mut walked, mut at) = (0.0, 0u32, 0.0, 0usize);
        let (mut px, mut py) = (b.x[r], b.y[r]);
        for j in (k.trajectory_point_step..t).step_by(k.trajectory_point_step) {
            let i = b.at(r, j);
            let (x, y) = (b.x[i], b.y[i]);
            walked += norm(x - px, y - py);
            (px, py) = (x, y);
            at = closest_by_length(lengths, walked, at);
            if s.path.valid[at] {
                let p = s.path.points[at];
                sum += norm(p.x - x, p.y - y);
                samples += 1;
            }
        }
        let mean = if samples > 0 { sum / Real::from(samples) } else { 0.0 };
        *cost += powered(mean * k.cost_weight, k.cost_power);
    }
}

/// The path point whose arc length is nearest `length`, searching on from `from`
/// (`utils::findClosestPathPt`).
fn closest_by_length(lengths: &[Real], length: Real, from: usize) -> usize {
    let before = if from == 0 { 0.0 } else { lengths[from] };
    let mut last = before;
    for (i, l) in lengths.iter().enumerate().skip(from + 1) {
        if *l > length {
            return if length - last < l - length { i - 1 } else { i };
        }
        last = *l;
    }
    lengths.len() - 1
}

/// `PathFollowCritic`: the end of each sample against the first clear path point a little
/// beyond the furthest reached.
fn path_follow(c: &Critics, s: &Scene<'_>, b: &Batch, furthest: &mut Option<usize>, costs: &mut [Real]) {
    let k = &c.path_follow;
    if !k.enabled || s.path.len() < 2 || s.path.length < k.threshold_to_consider {
        return;
    }
    let reached = *furthest.get_or_insert_with(|| furthest_reached(s, b));
    let last = s.path.len() - 1;
    let mut idx = (reached + k.offset_from_furthest).min(last);
    while idx + 1 < last && !s.path.valid[idx] {
        idx += 1;
    }
    let p = s.path.points[idx];
    let t = b.cols;
    for (r, cost) in costs.iter_mut().enumerate() {
        let i = b.at(r, t - 1);
        *cost += powered(norm(b.x[i] - p.x, b.y[i] - p.y) * k.cost_weight, k.cost_power);
    }
}

/// `PathAngleCritic`, forward preference: when the robot faces more than
/// `max_angle_to_furthest` away from a path point ahead, each end heading against the
/// direction from the end to that point.
fn path_angle(c: &Critics, s: &Scene<'_>, b: &Batch, furthest: &mut Option<usize>, costs: &mut [Real]) {
    let k = &c.path_angle;
    if !k.enabled || s.holonomic || s.path.length < k.threshold_to_consider || s.path.is_empty() {
        return;
    }
    let reached = *furthest.get_or_insert_with(|| furthest_reached(s, b));
    let idx = (reached + k.offset_from_furthest).min(s.path.len() - 1);
    let p = s.path.points[idx];
    let towards = (p.y - s.state.position.y).atan2(p.x - s.state.position.x);
    if angle_between(s.state.yaw, towards).abs() < k.max_angle_to_furthest {
        return;
    }
    let t = b.cols;
    for (r, cost) in costs.iter_mut().enumerate() {
        let i = b.at(r, t - 1);
        let to = (p.y - b.y[i]).atan2(p.x - b.x[i]);
        *cost += powered(angle_between(b.yaw[i], to).abs() * k.cost_weight, k.cost_power);
    }
}

/// `PreferForwardCritic`: reversing, integrated, away from the goal. Each sample's sum in
/// the order of its steps, the samples side by side.
fn prefer_forward(c: &Critics, s: &Scene<'_>, b: &Batch, scratch: &mut Scratch, costs: &mut [Real]) {
    let k = &c.prefer_forward;
    if !k.enabled || s.holonomic || s.path.length < k.threshold_to_consider {
        return;
    }
    let n = b.rows;
    let back = &mut scratch.raw;
    back.fill(0.0);
    for step in 0..b.cols {
        for (sum, v) in back.iter_mut().zip(&b.v[0][step * n..(step + 1) * n]) {
            *sum += (-v).max(0.0);
        }
    }
    for (cost, back) in costs.iter_mut().zip(back.iter()) {
        *cost += powered(back * s.model_dt * k.cost_weight, k.cost_power);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_wrap_to_the_short_way_round() {
        assert!((angle_between(3.0, -3.0) - (std::f64::consts::TAU - 6.0)).abs() < 1e-12);
        assert!((angle_between(-3.0, 3.0) + (std::f64::consts::TAU - 6.0)).abs() < 1e-12);
        assert_eq!(angle_between(0.5, 0.25), -0.25);
    }

    #[test]
    fn the_closest_path_point_by_length_is_nav2s() {
        let lengths = [0.0, 0.1, 0.2, 0.3, 0.4];
        assert_eq!(closest_by_length(&lengths, 0.14, 0), 1);
        assert_eq!(closest_by_length(&lengths, 0.16, 0), 2);
        assert_eq!(closest_by_length(&lengths, 0.9, 0), 4);
        assert_eq!(closest_by_length(&lengths, 0.26, 2), 3);
    }
}
