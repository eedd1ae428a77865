//! A planner step allocates nothing once the episode has started.
#![allow(unsafe_code)] // a counting global allocator must implement the unsafe `GlobalAlloc`

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use harness::registry::{PlannerLabel, WrapperId};
use harness::settings::Settings;
use world::{ObstacleSpec, Planner, Scenario, SimConfig, Simulator};

struct Counting;
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    // Per thread: the tests run side by side.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.with(|a| a.set(a.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Counts the allocations made inside the wrapped planner's `command`.
struct Watched<P>(P, usize);

impl<P: Planner> world::PlannerInfo for Watched<P> {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn inner(&self) -> Option<&dyn world::PlannerInfo> {
        Some(&self.0)
    }
}

/// The registered planners that allocate in a step, each for a reason: ORCA, because
/// `dodgy_2d` collects its constraints into a new vector on every query (see crates/orca).
const ALLOCATING: &[&str] = &["orca"];

impl<P: Planner> Planner for Watched<P> {
    fn reset(&mut self, initial: &world::Observation<'_>) {
        self.0.reset(initial);
    }
    fn command(&mut self, obs: &world::Observation<'_>) -> world::Command {
        COUNTING.with(|c| c.set(true));
        let before = ALLOCATIONS.with(Cell::get);
        let c = self.0.command(obs);
        self.1 += ALLOCATIONS.with(Cell::get) - before;
        COUNTING.with(|c| c.set(false));
        c
    }
}

/// The planners excused from the test below do allocate, so that an excuse that has stopped
/// being true is noticed.
#[test]
fn the_excused_planners_still_allocate() {
    let scenario = Scenario::report("one", vec![ObstacleSpec::fixed(1.5, 1.45, 0.5)]);
    for name in ALLOCATING {
        let blueprint = PlannerLabel::parse(name).unwrap().resolve(std::iter::empty()).unwrap();
        let mut planner = Watched(blueprint.build(), 0);
        Simulator::run(&scenario, &mut planner, SimConfig::default(), &mut world::Trace::new());
        assert!(planner.1 > 0, "{name} no longer allocates: take it out of ALLOCATING");
    }
}

#[test]
fn planner_steps_do_not_allocate() {
    // Ten moving obstacles: penalties, virtual obstacles, ghosts, escape and decay all work.
    let scenario = Scenario::report(
        "clutter",
        (0..10)
            .map(|i| ObstacleSpec::moving(0.5 + 0.4 * i as f64, 2.5 + 0.3 * (i % 3) as f64, 0.1, -0.2, 0.2))
            .collect(),
    );
    let pocket = Scenario::report(
        "pocket",
        vec![
            ObstacleSpec::fixed(1.5, 2.4, 0.5),
            ObstacleSpec::fixed(2.4, 1.5, 0.5),
            ObstacleSpec::fixed(2.3, 2.3, 0.5),
        ],
    );
    for s in [&scenario, &pocket] {
        // Every registered planner, plain and behind the safety filter, but those that
        // allocate per step for a stated reason (see `ALLOCATING`), which the test below
        // holds to it. Guided planners allocate only when they replan; the last test counts
        // that.
        let plain = PlannerLabel::every().into_iter().filter(|l| !ALLOCATING.contains(&l.id.as_str()));
        for spec in plain.flat_map(|l| [l, l.with(WrapperId::SAFE)]) {
            // Every option that keeps state between steps, on and off.
            for on in [false, true] {
                let settings = Settings::from_json(&serde_json::json!({
                    "wilschut.hessian": on,
                    "wilschut.fallback": on,
                    "wilschut.adaptive": on,
                    "wilschut.swept_path": on,
                    "wilschut.force_speed": if on { serde_json::json!({"scale": 5.0}) } else { serde_json::json!(null) },
                    "wilschut.decay": true,
                    "wilschut.landing_limit": true,
                }))
                .unwrap();
                let blueprint = spec.resolve(settings.overlays(spec.id)).unwrap();
                let mut planner = Watched(blueprint.build(), 0);
                let mut trace = world::Trace::new();
                trace.records.reserve(2000);
                let r = Simulator::run(
                    s,
                    &mut planner,
                    SimConfig { stop_on_collision: false, completion: blueprint.completion(), ..SimConfig::default() },
                    &mut trace,
                );
                assert!(r.steps > 50, "{spec} on {}: only {} steps", s.name, r.steps);
                assert_eq!(
                    planner.1, 0,
                    "{spec} options on={on} on {}: {} allocations in {} steps",
                    s.name, planner.1, r.steps
                );
            }
        }
    }
}

/// A guided planner allocates in the steps where it replans (the A* search), and in no other.
#[test]
fn guided_steps_allocate_only_when_they_replan() {
    let pocket = Scenario::report(
        "pocket",
        vec![
            ObstacleSpec::fixed(1.5, 2.4, 0.5),
            ObstacleSpec::fixed(2.4, 1.5, 0.5),
            ObstacleSpec::fixed(2.3, 2.3, 0.5),
            ObstacleSpec::moving(4.0, 0.5, 0.0, 0.5, 0.2),
        ],
    );
    for spec in [
        PlannerLabel::DWA.with(WrapperId::GUIDED),
        PlannerLabel::KHATIB.with(WrapperId::GUIDED),
        PlannerLabel::CORRECTED.with(WrapperId::GUIDED),
    ] {
        let blueprint = spec.resolve(std::iter::empty()).unwrap();
        let mut planner = Watched(blueprint.build(), 0);
        let mut allocating_steps = 0;
        let mut sim = Simulator::new(&pocket, &mut planner, SimConfig::default());
        let mut steps = 0;
        while sim.finished().is_none() {
            let before = planner.1;
            sim.step(&mut planner);
            allocating_steps += usize::from(planner.1 != before);
            steps += 1;
        }
        // The moving obstacle makes the guidance look again every second (1 s = 32 steps);
        // it replans only when the path ahead is blocked or the robot strays.
        assert!(steps > 32, "{spec}: {steps} steps");
        assert!(allocating_steps <= steps / 32 + 1, "{spec}: {allocating_steps} of {steps} steps allocated");
    }
}

/// A worker running a sweep's jobs allocates nothing for an episode once it has run one of
/// each: the planner is kept and reset, the simulator's, the trace's and the metrics' memory
/// kept, whatever the episode's length (every planner that allocates in no step, plain and
/// behind the safety filter; a guided planner allocates when it plans, which every episode
/// starts with).
#[test]
fn episodes_after_the_first_allocate_nothing_in_a_worker() {
    use std::borrow::Cow;
    let scenes = [
        Scenario::report("one", vec![ObstacleSpec::fixed(1.5, 1.45, 0.5)]),
        Scenario::report(
            "pocket",
            vec![
                ObstacleSpec::fixed(1.5, 2.4, 0.5),
                ObstacleSpec::fixed(2.4, 1.5, 0.5),
                ObstacleSpec::fixed(2.3, 2.3, 0.5),
            ],
        ),
        Scenario::report("crossing", vec![ObstacleSpec::moving(4.0, 0.5, -0.5, 0.5, 0.3)]),
    ];
    let plain = PlannerLabel::every().into_iter().filter(|l| !ALLOCATING.contains(&l.id.as_str()));
    let blueprints: Vec<_> =
        plain.flat_map(|l| [l, l.with(WrapperId::SAFE)]).map(|l| l.resolve(std::iter::empty()).unwrap()).collect();
    let mut worker = harness::executor::Worker::new();
    let jobs = || {
        blueprints.iter().flat_map(|b| {
            scenes.iter().map(move |s| harness::executor::Job {
                scenario: Cow::Borrowed(s),
                planner: Cow::Borrowed(b),
                sim: SimConfig::default(),
                record: false,
            })
        })
    };
    // One of each, and the planners' own buffers sized.
    for job in jobs() {
        worker.run(&job, 0);
    }
    let mut steps = 0;
    for job in jobs() {
        COUNTING.with(|c| c.set(true));
        let before = ALLOCATIONS.with(Cell::get);
        let e = worker.run(&job, 0);
        let allocated = ALLOCATIONS.with(Cell::get) - before;
        COUNTING.with(|c| c.set(false));
        steps += e.result.steps;
        assert_eq!(
            allocated,
            0,
            "{} on {}: {allocated} allocations in an episode",
            job.planner.label(),
            job.scenario.name
        );
    }
    assert!(steps > 1000, "{steps} steps in all");
}
