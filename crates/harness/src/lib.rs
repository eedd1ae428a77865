//! The experiment harness: everything a study needs to run planners on scenarios, and
//! nothing about any one study.
//!
//! - [`registry`]: planners by id ([`registry::PlannerId`]), wrappers by suffix
//!   ([`registry::WrapperId`]), labels (`wilschut/as-printed+guided`), the one stack of
//!   settings ([`registry::Layers`]), and [`registry::Blueprint`], a checked configuration
//!   that builds planners;
//! - [`settings`]: settings as JSON overlays on a configuration, routed by planner id;
//! - [`episode`]: one episode, run or recorded for figures;
//! - [`executor`]: the parallel, deterministic runner of numbered [`executor::Jobs`];
//! - [`random_fields`], [`rng`], [`stats`]: seeded scenario families, the one random
//!   generator, streaming summaries;
//! - [`io`], [`error`]: reading inputs with errors that name the file, atomic writes, exit
//!   codes.
//!
//! ```
//! use harness::registry::{Blueprint, Layers, PlannerLabel};
//! use harness::settings::Settings;
//! use harness::episode::run_episode;
//! use world::{ObstacleSpec, Outcome, Scenario, SimConfig, Trace};
//! use world::metrics::MetricsWorkspace;
//!
//! let scenario = Scenario::report("ch8_1", vec![ObstacleSpec::fixed(1.5, 1.45, 0.5)]);
//! let settings = Settings::from_assignments(&["wilschut.escape.gain=1.5".into()]).unwrap();
//! let (mut trace, mut ws) = (Trace::new(), MetricsWorkspace::new());
//! for label in [PlannerLabel::MOUTON, PlannerLabel::AS_PRINTED, PlannerLabel::CORRECTED] {
//!     let blueprint: Blueprint = Layers::new().with(&settings, "--set").resolve(label).unwrap();
//!     let mut planner = blueprint.build();
//!     let sim = SimConfig { completion: blueprint.completion(), ..SimConfig::default() };
//!     let (_, m) = run_episode(&scenario, &mut planner, sim, &mut trace, &mut ws);
//!     assert_eq!(m.outcome, Outcome::Reached, "{label}");
//! }
//! ```

pub mod episode;
pub mod error;
pub mod executor;
pub mod inference;
pub mod io;
pub mod random_fields;
pub mod registry;
pub mod rng;
pub mod settings;
pub mod stats;
