//! The cells a beam crosses: Amanatides and Woo's traversal ("A fast voxel traversal
//! algorithm for ray tracing", Eurographics 1987), exact where Bresenham's line skips the
//! corners it cuts.
//!
//! Nav2's obstacle layer clears with Bresenham (`nav2_util::raytraceLine`); the issue allows
//! either, and the exact traversal never leaves an obstacle standing in a cell the beam
//! passed through, which a rolling window would otherwise carry along as a ghost.

use crate::math::Vec2;

/// Visits, in order, every cell the segment from `a` to `b` (in cell units: cell `(i, j)` is
/// `[i, i+1) × [j, j+1)`) passes through, from `a`'s cell up to but not including `b`'s.
/// `visit` returns `false` to stop early.
pub fn traverse(a: Vec2, b: Vec2, mut visit: impl FnMut(i64, i64) -> bool) {
    let (mut x, mut y) = (a.x.floor() as i64, a.y.floor() as i64);
    let (ex, ey) = (b.x.floor() as i64, b.y.floor() as i64);
    let d = b - a;
    let (step_x, mut next_x, delta_x) = axis(a.x, d.x, x);
    let (step_y, mut next_y, delta_y) = axis(a.y, d.y, y);
    // The segment crosses exactly |ex − x| + |ey − y| cell borders; rounding may not add one.
    let steps = (ex - x).abs() + (ey - y).abs();
    for _ in 0..steps {
        if !visit(x, y) {
            return;
        }
        if next_x < next_y {
            x += step_x;
            next_x += delta_x;
        } else {
            y += step_y;
            next_y += delta_y;
        }
    }
}

/// For one axis: the step, the ray parameter of the first border crossed, and between borders.
fn axis(start: f64, d: f64, cell: i64) -> (i64, f64, f64) {
    if d > 0.0 {
        (1, ((cell + 1) as f64 - start) / d, 1.0 / d)
    } else if d < 0.0 {
        (-1, (cell as f64 - start) / d, -1.0 / d)
    } else {
        (0, f64::INFINITY, f64::INFINITY)
    }
}
