//! The target function, the barrier functions and the Newton direction (report 3, 3.1,
//! appendix A.1; `equations.md` 3.1-3.4).

use world::{Mat2, Real, Vec2};

/// The shape of a barrier in `s = |p − c|² − R²` (m²), which is positive outside.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BarrierShape {
    /// `B = w / s`: the classical inverse barrier, the form of the appendix's `AddObs`
    /// (`PenaltyFactor/(−Boundary)`, infinite inside).
    #[default]
    Inverse,
    /// `B = w · (exp(1/s) − 1)`, `s` in m²: the report's remark (3.1) that the barrier
    /// functions "increase exponentially". Far from the disc it is the inverse barrier to
    /// first order; at the surface it grows as `e^{1/s}`.
    Exponential,
}

impl BarrierShape {
    /// `φ(s)`, `φ'(s)`, `φ''(s)` for `s > 0`; not finite where `e^{1/s}` overflows.
    #[inline]
    fn derivatives(self, s: Real) -> (Real, Real, Real) {
        let s2 = s * s;
        match self {
            BarrierShape::Inverse => (1.0 / s, -1.0 / s2, 2.0 / (s2 * s)),
            BarrierShape::Exponential => {
                let e = (1.0 / s).exp();
                (e - 1.0, -e / s2, e * (1.0 / (s2 * s2) + 2.0 / (s2 * s)))
            }
        }
    }
}

/// A weighted barrier around a disc of radius `reach` (obstacle radius plus the robot's):
/// `B = weight · φ(|p − c|² − reach²)`, infinite inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Barrier {
    pub centre: Vec2,
    pub reach: Real,
    pub weight: Real,
    pub shape: BarrierShape,
}

impl Barrier {
    /// An inverse barrier (the default shape).
    #[must_use]
    pub fn inverse(centre: Vec2, reach: Real, weight: Real) -> Self {
        Barrier { centre, reach, weight, shape: BarrierShape::Inverse }
    }

    /// `s = |p − c|² − R²`, positive outside.
    #[inline]
    #[must_use]
    pub fn margin(&self, p: Vec2) -> Real {
        (p - self.centre).norm_squared() - self.reach * self.reach
    }

    /// `B(p)`, `+∞` inside (where the report's `AddObs` sets the value to `inf`).
    #[must_use]
    pub fn value(&self, p: Vec2) -> Real {
        let s = self.margin(p);
        if s <= 0.0 {
            Real::INFINITY
        } else {
            self.weight * self.shape.derivatives(s).0
        }
    }

    /// `∇B = w φ'(s) ∇s` and `∇²B = w (φ''(s) ∇s ∇sᵀ + 2 φ'(s) I)` with `∇s = 2(p − c)`;
    /// `None` inside, or so close to the surface that they overflow (the robot is then
    /// treated as inside: the direction is straight out).
    #[inline]
    #[must_use]
    pub fn gradient_hessian(&self, p: Vec2) -> Option<(Vec2, Mat2)> {
        let r = p - self.centre;
        let s = r.norm_squared() - self.reach * self.reach;
        if s <= 0.0 {
            return None;
        }
        if self.shape == BarrierShape::Inverse {
            // Written out, in the order of operations the results were blessed with.
            let s2 = s * s;
            let g = (-2.0 * self.weight / s2) * r;
            let h = self.weight * (Mat2::identity() * (-2.0 / s2) + (r * r.transpose()) * (8.0 / (s2 * s)));
            return Some((g, h));
        }
        self.shaped_gradient_hessian(r, s)
    }

    /// The other shapes' derivatives, through `φ'` and `φ''`; `s > 0`.
    #[inline(never)]
    fn shaped_gradient_hessian(&self, r: Vec2, s: Real) -> Option<(Vec2, Mat2)> {
        let (_, d1, d2) = self.shape.derivatives(s);
        if !(d1.is_finite() && d2.is_finite()) {
            return None;
        }
        let g = (2.0 * self.weight * d1) * r;
        let h = self.weight * (Mat2::identity() * (2.0 * d1) + (r * r.transpose()) * (4.0 * d2));
        Some((g, h))
    }
}

/// The scaled target function `T_s = w_t ‖p − p_T‖²` with `w_t = 1/ρ_t^q` evaluated at
/// `frozen_at` and held constant (Mouton's "mathematically incorrect" derivative, eq. 19).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetFunction {
    pub target: Vec2,
    pub weight: Real,
}

impl TargetFunction {
    #[must_use]
    pub fn frozen_at(frozen_at: Vec2, target: Vec2, exponent: Real) -> Self {
        let rho = (target - frozen_at).norm();
        let weight = if rho <= 0.0 {
            1.0
        } else if exponent == 1.0 {
            1.0 / rho
        } else {
            rho.powf(-exponent)
        };
        TargetFunction { target, weight }
    }

    #[must_use]
    pub fn value(&self, p: Vec2) -> Real {
        self.weight * (p - self.target).norm_squared()
    }

    /// `∇T_s = 2 w_t (p − p_T)`, `∇²T_s = 2 w_t I`.
    #[must_use]
    pub fn gradient_hessian(&self, p: Vec2) -> (Vec2, Mat2) {
        (2.0 * self.weight * (p - self.target), Mat2::identity() * (2.0 * self.weight))
    }
}

/// Sylvester's criterion for a symmetric 2×2 matrix: both leading minors positive. The
/// determinant alone is not enough: a negative definite matrix has a positive determinant.
#[must_use]
pub fn is_positive_definite(h: &Mat2) -> bool {
    h[(0, 0)] > 0.0 && h.determinant() > 0.0
}

/// The Papalambros & Wilde correction (report A.2-A.4): when `H` is not positive definite,
/// add `(β* + ε) I`, with `β*` the largest root of `det(H + βI) = 0`; the smallest eigenvalue
/// of the result is then exactly `ε`. A positive definite `H` is returned unchanged.
#[must_use]
pub fn positive_definite_correction(h: Mat2, margin: Real) -> Mat2 {
    if is_positive_definite(&h) {
        return h;
    }
    let (a, b, c, d) = (h[(0, 0)], h[(0, 1)], h[(1, 0)], h[(1, 1)]);
    // β² + (a + d)β + (ad − bc) = 0; for symmetric H the discriminant is (a − d)² + 4b².
    let disc = ((a - d) * (a - d) + 4.0 * b * c).max(0.0);
    let beta = (-(a + d) + disc.sqrt()) / 2.0;
    h + Mat2::identity() * (beta + margin)
}

/// The Newton direction `−H̃⁻¹ ∇f`, or `None` when it is not defined (zero gradient).
#[must_use]
pub fn newton_direction(gradient: Vec2, hessian: Mat2, margin: Real) -> Option<Vec2> {
    let h = positive_definite_correction(hessian, margin);
    let n = -(h.try_inverse()? * gradient);
    (n.norm() > 0.0 && n.x.is_finite() && n.y.is_finite()).then_some(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use world::math::vec2;

    fn lambda_min(h: &Mat2) -> Real {
        h.symmetric_eigenvalues().iter().copied().fold(Real::INFINITY, Real::min)
    }

    #[test]
    fn the_correction_leaves_exactly_the_margin_and_spares_definite_matrices() {
        let mut seed = 1u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 20.0 - 10.0
        };
        for _ in 0..1000 {
            let (a, b, d) = (rnd(), rnd(), rnd());
            let h = Mat2::new(a, b, b, d);
            let c = positive_definite_correction(h, 0.1);
            if lambda_min(&h) > 0.0 {
                assert_eq!(c, h);
            } else {
                assert!((lambda_min(&c) - 0.1).abs() < 1e-9, "{h:?} -> {c:?}");
            }
        }
    }

    #[test]
    fn sylvester_not_the_determinant() {
        let negative_definite = Mat2::new(-2.0, 0.0, 0.0, -3.0);
        assert!(negative_definite.determinant() > 0.0);
        assert!(!is_positive_definite(&negative_definite));
        assert!(is_positive_definite(&Mat2::new(2.0, 1.0, 1.0, 2.0)));
        assert!(!is_positive_definite(&Mat2::new(1.0, 2.0, 2.0, 1.0)));
    }

    #[test]
    fn barrier_derivatives_match_finite_differences() {
        for shape in [BarrierShape::Inverse, BarrierShape::Exponential] {
            barrier_derivatives_of(Barrier { centre: vec2(1.0, 2.0), reach: 0.6, weight: 0.7, shape });
        }
        // The inverse barrier's closed form, as `AddObs` writes it.
        let b = Barrier::inverse(vec2(1.0, 2.0), 0.6, 0.7);
        let p = vec2(0.0, 0.5);
        assert!((b.value(p) - 0.7 / ((p - b.centre).norm_squared() - 0.36)).abs() < 1e-15);
        // Right at the surface the exponential barrier overflows and counts as inside.
        let e = Barrier { shape: BarrierShape::Exponential, ..b };
        assert!(e.gradient_hessian(vec2(1.0, 2.6 + 1e-6)).is_none());
        assert!(b.gradient_hessian(vec2(1.0, 2.6 + 1e-6)).is_some());
    }

    fn barrier_derivatives_of(b: Barrier) {
        let h = 1e-5;
        for p in [vec2(0.0, 0.0), vec2(1.9, 2.4), vec2(1.0, 2.8), vec2(-0.4, 3.1)] {
            let (g, hess) = b.gradient_hessian(p).unwrap();
            for i in 0..2 {
                let e = if i == 0 { vec2(h, 0.0) } else { vec2(0.0, h) };
                let fd = (b.value(p + e) - b.value(p - e)) / (2.0 * h);
                assert!((fd - g[i]).abs() < 1e-6 * (1.0 + g.norm()), "gradient {i} at {p:?}: {fd} vs {}", g[i]);
                let (gp, _) = b.gradient_hessian(p + e).unwrap();
                let (gm, _) = b.gradient_hessian(p - e).unwrap();
                let col = (gp - gm) / (2.0 * h);
                assert!((col - hess.column(i)).norm() < 1e-5 * (1.0 + hess.norm()), "hessian column {i} at {p:?}");
            }
        }
        assert_eq!(b.value(vec2(1.0, 2.0)), Real::INFINITY);
        assert!(b.gradient_hessian(vec2(1.2, 2.1)).is_none());
    }

    #[test]
    fn target_function_derivatives_and_the_frozen_weight() {
        let t = TargetFunction::frozen_at(vec2(0.0, 0.0), vec2(4.0, 4.0), 1.0);
        assert!((t.weight - 1.0 / 32f64.sqrt()).abs() < 1e-15);
        let p = vec2(1.0, 0.5);
        let (g, hess) = t.gradient_hessian(p);
        let h = 1e-6;
        let fd = vec2(
            (t.value(p + vec2(h, 0.0)) - t.value(p - vec2(h, 0.0))) / (2.0 * h),
            (t.value(p + vec2(0.0, h)) - t.value(p - vec2(0.0, h))) / (2.0 * h),
        );
        assert!((fd - g).norm() < 1e-8);
        assert_eq!(hess, Mat2::identity() * (2.0 * t.weight));
    }

    #[test]
    fn with_no_obstacle_the_newton_direction_points_at_the_target() {
        for &(p, q) in &[(vec2(0.0, 0.0), 1.0), (vec2(3.5, 1.0), 2.0), (vec2(4.5, 4.5), 0.0)] {
            let target = vec2(4.0, 4.0);
            let t = TargetFunction::frozen_at(p, target, q);
            let (g, h) = t.gradient_hessian(p);
            let n = newton_direction(g, h, 0.1).unwrap();
            assert!((n - (target - p)).norm() < 1e-12, "{n:?}");
        }
    }
}
