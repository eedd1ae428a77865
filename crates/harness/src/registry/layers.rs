//! The one stack of settings every runner resolves a planner through.

use std::borrow::Cow;
use std::collections::BTreeMap;

use serde_json::Value;

use super::blueprint::Blueprint;
use super::error::SettingsError;
use super::label::PlannerLabel;
use super::table::PlannerId;
use crate::error::input;
use crate::settings::Settings;

/// The settings of a planner stacked over its defaults, each layer with where it came from,
/// so that a bad setting's error names its source: the scenario file's own `settings`, then a
/// study's or sweep's, then the command line's (`--set`) or Python's (`settings`), in the
/// order pushed. The label's profile is applied over them all.
///
/// ```
/// use harness::registry::{Layers, PlannerLabel};
/// use harness::settings::Settings;
/// use world::{ObstacleSpec, Scenario};
///
/// let mut scenario = Scenario::report("one", vec![ObstacleSpec::fixed(1.5, 1.45, 0.5)]);
/// scenario.settings.insert("wilschut".into(), serde_json::json!({"zeta": 1.0}));
/// let cli = Settings::from_assignments(&["wilschut.alpha_v=0".into()]).unwrap();
/// let layers = Layers::new().scenario(&scenario, "one.json").unwrap().with(&cli, "--set");
/// let config = layers.resolve(PlannerLabel::CORRECTED).unwrap().config();
/// assert_eq!((config["zeta"].as_f64(), config["alpha_v"].as_f64()), (Some(1.0), Some(0.0)));
///
/// scenario.settings.insert("wilschutt".into(), serde_json::json!({"zeta": 1.0}));
/// let e = Layers::new().scenario(&scenario, "one.json").unwrap_err();
/// assert!(e.to_string().starts_with("one.json: field `settings.wilschutt`: no planner is named"), "{e}");
/// ```
#[derive(Debug, Clone, Default)]
pub struct Layers<'a> {
    layers: Vec<Layer<'a>>,
}

#[derive(Debug, Clone)]
struct Layer<'a> {
    settings: Given<'a>,
    source: Cow<'a, str>,
}

#[derive(Debug, Clone)]
enum Given<'a> {
    /// A scenario's `settings`, by planner id; errors name `field settings.ID`.
    Scenario(&'a BTreeMap<String, Value>),
    Settings(Cow<'a, Settings>),
}

impl Given<'_> {
    fn overlays(&self, id: PlannerId) -> Box<dyn Iterator<Item = &Value> + '_> {
        match self {
            Given::Scenario(map) => Box::new(map.get(id.as_str()).into_iter()),
            Given::Settings(s) => Box::new(s.overlays(id)),
        }
    }
}

/// A scenario's `settings` must name registered planners only; the error names `source` (its
/// file) and the key.
pub fn check_scenario_settings(scenario: &world::Scenario, source: &str) -> anyhow::Result<()> {
    for key in scenario.settings.keys() {
        if PlannerId::parse(key).is_none() {
            let known: Vec<&str> = PlannerId::all().iter().map(|id| id.as_str()).collect();
            let message = format!("field `settings.{key}`: no planner is named `{key}` (known: {})", known.join(", "));
            return Err(input(prefixed(source, &message)));
        }
    }
    Ok(())
}

/// `message` after `source:`, or alone for a source that goes without saying (empty).
fn prefixed(source: &str, message: &str) -> String {
    if source.is_empty() {
        message.to_string()
    } else {
        format!("{source}: {message}")
    }
}

impl<'a> Layers<'a> {
    #[must_use]
    pub fn new() -> Self {
        Layers { layers: Vec::new() }
    }

    /// The scenario's own settings, read from `file`: checked here, so that a key naming no
    /// planner is an error even when that planner is not run.
    pub fn scenario(mut self, scenario: &'a world::Scenario, file: &str) -> anyhow::Result<Self> {
        check_scenario_settings(scenario, file)?;
        if !scenario.settings.is_empty() {
            self.layers.push(Layer { settings: Given::Scenario(&scenario.settings), source: file.to_string().into() });
        }
        Ok(self)
    }

    /// `settings` over the layers so far; errors are prefixed with `source`.
    #[must_use]
    pub fn with(mut self, settings: impl Into<Cow<'a, Settings>>, source: impl Into<Cow<'a, str>>) -> Self {
        self.layers.push(Layer { settings: Given::Settings(settings.into()), source: source.into() });
        self
    }

    /// An overlay for planner `id` alone over the layers so far.
    #[must_use]
    pub fn with_overlay(self, id: PlannerId, overlay: &Value, source: impl Into<Cow<'a, str>>) -> Self {
        let mut s = Settings::new();
        s.set_for(id, overlay);
        self.with(s, source)
    }

    fn message(&self, layer: &Layer<'_>, id: PlannerId, e: &SettingsError) -> String {
        let message = match layer.settings {
            Given::Scenario(_) => format!("field `settings.{id}`: {e}"),
            Given::Settings(_) => e.to_string(),
        };
        prefixed(&layer.source, &message)
    }

    /// The planner's configuration: each layer is checked alone first (the latest first), so
    /// that a bad setting's error names where it came from, then all of them together; an
    /// error of the combination is named by the latest layer that has settings for it.
    pub fn resolve(&self, label: PlannerLabel) -> anyhow::Result<Blueprint> {
        let id = label.id;
        for layer in self.layers.iter().rev() {
            label.resolve(layer.settings.overlays(id)).map_err(|e| input(self.message(layer, id, &e)))?;
        }
        self.resolve_together(label).map_err(input)
    }

    /// The planner's configuration from all the layers at once, without checking each alone
    /// (for a runner that checked them when it read them); the error is named as by
    /// [`Layers::resolve`].
    pub fn resolve_together(&self, label: PlannerLabel) -> Result<Blueprint, String> {
        let id = label.id;
        label.resolve(self.layers.iter().flat_map(|l| l.settings.overlays(id))).map_err(|e| {
            let touching = self.layers.iter().rev().find(|l| l.settings.overlays(id).next().is_some());
            match touching {
                Some(layer) => self.message(layer, id, &e),
                None => e.to_string(),
            }
        })
    }
}

impl<'a> From<&'a Settings> for Cow<'a, Settings> {
    fn from(s: &'a Settings) -> Self {
        Cow::Borrowed(s)
    }
}

impl From<Settings> for Cow<'_, Settings> {
    fn from(s: Settings) -> Self {
        Cow::Owned(s)
    }
}

/// The planner of an episode of `scenario`: the scenario's settings for the planner (from
/// `scenario_source`, its file), then `extra` (from `extra_source`: `--set` on the command
/// line, `settings` in Python).
pub fn resolve_for_scenario(
    label: PlannerLabel,
    scenario: &world::Scenario,
    scenario_source: &str,
    extra: &Settings,
    extra_source: &str,
) -> anyhow::Result<Blueprint> {
    Layers::new().scenario(scenario, scenario_source)?.with(extra, extra_source).resolve(label)
}
