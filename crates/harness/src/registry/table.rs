//! The tables of registered planners and wrappers: the toolkit's own ([`super::builtin`])
//! first, in their order, then any a program registers at run time.

use std::fmt;
use std::marker::PhantomData;
use std::sync::{Arc, LazyLock, RwLock};

use serde::{Deserialize, Serialize};
use serde_json::Value;
use world::{CompletionRule, Planner, PlannerConfig, WrapperConfig};

use super::error::SettingsError;

/// A registered planner. Ids compare, sort and hash by their place in the registry.
#[derive(Clone, Copy)]
pub struct PlannerId(pub(super) &'static PlannerSlot);

#[doc(hidden)]
pub struct PlannerSlot {
    pub(super) index: usize,
    pub(super) name: &'static str,
    pub(super) entry: &'static dyn PlannerEntry,
}

/// A registered wrapper: a planner round any planner, named by a suffix of the label.
#[derive(Clone, Copy)]
pub struct WrapperId(pub(super) &'static WrapperSlot);

#[doc(hidden)]
pub struct WrapperSlot {
    pub(super) index: usize,
    /// The label's suffix without its `+` (`guided`).
    pub(super) suffix: &'static str,
    /// The key of its settings (`guidance`).
    pub(super) key: &'static str,
    /// What a planner without it lacks, for errors (`is not guided`).
    pub(super) lacking: &'static str,
    pub(super) entry: &'static dyn WrapperEntry,
}

/// A name that cannot be registered.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RegistryError {
    #[error("a planner named {0:?} is registered already")]
    PlannerTaken(String),
    #[error("a wrapper with the suffix {0:?} or the settings key {1:?} is registered already")]
    WrapperTaken(String, String),
    #[error("{0:?} cannot name a planner or a wrapper: use letters, digits and `-`")]
    BadName(String),
}

static PLANNERS: LazyLock<RwLock<Vec<PlannerId>>> = LazyLock::new(|| RwLock::new(super::builtin::planners().to_vec()));
static WRAPPERS: LazyLock<RwLock<Vec<WrapperId>>> = LazyLock::new(|| RwLock::new(super::builtin::wrappers().to_vec()));

fn good_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// Registers a planner of configuration `C` under `name`, for the life of the program: a
/// label, a sweep, a study or a benchmark may name it from then on.
pub fn register_planner<C: PlannerConfig>(name: &str) -> Result<PlannerId, RegistryError> {
    if !good_name(name) {
        return Err(RegistryError::BadName(name.into()));
    }
    let mut table = PLANNERS.write().unwrap_or_else(std::sync::PoisonError::into_inner);
    if table.iter().any(|id| id.as_str() == name) {
        return Err(RegistryError::PlannerTaken(name.into()));
    }
    // One small record per registered planner, for the life of the program.
    let slot: &'static PlannerSlot = Box::leak(Box::new(PlannerSlot {
        index: table.len(),
        name: Box::leak(name.to_string().into_boxed_str()),
        entry: &Registered::<C>(PhantomData),
    }));
    table.push(PlannerId(slot));
    Ok(PlannerId(slot))
}

/// Registers a wrapper of configuration `C`: labels take `+suffix`, and its settings sit
/// under `key`; `lacking` completes "the planner P …" for settings given to a planner
/// without it (`is not guided`).
pub fn register_wrapper<C: WrapperConfig>(suffix: &str, key: &str, lacking: &str) -> Result<WrapperId, RegistryError> {
    if !good_name(suffix) || !good_name(key) {
        return Err(RegistryError::BadName(if good_name(suffix) { key } else { suffix }.into()));
    }
    let mut table = WRAPPERS.write().unwrap_or_else(std::sync::PoisonError::into_inner);
    if table.iter().any(|w| w.suffix() == suffix || w.key() == key) {
        return Err(RegistryError::WrapperTaken(suffix.into(), key.into()));
    }
    let leak = |s: &str| -> &'static str { Box::leak(s.to_string().into_boxed_str()) };
    // One small record per registered wrapper, for the life of the program.
    let slot: &'static WrapperSlot = Box::leak(Box::new(WrapperSlot {
        index: table.len(),
        suffix: leak(suffix),
        key: leak(key),
        lacking: leak(lacking),
        entry: &WrapperRegistered::<C>(PhantomData),
    }));
    table.push(WrapperId(slot));
    Ok(WrapperId(slot))
}

impl PlannerId {
    /// Every registered planner, in the registry's order.
    #[must_use]
    pub fn all() -> Vec<PlannerId> {
        PLANNERS.read().unwrap_or_else(std::sync::PoisonError::into_inner).clone()
    }

    #[must_use]
    pub fn parse(text: &str) -> Option<PlannerId> {
        PLANNERS
            .read()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .iter()
            .copied()
            .find(|id| id.as_str() == text)
    }

    /// The id in files and on the command line.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        self.0.name
    }

    /// The profiles the planner's label may name (`wilschut/as-printed`); the first is the
    /// default.
    #[must_use]
    pub fn profiles(self) -> &'static [&'static str] {
        self.0.entry.profiles()
    }

    /// The profile `text` names, with the planner's own aliases.
    #[must_use]
    pub fn profile_named(self, text: &str) -> Option<&'static str> {
        self.0.entry.profile_named(text)
    }

    /// The planner's default configuration as JSON.
    #[must_use]
    pub fn default_config(self) -> Value {
        self.0.entry.default_json()
    }

    pub(super) fn entry(self) -> &'static dyn PlannerEntry {
        self.0.entry
    }
}

impl WrapperId {
    /// Every registered wrapper, in the registry's order.
    #[must_use]
    pub fn all() -> Vec<WrapperId> {
        WRAPPERS.read().unwrap_or_else(std::sync::PoisonError::into_inner).clone()
    }

    /// The wrapper a label's suffix (without its `+`) names.
    #[must_use]
    pub fn parse(suffix: &str) -> Option<WrapperId> {
        WRAPPERS
            .read()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .iter()
            .copied()
            .find(|w| w.suffix() == suffix)
    }

    /// The label's suffix without its `+` (`guided`).
    #[must_use]
    pub fn suffix(self) -> &'static str {
        self.0.suffix
    }

    /// The key of its settings (`guidance`).
    #[must_use]
    pub fn key(self) -> &'static str {
        self.0.key
    }

    pub(super) fn lacking(self) -> &'static str {
        self.0.lacking
    }

    pub(super) fn index(self) -> usize {
        self.0.index
    }

    pub(super) fn entry(self) -> &'static dyn WrapperEntry {
        self.0.entry
    }
}

macro_rules! by_index {
    ($t:ty) => {
        impl PartialEq for $t {
            fn eq(&self, other: &Self) -> bool {
                self.0.index == other.0.index
            }
        }
        impl Eq for $t {}
        impl PartialOrd for $t {
            fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(other))
            }
        }
        impl Ord for $t {
            fn cmp(&self, other: &Self) -> std::cmp::Ordering {
                self.0.index.cmp(&other.0.index)
            }
        }
        impl std::hash::Hash for $t {
            fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
                self.0.index.hash(state);
            }
        }
    };
}
by_index!(PlannerId);
by_index!(WrapperId);

impl fmt::Display for PlannerId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl fmt::Debug for PlannerId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "PlannerId({:?})", self.as_str())
    }
}

impl fmt::Debug for WrapperId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "WrapperId({:?})", self.suffix())
    }
}

impl Serialize for PlannerId {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for PlannerId {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        PlannerId::parse(&text).ok_or_else(|| {
            let known: Vec<&str> = PlannerId::all().iter().map(|id| id.as_str()).collect();
            serde::de::Error::custom(format!("unknown planner `{text}` (known: {})", known.join(", ")))
        })
    }
}

/// A registered planner's configuration type, erased.
pub(super) trait PlannerEntry: Sync {
    fn profiles(&self) -> &'static [&'static str];
    fn profile_named(&self, text: &str) -> Option<&'static str>;
    fn default_json(&self) -> Value;
    fn resolve(&self, config: Value) -> Result<Arc<dyn Resolved>, SettingsError>;
}

pub(super) struct Registered<C>(pub(super) PhantomData<fn() -> C>);

impl<C: PlannerConfig> PlannerEntry for Registered<C> {
    fn profiles(&self) -> &'static [&'static str] {
        C::PROFILES
    }
    fn profile_named(&self, text: &str) -> Option<&'static str> {
        C::profile_named(text)
    }
    fn default_json(&self) -> Value {
        serde_json::to_value(C::default()).expect("a configuration serialises")
    }
    fn resolve(&self, config: Value) -> Result<Arc<dyn Resolved>, SettingsError> {
        let c: C = SettingsError::read(config, "")?;
        c.validate().map_err(|e| SettingsError::invalid(e.field, &e.problem))?;
        Ok(Arc::new(c))
    }
}

/// A planner's configuration read and checked, ready to build planners from.
pub(super) trait Resolved: fmt::Debug + Send + Sync {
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

/// A registered wrapper's configuration type, erased.
pub(super) trait WrapperEntry: Sync {
    fn default_json(&self) -> Value;
    /// Reads and checks the settings; errors are named under `key`.
    fn resolve(&self, config: Value, key: &str) -> Result<Arc<dyn ResolvedWrapper>, SettingsError>;
}

pub(super) struct WrapperRegistered<C>(pub(super) PhantomData<fn() -> C>);

impl<C: WrapperConfig> WrapperEntry for WrapperRegistered<C> {
    fn default_json(&self) -> Value {
        serde_json::to_value(C::default()).expect("a configuration serialises")
    }
    fn resolve(&self, config: Value, key: &str) -> Result<Arc<dyn ResolvedWrapper>, SettingsError> {
        let c: C = SettingsError::read(config, key)?;
        c.validate().map_err(|e| SettingsError::invalid(format!("{key}.{}", e.field), &e.problem))?;
        Ok(Arc::new(WrapperResolved(c)))
    }
}

/// A wrapper's configuration read and checked.
pub(super) trait ResolvedWrapper: fmt::Debug + Send + Sync {
    fn wrap(&self, inner: Box<dyn Planner + Send>) -> Box<dyn Planner + Send>;
    fn to_json(&self) -> Value;
}

#[derive(Debug)]
struct WrapperResolved<C>(C);

impl<C: WrapperConfig> ResolvedWrapper for WrapperResolved<C> {
    fn wrap(&self, inner: Box<dyn Planner + Send>) -> Box<dyn Planner + Send> {
        self.0.wrap(inner)
    }
    fn to_json(&self) -> Value {
        serde_json::to_value(&self.0).expect("a configuration serialises")
    }
}
