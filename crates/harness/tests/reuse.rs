//! A planner kept by a worker and reset for the next episode gives the episode a new one
//! gives, bit for bit: what lets the executor reuse planners across a sweep's cells.

use std::borrow::Cow;
use std::path::Path;

use harness::executor::{Job, Worker};
use harness::registry::PlannerLabel;
use world::sensing::LidarSensing;
use world::{Limits, Scenario, Sensing, SimConfig};

fn bundled(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../bench-scenarios/{name}.json"));
    harness::io::read_scenario(&path, &Limits::default()).unwrap()
}

/// Scenes that leave state behind in a planner, each cut off while it is under way: a pocket
/// (ghosts, escape, decay), moving obstacles (virtual obstacles, penalties), a wall (the wall
/// ghost), a lidar (what it saw), then each of them again, whole, after the others.
fn scenes() -> Vec<Scenario> {
    let mut seen = bundled("mfile_move1_diag_headon");
    seen.name = "move1-lidar".into();
    seen.sensing = Sensing::Lidar(LidarSensing::default());
    let names = ["ch8_2_2_three_obstacles", "mfile_move1_diag_headon", "mfile_border_trouble"];
    let whole: Vec<Scenario> = names.iter().map(|n| bundled(n)).chain([seen]).collect();
    let cut = whole.iter().map(|s| Scenario { max_steps: 45, ..s.clone() });
    let whole = whole.iter().map(|s| Scenario { max_steps: s.max_steps.min(600), ..s.clone() });
    cut.chain(whole).collect()
}

#[test]
fn a_reset_planner_runs_the_episode_a_new_one_runs() {
    let scenes = scenes();
    let mut labels: Vec<String> = Vec::new();
    for l in PlannerLabel::every() {
        for wrapped in [String::new(), "+guided".into(), "+safe".into()] {
            labels.push(format!("{l}{wrapped}"));
        }
    }
    let mut checked = 0;
    for label in &labels {
        let Ok(parsed) = PlannerLabel::parse(label) else { continue };
        let Ok(blueprint) = parsed.resolve(std::iter::empty()) else { continue };
        let mut kept = Worker::new();
        for (k, s) in scenes.iter().enumerate() {
            let job = |record| Job {
                scenario: Cow::Borrowed(s),
                planner: Cow::Borrowed(&blueprint),
                sim: SimConfig::default(),
                record,
            };
            let reused = kept.run(&job(false), 0);
            let fresh = Worker::new().run(&job(false), 0);
            assert_eq!(
                format!("{:?}", (reused.result, reused.metrics)),
                format!("{:?}", (fresh.result, fresh.metrics)),
                "{label}, episode {k} ({}): the reset planner differs from a new one",
                s.name
            );
        }
        checked += 1;
    }
    assert!(checked >= PlannerLabel::every().len() * 2, "only {checked} labels resolved");
}
