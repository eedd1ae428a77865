//! The metric columns every results table carries, reached and collided beside the times,
//! and the per-step trace as CSV.

use std::fmt::Write as _;

use world::metrics::Metrics;
use world::Trace;

use crate::table::Cell;

/// The metric columns, in table order.
pub const METRIC_COLUMNS: &[&str] = &[
    "outcome",
    "reached",
    "collided",
    "completion time s",
    "steps",
    "path length m",
    "average speed m/s",
    "min clearance m",
    "LDLJ",
    "SPARC",
    "speed peaks",
    "acceleration reversals",
    "time outside s",
    "infeasible safety steps",
];

/// The cells for [`METRIC_COLUMNS`].
#[must_use]
pub fn metric_cells(m: &Metrics) -> Vec<Cell> {
    MetricRow::from(m).cells()
}

/// A trace as CSV: one row per step.
#[must_use]
pub fn trace_csv(trace: &Trace) -> String {
    let mut out = String::from("step,t,x,y,vx,vy,ax,ay,tau_x,tau_y,speed,distance_to_target,clearance,flags\n");
    for r in &trace.records {
        let clearance = r.clearance.map(|c| c.to_string()).unwrap_or_default();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.step,
            r.t,
            r.position.x,
            r.position.y,
            r.velocity.x,
            r.velocity.y,
            r.acceleration.x,
            r.acceleration.y,
            r.tau.x,
            r.tau.y,
            r.velocity.norm(),
            r.distance_to_target,
            clearance,
            r.flags.0
        );
    }
    out
}

/// The values of [`METRIC_COLUMNS`] for one episode, typed: what a results file holds and
/// reads back. Every real is `None` where the table shows no value (not reached, no obstacle,
/// not finite), so that a row read back from a file equals the row written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetricRow {
    pub outcome: world::Outcome,
    pub reached: bool,
    pub collided: bool,
    pub completion_time: Option<f64>,
    pub steps: u64,
    pub path_length: Option<f64>,
    pub average_speed: Option<f64>,
    pub min_clearance: Option<f64>,
    pub ldlj: Option<f64>,
    pub sparc: Option<f64>,
    pub speed_peaks: u64,
    pub acceleration_reversals: u64,
    pub time_outside: Option<f64>,
    pub infeasible_steps: u64,
}

fn finite(x: Option<f64>) -> Option<f64> {
    x.filter(|v| v.is_finite())
}

impl From<&Metrics> for MetricRow {
    fn from(m: &Metrics) -> Self {
        MetricRow {
            outcome: m.outcome,
            reached: m.reached,
            collided: m.collided,
            completion_time: finite(m.completion_time),
            steps: m.steps,
            path_length: finite(Some(m.path_length)),
            average_speed: finite(Some(m.average_speed)),
            min_clearance: finite(m.min_clearance),
            ldlj: finite(m.ldlj),
            sparc: finite(m.sparc),
            speed_peaks: u64::from(m.speed_peaks),
            acceleration_reversals: u64::from(m.acceleration_reversals),
            time_outside: finite(Some(m.time_outside_field)),
            infeasible_steps: u64::from(m.infeasible_steps),
        }
    }
}

impl MetricRow {
    /// The cells for [`METRIC_COLUMNS`].
    #[must_use]
    pub fn cells(&self) -> Vec<Cell> {
        vec![
            Cell::text(self.outcome.as_str()),
            Cell::Bool(self.reached),
            Cell::Bool(self.collided),
            Cell::opt(self.completion_time, 3),
            Cell::Int(self.steps),
            Cell::opt(self.path_length, 3),
            Cell::opt(self.average_speed, 3),
            Cell::opt(self.min_clearance, 3),
            Cell::opt(self.ldlj, 2),
            Cell::opt(self.sparc, 3),
            Cell::Int(self.speed_peaks),
            Cell::Int(self.acceleration_reversals),
            Cell::opt(self.time_outside, 3),
            Cell::Int(self.infeasible_steps),
        ]
    }

    /// Hands each machine-readable field (as [`Cell::raw`] writes it) to `emit`, in column
    /// order, formatting into `buffer` instead of allocating a string per field.
    pub fn write_fields(&self, buffer: &mut String, mut emit: impl FnMut(&str)) {
        use std::fmt::Write as _;
        enum F<'a> {
            Text(&'a str),
            Real(Option<f64>),
            Int(u64),
        }
        let flag = |b: bool| F::Text(if b { "1" } else { "0" });
        let fields = [
            F::Text(self.outcome.as_str()),
            flag(self.reached),
            flag(self.collided),
            F::Real(self.completion_time),
            F::Int(self.steps),
            F::Real(self.path_length),
            F::Real(self.average_speed),
            F::Real(self.min_clearance),
            F::Real(self.ldlj),
            F::Real(self.sparc),
            F::Int(self.speed_peaks),
            F::Int(self.acceleration_reversals),
            F::Real(self.time_outside),
            F::Int(self.infeasible_steps),
        ];
        for f in fields {
            buffer.clear();
            match f {
                F::Text(t) => buffer.push_str(t),
                F::Real(Some(v)) => {
                    let _ = write!(buffer, "{v}");
                }
                F::Real(None) => {}
                F::Int(i) => {
                    let _ = write!(buffer, "{i}");
                }
            }
            emit(buffer);
        }
    }

    /// Reads the machine-readable fields of [`METRIC_COLUMNS`], in that order.
    pub fn parse<'a>(fields: impl IntoIterator<Item = &'a str>) -> Result<MetricRow, String> {
        let f: Vec<&str> = fields.into_iter().collect();
        if f.len() != METRIC_COLUMNS.len() {
            return Err(format!("expected {} metric fields, got {}", METRIC_COLUMNS.len(), f.len()));
        }
        let real = |i: usize| -> Result<Option<f64>, String> {
            if f[i].is_empty() {
                return Ok(None);
            }
            f[i].parse().map(Some).map_err(|_| format!("{}: not a number: {:?}", METRIC_COLUMNS[i], f[i]))
        };
        let int = |i: usize| f[i].parse::<u64>().map_err(|_| format!("{}: not a count: {:?}", METRIC_COLUMNS[i], f[i]));
        let flag = |i: usize| match f[i] {
            "1" => Ok(true),
            "0" => Ok(false),
            other => Err(format!("{}: not 0 or 1: {other:?}", METRIC_COLUMNS[i])),
        };
        let outcome = match f[0] {
            "reached" => world::Outcome::Reached,
            "collided" => world::Outcome::Collided,
            "timed_out" => world::Outcome::TimedOut,
            other => return Err(format!("outcome: unknown {other:?}")),
        };
        Ok(MetricRow {
            outcome,
            reached: flag(1)?,
            collided: flag(2)?,
            completion_time: real(3)?,
            steps: int(4)?,
            path_length: real(5)?,
            average_speed: real(6)?,
            min_clearance: real(7)?,
            ldlj: real(8)?,
            sparc: real(9)?,
            speed_peaks: int(10)?,
            acceleration_reversals: int(11)?,
            time_outside: real(12)?,
            infeasible_steps: int(13)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_metric_row_reads_back_what_it_wrote() {
        let row = MetricRow {
            outcome: world::Outcome::Reached,
            reached: true,
            collided: false,
            completion_time: Some(2.28125),
            steps: 73,
            path_length: Some(6.270_123_456_789_1),
            average_speed: Some(2.75),
            min_clearance: None,
            ldlj: Some(-5.816_36),
            sparc: Some(-1.85),
            speed_peaks: 2,
            acceleration_reversals: 5,
            time_outside: Some(0.0),
            infeasible_steps: 3,
        };
        let raw: Vec<String> = row.cells().iter().map(Cell::raw).collect();
        assert_eq!(MetricRow::parse(raw.iter().map(String::as_str)).unwrap(), row);
        let mut written = Vec::new();
        row.write_fields(&mut String::new(), |f| written.push(f.to_string()));
        assert_eq!(written, raw, "the allocation-free writer writes what the cells do");
        assert!(MetricRow::parse(["reached"]).is_err());
    }
}
