//! The occupancy grid of the inflated obstacles, and A* over it.

use world::{ObstacleState, Real, Vec2};

/// A cell, by column and row.
pub type Cell = (i32, i32);

/// Where a grid's cells lie, apart from what they hold.
#[derive(Debug, Clone, Copy)]
struct Shape {
    origin: Vec2,
    resolution: Real,
    width: i32,
    height: i32,
}

impl Shape {
    /// Sets every cell of `cells` whose centre lies within `r` of `centre`.
    fn paint(&self, cells: &mut [bool], centre: Vec2, r: Real) {
        let cell_of = |p: Vec2| {
            let q = (p - self.origin) / self.resolution;
            (q.x.floor() as i32, q.y.floor() as i32)
        };
        let (lo, hi) = (cell_of(centre - Vec2::new(r, r)), cell_of(centre + Vec2::new(r, r)));
        let (first, last) = (lo.0.max(0), hi.0.min(self.width - 1));
        if first > last {
            return;
        }
        for j in lo.1.max(0)..=hi.1.min(self.height - 1) {
            let inside = |i: i32| {
                let c = self.origin + Vec2::new(Real::from(i) + 0.5, Real::from(j) + 0.5) * self.resolution;
                (c - centre).norm_squared() <= r * r
            };
            // A row meets the disc in one run of cells: guess its ends from the chord, then
            // move each to where the exact test (the one above) changes, and fill between.
            let dy = self.origin.y + (Real::from(j) + 0.5) * self.resolution - centre.y;
            let half = (r * r - dy * dy).max(0.0).sqrt();
            // Only a guess, so truncation stands in for rounding (a library call).
            let guess = |x: Real| (((x - self.origin.x) / self.resolution) as i32).clamp(first, last);
            let (mut a, mut b) = (guess(centre.x - half), guess(centre.x + half));
            while a > first && inside(a - 1) {
                a -= 1;
            }
            while a <= b && !inside(a) {
                a += 1;
            }
            while b < last && inside(b + 1) {
                b += 1;
            }
            while b >= a && !inside(b) {
                b -= 1;
            }
            if a <= b {
                let row = (j * self.width) as usize;
                cells[row + a as usize..=row + b as usize].fill(true);
            }
        }
    }
}

/// Free and blocked cells over a rectangle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Grid {
    pub origin: Vec2,
    pub resolution: Real,
    pub width: i32,
    pub height: i32,
    blocked: Vec<bool>,
    /// Whether the grid keeps a map of the obstacles at rest seen so far (`seen`).
    memory: bool,
    seen: Vec<bool>,
}

impl Grid {
    /// An empty grid covering `[low, high]`.
    #[must_use]
    pub fn covering(low: Vec2, high: Vec2, resolution: Real) -> Self {
        let mut g = Grid::default();
        g.reshape(low, high, resolution);
        g
    }

    /// Re-covers `[low, high]`, keeping the memory when the size allows.
    pub fn reshape(&mut self, low: Vec2, high: Vec2, resolution: Real) {
        let size = (high - low) / resolution;
        self.origin = low;
        self.resolution = resolution;
        self.width = (size.x.ceil() as i32).max(1);
        self.height = (size.y.ceil() as i32).max(1);
        self.blocked.clear();
        self.blocked.resize((self.width * self.height) as usize, false);
        self.seen.clear();
        if self.memory {
            self.seen.resize(self.blocked.len(), false);
        }
    }

    /// Keep a map of the obstacles at rest seen from now on ([`Grid::remember`]), or not;
    /// either way the map starts empty.
    pub fn set_memory(&mut self, on: bool) {
        self.memory = on;
        self.seen.clear();
        if on {
            self.seen.resize(self.blocked.len(), false);
        }
    }

    /// Adds the obstacles at rest among `obstacles` to the map that [`Grid::mark`] keeps
    /// blocked (with memory on; otherwise nothing).
    pub fn remember(&mut self, obstacles: &[ObstacleState], inflate: Real) {
        if !self.memory {
            return;
        }
        let shape = self.shape();
        for o in obstacles.iter().filter(|o| o.velocity == Vec2::zeros()) {
            shape.paint(&mut self.seen, o.position, o.radius + inflate);
        }
    }

    fn shape(&self) -> Shape {
        Shape { origin: self.origin, resolution: self.resolution, width: self.width, height: self.height }
    }

    #[must_use]
    pub fn contains(&self, (i, j): Cell) -> bool {
        i >= 0 && j >= 0 && i < self.width && j < self.height
    }

    /// Whether a cell is blocked; cells off the grid are.
    #[must_use]
    pub fn is_blocked(&self, c: Cell) -> bool {
        !self.contains(c) || self.blocked[(c.1 * self.width + c.0) as usize]
    }

    #[must_use]
    pub fn cell_of(&self, p: Vec2) -> Cell {
        let q = (p - self.origin) / self.resolution;
        (q.x.floor() as i32, q.y.floor() as i32)
    }

    #[must_use]
    pub fn centre(&self, (i, j): Cell) -> Vec2 {
        self.origin + Vec2::new(Real::from(i) + 0.5, Real::from(j) + 0.5) * self.resolution
    }

    /// Whether `p` falls in a blocked cell.
    #[must_use]
    pub fn blocked_at(&self, p: Vec2) -> bool {
        self.is_blocked(self.cell_of(p))
    }

    /// Blocks every cell whose centre lies within `inflate` of an obstacle's surface, and, with
    /// memory on, every cell of the map of obstacles seen at rest.
    pub fn mark(&mut self, obstacles: &[ObstacleState], inflate: Real) {
        if self.memory {
            self.remember(obstacles, inflate);
            self.blocked.copy_from_slice(&self.seen);
        } else {
            self.blocked.fill(false);
        }
        let shape = self.shape();
        for o in obstacles {
            shape.paint(&mut self.blocked, o.position, o.radius + inflate);
        }
    }

    /// The nearest free cell to `c` within `rings` cells (by rings of growing Chebyshev
    /// radius), if any.
    #[must_use]
    pub fn nearest_free(&self, c: Cell, rings: i32) -> Option<Cell> {
        if !self.is_blocked(c) {
            return Some(c);
        }
        for k in 1..=rings.min(self.width.max(self.height)) {
            let mut best: Option<(i64, Cell)> = None;
            for dj in -k..=k {
                for di in -k..=k {
                    if di.abs() != k && dj.abs() != k {
                        continue;
                    }
                    let n = (c.0 + di, c.1 + dj);
                    if !self.is_blocked(n) {
                        let d2 = i64::from(di * di + dj * dj);
                        if best.is_none_or(|(b, bc)| d2 < b || (d2 == b && n < bc)) {
                            best = Some((d2, n));
                        }
                    }
                }
            }
            if let Some((_, n)) = best {
                return Some(n);
            }
        }
        None
    }

    /// A* from `start` to `goal` over free cells, 8-connected without corner cutting; it
    /// gives up (no path) after expanding `budget` cells.
    #[must_use]
    pub fn astar(&self, start: Cell, goal: Cell, budget: u32) -> Option<Vec<Cell>> {
        let expanded = std::cell::Cell::new(0u32);
        let successors = |&(i, j): &Cell| {
            let mut out: [(Cell, u32); 8] = [((0, 0), 0); 8];
            let mut n = 0;
            expanded.set(expanded.get() + 1);
            if expanded.get() > budget {
                // Out of budget: no successors, so the search drains and fails.
                return out.into_iter().take(0);
            }
            for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)] {
                let c = (i + di, j + dj);
                if self.is_blocked(c) {
                    continue;
                }
                let diagonal = di != 0 && dj != 0;
                if diagonal && (self.is_blocked((i + di, j)) || self.is_blocked((i, j + dj))) {
                    continue;
                }
                out[n] = (c, if diagonal { 14 } else { 10 });
                n += 1;
            }
            out.into_iter().take(n)
        };
        let heuristic = |&(i, j): &Cell| {
            let (dx, dy) = ((i - goal.0).unsigned_abs(), (j - goal.1).unsigned_abs());
            10 * dx.max(dy) + 4 * dx.min(dy)
        };
        pathfinding::directed::astar::astar(&start, successors, heuristic, |c| *c == goal).map(|(p, _)| p)
    }

    /// Whether the segment from `a` to `b` crosses only free cells (checked every quarter
    /// cell).
    #[must_use]
    pub fn line_is_free(&self, a: Vec2, b: Vec2) -> bool {
        let n = ((b - a).norm() / (0.25 * self.resolution)).ceil().max(1.0) as u32;
        (0..=n).all(|k| !self.blocked_at(a + (b - a) * (Real::from(k) / Real::from(n))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn painting_a_disc_row_by_row_sets_exactly_the_cells_whose_centres_it_holds() {
        let shape = Shape { origin: Vec2::new(-1.3, 0.7), resolution: 0.05, width: 97, height: 61 };
        let mut rng = world::rng::SplitMix64(9);
        let mut cells = vec![false; (shape.width * shape.height) as usize];
        for k in 0..3_000 {
            cells.fill(false);
            let centre = Vec2::new(rng.uniform(-1.6, 3.9), rng.uniform(0.4, 4.1));
            // Radii from below a cell to beyond the grid, and some at a cell centre's distance.
            let r = if k % 7 == 0 { 0.05 * Real::from(k % 11) } else { rng.uniform(0.0, 1.2) };
            shape.paint(&mut cells, centre, r);
            for j in 0..shape.height {
                for i in 0..shape.width {
                    let c = shape.origin + Vec2::new(Real::from(i) + 0.5, Real::from(j) + 0.5) * shape.resolution;
                    let want = (c - centre).norm_squared() <= r * r;
                    assert_eq!(
                        cells[(j * shape.width + i) as usize],
                        want,
                        "disc {k} at {centre:?}, r {r}: cell ({i}, {j})"
                    );
                }
            }
        }
    }

    #[test]
    fn a_star_goes_round_a_wall_and_never_through_a_blocked_cell() {
        let mut g = Grid::covering(Vec2::zeros(), Vec2::new(5.0, 5.0), 0.1);
        let wall: Vec<ObstacleState> = (0..30)
            .map(|k| ObstacleState {
                position: Vec2::new(2.5, Real::from(k) * 0.1),
                velocity: Vec2::zeros(),
                radius: 0.05,
            })
            .collect();
        g.mark(&wall, 0.1);
        let (s, t) = (g.cell_of(Vec2::new(1.0, 1.0)), g.cell_of(Vec2::new(4.0, 1.0)));
        let path = g.astar(s, t, 1_000_000).expect("a way round the wall's top");
        assert!(g.astar(s, t, 50).is_none(), "gives up beyond its budget");
        assert!(path.iter().all(|c| !g.is_blocked(*c)));
        let top = path.iter().map(|c| g.centre(*c).y).fold(0.0, Real::max);
        assert!(top > 3.0, "goes above the wall (ends at y = 2.95): {top}");
        // Fully walled: no path.
        let mut closed = wall.clone();
        closed.extend((30..50).map(|k| ObstacleState {
            position: Vec2::new(2.5, Real::from(k) * 0.1),
            velocity: Vec2::zeros(),
            radius: 0.05,
        }));
        g.mark(&closed, 0.1);
        assert!(g.astar(s, t, 1_000_000).is_none());
    }

    #[test]
    fn the_map_keeps_obstacles_at_rest_once_seen_and_forgets_moving_ones() {
        let mut g = Grid::covering(Vec2::new(0.0, 0.0), Vec2::new(5.0, 5.0), 0.1);
        let still = ObstacleState { position: Vec2::new(1.0, 1.0), velocity: Vec2::zeros(), radius: 0.2 };
        let moving = ObstacleState { position: Vec2::new(3.0, 3.0), velocity: Vec2::new(0.5, 0.0), radius: 0.2 };
        g.mark(&[still, moving], 0.1);
        assert!(g.blocked_at(still.position) && g.blocked_at(moving.position));
        // Out of sight: without memory both are gone.
        g.mark(&[], 0.1);
        assert!(!g.blocked_at(still.position) && !g.blocked_at(moving.position));
        g.set_memory(true);
        g.mark(&[still, moving], 0.1);
        g.mark(&[], 0.1);
        assert!(g.blocked_at(still.position), "an obstacle at rest is remembered");
        assert!(!g.blocked_at(moving.position), "a moving one is not");
        assert!(!g.blocked_at(Vec2::new(1.0, 1.4)), "no wider than it was inflated");
        // A new cover starts a new map.
        g.reshape(Vec2::new(0.0, 0.0), Vec2::new(5.0, 5.0), 0.1);
        g.mark(&[], 0.1);
        assert!(!g.blocked_at(still.position));
    }

    #[test]
    fn nearest_free_cell_leaves_an_obstacle() {
        let mut g = Grid::covering(Vec2::zeros(), Vec2::new(2.0, 2.0), 0.1);
        g.mark(&[ObstacleState { position: Vec2::new(1.0, 1.0), velocity: Vec2::zeros(), radius: 0.3 }], 0.0);
        let c = g.cell_of(Vec2::new(1.0, 1.0));
        let free = g.nearest_free(c, 10).unwrap();
        assert!(g.nearest_free(c, 1).is_none(), "every cell next to the centre is blocked");
        assert!(!g.is_blocked(free));
        assert!((g.centre(free) - Vec2::new(1.0, 1.0)).norm() < 0.45);
    }
}
