use proptest::prelude::*;
use world::planner::StraightLine;
use world::{ObstacleSpec, Outcome, Scenario, SimConfig, Simulator, Trace};

use super::*;

/// A field of moving and static obstacles between the report's start and target.
fn field(seed: u64, count: usize) -> Scenario {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(1);
    let mut rnd = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut obstacles = Vec::new();
    while obstacles.len() < count {
        let (x, y, r) = (0.5 + 4.0 * rnd(), 0.5 + 4.0 * rnd(), 0.2 + 0.4 * rnd());
        // Not on the start or the target.
        if x.hypot(y) < r + 1.0 || (x - 4.0).hypot(y - 4.0) < r + 0.3 {
            continue;
        }
        let speed = if rnd() < 0.5 { 0.0 } else { 2.0 * rnd() };
        let angle = std::f64::consts::TAU * rnd();
        obstacles.push(ObstacleSpec::moving(x, y, speed * angle.cos(), speed * angle.sin(), r));
    }
    let mut s = Scenario::report(&format!("field {seed}"), obstacles);
    s.max_steps = 400;
    s
}

fn run(s: &Scenario, planted: bool) -> (Outcome, u32, bool) {
    run_with(s, planted, SafetyConfig::default())
}

fn run_with(s: &Scenario, planted: bool, config: SafetyConfig) -> (Outcome, u32, bool) {
    let mut p = Safe::new(StraightLine, config);
    if planted {
        p.plant_sign_defect();
    }
    let mut trace = Trace::new();
    let r = Simulator::run(s, &mut p, SimConfig::default(), &mut trace);
    let infeasible = trace.records.iter().filter(|x| x.flags.contains(CommandFlags::SAFETY_INFEASIBLE)).count() as u32;
    let active = trace.records.iter().any(|x| x.flags.contains(CommandFlags::SAFETY_ACTIVE));
    (r.outcome, infeasible, active)
}

/// The defect the filter must never have: a collision in an episode whose every step was
/// feasible.
fn collides_with_every_step_feasible(s: &Scenario, planted: bool, config: SafetyConfig) -> bool {
    let (outcome, infeasible, _) = run_with(s, planted, config);
    outcome == Outcome::Collided && infeasible == 0
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// With the filter on and every step feasible, the straight-line planner (which aims at
    /// the target through everything) never touches an obstacle: the simulator's swept check
    /// is the judge.
    #[test]
    fn feasible_at_every_step_means_no_collision(seed in 0u64..1_000_000, count in 1usize..10, continuous in any::<bool>()) {
        let s = field(seed, count);
        let condition = if continuous { Condition::Continuous } else { Condition::OneStep };
        let config = SafetyConfig { condition, ..SafetyConfig::default() };
        prop_assert!(!collides_with_every_step_feasible(&s, false, config), "collided with every step feasible: {} ({condition:?})", s.name);
    }

    /// The same for the collision-cone and mixed barriers.
    #[test]
    fn feasible_at_every_step_means_no_collision_with_the_cone(seed in 0u64..1_000_000, count in 1usize..10, mixed in any::<bool>()) {
        let s = field(seed, count);
        let barrier = if mixed { BarrierKind::Mixed } else { BarrierKind::CollisionCone };
        let config = SafetyConfig { barrier, ..SafetyConfig::default() };
        prop_assert!(!collides_with_every_step_feasible(&s, false, config), "collided with every step feasible: {} ({barrier:?})", s.name);
    }
}

#[test]
fn the_planted_sign_defect_is_caught() {
    // The same property with the barrier's sign flipped: it must fail somewhere, under
    // either condition and with the cone.
    let configs = [
        SafetyConfig { condition: Condition::OneStep, ..SafetyConfig::default() },
        SafetyConfig { condition: Condition::Continuous, ..SafetyConfig::default() },
        SafetyConfig { barrier: BarrierKind::CollisionCone, ..SafetyConfig::default() },
    ];
    for config in configs {
        let broken = (0..200u64).any(|seed| collides_with_every_step_feasible(&field(seed, 6), true, config));
        assert!(
            broken,
            "a flipped barrier went unnoticed over 200 fields ({:?}, {:?})",
            config.condition, config.barrier
        );
    }
}

#[test]
fn the_continuous_condition_with_the_one_step_margin_is_what_the_one_step_condition_prevents() {
    // The condition at the instant, `ḣ ≥ −γh`, lets a held push carry the robot a step past
    // the braking curve near the safety distance; the top-speed margin (0.14 to 0.19 m here)
    // hides that, the one-step condition's own margin (4.4 mm, without the cushion for
    // obstacles that turn) does not. The one-step condition needs no more.
    let tight = |condition| SafetyConfig { condition, margin: Some(0.9 * 5.0 / 1024.0), ..SafetyConfig::default() };
    let feasible_collisions = |config: SafetyConfig| {
        (0..300u64)
            .filter(|&seed| collides_with_every_step_feasible(&field(seed, 1 + (seed % 9) as usize), false, config))
            .count()
    };
    assert!(feasible_collisions(tight(Condition::Continuous)) > 0);
    assert_eq!(feasible_collisions(tight(Condition::OneStep)), 0);
}

#[test]
fn a_gap_a_few_centimetres_wider_than_the_robot_is_crossed() {
    // Two cylinders 6 cm further apart than the robot is wide, on the straight line to the
    // target: the one-step condition's 4.4 mm margin leaves the gap open, the top-speed
    // margin of the continuous condition closes it.
    let (r, gap) = (0.5, 2.0 * Scenario::report("", vec![]).robot.radius + 0.06);
    let half = r + 0.5 * gap;
    let (c, u) = (2.0, std::f64::consts::FRAC_1_SQRT_2);
    let s = Scenario::report(
        "a narrow gap",
        vec![ObstacleSpec::fixed(c - half * u, c + half * u, r), ObstacleSpec::fixed(c + half * u, c - half * u, r)],
    );
    let (outcome, infeasible, active) = run(&s, false);
    assert_eq!((outcome, infeasible), (Outcome::Reached, 0));
    assert!(active, "the filter slows the robot in the gap");
    let continuous = SafetyConfig { condition: Condition::Continuous, ..SafetyConfig::default() };
    assert_ne!(run_with(&s, false, continuous).0, Outcome::Reached);
}

#[test]
fn far_from_obstacles_the_filter_changes_nothing() {
    // An open field: the wrapped planner's trace is the plain planner's, bit for bit.
    let s = Scenario::report("open", vec![ObstacleSpec::fixed(4.5, 0.5, 0.2)]);
    let mut a = Trace::new();
    let mut b = Trace::new();
    Simulator::run(&s, &mut StraightLine, SimConfig::default(), &mut a);
    Simulator::run(&s, &mut Safe::new(StraightLine, SafetyConfig::default()), SimConfig::default(), &mut b);
    assert_eq!(a.records.len(), b.records.len());
    for (x, y) in a.records.iter().zip(&b.records) {
        assert_eq!((x.position, x.velocity), (y.position, y.velocity));
    }
}

#[test]
fn the_filter_steers_the_straight_line_planner_round_an_obstacle_in_its_way() {
    let s = Scenario::report("on the line", vec![ObstacleSpec::fixed(2.0, 2.0, 0.5)]);
    let mut trace = Trace::new();
    let plain = Simulator::run(&s, &mut StraightLine, SimConfig::default(), &mut trace);
    assert_eq!(plain.outcome, Outcome::Collided);
    let (outcome, infeasible, active) = run(&s, false);
    assert!(active);
    assert_eq!(infeasible, 0);
    assert_ne!(outcome, Outcome::Collided);
    let names: Vec<&str> =
        Safe::new(StraightLine, SafetyConfig::default()).flag_names().iter().map(|(_, n)| *n).collect();
    assert!(names.contains(&"safety-infeasible"));
}

#[test]
fn validate_names_the_field() {
    let c = SafetyConfig { gamma: 0.0, ..SafetyConfig::default() };
    assert_eq!(c.validate().unwrap_err().field, "gamma");
    let c = SafetyConfig { max_constraints: 0, ..SafetyConfig::default() };
    assert_eq!(c.validate().unwrap_err().field, "max_constraints");
    let c: SafetyConfig = serde_json::from_str(r#"{"gamma": 3, "margin": 0.1}"#).unwrap();
    assert_eq!((c.gamma, c.margin), (3.0, Some(0.1)));
    assert!(serde_json::from_str::<SafetyConfig>(r#"{"gama": 3}"#).is_err());
}

/// Records the robot radius the planner is shown.
struct Probe {
    declares: bool,
    seen: Vec<Real>,
}

impl world::PlannerInfo for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn plans_to_contact(&self) -> bool {
        self.declares
    }
}

impl Planner for Probe {
    fn reset(&mut self, initial: &Observation<'_>) {
        self.seen.push(initial.limits.radius);
    }
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        self.seen.push(obs.limits.radius);
        StraightLine.command(obs)
    }
}

fn radii_seen(declares: bool, inner_margin: InnerMargin) -> Vec<Real> {
    let mut s = field(3, 4);
    s.robot.radius = 0.1;
    s.max_steps = 5;
    let config = SafetyConfig { inner_margin, ..SafetyConfig::default() };
    let mut p = Safe::new(Probe { declares, seen: Vec::new() }, config);
    Simulator::run(&s, &mut p, SimConfig::default(), &mut Trace::new());
    p.inner().seen.clone()
}

#[test]
fn a_planner_that_plans_to_contact_sees_the_robot_grown_by_the_margin() {
    // The one-step margin: ½ (1 + 0.8) a_max dt² and a step of the fastest obstacle.
    let s = field(3, 4);
    let fastest = s.obstacles.iter().map(|o| o.initial_state().velocity.norm()).fold(0.0, Real::max);
    let dt = s.dt;
    let margin = 0.5 * 1.8 * s.robot.a_max * dt * dt + fastest * dt;
    assert!(margin > 0.01, "the field has a moving obstacle");
    for seen in [radii_seen(true, InnerMargin::AsDeclared), radii_seen(false, InnerMargin::Always)] {
        assert_eq!(seen.len(), 6, "reset and five steps");
        assert!(seen.iter().all(|r| (r - (0.1 + margin)).abs() < 1e-12), "{seen:?}, margin {margin}");
    }
    for seen in [radii_seen(false, InnerMargin::AsDeclared), radii_seen(true, InnerMargin::Never)] {
        assert!(seen.iter().all(|&r| r == 0.1), "{seen:?}");
    }
}

#[test]
fn the_filter_passes_the_declaration_on() {
    let p = Safe::new(Probe { declares: true, seen: Vec::new() }, SafetyConfig::default());
    assert!(p.plans_to_contact());
    assert!(!Safe::new(StraightLine, SafetyConfig::default()).plans_to_contact());
}
