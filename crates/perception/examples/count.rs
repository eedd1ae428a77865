//! Runs one of the benchmarked operations N times, for counting its instructions under
//! callgrind without criterion's own work: `cargo run --release --example count -- OP N`,
//! OP one of `update`, `obstacles`, `field`, `tracker`.

use perception::{Costmap, CostmapConfig, DistanceField, ScanView, Tracker, TrackerConfig, Vec2};

#[path = "../benches/common/mod.rs"]
mod common;
use common::{posts, scan};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (op, n) =
        (args.get(1).map_or("update", String::as_str), args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100));
    let robot = Vec2::new(0.0, 0.0);
    let (ranges, directions) = scan(robot, &posts());
    let view = ScanView { origin: robot, ranges: &ranges, directions: &directions };
    let mut map = Costmap::new(CostmapConfig::default());
    map.reset(robot);
    map.update(robot, view, |_| false);
    let cells = map.obstacle_layer().cells().to_vec();
    let mut field = DistanceField::default();
    field.compute(120, 0.05, Vec2::new(-3.0, -3.0), &cells, perception::cost::LETHAL_OBSTACLE);
    let movers: Vec<(Vec2, f64)> =
        (0..20).map(|k| (Vec2::new(2.5 + 1.2 * (k % 5) as f64, -6.0 + 3.0 * (k / 5) as f64), 0.2)).collect();
    let (mranges, mdirections) = scan(robot, &movers);
    let spacing = 2.0 * 2.35619 / 719.0;
    let mut tracker = Tracker::new(TrackerConfig::default());
    for _ in 0..10 {
        tracker.update(robot, &mranges, &mdirections, spacing, 1.0 / 16.0);
    }
    for _ in 0..n {
        match op {
            "update" => map.update(robot, view, |_| false),
            "obstacles" => map.update_obstacles(robot, view, |_| false),
            "field" => field.compute(120, 0.05, Vec2::new(-3.0, -3.0), &cells, perception::cost::LETHAL_OBSTACLE),
            "tracker" => tracker.update(robot, &mranges, &mdirections, spacing, 1.0 / 16.0),
            other => panic!("no operation {other}"),
        }
    }
    println!("{op} x{n}: {} occupied cells, {} tracks", map.occupied().len(), tracker.tracks().len());
}
