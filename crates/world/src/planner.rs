//! The boundary between the world and a planner.

use crate::field::Field;
use crate::math::{Real, Vec2};
use crate::obstacle::{ObstacleState, TargetState};
use crate::robot::{RobotParams, RobotState};

/// Everything a planner may know at one step.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Steps taken so far (0 before the first move).
    pub step: u64,
    /// `step` times the simulator's step, s.
    pub time: Real,
    /// How long the command will be held, s: the simulator's step, or the robot's
    /// `control_period` when the planner runs only every few steps.
    pub dt: Real,
    pub robot: RobotState,
    pub limits: &'a RobotParams,
    pub target: TargetState,
    /// Real obstacles only; ghosts are the planner's own business.
    pub obstacles: &'a [ObstacleState],
    /// The arena's rectangle, when the robot is told it: always with exact sensing, under a
    /// lidar only when the condition says so ([`crate::Sensing::field_known`]). A planner
    /// that uses the walls (ghosts, margins, a grid's bounds) does without them when `None`.
    pub field: Option<&'a Field>,
    /// The global path the planner is guided along, from near the robot up to a little
    /// beyond the target it was given (see the `guidance` crate); empty without guidance.
    /// A planner that has no use for a path ignores it.
    pub path: &'a [Vec2],
}

/// What happened inside the planner this step, for the trace: a bit set whose bits each
/// planner defines and names itself ([`PlannerInfo::flag_names`]). The world gives meaning to two
/// bits only, reserved for a safety filter wrapped round any planner:
/// [`CommandFlags::SAFETY_ACTIVE`] and [`CommandFlags::SAFETY_INFEASIBLE`], which the metrics
/// count; planners use the lower six.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct CommandFlags(pub u8);

impl CommandFlags {
    pub const NONE: CommandFlags = CommandFlags(0);
    /// A safety filter changed the planner's command this step.
    pub const SAFETY_ACTIVE: CommandFlags = CommandFlags(64);
    /// A safety filter found no command that keeps every barrier this step, and applied the
    /// least-violating one.
    pub const SAFETY_INFEASIBLE: CommandFlags = CommandFlags(128);
    /// The names of the safety filter's flags.
    pub const SAFETY_NAMES: [FlagName; 2] =
        [(CommandFlags::SAFETY_ACTIVE, "safety-active"), (CommandFlags::SAFETY_INFEASIBLE, "safety-infeasible")];

    #[must_use]
    pub fn contains(self, other: CommandFlags) -> bool {
        self.0 & other.0 == other.0 && other.0 != 0
    }

    pub fn insert(&mut self, other: CommandFlags) {
        self.0 |= other.0;
    }
}

impl std::ops::BitOr for CommandFlags {
    type Output = CommandFlags;
    fn bitor(self, rhs: CommandFlags) -> CommandFlags {
        CommandFlags(self.0 | rhs.0)
    }
}

/// One flag a planner sets, and its name in traces and tables (`"escape"`, `"ghost"`).
pub type FlagName = (CommandFlags, &'static str);

/// A planner's output for one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// Control force `τ`, N. The world limits `|τ|` to `τ0`.
    pub tau: Vec2,
    pub flags: CommandFlags,
    /// A differential-drive robot's speed and turn rate, for a planner that commands them
    /// itself; `None` lets the world's adapter turn `tau` into them ([`crate::drive`]). A
    /// holonomic robot ignores it.
    pub twist: Option<crate::drive::Twist>,
}

impl Command {
    #[must_use]
    pub fn force(tau: Vec2) -> Self {
        Command { tau, flags: CommandFlags::NONE, twist: None }
    }
}

/// When the simulator tests for completion (a [`crate::SimConfig`] field).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CompletionRule {
    /// After each move: the episode is reached as soon as the robot is within tolerance.
    #[default]
    AfterStep,
    /// The report's loop (`while Error > 0.1`, with `Error` measured before `Movement`): the
    /// distance before the move is tested, so completion is seen one step late.
    BeforeStep,
}

/// What a planner draws around each obstacle in figures: the combined radius it avoids
/// (`None`: each obstacle's own plus the robot's) and the influence range beyond it, m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ranges {
    pub fixed_reach: Option<Real>,
    pub influence: Real,
}

/// What kind of thing a planner placed in the world for itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MarkerKind {
    /// A ghost obstacle (a local-minimum or wall ghost).
    Ghost,
    /// A virtual obstacle standing in for a moving one.
    VirtualObstacle,
}

/// A circle a planner holds in its own model of the world, for figures and replays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    pub kind: MarkerKind,
    pub position: Vec2,
    pub radius: Real,
}

/// What a planner says about itself beside its commands: its name, what to draw, the names
/// of its flags. [`Planner`] and [`crate::VelocityPlanner`] share it.
///
/// A wrapper (guidance, the safety filter, the velocity adapter) names the planner it wraps
/// in [`PlannerInfo::inner`]; every other method then answers as the inner planner does
/// unless the wrapper overrides it, so that nothing has to be forwarded by hand.
pub trait PlannerInfo {
    /// The planner's name in tables, with its profile where it has one
    /// (`wilschut/corrected`).
    fn name(&self) -> &str;

    /// The planner this one wraps, whose answers the other methods give by default.
    fn inner(&self) -> Option<&dyn PlannerInfo> {
        None
    }

    /// What to draw around obstacles.
    fn ranges(&self) -> Ranges {
        self.inner().map_or_else(Ranges::default, PlannerInfo::ranges)
    }

    /// Calls `visit` for every ghost or virtual obstacle the planner holds now.
    fn markers(&self, visit: &mut dyn FnMut(Marker)) {
        if let Some(inner) = self.inner() {
            inner.markers(visit);
        }
    }

    /// The flags this planner sets, with their names.
    fn flag_names(&self) -> &'static [FlagName] {
        self.inner().map_or(&[], PlannerInfo::flag_names)
    }

    /// Whether the planner plans motions right up to contact with the discs it sees (DWA's
    /// admissible velocities, ORCA's velocity obstacles, a search in space-time), rather than
    /// reacting to distances through a potential. A safety filter round such a planner grows
    /// the robot the planner sees by the filter's margin, so that its plans keep out of the
    /// band the filter forbids.
    fn plans_to_contact(&self) -> bool {
        self.inner().is_some_and(PlannerInfo::plans_to_contact)
    }
}

/// A reactive planner. It keeps whatever state it needs (ghosts, penalty factors, logs)
/// between steps; [`Planner::reset`] starts a new episode.
///
/// Implementations should not allocate in [`Planner::command`] once the first step has sized
/// their buffers, and should cost O(obstacles) per step. Everything of [`PlannerInfo`] but
/// its `name` has a default, so a planner of a few lines is complete.
pub trait Planner: PlannerInfo {
    /// Clears episode state and sizes buffers for the episode that starts at `initial`.
    fn reset(&mut self, initial: &Observation<'_>);

    /// The control force for this step.
    fn command(&mut self, obs: &Observation<'_>) -> Command;
}

impl<P: PlannerInfo + ?Sized> PlannerInfo for Box<P> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn ranges(&self) -> Ranges {
        (**self).ranges()
    }
    fn markers(&self, visit: &mut dyn FnMut(Marker)) {
        (**self).markers(visit);
    }
    fn flag_names(&self) -> &'static [FlagName] {
        (**self).flag_names()
    }
    fn plans_to_contact(&self) -> bool {
        (**self).plans_to_contact()
    }
}

impl<P: Planner + ?Sized> Planner for Box<P> {
    fn reset(&mut self, initial: &Observation<'_>) {
        (**self).reset(initial);
    }
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        (**self).command(obs)
    }
}

/// [`StraightLine`] has nothing to configure.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StraightLineConfig {}

impl crate::config::PlannerConfig for StraightLineConfig {
    fn validate(&self) -> Result<(), crate::ConfigError> {
        Ok(())
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(StraightLine)
    }
}

/// The simplest planner: full force straight at the target. It exercises the simulator and
/// is the yardstick in tests; it avoids nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct StraightLine;

impl PlannerInfo for StraightLine {
    fn name(&self) -> &str {
        "straight-line"
    }
}

impl Planner for StraightLine {
    fn reset(&mut self, _initial: &Observation<'_>) {}

    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let d = obs.target.position - obs.robot.position;
        let n = d.norm();
        if n > 0.0 {
            Command::force(d * (obs.limits.tau0 / n))
        } else {
            Command::default()
        }
    }
}
