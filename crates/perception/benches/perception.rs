//! The costmap, the distance transform and the tracker on a BARN-like scan: 720 beams over
//! 270° from a robot among rows of 0.075 m posts, on a 6 m window of 0.05 m cells.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use perception::{Costmap, CostmapConfig, DistanceField, ScanView, Tracker, TrackerConfig, Vec2};

/// Exact ranges from `origin` to circles, for beams over 270°.
fn scan(origin: Vec2, circles: &[(Vec2, f64)]) -> (Vec<f64>, Vec<Vec2>) {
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

fn posts() -> Vec<(Vec2, f64)> {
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

fn bench(c: &mut Criterion) {
    let robot = Vec2::new(0.0, 0.0);
    let circles = posts();
    let (ranges, directions) = scan(robot, &circles);
    let view = ScanView { origin: robot, ranges: &ranges, directions: &directions };
    let mut map = Costmap::new(CostmapConfig::default());
    map.reset(robot);
    map.update(robot, view, |_| false);
    c.bench_function("costmap/update (720 beams, 6 m at 0.05 m)", |b| {
        b.iter(|| map.update(black_box(robot), view, |_| false));
    });
    c.bench_function("costmap/update_obstacles (the layers that remember)", |b| {
        b.iter(|| map.update_obstacles(black_box(robot), view, |_| false));
    });
    let cells = map.obstacle_layer().cells().to_vec();
    let mut field = DistanceField::default();
    c.bench_function("distance transform (120 x 120)", |b| {
        b.iter(|| {
            field.compute(120, 0.05, Vec2::new(-3.0, -3.0), black_box(&cells), perception::cost::LETHAL_OBSTACLE)
        });
    });
    // Twenty movers of 0.5 m about the robot, each seen as an arc.
    let movers: Vec<(Vec2, f64)> =
        (0..20).map(|k| (Vec2::new(2.5 + 1.2 * (k % 5) as f64, -6.0 + 3.0 * (k / 5) as f64), 0.2)).collect();
    let (ranges, directions) = scan(robot, &movers);
    let mut tracker = Tracker::new(TrackerConfig::default());
    for _ in 0..10 {
        tracker.update(robot, &ranges, &directions, 2.0 * 2.35619 / 719.0, 1.0 / 16.0);
    }
    c.bench_function("tracker/update (20 tracks)", |b| {
        b.iter(|| tracker.update(black_box(robot), &ranges, &directions, 2.0 * 2.35619 / 719.0, 1.0 / 16.0));
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
