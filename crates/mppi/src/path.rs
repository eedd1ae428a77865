//! The local path the path critics follow, as Nav2's controller hands its critics one: the
//! global path (a guided planner's, else the straight line to the target) from the point
//! nearest the robot, resampled every `resolution` and cut `prune_distance` ahead.

use world::{Real, Vec2};

/// The path of one cycle; its memory is kept from cycle to cycle.
#[derive(Debug, Clone, Default)]
pub struct LocalPath {
    pub points: Vec<Vec2>,
    /// Each point's direction of travel (the last point's: the last segment's).
    pub yaws: Vec<Real>,
    /// Arc length from the first point, m.
    pub lengths: Vec<Real>,
    /// Whether a point is clear of obstacles (Nav2's `path_pts_valid`).
    pub valid: Vec<bool>,
    /// The pruned path's length (Nav2's `local_path_length`), m.
    pub length: Real,
}

impl LocalPath {
    /// Reserves memory for a path of `prune / resolution` points.
    pub fn reserve(&mut self, prune: Real, resolution: Real) {
        let n = (prune / resolution).ceil() as usize + 3;
        for v in [&mut self.yaws, &mut self.lengths] {
            v.clear();
            v.reserve(n);
        }
        self.points.clear();
        self.points.reserve(n);
        self.valid.clear();
        self.valid.reserve(n);
    }

    /// The local path of `global` (at least one point) for a robot at `robot`.
    pub fn build(&mut self, robot: Vec2, global: &[Vec2], resolution: Real, prune: Real) {
        self.points.clear();
        self.lengths.clear();
        self.yaws.clear();
        let (start_segment, start) = nearest_on(global, robot);
        self.points.push(start);
        self.lengths.push(0.0);
        let mut walked = 0.0;
        let mut at = start;
        // Marks by number, so that rounding neither drops nor adds the last one.
        let mut mark = 1u32;
        let limit = prune + 1e-9 * resolution;
        'segments: for k in start_segment..global.len().saturating_sub(1) {
            let b = global[k + 1];
            let seg = b - at;
            let len = seg.norm();
            if len <= 0.0 {
                at = b;
                continue;
            }
            let dir = seg / len;
            // Marks on this segment, at whole multiples of `resolution` of the walk.
            loop {
                let next = Real::from(mark) * resolution;
                if next > walked + len + 1e-12 || next > limit {
                    break;
                }
                self.points.push(at + dir * (next - walked));
                self.lengths.push(next);
                mark += 1;
            }
            walked += len;
            at = b;
            if walked >= prune {
                break 'segments;
            }
        }
        // The path's end, when it lies within the pruned reach and between marks.
        if walked < prune && self.lengths.last().is_some_and(|l| walked - l > 1e-9) {
            self.points.push(at);
            self.lengths.push(walked);
        }
        self.length = walked.min(prune);
        let n = self.points.len();
        for i in 0..n {
            let d = if i + 1 < n {
                self.points[i + 1] - self.points[i]
            } else if i > 0 {
                self.points[i] - self.points[i - 1]
            } else {
                Vec2::zeros()
            };
            let yaw = if d == Vec2::zeros() { self.yaws.last().copied().unwrap_or(0.0) } else { d.y.atan2(d.x) };
            self.yaws.push(yaw);
        }
    }

    /// Marks each point clear or not by `clear`.
    pub fn mark(&mut self, clear: impl Fn(Vec2) -> bool) {
        self.valid.clear();
        self.valid.extend(self.points.iter().map(|p| clear(*p)));
    }

    #[must_use]
    pub fn len(&self) -> usize {
        self.points.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// The segment of `polyline` nearest `p`, and the nearest point on it (the first of a tie).
fn nearest_on(polyline: &[Vec2], p: Vec2) -> (usize, Vec2) {
    if polyline.len() < 2 {
        return (0, polyline.first().copied().unwrap_or(p));
    }
    let mut best = (Real::INFINITY, 0, polyline[0]);
    for (k, s) in polyline.windows(2).enumerate() {
        let ab = s[1] - s[0];
        let l2 = ab.norm_squared();
        let t = if l2 > 0.0 { ((p - s[0]).dot(&ab) / l2).clamp(0.0, 1.0) } else { 0.0 };
        let q = s[0] + ab * t;
        let d = (q - p).norm_squared();
        if d < best.0 {
            best = (d, k, q);
        }
    }
    (best.1, best.2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_path_is_marked_every_resolution_and_pruned() {
        let mut p = LocalPath::default();
        p.reserve(2.0, 0.05);
        p.build(Vec2::new(0.0, 0.1), &[Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)], 0.05, 2.0);
        assert_eq!(p.len(), 41);
        assert!((p.points[40] - Vec2::new(2.0, 0.0)).norm() < 1e-9);
        assert!((p.length - 2.0).abs() < 1e-12);
        assert!(p.yaws.iter().all(|y| y.abs() < 1e-12));
        // Near its end the path ends at the end.
        p.build(Vec2::new(9.0, 0.0), &[Vec2::new(0.0, 0.0), Vec2::new(9.93, 0.0)], 0.05, 2.0);
        assert!((p.points.last().unwrap().x - 9.93).abs() < 1e-12 && (p.length - 0.93).abs() < 1e-9);
    }

    #[test]
    fn a_bent_path_turns_with_its_corner() {
        let mut p = LocalPath::default();
        p.reserve(2.0, 0.1);
        let global = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 5.0)];
        p.build(Vec2::new(0.5, -0.2), &global, 0.1, 2.0);
        assert!((p.points[0] - Vec2::new(0.5, 0.0)).norm() < 1e-12, "from the nearest point");
        let last = *p.points.last().unwrap();
        assert!((last - Vec2::new(1.0, 1.5)).norm() < 1e-9, "{last:?}");
        assert!((p.yaws.last().unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        for w in p.lengths.windows(2) {
            assert!((w[1] - w[0] - 0.1).abs() < 1e-9);
        }
    }
}
