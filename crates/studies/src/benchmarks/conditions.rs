//! The conditions a benchmark runs under: the ideal set-up (a holonomic disc that knows every
//! obstacle), and the challenge's (a differential-drive Jackal that sees only its lidar),
//! each at a stated top speed. Conditions are data: the entrants file's `conditions` list.

use serde::Deserialize;
use world::sensing::{LidarSensing, PerceptionConfig, Representation, StackConfig};
use world::{DiffDrive, Drive, Sensing};

use super::entrants::Entrant;
use super::protocol::BodyChoice;
use super::worlds::World;

/// The robot of a condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotModel {
    /// The disc of radius 0.27 m that moves in any direction.
    #[default]
    Holonomic,
    /// A differential-drive Jackal (`world::DiffDrive`'s defaults), same footprint, driving
    /// forwards only: its lidar sees 270° ahead, and reversing into the blind spot behind
    /// caused most of its collisions (BARN, DWA: 44% of worlds with reversing, 13.6%
    /// without). The baseline's DWA also drives forwards (`min_vel_x` 0.1 m/s).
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
    /// What a robot's stack makes of the scan: a rolling costmap's occupied cells and the
    /// tracked movers (`world::sensing::stack`); the arena's rectangle not given.
    LidarCostmap,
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
            "lidar-costmap" | "lidar_costmap" => Ok(SensingModel::LidarCostmap),
            _ => Err(format!("no sensing is called {s:?} (exact, lidar, lidar-points, lidar-costmap)")),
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
    /// The controller's period, s (`robot.control_period`: the planner and its lidar run
    /// every this long, a whole number of 1/32 s steps); default every step.
    #[serde(default)]
    pub control_period: Option<f64>,
    /// The entrants that run under it, by label (empty: every entrant).
    #[serde(default)]
    pub entrants: Vec<String>,
    /// What collisions are checked against on the Jackal (default its footprint); the
    /// holonomic robot is always the disc.
    #[serde(default)]
    pub body: BodyChoice,
    /// Its headline entrants, by label: they run the file's `headline_trials` on each
    /// validation world, the others its `trials`.
    #[serde(default)]
    pub headline: Vec<String>,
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
            control_period: None,
            entrants: Vec::new(),
            body: BodyChoice::default(),
            headline: Vec::new(),
        }
    }

    /// The entrants that run under this condition: its own list's, else every one.
    pub fn chosen<'e>(&self, entrants: &'e [Entrant]) -> impl Iterator<Item = &'e Entrant> + use<'_, 'e> {
        entrants.iter().filter(|e| self.entrants.is_empty() || self.entrants.contains(&e.label()))
    }

    #[must_use]
    pub fn is_ideal(&self) -> bool {
        self.robot == RobotModel::Holonomic
            && self.sensing == SensingModel::Exact
            && self.v_max.is_none()
            && self.control_period.is_none()
    }

    /// Where a run under this condition writes its tables, given the run's output folder:
    /// the folder itself for the ideal condition and a `custom` one, `out/NAME` for the rest.
    #[must_use]
    pub fn folder(&self, out: &std::path::Path) -> std::path::PathBuf {
        if self.is_ideal() || self.name == "custom" {
            out.to_path_buf()
        } else {
            out.join(&self.name)
        }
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
            SensingModel::LidarCostmap => "lidar, costmap and tracks",
        };
        let control = match self.control_period {
            Some(p) => format!(", planner at {:.3} Hz", 1.0 / p),
            None => String::new(),
        };
        let body = if self.robot == RobotModel::Jackal && self.body == BodyChoice::Footprint {
            ", collisions on its footprint"
        } else {
            ""
        };
        format!("{robot}, {sensing}, v_max {} m/s{control}{body}", self.v_max.unwrap_or(default_v_max))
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
        if let Some(p) = self.control_period {
            check_control_period(p)?;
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
                if self.control_period.is_some() {
                    s.robot.control_period = self.control_period;
                }
                if self.robot == RobotModel::Jackal {
                    s.robot.drive = Drive::Differential(DiffDrive { reverse: false, ..DiffDrive::default() });
                    if self.body == BodyChoice::Footprint {
                        s.robot.footprint = Some(world::Footprint::jackal());
                    }
                }
                let representation = match self.sensing {
                    SensingModel::Exact => None,
                    SensingModel::Lidar => Some(Representation::Circles),
                    SensingModel::LidarPoints => Some(Representation::Points),
                    SensingModel::LidarCostmap => Some(Representation::Costmap(StackConfig::default())),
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

/// Whether `period` is a whole number of the benchmark worlds' 1/32 s steps (the message
/// names the field).
pub fn check_control_period(period: f64) -> Result<(), String> {
    let dt = super::worlds::BenchmarkRobot::default().dt;
    world::scenario::steps_in_period(period, dt).map(|_| ()).map_err(|_| {
        format!(
            "control_period: must be a whole number of 1/32 s steps (0.03125, 0.0625, 0.09375, ...), got {period} s"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::benchmarks::worlds::{
        fastest_arrival, fastest_clocked_arrival, score, score_2022, score_ceiling, score_ceiling_on,
    };
    use world::{Scenario, Vec2};

    fn world(id: u32) -> World {
        let mut scenario = Scenario::report("w", vec![]);
        scenario.robot.position = [0.0, 0.0];
        scenario.target.position = [0.0, 11.0];
        scenario.field = world::Field { left: -1.0, bottom: -1.0, right: 1.0, top: 12.0 };
        scenario.completion_tolerance = 1.0;
        scenario.robot.v_max = 0.5;
        World { id, scenario, t_opt: 5.0 }
    }

    #[test]
    fn a_condition_changes_the_robot_and_the_sensing_and_seeds_each_world() {
        let c = Condition {
            name: "challenge".into(),
            description: String::new(),
            robot: RobotModel::Jackal,
            sensing: SensingModel::Lidar,
            v_max: Some(2.0),
            control_period: Some(0.0625),
            entrants: vec![],
            body: BodyChoice::Footprint,
            headline: vec![],
        };
        let out = c.apply(&[world(3), world(8)]);
        assert!(matches!(out[0].scenario.robot.drive, Drive::Differential(_)));
        assert_eq!(out[0].scenario.robot.footprint, Some(world::Footprint::jackal()));
        let disc = Condition { body: BodyChoice::Disc, ..c.clone() };
        assert_eq!(disc.apply(&[world(3)])[0].scenario.robot.footprint, None);
        assert_eq!(out[1].scenario.robot.v_max, 2.0);
        assert_eq!(out[1].scenario.control_steps(), 2, "16 Hz: every second step of 1/32 s");
        assert!(c.validate().is_ok() && c.summary(0.5).ends_with("planner at 16.000 Hz, collisions on its footprint"));
        let between = Condition { control_period: Some(0.05), ..c.clone() };
        assert!(between.validate().unwrap_err().starts_with("control_period: must be a whole number"));
        let seeds: Vec<u64> = out
            .iter()
            .map(|w| match w.scenario.sensing {
                Sensing::Lidar(s) => s.sensor.seed,
                Sensing::Exact => panic!("no lidar"),
            })
            .collect();
        assert_eq!(seeds, [3, 8]);
        assert!(out[0].scenario.validate().is_ok());
        assert!(Condition::ideal().is_ideal() && !c.is_ideal());
        assert_eq!(Condition::ideal().apply(&[world(1)])[0].scenario, world(1).scenario);
    }

    #[test]
    fn both_score_scales_and_the_ceiling() {
        // 20 s for t_opt 5 s: 5/20 on both scales; 12 s: 5/12 on the 2× scale, 5/20 on the 4×.
        assert!((score(true, 20.0, 5.0) - 0.25).abs() < 1e-12);
        assert!((score_2022(true, 20.0, 5.0) - 0.25).abs() < 1e-12);
        assert!((score(true, 12.0, 5.0) - 5.0 / 12.0).abs() < 1e-12);
        assert!((score_2022(true, 12.0, 5.0) - 0.25).abs() < 1e-12);
        assert_eq!(score(false, 12.0, 5.0), 0.0);
        // 10 m to the success circle at 0.5 m/s from rest (a_max 5, steps of 1/32 s): the
        // holonomic robot cruises at 0.5 + ½·5/32 m/s, 0.578 m/s, and arrives in under 17.4 s,
        // where a robot that never exceeds 0.5 m/s takes 20.05 s.
        let mut w = world(0);
        w.scenario.dt = 1.0 / 32.0;
        let d = (Vec2::from(w.scenario.target.position) - Vec2::from(w.scenario.robot.position)).norm() - 1.0;
        assert_eq!(d, 10.0);
        let t = fastest_arrival(d, 0.5, 5.0, w.scenario.dt).unwrap();
        assert!(t > 10.0 / 0.578125 && t < 10.0 / 0.578125 + 0.2, "{t}");
        assert!((score_ceiling(&w, 0.5, 5.0) - 5.0 / t).abs() < 1e-12);
        // Fast enough, the clip at 2·t_opt caps it at 0.5; a robot that cannot move scores 0.
        assert!((score_ceiling(&w, 4.0, 5.0) - 0.5).abs() < 1e-12);
        assert_eq!(score_ceiling(&w, 0.0, 5.0), 0.0);
        assert_eq!(fastest_arrival(0.0, 0.5, 2.0, 0.1), Some(0.0));
    }

    /// The ceiling is a true one: a holonomic robot pushed at full force straight at the goal
    /// in the simulator arrives exactly when `fastest_arrival` says, and a Jackal no sooner.
    #[test]
    fn the_ceiling_is_what_full_thrust_reaches_in_the_simulator() {
        struct Thrust;
        impl world::PlannerInfo for Thrust {
            fn name(&self) -> &str {
                "thrust"
            }
        }

        impl world::Planner for Thrust {
            fn reset(&mut self, _: &world::Observation<'_>) {}
            fn command(&mut self, obs: &world::Observation<'_>) -> world::Command {
                let towards = obs.target.position - obs.robot.position;
                world::Command { tau: towards.normalize() * 1e3, ..world::Command::default() }
            }
        }
        for (differential, a_max) in [(false, 2.0), (false, 5.0), (true, 2.0)] {
            let mut w = world(0);
            w.scenario.dt = 1.0 / 32.0;
            w.scenario.robot.a_max = a_max;
            w.scenario.robot.tau0 = Some(1e3);
            if differential {
                w.scenario.robot.drive = Drive::Differential(DiffDrive::default());
                w.scenario.robot.heading = Some(std::f64::consts::FRAC_PI_2);
            }
            let mut sim = world::Simulator::new(&w.scenario, &mut Thrust, world::SimConfig::default());
            let mut trace = world::Trace::default();
            let result = sim.run_to_end(&mut Thrust, &mut trace);
            let arrived = result.arrival_step.expect("arrives") as f64 * w.scenario.dt;
            let bound = fastest_arrival(10.0, 0.5, a_max, w.scenario.dt).unwrap();
            if !differential {
                assert_eq!(arrived, bound, "a_max {a_max}");
            } else {
                assert!(arrived >= bound, "{arrived} < {bound}");
            }
            // On the challenge's clock: from the first 0.1 m to the first 0.1 s check in.
            let config = world::SimConfig { clock: world::Clock::CHALLENGE, ..world::SimConfig::default() };
            let mut sim = world::Simulator::new(&w.scenario, &mut Thrust, config);
            let clocked = sim.run_to_end(&mut Thrust, &mut world::Trace::default()).clocked_arrival.expect("arrives");
            let bound = fastest_clocked_arrival(10.0, 0.5, a_max, w.scenario.dt, 0.1, 0.1).unwrap();
            if !differential {
                assert_eq!(clocked, bound, "a_max {a_max}");
                let ceiling = score_ceiling_on(&w, 0.5, a_max, crate::benchmarks::ClockChoice::Challenge);
                assert_eq!(ceiling, score(true, bound, w.t_opt));
            } else {
                assert!(clocked >= bound, "{clocked} < {bound}");
            }
        }
    }
}
