//! The reachable set of a velocity-limited robot on a grid, one time layer after another.
//!
//! Time is cut into layers `Δt` apart. At layer 0 the robot is at one cell. A cell is
//! reachable at layer `k + 1` when it lies within one *move* (a disc of radius `v_max·Δt`) of a
//! cell reachable at layer `k` and is not blocked at layer `k + 1`: waiting is the move of
//! length zero, so a robot may stand while a gap opens. What blocks a cell is the caller's:
//! it paints discs per layer (obstacles inflated by the robot's radius and whatever margins
//! the caller needs for the time between layers and for its predictions).
//!
//! Every reachable cell carries the cell of layer 1 it was first reached through (its
//! *first move*), so a planner learns where to go now without storing the layers. Cells are
//! visited in index order and moves in a fixed order, so the result is deterministic.
//!
//! Cost per layer: the painted discs' cells, plus the moves of every cell in the reachable
//! set's bounding box. Nothing is allocated after [`Search::new`].

use world::{Real, Vec2};

/// A rectangular grid of square cells; cell `(i, j)` has its centre at
/// `origin + (i·cell, j·cell)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    pub origin: Vec2,
    pub cell: Real,
    pub nx: usize,
    pub ny: usize,
}

impl Lattice {
    /// The centre of cell `index`.
    #[must_use]
    pub fn centre(&self, index: usize) -> Vec2 {
        let (i, j) = (index % self.nx, index / self.nx);
        self.origin + Vec2::new(i as Real * self.cell, j as Real * self.cell)
    }

    /// The cell whose centre is nearest `p`, if `p` lies on the grid.
    #[must_use]
    pub fn index(&self, p: Vec2) -> Option<usize> {
        let q = (p - self.origin) / self.cell;
        let (i, j) = (q.x.round(), q.y.round());
        let inside = i >= 0.0 && j >= 0.0 && (i as usize) < self.nx && (j as usize) < self.ny;
        inside.then(|| j as usize * self.nx + i as usize)
    }
}

/// Marks the cells blocked at one layer.
#[derive(Debug)]
pub struct Painter<'a> {
    lattice: &'a Lattice,
    blocked: &'a mut [u32],
    stamp: u32,
}

impl Painter<'_> {
    /// Blocks every cell whose centre lies strictly inside the disc.
    pub fn disc(&mut self, centre: Vec2, radius: Real) {
        let l = self.lattice;
        let q = (centre - l.origin) / l.cell;
        let r = radius / l.cell;
        let (j0, j1) = ((q.y - r).ceil().max(0.0), (q.y + r).floor().min(l.ny as Real - 1.0));
        if j0.is_nan() || j1.is_nan() || j0 > j1 {
            return;
        }
        let r2 = r * r;
        for j in j0 as usize..=j1 as usize {
            let dy = j as Real - q.y;
            let half = (r2 - dy * dy).max(0.0).sqrt();
            let (i0, i1) = ((q.x - half).ceil().max(0.0), (q.x + half).floor().min(l.nx as Real - 1.0));
            if i0.is_nan() || i1.is_nan() || i0 > i1 {
                continue;
            }
            let row = j * l.nx;
            for i in i0 as usize..=i1 as usize {
                let dx = i as Real - q.x;
                if dx * dx + dy * dy < r2 {
                    self.blocked[row + i] = self.stamp;
                }
            }
        }
    }
}

/// What a search found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Found {
    /// A cell within the goal's radius was reached at `layer` (the earliest such layer).
    Arrived { layer: usize, cell: usize, first: usize },
    /// The last layer was reached without arriving; `cell` is its reachable cell nearest the
    /// goal, at `distance`.
    Horizon { cell: usize, first: usize, distance: Real },
    /// Nothing was reachable beyond `layer` (every way is blocked after it); `cell` is that
    /// layer's reachable cell nearest the goal. A planner takes its first move to put the
    /// blocking off as long as it can.
    Doomed { layer: usize, cell: usize, first: usize },
    /// The start is off the grid, or nothing is reachable at layer 1.
    Trapped,
}

impl Found {
    /// The first move's cell, when there is one.
    #[must_use]
    pub fn first(&self) -> Option<usize> {
        match *self {
            Found::Arrived { first, .. } | Found::Horizon { first, .. } | Found::Doomed { first, .. } => Some(first),
            Found::Trapped => None,
        }
    }
}

/// One search's question.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    pub start: Vec2,
    pub goal: Vec2,
    /// Arrival is a cell centre within this distance of `goal`; a negative one is never
    /// arrived in (the search then keeps the way nearest `goal` that lasts the horizon).
    pub goal_radius: Real,
    /// The layers after the start's (the horizon is `layers·Δt`).
    pub layers: usize,
}

const UNREACHED: u32 = u32::MAX;

/// The search's buffers, sized once for its lattice.
#[derive(Debug)]
pub struct Search {
    lattice: Lattice,
    /// How far a move reaches, m: what `moves` were made for.
    reach: Real,
    moves: Vec<(isize, isize)>,
    blocked: Vec<u32>,
    stamp: u32,
    now: Vec<u32>,
    next: Vec<u32>,
}

/// One layer's reachable cells, as [`Search::run_observed`] shows them.
#[derive(Debug, Clone, Copy)]
pub struct Reached<'a> {
    set: &'a [u32],
    bounds: Bounds,
    nx: usize,
}

impl Reached<'_> {
    /// Calls `visit` for every reachable cell, in index order.
    pub fn for_each(&self, mut visit: impl FnMut(usize)) {
        let b = self.bounds;
        for j in b.j0..=b.j1 {
            for i in b.i0..=b.i1 {
                let c = j * self.nx + i;
                if self.set[c] != UNREACHED {
                    visit(c);
                }
            }
        }
    }
}

/// The cell offsets no longer than `reach`: longest first, so that where several moves
/// reach a cell in the same layer its first move is the bolder one; then a fixed order.
pub(crate) fn moves(cell: Real, reach: Real) -> Vec<(isize, isize)> {
    let k = (reach / cell + 1e-9).floor() as isize;
    let mut moves: Vec<(isize, isize)> = (-k..=k)
        .flat_map(|dj| (-k..=k).map(move |di| (di, dj)))
        .filter(|&(di, dj)| ((di * di + dj * dj) as Real).sqrt() * cell <= reach + 1e-9)
        .collect();
    moves.sort_by_key(|&(di, dj)| (-(di * di + dj * dj), dj, di));
    moves
}

/// The bounding box of a set of cells, inclusive.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    i0: usize,
    i1: usize,
    j0: usize,
    j1: usize,
}

impl Search {
    /// A search on `lattice` whose moves reach `reach` metres (at least one cell's width for
    /// the robot to move at all; a move is a cell offset no longer than `reach`).
    #[must_use]
    pub fn new(lattice: Lattice, reach: Real) -> Self {
        let moves = moves(lattice.cell, reach);
        let n = lattice.nx * lattice.ny;
        Search {
            lattice,
            reach,
            moves,
            blocked: vec![0; n],
            stamp: 0,
            now: vec![UNREACHED; n],
            next: vec![UNREACHED; n],
        }
    }

    /// A search on `lattice` whose moves reach `reach`, in this one's memory when it has the
    /// same size, cell and reach (as a search is reused from one step to the next).
    #[must_use]
    pub fn renewed(mut self, lattice: Lattice, reach: Real) -> Self {
        let same = (lattice.nx, lattice.ny, lattice.cell) == (self.lattice.nx, self.lattice.ny, self.lattice.cell)
            && self.reach == reach;
        if !same {
            return Search::new(lattice, reach);
        }
        self.lattice = lattice;
        self
    }

    /// The cell offsets `(di, dj)` one move reaches, the longest first.
    #[must_use]
    pub fn moves(&self) -> &[(isize, isize)] {
        &self.moves
    }

    #[must_use]
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// Moves the grid (same size and cell) so that its origin is `origin`.
    pub fn relocate(&mut self, origin: Vec2) {
        self.lattice.origin = origin;
    }

    /// Runs the search: `paint(layer, painter)` blocks the cells of layer `1..=layers`.
    pub fn run(&mut self, query: &Query, paint: impl FnMut(usize, &mut Painter<'_>)) -> Found {
        self.run_observed(query, paint, |_, _| {})
    }

    /// As [`Search::run`], and `observe(layer, reached)` sees every layer's reachable set
    /// (layer 0 included) as it is found.
    pub fn run_observed(
        &mut self,
        query: &Query,
        mut paint: impl FnMut(usize, &mut Painter<'_>),
        mut observe: impl FnMut(usize, Reached<'_>),
    ) -> Found {
        let Some(start) = self.lattice.index(query.start) else { return Found::Trapped };
        let (nx, ny) = (self.lattice.nx, self.lattice.ny);
        let reach = self.moves.iter().map(|m| m.0.unsigned_abs()).max().unwrap_or(0);
        self.now.fill(UNREACHED);
        self.now[start] = start as u32;
        let mut bounds = Bounds { i0: start % nx, i1: start % nx, j0: start / nx, j1: start / nx };
        observe(0, Reached { set: &self.now, bounds, nx });
        for layer in 1..=query.layers {
            self.stamp = self.stamp.checked_add(1).unwrap_or_else(|| {
                self.blocked.fill(0);
                1
            });
            paint(layer, &mut Painter { lattice: &self.lattice, blocked: &mut self.blocked, stamp: self.stamp });
            let grown = Bounds {
                i0: bounds.i0.saturating_sub(reach),
                i1: (bounds.i1 + reach).min(nx - 1),
                j0: bounds.j0.saturating_sub(reach),
                j1: (bounds.j1 + reach).min(ny - 1),
            };
            let (reached, arrived) = self.advance(bounds, grown, layer == 1, query);
            std::mem::swap(&mut self.now, &mut self.next);
            if let Some(b) = reached {
                observe(layer, Reached { set: &self.now, bounds: b, nx });
            }
            if let Some(cell) = arrived {
                return Found::Arrived { layer, cell, first: self.now[cell] as usize };
            }
            match reached {
                Some(b) => bounds = b,
                None if layer == 1 => return Found::Trapped,
                None => {
                    // `next` (after the swap) still holds the last layer reached.
                    std::mem::swap(&mut self.now, &mut self.next);
                    let cell = self.nearest(bounds, query.goal).0;
                    return Found::Doomed { layer: layer - 1, cell, first: self.now[cell] as usize };
                }
            }
        }
        let (cell, distance) = self.nearest(bounds, query.goal);
        Found::Horizon { cell, first: self.now[cell] as usize, distance }
    }

    /// Fills `next` from `now`; returns the new set's bounds and a cell within the goal.
    fn advance(
        &mut self,
        from: Bounds,
        to: Bounds,
        first_layer: bool,
        query: &Query,
    ) -> (Option<Bounds>, Option<usize>) {
        let nx = self.lattice.nx;
        for j in to.j0..=to.j1 {
            self.next[j * nx + to.i0..=j * nx + to.i1].fill(UNREACHED);
        }
        let mut got: Option<Bounds> = None;
        for j in from.j0..=from.j1 {
            for i in from.i0..=from.i1 {
                let label = self.now[j * nx + i];
                if label == UNREACHED {
                    continue;
                }
                for &(di, dj) in &self.moves {
                    let (ti, tj) = (i as isize + di, j as isize + dj);
                    if ti < to.i0 as isize || ti > to.i1 as isize || tj < to.j0 as isize || tj > to.j1 as isize {
                        continue;
                    }
                    let (ti, tj) = (ti as usize, tj as usize);
                    let t = tj * nx + ti;
                    if self.next[t] != UNREACHED || self.blocked[t] == self.stamp {
                        continue;
                    }
                    self.next[t] = if first_layer { t as u32 } else { label };
                    got = Some(match got {
                        None => Bounds { i0: ti, i1: ti, j0: tj, j1: tj },
                        Some(b) => Bounds { i0: b.i0.min(ti), i1: b.i1.max(ti), j0: b.j0.min(tj), j1: b.j1.max(tj) },
                    });
                }
            }
        }
        let arrived = got.and_then(|b| self.within(b, &self.next, query.goal, query.goal_radius));
        (got, arrived)
    }

    /// The first cell of `set` (index order) within `radius` of `goal`.
    fn within(&self, b: Bounds, set: &[u32], goal: Vec2, radius: Real) -> Option<usize> {
        if radius < 0.0 {
            return None;
        }
        let nx = self.lattice.nx;
        (b.j0..=b.j1)
            .flat_map(|j| (b.i0..=b.i1).map(move |i| j * nx + i))
            .find(|&c| set[c] != UNREACHED && (self.lattice.centre(c) - goal).norm_squared() <= radius * radius)
    }

    /// The reachable cell of `now` nearest `goal` (the first in index order on a tie). `now`
    /// holds at least one cell within `b`.
    fn nearest(&self, b: Bounds, goal: Vec2) -> (usize, Real) {
        let nx = self.lattice.nx;
        let mut best = (usize::MAX, Real::INFINITY);
        for j in b.j0..=b.j1 {
            for i in b.i0..=b.i1 {
                let c = j * nx + i;
                if self.now[c] == UNREACHED {
                    continue;
                }
                let d = (self.lattice.centre(c) - goal).norm_squared();
                // The first cell stands even where no distance compares (a goal at infinity).
                if best.0 == usize::MAX || d < best.1 {
                    best = (c, d);
                }
            }
        }
        (best.0, best.1.sqrt())
    }
}
