//! The filter's per-step problem, solved exactly in closed form: the acceleration closest to
//! the planner's within a disc and a set of half-planes,
//!
//! `min |a − a₀|²  s.t.  nᵢᵀa ≥ bᵢ (i = 1..k),  |a| ≤ r`,
//!
//! and, when that set is empty, the least-violating acceleration: the one in the disc that
//! maximises the smallest slack `minᵢ (nᵢᵀa − bᵢ)`.
//!
//! The problem is two-dimensional and convex, so its optimum has at most two active
//! constraints: it is `a₀`, a projection on one line, the corner of two lines, or a point of
//! the circle with at most one active line. Every such candidate is tried, which is exact and
//! allocation-free, `O(k³)` in the binding constraints only (the far obstacles' constraints
//! hold on the whole disc and are never handed in).

use world::{Real, Vec2};

/// A half-plane `nᵀa ≥ b` with `|n| = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfPlane {
    pub normal: Vec2,
    pub bound: Real,
}

impl HalfPlane {
    #[inline]
    #[must_use]
    pub fn slack(&self, a: Vec2) -> Real {
        self.normal.dot(&a) - self.bound
    }
}

/// The answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    pub acceleration: Vec2,
    /// Whether every constraint holds (to a relative tolerance); otherwise `acceleration` is
    /// the least-violating one.
    pub feasible: bool,
    /// The smallest slack at the answer (negative when infeasible).
    pub worst_slack: Real,
}

/// Tolerance of the feasibility tests, relative to the disc's radius.
const TOL: Real = 1e-9;

fn worst(planes: &[HalfPlane], a: Vec2) -> Real {
    planes.iter().map(|h| h.slack(a)).fold(Real::INFINITY, Real::min)
}

fn admissible(planes: &[HalfPlane], r: Real, a: Vec2) -> bool {
    let tol = TOL * r.max(1.0);
    a.norm() <= r + tol && planes.iter().all(|h| h.slack(a) >= -tol)
}

/// The point of two lines `nᵢᵀa = bᵢ`, `nⱼᵀa = bⱼ`, if they are not parallel.
fn corner(a: &HalfPlane, b: &HalfPlane) -> Option<Vec2> {
    let det = a.normal.x * b.normal.y - a.normal.y * b.normal.x;
    if det.abs() < 1e-12 {
        return None;
    }
    Some(Vec2::new(
        (a.bound * b.normal.y - b.bound * a.normal.y) / det,
        (a.normal.x * b.bound - b.normal.x * a.bound) / det,
    ))
}

/// The points where the line `nᵀa = b` meets the circle `|a| = r`.
fn on_circle(normal: Vec2, bound: Real, r: Real) -> [Option<Vec2>; 2] {
    let n2 = normal.norm_squared();
    if n2 == 0.0 {
        return [None, None];
    }
    let foot = normal * (bound / n2);
    let rest = r * r - foot.norm_squared();
    if rest < 0.0 {
        return [None, None];
    }
    let along = Vec2::new(-normal.y, normal.x) * (rest / n2).sqrt();
    [Some(foot + along), Some(foot - along)]
}

/// The closest admissible acceleration to `a0` (first clipped to the disc), or the
/// least-violating one when none is admissible.
#[must_use]
pub fn solve(a0: Vec2, r: Real, planes: &[HalfPlane]) -> Solution {
    let a0 = world::math::clamp_norm(a0, r);
    if admissible(planes, r, a0) {
        return Solution { acceleration: a0, feasible: true, worst_slack: worst(planes, a0) };
    }
    let mut best: Option<(Real, Vec2)> = None;
    let mut consider = |a: Vec2| {
        if admissible(planes, r, a) {
            let d = (a - a0).norm_squared();
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, a));
            }
        }
    };
    for (i, h) in planes.iter().enumerate() {
        consider(a0 + h.normal * (-h.slack(a0)));
        for p in on_circle(h.normal, h.bound, r).into_iter().flatten() {
            consider(p);
        }
        for g in &planes[i + 1..] {
            if let Some(c) = corner(h, g) {
                consider(c);
            }
        }
    }
    match best {
        Some((_, a)) => Solution { acceleration: a, feasible: true, worst_slack: worst(planes, a) },
        None => least_violating(r, planes),
    }
}

/// The most binding constraints the least-violating search looks at: infeasible steps are
/// rare, and the search is `O(k⁴)`.
pub const LEAST_VIOLATING_MAX: usize = 12;

/// `max_a minᵢ (nᵢᵀa − bᵢ)` over the disc: the optimum of this linear programme in `(a, t)`
/// sits on the circle with one or two equal slacks, or inside with three.
#[must_use]
pub fn least_violating(r: Real, planes: &[HalfPlane]) -> Solution {
    let planes = &planes[..planes.len().min(LEAST_VIOLATING_MAX)];
    let mut best = (Real::NEG_INFINITY, Vec2::zeros());
    let mut consider = |a: Vec2| {
        if a.norm() <= r * (1.0 + TOL) {
            let w = worst(planes, a);
            if w > best.0 {
                best = (w, a);
            }
        }
    };
    for (i, h) in planes.iter().enumerate() {
        consider(h.normal * r);
        for (j, g) in planes.iter().enumerate().skip(i + 1) {
            // Equal slacks: (nᵢ − nⱼ)ᵀa = bᵢ − bⱼ.
            let diff = HalfPlane { normal: h.normal - g.normal, bound: h.bound - g.bound };
            for p in on_circle(diff.normal, diff.bound, r).into_iter().flatten() {
                consider(p);
            }
            for k in planes.iter().skip(j + 1) {
                let other = HalfPlane { normal: h.normal - k.normal, bound: h.bound - k.bound };
                if let Some(c) = corner(&diff, &other) {
                    consider(c);
                }
            }
        }
    }
    Solution { acceleration: best.1, feasible: false, worst_slack: best.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use world::math::vec2;

    fn plane(angle: Real, bound: Real) -> HalfPlane {
        HalfPlane { normal: vec2(angle.cos(), angle.sin()), bound }
    }

    /// The best of a fine polar grid of the disc, for comparison.
    fn brute_force(a0: Vec2, r: Real, planes: &[HalfPlane]) -> (Option<Real>, Real) {
        let mut best: Option<Real> = None;
        let mut best_worst = Real::NEG_INFINITY;
        for i in 0..=400 {
            for j in 0..720 {
                let rho = r * i as Real / 400.0;
                let th = j as Real * std::f64::consts::TAU / 720.0;
                let a = vec2(rho * th.cos(), rho * th.sin());
                let w = worst(planes, a);
                best_worst = best_worst.max(w);
                if w >= 0.0 {
                    let d = (a - a0).norm();
                    best = Some(best.map_or(d, |b: Real| b.min(d)));
                }
            }
        }
        (best, best_worst)
    }

    #[test]
    fn one_half_plane_projects_and_the_disc_clips() {
        let s = solve(vec2(0.0, 0.0), 5.0, &[plane(0.0, 2.0)]);
        assert!(s.feasible && (s.acceleration - vec2(2.0, 0.0)).norm() < 1e-12);
        // The projection leaves the disc: the answer is where the line meets the circle.
        let s = solve(vec2(-4.0, 4.0), 5.0, &[plane(0.0, 3.0)]);
        let clipped = vec2(-4.0, 4.0) * (5.0 / 32f64.sqrt());
        assert!(s.feasible && (s.acceleration - vec2(3.0, clipped.y)).norm() < 1e-9, "{s:?}");
        // A projection that leaves the disc ends where the line meets the circle.
        let s = solve(vec2(0.0, 5.0), 5.0, &[plane(0.0, 3.0)]);
        assert!(s.feasible && (s.acceleration - vec2(3.0, 4.0)).norm() < 1e-9, "{s:?}");
        // Beyond the disc: infeasible, and the least violating is the full push along n.
        let s = solve(vec2(0.0, 0.0), 5.0, &[plane(1.0, 6.0)]);
        assert!(!s.feasible && (s.acceleration - 5.0 * vec2(1f64.cos(), 1f64.sin())).norm() < 1e-9);
        assert!((s.worst_slack + 1.0).abs() < 1e-9);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn the_closed_form_matches_a_grid_search(
            ax in -6.0..6.0f64, ay in -6.0..6.0f64,
            raw in proptest::collection::vec((0.0..std::f64::consts::TAU, -6.0..4.0f64), 1..5),
        ) {
            let planes: Vec<HalfPlane> = raw.iter().map(|&(t, b)| plane(t, b)).collect();
            let a0 = vec2(ax, ay);
            let s = solve(a0, 5.0, &planes);
            let (grid, grid_worst) = brute_force(world::math::clamp_norm(a0, 5.0), 5.0, &planes);
            if s.feasible {
                prop_assert!(admissible(&planes, 5.0, s.acceleration));
                let d = (s.acceleration - world::math::clamp_norm(a0, 5.0)).norm();
                // The grid's best is admissible too, so it cannot beat the optimum.
                if let Some(g) = grid { prop_assert!(d <= g + 1e-9, "closed form {d} vs grid {g}"); }
            } else {
                prop_assert!(grid.is_none(), "infeasible, yet the grid found a point");
                prop_assert!(s.worst_slack >= grid_worst - 1e-9, "least violating {} vs grid {grid_worst}", s.worst_slack);
            }
        }
    }
}
