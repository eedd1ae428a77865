//! Seeded random obstacle fields on the report's set-up, generated one at a time from their
//! index so that a family of a million fields costs no memory.

use serde::{Deserialize, Serialize};
use world::{ObstacleSpec, Scenario, Vec2};

use crate::rng::SplitMix64;

/// A seeded family of random obstacle fields: the report's 5 m × 5 m field, robot from
/// (0, 0) to (4, 4), obstacles placed uniformly, none within `clearance` of the start or the
/// target (for moving ones, at their start).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomFields {
    pub count: u64,
    pub seed: u64,
    /// Number of obstacles, inclusive range.
    pub obstacles: [u32; 2],
    /// Radius range, m.
    #[serde(default = "default_radius")]
    pub radius: [f64; 2],
    /// Fraction of obstacles that move.
    #[serde(default)]
    pub moving_fraction: f64,
    /// Speed range of the moving ones, m/s.
    #[serde(default = "default_speed")]
    pub speed: [f64; 2],
    /// Free space kept around the start and the target, m.
    #[serde(default = "default_clearance")]
    pub clearance: f64,
    #[serde(default = "default_random_steps")]
    pub max_steps: u64,
}

fn default_radius() -> [f64; 2] {
    [0.2, 0.6]
}
fn default_speed() -> [f64; 2] {
    [0.5, 2.0]
}
fn default_clearance() -> f64 {
    0.3
}
fn default_random_steps() -> u64 {
    1000
}

impl RandomFields {
    /// The preset of `bench-scenarios/sweeps/random_fields.json`, `count` fields.
    #[must_use]
    pub fn preset(count: u64) -> RandomFields {
        RandomFields {
            count,
            seed: 2011,
            obstacles: [3, 12],
            radius: default_radius(),
            moving_fraction: 0.25,
            speed: default_speed(),
            clearance: default_clearance(),
            max_steps: default_random_steps(),
        }
    }

    /// Checks the family; the error names the field (under `at`).
    pub fn check(&self, at: &str) -> Result<(), String> {
        let bad = |f: &str, why: &str| Err(format!("{at}.{f}: {why}"));
        if self.count == 0 {
            return bad("count", "must be at least 1");
        }
        if self.obstacles[0] > self.obstacles[1] {
            return bad("obstacles", "the range is empty (min above max)");
        }
        if !(self.radius[0] > 0.0 && self.radius[0] <= self.radius[1] && self.radius[1].is_finite()) {
            return bad("radius", "must be a positive range [min, max]");
        }
        if !(0.0..=1.0).contains(&self.moving_fraction) {
            return bad("moving_fraction", "must lie in [0, 1]");
        }
        if !(self.speed[0] >= 0.0 && self.speed[0] <= self.speed[1] && self.speed[1].is_finite()) {
            return bad("speed", "must be a range [min, max] of speeds >= 0");
        }
        if !(self.clearance >= 0.0 && self.clearance.is_finite()) {
            return bad("clearance", "must be zero or positive");
        }
        Ok(())
    }

    /// Whether every field of the family is within `limits`. With [`RandomFields::check`],
    /// this is all it takes for every field to be valid: the field, the robot, the target and
    /// the time step are the report's, every radius and speed lies in a checked range, and no
    /// obstacle is placed within its radius (plus `clearance`) of the start or the target.
    pub fn check_limits(&self, at: &str, limits: &world::Limits) -> Result<(), String> {
        if self.obstacles[1] as usize > limits.max_obstacles {
            let why = format!("{} obstacles exceed the limit of {}", self.obstacles[1], limits.max_obstacles);
            return Err(format!("{at}.obstacles: {why}"));
        }
        if self.max_steps == 0 || self.max_steps > limits.max_steps {
            return Err(format!("{at}.max_steps: must lie in 1..={}", limits.max_steps));
        }
        Ok(())
    }

    /// The name of field `i` of the family of `seed`: `random-SEED-IIIII`.
    #[must_use]
    pub fn name(seed: u64, i: u64) -> impl std::fmt::Display {
        struct Name(u64, u64);
        impl std::fmt::Display for Name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "random-{}-{:05}", self.0, self.1)
            }
        }
        Name(seed, i)
    }

    /// The `i`-th field of the family.
    #[must_use]
    pub fn generate(&self, i: u64) -> Scenario {
        let mut rng = SplitMix64(self.seed ^ i.wrapping_mul(0xD1B5_4A32_D192_ED03));
        let mut s = Scenario::report(&RandomFields::name(self.seed, i).to_string(), vec![]);
        s.max_steps = self.max_steps;
        s.source = format!("random obstacle field {i} of seed {}", self.seed);
        let span = u64::from(self.obstacles[1] - self.obstacles[0]) + 1;
        let n = self.obstacles[0] + (rng.next_u64() % span) as u32;
        s.obstacles.reserve_exact(n as usize);
        let start = Vec2::from(s.robot.position);
        let target = Vec2::from(s.target.position);
        for _ in 0..n {
            // Rejection sampling, a bounded number of tries per obstacle.
            for _ in 0..100 {
                let r = rng.uniform(self.radius[0], self.radius[1]);
                let c = Vec2::new(rng.uniform(0.0, 5.0), rng.uniform(0.0, 5.0));
                let moving = rng.uniform(0.0, 1.0) < self.moving_fraction;
                let (speed, angle) =
                    (rng.uniform(self.speed[0], self.speed[1]), rng.uniform(0.0, std::f64::consts::TAU));
                if (c - start).norm() < r + self.clearance || (c - target).norm() < r + self.clearance {
                    continue;
                }
                let v = if moving { [speed * angle.cos(), speed * angle.sin()] } else { [0.0, 0.0] };
                s.obstacles.push(ObstacleSpec::moving(c.x, c.y, v[0], v[1], r));
                break;
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_of_a_checked_family_is_valid() {
        // What lets a sweep skip validating each generated field.
        let family = RandomFields {
            count: 2000,
            seed: 3,
            obstacles: [0, 40],
            radius: [0.05, 1.5],
            moving_fraction: 0.5,
            speed: [0.0, 5.0],
            clearance: 0.0,
            max_steps: 10,
        };
        family.check("f").unwrap();
        family.check_limits("f", &world::Limits::default()).unwrap();
        for i in 0..family.count {
            let s = family.generate(i);
            s.validate().unwrap_or_else(|e| panic!("field {i}: {e}"));
            assert_eq!(s.name, RandomFields::name(3, i).to_string());
        }
        let tight = world::Limits { max_obstacles: 10, max_steps: 5 };
        assert!(family.check_limits("f", &tight).unwrap_err().contains("f.obstacles: 40 obstacles exceed"));
    }
}
