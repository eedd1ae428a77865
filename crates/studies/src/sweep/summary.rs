//! The summary of a sweep: per group (planner, profile, axis values), accumulated in cell
//! order from typed rows, so that a fresh, a resumed and a merged sweep summarise exactly the
//! same numbers.

use std::collections::HashMap;

use harness::stats::{Stats, Summary};
use reports::columns::MetricRow;
use reports::table::{Cell, Table};

/// One row of `episodes.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    pub cell: u64,
    pub scenario: String,
    pub planner: String,
    pub profile: String,
    /// The axis values' texts, in axis order.
    pub axes: Vec<String>,
    pub metrics: MetricRow,
}

/// How a summarised metric is read from a row.
type Metric = fn(&MetricRow) -> Option<f64>;

/// The metrics summarised, with their names in `summary.csv`.
const SUMMARISED: &[(&str, Metric)] = &[
    ("completion_time_s", |m| m.completion_time),
    ("path_length_m", |m| m.path_length),
    ("average_speed_m_s", |m| m.average_speed),
    ("min_clearance_m", |m| m.min_clearance),
    ("ldlj", |m| m.ldlj),
    ("sparc", |m| m.sparc),
    ("speed_peaks", |m| Some(m.speed_peaks as f64)),
    ("acceleration_reversals", |m| Some(m.acceleration_reversals as f64)),
];

#[derive(Debug, Clone)]
struct Group {
    key: Vec<String>,
    episodes: u64,
    reached: u64,
    collided: u64,
    timed_out: u64,
    /// Episodes with a step on which the safety filter was infeasible.
    infeasible: u64,
    /// Collisions in episodes without such a step: what a safety filter must not allow.
    collided_feasible: u64,
    metrics: Vec<Summary>,
}

/// The summary of a sweep, built row by row.
#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    key_columns: Vec<String>,
    groups: Vec<Group>,
    lookup: HashMap<Vec<String>, usize>,
    /// Groups by the caller's numbering, for [`SummaryBuilder::push_numbered`].
    by_ordinal: HashMap<u64, usize>,
}

impl SummaryBuilder {
    /// For a sweep with these axes.
    #[must_use]
    pub fn new(axis_keys: &[String]) -> Self {
        let mut key_columns = vec!["planner".to_string(), "profile".to_string()];
        key_columns.extend(axis_keys.iter().cloned());
        SummaryBuilder { key_columns, groups: Vec::new(), lookup: HashMap::new(), by_ordinal: HashMap::new() }
    }

    pub fn push(&mut self, row: &SweepRow) {
        let mut key = Vec::with_capacity(2 + row.axes.len());
        key.push(row.planner.clone());
        key.push(row.profile.clone());
        key.extend(row.axes.iter().cloned());
        let g = self.group(key);
        self.add(g, &row.metrics);
    }

    /// Pushes the metrics of a row whose group the caller numbers (`ordinal`, the same for
    /// every row of a group); `key` gives the group's key the first time it is seen. The groups
    /// and their order are those [`SummaryBuilder::push`] makes of the same rows.
    pub fn push_numbered(&mut self, ordinal: u64, key: impl FnOnce() -> Vec<String>, metrics: &MetricRow) {
        let g = match self.by_ordinal.get(&ordinal) {
            Some(&g) => g,
            None => {
                let g = self.group(key());
                self.by_ordinal.insert(ordinal, g);
                g
            }
        };
        self.add(g, metrics);
    }

    fn group(&mut self, key: Vec<String>) -> usize {
        match self.lookup.get(&key) {
            Some(&g) => g,
            None => {
                let seed = self.groups.len() as u64;
                self.groups.push(Group {
                    key: key.clone(),
                    episodes: 0,
                    reached: 0,
                    collided: 0,
                    timed_out: 0,
                    infeasible: 0,
                    collided_feasible: 0,
                    metrics: (0..SUMMARISED.len()).map(|m| Summary::new(seed * 64 + m as u64)).collect(),
                });
                self.lookup.insert(key, self.groups.len() - 1);
                self.groups.len() - 1
            }
        }
    }

    fn add(&mut self, g: usize, metrics: &MetricRow) {
        let g = &mut self.groups[g];
        g.episodes += 1;
        match metrics.outcome {
            world::Outcome::Reached => g.reached += 1,
            world::Outcome::Collided => g.collided += 1,
            world::Outcome::TimedOut => g.timed_out += 1,
        }
        g.infeasible += u64::from(metrics.infeasible_steps > 0);
        g.collided_feasible += u64::from(metrics.collided && metrics.infeasible_steps == 0);
        for (s, (_, value)) in g.metrics.iter_mut().zip(SUMMARISED) {
            s.push_opt(value(metrics));
        }
    }

    /// The full summary (every statistic), for `summary.csv`.
    #[must_use]
    pub fn table(&self) -> Table {
        let mut cols: Vec<String> = self.key_columns.clone();
        cols.extend(
            [
                "episodes",
                "success rate",
                "collision rate",
                "timeout rate",
                "infeasible rate",
                "feasible collision rate",
            ]
            .map(String::from),
        );
        for (m, _) in SUMMARISED {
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
            row.extend([
                rate(g.reached),
                rate(g.collided),
                rate(g.timed_out),
                rate(g.infeasible),
                rate(g.collided_feasible),
            ]);
            for s in &g.metrics {
                match s.stats() {
                    Some(Stats { n, mean, median, ci_low, ci_high }) => row.extend([
                        Cell::Int(n),
                        Cell::real(mean, 4),
                        Cell::real(median, 4),
                        Cell::real(ci_low, 4),
                        Cell::real(ci_high, 4),
                    ]),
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
                "infeasible safety %",
                "collided, always feasible %",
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
            row.extend([
                pct(g.reached),
                pct(g.collided),
                pct(g.timed_out),
                pct(g.infeasible),
                pct(g.collided_feasible),
            ]);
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
