//! The exact Euclidean distance transform of a grid's occupied cells, with the nearest
//! occupied cell of every cell: Felzenszwalb and Huttenlocher, "Distance Transforms of
//! Sampled Functions" (Theory of Computing 8, 2012), O(cells): along each row the nearest
//! occupied cell by two sweeps (their 1-D transform of a binary function), then along each
//! column the lower envelope of the rows' parabolas.
//!
//! Squared distances between cell centres are integers in cell units, so both passes are
//! exact in `f64`. Each envelope is built from the finite samples only, which keeps an
//! "infinite" sample from spoiling the intersections. The argument of each minimum is kept
//! beside it (a feature transform), so a query anywhere in the window finds the nearest
//! occupied cell itself, and the distance's gradient is the unit vector from it.

use crate::math::{Real, Vec2};

/// "No occupied cell": a squared distance larger than any in a grid.
const NONE: u32 = u32::MAX;

/// The distance field of one grid.
#[derive(Debug, Clone, Default)]
pub struct DistanceField {
    n: usize,
    resolution: Real,
    /// The world position of cell (0, 0)'s lower-left corner.
    corner: Vec2,
    /// Squared distance to the nearest occupied cell, in cells² (`NONE`: none).
    squared: Vec<u32>,
    /// That cell's index (`NONE`: none).
    nearest: Vec<u32>,
    // The row pass: each cell's squared distance to the nearest occupied cell of its row, and
    // that cell's column.
    row_squared: Vec<u32>,
    row_site: Vec<u32>,
    // One column's envelope: its samples, the parabolas' apices and the boundaries between
    // them as exact fractions (numerator, positive denominator), and its output.
    f: Vec<u32>,
    sites: Vec<u32>,
    bound_num: Vec<i64>,
    bound_den: Vec<i64>,
    out_squared: Vec<u32>,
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
    /// Transforms the `n × n` grid `cells` (row-major), whose cells equal to `occupied` are
    /// occupied; `corner` is the world position of cell 0's lower-left corner. Allocates only
    /// to grow.
    pub fn compute<T: Copy + PartialEq>(&mut self, n: usize, resolution: Real, corner: Vec2, cells: &[T], occupied: T) {
        assert!(n <= 8192, "a side of {n} cells: squared distances would overflow");
        assert_eq!(cells.len(), n * n, "an n × n grid");
        self.n = n;
        self.resolution = resolution;
        self.corner = corner;
        // Every entry is written below; resizing only sets the lengths.
        for v in [&mut self.squared, &mut self.nearest, &mut self.row_squared, &mut self.row_site] {
            v.resize(n * n, NONE);
        }
        for v in [&mut self.f, &mut self.sites, &mut self.out_squared, &mut self.out_site] {
            v.resize(n + 1, 0);
        }
        for v in [&mut self.bound_num, &mut self.bound_den] {
            v.resize(n + 1, 0);
        }
        self.rows(n, cells, occupied);
        for x in 0..n {
            for y in 0..n {
                self.f[y] = self.row_squared[y * n + x];
            }
            let any = self.envelope(n);
            for y in 0..n {
                let (squared, nearest) = if any {
                    let site_y = self.out_site[y] as usize;
                    let site_x = self.row_site[site_y * n + x] as usize;
                    (self.out_squared[y], (site_y * n + site_x) as u32)
                } else {
                    (NONE, NONE)
                };
                self.squared[y * n + x] = squared;
                self.nearest[y * n + x] = nearest;
            }
        }
    }

    /// Along each row, the nearest occupied cell by two sweeps (the 1-D transform of a binary
    /// function needs no envelope).
    fn rows<T: Copy + PartialEq>(&mut self, n: usize, cells: &[T], occupied: T) {
        for y in 0..n {
            let squared = &mut self.row_squared[y * n..(y + 1) * n];
            let site = &mut self.row_site[y * n..(y + 1) * n];
            let row = &cells[y * n..(y + 1) * n];
            let mut last = None;
            for x in 0..n {
                if row[x] == occupied {
                    last = Some(x);
                }
                (squared[x], site[x]) = match last {
                    Some(l) => (((x - l) * (x - l)) as u32, l as u32),
                    None => (NONE, NONE),
                };
            }
            let mut next = None;
            for x in (0..n).rev() {
                if squared[x] == 0 {
                    next = Some(x);
                }
                if let Some(r) = next {
                    let d = ((r - x) * (r - x)) as u32;
                    if d < squared[x] {
                        (squared[x], site[x]) = (d, r as u32);
                    }
                }
            }
        }
    }

    /// The 1-D transform of `f[..n]` into `out_squared` and `out_site`; `false` when every
    /// sample is `NONE`. The boundary between parabolas at `v` and `q > v` is
    /// `s = ((f_q + q²) − (f_v + v²)) / (2(q − v))`, kept as a fraction and compared by cross
    /// multiplication: exact, and no division.
    fn envelope(&mut self, n: usize) -> bool {
        let mut k = 0usize;
        let mut any = false;
        for q in 0..n {
            let fq = self.f[q];
            if fq == NONE {
                continue;
            }
            let hq = i64::from(fq) + (q * q) as i64;
            if !any {
                any = true;
                self.sites[0] = q as u32;
                continue;
            }
            loop {
                let v = self.sites[k] as usize;
                let hv = i64::from(self.f[v]) + (v * v) as i64;
                let (num, den) = (hq - hv, 2 * (q - v) as i64);
                // Pop parabola k while the new one is lower from its left boundary on (the
                // first parabola's boundary is −∞, so it is never popped).
                if k > 0 && num * self.bound_den[k] <= self.bound_num[k] * den {
                    k -= 1;
                    continue;
                }
                k += 1;
                self.sites[k] = q as u32;
                self.bound_num[k] = num;
                self.bound_den[k] = den;
                break;
            }
        }
        if !any {
            return false;
        }
        // Parabola j + 1 takes over at the first whole q beyond its boundary s (q > s, that is
        // q ≥ ⌊s⌋ + 1): one exact division per parabola instead of a product per cell.
        for j in 1..=k {
            self.bound_num[j] = self.bound_num[j].div_euclid(self.bound_den[j]) + 1;
        }
        let mut j = 0;
        for q in 0..n {
            while j < k && self.bound_num[j + 1] <= q as i64 {
                j += 1;
            }
            let v = self.sites[j] as usize;
            let d = q.abs_diff(v);
            self.out_squared[q] = (d * d) as u32 + self.f[v];
            self.out_site[q] = v as u32;
        }
        true
    }

    /// Squared distance from cell `index` to the nearest occupied cell, in cells²
    /// (`INFINITY` when none is occupied).
    #[must_use]
    pub fn squared_cells(&self, index: usize) -> f64 {
        match self.squared[index] {
            NONE => f64::INFINITY,
            d => f64::from(d),
        }
    }

    /// Distance from cell `index`'s centre to the nearest occupied cell's, m.
    #[must_use]
    pub fn distance_at(&self, index: usize) -> Real {
        self.squared_cells(index).sqrt() * self.resolution
    }

    /// The nearest occupied cell of cell `index`.
    #[must_use]
    pub fn nearest_index(&self, index: usize) -> Option<usize> {
        let s = self.nearest[index];
        (s != NONE).then_some(s as usize)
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
