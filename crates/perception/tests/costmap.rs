//! The costmap's parts against brute force and against Nav2's numbers.

mod common;

use common::{allocations, beams, cast, Counting, Rng};
use perception::costmap::inflated_cost;
use perception::raytrace::{fill_along, traverse};
use perception::{cost, Costmap, CostmapConfig, DistanceField, Grid, ScanView, Vec2};

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Whether the segment `a → b` passes through the inside of the unit cell `(i, j)` (slabs).
fn crosses(a: Vec2, b: Vec2, i: i64, j: i64) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (start, delta, lo) in [(a.x, d.x, i as f64), (a.y, d.y, j as f64)] {
        if delta == 0.0 {
            if start <= lo || start >= lo + 1.0 {
                return false;
            }
            continue;
        }
        let (u, v) = ((lo - start) / delta, (lo + 1.0 - start) / delta);
        t0 = t0.max(u.min(v));
        t1 = t1.min(u.max(v));
    }
    t0 < t1
}

#[test]
fn raytrace_visits_exactly_the_cells_a_brute_force_finds() {
    let mut rng = Rng(7);
    for _ in 0..2000 {
        let a = Vec2::new(rng.range(-20.0, 20.0), rng.range(-20.0, 20.0));
        let b = Vec2::new(rng.range(-20.0, 20.0), rng.range(-20.0, 20.0));
        let mut visited = Vec::new();
        traverse(a, b, |x, y| {
            visited.push((x, y));
            true
        });
        let end = (b.x.floor() as i64, b.y.floor() as i64);
        let mut expected = Vec::new();
        for j in (a.y.min(b.y).floor() as i64)..=(a.y.max(b.y).floor() as i64) {
            for i in (a.x.min(b.x).floor() as i64)..=(a.x.max(b.x).floor() as i64) {
                if (i, j) != end && crosses(a, b, i, j) {
                    expected.push((i, j));
                }
            }
        }
        let mut sorted = visited.clone();
        sorted.sort_unstable_by_key(|&(x, y)| (y, x));
        sorted.dedup();
        assert_eq!(sorted.len(), visited.len(), "no cell twice");
        assert_eq!(sorted, expected, "{a:?} → {b:?}");
        // In order: each cell touches the one before by a side.
        for w in visited.windows(2) {
            assert_eq!((w[0].0 - w[1].0).abs() + (w[0].1 - w[1].1).abs(), 1);
        }
        // Filling a window along the segment sets exactly the crossed cells inside it.
        let (n, origin) = (24usize, (-12i64, -8i64));
        let mut cells = vec![0u8; n * n];
        fill_along(&mut cells, n, origin, a, b, 1);
        let inside =
            |&(x, y): &(i64, i64)| (0..n as i64).contains(&(x - origin.0)) && (0..n as i64).contains(&(y - origin.1));
        let want: Vec<(i64, i64)> = expected.iter().copied().filter(inside).collect();
        let got: Vec<(i64, i64)> = (0..n * n)
            .filter(|&i| cells[i] == 1)
            .map(|i| ((i % n) as i64 + origin.0, (i / n) as i64 + origin.1))
            .collect();
        assert_eq!(got, want, "fill {a:?} → {b:?}");
    }
}

#[test]
fn the_distance_transform_is_exact_against_brute_force() {
    let mut rng = Rng(11);
    let mut field = DistanceField::default();
    for case in 0..60 {
        let n = 1 + (rng.next_u64() % 40) as usize;
        let density = [0.0, 0.002, 0.02, 0.2, 0.9][case % 5];
        let occupied: Vec<bool> = (0..n * n).map(|_| rng.uniform() < density).collect();
        field.compute(n, 0.05, Vec2::new(-1.0, 2.0), &occupied, true);
        let sites: Vec<usize> = (0..n * n).filter(|&i| occupied[i]).collect();
        for i in 0..n * n {
            let (x, y) = ((i % n) as i64, (i / n) as i64);
            let d2 = |s: usize| {
                let (sx, sy) = ((s % n) as i64, (s / n) as i64);
                ((x - sx).pow(2) + (y - sy).pow(2)) as f64
            };
            let best = sites.iter().map(|&s| d2(s)).fold(f64::INFINITY, f64::min);
            assert_eq!(field.squared_cells(i), best, "case {case}, cell {i}");
            match field.nearest_index(i) {
                Some(s) => assert!(occupied[s] && d2(s) == best),
                None => assert!(sites.is_empty()),
            }
        }
    }
}

#[test]
fn the_nearest_cell_anywhere_is_within_a_cell_diagonal_and_its_gradient_is_the_distances() {
    let mut rng = Rng(5);
    let (n, res, corner) = (60, 0.05, Vec2::new(-1.5, -1.5));
    let occupied: Vec<bool> = (0..n * n).map(|_| rng.uniform() < 0.01).collect();
    let mut field = DistanceField::default();
    field.compute(n, res, corner, &occupied, true);
    let centres: Vec<Vec2> = (0..n * n)
        .filter(|&i| occupied[i])
        .map(|i| corner + Vec2::new((i % n) as f64 + 0.5, (i / n) as f64 + 0.5) * res)
        .collect();
    let truth = |p: Vec2| centres.iter().map(|c| (p - c).norm()).fold(f64::INFINITY, f64::min);
    for _ in 0..3000 {
        let p = Vec2::new(rng.range(-1.5, 1.5), rng.range(-1.5, 1.5));
        let near = field.nearest(p).unwrap();
        let t = truth(p);
        assert!(near.distance >= t - 1e-12 && near.distance < t + res * 2f64.sqrt(), "{p:?}: {} vs {t}", near.distance);
        assert!((near.distance - (p - near.cell).norm()).abs() < 1e-12);
        // Where the same cell is nearest a little way round p, the gradient is the distance's.
        let h = 1e-6;
        let fx = |q: Vec2| field.nearest(q).filter(|m| m.cell == near.cell).map(|m| m.distance);
        if let (Some(a), Some(b), Some(c), Some(d)) =
            (fx(p + Vec2::new(h, 0.0)), fx(p - Vec2::new(h, 0.0)), fx(p + Vec2::new(0.0, h)), fx(p - Vec2::new(0.0, h)))
        {
            let g = Vec2::new((a - b) / (2.0 * h), (c - d) / (2.0 * h));
            assert!((g - near.gradient).norm() < 1e-6, "{g:?} vs {:?}", near.gradient);
        }
    }
    // A point outside the window still finds its nearest cell.
    assert!(field.nearest(Vec2::new(10.0, 10.0)).is_some());
}

#[test]
fn rolling_keeps_the_shared_cells_and_forgets_the_rest() {
    let mut g = Grid::new(0.1, 10, (0, 0), 7);
    for (i, c) in g.cells_mut().iter_mut().enumerate() {
        *c = (i % 251) as u8;
    }
    let before = g.clone();
    g.roll_to((3, -2));
    for y in 0..10i64 {
        for x in 0..10i64 {
            let global = (x + 3, y - 2);
            let now = g.cells()[g.index(global).unwrap()];
            let then = before.index(global).map_or(7, |k| before.cells()[k]);
            assert_eq!(now, then, "{global:?}");
        }
    }
    g.roll_to((50, 50));
    assert!(g.cells().iter().all(|&c| c == 7), "nothing shared");
}

#[test]
fn nav2s_inflation_numbers() {
    let c = CostmapConfig::default();
    let cells = |m: f64| m / c.resolution;
    assert_eq!(inflated_cost(&c, 0.0), cost::LETHAL_OBSTACLE);
    assert_eq!(inflated_cost(&c, cells(0.1)), cost::INSCRIBED_INFLATED_OBSTACLE);
    assert_eq!(inflated_cost(&c, cells(0.155)), cost::INSCRIBED_INFLATED_OBSTACLE);
    // 252·exp(−10·(0.2 − 0.155)) = 160.67, truncated as Nav2's cast does.
    assert_eq!(inflated_cost(&c, cells(0.2)), 160);
    assert_eq!(inflated_cost(&c, cells(0.5)), (252.0 * (-10.0_f64 * 0.345).exp()) as u8);
    assert_eq!(inflated_cost(&c, cells(0.56)), cost::FREE_SPACE);
    // Costs fall with distance.
    let mut last = 255;
    for k in 0..20 {
        let v = inflated_cost(&c, k as f64 * 0.7);
        assert!(v <= last);
        last = v;
    }
}

fn view<'a>(origin: Vec2, ranges: &'a [f64], dirs: &'a [Vec2]) -> ScanView<'a> {
    ScanView { origin, ranges, directions: dirs }
}

#[test]
fn the_layers_follow_nav2s_rules() {
    let config = CostmapConfig { global_size: 20.0, ..CostmapConfig::default() };
    let mut map = Costmap::new(config);
    let robot = Vec2::new(0.01, 0.02);
    map.reset(robot);
    let east = [Vec2::new(1.0, 0.0)];
    // A return at 1 m is marked, the cells before it cleared, the rest unknown.
    map.update(robot, view(robot, &[1.0], &east), |_| false);
    assert_eq!(map.cost_at(Vec2::new(1.01, 0.02)), cost::LETHAL_OBSTACLE);
    assert_eq!(map.cost_at(Vec2::new(0.3, 0.02)), cost::FREE_SPACE);
    assert_eq!(map.cost_at(Vec2::new(0.0, 1.5)), cost::NO_INFORMATION);
    // Inscribed around it, even in unknown cells; inflated cost in known ones only.
    assert_eq!(map.cost_at(Vec2::new(1.01, 0.12)), cost::INSCRIBED_INFLATED_OBSTACLE);
    let c = map.cost_at(Vec2::new(0.81, 0.02));
    assert!(c > 0 && c < cost::INSCRIBED_INFLATED_OBSTACLE, "{c}");
    // A later beam through that cell clears it.
    map.update(robot, view(robot, &[2.0], &east), |_| false);
    assert_eq!(
        map.cost_at(Vec2::new(1.01, 0.02)),
        cost::INSCRIBED_INFLATED_OBSTACLE.min(map.cost_at(Vec2::new(1.01, 0.02)))
    );
    assert_ne!(
        map.obstacle_layer().cells()[map.obstacle_layer().index_of(Vec2::new(1.01, 0.02)).unwrap()],
        cost::LETHAL_OBSTACLE
    );
    assert_eq!(map.cost_at(Vec2::new(2.01, 0.02)), cost::LETHAL_OBSTACLE);
    // Beyond obstacle_max_range: cleared up to raytrace_max_range, not marked.
    map.update(robot, view(robot, &[2.8], &east), |_| false);
    assert_ne!(map.cost_at(Vec2::new(2.81, 0.02)), cost::LETHAL_OBSTACLE);
    let cleared = map.obstacle_layer().cells()[map.obstacle_layer().index_of(Vec2::new(2.01, 0.02)).unwrap()];
    assert_eq!(cleared, cost::FREE_SPACE);
    // No return: neither clears nor marks. A return set aside clears but does not mark.
    map.update(robot, view(robot, &[1.5], &east), |_| false);
    map.update(robot, view(robot, &[f64::INFINITY], &east), |_| false);
    assert_eq!(map.cost_at(Vec2::new(1.51, 0.02)), cost::LETHAL_OBSTACLE);
    map.update(robot, view(robot, &[1.2], &east), |_| true);
    assert_ne!(map.cost_at(Vec2::new(1.21, 0.02)), cost::LETHAL_OBSTACLE);
    assert_eq!(
        map.obstacle_layer().cells()[map.obstacle_layer().index_of(Vec2::new(1.51, 0.02)).unwrap()],
        cost::LETHAL_OBSTACLE
    ); // a shorter beam leaves it
       // The global layer remembers after the window has rolled away from it.
    map.update(robot, view(robot, &[1.0], &east), |_| false);
    let far = Vec2::new(-6.0, 0.02);
    map.update(far, view(far, &[f64::INFINITY], &east), |_| false);
    assert_eq!(map.cost_at(Vec2::new(1.01, 0.02)), cost::NO_INFORMATION, "out of the local window");
    let global = map.global_layer().unwrap();
    assert_eq!(global.cells()[global.index_of(Vec2::new(1.01, 0.02)).unwrap()], cost::LETHAL_OBSTACLE);
    assert_eq!(map.occupied().len(), 0);
}

#[test]
fn the_distance_field_matches_the_marked_returns_and_no_scan_allocates_once_warm() {
    let mut rng = Rng(3);
    let posts: Vec<(Vec2, f64)> =
        (0..30).map(|k| (Vec2::new(-2.0 + 0.15 * k as f64, 1.0 + 0.3 * (k % 3) as f64), 0.075)).collect();
    let mut map = Costmap::new(CostmapConfig { global_size: 12.0, ..CostmapConfig::default() });
    let (dirs, _) = beams(0.3);
    let mut ranges = Vec::with_capacity(720);
    let mut robot = Vec2::new(0.0, -0.5);
    map.reset(robot);
    let mut warm = 0;
    for step in 0..40 {
        robot += Vec2::new(0.03, 0.01);
        cast(robot, &dirs, &posts, 0.01, &mut rng, &mut ranges);
        if step == 5 {
            warm = allocations();
        }
        map.update(robot, view(robot, &ranges, &dirs), |_| false);
    }
    assert_eq!(allocations(), warm, "no allocation per scan once warm");
    // Every occupied cell holds a return of a post, and the field's zero cells are exactly them.
    let grid = map.obstacle_layer();
    assert!(map.occupied().len() > 20);
    for &k in map.occupied() {
        let c = grid.centre(k as usize);
        let gap = posts.iter().map(|(p, r)| (c - p).norm() - r).fold(f64::INFINITY, f64::min);
        assert!(gap.abs() < 0.05, "{c:?} is {gap} from a post");
        assert_eq!(map.distance_field().distance_at(k as usize), 0.0);
    }
    // Every known cell's cost is Nav2's formula at its exact distance (the cost table).
    let config = *map.config();
    for (i, &state) in grid.cells().iter().enumerate() {
        let expected = inflated_cost(&config, map.distance_field().squared_cells(i).sqrt());
        let got = map.costs().cells()[i];
        if state != cost::NO_INFORMATION {
            assert_eq!(got, expected, "cell {i}");
        } else {
            assert!(got == cost::NO_INFORMATION || got == expected && expected >= cost::INSCRIBED_INFLATED_OBSTACLE);
        }
    }
}
