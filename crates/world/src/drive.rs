//! The differential-drive (unicycle) robot: its motion over a step, and the one adapter that
//! lets a planner which commands a force in the plane drive it.
//!
//! **State** `(x, y, θ, v, ω)`: the centre, the heading, the speed along the heading and the
//! turn rate. **Step**: the commanded `(v, ω)` is limited to `|v| ≤ v_max` (`v ≥ 0` unless the
//! robot may reverse) and `|ω| ≤ ω_max`, and its change to `a_max·dt` and `α_max·dt`; then held
//! for the step, so the centre moves on an arc, integrated exactly:
//! `p₁ = p₀ + v·dt·sinc(ω·dt/2)·(cos, sin)(θ₀ + ω·dt/2)`, `θ₁ = θ₀ + ω·dt`.
//!
//! **Adapter** (feedback linearisation of a point ahead of the axle; Oriolo, De Luca &
//! Vendittelli 2002, §III): a planner's force `τ` gives the acceleration the holonomic robot
//! would have, `a = M⁻¹(τ − N)` within `a_max`, and so the velocity it wants next,
//! `u = v·e_θ + a·dt`. The point `P = p + ℓ·e_θ` moves at `Ṗ = v·e_θ + ℓω·e_⊥`, so
//! `v = e_θ·u`, `ω = e_⊥·u / ℓ` make `P` move at `u` exactly while no limit binds. The centre,
//! though, moves along the heading: where `u` points well away from it, driving on would take
//! the robot where the planner did not ask (beside obstacles the planner steers off), so `v`
//! fades out with the angle between `u` and the heading, to nothing at `turn_in_place`
//! (1 rad by default), where the robot only turns ([`adapt`]). A velocity
//! planner's command reaches it through [`crate::velocity::VelocityControl`] first, whose
//! dead-beat force makes `u` the commanded velocity. A planner that speaks `(v, ω)` itself
//! (DWA) sets [`crate::Command::twist`] and bypasses the adapter.

use crate::math::{Mat2, Real, Vec2};
use crate::robot::{DiffDrive, RobotParams};

/// Speed along the heading and turn rate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    /// m/s, negative backwards.
    pub v: Real,
    /// rad/s, positive anticlockwise.
    pub omega: Real,
}

/// The unit vector of `heading`.
#[must_use]
pub fn unit(heading: Real) -> Vec2 {
    let (s, c) = heading.sin_cos();
    Vec2::new(c, s)
}

/// Feedback linearisation: the twist that moves the point `look_ahead` ahead of the axle at
/// `wanted`.
#[must_use]
pub fn feedback_linearisation(heading: Real, wanted: Vec2, look_ahead: Real) -> Twist {
    let e = unit(heading);
    let n = Vec2::new(-e.y, e.x);
    Twist { v: e.dot(&wanted), omega: n.dot(&wanted) / look_ahead }
}

/// The adapter: feedback linearisation, with the speed along the heading faded out as the
/// wanted velocity turns away from it, to nothing at `turn_in_place` (the centre moves along
/// the heading, not along `wanted`: far from it, driving on would take the robot where the
/// planner did not ask).
#[must_use]
pub fn adapt(heading: Real, wanted: Vec2, drive: &DiffDrive) -> Twist {
    let mut t = feedback_linearisation(heading, wanted, drive.look_ahead);
    let speed = wanted.norm();
    if speed > 0.0 && drive.turn_in_place < std::f64::consts::PI {
        let cos = (t.v / speed).clamp(-1.0, 1.0);
        let limit = drive.turn_in_place.cos();
        let fade = ((cos.abs() - limit) / (1.0 - limit)).clamp(0.0, 1.0);
        t.v *= fade;
    }
    t
}

/// The twist a force `tau` asks for, through the adapter.
#[must_use]
pub fn twist_for_force(
    params: &RobotParams,
    inverse_inertia: &Mat2,
    drive: &DiffDrive,
    heading: Real,
    velocity: Vec2,
    tau: Vec2,
    dt: Real,
) -> Twist {
    let acc = crate::math::clamp_norm(inverse_inertia * (tau - params.body_force), params.a_max);
    adapt(heading, velocity + acc * dt, drive)
}

/// `wanted` within the speed, turn-rate and rate limits, from `current`.
#[must_use]
pub fn limit(current: Twist, wanted: Twist, drive: &DiffDrive, v_max: Real, a_max: Real, dt: Real) -> Twist {
    let v_low = if drive.reverse { -v_max } else { 0.0 };
    let finite = |x: Real| if x.is_finite() { x } else { 0.0 };
    let v = finite(wanted.v).clamp(v_low, v_max);
    let omega = finite(wanted.omega).clamp(-drive.omega_max, drive.omega_max);
    let dv = a_max * dt;
    let dw = drive.alpha_max * dt;
    Twist {
        v: v.clamp(current.v - dv, current.v + dv).clamp(v_low, v_max),
        omega: omega.clamp(current.omega - dw, current.omega + dw).clamp(-drive.omega_max, drive.omega_max),
    }
}

/// `sin(x)/x`, accurate near 0.
fn sinc(x: Real) -> Real {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// The centre and heading after `dt` at a constant `twist`: the exact arc.
#[must_use]
pub fn integrate(position: Vec2, heading: Real, twist: Twist, dt: Real) -> (Vec2, Real) {
    let turn = twist.omega * dt;
    let chord = twist.v * dt * sinc(0.5 * turn);
    (position + unit(heading + 0.5 * turn) * chord, heading + turn)
}

/// The centre `t` into a step that started at `position`, `heading` with `twist`.
#[must_use]
pub fn along_arc(position: Vec2, heading: Real, twist: Twist, t: Real) -> Vec2 {
    integrate(position, heading, twist, t).0
}

/// The smallest distance between the robot's centre on the arc of a step and an obstacle's
/// centre moving from `c0` at `vo`, over `[0, dt]`, to within `tolerance`.
///
/// `d(t)` is Lipschitz with constant `L = |v| + |vo|`, so on `[a, b]` it is at least
/// `(d(a) + d(b))/2 − L·(b − a)/2`; intervals whose bound cannot beat the best sample are
/// dropped, the others halved, until `L·(b − a) ≤ tolerance`.
///
/// An obstacle at rest is the common case (every BARN world): its distance to an arc of less
/// than a quarter turn has a closed form (`distance_to_arc`, below).
#[must_use]
pub fn arc_min_distance(position: Vec2, heading: Real, twist: Twist, c0: Vec2, vo: Vec2, dt: Real) -> Real {
    const TOLERANCE: Real = 1e-9;
    if vo == Vec2::zeros() && (twist.omega * dt).abs() < std::f64::consts::FRAC_PI_2 {
        return distance_to_arc(position, heading, twist, c0, dt);
    }
    let d = |t: Real| (c0 + vo * t - along_arc(position, heading, twist, t)).norm();
    let lipschitz = twist.v.abs() + vo.norm();
    let (d0, d1) = (d(0.0), d(dt));
    let mut best = d0.min(d1);
    // Depth-first over a fixed stack: 64 halvings are beyond any step's need.
    let mut stack = [(0.0, dt, d0, d1); 64];
    let mut top = 1;
    while top > 0 {
        top -= 1;
        let (a, b, da, db) = stack[top];
        let bound = 0.5 * (da + db) - 0.5 * lipschitz * (b - a);
        // An interval shorter than TOLERANCE/L always stops here: its bound is within
        // TOLERANCE/2 of a sample.
        if bound >= best - TOLERANCE || top + 2 > stack.len() {
            continue;
        }
        let m = 0.5 * (a + b);
        let dm = d(m);
        best = best.min(dm);
        stack[top] = (a, m, da, dm);
        stack[top + 1] = (m, b, dm, db);
        top += 2;
    }
    best
}

/// The distance from a point `q` at rest to the arc of a step shorter than a quarter turn.
///
/// The robot's centre turns about `C = p₀ + (v/ω)·(−sin θ, cos θ)` at radius `|v/ω|`. Where
/// `q − C` points into the arc's angular sector (for less than half a turn, the cone between
/// `p₀ − C` and `p₁ − C`), the nearest point is the arc's point on that ray, at
/// `| |q − C| − |v/ω| |`; elsewhere it is an end. An arc that turns less than 1e-7 rad over the
/// step is taken as its chord, the distance to that segment less the sagitta (under 1e-9 m).
fn distance_to_arc(position: Vec2, heading: Real, twist: Twist, q: Vec2, dt: Real) -> Real {
    let end = along_arc(position, heading, twist, dt);
    let turn = twist.omega * dt;
    if turn.abs() < 1e-7 {
        let chord = end - position;
        let length2 = chord.norm_squared();
        let s = if length2 > 0.0 { ((q - position).dot(&chord) / length2).clamp(0.0, 1.0) } else { 0.0 };
        // The arc lies within its sagitta of the chord: less, so that contact is never missed.
        let sagitta = (twist.v * dt * turn).abs() / 8.0;
        return (q - (position + chord * s)).norm() - sagitta;
    }
    let signed_radius = twist.v / twist.omega;
    let centre = position + Vec2::new(-heading.sin(), heading.cos()) * signed_radius;
    let (from, to, w) = (position - centre, end - centre, q - centre);
    let sense = turn.signum();
    if sense * from.perp(&w) >= 0.0 && sense * w.perp(&to) >= 0.0 {
        (w.norm() - signed_radius.abs()).abs()
    } else {
        (q - position).norm().min((q - end).norm())
    }
}
