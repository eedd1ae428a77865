//! The controller: its motion model against the simulator's drive, its softmax and limits,
//! its critics' signs, and what it does in the world (arrives; avoids a crossing cylinder
//! that DWA runs into; repeats itself).

use mppi::{Batch, Clearance, CostTable, Critics, LocalPath, Mppi, MppiConfig, Optimizer, Scene, Scratch, State};
use proptest::prelude::*;
use world::{
    DiffDrive, Drive, Observation, ObstacleSpec, ObstacleState, Outcome, Real, RobotParams, RobotState, Scenario,
    SimConfig, Simulator, TargetState, Trace, Twist, Vec2, VelocityControl, VelocityPlanner,
};

fn jackal() -> RobotParams {
    let mut p = RobotParams::report();
    p.radius = 0.27;
    p.v_max = 0.5;
    p.a_max = 2.0;
    p.tau0 = 2.0;
    p.drive = Drive::Differential(DiffDrive { reverse: false, ..DiffDrive::default() });
    p
}

fn observation<'a>(limits: &'a RobotParams, obstacles: &'a [ObstacleState], robot: RobotState) -> Observation<'a> {
    Observation {
        step: 0,
        time: 0.0,
        dt: 0.05,
        robot,
        limits,
        target: TargetState { position: Vec2::new(0.0, 6.0), velocity: Vec2::zeros() },
        obstacles,
        field: None,
        path: &[],
    }
}

/// The Jackal at (1, 2) heading 0.3 rad, at rest, and an optimizer sized for `config` with
/// the motion model's limits for it.
fn jackal_optimizer(config: &MppiConfig) -> (RobotState, Optimizer, mppi::Limits) {
    let limits = jackal();
    let robot = RobotState { position: Vec2::new(1.0, 2.0), velocity: Vec2::zeros(), heading: 0.3, yaw_rate: 0.0 };
    let l = Mppi::new(*config).limits(&observation(&limits, &[], robot));
    let mut opt = Optimizer::default();
    opt.reset(config, false, l);
    (robot, opt, l)
}

#[test]
fn the_unicycle_rollout_follows_the_simulators_drive() {
    // One sample, no noise: the rollout of a sequence is the model's own.
    let config = MppiConfig { batch_size: 1, vx_std: 0.0, wz_std: 0.0, sgf_order: 0, ..MppiConfig::default() };
    let Drive::Differential(d) = jackal().drive else { unreachable!() };
    let (robot, mut opt, l) = jackal_optimizer(&config);
    // A sequence that asks more than the accelerations allow, then turns.
    for k in 0..config.time_steps {
        opt.sequence[0][k] = if k < 20 { 0.5 } else { 0.2 };
        opt.sequence[2][k] = if k < 30 { 1.5 } else { -1.0 };
    }
    let state = State { position: robot.position, yaw: robot.heading, speed: [0.0; 3] };
    // Not shifting: the first control is limited from the current speed, as the rest are.
    opt.roll_out(&config, &state, config.model_dt, false);
    let dt = config.model_dt;
    let (mut p, mut h, mut current) = (robot.position, robot.heading, Twist::default());
    let b = &opt.batch;
    for k in 0..config.time_steps {
        // Nav2's model: velocity k is the sequence's k−1 within a step of velocity k−1, the
        // same rate limits as the world's drive; the world then moves on an exact arc.
        if k > 0 {
            let wanted = Twist { v: opt.sequence[0][k - 1], omega: opt.sequence[2][k - 1] };
            current =
                world::drive::limit(current, wanted, &DiffDrive { alpha_max: l.az_max, ..d }, l.vx_max, l.ax_max, dt);
        }
        assert!((b.v[0][k] - current.v).abs() < 1e-12, "v at {k}: {} against {}", b.v[0][k], current.v);
        assert!((b.v[2][k] - current.omega).abs() < 1e-12, "ω at {k}");
        (p, h) = world::drive::integrate(p, h, current, dt);
        // Nav2 integrates along the heading each step began with: within 4 cm of the arcs
        // over the whole 2.8 s.
        let err = (Vec2::new(b.x[k], b.y[k]) - p).norm();
        assert!(err < 0.04, "point {k}: {err} m from the drive's arc");
        assert!((b.yaw[k] - h).abs() < 1e-9);
    }
}

#[test]
fn every_sample_of_a_noised_batch_integrates_its_own_velocities() {
    // 13 samples: whole blocks of the rollout's lanes and a remainder; each sample's points
    // must follow its own velocities, within the model's limits, whatever block it is in.
    let config = MppiConfig { batch_size: 13, ..MppiConfig::default() };
    let (robot, mut opt, l) = jackal_optimizer(&config);
    opt.sequence[0].fill(0.3);
    opt.sequence[2].fill(0.4);
    let state = State { position: robot.position, yaw: robot.heading, speed: [0.2, 0.0, 0.1] };
    opt.roll_out(&config, &state, config.model_dt, false);
    let (b, dt) = (&opt.batch, config.model_dt);
    let mut distinct = std::collections::BTreeSet::new();
    for r in 0..b.rows {
        let (mut p, mut h) = (state.position, state.yaw);
        for k in 0..b.cols {
            let i = b.at(r, k);
            let (v, w) = (b.v[0][i], b.v[2][i]);
            if k == 0 {
                assert_eq!((v, w), (state.speed[0], state.speed[2]), "sample {r} starts at the current speed");
            } else {
                let before = b.at(r, k - 1);
                assert!((v - b.v[0][before]).abs() <= l.ax_max * dt + 1e-12, "sample {r}, step {k}: Δv");
                assert!((w - b.v[2][before]).abs() <= l.az_max * dt + 1e-12, "sample {r}, step {k}: Δω");
            }
            p += Vec2::new(h.cos(), h.sin()) * v * dt;
            h += w * dt;
            assert!((Vec2::new(b.x[i], b.y[i]) - p).norm() < 1e-9, "sample {r}, point {k}");
            assert!((b.yaw[i] - h).abs() < 1e-9, "sample {r}, heading {k}");
        }
        distinct.insert(b.x[b.at(r, b.cols - 1)].to_bits());
    }
    assert_eq!(distinct.len(), b.rows, "the noise differs from sample to sample");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn softmax_weights_sum_to_one(costs in proptest::collection::vec(-1e6f64..1e6, 1..200), t in 0.01f64..10.0) {
        let mut w = vec![0.0; costs.len()];
        mppi::softmax(&costs, t, &mut w);
        prop_assert!((w.iter().sum::<Real>() - 1.0).abs() < 1e-9);
        prop_assert!(w.iter().all(|x| (0.0..=1.0).contains(x)));
        let best = costs.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).unwrap().0;
        prop_assert!(w.iter().all(|x| *x <= w[best] + 1e-15), "the cheapest weighs most");
    }

    #[test]
    fn a_command_keeps_within_the_limits(
        v in 0.0f64..0.5, w in -1.5f64..1.5, seed in 0u64..1000, ox in -1.0f64..1.0, oy in 0.5f64..3.0,
    ) {
        let limits = jackal();
        let obstacles = [ObstacleState { position: Vec2::new(ox, oy), velocity: Vec2::zeros(), radius: 0.3 }];
        let robot = RobotState {
            position: Vec2::zeros(), velocity: Vec2::new(0.0, v), heading: std::f64::consts::FRAC_PI_2, yaw_rate: w,
        };
        let obs = observation(&limits, &obstacles, robot);
        let mut planner = Mppi::new(MppiConfig { batch_size: 300, seed, ..MppiConfig::default() });
        planner.reset(&obs);
        let l = planner.limits(&obs);
        let c = planner.velocity(&obs);
        let t = c.twist.expect("the Jackal is commanded a twist");
        prop_assert!(t.v >= l.vx_min - 1e-12 && t.v <= l.vx_max + 1e-12, "v {}", t.v);
        prop_assert!(t.omega.abs() <= l.wz_max + 1e-12, "ω {}", t.omega);
        // Within two periods' acceleration of the measured speed: Nav2 predicts the speed one
        // period on towards the last command, and the shifted sequence's second control (the
        // one sent) is one model step from its first, that prediction.
        prop_assert!((t.v - v).abs() <= 2.0 * l.ax_max * obs.dt + 1e-9, "Δv {}", t.v - v);
        prop_assert!((t.omega - w).abs() <= 2.0 * l.az_max * obs.dt + 1e-9, "Δω {}", t.omega - w);
    }
}

/// A batch of two straight samples from the origin, heading along x, at `speeds`.
fn two_samples(speeds: [Real; 2], steps: usize) -> Batch {
    let mut b = Batch { rows: 2, cols: steps, ..Batch::default() };
    for a in b.v.iter_mut().chain([&mut b.x, &mut b.y, &mut b.yaw]) {
        a.resize(2 * steps, 0.0);
    }
    b.costs.resize(2, 0.0);
    b.length.resize(2, 0.0);
    for (r, s) in speeds.iter().enumerate() {
        for k in 0..steps {
            let i = b.at(r, k);
            b.v[0][i] = *s;
            b.x[i] = s * 0.05 * (k + 1) as Real;
        }
    }
    b
}

fn scene<'a>(clearance: &'a Clearance, costs: &'a CostTable, path: &'a LocalPath, goal: Vec2) -> Scene<'a> {
    Scene {
        state: State::default(),
        holonomic: false,
        limits: mppi::Limits {
            vx_min: 0.0,
            vx_max: 0.5,
            vy_max: 0.0,
            wz_max: 1.9,
            ax_max: 2.0,
            ax_min: -2.0,
            az_max: 3.5,
        },
        model_dt: 0.05,
        robot_radius: 0.27,
        clearance,
        costs,
        movers: &[],
        mover_steps: 0,
        mover_growth: 0.0,
        later_collisions_cheaper: false,
        path,
        goal,
    }
}

#[test]
fn nearer_the_goal_scores_better_and_nearer_an_obstacle_worse() {
    let steps = 20;
    let batch = two_samples([0.2, 0.45], steps);
    let mut path = LocalPath::default();
    path.reserve(2.0, 0.05);
    // The goal 1 m ahead: within the goal critic's 1.4 m.
    path.build(Vec2::zeros(), &[Vec2::zeros(), Vec2::new(1.0, 0.0)], 0.05, 2.0);
    let mut table = CostTable::default();
    table.build(0.27, 0.7, 3.0);
    let mut clearance = Clearance::default();
    clearance.reserve(3.0, 0.05);
    clearance.stamp(Vec2::zeros(), &[], 0.7, &table, |_| true);
    path.mark(|_| true);
    let only = |name: &str| {
        let mut c = Critics::default();
        c.constraint.enabled = name == "constraint";
        c.cost.enabled = name == "cost";
        c.goal.enabled = name == "goal";
        c.goal_angle.enabled = false;
        c.path_align.enabled = false;
        c.path_follow.enabled = false;
        c.path_angle.enabled = false;
        c.prefer_forward.enabled = false;
        c
    };
    let mut scratch = Scratch::default();
    scratch.reserve(2);
    let mut costs = vec![0.0; 2];
    mppi::score(
        &only("goal"),
        &scene(&clearance, &table, &path, Vec2::new(1.0, 0.0)),
        &batch,
        &mut scratch,
        &mut costs,
    );
    assert!(costs[1] < costs[0], "the faster sample ends nearer the goal: {costs:?}");
    // An obstacle just off the faster sample's far end.
    let obstacle = [ObstacleState { position: Vec2::new(0.55, 0.45), velocity: Vec2::zeros(), radius: 0.1 }];
    clearance.stamp(Vec2::zeros(), &obstacle, 0.7, &table, |_| true);
    mppi::score(
        &only("cost"),
        &scene(&clearance, &table, &path, Vec2::new(1.0, 0.0)),
        &batch,
        &mut scratch,
        &mut costs,
    );
    assert!(costs[1] > costs[0] && costs[0] >= 0.0, "the sample nearer the obstacle pays more: {costs:?}");
}

#[test]
fn the_report_robot_arrives_among_obstacles_and_repeats_itself() {
    let scenario = Scenario::report(
        "three",
        vec![
            ObstacleSpec::fixed(1.3, 1.2, 0.35),
            ObstacleSpec::fixed(2.6, 2.9, 0.4),
            ObstacleSpec::fixed(3.2, 1.6, 0.3),
        ],
    );
    let run = || {
        let mut planner = VelocityControl::new(Mppi::new(MppiConfig { batch_size: 500, ..MppiConfig::default() }));
        let mut trace = Trace::new();
        let r = Simulator::run(&scenario, &mut planner, SimConfig::default(), &mut trace);
        (r, trace)
    };
    let (a, ta) = run();
    let (_, tb) = run();
    assert_eq!(a.outcome, Outcome::Reached, "{a:?}");
    assert!(a.min_clearance.unwrap() > 0.0);
    assert_eq!(ta, tb, "the same seed, the same episode");
}

#[test]
fn the_jackal_passes_a_crossing_cylinder_that_dwa_runs_into() {
    // A cylinder crossing the Jackal's way from the right at 0.6 m/s, timed to meet it.
    let mut s = Scenario::report("crossing", vec![ObstacleSpec::moving(3.2, 2.5, -0.6, 0.0, 0.3)]);
    s.field = world::Field { left: -1.0, bottom: -1.0, right: 6.0, top: 8.0 };
    s.robot.position = [0.0, 0.0];
    s.target.position = [0.0, 6.0];
    s.robot.radius = 0.27;
    s.robot.v_max = 0.5;
    s.robot.a_max = 2.0;
    s.robot.tau0 = Some(2.0);
    s.robot.drive = Drive::Differential(DiffDrive { reverse: false, ..DiffDrive::default() });
    s.dt = 1.0 / 32.0;
    s.max_steps = 3200;
    s.completion_tolerance = 0.3;
    s.validate().unwrap();
    let mut mppi = VelocityControl::new(Mppi::new(MppiConfig::default()));
    let m = Simulator::run(&s, &mut mppi, SimConfig::default(), &mut Trace::new());
    let mut dwa = VelocityControl::new(dwa::Dwa::new(dwa::DwaConfig::default()));
    let d = Simulator::run(&s, &mut dwa, SimConfig::default(), &mut Trace::new());
    assert_eq!(m.outcome, Outcome::Reached, "MPPI: {m:?}");
    assert_eq!(d.outcome, Outcome::Collided, "DWA: {d:?}");
}

#[test]
fn a_mover_is_seen_within_its_horizon_grown_and_a_later_collision_costs_less() {
    let steps = 56;
    // Two samples straight along x at 0.2 and 0.45 m/s; a cylinder coming head-on at 0.5 m/s
    // meets the slower at 0.9 s, the faster at 0.66 s.
    let batch = two_samples([0.2, 0.45], steps);
    let mut path = LocalPath::default();
    path.reserve(2.0, 0.05);
    path.build(Vec2::zeros(), &[Vec2::zeros(), Vec2::new(3.0, 0.0)], 0.05, 2.0);
    path.mark(|_| true);
    let mut table = CostTable::default();
    table.build(0.27, 0.7, 3.0);
    let mut clearance = Clearance::default();
    clearance.reserve(3.0, 0.05);
    clearance.stamp(Vec2::zeros(), &[], 0.7, &table, |_| true);
    let mut critics = Critics::default();
    for enabled in [
        &mut critics.constraint.enabled,
        &mut critics.goal.enabled,
        &mut critics.goal_angle.enabled,
        &mut critics.path_align.enabled,
        &mut critics.path_follow.enabled,
        &mut critics.path_angle.enabled,
        &mut critics.prefer_forward.enabled,
    ] {
        *enabled = false;
    }
    let mut scratch = Scratch::default();
    scratch.reserve(2);
    let head_on = [ObstacleState { position: Vec2::new(1.0, 0.0), velocity: Vec2::new(-0.5, 0.0), radius: 0.1 }];
    let score = |movers: &[ObstacleState], steps_seen: usize, growth: Real, later: bool, scratch: &mut Scratch| {
        let mut s = scene(&clearance, &table, &path, Vec2::new(3.0, 0.0));
        s.movers = movers;
        s.mover_steps = steps_seen;
        s.mover_growth = growth;
        s.later_collisions_cheaper = later;
        let mut costs = vec![0.0; 2];
        let all_collide = mppi::score(&critics, &s, &batch, scratch, &mut costs);
        (costs, all_collide)
    };
    let (flat, all) = score(&head_on, steps, 0.0, false, &mut scratch);
    assert!(all && flat[0] == flat[1], "Nav2's collision costs the same however late: {flat:?}");
    let (later, all) = score(&head_on, steps, 0.0, true, &mut scratch);
    assert!(all && later[0] < later[1], "the sample that collides later costs less: {later:?}");
    assert!(later[1] > flat[1] && later[0] > flat[0], "and still more than Nav2's collision: {later:?}");
    // Seen for the first 0.5 s alone, the cylinder is still 0.38 m off the faster sample.
    let (short, all) = score(&head_on, 10, 0.0, false, &mut scratch);
    assert!(!all && short.iter().all(|c| *c < flat[0] / 1e3), "beyond the horizon no collision: {short:?}");
    // A cylinder passing 0.45 m to the side clears the discs by 8 cm, unless it grows.
    let beside = [ObstacleState { position: Vec2::new(1.5, 0.45), velocity: Vec2::new(-0.5, 0.0), radius: 0.1 }];
    assert!(!score(&beside, steps, 0.0, false, &mut scratch).1, "it passes beside");
    assert!(score(&beside, steps, 0.2, false, &mut scratch).1, "grown 0.2 m/s it meets both");
}

#[test]
fn the_horizon_of_the_moving_critic_counts_whole_steps() {
    let mut m = mppi::Moving::default();
    assert_eq!(m.steps_seen(56, 0.05), 56, "no horizon: every point");
    m.horizon = Some(1.5);
    assert_eq!(m.steps_seen(56, 0.05), 30);
    m.horizon = Some(1.0 / 32.0);
    assert_eq!(m.steps_seen(56, 0.05), 0);
    m.horizon = Some(10.0);
    assert_eq!(m.steps_seen(56, 0.05), 56);
}

#[test]
fn held_samples_keep_one_draw_over_the_horizon_and_leave_the_rest_as_nav2_draws_them() {
    // The holonomic robot with accelerations too large to bind: each velocity is the
    // sequence's (zero) plus the noise, exactly.
    let limits =
        mppi::Limits { vx_min: -5.0, vx_max: 5.0, vy_max: 5.0, wz_max: 1.9, ax_max: 1e6, ax_min: -1e6, az_max: 3.5 };
    let rollout = |share: Real| {
        let config = MppiConfig { batch_size: 10, held_noise_share: share, sgf_order: 0, ..MppiConfig::default() };
        let mut opt = Optimizer::default();
        opt.reset(&config, true, limits);
        opt.roll_out(&config, &State::default(), config.model_dt, false);
        opt.batch
    };
    let (nav2, held) = (rollout(0.0), rollout(0.3));
    for r in 0..10 {
        let steps: Vec<Real> = (1..nav2.cols).map(|k| held.v[0][held.at(r, k)]).collect();
        let constant = steps.iter().all(|v| *v == steps[0]);
        assert_eq!(constant, r >= 7, "sample {r}: held exactly when among the last three");
        if r < 7 {
            for k in 0..nav2.cols {
                let i = nav2.at(r, k);
                assert_eq!((held.v[0][i], held.v[1][i]), (nav2.v[0][i], nav2.v[1][i]), "sample {r}, step {k}");
            }
        }
    }
}
