//! The entrants of a benchmark, as data (`bench-scenarios/studies/{barn,dynabarn}_entrants.json`).
//!
//! The tuning behind `tuned` (a handful of constants, chosen on whole-benchmark scores, see
//! the README):
//! - Wilschut, BARN: `k = 0` (the goal-distance factor `ρ_t^k` multiplies the repulsion by
//!   about 100 ten metres from the goal; the goal is in free space, so `k > 1` is not needed),
//!   `η = 0.5`, and the decaying repulsion of report 7.2 (`λ = 0.99`): without it the robot
//!   creeps into cylinders it slides past, because the repulsion switches off whenever it stops
//!   approaching. As printed, `ρ_R` is also set to the real combined radius (0.345 m).
//! - Wilschut, DynaBARN: `ρ_0 = 2 m` (the obstacles move at up to 1.95 m/s) and the decay
//!   (`λ = 0.97`); as printed, `ρ_R = 0.77 m`.
//! - Mouton: sharper penalty factors (`κ = 20`, proximity 0.5 m: among hundreds of cylinders
//!   the far ones' barriers swamp the Newton direction) and a stuck test for a 0.5 m/s robot
//!   (0.5 m in 4 s instead of 1 m in 1 s, which it could never move).
//!
//! The guided entrants (`+guided`) follow a global path through a carrot 1 m ahead. Their
//! `tuned` takes the unguided `tuned` constants, except Wilschut's on BARN: there `k = 0`
//! removes what lets a guided robot pass the cylinders beside its path (Ge & Cui's `ρ_t^k`
//! shrinks the repulsion near the target, and the carrot is always near), so only `η` is
//! lowered, to 0.35, inside the plateau 0.25 to 0.5 (reached 100%, 100%, 99.2%; 97.6% at 0.7,
//! 92.4% at the report's 1). Khatib's `tuned` is `ρ₀ = 0.1 m` (BARN only): reached 46% plain,
//! 100% guided, falling steadily with `ρ₀` (0.15: 34%/64%, 0.2: 31%/53%, 1: 3.6%/3.6%); no
//! plateau, the smallest value tried.
//!
//! `+swept-path` (DynaBARN only; BARN's obstacles do not move): the repulsion from the strip
//! each moving obstacle will sweep in the next 4 s, with its defaults (see `apf-wilschut`'s
//! "Swept paths"). `+adaptive` (report 9.1's variable weights): the attraction grows while the
//! robot stalls (rate 0.2/s, up to 4×), with a 3 cm safety margin, because a stronger pull
//! alone trades timeouts for collisions (BARN: 4.8% collisions without the margin, 0 with it).

use std::path::{Path, PathBuf};

use harness::error::input;
use harness::registry::{Blueprint, Layers, PlannerLabel};
use harness::settings::Settings;
use serde::Deserialize;
use serde_json::Value;

use super::conditions::Condition;
use super::protocol::{ClockChoice, Protocol, Split, TrialVariation};
use crate::spec::{read_json, settings_of, Extends};

/// An entrants file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntrantsFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub entrants: Vec<EntrantSpec>,
    /// The conditions to run under besides the ideal one (which runs every entrant).
    #[serde(default)]
    pub conditions: Vec<Condition>,
    /// Trials per validation world of every entrant (default 1; [`Protocol`]).
    #[serde(default)]
    pub trials: Option<u32>,
    /// Trials per validation world of a condition's headline entrants (default 10, the
    /// challenge's).
    #[serde(default)]
    pub headline_trials: Option<u32>,
    /// The ideal condition's headline entrants, by label (each other condition names its own).
    #[serde(default)]
    pub headline: Vec<String>,
    /// How runs are timed (default the challenge's, [`ClockChoice`]).
    #[serde(default)]
    pub clock: ClockChoice,
    /// The worlds constants may be chosen on, and the rest, that judge them.
    #[serde(default)]
    pub split: Option<Split>,
    /// What varies from trial to trial (default [`TrialVariation::default`]).
    #[serde(default)]
    pub trial_variation: TrialVariation,
}

/// One entrant as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntrantSpec {
    pub planner: String,
    pub variant: String,
    #[serde(default)]
    pub extends: Option<String>,
    #[serde(default = "crate::spec::no_settings")]
    pub settings: Value,
}

impl Extends for EntrantSpec {
    fn name(&self) -> String {
        label(&self.planner, &self.variant)
    }
    fn extends(&self) -> Option<&str> {
        self.extends.as_deref()
    }
    fn own_settings(&self) -> &Value {
        &self.settings
    }
}

fn label(planner: &str, variant: &str) -> String {
    if variant == "plain" {
        planner.to_string()
    } else {
        format!("{planner}+{variant}")
    }
}

/// A configuration to run: a planner and the settings on top of its defaults.
#[derive(Debug, Clone)]
pub struct Entrant {
    pub planner: PlannerLabel,
    pub variant: String,
    pub settings: Settings,
    /// Trials per validation world under the condition it runs in (at least 1; trial 0 is
    /// the world as it is): [`Protocol::trials_of`] sets it.
    pub trials: u32,
}

impl Entrant {
    /// A planner with its defaults.
    #[must_use]
    pub fn plain(planner: PlannerLabel) -> Entrant {
        Entrant { planner, variant: "plain".into(), settings: Settings::new(), trials: 1 }
    }

    /// `wilschut/corrected`, or `wilschut/corrected+tuned` for a variant.
    #[must_use]
    pub fn label(&self) -> String {
        label(&self.planner.to_string(), &self.variant)
    }

    /// The entrant's checked configuration.
    pub fn blueprint(&self) -> anyhow::Result<Blueprint> {
        Layers::new().with(&self.settings, format!("entrant {}", self.label())).resolve(self.planner)
    }
}

/// The bundled entrants file of a benchmark.
#[must_use]
pub fn default_file(benchmark: &str) -> PathBuf {
    PathBuf::from("bench-scenarios/studies").join(format!("{benchmark}_entrants.json"))
}

/// Reads an entrants file; every planner and setting is checked.
pub fn load(path: &Path) -> anyhow::Result<Vec<Entrant>> {
    load_with_conditions(path).map(|(e, _, _)| e)
}

/// Reads an entrants file with its conditions (the ideal one first, then the file's, each
/// naming only entrants the file has) and its protocol.
pub fn load_with_conditions(path: &Path) -> anyhow::Result<(Vec<Entrant>, Vec<Condition>, Protocol)> {
    let file: EntrantsFile = read_json(path)?;
    let entrants = resolve(path, &file)?;
    let at = |m: String| harness::error::input_in(path, m);
    if let Some(split) = &file.split {
        split.validate().map_err(at)?;
    }
    file.trial_variation.validate().map_err(at)?;
    let trials = file.trials.unwrap_or(1);
    let headline_trials = file.headline_trials.unwrap_or(10);
    for (name, k) in [("trials", trials), ("headline_trials", headline_trials)] {
        if k == 0 {
            return Err(at(format!("{name}: must be at least 1")));
        }
    }
    let protocol = Protocol {
        clock: file.clock,
        split: file.split,
        variation: file.trial_variation,
        trials,
        headline_trials,
        trials_override: None,
    };
    let known = |l: &String| entrants.iter().any(|e| e.label() == *l);
    if let Some(bad) = file.headline.iter().find(|l| !known(l)) {
        return Err(at(format!("headline: no entrant is called {bad:?}")));
    }
    let mut conditions = vec![Condition { headline: file.headline.clone(), ..Condition::ideal() }];
    for (i, c) in file.conditions.iter().enumerate() {
        let at = |m: String| harness::error::input_in(path, format!("conditions[{i}].{m}"));
        c.validate().map_err(at)?;
        if conditions.iter().any(|d| d.name == c.name) {
            return Err(at(format!("name: {:?} is used twice", c.name)));
        }
        if let Some(bad) = c.entrants.iter().find(|l| !entrants.iter().any(|e| e.label() == **l)) {
            return Err(at(format!("entrants: no entrant is called {bad:?}")));
        }
        if let Some(bad) = c.headline.iter().find(|l| !c.chosen(&entrants).any(|e| e.label() == **l)) {
            return Err(at(format!("headline: {bad:?} is not one of this condition's entrants")));
        }
        conditions.push(c.clone());
    }
    Ok((entrants, conditions, protocol))
}

fn resolve(path: &Path, file: &EntrantsFile) -> anyhow::Result<Vec<Entrant>> {
    let resolve = || -> anyhow::Result<Vec<Entrant>> {
        let mut out = Vec::new();
        for (i, e) in file.entrants.iter().enumerate() {
            let planner = PlannerLabel::parse(&e.planner).map_err(|m| input(format!("entrants[{i}].planner: {m}")))?;
            let settings = settings_of(&file.entrants, i, "entrants")?;
            let entrant = Entrant { planner, variant: e.variant.clone(), settings, trials: 1 };
            entrant.blueprint()?;
            out.push(entrant);
        }
        Ok(out)
    };
    resolve().map_err(|e| harness::error::input_in(path, format!("{e:#}")))
}

/// Keeps the entrants `wanted` names (an entrant's label or its planner's); a planner label
/// that no entrant has joins as a plain entrant, so that any registered planner can run.
pub fn select(entrants: Vec<Entrant>, wanted: &[String]) -> anyhow::Result<Vec<Entrant>> {
    if wanted.is_empty() {
        return Ok(entrants);
    }
    let mut out: Vec<Entrant> = entrants
        .into_iter()
        .filter(|e| wanted.iter().any(|w| *w == e.label() || *w == e.planner.to_string()))
        .collect();
    for w in wanted {
        if out.iter().any(|e| *w == e.label() || *w == e.planner.to_string()) {
            continue;
        }
        let planner =
            PlannerLabel::parse(w).map_err(|m| input(format!("--planner: no entrant is called {w} ({m})")))?;
        out.push(Entrant::plain(planner));
    }
    Ok(out)
}
