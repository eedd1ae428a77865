//! The costmap, the distance transform and the tracker on a BARN-like scan: 720 beams over
//! 270° from a robot among rows of 0.075 m posts, on a 6 m window of 0.05 m cells.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use perception::{Costmap, CostmapConfig, DistanceField, ScanView, Tracker, TrackerConfig, Vec2};

mod common;
use common::{posts, scan};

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
