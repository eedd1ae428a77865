//! `compare sweep`: parameter sweeps over many scenarios, in parallel, streamed to disk in a
//! deterministic order, resumable after a crash, splittable into shards.
//!
//! A sweep file ([`spec`]) names scenarios (files, globs, or a seeded random generator of
//! obstacle fields), planners, fixed settings and parameter axes (lists, ranges, seeded random
//! samples). Its cells ([`Sweep`]) are every scenario × planner × combination of axis values,
//! numbered in that order (the last axis varies fastest); each is a job of the harness's
//! executor, which hands the finished cells over in that order whatever the number of threads,
//! so the output is the same bytes on 1 thread or 64.
//!
//! Crash safety: rows are appended to `episodes.csv.partial` in batches; after each batch is
//! on disk, `manifest.json` records how many cells and bytes are done. `--resume` truncates the
//! partial file to the manifest, rebuilds the summary from it and carries on. Final files are
//! written to a temporary name and renamed.

mod output;
mod plan;
pub mod spec;
mod summary;

pub use output::{merge, run, Manifest, Outcome, RunOptions, Shard, VERSION};
pub use plan::{ShardJobs, Sweep, SweepLimits};
pub use spec::{AxisSpec, RandomSpec, RangeSpec, ScenarioParameter, ScenarioSource, SweepSpec};
pub use summary::{SummaryBuilder, SweepRow};
