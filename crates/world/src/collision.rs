//! Swept collision detection: the closest approach of the robot to an obstacle during a step.
//!
//! Over a step the robot follows `p(t) = p₀ + v₀t + ½at²` (the position update of the
//! report's `Movement`, exactly) and an obstacle `c(t) = c₀ + v_o t`. Checking only the
//! samples lets a fast obstacle jump over the robot between them; here the minimum of
//! `|c(t) − p(t)|` over the whole step is found exactly (to rounding).

use crate::math::{Real, Vec2};

/// The relative motion over one step: `d(t) = a + b·t + c·t²`, `t ∈ [0, dt]`.
#[derive(Debug, Clone, Copy)]
pub struct RelativeMotion {
    pub a: Vec2,
    pub b: Vec2,
    pub c: Vec2,
    pub dt: Real,
}

impl RelativeMotion {
    /// Robot from `p0` with velocity `v0` and constant acceleration `acc`; obstacle from `c0`
    /// at constant velocity `vo`.
    #[must_use]
    pub fn new(p0: Vec2, v0: Vec2, acc: Vec2, c0: Vec2, vo: Vec2, dt: Real) -> Self {
        RelativeMotion { a: c0 - p0, b: vo - v0, c: -0.5 * acc, dt }
    }

    #[inline]
    fn at(&self, t: Real) -> Vec2 {
        self.a + self.b * t + self.c * (t * t)
    }

    /// A cheap lower bound of the distance over the step (triangle inequality).
    #[inline]
    #[must_use]
    pub fn distance_lower_bound(&self) -> Real {
        self.a.norm() - self.b.norm() * self.dt - self.c.norm() * self.dt * self.dt
    }

    /// A tighter lower bound: the closest approach of the straight chord `a + b·t`, less the
    /// most the curved path can depart from it, `|c|·dt²`.
    #[inline]
    #[must_use]
    pub fn chord_lower_bound(&self) -> Real {
        let bb = self.b.norm_squared();
        let t = if bb > 0.0 { (-self.a.dot(&self.b) / bb).clamp(0.0, self.dt) } else { 0.0 };
        (self.a + self.b * t).norm() - self.c.norm() * self.dt * self.dt
    }

    /// The smallest distance over `[0, dt]`.
    ///
    /// `|d|²` is a quartic whose derivative `g(t) = d·d'` is a cubic. The roots of `g'` (a
    /// quadratic) split the interval into pieces where `g` is monotone; each piece holds at
    /// most one root of `g`, found by bisection. The minimum is at an end point or at one of
    /// those roots.
    #[must_use]
    pub fn min_distance(&self) -> Real {
        let (a, b, c) = (self.a, self.b, self.c);
        // g(t) = g0 + g1 t + g2 t² + g3 t³
        let g0 = a.dot(&b);
        let g1 = 2.0 * a.dot(&c) + b.dot(&b);
        let g2 = 3.0 * b.dot(&c);
        let g3 = 2.0 * c.dot(&c);
        let g = |t: Real| g0 + t * (g1 + t * (g2 + t * g3));

        let mut cuts = [0.0, self.dt, self.dt, self.dt];
        let mut n_cuts = 1;
        // g'(t) = g1 + 2 g2 t + 3 g3 t²
        for r in quadratic_roots(3.0 * g3, 2.0 * g2, g1).into_iter().flatten() {
            if r > 0.0 && r < self.dt {
                cuts[n_cuts] = r;
                n_cuts += 1;
            }
        }
        cuts[n_cuts] = self.dt;
        n_cuts += 1;
        cuts[..n_cuts].sort_by(|x, y| x.total_cmp(y));

        let mut best = self.at(0.0).norm().min(self.at(self.dt).norm());
        for w in cuts[..n_cuts].windows(2) {
            let (mut lo, mut hi) = (w[0], w[1]);
            let (glo, ghi) = (g(lo), g(hi));
            // A minimum of |d|² is where g crosses from negative to positive.
            if !(glo < 0.0 && ghi > 0.0) {
                continue;
            }
            // 44 halvings take the bracket below 1e-13 of the step, far finer than a distance
            // needs.
            for _ in 0..44 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if g(mid) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            best = best.min(self.at(0.5 * (lo + hi)).norm());
        }
        best
    }
}

/// Real roots of `a t² + b t + c = 0` (a linear equation when `a = 0`).
fn quadratic_roots(a: Real, b: Real, c: Real) -> [Option<Real>; 2] {
    if a == 0.0 {
        return if b == 0.0 { [None, None] } else { [Some(-c / b), None] };
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return [None, None];
    }
    // The numerically stable pair.
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let r1 = q / a;
    let r2 = if q != 0.0 { c / q } else { r1 };
    [Some(r1), Some(r2)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    fn brute(m: &RelativeMotion) -> Real {
        (0..=100_000).map(|i| m.at(m.dt * i as Real / 100_000.0).norm()).fold(Real::INFINITY, Real::min)
    }

    #[test]
    fn a_fast_obstacle_between_two_samples_is_caught() {
        // 4 m/s obstacle crossing a resting robot: 0.0625 m before and 0.0625 m after, 1/32 s.
        let m = RelativeMotion::new(
            Vec2::zeros(),
            Vec2::zeros(),
            Vec2::zeros(),
            vec2(-0.0625, 0.01),
            vec2(4.0, 0.0),
            1.0 / 32.0,
        );
        assert!(m.at(0.0).norm() > 0.06 && m.at(m.dt).norm() > 0.06);
        assert!((m.min_distance() - 0.01).abs() < 1e-12);
    }

    #[test]
    fn curved_robot_paths_agree_with_brute_force() {
        let cases = [
            (vec2(0.0, 0.0), vec2(3.0, 0.5), vec2(-5.0, 2.0), vec2(0.3, 0.2), vec2(-2.0, 1.0), 0.1),
            (vec2(1.0, 1.0), vec2(0.0, 4.0), vec2(5.0, 0.0), vec2(1.2, 1.3), vec2(0.0, 0.0), 0.05),
            (vec2(0.0, 0.0), vec2(0.0, 0.0), vec2(0.0, 0.0), vec2(1.0, 0.0), vec2(0.0, 0.0), 0.03125),
            (vec2(-1.0, 0.5), vec2(2.0, -1.0), vec2(-3.0, 4.0), vec2(-0.8, 0.45), vec2(1.0, -2.0), 0.2),
        ];
        for (p, v, acc, c, vo, dt) in cases {
            let m = RelativeMotion::new(p, v, acc, c, vo, dt);
            let exact = m.min_distance();
            let b = brute(&m);
            assert!(exact <= b + 1e-12, "exact {exact} above brute {b}");
            assert!(b - exact < 1e-8, "exact {exact} vs brute {b}");
            assert!(m.distance_lower_bound() <= exact + 1e-12);
            assert!(m.chord_lower_bound() <= exact + 1e-12);
            assert!(m.chord_lower_bound() >= m.distance_lower_bound() - 1e-12);
        }
    }
}
