//! The world of the potential-field toolkit: a rectangular field, circular obstacles that may
//! move, a target that may move, and a holonomic point robot with force, acceleration and
//! speed limits, as in T. Wilschut's 2011 TU Eindhoven report; or, for the BARN challenge's
//! conditions, a differential-drive robot ([`drive`]) that sees only a noisy 2-D lidar
//! ([`sensing`]).
//!
//! This crate is pure and deterministic: it does no I/O, reads no clock and starts no thread.
//! The same scenario and planner give bit-identical traces on every run.
//!
//! - [`scenario::Scenario`] defines an episode and is stored as JSON;
//! - [`planner::Planner`] is the one trait a planner implements;
//! - [`sim::Simulator`] steps the world and records a [`sim::Trace`];
//! - [`metrics`] turns a trace into completion time, path length, clearance and smoothness;
//! - [`drive`] moves a unicycle on exact arcs and adapts a planner's force to it;
//! - [`sensing`] casts a lidar's beams and turns the scan into points or tracked circles.
//!
//! ```
//! use world::planner::StraightLine;
//! use world::scenario::Scenario;
//! use world::sim::{Outcome, SimConfig, Simulator, Trace};
//! use world::metrics::MetricsWorkspace;
//!
//! let text = r#"{
//!   "name": "open-field", "field": {"left": 0, "bottom": 0, "right": 5, "top": 5},
//!   "dt": 0.03125, "max_steps": 200,
//!   "robot": {"position": [0, 0], "radius": 0, "mass": 1, "v_max": 4, "a_max": 5},
//!   "target": {"position": [4, 4]}
//! }"#;
//! let scenario = Scenario::from_json(text).unwrap();
//! let mut trace = Trace::new();
//! let result = Simulator::run(&scenario, &mut StraightLine, SimConfig::default(), &mut trace);
//! assert_eq!(result.outcome, Outcome::Reached);
//! let m = MetricsWorkspace::new().metrics(&trace, &result, &scenario.robot.params());
//! assert!(m.path_length > 5.6 && m.path_length < 5.7);
//! ```

pub mod collision;
pub mod config;
pub mod drive;
pub mod field;
pub mod footprint;
pub mod math;
pub mod metrics;
pub mod obstacle;
pub mod planner;
pub mod rng;
pub mod robot;
pub mod scenario;
pub mod sensing;
pub mod sim;
pub mod velocity;

pub use config::{ConfigError, PlannerConfig, WrapperConfig};
pub use drive::Twist;
pub use field::Field;
pub use footprint::Footprint;
pub use math::{Mat2, Real, Vec2};
pub use obstacle::{Motion, ObstacleSpec, ObstacleState, TargetSpec, TargetState};
pub use planner::{
    Command, CommandFlags, CompletionRule, FlagName, Marker, MarkerKind, Observation, Planner, PlannerInfo, Ranges,
};
pub use robot::{DiffDrive, Drive, RobotParams, RobotSpec, RobotState};
pub use scenario::{Limits, Scenario, ScenarioError};
pub use sensing::Sensing;
pub use sim::{Clock, EpisodeResult, Outcome, SimBuffers, SimConfig, Simulator, StepRecord, Trace};
pub use velocity::{VelocityCommand, VelocityControl, VelocityPlanner};
