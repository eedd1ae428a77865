#![doc = include_str!("../README.md")]
//!
//! The modules:
//!
//! - [`search`](mod@search): the reachable cells, layer by layer, with each cell's first move.
//! - [`hindsight`](mod@hindsight): the earliest arrival in a world for a robot that knows every
//!   obstacle's future, which bounds what any planner can reach there.
//! - [`planner`](mod@planner): `spacetime`, the same search over a short horizon among obstacles
//!   predicted at constant velocity, replanned as the robot goes.
//! - [`replay`](mod@replay): prediction by replay, for obstacles that repeat their motion.

pub mod hindsight;
pub mod planner;
pub mod replay;
pub mod search;

pub use hindsight::{hindsight, Bound, Hindsight, HindsightConfig, PathFollower};
pub use planner::{LastResort, SpaceTime, SpaceTimeConfig};
pub use replay::{Replay, ReplayConfig};
pub use search::{Found, Lattice, Query, Search};
