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

/// Sets to `value` every cell of an `n × n` window (cell `(0, 0)` at global cell `origin`,
/// row-major `cells`) that the segment `a → b` (global cell units) passes through, `b`'s cell
/// excepted, as [`traverse`] visits them: the segment is clipped to the window first, so the
/// walk needs no bounds test and steps a linear index.
pub fn fill_along(cells: &mut [u8], n: usize, origin: (i64, i64), a: Vec2, b: Vec2, value: u8) {
    // In the window's own cell units every cell of it is non-negative, so truncation floors.
    let lo = Vec2::new(origin.0 as f64, origin.1 as f64);
    let (a, b) = (a - lo, b - lo);
    let side = n as f64;
    let inside = |p: Vec2| p.x >= 0.0 && p.y >= 0.0 && p.x < side && p.y < side;
    let d = b - a;
    let (start, end, clipped) = if inside(a) && inside(b) {
        (a, b, false)
    } else {
        // Liang-Barsky: the part of the segment inside the window.
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for (p, q) in [(-d.x, a.x), (d.x, side - a.x), (-d.y, a.y), (d.y, side - a.y)] {
            if p == 0.0 {
                if q < 0.0 {
                    return;
                }
            } else if p < 0.0 {
                t0 = t0.max(q / p);
            } else {
                t1 = t1.min(q / p);
            }
        }
        if t0 >= t1 {
            return;
        }
        // A clipped end stays just inside the window, so its cell is a window cell.
        let end = if t1 < 1.0 { a + d * (t1 - 1e-9) } else { b };
        (a + d * t0, end, t1 < 1.0)
    };
    let last = (n - 1) as i64;
    let cell = |v: f64| (v.max(0.0) as i64).min(last);
    let (x, y) = (cell(start.x), cell(start.y));
    let (ex, ey) = (cell(end.x), cell(end.y));
    let (step_x, mut next_x, delta_x) = axis(start.x, d.x, x);
    let (step_y, mut next_y, delta_y) = axis(start.y, d.y, y);
    let mut index = (y * n as i64 + x) as usize;
    let (jump_x, jump_y) = (step_x as isize, step_y as isize * n as isize);
    for _ in 0..(ex - x).abs() + (ey - y).abs() {
        cells[index] = value;
        if next_x < next_y {
            next_x += delta_x;
            index = index.wrapping_add_signed(jump_x);
        } else {
            next_y += delta_y;
            index = index.wrapping_add_signed(jump_y);
        }
    }
    if clipped {
        // The segment went on beyond the window: its last cell inside is crossed, not its end.
        cells[index] = value;
    }
}
