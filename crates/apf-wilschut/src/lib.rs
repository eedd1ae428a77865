#![doc = include_str!("../README.md")]

mod adaptive;
mod config;
mod corrected;
mod decay;
mod path;
mod printed;

pub use config::{EscapeConfig, EscapeWeight, Profile, WilschutConfig};
pub use corrected::{positive_definite_shift, ForceParts, Potential, Unavoidable};

use world::ghost::{GhostRule, PositionLog, StuckGhosts};
use world::planner::{Command, CommandFlags};
use world::{
    CompletionRule, Configurable, Ghost, Observation, Planner, Real, SettingError, SettingValue, Vec2, WallGhost,
};

use decay::DecaySlot;

/// Most fallback ghosts alive at once.
const FALLBACK_GHOSTS: usize = 16;

/// What the planner computed in its last step, for plots and tests.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Diagnostics {
    /// `F_att = F_att,p + F_att,v`.
    pub attractive: Vec2,
    /// `F_rep`, summed over obstacles and the wall ghost, position and velocity parts, with
    /// the decaying repulsion and the swept-path repulsion when they are on.
    pub repulsive: Vec2,
    /// The field direction's force `F` (after the Hessian and the escape force).
    pub field: Vec2,
    /// The escape force, when one was added.
    pub escape: Option<Vec2>,
    /// A collision was judged unavoidable (corrected profile) and the robot brakes.
    pub emergency_brake: bool,
    /// The factor on `α_p` of the adaptive weights (1 when they are off).
    pub attraction_scale: Real,
}

/// Wilschut's planner, in either [`Profile`].
#[derive(Debug, Clone)]
pub struct Wilschut {
    config: WilschutConfig,
    wall_ghost: WallGhost,
    decay: Vec<DecaySlot>,
    escape: corrected::EscapeMemory,
    diagnostics: Diagnostics,
    log: PositionLog,
    fallback: StuckGhosts,
    adaptive: adaptive::AdaptiveWeights,
    /// The wall ghost and the fallback ghosts, for [`Planner::ghosts`].
    ghost_view: Vec<Ghost>,
}

impl Wilschut {
    #[must_use]
    pub fn new(config: WilschutConfig) -> Self {
        Wilschut {
            config,
            wall_ghost: WallGhost::default(),
            decay: Vec::new(),
            escape: corrected::EscapeMemory::default(),
            diagnostics: Diagnostics::default(),
            log: PositionLog::default(),
            fallback: StuckGhosts::default(),
            adaptive: adaptive::AdaptiveWeights::default(),
            ghost_view: Vec::new(),
        }
    }

    #[must_use]
    pub fn config(&self) -> &WilschutConfig {
        &self.config
    }

    /// Sets one option by name (the keys of [`WilschutConfig`]'s [`Configurable`] impl).
    pub fn set(&mut self, key: &str, value: &SettingValue) -> Result<(), SettingError> {
        self.config.set(key, value)
    }

    #[must_use]
    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diagnostics
    }

    /// The wall ghost as it stands.
    #[must_use]
    pub fn wall_ghost(&self) -> &Ghost {
        &self.wall_ghost.ghost
    }
}

impl Default for Wilschut {
    fn default() -> Self {
        Wilschut::new(WilschutConfig::default())
    }
}

impl Planner for Wilschut {
    fn reset(&mut self, initial: &Observation<'_>) {
        self.wall_ghost = WallGhost::default();
        self.decay.clear();
        // One slot per obstacle and one for the wall ghost; sized once per episode.
        self.decay.resize(initial.obstacles.len() + 1, DecaySlot::default());
        self.escape = corrected::EscapeMemory::default();
        self.diagnostics = Diagnostics::default();
        // `as` saturates; the log strides over a huge window.
        self.log.reset((self.config.fallback_window / initial.dt).round().max(1.0) as u64);
        self.fallback.reset(if self.config.fallback_ghosts { FALLBACK_GHOSTS } else { 0 });
        self.adaptive.reset(self.config.adaptive_window, initial.dt);
        self.ghost_view.clear();
        self.ghost_view.reserve(FALLBACK_GHOSTS + 1);
    }

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        // `FieldGhosts` skips the first step.
        if self.config.wall_ghost && obs.step > 0 {
            self.wall_ghost.update(&obs.robot, obs.field);
        }
        let ghost = self.config.wall_ghost.then_some(&self.wall_ghost.ghost);
        self.diagnostics.attraction_scale = 1.0;
        let tau = match self.config.profile {
            Profile::AsPrinted => printed::step(&self.config, obs, ghost, &mut self.decay, &mut self.diagnostics),
            Profile::Corrected => {
                if self.config.fallback_ghosts {
                    self.log.push(obs.robot.position);
                    let repelled = self.diagnostics.repulsive != Vec2::zeros() || self.diagnostics.escape.is_some();
                    let rule = GhostRule {
                        stuck_distance: self.config.fallback_distance,
                        radius: 0.1,
                        weight: 1.0,
                        decay: 0.05,
                        spacing: 0.25,
                    };
                    self.fallback.update(obs.robot.position, self.log.oldest(), repelled, &rule);
                }
                if self.config.adaptive_weights {
                    let scale = self.adaptive.update(&self.config, obs);
                    self.diagnostics.attraction_scale = scale;
                    // Out of line, so that the default path below reads its constants
                    // straight from the configuration.
                    adaptive::step_scaled(
                        &self.config,
                        scale,
                        obs,
                        ghost,
                        &self.fallback.ghosts,
                        &mut self.decay,
                        &mut self.escape,
                        &mut self.diagnostics,
                    )
                } else {
                    corrected::step(
                        &self.config,
                        obs,
                        ghost,
                        &self.fallback.ghosts,
                        &mut self.decay,
                        &mut self.escape,
                        &mut self.diagnostics,
                    )
                }
            }
        };
        self.ghost_view.clear();
        if self.config.wall_ghost && self.wall_ghost.ghost.is_placed() {
            self.ghost_view.push(self.wall_ghost.ghost);
        }
        self.ghost_view.extend(self.fallback.ghosts.iter().copied());
        let mut flags = CommandFlags::NONE;
        if !self.fallback.ghosts.is_empty() {
            flags.insert(CommandFlags::GHOST);
        }
        // The printed `F/norm(F)` divides by zero at an exact equilibrium (defect 10); rather
        // than hand the world a NaN, hold still and say so.
        let tau = if tau.x.is_finite() && tau.y.is_finite() {
            tau
        } else {
            flags.insert(CommandFlags::EQUILIBRIUM);
            Vec2::zeros()
        };
        if self.diagnostics.escape.is_some() {
            flags.insert(CommandFlags::ESCAPE);
        }
        if self.diagnostics.emergency_brake {
            flags.insert(CommandFlags::EMERGENCY_BRAKE);
        }
        Command { tau, flags }
    }

    fn completion_rule(&self) -> CompletionRule {
        match self.config.profile {
            Profile::AsPrinted => CompletionRule::BeforeStep,
            Profile::Corrected => CompletionRule::AfterStep,
        }
    }

    fn ghosts(&self) -> &[Ghost] {
        &self.ghost_view
    }
}
