//! The safety filter's `inner_margin`: a planner that plans to contact (DWA) sees the robot
//! grown by the filter's margin, and so does not stall on the margin's edge.

use harness::random_fields::RandomFields;
use harness::registry::PlannerLabel;
use world::{Outcome, Scenario, SimConfig, Simulator, Trace};

fn outcome(label: &str, inner_margin: &str, s: &Scenario) -> Outcome {
    let label = PlannerLabel::parse(label).unwrap();
    let settings = serde_json::json!({ "safety": { "inner_margin": inner_margin } });
    let blueprint = label.resolve([&settings]).unwrap();
    let sim = SimConfig { completion: blueprint.completion(), ..SimConfig::default() };
    Simulator::run(s, &mut blueprint.build(), sim, &mut Trace::new()).outcome
}

/// The field of `random_fields_safe` where DWA behind the filter stalled: it drove straight at
/// an obstacle, slowed to a crawl 6.6 cm off it (the margin is 5.5 cm), and crept along it
/// until the time ran out; plain DWA, and DWA behind the filter seeing the grown robot, arrive.
#[test]
fn dwa_behind_the_filter_does_not_stall_on_the_margin() {
    let fields = RandomFields { seed: 2026, ..RandomFields::preset(10_000) };
    let s = fields.generate(2);
    assert_eq!(outcome("dwa+safe", "never", &s), Outcome::TimedOut);
    assert_eq!(outcome("dwa+safe", "as-declared", &s), Outcome::Reached);
    assert_eq!(outcome("dwa+safe", "always", &s), Outcome::Reached);
}

/// Over 300 fields, DWA behind the filter times out less than half as often when it sees the grown
/// robot;
/// a potential-field planner declares no contact planning and is not changed by the default.
#[test]
fn the_default_grows_the_robot_for_contact_planners_only() {
    let fields = RandomFields { seed: 7, ..RandomFields::preset(300) };
    let (mut never, mut declared) = (0, 0);
    for i in 0..300 {
        let s = fields.generate(i);
        never += usize::from(outcome("dwa+safe", "never", &s) == Outcome::TimedOut);
        declared += usize::from(outcome("dwa+safe", "as-declared", &s) == Outcome::TimedOut);
        if i < 60 {
            let corrected = "wilschut/corrected+safe";
            assert_eq!(outcome(corrected, "never", &s), outcome(corrected, "as-declared", &s), "field {i}");
        }
    }
    // Measured: 10 against 26.
    assert!(declared * 2 < never, "timeouts: {declared} seeing the grown robot, {never} seeing the true one");
}
