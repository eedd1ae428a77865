//! The public benchmarks: BARN (static clutter) and DynaBARN (moving obstacles), from the
//! BARN navigation challenge (`reference/benchmarks/`), turned into scenarios and run with the
//! challenge's rules: success within 1 m of the goal, 100 s limit, any contact a failure, and
//! its score `success · t_opt / clip(t, 2 t_opt, 8 t_opt)`.
//!
//! Our set-up differs from the challenge's Gazebo one: a holonomic point robot with a disc
//! footprint (radius 0.27 m, the Jackal's circumradius) and exact dynamics, no sensor noise,
//! exact obstacle states (positions and, for DynaBARN, velocities from the keyframe spline).
//!
//! Worlds × entrants are jobs of the harness; the entrants are data ([`entrants`]).

pub mod conditions;
pub mod entrants;
mod run;
mod worlds;

pub use conditions::{Condition, RobotModel, SensingModel};
pub use entrants::Entrant;
pub use run::{conditions_table, overall_table, record, run_all, run_and_write, run_conditions, world_table, Run};
pub use worlds::{
    default_file, load_barn, load_dynabarn, score, score_2022, score_ceiling, BenchmarkRobot, World, SUCCESS_RADIUS,
    TIME_LIMIT,
};
