//! Every claim of report sections 7 and 8, checked against the measured rows: one function
//! per report section, each finding its rows by their typed key.
//!
//! Each claim states the report's sentence and section, the set-up it is judged on (the
//! report's own, or ours, labelled so), and the measure and threshold with the reason for
//! the threshold. A claim about Wilschut's planner is judged once per profile; a FAIL is
//! reported like a PASS, with the numbers behind it, and with a one-line reading: a
//! *finding* (the sentence does not hold for the code), *reconstruction* (it depends on how
//! Mouton was rebuilt) or *set-up* (the report gives too little to rebuild the set-up). A
//! claim whose rows the study did not run is a FAIL that says so. Step counts are converted
//! with each scenario's own time step, speeds compared with its own limits.
//!
//! The parts: [`model`] (verdicts, readings, judgements), `rows` (the rows found by key),
//! one module per report chapter (`chapter7`, `chapter8`: one function per section), and
//! `render` (`claims.md`).

mod chapter7;
mod chapter8;
pub mod model;
mod render;
mod rows;

pub use model::{Claim, Judgement, Reading, ReadingKind, Setup, Verdict};
pub use render::render;

use chapter7::*;
use chapter8::*;
use model::finding;
use rows::Rows;

use super::Row;

/// The report's sections, in the order of `claims.md`.
const SECTIONS: &[fn(&Rows<'_>) -> Vec<Claim>] = &[
    section_7_2,
    section_7_3,
    section_7_4,
    section_7_6,
    section_7_7,
    section_7_8,
    section_8_1,
    section_8_2_1,
    section_8_2_2,
    section_8_3,
    section_8_4,
    section_8_5,
];

/// Judges every claim.
#[must_use]
pub fn evaluate(rows: &[Row]) -> Vec<Claim> {
    // The claims are the report's, about its two planners: the other planners' rows are
    // not theirs to pass or fail.
    let report: Vec<Row> = rows.iter().filter(|r| r.key.is_report()).cloned().collect();
    let r = Rows::new(&report);
    SECTIONS.iter().flat_map(|section| section(&r)).collect()
}

/// How many judgements pass, of how many.
#[must_use]
pub fn tally(claims: &[Claim]) -> (usize, usize) {
    let total = claims.iter().map(|c| c.judgements.len()).sum::<usize>();
    let passed = claims.iter().flat_map(|c| &c.judgements).filter(|j| j.verdict == Verdict::Pass).count();
    (passed, total)
}

/// Where Mouton's readings all agree on a FAIL read as *reconstruction*, the verdict does
/// not depend on the reading: it becomes a *finding* (about the set-up it is judged on).
pub fn settle_readings(claims: &mut [Claim], share: impl Fn(&str, &str) -> Option<(usize, usize)>) {
    for c in claims.iter_mut() {
        for j in &mut c.judgements {
            let Some(r) = j.reading else { continue };
            if j.verdict == Verdict::Fail
                && r.kind == ReadingKind::Reconstruction
                && share(c.id, &j.who).is_some_and(|(p, _)| p == 0)
            {
                j.reading = Some(finding("it fails under every reading of Mouton's reconstruction"));
            }
        }
    }
}

/// The FAILs of each reading.
#[must_use]
pub fn fails_by_reading(claims: &[Claim], kind: ReadingKind) -> Vec<(&Claim, &Judgement)> {
    claims
        .iter()
        .flat_map(|c| c.judgements.iter().map(move |j| (c, j)))
        .filter(|(_, j)| j.verdict == Verdict::Fail && j.reading.is_some_and(|r| r.kind == kind))
        .collect()
}
