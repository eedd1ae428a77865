//! What both test files need: a seeded generator, a lidar over circles, a counting allocator.
#![allow(dead_code)] // each test binary uses its own part of this module

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use perception::Vec2;

/// SplitMix64 (Steele, Lea and Flood 2014).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// A standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The BARN lidar's beams: 720 over 270°, centred on `heading`.
pub fn beams(heading: f64) -> (Vec<Vec2>, f64) {
    let spacing = 2.0 * 2.35619 / 719.0;
    let dirs = (0..720)
        .map(|i| {
            let a = heading - 2.35619 + spacing * i as f64;
            Vec2::new(a.cos(), a.sin())
        })
        .collect();
    (dirs, spacing)
}

/// Each beam's range to the nearest circle `(centre, radius)` from `origin`, with Gaussian
/// noise `sigma`; `INFINITY` beyond 30 m.
pub fn cast(origin: Vec2, directions: &[Vec2], circles: &[(Vec2, f64)], sigma: f64, rng: &mut Rng, out: &mut Vec<f64>) {
    out.clear();
    for d in directions {
        let mut best = f64::INFINITY;
        for &(c, r) in circles {
            let m = c - origin;
            let b = m.dot(d);
            let disc = b * b - (m.norm_squared() - r * r);
            if disc >= 0.0 && b - disc.sqrt() > 0.0 {
                best = best.min(b - disc.sqrt());
            }
        }
        out.push(if best <= 30.0 { best + sigma * rng.normal() } else { f64::INFINITY });
    }
}

/// Counts the allocations of the calling thread, so a test can check that a warm update makes none.
pub struct Counting;

thread_local! {
    // Per thread, so tests running beside each other do not count each other's allocations.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: a thread being torn down has no counter left, and is not being measured.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

#[allow(unsafe_code)] // a global allocator is an unsafe trait; this one only counts
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

pub fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}
