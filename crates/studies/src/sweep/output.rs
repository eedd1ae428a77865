//! A sweep's files: `episodes.csv` streamed in batches with a manifest, so that a killed run
//! resumes where it stopped; the summaries; shards and their merge.

use std::fs;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;
use harness::error::{input, input_in};
use harness::executor::{self, Episode, Sink};
use harness::io;
use reports::columns::{MetricRow, METRIC_COLUMNS};
use reports::table::{machine_name, Csv, Exporter, Markdown};
use serde::{Deserialize, Serialize};

use super::plan::{ShardJobs, Sweep};
use super::summary::{SummaryBuilder, SweepRow};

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

    /// How many of `total` cells are this shard's.
    #[must_use]
    pub fn cells(&self, total: u64) -> u64 {
        if total >= self.index {
            (total - self.index) / self.count + 1
        } else {
            0
        }
    }

    /// The sweep's cell index of this shard's `j`-th cell.
    #[must_use]
    pub fn cell(&self, j: u64) -> u64 {
        self.index - 1 + j * self.count
    }
}

/// Progress of a sweep on disk.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format: u32,
    /// The version of the program that wrote it (empty in manifests from before it was
    /// recorded): shards of different versions may not give the same rows.
    #[serde(default)]
    pub version: String,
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
    /// Progress and stopping from another thread ([`executor::Monitor`]).
    pub monitor: Option<std::sync::Arc<executor::Monitor>>,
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
            monitor: None,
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

/// The program version a manifest records.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// What to do when a write fails part way (a full disk, a quota): the rows written so far
/// are kept, and `--resume` continues from them.
fn write_failed(path: &Path) -> String {
    format!("{}: cannot write; free space and run the same command again with --resume to continue", path.display())
}

fn csv_writer() -> csv::Writer<Vec<u8>> {
    csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new())
}

impl Sweep {
    /// The columns of `episodes.csv`.
    fn columns(&self) -> Vec<String> {
        let mut cols: Vec<String> = vec!["cell".into(), "scenario".into(), "planner".into(), "profile".into()];
        cols.extend(self.axes.iter().map(|a| a.key.clone()));
        cols.extend(METRIC_COLUMNS.iter().map(|c| machine_name(c)));
        cols
    }

    /// The header line of `episodes.csv`.
    fn header(&self) -> String {
        let mut w = csv_writer();
        w.write_record(self.columns()).expect("memory");
        String::from_utf8(w.into_inner().expect("memory")).expect("UTF-8")
    }

    fn axis_keys(&self) -> Vec<String> {
        self.axes.iter().map(|a| a.key.clone()).collect()
    }

    /// The summary group of cell `c`: its planner and axis values, numbered.
    fn group_ordinal(&self, c: &super::plan::Cell) -> u64 {
        let axes = self.axes.iter().zip(c.digits.iter());
        axes.fold(c.planner as u64, |n, (a, d)| n * a.values.len() as u64 + *d as u64)
    }

    fn group_key(&self, c: &super::plan::Cell) -> Vec<String> {
        let label = self.planners[c.planner];
        let mut key = vec![label.planner_name().into_owned(), label.profile_name().to_string()];
        key.extend(self.axes.iter().zip(c.digits.iter()).map(|(a, d)| a.values[*d].text.clone()));
        key
    }

    /// Writes the row of cell `cell` into `out`, formatting through `buffer`.
    fn write_row(
        &self,
        out: &mut csv::Writer<Vec<u8>>,
        buffer: &mut String,
        cell: u64,
        c: &super::plan::Cell,
        metrics: &MetricRow,
    ) -> csv::Result<()> {
        use std::fmt::Write as _;
        let label = self.planners[c.planner];
        buffer.clear();
        let _ = write!(buffer, "{cell}");
        out.write_field(buffer.as_str())?;
        buffer.clear();
        self.write_scenario_name(buffer, c);
        out.write_field(buffer.as_str())?;
        out.write_field(label.planner_name().as_ref())?;
        out.write_field(label.profile_name())?;
        for (a, d) in self.axes.iter().zip(c.digits.iter()) {
            out.write_field(&a.values[*d].text)?;
        }
        let mut result = Ok(());
        metrics.write_fields(buffer, |f| {
            if result.is_ok() {
                result = out.write_field(f);
            }
        });
        result?;
        out.write_record(None::<&[u8]>)
    }
}

impl SweepRow {
    /// Reads a row of a file with `axes` axis columns.
    fn from_record(r: &csv::StringRecord, axes: usize) -> anyhow::Result<SweepRow> {
        let field = |i: usize| r.get(i).unwrap_or("").to_string();
        let cell = field(0).parse().with_context(|| format!("episodes.csv: not a cell number: {:?}", field(0)))?;
        let metrics = MetricRow::parse(r.iter().skip(4 + axes)).map_err(|e| anyhow::anyhow!("episodes.csv: {e}"))?;
        Ok(SweepRow {
            cell,
            scenario: field(1),
            planner: field(2),
            profile: field(3),
            axes: (4..4 + axes).map(field).collect(),
            metrics,
        })
    }
}

/// Rebuilds the summary from the first `bytes` of a partial file (the cells already done).
fn replay(path: &Path, bytes: u64, axes: &[String]) -> anyhow::Result<(SummaryBuilder, u64)> {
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
    let mut summary = SummaryBuilder::new(axes);
    let mut rows = 0;
    for r in rdr.records() {
        summary.push(&SweepRow::from_record(&r?, axes.len())?);
        rows += 1;
    }
    Ok((summary, rows))
}

/// The sink of a sweep run: rows to the partial file in batches, the summary, the manifest.
struct SweepSink<'a> {
    sweep: &'a Sweep,
    shard: Shard,
    out: &'a Path,
    file: fs::File,
    buffer: csv::Writer<Vec<u8>>,
    /// Where numbers are formatted before they go into `buffer`.
    text: String,
    summary: SummaryBuilder,
    manifest: Manifest,
}

impl Sink for SweepSink<'_> {
    fn push(&mut self, episode: Episode) -> anyhow::Result<()> {
        let cell = self.shard.cell(episode.index);
        let c = self.sweep.decode(cell);
        let metrics = MetricRow::from(&episode.metrics);
        self.summary.push_numbered(self.sweep.group_ordinal(&c), || self.sweep.group_key(&c), &metrics);
        self.sweep.write_row(&mut self.buffer, &mut self.text, cell, &c, &metrics)?;
        Ok(())
    }

    fn checkpoint(&mut self, done: u64) -> anyhow::Result<()> {
        let chunk = std::mem::replace(&mut self.buffer, csv_writer())
            .into_inner()
            .map_err(|e| anyhow::anyhow!("buffering rows: {e}"))?;
        let partial = self.out.join(PARTIAL);
        self.file.write_all(&chunk).with_context(|| write_failed(&partial))?;
        self.file.sync_data().with_context(|| write_failed(&partial))?;
        self.manifest.done = done;
        self.manifest.bytes += chunk.len() as u64;
        self.manifest.write(self.out).with_context(|| write_failed(&self.out.join("manifest.json")))
    }
}

/// Where a run starts: a fresh manifest, or the one of an interrupted run of the same sweep.
enum Start {
    Fresh(Manifest),
    Resumed(Manifest, SummaryBuilder),
    Complete(Manifest),
}

fn start(sweep: &Sweep, opts: &RunOptions, total: u64, partial: &Path) -> anyhow::Result<Start> {
    let digest = format!("{:016x}", sweep.digest);
    let fresh = Manifest {
        format: 1,
        version: VERSION.to_string(),
        sweep: sweep.name.clone(),
        digest: digest.clone(),
        shard: opts.shard,
        cells: total,
        done: 0,
        bytes: 0,
        complete: false,
    };
    let previous = if opts.resume { Manifest::read(&opts.out)? } else { None };
    match previous {
        Some(m) if m.complete && m.digest == digest && m.shard == opts.shard => Ok(Start::Complete(m)),
        Some(m) if m.digest != digest || m.shard != opts.shard => Err(input_in(
            &opts.out,
            format!(
                "holds a different sweep or shard (manifest {} {}/{}); remove it or run without --resume",
                m.sweep, m.shard.index, m.shard.count
            ),
        )),
        Some(m) => {
            let (summary, rows) = replay(partial, m.bytes, &sweep.axis_keys())?;
            if rows != m.done {
                anyhow::bail!(
                    "{}: holds {rows} rows, its manifest {}; start afresh without --resume",
                    partial.display(),
                    m.done
                );
            }
            Ok(Start::Resumed(m, summary))
        }
        None => Ok(Start::Fresh(fresh)),
    }
}

/// Runs (or resumes) a sweep into `opts.out`.
pub fn run(sweep: &Sweep, opts: &RunOptions) -> anyhow::Result<Outcome> {
    io::prepare_output_dir(&opts.out)?;
    let total = opts.shard.cells(sweep.cells());
    let partial_path = opts.out.join(PARTIAL);
    let (mut manifest, summary) = match start(sweep, opts, total, &partial_path)? {
        Start::Complete(m) => {
            // Nothing left to do: the outputs are already there.
            let summary = fs::read_to_string(opts.out.join("summary.md")).unwrap_or_default();
            return Ok(Outcome { cells: m.cells, resumed_from: m.cells, summary });
        }
        Start::Resumed(m, summary) => (m, summary),
        Start::Fresh(mut m) => {
            let header = sweep.header();
            let mut f = fs::File::create(&partial_path)
                .with_context(|| format!("{}: cannot create", partial_path.display()))?;
            f.write_all(header.as_bytes())?;
            f.sync_all()?;
            m.bytes = header.len() as u64;
            m.write(&opts.out)?;
            (m, SummaryBuilder::new(&sweep.axis_keys()))
        }
    };
    let resumed_from = manifest.done;
    let file = fs::OpenOptions::new()
        .append(true)
        .open(&partial_path)
        .with_context(|| format!("{}: cannot open", partial_path.display()))?;
    let mut sink = SweepSink {
        sweep,
        shard: opts.shard,
        out: &opts.out,
        file,
        buffer: csv_writer(),
        text: String::new(),
        summary,
        manifest,
    };
    let options = executor::Options {
        threads: opts.threads,
        batch: opts.batch,
        progress: opts.progress.then(|| format!("sweep {}", sweep.name)),
        monitor: opts.monitor.clone(),
    };
    executor::execute(&ShardJobs { sweep, shard: opts.shard }, resumed_from..total, &options, &mut sink)?;
    drop(sink.file);
    manifest = sink.manifest;
    finish(&opts.out, &partial_path, &sink.summary, &sweep.name, &mut manifest)?;
    let summary = fs::read_to_string(opts.out.join("summary.md"))?;
    Ok(Outcome { cells: total, resumed_from, summary })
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
    let (md, csv) = (out.join("summary.md"), out.join("summary.csv"));
    io::write_atomic(&md, readable.as_bytes()).with_context(|| write_failed(&md))?;
    io::write_atomic(&csv, Csv.render(&summary.table()).as_bytes()).with_context(|| write_failed(&csv))?;
    let f = fs::File::open(partial)?;
    f.sync_all()?;
    fs::rename(partial, out.join("episodes.csv")).with_context(|| format!("{}: cannot rename", partial.display()))?;
    manifest.complete = true;
    manifest.write(out)
}

/// The manifests of the shard folders, checked to be every shard of one sweep, finished.
fn shard_manifests(shard_dirs: &[PathBuf]) -> anyhow::Result<Vec<Manifest>> {
    if shard_dirs.is_empty() {
        return Err(input("merge: name the shard folders"));
    }
    let mut manifests = Vec::new();
    for d in shard_dirs {
        let m = Manifest::read(d)?.ok_or_else(|| input_in(d, "no manifest.json: not a sweep output"))?;
        if !m.complete {
            let why =
                format!("shard {}/{} is not finished ({} of {} cells)", m.shard.index, m.shard.count, m.done, m.cells);
            return Err(input_in(d, why));
        }
        manifests.push(m);
    }
    let (first, n) = (&manifests[0], manifests[0].shard.count);
    for (m, d) in manifests.iter().zip(shard_dirs).skip(1) {
        if m.digest != first.digest || m.sweep != first.sweep {
            return Err(input_in(
                d,
                format!(
                    "holds shard {}/{} of sweep `{}` (definition {}), but {} holds sweep `{}` (definition {}): merge shards of one sweep",
                    m.shard.index, m.shard.count, m.sweep, m.digest, shard_dirs[0].display(), first.sweep, first.digest
                ),
            ));
        }
        if m.version != first.version {
            let v = |x: &str| if x.is_empty() { "an unrecorded version".to_string() } else { format!("version {x}") };
            return Err(input_in(
                d,
                format!(
                    "was written by {} of the program, but {} by {}: run every shard with one version",
                    v(&m.version),
                    shard_dirs[0].display(),
                    v(&first.version)
                ),
            ));
        }
        if m.shard.count != n {
            return Err(input_in(
                d,
                format!(
                    "is shard {}/{}, but {} is one of {n}: merge shards of one count",
                    m.shard.index,
                    m.shard.count,
                    shard_dirs[0].display()
                ),
            ));
        }
    }
    for (i, (m, d)) in manifests.iter().zip(shard_dirs).enumerate() {
        if let Some(other) = manifests[..i].iter().zip(shard_dirs).find(|(o, _)| o.shard.index == m.shard.index) {
            return Err(input_in(
                d,
                format!("is shard {}/{n} again: {} holds it too", m.shard.index, other.1.display()),
            ));
        }
    }
    let missing: Vec<String> =
        (1..=n).filter(|k| !manifests.iter().any(|m| m.shard.index == *k)).map(|k| format!("{k}/{n}")).collect();
    if !missing.is_empty() {
        return Err(input(format!(
            "merge: shard {} missing: need each of the shards 1/{n} .. {n}/{n} exactly once",
            missing.join(", ")
        )));
    }
    Ok(manifests)
}

/// Joins the outputs of the shards `1/N .. N/N` of one sweep into `out`: the same bytes as one
/// unsharded run.
pub fn merge(out: &Path, shard_dirs: &[PathBuf]) -> anyhow::Result<u64> {
    let manifests = shard_manifests(shard_dirs)?;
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
    let axes: Vec<String> =
        header.iter().skip(4).take(header.len().saturating_sub(4 + METRIC_COLUMNS.len())).map(String::from).collect();
    let mut summary = SummaryBuilder::new(&axes);
    let partial = out.join(PARTIAL);
    let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_path(&partial)?;
    w.write_record(&header)?;
    // Shard k holds cells k-1, k-1+N, ...: taking one row from each in turn restores the order.
    let mut iters: Vec<_> = readers.iter_mut().map(|r| r.records()).collect();
    let mut order: Vec<usize> = (0..manifests.len()).collect();
    order.sort_by_key(|&i| manifests[i].shard.index);
    let mut cells = 0;
    'outer: loop {
        for &i in &order {
            let Some(rec) = iters[i].next() else { break 'outer };
            let rec = rec?;
            let row = SweepRow::from_record(&rec, axes.len())?;
            if row.cell != cells {
                anyhow::bail!("merge: expected cell {cells}, found {:?} in {}", rec.get(0), shard_dirs[i].display());
            }
            summary.push(&row);
            w.write_record(&rec)?;
            cells += 1;
        }
    }
    if iters.iter_mut().any(|it| it.next().is_some()) {
        anyhow::bail!("merge: the shards hold uneven numbers of rows");
    }
    w.flush()?;
    drop(w);
    let bytes = fs::File::open(&partial)?.seek(std::io::SeekFrom::End(0))?;
    let m0 = &manifests[0];
    let mut manifest = Manifest {
        format: 1,
        version: m0.version.clone(),
        sweep: m0.sweep.clone(),
        digest: m0.digest.clone(),
        shard: Shard::ALL,
        cells,
        done: cells,
        bytes,
        complete: false,
    };
    finish(out, &partial, &summary, &m0.sweep.clone(), &mut manifest)?;
    Ok(cells)
}
