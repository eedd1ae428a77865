//! The conditions a benchmark runs under: the ideal set-up (a holonomic disc that knows every
//! obstacle), and the challenge's (a differential-drive Jackal that sees only its lidar),
//! each at a stated top speed. Conditions are data: the entrants file's `conditions` list.

use serde::Deserialize;
use world::sensing::{LidarSensing, PerceptionConfig, Representation};
use world::{DiffDrive, Drive, Sensing};

use super::worlds::World;

/// The robot of a condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotModel {
    /// The disc of radius 0.27 m that moves in any direction.
    #[default]
    Holonomic,
    /// A differential-drive Jackal (`world::DiffDrive`'s defaults), same footprint.
    Jackal,
}

/// What the planners perceive under a condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensingModel {
    /// Every obstacle's true position, radius and velocity.
    #[default]
    Exact,
    /// The UST-10LX's scan as tracked circles (`world::sensing`).
    Lidar,
    /// The scan's returns as point obstacles.
    LidarPoints,
}

impl std::str::FromStr for RobotModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "holonomic" => Ok(RobotModel::Holonomic),
            "jackal" => Ok(RobotModel::Jackal),
            _ => Err(format!("no robot is called {s:?} (holonomic, jackal)")),
        }
    }
}

impl std::str::FromStr for SensingModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "exact" => Ok(SensingModel::Exact),
            "lidar" => Ok(SensingModel::Lidar),
            "lidar-points" | "lidar_points" => Ok(SensingModel::LidarPoints),
            _ => Err(format!("no sensing is called {s:?} (exact, lidar, lidar-points)")),
        }
    }
}

/// One condition as the entrants file writes it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Condition {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub robot: RobotModel,
    #[serde(default)]
    pub sensing: SensingModel,
    /// Top speed, m/s (default the benchmark robot's 0.5).
    #[serde(default)]
    pub v_max: Option<f64>,
    /// The entrants that run under it, by label (empty: every entrant).
    #[serde(default)]
    pub entrants: Vec<String>,
}

impl Condition {
    /// The ideal condition: every entrant, the holonomic disc, exact obstacles.
    #[must_use]
    pub fn ideal() -> Condition {
        Condition {
            name: "ideal".into(),
            description: String::new(),
            robot: RobotModel::Holonomic,
            sensing: SensingModel::Exact,
            v_max: None,
            entrants: Vec::new(),
        }
    }

    #[must_use]
    pub fn is_ideal(&self) -> bool {
        self.robot == RobotModel::Holonomic && self.sensing == SensingModel::Exact && self.v_max.is_none()
    }

    /// A short description of the set-up, for table titles.
    #[must_use]
    pub fn summary(&self, default_v_max: f64) -> String {
        let robot = match self.robot {
            RobotModel::Holonomic => "holonomic disc",
            RobotModel::Jackal => "differential-drive Jackal",
        };
        let sensing = match self.sensing {
            SensingModel::Exact => "exact obstacles",
            SensingModel::Lidar => "lidar, tracked circles",
            SensingModel::LidarPoints => "lidar, points",
        };
        format!("{robot}, {sensing}, v_max {} m/s", self.v_max.unwrap_or(default_v_max))
    }

    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.name.trim().is_empty() || self.name.contains(['/', '\\']) {
            return Err(format!("name: {:?} must be a plain folder name", self.name));
        }
        if let Some(v) = self.v_max {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("v_max: must be a positive number of m/s, got {v}"));
            }
        }
        Ok(())
    }

    /// The worlds as this condition runs them. Each world's lidar noise is seeded by its id,
    /// so that worlds differ and runs repeat.
    #[must_use]
    pub fn apply(&self, worlds: &[World]) -> Vec<World> {
        worlds
            .iter()
            .map(|w| {
                let mut w = w.clone();
                let s = &mut w.scenario;
                if let Some(v) = self.v_max {
                    s.robot.v_max = v;
                }
                if self.robot == RobotModel::Jackal {
                    s.robot.drive = Drive::Differential(DiffDrive::default());
                }
                let representation = match self.sensing {
                    SensingModel::Exact => None,
                    SensingModel::Lidar => Some(Representation::Circles),
                    SensingModel::LidarPoints => Some(Representation::Points),
                };
                if let Some(representation) = representation {
                    let mut lidar = LidarSensing::default();
                    lidar.sensor.seed = u64::from(w.id);
                    lidar.perception = PerceptionConfig { representation, ..PerceptionConfig::default() };
                    s.sensing = Sensing::Lidar(lidar);
                }
                w
            })
            .collect()
    }
}
