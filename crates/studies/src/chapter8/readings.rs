//! Mouton's reconstruction put to the test: the claims judged again under every
//! combination of the readings the report's prose allows.
//!
//! The study file lists, for each reconstructed choice of `newton-mouton`, the setting and
//! its values (the first is the default reading, the one `crates/newton-mouton/README.md`
//! defends). Every combination runs Mouton's rows of the study again; Wilschut's rows are
//! those of the default run. A claim that reads a Mouton row is *Mouton-dependent*, and the
//! table gives the share of readings under which each of its judgements passes.

use std::fmt::Write as _;
use std::path::Path;

use harness::error::input;
use harness::executor;
use harness::registry::{Layers, PlannerLabel};
use serde::Deserialize;
use serde_json::Value;

use super::claims::{self, Verdict};
use super::{Row, Study, StudyFile};

/// The readings of a study file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReadingsSpec {
    /// The planner whose reconstruction is read (Mouton's).
    pub planner: String,
    pub choices: Vec<Choice>,
}

/// One reconstructed choice: a setting and the values the prose allows.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Choice {
    /// The setting's path in the planner's configuration (`velocity_cap`, `escape.gain`).
    pub setting: String,
    /// Its readings, the default first.
    pub values: Vec<Value>,
    /// What in the report allows them.
    pub prose: String,
}

/// One combination: a value index per choice.
pub type Combination = Vec<usize>;

/// Every combination of the choices, the default (all first values) first.
#[must_use]
pub fn combinations(spec: &ReadingsSpec) -> Vec<Combination> {
    let mut out: Vec<Combination> = vec![Vec::new()];
    for c in &spec.choices {
        out = out
            .into_iter()
            .flat_map(|prefix| (0..c.values.len()).map(move |i| [prefix.clone(), vec![i]].concat()))
            .collect();
    }
    out
}

/// The settings overlay of a combination.
fn overlay(spec: &ReadingsSpec, combo: &[usize]) -> Value {
    let mut root = Value::Object(serde_json::Map::new());
    for (c, &i) in spec.choices.iter().zip(combo) {
        let mut at = &mut root;
        let parts: Vec<&str> = c.setting.split('.').collect();
        for p in &parts[..parts.len() - 1] {
            at = at
                .as_object_mut()
                .expect("objects all the way down")
                .entry(*p)
                .or_insert_with(|| Value::Object(serde_json::Map::new()));
        }
        at.as_object_mut().expect("an object").insert(parts[parts.len() - 1].to_string(), c.values[i].clone());
    }
    root
}

/// Checks the readings: a known planner, values that its configuration accepts, and the
/// default reading first.
pub(crate) fn check(spec: &ReadingsSpec) -> anyhow::Result<PlannerLabel> {
    let label = PlannerLabel::parse(&spec.planner).map_err(|m| input(format!("readings.planner: {m}")))?;
    let defaults = label.id.default_config();
    for (k, c) in spec.choices.iter().enumerate() {
        let at = format!("readings.choices[{k}] ({})", c.setting);
        if c.values.len() < 2 {
            return Err(input(format!("{at}: give at least two readings")));
        }
        let default = c.setting.split('.').try_fold(&defaults, |v, p| v.get(p));
        if default != Some(&c.values[0]) {
            return Err(input(format!(
                "{at}: the first value must be the default reading, {}",
                default.map_or("(no such setting)".to_string(), Value::to_string)
            )));
        }
        for (i, v) in c.values.iter().enumerate() {
            let one = overlay(
                &ReadingsSpec {
                    planner: spec.planner.clone(),
                    choices: vec![Choice { values: vec![v.clone()], ..c.clone() }],
                },
                &[0],
            );
            Layers::new().with_overlay(label.id, &one, format!("{at}.values[{i}]")).resolve(label)?;
        }
    }
    Ok(label)
}

/// The verdicts of one claim's judgement under every reading.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    pub id: &'static str,
    pub section: &'static str,
    pub who: String,
    pub default: Verdict,
    /// Verdicts in the order of [`combinations`].
    pub verdicts: Vec<Verdict>,
}

/// The readings and the claims' verdicts under each.
#[derive(Debug, Clone)]
pub struct Readings {
    pub spec: ReadingsSpec,
    pub combinations: Vec<Combination>,
    pub rows: Vec<Sensitivity>,
}

/// Runs Mouton's rows under every combination and judges the claims again, with the other
/// planners' rows taken from `base`.
pub fn run(
    file: &StudyFile,
    spec: &ReadingsSpec,
    scenario_dir: &Path,
    base: &[Row],
    options: &executor::Options,
) -> anyhow::Result<Readings> {
    let label = check(spec)?;
    let combos = combinations(spec);
    let default_claims = claims::evaluate(base);
    let dependent: Vec<(usize, usize)> = default_claims
        .iter()
        .enumerate()
        .flat_map(|(c, claim)| {
            claim.judgements.iter().enumerate().filter(|(_, j)| j.uses_mouton).map(move |(j, _)| (c, j))
        })
        .collect();
    let mut rows: Vec<Sensitivity> = dependent
        .iter()
        .map(|&(c, j)| {
            let (claim, judgement) = (&default_claims[c], &default_claims[c].judgements[j]);
            Sensitivity {
                id: claim.id,
                section: claim.section,
                who: judgement.who.clone(),
                default: judgement.verdict,
                verdicts: Vec::new(),
            }
        })
        .collect();
    let others: Vec<Row> = base.iter().filter(|r| r.key.planner != label).cloned().collect();
    let quiet = executor::Options { progress: None, ..options.clone() };
    for combo in &combos {
        let study = Study::plan(file, scenario_dir, Some((label, &overlay(spec, combo))))?;
        let mut all = others.clone();
        all.extend(study.run(&quiet)?);
        let judged = claims::evaluate(&all);
        for (row, &(c, j)) in rows.iter_mut().zip(&dependent) {
            row.verdicts.push(judged[c].judgements[j].verdict);
        }
    }
    Ok(Readings { spec: spec.clone(), combinations: combos, rows })
}

fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl Readings {
    /// The share of readings under which judgement `row` passes, overall and with choice
    /// `choice` at value `value`.
    fn pass_share(&self, row: &Sensitivity, filter: impl Fn(&Combination) -> bool) -> (usize, usize) {
        let mut n = (0, 0);
        for (combo, v) in self.combinations.iter().zip(&row.verdicts) {
            if filter(combo) {
                n.1 += 1;
                n.0 += usize::from(*v == Verdict::Pass);
            }
        }
        n
    }

    /// The choice whose value moves the pass share most, with the share at each value.
    fn decisive(&self, row: &Sensitivity) -> Option<String> {
        let mut best: Option<(f64, String)> = None;
        for (k, c) in self.spec.choices.iter().enumerate() {
            let shares: Vec<f64> = (0..c.values.len())
                .map(|i| {
                    let (p, n) = self.pass_share(row, |combo| combo[k] == i);
                    p as f64 / n.max(1) as f64
                })
                .collect();
            let spread =
                shares.iter().copied().fold(f64::MIN, f64::max) - shares.iter().copied().fold(f64::MAX, f64::min);
            if spread > 0.0 && best.as_ref().is_none_or(|(s, _)| spread > *s) {
                let parts: Vec<String> =
                    c.values.iter().zip(&shares).map(|(v, s)| format!("{} {:.0}%", value_text(v), 100.0 * s)).collect();
                best = Some((spread, format!("`{}`: {}", c.setting, parts.join(", "))));
            }
        }
        best.map(|(_, s)| s)
    }

    /// The readings and the sensitivity table, for `claims.md`.
    #[must_use]
    pub fn render(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "## Mouton's reconstruction, put to the test\n");
        let _ = writeln!(
            out,
            "Mouton's report and code are lost; `newton-mouton` is rebuilt from Wilschut's prose. Where\n\
             the prose allows more than one reading, each is a named option, and the claims that read a\n\
             Mouton row were judged again under all {} combinations of the readings below (the first\n\
             value of each is the default, argued in `crates/newton-mouton/README.md`).\n",
            self.combinations.len()
        );
        let _ = writeln!(out, "| setting | readings (default first) | what the report says |\n|---|---|---|");
        for c in &self.spec.choices {
            let values: Vec<String> = c.values.iter().map(|v| format!("`{}`", value_text(v))).collect();
            let _ = writeln!(out, "| `{}` | {} | {} |", c.setting, values.join(", "), c.prose.replace('|', "\\|"));
        }
        let _ = writeln!(
            out,
            "\n| claim | planner | default reading | passes under | the choice that moves it most |\n|---|---|---|---|---|"
        );
        for row in &self.rows {
            let (p, n) = self.pass_share(row, |_| true);
            let v = if row.default == Verdict::Pass { "PASS" } else { "**FAIL**" };
            let decisive = self.decisive(row).unwrap_or_else(|| "none: the same under every reading".into());
            let _ = writeln!(
                out,
                "| {} `{}` | {} | {v} | {p} of {n} ({:.0}%) | {} |",
                row.section,
                row.id,
                row.who,
                100.0 * p as f64 / n.max(1) as f64,
                decisive
            );
        }
        out
    }

    /// The share of readings under which a claim's judgement passes.
    #[must_use]
    pub fn share(&self, id: &str, who: &str) -> Option<(usize, usize)> {
        let row = self.rows.iter().find(|r| r.id == id && r.who == who)?;
        Some(self.pass_share(row, |_| true))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn spec() -> ReadingsSpec {
        serde_json::from_value(json!({
            "planner": "mouton",
            "choices": [
                {"setting": "barrier", "values": ["inverse", "exponential"], "prose": "3.1"},
                {"setting": "hessian_margin", "values": [0.1, 0.01, 1.0], "prose": "A.2"}
            ]
        }))
        .unwrap()
    }

    #[test]
    fn the_combinations_cover_the_product_with_the_default_first() {
        let s = spec();
        let c = combinations(&s);
        assert_eq!(c.len(), 6);
        assert_eq!(c[0], vec![0, 0]);
        assert_eq!(overlay(&s, &c[5]), json!({"barrier": "exponential", "hessian_margin": 1.0}));
        assert_eq!(check(&s).unwrap(), PlannerLabel::MOUTON);
    }

    #[test]
    fn the_default_must_come_first_and_values_must_be_accepted() {
        let mut s = spec();
        s.choices[1].values.swap(0, 1);
        assert!(format!("{:#}", check(&s).unwrap_err()).contains("first value must be the default reading, 0.1"));
        let mut s = spec();
        s.choices[0].values[1] = json!("quadratic");
        assert!(format!("{:#}", check(&s).unwrap_err()).contains("readings.choices[0] (barrier).values[1]"));
    }
}
