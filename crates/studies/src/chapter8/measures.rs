//! The measures some claims need beyond the tables' metrics, each with the reason for its
//! threshold. The task's part of an episode runs from the start to the arrival (or to the
//! end, when the robot never arrives); a settling window after it counts only for contacts.

use harness::episode::Recording;
use world::{StepRecord, Vec2};

/// A *speed kink* is a corner in the speed profile: the rate of change of the speed moves by
/// at least this many `a_max` within [`KINK_STEPS`] steps, as sharp as going from full
/// acceleration to cruising (or from cruising to full braking) in 1/16 s at the report's
/// step of 1/32 s, a corner a reader sees in the report's velocity plots. Reaching the speed
/// limit at full acceleration is one; a smooth turn is not.
pub const KINK_JUMP: f64 = 1.0;
/// The steps within which the rate must move, for a kink.
pub const KINK_STEPS: usize = 2;
/// A speed peak is *strong* when it stands this fraction of the top speed above the troughs
/// on either side.
pub const STRONG_PEAK: f64 = 0.25;
/// The control force along the velocity that counts as "full acceleration", in `τ0`; the
/// force counts as maximal at [`MAXIMAL`] `τ0` or more.
pub const FULL: f64 = 0.5;
pub const MAXIMAL: f64 = 0.9;

/// Measures of one recorded run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extra {
    /// How far the robot passes the target along the start-target line, m.
    pub overshoot: f64,
    /// When the robot comes within 0.1 m of the target for good, s.
    pub settle_time: Option<f64>,
    /// Largest distance to the target over the last 2 s, m.
    pub final_swing: f64,
    /// Largest speed over the second half of the episode, m/s: the amplitude of the velocity
    /// oscillation around the target once the approach is over.
    pub late_speed: f64,
    /// Steps with a ghost (Mouton) and the first of them.
    pub ghost_steps: u32,
    pub first_ghost_step: Option<u64>,
    /// Speed kinks over the task ([`KINK_JUMP`]).
    pub speed_kinks: u32,
    /// ... of them after the closest approach to an obstacle (the passing).
    pub kinks_after_closest: u32,
    /// Strong speed peaks over the task ([`STRONG_PEAK`]).
    pub strong_peaks: u32,
    /// The first jump from maximum acceleration to maximum deceleration: the maximal
    /// control force turns from speeding the robot up (`≥ FULL·τ0` along the velocity) to
    /// slowing it down (a braking part) within two steps.
    pub jump: Option<Jump>,
    /// When the robot is nearest to an obstacle during the task, s.
    pub closest_approach_time: Option<f64>,
    /// The lowest speed between the robot first moving at 0.5 m/s and its first ghost, m/s.
    pub stall_speed: Option<f64>,
    /// Smallest clearance after the arrival (the settling window), m.
    pub window_clearance: Option<f64>,
}

/// A jump from maximum acceleration to maximum deceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jump {
    pub t: f64,
    /// How far the force turned in the jump, degrees.
    pub turn: f64,
    /// The largest braking part of the force over the next five steps, in `τ0`.
    pub braking: f64,
    /// Whether the speed then dips: it falls by at least 5% before rising again.
    pub dip: bool,
}

/// The records of the task: up to the arrival, or all of them.
#[must_use]
pub fn task(rec: &Recording) -> &[StepRecord] {
    let records = &rec.trace.records;
    let end = rec.result.arrival_step.map_or(records.len(), |a| (a as usize + 1).min(records.len()));
    &records[..end]
}

/// The control force along the velocity: what the robot is told to do, before the speed
/// limit clips the acceleration at `v_max`.
fn tangential(r: &StepRecord) -> f64 {
    let s = r.velocity.norm();
    if s > 0.0 {
        r.tau.dot(&r.velocity) / s
    } else {
        0.0
    }
}

/// Speed kinks of a run: the rate of change of the speed moves by `KINK_JUMP·a_max` or more
/// within `KINK_STEPS` steps; kinks within two steps of each other count once.
#[must_use]
pub fn speed_kinks(records: &[StepRecord], dt: f64, a_max: f64) -> u32 {
    let rates: Vec<f64> = records.windows(2).map(|w| (w[1].velocity.norm() - w[0].velocity.norm()) / dt).collect();
    let mut kinks = 0;
    let mut last: Option<usize> = None;
    for k in 1..rates.len() {
        let moved = (1..=KINK_STEPS.min(k)).map(|j| (rates[k] - rates[k - j]).abs()).fold(0.0, f64::max);
        if moved >= KINK_JUMP * a_max * (1.0 - 1e-9) && last.is_none_or(|l| k > l + 2) {
            kinks += 1;
            last = Some(k);
        }
    }
    kinks
}

fn first_jump(records: &[StepRecord], tau0: f64) -> Option<Jump> {
    let a_t: Vec<f64> = records.iter().map(tangential).collect();
    let maximal = |k: usize| records[k].tau.norm() >= MAXIMAL * tau0;
    let (k, from) = (1..a_t.len()).find_map(|k| {
        if a_t[k] >= 0.0 || !maximal(k) {
            return None;
        }
        (1..=2).filter(|j| *j <= k).map(|j| k - j).find(|&i| a_t[i] >= FULL * tau0 && maximal(i)).map(|i| (k, i))
    })?;
    let (a, b) = (records[from].tau, records[k].tau);
    let turn = (a.dot(&b) / (a.norm() * b.norm())).clamp(-1.0, 1.0).acos().to_degrees();
    let braking = a_t[k..(k + 5).min(a_t.len())].iter().map(|x| -x / tau0).fold(0.0, f64::max);
    let at = records[k].velocity.norm();
    let mut low = at;
    let mut dip = false;
    for r in &records[k..] {
        let s = r.velocity.norm();
        low = low.min(s);
        if s > low && low <= 0.95 * at {
            dip = true;
            break;
        }
    }
    Some(Jump { t: records[k].t, turn, braking, dip })
}

/// Every measure of one run. `start` is the robot's start, `a_max` and `tau0` its limits.
#[must_use]
pub fn extra_of(rec: &Recording, start: Vec2, a_max: f64, tau0: f64) -> Extra {
    let records = &rec.trace.records;
    let dt = rec.trace.dt;
    let two_seconds = (2.0 / dt).round() as usize;
    let target = *rec.target.last().expect("the initial state is recorded");
    let axis = (target - start).try_normalize(0.0).unwrap_or_else(Vec2::zeros);
    let overshoot = records.iter().map(|r| (r.position - target).dot(&axis)).fold(0.0, f64::max);
    let settle_time =
        records.iter().rposition(|r| r.distance_to_target > 0.1).and_then(|i| records.get(i + 1)).map(|r| r.t);
    let tail = records.len().saturating_sub(two_seconds);
    let final_swing = records[tail..].iter().map(|r| r.distance_to_target).fold(0.0, f64::max);
    let t_end = records.last().map_or(0.0, |r| r.t);
    let late_speed = records.iter().filter(|r| r.t >= t_end / 2.0).map(|r| r.velocity.norm()).fold(0.0, f64::max);
    let ghost_steps = rec.flagged("ghost").count() as u32;
    let first_ghost_step = rec.flagged("ghost").next().map(|r| r.step);

    let task = task(rec);
    let speeds: Vec<f64> = task.iter().map(|r| r.velocity.norm()).collect();
    let strong_peaks = world::metrics::count_peaks(&speeds, STRONG_PEAK);
    let closest_approach_time =
        task.iter().filter_map(|r| r.clearance.map(|c| (c, r.t))).min_by(|a, b| a.0.total_cmp(&b.0)).map(|(_, t)| t);
    let stall_speed = first_ghost_step.and_then(|g| {
        let moving = task.iter().position(|r| r.velocity.norm() >= 0.5)?;
        task.iter().skip(moving).take_while(|r| r.step < g).map(|r| r.velocity.norm()).reduce(f64::min)
    });
    let window_clearance = rec
        .result
        .arrival_step
        .and_then(|a| records.iter().filter(|r| r.step > a).filter_map(|r| r.clearance).reduce(f64::min));
    Extra {
        overshoot,
        settle_time,
        final_swing,
        late_speed,
        ghost_steps,
        first_ghost_step,
        speed_kinks: speed_kinks(task, dt, a_max),
        kinks_after_closest: closest_approach_time.map_or(0, |t| {
            let from = task.iter().position(|r| r.t >= t).unwrap_or(task.len());
            speed_kinks(&task[from.saturating_sub(1)..], dt, a_max)
        }),
        strong_peaks,
        jump: first_jump(task, tau0),
        closest_approach_time,
        stall_speed,
        window_clearance,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use world::CommandFlags;

    fn record(step: u64, speed: f64, accel: f64) -> StepRecord {
        StepRecord {
            step,
            t: step as f64 / 32.0,
            position: Vec2::zeros(),
            velocity: Vec2::new(speed, 0.0),
            acceleration: Vec2::new(accel, 0.0),
            tau: Vec2::new(accel, 0.0),
            distance_to_target: 1.0,
            clearance: None,
            flags: CommandFlags::NONE,
        }
    }

    /// Speeds from accelerations at 1/32 s.
    fn profile(accels: &[f64]) -> Vec<StepRecord> {
        let mut v = 0.0;
        let mut out = vec![record(0, 0.0, 0.0)];
        for (k, a) in accels.iter().enumerate() {
            v += a / 32.0;
            out.push(record(k as u64 + 1, v, *a));
        }
        out
    }

    #[test]
    fn corners_of_the_speed_profile_are_kinks_smooth_changes_are_not() {
        // Speed up at a_max = 5, cruise, brake, speed up again: four corners.
        let mut a = vec![5.0; 20];
        a.extend([0.0; 10]);
        a.extend([-5.0; 5]);
        a.extend([5.0; 5]);
        assert_eq!(speed_kinks(&profile(&a), 1.0 / 32.0, 5.0), 3);
        // A change of the rate spread over many steps is no corner.
        let ramp: Vec<f64> = (0..40).map(|k| 5.0 - 0.25 * k as f64).collect();
        assert_eq!(speed_kinks(&profile(&ramp), 1.0 / 32.0, 5.0), 0);
        // Straight from full acceleration into braking: a jump with a dip.
        let mut b = vec![5.0; 20];
        b.extend([-5.0; 5]);
        b.extend([5.0; 5]);
        let jump = first_jump(&profile(&b), 5.0).unwrap();
        assert!((jump.t - 21.0 / 32.0).abs() < 1e-12 && jump.dip, "{jump:?}");
        // Sideways flips at constant speed change neither.
        let flat: Vec<StepRecord> = (0..40)
            .map(|k| {
                let side = Vec2::new(0.0, if k % 2 == 0 { 5.0 } else { -5.0 });
                StepRecord { acceleration: side, tau: side, ..record(k, 2.0, 0.0) }
            })
            .collect();
        assert_eq!(speed_kinks(&flat, 1.0 / 32.0, 5.0), 0);
        assert!(first_jump(&flat, 5.0).is_none());
    }
}
