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
