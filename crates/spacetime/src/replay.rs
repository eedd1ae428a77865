//! Prediction by replay: an obstacle that has been where it is now before, at the same
//! velocity, is predicted to do what it did then.
//!
//! Constant velocity is wrong beyond about a second for obstacles that turn (DynaBARN's
//! cylinders are, at the 90th percentile, 2.1 m off two seconds ahead). Many moving obstacles
//! repeat themselves, though: DynaBARN's loop through their keyframes with periods of 12 to
//! 88 s, as patrolling robots, conveyors and pendulum-like traffic do. Learning such *motion
//! patterns* from observation and predicting along them is an old idea in people-aware
//! navigation (Bennewitz, Burgard, Cielniak & Thrun, "Learning motion patterns of people for
//! compliant robot motion", IJRR 24(1), 2005); this is its simplest form, for one obstacle at
//! a time:
//!
//! - Every step, each obstacle's position and velocity go into its history (a ring of
//!   `memory` seconds, allocated at [`Replay::reset`]).
//! - An obstacle without a *lag* is searched for one (every `search_every` seconds): the past
//!   sample, at least `min_lag` and the prediction horizon back, that is nearest its present
//!   state, accepted within `position_tolerance` and `velocity_tolerance`. A recurrence of a
//!   periodic motion is such a lag, up to a step.
//! - An obstacle with a lag is checked every step: while its present state still matches the
//!   one a lag ago, its position `t` ahead is its present one plus the displacement it made in
//!   the `t` after the matched sample. When the check fails, the lag is dropped, and
//!   constant velocity stands in until another is found.
//!
//! Obstacles are known by their index in the observation, so it needs stable identities (the
//! ideal condition's obstacles; a tracker's would do while it keeps its tracks). When the
//! number of obstacles changes, the histories start again. Nothing is allocated after
//! `reset`; a step costs O(obstacles), a search O(obstacles × memory / dt).

use serde::{Deserialize, Serialize};
use world::config::{self, ConfigError};
use world::{ObstacleState, Real, Vec2};

/// The predictor's constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReplayConfig {
    /// How much history is kept, s.
    pub memory: Real,
    /// The shortest recurrence accepted, s (below it, an obstacle at rest or on a straight
    /// line would match itself a moment ago).
    pub min_lag: Real,
    /// How near the past state must be to the present one: position, m, and velocity, m/s.
    pub position_tolerance: Real,
    pub velocity_tolerance: Real,
    /// How often an obstacle without a lag is searched for one, s.
    pub search_every: Real,
    /// Added per second of prediction to a replayed obstacle, m/s (the planner's `growth`
    /// stays for the obstacles predicted at constant velocity).
    pub growth: Real,
}

impl Default for ReplayConfig {
    fn default() -> Self {
        ReplayConfig {
            memory: 100.0,
            min_lag: 5.0,
            position_tolerance: 0.05,
            velocity_tolerance: 0.1,
            search_every: 0.25,
            growth: 0.0,
        }
    }
}

impl ReplayConfig {
    /// Checks every constant; the error names the field (prefixed `replay.`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::within("replay.memory", self.memory, 1e-3, 3600.0)?;
        config::within("replay.min_lag", self.min_lag, 0.0, self.memory)?;
        config::positive("replay.position_tolerance", self.position_tolerance)?;
        config::positive("replay.velocity_tolerance", self.velocity_tolerance)?;
        config::within("replay.search_every", self.search_every, 0.0, 3600.0)?;
        config::within("replay.growth", self.growth, 0.0, 10.0)
    }
}

/// The histories and the lags found in them.
#[derive(Debug, Clone)]
pub struct Replay {
    config: ReplayConfig,
    dt: Real,
    /// Samples kept per obstacle, and how many have been recorded in all.
    capacity: usize,
    recorded: usize,
    /// `[obstacle · capacity + sample % capacity]`: position and velocity.
    history: Vec<(Vec2, Vec2)>,
    /// Per obstacle: the lag in samples, if one holds.
    lags: Vec<Option<usize>>,
    /// The samples of the prediction horizon a lag must cover.
    horizon_samples: usize,
}

impl Replay {
    /// An empty predictor; [`Replay::reset`] sizes it.
    #[must_use]
    pub fn new(config: ReplayConfig) -> Self {
        Replay { config, dt: 1.0, capacity: 0, recorded: 0, history: Vec::new(), lags: Vec::new(), horizon_samples: 0 }
    }

    /// Starts again for `obstacles` obstacles seen every `dt`, predicted up to `horizon` ahead.
    pub fn reset(&mut self, obstacles: usize, dt: Real, horizon: Real) {
        self.dt = dt;
        // `as` saturates; the config's bounds keep it finite.
        self.capacity = ((self.config.memory / dt).ceil() as usize).max(1);
        self.horizon_samples = (horizon / dt).ceil() as usize + 1;
        self.recorded = 0;
        self.history.clear();
        self.history.resize(obstacles * self.capacity, (Vec2::zeros(), Vec2::zeros()));
        self.lags.clear();
        self.lags.resize(obstacles, None);
    }

    fn at(&self, obstacle: usize, sample: usize) -> (Vec2, Vec2) {
        self.history[obstacle * self.capacity + sample % self.capacity]
    }

    fn matches(&self, past: (Vec2, Vec2), now: &ObstacleState) -> bool {
        (past.0 - now.position).norm() <= self.config.position_tolerance
            && (past.1 - now.velocity).norm() <= self.config.velocity_tolerance
    }

    /// Records this step's obstacles, checks the lags and searches for missing ones.
    pub fn observe(&mut self, obstacles: &[ObstacleState]) {
        if obstacles.len() != self.lags.len() {
            // New identities: nothing learnt holds.
            let (dt, horizon) = (self.dt, self.horizon_samples as Real * self.dt);
            self.reset(obstacles.len(), dt, horizon);
        }
        let now = self.recorded;
        for (i, o) in obstacles.iter().enumerate() {
            self.history[i * self.capacity + now % self.capacity] = (o.position, o.velocity);
        }
        self.recorded += 1;
        let search_period = ((self.config.search_every / self.dt).round() as usize).max(1);
        for (i, o) in obstacles.iter().enumerate() {
            if let Some(lag) = self.lags[i] {
                if !self.matches(self.at(i, now - lag), o) {
                    self.lags[i] = None;
                }
            }
            if self.lags[i].is_none() && now.is_multiple_of(search_period) {
                self.lags[i] = self.search(i, o, now);
            }
        }
    }

    /// The lag whose past state is nearest `o`'s now, if within the tolerances.
    fn search(&self, obstacle: usize, o: &ObstacleState, now: usize) -> Option<usize> {
        let shortest = ((self.config.min_lag / self.dt).ceil() as usize).max(self.horizon_samples).max(1);
        let longest = now.min(self.capacity - 1);
        let (tp, tv) = (self.config.position_tolerance, self.config.velocity_tolerance);
        let mut best: Option<(Real, usize)> = None;
        for lag in shortest..=longest {
            let (p, v) = self.at(obstacle, now - lag);
            let error = (p - o.position).norm_squared() / (tp * tp) + (v - o.velocity).norm_squared() / (tv * tv);
            // Each term within its tolerance: the sum is at most 2 (the check is `matches`).
            if error <= 2.0 && best.is_none_or(|(e, _)| error < e) && self.matches((p, v), o) {
                best = Some((error, lag));
            }
        }
        best.map(|(_, lag)| lag)
    }

    /// Where obstacle `obstacle`, now at `position`, will be `t` ahead, if a lag holds for it
    /// and `t` is shorter than the lag (every lag covers the horizon given to `reset`).
    #[must_use]
    pub fn predict(&self, obstacle: usize, position: Vec2, t: Real) -> Option<Vec2> {
        let lag = (*self.lags.get(obstacle)?)?;
        let now = self.recorded.checked_sub(1)?;
        let ahead = t / self.dt;
        let whole = ahead.floor();
        // Both samples must be recorded: `t` within the lag.
        if whole as usize + 1 > lag {
            return None;
        }
        let base = now - lag;
        let k = base + whole as usize;
        let f = ahead - whole;
        let a = self.at(obstacle, k).0;
        let b = self.at(obstacle, k + 1).0;
        let then = a + (b - a) * f;
        Some(position + (then - self.at(obstacle, base).0))
    }

    /// How many obstacles are replayed now.
    #[must_use]
    pub fn replayed(&self) -> usize {
        self.lags.iter().filter(|l| l.is_some()).count()
    }

    #[must_use]
    pub fn config(&self) -> &ReplayConfig {
        &self.config
    }
}
