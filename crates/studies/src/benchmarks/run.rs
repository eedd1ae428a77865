//! Running a benchmark through the harness, and its tables and figures.

use std::borrow::Cow;
use std::path::Path;

use harness::episode::Recording;
use harness::executor::{self, Episode, Job, Jobs};
use harness::registry::Blueprint;
use reports::table::{Cell, Csv, Exporter, Markdown, Table};
use world::metrics::Metrics;
use world::SimConfig;

use super::conditions::Condition;
use super::entrants::Entrant;
use super::worlds::{score, score_2022, score_ceiling, World, TIME_LIMIT};

/// One benchmark run.
#[derive(Debug, Clone)]
pub struct Run {
    pub world: u32,
    /// The entrant's index.
    pub entrant: usize,
    pub metrics: Metrics,
    /// The challenge's score on its 2024 scale (lower clip 2·t_opt) and its 2022-23 one (4·t_opt).
    pub score: f64,
    pub score_2022: f64,
    /// The best score the robot's top speed allows in this world (2024 scale).
    pub ceiling: f64,
    pub t_opt: f64,
}

/// Every world with every entrant, in world, entrant order.
struct Benchmark<'a> {
    worlds: &'a [World],
    blueprints: Vec<Blueprint>,
}

impl Jobs for Benchmark<'_> {
    fn count(&self) -> u64 {
        (self.worlds.len() * self.blueprints.len()) as u64
    }

    fn job(&self, index: u64) -> anyhow::Result<Job<'_>> {
        let (w, e) = (index as usize / self.blueprints.len(), index as usize % self.blueprints.len());
        let scenario = Cow::Borrowed(&self.worlds[w].scenario);
        Ok(Job { scenario, planner: Cow::Borrowed(&self.blueprints[e]), sim: SimConfig::default(), record: false })
    }
}

/// Runs every world with every entrant, in parallel (threads, progress and monitor from
/// `options`); results in world, entrant order.
pub fn run_all(worlds: &[World], entrants: &[Entrant], options: &executor::Options) -> anyhow::Result<Vec<Run>> {
    let blueprints = entrants.iter().map(Entrant::blueprint).collect::<anyhow::Result<Vec<_>>>()?;
    let bench = Benchmark { worlds, blueprints };
    let mut episodes: Vec<Episode> = Vec::new();
    executor::execute(&bench, 0..bench.count(), options, &mut episodes)?;
    let n = entrants.len();
    Ok(episodes
        .into_iter()
        .map(|e| {
            let w = &worlds[e.index as usize / n];
            let (score, score_2022) = run_scores(&e.metrics, w.t_opt);
            Run {
                world: w.id,
                entrant: e.index as usize % n,
                metrics: e.metrics,
                score,
                score_2022,
                ceiling: score_ceiling(w, w.scenario.robot.v_max, w.scenario.robot.a_max),
                t_opt: w.t_opt,
            }
        })
        .collect())
}

/// A run's scores on both of the challenge's scales. Only a success scores: a run that
/// collides scores 0 whatever its distance to the goal, also when it arrives on the step it
/// collides (the challenge ends a run at its first collision, as a failure).
#[must_use]
pub fn run_scores(metrics: &world::metrics::Metrics, t_opt: f64) -> (f64, f64) {
    let succeeded = metrics.reached && !metrics.collided;
    let time = metrics.completion_time.unwrap_or(TIME_LIMIT);
    (score(succeeded, time, t_opt), score_2022(succeeded, time, t_opt))
}

/// Records one run again for its figure.
pub fn record(world: &World, entrant: &Entrant) -> anyhow::Result<Recording> {
    let blueprint = entrant.blueprint()?;
    let job = Job {
        scenario: Cow::Borrowed(&world.scenario),
        planner: Cow::Owned(blueprint),
        sim: SimConfig::default(),
        record: true,
    };
    let episode = executor::run_job(&job, &mut world::Trace::new(), &mut world::metrics::MetricsWorkspace::new(), 0);
    Ok(episode.recording.expect("asked to record"))
}

/// The best and the worst world of an entrant: the highest score, and the lowest score with
/// the robot left furthest from the goal.
fn best_and_worst(mine: &[&Run]) -> [(&'static str, Option<u32>); 2] {
    let best = mine.iter().max_by(|a, b| a.score.total_cmp(&b.score).then(b.world.cmp(&a.world)));
    let worst = mine.iter().min_by(|a, b| {
        a.score
            .total_cmp(&b.score)
            .then(a.metrics.final_distance.total_cmp(&b.metrics.final_distance).reverse())
            .then(a.world.cmp(&b.world))
    });
    [("best", best.map(|r| r.world)), ("worst", worst.map(|r| r.world))]
}

fn write_figures(name: &str, worlds: &[World], entrants: &[Entrant], runs: &[Run], out: &Path) -> anyhow::Result<()> {
    let figures = out.join("figures");
    harness::io::prepare_output_dir(&figures)?;
    for (k, e) in entrants.iter().enumerate() {
        let mine: Vec<&Run> = runs.iter().filter(|r| r.entrant == k).collect();
        for (which, id) in best_and_worst(&mine) {
            let Some(run) = mine.iter().find(|r| Some(r.world) == id) else { continue };
            let Some(w) = worlds.iter().find(|w| w.id == run.world) else { continue };
            let rec = record(w, e)?;
            let label = e.label();
            let ranges = reports::plot::Ranges { fixed_reach: None, influence: 0.0 };
            let title = format!("{name} world {} ({which} of {label}): score {:.3}", w.id, run.score);
            let svg = reports::plot::episode_figure(&w.scenario, &[(&label, &rec, ranges)], &title)?;
            let file = figures.join(format!("{which}__{}.svg", label.replace(['/', '+'], "_")));
            harness::io::write_atomic(&file, svg.as_bytes())?;
        }
    }
    Ok(())
}

/// Runs a benchmark and writes `worlds.md`, `worlds.csv`, `overall.md`, `overall.csv` and
/// figures of each entrant's best and worst world into `out`; returns `overall.md`.
pub fn run_and_write(
    name: &str,
    worlds: &[World],
    entrants: &[Entrant],
    out: &Path,
    progress: bool,
) -> anyhow::Result<String> {
    let options = executor::Options { progress: progress.then(|| name.to_string()), ..executor::Options::default() };
    let runs = run_all(worlds, entrants, &options)?;
    write_runs(name, name, worlds, entrants, &runs, out)
}

/// Writes the tables and figures of `runs` into `out`; `title` heads the tables.
fn write_runs(
    name: &str,
    title: &str,
    worlds: &[World],
    entrants: &[Entrant],
    runs: &[Run],
    out: &Path,
) -> anyhow::Result<String> {
    let per_world = world_table(&format!("{title}: every world"), runs, entrants);
    let overall = overall_table(&format!("{title}: over {} worlds", worlds.len()), runs, entrants);
    write_table(out, "worlds", &per_world)?;
    let overall_md = write_table(out, "overall", &overall)?;
    write_figures(name, worlds, entrants, runs, out)?;
    Ok(overall_md)
}

/// Writes `table` as `out/STEM.md` and `out/STEM.csv`, each atomically; returns the Markdown.
pub(crate) fn write_table(out: &Path, stem: &str, table: &Table) -> anyhow::Result<String> {
    let md = Markdown { heading: 1 }.render(table);
    harness::io::write_atomic(&out.join(format!("{stem}.md")), md.as_bytes())?;
    harness::io::write_atomic(&out.join(format!("{stem}.csv")), Csv.render(table).as_bytes())?;
    Ok(md)
}

/// Per world: every entrant's outcome, time and score.
#[must_use]
pub fn world_table(title: &str, runs: &[Run], entrants: &[Entrant]) -> Table {
    let mut t = Table::new(
        title,
        &[
            "world",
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

/// Over all worlds, per entrant: success, collision and timeout rates, mean time of the
/// successful runs, mean score.
#[must_use]
pub fn overall_table(title: &str, runs: &[Run], entrants: &[Entrant]) -> Table {
    let mut t = Table::new(
        title,
        &[
            "planner",
            "variant",
            "guidance",
            "worlds",
            "success",
            "collision",
            "timeout",
            "infeasible safety",
            "feasible collision",
            "mean time s",
            "score",
            "score 4x (2022-23)",
            "score ceiling",
        ],
    );
    for (k, e) in entrants.iter().enumerate() {
        let mine: Vec<&Run> = runs.iter().filter(|r| r.entrant == k).collect();
        let n = mine.len() as f64;
        let count = |f: &dyn Fn(&Run) -> bool| mine.iter().filter(|r| f(r)).count() as f64;
        let times: Vec<f64> = mine.iter().filter_map(|r| r.metrics.completion_time).collect();
        t.push(vec![
            Cell::text(e.planner.to_string()),
            Cell::text(e.variant.clone()),
            Cell::text(if e.planner.has(harness::registry::WrapperId::GUIDED) { "global path" } else { "reactive" }),
            Cell::Int(mine.len() as u64),
            Cell::real(count(&|r| r.metrics.outcome == world::Outcome::Reached) / n, 3),
            Cell::real(count(&|r| r.metrics.outcome == world::Outcome::Collided) / n, 3),
            Cell::real(count(&|r| r.metrics.outcome == world::Outcome::TimedOut) / n, 3),
            Cell::real(count(&|r| r.metrics.infeasible_steps > 0) / n, 3),
            Cell::real(count(&|r| r.metrics.collided && r.metrics.infeasible_steps == 0) / n, 3),
            Cell::opt((!times.is_empty()).then(|| times.iter().sum::<f64>() / times.len() as f64), 2),
            Cell::real(mine.iter().map(|r| r.score).sum::<f64>() / n, 4),
            Cell::real(mine.iter().map(|r| r.score_2022).sum::<f64>() / n, 4),
            Cell::real(mine.iter().map(|r| r.ceiling).sum::<f64>() / n, 4),
        ]);
    }
    t
}

/// Runs a benchmark under every condition: the ideal one (and a `custom` one from the command
/// line) into `out`, each other into `out/NAME`, with its own entrants, and, when more than one
/// ran, `conditions.{md,csv}` side by side; returns the first condition's `overall.md` and the
/// side-by-side table; what an earlier run of `name` wrote into `out` and this one did not is
/// removed ([`harness::io::settle_outputs`]). `options` gives the threads and the monitor;
/// its progress label, when set, is replaced by the benchmark's and the condition's names.
pub fn run_conditions(
    name: &str,
    worlds: &[World],
    entrants: &[Entrant],
    conditions: &[Condition],
    out: &Path,
    options: &executor::Options,
) -> anyhow::Result<(String, String)> {
    let mut ideal = String::new();
    let mut columns: Vec<(String, Vec<Entrant>, Vec<Run>)> = Vec::new();
    for c in conditions {
        let chosen: Vec<Entrant> = c.chosen(entrants).cloned().collect();
        if chosen.is_empty() {
            continue;
        }
        let here = c.folder(out);
        harness::io::prepare_output_dir(&here)?;
        let adapted = c.apply(worlds);
        let v_max = worlds.first().map_or(0.5, |w| w.scenario.robot.v_max);
        let title = if c.is_ideal() { name.to_string() } else { format!("{name}, {}: {}", c.name, c.summary(v_max)) };
        let first = columns.is_empty();
        let here_options = executor::Options {
            progress: options.progress.as_ref().map(|_| format!("{name} {}", c.name)),
            ..options.clone()
        };
        let runs = run_all(&adapted, &chosen, &here_options)?;
        let md = write_runs(name, &title, &adapted, &chosen, &runs, &here)?;
        if first {
            ideal = md;
        }
        columns.push((c.name.clone(), chosen, runs));
    }
    let md = if columns.len() < 2 {
        String::new()
    } else {
        let table = conditions_table(&format!("{name}: the same entrants under each condition"), &columns);
        write_table(out, "conditions", &table)?
    };
    // The folder keeps only this run's tables and figures (and other commands' files).
    harness::io::settle_outputs(out, name)?;
    Ok((ideal, md))
}

/// One row per entrant that runs under a condition other than the ideal one: its success,
/// collision rate and score under each condition ("-" where it did not run).
#[must_use]
pub fn conditions_table(title: &str, columns: &[(String, Vec<Entrant>, Vec<Run>)]) -> Table {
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
        headers.extend([format!("{c} success"), format!("{c} collision"), format!("{c} score")]);
    }
    let refs: Vec<&str> = headers.iter().map(String::as_str).collect();
    let mut t = Table::new(title, &refs);
    for label in &labels {
        let mut row = vec![Cell::text(label.clone())];
        for (_, entrants, runs) in columns {
            let Some(k) = entrants.iter().position(|e| e.label() == *label) else {
                row.extend([Cell::text("-"), Cell::text("-"), Cell::text("-")]);
                continue;
            };
            let mine: Vec<&Run> = runs.iter().filter(|r| r.entrant == k).collect();
            let n = mine.len().max(1) as f64;
            let share = |f: &dyn Fn(&Run) -> bool| mine.iter().filter(|r| f(r)).count() as f64 / n;
            row.extend([
                Cell::real(share(&|r| r.metrics.outcome == world::Outcome::Reached), 3),
                Cell::real(share(&|r| r.metrics.outcome == world::Outcome::Collided), 3),
                Cell::real(mine.iter().map(|r| r.score).sum::<f64>() / n, 4),
            ]);
        }
        t.push(row);
    }
    t
}

#[cfg(test)]
mod tests {
    use world::{ObstacleSpec, Scenario, SimConfig, Simulator, Trace};

    use super::*;

    /// A robot that arrives on the step it collides: the obstacle's surface sits just past
    /// the edge of the success circle, on the robot's way.
    #[test]
    fn a_run_that_arrives_and_collides_on_the_same_step_scores_nothing() {
        let mut scenario = Scenario::report("arrive-and-collide", vec![ObstacleSpec::fixed(4.12, 0.0, 0.1)]);
        scenario.robot.position = [0.0, 0.0];
        scenario.robot.velocity = [0.0, 0.0];
        scenario.target.position = [5.0, 0.0];
        scenario.field = world::Field { left: -1.0, bottom: -2.0, right: 6.0, top: 2.0 };
        scenario.completion_tolerance = 1.0;
        let mut planner = world::planner::StraightLine;
        let mut trace = Trace::new();
        let result = Simulator::run(&scenario, &mut planner, SimConfig::default(), &mut trace);
        let metrics = world::metrics::MetricsWorkspace::new().metrics(&trace, &result, &scenario.robot.params());
        assert!(metrics.reached && metrics.collided, "{:?}", result.outcome);
        assert_eq!(result.arrival_step, result.first_collision_step, "not on the same step");
        let time = metrics.completion_time.expect("it arrived");
        assert!(score(true, time, 2.0) > 0.0, "the score it would have had");
        assert_eq!(run_scores(&metrics, 2.0), (0.0, 0.0));
    }
}
