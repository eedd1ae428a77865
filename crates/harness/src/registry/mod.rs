//! The planner registry: the one place that maps a planner's name and its settings to a
//! planner, and a wrapper's suffix (`+guided`, `+safe`) to the planner round it.
//!
//! A planner is a crate implementing [`world::Planner`] with a typed configuration that
//! implements [`world::PlannerConfig`] (serde, `Default`, unknown fields rejected, its
//! profiles declared there). A wrapper is a crate with a configuration that implements
//! [`world::WrapperConfig`]. Registering either takes one line: of `registry/builtin.rs` for the
//! toolkit's own, or a call of [`register_planner`] or [`register_wrapper`] for a program's
//! own at run time. Every runner, table and figure then knows it by name.
//!
//! Settings reach a configuration as JSON overlays (see [`crate::settings`]), stacked by
//! [`Layers`]: the defaults, then the scenario's settings for that planner, then the study's
//! or sweep's, then the command line's or Python's, then the profile named in the label
//! (`wilschut/as-printed`), each merged into the JSON of the configuration, which is then
//! read back (errors name the path) and validated (errors name the field). A wrapper's
//! settings sit under its key (`guidance.look_ahead`, `safety.gamma`).
//!
//! ```
//! use harness::registry::{register_planner, PlannerLabel};
//! use world::planner::StraightLineConfig;
//!
//! // A program's own planner, known by name from here on, wrappers and all.
//! let id = register_planner::<StraightLineConfig>("my-straight-line").unwrap();
//! let label = PlannerLabel::parse("my-straight-line+guided+safe").unwrap();
//! assert_eq!(label.id, id);
//! let blueprint = label.resolve(std::iter::empty()).unwrap();
//! assert_eq!(blueprint.build().name(), "straight-line+guided+safe");
//! ```

mod blueprint;
mod builtin;
mod error;
mod label;
mod layers;
mod read;
mod table;

pub use blueprint::Blueprint;
pub use error::SettingsError;
pub use label::PlannerLabel;
pub use layers::{check_scenario_settings, resolve_for_scenario, Layers};
pub use table::{register_planner, register_wrapper, PlannerId, RegistryError, WrapperId};

#[cfg(test)]
mod tests;
