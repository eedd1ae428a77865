//! The as-printed profile: the appendix A.6 M-files, operation for operation.
//!
//! The order of every floating-point operation follows the printed code as Octave evaluates
//! it, so that the traces match the golden runs: MATLAB's scalar `x^y` is glibc's `pow`
//! (which is not always `x*x` for `y = 2`), a vector `norm` is the scaled two-norm
//! ([`world::math::scaled_norm`]), and `a'*b` is reference BLAS `ddot`, `a₁b₁ + a₂b₂` without
//! a fused multiply-add. The golden traces were produced with the reference BLAS and LAPACK;
//! with OpenBLAS, Octave itself drifts from them by up to 1e-8 in 150 steps.
//!
//! Functions are named after the M-files they follow.

use ghosts::Ghost;
use world::math::{scaled_norm as norm, vec2};
use world::{Observation, Real, Vec2};

use crate::config::WilschutConfig;
use crate::decay::DecaySlot;
use crate::Diagnostics;

/// MATLAB's scalar power: glibc `pow`, never folded into `x*x` by the compiler. `pow(x, 1)`
/// and `pow(x, 0)` are exact (`x` and 1), so they skip the call, and squares take
/// [`pow2`].
#[inline]
fn mpow(x: Real, y: Real) -> Real {
    if y == 1.0 {
        x
    } else if y == 0.0 {
        1.0
    } else if y == 2.0 {
        pow2(x)
    } else {
        x.powf(std::hint::black_box(y))
    }
}

/// glibc's `pow(x, 2)`, bit for bit, mostly without calling it.
///
/// glibc's `pow` is accurate to 0.52 ULP, not correctly rounded, so it differs from the
/// correctly rounded `x*x` now and then (17 in 20,000 random arguments in Octave). It can only
/// differ where the exact square lies within 0.02 ULP of a rounding midpoint; the exact error
/// of `x*x` (a fused multiply-add) tells whether it does, and only then is `pow` called
/// (about 6% of arguments). Checked against `pow` on 5·10⁷ arguments, and in the tests.
#[inline]
fn pow2(x: Real) -> Real {
    let hi = x * x;
    let lo = x.mul_add(x, -hi);
    let ulp = f64::from_bits(hi.to_bits() + 1) - hi;
    if hi.is_finite() && hi > 1e-290 && (lo.abs() - 0.5 * ulp).abs() > 0.03 * ulp {
        hi
    } else {
        x.powf(std::hint::black_box(2.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pow2_is_glibc_pow_to_the_bit() {
        let mut s = 88_172_645_463_325_252u64;
        let mut differs_from_product = 0;
        for i in 0..2_000_000u64 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            let x = match i % 4 {
                0 => u * 10.0,
                1 => (u - 0.5) * 2.0,
                2 => f64::from_bits((s >> 2) | 0x3000_0000_0000_0000),
                _ => u * 1e-3,
            };
            let p = x.powf(std::hint::black_box(2.0));
            assert_eq!(pow2(x).to_bits(), p.to_bits(), "x = {x:e}");
            if p != x * x {
                differs_from_product += 1;
            }
        }
        // The shortcut is only worth testing if pow and x*x really do differ sometimes.
        assert!(differs_from_product > 100, "{differs_from_product}");
        for x in [0.0, -0.0, 1e-300, f64::MIN_POSITIVE, 1e200, f64::INFINITY, f64::NAN, -3.0] {
            let p = x.powf(std::hint::black_box(2.0));
            assert!(pow2(x).to_bits() == p.to_bits() || (p.is_nan() && pow2(x).is_nan()), "{x}");
        }
    }
}

/// Reference BLAS `ddot` on two 2-vectors.
#[inline]
fn ddot(a: Vec2, b: Vec2) -> Real {
    a.x * b.x + a.y * b.y
}

/// `Normalfunction`: `x / max(norm(x), 0.001)`. MATLAB's `max` ignores a NaN norm.
#[inline]
fn normal(x: Vec2) -> Vec2 {
    x / norm(x).max(0.001)
}

/// `UnitDirection`: `v / norm(v)`, zeros for a zero vector.
#[inline]
fn unit_direction(v: Vec2) -> Vec2 {
    let n = norm(v);
    if n == 0.0 {
        Vec2::zeros()
    } else {
        v / n
    }
}

/// `acos` as the printed comparisons see it: MATLAB compares the real part, which is 0 above
/// 1 and π below −1. NaN stays NaN, so every comparison with it is false.
#[inline]
fn acos_real(x: Real) -> Real {
    if x > 1.0 {
        0.0
    } else if x < -1.0 {
        std::f64::consts::PI
    } else {
        x.acos()
    }
}

/// One column of `ConfigurationFunction`/`Normalfunction` for an obstacle or ghost.
#[derive(Debug, Clone, Copy)]
struct Column {
    distance: Real,
    relative_velocity: Vec2,
    normal: Vec2,
    perpendicular: Vec2,
}

impl Column {
    fn new(position: Vec2, velocity: Vec2, robot_p: Vec2, robot_v: Vec2) -> Self {
        let difference = position - robot_p;
        let relative_velocity = velocity - robot_v;
        let distance = norm(difference);
        // `Normalfunction`, with the norm computed once (the same value `Force` computes again).
        let normal = difference / distance.max(0.001);
        Column { distance, relative_velocity, normal, perpendicular: vec2(normal.y, -normal.x) }
    }
}

/// The printed `Force`, `Gradients`, `EscapeForce` and the direction part of `Movement`, for
/// one step. Returns the control force.
pub(crate) fn step(
    cfg: &WilschutConfig,
    obs: &Observation<'_>,
    wall_ghost: Option<&Ghost>,
    decay: &mut [DecaySlot],
    diag: &mut Diagnostics,
) -> Vec2 {
    let p = obs.robot.position;
    let v = obs.robot.velocity;
    let robot_a_max = obs.limits.a_max;
    let amax = cfg.a_max.unwrap_or(robot_a_max);
    let (m, n, k) = (cfg.m, cfg.n, cfg.k);
    let (alpha_p, alpha_v, etha, rhor, rho0) = (cfg.alpha_p, cfg.alpha_v, cfg.eta, cfg.rho_r, cfg.rho_0);

    // ConfigurationFunction and Normalfunction, target column.
    let d_target = obs.target.position - p;
    let rv_target = obs.target.velocity - v;
    // Each norm is computed once; the printed code computes the same values again and again.
    let rhot = norm(d_target);
    let rv_norm = norm(rv_target);
    let n_target = d_target / rhot.max(0.001);
    let nvrt = if rv_norm != 0.0 { rv_target / rv_norm.max(0.001) } else { n_target };

    // Force: attraction.
    let fatt1 = (m * alpha_p * mpow(rhot, m - 1.0)) * n_target;
    let fatt2 = (n * alpha_v * mpow(rv_norm, n - 1.0)) * nvrt;

    // Force: repulsion, summed column by column (obstacles, then the wall ghost).
    let rhot_k = mpow(rhot, k);
    let rhot_k1 = mpow(rhot, k - 1.0);
    let (mut s1, mut s2, mut s3, mut s4) = (Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), Vec2::zeros());
    let mut s_decay = Vec2::zeros();
    let ghost_column = wall_ghost.map(|g| {
        // The ghost's "velocity" is read from its radius and weight columns (defect 8).
        Column::new(g.position, vec2(g.radius, g.weight), p, v)
    });
    let columns = obs.obstacles.iter().map(|o| Column::new(o.position, o.velocity, p, v)).chain(ghost_column);
    for (i, col) in columns.enumerate() {
        let rhos = col.distance;
        if rhos.is_nan() {
            continue;
        }
        let vro = ddot(col.relative_velocity, col.normal);
        // The printed test is `D < rho0 && vro < 0`. A receding obstacle fails it whatever D
        // is, and so does one whose D, computed with an upper bound of the braking distance,
        // is already out of range (rounding is monotone): neither needs the exact `pow`.
        let clear = rhos - rhor;
        let surely_out = vro >= 0.0 || clear - (vro * vro / (2.0 * amax)) * (1.0 + 1e-12) >= rho0;
        let mut active = false;
        let mut column_force = Vec2::zeros();
        let d = if surely_out { Real::INFINITY } else { clear - mpow(vro, 2.0) / (2.0 * amax) };
        if !surely_out && d < rho0 && vro < 0.0 {
            active = true;
            let vrop = ddot(col.relative_velocity, col.perpendicular);
            let d2 = mpow(d, 2.0);
            let f1 = ((-etha * rhot_k) / d) * col.normal;
            let f2 = ((etha * vro * vrop * rhot_k) / (rhos * amax * d2).max(1e-9)) * col.perpendicular;
            let f3 = (k * etha * ((1.0 / d.max(1e-9)) - 1.0 / rho0) * rhot_k1) * n_target;
            let f4 = ((etha * vro * rhot_k) / (amax * d2)) * col.normal;
            s1 += f1;
            s2 += f2;
            s3 += f3;
            s4 += f4;
            column_force = f1 + f2 + f3 + f4;
        }
        if let Some(d) = &cfg.decay {
            if let Some(slot) = decay.get_mut(i) {
                s_decay += slot.update(active, column_force, clear <= rho0, d.factor);
            }
        }
    }
    let mut frepp = s1 + s2 + s3;
    if cfg.decay.is_some() {
        frepp += s_decay;
    }
    let frepv = s4;
    let att_force = fatt1 + fatt2;
    let rep_force = frepp + frepv;

    // Gradients, with the inverse Hessian when asked for (the printed loop uses the identity).
    let modified_frep = if cfg.hessian {
        let ih = hessian_local(cfg, obs, wall_ghost, amax);
        let row1 = ih[(0, 0)] * frepp + ih[(0, 1)] * frepv;
        let row2 = ih[(1, 0)] * frepp + ih[(1, 1)] * frepv;
        row1 + row2
    } else {
        frepp + frepv
    };
    let mut gradient = (fatt1 + fatt2) + modified_frep;

    // EscapeForce.
    let fields = FieldForces { attractive: att_force, repulsive: rep_force, field: gradient };
    let target = TargetColumn { difference: d_target, relative_velocity: rv_target, distance: rhot };
    diag.escape = escape_force(cfg, obs, &fields, &target);
    if let Some(es) = diag.escape {
        gradient += es;
    }
    diag.attractive = att_force;
    diag.repulsive = rep_force;
    diag.field = gradient;

    // Newton direction (a misnomer: it is the field direction) and Movement.
    let nd = gradient / norm(gradient);
    let vmax = obs.limits.v_max;
    let speed = if cfg.landing_limit { vmax.min((2.0 * robot_a_max * rhot).sqrt()) } else { vmax };
    let vdes = speed * nd;
    let dv = -v + vdes;
    let tau0 = obs.limits.mass * robot_a_max;
    tau0 * (dv / norm(dv).max(0.000001))
}

/// The attractive and repulsive forces of a step and their sum (after the Hessian).
struct FieldForces {
    attractive: Vec2,
    repulsive: Vec2,
    field: Vec2,
}

/// The target's column: robot-to-target vector, relative velocity, distance.
struct TargetColumn {
    difference: Vec2,
    relative_velocity: Vec2,
    distance: Real,
}

/// The printed `EscapeForce`: the force it adds to the field this step, if any.
fn escape_force(cfg: &WilschutConfig, obs: &Observation<'_>, f: &FieldForces, t: &TargetColumn) -> Option<Vec2> {
    let p = obs.robot.position;
    let v = obs.robot.velocity;
    let (att_force, rep_force, gradient) = (f.attractive, f.repulsive, f.field);
    let (d_target, rv_target, rhot) = (t.difference, t.relative_velocity, t.distance);
    // The printed code evaluates A, B and C and then the closest obstacle every step; none has
    // a side effect, so they are evaluated only as far as the outcome needs.
    let a = || norm(gradient) / norm(rep_force) < cfg.escape.force_ratio;
    let b = || {
        let att_angle = acos_real(ddot(att_force, gradient) / (norm(att_force) * norm(gradient)));
        let rep_angle = acos_real(ddot(rep_force, gradient) / (norm(rep_force) * norm(gradient)));
        (att_angle - rep_angle).cos() < -cfg.escape.opposition_angle.cos()
    };
    let c = || rhot > cfg.escape.min_target_distance;
    if !(cfg.escape.enabled && !obs.obstacles.is_empty() && a() && b() && c()) {
        return None;
    }
    let mut rhos = Real::INFINITY;
    let mut q = 0;
    for (i, o) in obs.obstacles.iter().enumerate() {
        let dist = norm(o.position - p);
        if rhos > dist {
            rhos = dist;
            q = i;
        }
    }
    // `Re_velocities(:,q)` is one column early (defect 4): the target's for q = 1.
    let rv_q = if q == 0 { rv_target } else { obs.obstacles[q - 1].velocity - v };
    let n_q = normal(obs.obstacles[q].position - p);
    let vro = ddot(rv_q, n_q);
    // `vro^2/2*Robot(10)` is (vro²/2)·a_max (defect 3).
    let rhom = mpow(vro, 2.0) / 2.0 * obs.limits.a_max;
    let d_ot = (obs.obstacles[q].position - p) - d_target;
    if rhot <= norm(d_ot) {
        return None;
    }
    let n_frep = unit_direction(rep_force);
    let mut np_frep = vec2(n_frep.y, -n_frep.x);
    let angle = acos_real(ddot(v, np_frep) / (norm(v) * norm(np_frep)));
    if cfg.escape.flip_as_printed || angle > 0.5 * std::f64::consts::PI {
        np_frep = -np_frep;
    }
    // Hard-coded for the 5 m field (defect 6).
    let margin = cfg.escape.boundary_margin;
    if p.x < margin {
        np_frep.x = np_frep.x.abs();
    } else if p.x > 5.0 - margin {
        np_frep.x = -np_frep.x.abs();
    } else if p.y < margin {
        np_frep.y = np_frep.y.abs();
    } else if p.y > 5.0 - margin {
        np_frep.y = -np_frep.y.abs();
    }
    let z = norm(rep_force).ln() / 10f64.ln();
    Some((mpow(cfg.escape.weight_base, z) * (1.0 / mpow(rhos - cfg.rho_r - rhom, 2.0))) * np_frep)
}

/// The printed `Hessian_Local` (appendix pp. 69-71) with its lost correction reconstructed as
/// the golden oracle does: the Papalambros & Wilde shift by the largest root of
/// `det(H + βI) = 0` plus 0.1 when `det H <= 0`, then the inverse.
///
/// The entries are not the second derivatives of the potential (section 2.3 of
/// `equations.md`); the scalar products `(n_RT)'*n_RT` are kept where outer products were
/// probably meant. Ghost rows whose position is NaN are skipped, receding obstacles are not.
fn hessian_local(
    cfg: &WilschutConfig,
    obs: &Observation<'_>,
    wall_ghost: Option<&Ghost>,
    amax: Real,
) -> nalgebra::Matrix2<Real> {
    let p = obs.robot.position;
    let v = obs.robot.velocity;
    let (k, etha, rhor, rho0) = (cfg.k, cfg.eta, cfg.rho_r, cfg.rho_0);
    let d_target = obs.target.position - p;
    let rhot = norm(d_target);
    let nrt = d_target / rhot.max(0.001);
    let ghost_column = wall_ghost.map(|g| Column::new(g.position, vec2(g.radius, g.weight), p, v));
    let columns = obs.obstacles.iter().map(|o| Column::new(o.position, o.velocity, p, v)).chain(ghost_column);
    let (mut ha, mut hb, mut hd) = (0.0, 0.0, 0.0);
    // `X*(u)'*w` is evaluated left to right: the scalar scales the row, then `ddot`.
    let sdot = |x: Real, u: Vec2, w: Vec2| ddot(x * u, w);
    for col in columns {
        if col.normal.x.is_nan() && col.normal.y.is_nan() {
            continue;
        }
        let rhos = col.distance;
        let nro = col.normal;
        let vro = ddot(col.relative_velocity, nro);
        let rhom = mpow(vro, 2.0) / (2.0 * amax);
        let nrop = col.perpendicular;
        let vrop = ddot(col.relative_velocity, nrop);
        let dd = rhos - rhor - rhom;
        let (a, b, d) = if dd < rho0 {
            let a = sdot((k - 1.0) * k * etha * (1.0 / dd - 1.0 / rho0) * mpow(rhot, k - 2.0), nrt, nrt)
                + ((-k * etha * mpow(rhot, k - 1.0)) / mpow(dd, 2.0)) * (ddot(nrt, nro) + ddot(nro, nrt))
                + sdot(
                    (k * etha * vro * vrop * mpow(rhot, k - 1.0)) / (mpow(rhos, 2.0) * amax * mpow(dd, 2.0)),
                    nrt,
                    nrop,
                )
                + sdot((-k * etha * vro * vro * mpow(rhot, k - 1.0)) / (rhos * amax * mpow(dd, 2.0)), nrop, nrt)
                + sdot((2.0 * etha * mpow(rhot, k)) / mpow(dd, 3.0), nro, nro)
                + sdot(
                    (2.0 * etha * mpow(vro, 2.0) * mpow(vrop, 2.0) * mpow(rhot, k))
                        / (rhos * mpow(amax, 2.0) * mpow(dd, 3.0)),
                    nrop,
                    nrop,
                );
            let b = sdot((-k * etha * vro * mpow(rhot, k - 1.0)) / (amax * mpow(dd, 3.0)), nro, nrt)
                + sdot((2.0 * etha * mpow(rhot, k) * vro) / (amax * mpow(dd, 3.0)), nro, nro)
                + sdot((etha * vro * mpow(rhot, k)) / (rhos * amax * mpow(dd, 2.0)), nrop, nrop);
            let d = sdot(
                ((etha * mpow(rhot, k)) / (amax * mpow(dd, 2.0))) * (-1.0 + mpow(vro, 2.0) / (amax * dd)),
                nro,
                nro,
            );
            (a, b, d)
        } else {
            (0.0, 0.0, 0.0)
        };
        ha += a;
        hb += b;
        hd += d;
    }
    let (a, b, c, d) = (ha, hb, hb, hd);
    let mut h = nalgebra::Matrix2::new(a, b, c, d);
    if a * d - b * c <= 0.0 {
        // Largest root of β² + (a + d)β + (ad − bc) = 0.
        let disc = (a + d) * (a + d) - 4.0 * (a * d - b * c);
        let beta = (-(a + d) + disc.max(0.0).sqrt()) / 2.0;
        h += nalgebra::Matrix2::identity() * (beta + 0.1);
    }
    h.try_inverse().unwrap_or_else(nalgebra::Matrix2::identity)
}
