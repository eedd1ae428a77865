//! The bundled scenarios are what the generator makes, and every golden scenario has one.

use std::path::{Path, PathBuf};

use world::{Limits, Scenario};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn committed_scenarios_equal_the_generator() {
    let built = studies::bundled::build_all(&root().join("reference/golden/scenarios")).unwrap();
    for s in &built {
        let path = root().join(format!("bench-scenarios/{}.json", s.name));
        let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(
            committed,
            s.to_json_pretty(),
            "{} differs: run `cargo run -p compare -- scenarios`",
            path.display()
        );
    }
    let readme = std::fs::read_to_string(root().join("bench-scenarios/README.md")).unwrap();
    assert_eq!(readme, studies::bundled::readme(&built));
}

#[test]
fn every_golden_scenario_has_its_counterpart() {
    let golden_dir = root().join("reference/golden/scenarios");
    let mut n = 0;
    for e in std::fs::read_dir(&golden_dir).unwrap() {
        let path = e.unwrap().path();
        let golden = Scenario::from_json(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let ours = harness::io::read_scenario(
            &root().join(format!("bench-scenarios/{}.json", golden.name)),
            &Limits::default(),
        )
        .unwrap_or_else(|e| panic!("no counterpart for {}: {e:#}", golden.name));
        // Same world, same planner settings; only the step limit and the texts differ.
        let strip = |mut s: Scenario| {
            s.max_steps = 0;
            s.description.clear();
            s.source.clear();
            s
        };
        assert_eq!(strip(ours), strip(golden.clone()), "{}", golden.name);
        n += 1;
    }
    assert_eq!(n, 29);
}
