//! The planner registry: the one place that maps a planner id and its settings to a planner.
//!
//! A planner is a crate implementing [`world::Planner`] with a typed configuration (serde,
//! `Default`, unknown fields rejected). Registering it takes one line of the `registry!` list
//! (its id, its name, its configuration type) and an impl of [`PlannerConfig`]; every runner,
//! table and figure then knows it by name.
//!
//! Settings reach a configuration as JSON overlays (see [`crate::settings`]): the defaults,
//! then the scenario's settings for that planner, then the run's, then the profile named in
//! the label (`wilschut/as-printed`), each merged into the JSON of the configuration, which
//! is then read back (errors name the path) and validated (errors name the field).

use std::fmt;
use std::marker::PhantomData;
use std::sync::Arc;

use apf_wilschut::{Profile, Wilschut, WilschutConfig};
use dwa::{Dwa, DwaConfig};
use guidance::{GuidanceConfig, Guided};
use khatib::{Khatib, KhatibConfig};
use newton_mouton::{Mouton, MoutonConfig};
use orca::{Orca, OrcaConfig};
use safety::{Safe, SafetyConfig};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use spacetime::{SpaceTime, SpaceTimeConfig};
use world::planner::StraightLine;
use world::{CompletionRule, ConfigError, Planner, VelocityControl};

use crate::settings::merge;

/// Declares [`PlannerId`] and the registry from one list: a planner's id, its name in files
/// and on the command line, and its configuration type.
macro_rules! registry {
    ($($(#[$doc:meta])* $variant:ident => $name:literal, $config:ty;)*) => {
        /// Every registered planner.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, clap::ValueEnum)]
        pub enum PlannerId {
            $($(#[$doc])* #[serde(rename = $name)] #[value(name = $name)] $variant,)*
        }

        impl PlannerId {
            pub const ALL: &'static [PlannerId] = &[$(PlannerId::$variant),*];

            /// The id in files and on the command line.
            #[must_use]
            pub fn as_str(self) -> &'static str {
                match self {
                    $(PlannerId::$variant => $name,)*
                }
            }

            /// The configuration type behind the id.
            fn entry(self) -> &'static dyn Entry {
                match self {
                    $(PlannerId::$variant => &Registered::<$config>(PhantomData),)*
                }
            }
        }
    };
}

// The registry. Adding a planner: its line here and an impl of `PlannerConfig` below.
registry! {
    /// Mouton's Newton-direction baseline (report chapter 3, `newton-mouton`).
    Mouton => "mouton", MoutonConfig;
    /// Wilschut's planner (report chapters 4-6, `apf-wilschut`), in either profile.
    Wilschut => "wilschut", WilschutConfig;
    /// Full force straight at the target: the trivial planner, a yardstick.
    StraightLine => "straight-line", StraightLineConfig;
    /// The dynamic window approach (Fox, Burgard & Thrun 1997; `dwa`).
    Dwa => "dwa", DwaConfig;
    /// ORCA (van den Berg et al. 2011) through `dodgy_2d` (`orca`).
    Orca => "orca", OrcaConfig;
    /// Khatib's (1986) artificial potential field (`khatib`).
    Khatib => "khatib", KhatibConfig;
    /// A receding-horizon search over space and time among predicted obstacles (`spacetime`).
    SpaceTime => "spacetime", SpaceTimeConfig;
}

impl PlannerId {
    #[must_use]
    pub fn parse(text: &str) -> Option<PlannerId> {
        PlannerId::ALL.iter().copied().find(|id| id.as_str() == text)
    }

    /// The profiles the planner's label may name (`wilschut/as-printed`); the first is the
    /// default.
    #[must_use]
    pub fn profiles(self) -> &'static [&'static str] {
        self.entry().profiles()
    }

    /// The planner's default configuration as JSON.
    #[must_use]
    pub fn default_config(self) -> Value {
        self.entry().default_json()
    }
}

impl fmt::Display for PlannerId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What the registry needs of a planner's configuration type.
pub trait PlannerConfig: Serialize + DeserializeOwned + Default + Clone + fmt::Debug + Send + Sync + 'static {
    /// The profiles a label may name; the first is the default. Empty: none.
    const PROFILES: &'static [&'static str] = &[];
    /// Checks every constant; the error names the field.
    fn validate(&self) -> Result<(), ConfigError>;
    /// A planner with this configuration.
    fn build(&self) -> Box<dyn Planner + Send>;
    /// The profile this configuration runs (`-` for a planner without profiles).
    fn profile(&self) -> &'static str {
        "-"
    }
    /// The completion test the planner was written for.
    fn completion(&self) -> CompletionRule {
        CompletionRule::AfterStep
    }
}

impl PlannerConfig for WilschutConfig {
    const PROFILES: &'static [&'static str] = &["corrected", "as-printed"];
    fn validate(&self) -> Result<(), ConfigError> {
        WilschutConfig::validate(self)
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(Wilschut::new(self.clone()))
    }
    fn profile(&self) -> &'static str {
        self.profile.as_str()
    }
    fn completion(&self) -> CompletionRule {
        Wilschut::completion_rule(self)
    }
}

impl PlannerConfig for MoutonConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        MoutonConfig::validate(self)
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(Mouton::new(self.clone()))
    }
}

impl PlannerConfig for DwaConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        DwaConfig::validate(self)
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(VelocityControl::new(Dwa::new(*self)))
    }
}

impl PlannerConfig for OrcaConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        OrcaConfig::validate(self)
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(VelocityControl::new(Orca::new(*self)))
    }
}

impl PlannerConfig for SpaceTimeConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        SpaceTimeConfig::validate(self)
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(VelocityControl::new(SpaceTime::new(*self)))
    }
}

impl PlannerConfig for KhatibConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        KhatibConfig::validate(self)
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(Khatib::new(*self))
    }
}

/// [`StraightLine`] has nothing to configure.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StraightLineConfig {}

impl PlannerConfig for StraightLineConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }
    fn build(&self) -> Box<dyn Planner + Send> {
        Box::new(StraightLine)
    }
}

/// A registry entry with its configuration type erased.
trait Entry: Sync {
    fn profiles(&self) -> &'static [&'static str];
    fn default_json(&self) -> Value;
    fn resolve(&self, config: Value) -> Result<Arc<dyn Resolved>, SettingsError>;
}

struct Registered<C>(PhantomData<fn() -> C>);

impl<C: PlannerConfig> Entry for Registered<C> {
    fn profiles(&self) -> &'static [&'static str] {
        C::PROFILES
    }
    fn default_json(&self) -> Value {
        serde_json::to_value(C::default()).expect("a configuration serialises")
    }
    fn resolve(&self, config: Value) -> Result<Arc<dyn Resolved>, SettingsError> {
        let c: C = serde_path_to_error::deserialize(config).map_err(|e| {
            let path = e.path().to_string();
            SettingsError::from_serde(if path == "." { "" } else { &path }, &e.into_inner().to_string())
        })?;
        c.validate().map_err(|e| SettingsError::invalid(e.field, &e.problem))?;
        Ok(Arc::new(c))
    }
}

/// A configuration read and checked, ready to build planners from.
trait Resolved: fmt::Debug + Send + Sync {
    fn build(&self) -> Box<dyn Planner + Send>;
    fn completion(&self) -> CompletionRule;
    fn profile(&self) -> &'static str;
    fn to_json(&self) -> Value;
}

impl<C: PlannerConfig> Resolved for C {
    fn build(&self) -> Box<dyn Planner + Send> {
        PlannerConfig::build(self)
    }
    fn completion(&self) -> CompletionRule {
        PlannerConfig::completion(self)
    }
    fn profile(&self) -> &'static str {
        PlannerConfig::profile(self)
    }
    fn to_json(&self) -> Value {
        serde_json::to_value(self).expect("a configuration serialises")
    }
}

/// A setting that does not fit the planner's configuration, by its dotted path.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct SettingsError {
    /// The dotted path of the setting.
    pub field: String,
    /// The whole message, naming the setting.
    pub message: String,
}

impl SettingsError {
    fn invalid(field: String, problem: &str) -> Self {
        SettingsError { message: format!("setting `{field}`: {problem}"), field }
    }

    /// From serde's message at `path`: an unknown field becomes an unknown setting, named by
    /// its whole path, with the settings known there.
    fn from_serde(path: &str, problem: &str) -> Self {
        // serde_path_to_error's path already ends with an unknown field's name.
        let join = |name: &str| {
            if path.is_empty() {
                name.to_string()
            } else if path == name || path.ends_with(&format!(".{name}")) {
                path.to_string()
            } else {
                format!("{path}.{name}")
            }
        };
        if let Some(rest) = problem.strip_prefix("unknown field `") {
            let (name, known) = rest.split_once('`').unwrap_or((rest, ""));
            let known = known.trim_start_matches(", expected one of ").trim_start_matches(", expected ");
            let field = join(name);
            let message = format!("unknown setting `{field}` (known: {})", known.replace('`', ""));
            return SettingsError { field, message };
        }
        if path.is_empty() {
            return SettingsError { field: String::new(), message: problem.to_string() };
        }
        SettingsError::invalid(path.to_string(), problem)
    }
}

/// A planner named as in tables and files: an id and, for planners with profiles, the profile
/// (`mouton`, `wilschut/as-printed`; `wilschut` alone is its default profile).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PlannerLabel {
    pub id: PlannerId,
    pub profile: Option<&'static str>,
    /// Guided along a global path (`+guided`, the `guidance` crate).
    pub guided: bool,
    /// Behind the safety filter (`+safe`, the `safety` crate).
    pub safe: bool,
}

impl PlannerLabel {
    pub const MOUTON: PlannerLabel = PlannerLabel { id: PlannerId::Mouton, profile: None, guided: false, safe: false };
    pub const AS_PRINTED: PlannerLabel =
        PlannerLabel { id: PlannerId::Wilschut, profile: Some("as-printed"), guided: false, safe: false };
    pub const CORRECTED: PlannerLabel =
        PlannerLabel { id: PlannerId::Wilschut, profile: Some("corrected"), guided: false, safe: false };
    pub const STRAIGHT_LINE: PlannerLabel =
        PlannerLabel { id: PlannerId::StraightLine, profile: None, guided: false, safe: false };
    pub const DWA: PlannerLabel = PlannerLabel { id: PlannerId::Dwa, profile: None, guided: false, safe: false };
    pub const ORCA: PlannerLabel = PlannerLabel { id: PlannerId::Orca, profile: None, guided: false, safe: false };
    pub const KHATIB: PlannerLabel = PlannerLabel { id: PlannerId::Khatib, profile: None, guided: false, safe: false };
    pub const SPACETIME: PlannerLabel =
        PlannerLabel { id: PlannerId::SpaceTime, profile: None, guided: false, safe: false };

    /// The same planner with global guidance.
    #[must_use]
    pub fn guided(self) -> PlannerLabel {
        PlannerLabel { guided: true, ..self }
    }

    /// The same planner behind the safety filter.
    #[must_use]
    pub fn safe(self) -> PlannerLabel {
        PlannerLabel { safe: true, ..self }
    }

    /// Reads a label; the error lists what is known. The suffixes `+guided` and `+safe` may
    /// come in either order.
    pub fn parse(text: &str) -> Result<PlannerLabel, String> {
        let (mut plain, mut guided, mut safe) = (text, false, false);
        loop {
            if let Some(p) = plain.strip_suffix(GUIDED).filter(|_| !guided) {
                (plain, guided) = (p, true);
            } else if let Some(p) = plain.strip_suffix(SAFE).filter(|_| !safe) {
                (plain, safe) = (p, true);
            } else {
                break;
            }
        }
        let (id_text, profile) = match plain.split_once('/') {
            Some((i, p)) => (i, Some(p)),
            None => (plain, None),
        };
        let unknown = || {
            format!(
                "unknown planner {text:?} (known: {}; each also {GUIDED} and {SAFE})",
                PlannerLabel::known().join(", ")
            )
        };
        let id = PlannerId::parse(id_text).ok_or_else(unknown)?;
        let profiles = id.profiles();
        let profile = match profile {
            None => profiles.first().copied(),
            Some(p) => {
                let p = Profile::parse(p).map_or(p.to_string(), |q| q.as_str().to_string());
                Some(*profiles.iter().find(|q| **q == p).ok_or_else(unknown)?)
            }
        };
        Ok(PlannerLabel { id, profile, guided, safe })
    }

    /// Every label with its profile spelt out.
    #[must_use]
    pub fn known() -> Vec<String> {
        let mut out = Vec::new();
        for &id in PlannerId::ALL {
            if id.profiles().is_empty() {
                out.push(id.as_str().to_string());
            }
            for p in id.profiles() {
                out.push(format!("{id}/{p}"));
            }
        }
        out
    }

    /// Whether this is one of the report's planners as it wrote them: Mouton's or
    /// Wilschut's, without guidance or the safety filter.
    #[must_use]
    pub fn is_report(&self) -> bool {
        matches!(self.id, PlannerId::Mouton | PlannerId::Wilschut) && !self.guided && !self.safe
    }

    /// The planner column of tables: the id, with `+guided` and `+safe` as they apply.
    #[must_use]
    pub fn planner_name(&self) -> std::borrow::Cow<'static, str> {
        if self.guided || self.safe {
            format!("{}{}", self.id, self.suffixes()).into()
        } else {
            self.id.as_str().into()
        }
    }

    fn suffixes(&self) -> &'static str {
        match (self.guided, self.safe) {
            (false, false) => "",
            (true, false) => GUIDED,
            (false, true) => SAFE,
            (true, true) => "+guided+safe",
        }
    }

    /// The profile column of tables: `-` without one.
    #[must_use]
    pub fn profile_name(&self) -> &'static str {
        self.profile.unwrap_or("-")
    }

    /// Resolves the planner's configuration from `overlays`, applied in order over the
    /// defaults; the label's profile is applied last. The `guidance` setting configures the
    /// guidance of a `+guided` planner.
    pub fn resolve<'a>(&self, overlays: impl IntoIterator<Item = &'a Value>) -> Result<Blueprint, SettingsError> {
        let mut config = self.id.default_config();
        let mut profile_set = false;
        for o in overlays {
            profile_set |= o.get("profile").is_some();
            merge(&mut config, o);
        }
        let guidance = self.guidance(config.as_object_mut().and_then(|m| m.remove("guidance")))?;
        let safety = self.safety(config.as_object_mut().and_then(|m| m.remove("safety")))?;
        if let Some(p) = self.profile {
            let named = serde_json::json!({ "profile": p });
            if profile_set && config["profile"] != named["profile"] {
                // A setting that names another profile than the label: an error, whether the
                // value is no profile at all or one that contradicts the label.
                self.id.entry().resolve(config.clone())?;
                let given = &config["profile"];
                return Err(SettingsError::invalid(
                    "profile".into(),
                    &format!("{given} contradicts the planner {self}; name the profile in the planner instead"),
                ));
            }
            merge(&mut config, &named);
        }
        let resolved = self.id.entry().resolve(config)?;
        Ok(Blueprint { label: *self, resolved, guidance, safety })
    }

    /// The guidance settings, checked; an error for a planner that is not guided.
    fn guidance(&self, given: Option<Value>) -> Result<Option<GuidanceConfig>, SettingsError> {
        let refused = || format!("the planner {self} is not guided; name it {self}{GUIDED}");
        wrapper_settings("guidance", self.guided, given, refused, |c: &GuidanceConfig| c.validate())
    }

    /// The safety filter's settings, checked; an error for a planner without the filter.
    fn safety(&self, given: Option<Value>) -> Result<Option<SafetyConfig>, SettingsError> {
        let refused = || format!("the planner {self} has no safety filter; name it {self}{SAFE}");
        wrapper_settings("safety", self.safe, given, refused, |c: &SafetyConfig| c.validate())
    }
}

/// The settings `key` of a wrapper round the planner (`+guided`, `+safe`): its defaults with
/// `given` merged over them, read and checked, errors named `key.field`; `None` for a
/// planner without the wrapper, and an error if settings were given for it.
fn wrapper_settings<C: Default + Serialize + DeserializeOwned>(
    key: &str,
    wrapped: bool,
    given: Option<Value>,
    refused: impl FnOnce() -> String,
    validate: impl FnOnce(&C) -> Result<(), world::config::ConfigError>,
) -> Result<Option<C>, SettingsError> {
    if !wrapped {
        return match given {
            None => Ok(None),
            Some(_) => Err(SettingsError::invalid(key.into(), &refused())),
        };
    }
    let mut json = serde_json::to_value(C::default()).expect("a configuration serialises");
    if let Some(g) = given {
        merge(&mut json, &g);
    }
    let c: C = serde_path_to_error::deserialize(json).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { key.to_string() } else { format!("{key}.{path}") };
        SettingsError::from_serde(&path, &e.into_inner().to_string())
    })?;
    validate(&c).map_err(|e| SettingsError::invalid(format!("{key}.{}", e.field), &e.problem))?;
    Ok(Some(c))
}

/// The suffix of a guided planner's label.
pub const GUIDED: &str = "+guided";
/// The suffix of a planner behind the safety filter.
pub const SAFE: &str = "+safe";

impl fmt::Display for PlannerLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.profile {
            Some(p) => write!(f, "{}/{p}", self.id)?,
            None => f.write_str(self.id.as_str())?,
        }
        f.write_str(self.suffixes())
    }
}

impl std::str::FromStr for PlannerLabel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        PlannerLabel::parse(s)
    }
}

/// A planner's checked configuration: builds planners, and knows how the simulator must
/// judge completion for them. Cloning it is cheap (the configuration is shared).
#[derive(Debug, Clone)]
pub struct Blueprint {
    label: PlannerLabel,
    resolved: Arc<dyn Resolved>,
    guidance: Option<GuidanceConfig>,
    safety: Option<SafetyConfig>,
}

impl Blueprint {
    /// The planner with its default settings.
    #[must_use]
    pub fn default_for(label: PlannerLabel) -> Blueprint {
        label.resolve(std::iter::empty()).expect("the defaults are valid")
    }

    #[must_use]
    pub fn label(&self) -> PlannerLabel {
        self.label
    }

    /// A new planner, ready for [`Planner::reset`].
    #[must_use]
    pub fn build(&self) -> Box<dyn Planner + Send> {
        let planner = self.resolved.build();
        let planner: Box<dyn Planner + Send> = match self.guidance {
            Some(g) => Box::new(Guided::new(planner, g)),
            None => planner,
        };
        // The filter is outermost: it judges the command the (guided) planner gives.
        match self.safety {
            Some(c) => Box::new(Safe::new(planner, c)),
            None => planner,
        }
    }

    /// The safety filter's settings, for a `+safe` planner.
    #[must_use]
    pub fn safety(&self) -> Option<&SafetyConfig> {
        self.safety.as_ref()
    }

    /// The guidance, for a `+guided` planner.
    #[must_use]
    pub fn guidance(&self) -> Option<&GuidanceConfig> {
        self.guidance.as_ref()
    }

    #[must_use]
    pub fn completion(&self) -> CompletionRule {
        self.resolved.completion()
    }

    /// The profile the configuration runs (`-` without one).
    #[must_use]
    pub fn profile(&self) -> &'static str {
        self.resolved.profile()
    }

    /// The configuration, as JSON.
    #[must_use]
    pub fn config(&self) -> Value {
        let mut json = self.resolved.to_json();
        if let (Some(g), Value::Object(m)) = (self.guidance, &mut json) {
            m.insert("guidance".into(), serde_json::to_value(g).expect("a configuration serialises"));
        }
        if let (Some(c), Value::Object(m)) = (self.safety, &mut json) {
            m.insert("safety".into(), serde_json::to_value(c).expect("a configuration serialises"));
        }
        json
    }
}

/// The planner of an episode of `scenario`: the scenario's settings for the planner, then
/// `extra`, each checked alone first so that a bad setting's error names where it came from:
/// `scenario_source` (the scenario's file, `field 'settings.ID'`) or `extra_source` (`--set`
/// on the command line, `settings` in Python).
pub fn resolve_for_scenario(
    label: PlannerLabel,
    scenario: &world::Scenario,
    scenario_source: &str,
    extra: &crate::settings::Settings,
    extra_source: &str,
) -> anyhow::Result<Blueprint> {
    use crate::error::input;
    label.resolve(extra.overlays(label.id)).map_err(|e| input(format!("{extra_source}: {e}")))?;
    let own = scenario.settings.get(label.id.as_str());
    label.resolve(own).map_err(|e| input(format!("{scenario_source}: field `settings.{}`: {e}", label.id)))?;
    label.resolve(own.into_iter().chain(extra.overlays(label.id))).map_err(|e| input(format!("{extra_source}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_read_and_print_back() {
        for text in PlannerLabel::known() {
            assert_eq!(PlannerLabel::parse(&text).unwrap().to_string(), text);
        }
        assert_eq!(PlannerLabel::parse("wilschut").unwrap(), PlannerLabel::CORRECTED);
        assert_eq!(PlannerLabel::parse("wilschut/printed").unwrap(), PlannerLabel::AS_PRINTED);
        let e = PlannerLabel::parse("mouton/fast").unwrap_err();
        assert!(e.contains("unknown planner \"mouton/fast\"") && e.contains("straight-line"), "{e}");
        for text in PlannerLabel::known() {
            let guided = PlannerLabel::parse(&format!("{text}+guided")).unwrap();
            assert!(guided.guided);
            assert_eq!(guided.to_string(), format!("{text}+guided"));
        }
        assert_eq!(PlannerLabel::parse("wilschut+guided").unwrap(), PlannerLabel::CORRECTED.guided());
        assert!(PlannerLabel::parse("dwa+guidedd").is_err());
    }

    #[test]
    fn safe_labels_read_in_either_order_and_take_safety_settings_only_when_safe() {
        let l = PlannerLabel::parse("dwa+safe+guided").unwrap();
        assert!(l.safe && l.guided);
        assert_eq!(l.to_string(), "dwa+guided+safe");
        assert_eq!(PlannerLabel::parse(&l.to_string()).unwrap(), l);
        assert_eq!(PlannerLabel::parse("wilschut+safe").unwrap(), PlannerLabel::CORRECTED.safe());
        assert!(PlannerLabel::parse("dwa+safe+safe").is_err());
        let bp = PlannerLabel::ORCA.safe().resolve([&serde_json::json!({"safety": {"gamma": 3}})]).unwrap();
        assert_eq!(bp.safety().unwrap().gamma, 3.0);
        assert_eq!(bp.build().name(), "orca+safe");
        assert_eq!(bp.config()["safety"]["gamma"].as_f64(), Some(3.0));
        let e = PlannerLabel::ORCA.resolve([&serde_json::json!({"safety": {"gamma": 3}})]).unwrap_err();
        assert_eq!(e.to_string(), "setting `safety`: the planner orca has no safety filter; name it orca+safe");
        let e = PlannerLabel::KHATIB.safe().resolve([&serde_json::json!({"safety": {"gama": 3}})]).unwrap_err();
        assert_eq!(e.field, "safety.gama");
        let e = PlannerLabel::KHATIB.safe().resolve([&serde_json::json!({"safety": {"gamma": -1}})]).unwrap_err();
        assert_eq!(e.field, "safety.gamma");
    }

    #[test]
    fn guidance_settings_reach_the_guidance_of_guided_planners_only() {
        let g = serde_json::json!({"guidance": {"look_ahead": 2.5}, "samples": 10});
        let bp = PlannerLabel::DWA.guided().resolve([&g]).unwrap();
        assert_eq!(bp.guidance().unwrap().look_ahead, 2.5);
        assert_eq!(bp.config()["guidance"]["look_ahead"].as_f64(), Some(2.5));
        assert_eq!(bp.config()["samples"].as_u64(), Some(10));
        assert_eq!(bp.build().name(), "dwa+guided");
        let e = PlannerLabel::DWA.resolve([&g]).unwrap_err();
        assert_eq!(e.to_string(), "setting `guidance`: the planner dwa is not guided; name it dwa+guided");
        let bad = serde_json::json!({"guidance": {"look_ahaed": 1}});
        let e = PlannerLabel::ORCA.guided().resolve([&bad]).unwrap_err();
        assert_eq!(e.field, "guidance.look_ahaed");
        assert!(e.to_string().contains("known: resolution, clearance, look_ahead"), "{e}");
        let bad = serde_json::json!({"guidance": {"resolution": 0}});
        let e = PlannerLabel::KHATIB.guided().resolve([&bad]).unwrap_err();
        assert_eq!(e.to_string(), "setting `guidance.resolution`: must lie in [0.01, 1], got 0");
        for &id in PlannerId::ALL {
            let label = PlannerLabel::parse(id.as_str()).unwrap();
            assert!(label.resolve(std::iter::empty()).is_ok(), "{id}");
            assert!(label.guided().resolve(std::iter::empty()).is_ok(), "{id}");
        }
    }

    #[test]
    fn overlays_apply_in_order_and_the_label_profile_wins() {
        let a = serde_json::json!({"alpha_v": 0.0, "profile": "as-printed", "escape": {"gain": 0.2}});
        let b = serde_json::json!({"escape": {"hold_time": 1.0}});
        let bp = PlannerLabel::AS_PRINTED.resolve([&a, &b]).unwrap();
        let c = bp.config();
        assert_eq!((c["alpha_v"].as_f64(), c["profile"].as_str()), (Some(0.0), Some("as-printed")));
        assert_eq!((c["escape"]["gain"].as_f64(), c["escape"]["hold_time"].as_f64()), (Some(0.2), Some(1.0)));
        assert_eq!(bp.completion(), CompletionRule::BeforeStep);
        assert_eq!(bp.build().name(), "wilschut/as-printed");
    }

    #[test]
    fn errors_name_the_path() {
        let bad = serde_json::json!({"escape": {"gain": "high"}});
        let e = PlannerLabel::CORRECTED.resolve([&bad]).unwrap_err();
        assert_eq!(e.field, "escape.gain");
        let bad = serde_json::json!({"alpah_v": 0});
        let e = PlannerLabel::MOUTON.resolve([&bad]).unwrap_err();
        assert!(e.to_string().starts_with("unknown setting `alpah_v` (known: target_weight_exponent, "), "{e}");
        let e = PlannerLabel::CORRECTED.resolve([&serde_json::json!({"escape": {"gian": 1}})]).unwrap_err();
        assert_eq!(e.field, "escape.gian");
        let bad = serde_json::json!({"decay": {"factor": 2.0}});
        let e = PlannerLabel::CORRECTED.resolve([&bad]).unwrap_err();
        assert_eq!(e.to_string(), "setting `decay.factor`: must lie in [0, 1), got 2");
        assert!(PlannerLabel::STRAIGHT_LINE.resolve([&serde_json::json!({"k": 1})]).is_err());
        let other = serde_json::json!({"profile": "as-printed"});
        let e = PlannerLabel::CORRECTED.resolve([&other]).unwrap_err();
        assert!(e.to_string().contains("contradicts the planner wilschut/corrected"), "{e}");
        let e = PlannerLabel::CORRECTED.resolve([&serde_json::json!({"profile": "printedd"})]).unwrap_err();
        assert!(e.to_string().contains("unknown variant `printedd`"), "{e}");
    }
}
