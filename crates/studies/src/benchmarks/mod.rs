//! The public benchmarks: BARN (static clutter) and DynaBARN (moving obstacles), from the
//! BARN navigation challenge (`reference/benchmarks/`), turned into scenarios and run with the
//! challenge's rules: success within 1 m of the goal, 100 s limit, any contact a failure, and
//! its score `success · t_opt / clip(t, 2 t_opt, 8 t_opt)`.
//!
//! Each benchmark runs under [`conditions`]: the ideal one, a holonomic disc (radius 0.27 m, the
//! Jackal's circumradius) that knows every obstacle's position and velocity, and the
//! challenge's, as near as a 2-D simulator comes: a differential-drive Jackal that sees only
//! a noisy lidar, at 0.5 m/s and at 2 m/s. Scores are given on both of the challenge's scales
//! ([`score`], [`score_2022`]) beside the best a top speed allows ([`score_ceiling`]).
//!
//! Worlds × entrants are jobs of the harness; the entrants and the conditions are data
//! ([`entrants`]).

pub mod conditions;
pub mod entrants;
pub mod hindsight;
pub mod neighbourhood;
pub mod plan;
pub mod protocol;
mod run;
pub mod tables;
pub mod tracking;
mod worlds;

pub use conditions::{Condition, RobotModel, SensingModel};
pub use entrants::Entrant;
pub use protocol::{BodyChoice, ClockChoice, Parts, Protocol, Split, TrialVariation};
pub use run::{entrants_under, episode_count, record, run_all, run_conditions, run_scores, Run};
pub use tables::{conditions_table, overall_table, paired_table, validation_table, world_table};
pub use worlds::{
    default_file, default_file_in, fastest_arrival, fastest_clocked_arrival, load_barn, load_dynabarn, score,
    score_2022, score_ceiling, score_ceiling_on, BenchmarkRobot, World, SUCCESS_RADIUS, TIME_LIMIT,
};
