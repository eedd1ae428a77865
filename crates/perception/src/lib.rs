//! What a robot's navigation stack makes of its lidar, between the scan and the local
//! planner: a rolling local costmap as Nav2's `costmap_2d` builds one ([`costmap`]), the exact
//! distance transform of its occupied cells ([`edt`]), and a multi-object tracker that gives
//! what moves a stable identity, a velocity and its covariance ([`tracker`]); with CLEAR MOT
//! ([`mot`]) to judge the tracker against the truth.
//!
//! Pure: no I/O, no clock, no randomness; nothing allocates per scan once warm.
//!
//! ```
//! use perception::{Costmap, CostmapConfig, ScanView, Vec2, cost};
//!
//! // One beam straight ahead along x, returning at 1 m.
//! let mut map = Costmap::new(CostmapConfig::default());
//! let robot = Vec2::new(0.0, 0.0);
//! map.reset(robot);
//! let (ranges, directions) = ([1.0], [Vec2::new(1.0, 0.0)]);
//! map.update(robot, ScanView { origin: robot, ranges: &ranges, directions: &directions }, |_| false);
//! assert_eq!(map.cost_at(Vec2::new(1.0, 0.0)), cost::LETHAL_OBSTACLE);
//! assert_eq!(map.cost_at(Vec2::new(0.3, 0.0)), cost::FREE_SPACE);
//! let nearest = map.distance_field().nearest(Vec2::new(0.5, 0.0)).unwrap();
//! // The return's cell centre is within half a cell diagonal of (1, 0).
//! assert!((nearest.distance - 0.5).abs() < 0.036 && nearest.gradient.x < 0.0);
//! ```

pub mod costmap;
pub mod edt;
pub mod fit;
pub mod grid;
pub mod hungarian;
pub mod math;
pub mod mot;
pub mod raytrace;
pub mod tracker;

pub use costmap::{cost, Costmap, CostmapConfig, ScanView};
pub use edt::{DistanceField, Nearest};
pub use grid::Grid;
pub use hungarian::Hungarian;
pub use math::{Real, Vec2};
pub use mot::{ClearMot, MotSummary, Object};
pub use tracker::{Track, TrackState, Tracker, TrackerConfig};
