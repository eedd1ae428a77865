//! Neighbourhood studies: a benchmark's chosen entrants run again at every combination of a
//! few settings round their own, to tell a plateau from one draw. The studies are data
//! (`bench-scenarios/studies/neighbourhoods.json`): the benchmark, the condition, the
//! entrants and the grid; each point of the grid comes back as typed rows, one per world and
//! entrant, for the caller to tabulate.

use std::path::Path;

use harness::error::input;
use harness::executor;
use harness::settings::Settings;
use serde::Deserialize;
use serde_json::Value;
use world::Outcome;

use super::plan::{ArgStyle, Request};
use super::{entrants, load_barn, load_dynabarn, run_all, BenchmarkRobot};

/// The neighbourhood studies of the benchmarks, by name.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NeighbourhoodFile {
    pub studies: Vec<NeighbourhoodSpec>,
}

/// One neighbourhood study.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NeighbourhoodSpec {
    /// `barn` or `dynabarn`.
    pub benchmark: String,
    /// What it shows, for the page's heading.
    pub title: String,
    /// The condition of the benchmark's entrants file it runs under.
    pub condition: String,
    /// The entrants, by label.
    pub entrants: Vec<String>,
    /// The settings varied, each over its values; every combination is a point.
    pub grid: Vec<GridAxis>,
    /// The worlds it runs on: the entrants file's tuning worlds (the default: constants are
    /// chosen there), or every world.
    #[serde(default)]
    pub worlds: StudyWorlds,
}

/// Which worlds a neighbourhood study runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StudyWorlds {
    #[default]
    Tuning,
    All,
}

/// One setting of a grid and its values.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridAxis {
    /// A setting's dotted path, as for `--set` (`spacetime.horizon`).
    pub key: String,
    pub values: Vec<Value>,
}

/// One run of one world by one entrant at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldRun {
    pub world: u32,
    /// The entrant's label (`wilschut/corrected+safe+tuned+adaptive`).
    pub entrant: String,
    pub outcome: Outcome,
    pub reached: bool,
    pub collided: bool,
}

/// One point of the grid: its values, in the grid's order, and every run.
#[derive(Debug, Clone)]
pub struct Point {
    pub values: Vec<Value>,
    pub runs: Vec<WorldRun>,
}

/// Reads the studies file; errors name the file and the field.
pub fn load(path: &Path) -> anyhow::Result<NeighbourhoodFile> {
    crate::read_json(path)
}

impl NeighbourhoodSpec {
    /// The number of points.
    #[must_use]
    pub fn points(&self) -> usize {
        self.grid.iter().map(|a| a.values.len()).product()
    }

    /// The values of point `k`, the last axis fastest.
    fn point(&self, mut k: usize) -> Vec<Value> {
        let mut values = vec![Value::Null; self.grid.len()];
        for (slot, axis) in values.iter_mut().zip(&self.grid).rev() {
            *slot = axis.values[k % axis.values.len()].clone();
            k /= axis.values.len();
        }
        values
    }

    /// Runs every point on the benchmark's vendored worlds, with the entrants of
    /// `entrants_file` (the benchmark's own by default), under `options`.
    pub fn run(
        &self,
        root: &Path,
        entrants_file: Option<&Path>,
        options: &executor::Options,
    ) -> anyhow::Result<Vec<Point>> {
        let robot = BenchmarkRobot::default();
        let worlds = match self.benchmark.as_str() {
            "barn" => load_barn(
                &super::default_file_in(root, "barn/barn_circles.csv"),
                &super::default_file_in(root, "barn/barn_optimal_paths.csv"),
                &robot,
            )?,
            "dynabarn" => load_dynabarn(&super::default_file_in(root, "dynabarn/dynabarn_keyframes.csv"), &robot)?,
            other => return Err(input(format!("benchmark: no benchmark is called {other:?} (barn, dynabarn)"))),
        };
        if self.grid.iter().any(|a| a.values.is_empty()) {
            return Err(input(format!("{}: grid: every setting needs at least one value", self.benchmark)));
        }
        let file = entrants_file.map_or_else(|| root.join(entrants::default_file(&self.benchmark)), Path::to_path_buf);
        (0..self.points())
            .map(|k| {
                let values = self.point(k);
                let mut settings = Settings::new();
                for (axis, v) in self.grid.iter().zip(&values) {
                    settings.set(&axis.key, v.clone());
                }
                let request = Request {
                    entrants: file.clone(),
                    planners: self.entrants.clone(),
                    settings,
                    conditions: vec![self.condition.clone()],
                    robot: None,
                    sensing: None,
                    v_max: None,
                    control_period: None,
                    // One trial: a neighbourhood is many points, each a whole benchmark.
                    trials: Some(1),
                    clock: None,
                    body: None,
                    style: ArgStyle::Cli,
                };
                let plan = request.plan()?;
                let condition = &plan.conditions[0];
                let chosen: Vec<_> = condition.chosen(&plan.entrants).cloned().collect();
                let worlds: Vec<_> = match (self.worlds, plan.protocol.split) {
                    (StudyWorlds::Tuning, Some(split)) => {
                        let parts = split.resolve(&worlds);
                        worlds.iter().filter(|w| !parts.is_validation(w.id)).cloned().collect()
                    }
                    _ => worlds.clone(),
                };
                let runs = run_all(&condition.apply(&worlds), &chosen, &plan.protocol, None, options)?;
                let runs = runs
                    .iter()
                    .map(|r| WorldRun {
                        world: r.world,
                        entrant: chosen[r.entrant].label(),
                        outcome: r.metrics.outcome,
                        reached: r.metrics.reached,
                        collided: r.metrics.collided,
                    })
                    .collect();
                Ok(Point { values, runs })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    #[test]
    fn the_committed_studies_name_entrants_and_settings_their_files_have() {
        let file = load(&root().join("bench-scenarios/studies/neighbourhoods.json")).unwrap();
        assert_eq!(file.studies.iter().map(|s| s.points()).collect::<Vec<_>>(), [9, 45]);
        for spec in &file.studies {
            let (all, conditions, _) =
                entrants::load_with_conditions(&root().join(entrants::default_file(&spec.benchmark))).unwrap();
            assert!(conditions.iter().any(|c| c.name == spec.condition), "{}", spec.condition);
            let mut chosen = entrants::select(all, &spec.entrants).unwrap();
            assert_eq!(chosen.len(), spec.entrants.len());
            // Every value of every axis is a setting the entrants take.
            for axis in &spec.grid {
                for v in &axis.values {
                    for e in &mut chosen {
                        let mut s = Settings::new();
                        s.set(&axis.key, v.clone());
                        let mut e = e.clone();
                        e.settings.extend(&s);
                        e.blueprint().unwrap();
                    }
                }
            }
        }
    }

    #[test]
    fn points_run_the_last_setting_fastest() {
        let spec: NeighbourhoodSpec = serde_json::from_value(serde_json::json!({
            "benchmark": "dynabarn", "title": "t", "condition": "ideal", "entrants": ["dwa"],
            "grid": [{"key": "a", "values": [1, 2]}, {"key": "b", "values": [10, 20, 30]}]
        }))
        .unwrap();
        assert_eq!(spec.points(), 6);
        let points: Vec<Vec<Value>> = (0..6).map(|k| spec.point(k)).collect();
        assert_eq!(points[0], [serde_json::json!(1), serde_json::json!(10)]);
        assert_eq!(points[2], [serde_json::json!(1), serde_json::json!(30)]);
        assert_eq!(points[3], [serde_json::json!(2), serde_json::json!(10)]);
        let bad = NeighbourhoodSpec { benchmark: "marn".into(), ..spec };
        let e = bad.run(&root(), None, &executor::Options::default()).unwrap_err();
        assert!(e.to_string().contains("no benchmark is called \"marn\""), "{e}");
    }
}
