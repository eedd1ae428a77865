//! A rolling local costmap as Nav2's `costmap_2d` builds one, with a persistent global layer
//! beside it and the exact distance field of its occupied cells.
//!
//! Each scan (ros-navigation/navigation2 at a3a9704, `nav2_costmap_2d`):
//! 1. **Roll** the window so the robot is at its centre (`updateOrigin`); cells both windows
//!    share keep their state, the rest become unknown.
//! 2. **Obstacle layer** (`plugins/obstacle_layer.cpp`): clear every cell each beam passes
//!    through, from the sensor to its return, up to `raytrace_max_range` (`raytraceFreespace`),
//!    then mark each return within `obstacle_min_range..obstacle_max_range` lethal
//!    (`updateBounds`). A beam without a return neither clears nor marks (`inf_is_valid`
//!    false, Nav2's default). Returns the caller sets aside (the tracker's movers) clear but do
//!    not mark.
//! 3. **Distance field** of the lethal cells ([`DistanceField`]).
//! 4. **Inflation layer** (`plugins/inflation_layer.cpp`, `computeCost`): lethal at distance 0,
//!    inscribed within `inscribed_radius`, else `252·exp(−cost_scaling_factor·(d − inscribed))`
//!    out to `inflation_radius`, free beyond; from the exact distance where Nav2 propagates
//!    cell by cell.
//! 5. **Global layer**: the obstacle layer's rules on a fixed window that never rolls, so what
//!    was seen is remembered (Nav2's global costmap with an obstacle layer; the BARN baseline's
//!    40 × 40 m at 0.05 m).
//!
//! Nothing allocates per scan once the buffers exist.

use serde::{Deserialize, Serialize};

use crate::edt::DistanceField;
use crate::grid::Grid;
use crate::math::{Real, Vec2};
use crate::raytrace::fill_along;

/// Nav2's cost values (`cost_values.hpp`).
pub mod cost {
    pub const FREE_SPACE: u8 = 0;
    pub const INSCRIBED_INFLATED_OBSTACLE: u8 = 253;
    pub const LETHAL_OBSTACLE: u8 = 254;
    pub const NO_INFORMATION: u8 = 255;
}

/// The costmap's constants: Nav2's defaults where it has one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CostmapConfig {
    /// Cell side, m (Nav2 and the BARN baseline: 0.05).
    pub resolution: Real,
    /// Side of the rolling window, m.
    pub size: Real,
    /// Returns marked lethal only within these ranges, m (Nav2: 0 and 2.5).
    pub obstacle_min_range: Real,
    pub obstacle_max_range: Real,
    /// Beams clear cells only within these ranges, m (Nav2: 0 and 3.0).
    pub raytrace_min_range: Real,
    pub raytrace_max_range: Real,
    /// Inflation (Nav2: 0.55 m and 10 per metre).
    pub inflation_radius: Real,
    pub cost_scaling_factor: Real,
    /// The robot's inscribed radius, m: the Jackal's chassis half-width, 0.155.
    pub inscribed_radius: Real,
    /// Side of the global layer's fixed window, centred on where the episode starts, m; 0: no
    /// global layer.
    pub global_size: Real,
}

impl Default for CostmapConfig {
    fn default() -> Self {
        CostmapConfig {
            resolution: 0.05,
            size: 6.0,
            obstacle_min_range: 0.0,
            obstacle_max_range: 2.5,
            raytrace_min_range: 0.0,
            raytrace_max_range: 3.0,
            inflation_radius: 0.55,
            cost_scaling_factor: 10.0,
            inscribed_radius: 0.155,
            global_size: 0.0,
        }
    }
}

impl CostmapConfig {
    /// Checks every constant; the error names the field and says why.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let positive = [
            ("resolution", self.resolution),
            ("size", self.size),
            ("obstacle_max_range", self.obstacle_max_range),
            ("raytrace_max_range", self.raytrace_max_range),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err((name, format!("must be positive and finite, got {v}")));
            }
        }
        let non_negative = [
            ("obstacle_min_range", self.obstacle_min_range),
            ("raytrace_min_range", self.raytrace_min_range),
            ("inflation_radius", self.inflation_radius),
            ("cost_scaling_factor", self.cost_scaling_factor),
            ("inscribed_radius", self.inscribed_radius),
            ("global_size", self.global_size),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err((name, format!("must be non-negative and finite, got {v}")));
            }
        }
        if self.size / self.resolution > 4000.0 || self.global_size / self.resolution > 8000.0 {
            return Err(("size", "more than 4000 cells a side (8000 for global_size)".to_owned()));
        }
        Ok(())
    }

    fn cells(&self, size: Real) -> usize {
        ((size / self.resolution).round() as usize).max(1)
    }
}

/// One scan as the costmap reads it.
#[derive(Debug, Clone, Copy)]
pub struct ScanView<'a> {
    /// Where the sensor was.
    pub origin: Vec2,
    /// Each beam's range (`INFINITY`: no return) and unit direction in the world.
    pub ranges: &'a [Real],
    pub directions: &'a [Vec2],
}

/// The local costmap, its distance field and the global layer.
#[derive(Debug, Clone)]
pub struct Costmap {
    config: CostmapConfig,
    obstacles: Grid,
    /// Each lethal cell's latest return, rolled with the obstacle layer.
    returns: Grid<Vec2>,
    master: Grid,
    global: Option<Grid>,
    field: DistanceField,
    occupied: Vec<u32>,
    /// Nav2's cost by squared distance in cells, out to the inflation radius (Nav2 caches the
    /// same table, `cached_costs_`).
    costs_by_squared: Vec<u8>,
}

impl Costmap {
    #[must_use]
    pub fn new(config: CostmapConfig) -> Self {
        let n = config.cells(config.size);
        let global = (config.global_size > 0.0)
            .then(|| Grid::new(config.resolution, config.cells(config.global_size), (0, 0), cost::NO_INFORMATION));
        Costmap {
            config,
            obstacles: Grid::new(config.resolution, n, (0, 0), cost::NO_INFORMATION),
            returns: Grid::new(config.resolution, n, (0, 0), Vec2::zeros()),
            master: Grid::new(config.resolution, n, (0, 0), cost::NO_INFORMATION),
            global,
            field: DistanceField::default(),
            // Every cell may be occupied: reserved once, so no scan grows it.
            occupied: Vec::with_capacity(n * n),
            costs_by_squared: {
                let reach = (config.inflation_radius / config.resolution).floor() as usize + 1;
                (0..=reach * reach).map(|d2| inflated_cost(&config, (d2 as Real).sqrt())).collect()
            },
        }
    }

    #[must_use]
    pub fn config(&self) -> &CostmapConfig {
        &self.config
    }

    /// A new episode from `start`: everything unknown, the windows centred there.
    pub fn reset(&mut self, start: Vec2) {
        let origin = self.obstacles.origin_centred_on(start);
        self.obstacles.reset(origin);
        self.returns.reset(origin);
        self.master.reset(origin);
        self.occupied.clear();
        if let Some(g) = &mut self.global {
            let o = g.origin_centred_on(start);
            g.reset(o);
        }
    }

    /// Steps 1 to 5 of the module docs for one scan taken with the robot at `robot`. Beams
    /// with `set_aside(i)` clear but do not mark.
    pub fn update(&mut self, robot: Vec2, scan: ScanView<'_>, set_aside: impl Fn(usize) -> bool) {
        self.update_obstacles(robot, scan, set_aside);
        self.derive();
    }

    /// Steps 1, 2 and 5 only: the layers that remember, and the occupied cells. The distance
    /// field and the costs are left as they were until [`Costmap::derive`]; a planner that
    /// takes the occupied cells needs neither, and they are most of an update's work.
    pub fn update_obstacles(&mut self, robot: Vec2, scan: ScanView<'_>, set_aside: impl Fn(usize) -> bool) {
        let origin = self.obstacles.origin_centred_on(robot);
        self.obstacles.roll_to(origin);
        self.returns.roll_to(origin);
        let c = self.config;
        obstacle_layer(&mut self.obstacles, Some(&mut self.returns), &c, scan, &set_aside);
        if let Some(g) = &mut self.global {
            obstacle_layer(g, None, &c, scan, &set_aside);
        }
        let cells = self.obstacles.cells();
        self.occupied.clear();
        self.occupied.extend((0..cells.len()).filter(|&i| cells[i] == cost::LETHAL_OBSTACLE).map(|i| i as u32));
    }

    /// Steps 3 and 4: the distance field of the lethal cells and Nav2's costs from it.
    pub fn derive(&mut self) {
        let c = self.config;
        let origin = self.obstacles.origin();
        self.master.roll_to(origin);
        let n = self.obstacles.side();
        let corner = Vec2::new(origin.0 as Real, origin.1 as Real) * c.resolution;
        let cells = self.obstacles.cells();
        self.field.compute(n, c.resolution, corner, cells, cost::LETHAL_OBSTACLE);
        let (table, field) = (&self.costs_by_squared, &self.field);
        for (i, (out, &state)) in self.master.cells_mut().iter_mut().zip(cells).enumerate() {
            // Squared distances between cells are whole numbers: an exact index.
            let d2 = field.squared_cells(i);
            let inflated = if d2 < table.len() as f64 { table[d2 as usize] } else { cost::FREE_SPACE };
            // An unknown cell takes only a lethal or inscribed cost (Nav2's `updateCosts` with
            // `inflate_unknown` false, its default).
            *out = if state == cost::NO_INFORMATION && inflated < cost::INSCRIBED_INFLATED_OBSTACLE {
                cost::NO_INFORMATION
            } else {
                inflated
            };
        }
    }

    /// The master grid: Nav2's cost of each cell.
    #[must_use]
    pub fn costs(&self) -> &Grid {
        &self.master
    }

    /// The obstacle layer: lethal, free or unknown.
    #[must_use]
    pub fn obstacle_layer(&self) -> &Grid {
        &self.obstacles
    }

    /// The global layer, when configured.
    #[must_use]
    pub fn global_layer(&self) -> Option<&Grid> {
        self.global.as_ref()
    }

    /// The distance field of the lethal cells.
    #[must_use]
    pub fn distance_field(&self) -> &DistanceField {
        &self.field
    }

    /// The latest return that marked each lethal cell (meaningless for other cells).
    #[must_use]
    pub fn returns(&self) -> &Grid<Vec2> {
        &self.returns
    }

    /// The lethal cells' indices in the window, in order.
    #[must_use]
    pub fn occupied(&self) -> &[u32] {
        &self.occupied
    }

    /// Nav2's cost at `p` (`NO_INFORMATION` outside the window).
    #[must_use]
    pub fn cost_at(&self, p: Vec2) -> u8 {
        self.master.index_of(p).map_or(cost::NO_INFORMATION, |i| self.master.cells()[i])
    }
}

/// Nav2's `computeCost` for a cell `distance_cells` from the nearest lethal cell.
#[must_use]
pub fn inflated_cost(c: &CostmapConfig, distance_cells: Real) -> u8 {
    if distance_cells == 0.0 {
        return cost::LETHAL_OBSTACLE;
    }
    inflation_cost(distance_cells * c.resolution, c.inscribed_radius, c.inflation_radius, c.cost_scaling_factor)
}

/// Nav2's inflation cost (`InflationLayer::computeCost`) `distance` metres from the nearest
/// obstacle for a robot of radius `inscribed`: lethal on it (`distance <= 0`), inscribed
/// within the robot's radius, [`inflation_decay`] out to `inflation_radius`, free beyond. The
/// costmap's cells and MPPI's critics (`crates/mppi`) both cost with it.
#[must_use]
pub fn inflation_cost(distance: Real, inscribed: Real, inflation_radius: Real, scaling: Real) -> u8 {
    if distance <= 0.0 {
        cost::LETHAL_OBSTACLE
    } else if distance <= inscribed {
        cost::INSCRIBED_INFLATED_OBSTACLE
    } else if distance <= inflation_radius {
        inflation_decay(distance - inscribed, scaling)
    } else {
        cost::FREE_SPACE
    }
}

/// The inflation's decay `excess` metres past the inscribed radius:
/// `⌊252·exp(−cost_scaling_factor·excess)⌋`.
#[inline]
#[must_use]
pub fn inflation_decay(excess: Real, scaling: Real) -> u8 {
    let factor = (-scaling * excess).exp();
    (Real::from(cost::INSCRIBED_INFLATED_OBSTACLE - 1) * factor) as u8
}

/// Clear along each beam, then mark its return (step 2 of the module docs).
fn obstacle_layer(
    grid: &mut Grid,
    mut returns: Option<&mut Grid<Vec2>>,
    c: &CostmapConfig,
    scan: ScanView<'_>,
    set_aside: &impl Fn(usize) -> bool,
) {
    let res = c.resolution;
    let (origin, n) = (grid.origin(), grid.side());
    let start = scan.origin / res;
    for (&range, dir) in scan.ranges.iter().zip(scan.directions) {
        if !range.is_finite() {
            continue;
        }
        let reach = range.min(c.raytrace_max_range);
        let (from, to) = (start + dir * (c.raytrace_min_range.min(reach) / res), start + dir * (reach / res));
        fill_along(grid.cells_mut(), n, origin, from, to, cost::FREE_SPACE);
    }
    for (i, (&range, dir)) in scan.ranges.iter().zip(scan.directions).enumerate() {
        if !range.is_finite() || range < c.obstacle_min_range || range > c.obstacle_max_range || set_aside(i) {
            continue;
        }
        let p = scan.origin + dir * range;
        if let Some(k) = grid.index_of(p) {
            grid.cells_mut()[k] = cost::LETHAL_OBSTACLE;
            if let Some(r) = returns.as_deref_mut() {
                r.cells_mut()[k] = p;
            }
        }
    }
}
