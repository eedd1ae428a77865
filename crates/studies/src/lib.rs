//! The studies: what the project runs, described as data and run by the harness.
//!
//! - [`chapter8`]: the report's chapter 7 and 8 experiments
//!   (`bench-scenarios/studies/chapter8.json`), their table, figures and claims;
//! - [`sweep`]: parameter sweeps from a sweep file, with shards, resume and merge;
//! - [`benchmarks`]: BARN and DynaBARN with the challenge's rules, entrants as data;
//! - [`bundled`]: the bundled scenarios (`bench-scenarios/`), generated from the report's
//!   own parameter arrays.
//!
//! Each study turns its data into numbered jobs (scenario × planner × settings) for
//! [`harness::executor`] and its rows into tables with [`reports`].
//!
//! ```no_run
//! use std::path::Path;
//! use studies::chapter8::{self, claims};
//!
//! let rows = chapter8::run_all(Path::new("bench-scenarios")).unwrap();
//! let (passed, total) = claims::tally(&claims::evaluate(&rows));
//! println!("{passed} of {total} judgements pass");
//! ```

pub mod benchmarks;
pub mod bundled;
pub mod chapter8;
pub mod gym;
mod spec;
pub mod sweep;

pub use spec::read_json;

/// The README's Rust examples, compiled and run as doctests.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

/// The book's Rust examples, compiled and run as doctests.
#[doc = include_str!("../../../docs/scenarios-and-planners.md")]
#[cfg(doctest)]
pub struct BookDoctests;
