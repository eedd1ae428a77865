//! The cost of a planner step is linear in the number of obstacles, measured in instructions
//! (valgrind's callgrind), not seconds: the same on a busy machine as on an idle one.

use std::path::Path;
use std::process::Command;

use perf::perfcount::{self, STEP_OBSTACLES};

#[test]
fn step_cost_is_linear_in_the_obstacle_count() {
    if Command::new("valgrind").arg("--version").output().is_err() {
        // .ci/run installs valgrind; a developer machine without it cannot count instructions.
        panic!("valgrind is needed to count instructions: apt-get install valgrind");
    }
    let exe = Path::new(env!("CARGO_BIN_EXE_perf-workload"));
    let benches = perfcount::benches(Path::new(env!("CARGO_MANIFEST_DIR")));
    for planner in perfcount::gated_planners() {
        let mut points = Vec::new();
        for n in STEP_OBSTACLES {
            let b = benches.iter().find(|b| b.name == format!("step/{planner}/{n}")).expect("bench");
            let m = perfcount::measure(exe, b).unwrap();
            points.push((n as f64, m.instructions_per_unit));
        }
        let ratio = perfcount::slope_ratio(&points);
        eprintln!("{planner}: instructions per step {points:?}; slope ratio {ratio:.3} (1 is linear, 3.6 quadratic)");
        assert!(
            ratio > 0.8 && ratio < 1.25,
            "{planner}: the step cost is not linear in the obstacle count: {points:?}"
        );
        // And it grows with the obstacles at all: 300 obstacles cost well over 10. Not for
        // ORCA, whose linear programs take the 10 nearest obstacles whatever the count; only
        // finding them grows.
        if planner != "orca" {
            assert!(points[3].1 > 5.0 * points[1].1, "{planner}: {points:?}");
        }
    }
}
