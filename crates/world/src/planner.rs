//! The boundary between the world and a planner.

use crate::field::Field;
use crate::ghost::Ghost;
use crate::math::{Real, Vec2};
use crate::obstacle::{ObstacleState, TargetState};
use crate::robot::{RobotParams, RobotState};

/// Everything a planner may know at one step.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Steps taken so far (0 before the first move).
    pub step: u64,
    /// `step · dt`, s.
    pub time: Real,
    pub dt: Real,
    pub robot: RobotState,
    pub limits: &'a RobotParams,
    pub target: TargetState,
    /// Real obstacles only; ghosts are the planner's own business.
    pub obstacles: &'a [ObstacleState],
    pub field: &'a Field,
}

/// What happened inside the planner this step, for the trace. A bit set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct CommandFlags(pub u8);

impl CommandFlags {
    pub const NONE: CommandFlags = CommandFlags(0);
    /// An escape force (Wilschut) was added.
    pub const ESCAPE: CommandFlags = CommandFlags(1);
    /// A collision was judged unavoidable and the planner brakes at full force (Ge & Cui).
    pub const EMERGENCY_BRAKE: CommandFlags = CommandFlags(2);
    /// A ghost obstacle other than the wall ghost is active (Mouton).
    pub const GHOST: CommandFlags = CommandFlags(4);
    /// A virtual obstacle stands in for a moving one (Mouton).
    pub const VIRTUAL_OBSTACLE: CommandFlags = CommandFlags(8);
    /// The planner could not compute a command (an exact equilibrium, or arithmetic overflow
    /// in an extreme state) and holds still or brakes.
    pub const EQUILIBRIUM: CommandFlags = CommandFlags(16);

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

/// A planner's output for one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// Control force `τ`, N. The world limits `|τ|` to `τ0`.
    pub tau: Vec2,
    pub flags: CommandFlags,
}

impl Command {
    #[must_use]
    pub fn force(tau: Vec2) -> Self {
        Command { tau, flags: CommandFlags::NONE }
    }
}

/// When the simulator tests for completion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CompletionRule {
    /// After each move: the episode is reached as soon as the robot is within tolerance.
    #[default]
    AfterStep,
    /// The report's loop (`while Error > 0.1`, with `Error` measured before `Movement`): the
    /// distance before the move is tested, so completion is seen one step late.
    BeforeStep,
}

/// A reactive planner. It keeps whatever state it needs (ghosts, penalty factors, logs)
/// between steps; [`Planner::reset`] starts a new episode.
///
/// Implementations should not allocate in [`Planner::command`] once the first step has sized
/// their buffers, and should cost O(obstacles) per step.
pub trait Planner {
    /// Clears episode state and sizes buffers for the episode that starts at `initial`.
    fn reset(&mut self, initial: &Observation<'_>);

    /// The control force for this step.
    fn command(&mut self, obs: &Observation<'_>) -> Command;

    /// The completion rule this planner was written for.
    fn completion_rule(&self) -> CompletionRule {
        CompletionRule::AfterStep
    }

    /// The ghost obstacles the planner currently holds, for plots and traces.
    fn ghosts(&self) -> &[Ghost] {
        &[]
    }
}

impl<P: Planner + ?Sized> Planner for Box<P> {
    fn reset(&mut self, initial: &Observation<'_>) {
        (**self).reset(initial);
    }
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        (**self).command(obs)
    }
    fn completion_rule(&self) -> CompletionRule {
        (**self).completion_rule()
    }
    fn ghosts(&self) -> &[Ghost] {
        (**self).ghosts()
    }
}

/// The simplest planner: full force straight at the target. It exercises the simulator and
/// is the yardstick in tests; it avoids nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct StraightLine;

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
