//! What the obstacle critics read in place of Nav2's costmap: on a grid round the robot, each
//! cell's distance from its centre to the nearest obstacle's surface, stamped from the discs
//! the planner is given, out to the reach of the inflation. A trajectory point reads its
//! cell, as Nav2's critics read the costmap's.

use world::{ObstacleState, Real, Vec2};

/// Nav2's costs (`nav2_costmap_2d/cost_values.hpp`, `perception::cost`), as the critics add
/// them.
pub const LETHAL: Real = perception::cost::LETHAL_OBSTACLE as Real;
pub const INSCRIBED: Real = perception::cost::INSCRIBED_INFLATED_OBSTACLE as Real;

/// Nav2's inflation cost (`InflationLayer::computeCost`) of a point `distance` from an
/// obstacle's surface for a robot of radius `inscribed`: lethal on the obstacle, inscribed
/// within the robot's radius, `⌊252·exp(−k·(d − r))⌋` out to `radius`, then free; the
/// costmap's own function (`perception::costmap::inflation_cost`).
#[must_use]
pub fn inflation_cost(distance: Real, inscribed: Real, radius: Real, scaling: Real) -> Real {
    Real::from(perception::costmap::inflation_cost(distance, inscribed, radius, scaling))
}

/// [`inflation_cost`] tabulated every half millimetre out to the inflation radius, built once
/// an episode: a lookup in place of an exponential for each point of each sample. A distance
/// reads the value at the start of its bin (within 0.4 of a cost unit at the inflation's
/// steepest).
#[derive(Debug, Clone, Default)]
pub struct CostTable {
    inscribed: Real,
    radius: Real,
    values: Vec<Real>,
}

impl CostTable {
    const STEP: Real = 0.0005;

    pub fn build(&mut self, inscribed: Real, radius: Real, scaling: Real) {
        self.inscribed = inscribed;
        self.radius = radius;
        // At most 10 m of inflation past the robot's radius (an absurd radius asks for less).
        let n = ((radius - inscribed).clamp(0.0, 10.0) / Self::STEP).ceil() as usize + 1;
        self.values.clear();
        // Past the inscribed radius: the exponential's branch of `inflation_cost`.
        self.values
            .extend((0..n).map(|k| Real::from(perception::costmap::inflation_decay(k as Real * Self::STEP, scaling))));
    }

    /// The cost at `distance` from the nearest surface.
    #[inline]
    #[must_use]
    pub fn cost(&self, distance: Real) -> Real {
        if distance <= 0.0 {
            LETHAL
        } else if distance <= self.inscribed {
            INSCRIBED
        } else if distance > self.radius {
            0.0
        } else {
            let k = ((distance - self.inscribed) / Self::STEP) as usize;
            self.values[k.min(self.values.len() - 1)]
        }
    }
}

/// The grid, sized once for the episode.
#[derive(Debug, Clone, Default)]
pub struct Clearance {
    /// Each cell's cost, its distance through the cost critic's [`CostTable`]: what a point
    /// reads when nothing moves.
    costs: Vec<f32>,
    origin: Vec2,
    resolution: Real,
    /// `1/resolution`: a lookup multiplies.
    inverse: Real,
    side: usize,
    /// Distance to the nearest surface, m; `INFINITY` beyond the stamped reach.
    cells: Vec<f32>,
}

impl Clearance {
    /// A grid `2·half` wide at `resolution`, its memory reserved now.
    pub fn reserve(&mut self, half: Real, resolution: Real) {
        self.resolution = resolution;
        self.inverse = 1.0 / resolution;
        self.side = (2.0 * half / resolution).ceil() as usize + 1;
        self.cells.clear();
        self.cells.resize(self.side * self.side, f32::INFINITY);
        self.costs.clear();
        self.costs.resize(self.side * self.side, 0.0);
    }

    /// Stamps the obstacles round `centre` that `keep` keeps, each out to `reach` beyond its
    /// surface, and each cell's cost through `table`. O(obstacles × cells within reach of
    /// one, and cells).
    pub fn stamp(
        &mut self,
        centre: Vec2,
        obstacles: &[ObstacleState],
        reach: Real,
        table: &CostTable,
        keep: impl Fn(&ObstacleState) -> bool,
    ) {
        let half = (self.side - 1) as Real * self.resolution / 2.0;
        self.origin = centre - Vec2::new(half, half);
        self.cells.fill(f32::INFINITY);
        let res = self.resolution;
        let last = self.side as i64 - 1;
        for o in obstacles.iter().filter(|o| keep(o)) {
            let extent = o.radius + reach;
            let lo = (o.position - self.origin).map(|c| ((c - extent) / res).floor() as i64);
            let hi = (o.position - self.origin).map(|c| ((c + extent) / res).ceil() as i64);
            if hi.x < 0 || hi.y < 0 || lo.x > last || lo.y > last {
                continue;
            }
            for j in lo.y.max(0)..=hi.y.min(last) {
                let y = self.origin.y + j as Real * res - o.position.y;
                let row = j as usize * self.side;
                for i in lo.x.max(0)..=hi.x.min(last) {
                    let x = self.origin.x + i as Real * res - o.position.x;
                    let d = ((x * x + y * y).sqrt() - o.radius) as f32;
                    let cell = &mut self.cells[row + i as usize];
                    if d < *cell {
                        *cell = d;
                    }
                }
            }
        }
        // Exact in `f32`: the costs are whole numbers to 254.
        for (cost, d) in self.costs.iter_mut().zip(&self.cells) {
            *cost = table.cost(Real::from(*d)) as f32;
        }
    }

    /// The cell of `(x, y)`, if it is on the grid.
    #[inline]
    fn cell(&self, x: Real, y: Real) -> Option<usize> {
        let i = (x - self.origin.x) * self.inverse + 0.5;
        let j = (y - self.origin.y) * self.inverse + 0.5;
        let side = self.side as Real;
        // In range, truncation is the floor (and `floor` is a call here).
        (i >= 0.0 && j >= 0.0 && i < side && j < side).then(|| j as usize * self.side + i as usize)
    }

    /// The cost at the cell of `(x, y)` (the table's of [`Clearance::at`]); free off the grid.
    #[inline]
    #[must_use]
    pub fn cost_at(&self, x: Real, y: Real) -> Real {
        self.cell(x, y).map_or(0.0, |c| Real::from(self.costs[c]))
    }

    /// The distance at the cell of `(x, y)`; `INFINITY` off the grid.
    #[inline]
    #[must_use]
    pub fn at(&self, x: Real, y: Real) -> Real {
        self.cell(x, y).map_or(Real::INFINITY, |c| Real::from(self.cells[c]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cell_reads_its_distance_to_the_nearest_surface() {
        let mut c = Clearance::default();
        c.reserve(2.0, 0.05);
        let discs = [
            ObstacleState { position: Vec2::new(0.5, 0.0), velocity: Vec2::zeros(), radius: 0.2 },
            ObstacleState { position: Vec2::new(-0.6, 0.3), velocity: Vec2::zeros(), radius: 0.1 },
        ];
        let mut table = CostTable::default();
        table.build(0.27, 0.8, 3.0);
        c.stamp(Vec2::zeros(), &discs, 0.8, &table, |_| true);
        for (x, y) in [(0.0, 0.0), (0.1, 0.05), (-0.3, 0.2), (0.45, -0.5), (1.0, 1.0)] {
            let exact =
                discs.iter().map(|o| (o.position - Vec2::new(x, y)).norm() - o.radius).fold(Real::INFINITY, Real::min);
            let got = c.at(x, y);
            assert_eq!(c.cost_at(x, y), table.cost(got), "({x}, {y}): the cell's cost is its distance's");
            if exact < 0.8 {
                // Within half a cell's diagonal of the point's own distance.
                assert!((got - exact).abs() <= 0.05 * 0.75, "({x}, {y}): {got} against {exact}");
            } else {
                assert!(got > 0.75 || got.is_infinite(), "({x}, {y}): {got}");
            }
        }
        assert!(c.at(5.0, 0.0).is_infinite(), "off the grid");
        assert_eq!(c.cost_at(5.0, 0.0), 0.0, "free off the grid");
        c.stamp(Vec2::zeros(), &discs, 0.8, &table, |o| o.radius > 0.15);
        assert!(c.at(-0.6, 0.3) > 0.5, "a disc left out is not stamped");
    }

    #[test]
    fn the_inflation_cost_is_nav2s() {
        assert_eq!(inflation_cost(0.0, 0.27, 0.7, 3.0), LETHAL);
        assert_eq!(inflation_cost(0.2, 0.27, 0.7, 3.0), INSCRIBED);
        // 252·e^{−3·0.1} = 186.7
        assert_eq!(inflation_cost(0.37, 0.27, 0.7, 3.0), 186.0);
        assert_eq!(inflation_cost(0.71, 0.27, 0.7, 3.0), 0.0);
        let mut t = CostTable::default();
        t.build(0.27, 0.7, 3.0);
        for k in 0..2000 {
            let d = k as Real * 0.0004;
            let exact = inflation_cost(d, 0.27, 0.7, 3.0);
            assert!((t.cost(d) - exact).abs() <= 1.0, "{d}: {} against {exact}", t.cost(d));
        }
    }
}
