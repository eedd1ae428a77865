//! A rollout in closed form: the robot and an obstacle both at constant velocity, so their
//! offset is `d(t) = d₀ + w·t` and its closest approach and first contact are exact.

use world::{Real, Vec2};

/// The smallest `|d₀ + w·t|` over `t ∈ [0, horizon]`.
#[must_use]
pub fn closest_approach(d0: Vec2, w: Vec2, horizon: Real) -> Real {
    let ww = w.norm_squared();
    let t = if ww > 0.0 { (-d0.dot(&w) / ww).clamp(0.0, horizon) } else { 0.0 };
    (d0 + w * t).norm()
}

/// The first `t ∈ [0, horizon]` with `|d₀ + w·t| ≤ contact`.
#[must_use]
pub fn first_contact(d0: Vec2, w: Vec2, contact: Real, horizon: Real) -> Option<Real> {
    let c = d0.norm_squared() - contact * contact;
    if c <= 0.0 {
        return Some(0.0);
    }
    let a = w.norm_squared();
    let b = d0.dot(&w);
    if a <= 0.0 || b >= 0.0 {
        return None;
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / a;
    (t <= horizon).then_some(t.max(0.0))
}

/// What one sample's rollout met.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rollout {
    /// The first contact within the horizon, s (infinite when none).
    pub time_to_contact: Real,
    /// The smallest distance from the robot's centre to an obstacle's surface, m (capped at
    /// the clearance range; left at the cap by [`Rollout::add_with`] without `surface`).
    pub surface_distance: Real,
    /// Among the obstacles in contact now, the slowest rate at which the robot leaves one,
    /// m/s (infinite when in contact with none).
    pub separation_rate: Real,
}

impl Rollout {
    /// Nothing met yet.
    #[must_use]
    pub fn clear(range: Real) -> Self {
        Rollout { time_to_contact: Real::INFINITY, surface_distance: range, separation_rate: Real::INFINITY }
    }

    /// Whether an obstacle whose centre stays at least `gap` from the robot's over the
    /// rollout would change nothing: it cannot touch (`contact`) nor come nearer than the
    /// surface distance found so far. The gap is shrunk by 1e-9 m for the closed forms'
    /// rounding, so the skip never hides what [`Rollout::add_segment`] would record.
    #[inline]
    #[must_use]
    pub fn unaffected(&self, gap: Real, contact: Real, radius: Real, surface: bool) -> bool {
        let gap = gap - 1e-9;
        gap > contact && (!surface || gap >= self.surface_distance + radius)
    }

    /// Adds an obstacle at offset `d0` (robot minus obstacle) closing at relative velocity
    /// `w` (robot minus obstacle). Distances are compared squared: the square root is taken
    /// only for an obstacle that can lower the closest surface distance found so far.
    #[inline]
    pub fn add(&mut self, d0: Vec2, w: Vec2, contact: Real, radius: Real, horizon: Real) {
        self.add_with(d0, w, contact, radius, horizon, true);
    }

    /// [`Rollout::add`], keeping the surface distance only when `surface` is set (the
    /// scores that do not read it skip it).
    #[inline]
    pub fn add_with(&mut self, d0: Vec2, w: Vec2, contact: Real, radius: Real, horizon: Real, surface: bool) {
        self.add_segment(d0, w, contact, radius, horizon, 0.0, surface);
    }

    /// [`Rollout::add_with`] for one piece of a rollout that starts `start` seconds in and
    /// lasts `duration`: `d0` and `w` are the offset and relative velocity over that piece.
    #[inline]
    #[allow(clippy::too_many_arguments)] // the closed form's inputs, each a number of its own
    pub fn add_segment(
        &mut self,
        d0: Vec2,
        w: Vec2,
        contact: Real,
        radius: Real,
        duration: Real,
        start: Real,
        surface: bool,
    ) {
        let horizon = duration;
        let ww = w.norm_squared();
        let t = if ww > 0.0 { (-d0.dot(&w) / ww).clamp(0.0, horizon) } else { 0.0 };
        let closest2 = (d0 + w * t).norm_squared();
        if surface {
            let lower = self.surface_distance + radius;
            if lower > 0.0 && closest2 < lower * lower {
                self.surface_distance = closest2.sqrt() - radius;
            }
        }
        if closest2 <= contact * contact {
            if let Some(t) = first_contact(d0, w, contact, horizon) {
                self.time_to_contact = self.time_to_contact.min(start + t);
                if start + t == 0.0 {
                    let n = d0.norm();
                    let rate = if n > 0.0 { d0.dot(&w) / n } else { 0.0 };
                    self.separation_rate = self.separation_rate.min(rate);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The closed forms agree with a dense sampling of the motion.
        #[test]
        fn closed_forms_match_sampling(dx in -3.0..3.0f64, dy in -3.0..3.0f64, wx in -2.0..2.0f64, wy in -2.0..2.0f64,
                                       contact in 0.1..1.0f64) {
            let (d0, w, horizon) = (Vec2::new(dx, dy), Vec2::new(wx, wy), 3.0);
            let n = 30_000;
            let ts = (0..=n).map(|k| horizon * k as f64 / n as f64);
            let sampled = ts.clone().map(|t| (d0 + w * t).norm()).fold(f64::INFINITY, f64::min);
            prop_assert!((closest_approach(d0, w, horizon) - sampled).abs() < 1e-3);
            let first = ts.into_iter().find(|t| (d0 + w * *t).norm() <= contact);
            match (first_contact(d0, w, contact, horizon), first) {
                (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-3, "{a} {b}"),
                (None, None) => {}
                // Grazing contacts within the sampling's resolution.
                (a, b) => prop_assert!((closest_approach(d0, w, horizon) - contact).abs() < 1e-3, "{a:?} {b:?}"),
            }
        }
    }
}
