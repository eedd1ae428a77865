//! Fixed workloads for the criterion benchmarks (`benches/planners.rs`) and the
//! instruction-count gate (`cargo xtask perf`), and the code that counts them under
//! callgrind. Not published: nothing here is for users of the toolkit.

pub mod perfcount;
pub mod pipeline;
pub mod workload;
