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

/// A run of scenarios of a sweep: files read up front (each listing an index into the sweep's
/// distinct files), or random fields generated from their seed when a cell needs them, so
/// that memory does not grow with the number of fields.
#[derive(Debug, Clone)]
enum Block {
    Files(Vec<u32>),
    Random(RandomFields),
}

/// The distinct scenario files of a sweep, each read, validated and digested once however
/// often it is listed or matched.
#[derive(Debug, Clone, Default)]
struct Files {
    scenarios: Vec<Scenario>,
    /// The digest of each scenario file's bytes ([`bytes_digest`]).
    digests: Vec<u64>,
    /// Where each was read from, as listed and as resolved, to find a file named again.
    known: std::collections::HashMap<std::path::PathBuf, u32>,
}

impl Files {
    /// The index of the file at `path`, read on first sight.
    fn read(&mut self, path: &Path, limits: &Limits) -> anyhow::Result<u32> {
        if let Some(&k) = self.known.get(path) {
            return Ok(k);
        }
        // The same file under another name (`a/../s.json`, a link) is the same scenario.
        let canonical = std::fs::canonicalize(path).ok();
        if let Some(&k) = canonical.as_ref().and_then(|c| self.known.get(c)) {
            self.known.insert(path.to_path_buf(), k);
            return Ok(k);
        }
        let text = io::read_text(path)?;
        let scenario = io::scenario_from_text(&text, path, limits)?;
        let k = u32::try_from(self.scenarios.len()).map_err(|_| input("more than 2^32 distinct scenario files"))?;
        self.digests.push(bytes_digest(text.as_bytes()));
        self.scenarios.push(scenario);
        self.known.insert(path.to_path_buf(), k);
        if let Some(c) = canonical {
            self.known.insert(c, k);
        }
        Ok(k)
    }
}

/// A digest of a scenario file's bytes: FNV-1a's multiply-xor over little-endian words, eight
/// bytes a step (a file listed or matched again is digested once, when first read).
fn bytes_digest(bytes: &[u8]) -> u64 {
    let mut h = FNV_OFFSET ^ bytes.len() as u64;
    let mut words = bytes.chunks_exact(8);
    for w in &mut words {
        h ^= u64::from_le_bytes(w.try_into().expect("eight bytes"));
        h = h.wrapping_mul(FNV_PRIME);
    }
    fnv(&mut h, words.remainder());
    h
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
    pub(crate) digits: Digits,
}

/// The value index on each axis of a cell: held inline for the few axes sweeps have, so that
/// decoding a cell allocates nothing.
#[derive(Debug, Clone)]
pub(crate) enum Digits {
    Inline { len: usize, digits: [usize; Digits::INLINE] },
    Many(Vec<usize>),
}

impl Digits {
    const INLINE: usize = 8;

    fn zeros(len: usize) -> Digits {
        if len <= Digits::INLINE {
            Digits::Inline { len, digits: [0; Digits::INLINE] }
        } else {
            Digits::Many(vec![0; len])
        }
    }
}

impl std::ops::Deref for Digits {
    type Target = [usize];
    fn deref(&self) -> &[usize] {
        match self {
            Digits::Inline { len, digits } => &digits[..*len],
            Digits::Many(v) => v,
        }
    }
}

impl std::ops::DerefMut for Digits {
    fn deref_mut(&mut self) -> &mut [usize] {
        match self {
            Digits::Inline { len, digits } => &mut digits[..*len],
            Digits::Many(v) => v,
        }
    }
}

/// A sweep ready to run.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub name: String,
    files: Files,
    blocks: Vec<Block>,
    scenario_count: u64,
    max_steps: Option<u64>,
    pub(crate) planners: Vec<PlannerLabel>,
    fixed: Settings,
    pub(crate) axes: Vec<Axis>,
    sim: SimConfig,
    pub(crate) digest: u64,
    /// `table[slot][planner][combination]`: slot 0 for generated scenarios, slot `1 + k` for
    /// the `k`-th distinct scenario file (with its own settings). Empty beyond the limit.
    blueprints: Vec<Vec<Vec<Blueprint>>>,
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0100_0000_01b3;

/// FNV-1a, for the sweep's digest.
fn fnv(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= u64::from(*b);
        *hash = hash.wrapping_mul(FNV_PRIME);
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

fn read_blocks(spec: &SweepSpec, base: &Path, limits: &SweepLimits) -> anyhow::Result<(Files, Vec<Block>)> {
    let mut files = Files::default();
    let mut blocks: Vec<Block> = Vec::new();
    for (i, src) in spec.scenarios.iter().enumerate() {
        let at = format!("scenarios[{i}]");
        let listed = match src {
            ScenarioSource::File(p) => vec![files.read(&base.join(p), &limits.scenario)?],
            ScenarioSource::Glob(g) => {
                let paths = io::expand_glob(base, g).map_err(|e| input(format!("{at}: {e:#}")))?;
                paths.iter().map(|p| files.read(p, &limits.scenario)).collect::<Result<_, _>>()?
            }
            ScenarioSource::Random(r) => {
                r.check(&format!("{at}.random")).map_err(input)?;
                r.check_limits(&format!("{at}.random"), &limits.scenario).map_err(input)?;
                if r.count > limits.max_cells {
                    let why = format!("{} fields exceed the cell limit of {}", r.count, limits.max_cells);
                    return Err(input(format!("{at}.random.count: {why}")));
                }
                blocks.push(Block::Random(r.clone()));
                continue;
            }
        };
        // Consecutive file listings make one block, so that finding a cell's scenario does
        // not walk a block per listing.
        match blocks.last_mut() {
            Some(Block::Files(v)) => v.extend(listed),
            _ => blocks.push(Block::Files(listed)),
        }
    }
    Ok((files, blocks))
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
        let (mut files, blocks) = read_blocks(spec, base, limits)?;
        if let Some(m) = spec.max_steps {
            files.scenarios.iter_mut().for_each(|s| s.max_steps = m);
        }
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
            files,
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
        let slots = 1 + self.files.scenarios.len();
        let combos: usize = planner_axes.iter().map(|&i| self.axes[i].values.len()).product();
        if slots * combos * self.planners.len() > BLUEPRINT_TABLE_LIMIT {
            return Ok(());
        }
        let mut table = vec![self.blueprint_row(None, combos)?];
        for s in &self.files.scenarios {
            // A file without settings of its own shares the generated scenarios' blueprints,
            // so that a worker's planners serve its cells too.
            let row = if s.settings.is_empty() { table[0].clone() } else { self.blueprint_row(Some(s), combos)? };
            table.push(row);
        }
        self.blueprints = table;
        Ok(())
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
    fn combination_digits(&self, mut c: usize) -> Digits {
        let mut digits = Digits::zeros(self.axes.len());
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

    /// Every scenario, and every variant the scenario axes make of it, must be valid: each
    /// distinct file once, and the generated fields when scenario axes change them.
    fn check_scenarios(&self, limits: &SweepLimits) -> anyhow::Result<()> {
        let scenario_axes: Vec<&Axis> = self.axes.iter().filter(|a| matches!(a.target, Target::Scenario(_))).collect();
        let variants: u64 = scenario_axes.iter().map(|a| a.values.len() as u64).product();
        let check = |s: &Scenario| -> anyhow::Result<()> {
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
            Ok(())
        };
        self.files.scenarios.iter().try_for_each(check)?;
        // A generated field is valid by construction (`RandomFields::check_limits`); only
        // what the scenario axes make of it needs checking.
        if !scenario_axes.is_empty() {
            for b in &self.blocks {
                if let Block::Random(r) = b {
                    (0..r.count).try_for_each(|k| check(&self.generated(r, k)))?;
                }
            }
        }
        Ok(())
    }

    /// Field `k` of a random block, with the sweep's step limit applied.
    fn generated(&self, r: &RandomFields, k: u64) -> Scenario {
        let mut s = r.generate(k);
        if let Some(m) = self.max_steps {
            s.max_steps = m;
        }
        s
    }

    /// Scenario `index`, with the sweep's step limit applied: borrowed when it is a file's.
    fn scenario(&self, index: u64) -> Cow<'_, Scenario> {
        match self.blocks_at(index) {
            (Block::Files(v), k) => Cow::Borrowed(&self.files.scenarios[v[k as usize] as usize]),
            (Block::Random(r), k) => Cow::Owned(self.generated(r, k)),
        }
    }

    /// The blueprint-table slot of scenario `index`: its file position plus one, or 0.
    fn slot(&self, mut index: u64) -> usize {
        for b in &self.blocks {
            if index < b.len() {
                return match b {
                    Block::Files(v) => 1 + v[index as usize] as usize,
                    Block::Random(_) => 0,
                };
            }
            index -= b.len();
        }
        0
    }

    fn compute_digest(&self) -> u64 {
        let mut h = FNV_OFFSET;
        fnv(&mut h, self.name.as_bytes());
        for b in &self.blocks {
            match b {
                Block::Files(v) => v.iter().for_each(|&k| fnv(&mut h, &self.files.digests[k as usize].to_le_bytes())),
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
        let mut digits = Digits::zeros(self.axes.len());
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
            (Block::Files(v), k) => out.push_str(&self.files.scenarios[v[k as usize] as usize].name),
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
        for (a, d) in self.axes.iter().zip(c.digits.iter()) {
            if matches!(a.target, Target::Scenario(_)) {
                apply_scenario_axis(scenario.to_mut(), a, *d);
            }
        }
        let planner = if self.blueprints.is_empty() {
            let own = Some(&*scenario).filter(|s| !s.settings.is_empty());
            let b = self.resolve_blueprint(own, c.planner, &c.digits);
            Cow::Owned(b.with_context(|| format!("cell {i}: scenario {}", scenario.name))?)
        } else {
            let row = &self.blueprints[self.slot(c.scenario)];
            Cow::Borrowed(&row[c.planner][self.combination(&c.digits)])
        };
        Ok(Job { scenario, planner, sim: self.sim, record: false })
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_named_three_ways_is_read_once() {
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench-scenarios");
        let text = r#"{"name": "x", "planners": ["mouton"], "scenarios": [
            {"file": "ch8_1_one_obstacle.json"}, {"file": "./studies/../ch8_1_one_obstacle.json"},
            {"glob": "ch8_1_one_obstacle*.json"}, {"file": "ch8_1_one_obstacle.json"}]}"#;
        let sweep = Sweep::from_json(text, Path::new("x.json"), &base, &SweepLimits::default()).unwrap();
        // The glob matches `_alt` too: two files, five listings.
        assert_eq!(sweep.files.scenarios.len(), 2);
        assert_eq!(sweep.cells(), 5);
        assert_eq!(sweep.blocks.len(), 1, "consecutive listings make one block");
        let names: Vec<String> = (0..5).map(|i| sweep.scenario(i).name.clone()).collect();
        assert_eq!(names[4], names[0]);
        assert_ne!(names[3], names[0]);
    }
}
