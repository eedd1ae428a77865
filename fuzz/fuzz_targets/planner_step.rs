//! One planner step, every planner and profile, on arbitrary finite states: the command must
//! be finite.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    world_fuzz::check_planner_step(data);
});

/// Shared with the bounded property test in `crates/compare/tests/invariants.rs`.
mod world_fuzz {
    include!("../../crates/harness/tests/common/fuzz_step.rs");
}
