//! The planner's constants, with the report's defaults, as one typed configuration.
//!
//! It reads from JSON with unknown fields rejected and every field defaulted, so that a
//! scenario's `settings`, `--set key=value` and sweep axes are all overlays on
//! [`WilschutConfig::default`]. The options beyond the report are nested and off unless
//! given: `"adaptive": true` turns one on with its defaults, `"adaptive": {"rate": 0.2}` with
//! one constant changed. [`WilschutConfig::validate`] names any field out of range.

use serde::{Deserialize, Serialize};
use world::config::{self, toggle, ConfigError};
use world::Real;

/// Which arithmetic the planner follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Profile {
    /// The appendix A.6 M-files, operation for operation, defects included. Matches the
    /// report's own code (run in Octave) step by step.
    #[serde(alias = "printed", alias = "as_printed")]
    AsPrinted,
    /// Exact negative gradients of the potential, and every defect of the printed code fixed.
    #[default]
    Corrected,
}

impl Profile {
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Profile::AsPrinted => "as-printed",
            Profile::Corrected => "corrected",
        }
    }

    /// Reads `as-printed` or `corrected` (underscores accepted).
    pub fn parse(text: &str) -> Option<Profile> {
        match text.replace('_', "-").as_str() {
            "as-printed" | "printed" => Some(Profile::AsPrinted),
            "corrected" => Some(Profile::Corrected),
            _ => None,
        }
    }
}

impl std::fmt::Display for Profile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which Hessian the corrected profile applies when `hessian` is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HessianForm {
    /// The true 4×4 Hessian of the repulsive potential in `(p, v)`: `H̃⁻¹` rotates the
    /// repulsive force as well as scaling it.
    #[default]
    Full,
    /// The report's eq. (80) form: a 2×2 matrix in the scalar "variables" `p` and `v`, its
    /// entries the traces of the true blocks (`tr U_pp`, `tr U_pv`, `tr U_vv`), which is the
    /// report's scalarisation (outer products replaced by inner products) done exactly. Its
    /// inverse only rescales `F_rep,p` and `F_rep,v`.
    Scalarised,
}

/// How the escape force is sized.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EscapeWeight {
    /// The corrected design: `gain · |F_rep|`.
    #[default]
    Relative,
    /// The printed `base^(log10 |F_rep|) / D_q²` (with the corrected `D_q` in the corrected
    /// profile). The as-printed profile always uses it.
    Printed,
}

/// The escape force's conditions and size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EscapeConfig {
    pub enabled: bool,
    /// Corrected profile: which weight law.
    pub weight: EscapeWeight,
    /// Condition (81): `|F| / |F_rep| <` this. Report 0.3.
    pub force_ratio: Real,
    /// Condition (82): the attractive and repulsive forces are within `π −` this of opposite.
    /// Report `5π/6`.
    pub opposition_angle: Real,
    /// The escape force is off within this distance of the target, m. Report 0.5.
    pub min_target_distance: Real,
    /// As printed, the weight is `base^(log10 |F_rep|) = |F_rep|^(log10 base)`. Report 100.
    pub weight_base: Real,
    /// Within this distance of a field edge the escape force may not point outwards, m.
    /// Report 0.3 (hard-coded as 0.3 and 4.7 for the 5 m field; the corrected profile
    /// measures it from the actual edges).
    pub boundary_margin: Real,
    /// Corrected profile: the escape force's size as a multiple of the repulsive force it
    /// counters (see the crate docs, "escape force").
    pub gain: Real,
    /// Corrected profile: once switched on, the escape force is held for at least this many
    /// steps with the side it chose, s.
    pub hold_time: Real,
    /// Escape-side test as printed: the `end` before `npFrep = -npFrep;` left where the
    /// extraction put it, so the side is always flipped (golden `sens_*` scenarios).
    pub flip_as_printed: bool,
}

impl Default for EscapeConfig {
    fn default() -> Self {
        EscapeConfig {
            enabled: true,
            weight: EscapeWeight::Relative,
            force_ratio: 0.3,
            opposition_angle: 5.0 / 6.0 * std::f64::consts::PI,
            min_target_distance: 0.5,
            weight_base: 100.0,
            boundary_margin: 0.3,
            gain: 1.5,
            hold_time: 0.5,
            flip_as_printed: false,
        }
    }
}

impl EscapeConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        config::positive("force_ratio", self.force_ratio)?;
        config::positive("opposition_angle", self.opposition_angle)?;
        config::non_negative("min_target_distance", self.min_target_distance)?;
        config::positive("weight_base", self.weight_base)?;
        config::non_negative("boundary_margin", self.boundary_margin)?;
        config::non_negative("gain", self.gain)?;
        config::non_negative("hold_time", self.hold_time)
    }
}

/// Decaying repulsion after passing an obstacle (report section 2.8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Decay {
    /// Per-step factor `λ`, in `[0, 1)`.
    pub factor: Real,
}

impl Default for Decay {
    fn default() -> Self {
        Decay { factor: 0.9 }
    }
}

/// Beyond the report (its 8.2.2 and 9 suggest it): Mouton's ghosts as a fallback when the
/// escape force fails. When the robot moved less than `distance` in `window` seconds while
/// repelled, a ghost obstacle goes at its position of a window ago.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Fallback {
    pub window: Real,
    pub distance: Real,
}

impl Default for Fallback {
    fn default() -> Self {
        Fallback { window: 4.0, distance: 0.5 }
    }
}

/// Beyond the report (its 9.1): the desired speed scales with the field force,
/// `v* · min(1, |F|/scale)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ForceSpeed {
    /// The force at which the full speed is wanted, N.
    pub scale: Real,
}

impl Default for ForceSpeed {
    fn default() -> Self {
        ForceSpeed { scale: 20.0 }
    }
}

/// Beyond the report (its 9.1): attractive weights that adapt online. While the robot closes
/// less than `progress · v_max · window` on the target in `window` seconds, `α_p` grows by
/// `e^(rate·dt)` a step, up to `max` times its configured value (`α_v` by the square root, so
/// `ζ` holds); while it progresses, the weights relax back at the same rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Adaptive {
    pub window: Real,
    pub progress: Real,
    pub rate: Real,
    pub max: Real,
}

impl Default for Adaptive {
    fn default() -> Self {
        Adaptive { window: 2.0, progress: 0.25, rate: 0.5, max: 4.0 }
    }
}

/// Beyond the report: repulsion from the strip each moving obstacle will sweep in the next
/// `horizon` seconds (see the crate docs, "swept paths"). `eta` is its weight on the track's
/// centre line, `width` how far beyond the combined radius the strip reaches, m; obstacles
/// slower than `min_speed`, m/s, sweep none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SweptPath {
    pub eta: Real,
    pub horizon: Real,
    pub width: Real,
    pub min_speed: Real,
}

impl Default for SweptPath {
    fn default() -> Self {
        SweptPath { eta: 16.0, horizon: 4.0, width: 1.0, min_speed: 0.1 }
    }
}

/// Every constant of Wilschut's planner. `Default` gives the report's `Algorithm()` values
/// (critically damped, `ζ = 1`) with the corrected profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WilschutConfig {
    pub profile: Profile,
    /// Exponent of the attractive position term, `m` (2: parabolic well).
    pub m: Real,
    /// Exponent of the attractive velocity term, `n`.
    pub n: Real,
    /// Goal-distance exponent of the repulsion, `k` (Ge & Cui 2000); `k > 1` lets the robot
    /// reach a target inside an influence zone.
    pub k: Real,
    /// Attractive position weight `α_p`.
    pub alpha_p: Real,
    /// Attractive velocity weight `α_v`; with `m = n = 2` and mass `M`, `ζ = α_v/√(2 α_p M)`.
    pub alpha_v: Real,
    /// The damping ratio `ζ` (report eq. 62). When given, `α_v = ζ √(2 α_p M)` with the
    /// robot's mass `M`, computed when an episode starts, and `alpha_v` is not read: the
    /// result does not depend on the order in which settings were given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zeta: Option<Real>,
    /// Repulsive weight `η`.
    pub eta: Real,
    /// Combined radius `ρ_R` (robot + obstacle), m. The as-printed profile uses it for every
    /// obstacle and ghost; the corrected profile uses each obstacle's own radius plus the
    /// robot's, and this value only when `rho_r_fixed` is set.
    pub rho_r: Real,
    pub rho_r_fixed: bool,
    /// Corrected profile: a margin added to every combined radius, m (0 in the report). A
    /// robot that slides along an obstacle is not repelled (`v_RO` ≈ 0), and the bang-bang
    /// tracker's chatter can then graze it; a few centimetres keep it clear.
    pub safety_margin: Real,
    /// Influence range `ρ_0`, m.
    pub rho_0: Real,
    /// The braking capability `a_max` assumed by the potential, m/s²; `None` takes the
    /// robot's. The report keeps a copy in `Constants(9)` that must equal the robot's.
    pub a_max: Option<Real>,
    pub escape: EscapeConfig,
    /// Landing limit (53): `v* = min(v_max, √(2 a_max ρ_t))`. Commented out in the printed
    /// `Movement`; off in chapter 8.
    pub landing_limit: bool,
    /// Multiply the repulsive forces by the inverse Hessian (sections 1.6, 2.3). Off in the
    /// report's final algorithm; used only in its section 7.4.
    pub hessian: bool,
    /// Corrected profile: the true Hessian or the report's scalarised form of it.
    pub hessian_form: HessianForm,
    /// Margin `ε` of the Papalambros & Wilde shift: the corrected Hessian's smallest
    /// eigenvalue. 0.1 in the reconstruction of `Hessian_Local`.
    pub hessian_margin: Real,
    /// Decaying repulsion after passing an obstacle (section 2.8); off unless given.
    #[serde(deserialize_with = "toggle::deserialize")]
    pub decay: Option<Decay>,
    /// Mouton's wall ghost (section 2.6).
    pub wall_ghost: bool,
    /// Corrected profile: `δ` in `F/(|F| + δ)`, so that an exact equilibrium gives a
    /// desired velocity of zero instead of a division by zero.
    pub direction_epsilon: Real,
    /// Corrected profile, beyond the report: ghost obstacles when the escape force fails.
    #[serde(deserialize_with = "toggle::deserialize")]
    pub fallback: Option<Fallback>,
    /// Corrected profile, beyond the report: the desired speed scaled by the force.
    #[serde(deserialize_with = "toggle::deserialize")]
    pub force_speed: Option<ForceSpeed>,
    /// Corrected profile, beyond the report: attractive weights that adapt online.
    #[serde(deserialize_with = "toggle::deserialize")]
    pub adaptive: Option<Adaptive>,
    /// Corrected profile, beyond the report: repulsion from moving obstacles' swept paths.
    #[serde(deserialize_with = "toggle::deserialize")]
    pub swept_path: Option<SweptPath>,
}

impl Default for WilschutConfig {
    fn default() -> Self {
        WilschutConfig {
            profile: Profile::Corrected,
            m: 2.0,
            n: 2.0,
            k: 2.0,
            alpha_p: 10.0,
            alpha_v: 20f64.sqrt(),
            zeta: None,
            eta: 1.0,
            rho_r: 0.5,
            rho_r_fixed: false,
            safety_margin: 0.0,
            rho_0: 1.0,
            a_max: None,
            escape: EscapeConfig::default(),
            landing_limit: false,
            hessian: false,
            hessian_form: HessianForm::Full,
            hessian_margin: 0.1,
            decay: None,
            wall_ghost: true,
            direction_epsilon: 1e-9,
            fallback: None,
            force_speed: None,
            adaptive: None,
            swept_path: None,
        }
    }
}

impl WilschutConfig {
    /// The report's code with its printed constants.
    #[must_use]
    pub fn as_printed() -> Self {
        WilschutConfig { profile: Profile::AsPrinted, ..Self::default() }
    }

    /// The corrected planner with the report's constants.
    #[must_use]
    pub fn corrected() -> Self {
        Self::default()
    }

    /// Chapter 8's fairness setting: undamped (`α_v = 0`), no landing limit.
    #[must_use]
    pub fn chapter8(mut self) -> Self {
        self.alpha_v = 0.0;
        self.zeta = None;
        self.landing_limit = false;
        self
    }

    /// `α_v` for the damping ratio `ζ` with `m = n = 2` and mass `mass` (report eq. 62).
    #[must_use]
    pub fn alpha_v_for_damping(&self, zeta: Real, mass: Real) -> Real {
        zeta * (2.0 * self.alpha_p * mass).sqrt()
    }

    /// The damping ratio `ζ = α_v/√(2 α_p M)` for `m = n = 2`.
    #[must_use]
    pub fn damping_ratio(&self, mass: Real) -> Real {
        self.zeta.unwrap_or_else(|| self.alpha_v / (2.0 * self.alpha_p * mass).sqrt())
    }

    /// The configuration an episode runs with, for a robot of mass `mass`: `α_v` derived from
    /// `ζ` when `ζ` is given.
    #[must_use]
    pub fn for_mass(&self, mass: Real) -> Self {
        let mut c = self.clone();
        if let Some(z) = c.zeta {
            c.alpha_v = c.alpha_v_for_damping(z, mass);
        }
        c
    }

    /// Checks every constant; the error names the first field out of range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (name, x) in
            [("m", self.m), ("n", self.n), ("alpha_p", self.alpha_p), ("eta", self.eta), ("rho_0", self.rho_0)]
        {
            config::positive(name, x)?;
        }
        for (name, x) in [("k", self.k), ("alpha_v", self.alpha_v), ("rho_r", self.rho_r)] {
            config::non_negative(name, x)?;
        }
        config::non_negative("safety_margin", self.safety_margin)?;
        config::positive("hessian_margin", self.hessian_margin)?;
        config::positive("direction_epsilon", self.direction_epsilon)?;
        if let Some(z) = self.zeta {
            config::non_negative("zeta", z)?;
        }
        if let Some(a) = self.a_max {
            config::positive("a_max", a)?;
        }
        self.escape.validate().map_err(|e| e.within("escape"))?;
        if let Some(d) = &self.decay {
            config::below("factor", d.factor, 0.0, 1.0).map_err(|e| e.within("decay"))?;
        }
        if let Some(f) = &self.fallback {
            config::positive("fallback.window", f.window)?;
            config::non_negative("fallback.distance", f.distance)?;
        }
        if let Some(f) = &self.force_speed {
            config::positive("force_speed.scale", f.scale)?;
        }
        if let Some(a) = &self.adaptive {
            config::positive("adaptive.window", a.window)?;
            config::non_negative("adaptive.progress", a.progress)?;
            config::non_negative("adaptive.rate", a.rate)?;
            config::within("adaptive.max", a.max, 1.0, Real::MAX)?;
        }
        if let Some(p) = &self.swept_path {
            config::non_negative("swept_path.eta", p.eta)?;
            config::positive("swept_path.horizon", p.horizon)?;
            config::non_negative("swept_path.width", p.width)?;
            config::non_negative("swept_path.min_speed", p.min_speed)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_round_trip_and_toggles() {
        let c = WilschutConfig::default();
        let text = serde_json::to_string(&c).unwrap();
        assert_eq!(serde_json::from_str::<WilschutConfig>(&text).unwrap(), c);
        let on: WilschutConfig = serde_json::from_str(r#"{"adaptive": true, "decay": {"factor": 0.5}}"#).unwrap();
        assert_eq!(on.adaptive, Some(Adaptive::default()));
        assert_eq!(on.decay, Some(Decay { factor: 0.5 }));
        let off: WilschutConfig = serde_json::from_str(r#"{"adaptive": false, "decay": null}"#).unwrap();
        assert_eq!((off.adaptive, off.decay), (None, None));
        let e = serde_json::from_str::<WilschutConfig>(r#"{"adaptive": {"rat": 1}}"#).unwrap_err();
        assert!(e.to_string().contains("unknown field `rat`"), "{e}");
        let p: WilschutConfig = serde_json::from_str(r#"{"profile": "as-printed"}"#).unwrap();
        assert_eq!(p.profile, Profile::AsPrinted);
    }

    #[test]
    fn validate_names_the_nested_field() {
        let c = WilschutConfig { decay: Some(Decay { factor: 1.0 }), ..WilschutConfig::default() };
        assert_eq!(c.validate().unwrap_err().to_string(), "field `decay.factor`: must lie in [0, 1), got 1");
        let mut c = WilschutConfig::default();
        c.escape.gain = -1.0;
        assert_eq!(c.validate().unwrap_err().field, "escape.gain");
        assert!(WilschutConfig::default().validate().is_ok());
    }

    #[test]
    fn zeta_sets_alpha_v_whatever_the_order() {
        let c = WilschutConfig { zeta: Some(0.5), alpha_v: 0.0, ..WilschutConfig::default() };
        assert_eq!(c.for_mass(1.0).alpha_v, 0.5 * 20f64.sqrt());
        assert_eq!(c.damping_ratio(1.0), 0.5);
    }
}
