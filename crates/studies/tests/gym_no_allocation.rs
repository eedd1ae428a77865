//! An environment's step allocates nothing: the simulator's, the observation's (the nearest
//! obstacles' scratch is kept) and, under a lidar, once the perception's buffers have grown.
#![allow(unsafe_code)] // a counting global allocator must implement the unsafe `GlobalAlloc`

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use std::sync::Arc;

use studies::benchmarks::{self, entrants, BenchmarkRobot, Condition};
use studies::gym::{Choice, Env, EnvSpec};

struct Counting;
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

/// The allocations of each step of world 3's episode under `condition`, driven straight ahead.
fn per_step(condition: &Condition, clock: world::Clock) -> Vec<usize> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reference/benchmarks/barn");
    let worlds = benchmarks::load_barn(
        &root.join("barn_circles.csv"),
        &root.join("barn_optimal_paths.csv"),
        &BenchmarkRobot::default(),
    )
    .unwrap();
    let spec = EnvSpec::benchmark(&worlds, Some(&[3]), condition, clock).unwrap();
    let twist = spec.action == studies::gym::ActionKind::Twist;
    let mut env = Env::new(Arc::new(spec));
    let mut row = vec![0.0; env.layout().len()];
    env.reset(Some(0), Choice::default(), &mut row).unwrap();
    let mut counts = Vec::new();
    loop {
        // Towards the goal: through the clutter until something is hit or the time runs out.
        let action = if twist { [0.5, 0.2 * f64::from(row[1]).signum()] } else { [0.0, 1.0] };
        let before = allocations();
        let step = env.step(action, &mut row);
        counts.push(allocations() - before);
        if step.terminated || step.truncated {
            return counts;
        }
    }
}

#[test]
fn an_exact_step_allocates_nothing() {
    let counts = per_step(&Condition::ideal(), world::Clock::CHALLENGE);
    assert!(counts.len() > 20, "{} steps", counts.len());
    assert_eq!(counts.iter().sum::<usize>(), 0, "{counts:?}");
}

#[test]
fn a_lidar_step_allocates_nothing_once_the_perception_has_grown() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(entrants::default_file("barn"));
    let (_, conditions, protocol) = entrants::load_with_conditions(&file).unwrap();
    let challenge = conditions.iter().find(|c| c.name == "challenge").unwrap();
    let counts = per_step(challenge, protocol.clock.clock());
    assert!(counts.len() > 20, "{} steps", counts.len());
    let late: usize = counts[counts.len() / 2..].iter().sum();
    assert_eq!(late, 0, "{counts:?}");
}
