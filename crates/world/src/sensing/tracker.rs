//! Obstacle velocities from successive scans: nearest-neighbour association and an α-β
//! filter per track (Kalata 1984), the simplest tracker with a steady-state velocity estimate.
//!
//! Each scan, every track's position is predicted (`x + v·dt`); each round object of the scan
//! takes the nearest unclaimed track within `gate` (candidates found by a sort on x and a
//! binary search, so association costs O(n log n)), and corrects it: `x ← x̂ + α·r`,
//! `v ← v + β·r/dt`, with `r` the measured minus the predicted centre. An object without a
//! track starts one at rest; a track unseen for `max_missed` scans is dropped. A velocity is
//! reported once a track has been seen `min_age` times and exceeds `static_speed`; below
//! that it is zero, so that fit noise does not set static cylinders moving. Wall pieces are
//! never tracked (see [`crate::sensing::perception`]).

use serde::{Deserialize, Serialize};

use crate::config::{self, ConfigError};
use crate::math::{Real, Vec2};
use crate::sensing::perception::Circle;

/// The tracker's constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerConfig {
    /// Largest distance between a prediction and its measurement, m.
    pub gate: Real,
    /// Position and velocity gains.
    pub alpha: Real,
    pub beta: Real,
    /// Scans a track must be seen before its velocity is used.
    pub min_age: u32,
    /// Speeds below this are reported as zero, m/s.
    pub static_speed: Real,
    /// Scans a track may go unseen before it is dropped.
    pub max_missed: u32,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        TrackerConfig { gate: 0.3, alpha: 0.5, beta: 0.1, min_age: 4, static_speed: 0.15, max_missed: 8 }
    }
}

impl TrackerConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::positive("gate", self.gate)?;
        config::within("alpha", self.alpha, 0.0, 1.0)?;
        config::within("beta", self.beta, 0.0, 1.0)?;
        config::non_negative("static_speed", self.static_speed)
    }
}

#[derive(Debug, Clone, Copy)]
struct Track {
    position: Vec2,
    velocity: Vec2,
    seen: u32,
    missed: u32,
    claimed: bool,
}

/// Tracks of the round objects, and each circle's velocity for the last scan.
#[derive(Debug, Clone)]
pub struct Tracker {
    config: TrackerConfig,
    tracks: Vec<Track>,
    /// Track indices in order of predicted x.
    order: Vec<u32>,
    velocities: Vec<Vec2>,
}

impl Tracker {
    #[must_use]
    pub fn new(config: TrackerConfig) -> Self {
        Tracker { config, tracks: Vec::new(), order: Vec::new(), velocities: Vec::new() }
    }

    pub fn reset(&mut self) {
        self.tracks.clear();
    }

    /// Each circle's velocity, in the order of the last [`Tracker::update`].
    #[must_use]
    pub fn velocities(&self) -> &[Vec2] {
        &self.velocities
    }

    /// Associates `circles` (a scan `dt` after the last) with the tracks and corrects them.
    pub fn update(&mut self, circles: &[Circle], dt: Real) {
        let cfg = self.config;
        for t in &mut self.tracks {
            t.position += t.velocity * dt;
            t.claimed = false;
        }
        self.order.clear();
        self.order.extend(0..self.tracks.len() as u32);
        let tracks = &self.tracks;
        self.order.sort_unstable_by(|&a, &b| tracks[a as usize].position.x.total_cmp(&tracks[b as usize].position.x));
        self.velocities.clear();
        let existing = self.tracks.len();
        for c in circles {
            if !c.round {
                self.velocities.push(Vec2::zeros());
                continue;
            }
            let velocity = match self.nearest(c.centre) {
                Some(k) => {
                    let t = &mut self.tracks[k];
                    let residual = c.centre - t.position;
                    t.position += residual * cfg.alpha;
                    t.velocity += residual * (cfg.beta / dt);
                    t.seen += 1;
                    t.missed = 0;
                    t.claimed = true;
                    let fast = t.velocity.norm() >= cfg.static_speed;
                    if t.seen >= cfg.min_age && fast {
                        t.velocity
                    } else {
                        Vec2::zeros()
                    }
                }
                None => {
                    self.tracks.push(Track {
                        position: c.centre,
                        velocity: Vec2::zeros(),
                        seen: 1,
                        missed: 0,
                        claimed: true,
                    });
                    Vec2::zeros()
                }
            };
            self.velocities.push(velocity);
        }
        // Tracks born this scan are claimed; the old ones unseen age, and go after max_missed.
        let max_missed = cfg.max_missed;
        for t in &mut self.tracks[..existing] {
            if !t.claimed {
                t.missed += 1;
            }
        }
        self.tracks.retain(|t| t.missed <= max_missed);
    }

    /// The nearest unclaimed track (of those existing before this scan) within the gate.
    fn nearest(&self, centre: Vec2) -> Option<usize> {
        let gate = self.config.gate;
        let start = self.order.partition_point(|&k| self.tracks[k as usize].position.x < centre.x - gate);
        let mut best: Option<(usize, Real)> = None;
        for &k in &self.order[start..] {
            let t = &self.tracks[k as usize];
            if t.position.x > centre.x + gate {
                break;
            }
            let d = (t.position - centre).norm();
            if !t.claimed && d <= gate && best.is_none_or(|(_, b)| d < b) {
                best = Some((k as usize, d));
            }
        }
        best.map(|(k, _)| k)
    }
}
