//! The corrected profile: exact negative gradients of Wilschut's potential, and each defect
//! of the printed code fixed (see the crate docs for the list).
//!
//! The potential (report eqs. 64-67, `equations.md` section 2.1):
//!
//! ```text
//! U(p, v)  = α_p ρ_t^m + α_v |v_T − v|^n + Σ_i w_i η ρ_t^k (1/D_i − 1/ρ_0)   (v_RO,i > 0, 0 < D_i < ρ_0)
//! D_i      = ρ_s,i − ρ_R,i − v_RO,i² / (2 a_max)
//! ```
//!
//! with `w_i = 1` for real obstacles and the ghost's weight for the wall ghost. The force is
//! `F = −∇_p U − ∇_v U`; [`Potential`] evaluates both gradients separately.

use ghosts::Ghost;
use nalgebra::{Matrix2, Matrix4, SymmetricEigen, Vector4};
use world::math::perp_cw;
use world::{Observation, Real, Vec2};

use crate::config::{EscapeWeight, HessianForm, WilschutConfig};
use crate::decay::DecaySlot;
use crate::path::{PathShape, SweptPath};
use crate::Diagnostics;

/// The four parts of the field force at one state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForceParts {
    /// `F_att,p = −∇_p U_att`.
    pub att_p: Vec2,
    /// `F_att,v = −∇_v U_att`.
    pub att_v: Vec2,
    /// `Σ −∇_p U_rep,i`.
    pub rep_p: Vec2,
    /// `Σ −∇_v U_rep,i`.
    pub rep_v: Vec2,
    /// `Σ −∇_p U_path,i`, the swept-path repulsion (zero unless `swept_path` is on).
    pub path: Vec2,
    /// The obstacle (index among real obstacles, or `None` for the wall ghost) inside whose
    /// braking distance the robot is, `D ≤ 0` while approaching: Ge & Cui's "collision
    /// unavoidable". The one with the smallest `D` is kept.
    pub unavoidable: Option<Unavoidable>,
}

/// A collision judged unavoidable by the potential.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unavoidable {
    pub obstacle: Option<usize>,
    pub clearance_after_braking: Real,
    /// The robot's velocity relative to that obstacle, `v − v_i`.
    pub relative_velocity: Vec2,
}

/// One repelling body: a real obstacle or a weighted ghost.
#[derive(Debug, Clone, Copy)]
struct Body {
    position: Vec2,
    velocity: Vec2,
    /// Combined radius `ρ_R` for this body.
    reach: Real,
    weight: Real,
}

impl Body {
    fn swept_path(&self) -> SweptPath {
        SweptPath { position: self.position, velocity: self.velocity, reach: self.reach }
    }
}

/// Per-body terms of the repulsion at one state.
#[derive(Debug, Clone, Copy)]
struct Terms {
    /// Unit vector robot → body.
    n: Vec2,
    /// Centre distance and its inverse (0 at the centre).
    rho_s: Real,
    inv_rho_s: Real,
    /// Approach speed `v_RO = (v − v_i)·n`, positive when approaching.
    v_ro: Real,
    /// Perpendicular relative velocity `(v − v_i) − v_RO n`.
    w: Vec2,
    /// Effective clearance `D`.
    d: Real,
}

/// Wilschut's potential around one observation, as a function of the robot's state.
#[derive(Debug, Clone, Copy)]
pub struct Potential<'a> {
    cfg: &'a WilschutConfig,
    obs: &'a Observation<'a>,
    ghost: Option<&'a Ghost>,
    extra_ghosts: &'a [Ghost],
    a_max: Real,
}

impl<'a> Potential<'a> {
    /// The potential with the planner's constants `cfg`, the world `obs` (target, obstacles,
    /// limits) and the wall ghost, if any. The robot's state in `obs` only decides whether the
    /// wall ghost acts (from inside the field); pass the state to each method.
    #[must_use]
    pub fn new(cfg: &'a WilschutConfig, obs: &'a Observation<'a>, ghost: Option<&'a Ghost>) -> Self {
        Potential { cfg, obs, ghost, extra_ghosts: &[], a_max: cfg.a_max.unwrap_or(obs.limits.a_max) }
    }

    /// The same potential with more ghosts: the fallback ghosts of a robot that got stuck.
    #[must_use]
    pub fn with_ghosts(mut self, ghosts: &'a [Ghost]) -> Self {
        self.extra_ghosts = ghosts;
        self
    }

    fn reach(&self, radius: Real) -> Real {
        let combined = if self.cfg.rho_r_fixed { self.cfg.rho_r } else { radius + self.obs.limits.radius };
        combined + self.cfg.safety_margin
    }

    /// Every repelling body: the real obstacles, then the wall ghost when it has a place and a
    /// non-zero weight, then the fallback ghosts. A ghost is an ordinary static obstacle with
    /// its own radius and weight.
    fn bodies(&self) -> impl Iterator<Item = (Option<usize>, Body)> + '_ {
        let real = self.obs.obstacles.iter().enumerate().map(|(i, o)| {
            (Some(i), Body { position: o.position, velocity: o.velocity, reach: self.reach(o.radius), weight: 1.0 })
        });
        // From outside the field the velocity ray crosses a wall on its way back in, and a
        // ghost there would bar the way home: the wall ghost acts only from inside.
        let inside = self.obs.field.is_none_or(|f| f.contains(self.obs.robot.position));
        let wall = self.ghost.filter(|g| inside && g.is_placed() && g.weight > 0.0);
        let ghosts = wall.into_iter().chain(self.extra_ghosts.iter().filter(|g| g.is_placed() && g.weight > 0.0));
        let as_body = |g: &Ghost| {
            (
                None,
                Body { position: g.position, velocity: Vec2::zeros(), reach: self.reach(g.radius), weight: g.weight },
            )
        };
        real.chain(ghosts.map(as_body))
    }

    #[inline]
    fn terms(&self, body: &Body, p: Vec2, v: Vec2) -> Terms {
        let diff = body.position - p;
        let rho_s = diff.norm();
        // One division per body: the loop over obstacles is bound by its latency.
        let inv_rho_s = if rho_s > 0.0 { 1.0 / rho_s } else { 0.0 };
        let n = diff * inv_rho_s;
        let rel = v - body.velocity;
        let v_ro = rel.dot(&n);
        let w = rel - v_ro * n;
        let d = rho_s - body.reach - v_ro * v_ro * (0.5 / self.a_max);
        Terms { n, rho_s, inv_rho_s, v_ro, w, d }
    }

    fn in_range(&self, t: &Terms) -> bool {
        t.v_ro > 0.0 && t.d < self.cfg.rho_0
    }

    /// `U(p, v)`, or `None` where it is undefined (a collision judged unavoidable).
    #[must_use]
    pub fn value(&self, p: Vec2, v: Vec2) -> Option<Real> {
        let c = self.cfg;
        let tp = self.obs.target.position - p;
        let tv = self.obs.target.velocity - v;
        let rho_t = tp.norm();
        let mut u = c.alpha_p * rho_t.powf(c.m) + c.alpha_v * tv.norm().powf(c.n);
        let g = rho_t.powf(c.k);
        for (_, body) in self.bodies() {
            let t = self.terms(&body, p, v);
            if self.in_range(&t) {
                if t.d <= 0.0 {
                    return None;
                }
                u += body.weight * c.eta * g * (1.0 / t.d - 1.0 / c.rho_0);
            }
        }
        if let Some(shape) = PathShape::of(c) {
            u += g * self
                .bodies()
                .filter_map(|(_, body)| shape.evaluate(&body.swept_path(), p))
                .map(|e| e.0)
                .sum::<Real>();
        }
        Some(u)
    }

    /// The force parts at state `(p, v)`, calling `each(index, active, force, in_zone)` for
    /// every body (index = position in the body list: obstacles, then the ghost).
    pub fn forces_with(&self, p: Vec2, v: Vec2, mut each: impl FnMut(usize, bool, Vec2, bool)) -> ForceParts {
        let c = self.cfg;
        let tp = self.obs.target.position - p;
        let tv = self.obs.target.velocity - v;
        let rho_t = tp.norm();
        let n_rt = if rho_t > 0.0 { tp / rho_t } else { Vec2::zeros() };
        let speed_t = tv.norm();
        let n_vrt = if speed_t > 0.0 { tv / speed_t } else { Vec2::zeros() };
        let mut parts = ForceParts {
            att_p: c.m * c.alpha_p * pow_or_zero(rho_t, c.m - 1.0) * n_rt,
            att_v: c.n * c.alpha_v * pow_or_zero(speed_t, c.n - 1.0) * n_vrt,
            ..ForceParts::default()
        };
        let g = pow_or_zero(rho_t, c.k);
        let g_k1 = c.k * pow_or_zero(rho_t, c.k - 1.0);
        for (slot, (index, body)) in self.bodies().enumerate() {
            let t = self.terms(&body, p, v);
            let active = self.in_range(&t);
            let mut force = Vec2::zeros();
            if active && t.d <= 0.0 {
                let keep = parts.unavoidable.is_none_or(|u| t.d < u.clearance_after_braking);
                if keep {
                    parts.unavoidable = Some(Unavoidable {
                        obstacle: index,
                        clearance_after_braking: t.d,
                        relative_velocity: v - body.velocity,
                    });
                }
            } else if active {
                let eta = body.weight * c.eta;
                let inv_d = 1.0 / t.d;
                let inv_d2 = inv_d * inv_d;
                let inv_a = 1.0 / self.a_max;
                let f_a = -eta * g * inv_d2 * t.n;
                // inv_rho_s is 0 at an obstacle's centre, where the term has no direction.
                let f_b = (eta * g * t.v_ro * inv_d2 * t.inv_rho_s * inv_a) * t.w;
                let f_c = eta * g_k1 * (inv_d - 1.0 / c.rho_0) * n_rt;
                let f_v = (-eta * g * t.v_ro * inv_d2 * inv_a) * t.n;
                parts.rep_p += f_a + f_b + f_c;
                parts.rep_v += f_v;
                force = f_a + f_b + f_c + f_v;
            }
            each(slot, active && t.d > 0.0, force, t.rho_s - body.reach <= c.rho_0);
        }
        // A loop of its own, so that the option costs nothing when it is off.
        if let Some(shape) = PathShape::of(c) {
            for (_, body) in self.bodies() {
                // Scaled by `ρ_t^k` like the repulsion, so that it keeps its weight against
                // the attraction far from the target and vanishes at it.
                if let Some((value, force)) = shape.evaluate(&body.swept_path(), p) {
                    parts.path += g * force + value * g_k1 * n_rt;
                }
            }
        }
        parts
    }

    /// The force parts at state `(p, v)`.
    #[must_use]
    pub fn forces(&self, p: Vec2, v: Vec2) -> ForceParts {
        self.forces_with(p, v, |_, _, _, _| {})
    }

    /// The Hessian of the repulsive potential in `(p, v)`, a symmetric 4×4 matrix
    /// `[U_pp U_pv; U_vp U_vv]` (`equations.md` section 2.3, the true blocks).
    #[must_use]
    pub fn repulsive_hessian(&self, p: Vec2, v: Vec2) -> Matrix4<Real> {
        let c = self.cfg;
        let a = self.a_max;
        let tp = self.obs.target.position - p;
        let rho_t = tp.norm();
        let n_rt = if rho_t > 0.0 { tp / rho_t } else { Vec2::zeros() };
        let g = rho_t.powf(c.k);
        let g_p = -c.k * pow_or_zero(rho_t, c.k - 1.0) * n_rt;
        let i2 = Matrix2::identity();
        let g_pp = if rho_t > 0.0 {
            c.k * rho_t.powf(c.k - 2.0) * ((i2 - n_rt * n_rt.transpose()) + (c.k - 1.0) * n_rt * n_rt.transpose())
        } else {
            Matrix2::zeros()
        };
        let mut h = Matrix4::zeros();
        for (_, body) in self.bodies() {
            let t = self.terms(&body, p, v);
            if !self.in_range(&t) || t.d <= 0.0 || t.rho_s <= 0.0 {
                continue;
            }
            let eta = body.weight * c.eta;
            let n = t.n;
            let w = t.w;
            let proj = i2 - n * n.transpose();
            let f = 1.0 / t.d - 1.0 / c.rho_0;
            let f1 = -1.0 / (t.d * t.d);
            let f2 = 2.0 / (t.d * t.d * t.d);
            let d_p = -n + (t.v_ro / (a * t.rho_s)) * w;
            let d_v = -(t.v_ro / a) * n;
            let d_pp = proj / t.rho_s
                - (w * w.transpose() - t.v_ro * (n * w.transpose() + w * n.transpose() + t.v_ro * proj))
                    / (a * t.rho_s * t.rho_s);
            let d_pv = (w * n.transpose() + t.v_ro * proj) / (a * t.rho_s);
            let d_vv = -(n * n.transpose()) / a;
            let u_pp = eta
                * (f * g_pp
                    + f1 * (g_p * d_p.transpose() + d_p * g_p.transpose())
                    + g * (f2 * d_p * d_p.transpose() + f1 * d_pp));
            let u_pv = eta * (f1 * g_p * d_v.transpose() + g * (f2 * d_p * d_v.transpose() + f1 * d_pv));
            let u_vv = eta * g * (f2 * d_v * d_v.transpose() + f1 * d_vv);
            for r in 0..2 {
                for s in 0..2 {
                    h[(r, s)] += u_pp[(r, s)];
                    h[(r, s + 2)] += u_pv[(r, s)];
                    h[(s + 2, r)] += u_pv[(r, s)];
                    h[(r + 2, s + 2)] += u_vv[(r, s)];
                }
            }
        }
        h
    }
}

/// `x^y`, with `0^0 = 1` and `0^y = 0` for `y > 0`, so that a force whose unit vector is
/// undefined (robot at the target) comes out as zero rather than NaN.
#[inline]
fn pow_or_zero(x: Real, y: Real) -> Real {
    if y == 1.0 {
        x
    } else if y == 0.0 {
        1.0
    } else if y == 2.0 {
        x * x
    } else {
        x.powf(y)
    }
}

/// The Papalambros & Wilde correction, for a symmetric matrix of any size: if `H` is not
/// positive definite, shift it by `(−λ_min + ε) I`, which leaves the smallest eigenvalue at
/// exactly `ε`. Returns the corrected matrix's eigen-decomposition.
#[must_use]
pub fn positive_definite_shift(h: Matrix4<Real>, margin: Real) -> SymmetricEigen<Real, nalgebra::U4> {
    let mut eig = SymmetricEigen::new(h);
    let lambda_min = eig.eigenvalues.iter().copied().fold(Real::INFINITY, Real::min);
    if lambda_min <= 0.0 {
        let shift = -lambda_min + margin;
        eig.eigenvalues.iter_mut().for_each(|l| *l += shift);
    }
    eig
}

/// The report's scalarised 2×2 Hessian in `(p, v)` from the true 4×4 one (the trace of
/// each block), shifted to positive definite with its smallest eigenvalue at `margin`, and
/// inverted. The identity when nothing is in range (a zero matrix shifts to `margin·I`,
/// whose inverse scales the repulsion, which is zero then anyway).
#[must_use]
pub fn scalarised_inverse(h: &Matrix4<Real>, margin: Real) -> Matrix2<Real> {
    let a = h[(0, 0)] + h[(1, 1)];
    let b = h[(0, 2)] + h[(1, 3)];
    let d = h[(2, 2)] + h[(3, 3)];
    // Eigenvalues of the symmetric [a b; b d].
    let mean = 0.5 * (a + d);
    let radius = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let lambda_min = mean - radius;
    let shift = if lambda_min <= 0.0 { -lambda_min + margin } else { 0.0 };
    let m = Matrix2::new(a + shift, b, b, d + shift);
    m.try_inverse().unwrap_or_else(Matrix2::identity)
}

/// State the corrected escape force keeps between steps.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct EscapeMemory {
    /// The sideways direction chosen when the escape switched on.
    direction: Vec2,
    /// Steps the escape stays on without its conditions.
    hold: u32,
}

pub(crate) fn step(
    cfg: &WilschutConfig,
    obs: &Observation<'_>,
    ghost: Option<&Ghost>,
    fallback: &[Ghost],
    decay: &mut [DecaySlot],
    escape: &mut EscapeMemory,
    diag: &mut Diagnostics,
) -> Vec2 {
    let p = obs.robot.position;
    let v = obs.robot.velocity;
    let potential = Potential::new(cfg, obs, ghost).with_ghosts(fallback);
    let mut decaying = Vec2::zeros();
    let parts = potential.forces_with(p, v, |slot, active, force, in_zone| {
        if let Some(d) = &cfg.decay {
            if let Some(s) = decay.get_mut(slot) {
                decaying += s.update(active, force, in_zone, d.factor);
            }
        }
    });
    let tau0 = obs.limits.tau0;
    diag.emergency_brake = false;
    diag.escape = None;
    diag.attractive = parts.att_p + parts.att_v;
    diag.repulsive = parts.rep_p + parts.rep_v + decaying + parts.path;

    // Ge & Cui: inside the braking distance the potential is undefined; brake at full force
    // against the relative velocity.
    if let Some(u) = parts.unavoidable {
        diag.emergency_brake = true;
        diag.field = Vec2::zeros();
        *escape = EscapeMemory::default();
        let rel = u.relative_velocity;
        let speed = rel.norm();
        return if speed > 0.0 { -tau0 * rel / speed } else { Vec2::zeros() };
    }

    let repulsive = if cfg.hessian {
        let h = potential.repulsive_hessian(p, v);
        // The Hessian is that of Ge & Cui's repulsion; the other terms pass unscaled.
        let scaled = match cfg.hessian_form {
            HessianForm::Full => {
                let eig = positive_definite_shift(h, cfg.hessian_margin);
                let rhs = Vector4::new(parts.rep_p.x, parts.rep_p.y, parts.rep_v.x, parts.rep_v.y);
                let step = eig.eigenvectors * (eig.eigenvectors.transpose() * rhs).component_div(&eig.eigenvalues);
                Vec2::new(step[0] + step[2], step[1] + step[3])
            }
            HessianForm::Scalarised => {
                let inv = scalarised_inverse(&h, cfg.hessian_margin);
                // Eq. (80): [1 1] · H⁻¹ · [F_rep,p; F_rep,v].
                (inv[(0, 0)] + inv[(1, 0)]) * parts.rep_p + (inv[(0, 1)] + inv[(1, 1)]) * parts.rep_v
            }
        };
        scaled + decaying + parts.path
    } else {
        diag.repulsive
    };
    let mut field = diag.attractive + repulsive;
    if cfg.escape.enabled {
        if let Some(es) = escape_force(cfg, obs, &potential, diag.attractive, diag.repulsive, field, escape) {
            field += es;
            diag.escape = Some(es);
        }
    }
    diag.field = field;

    let rho_t = (obs.target.position - p).norm();
    let mut v_star = if cfg.landing_limit {
        obs.limits.v_max.min((2.0 * obs.limits.a_max * rho_t).sqrt())
    } else {
        obs.limits.v_max
    };
    if let Some(f) = &cfg.force_speed {
        // Report 9.1: a small field force should give a small acceleration; here, a small
        // desired speed, so that nearly cancelled forces do not drive the robot at full speed.
        v_star *= (field.norm() / f.scale).min(1.0);
    }
    let desired = v_star * field / (field.norm() + cfg.direction_epsilon);
    let error = desired - v;
    tau0 * error / error.norm().max(1e-6)
}

/// The escape force of report section 6.3, with the printed defects fixed:
/// - condition (82) compares the attractive and repulsive forces directly (signed angles):
///   they must be within `π − opposition_angle` of opposite;
/// - the closest obstacle is the one with the smallest surface clearance, with its own
///   relative velocity and the braking distance `v_RO²/(2 a_max)`;
/// - the field-edge margins are measured from the field's edges;
/// - the weight is `gain · |F_rep|`: scale-free, so that the sideways force dominates the
///   nearly cancelled field by the same factor whatever `η` and the distances are. The
///   printed `|F_rep|² / D²` has units of force²/m² and, once the square in `F_a` is
///   restored, is too weak to leave the three-obstacle pocket of section 8.2.2;
/// - once on, the escape keeps its side (it follows `F_rep` round, but never flips) and
///   stays on for `hold_time`, so that it does not chatter on and off at the edge of its
///   conditions and drop the robot back into the minimum.
fn escape_force(
    cfg: &WilschutConfig,
    obs: &Observation<'_>,
    potential: &Potential<'_>,
    attractive: Vec2,
    repulsive: Vec2,
    field: Vec2,
    memory: &mut EscapeMemory,
) -> Option<Vec2> {
    let e = &cfg.escape;
    let p = obs.robot.position;
    let rep_norm = repulsive.norm();
    if rep_norm == 0.0 || obs.obstacles.is_empty() {
        *memory = EscapeMemory::default();
        return None;
    }
    let rho_t = (obs.target.position - p).norm();
    let att_norm = attractive.norm();
    let ratio = field.norm() / rep_norm < e.force_ratio;
    let opposed = || att_norm > 0.0 && attractive.dot(&repulsive) / (att_norm * rep_norm) < e.opposition_angle.cos();
    let far_from_target = rho_t > e.min_target_distance;
    // The closest obstacle (smallest surface clearance) is needed only when the other
    // conditions hold, or for the printed weight.
    let closest = || {
        obs.obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| (i, (o.position - p).norm() - potential.reach(o.radius)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    };
    let triggered = ratio
        && far_from_target
        && opposed()
        && closest().is_some_and(|(q, _)| rho_t > (obs.obstacles[q].position - obs.target.position).norm());
    if !triggered && memory.hold == 0 {
        *memory = EscapeMemory::default();
        return None;
    }

    let mut side = perp_cw(repulsive / rep_norm);
    let reference = if memory.direction != Vec2::zeros() { memory.direction } else { obs.robot.velocity };
    if side.dot(&reference) < 0.0 {
        side = -side;
    }
    // Near a wall the escape turns away from it; a robot not told the walls cannot.
    if let Some(f) = obs.field {
        let m = e.boundary_margin;
        if p.x < f.left + m {
            side.x = side.x.abs();
        } else if p.x > f.right - m {
            side.x = -side.x.abs();
        }
        if p.y < f.bottom + m {
            side.y = side.y.abs();
        } else if p.y > f.top - m {
            side.y = -side.y.abs();
        }
    }
    if triggered {
        memory.hold = (e.hold_time / obs.dt).round() as u32;
    } else {
        memory.hold -= 1;
    }
    memory.direction = side;
    let weight = match e.weight {
        EscapeWeight::Relative => e.gain * rep_norm,
        EscapeWeight::Printed => {
            let (closest, closest_clearance) = closest()?;
            let o = &obs.obstacles[closest];
            let v_ro = (obs.robot.velocity - o.velocity).dot(&(o.position - p).normalize());
            let d = closest_clearance - v_ro * v_ro / (2.0 * potential.a_max);
            rep_norm.powf(e.weight_base.log10()) / (d * d)
        }
    };
    Some(weight * side)
}
