//! The one generator behind every seeded choice of the harness (random obstacle fields, random
//! sweep axes, the summaries' reservoir samples): the world's SplitMix64, which also draws the
//! lidar's noise.

pub use world::rng::SplitMix64;
