//! The exact Euclidean distance transform of a grid's occupied cells, with the nearest
//! occupied cell of every cell: Felzenszwalb and Huttenlocher, "Distance Transforms of
//! Sampled Functions" (Theory of Computing 8, 2012), one lower envelope of parabolas per
//! column and then per row, O(cells).
//!
//! Squared distances between cell centres are integers in cell units, so both passes are
//! exact in `f64`. Each envelope is built from the finite samples only, which keeps an
//! "infinite" sample from spoiling the intersections. The argument of each minimum is kept
//! beside it (a feature transform), so a query anywhere in the window finds the nearest
//! occupied cell itself, and the distance's gradient is the unit vector from it.

use crate::math::{Real, Vec2};

/// The distance field of one grid.
#[derive(Debug, Clone, Default)]
pub struct DistanceField {
    n: usize,
    resolution: Real,
    /// The world position of cell (0, 0)'s lower-left corner.
    corner: Vec2,
    /// Squared distance to the nearest occupied cell, in cells² (`INFINITY`: none).
    squared: Vec<f64>,
    /// That cell's index (`u32::MAX`: none).
    nearest: Vec<u32>,
    // Scratch for the passes.
    column_row: Vec<u32>,
    column_squared: Vec<f64>,
    f: Vec<f64>,
    sites: Vec<u32>,
    bounds: Vec<f64>,
    out_squared: Vec<f64>,
    out_site: Vec<u32>,
}

/// The nearest occupied cell to a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// Distance from the point to the cell's centre, m.
    pub distance: Real,
    /// The distance's gradient: the unit vector from the cell's centre to the point (zero on
    /// the centre itself).
    pub gradient: Vec2,
    /// The cell's centre.
    pub cell: Vec2,
}

impl DistanceField {
    /// Transforms the `n × n` grid whose cell `i` is occupied when `occupied(i)`; `corner` is
    /// the world position of cell 0's lower-left corner. Allocates only to grow.
    pub fn compute(&mut self, n: usize, resolution: Real, corner: Vec2, occupied: impl Fn(usize) -> bool) {
        self.n = n;
        self.resolution = resolution;
        self.corner = corner;
        let cells = n * n;
        for v in [&mut self.squared, &mut self.column_squared] {
            v.clear();
            v.resize(cells, f64::INFINITY);
        }
        for v in [&mut self.nearest, &mut self.column_row] {
            v.clear();
            v.resize(cells, u32::MAX);
        }
        for v in [&mut self.f, &mut self.bounds, &mut self.out_squared] {
            v.resize(n + 1, 0.0);
        }
        for v in [&mut self.sites, &mut self.out_site] {
            v.resize(n + 1, 0);
        }
        // Columns: for each x, along y.
        for x in 0..n {
            for y in 0..n {
                self.f[y] = if occupied(y * n + x) { 0.0 } else { f64::INFINITY };
            }
            if self.envelope(n) {
                for y in 0..n {
                    self.column_squared[y * n + x] = self.out_squared[y];
                    self.column_row[y * n + x] = self.out_site[y];
                }
            }
        }
        // Rows: for each y, along x, over the columns' results.
        for y in 0..n {
            self.f[..n].copy_from_slice(&self.column_squared[y * n..(y + 1) * n]);
            if self.envelope(n) {
                for x in 0..n {
                    let site_x = self.out_site[x] as usize;
                    let site_y = self.column_row[y * n + site_x] as usize;
                    self.squared[y * n + x] = self.out_squared[x];
                    self.nearest[y * n + x] = (site_y * n + site_x) as u32;
                }
            }
        }
    }

    /// The 1-D transform of `f[..n]` into `out_squared` and `out_site`; `false` when every
    /// sample is infinite.
    fn envelope(&mut self, n: usize) -> bool {
        let mut k = 0usize;
        let mut any = false;
        for q in 0..n {
            let fq = self.f[q];
            if !fq.is_finite() {
                continue;
            }
            let qf = q as f64;
            if any {
                loop {
                    let v = self.sites[k] as usize;
                    let vf = v as f64;
                    let s = ((fq + qf * qf) - (self.f[v] + vf * vf)) / (2.0 * (qf - vf));
                    if s <= self.bounds[k] && k > 0 {
                        k -= 1;
                    } else {
                        k += 1;
                        self.sites[k] = q as u32;
                        self.bounds[k] = s;
                        break;
                    }
                }
            } else {
                any = true;
                k = 0;
                self.sites[0] = q as u32;
                self.bounds[0] = f64::NEG_INFINITY;
            }
        }
        if !any {
            return false;
        }
        self.bounds[k + 1] = f64::INFINITY;
        let mut j = 0;
        for q in 0..n {
            let qf = q as f64;
            while self.bounds[j + 1] < qf {
                j += 1;
            }
            let v = self.sites[j] as usize;
            let dv = qf - v as f64;
            self.out_squared[q] = dv * dv + self.f[v];
            self.out_site[q] = v as u32;
        }
        true
    }

    /// Squared distance from cell `index` to the nearest occupied cell, in cells²
    /// (`INFINITY` when none is occupied).
    #[must_use]
    pub fn squared_cells(&self, index: usize) -> f64 {
        self.squared[index]
    }

    /// Distance from cell `index`'s centre to the nearest occupied cell's, m.
    #[must_use]
    pub fn distance_at(&self, index: usize) -> Real {
        self.squared[index].sqrt() * self.resolution
    }

    /// The nearest occupied cell of cell `index`.
    #[must_use]
    pub fn nearest_index(&self, index: usize) -> Option<usize> {
        let s = self.nearest[index];
        (s != u32::MAX).then_some(s as usize)
    }

    fn centre(&self, index: usize) -> Vec2 {
        let (x, y) = ((index % self.n) as Real, (index / self.n) as Real);
        self.corner + Vec2::new(x + 0.5, y + 0.5) * self.resolution
    }

    /// The nearest occupied cell to `p`, anywhere (a point outside the window is looked up
    /// from the window's nearest border cell). Exact at cell centres; elsewhere the distance
    /// exceeds the true one by less than a cell's diagonal, since it is the least over the
    /// nearest cells of `p`'s cell and its eight neighbours.
    #[must_use]
    pub fn nearest(&self, p: Vec2) -> Option<Nearest> {
        if self.n == 0 {
            return None;
        }
        let local = (p - self.corner) / self.resolution;
        let last = self.n as i64 - 1;
        let cx = (local.x.floor() as i64).clamp(0, last);
        let cy = (local.y.floor() as i64).clamp(0, last);
        let mut best: Option<(Real, Vec2)> = None;
        for y in (cy - 1).max(0)..=(cy + 1).min(last) {
            for x in (cx - 1).max(0)..=(cx + 1).min(last) {
                let Some(site) = self.nearest_index((y * self.n as i64 + x) as usize) else { continue };
                let c = self.centre(site);
                let d2 = (p - c).norm_squared();
                if best.is_none_or(|(b, _)| d2 < b) {
                    best = Some((d2, c));
                }
            }
        }
        best.map(|(d2, cell)| {
            let distance = d2.sqrt();
            let gradient = if distance > 0.0 { (p - cell) / distance } else { Vec2::zeros() };
            Nearest { distance, gradient, cell }
        })
    }
}
