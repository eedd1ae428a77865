//! The limits that keep a run from exhausting the machine: one set of flags, shared by every
//! command that reads scenarios, and the hint that names the flag in a message.

use world::Limits;

/// `--max-obstacles` and `--max-steps-limit`.
#[derive(Debug, Clone, clap::Args)]
pub struct LimitArgs {
    /// Refuse scenarios with more obstacles than this.
    #[arg(long, default_value_t = Limits::default().max_obstacles)]
    pub max_obstacles: usize,
    /// Refuse scenarios with a step limit above this.
    #[arg(long, default_value_t = Limits::default().max_steps)]
    pub max_steps_limit: u64,
}

impl LimitArgs {
    pub fn limits(&self) -> Limits {
        Limits { max_obstacles: self.max_obstacles, max_steps: self.max_steps_limit }
    }
}

/// Adds the flag that raises a limit to a message that names it.
pub fn with_hint(e: anyhow::Error) -> anyhow::Error {
    harness::error::with_limit_hint(e, "--max-obstacles", "--max-steps-limit")
}
