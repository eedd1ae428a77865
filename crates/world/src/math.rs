//! The scalar and vector types, picked once for the whole toolkit.
//!
//! Every crate uses these aliases, so a change of precision or of linear-algebra library happens
//! here and nowhere else.

/// The scalar type: metres, seconds, kilograms, newtons.
pub type Real = f64;
/// A 2-vector: position, velocity, acceleration, force.
pub type Vec2 = nalgebra::Vector2<Real>;
/// A 2×2 matrix: the inertia matrix `M`, Hessians.
pub type Mat2 = nalgebra::Matrix2<Real>;

/// Shorthand for `Vec2::new(x, y)`.
#[inline]
#[must_use]
pub fn vec2(x: Real, y: Real) -> Vec2 {
    Vec2::new(x, y)
}

/// The two-norm as GNU Octave (and LAPACK's `dnrm2`) computes it: a scaled sum of squares.
///
/// It differs from `sqrt(x² + y²)` in the last bit now and then. The as-printed Wilschut
/// profile and the wall ghost use it so that they reproduce the report's M-files, run in
/// Octave, bit for bit; nothing else needs it. A NaN component gives NaN, as in Octave.
#[inline]
#[must_use]
pub fn scaled_norm(v: Vec2) -> Real {
    // Octave's accumulator (scale 0, sum 1; for each |t|: equal → sum += 1, larger → rescale,
    // smaller → add (t/scale)²) reduces, for two elements, to `big·√(1 + (small/big)²)`,
    // evaluated in the same order, so the result is the same to the bit.
    let (a, b) = (v.x.abs(), v.y.abs());
    let (big, small) = if a < b { (b, a) } else { (a, b) };
    if big == 0.0 {
        return if small.is_nan() { Real::NAN } else { 0.0 };
    }
    if small == big {
        // Octave's `sum += 1`: √2 exactly as `sqrt(2.0)`, and right for infinities too.
        return big * std::f64::consts::SQRT_2;
    }
    let r = small / big;
    big * (r * r + 1.0).sqrt()
}

/// The accumulator itself, as Octave's `norm_accumulator_2`; [`scaled_norm`] must agree with
/// it bit for bit.
#[cfg(test)]
fn octave_accumulator(v: Vec2) -> Real {
    let mut scale: Real = 0.0;
    let mut sum: Real = 1.0;
    for t in [v.x.abs(), v.y.abs()] {
        if scale == t {
            sum += 1.0;
        } else if scale < t {
            let r = scale / t;
            sum *= r * r;
            sum += 1.0;
            scale = t;
        } else if t != 0.0 {
            let r = t / scale;
            sum += r * r;
        }
    }
    scale * sum.sqrt()
}

/// `v / |v|`, or the zero vector for a zero (or non-finite-norm) vector.
#[inline]
#[must_use]
pub fn unit_or_zero(v: Vec2) -> Vec2 {
    let n = v.norm();
    if n > 0.0 && n.is_finite() {
        v / n
    } else {
        Vec2::zeros()
    }
}

/// The vector rotated a quarter turn clockwise: `[y, −x]`, the report's `n⊥`.
#[inline]
#[must_use]
pub fn perp_cw(v: Vec2) -> Vec2 {
    vec2(v.y, -v.x)
}

/// The vector rotated a quarter turn counter-clockwise: `[−y, x]`, the left of a motion.
#[inline]
#[must_use]
pub fn perp_ccw(v: Vec2) -> Vec2 {
    vec2(-v.y, v.x)
}

/// `true` when both components are finite.
#[inline]
#[must_use]
pub fn is_finite(v: Vec2) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

/// Scales `v` down to length `max` when it is longer; vectors within a relative `1e-12` of the
/// limit pass unchanged, so that a command computed as exactly `max` is not perturbed in its
/// last bits by a rescale.
#[inline]
#[must_use]
pub fn clamp_norm(v: Vec2, max: Real) -> Vec2 {
    let limit = max * (1.0 + 1e-12);
    // Compared squared, so that the common case (within the limit) takes no square root.
    if v.norm_squared() > limit * limit {
        v * (max / v.norm())
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_norm_matches_the_plain_norm_to_rounding() {
        for &(x, y) in &[(3.0, 4.0), (0.0, 0.0), (-1e-300, 1e-300), (1e300, 1e300), (0.1, -0.7)] {
            let v = vec2(x, y);
            let a = scaled_norm(v);
            let b = x.hypot(y);
            assert!((a - b).abs() <= 4.0 * f64::EPSILON * b, "{x},{y}: {a} vs {b}");
        }
        assert_eq!(scaled_norm(vec2(3.0, 4.0)), 5.0);
        assert!(scaled_norm(vec2(f64::NAN, 1.0)).is_nan());
        // The plain formula overflows here; the scaled one does not.
        assert!(scaled_norm(vec2(1e200, 1e200)).is_finite());
    }

    #[test]
    fn scaled_norm_is_the_octave_accumulator_to_the_bit() {
        let specials = [0.0, -0.0, 1.0, -1.0, 3.0, 1e-310, 1e308, f64::INFINITY, f64::NAN, 0.1, 0.7];
        for &x in &specials {
            for &y in &specials {
                let (a, b) = (scaled_norm(vec2(x, y)), octave_accumulator(vec2(x, y)));
                assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "({x}, {y}): {a} vs {b}");
            }
        }
        let mut state = 12345u64;
        for _ in 0..200_000 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let x = f64::from_bits(state >> 2) * if state & 1 == 0 { 1.0 } else { -1.0 };
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let y = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10.0;
            for v in [vec2(x, y), vec2(y, x), vec2(y, y * 0.5)] {
                let (a, b) = (scaled_norm(v), octave_accumulator(v));
                assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()), "{v:?}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn clamp_norm_leaves_short_and_rounding_level_vectors_alone() {
        let v = vec2(3.0, 4.0);
        assert_eq!(clamp_norm(v, 10.0), v);
        assert_eq!(clamp_norm(v, 5.0 * (1.0 - 1e-14)), v);
        let c = clamp_norm(v, 1.0);
        assert!((c.norm() - 1.0).abs() < 1e-15);
        assert!((c.x - 0.6).abs() < 1e-15);
    }

    #[test]
    fn perp_is_clockwise() {
        assert_eq!(perp_cw(vec2(1.0, 0.0)), vec2(0.0, -1.0));
        assert_eq!(perp_cw(vec2(0.0, 1.0)), vec2(1.0, 0.0));
    }
}
