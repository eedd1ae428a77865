//! `compare reproduce`: the report's chapter 7 and 8 experiments on the bundled scenarios,
//! into `table.md`, `table.csv`, `chapter8.md`, `claims.md` and `figures/*.svg`.
//!
//! The experiments are data (`bench-scenarios/studies/chapter8.json`): a scenario, the
//! planners, the variants. [`Study`] lays them out as one job per row, the harness
//! runs them, and [`claims`] judges each claim of the report on the measured rows.

pub mod claims;
pub mod measures;
mod output;
pub mod readings;

use std::borrow::Cow;
use std::path::Path;

use harness::episode::Recording;
use harness::error::input;
use harness::executor::{self, Episode, Job, Jobs};
use harness::registry::{Blueprint, Layers, PlannerId, PlannerLabel};
use serde::Deserialize;
use serde_json::Value;
use world::metrics::Metrics;
use world::{Scenario, SimConfig, Vec2};

pub use measures::Extra;
pub use output::{chapter8_table, claims_markdown, judge, summary, table, write};

use crate::bundled;
use crate::spec::{read_json, settings_of, Extends};

/// The study file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Planners beside the report's, run on every experiment as extra rows (variant `-`,
    /// the scenario's own settings): the claims read only the report's planners.
    #[serde(default)]
    pub others: Vec<String>,
    pub experiments: Vec<ExperimentSpec>,
    /// Readings of the reconstructed Mouton planner to judge the claims under: every
    /// combination of the values of each setting (`readings::Readings`).
    #[serde(default)]
    pub readings: Option<readings::ReadingsSpec>,
}

/// One experiment: a bundled scenario, the planners to compare, the variants.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSpec {
    pub id: String,
    pub title: String,
    /// A bundled scenario's name.
    pub scenario: String,
    #[serde(default = "default_planners")]
    pub planners: Vec<String>,
    #[serde(default = "plain")]
    pub variants: Vec<VariantSpec>,
    /// Observe the whole episode: never complete (tolerance 0), this many steps.
    #[serde(default)]
    pub observe_steps: Option<u64>,
    /// Run on this many seconds past the arrival and judge contacts over the window (the
    /// report watches its chapter 7 runs after arrival). Time, path and smoothness stay
    /// those of the task.
    #[serde(default)]
    pub settle_seconds: Option<f64>,
}

fn default_planners() -> Vec<String> {
    ["mouton", "wilschut/as-printed", "wilschut/corrected"].map(String::from).to_vec()
}

fn plain() -> Vec<VariantSpec> {
    vec![VariantSpec { label: "-".into(), extends: None, settings: crate::spec::no_settings() }]
}

/// Settings on top of the scenario's, keyed `planner.path`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariantSpec {
    pub label: String,
    #[serde(default)]
    pub extends: Option<String>,
    #[serde(default = "crate::spec::no_settings")]
    pub settings: Value,
}

impl Extends for VariantSpec {
    fn name(&self) -> String {
        self.label.clone()
    }
    fn extends(&self) -> Option<&str> {
        self.extends.as_deref()
    }
    fn own_settings(&self) -> &Value {
        &self.settings
    }
}

/// What identifies a row, for the claims.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RowKey {
    pub experiment: String,
    pub scenario: String,
    pub variant: String,
    pub planner: PlannerLabel,
}

impl RowKey {
    /// Whether the row is one of the report's planners (Mouton's, Wilschut's unguided), the
    /// rows the claims are about.
    #[must_use]
    pub fn is_report(&self) -> bool {
        is_report(&self.planner)
    }
}

/// The scenario's own settings for `label` as the first layer, its errors named by `source`
/// (the bundled scenarios are generated, so a bad setting there is the study's).
fn own_layer<'a>(scenario: &'a Scenario, label: PlannerLabel, source: &'a str) -> Layers<'a> {
    match scenario.settings.get(label.id.as_str()) {
        Some(own) => Layers::new().with_overlay(label.id, own, source),
        None => Layers::new(),
    }
}

/// Whether `label` is one of the report's planners as it wrote them: Mouton's or Wilschut's,
/// without any wrapper.
#[must_use]
pub fn is_report(label: &PlannerLabel) -> bool {
    [PlannerId::MOUTON, PlannerId::WILSCHUT].contains(&label.id) && !label.is_wrapped()
}

/// One row of the chapter 8 table.
#[derive(Debug, Clone)]
pub struct Row {
    pub key: RowKey,
    pub title: String,
    pub metrics: Metrics,
    pub extra: Extra,
    pub recording: Recording,
    /// The scenario's step and limits, for claims that speak of steps, `v_max` and `a_max`.
    pub dt: f64,
    pub v_max: f64,
    pub a_max: f64,
}

/// One planned row: its key, its scenario (shared by the experiment's rows) and planner.
#[derive(Debug)]
struct Planned {
    key: RowKey,
    title: String,
    scenario: usize,
    planner: Blueprint,
    sim: SimConfig,
}

/// The experiments laid out as jobs, in table order.
#[derive(Debug)]
pub struct Study {
    scenarios: Vec<Scenario>,
    rows: Vec<Planned>,
    /// The simulator options of each experiment (a settling window or none).
    sims: Vec<SimConfig>,
}

impl Jobs for Study {
    fn count(&self) -> u64 {
        self.rows.len() as u64
    }

    fn job(&self, index: u64) -> anyhow::Result<Job<'_>> {
        let r = &self.rows[index as usize];
        let scenario = Cow::Borrowed(&self.scenarios[r.scenario]);
        Ok(Job { scenario, planner: Cow::Borrowed(&r.planner), sim: r.sim, record: true })
    }
}

impl Study {
    /// Reads the study file and the bundled scenarios it names from `scenario_dir`, and checks
    /// every planner and setting.
    pub fn load(file: &Path, scenario_dir: &Path) -> anyhow::Result<Study> {
        let spec: StudyFile = read_json(file)?;
        Study::plan(&spec, scenario_dir, None).map_err(|e| harness::error::input_in(file, format!("{e:#}")))
    }

    /// Reads the study file, also returning it (for its readings).
    pub fn load_with_spec(file: &Path, scenario_dir: &Path) -> anyhow::Result<(Study, StudyFile)> {
        let spec: StudyFile = read_json(file)?;
        let plan = || -> anyhow::Result<Study> {
            if let Some(r) = &spec.readings {
                readings::check(r)?;
            }
            Study::plan(&spec, scenario_dir, None)
        };
        let study = plan().map_err(|e| harness::error::input_in(file, format!("{e:#}")))?;
        Ok((study, spec))
    }

    /// Lays the study out; `only` keeps just one planner's rows, with `overlay` on its
    /// settings (a reading of the reconstruction).
    pub(crate) fn plan(
        spec: &StudyFile,
        scenario_dir: &Path,
        only: Option<(PlannerLabel, &Value)>,
    ) -> anyhow::Result<Study> {
        let mut study = Study { scenarios: Vec::new(), rows: Vec::new(), sims: Vec::new() };
        let others = spec
            .others
            .iter()
            .enumerate()
            .map(|(k, p)| PlannerLabel::parse(p).map_err(|m| input(format!("others[{k}]: {m}"))))
            .collect::<anyhow::Result<Vec<_>>>()?;
        for (i, e) in spec.experiments.iter().enumerate() {
            let at = format!("experiments[{i}]");
            let mut scenario = bundled::load(scenario_dir, &e.scenario)?;
            if let Some(n) = e.observe_steps {
                scenario.max_steps = n;
                scenario.completion_tolerance = f64::MIN_POSITIVE;
            }
            let settle_steps = match e.settle_seconds {
                Some(t) if !(t.is_finite() && t >= 0.0) => {
                    return Err(input(format!("{at}.settle_seconds: must be a non-negative number, got {t}")))
                }
                Some(t) => (t / scenario.dt).round() as u64,
                None => 0,
            };
            study.sims.push(SimConfig { settle_steps, ..SimConfig::default() });
            study.scenarios.push(scenario);
            let labels = e
                .planners
                .iter()
                .enumerate()
                .map(|(k, p)| PlannerLabel::parse(p).map_err(|m| input(format!("{at}.planners[{k}]: {m}"))))
                .collect::<anyhow::Result<Vec<_>>>()?;
            match only {
                None => {
                    study.plan_experiment(e, &labels, &at, None)?;
                    study.plan_others(e, &others)?;
                }
                Some((label, overlay)) => {
                    let labels: Vec<PlannerLabel> = labels.into_iter().filter(|l| *l == label).collect();
                    study.plan_experiment(e, &labels, &at, Some(overlay))?;
                }
            }
        }
        Ok(study)
    }

    /// The extra rows of the planners beside the report's.
    fn plan_others(&mut self, e: &ExperimentSpec, others: &[PlannerLabel]) -> anyhow::Result<()> {
        let index = self.scenarios.len() - 1;
        for label in others {
            let source = format!("others: {label} on {}", e.scenario);
            let planner = own_layer(&self.scenarios[index], *label, &source).resolve(*label)?;
            let key =
                RowKey { experiment: e.id.clone(), scenario: e.scenario.clone(), variant: "-".into(), planner: *label };
            self.rows.push(Planned { key, title: e.title.clone(), scenario: index, planner, sim: self.sims[index] });
        }
        Ok(())
    }

    fn plan_experiment(
        &mut self,
        e: &ExperimentSpec,
        labels: &[PlannerLabel],
        at: &str,
        overlay: Option<&Value>,
    ) -> anyhow::Result<()> {
        let index = self.scenarios.len() - 1;
        let variants = format!("{at}.variants");
        let settings: Vec<_> =
            (0..e.variants.len()).map(|v| settings_of(&e.variants, v, &variants)).collect::<anyhow::Result<_>>()?;
        for (v, variant) in e.variants.iter().enumerate() {
            for label in labels {
                // A planner that no variant's settings touch runs once, as variant `-`.
                let mut name = variant.label.clone();
                if e.variants.len() > 1 && settings.iter().all(|s| !s.touches(label.id)) {
                    if v > 0 {
                        continue;
                    }
                    name = "-".into();
                }
                let source = format!("{variants}[{v}] ({}) for {label}", variant.label);
                let mut layers = own_layer(&self.scenarios[index], *label, &source).with(&settings[v], &source);
                if let Some(o) = overlay {
                    layers = layers.with_overlay(label.id, o, &source);
                }
                let planner = layers.resolve_together(*label).map_err(input)?;
                let key =
                    RowKey { experiment: e.id.clone(), scenario: e.scenario.clone(), variant: name, planner: *label };
                let sim = self.sims[index];
                self.rows.push(Planned { key, title: e.title.clone(), scenario: index, planner, sim });
            }
        }
        Ok(())
    }

    /// Runs every row (in parallel; the rows come back in table order).
    pub fn run(&self, options: &executor::Options) -> anyhow::Result<Vec<Row>> {
        let mut episodes: Vec<Episode> = Vec::new();
        executor::execute(self, 0..self.count(), options, &mut episodes)?;
        Ok(episodes.into_iter().map(|e| self.row(e)).collect())
    }

    fn row(&self, e: Episode) -> Row {
        let planned = &self.rows[e.index as usize];
        let scenario = &self.scenarios[planned.scenario];
        let recording = e.recording.expect("chapter 8 records every run");
        Row {
            key: planned.key.clone(),
            title: planned.title.clone(),
            metrics: e.metrics,
            extra: measures::extra_of(
                &recording,
                Vec2::from(scenario.robot.position),
                scenario.robot.a_max,
                scenario.robot.params().tau0,
            ),
            recording,
            dt: scenario.dt,
            v_max: scenario.robot.v_max,
            a_max: scenario.robot.a_max,
        }
    }
}

/// The file name of a row's figure (one per experiment, scenario and variant).
#[must_use]
pub fn figure_name(key: &RowKey) -> String {
    let v = if key.variant == "-" {
        String::new()
    } else {
        format!("__{}", key.variant.replace([' ', ','], "_").replace("__", "_"))
    };
    format!("{}_{}{}.svg", key.experiment.replace('.', "_"), key.scenario, v)
}

/// The study file of the report's chapters 7 and 8 in a folder of bundled scenarios.
#[must_use]
pub fn default_file(scenario_dir: &Path) -> std::path::PathBuf {
    scenario_dir.join("studies/chapter8.json")
}

/// Loads and runs the bundled chapter 7 and 8 study.
pub fn run_all(scenario_dir: &Path) -> anyhow::Result<Vec<Row>> {
    Study::load(&default_file(scenario_dir), scenario_dir)?.run(&executor::Options::default())
}

/// Loads and runs the bundled study and judges it under every reading of Mouton's
/// reconstruction it lists.
pub fn run_all_with_readings(scenario_dir: &Path) -> anyhow::Result<(Vec<Row>, Option<readings::Readings>)> {
    let file = default_file(scenario_dir);
    let (study, spec) = Study::load_with_spec(&file, scenario_dir)?;
    let options = executor::Options::default();
    let rows = study.run(&options)?;
    let readings = match &spec.readings {
        Some(r) => Some(readings::run(&spec, r, scenario_dir, &rows, &options)?),
        None => None,
    };
    Ok((rows, readings))
}
