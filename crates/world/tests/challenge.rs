//! The differential-drive robot and the lidar: exact where they claim to be, and a planner
//! never given what the lidar could not see.

use world::drive::{self, arc_min_distance, feedback_linearisation, integrate, Twist};
use world::sensing::{Lidar, LidarConfig, LidarSensing, Perception, PerceptionConfig, Representation, Scan};
use world::{
    Command, DiffDrive, Drive, Observation, ObstacleSpec, ObstacleState, Outcome, Planner, Real, Scenario, Sensing,
    SimConfig, Simulator, Trace, Vec2,
};

fn obstacle(x: Real, y: Real, r: Real) -> ObstacleState {
    ObstacleState { position: Vec2::new(x, y), velocity: Vec2::zeros(), radius: r }
}

#[test]
fn a_known_scan_of_a_known_world_equals_the_analytic_ranges() {
    // Sensor at the origin facing +x, 9 beams over 180°: -90°, -67.5°, ..., 90°.
    let config =
        LidarConfig { beams: 9, fov: std::f64::consts::PI, noise: 0.0, range_max: 10.0, ..LidarConfig::default() };
    let lidar = Lidar::new(config);
    // A circle straight ahead at 3 m, radius 0.5: the middle beam hits at 2.5 m; one on the
    // left (90°) at 2 m, radius 1: hit at 1 m; one behind, unseen; one beyond range.
    let world = [obstacle(3.0, 0.0, 0.5), obstacle(0.0, 2.0, 1.0), obstacle(-3.0, 0.0, 1.0), obstacle(0.0, -12.0, 1.0)];
    let mut scan = Scan::default();
    lidar.exact(Vec2::zeros(), 0.0, &world, &mut scan);
    assert_eq!(scan.ranges.len(), 9);
    assert!((scan.ranges[4] - 2.5).abs() < 1e-12, "{:?}", scan.ranges);
    assert!((scan.ranges[8] - 1.0).abs() < 1e-12, "{:?}", scan.ranges);
    // The beam at 67.5° meets the circle of radius 1 about (0, 2): t = b − √(b² − (|c|² − r²)).
    let a = 67.5_f64.to_radians();
    let b = 2.0 * a.sin();
    let expected = b - (b * b - 3.0).sqrt();
    assert!((scan.ranges[7] - expected).abs() < 1e-12, "{} vs {expected}", scan.ranges[7]);
    // Beams that miss everything (and the one towards the obstacle beyond range) return nothing.
    for i in [0, 1, 2, 3, 5] {
        assert!(scan.ranges[i].is_infinite(), "beam {i}: {}", scan.ranges[i]);
    }
    // Facing the other way, the circle behind is ahead at 2 m.
    lidar.exact(Vec2::zeros(), std::f64::consts::PI, &world, &mut scan);
    assert!((scan.ranges[4] - 2.0).abs() < 1e-12);
}

/// Every beam cast against every obstacle, the way a reader checks the lidar by hand.
fn brute_force_ranges(config: &LidarConfig, origin: Vec2, heading: Real, world: &[ObstacleState]) -> Vec<Real> {
    (0..config.beams)
        .map(|i| {
            let a = heading - 0.5 * config.fov + config.spacing() * Real::from(i);
            let (sa, ca) = a.sin_cos();
            let direction = Vec2::new(ca, sa);
            let nearest = world
                .iter()
                .filter_map(|o| {
                    let rel = o.position - origin;
                    let b = direction.dot(&rel);
                    let disc = b * b - (rel.norm_squared() - o.radius * o.radius);
                    (disc >= 0.0 && b > 0.0).then(|| b - disc.sqrt())
                })
                .fold(Real::INFINITY, Real::min);
            if nearest > config.range_max {
                Real::INFINITY
            } else {
                nearest
            }
        })
        .collect()
}

#[test]
fn the_beam_window_never_skips_a_beam_that_hits() {
    // Random clutter around the sensor, near and far, small and large, at every heading: the
    // windowed cast returns what casting every beam at every obstacle returns.
    let config = LidarConfig { noise: 0.0, ..LidarConfig::default() };
    let lidar = Lidar::new(config);
    let mut rng = world::rng::SplitMix64(11);
    let mut scan = Scan::default();
    let (mut hits, mut compared) = (0, 0);
    for _ in 0..40 {
        let world: Vec<ObstacleState> = (0..60)
            .map(|_| {
                let d = rng.uniform(0.3, 32.0);
                let a = rng.uniform(-3.2, 3.2);
                obstacle(d * a.cos(), d * a.sin(), rng.uniform(0.01, 0.28).min(0.9 * d))
            })
            .collect();
        let origin = Vec2::new(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
        let heading = rng.uniform(-7.0, 7.0);
        lidar.exact(origin, heading, &world, &mut scan);
        let expected = brute_force_ranges(&config, scan.origin, heading, &world);
        for (i, (got, want)) in scan.ranges.iter().zip(&expected).enumerate() {
            assert!(
                got == want || (got - want).abs() < 1e-9,
                "beam {i} at heading {heading}: windowed {got}, every obstacle {want}"
            );
            hits += usize::from(want.is_finite());
            compared += 1;
        }
    }
    assert!(hits > compared / 20, "the worlds must be hit: {hits} of {compared}");
}

#[test]
fn the_fast_arctangent_errs_by_less_than_its_margin() {
    let mut worst: Real = 0.0;
    for k in 0..200_000 {
        let a = -std::f64::consts::PI + std::f64::consts::TAU * Real::from(k) / 200_000.0;
        for r in [1e-3, 1.0, 37.0] {
            let (y, x) = (r * a.sin(), r * a.cos());
            let mut err = (world::sensing::lidar::fast_atan2(y, x) - y.atan2(x)).abs();
            err = err.min((err - std::f64::consts::TAU).abs());
            worst = worst.max(err);
        }
    }
    assert!(worst < 1.2e-5, "{worst}");
    assert_eq!(world::sensing::lidar::fast_atan2(0.0, 0.0), 0.0);
}

#[test]
fn noise_and_dropout_are_seeded_and_bounded() {
    let config = LidarConfig { noise: 0.01, dropout: 0.25, seed: 7, ..LidarConfig::default() };
    let world: Vec<ObstacleState> =
        (0..40).map(|k| obstacle(3.0 * (k as Real).cos(), 3.0 * (k as Real).sin(), 0.4)).collect();
    let (mut a, mut b) = (Lidar::new(config), Lidar::new(config));
    let (mut sa, mut sb, mut exact) = (Scan::default(), Scan::default(), Scan::default());
    a.scan(Vec2::zeros(), 0.3, &world, &mut sa);
    b.scan(Vec2::zeros(), 0.3, &world, &mut sb);
    assert_eq!(sa, sb, "the same seed gives the same scan");
    a.exact(Vec2::zeros(), 0.3, &world, &mut exact);
    let hits = exact.ranges.iter().filter(|r| r.is_finite()).count();
    let kept = sa.ranges.iter().filter(|r| r.is_finite()).count();
    let dropped = 1.0 - kept as Real / hits as Real;
    assert!((dropped - 0.25).abs() < 0.05, "dropout {dropped}");
    let errors: Vec<Real> =
        sa.ranges.iter().zip(&exact.ranges).filter(|(n, _)| n.is_finite()).map(|(n, e)| n - e).collect();
    let sd = (errors.iter().map(|e| e * e).sum::<Real>() / errors.len() as Real).sqrt();
    assert!((sd - 0.01).abs() < 0.002, "noise sd {sd}");
}

#[test]
fn the_unicycle_integrates_exactly_for_constant_v_and_omega() {
    // A quarter circle of radius 2 in π/4 s at v = 4π/4... : v = 2 m/s, ω = 1 rad/s, 100 steps
    // of π/200 s end at (2, 2) from the origin facing +x, heading π/2.
    let twist = Twist { v: 2.0, omega: 1.0 };
    let (mut p, mut h) = (Vec2::zeros(), 0.0);
    let dt = std::f64::consts::FRAC_PI_2 / 100.0;
    for _ in 0..100 {
        (p, h) = integrate(p, h, twist, dt);
    }
    assert!((p - Vec2::new(2.0, 2.0)).norm() < 1e-12, "{p:?}");
    assert!((h - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    // A straight line, and one step equal to many.
    let (q, _) = integrate(Vec2::new(1.0, 1.0), 0.5, Twist { v: 0.7, omega: 0.0 }, 3.0);
    assert!((q - (Vec2::new(1.0, 1.0) + drive::unit(0.5) * 2.1)).norm() < 1e-12);
    let (one, _) = integrate(Vec2::zeros(), 0.2, Twist { v: 1.3, omega: -0.8 }, 1.0);
    let (mut many, mut hm) = (Vec2::zeros(), 0.2);
    for _ in 0..64 {
        (many, hm) = integrate(many, hm, Twist { v: 1.3, omega: -0.8 }, 1.0 / 64.0);
    }
    assert!((one - many).norm() < 1e-12 && (hm - (0.2 - 0.8)).abs() < 1e-12);
}

#[test]
fn the_swept_distance_on_an_arc_matches_dense_sampling() {
    let mut worst: Real = 0.0;
    for k in 0..200 {
        let f = k as Real;
        let (p, h) = (Vec2::new(0.1 * f.sin(), 0.2 * f.cos()), 0.37 * f);
        let twist = Twist { v: 2.0 * (0.3 * f).sin(), omega: 4.0 * (0.7 * f).cos() };
        let c0 = Vec2::new(0.05 * (1.3 * f).cos(), 0.05 * (0.9 * f).sin()) + drive::unit(h) * 0.03;
        let vo = Vec2::new(1.5 * (0.4 * f).cos(), -1.5 * (0.6 * f).sin());
        let dt = 1.0 / 32.0;
        let got = arc_min_distance(p, h, twist, c0, vo, dt);
        let dense = (0..=20_000)
            .map(|i| {
                let t = dt * i as Real / 20_000.0;
                (c0 + vo * t - drive::along_arc(p, h, twist, t)).norm()
            })
            .fold(Real::INFINITY, Real::min);
        assert!(got <= dense + 1e-12, "case {k}: {got} above the sampled {dense}");
        worst = worst.max(dense - got);
    }
    // Sampling misses at most L·dt/20000 ≈ 2e-6 m; the exact minimum is never further below.
    assert!(worst < 3e-6, "{worst}");
}

#[test]
fn the_distance_from_an_arc_to_an_obstacle_at_rest_matches_dense_sampling() {
    // The closed form for obstacles at rest: points beside the arc, behind it, ahead of it,
    // inside and outside its circle, for turns from none to nearly a quarter turn a step.
    let mut rng = world::rng::SplitMix64(5);
    let (mut worst, mut inside): (Real, usize) = (0.0, 0);
    for k in 0..2_000 {
        let (p, h) = (Vec2::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)), rng.uniform(-4.0, 4.0));
        let omega = match k % 4 {
            0 => 0.0,
            1 => rng.uniform(-1e-6, 1e-6),
            _ => rng.uniform(-48.0, 48.0),
        };
        let twist = Twist { v: rng.uniform(-2.0, 2.0), omega };
        let dt = 1.0 / 32.0;
        let mid = drive::along_arc(p, h, twist, 0.5 * dt);
        let q = mid + Vec2::new(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
        let got = arc_min_distance(p, h, twist, q, Vec2::zeros(), dt);
        let samples = 20_000;
        let (dense, at) = (0..=samples)
            .map(|i| ((q - drive::along_arc(p, h, twist, dt * i as Real / samples as Real)).norm(), i))
            .fold((Real::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
        inside += usize::from(at > 0 && at < samples);
        assert!(got <= dense + 1e-12, "case {k}: {got} above the sampled {dense}");
        worst = worst.max(dense - got);
    }
    assert!(worst < 3e-6, "{worst}");
    assert!(inside > 300, "the nearest point must often lie inside the arc: {inside}");
}

/// Drives the point ahead of the axle along `reference` (position and velocity at time t).
struct Follow<F: Fn(Real) -> (Vec2, Vec2)> {
    reference: F,
    look_ahead: Real,
    gain: Real,
}

impl<F: Fn(Real) -> (Vec2, Vec2)> world::PlannerInfo for Follow<F> {
    fn name(&self) -> &str {
        "follow"
    }
}

impl<F: Fn(Real) -> (Vec2, Vec2)> Planner for Follow<F> {
    fn reset(&mut self, _: &Observation<'_>) {}
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let point = obs.robot.position + drive::unit(obs.robot.heading) * self.look_ahead;
        let (r, v) = (self.reference)(obs.time);
        let wanted = v + (r - point) * self.gain;
        // The dead-beat force that asks for `wanted` next step.
        let tau = obs.limits.inertia * ((wanted - obs.robot.velocity) / obs.dt);
        Command::force(tau)
    }
}

fn jackal_scenario(start: [Real; 2], heading: Real) -> Scenario {
    let mut s = Scenario::report("track", vec![]);
    s.field = world::Field { left: -20.0, bottom: -20.0, right: 20.0, top: 20.0 };
    s.robot.position = start;
    s.robot.heading = Some(heading);
    s.robot.v_max = 2.0;
    s.robot.a_max = 20.0;
    s.robot.tau0 = Some(1e3);
    s.robot.drive = Drive::Differential(DiffDrive::default());
    s.target.position = [19.0, 19.0];
    s.max_steps = 320;
    s
}

fn point_error<F: Fn(Real) -> (Vec2, Vec2)>(s: &Scenario, reference: F) -> Real {
    let look_ahead = DiffDrive::default().look_ahead;
    let mut planner = Follow { reference, look_ahead, gain: 4.0 };
    let mut sim = Simulator::new(s, &mut planner, SimConfig { max_steps: Some(320), ..SimConfig::default() });
    let mut worst: Real = 0.0;
    while sim.finished().is_none() {
        let rec = sim.step(&mut planner);
        let robot = sim.robot();
        let point = robot.position + drive::unit(robot.heading) * look_ahead;
        if rec.t >= 2.0 {
            worst = worst.max((point - (planner.reference)(rec.t).0).norm());
        }
    }
    worst
}

#[test]
fn the_adapter_tracks_a_straight_and_a_circular_reference() {
    // After 2 s, the point ahead of the axle stays within 1 mm of a straight and 2 mm of a
    // circular reference (the fade of the speed with the heading error costs the last
    // millimetre on the circle, where the heading lags the point's velocity by 3.8°); plain
    // feedback linearisation (no fade) tracks both within 0.5 mm.
    let circle = |t: Real| {
        let a = t / 3.0;
        (Vec2::new(3.0 * a.sin(), 3.0 - 3.0 * a.cos()), Vec2::new(a.cos(), a.sin()))
    };
    for (turn_in_place, straight_bound, circle_bound) in [(1.0, 1e-3, 2e-3), (std::f64::consts::PI, 5e-4, 5e-4)] {
        let drive = Drive::Differential(DiffDrive { turn_in_place, ..DiffDrive::default() });
        // Straight: 1 m/s along y = 0.3, the robot starting off the line.
        let mut s = jackal_scenario([-10.0, 0.0], 0.3);
        s.robot.drive = drive;
        let straight = point_error(&s, |t| (Vec2::new(-10.0 + t, 0.3), Vec2::new(1.0, 0.0)));
        assert!(straight < straight_bound, "straight: {straight} m");
        // A circle of radius 3 at 1 m/s (ω 1/3 rad/s), the robot starting at its edge.
        let mut s = jackal_scenario([-0.2, 0.0], 0.0);
        s.robot.drive = drive;
        let round = point_error(&s, circle);
        assert!(round < circle_bound, "circle: {round} m");
    }
}

#[test]
fn the_adapter_turns_in_place_when_asked_to_go_sideways() {
    let d = DiffDrive::default();
    // Asked to go at right angles to the heading: no speed along it, a left turn.
    let t = drive::adapt(0.0, Vec2::new(0.0, 0.5), &d);
    assert_eq!(t.v, 0.0);
    assert!(t.omega > 0.0);
    // Straight ahead: the full speed; half a turn-in-place angle off: some of it.
    assert!((drive::adapt(0.0, Vec2::new(0.5, 0.0), &d).v - 0.5).abs() < 1e-15);
    let half = drive::adapt(0.0, drive::unit(0.5) * 0.5, &d).v;
    assert!(half > 0.0 && half < 0.5 * 0.5_f64.cos());
}

#[test]
fn the_unicycle_respects_its_limits() {
    let mut s = jackal_scenario([0.0, 0.0], 0.0);
    s.robot.a_max = 2.0;
    s.target.position = [0.0, 10.0];
    let d = DiffDrive { omega_max: 1.0, alpha_max: 2.0, look_ahead: 0.2, reverse: false, turn_in_place: 1.0 };
    s.robot.drive = Drive::Differential(d);
    let mut planner = world::planner::StraightLine;
    let mut trace = Trace::new();
    Simulator::run(&s, &mut planner, SimConfig::default(), &mut trace);
    let dt = s.dt;
    let mut last = (0.0, 0.0, 0.0);
    for r in &trace.records[1..] {
        let speed = r.velocity.norm();
        assert!(speed <= 2.0 + 1e-12);
        assert!((speed - last.0).abs() <= 2.0 * dt + 1e-9, "speed rate at step {}", r.step);
        last.0 = speed;
    }
    let _ = last.1 + last.2;
    // It had to turn a quarter turn at 1 rad/s at most: the first 1.5 s cannot reach y = 1.4.
    let at = trace.records.iter().find(|r| r.t >= 1.5).unwrap();
    assert!(at.position.y < 1.4, "{:?}", at.position);
}

fn lidar_scenario(obstacles: Vec<ObstacleSpec>) -> Scenario {
    let mut s = Scenario::report("occluded", obstacles);
    s.field = world::Field { left: -10.0, bottom: -10.0, right: 10.0, top: 10.0 };
    s.robot.position = [0.0, 0.0];
    s.target.position = [8.0, 0.0];
    s.sensing = Sensing::Lidar(LidarSensing::default());
    s
}

/// Records every obstacle it is given.
struct Spy(Vec<ObstacleState>);

impl world::PlannerInfo for Spy {
    fn name(&self) -> &str {
        "spy"
    }
}

impl Planner for Spy {
    fn reset(&mut self, obs: &Observation<'_>) {
        self.0.extend_from_slice(obs.obstacles);
    }
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        self.0.extend_from_slice(obs.obstacles);
        Command::default()
    }
}

#[test]
fn a_planner_never_receives_an_obstacle_the_lidar_could_not_see() {
    // A wide cylinder at 3 m hides a small one at 6 m behind it; one behind the robot is in
    // the 90° blind spot; one to the side is seen.
    let hidden = ObstacleSpec::fixed(6.0, 0.0, 0.3);
    let blind = ObstacleSpec::fixed(-3.0, 0.0, 0.5);
    let s = lidar_scenario(vec![ObstacleSpec::fixed(3.0, 0.0, 1.0), hidden, blind, ObstacleSpec::fixed(0.0, 4.0, 0.5)]);
    let mut spy = Spy(Vec::new());
    let mut trace = Trace::new();
    let result = Simulator::run(&s, &mut spy, SimConfig { max_steps: Some(20), ..SimConfig::default() }, &mut trace);
    assert_eq!(result.outcome, Outcome::TimedOut);
    assert!(!spy.0.is_empty());
    let near = |o: &ObstacleState, x: Real, y: Real, r: Real| (o.position - Vec2::new(x, y)).norm() < r;
    assert!(spy.0.iter().any(|o| near(o, 3.0, 0.0, 1.0)), "the front cylinder is seen");
    assert!(spy.0.iter().any(|o| near(o, 0.0, 4.0, 0.6)), "the side cylinder is seen");
    for o in &spy.0 {
        assert!(!near(o, 6.0, 0.0, 0.9), "given the hidden cylinder: {o:?}");
        assert!(!near(o, -3.0, 0.0, 1.0), "given the cylinder in the blind spot: {o:?}");
    }
}

#[test]
fn round_objects_are_fitted_and_their_velocity_tracked() {
    // A cylinder of radius 0.5 crossing at 1.2 m/s, 4 m ahead, scanned at 32 Hz with noise.
    let mut lidar = Lidar::new(LidarConfig::default());
    let mut perception = Perception::new(PerceptionConfig::default());
    let mut scan = Scan::default();
    let mut out = Vec::new();
    let dt = 1.0 / 32.0;
    for k in 0..64 {
        let o = obstacle(4.0, -1.0 + 1.2 * dt * k as Real, 0.5);
        lidar.scan(Vec2::zeros(), 0.0, &[o], &mut scan);
        perception.perceive(&scan, dt, &mut out);
    }
    assert_eq!(out.len(), 1, "{out:?}");
    let truth = Vec2::new(4.0, -1.0 + 1.2 * dt * 63.0);
    assert!((out[0].position - truth).norm() < 0.05, "{:?}", out[0]);
    assert!((out[0].radius - 0.5).abs() < 0.08, "{:?}", out[0]);
    assert!((out[0].velocity - Vec2::new(0.0, 1.2)).norm() < 0.25, "{:?}", out[0].velocity);
    // A static wall is cut into pieces at rest, each within a piece's bulge of the wall.
    let wall: Vec<ObstacleState> = (0..40).map(|k| obstacle(2.0, -3.0 + 0.15 * k as Real, 0.075)).collect();
    let mut perception = Perception::new(PerceptionConfig::default());
    for _ in 0..8 {
        lidar.scan(Vec2::zeros(), 0.0, &wall, &mut scan);
        perception.perceive(&scan, dt, &mut out);
    }
    assert!(out.len() > 5);
    for o in &out {
        assert_eq!(o.velocity, Vec2::zeros());
        // Nothing perceived reaches more than 0.06 m in front of the wall's face (x = 1.925).
        assert!(o.position.x - o.radius > 1.925 - 0.06, "{o:?}");
    }
    let points = PerceptionConfig { representation: Representation::Points, ..PerceptionConfig::default() };
    let mut perception = Perception::new(points);
    perception.perceive(&scan, dt, &mut out);
    assert_eq!(out.len(), scan.ranges.iter().filter(|r| r.is_finite()).count());
    assert!(out.iter().all(|o| o.radius == 0.0));
}

#[test]
fn feedback_linearisation_moves_the_point_ahead_as_asked() {
    let heading = 0.7;
    let wanted = Vec2::new(-0.3, 0.8);
    let t = feedback_linearisation(heading, wanted, 0.25);
    let e = drive::unit(heading);
    let point_velocity = e * t.v + Vec2::new(-e.y, e.x) * (0.25 * t.omega);
    assert!((point_velocity - wanted).norm() < 1e-14);
}
