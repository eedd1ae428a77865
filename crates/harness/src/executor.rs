//! The one runner of every study: jobs (scenario × planner × settings) run in parallel on
//! every core, their episodes handed to a [`Sink`] in job order.
//!
//! Jobs are numbered; a batch of them is computed in parallel while the batch before it is
//! handed to the sink, so the cores are not idle while rows are formatted and written. The
//! sink sees the episodes in index order whatever the number of threads, so a study's output
//! is the same bytes on 1 thread or 64, and a study that checkpoints after each batch can be
//! resumed from any batch boundary.

use std::borrow::Cow;
use std::io::IsTerminal;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

use anyhow::Context;
use rayon::prelude::*;
use world::metrics::{Metrics, MetricsWorkspace};
use world::{EpisodeResult, Planner, Scenario, SimBuffers, SimConfig, Simulator, Trace};

use crate::episode::{record_episode, Recording};
use crate::registry::Blueprint;

/// One episode to run: the scenario, the planner's checked configuration, the simulator's
/// options (the completion rule is the planner's), and whether to record it for figures.
#[derive(Debug)]
pub struct Job<'a> {
    pub scenario: Cow<'a, Scenario>,
    pub planner: Cow<'a, Blueprint>,
    pub sim: SimConfig,
    pub record: bool,
}

/// A finished job.
#[derive(Debug, Clone)]
pub struct Episode {
    /// The job's index.
    pub index: u64,
    pub result: EpisodeResult,
    pub metrics: Metrics,
    /// The whole episode, for jobs that asked to be recorded.
    pub recording: Option<Recording>,
}

/// A numbered list of jobs, made on demand so that a million of them cost no memory.
pub trait Jobs: Sync {
    /// How many jobs there are.
    fn count(&self) -> u64;
    /// Job `index`, `0 <= index < count()`.
    fn job(&self, index: u64) -> anyhow::Result<Job<'_>>;
}

/// Where episodes go, in job order.
pub trait Sink: Send {
    fn push(&mut self, episode: Episode) -> anyhow::Result<()>;
    /// After each batch: every job before `done` has been pushed.
    fn checkpoint(&mut self, _done: u64) -> anyhow::Result<()> {
        Ok(())
    }
}

/// Every episode into a vector.
impl Sink for Vec<Episode> {
    fn push(&mut self, episode: Episode) -> anyhow::Result<()> {
        Vec::push(self, episode);
        Ok(())
    }
}

/// How to run.
#[derive(Debug, Clone)]
pub struct Options {
    /// Worker threads; `None` for every core.
    pub threads: Option<usize>,
    /// Jobs per batch: the sink checkpoints after each.
    pub batch: u64,
    /// A progress bar on stderr (shown only on a terminal), with this label.
    pub progress: Option<String>,
    /// Counts finished episodes and can stop the run, for a caller on another thread (the
    /// Python package's progress bar and its Ctrl-C).
    pub monitor: Option<Arc<Monitor>>,
}

impl Default for Options {
    fn default() -> Self {
        Options { threads: None, batch: 2048, progress: None, monitor: None }
    }
}

/// What another thread can see of a run, and how it stops one: the episodes finished so far,
/// and a flag that makes every job not yet started fail with [`Interrupted`].
#[derive(Debug, Default)]
pub struct Monitor {
    done: AtomicU64,
    stop: AtomicBool,
}

impl Monitor {
    /// Episodes finished so far (in any order; the sink sees them in job order later).
    #[must_use]
    pub fn done(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }

    /// Asks the run to stop: the batch under way fails before its checkpoint, so a
    /// checkpointing sink keeps exactly the batches before it (a sweep resumes from there).
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    #[must_use]
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// The error of a run that its [`Monitor`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("interrupted")]
pub struct Interrupted;

/// What a worker thread keeps from one episode to the next, so that an episode after the
/// first allocates nothing: the trace, the metrics workspace (FFT plans, buffers), the
/// simulator's buffers, and the planners it built with their blueprints, which a later job of
/// the same blueprint resets rather than builds again ([`Planner::reset`] starts an episode
/// afresh; `tests/reuse.rs` checks that every registered planner gives the same episodes so).
#[derive(Default)]
pub struct Worker {
    pub trace: Trace,
    pub metrics: MetricsWorkspace,
    sim: SimBuffers,
    /// The planners most recently used first, at most [`Worker::PLANNERS`].
    planners: Vec<KeptPlanner>,
}

/// A planner a worker keeps, with the blueprint it was built from.
type KeptPlanner = (Blueprint, Box<dyn Planner + Send>);

impl std::fmt::Debug for Worker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let planner: Vec<String> = self.planners.iter().map(|(b, _)| b.label().to_string()).collect();
        f.debug_struct("Worker").field("planners", &planner).finish_non_exhaustive()
    }
}

impl Worker {
    /// How many planners a worker keeps: a sweep's planners, each with its settings, rarely
    /// number more, and each may hold grids of its own.
    pub const PLANNERS: usize = 16;

    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// A planner of `blueprint`, kept at the front: the one built for an earlier job of the
    /// same blueprint, or a new one.
    fn planner<'w>(planners: &'w mut Vec<KeptPlanner>, blueprint: &Blueprint) -> &'w mut Box<dyn Planner + Send> {
        match planners.iter().position(|(b, _)| b.same(blueprint)) {
            Some(k) => planners[..=k].rotate_right(1),
            None => {
                planners.truncate(Self::PLANNERS - 1);
                planners.insert(0, (blueprint.clone(), blueprint.build()));
            }
        }
        &mut planners[0].1
    }

    /// Runs one job.
    pub fn run(&mut self, job: &Job<'_>, index: u64) -> Episode {
        let sim = SimConfig { completion: job.planner.completion(), ..job.sim };
        if job.record {
            let mut planner = job.planner.build();
            let rec = record_episode(&job.scenario, &mut planner, sim);
            return Episode { index, result: rec.result, metrics: rec.metrics, recording: Some(rec) };
        }
        let Worker { trace, metrics: workspace, sim: buffers, planners } = self;
        let planner = Self::planner(planners, &job.planner);
        let result = Simulator::run_with(&job.scenario, planner, sim, trace, buffers);
        let metrics = workspace.metrics(trace, &result, &job.scenario.robot.params());
        Episode { index, result, metrics, recording: None }
    }
}

/// Runs one job with a thread's reusable buffers (a new planner: [`Worker`] keeps them).
pub fn run_job(job: &Job<'_>, trace: &mut Trace, workspace: &mut MetricsWorkspace, index: u64) -> Episode {
    let mut worker = Worker { trace: std::mem::take(trace), metrics: std::mem::take(workspace), ..Worker::default() };
    let episode = worker.run(job, index);
    (*trace, *workspace) = (worker.trace, worker.metrics);
    episode
}

fn progress_bar(options: &Options, range: &Range<u64>) -> Option<indicatif::ProgressBar> {
    let label = options.progress.as_ref()?;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(range.end);
    let template =
        format!("{label} {{bar:40}} {{pos}}/{{len}} episodes  {{per_sec}}  {{elapsed}} elapsed, {{eta}} left");
    bar.set_style(indicatif::ProgressStyle::with_template(&template).expect("a valid template"));
    bar.set_position(range.start);
    Some(bar)
}

type Batch = Vec<anyhow::Result<Episode>>;

thread_local! {
    static WORKER: std::cell::RefCell<Worker> = std::cell::RefCell::new(Worker::new());
}

/// Runs the jobs of `range` into `sink`, in order, and checkpoints after every batch.
pub fn execute<J: Jobs + ?Sized>(
    jobs: &J,
    range: Range<u64>,
    options: &Options,
    sink: &mut dyn Sink,
) -> anyhow::Result<()> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.unwrap_or(0))
        .build()
        .context("starting the worker threads")?;
    let bar = progress_bar(options, &range);
    let compute = |from: u64, to: u64| -> Batch {
        (from..to)
            .into_par_iter()
            .map(|i| {
                // One worker per thread of the pool, kept across batches: rayon's `map_init`
                // would make one anew for every split.
                if options.monitor.as_ref().is_some_and(|m| m.stopped()) {
                    return Err(anyhow::Error::new(Interrupted));
                }
                let episode = WORKER.with(|w| jobs.job(i).map(|job| w.borrow_mut().run(&job, i)));
                if let Some(m) = &options.monitor {
                    m.done.fetch_add(1, Ordering::Relaxed);
                }
                episode
            })
            .collect()
    };
    let mut hand_over = |episodes: Batch, end: u64| -> anyhow::Result<()> {
        for e in episodes {
            sink.push(e?)?;
        }
        sink.checkpoint(end)?;
        if let Some(b) = &bar {
            b.set_position(end);
        }
        Ok(())
    };
    let batch = options.batch.max(1);
    let mut pending: Option<(Batch, u64)> = None;
    let mut next = range.start;
    while next < range.end || pending.is_some() {
        let end = (next + batch).min(range.end);
        let (computed, handed) = pool.install(|| {
            rayon::join(
                || if next < end { compute(next, end) } else { Vec::new() },
                || pending.take().map_or(Ok(()), |(episodes, at)| hand_over(episodes, at)),
            )
        });
        handed?;
        if next < end {
            pending = Some((computed, end));
        }
        next = end;
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(())
}
