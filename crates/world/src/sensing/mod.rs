//! What a planner perceives of the obstacles.
//!
//! [`Sensing::Exact`] (the default) hands the planner every obstacle as it is: position,
//! velocity and radius, read from the world. [`Sensing::Lidar`] hands it only what a 2-D lidar
//! on the robot returns ([`lidar`]), turned into points or circles with velocities estimated
//! from successive scans ([`perception`], [`tracker`]); nothing is read from the world but
//! the scan. Collisions are still judged against the true obstacles.

pub mod lidar;
pub mod perception;
pub mod stack;
pub mod tracker;

use serde::{Deserialize, Serialize};

use crate::config::ConfigError;
use crate::math::{Real, Vec2};
use crate::obstacle::ObstacleState;
pub use lidar::{Lidar, LidarConfig, Scan};
pub use perception::{Circle, Perception, PerceptionConfig, Representation};
pub use stack::{Stack, StackConfig};
pub use tracker::{Tracker, TrackerConfig};

/// How the planner perceives obstacles (a scenario's `sensing`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
#[allow(clippy::large_enum_variant)] // a config, copied once per episode; boxing it would cost `Copy` everywhere
pub enum Sensing {
    /// The true obstacles.
    #[default]
    Exact,
    /// A lidar's scan, perceived as points or tracked circles.
    Lidar(LidarSensing),
}

/// The lidar and what is made of its scans.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarSensing {
    pub sensor: LidarConfig,
    pub perception: PerceptionConfig,
    /// Whether the planner is told the arena's rectangle (`Observation::field`). A robot does
    /// not know it; unset, it is told under the circles and points pipelines (as before there
    /// was a choice, so their tables stay as they were) and not under the costmap.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field_known: Option<bool>,
}

impl Sensing {
    #[must_use]
    pub fn is_exact(&self) -> bool {
        matches!(self, Sensing::Exact)
    }

    /// Whether the planner is told the arena's rectangle.
    #[must_use]
    pub fn field_known(&self) -> bool {
        match self {
            Sensing::Exact => true,
            Sensing::Lidar(s) => {
                s.field_known.unwrap_or(!matches!(s.perception.representation, Representation::Costmap(_)))
            }
        }
    }

    /// Checks every constant; the error names the field below `sensing`
    /// (`lidar.sensor.beams`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Sensing::Exact => Ok(()),
            Sensing::Lidar(s) => {
                s.sensor.validate().map_err(|e| e.within("sensor").within("lidar"))?;
                s.perception.validate().map_err(|e| e.within("perception").within("lidar"))
            }
        }
    }
}

/// A lidar and its perception, running inside the simulator.
#[derive(Debug, Clone)]
pub struct Sensor {
    lidar: Lidar,
    perception: Perception,
    scan: Scan,
    perceived: Vec<ObstacleState>,
    scans: u64,
}

impl Sensor {
    #[must_use]
    pub fn new(config: &LidarSensing) -> Self {
        Sensor {
            lidar: Lidar::new(config.sensor),
            perception: Perception::new(config.perception),
            scan: Scan::default(),
            perceived: Vec::new(),
            scans: 0,
        }
    }

    /// Starts a new episode: the noise sequence again, no tracks.
    pub fn reset(&mut self) {
        self.lidar.reset();
        self.perception.reset();
        self.scans = 0;
    }

    /// Scans the true `obstacles` from the robot at `centre` facing `heading`, `dt` after the
    /// last scan, and perceives them.
    pub fn sense(&mut self, centre: Vec2, heading: Real, obstacles: &[ObstacleState], dt: Real) {
        self.lidar.scan(centre, heading, obstacles, &mut self.scan);
        self.perception.perceive(&self.scan, dt, &mut self.perceived);
        self.scans += 1;
    }

    /// Scans taken so far in the episode (a caller stepping the simulator sees when one was).
    #[must_use]
    pub fn scans(&self) -> u64 {
        self.scans
    }

    /// What the planner is given.
    #[must_use]
    pub fn perceived(&self) -> &[ObstacleState] {
        &self.perceived
    }

    /// The lidar, with its constants.
    #[must_use]
    pub fn lidar(&self) -> &Lidar {
        &self.lidar
    }

    #[must_use]
    pub fn scan(&self) -> &Scan {
        &self.scan
    }

    #[must_use]
    pub fn perception(&self) -> &Perception {
        &self.perception
    }
}
