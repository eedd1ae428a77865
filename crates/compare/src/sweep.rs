//! `compare sweep`: parameter sweeps over many scenarios, in parallel, streamed to disk in a
//! deterministic order, resumable after a crash, splittable into shards.
//!
//! A sweep file names scenarios (files, globs, or a seeded random generator of obstacle
//! fields), planners, fixed settings and parameter axes (lists, ranges, seeded random
//! samples). Its cells are every scenario × planner × combination of axis values, numbered in
//! that order (the last axis varies fastest). Whatever the number of threads, the cells are
//! written in that order, one CSV row each, and the summary is accumulated in that order, so
//! the output is the same bytes on 1 thread or 64.
//!
//! Crash safety: rows are appended to `episodes.csv.partial` in batches; after each batch is
//! on disk, `manifest.json` records how many cells and bytes are done. `--resume` truncates the
//! partial file to the manifest, rebuilds the summary from it and carries on. Final files are
//! written to a temporary name and renamed.

use std::collections::HashMap;
use std::fs;
use std::io::{IsTerminal, Seek, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use world::metrics::MetricsWorkspace;
use world::{Limits, ObstacleSpec, Scenario, SettingValue, Settings, SimConfig, Trace, Vec2};

use crate::episode::{self, METRIC_COLUMNS};
use crate::error::{input, input_in};
use crate::io;
use crate::planners::{parse_planner_label, PlannerSpec};
use crate::stats::{Stats, Summary};
use crate::table::{machine_name, Cell, Csv, Exporter, Markdown, Table};

// ---------------------------------------------------------------------------------------
// The sweep file

/// A sweep file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    pub name: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    pub scenarios: Vec<ScenarioSource>,
    /// `mouton`, `wilschut/as-printed`, `wilschut/corrected` (`wilschut` alone: corrected).
    pub planners: Vec<String>,
    /// Settings for every cell, `planner.key` or bare.
    #[serde(default)]
    pub settings: Settings,
    #[serde(default)]
    pub axes: Vec<AxisSpec>,
    /// Overrides every scenario's step limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u64>,
    /// End an episode at the first contact (default true).
    #[serde(default = "yes")]
    pub stop_on_collision: bool,
}

fn yes() -> bool {
    true
}

/// Where scenarios come from.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum ScenarioSource {
    /// A scenario file, relative to the sweep file.
    File(PathBuf),
    /// Every file matching a pattern, relative to the sweep file, in sorted order.
    Glob(String),
    /// Seeded random obstacle fields on the report's set-up.
    Random(RandomFields),
}

/// A seeded family of random obstacle fields: the report's 5 m × 5 m field, robot from
/// (0, 0) to (4, 4), obstacles placed uniformly, none within `clearance` of the start or the
/// target (for moving ones, at their start).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomFields {
    pub count: u64,
    pub seed: u64,
    /// Number of obstacles, inclusive range.
    pub obstacles: [u32; 2],
    /// Radius range, m.
    #[serde(default = "default_radius")]
    pub radius: [f64; 2],
    /// Fraction of obstacles that move.
    #[serde(default)]
    pub moving_fraction: f64,
    /// Speed range of the moving ones, m/s.
    #[serde(default = "default_speed")]
    pub speed: [f64; 2],
    /// Free space kept around the start and the target, m.
    #[serde(default = "default_clearance")]
    pub clearance: f64,
    #[serde(default = "default_random_steps")]
    pub max_steps: u64,
}

fn default_radius() -> [f64; 2] {
    [0.2, 0.6]
}
fn default_speed() -> [f64; 2] {
    [0.5, 2.0]
}
fn default_clearance() -> f64 {
    0.3
}
fn default_random_steps() -> u64 {
    1000
}

/// One parameter axis: a key and its values.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// A planner setting (`wilschut.alpha_v`, `mouton.critical_angle`, or bare), or a
    /// scenario parameter: `scenario.dt`, `scenario.v_max`, `scenario.a_max`,
    /// `scenario.obstacle_offset` (every obstacle moved sideways off the start-target line),
    /// `scenario.obstacle_radius`, `scenario.completion_tolerance`, `scenario.max_steps`.
    pub key: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<SettingValue>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<RangeSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomSpec>,
}

/// `from`, `from + step`, ... up to `to` inclusive.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    pub from: f64,
    pub to: f64,
    pub step: f64,
}

/// `count` values drawn uniformly from `[low, high)` with `seed`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomSpec {
    pub count: u32,
    pub low: f64,
    pub high: f64,
    pub seed: u64,
}

const SCENARIO_KEYS: &[&str] =
    &["dt", "v_max", "a_max", "obstacle_offset", "obstacle_radius", "completion_tolerance", "max_steps"];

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

// ---------------------------------------------------------------------------------------
// Resolution: everything checked before any output is touched

/// A value of an axis, with its text for tables.
#[derive(Debug, Clone)]
struct AxisValue {
    value: SettingValue,
    text: String,
}

#[derive(Debug, Clone)]
struct Axis {
    key: String,
    /// `Some(name)` for a scenario parameter.
    scenario_key: Option<String>,
    values: Vec<AxisValue>,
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

/// A sweep ready to run.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub name: String,
    blocks: Vec<Block>,
    scenario_count: u64,
    max_steps: Option<u64>,
    planners: Vec<PlannerSpec>,
    fixed: Settings,
    axes: Vec<Axis>,
    sim: SimConfig,
    digest: u64,
}

/// SplitMix64 step, the generator of every seeded choice here.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn uniform(state: &mut u64, lo: f64, hi: f64) -> f64 {
    let u = (splitmix(state) >> 11) as f64 / (1u64 << 53) as f64;
    lo + (hi - lo) * u
}

/// FNV-1a, for the sweep's digest.
fn fnv(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= u64::from(*b);
        *hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
}

impl RandomFields {
    fn check(&self, at: &str) -> anyhow::Result<()> {
        let bad = |f: &str, why: &str| input(format!("{at}.{f}: {why}"));
        if self.count == 0 {
            return Err(bad("count", "must be at least 1"));
        }
        if self.obstacles[0] > self.obstacles[1] {
            return Err(bad("obstacles", "the range is empty (min above max)"));
        }
        if !(self.radius[0] > 0.0 && self.radius[0] <= self.radius[1] && self.radius[1].is_finite()) {
            return Err(bad("radius", "must be a positive range [min, max]"));
        }
        if !(0.0..=1.0).contains(&self.moving_fraction) {
            return Err(bad("moving_fraction", "must lie in [0, 1]"));
        }
        if !(self.speed[0] >= 0.0 && self.speed[0] <= self.speed[1] && self.speed[1].is_finite()) {
            return Err(bad("speed", "must be a range [min, max] of speeds >= 0"));
        }
        if !(self.clearance >= 0.0 && self.clearance.is_finite()) {
            return Err(bad("clearance", "must be zero or positive"));
        }
        Ok(())
    }

    /// The `i`-th field of the family.
    #[must_use]
    pub fn generate(&self, i: u64) -> Scenario {
        let mut state = self.seed ^ i.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut s = Scenario::report(&format!("random-{}-{i:05}", self.seed), vec![]);
        s.max_steps = self.max_steps;
        s.source = format!("random obstacle field {i} of seed {}", self.seed);
        let span = u64::from(self.obstacles[1] - self.obstacles[0]) + 1;
        let n = self.obstacles[0] + (splitmix(&mut state) % span) as u32;
        let start = Vec2::from(s.robot.position);
        let target = Vec2::from(s.target.position);
        for _ in 0..n {
            // Rejection sampling, a bounded number of tries per obstacle.
            for _ in 0..100 {
                let r = uniform(&mut state, self.radius[0], self.radius[1]);
                let c = Vec2::new(uniform(&mut state, 0.0, 5.0), uniform(&mut state, 0.0, 5.0));
                let moving = uniform(&mut state, 0.0, 1.0) < self.moving_fraction;
                let (speed, angle) = (
                    uniform(&mut state, self.speed[0], self.speed[1]),
                    uniform(&mut state, 0.0, std::f64::consts::TAU),
                );
                if (c - start).norm() < r + self.clearance || (c - target).norm() < r + self.clearance {
                    continue;
                }
                let v = if moving { [speed * angle.cos(), speed * angle.sin()] } else { [0.0, 0.0] };
                s.obstacles.push(ObstacleSpec::moving(c.x, c.y, v[0], v[1], r));
                break;
            }
        }
        s
    }
}

impl AxisSpec {
    fn resolve(&self, at: &str) -> anyhow::Result<Axis> {
        let given = [self.values.is_some(), self.range.is_some(), self.random.is_some()].iter().filter(|x| **x).count();
        if given != 1 {
            return Err(input(format!(
                "{at}: give exactly one of `values`, `range`, `random` for axis `{}`",
                self.key
            )));
        }
        let numbers: Vec<SettingValue> = if let Some(v) = &self.values {
            if v.is_empty() {
                return Err(input(format!("{at}.values: axis `{}` has no values", self.key)));
            }
            v.clone()
        } else if let Some(r) = &self.range {
            if !(r.from.is_finite() && r.to.is_finite() && r.step.is_finite() && r.step > 0.0 && r.to >= r.from) {
                return Err(input(format!("{at}.range: need finite from <= to and step > 0 for axis `{}`", self.key)));
            }
            let n = ((r.to - r.from) / r.step + 1e-9).floor() as u64 + 1;
            if n > 1_000_000 {
                return Err(input(format!("{at}.range: {n} values for axis `{}` (at most 1000000)", self.key)));
            }
            // Rounded to 12 decimals, so that 0.07 is shown as 0.07, not 0.07000000000000001.
            (0..n).map(|k| SettingValue::Number(((r.from + k as f64 * r.step) * 1e12).round() / 1e12)).collect()
        } else {
            let r = self.random.as_ref().expect("counted above");
            if r.count == 0 || !(r.low.is_finite() && r.high.is_finite() && r.high > r.low) {
                return Err(input(format!(
                    "{at}.random: need count >= 1 and finite low < high for axis `{}`",
                    self.key
                )));
            }
            let mut state = r.seed;
            (0..r.count).map(|_| SettingValue::Number(uniform(&mut state, r.low, r.high))).collect()
        };
        let scenario_key = self.key.strip_prefix("scenario.").map(str::to_string);
        if let Some(k) = &scenario_key {
            if !SCENARIO_KEYS.contains(&k.as_str()) {
                return Err(input(format!(
                    "{at}: unknown scenario parameter `{}` (known: {})",
                    self.key,
                    SCENARIO_KEYS.join(", ")
                )));
            }
            if let Some(bad) = numbers.iter().find(|v| !matches!(v, SettingValue::Number(x) if x.is_finite())) {
                return Err(input(format!("{at}: scenario parameter `{}` takes numbers, got {bad}", self.key)));
            }
        }
        let values = numbers.into_iter().map(|value| AxisValue { text: value.to_string(), value }).collect();
        Ok(Axis { key: self.key.clone(), scenario_key, values })
    }
}

/// Applies a scenario parameter.
fn apply_scenario_parameter(s: &mut Scenario, key: &str, x: f64) {
    match key {
        "dt" => s.dt = x,
        "v_max" => s.robot.v_max = x,
        "a_max" => {
            s.robot.a_max = x;
            s.robot.tau0 = Some(s.robot.mass * x);
        }
        "obstacle_offset" => {
            let start = Vec2::from(s.robot.position);
            let dir = (Vec2::from(s.target.position) - start).try_normalize(0.0).unwrap_or_else(|| Vec2::new(1.0, 0.0));
            // To the right of the direction of travel, for positive offsets.
            let side = Vec2::new(dir.y, -dir.x);
            for o in &mut s.obstacles {
                o.centre = [o.centre[0] + x * side.x, o.centre[1] + x * side.y];
            }
        }
        "obstacle_radius" => s.obstacles.iter_mut().for_each(|o| o.radius = x),
        "completion_tolerance" => s.completion_tolerance = x,
        "max_steps" => s.max_steps = x.max(0.0) as u64,
        _ => unreachable!("checked in resolve"),
    }
}

impl Sweep {
    /// Reads a sweep file and checks everything it names: every scenario, every setting,
    /// every scenario variant the axes produce, the number of cells.
    pub fn load(path: &Path, limits: &SweepLimits) -> anyhow::Result<Sweep> {
        let text = io::read_text(path)?;
        if text.trim().is_empty() {
            return Err(input_in(path, "the file is empty"));
        }
        let mut de = serde_json::Deserializer::from_str(&text);
        let spec: SweepSpec = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let at = e.path().to_string();
            let inner = e.into_inner();
            if inner.is_syntax() || inner.is_eof() {
                input_in(path, format!("not valid JSON: {inner}"))
            } else {
                input_in(path, format!("field `{at}`: {inner}"))
            }
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Sweep::resolve(&spec, base, limits).map_err(|e| {
            if crate::error::is_input_error(&e) {
                input_in(path, format!("{e:#}"))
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
        let mut blocks: Vec<Block> = Vec::new();
        for (i, src) in spec.scenarios.iter().enumerate() {
            let at = format!("scenarios[{i}]");
            match src {
                ScenarioSource::File(p) => {
                    blocks.push(Block::Files(vec![io::read_scenario(&base.join(p), &limits.scenario)?]))
                }
                ScenarioSource::Glob(g) => {
                    let mut v = Vec::new();
                    for p in io::expand_glob(base, g).map_err(|e| input(format!("{at}: {e:#}")))? {
                        v.push(io::read_scenario(&p, &limits.scenario)?);
                    }
                    blocks.push(Block::Files(v));
                }
                ScenarioSource::Random(r) => {
                    r.check(&format!("{at}.random"))?;
                    if r.count > limits.max_cells {
                        return Err(input(format!(
                            "{at}.random.count: {} fields exceed the cell limit of {}",
                            r.count, limits.max_cells
                        )));
                    }
                    blocks.push(Block::Random(r.clone()));
                }
            }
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
            .map(|(i, p)| {
                parse_planner_label(p).ok_or_else(|| {
                    input(format!("field `planners[{i}]`: unknown planner {p:?} (mouton, wilschut/as-printed, wilschut/corrected)"))
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let axes = spec
            .axes
            .iter()
            .enumerate()
            .map(|(i, a)| a.resolve(&format!("field `axes[{i}]`")))
            .collect::<anyhow::Result<Vec<_>>>()?;

        // Every planner setting, fixed or on an axis, must be known to the planners it is for.
        for p in &planners {
            p.check_settings(&spec.settings).map_err(|e| input(format!("field `settings`: {e}")))?;
            for (i, a) in axes.iter().enumerate().filter(|(_, a)| a.scenario_key.is_none()) {
                for v in &a.values {
                    let one: Settings = [(a.key.clone(), v.value.clone())].into_iter().collect();
                    p.check_settings(&one).map_err(|e| input(format!("field `axes[{i}]`: {e}")))?;
                }
            }
        }

        let mut cells: u64 = scenario_count.saturating_mul(planners.len() as u64);
        for a in &axes {
            cells = cells.saturating_mul(a.values.len() as u64);
        }
        if cells > limits.max_cells {
            return Err(input(format!(
                "the sweep has {cells} cells, more than the limit of {} (raise it with --max-cells)",
                limits.max_cells
            )));
        }
        if cells == 0 {
            return Err(input("the sweep has no cells"));
        }
        if let Some(m) = spec.max_steps {
            if m == 0 || m > limits.scenario.max_steps {
                return Err(input(format!("field `max_steps`: must lie in 1..={}", limits.scenario.max_steps)));
            }
        }

        let sweep = Sweep {
            name: spec.name.clone(),
            blocks,
            scenario_count,
            max_steps: spec.max_steps,
            planners,
            fixed: spec.settings.clone(),
            axes,
            sim: SimConfig { stop_on_collision: spec.stop_on_collision, ..SimConfig::default() },
            digest: 0,
        };
        // Every scenario, and every variant the scenario axes make of it, must be valid.
        let scenario_axes: Vec<&Axis> = sweep.axes.iter().filter(|a| a.scenario_key.is_some()).collect();
        let variants: u64 = scenario_axes.iter().map(|a| a.values.len() as u64).product();
        for index in 0..sweep.scenario_count {
            let s = sweep.scenario(index);
            s.validate_with(&limits.scenario).map_err(|e| input(format!("scenario {}: {e}", s.name)))?;
            for k in 0..variants {
                let mut v = s.clone();
                let mut rest = k;
                for a in scenario_axes.iter().rev() {
                    let n = a.values.len() as u64;
                    let SettingValue::Number(x) = a.values[(rest % n) as usize].value else {
                        unreachable!("numbers only")
                    };
                    apply_scenario_parameter(&mut v, a.scenario_key.as_deref().expect("scenario axis"), x);
                    rest /= n;
                }
                v.validate_with(&limits.scenario)
                    .map_err(|e| input(format!("scenario {} with the sweep's scenario axes: {e}", s.name)))?;
            }
        }
        let mut sweep = sweep;
        sweep.digest = sweep.compute_digest();
        Ok(sweep)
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
            fnv(&mut h, p.label().as_bytes());
        }
        fnv(&mut h, serde_json::to_string(&self.fixed).unwrap_or_default().as_bytes());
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
        let mut n = self.scenario_count * self.planners.len() as u64;
        for a in &self.axes {
            n *= a.values.len() as u64;
        }
        n
    }

    /// The scenario, planner and axis-value indices of cell `i`.
    fn decode(&self, i: u64) -> (usize, usize, Vec<usize>) {
        let mut rest = i;
        let mut digits = vec![0; self.axes.len()];
        for (d, a) in digits.iter_mut().zip(&self.axes).rev() {
            let n = a.values.len() as u64;
            *d = (rest % n) as usize;
            rest /= n;
        }
        let p = (rest % self.planners.len() as u64) as usize;
        let s = (rest / self.planners.len() as u64) as usize;
        (s, p, digits)
    }

    /// The CSV header of `episodes.csv`.
    fn header(&self) -> String {
        let mut cols: Vec<String> = vec!["cell".into(), "scenario".into(), "planner".into(), "profile".into()];
        cols.extend(self.axes.iter().map(|a| a.key.clone()));
        cols.extend(METRIC_COLUMNS.iter().map(|c| machine_name(c)));
        let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
        w.write_record(&cols).expect("memory");
        String::from_utf8(w.into_inner().expect("memory")).expect("UTF-8")
    }

    /// Runs cell `i`, giving its CSV fields.
    fn run_cell(&self, i: u64, trace: &mut Trace, ws: &mut MetricsWorkspace) -> anyhow::Result<csv::StringRecord> {
        let (s, p, digits) = self.decode(i);
        let spec = self.planners[p];
        let mut scenario = self.scenario(s as u64);
        let mut settings = self.fixed.clone();
        for (a, d) in self.axes.iter().zip(&digits) {
            let v = &a.values[*d];
            match (&a.scenario_key, &v.value) {
                (Some(k), SettingValue::Number(x)) => apply_scenario_parameter(&mut scenario, k, *x),
                (Some(_), _) => unreachable!("numbers only"),
                (None, value) => {
                    settings.insert(a.key.clone(), value.clone());
                }
            }
        }
        let mut planner =
            spec.build(&scenario, &settings).with_context(|| format!("cell {i}: scenario {}", scenario.name))?;
        let (_, m) = episode::run_episode(&scenario, &mut planner, self.sim, trace, ws);
        let mut record: Vec<String> =
            vec![i.to_string(), scenario.name.clone(), spec.planner_name().into(), spec.profile_name().into()];
        record.extend(self.axes.iter().zip(&digits).map(|(a, d)| a.values[*d].text.clone()));
        record.extend(episode::metric_cells(&m).iter().map(Cell::raw));
        Ok(csv::StringRecord::from(record))
    }
}

// ---------------------------------------------------------------------------------------
// The summary: per group (planner, profile, axis values), accumulated in cell order from the
// CSV rows themselves, so that a resumed or merged sweep summarises exactly the same numbers.

/// The metrics summarised, by their `episodes.csv` column.
const SUMMARISED: &[&str] = &[
    "completion_time_s",
    "path_length_m",
    "average_speed_m_s",
    "min_clearance_m",
    "ldlj",
    "sparc",
    "speed_peaks",
    "acceleration_reversals",
];

#[derive(Debug, Clone)]
struct Group {
    key: Vec<String>,
    episodes: u64,
    reached: u64,
    collided: u64,
    timed_out: u64,
    metrics: Vec<Summary>,
}

/// The summary of a sweep, built row by row.
#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    key_columns: Vec<String>,
    key_index: Vec<usize>,
    outcome: usize,
    metric_index: Vec<usize>,
    groups: Vec<Group>,
    lookup: HashMap<Vec<String>, usize>,
}

impl SummaryBuilder {
    /// For a sweep whose rows have `header`.
    pub fn new(header: &csv::StringRecord, axis_count: usize) -> anyhow::Result<Self> {
        let find = |name: &str| {
            header.iter().position(|h| h == name).with_context(|| format!("episodes.csv has no column {name}"))
        };
        let mut key_columns = vec!["planner".to_string(), "profile".to_string()];
        key_columns.extend(header.iter().skip(4).take(axis_count).map(str::to_string));
        let key_index = key_columns.iter().map(|c| find(c)).collect::<anyhow::Result<Vec<_>>>()?;
        let metric_index = SUMMARISED.iter().map(|c| find(c)).collect::<anyhow::Result<Vec<_>>>()?;
        Ok(SummaryBuilder {
            key_columns,
            key_index,
            outcome: find("outcome")?,
            metric_index,
            groups: Vec::new(),
            lookup: HashMap::new(),
        })
    }

    pub fn push(&mut self, row: &csv::StringRecord) -> anyhow::Result<()> {
        let key: Vec<String> = self.key_index.iter().map(|&i| row.get(i).unwrap_or("").to_string()).collect();
        let g = match self.lookup.get(&key) {
            Some(&g) => g,
            None => {
                let seed = self.groups.len() as u64;
                self.groups.push(Group {
                    key: key.clone(),
                    episodes: 0,
                    reached: 0,
                    collided: 0,
                    timed_out: 0,
                    metrics: (0..SUMMARISED.len()).map(|m| Summary::new(seed * 64 + m as u64)).collect(),
                });
                self.lookup.insert(key, self.groups.len() - 1);
                self.groups.len() - 1
            }
        };
        let g = &mut self.groups[g];
        g.episodes += 1;
        match row.get(self.outcome) {
            Some("reached") => g.reached += 1,
            Some("collided") => g.collided += 1,
            _ => g.timed_out += 1,
        }
        for (s, &i) in g.metrics.iter_mut().zip(&self.metric_index) {
            let field = row.get(i).unwrap_or("");
            if !field.is_empty() {
                s.push(field.parse::<f64>().with_context(|| format!("episodes.csv: not a number: {field:?}"))?);
            }
        }
        Ok(())
    }

    /// The full summary (every statistic), for `summary.csv`.
    #[must_use]
    pub fn table(&self) -> Table {
        let mut cols: Vec<String> = self.key_columns.clone();
        cols.extend(["episodes", "success rate", "collision rate", "timeout rate"].map(String::from));
        for m in SUMMARISED {
            for s in ["n", "mean", "median", "ci95 low", "ci95 high"] {
                cols.push(format!("{m} {s}"));
            }
        }
        let col_refs: Vec<&str> = cols.iter().map(String::as_str).collect();
        let mut t = Table::new("Sweep summary", &col_refs);
        for g in &self.groups {
            let mut row: Vec<Cell> = g.key.iter().map(|k| Cell::text(k.clone())).collect();
            row.push(Cell::Int(g.episodes));
            let rate = |k: u64| Cell::real(k as f64 / g.episodes as f64, 4);
            row.extend([rate(g.reached), rate(g.collided), rate(g.timed_out)]);
            for s in &g.metrics {
                match s.stats() {
                    Some(Stats { n, mean, median, ci_low, ci_high }) => {
                        row.extend([
                            Cell::Int(n),
                            Cell::real(mean, 4),
                            Cell::real(median, 4),
                            Cell::real(ci_low, 4),
                            Cell::real(ci_high, 4),
                        ]);
                    }
                    None => row.extend([Cell::Int(0), Cell::Empty, Cell::Empty, Cell::Empty, Cell::Empty]),
                }
            }
            t.push(row);
        }
        t
    }

    /// The readable summary, for `summary.md`.
    #[must_use]
    pub fn readable(&self, title: &str) -> Table {
        let mut cols: Vec<String> = self.key_columns.clone();
        cols.extend(
            [
                "episodes",
                "reached %",
                "collided %",
                "timed out %",
                "completion time s: mean [95% CI]",
                "median",
                "path length m: mean",
                "average speed m/s: mean",
                "min clearance m: median",
                "SPARC: mean",
                "reversals: mean",
            ]
            .map(String::from),
        );
        let col_refs: Vec<&str> = cols.iter().map(String::as_str).collect();
        let mut t = Table::new(title, &col_refs);
        for g in &self.groups {
            let mut row: Vec<Cell> = g.key.iter().map(|k| Cell::text(k.clone())).collect();
            row.push(Cell::Int(g.episodes));
            let pct = |k: u64| Cell::real(100.0 * k as f64 / g.episodes as f64, 1);
            row.extend([pct(g.reached), pct(g.collided), pct(g.timed_out)]);
            let st = |k: usize| g.metrics[k].stats();
            row.push(match st(0) {
                Some(s) => Cell::text(format!("{:.3} [{:.3}, {:.3}]", s.mean, s.ci_low, s.ci_high)),
                None => Cell::Empty,
            });
            row.push(Cell::opt(st(0).map(|s| s.median), 3));
            row.push(Cell::opt(st(1).map(|s| s.mean), 3));
            row.push(Cell::opt(st(2).map(|s| s.mean), 3));
            row.push(Cell::opt(st(3).map(|s| s.median), 3));
            row.push(Cell::opt(st(5).map(|s| s.mean), 3));
            row.push(Cell::opt(st(7).map(|s| s.mean), 2));
            t.push(row);
        }
        t
    }
}

// ---------------------------------------------------------------------------------------
// Running, with shards and resume

/// Which part of the cells a run does: cells `i` with `i % count == index - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Reads `K/N`.
    pub fn parse(text: &str) -> anyhow::Result<Shard> {
        let (k, n) = text.split_once('/').ok_or_else(|| input(format!("--shard {text:?}: expected K/N")))?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| input(format!("--shard {text:?}: K is not a number")))?,
            n.trim().parse().map_err(|_| input(format!("--shard {text:?}: N is not a number")))?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(input(format!("--shard {text:?}: need 1 <= K <= N")));
        }
        Ok(Shard { index: k, count: n })
    }

    fn cells(&self, total: u64) -> u64 {
        if total >= self.index {
            (total - self.index) / self.count + 1
        } else {
            0
        }
    }

    fn cell(&self, j: u64) -> u64 {
        self.index - 1 + j * self.count
    }
}

/// Progress of a sweep on disk.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format: u32,
    pub sweep: String,
    /// Digest of the sweep's definition (scenarios, planners, settings, axes).
    pub digest: String,
    pub shard: Shard,
    /// Cells in this shard.
    pub cells: u64,
    /// Cells finished, in order, and the bytes of `episodes.csv.partial` they occupy.
    pub done: u64,
    pub bytes: u64,
    pub complete: bool,
}

impl Manifest {
    fn write(&self, dir: &Path) -> anyhow::Result<()> {
        let mut text = serde_json::to_string_pretty(self).expect("serialises");
        text.push('\n');
        io::write_atomic(&dir.join("manifest.json"), text.as_bytes())
    }

    /// Reads `dir/manifest.json`, if there is one.
    pub fn read(dir: &Path) -> anyhow::Result<Option<Manifest>> {
        let path = dir.join("manifest.json");
        match fs::read_to_string(&path) {
            Ok(text) => {
                serde_json::from_str(&text).map(Some).map_err(|e| input_in(&path, format!("not a sweep manifest: {e}")))
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(input_in(&path, format!("cannot read: {e}"))),
        }
    }
}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: PathBuf,
    pub shard: Shard,
    pub threads: Option<usize>,
    pub resume: bool,
    /// Cells per batch written and recorded in the manifest.
    pub batch: u64,
    pub progress: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            out: PathBuf::from("results/sweeps"),
            shard: Shard::ALL,
            threads: None,
            resume: false,
            batch: 2048,
            progress: true,
        }
    }
}

/// What a finished sweep wrote.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub cells: u64,
    pub resumed_from: u64,
    pub summary: String,
}

const PARTIAL: &str = "episodes.csv.partial";

/// Rebuilds the summary from the first `bytes` of a partial file (the cells already done).
fn replay(path: &Path, bytes: u64, axis_count: usize) -> anyhow::Result<(SummaryBuilder, u64)> {
    let f = fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .with_context(|| format!("{}: cannot open", path.display()))?;
    let len = f.metadata()?.len();
    if len < bytes {
        anyhow::bail!(
            "{}: shorter ({len} bytes) than its manifest says ({bytes}); start afresh without --resume",
            path.display()
        );
    }
    // Whatever was written after the last manifest update is discarded and redone.
    f.set_len(bytes)?;
    f.sync_all()?;
    let mut rdr = csv::ReaderBuilder::new().from_reader(std::io::BufReader::new(f));
    let header = rdr.headers()?.clone();
    let mut summary = SummaryBuilder::new(&header, axis_count)?;
    let mut rows = 0;
    for r in rdr.records() {
        summary.push(&r?)?;
        rows += 1;
    }
    Ok((summary, rows))
}

/// Runs (or resumes) a sweep into `opts.out`.
pub fn run(sweep: &Sweep, opts: &RunOptions) -> anyhow::Result<Outcome> {
    io::prepare_output_dir(&opts.out)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    let total = opts.shard.cells(sweep.cells());
    let digest = format!("{:016x}", sweep.digest);
    let partial_path = opts.out.join(PARTIAL);
    let header = sweep.header();
    let header_record = csv::ReaderBuilder::new().from_reader(header.as_bytes()).headers()?.clone();

    let mut manifest = Manifest {
        format: 1,
        sweep: sweep.name.clone(),
        digest: digest.clone(),
        shard: opts.shard,
        cells: total,
        done: 0,
        bytes: 0,
        complete: false,
    };
    let mut summary = SummaryBuilder::new(&header_record, sweep.axes.len())?;
    let previous = if opts.resume { Manifest::read(&opts.out)? } else { None };
    match previous {
        Some(m) if m.complete && m.digest == digest && m.shard == opts.shard => {
            // Nothing left to do: the outputs are already there.
            let summary_text = fs::read_to_string(opts.out.join("summary.md")).unwrap_or_default();
            return Ok(Outcome { cells: m.cells, resumed_from: m.cells, summary: summary_text });
        }
        Some(m) if m.digest != digest || m.shard != opts.shard => {
            return Err(input_in(
                &opts.out,
                format!(
                    "holds a different sweep or shard (manifest {} {}/{}); remove it or run without --resume",
                    m.sweep, m.shard.index, m.shard.count
                ),
            ));
        }
        Some(m) => {
            let (replayed, rows) = replay(&partial_path, m.bytes, sweep.axes.len())?;
            if rows != m.done {
                anyhow::bail!(
                    "{}: holds {rows} rows, its manifest {}; start afresh without --resume",
                    partial_path.display(),
                    m.done
                );
            }
            summary = replayed;
            manifest = m;
        }
        None => {
            let mut f = fs::File::create(&partial_path)
                .with_context(|| format!("{}: cannot create", partial_path.display()))?;
            f.write_all(header.as_bytes())?;
            f.sync_all()?;
            manifest.bytes = header.len() as u64;
            manifest.write(&opts.out)?;
        }
    }
    let resumed_from = manifest.done;

    let bar = (opts.progress && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(total);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} episodes  {per_sec}  {elapsed} elapsed, {eta} left",
            )
            .expect("valid template"),
        );
        b.set_position(manifest.done);
        b
    });

    let mut file = fs::OpenOptions::new()
        .append(true)
        .open(&partial_path)
        .with_context(|| format!("{}: cannot open", partial_path.display()))?;
    // A batch is computed while the one before it is written, so that the cores are not
    // idle while rows are formatted and flushed.
    let start = manifest.done;
    let compute = |from: u64, to: u64| -> Vec<anyhow::Result<csv::StringRecord>> {
        (from..to)
            .into_par_iter()
            .map_init(
                || (Trace::new(), MetricsWorkspace::new()),
                |(trace, ws), j| sweep.run_cell(opts.shard.cell(j), trace, ws),
            )
            .collect()
    };
    let mut write = |rows: Vec<anyhow::Result<csv::StringRecord>>, end: u64| -> anyhow::Result<()> {
        // The summary reads the same fields that go to disk, as a resumed run reads them back.
        let mut writer = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
        for r in rows {
            let record = r?;
            summary.push(&record)?;
            writer.write_record(&record)?;
        }
        let chunk = writer.into_inner().map_err(|e| anyhow::anyhow!("buffering rows: {e}"))?;
        file.write_all(&chunk)?;
        file.sync_data()?;
        manifest.done = end;
        manifest.bytes += chunk.len() as u64;
        manifest.write(&opts.out)?;
        if let Some(b) = &bar {
            b.set_position(end);
        }
        Ok(())
    };
    let batch = opts.batch.max(1);
    let mut pending: Option<(Vec<anyhow::Result<csv::StringRecord>>, u64)> = None;
    let mut next = start;
    while next < total || pending.is_some() {
        let end = (next + batch).min(total);
        let (rows, written) = pool.install(|| {
            rayon::join(
                || if next < end { compute(next, end) } else { Vec::new() },
                || pending.take().map_or(Ok(()), |(rows, at)| write(rows, at)),
            )
        });
        written?;
        if next < end {
            pending = Some((rows, end));
        }
        next = end;
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    drop(file);
    finish(&opts.out, &partial_path, &summary, &sweep.name, &mut manifest)?;
    let summary_text = fs::read_to_string(opts.out.join("summary.md"))?;
    Ok(Outcome { cells: total, resumed_from, summary: summary_text })
}

/// Writes the summaries, moves the episodes into place and marks the manifest complete.
fn finish(
    out: &Path,
    partial: &Path,
    summary: &SummaryBuilder,
    name: &str,
    manifest: &mut Manifest,
) -> anyhow::Result<()> {
    let readable = Markdown { heading: 1 }.render(&summary.readable(&format!("Sweep `{name}`")));
    io::write_atomic(&out.join("summary.md"), readable.as_bytes())?;
    io::write_atomic(&out.join("summary.csv"), Csv.render(&summary.table()).as_bytes())?;
    let f = fs::File::open(partial)?;
    f.sync_all()?;
    fs::rename(partial, out.join("episodes.csv")).with_context(|| format!("{}: cannot rename", partial.display()))?;
    manifest.complete = true;
    manifest.write(out)
}

/// Joins the outputs of the shards `1/N .. N/N` of one sweep into `out`: the same bytes as one
/// unsharded run.
pub fn merge(out: &Path, shard_dirs: &[PathBuf]) -> anyhow::Result<u64> {
    if shard_dirs.is_empty() {
        return Err(input("merge: name the shard folders"));
    }
    let mut manifests = Vec::new();
    for d in shard_dirs {
        let m = Manifest::read(d)?.ok_or_else(|| input_in(d, "no manifest.json: not a sweep output"))?;
        if !m.complete {
            return Err(input_in(
                d,
                format!("shard {}/{} is not finished ({} of {} cells)", m.shard.index, m.shard.count, m.done, m.cells),
            ));
        }
        manifests.push(m);
    }
    let n = manifests[0].shard.count;
    if manifests.iter().any(|m| m.digest != manifests[0].digest || m.shard.count != n) {
        return Err(input("merge: the folders hold different sweeps or shard counts"));
    }
    let mut seen: Vec<u64> = manifests.iter().map(|m| m.shard.index).collect();
    seen.sort_unstable();
    if seen != (1..=n).collect::<Vec<_>>() {
        return Err(input(format!("merge: need each of the shards 1/{n} .. {n}/{n} exactly once, got {seen:?}")));
    }
    io::prepare_output_dir(out)?;
    let mut readers: Vec<csv::Reader<fs::File>> = shard_dirs
        .iter()
        .map(|d| {
            csv::ReaderBuilder::new()
                .from_path(d.join("episodes.csv"))
                .with_context(|| format!("{}: cannot read episodes.csv", d.display()))
        })
        .collect::<anyhow::Result<_>>()?;
    let header = readers[0].headers()?.clone();
    let axis_count = header.len() - 4 - METRIC_COLUMNS.len();
    let mut summary = SummaryBuilder::new(&header, axis_count)?;
    let partial = out.join(PARTIAL);
    let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_path(&partial)?;
    w.write_record(&header)?;
    // Shard k holds cells k-1, k-1+N, ...: taking one row from each in turn restores the order.
    let mut iters: Vec<_> = readers.iter_mut().map(|r| r.records()).collect();
    let mut order: Vec<usize> = (0..n as usize).collect();
    order.sort_by_key(|&i| manifests[i].shard.index);
    let mut cells = 0;
    'outer: loop {
        for &i in &order {
            match iters[i].next() {
                Some(rec) => {
                    let rec = rec?;
                    if rec.get(0) != Some(cells.to_string().as_str()) {
                        anyhow::bail!(
                            "merge: expected cell {cells}, found {:?} in {}",
                            rec.get(0),
                            shard_dirs[i].display()
                        );
                    }
                    summary.push(&rec)?;
                    w.write_record(&rec)?;
                    cells += 1;
                }
                None => break 'outer,
            }
        }
    }
    if iters.iter_mut().any(|it| it.next().is_some()) {
        anyhow::bail!("merge: the shards hold uneven numbers of rows");
    }
    w.flush()?;
    drop(w);
    let bytes = fs::File::open(&partial)?.seek(std::io::SeekFrom::End(0))?;
    let mut manifest = Manifest {
        format: 1,
        sweep: manifests[0].sweep.clone(),
        digest: manifests[0].digest.clone(),
        shard: Shard::ALL,
        cells,
        done: cells,
        bytes,
        complete: false,
    };
    let name = manifest.sweep.clone();
    finish(out, &partial, &summary, &name, &mut manifest)?;
    Ok(cells)
}
