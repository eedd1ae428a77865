//! A multi-object tracker for what moves: the scan cut into clusters, circles fitted, clusters
//! associated to tracks by global nearest neighbour inside a Mahalanobis gate, a
//! constant-velocity Kalman filter per track, and a life of tentative → confirmed → coasting
//! through occlusion → deleted, with ids never reused in an episode.
//!
//! 1. **Clusters** by the adaptive breakpoint of Borges and Aldon ("Line extraction in 2D range
//!    images for mobile robotics", J. Intell. Robot. Syst. 40, 2004): neighbours `pₙ₋₁, pₙ` split
//!    when `|pₙ − pₙ₋₁| > rₙ₋₁·sin Δφ / sin(λ − Δφ) + 3σᵣ`, with `λ` = 10° their suggestion and
//!    `σᵣ` the range noise; a beam without a return splits too.
//! 2. **Round clusters**: at least `min_points` returns whose Kåsa fit has a radius up to
//!    `max_radius`, residuals within `fit_tolerance` and its centre beyond the returns. Only
//!    these are tracked; the rest is static clutter for the costmap.
//! 3. **Association**: every track is predicted to now; the squared Mahalanobis distance of a
//!    centre from a prediction is `|ν|² / S` with `S = Pₓₓ + σₘ²` per axis (both axes share one
//!    covariance: same model, same noise); pairs beyond `gate` (9.21, the χ² with two degrees
//!    of freedom at 99%) are not allowed; the rest are assigned by the Hungarian method.
//! 4. **Filter**: constant velocity per axis, discrete white-noise acceleration `σₐ`
//!    (Bar-Shalom, Li and Kirubarajan, *Estimation with Applications to Tracking and
//!    Navigation*, 2001, §6.3.2). Once a track has `settled_hits` fits its radius is the mean
//!    of them and its centre is fitted with that radius known ([`crate::fit::known_radius`]):
//!    a lidar sees less than half a cylinder, and the free fit's centre wanders.
//! 5. **Life**: a new cluster starts a tentative track at rest, unless its centre lies inside a
//!    live track's circle (a piece of that object); `confirm_hits` hits confirm it;
//!    a tentative track missed once is deleted; a confirmed one coasts on its prediction for
//!    `coast_time`, then is deleted.
//! 6. **Movers**: a confirmed track with `mover_fits` fits, a mean radius of at least
//!    `min_mover_radius` (BARN's posts are 0.075 m; DynaBARN's movers 0.5 m) and a speed
//!    confidently above `mover_speed` (`|v| − 2σᵥ`) is a mover from then on. Its cluster's
//!    returns are set aside, so the costmap does not smear it as a wall.
//!
//! Nothing allocates per scan once the buffers have grown.

use serde::{Deserialize, Serialize};

use crate::fit::{kasa, known_radius};
use crate::hungarian::Hungarian;
use crate::math::{Real, Vec2};

/// The tracker's constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerConfig {
    /// Borges and Aldon's `λ`, rad.
    pub breakpoint_angle: Real,
    /// The lidar's range noise `σᵣ`, m.
    pub range_sigma: Real,
    pub min_points: u32,
    pub max_radius: Real,
    pub fit_tolerance: Real,
    /// Noise of a fitted centre `σₘ`, m, and of the acceleration `σₐ`, m/s².
    pub measurement_sigma: Real,
    pub acceleration_sigma: Real,
    /// A new track's velocity standard deviation, m/s.
    pub initial_speed_sigma: Real,
    /// The association gate on the squared Mahalanobis distance.
    pub gate: Real,
    pub confirm_hits: u32,
    /// How long a confirmed track coasts unseen, s.
    pub coast_time: Real,
    pub settled_hits: u32,
    pub mover_speed: Real,
    pub min_mover_radius: Real,
    pub mover_fits: u32,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        TrackerConfig {
            breakpoint_angle: 10.0_f64.to_radians(),
            range_sigma: 0.01,
            min_points: 4,
            max_radius: 1.0,
            fit_tolerance: 0.03,
            measurement_sigma: 0.05,
            acceleration_sigma: 1.0,
            initial_speed_sigma: 1.0,
            gate: 9.21,
            confirm_hits: 3,
            coast_time: 1.0,
            settled_hits: 5,
            mover_speed: 0.1,
            min_mover_radius: 0.15,
            mover_fits: 8,
        }
    }
}

impl TrackerConfig {
    /// Checks every constant; the error names the field and says why.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let positive = [
            ("breakpoint_angle", self.breakpoint_angle),
            ("max_radius", self.max_radius),
            ("fit_tolerance", self.fit_tolerance),
            ("measurement_sigma", self.measurement_sigma),
            ("acceleration_sigma", self.acceleration_sigma),
            ("initial_speed_sigma", self.initial_speed_sigma),
            ("gate", self.gate),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err((name, format!("must be positive and finite, got {v}")));
            }
        }
        for (name, v) in [
            ("range_sigma", self.range_sigma),
            ("coast_time", self.coast_time),
            ("mover_speed", self.mover_speed),
            ("min_mover_radius", self.min_mover_radius),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err((name, format!("must be non-negative and finite, got {v}")));
            }
        }
        if self.breakpoint_angle >= std::f64::consts::FRAC_PI_2 {
            return Err(("breakpoint_angle", format!("must be below π/2, got {}", self.breakpoint_angle)));
        }
        if self.min_points < 3 {
            return Err(("min_points", format!("a circle needs at least 3, got {}", self.min_points)));
        }
        Ok(())
    }
}

/// Where a track is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackState {
    Tentative,
    Confirmed,
    /// Confirmed, unseen this scan, predicted on.
    Coasting,
}

/// One tracked object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Unique in an episode, never reused.
    pub id: u64,
    pub state: TrackState,
    pub position: Vec2,
    pub velocity: Vec2,
    /// Per axis, the covariance of (position, velocity): m², m²/s, m²/s².
    pub covariance: [[Real; 2]; 2],
    /// The circle's radius: the last fit's, then the mean of the fits once settled.
    pub radius: Real,
    pub mover: bool,
    hits: u32,
    fits: u32,
    radius_sum: Real,
    unseen: Real,
}

impl Track {
    /// Standard deviation of the position on either axis, m.
    #[must_use]
    pub fn position_sigma(&self) -> Real {
        self.covariance[0][0].sqrt()
    }

    /// Standard deviation of the velocity on either axis, m/s.
    #[must_use]
    pub fn velocity_sigma(&self) -> Real {
        self.covariance[1][1].sqrt()
    }
}

#[derive(Debug, Clone, Copy)]
struct Cluster {
    /// Its returns in `points`, its beams in `beams`.
    start: usize,
    end: usize,
    centre: Vec2,
    radius: Real,
}

/// The tracker.
#[derive(Debug, Clone)]
pub struct Tracker {
    config: TrackerConfig,
    tracks: Vec<Track>,
    next_id: u64,
    points: Vec<Vec2>,
    beams: Vec<u32>,
    clusters: Vec<Cluster>,
    hungarian: Hungarian,
    matches: Vec<Option<usize>>,
    assigned: Vec<bool>,
    set_aside: Vec<bool>,
}

impl Tracker {
    #[must_use]
    pub fn new(config: TrackerConfig) -> Self {
        // Room for what a busy scan holds, so that scans after the first few allocate nothing.
        const OBJECTS: usize = 256;
        const RETURNS: usize = 4096;
        Tracker {
            config,
            tracks: Vec::with_capacity(OBJECTS),
            next_id: 0,
            points: Vec::with_capacity(RETURNS),
            beams: Vec::with_capacity(RETURNS),
            clusters: Vec::with_capacity(OBJECTS),
            hungarian: Hungarian::with_capacity(OBJECTS),
            matches: Vec::with_capacity(OBJECTS),
            assigned: Vec::with_capacity(OBJECTS),
            set_aside: Vec::with_capacity(RETURNS),
        }
    }

    #[must_use]
    pub fn config(&self) -> &TrackerConfig {
        &self.config
    }

    /// A new episode: no tracks, ids from 0 again.
    pub fn reset(&mut self) {
        self.tracks.clear();
        self.next_id = 0;
    }

    /// Every live track.
    #[must_use]
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// The confirmed movers.
    pub fn movers(&self) -> impl Iterator<Item = &Track> {
        self.tracks.iter().filter(|t| t.mover)
    }

    /// Whether beam `i` of the last scan belongs to a mover (the costmap does not mark it).
    #[must_use]
    pub fn is_set_aside(&self, i: usize) -> bool {
        self.set_aside.get(i).copied().unwrap_or(false)
    }

    /// One scan from `origin` (ranges with `INFINITY` for no return, unit directions, beam
    /// spacing in rad), `dt` after the last.
    pub fn update(&mut self, origin: Vec2, ranges: &[Real], directions: &[Vec2], spacing: Real, dt: Real) {
        self.cluster(origin, ranges, directions, spacing);
        for t in &mut self.tracks {
            predict(t, dt, self.config.acceleration_sigma);
        }
        self.associate();
        self.set_aside.clear();
        self.set_aside.resize(ranges.len(), false);
        self.correct_and_age(dt);
    }

    /// Steps 1 and 2 of the module docs.
    fn cluster(&mut self, origin: Vec2, ranges: &[Real], directions: &[Vec2], spacing: Real) {
        let c = self.config;
        self.points.clear();
        self.beams.clear();
        self.clusters.clear();
        let slack = spacing.sin() / (c.breakpoint_angle - spacing).sin().max(1e-9);
        let mut start = 0;
        // One step past the last beam closes the last cluster.
        #[allow(clippy::needless_range_loop)] // `i` runs one past the end of both slices
        for i in 0..=ranges.len() {
            let next = ranges.get(i).filter(|r| r.is_finite()).map(|&r| (origin + directions[i] * r, r));
            let split = match (next, self.points.last()) {
                (Some((p, _)), Some(last)) => {
                    let previous_range = ranges[self.beams[self.beams.len() - 1] as usize];
                    (p - last).norm() > previous_range * slack + 3.0 * c.range_sigma
                        || self.beams[self.beams.len() - 1] as usize + 1 != i
                }
                _ => true,
            };
            if split && self.points.len() > start {
                self.close(start, origin);
                start = self.points.len();
            }
            if let Some((p, _)) = next {
                self.points.push(p);
                self.beams.push(i as u32);
            }
        }
    }

    fn close(&mut self, start: usize, origin: Vec2) {
        let c = self.config;
        let end = self.points.len();
        if end - start < c.min_points as usize {
            return;
        }
        let pts = &self.points[start..end];
        let Some(fit) = kasa(pts) else { return };
        let mean = pts.iter().fold(Vec2::zeros(), |s, p| s + p) / pts.len() as Real;
        let beyond = (fit.centre - origin).norm() > (mean - origin).norm();
        if fit.radius <= c.max_radius && fit.rms <= c.fit_tolerance && beyond {
            self.clusters.push(Cluster { start, end, centre: fit.centre, radius: fit.radius });
        }
    }

    /// Step 3: the Hungarian assignment inside the gate, into `matches`.
    fn associate(&mut self) {
        let (tracks, clusters, c) = (&self.tracks, &self.clusters, self.config);
        let r2 = c.measurement_sigma * c.measurement_sigma;
        // Beyond the gate a pair costs more than any set of allowed pairs together, so the
        // assignment takes as many allowed pairs as it can before the cheapest.
        let forbidden = c.gate * (tracks.len() + clusters.len() + 1) as Real;
        let cost = |t: usize, k: usize| {
            let s = tracks[t].covariance[0][0] + r2;
            let d2 = (clusters[k].centre - tracks[t].position).norm_squared() / s;
            if d2 <= c.gate {
                d2
            } else {
                forbidden
            }
        };
        let answer = self.hungarian.solve(tracks.len(), clusters.len(), cost);
        self.matches.clear();
        self.matches.extend(answer.iter().enumerate().map(|(t, k)| k.filter(|&k| cost(t, k) <= c.gate)));
        self.assigned.clear();
        self.assigned.resize(clusters.len(), false);
        for k in self.matches.iter().flatten() {
            self.assigned[*k] = true;
        }
    }

    /// Steps 4 to 6: correct the matched tracks, age the rest, start new ones.
    fn correct_and_age(&mut self, dt: Real) {
        let c = self.config;
        for t in 0..self.tracks.len() {
            let track = &mut self.tracks[t];
            match self.matches[t] {
                Some(k) => {
                    let cluster = self.clusters[k];
                    let points = &self.points[cluster.start..cluster.end];
                    let (centre, radius) = if track.fits >= c.settled_hits {
                        let r = track.radius_sum / Real::from(track.fits);
                        (known_radius(points, r, cluster.centre).centre, r)
                    } else {
                        (cluster.centre, cluster.radius)
                    };
                    track.fits += 1;
                    track.radius_sum += radius;
                    track.radius =
                        if track.fits > c.settled_hits { track.radius_sum / Real::from(track.fits) } else { radius };
                    correct(track, centre, c.measurement_sigma);
                    track.hits += 1;
                    track.unseen = 0.0;
                    if track.hits >= c.confirm_hits {
                        track.state = TrackState::Confirmed;
                    }
                    if !track.mover && is_mover(track, &c) {
                        track.mover = true;
                    }
                    if track.mover {
                        for &b in &self.beams[cluster.start..cluster.end] {
                            self.set_aside[b as usize] = true;
                        }
                    }
                }
                None => {
                    track.unseen += dt;
                    if track.state != TrackState::Tentative {
                        track.state = TrackState::Coasting;
                    }
                }
            }
        }
        self.tracks.retain(|t| match t.state {
            TrackState::Tentative => t.unseen == 0.0,
            _ => t.unseen <= c.coast_time,
        });
        for k in 0..self.clusters.len() {
            let cl = self.clusters[k];
            // A cluster inside a live track's circle is a piece of that object (an arc split by
            // an occlusion, say), not a new one.
            let inside = |t: &Track| (t.position - cl.centre).norm() < t.radius;
            if self.assigned[k] || self.tracks.iter().any(inside) {
                continue;
            }
            let (p, v) = (c.measurement_sigma * c.measurement_sigma, c.initial_speed_sigma * c.initial_speed_sigma);
            self.tracks.push(Track {
                id: self.next_id,
                state: TrackState::Tentative,
                position: cl.centre,
                velocity: Vec2::zeros(),
                covariance: [[p, 0.0], [0.0, v]],
                radius: cl.radius,
                mover: false,
                hits: 1,
                fits: 1,
                radius_sum: cl.radius,
                unseen: 0.0,
            });
            self.next_id += 1;
        }
    }
}

fn is_mover(t: &Track, c: &TrackerConfig) -> bool {
    t.state == TrackState::Confirmed
        && t.fits >= c.mover_fits
        && t.radius_sum / Real::from(t.fits) >= c.min_mover_radius
        && t.velocity.norm() - 2.0 * t.velocity_sigma() > c.mover_speed
}

/// The constant-velocity prediction with discrete white-noise acceleration.
fn predict(t: &mut Track, dt: Real, sigma_a: Real) {
    t.position += t.velocity * dt;
    let [[p00, p01], [_, p11]] = t.covariance;
    let q = sigma_a * sigma_a;
    let (q00, q01, q11) = (q * dt.powi(4) / 4.0, q * dt.powi(3) / 2.0, q * dt * dt);
    let n00 = p00 + 2.0 * dt * p01 + dt * dt * p11 + q00;
    let n01 = p01 + dt * p11 + q01;
    let n11 = p11 + q11;
    t.covariance = [[n00, n01], [n01, n11]];
}

/// The Kalman correction by a measured centre.
fn correct(t: &mut Track, centre: Vec2, sigma_m: Real) {
    let [[p00, p01], [_, p11]] = t.covariance;
    let s = p00 + sigma_m * sigma_m;
    let (k0, k1) = (p00 / s, p01 / s);
    let innovation = centre - t.position;
    t.position += innovation * k0;
    t.velocity += innovation * k1;
    t.covariance = [[(1.0 - k0) * p00, (1.0 - k0) * p01], [(1.0 - k0) * p01, p11 - k1 * p01]];
}
