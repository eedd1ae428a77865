//! How a benchmark's runs are made and judged, beyond the worlds and the entrants: trials
//! that vary what a real run varies, the clock, the body collisions are checked against,
//! and the split into the worlds constants may be chosen on and the worlds that judge them.
//! All of it is data (the entrants file's `trials`, `clock`, `split` and `trial_variation`,
//! a condition's `body`), with the command line's `--trials`, `--clock` and `--body` over it.

use serde::Deserialize;
use world::rng::SplitMix64;
use world::{Motion, Scenario, Sensing};

use super::worlds::World;

/// How a run's time is measured: the challenge's `run.py` (the default) or from the
/// episode's start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClockChoice {
    /// [`world::Clock::CHALLENGE`]: from the first 0.1 m of motion, arrival checked every
    /// 0.1 s, the 100 s limit counted from the start of motion; waiting at the start is free.
    #[default]
    Challenge,
    /// From the episode's start, arrival tested every step (1/32 s).
    Episode,
}

impl ClockChoice {
    #[must_use]
    pub fn clock(self) -> world::Clock {
        match self {
            ClockChoice::Challenge => world::Clock::CHALLENGE,
            ClockChoice::Episode => world::Clock::Episode,
        }
    }

    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            ClockChoice::Challenge => "challenge",
            ClockChoice::Episode => "episode",
        }
    }
}

impl std::str::FromStr for ClockChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "challenge" => Ok(ClockChoice::Challenge),
            "episode" => Ok(ClockChoice::Episode),
            _ => Err(format!("no clock is called {s:?} (challenge, episode)")),
        }
    }
}

/// What collisions are checked against under a Jackal condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyChoice {
    /// The Jackal's chassis and wheels ([`world::Footprint::jackal`]), the default.
    #[default]
    Footprint,
    /// The 0.27 m disc the planners plan with (before the footprint: it misses the corners).
    Disc,
}

impl std::str::FromStr for BodyChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "footprint" => Ok(BodyChoice::Footprint),
            "disc" => Ok(BodyChoice::Disc),
            _ => Err(format!("no body is called {s:?} (footprint, disc)")),
        }
    }
}

/// Which worlds constants may be chosen on: the worlds in order of their numbers, every
/// `every`-th a validation world, starting at place `validation` (`{"every": 3,
/// "validation": 0}`: the first, the fourth, …, a third of them), the rest tuning worlds. A
/// fixed rule on the order, not a draw; it goes by places and not by numbers because the
/// challenge's held-out worlds are whole residues of the numbers (BARN's every sixth,
/// DynaBARN's every third), so the published ones leave some residues empty.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Split {
    pub every: u32,
    pub validation: u32,
}

impl Split {
    /// The split of these worlds.
    #[must_use]
    pub fn resolve(&self, worlds: &[World]) -> Parts {
        let mut ids: Vec<u32> = worlds.iter().map(|w| w.id).collect();
        ids.sort_unstable();
        ids.dedup();
        let validation = ids
            .iter()
            .enumerate()
            .filter(|(k, _)| *k as u32 % self.every == self.validation)
            .map(|(_, id)| *id)
            .collect();
        Parts { rule: *self, validation }
    }

    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.every < 2 {
            return Err(format!("split.every: must be at least 2, got {}", self.every));
        }
        if self.validation >= self.every {
            return Err(format!(
                "split.validation: must be below split.every ({}), got {}",
                self.every, self.validation
            ));
        }
        Ok(())
    }
}

/// A [`Split`] resolved on the worlds of a run: which are validation worlds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Parts {
    pub rule: Split,
    validation: std::collections::BTreeSet<u32>,
}

impl Parts {
    #[must_use]
    pub fn is_validation(&self, world: u32) -> bool {
        self.validation.contains(&world)
    }

    /// `"validation"` or `"tuning"`.
    #[must_use]
    pub fn part(&self, world: u32) -> &'static str {
        if self.is_validation(world) {
            "validation"
        } else {
            "tuning"
        }
    }

    /// The validation worlds' numbers.
    pub fn validation_worlds(&self) -> impl Iterator<Item = u32> + '_ {
        self.validation.iter().copied()
    }

    /// The rule in words, for table titles.
    #[must_use]
    pub fn describe(&self) -> String {
        let place = match self.rule.validation {
            0 => "first".to_string(),
            1 => "second".to_string(),
            2 => "third".to_string(),
            k => format!("{}th", k + 1),
        };
        format!(
            "{} validation worlds, every {} in order of number from the {place}; the rest tune",
            self.validation.len(),
            ordinal(self.rule.every)
        )
    }
}

fn ordinal(k: u32) -> String {
    match k {
        2 => "second".into(),
        3 => "third".into(),
        k => format!("{k}th"),
    }
}

/// What varies from trial to trial, as a real run of the challenge varies. Trial 0 is the
/// unvaried world; trial `k > 0` draws, from a seed of (world, trial) alone, in this order:
/// - the start, moved by up to `start_offset` m in x and in y (uniform): `run.py` resets the
///   robot until it is within 0.1 m of its start, so a real start is off by a few cm;
/// - the start heading, turned by up to `heading_offset_deg` degrees (uniform) from facing
///   the goal;
/// - the lidar's noise seed (under a lidar condition);
/// - the obstacles' phase, one time offset in `[0, phase)` s into every keyframed
///   obstacle's loop (DynaBARN): Gazebo animates the obstacles from the world's launch, and
///   the seconds until `run.py` starts the robot (its 5 s sleep, the reset loop's 1 s sleeps,
///   the stack's launch) vary from run to run;
/// - a start delay in `[0, start_delay)` s, whole steps, before the planner's first command
///   (the stack coming up): the robot waits at rest while the obstacles move on. Free on the
///   challenge's clock, charged on the episode's.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrialVariation {
    pub start_offset: f64,
    pub heading_offset_deg: f64,
    pub phase: f64,
    pub start_delay: f64,
}

impl Default for TrialVariation {
    fn default() -> Self {
        TrialVariation { start_offset: 0.05, heading_offset_deg: 5.0, phase: 10.0, start_delay: 1.0 }
    }
}

/// One trial's world: the scenario as varied, and the steps before the planner's first command.
#[derive(Debug, Clone)]
pub struct Trial {
    pub scenario: Scenario,
    pub control_delay_steps: u64,
}

/// The seed of a trial's draws, from the world's number and the trial's.
#[must_use]
pub fn trial_seed(world: u32, trial: u32) -> u64 {
    let mut mix = SplitMix64((u64::from(world) << 32) ^ u64::from(trial) ^ 0x7472_6961_6c73_0000);
    mix.next_u64()
}

impl TrialVariation {
    /// Checks the values; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        for (name, x) in [
            ("start_offset", self.start_offset),
            ("heading_offset_deg", self.heading_offset_deg),
            ("phase", self.phase),
            ("start_delay", self.start_delay),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(format!("trial_variation.{name}: must be a number of at least 0, got {x}"));
            }
        }
        Ok(())
    }

    /// Trial `trial` of `world` as a condition runs it (`world` already adapted to the
    /// condition); `None` for trial 0, which runs the world as it is.
    pub fn trial(&self, world: &World, trial: u32) -> anyhow::Result<Option<Trial>> {
        if trial == 0 {
            return Ok(None);
        }
        let mut rng = SplitMix64(trial_seed(world.id, trial));
        let mut s = world.scenario.clone();
        let (dx, dy) = (rng.uniform(-1.0, 1.0) * self.start_offset, rng.uniform(-1.0, 1.0) * self.start_offset);
        let turn = rng.uniform(-1.0, 1.0) * self.heading_offset_deg.to_radians();
        let lidar_seed = rng.next_u64();
        let phase = rng.uniform(0.0, 1.0) * self.phase;
        let delay = rng.uniform(0.0, 1.0) * self.start_delay;
        let facing = s.robot.heading.unwrap_or_else(|| {
            let d = world::Vec2::from(s.target.position) - world::Vec2::from(s.robot.position);
            d.y.atan2(d.x)
        });
        s.robot.position = [s.robot.position[0] + dx, s.robot.position[1] + dy];
        s.robot.heading = Some(facing + turn);
        if let Sensing::Lidar(l) = &mut s.sensing {
            l.sensor.seed = lidar_seed;
        }
        if phase > 0.0 {
            for o in &mut s.obstacles {
                if matches!(o.motion, Motion::Keyframes { .. }) {
                    *o = o.clone().with_phase(phase);
                }
            }
        }
        // Not `Scenario::validate`: a moving obstacle may lie on the goal (or anywhere) at the
        // trial's start, as it does at other times of the unvaried world. Only the start,
        // moved, must stay in the field.
        let start = world::Vec2::from(s.robot.position);
        if !s.field.contains(start) {
            return Err(harness::error::input(format!(
                "{} trial {trial}: the start moved to ({}, {}), outside the field",
                s.name, start.x, start.y
            )));
        }
        Ok(Some(Trial { control_delay_steps: (delay / s.dt).floor() as u64, scenario: s }))
    }
}

/// How a benchmark's runs are made and judged.
///
/// Trials run on the validation worlds: a tuning world runs trial 0 alone (constants are
/// chosen on one draw per world), a validation world every trial of its entrant, `trials`
/// (default 1) or, for a condition's headline entrants, `headline_trials` (default 10, as the
/// challenge runs each world); `trials_override` (`--trials K`) sets every entrant's. Without
/// a split every world is a validation world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Protocol {
    pub clock: ClockChoice,
    pub split: Option<Split>,
    pub variation: TrialVariation,
    pub trials: u32,
    pub headline_trials: u32,
    pub trials_override: Option<u32>,
}

impl Default for Protocol {
    fn default() -> Self {
        Protocol {
            clock: ClockChoice::default(),
            split: None,
            variation: TrialVariation::default(),
            trials: 1,
            headline_trials: 10,
            trials_override: None,
        }
    }
}

impl Protocol {
    /// The trials per validation world of the entrant labelled `label` under `condition`.
    #[must_use]
    pub fn trials_of(&self, condition: &super::conditions::Condition, label: &str) -> u32 {
        self.trials_override.unwrap_or(if condition.headline.iter().any(|h| h == label) {
            self.headline_trials
        } else {
            self.trials
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use world::ObstacleSpec;

    fn world(id: u32) -> World {
        let mut s =
            Scenario::report("w", vec![ObstacleSpec::keyframed(20.0, vec![[0.0, 5.0, 5.0], [10.0, 6.0, 5.0]], 0.2)]);
        s.robot.position = [0.0, 0.0];
        s.target.position = [0.0, 11.0];
        s.field = world::Field { left: -1.0, bottom: -1.0, right: 8.0, top: 12.0 };
        s.completion_tolerance = 1.0;
        World { id, scenario: s, t_opt: 5.0 }
    }

    #[test]
    fn trial_zero_is_the_world_and_the_others_vary_within_the_stated_bounds() {
        let v = TrialVariation::default();
        assert!(v.trial(&world(3), 0).unwrap().is_none());
        let mut delays = Vec::new();
        for trial in 1..=40 {
            let t = v.trial(&world(3), trial).unwrap().unwrap();
            let [x, y] = t.scenario.robot.position;
            assert!(x.abs() <= 0.05 && y.abs() <= 0.05 && (x, y) != (0.0, 0.0));
            let heading = t.scenario.robot.heading.unwrap();
            assert!((heading - std::f64::consts::FRAC_PI_2).abs() <= 5f64.to_radians());
            let Motion::Keyframes { phase, .. } = t.scenario.obstacles[0].motion else { unreachable!() };
            assert!((0.0..10.0).contains(&phase));
            assert!(t.control_delay_steps < 32);
            delays.push(t.control_delay_steps);
        }
        assert!(delays.iter().any(|d| *d > 16) && delays.iter().any(|d| *d < 16), "{delays:?}");
        // The same world and trial draw the same; another world or trial draws otherwise.
        let a = v.trial(&world(3), 2).unwrap().unwrap();
        assert_eq!(a.scenario, v.trial(&world(3), 2).unwrap().unwrap().scenario);
        assert_ne!(a.scenario, v.trial(&world(4), 2).unwrap().unwrap().scenario);
        assert_ne!(a.scenario, v.trial(&world(3), 3).unwrap().unwrap().scenario);
        // Nothing varied, nothing changes but the explicit heading.
        let none = TrialVariation { start_offset: 0.0, heading_offset_deg: 0.0, phase: 0.0, start_delay: 0.0 };
        let t = none.trial(&world(3), 5).unwrap().unwrap();
        assert_eq!(t.scenario.obstacles, world(3).scenario.obstacles);
        assert_eq!((t.scenario.robot.position, t.control_delay_steps), ([0.0, 0.0], 0));
    }

    #[test]
    fn the_split_is_a_fixed_rule_on_the_order_of_the_numbers() {
        let s = Split { every: 3, validation: 0 };
        // Numbers with gaps, as the published worlds have (the held-out ones are missing).
        let worlds: Vec<World> = [1, 2, 4, 5, 7, 8, 10].into_iter().map(world).collect();
        let parts = s.resolve(&worlds);
        assert_eq!(parts.validation_worlds().collect::<Vec<_>>(), [1, 5, 10]);
        assert_eq!((parts.part(2), parts.part(5)), ("tuning", "validation"));
        assert_eq!(
            parts.describe(),
            "3 validation worlds, every third in order of number from the first; the rest tune"
        );
        let second = Split { every: 3, validation: 1 }.resolve(&worlds);
        assert_eq!(second.validation_worlds().collect::<Vec<_>>(), [2, 7]);
        assert!(s.validate().is_ok());
        assert!(Split { every: 1, validation: 0 }.validate().unwrap_err().starts_with("split.every"));
        assert!(Split { every: 3, validation: 3 }.validate().unwrap_err().starts_with("split.validation"));
        assert!(TrialVariation { phase: -1.0, ..TrialVariation::default() }.validate().is_err());
    }
}
