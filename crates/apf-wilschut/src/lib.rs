#![doc = include_str!("../README.md")]

mod adaptive;
mod config;
mod corrected;
mod decay;
mod path;
mod printed;

pub use config::{
    Adaptive, Decay, EscapeConfig, EscapeWeight, Fallback, ForceSpeed, HessianForm, Profile, SweptPath, WilschutConfig,
};
pub use corrected::{positive_definite_shift, scalarised_inverse, ForceParts, Potential, Unavoidable};

use ghosts::{Ghost, GhostRule, PositionLog, StuckGhosts, WallGhost};
use world::planner::{Command, CommandFlags};
use world::{CompletionRule, FlagName, Marker, MarkerKind, Observation, Planner, Ranges, Real, Vec2};

use decay::DecaySlot;

/// The flags of this planner's steps in a trace (the same bits as the report-era traces).
pub mod flags {
    use world::CommandFlags;
    /// An escape force was added.
    pub const ESCAPE: CommandFlags = CommandFlags(1);
    /// A collision was judged unavoidable and the planner brakes at full force (Ge & Cui).
    pub const EMERGENCY_BRAKE: CommandFlags = CommandFlags(2);
    /// A fallback ghost obstacle is active.
    pub const GHOST: CommandFlags = CommandFlags(4);
    /// The planner could not compute a command (an exact equilibrium, or arithmetic overflow
    /// in an extreme state) and holds still.
    pub const EQUILIBRIUM: CommandFlags = CommandFlags(16);
}

const FLAG_NAMES: &[FlagName] = &[
    (flags::ESCAPE, "escape"),
    (flags::EMERGENCY_BRAKE, "emergency-brake"),
    (flags::GHOST, "ghost"),
    (flags::EQUILIBRIUM, "equilibrium"),
];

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
        }
    }

    #[must_use]
    pub fn config(&self) -> &WilschutConfig {
        &self.config
    }

    /// The completion test the printed loop makes (`while Error > 0.1`, before the move) in
    /// the as-printed profile, and the simulator's default otherwise.
    #[must_use]
    pub fn completion_rule(config: &WilschutConfig) -> CompletionRule {
        match config.profile {
            Profile::AsPrinted => CompletionRule::BeforeStep,
            Profile::Corrected => CompletionRule::AfterStep,
        }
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

impl world::PlannerInfo for Wilschut {
    fn name(&self) -> &str {
        match self.config.profile {
            Profile::AsPrinted => "wilschut/as-printed",
            Profile::Corrected => "wilschut/corrected",
        }
    }

    /// The combined radius and influence range: as printed (or with `rho_r_fixed`), the
    /// fixed `ρ_R`; otherwise each obstacle's own reach.
    fn ranges(&self) -> Ranges {
        let c = &self.config;
        let fixed_reach = (c.profile == Profile::AsPrinted || c.rho_r_fixed).then_some(c.rho_r);
        Ranges { fixed_reach, influence: c.rho_0 }
    }

    fn markers(&self, visit: &mut dyn FnMut(Marker)) {
        let wall = self.config.wall_ghost.then_some(&self.wall_ghost.ghost);
        for g in wall.into_iter().chain(&self.fallback.ghosts).filter(|g| g.is_placed()) {
            visit(Marker { kind: MarkerKind::Ghost, position: g.position, radius: g.radius });
        }
    }

    fn flag_names(&self) -> &'static [FlagName] {
        FLAG_NAMES
    }
}

impl Planner for Wilschut {
    fn reset(&mut self, initial: &Observation<'_>) {
        self.config = self.config.for_mass(initial.limits.mass);
        self.wall_ghost = WallGhost::default();
        self.decay.clear();
        // One slot per obstacle and one for the wall ghost; sized once per episode.
        self.decay.resize(initial.obstacles.len() + 1, DecaySlot::default());
        self.escape = corrected::EscapeMemory::default();
        self.diagnostics = Diagnostics::default();
        // `as` saturates; the log strides over a huge window.
        let fallback = self.config.fallback.unwrap_or_default();
        self.log.reset((fallback.window / initial.dt).round().max(1.0) as u64);
        self.fallback.reset(if self.config.fallback.is_some() { FALLBACK_GHOSTS } else { 0 });
        self.adaptive.reset(self.config.adaptive.unwrap_or_default().window, initial.dt);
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
                if let Some(fallback) = self.config.fallback {
                    self.log.push(obs.robot.position);
                    let repelled = self.diagnostics.repulsive != Vec2::zeros() || self.diagnostics.escape.is_some();
                    let rule = GhostRule {
                        stuck_distance: fallback.distance,
                        radius: 0.1,
                        weight: 1.0,
                        decay: 0.05,
                        spacing: 0.25,
                    };
                    self.fallback.update(obs.robot.position, self.log.oldest(), repelled, &rule);
                }
                if self.config.adaptive.is_some() {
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
        let mut flags = CommandFlags::NONE;
        if !self.fallback.ghosts.is_empty() {
            flags.insert(flags::GHOST);
        }
        // The printed `F/norm(F)` divides by zero at an exact equilibrium (defect 10); rather
        // than hand the world a NaN, hold still and say so.
        let tau = if tau.x.is_finite() && tau.y.is_finite() {
            tau
        } else {
            flags.insert(flags::EQUILIBRIUM);
            Vec2::zeros()
        };
        if self.diagnostics.escape.is_some() {
            flags.insert(flags::ESCAPE);
        }
        if self.diagnostics.emergency_brake {
            flags.insert(flags::EMERGENCY_BRAKE);
        }
        Command { tau, flags, twist: None }
    }
}

impl world::PlannerConfig for WilschutConfig {
    const PROFILES: &'static [&'static str] = &["corrected", "as-printed"];
    fn profile_named(text: &str) -> Option<&'static str> {
        Profile::parse(text).map(Profile::as_str)
    }
    fn validate(&self) -> Result<(), world::ConfigError> {
        WilschutConfig::validate(self)
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(Wilschut::new(self.clone()))
    }
    fn profile(&self) -> &'static str {
        self.profile.as_str()
    }
    fn completion(&self) -> CompletionRule {
        Wilschut::completion_rule(self)
    }
}
