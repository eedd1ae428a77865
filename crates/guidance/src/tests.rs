use super::*;
use world::planner::StraightLine;
use world::{ObstacleSpec, Outcome, Scenario, SimConfig, Simulator, Trace};

/// A wall with a gap at its right end, across the way from start to target.
fn walled() -> Scenario {
    let wall = (0..30).map(|k| ObstacleSpec::fixed(0.2 + 0.12 * Real::from(k), 2.5, 0.1)).collect();
    let mut s = Scenario::report("wall with a gap", wall);
    s.robot.position = [1.0, 0.5];
    s.target.position = [1.0, 4.5];
    // Slow enough for the straight-line planner, which never brakes, to take the corners.
    s.robot.v_max = 0.5;
    s.max_steps = 2000;
    s
}

/// A short look-ahead and a wide berth: the straight-line planner cuts every corner towards
/// its carrot and avoids nothing itself.
const CAUTIOUS: GuidanceConfig = GuidanceConfig {
    resolution: 0.1,
    clearance: 0.2,
    look_ahead: 0.3,
    stray_distance: 0.5,
    replan_period: 1.0,
    margin: 1.0,
    max_expansions: 250_000,
    remember: false,
    unknown_margin: 5.0,
};

/// Runs `planner` guided and records the guidance after every step.
/// Every path planned in an episode, with the grid it was planned on.
type Plans = Vec<(Vec<Vec2>, Grid)>;

fn follow(scenario: &Scenario, config: GuidanceConfig) -> (Outcome, Vec<Real>, Plans) {
    let mut g = Guided::new(StraightLine, config);
    let mut sim = Simulator::new(scenario, &mut g, SimConfig::default());
    let mut progress = vec![g.progress()];
    let mut plans = vec![(g.path().points.clone(), g.grid().clone())];
    while sim.finished().is_none() {
        let before = g.replans().planned;
        sim.step(&mut g);
        if g.replans().planned != before {
            plans.push((g.path().points.clone(), g.grid().clone()));
            progress.clear();
        }
        progress.push(g.progress());
    }
    (sim.finished().unwrap(), progress, plans)
}

#[test]
fn the_path_avoids_the_inflated_grid_and_the_robot_gets_through_the_gap() {
    let s = walled();
    let (outcome, _, plans) = follow(&s, CAUTIOUS);
    assert_eq!(outcome, Outcome::Reached);
    for (points, grid) in &plans {
        assert!(points.len() >= 3, "goes round the wall: {points:?}");
        // Between the first and the last hop every segment lies in free cells.
        for w in points[1..points.len() - 1].windows(2) {
            assert!(grid.line_is_free(w[0], w[1]), "{w:?}");
        }
        // Round one of the wall's ends (x = 0.1 and 3.78).
        assert!(points.iter().any(|p| (p.x < 0.1 || p.x > 3.78) && (p.y - 2.5).abs() < 0.5), "{points:?}");
    }
}

#[test]
fn the_carrot_advances_monotonically() {
    let s = walled();
    let (_, progress, _) = follow(&s, CAUTIOUS);
    assert!(progress.len() > 50);
    assert!(progress.windows(2).all(|w| w[1] >= w[0]), "progress fell back");
    assert!(progress.last().unwrap() > &3.5, "{:?}", progress.last());
}

#[test]
fn among_moving_obstacles_a_clear_path_is_checked_once_a_period() {
    // An obstacle drifting far from the way: the path stays clear, so it is planned once and
    // checked once a replanning period, not at every step once the first period is over.
    let mut s = walled();
    s.obstacles.push(ObstacleSpec::moving(4.8, 0.2, 0.1, 0.0, 0.02));
    let mut g = Guided::new(StraightLine, CAUTIOUS);
    let mut sim = Simulator::new(&s, &mut g, SimConfig::default());
    while sim.finished().is_none() {
        sim.step(&mut g);
    }
    assert_eq!(sim.finished(), Some(Outcome::Reached));
    let elapsed = sim.steps() as Real * s.dt;
    let replans = g.replans();
    assert_eq!(replans.planned, 1, "{replans:?}");
    // The first check is due a period after the plan, then one every period.
    let periods = (elapsed / CAUTIOUS.replan_period).floor() as u32;
    assert!(periods >= 6, "a walk of {elapsed} s");
    assert!(replans.checked == periods || replans.checked + 1 == periods, "{replans:?} in {elapsed} s");
}

#[test]
fn a_walled_in_target_falls_back_to_the_target() {
    let mut s = walled();
    // A ring round the target: no path. The robot is given the real target and walks into
    // the ring.
    s.obstacles = (0..40)
        .map(|k| {
            let a = std::f64::consts::TAU * Real::from(k) / 40.0;
            ObstacleSpec::fixed(1.0 + 0.8 * a.cos(), 4.5 + 0.8 * a.sin(), 0.1)
        })
        .collect();
    let mut g = Guided::new(StraightLine, GuidanceConfig::default());
    let r = Simulator::run(&s, &mut g, SimConfig::default(), &mut Trace::new());
    assert_eq!(r.outcome, Outcome::Collided);
    assert!(g.replans().failed >= 1 && g.path().points.is_empty());
}

#[test]
fn bad_constants_name_their_field() {
    let c = GuidanceConfig { look_ahead: 0.0, ..GuidanceConfig::default() };
    assert_eq!(c.validate().unwrap_err().field, "look_ahead");
    let c = GuidanceConfig { resolution: 5.0, ..GuidanceConfig::default() };
    assert_eq!(c.validate().unwrap_err().field, "resolution");
}
