//! A sweep file checked and laid out as cells: every scenario × planner × combination of axis
//! values, numbered in that order (the last axis varies fastest).

use std::borrow::Cow;
use std::path::Path;

use anyhow::Context;
use harness::error::{input, input_in, is_input_error};
use harness::executor::{Job, Jobs};
use harness::io;
use harness::random_fields::RandomFields;
use harness::registry::{Blueprint, Layers, PlannerLabel};
use harness::rng::SplitMix64;
use harness::settings::Settings;
use serde_json::Value;
use world::{Limits, Scenario, SimConfig};

use super::spec::{AxisSpec, ScenarioParameter, ScenarioSource, SweepSpec};

/// Limits that keep a sweep from exhausting the machine.
#[derive(Debug, Clone, Copy)]
pub struct SweepLimits {
    pub scenario: Limits,
    pub max_cells: u64,
}

impl Default for SweepLimits {
    fn default() -> Self {
        SweepLimits { scenario: Limits::default(), max_cells: 20_000_000 }
    }
}

/// Most blueprints a sweep resolves up front (planners × combinations of planner-axis
/// values × (scenario files + 1)); beyond it, each cell resolves its own.
const BLUEPRINT_TABLE_LIMIT: usize = 1 << 16;

/// A value of an axis, with its text for tables.
#[derive(Debug, Clone)]
pub(crate) struct AxisValue {
    pub(crate) value: Value,
    pub(crate) text: String,
}

/// What an axis varies.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Target {
    Scenario(ScenarioParameter),
    Planner,
}

#[derive(Debug, Clone)]
pub(crate) struct Axis {
    pub(crate) key: String,
    pub(crate) target: Target,
    pub(crate) values: Vec<AxisValue>,
}

/// A run of scenarios of a sweep: files read up front, or random fields generated from their
/// seed when a cell needs them, so that memory does not grow with the number of fields.
#[derive(Debug, Clone)]
enum Block {
    Files(Vec<Scenario>),
    Random(RandomFields),
}

impl Block {
    fn len(&self) -> u64 {
        match self {
            Block::Files(v) => v.len() as u64,
            Block::Random(r) => r.count,
        }
    }
}

/// The indices of one cell.
#[derive(Debug, Clone)]
pub(crate) struct Cell {
    pub(crate) scenario: u64,
    pub(crate) planner: usize,
    pub(crate) digits: Vec<usize>,
}

/// A sweep ready to run.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub name: String,
    blocks: Vec<Block>,
    scenario_count: u64,
    max_steps: Option<u64>,
    pub(crate) planners: Vec<PlannerLabel>,
    fixed: Settings,
    pub(crate) axes: Vec<Axis>,
    sim: SimConfig,
    pub(crate) digest: u64,
    /// `table[slot][planner][combination]`: slot 0 for generated scenarios, slot `1 + k` for
    /// the `k`-th file scenario (with its own settings). Empty beyond the limit.
    blueprints: Vec<Vec<Vec<Blueprint>>>,
}

/// FNV-1a, for the sweep's digest.
fn fnv(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= u64::from(*b);
        *hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
}

/// A number as JSON: whole numbers as integers, so that they also fit integer settings.
fn number(x: f64) -> Value {
    if x.fract() == 0.0 && x.abs() < 9e15 {
        Value::from(x as i64)
    } else {
        Value::from(x)
    }
}

/// An axis value's text in tables: numbers as in Rust, names quoted.
fn text(v: &Value) -> String {
    match v {
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), |x| format!("{x}")),
        Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    }
}

impl AxisSpec {
    fn numbers(&self, at: &str) -> anyhow::Result<Vec<Value>> {
        let given = [self.values.is_some(), self.range.is_some(), self.random.is_some()].iter().filter(|x| **x).count();
        if given != 1 {
            return Err(input(format!(
                "{at}: give exactly one of `values`, `range`, `random` for axis `{}`",
                self.key
            )));
        }
        if let Some(v) = &self.values {
            if v.is_empty() {
                return Err(input(format!("{at}.values: axis `{}` has no values", self.key)));
            }
            return Ok(v.clone());
        }
        if let Some(r) = &self.range {
            if !(r.from.is_finite() && r.to.is_finite() && r.step.is_finite() && r.step > 0.0 && r.to >= r.from) {
                return Err(input(format!("{at}.range: need finite from <= to and step > 0 for axis `{}`", self.key)));
            }
            let n = ((r.to - r.from) / r.step + 1e-9).floor() as u64 + 1;
            if n > 1_000_000 {
                return Err(input(format!("{at}.range: {n} values for axis `{}` (at most 1000000)", self.key)));
            }
            // Rounded to 12 decimals, so that 0.07 is shown as 0.07, not 0.07000000000000001.
            return Ok((0..n).map(|k| number(((r.from + k as f64 * r.step) * 1e12).round() / 1e12)).collect());
        }
        let r = self.random.as_ref().expect("counted above");
        if r.count == 0 || !(r.low.is_finite() && r.high.is_finite() && r.high > r.low) {
            return Err(input(format!("{at}.random: need count >= 1 and finite low < high for axis `{}`", self.key)));
        }
        let mut rng = SplitMix64(r.seed);
        Ok((0..r.count).map(|_| Value::from(rng.uniform(r.low, r.high))).collect())
    }

    fn resolve(&self, at: &str) -> anyhow::Result<Axis> {
        let values = self.numbers(at)?;
        let target = match self.key.strip_prefix("scenario.") {
            Some(name) => {
                let p = ScenarioParameter::parse(name)
                    .map_err(|e| input(format!("{at}: scenario parameter `{}`: {e}", self.key)))?;
                if let Some(bad) = values.iter().find(|v| !v.as_f64().is_some_and(f64::is_finite)) {
                    return Err(input(format!("{at}: scenario parameter `{}` takes numbers, got {bad}", self.key)));
                }
                Target::Scenario(p)
            }
            None => Target::Planner,
        };
        let values = values.into_iter().map(|value| AxisValue { text: text(&value), value }).collect();
        Ok(Axis { key: self.key.clone(), target, values })
    }
}

fn read_blocks(spec: &SweepSpec, base: &Path, limits: &SweepLimits) -> anyhow::Result<Vec<Block>> {
    let mut blocks = Vec::new();
    for (i, src) in spec.scenarios.iter().enumerate() {
        let at = format!("scenarios[{i}]");
        blocks.push(match src {
            ScenarioSource::File(p) => Block::Files(vec![io::read_scenario(&base.join(p), &limits.scenario)?]),
            ScenarioSource::Glob(g) => {
                let paths = io::expand_glob(base, g).map_err(|e| input(format!("{at}: {e:#}")))?;
                Block::Files(paths.iter().map(|p| io::read_scenario(p, &limits.scenario)).collect::<Result<_, _>>()?)
            }
            ScenarioSource::Random(r) => {
                r.check(&format!("{at}.random")).map_err(input)?;
                r.check_limits(&format!("{at}.random"), &limits.scenario).map_err(input)?;
                if r.count > limits.max_cells {
                    let why = format!("{} fields exceed the cell limit of {}", r.count, limits.max_cells);
                    return Err(input(format!("{at}.random.count: {why}")));
                }
                Block::Random(r.clone())
            }
        });
    }
    Ok(blocks)
}

impl Sweep {
    /// Reads a sweep file and checks everything it names: every scenario, every setting,
    /// every scenario variant the axes produce, the number of cells.
    pub fn load(path: &Path, limits: &SweepLimits) -> anyhow::Result<Sweep> {
        let text = harness::io::read_text(path)?;
        Sweep::from_json(&text, path, path.parent().unwrap_or(Path::new(".")), limits)
    }

    /// A sweep from the text of a sweep file: `source` names it in messages, and the paths it
    /// holds are relative to `base`.
    pub fn from_json(text: &str, source: &Path, base: &Path, limits: &SweepLimits) -> anyhow::Result<Sweep> {
        let spec: SweepSpec = crate::spec::parse_json(text, source)?;
        Sweep::resolve(&spec, base, limits).map_err(|e| {
            if is_input_error(&e) {
                input_in(source, format!("{e:#}"))
            } else {
                e
            }
        })
    }

    /// Checks and expands a parsed sweep; paths are relative to `base`.
    pub fn resolve(spec: &SweepSpec, base: &Path, limits: &SweepLimits) -> anyhow::Result<Sweep> {
        if spec.name.trim().is_empty() {
            return Err(input("field `name`: must not be empty"));
        }
        let blocks = read_blocks(spec, base, limits)?;
        let scenario_count: u64 = blocks.iter().map(Block::len).sum();
        if scenario_count == 0 {
            return Err(input("field `scenarios`: the sweep names no scenario"));
        }
        if spec.planners.is_empty() {
            return Err(input("field `planners`: the sweep names no planner"));
        }
        let planners = spec
            .planners
            .iter()
            .enumerate()
            .map(|(i, p)| PlannerLabel::parse(p).map_err(|m| input(format!("field `planners[{i}]`: {m}"))))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let axes = spec
            .axes
            .iter()
            .enumerate()
            .map(|(i, a)| a.resolve(&format!("field `axes[{i}]`")))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let fixed = Settings::from_json(&spec.settings).map_err(|e| input(format!("field `settings`: {e}")))?;
        let mut sweep = Sweep {
            name: spec.name.clone(),
            blocks,
            scenario_count,
            max_steps: spec.max_steps,
            planners,
            fixed,
            axes,
            sim: SimConfig { stop_on_collision: spec.stop_on_collision, ..SimConfig::default() },
            digest: 0,
            blueprints: Vec::new(),
        };
        sweep.check_size(limits)?;
        sweep.check_settings()?;
        sweep.check_scenarios(limits)?;
        sweep.digest = sweep.compute_digest();
        Ok(sweep)
    }

    fn check_size(&self, limits: &SweepLimits) -> anyhow::Result<()> {
        let cells = self.cells();
        if cells > limits.max_cells {
            return Err(input(format!(
                "the sweep has {cells} cells, more than the limit of {} (raise it with --max-cells)",
                limits.max_cells
            )));
        }
        if cells == 0 {
            return Err(input("the sweep has no cells"));
        }
        if let Some(m) = self.max_steps {
            if m == 0 || m > limits.scenario.max_steps {
                return Err(input(format!("field `max_steps`: must lie in 1..={}", limits.scenario.max_steps)));
            }
        }
        Ok(())
    }

    /// Every planner setting, fixed or on an axis, must fit every planner it is for; the
    /// blueprints of every combination are resolved here, once, when there are not too many.
    fn check_settings(&mut self) -> anyhow::Result<()> {
        let planner_axes: Vec<usize> =
            self.axes.iter().enumerate().filter(|(_, a)| matches!(a.target, Target::Planner)).map(|(i, _)| i).collect();
        for p in &self.planners {
            Layers::new().with(&self.fixed, "field `settings`").resolve(*p)?;
            for &i in &planner_axes {
                for v in &self.axes[i].values {
                    let mut one = self.fixed.clone();
                    one.set(&self.axes[i].key, v.value.clone());
                    Layers::new().with(one, format!("field `axes[{i}]`")).resolve(*p)?;
                }
            }
        }
        let slots = 1 + self.file_scenarios().count();
        let combos: usize = planner_axes.iter().map(|&i| self.axes[i].values.len()).product();
        if slots * combos * self.planners.len() > BLUEPRINT_TABLE_LIMIT {
            return Ok(());
        }
        let mut table = vec![self.blueprint_row(None, combos)?];
        for s in self.file_scenarios() {
            table.push(self.blueprint_row(Some(s), combos)?);
        }
        self.blueprints = table;
        Ok(())
    }

    fn file_scenarios(&self) -> impl Iterator<Item = &Scenario> {
        self.blocks.iter().filter_map(|b| if let Block::Files(v) = b { Some(v) } else { None }).flatten()
    }

    fn blueprint_row(&self, scenario: Option<&Scenario>, combos: usize) -> anyhow::Result<Vec<Vec<Blueprint>>> {
        (0..self.planners.len())
            .map(|p| {
                (0..combos)
                    .map(|c| {
                        self.resolve_blueprint(scenario, p, &self.combination_digits(c)).map_err(|e| {
                            let name = scenario.map_or("", |s| s.name.as_str());
                            input(format!("scenario {name}: {e:#}"))
                        })
                    })
                    .collect()
            })
            .collect()
    }

    /// The axis digits of planner-axis combination `c` (scenario axes at 0).
    fn combination_digits(&self, mut c: usize) -> Vec<usize> {
        let mut digits = vec![0; self.axes.len()];
        for (d, a) in digits.iter_mut().zip(&self.axes).rev() {
            if matches!(a.target, Target::Planner) {
                *d = c % a.values.len();
                c /= a.values.len();
            }
        }
        digits
    }

    fn combination(&self, digits: &[usize]) -> usize {
        let planner_axes = self.axes.iter().zip(digits).filter(|(a, _)| matches!(a.target, Target::Planner));
        planner_axes.fold(0, |c, (a, d)| c * a.values.len() + d)
    }

    fn resolve_blueprint(&self, scenario: Option<&Scenario>, p: usize, digits: &[usize]) -> anyhow::Result<Blueprint> {
        let label = self.planners[p];
        let mut settings = self.fixed.clone();
        for (a, d) in self.axes.iter().zip(digits) {
            if matches!(a.target, Target::Planner) {
                settings.set(&a.key, a.values[*d].value.clone());
            }
        }
        // The settings were each checked alone when the sweep was read; the scenario's own
        // settings come first, as everywhere.
        let layers = match scenario {
            Some(s) => Layers::new().scenario(s, "")?,
            None => Layers::new(),
        };
        layers.with(settings, "").resolve_together(label).map_err(input)
    }

    /// Every scenario, and every variant the scenario axes make of it, must be valid.
    fn check_scenarios(&self, limits: &SweepLimits) -> anyhow::Result<()> {
        let scenario_axes: Vec<&Axis> = self.axes.iter().filter(|a| matches!(a.target, Target::Scenario(_))).collect();
        let variants: u64 = scenario_axes.iter().map(|a| a.values.len() as u64).product();
        for index in 0..self.scenario_count {
            // A generated field is valid by construction (`RandomFields::check_limits`); only
            // what the scenario axes make of it needs checking.
            let generated = matches!(self.blocks_at(index).0, Block::Random(_));
            if generated && scenario_axes.is_empty() {
                continue;
            }
            let s = self.scenario(index);
            s.validate_with(&limits.scenario).map_err(|e| input(format!("scenario {}: {e}", s.name)))?;
            for k in 0..variants {
                let mut v = s.clone();
                let mut rest = k;
                for a in scenario_axes.iter().rev() {
                    let n = a.values.len() as u64;
                    apply_scenario_axis(&mut v, a, (rest % n) as usize);
                    rest /= n;
                }
                v.validate_with(&limits.scenario)
                    .map_err(|e| input(format!("scenario {} with the sweep's scenario axes: {e}", s.name)))?;
            }
        }
        Ok(())
    }

    /// Scenario `index`, with the sweep's step limit applied.
    fn scenario(&self, mut index: u64) -> Scenario {
        for b in &self.blocks {
            if index < b.len() {
                let mut s = match b {
                    Block::Files(v) => v[index as usize].clone(),
                    Block::Random(r) => r.generate(index),
                };
                if let Some(m) = self.max_steps {
                    s.max_steps = m;
                }
                return s;
            }
            index -= b.len();
        }
        unreachable!("scenario index {index} beyond the sweep")
    }

    /// The blueprint-table slot of scenario `index`: its file position plus one, or 0.
    fn slot(&self, mut index: u64) -> usize {
        let mut files = 0;
        for b in &self.blocks {
            match b {
                Block::Files(v) if index < v.len() as u64 => return 1 + files + index as usize,
                Block::Files(v) => files += v.len(),
                Block::Random(_) if index < b.len() => return 0,
                Block::Random(_) => {}
            }
            index -= b.len();
        }
        0
    }

    fn compute_digest(&self) -> u64 {
        let mut h = 0xcbf2_9ce4_8422_2325;
        fnv(&mut h, self.name.as_bytes());
        for b in &self.blocks {
            match b {
                Block::Files(v) => v.iter().for_each(|s| fnv(&mut h, s.to_json_pretty().as_bytes())),
                Block::Random(r) => fnv(&mut h, serde_json::to_string(r).unwrap_or_default().as_bytes()),
            }
        }
        fnv(&mut h, format!("{:?}", self.max_steps).as_bytes());
        for p in &self.planners {
            fnv(&mut h, p.to_string().as_bytes());
        }
        fnv(&mut h, self.fixed.to_json().to_string().as_bytes());
        for a in &self.axes {
            fnv(&mut h, a.key.as_bytes());
            for v in &a.values {
                fnv(&mut h, v.text.as_bytes());
            }
        }
        fnv(&mut h, &[u8::from(self.sim.stop_on_collision)]);
        h
    }

    /// Number of cells.
    #[must_use]
    pub fn cells(&self) -> u64 {
        let axes: u64 = self.axes.iter().map(|a| a.values.len() as u64).product();
        self.scenario_count.saturating_mul(self.planners.len() as u64).saturating_mul(axes)
    }

    /// The scenario, planner and axis-value indices of cell `i`.
    pub(crate) fn decode(&self, i: u64) -> Cell {
        let mut rest = i;
        let mut digits = vec![0; self.axes.len()];
        for (d, a) in digits.iter_mut().zip(&self.axes).rev() {
            let n = a.values.len() as u64;
            *d = (rest % n) as usize;
            rest /= n;
        }
        let planner = (rest % self.planners.len() as u64) as usize;
        Cell { scenario: rest / self.planners.len() as u64, planner, digits }
    }

    /// Writes the scenario name of cell `c` (as [`RandomFields::generate`] names it).
    pub(crate) fn write_scenario_name(&self, out: &mut String, c: &Cell) {
        use std::fmt::Write as _;
        match self.blocks_at(c.scenario) {
            (Block::Files(v), k) => out.push_str(&v[k as usize].name),
            (Block::Random(r), k) => {
                let _ = write!(out, "{}", RandomFields::name(r.seed, k));
            }
        }
    }

    fn blocks_at(&self, mut index: u64) -> (&Block, u64) {
        for b in &self.blocks {
            if index < b.len() {
                return (b, index);
            }
            index -= b.len();
        }
        unreachable!("scenario index {index} beyond the sweep")
    }

    /// The job of cell `i` (a bad index is bad input).
    pub fn cell_job(&self, i: u64) -> anyhow::Result<Job<'_>> {
        if i >= self.cells() {
            return Err(input(format!(
                "cell {i}: the sweep has {} cells, 0 to {}",
                self.cells(),
                self.cells().saturating_sub(1)
            )));
        }
        let c = self.decode(i);
        let mut scenario = self.scenario(c.scenario);
        for (a, d) in self.axes.iter().zip(&c.digits) {
            apply_scenario_axis(&mut scenario, a, *d);
        }
        let planner = if self.blueprints.is_empty() {
            let own = Some(&scenario).filter(|s| !s.settings.is_empty());
            let b = self.resolve_blueprint(own, c.planner, &c.digits);
            Cow::Owned(b.with_context(|| format!("cell {i}: scenario {}", scenario.name))?)
        } else {
            let row = &self.blueprints[self.slot(c.scenario)];
            Cow::Borrowed(&row[c.planner][self.combination(&c.digits)])
        };
        Ok(Job { scenario: Cow::Owned(scenario), planner, sim: self.sim, record: false })
    }
}

fn apply_scenario_axis(s: &mut Scenario, a: &Axis, digit: usize) {
    if let Target::Scenario(p) = a.target {
        let x = a.values[digit].value.as_f64().expect("checked: scenario axes take numbers");
        p.apply(s, x);
    }
}

/// The cells of one shard of a sweep, as the harness's jobs.
#[derive(Debug, Clone, Copy)]
pub struct ShardJobs<'a> {
    pub sweep: &'a Sweep,
    pub shard: super::Shard,
}

impl Jobs for ShardJobs<'_> {
    fn count(&self) -> u64 {
        self.shard.cells(self.sweep.cells())
    }

    fn job(&self, index: u64) -> anyhow::Result<Job<'_>> {
        self.sweep.cell_job(self.shard.cell(index))
    }
}
