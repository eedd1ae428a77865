//! The scene both the benchmark and the instruction-count example measure: the BARN lidar's
//! 720 beams over 270° among rows of 0.075 m posts.

use perception::Vec2;

/// Exact ranges from `origin` to circles, for beams over 270°.
pub fn scan(origin: Vec2, circles: &[(Vec2, f64)]) -> (Vec<f64>, Vec<Vec2>) {
    let beams = 720;
    let (first, spacing) = (-2.35619, 2.0 * 2.35619 / 719.0);
    let mut ranges = Vec::with_capacity(beams);
    let mut directions = Vec::with_capacity(beams);
    for i in 0..beams {
        let a: f64 = first + spacing * i as f64;
        let d = Vec2::new(a.cos(), a.sin());
        let mut best = f64::INFINITY;
        for &(c, r) in circles {
            let m = c - origin;
            let b = m.dot(&d);
            let disc = b * b - (m.norm_squared() - r * r);
            if disc >= 0.0 && b - disc.sqrt() > 0.0 {
                best = best.min(b - disc.sqrt());
            }
        }
        ranges.push(if best <= 30.0 { best } else { f64::INFINITY });
        directions.push(d);
    }
    (ranges, directions)
}

pub fn posts() -> Vec<(Vec2, f64)> {
    let mut v = Vec::new();
    for k in 0..40 {
        let x = -3.0 + 0.15 * k as f64;
        v.push((Vec2::new(x, 1.2), 0.075));
        v.push((Vec2::new(x, -1.5), 0.075));
    }
    for k in 0..20 {
        v.push((Vec2::new(2.0, -1.5 + 0.15 * k as f64), 0.075));
    }
    v
}
