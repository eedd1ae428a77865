//! The scalar and vector types: the same as `world`'s (`f64`, nalgebra's `Vector2`), named
//! here so this crate depends on nalgebra alone.

/// Metres, seconds.
pub type Real = f64;
/// A position or a velocity in the world frame.
pub type Vec2 = nalgebra::Vector2<Real>;
