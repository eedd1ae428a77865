//! The BARN and DynaBARN loaders, the challenge's score, and the committed results.

use std::path::{Path, PathBuf};

use studies::benchmarks::{self, entrants, BenchmarkRobot};
use world::{Motion, Vec2};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn barn() -> Vec<benchmarks::World> {
    let dir = root().join("reference/benchmarks/barn");
    benchmarks::load_barn(
        &dir.join("barn_circles.csv"),
        &dir.join("barn_optimal_paths.csv"),
        &BenchmarkRobot::default(),
    )
    .unwrap()
}

#[test]
fn barn_worlds_load_with_the_challenge_task() {
    let worlds = barn();
    assert_eq!(worlds.len(), 250);
    for w in &worlds {
        let s = &w.scenario;
        assert_eq!(s.robot.position, [-2.25, 3.0]);
        assert_eq!(s.target.position, [-2.25, 13.0]);
        assert_eq!(s.completion_tolerance, 1.0);
        assert_eq!(s.step_limit(), 3200);
        assert_eq!(s.robot.radius, 0.27);
        assert_eq!(s.robot.v_max, 0.5);
        assert!((181..=365).contains(&s.obstacles.len()), "world {}: {}", w.id, s.obstacles.len());
        assert!(s.obstacles.iter().all(|o| o.radius == 0.075));
        assert!(w.t_opt > 4.0 && w.t_opt < 15.0);
    }
    // The held-out test worlds (0, 6, 12, ...) are not in the files.
    assert!(worlds.iter().all(|w| w.id % 6 != 0));
}

#[test]
fn dynabarn_worlds_move_along_their_keyframes() {
    let path = root().join("reference/benchmarks/dynabarn/dynabarn_keyframes.csv");
    let worlds = benchmarks::load_dynabarn(&path, &BenchmarkRobot::default()).unwrap();
    assert_eq!(worlds.len(), 40);
    let w = &worlds[0];
    assert_eq!(w.id, 1);
    assert_eq!(w.scenario.robot.position, [11.0, 0.0]);
    let moving: Vec<_> = w.scenario.obstacles.iter().filter(|o| matches!(o.motion, Motion::Keyframes { .. })).collect();
    assert!((5..=24).contains(&moving.len()));
    // World 1, obstacle 0 (easylibobs_66): at t = 0 it is at its first keyframe, (7.98, -10).
    assert!((Vec2::from(moving[0].centre) - Vec2::new(7.98, -10.0)).norm() < 1e-12);
    // Its velocity is the spline's derivative.
    let Motion::Keyframes { period, keys, .. } = &moving[0].motion else { unreachable!() };
    assert_eq!(*period, 40.95);
    let (p0, v) = world::obstacle::keyframe_state(keys, *period, 10.0);
    let (p1, _) = world::obstacle::keyframe_state(keys, *period, 10.0 + 1e-6);
    assert!(((p1 - p0) / 1e-6 - v).norm() < 1e-4);
    // The walls are there: cylinders along x = -10.
    assert!(w.scenario.obstacles.iter().filter(|o| o.centre[0] < -10.0).count() > 30);
}

#[test]
fn the_score_follows_the_challenge() {
    assert_eq!(benchmarks::score(false, 5.0, 6.0), 0.0);
    // Faster than twice the optimal time scores 0.5; slower than eight times, 0.125.
    assert_eq!(benchmarks::score(true, 5.0, 6.0), 0.5);
    assert_eq!(benchmarks::score(true, 30.0, 6.0), 6.0 / 30.0);
    assert_eq!(benchmarks::score(true, 100.0, 6.0), 0.125);
}

#[test]
fn bad_benchmark_files_name_the_file_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    let circles = tmp.path().join("c.csv");
    let paths = tmp.path().join("p.csv");
    std::fs::write(&paths, "world,path_length_m,optimal_time_s\n1,12,6\n").unwrap();
    std::fs::write(&circles, "world,x,y\n1,0,0\n").unwrap();
    let e = benchmarks::load_barn(&circles, &paths, &BenchmarkRobot::default()).unwrap_err();
    assert!(harness::error::is_input_error(&e) && format!("{e:#}").contains("expected the columns"), "{e:#}");
    std::fs::write(&circles, "world,x,y,r\n1,-2,7,0.075\n1,-2,abc,0.075\n").unwrap();
    let e = benchmarks::load_barn(&circles, &paths, &BenchmarkRobot::default()).unwrap_err();
    assert!(format!("{e:#}").contains("line 3") && format!("{e:#}").contains("`y`"), "{e:#}");
    std::fs::write(&circles, "world,x,y,r\n2,-2,7,0.075\n").unwrap();
    let e = benchmarks::load_barn(&circles, &paths, &BenchmarkRobot::default()).unwrap_err();
    assert!(format!("{e:#}").contains("no optimal time for world 2"), "{e:#}");
    // A cylinder on the start.
    std::fs::write(&circles, "world,x,y,r\n1,-2.25,3.0,0.075\n").unwrap();
    let e = benchmarks::load_barn(&circles, &paths, &BenchmarkRobot::default()).unwrap_err();
    assert!(format!("{e:#}").contains("world 1") && format!("{e:#}").contains("starts inside"), "{e:#}");
}

#[test]
fn the_committed_barn_results_are_current_for_the_first_worlds() {
    // The whole table takes seconds in release; the first 12 worlds show any drift.
    // Trial 0 of each: the trials after it are drawn from the same (world, trial) seeds.
    let worlds: Vec<_> = barn().into_iter().take(12).collect();
    let (mut entrants, _, protocol) =
        entrants::load_with_conditions(&root().join(entrants::default_file("barn"))).unwrap();
    entrants.iter_mut().for_each(|e| e.trials = 1);
    let runs =
        benchmarks::run_all(&worlds, &entrants, &protocol, None, &harness::executor::Options::default()).unwrap();
    // The split as the whole benchmark resolves it.
    let parts = protocol.split.map(|s| s.resolve(&barn()));
    let table = benchmarks::world_table("barn", &runs, &entrants, parts.as_ref());
    let now = reports::table::Csv.render_rows(&table);
    let committed = std::fs::read_to_string(root().join("results/benchmarks/barn/worlds.csv")).unwrap();
    for line in now.lines().skip(1) {
        assert!(
            committed.lines().any(|l| l == line),
            "results/benchmarks/barn/worlds.csv is stale (cargo xtask benchmarks): {line}"
        );
    }
}

fn bundled_entrants(benchmark: &str) -> Vec<benchmarks::Entrant> {
    entrants::load(&root().join(entrants::default_file(benchmark))).unwrap()
}

/// Runs `wilschut/corrected` with an entrant's settings of `benchmark` on one world; returns
/// the outcome and the largest attraction scale of the adaptive weights.
fn corrected_on(benchmark: &str, world: &benchmarks::World, variant: &str) -> (world::Outcome, f64) {
    use world::Simulator;
    let entrant = bundled_entrants(benchmark)
        .into_iter()
        .find(|e| e.planner == harness::registry::PlannerLabel::CORRECTED && e.variant == variant)
        .unwrap();
    let config = entrant.blueprint().unwrap().config();
    let mut planner = apf_wilschut::Wilschut::new(serde_json::from_value(config).unwrap());
    let mut sim = Simulator::new(&world.scenario, &mut planner, world::SimConfig::default());
    let mut largest: f64 = 0.0;
    let outcome = loop {
        if let Some(o) = sim.finished() {
            break o;
        }
        sim.step(&mut planner);
        largest = largest.max(planner.diagnostics().attraction_scale);
    };
    (outcome, largest)
}

#[test]
fn adaptive_weights_pull_the_robot_out_where_the_tuned_planner_stalls() {
    use world::Outcome;
    let worlds = barn();
    for id in [19, 80] {
        let w = worlds.iter().find(|w| w.id == id).unwrap();
        let (plain, plain_scale) = corrected_on("barn", w, "tuned");
        assert_eq!((plain, plain_scale), (Outcome::TimedOut, 1.0), "world {id}, tuned");
        let (adaptive, scale) = corrected_on("barn", w, "tuned+adaptive");
        assert_eq!(adaptive, Outcome::Reached, "world {id}, tuned+adaptive");
        // It was the weights that did it: the attraction rose, and stayed within its cap.
        assert!(scale > 1.5 && scale <= 4.0, "world {id}: largest scale {scale}");
    }
}

#[test]
fn swept_path_repulsion_steps_aside_where_the_tuned_planner_is_run_down() {
    use world::Outcome;
    let path = root().join("reference/benchmarks/dynabarn/dynabarn_keyframes.csv");
    let worlds = benchmarks::load_dynabarn(&path, &BenchmarkRobot::default()).unwrap();
    // Two of the harder worlds (20 and up), where obstacles reach 1.95 m/s.
    for id in [20, 38] {
        let w = worlds.iter().find(|w| w.id == id).unwrap();
        assert_eq!(corrected_on("dynabarn", w, "tuned").0, Outcome::Collided, "world {id}, tuned");
        assert_eq!(corrected_on("dynabarn", w, "tuned+swept-path").0, Outcome::Reached, "world {id}, tuned+swept-path");
    }
}

/// Trials: trial 0 is the run of one trial, the others differ from it, and every run is the
/// same whatever the thread count.
#[test]
fn trials_keep_trial_zero_vary_the_rest_and_repeat_on_any_thread_count() {
    let path = root().join("reference/benchmarks/dynabarn/dynabarn_keyframes.csv");
    let worlds: Vec<_> =
        benchmarks::load_dynabarn(&path, &BenchmarkRobot::default()).unwrap().into_iter().take(3).collect();
    let protocol = benchmarks::Protocol::default();
    let dwa = |trials| benchmarks::Entrant { trials, ..benchmarks::Entrant::plain("dwa".parse().unwrap()) };
    let options = |threads| harness::executor::Options { threads: Some(threads), ..Default::default() };
    let one = benchmarks::run_all(&worlds, &[dwa(1)], &protocol, None, &options(1)).unwrap();
    let three = benchmarks::run_all(&worlds, &[dwa(3)], &protocol, None, &options(1)).unwrap();
    let again = benchmarks::run_all(&worlds, &[dwa(3)], &protocol, None, &options(2)).unwrap();
    assert_eq!(three.len(), 9);
    let key = |r: &benchmarks::Run| (r.world, r.trial, r.metrics, r.score.to_bits());
    assert_eq!(three.iter().map(key).collect::<Vec<_>>(), again.iter().map(key).collect::<Vec<_>>());
    for r in &one {
        let t0 = three.iter().find(|t| t.world == r.world && t.trial == 0).unwrap();
        assert_eq!(key(r), key(t0));
        let t1 = three.iter().find(|t| t.world == r.world && t.trial == 1).unwrap();
        assert_ne!(r.metrics.path_length, t1.metrics.path_length, "world {}: trial 1 is another run", r.world);
    }
}

/// No trial starts in contact: the starts move by centimetres, and DynaBARN's obstacles, at
/// any phase, never reach the start (they may lie on the goal, as at other times).
#[test]
fn no_trial_of_either_benchmark_starts_in_contact() {
    let path = root().join("reference/benchmarks/dynabarn/dynabarn_keyframes.csv");
    let dynabarn = benchmarks::load_dynabarn(&path, &BenchmarkRobot::default()).unwrap();
    let variation = benchmarks::TrialVariation::default();
    let jackal = world::Footprint::jackal();
    for w in barn().iter().chain(&dynabarn) {
        for trial in 1..10 {
            let t = variation.trial(w, trial).unwrap().unwrap();
            let s = &t.scenario;
            let (p, heading) = (world::Vec2::from(s.robot.position), s.robot.heading.unwrap());
            for o in s.obstacles.iter().map(world::ObstacleSpec::initial_state) {
                let disc = (o.position - p).norm() - o.radius - s.robot.radius;
                let body = jackal.distance(p, heading, o.position) - o.radius;
                assert!(disc > 0.0 && body > 0.0, "{} trial {trial}: starts {disc} m from an obstacle", s.name);
            }
        }
    }
}
