//! DWA for a differential-drive robot, in Fox et al.'s (1997) own setting: the window is in
//! `(v, ω)`, each sample is held over the horizon, so the robot follows a circular arc.
//!
//! The arc is rolled out as [`ARC_CHORDS`] chords, each in closed form against each nearby
//! obstacle (moving at its velocity when `predict_obstacles` is on) with the contact distance
//! grown by the chord's sagitta, `|v|·Δ·|ω|·Δ/8`, so no contact on the arc is missed. The
//! samples are `twist_samples` = `[v, ω]` (the BARN baseline's `vx_samples` 6 and
//! `vtheta_samples` 20). A sample is scored as Fox et al. score it: the heading at the pose
//! where the robot would stop on its arc (one window, then braking at `a_max`) against the
//! target seen from there, the speed `|v|`, the clearance of the rollout, and the goal and
//! path terms at the arc's end.

use world::drive::{self, Twist};
use world::{DiffDrive, Observation, Real, Vec2};

use crate::rollout::Rollout;
use crate::{Choice, Dwa};

/// How far along its arc a sample's heading is read at least, s.
pub const HEADING_TIME: Real = 1.0;

/// Chords per arc.
pub const ARC_CHORDS: u32 = 10;

/// A lower bound on the distance from a point to the arc a sample holds over the horizon.
struct ArcBound {
    /// The arc's length, `|v|·T`: it stays within that of its start.
    length: Real,
    /// The circle the arc runs on (centre relative to the robot, radius), when it has one
    /// that the arithmetic can hold; else the heading, for the arc's tangent line.
    circle: Option<(Vec2, Real)>,
    heading: Vec2,
    /// How far the arc departs from its tangent line, `L²/(2R)`.
    bow: Real,
}

impl ArcBound {
    fn new(heading: Real, twist: Twist, horizon: Real) -> Self {
        let length = twist.v.abs() * horizon;
        let e = drive::unit(heading);
        let radius = if twist.omega == 0.0 { Real::INFINITY } else { (twist.v / twist.omega).abs() };
        // Past 10⁴ m the circle's `| |q − C| − R |` would cancel away its millimetres.
        if radius > 1e4 {
            let bow = if radius.is_finite() { length * length / (2.0 * radius) } else { 0.0 };
            return ArcBound { length, circle: None, heading: e, bow };
        }
        let left = Vec2::new(-e.y, e.x) * (twist.v / twist.omega);
        ArcBound { length, circle: Some((left, radius)), heading: e, bow: 0.0 }
    }

    /// The bound for an obstacle at `offset` (robot minus obstacle) and `distance` = |offset|.
    fn gap(&self, offset: Vec2, distance: Real) -> Real {
        let q = -offset;
        let beside = match self.circle {
            Some((centre, radius)) => ((q - centre).norm() - radius).abs(),
            None => self.heading.perp(&q).abs() - self.bow,
        };
        (distance - self.length).max(beside)
    }
}

impl Dwa {
    /// Rolls the arc of `twist` out from the robot's pose against the gathered obstacles;
    /// returns the rollout and the arc's mean velocity.
    fn arc_rollout(&self, obs: &Observation<'_>, twist: Twist) -> (Rollout, Vec2) {
        let c = self.config();
        let surface = c.reject == crate::Reject::Horizon || c.inflation.is_some();
        let mut r = Rollout::clear(c.clearance_range);
        let dt = c.horizon / Real::from(ARC_CHORDS);
        let sagitta = (twist.v * dt * twist.omega * dt).abs() / 8.0;
        // Each chord: how far the robot has moved at its start, and its velocity. Chord k
        // points along θ + (k + ½)·ω·Δ (`drive::integrate`), so its direction is the first
        // one turned k times by ω·Δ: one sine-cosine per arc, not one per chord.
        let mut chords = [(Vec2::zeros(), Vec2::zeros()); ARC_CHORDS as usize];
        let turn = twist.omega * dt;
        let (st, ct) = turn.sin_cos();
        let first = drive::unit(obs.robot.heading + 0.5 * turn);
        let chord_velocity = drive::integrate(Vec2::zeros(), 0.0, twist, dt).0.norm() * twist.v.signum() / dt;
        let (mut moved, mut direction) = (Vec2::zeros(), first);
        for chord in &mut chords {
            let velocity = direction * chord_velocity;
            *chord = (moved, velocity);
            moved += velocity * dt;
            direction = Vec2::new(ct * direction.x - st * direction.y, st * direction.x + ct * direction.y);
        }
        let arc = ArcBound::new(obs.robot.heading, twist, c.horizon);
        for n in &self.near {
            let b = &self.bounds;
            if r.unaffected(n.distance - arc.length - b.drift * c.horizon, b.contact + sagitta, b.radius, surface) {
                break;
            }
            // The chords stray inside the arc by at most the sagitta.
            let gap = arc.gap(n.offset, n.distance) - sagitta - n.drift * c.horizon;
            if r.unaffected(gap, n.contact + sagitta, n.radius, surface) {
                continue;
            }
            for (k, &(moved, velocity)) in chords.iter().enumerate() {
                let t = dt * Real::from(k as u32);
                let d0 = n.offset + moved - n.velocity * t;
                r.add_segment(d0, velocity - n.velocity, n.contact + sagitta, n.radius, dt, t, surface);
            }
        }
        (r, moved / c.horizon)
    }

    /// The motion the score reads, on the arc of `twist`.
    fn arc_motion(&self, obs: &Observation<'_>, twist: Twist) -> crate::Motion {
        let c = self.config();
        let (p, h) = (obs.robot.position, obs.robot.heading);
        let (end, _) = drive::integrate(p, h, twist, c.horizon);
        // Fox et al. read the heading one interval on (0.25 s there); our window is one 1/32 s
        // step, after which a turn has barely begun, so the heading is read a second on at
        // least: far enough for a turn to show, near enough to be where the robot will be.
        let until_stop = (c.window_time + twist.v.abs() / (2.0 * obs.limits.a_max)).max(HEADING_TIME);
        let (stop, h_stop) = drive::integrate(p, h, twist, until_stop.min(c.horizon));
        let direction = drive::unit(h_stop) * twist.v.signum();
        crate::Motion { end, stop, direction, speed: twist.v.abs() }
    }

    /// The rollout of `twist` against every obstacle of `obs`, as the planner judges it.
    pub fn rollout_of_twist(&mut self, obs: &Observation<'_>, twist: Twist) -> Rollout {
        self.gather(obs);
        self.arc_rollout(obs, twist).0
    }

    /// Scores the `(v, ω)` window of a differential-drive robot; the twist chosen, its mean
    /// velocity, and whether any sample was admissible.
    pub fn choose_twist(&mut self, obs: &Observation<'_>, d: &DiffDrive) -> (Twist, Choice, bool) {
        self.step = obs.dt;
        self.gather(obs);
        let c = *self.config();
        let e = drive::unit(obs.robot.heading);
        let (v0, w0) = (obs.robot.velocity.dot(&e), obs.robot.yaw_rate);
        let period = c.window_time.max(obs.dt);
        let v_low = if d.reverse { -obs.limits.v_max } else { 0.0 };
        let (dv, dw) = (obs.limits.a_max * period, d.alpha_max * period);
        let (v_lo, v_hi) = ((v0 - dv).max(v_low), (v0 + dv).min(obs.limits.v_max));
        let (w_lo, w_hi) = ((w0 - dw).max(-d.omega_max), (w0 + dw).min(d.omega_max));
        let [nv, nw] = c.twist_samples;
        let at = |lo: Real, hi: Real, i: u32, n: u32| {
            if n > 1 {
                lo + (hi - lo) * Real::from(i) / Real::from(n - 1)
            } else {
                0.5 * (lo + hi)
            }
        };
        let mut best: Option<(Twist, Choice)> = None;
        let mut fallback = (Real::NEG_INFINITY, Real::NEG_INFINITY, Twist::default(), Vec2::zeros());
        let (mut samples, mut admissible) = (0, 0);
        for i in 0..nv {
            for j in 0..nw {
                let twist = Twist { v: at(v_lo, v_hi, i, nv), omega: at(w_lo, w_hi, j, nw) };
                samples += 1;
                let (r, mean) = self.arc_rollout(obs, twist);
                if self.rejects(&r, twist.v.abs(), obs.limits.a_max) {
                    let key = (r.time_to_contact, r.separation_rate);
                    if key.0 > fallback.0 || (key.0 == fallback.0 && key.1 > fallback.1) {
                        fallback = (key.0, key.1, twist, mean);
                    }
                    continue;
                }
                admissible += 1;
                let cost = self.score_motion(obs, self.arc_motion(obs, twist), &r);
                if best.is_none_or(|(_, b)| cost < b.cost) {
                    best = Some((twist, Choice { velocity: mean, cost, samples: 0, admissible: 0 }));
                }
            }
        }
        let found = best.is_some();
        let (twist, mut choice) = best
            .unwrap_or((fallback.2, Choice { velocity: fallback.3, cost: Real::INFINITY, samples: 0, admissible: 0 }));
        choice.samples = samples;
        choice.admissible = admissible;
        self.last = choice;
        (twist, choice, found)
    }
}
