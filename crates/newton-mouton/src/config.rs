//! The baseline's constants. Mouton's report was never published; every constant marked
//! "reconstructed" is a choice made here, with the reasoning in its doc comment.
//!
//! The configuration reads from JSON with unknown fields rejected and every field defaulted;
//! [`MoutonConfig::validate`] names any field out of range.

use serde::{Deserialize, Serialize};
use world::config::{self, ConfigError};
use world::Real;

/// How the velocity cap near significant obstacles depends on the distance to the nearest.
/// In JSON: `"stopping-distance"`, `"off"`, or `{"linear": {"full_speed_distance": 1.0}}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VelocityCap {
    /// `v_cap = min(v_max, √(2 a_max d))`: the speed from which the robot can still stop
    /// before the obstacle's surface (reconstructed; the default).
    #[serde(alias = "stopping")]
    StoppingDistance,
    /// `v_cap = v_max · min(1, d / d_s)`.
    #[serde(rename = "linear")]
    Linear { full_speed_distance: Real },
    /// No cap.
    Off,
}

/// What "within a one meter radius of the robot" (report 3, criterion 3) measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ProximityMeasure {
    /// From the robot's centre to the surface of the inflated obstacle: an obstacle is within
    /// the radius when any part of it is (the default).
    #[default]
    Surface,
    /// From the robot's centre to the obstacle's centre.
    Centre,
}

/// Every constant of the baseline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MoutonConfig {
    /// Exponent `q` of the target weight `w_t = 1/ρ_t^q` (eq. 18-19). Reconstructed: `q = 1`
    /// makes the target gradient's length constant (2), which is the stated motivation: not
    /// too strong far away, not too flat near the target.
    pub target_weight_exponent: Real,
    /// Critical collision angle `θ_c` of criteria (14) and (15), rad. Reconstructed: 30°,
    /// an obstacle within ±30° of the direction to the target (or of the relative velocity)
    /// is in the way.
    pub critical_angle: Real,
    /// Replace the fixed `θ_c` by each obstacle's collision cone `asin(R/ρ_s)`, in both
    /// criteria.
    pub collision_cone: bool,
    /// Criterion (15) only: the collision cone `asin(R/ρ_s)` instead of the `θ_c` of (14).
    /// The report names one "critical collision angle" for (14) and says nothing of the
    /// angle of (15); reusing it is a reading.
    pub risk_cone: bool,
    /// Criterion 3: obstacles whose surface is within this distance are significant, m.
    /// Report: 1 m ("trial and error").
    pub proximity_range: Real,
    /// What the proximity range is measured to.
    pub proximity_measure: ProximityMeasure,
    /// `κ` of the penalty factor `exp(−κ·clearance)` (eq. 16), 1/m. Reconstructed: 1, so that
    /// the factor is 1 at contact and 0.37 at the 1 m proximity range.
    pub penalty_sharpness: Real,
    /// Penalty lost per step once no criterion holds. Report: 0.1.
    pub penalty_decay: Real,
    /// `ε` of the Papalambros & Wilde shift: the corrected Hessian's smallest eigenvalue.
    /// Reconstructed: 0.1, as in the reconstruction of the report's `Hessian_Local`.
    pub hessian_margin: Real,
    /// The barrier's shape: the appendix's inverse form, or the exponential of the report's
    /// remark in 3.1.
    pub barrier: crate::field::BarrierShape,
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
    /// Most ghosts alive at once (the oldest is replaced). Reconstructed: 16; 1 is the
    /// literal reading of "a ghost obstacle will be created in its old position".
    pub max_ghosts: usize,
    /// Rate each local-minimum ghost by the criteria (14)-(15) and proximity like a real
    /// obstacle, its weight times the penalty factor (16), instead of its full weight at
    /// any range. No decay memory: a ghost that meets no criterion weighs nothing.
    pub ghost_penalty: bool,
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
            risk_cone: false,
            proximity_range: 1.0,
            proximity_measure: ProximityMeasure::Surface,
            penalty_sharpness: 1.0,
            penalty_decay: 0.1,
            hessian_margin: 0.1,
            barrier: crate::field::BarrierShape::Inverse,
            velocity_cap: VelocityCap::StoppingDistance,
            ghosts: true,
            stuck_window: 1.0,
            stuck_distance: 1.0,
            ghost_radius: 0.1,
            ghost_weight: 1.0,
            ghost_decay: 0.05,
            ghost_spacing: 0.25,
            max_ghosts: 16,
            ghost_penalty: false,
            wall_ghost: true,
            virtual_obstacles: true,
            virtual_fraction: 0.5,
            virtual_shift: 0.5,
        }
    }
}

impl MoutonConfig {
    /// Checks every constant; the error names the first field out of range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::non_negative("target_weight_exponent", self.target_weight_exponent)?;
        config::positive("critical_angle", self.critical_angle)?;
        if self.critical_angle >= std::f64::consts::FRAC_PI_2 {
            return Err(ConfigError::new("critical_angle", format!("must be below π/2, got {}", self.critical_angle)));
        }
        config::non_negative("proximity_range", self.proximity_range)?;
        config::non_negative("penalty_sharpness", self.penalty_sharpness)?;
        config::positive("penalty_decay", self.penalty_decay)?;
        config::positive("hessian_margin", self.hessian_margin)?;
        if let VelocityCap::Linear { full_speed_distance } = self.velocity_cap {
            config::positive("velocity_cap.linear.full_speed_distance", full_speed_distance)?;
        }
        config::positive("stuck_window", self.stuck_window)?;
        config::non_negative("stuck_distance", self.stuck_distance)?;
        config::positive("ghost_radius", self.ghost_radius)?;
        config::positive("ghost_weight", self.ghost_weight)?;
        config::positive("ghost_decay", self.ghost_decay)?;
        config::non_negative("ghost_spacing", self.ghost_spacing)?;
        if self.max_ghosts > 1024 {
            return Err(ConfigError::new("max_ghosts", format!("must be at most 1024, got {}", self.max_ghosts)));
        }
        config::within("virtual_fraction", self.virtual_fraction, Real::MIN_POSITIVE, 1.0)?;
        config::non_negative("virtual_shift", self.virtual_shift)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_reads_every_velocity_cap_and_rejects_unknown_fields() {
        let c: MoutonConfig =
            serde_json::from_str(r#"{"velocity_cap": {"linear": {"full_speed_distance": 2}}}"#).unwrap();
        assert_eq!(c.velocity_cap, VelocityCap::Linear { full_speed_distance: 2.0 });
        let c: MoutonConfig = serde_json::from_str(r#"{"velocity_cap": "off"}"#).unwrap();
        assert_eq!(c.velocity_cap, VelocityCap::Off);
        let text = serde_json::to_string(&MoutonConfig::default()).unwrap();
        assert_eq!(serde_json::from_str::<MoutonConfig>(&text).unwrap(), MoutonConfig::default());
        assert!(serde_json::from_str::<MoutonConfig>(r#"{"ghost": true}"#).is_err());
    }

    #[test]
    fn validate_names_the_field() {
        let c = MoutonConfig { critical_angle: 2.0, ..MoutonConfig::default() };
        assert_eq!(c.validate().unwrap_err().field, "critical_angle");
        let c = MoutonConfig { virtual_fraction: 1.5, ..MoutonConfig::default() };
        assert!(c.validate().unwrap_err().to_string().contains("virtual_fraction"));
        assert!(MoutonConfig::default().validate().is_ok());
    }
}
