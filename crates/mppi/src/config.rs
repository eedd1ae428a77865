//! The typed configuration: Nav2's parameters with Nav2's defaults (crate README, where each
//! comes from), and the critics, each its own small struct with its weight and power.

use serde::{Deserialize, Serialize};
use world::config::{self, ConfigError};
use world::Real;

/// The optimizer's parameters (`nav2_mppi_controller/src/optimizer.cpp`, `getParams`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MppiConfig {
    /// Sampled control sequences per cycle (`batch_size`; `nav2_params.yaml`'s 2000).
    pub batch_size: usize,
    /// Points per sequence (`time_steps`).
    pub time_steps: usize,
    /// Seconds between them (`model_dt`).
    pub model_dt: Real,
    /// Optimisation passes per cycle (`iteration_count`).
    pub iteration_count: usize,
    /// Selectiveness of the softmax (`temperature`).
    pub temperature: Real,
    /// The control-cost trade-off (`gamma`).
    pub gamma: Real,
    /// Sampling standard deviations (`vx_std`, `vy_std`, `wz_std`).
    pub vx_std: Real,
    pub vy_std: Real,
    pub wz_std: Real,
    /// Slowest forward speed, m/s (`vx_min`, Nav2 −0.35); `None`: −0.35 for a drive that
    /// reverses, 0 for one that does not (the benchmarks' Jackal drives forwards only).
    pub vx_min: Option<Real>,
    /// Top turn rate, rad/s (`wz_max`), and within the drive's own.
    pub wz_max: Real,
    /// Accelerations, m/s² and rad/s² (`ax_max`, `ax_min`, `az_max`); `None`: the robot's
    /// `a_max` (Nav2's 3.0 would predict accelerations the robot cannot make).
    pub ax_max: Option<Real>,
    pub az_max: Real,
    /// Savitzky-Golay smoothing of the optimal sequence (Nav2's `sgf_order` 2; 1 a moving
    /// average; 0 none).
    pub sgf_order: u8,
    /// Draw new noise every cycle (`regenerate_noises`); off, the noise drawn at reset is used
    /// each cycle, as Nav2's default does.
    pub regenerate_noises: bool,
    /// Ours, not Nav2's: the share of the batch whose noise is held over the horizon (each
    /// such sample's first draw at every step). Nav2's per-step noise averages out along a
    /// sample: at `vx_std` 0.2 its end point spreads about 0.08 m over 2.8 s, so a batch
    /// cannot reach a detour the last solution does not already lean towards; a held draw
    /// spreads it 0.56 m. 0 (the default) is Nav2's batch.
    pub held_noise_share: Real,
    /// The noise's seed (the world's SplitMix64).
    pub seed: u64,
    /// The local path: points this far apart, m, this far ahead of the robot, m (Nav2's
    /// path handler's `prune_distance`).
    pub path_resolution: Real,
    pub prune_distance: Real,
    /// The cell of the costmap the obstacle critics read, m (Nav2's local costmap's).
    pub costmap_resolution: Real,
    pub critics: Critics,
}

impl Default for MppiConfig {
    fn default() -> Self {
        MppiConfig {
            batch_size: 2000,
            time_steps: 56,
            model_dt: 0.05,
            iteration_count: 1,
            temperature: 0.3,
            gamma: 0.015,
            vx_std: 0.2,
            vy_std: 0.2,
            wz_std: 0.4,
            vx_min: None,
            wz_max: 1.9,
            ax_max: None,
            az_max: 3.5,
            sgf_order: 2,
            regenerate_noises: false,
            held_noise_share: 0.0,
            seed: 0,
            path_resolution: 0.05,
            prune_distance: 2.0,
            costmap_resolution: 0.05,
            critics: Critics::default(),
        }
    }
}

/// Nav2's critics as `nav2_params.yaml` sets them, and one of ours for moving obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Critics {
    pub constraint: Constraint,
    pub cost: Cost,
    pub obstacles: Obstacles,
    pub goal: Goal,
    pub goal_angle: GoalAngle,
    pub path_align: PathAlign,
    pub path_follow: PathFollow,
    pub path_angle: PathAngle,
    pub prefer_forward: PreferForward,
    pub moving: Moving,
}

/// `ConstraintCritic`: the velocities past the limits, integrated over the horizon.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Constraint {
    pub enabled: bool,
    pub cost_weight: Real,
    pub cost_power: u32,
}

impl Default for Constraint {
    fn default() -> Self {
        Constraint { enabled: true, cost_weight: 4.0, cost_power: 1 }
    }
}

/// The costmap's inflation, from which both obstacle critics read their costs (Nav2's
/// `inflation_layer` in `nav2_params.yaml`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Inflation {
    /// Distance from the robot's centre to a surface within which cost is paid, m.
    pub inflation_radius: Real,
    pub cost_scaling_factor: Real,
}

impl Default for Inflation {
    fn default() -> Self {
        Inflation { inflation_radius: 0.7, cost_scaling_factor: 3.0 }
    }
}

/// `CostCritic`: the inflated cost along each trajectory; a collision costs `collision_cost`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Cost {
    pub enabled: bool,
    pub cost_weight: Real,
    pub cost_power: u32,
    pub critical_cost: Real,
    pub near_collision_cost: Real,
    pub collision_cost: Real,
    pub near_goal_distance: Real,
    pub trajectory_point_step: usize,
    pub inflation: Inflation,
}

impl Default for Cost {
    fn default() -> Self {
        Cost {
            enabled: true,
            cost_weight: 3.81,
            cost_power: 1,
            critical_cost: 300.0,
            near_collision_cost: 253.0,
            collision_cost: 1_000_000.0,
            near_goal_distance: 1.0,
            trajectory_point_step: 2,
            inflation: Inflation::default(),
        }
    }
}

/// `ObstaclesCritic`: the distance to obstacles, Nav2's alternative to `CostCritic` (off).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Obstacles {
    pub enabled: bool,
    pub critical_weight: Real,
    pub repulsion_weight: Real,
    pub cost_power: u32,
    pub collision_cost: Real,
    pub collision_margin_distance: Real,
    pub near_goal_distance: Real,
    pub inflation: Inflation,
}

impl Default for Obstacles {
    fn default() -> Self {
        Obstacles {
            enabled: false,
            critical_weight: 20.0,
            repulsion_weight: 1.5,
            cost_power: 1,
            collision_cost: 100_000.0,
            collision_margin_distance: 0.1,
            near_goal_distance: 0.5,
            inflation: Inflation::default(),
        }
    }
}

/// `GoalCritic`: the mean distance to the goal, within `threshold_to_consider` of it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Goal {
    pub enabled: bool,
    pub cost_weight: Real,
    pub cost_power: u32,
    pub threshold_to_consider: Real,
}

impl Default for Goal {
    fn default() -> Self {
        Goal { enabled: true, cost_weight: 5.0, cost_power: 1, threshold_to_consider: 1.4 }
    }
}

/// `GoalAngleCritic`: the heading against the goal's, near it (the goal's heading: the
/// path's last direction; the benchmarks' goals have none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoalAngle {
    pub enabled: bool,
    pub cost_weight: Real,
    pub cost_power: u32,
    pub threshold_to_consider: Real,
}

impl Default for GoalAngle {
    fn default() -> Self {
        GoalAngle { enabled: true, cost_weight: 3.0, cost_power: 1, threshold_to_consider: 0.5 }
    }
}

/// `PathAlignCritic`: the mean distance of each trajectory's points to the path point at
/// the same arc length.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathAlign {
    pub enabled: bool,
    pub cost_weight: Real,
    pub cost_power: u32,
    pub threshold_to_consider: Real,
    pub offset_from_furthest: usize,
    pub trajectory_point_step: usize,
    pub max_path_occupancy_ratio: Real,
}

impl Default for PathAlign {
    fn default() -> Self {
        PathAlign {
            enabled: true,
            cost_weight: 14.0,
            cost_power: 1,
            threshold_to_consider: 0.5,
            offset_from_furthest: 20,
            trajectory_point_step: 4,
            max_path_occupancy_ratio: 0.05,
        }
    }
}

/// `PathFollowCritic`: the end of each trajectory against a path point a little beyond the
/// furthest any trajectory reached.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathFollow {
    pub enabled: bool,
    pub cost_weight: Real,
    pub cost_power: u32,
    pub offset_from_furthest: usize,
    pub threshold_to_consider: Real,
}

impl Default for PathFollow {
    fn default() -> Self {
        PathFollow {
            enabled: true,
            cost_weight: 5.0,
            cost_power: 1,
            offset_from_furthest: 5,
            threshold_to_consider: 1.4,
        }
    }
}

/// `PathAngleCritic` (its forward-preference mode): the end heading against the direction to
/// a path point ahead, when the robot faces away from it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathAngle {
    pub enabled: bool,
    pub cost_weight: Real,
    pub cost_power: u32,
    pub offset_from_furthest: usize,
    pub threshold_to_consider: Real,
    pub max_angle_to_furthest: Real,
}

impl Default for PathAngle {
    fn default() -> Self {
        PathAngle {
            enabled: true,
            cost_weight: 2.0,
            cost_power: 1,
            offset_from_furthest: 4,
            threshold_to_consider: 0.5,
            max_angle_to_furthest: 1.0,
        }
    }
}

/// `PreferForwardCritic`: reversing, integrated over the horizon.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PreferForward {
    pub enabled: bool,
    pub cost_weight: Real,
    pub cost_power: u32,
    pub threshold_to_consider: Real,
}

impl Default for PreferForward {
    fn default() -> Self {
        PreferForward { enabled: true, cost_weight: 5.0, cost_power: 1, threshold_to_consider: 0.5 }
    }
}

/// Ours, not Nav2's: the moving obstacles (those the robot is told or sees move) where they
/// will be at each point's time, at constant velocity, costed as `cost` costs a static one.
/// On, they leave the static costmap; off, they stand in it where they are now, as in
/// Nav2's costmap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Moving {
    pub enabled: bool,
    /// Slower than this, m/s, an obstacle counts as standing.
    pub min_speed: Real,
    /// How far ahead, s, a mover's extrapolation is believed: the points after it do not see
    /// the movers at all (`null`: the whole horizon). A straight extrapolation of a cylinder
    /// that turns is wrong long before 2.8 s, and a mover met late in the horizon costs a
    /// sample as much as one met now.
    pub horizon: Option<Real>,
    /// How fast, m/s, a mover's disc grows with the look-ahead: a point `t` ahead sees it
    /// `growth·t` wider, the doubt of a constant-velocity extrapolation (DynaBARN's
    /// cylinders turn).
    pub growth: Real,
    /// A sample that collides costs `collision_cost·(2 − t/T)`, `t` the time of its first
    /// collision and `T` the horizon, rather than `collision_cost` however late: when every
    /// sample meets a mover (one faster than the robot, from behind), the one that meets it
    /// latest leads, where Nav2's equal costs leave an average of them all (the robot stops).
    pub later_collisions_cheaper: bool,
}

impl Default for Moving {
    fn default() -> Self {
        Moving { enabled: true, min_speed: 0.05, horizon: None, growth: 0.0, later_collisions_cheaper: false }
    }
}

impl Moving {
    /// How many of a sample's `time_steps` points, `(k + 1)·model_dt` ahead, see the movers.
    pub fn steps_seen(&self, time_steps: usize, model_dt: Real) -> usize {
        match self.horizon {
            // Truncation is the intent: point k sees a mover when (k + 1)·dt ≤ horizon.
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "validated non-negative, capped"
            )]
            Some(h) => ((h / model_dt + 1e-9).floor() as usize).min(time_steps),
            None => time_steps,
        }
    }
}

fn weight_and_power(at: &str, w: Real, p: u32) -> Result<(), ConfigError> {
    config::non_negative("cost_weight", w).map_err(|e| e.within(at))?;
    if !(1..=4).contains(&p) {
        return Err(ConfigError::new(format!("{at}.cost_power"), format!("must lie in 1..=4, got {p}")));
    }
    Ok(())
}

impl Inflation {
    fn validate(&self) -> Result<(), ConfigError> {
        config::positive("inflation_radius", self.inflation_radius)?;
        config::non_negative("cost_scaling_factor", self.cost_scaling_factor)
    }
}

impl Critics {
    /// Checks every critic; the error names `critics.NAME.FIELD`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let c = self;
        weight_and_power("constraint", c.constraint.cost_weight, c.constraint.cost_power)?;
        weight_and_power("cost", c.cost.cost_weight, c.cost.cost_power)?;
        for (name, x) in [
            ("critical_cost", c.cost.critical_cost),
            ("near_collision_cost", c.cost.near_collision_cost),
            ("collision_cost", c.cost.collision_cost),
            ("near_goal_distance", c.cost.near_goal_distance),
        ] {
            config::non_negative(name, x).map_err(|e| e.within("cost"))?;
        }
        if c.cost.trajectory_point_step == 0 {
            return Err(ConfigError::new("cost.trajectory_point_step", "must be at least 1"));
        }
        c.cost.inflation.validate().map_err(|e| e.within("cost.inflation"))?;
        if !(1..=4).contains(&c.obstacles.cost_power) {
            return Err(ConfigError::new("obstacles.cost_power", "must lie in 1..=4"));
        }
        for (name, x) in [
            ("critical_weight", c.obstacles.critical_weight),
            ("repulsion_weight", c.obstacles.repulsion_weight),
            ("collision_cost", c.obstacles.collision_cost),
            ("collision_margin_distance", c.obstacles.collision_margin_distance),
            ("near_goal_distance", c.obstacles.near_goal_distance),
        ] {
            config::non_negative(name, x).map_err(|e| e.within("obstacles"))?;
        }
        c.obstacles.inflation.validate().map_err(|e| e.within("obstacles.inflation"))?;
        for (name, w, p, t) in [
            ("goal", c.goal.cost_weight, c.goal.cost_power, c.goal.threshold_to_consider),
            ("goal_angle", c.goal_angle.cost_weight, c.goal_angle.cost_power, c.goal_angle.threshold_to_consider),
            ("path_align", c.path_align.cost_weight, c.path_align.cost_power, c.path_align.threshold_to_consider),
            ("path_follow", c.path_follow.cost_weight, c.path_follow.cost_power, c.path_follow.threshold_to_consider),
            ("path_angle", c.path_angle.cost_weight, c.path_angle.cost_power, c.path_angle.threshold_to_consider),
            (
                "prefer_forward",
                c.prefer_forward.cost_weight,
                c.prefer_forward.cost_power,
                c.prefer_forward.threshold_to_consider,
            ),
        ] {
            weight_and_power(name, w, p)?;
            config::non_negative("threshold_to_consider", t).map_err(|e| e.within(name))?;
        }
        if c.path_align.trajectory_point_step == 0 {
            return Err(ConfigError::new("path_align.trajectory_point_step", "must be at least 1"));
        }
        config::within("max_path_occupancy_ratio", c.path_align.max_path_occupancy_ratio, 0.0, 1.0)
            .map_err(|e| e.within("path_align"))?;
        config::within("max_angle_to_furthest", c.path_angle.max_angle_to_furthest, 0.0, std::f64::consts::PI)
            .map_err(|e| e.within("path_angle"))?;
        config::non_negative("min_speed", c.moving.min_speed).map_err(|e| e.within("moving"))?;
        config::non_negative("growth", c.moving.growth).map_err(|e| e.within("moving"))?;
        if let Some(h) = c.moving.horizon {
            config::non_negative("horizon", h).map_err(|e| e.within("moving"))?;
        }
        Ok(())
    }
}

impl MppiConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(1..=100_000).contains(&self.batch_size) {
            return Err(ConfigError::new("batch_size", format!("must lie in 1..=100000, got {}", self.batch_size)));
        }
        if !(2..=1000).contains(&self.time_steps) {
            return Err(ConfigError::new("time_steps", format!("must lie in 2..=1000, got {}", self.time_steps)));
        }
        if !(1..=10).contains(&self.iteration_count) {
            return Err(ConfigError::new("iteration_count", "must lie in 1..=10"));
        }
        config::positive("model_dt", self.model_dt)?;
        config::positive("temperature", self.temperature)?;
        config::non_negative("gamma", self.gamma)?;
        config::non_negative("vx_std", self.vx_std)?;
        config::non_negative("vy_std", self.vy_std)?;
        config::non_negative("wz_std", self.wz_std)?;
        config::within("held_noise_share", self.held_noise_share, 0.0, 1.0)?;
        if let Some(v) = self.vx_min {
            config::finite("vx_min", v)?;
        }
        config::positive("wz_max", self.wz_max)?;
        if let Some(a) = self.ax_max {
            config::positive("ax_max", a)?;
        }
        config::positive("az_max", self.az_max)?;
        if self.sgf_order > 2 {
            return Err(ConfigError::new("sgf_order", format!("must be 0, 1 or 2, got {}", self.sgf_order)));
        }
        config::positive("path_resolution", self.path_resolution)?;
        config::positive("prune_distance", self.prune_distance)?;
        config::within("costmap_resolution", self.costmap_resolution, 0.005, 1.0)?;
        self.critics.validate().map_err(|e| e.within("critics"))
    }
}
