//! The claim model: verdicts, readings, set-ups, judgements, and how a claim is judged
//! for each profile or for Mouton.

use harness::registry::PlannerLabel;

use super::rows::Rows;

/// PASS or FAIL.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Pass,
    Fail,
}

impl Verdict {
    fn of(ok: bool) -> Verdict {
        if ok {
            Verdict::Pass
        } else {
            Verdict::Fail
        }
    }
}

/// What a FAIL means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ReadingKind {
    /// The report's sentence does not hold for the code (its printed code, or our
    /// corrected profile where the claim is judged on it).
    Finding,
    /// The verdict depends on how Mouton's lost planner was rebuilt.
    Reconstruction,
    /// The report gives too little to rebuild the set-up the sentence is about.
    SetUp,
}

impl ReadingKind {
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            ReadingKind::Finding => "finding",
            ReadingKind::Reconstruction => "reconstruction",
            ReadingKind::SetUp => "set-up",
        }
    }
}

/// The reading of a FAIL.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reading {
    pub kind: ReadingKind,
    pub why: &'static str,
}

/// The set-up a claim is judged on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setup {
    /// The report's own (its figure, or its appendix code's scenario).
    Report(&'static str),
    /// Ours: a set-up the report does not describe.
    Ours(&'static str),
}

/// One judgement of one claim.
#[derive(Debug, Clone)]
pub struct Judgement {
    pub who: String,
    pub verdict: Verdict,
    pub evidence: String,
    /// For a FAIL, what it means.
    pub reading: Option<Reading>,
    /// Whether the judgement reads a row of Mouton's planner.
    pub uses_mouton: bool,
    /// The figures of the rows it reads.
    pub figures: Vec<String>,
}

/// A claim of the report and its judgements.
#[derive(Debug, Clone)]
pub struct Claim {
    /// A short, stable name (`7.6-chaser`).
    pub id: &'static str,
    pub section: &'static str,
    pub statement: &'static str,
    pub setup: Setup,
    /// The measure and its threshold, with the reason for the threshold.
    pub measure: &'static str,
    pub judgements: Vec<Judgement>,
}

/// What a claim is, before it is judged.
pub(super) struct Spec {
    pub(super) id: &'static str,
    pub(super) section: &'static str,
    pub(super) statement: &'static str,
    pub(super) setup: Setup,
    pub(super) measure: &'static str,
    pub(super) on_fail: Reading,
}

pub(super) const MOUTON: PlannerLabel = PlannerLabel::MOUTON;
pub(super) const WILSCHUT: [PlannerLabel; 2] = [PlannerLabel::AS_PRINTED, PlannerLabel::CORRECTED];

pub(super) fn judgement(
    who: String,
    judged: Option<(bool, String)>,
    mouton: bool,
    figures: Vec<String>,
    s: &Spec,
) -> Judgement {
    match judged {
        Some((ok, evidence)) => Judgement {
            who,
            verdict: Verdict::of(ok),
            evidence,
            reading: (!ok).then_some(s.on_fail),
            uses_mouton: mouton,
            figures,
        },
        None => Judgement {
            who,
            verdict: Verdict::Fail,
            evidence: "not run: the study has no such experiment".into(),
            reading: Some(Reading { kind: ReadingKind::SetUp, why: "the study file does not run this set-up" }),
            uses_mouton: mouton,
            figures,
        },
    }
}

/// A claim about Wilschut's planner, judged for each of `profiles`; `judge` gives `None`
/// when a row it needs was not run.
pub(super) fn for_profiles(
    r: &Rows<'_>,
    s: Spec,
    profiles: &[PlannerLabel],
    judge: impl Fn(PlannerLabel) -> Option<(bool, String)>,
) -> Claim {
    let judgements = profiles
        .iter()
        .map(|&w| {
            let (judged, mouton, figures) = r.judged(|| judge(w));
            judgement(w.to_string(), judged, mouton, figures, &s)
        })
        .collect();
    Claim { id: s.id, section: s.section, statement: s.statement, setup: s.setup, measure: s.measure, judgements }
}

pub(super) fn per_profile(r: &Rows<'_>, s: Spec, judge: impl Fn(PlannerLabel) -> Option<(bool, String)>) -> Claim {
    for_profiles(r, s, &WILSCHUT, judge)
}

/// A claim about Mouton's planner.
pub(super) fn about_mouton(r: &Rows<'_>, s: Spec, judge: impl FnOnce() -> Option<(bool, String)>) -> Claim {
    let (judged, mouton, figures) = r.judged(judge);
    let j = judgement(MOUTON.to_string(), judged, mouton, figures, &s);
    Claim {
        id: s.id,
        section: s.section,
        statement: s.statement,
        setup: s.setup,
        measure: s.measure,
        judgements: vec![j],
    }
}

pub(super) const fn finding(why: &'static str) -> Reading {
    Reading { kind: ReadingKind::Finding, why }
}
pub(super) const fn reconstruction(why: &'static str) -> Reading {
    Reading { kind: ReadingKind::Reconstruction, why }
}
pub(super) const fn set_up(why: &'static str) -> Reading {
    Reading { kind: ReadingKind::SetUp, why }
}

/// Mouton's verdicts: what a FAIL of theirs means.
pub(super) const MOUTON_REBUILT: Reading = reconstruction(
    "Mouton's planner is rebuilt from prose; the sensitivity table gives the share of readings it passes",
);
