//! Runs, sweeps and compares the planners, and writes the tables and figures.
//!
//! This is the only crate of the workspace that touches files, threads and the command line;
//! `world` and the planner crates are pure. The `compare` binary is a thin layer over the
//! functions here.
//!
//! ```
//! use compare::planners::PlannerSpec;
//! use compare::episode::run_episode;
//! use world::{ObstacleSpec, Outcome, Scenario, SimConfig, Trace, Settings};
//! use world::metrics::MetricsWorkspace;
//!
//! let scenario = Scenario::report("ch8_1", vec![ObstacleSpec::fixed(1.5, 1.45, 0.5)]);
//! let mut ws = MetricsWorkspace::new();
//! let mut trace = Trace::new();
//! for spec in PlannerSpec::ALL {
//!     let mut planner = spec.build(&scenario, &Settings::new()).unwrap();
//!     let (_, m) = run_episode(&scenario, &mut planner, SimConfig::default(), &mut trace, &mut ws);
//!     assert_eq!(m.outcome, Outcome::Reached, "{spec}");
//! }
//! ```

pub mod bench;
pub mod benchmarks;
pub mod claims;
pub mod episode;
pub mod error;
pub mod io;
pub mod perfcount;
pub mod planners;
pub mod plot;
pub mod reproduce;
pub mod stats;
pub mod sweep;
pub mod table;
pub mod workload;

/// The README's Rust examples, compiled and run as doctests.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
