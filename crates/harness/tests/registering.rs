//! Adding a planner or a wrapper is its crate plus one registry line: here both are a few
//! lines of this file, registered at run time, and everything the harness does with a
//! planner then does it with them: labels, settings and their errors, scenarios' own
//! settings, wrappers in any order, building, episodes.

use harness::episode::run_episode;
use harness::registry::{
    register_planner, register_wrapper, Layers, PlannerId, PlannerLabel, RegistryError, WrapperId,
};
use harness::settings::Settings;
use serde::{Deserialize, Serialize};
use world::metrics::MetricsWorkspace;
use world::{
    Command, ConfigError, FlagName, Observation, ObstacleSpec, Outcome, Planner, PlannerConfig, PlannerInfo, Scenario,
    SimConfig, Trace, WrapperConfig,
};

/// A planner of ours: a fraction of full force at the target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct GentleConfig {
    share: f64,
}

impl Default for GentleConfig {
    fn default() -> Self {
        GentleConfig { share: 0.5 }
    }
}

struct Gentle(GentleConfig);

impl PlannerInfo for Gentle {
    fn name(&self) -> &str {
        "gentle"
    }
    fn flag_names(&self) -> &'static [FlagName] {
        &[(world::CommandFlags(1), "gentle")]
    }
}

impl Planner for Gentle {
    fn reset(&mut self, _: &Observation<'_>) {}
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let d = obs.target.position - obs.robot.position;
        let n = d.norm().max(1e-12);
        Command::force(d * (self.0.share * obs.limits.tau0 / n))
    }
}

impl PlannerConfig for GentleConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        world::config::within("share", self.share, 0.0, 1.0)
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(Gentle(*self))
    }
}

/// A wrapper of ours: scales the inner planner's force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct DampedConfig {
    factor: f64,
}

impl Default for DampedConfig {
    fn default() -> Self {
        DampedConfig { factor: 0.8 }
    }
}

struct Damped {
    inner: Box<dyn Planner + Send>,
    factor: f64,
    name: String,
}

impl PlannerInfo for Damped {
    fn name(&self) -> &str {
        &self.name
    }
    fn inner(&self) -> Option<&dyn PlannerInfo> {
        Some(&self.inner)
    }
}

impl Planner for Damped {
    fn reset(&mut self, initial: &Observation<'_>) {
        self.inner.reset(initial);
    }
    fn command(&mut self, obs: &Observation<'_>) -> Command {
        let c = self.inner.command(obs);
        Command { tau: c.tau * self.factor, ..c }
    }
}

impl WrapperConfig for DampedConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        world::config::within("factor", self.factor, 0.0, 1.0)
    }
    fn wrap(&self, inner: Box<dyn Planner + Send>) -> Box<dyn Planner + Send> {
        let name = format!("{}+damped", inner.name());
        Box::new(Damped { inner, factor: self.factor, name })
    }
}

fn registered() -> (PlannerId, WrapperId) {
    static ONCE: std::sync::OnceLock<(PlannerId, WrapperId)> = std::sync::OnceLock::new();
    *ONCE.get_or_init(|| {
        let id = register_planner::<GentleConfig>("gentle").unwrap();
        let w = register_wrapper::<DampedConfig>("damped", "damping", "is not damped").unwrap();
        (id, w)
    })
}

#[test]
fn a_registered_planner_and_wrapper_are_known_by_name_everywhere() {
    let (id, damped) = registered();
    assert_eq!(PlannerId::parse("gentle"), Some(id));
    assert!(PlannerLabel::every().iter().any(|l| l.id == id));
    assert!(PlannerLabel::known().contains(&"gentle".to_string()));
    let label = PlannerLabel::parse("gentle+damped+safe").unwrap();
    assert!(label.has(damped) && label.has(WrapperId::SAFE));
    assert_eq!(label.to_string(), "gentle+damped+safe");
    let e = PlannerLabel::parse("gentle+dampd").unwrap_err();
    assert!(e.contains("each also +guided and +safe and +damped"), "{e}");
    assert_eq!(register_planner::<GentleConfig>("gentle").unwrap_err(), RegistryError::PlannerTaken("gentle".into()));
    assert!(register_planner::<GentleConfig>("gen tle").is_err());
}

#[test]
fn their_settings_stack_and_their_errors_name_the_setting() {
    let (_, damped) = registered();
    let label = PlannerLabel::parse("gentle+damped").unwrap();
    let mut scenario = Scenario::report("open", vec![ObstacleSpec::fixed(4.0, 0.5, 0.2)]);
    scenario.settings.insert("gentle".into(), serde_json::json!({"share": 0.9}));
    let cli = Settings::from_assignments(&["damping.factor=0.5".into()]).unwrap();
    let layers = Layers::new().scenario(&scenario, "open.json").unwrap().with(&cli, "--set");
    let blueprint = layers.resolve(label).unwrap();
    let config = blueprint.config();
    assert_eq!(config["share"].as_f64(), Some(0.9));
    assert_eq!(config["damping"]["factor"].as_f64(), Some(0.5));
    assert_eq!(blueprint.wrapper_config(damped).unwrap()["factor"].as_f64(), Some(0.5));

    let bad = Settings::from_assignments(&["damping.factor=2".into()]).unwrap();
    let e = Layers::new().with(&bad, "--set").resolve(label).unwrap_err();
    assert_eq!(e.to_string(), "--set: setting `damping.factor`: must lie in [0, 1], got 2");
    let e = Layers::new().with(&bad, "--set").resolve(PlannerLabel::parse("gentle").unwrap()).unwrap_err();
    assert_eq!(e.to_string(), "--set: setting `damping`: the planner gentle is not damped; name it gentle+damped");
    scenario.settings.insert("gentle".into(), serde_json::json!({"shar": 0.9}));
    let e = Layers::new().scenario(&scenario, "open.json").unwrap().resolve(label).unwrap_err();
    assert_eq!(e.to_string(), "open.json: field `settings.gentle`: unknown setting `shar` (known: share)");
}

#[test]
fn they_run_as_any_planner_does_wrapped_in_the_order_written() {
    registered();
    let scenario = Scenario::report("open", vec![ObstacleSpec::fixed(4.0, 0.5, 0.2)]);
    let (mut trace, mut ws) = (Trace::new(), MetricsWorkspace::new());
    let mut times = Vec::new();
    for text in ["gentle", "gentle+damped", "gentle+safe+damped"] {
        let blueprint = PlannerLabel::parse(text).unwrap().resolve(std::iter::empty()).unwrap();
        let mut planner = blueprint.build();
        assert_eq!(planner.name(), text);
        // Flag names pass through every wrapper (the filter adds its own).
        assert_eq!(planner.flag_names()[0].1, "gentle");
        let sim = SimConfig { completion: blueprint.completion(), ..SimConfig::default() };
        let (_, m) = run_episode(&scenario, &mut planner, sim, &mut trace, &mut ws);
        assert_eq!(m.outcome, Outcome::Reached, "{text}");
        times.push(m.completion_time.unwrap());
    }
    // Less force arrives later.
    assert!(times[1] > times[0], "{times:?}");
}
