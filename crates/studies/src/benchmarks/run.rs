//! Running a benchmark through the harness: every world with every entrant, each for its
//! trials, and the tables and figures of the runs.

use std::borrow::Cow;
use std::path::Path;

use harness::episode::Recording;
use harness::executor::{self, Episode, Job, Jobs};
use harness::registry::Blueprint;
use reports::table::{Csv, Exporter, Markdown, Table};
use world::metrics::Metrics;
use world::SimConfig;

use super::conditions::{Condition, SensingModel};
use super::entrants::Entrant;
use super::protocol::{ClockChoice, Parts, Protocol};
use super::tables::{conditions_table, overall_table, paired_table, validation_table, world_table, Column};
use super::tracking;
use super::worlds::{score, score_2022, score_ceiling_on, World, TIME_LIMIT};

/// One benchmark run.
#[derive(Debug, Clone)]
pub struct Run {
    pub world: u32,
    /// The trial (0: the world as it is; [`super::protocol::TrialVariation`]).
    pub trial: u32,
    /// The entrant's index.
    pub entrant: usize,
    pub metrics: Metrics,
    /// The challenge's score on its 2024 scale (lower clip 2·t_opt) and its 2022-23 one (4·t_opt).
    pub score: f64,
    pub score_2022: f64,
    /// The best score the robot's top speed allows in this world (2024 scale, on the clock).
    pub ceiling: f64,
    pub t_opt: f64,
}

/// One job: a world, an entrant, a trial.
#[derive(Debug, Clone, Copy)]
struct Slot {
    world: usize,
    entrant: usize,
    trial: u32,
}

/// Every world with every entrant, each for its trials, in world, entrant, trial order.
struct Benchmark<'a> {
    worlds: &'a [World],
    blueprints: Vec<Blueprint>,
    slots: Vec<Slot>,
    protocol: &'a Protocol,
}

impl Jobs for Benchmark<'_> {
    fn count(&self) -> u64 {
        self.slots.len() as u64
    }

    fn job(&self, index: u64) -> anyhow::Result<Job<'_>> {
        let slot = self.slots[index as usize];
        let world = &self.worlds[slot.world];
        let (scenario, control_delay_steps) = match self.protocol.variation.trial(world, slot.trial)? {
            None => (Cow::Borrowed(&world.scenario), 0),
            Some(t) => (Cow::Owned(t.scenario), t.control_delay_steps),
        };
        let sim = SimConfig { clock: self.protocol.clock.clock(), control_delay_steps, ..SimConfig::default() };
        Ok(Job { scenario, planner: Cow::Borrowed(&self.blueprints[slot.entrant]), sim, record: false })
    }
}

/// The trials of `entrant` on `world`: its own on a validation world (every world without a
/// split), trial 0 alone on a tuning world.
fn trials_on(entrant: &Entrant, world: &World, split: Option<&Parts>) -> u32 {
    if split.is_none_or(|s| s.is_validation(world.id)) {
        entrant.trials
    } else {
        1
    }
}

/// The episodes [`run_all`] runs.
#[must_use]
pub fn episode_count(worlds: &[World], entrants: &[Entrant], split: Option<&Parts>) -> u64 {
    worlds.iter().map(|w| entrants.iter().map(|e| u64::from(trials_on(e, w, split))).sum::<u64>()).sum()
}

/// Runs every world with every entrant, each for its trials (on the validation worlds of
/// `split`; trial 0 alone on its tuning worlds), in parallel (threads, progress and monitor
/// from `options`); results in world, entrant, trial order.
pub fn run_all(
    worlds: &[World],
    entrants: &[Entrant],
    protocol: &Protocol,
    split: Option<&Parts>,
    options: &executor::Options,
) -> anyhow::Result<Vec<Run>> {
    let blueprints = entrants.iter().map(Entrant::blueprint).collect::<anyhow::Result<Vec<_>>>()?;
    let slots: Vec<Slot> = worlds
        .iter()
        .enumerate()
        .flat_map(|(world, w)| {
            entrants.iter().enumerate().flat_map(move |(entrant, e)| {
                (0..trials_on(e, w, split)).map(move |trial| Slot { world, entrant, trial })
            })
        })
        .collect();
    let bench = Benchmark { worlds, blueprints, slots, protocol };
    let mut episodes: Vec<Episode> = Vec::new();
    executor::execute(&bench, 0..bench.count(), options, &mut episodes)?;
    Ok(episodes
        .into_iter()
        .map(|e| {
            let slot = bench.slots[e.index as usize];
            let w = &worlds[slot.world];
            let (score, score_2022) = run_scores(&e.metrics, w.t_opt);
            let robot = &w.scenario.robot;
            Run {
                world: w.id,
                trial: slot.trial,
                entrant: slot.entrant,
                metrics: e.metrics,
                score,
                score_2022,
                ceiling: score_ceiling_on(w, robot.v_max, robot.a_max, protocol.clock),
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

/// Records one run again (trial `trial` of `world`, as `protocol` makes it), for a figure or
/// a replay.
pub fn record(world: &World, entrant: &Entrant, protocol: &Protocol, trial: u32) -> anyhow::Result<Recording> {
    let blueprint = entrant.blueprint()?;
    let (scenario, control_delay_steps) = match protocol.variation.trial(world, trial)? {
        None => (Cow::Borrowed(&world.scenario), 0),
        Some(t) => (Cow::Owned(t.scenario), t.control_delay_steps),
    };
    let job = Job {
        scenario,
        planner: Cow::Owned(blueprint),
        sim: SimConfig { clock: protocol.clock.clock(), control_delay_steps, ..SimConfig::default() },
        record: true,
    };
    let episode = executor::run_job(&job, &mut world::Trace::new(), &mut world::metrics::MetricsWorkspace::new(), 0);
    Ok(episode.recording.expect("asked to record"))
}

/// The best and the worst world of an entrant (its trial-0 runs): the highest score, and the
/// lowest score with the robot left furthest from the goal.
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

fn write_figures(
    name: &str,
    worlds: &[World],
    entrants: &[Entrant],
    runs: &[Run],
    protocol: &Protocol,
    out: &Path,
) -> anyhow::Result<()> {
    let figures = out.join("figures");
    harness::io::prepare_output_dir(&figures)?;
    for (k, e) in entrants.iter().enumerate() {
        let mine: Vec<&Run> = runs.iter().filter(|r| r.entrant == k && r.trial == 0).collect();
        for (which, id) in best_and_worst(&mine) {
            let Some(run) = mine.iter().find(|r| Some(r.world) == id) else { continue };
            let Some(w) = worlds.iter().find(|w| w.id == run.world) else { continue };
            let rec = record(w, e, protocol, 0)?;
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

/// The entrants that run under `c`, each with its trials there.
#[must_use]
pub fn entrants_under(c: &Condition, entrants: &[Entrant], protocol: &Protocol) -> Vec<Entrant> {
    c.chosen(entrants).map(|e| Entrant { trials: protocol.trials_of(c, &e.label()), ..e.clone() }).collect()
}

/// How a run was made, for table titles: the trials, the clock and the split.
fn protocol_note(entrants: &[Entrant], protocol: &Protocol) -> String {
    let (lo, hi) = entrants.iter().fold((u32::MAX, 0), |(lo, hi), e| (lo.min(e.trials), hi.max(e.trials)));
    let trials = match (lo, hi) {
        (1, 1) => "1 trial per world".to_string(),
        (a, b) if a == b => format!("{a} trials per validation world"),
        (a, b) => format!("{a} to {b} trials per validation world"),
    };
    let clock = match protocol.clock {
        ClockChoice::Challenge => "the challenge's clock",
        ClockChoice::Episode => "the episode's clock",
    };
    format!("{trials}, {clock}")
}

/// Writes the tables and figures of `runs` into `out`; `title` heads the tables.
#[allow(clippy::too_many_arguments)] // one condition's parts, each used once; a struct would only rename them
fn write_runs(
    name: &str,
    title: &str,
    worlds: &[World],
    entrants: &[Entrant],
    runs: &[Run],
    protocol: &Protocol,
    split: Option<&Parts>,
    out: &Path,
) -> anyhow::Result<String> {
    let mut note = protocol_note(entrants, protocol);
    if let Some(s) = split {
        note = format!("{note}; {}", s.describe());
    }
    let per_world = world_table(&format!("{title}: every world ({note})"), runs, entrants, split);
    let overall = overall_table(&format!("{title}: over {} worlds ({note})", worlds.len()), runs, entrants, split);
    write_table(out, "worlds", &per_world)?;
    let overall_md = write_table(out, "overall", &overall)?;
    write_figures(name, worlds, entrants, runs, protocol, out)?;
    Ok(overall_md)
}

/// Under a costmap condition: `tracking.{md,csv}`, the tracker against the truth with each
/// headline entrant driving (the first entrant when the condition names none).
fn write_tracking(
    title: &str,
    c: &Condition,
    worlds: &[World],
    chosen: &[Entrant],
    protocol: &Protocol,
    out: &Path,
) -> anyhow::Result<()> {
    let mut drivers: Vec<&Entrant> = chosen.iter().filter(|e| c.headline.contains(&e.label())).collect();
    if drivers.is_empty() {
        drivers.extend(chosen.first());
    }
    let mut rows = Vec::new();
    for e in drivers {
        rows.push((e.label(), tracking::evaluate_all(worlds, e, protocol)?));
    }
    let note = format!(
        "trial 0 of {} worlds; movers within {} m and in the lidar's view; CLEAR MOT, matches within {} m",
        worlds.len(),
        tracking::RANGE,
        tracking::THRESHOLD
    );
    write_table(
        out,
        "tracking",
        &tracking::tracking_table(&format!("{title}: the tracker against the truth ({note})"), &rows),
    )?;
    Ok(())
}

/// Writes `table` as `out/STEM.md` and `out/STEM.csv`, each atomically; returns the Markdown.
pub(crate) fn write_table(out: &Path, stem: &str, table: &Table) -> anyhow::Result<String> {
    let md = Markdown { heading: 1 }.render(table);
    harness::io::write_atomic(&out.join(format!("{stem}.md")), md.as_bytes())?;
    harness::io::write_atomic(&out.join(format!("{stem}.csv")), Csv.render(table).as_bytes())?;
    Ok(md)
}

/// Runs a benchmark under every condition: the ideal one (and a `custom` one from the command
/// line) into `out`, each other into `out/NAME`, with its own entrants, and, when more than one
/// ran, `conditions.{md,csv}` side by side; with a split, `validation.{md,csv}` (every
/// condition's entrants on the validation worlds) and `paired.{md,csv}` (the top entrants of
/// each condition compared world by world). Returns the first condition's `overall.md` and
/// the side-by-side table; what an earlier run of `name` wrote into `out` and this one did not
/// is removed ([`harness::io::settle_outputs`]). `options` gives the threads and the monitor;
/// its progress label, when set, is replaced by the benchmark's and the condition's names.
pub fn run_conditions(
    name: &str,
    worlds: &[World],
    entrants: &[Entrant],
    conditions: &[Condition],
    protocol: &Protocol,
    out: &Path,
    options: &executor::Options,
) -> anyhow::Result<(String, String)> {
    let mut ideal = String::new();
    let mut columns: Vec<Column> = Vec::new();
    let parts = protocol.split.map(|s| s.resolve(worlds));
    let split = parts.as_ref();
    let running = conditions.iter().filter(|c| c.chosen(entrants).next().is_some()).count();
    for c in conditions {
        let chosen = entrants_under(c, entrants, protocol);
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
            progress: options.progress.as_ref().map(|_| format!("{name} {} ({}/{running})", c.name, columns.len() + 1)),
            ..options.clone()
        };
        let runs = run_all(&adapted, &chosen, protocol, split, &here_options)?;
        let md = write_runs(name, &title, &adapted, &chosen, &runs, protocol, split, &here)?;
        if c.sensing == SensingModel::LidarCostmap {
            write_tracking(&title, c, &adapted, &chosen, protocol, &here)?;
        }
        if first {
            ideal = md;
        }
        columns.push((c.name.clone(), chosen, runs));
    }
    let md = if columns.len() < 2 {
        String::new()
    } else {
        let table = conditions_table(&format!("{name}: the same entrants under each condition"), &columns, split);
        write_table(out, "conditions", &table)?
    };
    if let Some(s) = split {
        let note = s.describe();
        write_table(
            out,
            "validation",
            &validation_table(&format!("{name}: the validation worlds ({note})"), &columns, split),
        )?;
        let title =
            format!("{name}: the top entrants of each condition, paired world by world on the validation worlds");
        write_table(out, "paired", &paired_table(&title, &columns, split))?;
    }
    // The folder keeps only this run's tables and figures (and other commands' files).
    harness::io::settle_outputs(out, name)?;
    Ok((ideal, md))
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
