//! The assignment problem by the Hungarian method (Kuhn 1955, Munkres 1957), in the
//! shortest-augmenting-path form with potentials (Jonker and Volgenant's O(n³) bound), on real
//! costs and buffers kept between calls, so a tracker's association allocates nothing once
//! warm.

/// Solves assignments of a rectangular cost matrix, keeping its buffers.
#[derive(Debug, Clone, Default)]
pub struct Hungarian {
    u: Vec<f64>,
    v: Vec<f64>,
    way: Vec<usize>,
    column_row: Vec<usize>,
    min_to: Vec<f64>,
    used: Vec<bool>,
    assignment: Vec<Option<usize>>,
}

impl Hungarian {
    /// Buffers for problems of up to `n` rows and columns.
    #[must_use]
    pub fn with_capacity(n: usize) -> Self {
        let n = n + 1;
        Hungarian {
            u: Vec::with_capacity(n),
            v: Vec::with_capacity(n),
            way: Vec::with_capacity(n),
            column_row: Vec::with_capacity(n),
            min_to: Vec::with_capacity(n),
            used: Vec::with_capacity(n),
            assignment: Vec::with_capacity(n),
        }
    }

    /// The assignment of `rows` rows to `columns` columns (`rows ≤ columns` or not) that
    /// minimises the total of `cost(row, column)`; `result[r]` is row `r`'s column, `None` when
    /// there are more rows than columns and `r` got none. Costs must be finite.
    pub fn solve(&mut self, rows: usize, columns: usize, cost: impl Fn(usize, usize) -> f64) -> &[Option<usize>] {
        // Square it: padding cells cost 0, so they never change which real pairs win.
        let n = rows.max(columns);
        let c = |r: usize, k: usize| if r < rows && k < columns { cost(r, k) } else { 0.0 };
        for (v, fill) in [(&mut self.u, 0.0), (&mut self.v, 0.0), (&mut self.min_to, 0.0)] {
            v.clear();
            v.resize(n + 1, fill);
        }
        self.way.clear();
        self.way.resize(n + 1, 0);
        self.column_row.clear();
        self.column_row.resize(n + 1, 0);
        self.used.clear();
        self.used.resize(n + 1, false);
        // 1-based, column 0 is the virtual start (e-maxx's formulation).
        for r in 1..=n {
            self.column_row[0] = r;
            let mut k0 = 0;
            self.min_to.fill(f64::INFINITY);
            self.used.fill(false);
            loop {
                self.used[k0] = true;
                let r0 = self.column_row[k0];
                let mut delta = f64::INFINITY;
                let mut k1 = 0;
                for k in 1..=n {
                    if self.used[k] {
                        continue;
                    }
                    let reduced = c(r0 - 1, k - 1) - self.u[r0] - self.v[k];
                    if reduced < self.min_to[k] {
                        self.min_to[k] = reduced;
                        self.way[k] = k0;
                    }
                    if self.min_to[k] < delta {
                        delta = self.min_to[k];
                        k1 = k;
                    }
                }
                for k in 0..=n {
                    if self.used[k] {
                        self.u[self.column_row[k]] += delta;
                        self.v[k] -= delta;
                    } else {
                        self.min_to[k] -= delta;
                    }
                }
                k0 = k1;
                if self.column_row[k0] == 0 {
                    break;
                }
            }
            loop {
                let k1 = self.way[k0];
                self.column_row[k0] = self.column_row[k1];
                k0 = k1;
                if k0 == 0 {
                    break;
                }
            }
        }
        self.assignment.clear();
        self.assignment.resize(rows, None);
        for k in 1..=columns {
            let r = self.column_row[k];
            if (1..=rows).contains(&r) {
                self.assignment[r - 1] = Some(k - 1);
            }
        }
        &self.assignment
    }
}
