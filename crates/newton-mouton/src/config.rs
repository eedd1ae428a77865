//! The baseline's constants. Mouton's report was never published; every constant marked
//! "reconstructed" is a choice made here, with the reasoning in its doc comment.

use world::settings::{Configurable, SettingError, SettingValue};
use world::Real;

/// How the velocity cap near significant obstacles depends on the distance to the nearest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VelocityCap {
    /// `v_cap = min(v_max, √(2 a_max d))`: the speed from which the robot can still stop
    /// before the obstacle's surface (reconstructed; the default).
    StoppingDistance,
    /// `v_cap = v_max · min(1, d / d_s)`.
    Linear { full_speed_distance: Real },
    /// No cap.
    Off,
}

/// Every constant of the baseline.
#[derive(Debug, Clone, PartialEq)]
pub struct MoutonConfig {
    /// Exponent `q` of the target weight `w_t = 1/ρ_t^q` (eq. 18-19). Reconstructed: `q = 1`
    /// makes the target gradient's length constant (2), which is the stated motivation: not
    /// too strong far away, not too flat near the target.
    pub target_weight_exponent: Real,
    /// Critical collision angle `θ_c` of criteria (14) and (15), rad. Reconstructed: 30°,
    /// an obstacle within ±30° of the direction to the target (or of the relative velocity)
    /// is in the way.
    pub critical_angle: Real,
    /// Replace the fixed `θ_c` by each obstacle's collision cone `asin(R/ρ_s)`.
    pub collision_cone: bool,
    /// Criterion 3: obstacles whose surface is within this distance are significant, m.
    /// Report: 1 m ("trial and error").
    pub proximity_range: Real,
    /// `κ` of the penalty factor `exp(−κ·clearance)` (eq. 16), 1/m. Reconstructed: 1, so that
    /// the factor is 1 at contact and 0.37 at the 1 m proximity range.
    pub penalty_sharpness: Real,
    /// Penalty lost per step once no criterion holds. Report: 0.1.
    pub penalty_decay: Real,
    /// `ε` of the Papalambros & Wilde shift: the corrected Hessian's smallest eigenvalue.
    /// Reconstructed: 0.1, as in the reconstruction of the report's `Hessian_Local`.
    pub hessian_margin: Real,
    pub velocity_cap: VelocityCap,
    /// Local-minimum ghosts (report 3.1).
    pub ghosts: bool,
    /// The robot counts as stuck when it moved less than `stuck_distance` in `stuck_window`.
    /// Report: 1 m in 1 s.
    pub stuck_window: Real,
    pub stuck_distance: Real,
    /// Radius and weight of a local-minimum ghost. Reconstructed by analogy with the wall
    /// ghost: 0.1 m and 1.
    pub ghost_radius: Real,
    pub ghost_weight: Real,
    /// Weight a ghost loses per step once the robot is no longer stuck. Reconstructed: 0.05,
    /// as the wall ghost.
    pub ghost_decay: Real,
    /// No new ghost within this distance of a live one or of the robot, m. Reconstructed:
    /// 0.25 m, a few ghost radii.
    pub ghost_spacing: Real,
    /// Most ghosts alive at once (the oldest is replaced). Reconstructed: 16.
    pub max_ghosts: usize,
    /// Mouton's wall ghost (appendix `FieldGhosts`, followed exactly).
    pub wall_ghost: bool,
    /// Virtual obstacles for moving obstacles (report 3.3).
    pub virtual_obstacles: bool,
    /// The virtual obstacle sits this fraction of the way from the robot to the predicted
    /// contact point. Reconstructed: 0.5 ("closer towards the robot").
    pub virtual_fraction: Real,
    /// ... and is shifted sideways by this fraction of the combined radius, towards the real
    /// obstacle's side. Reconstructed: 0.5.
    pub virtual_shift: Real,
}

impl Default for MoutonConfig {
    fn default() -> Self {
        MoutonConfig {
            target_weight_exponent: 1.0,
            critical_angle: std::f64::consts::FRAC_PI_6,
            collision_cone: false,
            proximity_range: 1.0,
            penalty_sharpness: 1.0,
            penalty_decay: 0.1,
            hessian_margin: 0.1,
            velocity_cap: VelocityCap::StoppingDistance,
            ghosts: true,
            stuck_window: 1.0,
            stuck_distance: 1.0,
            ghost_radius: 0.1,
            ghost_weight: 1.0,
            ghost_decay: 0.05,
            ghost_spacing: 0.25,
            max_ghosts: 16,
            wall_ghost: true,
            virtual_obstacles: true,
            virtual_fraction: 0.5,
            virtual_shift: 0.5,
        }
    }
}

const KEYS: &[&str] = &[
    "target_weight_exponent",
    "critical_angle",
    "collision_cone",
    "proximity_range",
    "penalty_sharpness",
    "penalty_decay",
    "hessian_margin",
    "velocity_cap",
    "velocity_cap_distance",
    "ghosts",
    "stuck_window",
    "stuck_distance",
    "ghost_radius",
    "ghost_weight",
    "ghost_decay",
    "ghost_spacing",
    "max_ghosts",
    "wall_ghost",
    "virtual_obstacles",
    "virtual_fraction",
    "virtual_shift",
];

impl Configurable for MoutonConfig {
    fn keys(&self) -> &'static [&'static str] {
        KEYS
    }

    fn set(&mut self, key: &str, value: &SettingValue) -> Result<(), SettingError> {
        match key {
            "target_weight_exponent" => self.target_weight_exponent = value.non_negative(key)?,
            "critical_angle" => {
                let a = value.positive(key)?;
                if a >= std::f64::consts::FRAC_PI_2 {
                    return Err(SettingError::invalid(key, format!("must be below π/2, got {a}")));
                }
                self.critical_angle = a;
            }
            "collision_cone" => self.collision_cone = value.boolean(key)?,
            "proximity_range" => self.proximity_range = value.non_negative(key)?,
            "penalty_sharpness" => self.penalty_sharpness = value.non_negative(key)?,
            "penalty_decay" => self.penalty_decay = value.positive(key)?,
            "hessian_margin" => self.hessian_margin = value.positive(key)?,
            "velocity_cap" => {
                self.velocity_cap = match value.text(key)? {
                    "stopping" | "stopping-distance" => VelocityCap::StoppingDistance,
                    "linear" => VelocityCap::Linear { full_speed_distance: 1.0 },
                    "off" => VelocityCap::Off,
                    other => {
                        return Err(SettingError::invalid(
                            key,
                            format!("expected stopping, linear or off, got {other:?}"),
                        ))
                    }
                }
            }
            "velocity_cap_distance" => {
                self.velocity_cap = VelocityCap::Linear { full_speed_distance: value.positive(key)? };
            }
            "ghosts" => self.ghosts = value.boolean(key)?,
            "stuck_window" => self.stuck_window = value.positive(key)?,
            "stuck_distance" => self.stuck_distance = value.non_negative(key)?,
            "ghost_radius" => self.ghost_radius = value.positive(key)?,
            "ghost_weight" => self.ghost_weight = value.positive(key)?,
            "ghost_decay" => self.ghost_decay = value.positive(key)?,
            "ghost_spacing" => self.ghost_spacing = value.non_negative(key)?,
            "max_ghosts" => {
                let x = value.non_negative(key)?;
                if x.fract() != 0.0 || x > 1024.0 {
                    return Err(SettingError::invalid(key, format!("must be a whole number up to 1024, got {x}")));
                }
                self.max_ghosts = x as usize;
            }
            "wall_ghost" => self.wall_ghost = value.boolean(key)?,
            "virtual_obstacles" => self.virtual_obstacles = value.boolean(key)?,
            "virtual_fraction" => {
                let x = value.positive(key)?;
                if x > 1.0 {
                    return Err(SettingError::invalid(key, format!("must lie in (0, 1], got {x}")));
                }
                self.virtual_fraction = x;
            }
            "virtual_shift" => self.virtual_shift = value.non_negative(key)?,
            _ => return Err(SettingError::unknown(key, KEYS)),
        }
        Ok(())
    }
}
