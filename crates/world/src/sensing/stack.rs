//! What a robot's navigation stack hands its local planner from a lidar: a rolling costmap of
//! what stands still and tracks of what moves ([`perception`]'s `Costmap` and `Tracker`).
//!
//! Each scan, the tracker goes first and claims the returns of its confirmed movers; the
//! costmap clears along every beam and marks the rest. The planner is given, as discs:
//! - every lethal cell of the costmap, at the latest return that marked it, with radius
//!   `cell_radius`: 3σ of the range noise (0.03 m) plus how far the Jackal's body reaches past
//!   the 0.27 m disc the planners avoid with (its circumradius 0.309 m: 0.039 m), 0.069 m;
//! - every confirmed mover (coasting ones too: an occluded mover is still there), at its
//!   tracked position and velocity, its radius grown by `mover_sigmas` standard deviations of
//!   its position.
//!
//! Indices of the discs are not identities: the tracks in [`Stack::tracks`] carry those.

use serde::{Deserialize, Serialize};

use crate::config::{self, ConfigError};
use crate::math::{Real, Vec2};
use crate::obstacle::ObstacleState;
use crate::sensing::lidar::Scan;
use perception::{cost, Costmap, CostmapConfig, ScanView, Track, Tracker, TrackerConfig};

/// The stack's constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StackConfig {
    pub costmap: CostmapConfig,
    pub tracker: TrackerConfig,
    /// Radius of an occupied cell's disc, m.
    pub cell_radius: Real,
    /// Standard deviations of position a mover's disc is grown by.
    pub mover_sigmas: Real,
    /// Also compute, each scan, the distance field and Nav2's inflated costs (for a planner or
    /// a viewer that reads them). The planners here take the occupied cells, so by default
    /// only the layers that remember are updated: the field is most of an update's work.
    pub derive: bool,
}

impl Default for StackConfig {
    fn default() -> Self {
        StackConfig {
            costmap: CostmapConfig::default(),
            tracker: TrackerConfig::default(),
            cell_radius: 0.069,
            mover_sigmas: 2.0,
            derive: false,
        }
    }
}

impl StackConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.costmap.validate().map_err(|(f, p)| ConfigError::new(f, p).within("costmap"))?;
        self.tracker.validate().map_err(|(f, p)| ConfigError::new(f, p).within("tracker"))?;
        config::non_negative("cell_radius", self.cell_radius)?;
        config::non_negative("mover_sigmas", self.mover_sigmas)
    }
}

/// The costmap and the tracker, run on each scan.
#[derive(Debug, Clone)]
pub struct Stack {
    config: StackConfig,
    costmap: Costmap,
    tracker: Tracker,
}

impl Stack {
    #[must_use]
    pub fn new(config: StackConfig) -> Self {
        Stack { config, costmap: Costmap::new(config.costmap), tracker: Tracker::new(config.tracker) }
    }

    /// A new episode: nothing seen, no tracks.
    pub fn reset(&mut self) {
        self.costmap.reset(Vec2::zeros());
        self.tracker.reset();
    }

    /// One scan, `dt` after the last; what the planner is given goes to `out`.
    pub fn perceive(&mut self, scan: &Scan, dt: Real, out: &mut Vec<ObstacleState>) {
        self.tracker.update(scan.origin, &scan.ranges, &scan.directions, scan.spacing, dt);
        let view = ScanView { origin: scan.origin, ranges: &scan.ranges, directions: &scan.directions };
        let tracker = &self.tracker;
        if self.config.derive {
            self.costmap.update(scan.origin, view, |i| tracker.is_set_aside(i));
        } else {
            self.costmap.update_obstacles(scan.origin, view, |i| tracker.is_set_aside(i));
        }
        out.clear();
        let (cells, returns) = (self.costmap.obstacle_layer().cells(), self.costmap.returns().cells());
        for &k in self.costmap.occupied() {
            debug_assert_eq!(cells[k as usize], cost::LETHAL_OBSTACLE);
            out.push(ObstacleState {
                position: returns[k as usize],
                velocity: Vec2::zeros(),
                radius: self.config.cell_radius,
            });
        }
        for t in self.tracker.movers() {
            out.push(ObstacleState {
                position: t.position,
                velocity: t.velocity,
                radius: t.radius + self.config.mover_sigmas * t.position_sigma(),
            });
        }
    }

    #[must_use]
    pub fn costmap(&self) -> &Costmap {
        &self.costmap
    }

    /// Every live track, movers or not, with its id and covariance.
    #[must_use]
    pub fn tracks(&self) -> &[Track] {
        self.tracker.tracks()
    }
}
