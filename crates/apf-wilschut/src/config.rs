//! The planner's constants, with the report's defaults.

use world::settings::{Configurable, SettingError, SettingValue};
use world::Real;

/// Which arithmetic the planner follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub enum Profile {
    /// The appendix A.6 M-files, operation for operation, defects included. Matches the
    /// report's own code (run in Octave) step by step.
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

/// How the escape force is sized.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EscapeWeight {
    /// The corrected design: `gain · |F_rep|`.
    #[default]
    Relative,
    /// The printed `base^(log10 |F_rep|) / D_q²` (with the corrected `D_q` in the corrected
    /// profile). The as-printed profile always uses it.
    Printed,
}

/// The escape force's conditions and size.
#[derive(Debug, Clone, Copy, PartialEq)]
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
        }
    }
}

/// Every constant of Wilschut's planner. `Default` gives the report's `Algorithm()` values
/// (critically damped, `ζ = 1`) with the corrected profile.
#[derive(Debug, Clone, PartialEq)]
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
    /// Margin `ε` of the Papalambros & Wilde shift: the corrected Hessian's smallest
    /// eigenvalue. 0.1 in the reconstruction of `Hessian_Local`.
    pub hessian_margin: Real,
    /// Decaying repulsion after passing an obstacle (section 2.8).
    pub decay: bool,
    /// Per-step factor `λ` of the decaying repulsion.
    pub decay_factor: Real,
    /// Mouton's wall ghost (section 2.6).
    pub wall_ghost: bool,
    /// Escape-side test as printed: the `end` before `npFrep = -npFrep;` left where the
    /// extraction put it, so the side is always flipped (golden `sens_*` scenarios).
    pub escape_flip_as_printed: bool,
    /// Corrected profile: `δ` in `F/(|F| + δ)`, so that an exact equilibrium gives a
    /// desired velocity of zero instead of a division by zero.
    pub direction_epsilon: Real,
    /// Corrected profile, beyond the report (its 8.2.2 and 9 suggest it): Mouton's ghosts
    /// as a fallback when the escape force fails. When the robot moved less than
    /// `fallback_distance` in `fallback_window` seconds while repelled, a ghost obstacle goes
    /// at its position of a window ago.
    pub fallback_ghosts: bool,
    pub fallback_window: Real,
    pub fallback_distance: Real,
    /// Corrected profile, beyond the report (its 9.1): the desired speed scales with the
    /// field force, `v* · min(1, |F|/speed_force_scale)`; 0 turns it off.
    pub speed_force_scale: Real,
    /// Corrected profile, beyond the report (its 9.1): attractive weights that adapt online.
    /// While the robot closes less than `adaptive_progress · v_max · adaptive_window` on the
    /// target in `adaptive_window` seconds, `α_p` grows by `e^(adaptive_rate·dt)` a step, up
    /// to `adaptive_max` times its configured value (`α_v` by the square root, so `ζ` holds);
    /// while it progresses, the weights relax back at the same rate.
    pub adaptive_weights: bool,
    pub adaptive_window: Real,
    pub adaptive_progress: Real,
    pub adaptive_rate: Real,
    pub adaptive_max: Real,
    /// Corrected profile, beyond the report: repulsion from the strip each moving obstacle
    /// will sweep in the next `path_horizon` seconds (see the crate docs, "swept paths").
    /// `path_eta` is its weight on the track's centre line, `path_width` how far beyond the
    /// combined radius the strip reaches, m; obstacles slower than `path_min_speed`, m/s,
    /// sweep none.
    pub path_repulsion: bool,
    pub path_eta: Real,
    pub path_horizon: Real,
    pub path_width: Real,
    pub path_min_speed: Real,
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
            eta: 1.0,
            rho_r: 0.5,
            rho_r_fixed: false,
            safety_margin: 0.0,
            rho_0: 1.0,
            a_max: None,
            escape: EscapeConfig::default(),
            landing_limit: false,
            hessian: false,
            hessian_margin: 0.1,
            decay: false,
            decay_factor: 0.9,
            wall_ghost: true,
            escape_flip_as_printed: false,
            direction_epsilon: 1e-9,
            fallback_ghosts: false,
            fallback_window: 4.0,
            fallback_distance: 0.5,
            speed_force_scale: 0.0,
            adaptive_weights: false,
            adaptive_window: 2.0,
            adaptive_progress: 0.25,
            adaptive_rate: 0.5,
            adaptive_max: 4.0,
            path_repulsion: false,
            path_eta: 16.0,
            path_horizon: 4.0,
            path_width: 1.0,
            path_min_speed: 0.1,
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
        self.alpha_v / (2.0 * self.alpha_p * mass).sqrt()
    }
}

const KEYS: &[&str] = &[
    "profile",
    "m",
    "n",
    "k",
    "alpha_p",
    "alpha_v",
    "zeta",
    "eta",
    "rho_r",
    "rho_r_fixed",
    "safety_margin",
    "rho_0",
    "a_max",
    "escape",
    "escape_force_ratio",
    "escape_opposition_angle",
    "escape_min_target_distance",
    "escape_weight",
    "escape_weight_base",
    "escape_boundary_margin",
    "escape_gain",
    "escape_hold_time",
    "escape_flip_as_printed",
    "landing_limit",
    "hessian",
    "hessian_margin",
    "decay",
    "decay_factor",
    "wall_ghost",
    "direction_epsilon",
    "fallback_ghosts",
    "fallback_window",
    "fallback_distance",
    "speed_force_scale",
    "adaptive_weights",
    "adaptive_window",
    "adaptive_progress",
    "adaptive_rate",
    "adaptive_max",
    "path_repulsion",
    "path_eta",
    "path_horizon",
    "path_width",
    "path_min_speed",
];

impl Configurable for WilschutConfig {
    fn keys(&self) -> &'static [&'static str] {
        KEYS
    }

    fn set(&mut self, key: &str, value: &SettingValue) -> Result<(), SettingError> {
        match key {
            "profile" => {
                let t = value.text(key)?;
                self.profile = Profile::parse(t).ok_or_else(|| {
                    SettingError::invalid(key, format!("expected as-printed or corrected, got {t:?}"))
                })?;
            }
            "m" => self.m = value.positive(key)?,
            "n" => self.n = value.positive(key)?,
            "k" => self.k = value.non_negative(key)?,
            "alpha_p" => self.alpha_p = value.positive(key)?,
            "alpha_v" => self.alpha_v = value.non_negative(key)?,
            // The report's robot has unit mass; ζ is converted with it.
            "zeta" => self.alpha_v = self.alpha_v_for_damping(value.non_negative(key)?, 1.0),
            "eta" => self.eta = value.positive(key)?,
            "rho_r" => self.rho_r = value.non_negative(key)?,
            "rho_r_fixed" => self.rho_r_fixed = value.boolean(key)?,
            "safety_margin" => self.safety_margin = value.non_negative(key)?,
            "rho_0" => self.rho_0 = value.positive(key)?,
            "a_max" => self.a_max = Some(value.positive(key)?),
            "escape" => self.escape.enabled = value.boolean(key)?,
            "escape_force_ratio" => self.escape.force_ratio = value.positive(key)?,
            "escape_opposition_angle" => self.escape.opposition_angle = value.positive(key)?,
            "escape_min_target_distance" => self.escape.min_target_distance = value.non_negative(key)?,
            "escape_weight" => {
                self.escape.weight = match value.text(key)? {
                    "relative" => EscapeWeight::Relative,
                    "printed" => EscapeWeight::Printed,
                    other => {
                        return Err(SettingError::invalid(key, format!("expected relative or printed, got {other:?}")))
                    }
                }
            }
            "escape_weight_base" => self.escape.weight_base = value.positive(key)?,
            "escape_boundary_margin" => self.escape.boundary_margin = value.non_negative(key)?,
            "escape_gain" => self.escape.gain = value.non_negative(key)?,
            "escape_hold_time" => self.escape.hold_time = value.non_negative(key)?,
            "escape_flip_as_printed" => self.escape_flip_as_printed = value.boolean(key)?,
            "landing_limit" => self.landing_limit = value.boolean(key)?,
            "hessian" => self.hessian = value.boolean(key)?,
            "hessian_margin" => self.hessian_margin = value.positive(key)?,
            "decay" => self.decay = value.boolean(key)?,
            "decay_factor" => {
                let x = value.number(key)?;
                if !(0.0..1.0).contains(&x) {
                    return Err(SettingError::invalid(key, format!("must lie in [0, 1), got {x}")));
                }
                self.decay_factor = x;
            }
            "wall_ghost" => self.wall_ghost = value.boolean(key)?,
            "direction_epsilon" => self.direction_epsilon = value.positive(key)?,
            "fallback_ghosts" => self.fallback_ghosts = value.boolean(key)?,
            "fallback_window" => self.fallback_window = value.positive(key)?,
            "fallback_distance" => self.fallback_distance = value.non_negative(key)?,
            "speed_force_scale" => self.speed_force_scale = value.non_negative(key)?,
            "adaptive_weights" => self.adaptive_weights = value.boolean(key)?,
            "adaptive_window" => self.adaptive_window = value.positive(key)?,
            "adaptive_progress" => self.adaptive_progress = value.non_negative(key)?,
            "adaptive_rate" => self.adaptive_rate = value.non_negative(key)?,
            "adaptive_max" => {
                let x = value.number(key)?;
                if !(x >= 1.0 && x.is_finite()) {
                    return Err(SettingError::invalid(key, format!("must be at least 1, got {x}")));
                }
                self.adaptive_max = x;
            }
            "path_repulsion" => self.path_repulsion = value.boolean(key)?,
            "path_eta" => self.path_eta = value.non_negative(key)?,
            "path_horizon" => self.path_horizon = value.positive(key)?,
            "path_width" => self.path_width = value.non_negative(key)?,
            "path_min_speed" => self.path_min_speed = value.non_negative(key)?,
            _ => return Err(SettingError::unknown(key, KEYS)),
        }
        Ok(())
    }
}
