//! A square window of cells over the plane, addressed by global cell coordinates.
//!
//! Cell `(gx, gy)` covers `[gx·res, (gx+1)·res) × [gy·res, (gy+1)·res)`. The window holds the
//! `n × n` cells from its `origin` cell. Rolling it (Nav2's `updateOrigin`) moves the origin
//! by whole cells and keeps the cells both windows share, so nothing drifts however far the
//! robot goes; a fixed window (the global layer) never rolls.

use crate::math::{Real, Vec2};

/// A window of cells of `T` (Nav2's costs by default).
#[derive(Debug, Clone)]
pub struct Grid<T = u8> {
    resolution: Real,
    n: usize,
    origin: (i64, i64),
    cells: Vec<T>,
    scratch: Vec<T>,
    fill: T,
}

impl<T: Copy> Grid<T> {
    /// `n × n` cells of `resolution` metres, every one `fill`, the origin cell at `origin`.
    #[must_use]
    pub fn new(resolution: Real, n: usize, origin: (i64, i64), fill: T) -> Self {
        Grid { resolution, n, origin, cells: vec![fill; n * n], scratch: vec![fill; n * n], fill }
    }

    #[must_use]
    pub fn resolution(&self) -> Real {
        self.resolution
    }

    /// Cells along a side.
    #[must_use]
    pub fn side(&self) -> usize {
        self.n
    }

    /// The global coordinates of cell (0, 0).
    #[must_use]
    pub fn origin(&self) -> (i64, i64) {
        self.origin
    }

    #[must_use]
    pub fn cells(&self) -> &[T] {
        &self.cells
    }

    pub fn cells_mut(&mut self) -> &mut [T] {
        &mut self.cells
    }

    /// Every cell `fill` again, the origin at `origin`.
    pub fn reset(&mut self, origin: (i64, i64)) {
        self.origin = origin;
        self.cells.fill(self.fill);
    }

    /// The global cell holding `p`.
    #[must_use]
    pub fn global_cell(&self, p: Vec2) -> (i64, i64) {
        ((p.x / self.resolution).floor() as i64, (p.y / self.resolution).floor() as i64)
    }

    /// The index of global cell `g`, if the window holds it.
    #[must_use]
    pub fn index(&self, g: (i64, i64)) -> Option<usize> {
        let (x, y) = (g.0 - self.origin.0, g.1 - self.origin.1);
        let n = self.n as i64;
        ((0..n).contains(&x) && (0..n).contains(&y)).then(|| (y * n + x) as usize)
    }

    /// The index of the cell holding `p`, if the window holds it.
    #[must_use]
    pub fn index_of(&self, p: Vec2) -> Option<usize> {
        self.index(self.global_cell(p))
    }

    /// The centre of the cell at `index`, in the world.
    #[must_use]
    pub fn centre(&self, index: usize) -> Vec2 {
        let (x, y) = (index % self.n, index / self.n);
        Vec2::new(
            ((self.origin.0 + x as i64) as Real + 0.5) * self.resolution,
            ((self.origin.1 + y as i64) as Real + 0.5) * self.resolution,
        )
    }

    /// The origin that centres the window on `p`.
    #[must_use]
    pub fn origin_centred_on(&self, p: Vec2) -> (i64, i64) {
        let g = self.global_cell(p);
        let half = (self.n / 2) as i64;
        (g.0 - half, g.1 - half)
    }

    /// Moves the window to `origin`, keeping the cells the two windows share and filling the
    /// rest. Allocates nothing.
    pub fn roll_to(&mut self, origin: (i64, i64)) {
        if origin == self.origin {
            return;
        }
        let (dx, dy) = (origin.0 - self.origin.0, origin.1 - self.origin.1);
        let n = self.n as i64;
        self.scratch.fill(self.fill);
        if dx.abs() < n && dy.abs() < n {
            // New cell (x, y) was old cell (x + dx, y + dy): copy the overlap row by row.
            let (x0, x1) = (0.max(-dx), n.min(n - dx));
            for y in 0.max(-dy)..n.min(n - dy) {
                let to = (y * n + x0) as usize;
                let from = ((y + dy) * n + x0 + dx) as usize;
                let len = (x1 - x0) as usize;
                self.scratch[to..to + len].copy_from_slice(&self.cells[from..from + len]);
            }
        }
        std::mem::swap(&mut self.cells, &mut self.scratch);
        self.origin = origin;
    }
}
