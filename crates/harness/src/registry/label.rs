//! A planner as tables and files name it: an id, a profile, and the wrappers round it.

use std::borrow::Cow;
use std::fmt;

use serde_json::Value;

use super::blueprint::Blueprint;
use super::error::SettingsError;
use super::table::{PlannerId, WrapperId};
use crate::settings::merge;

/// Most wrappers one label may name.
const MOST_WRAPPERS: usize = 4;

/// A planner named as in tables and files: an id, for planners with profiles the profile, and
/// the wrappers round it in the order written, innermost first (`mouton`,
/// `wilschut/as-printed`, `dwa+guided+safe`: DWA guided along a global path, behind the safety
/// filter; `wilschut` alone is its default profile).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PlannerLabel {
    pub id: PlannerId,
    pub profile: Option<&'static str>,
    wrappers: [Option<WrapperId>; MOST_WRAPPERS],
}

impl PlannerLabel {
    pub const MOUTON: PlannerLabel = PlannerLabel::plain(PlannerId::MOUTON, None);
    pub const AS_PRINTED: PlannerLabel = PlannerLabel::plain(PlannerId::WILSCHUT, Some("as-printed"));
    pub const CORRECTED: PlannerLabel = PlannerLabel::plain(PlannerId::WILSCHUT, Some("corrected"));
    pub const STRAIGHT_LINE: PlannerLabel = PlannerLabel::plain(PlannerId::STRAIGHT_LINE, None);
    pub const DWA: PlannerLabel = PlannerLabel::plain(PlannerId::DWA, None);
    pub const ORCA: PlannerLabel = PlannerLabel::plain(PlannerId::ORCA, None);
    pub const KHATIB: PlannerLabel = PlannerLabel::plain(PlannerId::KHATIB, None);
    pub const SPACETIME: PlannerLabel = PlannerLabel::plain(PlannerId::SPACETIME, None);

    const fn plain(id: PlannerId, profile: Option<&'static str>) -> PlannerLabel {
        PlannerLabel { id, profile, wrappers: [None; MOST_WRAPPERS] }
    }

    /// The same planner with `wrapper` round it (outermost), unless it has it already.
    #[must_use]
    pub fn with(mut self, wrapper: WrapperId) -> PlannerLabel {
        if !self.has(wrapper) {
            if let Some(slot) = self.wrappers.iter_mut().find(|w| w.is_none()) {
                *slot = Some(wrapper);
            }
        }
        self
    }

    /// Whether `wrapper` is round the planner.
    #[must_use]
    pub fn has(&self, wrapper: WrapperId) -> bool {
        self.wrappers.contains(&Some(wrapper))
    }

    /// The wrappers, innermost first.
    pub fn wrappers(&self) -> impl Iterator<Item = WrapperId> + '_ {
        self.wrappers.iter().map_while(|w| *w)
    }

    /// Whether any wrapper is round the planner.
    #[must_use]
    pub fn is_wrapped(&self) -> bool {
        self.wrappers[0].is_some()
    }

    /// The same planner without any wrapper.
    #[must_use]
    pub fn unwrapped(self) -> PlannerLabel {
        PlannerLabel::plain(self.id, self.profile)
    }

    /// Reads a label; the error lists what is known. Each wrapper's suffix at most once, in
    /// the order they wrap.
    pub fn parse(text: &str) -> Result<PlannerLabel, String> {
        let unknown = || {
            let suffixes: Vec<String> = WrapperId::all().iter().map(|w| format!("+{}", w.suffix())).collect();
            format!(
                "unknown planner {text:?} (known: {}; each also {})",
                PlannerLabel::known().join(", "),
                suffixes.join(" and ")
            )
        };
        let mut parts = text.split('+');
        let plain = parts.next().unwrap_or_default();
        let (id_text, profile) = match plain.split_once('/') {
            Some((i, p)) => (i, Some(p)),
            None => (plain, None),
        };
        let id = PlannerId::parse(id_text).ok_or_else(unknown)?;
        let profile = match profile {
            None => id.profiles().first().copied(),
            Some(p) => Some(id.profile_named(p).ok_or_else(unknown)?),
        };
        let mut label = PlannerLabel::plain(id, profile);
        for (n, suffix) in parts.enumerate() {
            let w = WrapperId::parse(suffix).filter(|w| !label.has(*w) && n < MOST_WRAPPERS).ok_or_else(unknown)?;
            label = label.with(w);
        }
        Ok(label)
    }

    /// Every registered planner in each of its profiles, without wrappers, in the registry's
    /// order: what every list of planners (tests, benchmarks, gates) starts from.
    #[must_use]
    pub fn every() -> Vec<PlannerLabel> {
        let mut out = Vec::new();
        for id in PlannerId::all() {
            if id.profiles().is_empty() {
                out.push(PlannerLabel::plain(id, None));
            }
            for p in id.profiles() {
                out.push(PlannerLabel::plain(id, Some(p)));
            }
        }
        out
    }

    /// Every label with its profile spelt out, without wrappers.
    #[must_use]
    pub fn known() -> Vec<String> {
        PlannerLabel::every().iter().map(PlannerLabel::to_string).collect()
    }

    /// The planner column of tables: the id, with its wrappers' suffixes.
    #[must_use]
    pub fn planner_name(&self) -> Cow<'static, str> {
        if self.is_wrapped() {
            format!("{}{}", self.id, self.suffixes()).into()
        } else {
            self.id.as_str().into()
        }
    }

    fn suffixes(&self) -> String {
        self.wrappers().map(|w| format!("+{}", w.suffix())).collect()
    }

    /// The profile column of tables: `-` without one.
    #[must_use]
    pub fn profile_name(&self) -> &'static str {
        self.profile.unwrap_or("-")
    }

    /// Resolves the planner's configuration from `overlays`, applied in order over the
    /// defaults; the label's profile is applied last. A wrapper's settings sit under its key
    /// (`guidance`, `safety`), refused for a planner without the wrapper.
    pub fn resolve<'a>(&self, overlays: impl IntoIterator<Item = &'a Value>) -> Result<Blueprint, SettingsError> {
        let mut config = self.id.default_config();
        let mut profile_set = false;
        for o in overlays {
            profile_set |= o.get("profile").is_some();
            merge(&mut config, o);
        }
        let mut given: Vec<(WrapperId, Option<Value>)> = Vec::new();
        for w in WrapperId::all() {
            let settings = config.as_object_mut().and_then(|m| m.remove(w.key()));
            if !self.has(w) && settings.is_some() {
                let problem = format!("the planner {self} {}; name it {self}+{}", w.lacking(), w.suffix());
                return Err(SettingsError::invalid(w.key().into(), &problem));
            }
            given.push((w, settings));
        }
        let wrappers = self
            .wrappers()
            .map(|w| {
                let mut json = w.entry().default_json();
                if let Some(g) = given.iter_mut().find(|(k, _)| *k == w).and_then(|(_, g)| g.take()) {
                    merge(&mut json, &g);
                }
                Ok((w, w.entry().resolve(json, w.key())?))
            })
            .collect::<Result<Vec<_>, SettingsError>>()?;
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
        Ok(Blueprint::new(*self, resolved, wrappers))
    }
}

impl PartialOrd for PlannerLabel {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for PlannerLabel {
    /// By planner and profile, then by which wrappers are round it (a planner without one
    /// first, then as a number whose leading digit is the first registered wrapper), then
    /// by their order.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        let set = |l: &PlannerLabel| l.wrappers().fold(0u64, |m, w| m | (1u64 << (63 - w.index().min(63))));
        (self.id, self.profile, set(self), self.wrappers).cmp(&(other.id, other.profile, set(other), other.wrappers))
    }
}

impl fmt::Display for PlannerLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.profile {
            Some(p) => write!(f, "{}/{p}", self.id)?,
            None => f.write_str(self.id.as_str())?,
        }
        for w in self.wrappers() {
            write!(f, "+{}", w.suffix())?;
        }
        Ok(())
    }
}

impl std::str::FromStr for PlannerLabel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        PlannerLabel::parse(s)
    }
}
