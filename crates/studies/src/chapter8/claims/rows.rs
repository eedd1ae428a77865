//! The measured rows, found by their typed key, and the few ways a claim shows a row.

use std::cell::RefCell;
use std::fmt::Write as _;

use harness::registry::PlannerLabel;

use super::model::MOUTON;
use crate::chapter8::{figure_name, Row, RowKey};

/// The measured rows, found by key; every row a judgement reads is noted.
pub(super) struct Rows<'a> {
    pub(super) rows: &'a [Row],
    read: RefCell<Vec<&'a Row>>,
}

impl<'a> Rows<'a> {
    pub(super) fn new(rows: &'a [Row]) -> Self {
        Rows { rows, read: RefCell::new(Vec::new()) }
    }

    pub(super) fn note(&self, r: &'a Row) -> &'a Row {
        let mut read = self.read.borrow_mut();
        if !read.iter().any(|x| std::ptr::eq(*x, r)) {
            read.push(r);
        }
        r
    }

    pub(super) fn get(
        &self,
        experiment: &str,
        scenario: &str,
        variant: &str,
        planner: PlannerLabel,
    ) -> Option<&'a Row> {
        let found = self.rows.iter().find(|r| {
            let k = &r.key;
            k.experiment == experiment && k.scenario == scenario && k.variant == variant && k.planner == planner
        })?;
        Some(self.note(found))
    }

    /// Mouton's row for a variant: Mouton runs once (variant `-`) where the variants only
    /// change Wilschut's settings.
    pub(super) fn mouton(&self, experiment: &str, scenario: &str, variant: &str) -> Option<&'a Row> {
        self.get(experiment, scenario, variant, MOUTON).or_else(|| self.get(experiment, scenario, "-", MOUTON))
    }

    /// Every row of a planner that `keep` accepts, in table order.
    pub(super) fn all(&self, planner: PlannerLabel, keep: impl Fn(&RowKey) -> bool) -> Vec<&'a Row> {
        self.rows.iter().filter(|r| r.key.planner == planner && keep(&r.key)).map(|r| self.note(r)).collect()
    }

    /// The variants of an experiment, in table order, for one planner.
    pub(super) fn variants(&self, experiment: &str, scenario: &str, planner: PlannerLabel) -> Vec<&'a Row> {
        self.all(planner, |k| k.experiment == experiment && k.scenario == scenario)
    }

    /// Judges once with the notes cleared, returning what was read.
    pub(super) fn judged<T>(&self, judge: impl FnOnce() -> T) -> (T, bool, Vec<String>) {
        self.read.borrow_mut().clear();
        let out = judge();
        let read = std::mem::take(&mut *self.read.borrow_mut());
        let uses_mouton = read.iter().any(|r| r.key.planner == MOUTON);
        let mut figures: Vec<String> = Vec::new();
        for r in &read {
            let f = figure_name(&r.key);
            if !figures.contains(&f) {
                figures.push(f);
            }
        }
        (out, uses_mouton, figures)
    }
}

pub(super) fn steps(r: &Row) -> String {
    if r.metrics.reached {
        let arrival = r.recording.result.arrival_step.unwrap_or(r.metrics.steps);
        let mut s = format!("reached in {arrival} steps ({:.2} s)", arrival as f64 * r.dt);
        if r.metrics.collided {
            let _ = write!(s, ", then collided");
        }
        s
    } else {
        format!("{} after {} steps", r.metrics.outcome, r.metrics.steps)
    }
}

pub(super) fn clean(r: &Row) -> bool {
    r.metrics.reached && !r.metrics.collided
}

pub(super) fn time(r: &Row) -> Option<f64> {
    r.metrics.completion_time
}

pub(super) fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.2}"))
}

pub(super) fn kinks(r: &Row) -> String {
    format!(
        "{} speed kinks, {} strong speed peaks ({} acceleration reversals)",
        r.extra.speed_kinks, r.extra.strong_peaks, r.metrics.acceleration_reversals
    )
}

/// The scenarios more than one section reads.
pub(super) const S7_2: &str = "s7_2_one_obstacle_undamped";
pub(super) const S7_3: &str = "s7_3_target_approach";
pub(super) const S8_2_2: &str = "ch8_2_2_three_obstacles";
