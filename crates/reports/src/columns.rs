//! The metric columns every results table carries, reached and collided beside the times,
//! and the per-step trace columns, each listed once: a column's header, its key in Python,
//! how it is shown and read back, and where its value comes from. The tables, the CSV writer
//! and reader, and the Python package all follow these lists, so that adding a column is one
//! entry.

use std::fmt::Write as _;

use world::metrics::Metrics;
use world::{StepRecord, Trace};

use crate::table::Cell;

/// One value of a column: what a table cell, a CSV field and a Python value are made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value<'a> {
    Text(&'a str),
    Flag(bool),
    Count(u64),
    /// `None` where the table shows no value.
    Real(Option<f64>),
}

/// How a column's type becomes a [`Value`] and is read back from its CSV field.
trait Field: Sized {
    fn value(&self) -> Value<'_>;
    fn read(text: &str, column: &str) -> Result<Self, String>;
}

impl Field for world::Outcome {
    fn value(&self) -> Value<'_> {
        Value::Text(self.as_str())
    }
    fn read(text: &str, column: &str) -> Result<Self, String> {
        match text {
            "reached" => Ok(world::Outcome::Reached),
            "collided" => Ok(world::Outcome::Collided),
            "timed_out" => Ok(world::Outcome::TimedOut),
            other => Err(format!("{column}: unknown {other:?}")),
        }
    }
}

impl Field for bool {
    fn value(&self) -> Value<'_> {
        Value::Flag(*self)
    }
    fn read(text: &str, column: &str) -> Result<Self, String> {
        match text {
            "1" => Ok(true),
            "0" => Ok(false),
            other => Err(format!("{column}: not 0 or 1: {other:?}")),
        }
    }
}

impl Field for u64 {
    fn value(&self) -> Value<'_> {
        Value::Count(*self)
    }
    fn read(text: &str, column: &str) -> Result<Self, String> {
        text.parse().map_err(|_| format!("{column}: not a count: {text:?}"))
    }
}

impl Field for Option<f64> {
    fn value(&self) -> Value<'_> {
        Value::Real(*self)
    }
    fn read(text: &str, column: &str) -> Result<Self, String> {
        if text.is_empty() {
            return Ok(None);
        }
        text.parse().map(Some).map_err(|_| format!("{column}: not a number: {text:?}"))
    }
}

fn finite(x: Option<f64>) -> Option<f64> {
    x.filter(|v| v.is_finite())
}

/// Declares [`MetricRow`] and its columns from one list: the field and its type, the
/// table's header, the key in Python, the decimals shown (for reals), and the value from
/// the episode's [`Metrics`].
macro_rules! metric_columns {
    ($($(#[$doc:meta])* $field:ident: $ty:ty, $header:literal, $key:literal, $digits:literal, |$m:ident| $from:expr;)*) => {
        /// The values of [`METRIC_COLUMNS`] for one episode, typed: what a results file holds
        /// and reads back. Every real is `None` where the table shows no value (not reached,
        /// no obstacle, not finite), so that a row read back from a file equals the row
        /// written.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct MetricRow {
            $($(#[$doc])* pub $field: $ty,)*
        }

        /// The metric columns' headers, in table order.
        pub const METRIC_COLUMNS: &[&str] = &[$($header),*];

        /// The metric columns' keys in Python, in table order.
        pub const METRIC_KEYS: &[&str] = &[$($key),*];

        /// Decimals shown of each metric column (reals only).
        const DIGITS: &[usize] = &[$($digits),*];

        impl From<&Metrics> for MetricRow {
            fn from(metrics: &Metrics) -> Self {
                MetricRow { $($field: (|$m: &Metrics| $from)(metrics),)* }
            }
        }

        impl MetricRow {
            /// The row's values, in column order.
            #[must_use]
            pub fn values(&self) -> [Value<'_>; METRIC_COLUMNS.len()] {
                [$(Field::value(&self.$field)),*]
            }

            /// Reads the machine-readable fields of [`METRIC_COLUMNS`], in that order.
            pub fn parse<'a>(fields: impl IntoIterator<Item = &'a str>) -> Result<MetricRow, String> {
                let f: Vec<&str> = fields.into_iter().collect();
                if f.len() != METRIC_COLUMNS.len() {
                    return Err(format!("expected {} metric fields, got {}", METRIC_COLUMNS.len(), f.len()));
                }
                let mut next = f.iter().zip(METRIC_COLUMNS);
                Ok(MetricRow {
                    $($field: {
                        let (text, column) = next.next().expect("one field a column");
                        Field::read(text, column)?
                    },)*
                })
            }
        }
    };
}

metric_columns! {
    outcome: world::Outcome, "outcome", "outcome", 0, |m| m.outcome;
    reached: bool, "reached", "reached", 0, |m| m.reached;
    collided: bool, "collided", "collided", 0, |m| m.collided;
    completion_time: Option<f64>, "completion time s", "completion_time", 3, |m| finite(m.completion_time);
    steps: u64, "steps", "steps", 0, |m| m.steps;
    path_length: Option<f64>, "path length m", "path_length", 3, |m| finite(Some(m.path_length));
    average_speed: Option<f64>, "average speed m/s", "average_speed", 3, |m| finite(Some(m.average_speed));
    min_clearance: Option<f64>, "min clearance m", "min_clearance", 3, |m| finite(m.min_clearance);
    ldlj: Option<f64>, "LDLJ", "ldlj", 2, |m| finite(m.ldlj);
    sparc: Option<f64>, "SPARC", "sparc", 3, |m| finite(m.sparc);
    speed_peaks: u64, "speed peaks", "speed_peaks", 0, |m| u64::from(m.speed_peaks);
    acceleration_reversals: u64, "acceleration reversals", "acceleration_reversals", 0,
        |m| u64::from(m.acceleration_reversals);
    time_outside: Option<f64>, "time outside s", "time_outside", 3, |m| finite(Some(m.time_outside_field));
    infeasible_steps: u64, "infeasible safety steps", "infeasible_safety_steps", 0, |m| u64::from(m.infeasible_steps);
}

/// The cells for [`METRIC_COLUMNS`].
#[must_use]
pub fn metric_cells(m: &Metrics) -> Vec<Cell> {
    MetricRow::from(m).cells()
}

impl MetricRow {
    /// The cells for [`METRIC_COLUMNS`].
    #[must_use]
    pub fn cells(&self) -> Vec<Cell> {
        self.values()
            .iter()
            .zip(DIGITS)
            .map(|(v, &digits)| match *v {
                Value::Text(t) => Cell::text(t),
                Value::Flag(b) => Cell::Bool(b),
                Value::Count(i) => Cell::Int(i),
                Value::Real(x) => Cell::opt(x, digits),
            })
            .collect()
    }

    /// Hands each machine-readable field (as [`Cell::raw`] writes it) to `emit`, in column
    /// order, formatting into `buffer` instead of allocating a string per field.
    pub fn write_fields(&self, buffer: &mut String, mut emit: impl FnMut(&str)) {
        for v in self.values() {
            buffer.clear();
            match v {
                Value::Text(t) => buffer.push_str(t),
                Value::Flag(b) => buffer.push_str(if b { "1" } else { "0" }),
                Value::Count(i) => {
                    let _ = write!(buffer, "{i}");
                }
                Value::Real(Some(x)) => {
                    let _ = write!(buffer, "{x}");
                }
                Value::Real(None) => {}
            }
            emit(buffer);
        }
    }
}

/// What a trace column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceKind {
    /// A step number.
    Count,
    /// A real; a column whose value may be missing shows it empty in CSV and NaN in Python.
    Real,
    /// The planner's flag bits.
    Bits,
}

/// One column of the per-step trace: `compare run --trace`'s CSV and the Python episode's
/// arrays.
#[derive(Debug, Clone, Copy)]
pub struct TraceColumn {
    pub name: &'static str,
    pub kind: TraceKind,
    /// The value at one step, as a real (`None`: missing); counts and bits are whole.
    pub value: fn(&StepRecord) -> Option<f64>,
}

macro_rules! trace_columns {
    ($($name:literal: $kind:ident, |$r:ident| $value:expr;)*) => {
        /// The trace's columns, in order.
        pub const TRACE_COLUMNS: &[TraceColumn] = &[
            $(TraceColumn { name: $name, kind: TraceKind::$kind, value: |$r: &StepRecord| $value },)*
        ];
    };
}

trace_columns! {
    "step": Count, |r| Some(r.step as f64);
    "t": Real, |r| Some(r.t);
    "x": Real, |r| Some(r.position.x);
    "y": Real, |r| Some(r.position.y);
    "vx": Real, |r| Some(r.velocity.x);
    "vy": Real, |r| Some(r.velocity.y);
    "ax": Real, |r| Some(r.acceleration.x);
    "ay": Real, |r| Some(r.acceleration.y);
    "tau_x": Real, |r| Some(r.tau.x);
    "tau_y": Real, |r| Some(r.tau.y);
    "speed": Real, |r| Some(r.velocity.norm());
    "distance_to_target": Real, |r| Some(r.distance_to_target);
    "clearance": Real, |r| r.clearance;
    "flags": Bits, |r| Some(f64::from(r.flags.0));
}

/// A trace as CSV: one row per step, the columns of [`TRACE_COLUMNS`].
#[must_use]
pub fn trace_csv(trace: &Trace) -> String {
    let names: Vec<&str> = TRACE_COLUMNS.iter().map(|c| c.name).collect();
    let mut out = names.join(",");
    out.push('\n');
    for r in &trace.records {
        for (i, c) in TRACE_COLUMNS.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            match (c.kind, (c.value)(r)) {
                (_, None) => {}
                // Counts and bits are whole numbers, written as such.
                (TraceKind::Count | TraceKind::Bits, Some(v)) => {
                    let _ = write!(out, "{}", v as u64);
                }
                (TraceKind::Real, Some(v)) => {
                    let _ = write!(out, "{v}");
                }
            }
        }
        out.push('\n');
    }
    out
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
        let e = MetricRow::parse(raw.iter().map(|f| if f == "73" { "x" } else { f.as_str() })).unwrap_err();
        assert_eq!(e, "steps: not a count: \"x\"");
        assert_eq!(METRIC_KEYS.len(), METRIC_COLUMNS.len());
        assert_eq!(row.cells()[8].display(), "-5.82");
    }

    #[test]
    fn the_trace_csv_writes_every_column_of_every_step() {
        let mut trace = Trace::new();
        let zero = world::Vec2::zeros();
        trace.records.push(StepRecord {
            step: 3,
            t: 0.09375,
            position: world::Vec2::new(1.0, 2.5),
            velocity: zero,
            acceleration: zero,
            tau: zero,
            distance_to_target: 0.0,
            clearance: None,
            flags: world::CommandFlags(5),
        });
        let csv = trace_csv(&trace);
        let mut lines = csv.lines();
        assert_eq!(
            lines.next().unwrap(),
            "step,t,x,y,vx,vy,ax,ay,tau_x,tau_y,speed,distance_to_target,clearance,flags"
        );
        assert_eq!(lines.next().unwrap(), "3,0.09375,1,2.5,0,0,0,0,0,0,0,0,,5");
    }
}
