//! How well the stack's tracker follows the truth under a costmap condition: CLEAR MOT
//! ([`perception::mot`]) on trial 0 of every world, with the condition's headline entrants
//! driving (the tracks depend on where the robot goes).
//!
//! Each scan, the truth is every moving obstacle within `RANGE` of the robot and inside the
//! lidar's field of view (one hidden behind another still counts, as a miss); the hypotheses
//! are the confirmed movers in the same region, coasting ones included (they are what the
//! planner is given; one behind the robot is given too, but cannot be judged). A match is refused beyond 0.5 m, DynaBARN's obstacle radius. On BARN nothing
//! moves, so every mover the tracker reports is a false one: the table counts them.

use perception::{ClearMot, MotSummary, Object};
use rayon::prelude::*;
use reports::table::{Cell, Table};
use world::sensing::LidarConfig;
use world::{SimConfig, Simulator, Vec2};

use super::entrants::Entrant;
use super::protocol::Protocol;
use super::worlds::World;

/// Movers farther than this from the robot are not judged, m.
pub const RANGE: f64 = 5.0;
/// CLEAR MOT's distance threshold, m.
pub const THRESHOLD: f64 = 0.5;

/// One entrant's tracking over a set of worlds.
#[derive(Debug, Clone, Copy, Default)]
pub struct Tracking {
    pub summary: MotSummary,
    /// Simulated time driven, s.
    pub seconds: f64,
}

/// Trial 0 of `world` driven by `entrant`, judged scan by scan.
pub fn evaluate(world: &World, entrant: &Entrant, protocol: &Protocol) -> anyhow::Result<Tracking> {
    let blueprint = entrant.blueprint()?;
    let mut planner = blueprint.build();
    let config =
        SimConfig { clock: protocol.clock.clock(), completion: blueprint.completion(), ..SimConfig::default() };
    let s = &world.scenario;
    let half_fov = match &s.sensing {
        world::Sensing::Lidar(l) => 0.5 * l.sensor.fov,
        world::Sensing::Exact => 0.5 * LidarConfig::default().fov,
    };
    let mut sim = Simulator::new(s, &mut planner, config);
    let mut mot = ClearMot::new(THRESHOLD);
    let (mut truths, mut hypotheses) = (Vec::new(), Vec::new());
    let mut scans = 0;
    while sim.finished().is_none() {
        sim.step(&mut planner);
        let Some(sensor) = sim.sensor() else { anyhow::bail!("{}: not sensed by lidar", s.name) };
        if sensor.scans() == scans {
            continue;
        }
        scans = sensor.scans();
        let Some(stack) = sensor.perception().stack() else { anyhow::bail!("{}: not under the costmap", s.name) };
        let robot = sim.robot();
        let facing = Vec2::new(robot.heading.cos(), robot.heading.sin());
        let judged = |p: Vec2| {
            let to = p - robot.position;
            to.norm() <= RANGE && to.normalize().dot(&facing) >= half_fov.cos()
        };
        truths.clear();
        for (i, o) in sim.obstacles().iter().enumerate() {
            if o.velocity != Vec2::zeros() && judged(o.position) {
                truths.push(Object { id: i as u64, position: o.position, velocity: o.velocity });
            }
        }
        hypotheses.clear();
        hypotheses.extend(stack.tracks().iter().filter(|t| t.mover && judged(t.position)).map(|t| Object {
            id: t.id,
            position: t.position,
            velocity: t.velocity,
        }));
        mot.frame(&truths, &hypotheses);
    }
    Ok(Tracking { summary: mot.summary(), seconds: sim.steps() as f64 * s.dt })
}

/// `entrant` over every world, in parallel, summed in world order (the same totals whatever
/// the thread count).
pub fn evaluate_all(worlds: &[World], entrant: &Entrant, protocol: &Protocol) -> anyhow::Result<Tracking> {
    let each: Vec<Tracking> =
        worlds.par_iter().map(|w| evaluate(w, entrant, protocol)).collect::<anyhow::Result<_>>()?;
    let mut total = Tracking::default();
    for t in &each {
        total.summary.add(&t.summary);
        total.seconds += t.seconds;
    }
    Ok(total)
}

/// The tracking table: one row per driving entrant.
#[must_use]
pub fn tracking_table(title: &str, rows: &[(String, Tracking)]) -> Table {
    let mut table = Table::new(
        title,
        &[
            "driven by",
            "driven (s)",
            "scans",
            "truth objects",
            "matches",
            "misses",
            "false movers",
            "false movers per minute",
            "switches",
            "switches per minute",
            "fragmentations",
            "MOTA",
            "MOTP (m)",
            "velocity RMS (m/s)",
        ],
    );
    for (label, t) in rows {
        let s = &t.summary;
        let minutes = t.seconds / 60.0;
        let per_minute = |n: u64| if minutes > 0.0 { n as f64 / minutes } else { 0.0 };
        let matched = s.matches > 0;
        table.push(vec![
            Cell::text(label.clone()),
            Cell::real(t.seconds, 1),
            Cell::text(s.frames.to_string()),
            Cell::text(s.truths.to_string()),
            Cell::text(s.matches.to_string()),
            Cell::text(s.misses.to_string()),
            Cell::text(s.false_positives.to_string()),
            Cell::real(per_minute(s.false_positives), 2),
            Cell::text(s.switches.to_string()),
            Cell::real(per_minute(s.switches), 2),
            Cell::text(s.fragmentations.to_string()),
            Cell::opt((s.truths > 0).then(|| s.mota()), 3),
            Cell::opt(matched.then(|| s.motp()), 3),
            Cell::opt(matched.then(|| s.velocity_rms()), 3),
        ]);
    }
    table
}
