//! What each world allows: the earliest arrival of a robot that knows every obstacle's future
//! (`spacetime::hindsight`), under both readings of the grid, and that path followed by the
//! simulator's robot under its acceleration limit and the swept collision test.
//!
//! No planner sees the future, so the first two columns bound what any entrant can reach; the
//! third shows the bound is met by a real robot, not only on the grid.

use std::path::Path;

use rayon::prelude::*;
use reports::table::{Cell, Table};
pub use spacetime::HindsightConfig;
use spacetime::{hindsight, Bound, PathFollower};
use world::{Outcome, SimConfig, Simulator, Trace, VelocityControl};

use super::run::write_table;
use super::worlds::{score, score_2022, World};

/// One world's answers.
#[derive(Debug, Clone, PartialEq)]
pub struct HindsightRow {
    pub world: u32,
    pub t_opt: f64,
    /// Earliest arrival, s, under the optimistic and the conservative reading.
    pub optimistic: Option<f64>,
    pub conservative: Option<f64>,
    /// The conservative path followed in the simulator.
    pub followed: Option<Outcome>,
    pub followed_time: Option<f64>,
    pub followed_clearance: Option<f64>,
}

/// Every world's answers, in the order of `worlds` (the worlds run in parallel).
#[must_use]
pub fn hindsight_rows(worlds: &[World], config: &HindsightConfig) -> Vec<HindsightRow> {
    worlds
        .par_iter()
        .map(|w| {
            let s = &w.scenario;
            let optimistic = hindsight(s, Bound::Optimistic, config).arrival;
            let path = hindsight(s, Bound::Conservative, config);
            let (mut followed, mut followed_time, mut followed_clearance) = (None, None, None);
            if path.arrival.is_some() {
                let mut follower = VelocityControl::new(PathFollower::new(&path));
                let r = Simulator::run(s, &mut follower, SimConfig::default(), &mut Trace::new());
                followed = Some(r.outcome);
                followed_time = r.arrival_step.map(|k| k as f64 * s.dt);
                followed_clearance = r.min_clearance;
            }
            HindsightRow {
                world: w.id,
                t_opt: w.t_opt,
                optimistic,
                conservative: path.arrival,
                followed,
                followed_time,
                followed_clearance,
            }
        })
        .collect()
}

/// Per world.
#[must_use]
pub fn world_table(rows: &[HindsightRow]) -> Table {
    let mut t = Table::new(
        "hindsight: every world",
        &[
            "world",
            "optimistic arrival s",
            "conservative arrival s",
            "followed outcome",
            "followed time s",
            "followed min clearance m",
        ],
    );
    for r in rows {
        t.push(vec![
            Cell::Int(u64::from(r.world)),
            Cell::opt(r.optimistic, 2),
            Cell::opt(r.conservative, 2),
            Cell::text(r.followed.map_or("-", Outcome::as_str)),
            Cell::opt(r.followed_time, 2),
            Cell::opt(r.followed_clearance, 3),
        ]);
    }
    t
}

/// Over all worlds: each reading's success and score, with reached and collided beside them.
#[must_use]
pub fn overall_table(rows: &[HindsightRow], config: &HindsightConfig) -> Table {
    let mut t = Table::new(
        format!(
            "hindsight: over {} worlds (cells of {} m; layers {} s apart, the optimistic reading's a cell's travel)",
            rows.len(),
            config.cell,
            config.layer_dt
        ),
        &["reading", "worlds", "success", "collision", "mean time s", "score", "score 4x (2022-23)"],
    );
    let n = rows.len() as f64;
    let mut line = |name: &str, times: Vec<Option<f64>>, collided: usize| {
        let reached: Vec<(f64, f64)> = times.iter().zip(rows).filter_map(|(t, r)| t.map(|t| (t, r.t_opt))).collect();
        let mean = |f: &dyn Fn(f64, f64) -> f64| reached.iter().map(|&(t, o)| f(t, o)).sum::<f64>() / n;
        let mean_time = if reached.is_empty() {
            None
        } else {
            Some(reached.iter().map(|r| r.0).sum::<f64>() / reached.len() as f64)
        };
        t.push(vec![
            Cell::text(name),
            Cell::Int(rows.len() as u64),
            Cell::real(reached.len() as f64 / n, 3),
            Cell::real(collided as f64 / n, 3),
            Cell::opt(mean_time, 2),
            Cell::real(mean(&|t, o| score(true, t, o)), 4),
            Cell::real(mean(&|t, o| score_2022(true, t, o)), 4),
        ]);
    };
    line("optimistic bound (grid)", rows.iter().map(|r| r.optimistic).collect(), 0);
    line("conservative bound (grid)", rows.iter().map(|r| r.conservative).collect(), 0);
    let followed = rows.iter().map(|r| r.followed_time.filter(|_| r.followed == Some(Outcome::Reached))).collect();
    line(
        "conservative path followed (simulator)",
        followed,
        rows.iter().filter(|r| r.followed == Some(Outcome::Collided)).count(),
    );
    t
}

/// Runs the bound on `worlds` and writes `hindsight.{md,csv}` and `hindsight-worlds.{md,csv}`
/// into `out`; returns the overall table as Markdown.
pub fn run_and_write(worlds: &[World], config: &HindsightConfig, out: &Path) -> anyhow::Result<String> {
    let rows = hindsight_rows(worlds, config);
    let per_world = world_table(&rows);
    let overall = overall_table(&rows, config);
    write_table(out, "hindsight-worlds", &per_world)?;
    write_table(out, "hindsight", &overall)
}
