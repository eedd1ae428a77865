//! Attractive weights that adapt online, the first recommendation of report section 9.1.
//!
//! The report: "in some situations a strong attractive force is required to pull the robot
//! through narrow passages, however in other situations a too strong attractive force might
//! result in a collision", and it recommends variable weights. The rule here, ours: while
//! the robot closes on the target by less than a fraction of what it could have closed over
//! a window (at `v_max`, and no more than the distance that was left), the attraction
//! grows (exponentially in time, up to a cap); once it progresses again, it relaxes back to
//! the configured weights. `α_v` follows `√scale`, so the damping ratio `ζ = α_v/√(2 α_p M)`
//! of the target approach stays what was configured.
//!
//! Within one step the weights are constants, so the field is still the exact negative
//! gradient of that step's potential.

use ghosts::{Ghost, PositionLog};
use world::{Observation, Real, Vec2};

use crate::corrected::{self, EscapeMemory};
use crate::decay::DecaySlot;
use crate::{Diagnostics, WilschutConfig};

/// The attraction's scale and the positions it judges progress by.
#[derive(Debug, Clone, Default)]
pub(crate) struct AdaptiveWeights {
    log: PositionLog,
    scale: Real,
}

impl AdaptiveWeights {
    /// Sizes the log for `window` seconds at `dt` (once per episode) and starts at scale 1.
    pub(crate) fn reset(&mut self, window: Real, dt: Real) {
        // `as` saturates; the log strides over a huge window.
        self.log.reset((window / dt).round().max(1.0) as u64);
        self.scale = 1.0;
    }

    /// Records this step's position and returns the attraction's scale for it.
    pub(crate) fn update(&mut self, cfg: &WilschutConfig, obs: &Observation<'_>) -> Real {
        let p = obs.robot.position;
        let target = obs.target.position;
        self.log.push(p);
        let Some(then) = self.log.oldest() else { return self.scale };
        let distance = (target - p).norm();
        // Judged against where the target is now, so a moving target counts as progress made.
        let before = (target - then).norm();
        // What the robot could have closed is bounded by what was left, so that slowing down
        // on the final approach is not a stall.
        let a = cfg.adaptive.unwrap_or_default();
        let expected = a.progress * (obs.limits.v_max * a.window).min(before);
        let stalled = before - distance < expected && distance > cfg.escape.min_target_distance;
        let rate = if stalled { a.rate } else { -a.rate };
        self.scale = (self.scale * (rate * obs.dt).exp()).clamp(1.0, a.max);
        self.scale
    }
}

/// One corrected step with the attractive weights scaled by `scale`.
#[inline(never)]
#[allow(clippy::too_many_arguments)] // corrected::step's, plus the scale
pub(crate) fn step_scaled(
    cfg: &WilschutConfig,
    scale: Real,
    obs: &Observation<'_>,
    ghost: Option<&Ghost>,
    fallback: &[Ghost],
    decay: &mut [DecaySlot],
    escape: &mut EscapeMemory,
    diag: &mut Diagnostics,
) -> Vec2 {
    corrected::step(&scaled(cfg, scale), obs, ghost, fallback, decay, escape, diag)
}

/// `cfg` with its attractive weights multiplied by `scale` (`α_v` by `√scale`).
pub(crate) fn scaled(cfg: &WilschutConfig, scale: Real) -> WilschutConfig {
    WilschutConfig { alpha_p: cfg.alpha_p * scale, alpha_v: cfg.alpha_v * scale.sqrt(), ..cfg.clone() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaling_keeps_the_damping_ratio() {
        let cfg = WilschutConfig { alpha_p: 10.0, alpha_v: 3.0, ..WilschutConfig::corrected() };
        let zeta = |c: &WilschutConfig| c.alpha_v / (2.0 * c.alpha_p).sqrt();
        for scale in [1.0, 1.7, 4.0] {
            let s = scaled(&cfg, scale);
            assert!((s.alpha_p - 10.0 * scale).abs() < 1e-12);
            assert!((zeta(&s) - zeta(&cfg)).abs() < 1e-12, "scale {scale}");
            assert_eq!(WilschutConfig { alpha_p: cfg.alpha_p, alpha_v: cfg.alpha_v, ..s }, cfg);
        }
    }
}
