//! DWA on a differential-drive robot: `(v, ω)` sampled in the window, arcs rolled out.

use dwa::{Dwa, DwaConfig};
use world::drive::{self, Twist};
use world::{
    DiffDrive, Drive, ObstacleSpec, Outcome, Real, Scenario, SimConfig, Simulator, Vec2, VelocityControl,
    VelocityPlanner,
};

fn scene() -> Scenario {
    let mut s = Scenario::report("one obstacle", vec![ObstacleSpec::fixed(2.5, 2.4, 0.5)]);
    s.robot.position = [0.5, 0.5];
    s.target.position = [4.5, 4.5];
    s.robot.v_max = 1.0;
    s.robot.a_max = 2.0;
    s.robot.radius = 0.2;
    s.robot.drive = Drive::Differential(DiffDrive { reverse: false, ..DiffDrive::default() });
    s.max_steps = 3000;
    s
}

#[test]
fn dwa_steers_a_unicycle_by_its_own_twist_and_reaches_the_target() {
    let s = scene();
    let mut planner = VelocityControl::new(Dwa::new(DwaConfig::default()));
    let mut sim = Simulator::new(&s, &mut planner, SimConfig::default());
    let mut dwa = Dwa::new(DwaConfig::default());
    dwa.reset(&sim.observation());
    for _ in 0..20 {
        // The planner answers in (v, ω), inside the window and the limits.
        let obs = sim.observation();
        let cmd = dwa.velocity(&obs);
        let t = cmd.twist.expect("a twist for a differential-drive robot");
        assert!(t.v >= 0.0 && t.v <= 1.0 && t.omega.abs() <= 4.0);
        assert!((t.v - obs.robot.velocity.norm()).abs() <= 2.0 * obs.dt + 1e-12);
        sim.step(&mut planner);
    }
    while sim.finished().is_none() {
        sim.step(&mut planner);
    }
    let r = sim.result();
    assert_eq!(sim.finished(), Some(Outcome::Reached), "{r:?} at {:?}", sim.robot());
    // On the holonomic robot it is the plane's DWA.
    let mut h = scene();
    h.robot.drive = Drive::Holonomic;
    let mut p = VelocityControl::new(Dwa::new(DwaConfig::default()));
    let sim = Simulator::new(&h, &mut p, SimConfig::default());
    assert!(Dwa::new(DwaConfig::default()).velocity(&sim.observation()).twist.is_none());
}

#[test]
fn an_arc_rollout_finds_the_contact_on_the_arc() {
    // Moving at 1 m/s towards the target, so that the window holds the arcs below.
    let mut s = scene();
    s.robot.velocity = [0.5_f64.sqrt(), 0.5_f64.sqrt()];
    let mut p = VelocityControl::new(Dwa::new(DwaConfig::default()));
    let sim = Simulator::new(&s, &mut p, SimConfig::default());
    let obs = sim.observation();
    let mut dwa = Dwa::new(DwaConfig::default());
    let (p0, h0) = (obs.robot.position, obs.robot.heading);
    let (centre, contact) = (Vec2::new(2.5, 2.4), 0.5 + 0.2);
    for k in 0..40 {
        let twist = Twist { v: 1.0, omega: -1.0 + 0.05 * k as Real };
        let r = dwa.rollout_of_twist(&obs, twist);
        let dense = (0..=30_000)
            .map(|i| 3.0 * i as Real / 30_000.0)
            .find(|t| (drive::along_arc(p0, h0, twist, *t) - centre).norm() <= contact);
        match dense {
            // The chords with their sagitta margin never find the contact late, and find it
            // at most the time the margin takes to cross early.
            Some(t) => assert!(
                r.time_to_contact <= t + 1e-3 && r.time_to_contact >= t - 0.05,
                "{twist:?}: {} vs {t}",
                r.time_to_contact
            ),
            None => {
                let closest = (0..=30_000)
                    .map(|i| (drive::along_arc(p0, h0, twist, 3.0 * i as Real / 30_000.0) - centre).norm())
                    .fold(Real::INFINITY, Real::min);
                assert!(r.time_to_contact.is_infinite() || closest - contact < 0.05, "{twist:?}: {closest}");
            }
        }
    }
}

#[test]
fn the_culled_arc_rollout_equals_every_chord_against_every_obstacle() {
    // Clutter at rest and moving round the robot; arcs of every speed and turn in the window
    // and beyond; with and without the clearance term. The rollout, which skips obstacles its
    // bounds rule out and turns its chords by recurrence, must find what rolling every chord
    // (by `drive::integrate`) against every obstacle finds.
    let mut rng = world::rng::SplitMix64(3);
    for (case, predict) in [(0, false), (1, true), (2, true)] {
        let mut s = scene();
        s.obstacles = (0..80)
            .map(|_| {
                let (x, y, r) = (rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0), rng.uniform(0.02, 0.4));
                let (vx, vy) = if case > 0 { (rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)) } else { (0.0, 0.0) };
                ObstacleSpec::moving(x, y, vx, vy, r)
            })
            .filter(|o| Vec2::from(o.initial_state().position).norm() > o.initial_state().radius + 0.25)
            .collect();
        s.robot.position = [0.0, 0.0];
        // At top speed, so that the obstacles the planner gathers are those any arc of speed
        // up to v_max can reach.
        s.robot.velocity = [1.0, 0.0];
        s.field = world::Field { left: -10.0, bottom: -10.0, right: 10.0, top: 10.0 };
        let config = DwaConfig {
            predict_obstacles: predict,
            inflation: (case == 2).then_some(dwa::Inflation { radius: 0.5, scaling: 10.0 }),
            ..DwaConfig::default()
        };
        let mut p = VelocityControl::new(Dwa::new(config));
        let sim = Simulator::new(&s, &mut p, SimConfig::default());
        let obs = sim.observation();
        let mut dwa = Dwa::new(config);
        let surface = config.inflation.is_some();
        for k in 0..300 {
            let twist =
                Twist { v: rng.uniform(-1.0, 1.0), omega: if k % 10 == 0 { 0.0 } else { rng.uniform(-4.0, 4.0) } };
            let got = dwa.rollout_of_twist(&obs, twist);
            let want = brute_force(&obs, &config, twist, surface);
            let same = |a: Real, b: Real| a == b || (a - b).abs() < 1e-9;
            assert!(same(got.time_to_contact, want.time_to_contact), "case {case}, {twist:?}: {got:?} vs {want:?}");
            assert!(same(got.separation_rate, want.separation_rate), "case {case}, {twist:?}: {got:?} vs {want:?}");
            assert!(same(got.surface_distance, want.surface_distance), "case {case}, {twist:?}: {got:?} vs {want:?}");
        }
    }
}

fn brute_force(obs: &world::Observation<'_>, c: &DwaConfig, twist: Twist, surface: bool) -> dwa::Rollout {
    let chords = dwa::ARC_CHORDS;
    let dt = c.horizon / Real::from(chords);
    let sagitta = (twist.v * dt * twist.omega * dt).abs() / 8.0;
    let curve = 0.5 * obs.limits.a_max * obs.dt * obs.dt;
    let mut r = dwa::Rollout::clear(c.clearance_range);
    let (mut p, mut heading) = (obs.robot.position, obs.robot.heading);
    for k in 0..chords {
        let t = dt * Real::from(k);
        let (next, h) = drive::integrate(p, heading, twist, dt);
        for o in obs.obstacles {
            let velocity = if c.predict_obstacles { o.velocity } else { Vec2::zeros() };
            let contact = o.radius + obs.limits.radius + c.safety_margin + curve;
            let d0 = p - (o.position + velocity * t);
            r.add_segment(d0, (next - p) / dt - velocity, contact + sagitta, o.radius, dt, t, surface);
        }
        (p, heading) = (next, h);
    }
    r
}
