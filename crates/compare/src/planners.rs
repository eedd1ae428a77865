//! The planners by name, built from their settings, behind one enum (static dispatch in the
//! hot loop, no trait objects).

use apf_wilschut::{Profile, Wilschut, WilschutConfig};
use newton_mouton::{Mouton, MoutonConfig};
use serde::{Deserialize, Serialize};
use world::{CompletionRule, Configurable, Ghost, Observation, Planner, Scenario, SettingError, Settings};

/// Which planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    Mouton,
    Wilschut,
}

impl PlannerKind {
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            PlannerKind::Mouton => "mouton",
            PlannerKind::Wilschut => "wilschut",
        }
    }

    pub fn parse(text: &str) -> Option<PlannerKind> {
        match text {
            "mouton" => Some(PlannerKind::Mouton),
            "wilschut" => Some(PlannerKind::Wilschut),
            _ => None,
        }
    }
}

/// A planner and (for Wilschut) its profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PlannerSpec {
    pub kind: PlannerKind,
    pub profile: Option<Profile>,
}

impl PlannerSpec {
    pub const MOUTON: PlannerSpec = PlannerSpec { kind: PlannerKind::Mouton, profile: None };
    pub const AS_PRINTED: PlannerSpec = PlannerSpec { kind: PlannerKind::Wilschut, profile: Some(Profile::AsPrinted) };
    pub const CORRECTED: PlannerSpec = PlannerSpec { kind: PlannerKind::Wilschut, profile: Some(Profile::Corrected) };

    /// The three planners of the comparison.
    pub const ALL: [PlannerSpec; 3] = [Self::MOUTON, Self::AS_PRINTED, Self::CORRECTED];

    #[must_use]
    pub fn planner_name(&self) -> &'static str {
        self.kind.as_str()
    }

    /// The profile column of tables: `-` for Mouton.
    #[must_use]
    pub fn profile_name(&self) -> &'static str {
        self.profile.map_or("-", Profile::as_str)
    }

    /// `mouton`, `wilschut/as-printed`, `wilschut/corrected`.
    #[must_use]
    pub fn label(&self) -> String {
        match self.profile {
            Some(p) => format!("{}/{}", self.kind.as_str(), p.as_str()),
            None => self.kind.as_str().to_string(),
        }
    }

    /// Builds the planner: defaults, then the scenario's settings for this planner, then
    /// `extra` (command line, sweep axes). Keys may be bare (`alpha_v`) or carry the planner
    /// name (`wilschut.alpha_v`); keys for the other planner are ignored.
    pub fn build(&self, scenario: &Scenario, extra: &Settings) -> Result<AnyPlanner, SettingError> {
        let own = scenario.settings.get(self.kind.as_str());
        let mine = select_settings(extra, self.kind);
        match self.kind {
            PlannerKind::Mouton => {
                let mut c = MoutonConfig::default();
                if let Some(s) = own {
                    c.apply(s)?;
                }
                for (k, v) in &mine {
                    c.set(k, v)?;
                }
                Ok(AnyPlanner::Mouton(Mouton::new(c)))
            }
            PlannerKind::Wilschut => {
                let mut c = WilschutConfig { profile: self.profile.unwrap_or_default(), ..WilschutConfig::default() };
                if let Some(s) = own {
                    c.apply(s)?;
                }
                for (k, v) in &mine {
                    c.set(k, v)?;
                }
                // The profile named in the spec wins over any in the settings.
                if let Some(p) = self.profile {
                    c.profile = p;
                }
                Ok(AnyPlanner::Wilschut(Wilschut::new(c)))
            }
        }
    }

    /// Checks that every key of `extra` meant for this planner is known and valid.
    pub fn check_settings(&self, extra: &Settings) -> Result<(), SettingError> {
        let mine = select_settings(extra, self.kind);
        match self.kind {
            PlannerKind::Mouton => {
                let mut c = MoutonConfig::default();
                mine.iter().try_for_each(|(k, v)| c.set(k, v))
            }
            PlannerKind::Wilschut => {
                let mut c = WilschutConfig::default();
                mine.iter().try_for_each(|(k, v)| c.set(k, v))
            }
        }
    }
}

impl std::fmt::Display for PlannerSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.label())
    }
}

/// The settings of `all` that are for `kind`: bare keys, and `kind.key` with the prefix
/// removed. Keys prefixed with another planner's name are left out.
fn select_settings(all: &Settings, kind: PlannerKind) -> Vec<(String, world::SettingValue)> {
    let mut out = Vec::new();
    for (k, v) in all {
        match k.split_once('.') {
            Some((prefix, rest)) if prefix == kind.as_str() => out.push((rest.to_string(), v.clone())),
            Some((prefix, _)) if PlannerKind::parse(prefix).is_some() => {}
            _ => out.push((k.clone(), v.clone())),
        }
    }
    out
}

/// Either planner.
// Built once per episode and stepped in place, never moved in a loop: boxing the larger
// variant would only add an allocation per episode.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AnyPlanner {
    Mouton(Mouton),
    Wilschut(Wilschut),
}

impl AnyPlanner {
    /// The combined radius and influence range to draw around obstacles: Wilschut's
    /// `(ρ_R, ρ_0)` (as printed, the fixed `ρ_R`), or Mouton's proximity range.
    #[must_use]
    pub fn drawing_ranges(&self) -> (Option<f64>, f64) {
        match self {
            AnyPlanner::Mouton(m) => (None, m.config().proximity_range),
            AnyPlanner::Wilschut(w) => {
                let c = w.config();
                let fixed = (c.profile == Profile::AsPrinted || c.rho_r_fixed).then_some(c.rho_r);
                (fixed, c.rho_0)
            }
        }
    }
}

impl Planner for AnyPlanner {
    #[inline]
    fn reset(&mut self, initial: &Observation<'_>) {
        match self {
            AnyPlanner::Mouton(p) => p.reset(initial),
            AnyPlanner::Wilschut(p) => p.reset(initial),
        }
    }

    #[inline]
    fn command(&mut self, obs: &Observation<'_>) -> world::Command {
        match self {
            AnyPlanner::Mouton(p) => p.command(obs),
            AnyPlanner::Wilschut(p) => p.command(obs),
        }
    }

    fn completion_rule(&self) -> CompletionRule {
        match self {
            AnyPlanner::Mouton(p) => p.completion_rule(),
            AnyPlanner::Wilschut(p) => p.completion_rule(),
        }
    }

    fn ghosts(&self) -> &[Ghost] {
        match self {
            AnyPlanner::Mouton(p) => p.ghosts(),
            AnyPlanner::Wilschut(p) => p.ghosts(),
        }
    }
}

/// Reads `mouton`, `wilschut`, `wilschut/as-printed`, `wilschut/corrected`.
pub fn parse_planner_label(text: &str) -> Option<PlannerSpec> {
    let (kind, profile) = match text.split_once('/') {
        Some((k, p)) => (k, Some(p)),
        None => (text, None),
    };
    let kind = PlannerKind::parse(kind)?;
    match (kind, profile) {
        (PlannerKind::Mouton, None) => Some(PlannerSpec::MOUTON),
        (PlannerKind::Wilschut, None) => Some(PlannerSpec::CORRECTED),
        (PlannerKind::Wilschut, Some(p)) => Some(PlannerSpec { kind, profile: Some(Profile::parse(p)?) }),
        _ => None,
    }
}
