//! Behaviours of report chapter 7, measured on both profiles.

use apf_wilschut::{Profile, Wilschut, WilschutConfig};
use world::{ObstacleSpec, Outcome, Scenario, SimConfig, Simulator, Trace, Vec2};

fn cfg(profile: Profile) -> WilschutConfig {
    WilschutConfig { profile, ..WilschutConfig::default() }
}

fn run(s: &Scenario, c: WilschutConfig) -> (world::EpisodeResult, Trace) {
    let mut trace = Trace::new();
    let sim = SimConfig { completion: Wilschut::completion_rule(&c), ..SimConfig::default() };
    let r = Simulator::run(s, &mut Wilschut::new(c), sim, &mut trace);
    (r, trace)
}

/// The report's target-approach set-up (7.3): no obstacle, 10 s.
fn approach() -> Scenario {
    let mut s = Scenario::report("s7_3", vec![]);
    s.max_steps = 320;
    // Never complete: the whole approach is observed.
    s.completion_tolerance = 1e-9;
    s
}

/// How far the robot passes the target along the start-target line, m (0 if it never does).
fn overshoot(trace: &Trace) -> f64 {
    let target = Vec2::new(4.0, 4.0);
    let u = target.normalize();
    trace.records.iter().map(|r| (r.position - target).dot(&u)).fold(0.0, f64::max)
}

/// First time the robot stays within `tol` of the target for good, s.
fn settle_time(trace: &Trace, tol: f64) -> Option<f64> {
    let last_out = trace.records.iter().rposition(|r| r.distance_to_target > tol)?;
    (last_out + 1 < trace.records.len()).then(|| trace.records[last_out + 1].t)
}

#[test]
fn damping_orders_the_target_approach() {
    for profile in [Profile::AsPrinted, Profile::Corrected] {
        let s = approach();
        let mut results = Vec::new();
        for zeta in [0.0, 0.5, 1.0, 2.0] {
            let mut c = cfg(profile);
            c.alpha_v = c.alpha_v_for_damping(zeta, 1.0);
            let (_, trace) = run(&s, c);
            let tail = &trace.records[trace.records.len() - 64..];
            let tail_spread = tail.iter().map(|r| r.distance_to_target).fold(0.0, f64::max);
            results.push((zeta, overshoot(&trace), settle_time(&trace, 0.1), tail_spread));
        }
        eprintln!("{profile}: (zeta, overshoot m, settle time s, distance spread over the last 2 s m) = {results:?}");
        let [undamped, under, critical, over] = [results[0], results[1], results[2], results[3]];
        // ζ = 0 keeps oscillating: it still swings far from the target after 8 s.
        assert!(undamped.1 > 1.0 && undamped.3 > 1.0, "{profile}: undamped {undamped:?}");
        // ζ = 0.5 overshoots, then settles.
        assert!(under.1 > 0.05, "{profile}: under-damped {under:?}");
        assert!(under.2.is_some());
        // ζ = 1 and ζ = 2 do not overshoot: they pass the target by no more than the few
        // centimetres of the bang-bang tracker's chatter around it, a twentieth of ζ = 0.5.
        assert!(critical.1 < 0.05 && over.1 < 0.05, "{profile}: {critical:?} {over:?}");
        assert!(critical.1 < under.1 / 20.0, "{profile}: {critical:?} {under:?}");
        // ζ = 2 is slower than ζ = 1.
        assert!(over.2.unwrap() > critical.2.unwrap(), "{profile}: {critical:?} {over:?}");
    }
}

#[test]
fn the_landing_limit_stops_the_robot_at_the_target() {
    for profile in [Profile::AsPrinted, Profile::Corrected] {
        let s = approach();
        let mut c = cfg(profile);
        c.alpha_v = 0.0;
        c.landing_limit = true;
        let (_, trace) = run(&s, c.clone());
        let last = trace.records.last().unwrap();
        let tail = &trace.records[trace.records.len() - 64..];
        let worst = tail.iter().map(|r| r.distance_to_target).fold(0.0, f64::max);
        let fastest = tail.iter().map(|r| r.velocity.norm()).fold(0.0, f64::max);
        eprintln!("{profile}: landing limit, last 2 s: distance <= {worst:.4} m, speed <= {fastest:.4} m/s");
        assert!(worst < 0.05, "{profile}: {worst}");
        assert!(fastest < 0.5, "{profile}: {fastest}");
        assert!(last.distance_to_target < 0.05);
        // Without it, undamped, the robot is still swinging through the target at speed.
        c.landing_limit = false;
        let (_, trace) = run(&s, c);
        let tail = &trace.records[trace.records.len() - 64..];
        assert!(tail.iter().map(|r| r.velocity.norm()).fold(0.0, f64::max) > 3.0);
    }
}

fn hessian_scenario() -> Scenario {
    Scenario::report(
        "hessian_test",
        vec![
            ObstacleSpec::fixed(1.0, 2.5, 0.5),
            ObstacleSpec::fixed(2.2, 1.2, 0.5),
            ObstacleSpec::fixed(3.0, 2.7, 0.5),
            ObstacleSpec::fixed(1.8, 4.1, 0.5),
        ],
    )
}

#[test]
fn the_hessian_makes_the_robot_slower() {
    // Report 7.4: about 140 steps with the Hessian against about 100 without.
    let s = hessian_scenario();
    let cfg_p = WilschutConfig::as_printed();
    let (without, _) = run(&s, cfg_p.clone());
    let (with, _) = run(&s, WilschutConfig { hessian: true, ..cfg_p });
    eprintln!("as printed: {} steps without the Hessian, {} with ({:?})", without.steps, with.steps, with.outcome);
    assert_eq!(without.outcome, Outcome::Reached);
    assert_eq!(with.outcome, Outcome::Reached);
    assert_eq!(without.steps, 96);
    assert!(with.steps > without.steps + 30, "{} vs {}", with.steps, without.steps);

    // The corrected profile with the true Hessian: slower still, and it fails.
    let (c_without, _) = run(&s, WilschutConfig::corrected());
    let (c_with, _) = run(&s, WilschutConfig { hessian: true, ..WilschutConfig::corrected() });
    eprintln!(
        "corrected: {:?} in {} steps without, {:?} in {} steps with",
        c_without.outcome, c_without.steps, c_with.outcome, c_with.steps
    );
    assert_eq!(c_without.outcome, Outcome::Reached);
    assert_ne!(c_with.outcome, Outcome::Reached);
}

/// The moving obstacles of report section 7.6, at `v_max` = 4 m/s.
fn moving(name: &str, x: f64, y: f64, vx: f64, vy: f64) -> Scenario {
    Scenario::report(name, vec![ObstacleSpec::moving(x, y, vx, vy, 0.5)])
}

#[test]
fn dynamic_obstacles_of_7_6_are_avoided() {
    let s = 8f64.sqrt();
    let cases = [
        moving("head-on", 7.1, 7.0, -s, -s),
        moving("right-to-left", 6.5, 1.5, -4.0, 0.0),
        moving("lower-right-to-upper-left", 6.5, -1.5, -s, s),
        moving("bottom-to-top", 3.0, -2.5, 0.0, 4.0),
    ];
    for profile in [Profile::AsPrinted, Profile::Corrected] {
        for sc in &cases {
            let (r, _) = run(sc, cfg(profile));
            eprintln!(
                "{profile} {}: {:?} in {} steps, clearance {:.3}",
                sc.name,
                r.outcome,
                r.steps,
                r.min_clearance.unwrap()
            );
            assert_eq!(r.outcome, Outcome::Reached, "{profile} {}", sc.name);
            assert!(r.min_clearance.unwrap() > 0.0);
        }
    }
}

fn pocket() -> Scenario {
    Scenario::report(
        "ch8_2_2",
        vec![
            ObstacleSpec::fixed(1.5, 2.4, 0.5),
            ObstacleSpec::fixed(2.4, 1.5, 0.5),
            ObstacleSpec::fixed(2.3, 2.3, 0.5),
        ],
    )
}

#[test]
fn the_three_obstacle_pocket_of_8_2_2() {
    let s = pocket();
    let printed = |base: f64| WilschutConfig {
        escape: apf_wilschut::EscapeConfig { weight_base: base, ..Default::default() },
        ..WilschutConfig::as_printed().chapter8()
    };
    // As printed: the printed base 100 escapes; 20 stays trapped (golden: 2.93 m from the target).
    let (r, _) = run(&s, printed(100.0));
    assert_eq!((r.outcome, r.steps), (Outcome::Reached, 90));
    let (r, _) = run(&s, printed(20.0));
    assert_eq!(r.outcome, Outcome::TimedOut);
    assert!(r.final_distance > 2.5);

    // Corrected, with the printed weight and no hold: trapped.
    let mut c = WilschutConfig::corrected().chapter8();
    c.escape.weight = apf_wilschut::EscapeWeight::Printed;
    c.escape.hold_time = 0.0;
    let (r, _) = run(&s, c);
    assert_eq!(r.outcome, Outcome::TimedOut, "corrected with the printed escape weight");
    assert!(r.final_distance > 2.5);
    // Without any escape force: trapped.
    let mut c = WilschutConfig::corrected().chapter8();
    c.escape.enabled = false;
    let (r, _) = run(&s, c);
    assert_eq!(r.outcome, Outcome::TimedOut);
    // The corrected design frees the robot, quickly.
    let (r, _) = run(&s, WilschutConfig::corrected().chapter8());
    assert_eq!(r.outcome, Outcome::Reached);
    assert!(r.steps < 120, "{} steps", r.steps);
}

#[test]
fn an_exact_equilibrium_gives_a_finite_command() {
    use world::{Field, Observation, Planner, RobotParams, RobotState, TargetState};
    let limits = RobotParams::report();
    let field = Field::REPORT;
    let obs = Observation {
        step: 3,
        time: 0.1,
        dt: 1.0 / 32.0,
        robot: RobotState { position: Vec2::new(4.0, 4.0), velocity: Vec2::zeros(), ..RobotState::default() },
        limits: &limits,
        target: TargetState { position: Vec2::new(4.0, 4.0), velocity: Vec2::zeros() },
        obstacles: &[],
        field: Some(&field),
        path: &[],
    };
    for profile in [Profile::AsPrinted, Profile::Corrected] {
        let mut w = Wilschut::new(cfg(profile));
        w.reset(&obs);
        let c = w.command(&obs);
        assert!(c.tau.x.is_finite() && c.tau.y.is_finite(), "{profile}: {:?}", c.tau);
    }
}

#[test]
fn adaptive_weights_leave_a_free_approach_alone() {
    // No obstacle: the robot closes on the target as fast as it can, and on the final
    // approach it slows down by design; neither is a stall, so the trace is unchanged.
    let mut s = Scenario::report("free", vec![]);
    s.max_steps = 320;
    let mut c = WilschutConfig::corrected();
    let (r0, t0) = run(&s, c.clone());
    c.adaptive = Some(apf_wilschut::Adaptive::default());
    let (r1, t1) = run(&s, c);
    assert_eq!(r0.outcome, Outcome::Reached);
    assert_eq!((r1.outcome, r1.steps), (r0.outcome, r0.steps));
    assert_eq!(t0.records, t1.records);
}

#[test]
fn adaptive_weights_grow_while_stalled_up_to_their_cap() {
    use world::{Field, Observation, Planner, RobotParams, RobotState, TargetState};
    let limits = RobotParams::report();
    let field = Field::REPORT;
    let mut c = WilschutConfig::corrected();
    c.adaptive = Some(apf_wilschut::Adaptive::default());
    let dt = 1.0 / 32.0;
    let obs = |step: u64| Observation {
        step,
        time: step as f64 * dt,
        dt,
        // Held still, 4 m from the target: a stall.
        robot: RobotState { position: Vec2::new(0.0, 0.0), velocity: Vec2::zeros(), ..RobotState::default() },
        limits: &limits,
        target: TargetState { position: Vec2::new(4.0, 0.0), velocity: Vec2::zeros() },
        obstacles: &[],
        field: Some(&field),
        path: &[],
    };
    let mut w = Wilschut::new(c.clone());
    w.reset(&obs(0));
    let mut scales = Vec::new();
    for step in 0..400 {
        w.command(&obs(step));
        scales.push(w.diagnostics().attraction_scale);
    }
    // Until the window (2 s = 64 steps) has filled there is nothing to judge by.
    assert!(scales[..64].iter().all(|&s| s == 1.0));
    // Then e^(0.5/s · t) from there, to the cap of 4 (reached 2.77 s later).
    let after_one_second = scales[64 + 31];
    assert!((after_one_second - 0.5f64.exp()).abs() < 1e-9, "{after_one_second}");
    assert!(scales.windows(2).all(|p| p[1] >= p[0]));
    assert_eq!(*scales.last().unwrap(), c.adaptive.unwrap().max);
    // With the robot at rest the attraction is α_p·m·ρ_t^(m-1) along the line: 4× the
    // configured one at the cap.
    let plain = {
        let mut p = Wilschut::new(WilschutConfig::corrected());
        p.reset(&obs(0));
        p.command(&obs(0));
        p.diagnostics().attractive
    };
    assert!((w.diagnostics().attractive - plain * 4.0).norm() < 1e-9 * plain.norm());
}
