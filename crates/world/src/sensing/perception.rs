//! From a scan to the obstacles a planner is given: each return as a point, or the returns
//! grouped into circles, whose velocities a tracker estimates from scan to scan.
//!
//! Circles, step by step:
//! 1. **Clusters**: consecutive returns closer than `cluster_gap` plus three beam spacings at
//!    their range; a beam without a return ends a cluster.
//! 2. **Round objects**: a cluster of at least five returns whose algebraic circle fit (Kåsa
//!    1976) has a radius up to `max_fit_radius`, residuals within `fit_tolerance`, its centre
//!    beyond the returns and a chord (first to last return) of at least 1.5 radii (a cylinder
//!    shows nearly its diameter; a gently curved wall fits a large circle with a short chord,
//!    which would reach far beside the returns), is one circle. Its radius is the largest distance from the
//!    centre to a return, so the circle holds everything seen of it.
//! 3. **Walls**: any other cluster is cut into pieces of at most `chunk_length`; each piece is
//!    the circle through its two ends whose centre lies ¾ of a piece's length behind its
//!    middle, on the chord's normal that points away from the sensor. It bulges 0.15 of its
//!    length in front of the returns (`√(0.75² + 0.5²) − 0.75`, 3 cm for a 0.2 m piece), so it
//!    narrows a gap by less than an inflated disc would, and reaches 0.33 m behind; its
//!    radius grows until every return of the piece is inside.
//! 4. **Velocities** ([`Tracker`]): round objects only. Walls are reported at rest: their
//!    pieces are cut afresh each scan and their centres slide as the robot moves.
//!
//! Nothing here allocates once the buffers have grown to the largest scan.

use serde::{Deserialize, Serialize};

use crate::config::{self, ConfigError};
use crate::math::{Real, Vec2};
use crate::obstacle::ObstacleState;
use crate::sensing::lidar::Scan;
use crate::sensing::stack::{Stack, StackConfig};
use crate::sensing::tracker::{Tracker, TrackerConfig};

/// What the planner is given.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[allow(clippy::large_enum_variant)] // a config, copied once per episode; boxing it would cost `Copy` everywhere
pub enum Representation {
    /// Round objects and wall pieces as circles, with tracked velocities.
    #[default]
    Circles,
    /// Every return as a point obstacle (radius 0, at rest): the report's chapter 9 asks for
    /// obstacles as arrays of points.
    Points,
    /// What a robot's stack hands a local planner: a rolling costmap's occupied cells and the
    /// tracked movers ([`crate::sensing::stack`]).
    Costmap(StackConfig),
}

/// The perception's constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PerceptionConfig {
    pub representation: Representation,
    /// Largest gap between neighbouring returns of one cluster, m (plus three beam spacings
    /// at their range).
    pub cluster_gap: Real,
    /// Largest radius a fitted round object may have, m.
    pub max_fit_radius: Real,
    /// Largest RMS distance of a round object's returns from its circle, m.
    pub fit_tolerance: Real,
    /// Largest length of a wall piece, m.
    pub chunk_length: Real,
    /// Smallest radius of any circle, m.
    pub min_radius: Real,
    pub tracker: TrackerConfig,
}

impl Default for PerceptionConfig {
    fn default() -> Self {
        PerceptionConfig {
            representation: Representation::Circles,
            cluster_gap: 0.1,
            max_fit_radius: 1.0,
            fit_tolerance: 0.02,
            chunk_length: 0.2,
            min_radius: 0.03,
            tracker: TrackerConfig::default(),
        }
    }
}

impl PerceptionConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::positive("cluster_gap", self.cluster_gap)?;
        config::positive("max_fit_radius", self.max_fit_radius)?;
        config::positive("fit_tolerance", self.fit_tolerance)?;
        config::positive("chunk_length", self.chunk_length)?;
        config::positive("min_radius", self.min_radius)?;
        if let Representation::Costmap(stack) = &self.representation {
            stack.validate().map_err(|e| e.within("costmap").within("representation"))?;
        }
        self.tracker.validate().map_err(|e| e.within("tracker"))
    }
}

/// A circle found in a scan; `round` when it is a fitted object rather than a wall piece.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    pub centre: Vec2,
    pub radius: Real,
    pub round: bool,
}

/// Turns scans into obstacles.
#[derive(Debug, Clone)]
pub struct Perception {
    config: PerceptionConfig,
    points: Vec<Vec2>,
    circles: Vec<Circle>,
    tracker: Tracker,
    /// The costmap and tracks, under [`Representation::Costmap`].
    stack: Option<Box<Stack>>,
}

impl Perception {
    #[must_use]
    pub fn new(config: PerceptionConfig) -> Self {
        let stack = match config.representation {
            Representation::Costmap(c) => Some(Box::new(Stack::new(c))),
            _ => None,
        };
        Perception { config, points: Vec::new(), circles: Vec::new(), tracker: Tracker::new(config.tracker), stack }
    }

    /// Forgets every track (a new episode).
    pub fn reset(&mut self) {
        self.tracker.reset();
        if let Some(s) = &mut self.stack {
            s.reset();
        }
    }

    /// The costmap and its tracks, under [`Representation::Costmap`].
    #[must_use]
    pub fn stack(&self) -> Option<&Stack> {
        self.stack.as_deref()
    }

    /// The circles of the last scan (empty for points).
    #[must_use]
    pub fn circles(&self) -> &[Circle] {
        &self.circles
    }

    /// The obstacles `scan` shows, `dt` after the previous scan, into `out`.
    pub fn perceive(&mut self, scan: &Scan, dt: Real, out: &mut Vec<ObstacleState>) {
        out.clear();
        match self.config.representation {
            Representation::Points => {
                out.extend((0..scan.ranges.len()).filter_map(|i| scan.point(i)).map(|p| ObstacleState {
                    position: p,
                    velocity: Vec2::zeros(),
                    radius: 0.0,
                }));
            }
            Representation::Circles => {
                self.find_circles(scan);
                self.tracker.update(&self.circles, dt);
                for (c, v) in self.circles.iter().zip(self.tracker.velocities()) {
                    out.push(ObstacleState { position: c.centre, velocity: *v, radius: c.radius });
                }
            }
            Representation::Costmap(_) => {
                if let Some(stack) = &mut self.stack {
                    stack.perceive(scan, dt, out);
                }
            }
        }
    }

    /// Steps 1 to 3 of the module docs.
    fn find_circles(&mut self, scan: &Scan) {
        self.circles.clear();
        let mut start = 0;
        let n = scan.ranges.len();
        while start < n {
            self.points.clear();
            let mut i = start;
            while i < n {
                let Some(p) = scan.point(i) else { break };
                if let Some(last) = self.points.last() {
                    let gap = self.config.cluster_gap + 3.0 * scan.spacing * scan.ranges[i];
                    if (p - last).norm_squared() > gap * gap {
                        break;
                    }
                }
                self.points.push(p);
                i += 1;
            }
            if !self.points.is_empty() {
                self.cluster_circles(scan.origin);
            }
            start = if i == start { i + 1 } else { i };
        }
    }

    fn cluster_circles(&mut self, origin: Vec2) {
        let cfg = self.config;
        if let Some(c) = fit_round(&self.points, origin, &cfg) {
            self.circles.push(c);
            return;
        }
        let mut k = 0;
        while k < self.points.len() {
            let mut end = k;
            while end + 1 < self.points.len()
                && (self.points[end + 1] - self.points[k]).norm_squared() <= cfg.chunk_length * cfg.chunk_length
            {
                end += 1;
            }
            self.circles.push(wall_piece(&self.points[k..=end], origin, cfg.min_radius));
            k = end + 1;
        }
    }
}

/// Kåsa's algebraic fit, accepted only as the module docs say.
fn fit_round(points: &[Vec2], origin: Vec2, cfg: &PerceptionConfig) -> Option<Circle> {
    if points.len() < 5 {
        return None;
    }
    let perception::fit::Algebraic { centre, radius: r, mean } = perception::fit::kasa_circle(points)?;
    let beyond = (centre - origin).norm() > (mean - origin).norm();
    // A real cylinder shows an arc whose chord is nearly its diameter; a gently curved wall
    // fits a large circle with a short chord, which would reach far beside the returns.
    let chord = (points[points.len() - 1] - points[0]).norm();
    // The cheap tests first: most clusters in clutter are walls, and fail one of them.
    if r > cfg.max_fit_radius || !beyond || chord < 1.5 * r {
        return None;
    }
    if perception::fit::rms(points, centre, r) > cfg.fit_tolerance {
        return None;
    }
    // One square root for the farthest return (the root is monotone and correctly rounded, so
    // this is the largest of the distances exactly).
    let radius =
        points.iter().map(|p| (p - centre).norm_squared()).fold(0.0, Real::max).sqrt().max(r.max(cfg.min_radius));
    Some(Circle { centre, radius, round: true })
}

/// How far behind a wall piece's middle its circle's centre lies, in piece lengths.
const WALL_DEPTH: Real = 0.75;

/// The circle of one wall piece (step 3 of the module docs).
fn wall_piece(points: &[Vec2], origin: Vec2, min_radius: Real) -> Circle {
    let (a, b) = (points[0], points[points.len() - 1]);
    let middle = 0.5 * (a + b);
    let length = (b - a).norm();
    let seen = middle - origin;
    let seen = if seen.norm() > 0.0 { seen / seen.norm() } else { Vec2::zeros() };
    if length == 0.0 {
        // A lone return: a small circle just behind it.
        return Circle { centre: a + seen * min_radius, radius: min_radius, round: false };
    }
    // The normal of the chord that points away from the sensor.
    let chord = (b - a) / length;
    let mut normal = Vec2::new(-chord.y, chord.x);
    if normal.dot(&seen) < 0.0 {
        normal = -normal;
    }
    let centre = middle + normal * (WALL_DEPTH * length);
    let radius = points.iter().map(|p| (p - centre).norm_squared()).fold(0.0, Real::max).sqrt().max(min_radius);
    Circle { centre, radius, round: false }
}
