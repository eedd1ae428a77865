//! Circles through a cluster of returns.

use crate::math::{Real, Vec2};

/// A fitted circle and the RMS distance of the points from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    pub centre: Vec2,
    pub radius: Real,
    pub rms: Real,
}

/// Kåsa's circle before any residual is computed: its centre and radius, and the points' mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Algebraic {
    pub centre: Vec2,
    pub radius: Real,
    pub mean: Vec2,
}

/// Kåsa's algebraic fit (I. Kåsa, "A circle fitting procedure and its error analysis", IEEE
/// Trans. Instrum. Meas. 25, 1976): minimises Σ(x² + y² + D·x + E·y + F)², in coordinates about
/// the mean so the normal equations reduce to a 2 × 2 system. `None` for fewer than three
/// points or collinear ones.
#[must_use]
pub fn kasa(points: &[Vec2]) -> Option<Fit> {
    let a = kasa_circle(points)?;
    Some(Fit { centre: a.centre, radius: a.radius, rms: rms(points, a.centre, a.radius) })
}

/// [`kasa`] without the residual, for a caller that rejects most clusters on cheaper tests
/// first (`world`'s circles pipeline).
#[must_use]
pub fn kasa_circle(points: &[Vec2]) -> Option<Algebraic> {
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as Real;
    let mean = points.iter().fold(Vec2::zeros(), |s, p| s + p) / n;
    let (mut sxx, mut sxy, mut syy, mut sxz, mut syz, mut sz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for p in points {
        let (x, y) = (p.x - mean.x, p.y - mean.y);
        let z = x * x + y * y;
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
        sxz += x * z;
        syz += y * z;
        sz += z;
    }
    // With Σx = Σy = 0 the normal equations give F = −Σz/n and a 2 × 2 system for D, E.
    let det = sxx * syy - sxy * sxy;
    if det.abs() <= 1e-18 {
        return None;
    }
    let d = (-sxz * syy + syz * sxy) / det;
    let e = (-syz * sxx + sxz * sxy) / det;
    let f = -sz / n;
    let centre_rel = Vec2::new(-0.5 * d, -0.5 * e);
    let r2 = centre_rel.norm_squared() - f;
    if r2.is_nan() || r2 <= 0.0 {
        return None;
    }
    Some(Algebraic { centre: mean + centre_rel, radius: r2.sqrt(), mean })
}

/// The centre of a circle of known `radius` through `points`: Gauss-Newton on
/// Σ(|p − c| − radius)², from `start`. A lidar sees less than half of a cylinder, so a free
/// fit's centre wanders with the arc's noise; a settled track's radius pins it.
#[must_use]
pub fn known_radius(points: &[Vec2], radius: Real, start: Vec2) -> Fit {
    let mut c = start;
    for _ in 0..4 {
        // Normal equations JᵀJ·δ = −Jᵀr, with rᵢ = |pᵢ − c| − R and ∂rᵢ/∂c = −uᵢ.
        let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for p in points {
            let d = c - p;
            let len = d.norm();
            if len <= 1e-12 {
                continue;
            }
            let u = d / len;
            let r = len - radius;
            a11 += u.x * u.x;
            a12 += u.x * u.y;
            a22 += u.y * u.y;
            b1 -= u.x * r;
            b2 -= u.y * r;
        }
        let det = a11 * a22 - a12 * a12;
        if det.abs() <= 1e-12 {
            break;
        }
        let step = Vec2::new((b1 * a22 - b2 * a12) / det, (a11 * b2 - a12 * b1) / det);
        c += step;
        if step.norm_squared() < 1e-12 {
            break;
        }
    }
    Fit { centre: c, radius, rms: rms(points, c, radius) }
}

/// The RMS distance of `points` from the circle.
#[must_use]
pub fn rms(points: &[Vec2], centre: Vec2, radius: Real) -> Real {
    (points.iter().map(|p| ((p - centre).norm() - radius).powi(2)).sum::<Real>() / points.len() as Real).sqrt()
}
