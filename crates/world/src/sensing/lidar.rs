//! A 2-D lidar: beams fanned about the robot's heading, each returning the exact distance to
//! the first circle it meets, then Gaussian range noise and dropout from a seeded generator.
//!
//! The defaults are the BARN challenge's sensor: its `run.py` mounts a Hokuyo UST-10LX
//! (`JACKAL_LASER_MODEL=ust10`), whose Gazebo model in `jackal_description`
//! (`hokuyo_ust10.urdf.xacro`) has 720 samples from −2.35619 to 2.35619 rad (270°), ranges
//! 0.1 to 30 m, at 50 Hz. The range noise, 0.01 m standard deviation, is the usual Gazebo Hokuyo
//! model's (±30 mm at 3σ, the sensor's published accuracy); Gazebo models no dropout, so its
//! default is 0.
//!
//! Casting is exact and costs O(obstacles + beams each obstacle subtends): an obstacle at
//! distance `D` with radius `r` can only meet the beams within `asin(r/D)` of its bearing, so
//! only those are cast against it. That angular interval is the index; a grid over the plane
//! would cull nothing at a 30 m range in worlds of 5 × 14 m (BARN) or 22 × 20 m (DynaBARN).
//! Obstacles are cast in rings of distance, nearest first, and a beam is tried against an
//! obstacle only while its range so far exceeds the obstacle's nearest distance, so what the
//! near ones hide costs a comparison. The noise is a ziggurat normal ([`SplitMix64::normal`]).

use serde::{Deserialize, Serialize};

use crate::config::{self, ConfigError};
use crate::math::{Real, Vec2};
use crate::obstacle::ObstacleState;
use crate::rng::SplitMix64;

/// The sensor's constants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LidarConfig {
    /// Beams per scan.
    pub beams: u32,
    /// Field of view, rad, centred on the heading (the first beam at `−fov/2`).
    pub fov: Real,
    /// Shortest and longest range, m; a true range beyond `range_max` returns nothing.
    pub range_min: Real,
    pub range_max: Real,
    /// Standard deviation of the Gaussian range noise, m.
    pub noise: Real,
    /// Probability that a beam returns nothing.
    pub dropout: Real,
    /// How far ahead of the robot's centre, along its heading, the sensor sits, m.
    pub offset: Real,
    /// Seed of the noise; the same seed gives the same scans.
    pub seed: u64,
}

impl Default for LidarConfig {
    fn default() -> Self {
        LidarConfig {
            beams: 720,
            fov: 2.0 * 2.35619,
            range_min: 0.1,
            range_max: 30.0,
            noise: 0.01,
            dropout: 0.0,
            offset: 0.0,
            seed: 0,
        }
    }
}

impl LidarConfig {
    /// Checks every constant; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(2..=100_000).contains(&self.beams) {
            return Err(ConfigError::new("beams", format!("must lie in [2, 100000], got {}", self.beams)));
        }
        config::within("fov", self.fov, 1e-6, std::f64::consts::TAU)?;
        config::non_negative("range_min", self.range_min)?;
        config::positive("range_max", self.range_max)?;
        if self.range_max <= self.range_min {
            return Err(ConfigError::new("range_max", format!("must exceed range_min ({})", self.range_min)));
        }
        config::non_negative("noise", self.noise)?;
        config::below("dropout", self.dropout, 0.0, 1.0)?;
        config::finite("offset", self.offset)
    }

    /// The angle between neighbouring beams, rad. A full circle has no beam twice.
    #[must_use]
    pub fn spacing(&self) -> Real {
        if self.fov >= std::f64::consts::TAU - 1e-9 {
            self.fov / Real::from(self.beams)
        } else {
            self.fov / Real::from(self.beams - 1)
        }
    }
}

/// One scan: where it was taken from and each beam's range (`INFINITY`: no return).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scan {
    pub origin: Vec2,
    pub heading: Real,
    /// The first beam's angle from the heading, and the spacing, rad.
    pub first: Real,
    pub spacing: Real,
    pub ranges: Vec<Real>,
    /// Each beam's unit direction in the world.
    pub directions: Vec<Vec2>,
}

impl Scan {
    /// Beam `i`'s direction in the world, rad.
    #[must_use]
    pub fn angle(&self, i: usize) -> Real {
        self.heading + self.first + self.spacing * i as Real
    }

    /// Where beam `i` hit, if it returned.
    #[must_use]
    pub fn point(&self, i: usize) -> Option<Vec2> {
        let r = self.ranges[i];
        r.is_finite().then(|| self.origin + self.directions[i] * r)
    }
}

/// The sensor, with its precomputed beam directions and its noise generator.
#[derive(Debug, Clone)]
pub struct Lidar {
    config: LidarConfig,
    /// Each beam's direction relative to the heading, `(cos, sin)`.
    beams: Vec<(Real, Real)>,
    rng: SplitMix64,
}

impl Lidar {
    #[must_use]
    pub fn new(config: LidarConfig) -> Self {
        let spacing = config.spacing();
        let beams = (0..config.beams)
            .map(|i| {
                let a = -0.5 * config.fov + spacing * Real::from(i);
                (a.cos(), a.sin())
            })
            .collect();
        Lidar { config, beams, rng: SplitMix64(config.seed) }
    }

    #[must_use]
    pub fn config(&self) -> &LidarConfig {
        &self.config
    }

    /// Starts the noise sequence again (a new episode).
    pub fn reset(&mut self) {
        self.rng = SplitMix64(self.config.seed);
    }

    /// A scan from the robot at `centre` facing `heading`: exact ranges, then noise.
    pub fn scan(&mut self, centre: Vec2, heading: Real, obstacles: &[ObstacleState], out: &mut Scan) {
        self.exact(centre, heading, obstacles, out);
        self.corrupt(&mut out.ranges);
    }

    /// The true ranges (`INFINITY` beyond `range_max`), without noise or dropout.
    pub fn exact(&self, centre: Vec2, heading: Real, obstacles: &[ObstacleState], out: &mut Scan) {
        let c = &self.config;
        let (sh, ch) = heading.sin_cos();
        out.origin = centre + Vec2::new(ch, sh) * c.offset;
        out.heading = heading;
        out.first = -0.5 * c.fov;
        out.spacing = c.spacing();
        out.ranges.clear();
        out.ranges.resize(self.beams.len(), Real::INFINITY);
        out.directions.clear();
        out.directions.extend(self.beams.iter().map(|&(ca, sa)| Vec2::new(ch * ca - sh * sa, sh * ca + ch * sa)));
        let heading = Vec2::new(ch, sh);
        // Near obstacles first, so that the beams they stop skip what lies behind (a beam is
        // tried against an obstacle only if its range so far exceeds the obstacle's nearest
        // distance): rings, not a sort, to keep the scan free of allocation and O(obstacles).
        let mut inner = 0.0;
        for outer in OCCLUSION_RINGS {
            let (inner2, outer2) = (inner * inner, outer * outer);
            for o in obstacles {
                let rel = o.position - out.origin;
                let d2 = rel.norm_squared();
                if d2 >= inner2 && d2 < outer2 {
                    self.cast(out, o, rel, d2, heading);
                }
            }
            inner = outer;
        }
        for r in &mut out.ranges {
            if *r > c.range_max {
                *r = Real::INFINITY;
            }
        }
    }

    /// Casts the beams `o` subtends against it, keeping each beam's nearest hit; `rel` is its
    /// centre seen from the sensor and `d2 = |rel|²`.
    fn cast(&self, out: &mut Scan, o: &ObstacleState, rel: Vec2, d2: Real, heading: Vec2) {
        let r2 = o.radius * o.radius;
        if d2 <= r2 {
            // The sensor is inside the obstacle: every beam sees it at once.
            out.ranges.iter_mut().for_each(|r| *r = 0.0);
            return;
        }
        let reach = self.config.range_max + o.radius;
        if d2 > reach * reach {
            return;
        }
        let (pi, tau) = (std::f64::consts::PI, std::f64::consts::TAU);
        // Only which beams to try is bounded here, so both angles may err outwards: the
        // bearing by `fast_atan2`'s error, the half-width as tan(asin(r/D)) ≥ asin(r/D). Each
        // beam tried is then cast exactly.
        let bearing = fast_atan2(heading.perp(&rel), heading.dot(&rel));
        let half = o.radius / (d2 - r2).sqrt() + ATAN2_MARGIN;
        let nearest = d2.sqrt() - o.radius;
        let n = self.beams.len() as i64;
        let per_beam = 1.0 / out.spacing;
        // Beam i sits at first + i·spacing; the obstacle covers [bearing − half, bearing + half]
        // modulo a full turn: shifted by a turn only where that interval crosses ±π.
        let shifts = [(0.0, true), (tau, bearing - half < -pi), (-tau, bearing + half > pi)];
        for (shift, _) in shifts.into_iter().filter(|s| s.1) {
            let lo = ceil((bearing - half + shift - out.first) * per_beam);
            let hi = floor((bearing + half + shift - out.first) * per_beam);
            for i in lo.max(0)..=hi.min(n - 1) {
                if out.ranges[i as usize] <= nearest {
                    continue;
                }
                let b = out.directions[i as usize].dot(&rel);
                let disc = b * b - (d2 - r2);
                if disc < 0.0 || b <= 0.0 {
                    continue;
                }
                let t = b - disc.sqrt();
                let slot = &mut out.ranges[i as usize];
                if t < *slot {
                    *slot = t;
                }
            }
        }
    }

    /// Noise and dropout on true ranges, in beam order (the generator draws the same numbers
    /// for the same scan).
    fn corrupt(&mut self, ranges: &mut [Real]) {
        let c = self.config;
        for r in ranges {
            if !r.is_finite() {
                continue;
            }
            if c.dropout > 0.0 && self.rng.uniform(0.0, 1.0) < c.dropout {
                *r = Real::INFINITY;
                continue;
            }
            let noisy = if c.noise > 0.0 { *r + c.noise * self.rng.normal() } else { *r };
            *r = noisy.clamp(c.range_min, c.range_max);
        }
    }
}

/// The outer radii of the rings the obstacles are cast in, m; the last holds every obstacle.
const OCCLUSION_RINGS: [Real; 3] = [1.0, 3.0, Real::INFINITY];

/// `x.ceil()` and `x.floor()` as integers, inline (the library calls cost more than the cast
/// of a far obstacle). Beyond ±2⁶² the value saturates, as `as` does; a beam index never is.
#[inline]
fn floor(x: Real) -> i64 {
    let t = x as i64;
    if (t as Real) > x {
        t - 1
    } else {
        t
    }
}

#[inline]
fn ceil(x: Real) -> i64 {
    let t = x as i64;
    if (t as Real) < x {
        t + 1
    } else {
        t
    }
}

/// What the beam window is widened by, rad: eight times `fast_atan2`'s largest error, and 1.5% of
/// the UST-10's beam spacing.
const ATAN2_MARGIN: Real = 1e-4;

/// `atan2(y, x)` to within 1.2e-5 rad (Hastings' polynomial for the arctangent on [0, 1],
/// "Approximations for Digital Computers", 1955, as tabulated by Abramowitz & Stegun 4.4.49,
/// folded out to the four quadrants). The lidar uses it only to choose which beams to cast.
#[must_use]
pub fn fast_atan2(y: Real, x: Real) -> Real {
    let (ax, ay) = (x.abs(), y.abs());
    let (small, large) = if ay <= ax { (ay, ax) } else { (ax, ay) };
    if large == 0.0 {
        return 0.0;
    }
    let t = small / large;
    let t2 = t * t;
    let mut a = t * (0.999_866_0 + t2 * (-0.330_299_5 + t2 * (0.180_141_0 + t2 * (-0.085_133_0 + t2 * 0.020_835_1))));
    if ay > ax {
        a = std::f64::consts::FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = std::f64::consts::PI - a;
    }
    if y < 0.0 {
        -a
    } else {
        a
    }
}
