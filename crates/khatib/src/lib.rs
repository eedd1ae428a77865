#![doc = include_str!("../README.md")]
//!
//! ```
//! use khatib::{Khatib, KhatibConfig};
//! use world::planner::Planner;
//! use world::{Scenario, ObstacleSpec, SimConfig, Simulator, Trace, Outcome};
//!
//! let mut scenario = Scenario::report("one obstacle", vec![ObstacleSpec::fixed(2.5, 2.4, 0.5)]);
//! scenario.robot.position = [0.5, 0.5];
//! scenario.target.position = [4.5, 4.5];
//! let mut planner = Khatib::new(KhatibConfig::default());
//! let result = Simulator::run(&scenario, &mut planner, SimConfig::default(), &mut Trace::new());
//! assert_eq!(result.outcome, Outcome::Reached);
//! ```

use serde::{Deserialize, Serialize};
use world::config::{self, ConfigError};
use world::{Command, Observation, ObstacleState, Planner, Ranges, Real, Vec2};

/// Khatib's constants; see the crate docs for each one's reason.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KhatibConfig {
    /// `k_p`, s⁻².
    pub position_gain: Real,
    /// `k_v`, s⁻¹.
    pub damping: Real,
    /// `η`, m³/s².
    pub eta: Real,
    /// `ρ₀`, m.
    pub rho_0: Real,
    /// Floor of `ρ`, m.
    pub min_distance: Real,
}

impl Default for KhatibConfig {
    fn default() -> Self {
        KhatibConfig { position_gain: 1.0, damping: 2.0, eta: 1.0, rho_0: 1.0, min_distance: 1e-3 }
    }
}

impl KhatibConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::positive("position_gain", self.position_gain)?;
        config::positive("damping", self.damping)?;
        config::non_negative("eta", self.eta)?;
        config::positive("rho_0", self.rho_0)?;
        config::positive("min_distance", self.min_distance)?;
        if self.min_distance >= self.rho_0 {
            return Err(ConfigError::new(
                "min_distance",
                format!("must be below rho_0 ({}), got {}", self.rho_0, self.min_distance),
            ));
        }
        Ok(())
    }

    /// `d*`, where the quadratic well turns conic: the servo's speed reaches `v_max` there.
    #[must_use]
    pub fn conic_distance(&self, v_max: Real) -> Real {
        self.damping * v_max / self.position_gain
    }

    /// The attractive potential per unit mass at distance `d` from the target.
    #[must_use]
    pub fn attractive_potential(&self, d: Real, v_max: Real) -> Real {
        let ds = self.conic_distance(v_max);
        if d <= ds {
            0.5 * self.position_gain * d * d
        } else {
            self.position_gain * ds * d - 0.5 * self.position_gain * ds * ds
        }
    }

    /// FIRAS per unit mass at surface distance `rho` (floored at `min_distance`).
    #[must_use]
    pub fn repulsive_potential(&self, rho: Real) -> Real {
        if rho > self.rho_0 {
            return 0.0;
        }
        let rho = rho.max(self.min_distance);
        let g = 1.0 / rho - 1.0 / self.rho_0;
        0.5 * self.eta * g * g
    }

    /// The whole potential per unit mass at `p`: the attractive well plus FIRAS for every
    /// obstacle (`reach` is the robot's radius).
    #[must_use]
    pub fn potential(&self, p: Vec2, target: Vec2, obstacles: &[ObstacleState], reach: Real, v_max: Real) -> Real {
        let mut u = self.attractive_potential((p - target).norm(), v_max);
        for o in obstacles {
            u += self.repulsive_potential((p - o.position).norm() - o.radius - reach);
        }
        u
    }

    /// `−∇U` per unit mass at `p`, in closed form.
    #[must_use]
    pub fn potential_force(
        &self,
        p: Vec2,
        target: Vec2,
        obstacles: &[ObstacleState],
        reach: Real,
        v_max: Real,
    ) -> Vec2 {
        let e = target - p;
        let d = e.norm();
        let ds = self.conic_distance(v_max);
        // Quadratic: k_p·e. Conic: k_p·d*·ê.
        let mut f = if d <= ds { e * self.position_gain } else { e * (self.position_gain * ds / d) };
        let cutoff = self.rho_0 + reach;
        for o in obstacles {
            let r = p - o.position;
            let reach_o = cutoff + o.radius;
            let n2 = r.norm_squared();
            if n2 > reach_o * reach_o {
                continue;
            }
            let n = n2.sqrt();
            let rho = n - o.radius - reach;
            // Below the floor the potential is flat in ρ, so its gradient is zero there;
            // the force at the floor is used instead, so that contact still pushes out.
            let rho = rho.max(self.min_distance);
            if n > 0.0 {
                let g = 1.0 / rho - 1.0 / self.rho_0;
                f += r * (self.eta * g / (rho * rho) / n);
            }
        }
        f
    }
}

/// Khatib's planner: `τ = m(−∇U − k_v ẋ)` per step.
#[derive(Debug, Clone)]
pub struct Khatib {
    config: KhatibConfig,
}

impl Khatib {
    #[must_use]
    pub fn new(config: KhatibConfig) -> Self {
        Khatib { config }
    }

    #[must_use]
    pub fn config(&self) -> &KhatibConfig {
        &self.config
    }
}

impl world::PlannerInfo for Khatib {
    fn name(&self) -> &str {
        "khatib"
    }

    fn ranges(&self) -> Ranges {
        Ranges { fixed_reach: None, influence: self.config.rho_0 }
    }
}

impl Planner for Khatib {
    fn reset(&mut self, _initial: &Observation<'_>) {}

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let c = &self.config;
        let limits = obs.limits;
        let p = obs.robot.position;
        let f = c.potential_force(p, obs.target.position, obs.obstacles, limits.radius, limits.v_max);
        // The servo tracks the target's velocity, so that a moving target is followed.
        let damping = (obs.robot.velocity - obs.target.velocity) * c.damping;
        let tau = (f - damping) * limits.mass;
        // An overflowing state (far beyond any field) gets no force rather than a NaN.
        Command::force(if tau.x.is_finite() && tau.y.is_finite() { tau } else { Vec2::zeros() })
    }
}

impl world::PlannerConfig for KhatibConfig {
    fn validate(&self) -> Result<(), world::ConfigError> {
        KhatibConfig::validate(self)
    }
    fn build(&self) -> Box<dyn world::Planner + Send> {
        Box::new(Khatib::new(*self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn obstacle(x: Real, y: Real, r: Real) -> ObstacleState {
        ObstacleState { position: Vec2::new(x, y), velocity: Vec2::zeros(), radius: r }
    }

    proptest! {
        /// The force is the negative gradient of the potential (central differences).
        #[test]
        fn force_is_the_negative_gradient(px in -3.0..3.0f64, py in -3.0..3.0f64, reach in 0.0..0.3f64,
                                          tx in -3.0..3.0f64, ty in -3.0..3.0f64) {
            let c = KhatibConfig::default();
            let obstacles = [obstacle(0.5, 0.2, 0.4), obstacle(-1.0, 1.0, 0.2)];
            let (p, t) = (Vec2::new(px, py), Vec2::new(tx, ty));
            // Away from the floor and the kinks (the conic switch is C¹ anyway).
            for o in &obstacles {
                let rho = (p - o.position).norm() - o.radius - reach;
                prop_assume!(rho > 0.05 && (rho - c.rho_0).abs() > 1e-3);
            }
            let v_max = 1.5;
            let h = 1e-6;
            let u = |q: Vec2| c.potential(q, t, &obstacles, reach, v_max);
            let fd = Vec2::new(
                -(u(p + Vec2::new(h, 0.0)) - u(p - Vec2::new(h, 0.0))) / (2.0 * h),
                -(u(p + Vec2::new(0.0, h)) - u(p - Vec2::new(0.0, h))) / (2.0 * h),
            );
            let f = c.potential_force(p, t, &obstacles, reach, v_max);
            prop_assert!((f - fd).norm() <= 1e-5 * (1.0 + f.norm()), "{f} vs {fd}");
        }
    }

    #[test]
    fn the_well_turns_conic_where_the_servo_reaches_v_max() {
        let c = KhatibConfig::default();
        let v_max = 4.0;
        assert_eq!(c.conic_distance(v_max), 8.0);
        // Far away the attraction asks for k_v·v_max, whatever the distance.
        let far = c.potential_force(Vec2::zeros(), Vec2::new(100.0, 0.0), &[], 0.0, v_max);
        assert!((far.norm() - 8.0).abs() < 1e-12);
        let near = c.potential_force(Vec2::zeros(), Vec2::new(2.0, 0.0), &[], 0.0, v_max);
        assert!((near.norm() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn repulsion_acts_within_rho_0_only_and_grows_towards_the_surface() {
        let c = KhatibConfig::default();
        let o = [obstacle(0.0, 0.0, 0.5)];
        let t = Vec2::new(0.0, 10.0);
        let attraction = c.potential_force(Vec2::new(2.0, 0.0), t, &[], 0.0, 4.0);
        assert_eq!(
            c.potential_force(Vec2::new(1.6, 0.0), t, &o, 0.0, 4.0),
            c.potential_force(Vec2::new(1.6, 0.0), t, &[], 0.0, 4.0)
        );
        let near = c.potential_force(Vec2::new(0.7, 0.0), t, &o, 0.0, 4.0)
            - c.potential_force(Vec2::new(0.7, 0.0), t, &[], 0.0, 4.0);
        let nearer = c.potential_force(Vec2::new(0.6, 0.0), t, &o, 0.0, 4.0)
            - c.potential_force(Vec2::new(0.6, 0.0), t, &[], 0.0, 4.0);
        assert!(near.x > 0.0 && nearer.x > near.x && near.y.abs() < 1e-12, "{near} {nearer}");
        assert!(attraction.y > 0.0);
    }

    #[test]
    fn bad_constants_name_their_field() {
        let c = KhatibConfig { rho_0: -1.0, ..KhatibConfig::default() };
        assert_eq!(c.validate().unwrap_err().field, "rho_0");
        let c = KhatibConfig { min_distance: 2.0, ..KhatibConfig::default() };
        assert_eq!(c.validate().unwrap_err().field, "min_distance");
        assert!(KhatibConfig::default().validate().is_ok());
    }
}
