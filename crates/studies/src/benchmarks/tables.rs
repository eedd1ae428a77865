//! A benchmark's tables: every world's runs, each entrant over the worlds (with intervals, and
//! apart on the tuning and the validation worlds), the entrants side by side under each
//! condition, the validation summary, and the paired comparisons of the top entrants.

use std::collections::BTreeMap;

use harness::inference::{self, Interval};
use harness::registry::WrapperId;
use reports::table::{Cell, Table};
use world::Outcome;

use super::entrants::Entrant;
use super::protocol::Parts;
use super::run::Run;

/// Which worlds a summary covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    All,
    Tuning,
    Validation,
}

impl Part {
    /// Whether a run counts: every world's trial 0 for all the worlds (the single draw the
    /// tables gave before trials, comparable across entrants whatever their trials), trial
    /// 0 of the tuning worlds (the only one they run), every trial of the validation worlds.
    fn admits(self, split: Option<&Parts>, r: &Run) -> bool {
        match (self, split) {
            (Part::All | Part::Tuning, _) if r.trial > 0 => false,
            (Part::All, _) | (Part::Validation, None) => true,
            (Part::Tuning, None) => false,
            (Part::Tuning, Some(s)) => !s.is_validation(r.world),
            (Part::Validation, Some(s)) => s.is_validation(r.world),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Part::All => "all",
            Part::Tuning => "tuning",
            Part::Validation => "validation",
        }
    }
}

/// One entrant's runs over some worlds, counted.
#[derive(Debug, Clone, Default)]
pub struct Tally {
    pub worlds: usize,
    pub runs: usize,
    pub reached: usize,
    pub collided: usize,
    pub timed_out: usize,
    pub infeasible: usize,
    pub feasible_collision: usize,
    pub times: Vec<f64>,
    pub score_sum: f64,
    pub score_2022_sum: f64,
    pub ceiling_sum: f64,
    /// Each world's mean score over its trials, by world.
    pub world_scores: Vec<f64>,
    seed: u64,
}

impl Tally {
    /// The runs of entrant `k` in `part` of the worlds.
    #[must_use]
    pub fn of(runs: &[Run], k: usize, label: &str, part: Part, split: Option<&Parts>) -> Tally {
        let mut t = Tally { seed: fnv1a(&format!("{label}/{}", part.name())), ..Tally::default() };
        let mut by_world: BTreeMap<u32, (f64, usize)> = BTreeMap::new();
        for r in runs.iter().filter(|r| r.entrant == k && part.admits(split, r)) {
            t.runs += 1;
            let m = &r.metrics;
            t.reached += usize::from(m.outcome == Outcome::Reached);
            t.collided += usize::from(m.outcome == Outcome::Collided);
            t.timed_out += usize::from(m.outcome == Outcome::TimedOut);
            t.infeasible += usize::from(m.infeasible_steps > 0);
            t.feasible_collision += usize::from(m.collided && m.infeasible_steps == 0);
            t.times.extend(m.completion_time);
            t.score_sum += r.score;
            t.score_2022_sum += r.score_2022;
            t.ceiling_sum += r.ceiling;
            let w = by_world.entry(r.world).or_default();
            w.0 += r.score;
            w.1 += 1;
        }
        t.worlds = by_world.len();
        t.world_scores = by_world.values().map(|(s, n)| s / *n as f64).collect();
        t
    }

    fn share(&self, count: usize) -> f64 {
        count as f64 / self.runs.max(1) as f64
    }

    #[must_use]
    pub fn success(&self) -> f64 {
        self.share(self.reached)
    }

    #[must_use]
    pub fn collision(&self) -> f64 {
        self.share(self.collided)
    }

    #[must_use]
    pub fn score(&self) -> f64 {
        self.score_sum / self.runs.max(1) as f64
    }

    /// Success over the runs, 95% Wilson.
    #[must_use]
    pub fn success_interval(&self) -> Option<Interval> {
        inference::wilson(self.reached as u64, self.runs as u64)
    }

    /// Mean score over the worlds, 95% bootstrap, seeded by the entrant and the part.
    #[must_use]
    pub fn score_interval(&self) -> Option<Interval> {
        inference::bootstrap_mean(&self.world_scores, self.seed)
    }

    /// Worlds, runs, success and its interval, collision, score and its interval.
    fn cells(&self) -> [Cell; 7] {
        [
            Cell::Int(self.worlds as u64),
            Cell::Int(self.runs as u64),
            Cell::real(self.success(), 3),
            interval(self.success_interval(), 3),
            Cell::real(self.collision(), 3),
            Cell::real(self.score(), 4),
            interval(self.score_interval(), 4),
        ]
    }

    /// Success first, then fewer collisions, then score: how the best entrant is chosen.
    #[must_use]
    pub fn ranking_key(&self) -> (f64, f64, f64) {
        (self.success(), -self.collision(), self.score())
    }
}

/// FNV-1a, 64 bits: a seed from a name that is the same on every platform and release.
fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

fn interval(i: Option<Interval>, decimals: usize) -> Cell {
    i.map_or(Cell::Empty, |i| Cell::text(i.show(decimals)))
}

fn guidance(e: &Entrant) -> &'static str {
    if e.planner.has(WrapperId::GUIDED) {
        "global path"
    } else {
        "reactive"
    }
}

/// Per run: every entrant's outcome, time and score, world by world, trial by trial.
#[must_use]
pub fn world_table(title: &str, runs: &[Run], entrants: &[Entrant], split: Option<&Parts>) -> Table {
    let mut t = Table::new(
        title,
        &[
            "world",
            "trial",
            "split",
            "planner",
            "variant",
            "outcome",
            "reached",
            "collided",
            "time s",
            "t_opt s",
            "score",
            "score 4x (2022-23)",
            "path length m",
            "min clearance m",
            "infeasible safety steps",
        ],
    );
    for r in runs {
        let e = &entrants[r.entrant];
        t.push(vec![
            Cell::Int(u64::from(r.world)),
            Cell::Int(u64::from(r.trial)),
            Cell::text(split.map_or("all", |s| s.part(r.world))),
            Cell::text(e.planner.to_string()),
            Cell::text(e.variant.clone()),
            Cell::text(r.metrics.outcome.as_str()),
            Cell::Bool(r.metrics.reached),
            Cell::Bool(r.metrics.collided),
            Cell::opt(r.metrics.completion_time, 2),
            Cell::real(r.t_opt, 2),
            Cell::real(r.score, 4),
            Cell::real(r.score_2022, 4),
            Cell::real(r.metrics.path_length, 2),
            Cell::opt(r.metrics.min_clearance, 3),
            Cell::Int(u64::from(r.metrics.infeasible_steps)),
        ]);
    }
    t
}

/// Per entrant, over every world (trial 0 of each): success (with its 95% Wilson interval),
/// collision and timeout rates, mean time of the successful runs, mean score (with its 95%
/// bootstrap interval over worlds); then, with a split, success and score on the tuning
/// worlds, and on the validation worlds over every trial.
#[must_use]
pub fn overall_table(title: &str, runs: &[Run], entrants: &[Entrant], split: Option<&Parts>) -> Table {
    let mut columns = vec![
        "planner",
        "variant",
        "guidance",
        "worlds",
        "success",
        "success 95% CI",
        "collision",
        "timeout",
        "infeasible safety",
        "feasible collision",
        "mean time s",
        "score",
        "score 95% CI",
        "score 4x (2022-23)",
        "score ceiling",
    ];
    if split.is_some() {
        columns.extend([
            "tuning success",
            "tuning score",
            "validation worlds",
            "validation runs",
            "validation success",
            "validation success 95% CI",
            "validation collision",
            "validation score",
            "validation score 95% CI",
        ]);
    }
    let mut t = Table::new(title, &columns);
    for (k, e) in entrants.iter().enumerate() {
        let all = Tally::of(runs, k, &e.label(), Part::All, split);
        let n = all.runs.max(1) as f64;
        let mean_time = (!all.times.is_empty()).then(|| all.times.iter().sum::<f64>() / all.times.len() as f64);
        let mut row = vec![
            Cell::text(e.planner.to_string()),
            Cell::text(e.variant.clone()),
            Cell::text(guidance(e)),
            Cell::Int(all.worlds as u64),
            Cell::real(all.success(), 3),
            interval(all.success_interval(), 3),
            Cell::real(all.collision(), 3),
            Cell::real(all.share(all.timed_out), 3),
            Cell::real(all.share(all.infeasible), 3),
            Cell::real(all.share(all.feasible_collision), 3),
            Cell::opt(mean_time, 2),
            Cell::real(all.score(), 4),
            interval(all.score_interval(), 4),
            Cell::real(all.score_2022_sum / n, 4),
            Cell::real(all.ceiling_sum / n, 4),
        ];
        if split.is_some() {
            let tuning = Tally::of(runs, k, &e.label(), Part::Tuning, split);
            let validation = Tally::of(runs, k, &e.label(), Part::Validation, split);
            row.extend([Cell::real(tuning.success(), 3), Cell::real(tuning.score(), 4)]);
            row.extend(validation.cells());
        }
        t.push(row);
    }
    t
}

/// One condition's entrants and runs.
pub type Column = (String, Vec<Entrant>, Vec<Run>);

/// One row per entrant that runs under a condition other than the ideal one: its success,
/// collision rate and score (with its 95% interval) under each condition ("-" where it did
/// not run), over every world.
#[must_use]
pub fn conditions_table(title: &str, columns: &[Column], split: Option<&Parts>) -> Table {
    let mut labels: Vec<String> = Vec::new();
    for (_, entrants, _) in columns.iter().skip(1) {
        for e in entrants {
            if !labels.contains(&e.label()) {
                labels.push(e.label());
            }
        }
    }
    let mut headers = vec!["entrant".to_string()];
    for (c, _, _) in columns {
        headers.extend([
            format!("{c} success"),
            format!("{c} collision"),
            format!("{c} score"),
            format!("{c} score 95% CI"),
        ]);
    }
    let refs: Vec<&str> = headers.iter().map(String::as_str).collect();
    let mut t = Table::new(title, &refs);
    for label in &labels {
        let mut row = vec![Cell::text(label.clone())];
        for (_, entrants, runs) in columns {
            let Some(k) = entrants.iter().position(|e| e.label() == *label) else {
                row.extend([Cell::text("-"), Cell::text("-"), Cell::text("-"), Cell::text("-")]);
                continue;
            };
            let all = Tally::of(runs, k, label, Part::All, split);
            row.extend([
                Cell::real(all.success(), 3),
                Cell::real(all.collision(), 3),
                Cell::real(all.score(), 4),
                interval(all.score_interval(), 4),
            ]);
        }
        t.push(row);
    }
    t
}

/// The headline numbers: every entrant under every condition on the validation worlds alone
/// (success with its 95% Wilson interval over runs, collision, score with its 95% bootstrap
/// interval over worlds), beside its success and score on the tuning worlds.
#[must_use]
pub fn validation_table(title: &str, columns: &[Column], split: Option<&Parts>) -> Table {
    let mut t = Table::new(
        title,
        &[
            "condition",
            "entrant",
            "guidance",
            "worlds",
            "runs",
            "success",
            "success 95% CI",
            "collision",
            "score",
            "score 95% CI",
            "tuning success",
            "tuning score",
        ],
    );
    for (c, entrants, runs) in columns {
        for (k, e) in entrants.iter().enumerate() {
            let v = Tally::of(runs, k, &e.label(), Part::Validation, split);
            let tuning = Tally::of(runs, k, &e.label(), Part::Tuning, split);
            let mut row = vec![Cell::text(c.clone()), Cell::text(e.label()), Cell::text(guidance(e))];
            row.extend(v.cells());
            row.extend([Cell::real(tuning.success(), 3), Cell::real(tuning.score(), 4)]);
            t.push(row);
        }
    }
    t
}

/// The entrants compared in pairs under a condition: the best three on the validation worlds
/// (success, then fewer collisions, then score), the best against the second and the third,
/// and the best against Wilschut's best when that is none of them.
#[must_use]
pub fn chosen_pairs(entrants: &[Entrant], runs: &[Run], split: Option<&Parts>) -> Vec<(usize, usize)> {
    let tallies: Vec<Tally> =
        entrants.iter().enumerate().map(|(k, e)| Tally::of(runs, k, &e.label(), Part::Validation, split)).collect();
    let mut order: Vec<usize> = (0..entrants.len()).collect();
    order.sort_by(|&a, &b| {
        tallies[b]
            .ranking_key()
            .partial_cmp(&tallies[a].ranking_key())
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.cmp(&b))
    });
    let mut pairs: Vec<(usize, usize)> = order.iter().skip(1).take(2).map(|&b| (order[0], b)).collect();
    let wilschut = order.iter().copied().find(|&k| entrants[k].planner.to_string().starts_with("wilschut"));
    if let Some(w) = wilschut.filter(|w| !order.iter().take(3).any(|k| k == w)) {
        pairs.push((order[0], w));
    }
    pairs
}

/// Paired comparisons, world by world, on the validation worlds: runs pair by world and
/// trial (the same varied world), over the trials both ran. Success by McNemar's exact test,
/// score (each world's mean over the paired trials) by the sign test and Wilcoxon's
/// signed-rank test, two-sided.
#[must_use]
pub fn paired_table(title: &str, columns: &[Column], split: Option<&Parts>) -> Table {
    let mut t = Table::new(
        title,
        &[
            "condition",
            "entrant A",
            "entrant B",
            "worlds",
            "paired runs",
            "A success",
            "B success",
            "only A reached",
            "only B reached",
            "McNemar p",
            "A score",
            "B score",
            "A scored more",
            "B scored more",
            "ties",
            "sign test p",
            "Wilcoxon p",
        ],
    );
    for (c, entrants, runs) in columns {
        for (a, b) in chosen_pairs(entrants, runs, split) {
            let trials = entrants[a].trials.min(entrants[b].trials);
            let keep = |k: usize| {
                runs.iter()
                    .filter(move |r| r.entrant == k && r.trial < trials && Part::Validation.admits(split, r))
                    .map(|r| ((r.world, r.trial), r))
                    .collect::<BTreeMap<_, _>>()
            };
            let (ra, rb) = (keep(a), keep(b));
            let paired: Vec<(&Run, &Run)> = ra.iter().filter_map(|(key, x)| rb.get(key).map(|y| (*x, *y))).collect();
            let success = |r: &Run| r.metrics.outcome == Outcome::Reached;
            let m = inference::mcnemar(paired.iter().map(|(x, y)| (success(x), success(y))));
            let mut by_world: BTreeMap<u32, (f64, f64, f64)> = BTreeMap::new();
            for (x, y) in &paired {
                let w = by_world.entry(x.world).or_default();
                *w = (w.0 + x.score, w.1 + y.score, w.2 + 1.0);
            }
            let scores: Vec<(f64, f64)> = by_world.values().map(|(x, y, n)| (x / n, y / n)).collect();
            let (sign, wilcoxon) = (inference::sign_test(&scores), inference::wilcoxon(&scores));
            let n = paired.len().max(1) as f64;
            let mean = |f: &dyn Fn(&(&Run, &Run)) -> f64| paired.iter().map(f).sum::<f64>() / n;
            t.push(vec![
                Cell::text(c.clone()),
                Cell::text(entrants[a].label()),
                Cell::text(entrants[b].label()),
                Cell::Int(by_world.len() as u64),
                Cell::Int(paired.len() as u64),
                Cell::real(mean(&|p| f64::from(u8::from(success(p.0)))), 3),
                Cell::real(mean(&|p| f64::from(u8::from(success(p.1)))), 3),
                Cell::Int(m.only_a),
                Cell::Int(m.only_b),
                Cell::real(m.p, 4),
                Cell::real(mean(&|p| p.0.score), 4),
                Cell::real(mean(&|p| p.1.score), 4),
                Cell::Int(sign.a_better),
                Cell::Int(sign.b_better),
                Cell::Int(sign.ties),
                Cell::real(sign.p, 4),
                Cell::real(wilcoxon.p, 4),
            ]);
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use harness::registry::PlannerLabel;
    use world::metrics::{Metrics, MetricsWorkspace};

    use super::*;
    use crate::benchmarks::protocol::Split;
    use crate::benchmarks::worlds::World;

    /// The metrics of a real (trivial) episode, to dress as any outcome.
    fn metrics(outcome: Outcome) -> Metrics {
        let mut s = world::Scenario::report("m", vec![]);
        s.target.position = [1.0, 0.0];
        s.robot.position = [0.0, 0.0];
        let mut trace = world::Trace::new();
        let result =
            world::Simulator::run(&s, &mut world::planner::StraightLine, world::SimConfig::default(), &mut trace);
        let mut m = MetricsWorkspace::new().metrics(&trace, &result, &s.robot.params());
        m.outcome = outcome;
        m.reached = outcome == Outcome::Reached;
        m.collided = outcome == Outcome::Collided;
        m.completion_time = m.reached.then_some(20.0);
        m
    }

    fn run(world: u32, trial: u32, entrant: usize, reached: bool, score: f64) -> Run {
        let outcome = if reached { Outcome::Reached } else { Outcome::Collided };
        Run {
            world,
            trial,
            entrant,
            metrics: metrics(outcome),
            score,
            score_2022: score / 2.0,
            ceiling: 0.3,
            t_opt: 5.0,
        }
    }

    fn cell(t: &Table, row: usize, column: &str) -> String {
        let i = t.columns.iter().position(|c| c == column).unwrap_or_else(|| panic!("no column {column}"));
        t.rows[row][i].display()
    }

    /// Six worlds (the first and the fourth validate), two trials on the validation worlds
    /// and one on the others; A reaches every run, B none of the second trials and not world 4.
    fn example() -> (Vec<Entrant>, Vec<Run>, Parts) {
        let entrants: Vec<Entrant> = ["dwa", "orca"]
            .iter()
            .map(|p| Entrant { trials: 2, ..Entrant::plain(PlannerLabel::parse(p).unwrap()) })
            .collect();
        let mut runs = Vec::new();
        for w in 1..=6 {
            for trial in 0..if w == 1 || w == 4 { 2 } else { 1 } {
                runs.push(run(w, trial, 0, true, 0.25));
                let b = trial == 0 && w != 4;
                runs.push(run(w, trial, 1, b, if b { 0.2 } else { 0.0 }));
            }
        }
        let worlds: Vec<World> =
            (1..=6).map(|id| World { id, scenario: world::Scenario::report("w", vec![]), t_opt: 5.0 }).collect();
        (entrants, runs, Split { every: 3, validation: 0 }.resolve(&worlds))
    }

    #[test]
    fn the_overall_table_counts_runs_and_gives_each_part_its_intervals() {
        let (entrants, runs, parts) = example();
        let t = overall_table("t", &runs, &entrants, Some(&parts));
        // Over all the worlds, trial 0 of each: B reached 5 of 6.
        assert_eq!((cell(&t, 1, "worlds"), cell(&t, 1, "validation runs")), ("6".into(), "4".into()));
        assert_eq!(cell(&t, 1, "success"), "0.833");
        assert_eq!(cell(&t, 1, "success 95% CI"), inference::wilson(5, 6).unwrap().show(3));
        assert_eq!(cell(&t, 0, "success 95% CI"), inference::wilson(6, 6).unwrap().show(3));
        // The validation worlds are 1 and 4, every trial: B reached world 1's first only.
        assert_eq!((cell(&t, 1, "validation worlds"), cell(&t, 1, "validation success")), ("2".into(), "0.250".into()));
        assert_eq!(cell(&t, 1, "tuning success"), "1.000");
        // A's score is 0.25 everywhere: its interval is a point.
        assert_eq!(cell(&t, 0, "score 95% CI"), "0.2500–0.2500");
        let b = Tally::of(&runs, 1, "orca", Part::All, Some(&parts));
        assert_eq!(b.world_scores, [0.2, 0.2, 0.2, 0.0, 0.2, 0.2]);
        assert!(b.score_interval().unwrap().contains(b.score()));
        let v = Tally::of(&runs, 1, "orca", Part::Validation, Some(&parts));
        assert_eq!((v.runs, v.world_scores.clone()), (4, vec![0.1, 0.0]));
    }

    #[test]
    fn the_paired_table_pairs_runs_by_world_and_trial_on_the_validation_worlds() {
        let (entrants, runs, parts) = example();
        assert_eq!(chosen_pairs(&entrants, &runs, Some(&parts)), [(0, 1)]);
        let columns = vec![("ideal".to_string(), entrants, runs)];
        let t = paired_table("t", &columns, Some(&parts));
        assert_eq!(t.rows.len(), 1);
        assert_eq!((cell(&t, 0, "entrant A"), cell(&t, 0, "entrant B")), ("dwa".into(), "orca".into()));
        assert_eq!((cell(&t, 0, "worlds"), cell(&t, 0, "paired runs")), ("2".into(), "4".into()));
        // Of the 4 pairs, A alone reached 3: McNemar's p is binomtest(0, 3) = 0.25.
        assert_eq!((cell(&t, 0, "only A reached"), cell(&t, 0, "only B reached")), ("3".into(), "0".into()));
        assert_eq!(cell(&t, 0, "McNemar p"), "0.2500");
        // Both worlds' mean scores favour A (0.25 against 0.1 and 0).
        assert_eq!((cell(&t, 0, "A scored more"), cell(&t, 0, "ties")), ("2".into(), "0".into()));
        assert_eq!(cell(&t, 0, "sign test p"), "0.5000");
    }
}
