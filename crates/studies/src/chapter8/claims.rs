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

use std::cell::RefCell;
use std::fmt::Write as _;

use harness::registry::PlannerLabel;

use super::measures::{KINK_JUMP, KINK_STEPS, STRONG_PEAK};
use super::{figure_name, Row, RowKey};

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
struct Spec {
    id: &'static str,
    section: &'static str,
    statement: &'static str,
    setup: Setup,
    measure: &'static str,
    on_fail: Reading,
}

const MOUTON: PlannerLabel = PlannerLabel::MOUTON;
const WILSCHUT: [PlannerLabel; 2] = [PlannerLabel::AS_PRINTED, PlannerLabel::CORRECTED];

/// The measured rows, found by key; every row a judgement reads is noted.
pub(crate) struct Rows<'a> {
    rows: &'a [Row],
    read: RefCell<Vec<&'a Row>>,
}

impl<'a> Rows<'a> {
    fn new(rows: &'a [Row]) -> Self {
        Rows { rows, read: RefCell::new(Vec::new()) }
    }

    fn note(&self, r: &'a Row) -> &'a Row {
        let mut read = self.read.borrow_mut();
        if !read.iter().any(|x| std::ptr::eq(*x, r)) {
            read.push(r);
        }
        r
    }

    fn get(&self, experiment: &str, scenario: &str, variant: &str, planner: PlannerLabel) -> Option<&'a Row> {
        let found = self.rows.iter().find(|r| {
            let k = &r.key;
            k.experiment == experiment && k.scenario == scenario && k.variant == variant && k.planner == planner
        })?;
        Some(self.note(found))
    }

    /// Mouton's row for a variant: Mouton runs once (variant `-`) where the variants only
    /// change Wilschut's settings.
    fn mouton(&self, experiment: &str, scenario: &str, variant: &str) -> Option<&'a Row> {
        self.get(experiment, scenario, variant, MOUTON).or_else(|| self.get(experiment, scenario, "-", MOUTON))
    }

    /// Every row of a planner that `keep` accepts, in table order.
    fn all(&self, planner: PlannerLabel, keep: impl Fn(&RowKey) -> bool) -> Vec<&'a Row> {
        self.rows.iter().filter(|r| r.key.planner == planner && keep(&r.key)).map(|r| self.note(r)).collect()
    }

    /// The variants of an experiment, in table order, for one planner.
    fn variants(&self, experiment: &str, scenario: &str, planner: PlannerLabel) -> Vec<&'a Row> {
        self.all(planner, |k| k.experiment == experiment && k.scenario == scenario)
    }

    /// Judges once with the notes cleared, returning what was read.
    fn judged<T>(&self, judge: impl FnOnce() -> T) -> (T, bool, Vec<String>) {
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

fn judgement(who: String, judged: Option<(bool, String)>, mouton: bool, figures: Vec<String>, s: &Spec) -> Judgement {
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
fn for_profiles(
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

fn per_profile(r: &Rows<'_>, s: Spec, judge: impl Fn(PlannerLabel) -> Option<(bool, String)>) -> Claim {
    for_profiles(r, s, &WILSCHUT, judge)
}

/// A claim about Mouton's planner.
fn about_mouton(r: &Rows<'_>, s: Spec, judge: impl FnOnce() -> Option<(bool, String)>) -> Claim {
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

const fn finding(why: &'static str) -> Reading {
    Reading { kind: ReadingKind::Finding, why }
}
const fn reconstruction(why: &'static str) -> Reading {
    Reading { kind: ReadingKind::Reconstruction, why }
}
const fn set_up(why: &'static str) -> Reading {
    Reading { kind: ReadingKind::SetUp, why }
}

/// Mouton's verdicts: what a FAIL of theirs means.
const MOUTON_REBUILT: Reading = reconstruction(
    "Mouton's planner is rebuilt from prose; the sensitivity table gives the share of readings it passes",
);

fn steps(r: &Row) -> String {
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

fn clean(r: &Row) -> bool {
    r.metrics.reached && !r.metrics.collided
}

fn time(r: &Row) -> Option<f64> {
    r.metrics.completion_time
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.2}"))
}

fn kinks(r: &Row) -> String {
    format!(
        "{} speed kinks, {} strong speed peaks ({} acceleration reversals)",
        r.extra.speed_kinks, r.extra.strong_peaks, r.metrics.acceleration_reversals
    )
}

const S7_2: &str = "s7_2_one_obstacle_undamped";
const S7_3: &str = "s7_3_target_approach";
const S8_2_2: &str = "ch8_2_2_three_obstacles";

fn section_7_2(r: &Rows<'_>) -> Vec<Claim> {
    vec![
        per_profile(r, Spec {
            id: "7.2-jump",
            section: "7.2",
            statement: "Avoiding an obstacle directly in front, at the balance of attraction and repulsion the acceleration jumps from maximum acceleration to maximum deceleration, which results in a dip in the velocity profile.",
            setup: Setup::Report("Figs. 7.1-7.3: the obstacle on the line, undamped, landing limit on (`s7_2_one_obstacle_undamped`, no decay)"),
            measure: "the first jump of the maximal control force (≥ 0.9 τ0) from speeding the robot up (≥ 0.5 τ0 along the velocity) to slowing it down (a braking part) within two steps comes before the closest approach to the obstacle (the balance point lies on the approach), and the speed then falls by ≥ 5% before rising again (the dip). The sliding-mode controller always applies τ0, so \"maximum deceleration\" is read as the full force turned to brake; the turn and the largest braking part over the next five steps are given",
            on_fail: finding("the code does not show the jump on the approach"),
        }, |w| {
            let x = r.get("7.2", S7_2, "no decay", w)?;
            let closest = x.extra.closest_approach_time;
            let ok = matches!((x.extra.jump, closest), (Some(j), Some(c)) if j.t <= c && j.dip);
            let jump = x.extra.jump.map_or("no jump".to_string(), |j| {
                format!(
                    "jump at {:.2} s, the force turned {:.0}°, braking up to {:.2} τ0{}",
                    j.t,
                    j.turn,
                    j.braking,
                    if j.dip { ", then a dip" } else { ", no dip" }
                )
            });
            Some((ok, format!("{jump}; closest approach at {} s", fmt_opt(closest))))
        }),
        per_profile(r, Spec {
            id: "7.2-decay",
            section: "7.2",
            statement: "A less abrupt decay of the repulsive forces eliminates the bump in the velocity profile; the price is a detour, a longer path.",
            setup: Setup::Report("Figs. 7.5-7.6, decay factor 0.9 (the decay law is lost with the equations; ours is `equations.md` 2.8)"),
            measure: "speed kinks after the closest approach (the bump comes as the robot passes the obstacle): fewer with decay 0.9 than without, and the path longer",
            on_fail: set_up("the report's decay law is lost; ours is reconstructed"),
        }, |w| {
            let (a, b) = (r.get("7.2", S7_2, "no decay", w)?, r.get("7.2", S7_2, "decay 0.9", w)?);
            Some((
                b.extra.kinks_after_closest < a.extra.kinks_after_closest && b.metrics.path_length > a.metrics.path_length,
                format!(
                    "speed kinks after the passing {} → {} with decay 0.9; path {:.3} → {:.3} m",
                    a.extra.kinks_after_closest, b.extra.kinks_after_closest, a.metrics.path_length, b.metrics.path_length
                ),
            ))
        }),
    ]
}

const APPROACH: Setup =
    Setup::Report("Figs. 7.6-7.12: a free approach to the target, 10 s observed (`s7_3_target_approach`)");

fn settled_within(a: Option<f64>, b: Option<f64>, factor: f64) -> bool {
    matches!((a, b), (Some(y), Some(x)) if y <= factor * x)
}

fn section_7_3(r: &Rows<'_>) -> Vec<Claim> {
    let row = |variant: &str, w| r.get("7.3", S7_3, variant, w);
    let tuned = finding("the code does not behave as the sentence says");
    let mut out = vec![
        per_profile(r, Spec {
            id: "7.3-undamped",
            section: "7.3",
            statement: "Undamped (α_v = 0), the robot does not slow down near the target but oscillates around it at its eigenfrequency.",
            setup: APPROACH,
            measure: "still more than 0.5 m from the target within the last 2 s of 10 s: an oscillation ten times the completion tolerance that has not died out",
            on_fail: tuned,
        }, |w| {
            let x = row("zeta 0", w)?;
            Some((x.extra.final_swing > 0.5, format!("still {:.2} m from the target within the last 2 s of 10 s", x.extra.final_swing)))
        }),
        per_profile(r, Spec {
            id: "7.3-underdamped",
            section: "7.3",
            statement: "Under-damped (ζ = 0.5), the robot overshoots the target.",
            setup: APPROACH,
            measure: "it passes the target along the start-target line by more than 0.1 m, the completion tolerance",
            on_fail: tuned,
        }, |w| {
            let x = row("zeta 0.5", w)?;
            Some((x.extra.overshoot > 0.1, format!("overshoot {:.3} m", x.extra.overshoot)))
        }),
        per_profile(r, Spec {
            id: "7.3-no-overshoot",
            section: "7.3",
            statement: "Critically or over-damped (ζ = 1, 2), the robot does not overshoot the target.",
            setup: APPROACH,
            measure: "it passes the target by less than 0.05 m at ζ = 1 and at ζ = 2: half the completion tolerance, below what one step at the arrival speed carries it",
            on_fail: tuned,
        }, |w| {
            let (a, b) = (row("zeta 1", w)?, row("zeta 2", w)?);
            Some((
                a.extra.overshoot < 0.05 && b.extra.overshoot < 0.05,
                format!("overshoot {:.3} m (ζ = 1), {:.3} m (ζ = 2)", a.extra.overshoot, b.extra.overshoot),
            ))
        }),
        per_profile(r, Spec {
            id: "7.3-slower",
            section: "7.3",
            statement: "The higher the damping ratio, the slower the robot approaches the target.",
            setup: APPROACH,
            measure: "it comes within 0.1 m for good later at ζ = 2 than at ζ = 1",
            on_fail: tuned,
        }, |w| {
            let (a, b) = (row("zeta 1", w)?, row("zeta 2", w)?);
            let ok = matches!((a.extra.settle_time, b.extra.settle_time), (Some(x), Some(y)) if y > x);
            Some((ok, format!("within 0.1 m for good after {} s (ζ = 1) and {} s (ζ = 2)", fmt_opt(a.extra.settle_time), fmt_opt(b.extra.settle_time))))
        }),
        per_profile(r, Spec {
            id: "7.3-landing-fast",
            section: "7.3",
            statement: "Lowering the desired velocity near the target reduces the position error just as fast as a critically damped system.",
            setup: APPROACH,
            measure: "the landing limit (α_v = 0) and ζ = 1 settle within 0.1 m for good within a factor 1.5 of each other: \"just as fast\" read as the same to within half",
            on_fail: tuned,
        }, |w| {
            let (a, b) = (row("zeta 1", w)?, row("landing, zeta 0", w)?);
            let (x, y) = (a.extra.settle_time, b.extra.settle_time);
            let ok = settled_within(y, x, 1.5) && settled_within(x, y, 1.5);
            Some((ok, format!("settled after {} s (landing limit) against {} s (ζ = 1)", fmt_opt(y), fmt_opt(x))))
        }),
        per_profile(r, Spec {
            id: "7.3-landing-oscillates",
            section: "7.3",
            statement: "... but the oscillations in the velocity profile of a critically damped system have a much smaller amplitude than when the desired velocity is lowered near the target.",
            setup: APPROACH,
            measure: "the largest speed over the second half of the 10 s (once the approach is over) is higher with the landing limit than at ζ = 1",
            on_fail: tuned,
        }, |w| {
            let (a, b) = (row("zeta 1", w)?, row("landing, zeta 0", w)?);
            Some((
                b.extra.late_speed > a.extra.late_speed,
                format!("speed up to {:.3} m/s in the last 5 s (landing limit) against {:.3} m/s (ζ = 1)", b.extra.late_speed, a.extra.late_speed),
            ))
        }),
        per_profile(r, Spec {
            id: "7.3-preferred",
            section: "7.3",
            statement: "Lowering the desired velocity combined with slightly over-damped settings gives a fast approach with fewer oscillations around the target (the preferred setting).",
            setup: APPROACH,
            measure: "with the landing limit and ζ = 1.2 it settles within a factor 1.5 of ζ = 1, and its late speed is below that of the landing limit alone",
            on_fail: tuned,
        }, |w| {
            let (a, b, c) = (row("landing, zeta 0", w)?, row("landing, zeta 1.2", w)?, row("zeta 1", w)?);
            let fast = settled_within(b.extra.settle_time, c.extra.settle_time, 1.5);
            Some((
                fast && b.extra.late_speed < a.extra.late_speed,
                format!(
                    "settled after {} s (ζ = 1: {} s); speed up to {:.3} m/s in the last 5 s against {:.3} m/s for the landing limit alone",
                    fmt_opt(b.extra.settle_time), fmt_opt(c.extra.settle_time), b.extra.late_speed, a.extra.late_speed
                ),
            ))
        }),
    ];
    out.push(about_mouton(r, Spec {
        id: "3.2-mouton-undamped",
        section: "3.2, 5.1",
        statement: "Mouton's approach always accelerates the robot to its maximum allowable velocity and, undamped, it oscillates around the target.",
        setup: Setup::Ours("the report shows no Mouton run for this; judged on the 7.3 set-up"),
        measure: "its top speed is within 1% of v_max and it is still more than 0.2 m (twice the tolerance) from the target within the last 2 s of 10 s",
        on_fail: MOUTON_REBUILT,
    }, || {
        let x = r.mouton("7.3", S7_3, "zeta 0")?;
        let top = x.recording.trace.records.iter().map(|q| q.velocity.norm()).fold(0.0, f64::max);
        Some((
            x.extra.final_swing > 0.2 && top > 0.99 * x.v_max,
            format!("top speed {top:.2} m/s; still {:.2} m from the target in the last 2 s", x.extra.final_swing),
        ))
    }));
    out
}

fn section_7_4(r: &Rows<'_>) -> Vec<Claim> {
    let s = "mfile_hessian_test";
    let slower = |a: &Row, b: &Row| {
        (
            clean(a) && clean(b) && b.metrics.steps > a.metrics.steps,
            format!("without: {}; with: {}", steps(a), steps(b)),
        )
    };
    vec![
        per_profile(r, Spec {
            id: "7.4-hessian",
            section: "7.4",
            statement: "With the inverse Hessian the robot is slower: about 140 steps against about 100 without it.",
            setup: Setup::Report("Figs. 7.13-7.16: four obstacles between robot and target (`mfile_hessian_test`); as printed with `Hessian_Local`, corrected with the report's scalarised 2×2 form (eq. 80) built from the exact second derivatives"),
            measure: "both runs reach without contact, and the one with the Hessian takes more steps",
            on_fail: finding("the report's scalarised Hessian, with exact entries, does not behave as the printed one"),
        }, |w| {
            let a = r.get("7.4", s, "without Hessian", w)?;
            let with = if w == PlannerLabel::CORRECTED { "with scalarised Hessian" } else { "with Hessian" };
            let b = r.get("7.4", s, with, w)?;
            Some(slower(a, b))
        }),
        for_profiles(r, Spec {
            id: "7.4-full-hessian",
            section: "7.4",
            statement: "With the inverse Hessian the robot is slower (the true 4×4 Hessian).",
            setup: Setup::Ours("the corrected profile with the true 4×4 Hessian of the repulsive potential, which the report never used"),
            measure: "both runs reach without contact, and the one with the Hessian takes more steps",
            on_fail: finding("the true Hessian's inverse shrinks the repulsion so far that the robot collides"),
        }, &[PlannerLabel::CORRECTED], |w| {
            let a = r.get("7.4", s, "without Hessian", w)?;
            let b = r.get("7.4", s, "with Hessian", w)?;
            Some(slower(a, b))
        }),
    ]
}

fn section_7_6(r: &Rows<'_>) -> Vec<Claim> {
    let window = |x: &Row| {
        format!(
            "{}; clearance {} m (after the arrival {} m)",
            steps(x),
            x.metrics.min_clearance.map_or("-".into(), |c| format!("{c:.3}")),
            x.extra.window_clearance.map_or("-".into(), |c| format!("{c:.3}"))
        )
    };
    vec![
        per_profile(r, Spec {
            id: "7.6-head-on",
            section: "7.6",
            statement: "An obstacle travelling head-on at maximum velocity is avoided and the target reached.",
            setup: Setup::Report("Fig. 7.19 (`mfile_move1_diag_headon`), watched 2 s past the arrival"),
            measure: "reached, and no contact over the task and the 2 s after it",
            on_fail: finding("the code collides with the head-on obstacle"),
        }, |w| {
            let x = r.get("7.6", "mfile_move1_diag_headon", "-", w)?;
            Some((clean(x), window(x)))
        }),
        per_profile(r, Spec {
            id: "7.6-crossing",
            section: "7.6",
            statement: "Obstacles travelling at maximum velocity from right to left, from the lower right corner and from the bottom are avoided and the target reached.",
            setup: Setup::Report("Figs. 7.20-7.22 (`mfile_move2..4`), watched 2 s past the arrival"),
            measure: "each of the three reached, and no contact over the task and the 2 s after it",
            on_fail: finding("the code collides with a crossing obstacle"),
        }, |w| {
            let names = ["mfile_move2_right_to_left", "mfile_move3_lowright_to_upleft", "mfile_move4_bottom_to_top"];
            let xs = names.iter().map(|n| r.get("7.6", n, "-", w)).collect::<Option<Vec<&Row>>>()?;
            Some((xs.iter().all(|x| clean(x)), xs.iter().map(|x| window(x)).collect::<Vec<_>>().join("; ")))
        }),
        per_profile(r, Spec {
            id: "7.6-chaser",
            section: "7.6",
            statement: "When the obstacle travels in the same direction as the robot and the target approach starts, the robot decelerates, which causes a collision.",
            setup: Setup::Report("Figs. 7.23-7.24 (`mfile_move5_chasing`), watched 2 s past the arrival"),
            measure: "a contact, over the task or the 2 s after the arrival (an obstacle at v_max crosses the 5 m field's diagonal in under 2 s: a chaser that has not caught up by then never will)",
            on_fail: finding("the chaser passes the robot without contact"),
        }, |w| {
            let x = r.get("7.6", "mfile_move5_chasing", "-", w)?;
            Some((x.metrics.collided, window(x)))
        }),
    ]
}

fn section_7_7(r: &Rows<'_>) -> Vec<Claim> {
    vec![per_profile(
        r,
        Spec {
            id: "7.7-moving-target",
            section: "7.7",
            statement: "The robot traces a moving target; the path it follows depends on α_p and α_v.",
            setup: Setup::Report(
                "Fig. 7.25 (`s7_7_moving_target`), ζ = 1 against α_v = 0, watched 2 s past the arrival",
            ),
            measure:
                "both reach, and their path lengths differ by more than 10% (a difference a reader sees in a figure)",
            on_fail: finding("the code's path does not depend on the weights, or it misses the target"),
        },
        |w| {
            let a = r.get("7.7", "s7_7_moving_target", "zeta 1", w)?;
            let b = r.get("7.7", "s7_7_moving_target", "alpha_v 0", w)?;
            let ratio = b.metrics.path_length / a.metrics.path_length;
            Some((
                a.metrics.reached && b.metrics.reached && (ratio - 1.0).abs() > 0.1,
                format!("path {:.2} m (ζ = 1) and {:.2} m (α_v = 0)", a.metrics.path_length, b.metrics.path_length),
            ))
        },
    )]
}

fn section_7_8(r: &Rows<'_>) -> Vec<Claim> {
    let spec = || {
        Spec {
        id: "7.8-border",
        section: "7.8",
        statement: "The robot does not always stay within the space boundaries, especially near maximum velocity; this is also present in Mouton.",
        setup: Setup::Report("the appendix's Border Trouble field (`mfile_border_trouble`), the code's own set-up for 7.8 (the report shows no figure), watched 2 s past the arrival"),
        measure: "time outside the field > 0 in that run; the runs of ours where it leaves the field are listed beside, not judged",
        on_fail: set_up("the report gives no set-up for 7.8; the appendix's Border Trouble run is the only one, and it stays inside"),
    }
    };
    let judge = |label: PlannerLabel| {
        let x = r.get("7.8", "mfile_border_trouble", "-", label)?;
        let outside: Vec<String> = r
            .rows
            .iter()
            .filter(|o| o.key.planner == label && o.metrics.time_outside_field > 0.0)
            .map(|o| format!("{} {} ({:.2} s)", o.key.experiment, o.key.scenario, o.metrics.time_outside_field))
            .collect();
        let elsewhere = if outside.is_empty() { "never".to_string() } else { outside.join(", ") };
        Some((
            x.metrics.time_outside_field > 0.0,
            format!(
                "{:.2} s outside in Border Trouble; outside in any run (ours): {elsewhere}",
                x.metrics.time_outside_field
            ),
        ))
    };
    let mut c = about_mouton(r, spec(), || judge(MOUTON));
    c.judgements.extend(per_profile(r, spec(), judge).judgements);
    vec![c]
}

fn section_8_1(r: &Rows<'_>) -> Vec<Claim> {
    let (on_line, s) = (S7_2, "ch8_1_one_obstacle");
    let shifted = Setup::Report(
        "Figs. 8.1-8.2: the obstacle 0.05 m off the line (`ch8_1_one_obstacle`), chapter 8's fairness setting",
    );
    let pair = |w| Some((r.get("8.1", s, "-", w)?, r.get("8.1", s, "-", MOUTON)?));
    vec![
        about_mouton(r, Spec {
            id: "8.1-mouton-on-line",
            section: "8.1",
            statement: "Mouton's algorithm cannot avoid an obstacle placed exactly between target and robot.",
            setup: Setup::Report("8.1: the obstacle on the line (`s7_2_one_obstacle_undamped`)"),
            measure: "it does not reach",
            on_fail: MOUTON_REBUILT,
        }, || r.get("8.1", on_line, "-", MOUTON).map(|x| (!x.metrics.reached, steps(x)))),
        per_profile(r, Spec {
            id: "8.1-passes",
            section: "8.1",
            statement: "The new algorithm passes the obstacle placed exactly on the line.",
            setup: Setup::Report("8.1: the obstacle on the line (`s7_2_one_obstacle_undamped`)"),
            measure: "it reaches without contact",
            on_fail: finding("the code does not pass the obstacle on the line"),
        }, |w| {
            let x = r.get("8.1", on_line, "-", w)?;
            Some((clean(x), steps(x)))
        }),
        per_profile(r, Spec {
            id: "8.1-faster",
            section: "8.1",
            statement: "The new algorithm gives a shorter task completion time.",
            setup: shifted,
            measure: "its completion time is below Mouton's",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (a, b) = pair(w)?;
            let ok = matches!((time(a), time(b)), (Some(x), Some(y)) if x < y);
            Some((ok, format!("{} s against {} s", fmt_opt(time(a)), fmt_opt(time(b)))))
        }),
        per_profile(r, Spec {
            id: "8.1-speed",
            section: "8.1",
            statement: "The average velocity is 0.5 m/s higher.",
            setup: shifted,
            measure: "its average speed exceeds Mouton's by 0.25 to 0.75 m/s: \"0.5 m/s\" read to within half its value",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (a, b) = pair(w)?;
            let d = a.metrics.average_speed - b.metrics.average_speed;
            Some(((0.25..=0.75).contains(&d), format!("{:.3} against {:.3} m/s: {d:+.3} m/s", a.metrics.average_speed, b.metrics.average_speed)))
        }),
        per_profile(r, Spec {
            id: "8.1-path",
            section: "8.1",
            statement: "The new algorithm generates a slightly longer path.",
            setup: shifted,
            measure: "its path is longer than Mouton's by at most 25%: \"slightly\" read as a quarter at most",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (a, b) = pair(w)?;
            let ratio = a.metrics.path_length / b.metrics.path_length;
            Some((
                ratio > 1.0 && ratio <= 1.25,
                format!("{:.3} against {:.3} m ({:+.1}%)", a.metrics.path_length, b.metrics.path_length, 100.0 * (ratio - 1.0)),
            ))
        }),
        per_profile(r, Spec {
            id: "8.1-fewer",
            section: "8.1",
            statement: "The velocity profile of the new algorithm shows fewer discontinuities than Mouton's.",
            setup: shifted,
            measure: "fewer speed kinks than Mouton up to the arrival: corners of the speed profile, where its rate of change moves by ≥ a_max within two steps (the report speaks of the speed profile; acceleration reversals, which also count sideways full-force flips at constant speed, are reported beside)",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (a, b) = pair(w)?;
            Some((a.extra.speed_kinks < b.extra.speed_kinks, format!("{} against Mouton's {}", kinks(a), kinks(b))))
        }),
    ]
}

fn section_8_2_1(r: &Rows<'_>) -> Vec<Claim> {
    let s = "ch8_2_1_two_obstacles";
    let setup = Setup::Report("Figs. 8.3-8.4: two obstacles forming a local minimum (`ch8_2_1_two_obstacles`)");
    vec![
        per_profile(r, Spec {
            id: "8.2.1-faster",
            section: "8.2.1",
            statement: "The escape force starts an avoiding action before the robot enters the local minimum, which results in a fast task completion time (faster than Mouton).",
            setup,
            measure: "its completion time is below Mouton's",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (a, b) = (r.get("8.2.1", s, "-", w)?, r.get("8.2.1", s, "-", MOUTON)?);
            let ok = matches!((time(a), time(b)), (Some(x), Some(y)) if x < y);
            Some((ok, format!("{} against Mouton {}", steps(a), steps(b))))
        }),
        per_profile(r, Spec {
            id: "8.2.1-two",
            section: "8.2.1",
            statement: "The escape force only results in two slight discontinuities in the velocity profile.",
            setup,
            measure: "at most two speed kinks up to the arrival, and at most one strong speed peak (a dip of a quarter of the top speed would not be slight)",
            on_fail: finding("the escape causes more, or stronger, speed discontinuities"),
        }, |w| {
            let a = r.get("8.2.1", s, "-", w)?;
            Some((a.extra.speed_kinks <= 2 && a.extra.strong_peaks <= 1, kinks(a)))
        }),
        about_mouton(r, Spec {
            id: "8.2.1-mouton-waits",
            section: "8.2.1",
            statement: "The Mouton robot first enters the local minimum and has to wait until a virtual obstacle is created; the virtual obstacles cause strong fluctuations in the velocity profile.",
            setup,
            measure: "it slows below 10% of v_max (waits) between first moving at 0.5 m/s and its first ghost, then reaches; and its speed has at least three strong peaks (each a quarter of the top speed above its troughs)",
            on_fail: MOUTON_REBUILT,
        }, || {
            let b = r.get("8.2.1", s, "-", MOUTON)?;
            let waits = b.extra.stall_speed.is_some_and(|v| v < 0.1 * b.v_max);
            let ok = waits && b.metrics.reached && b.extra.strong_peaks >= 3;
            let evidence = format!(
                "slowest before the first ghost {} m/s; first ghost at {} s; {}; {}",
                fmt_opt(b.extra.stall_speed),
                b.extra.first_ghost_step.map_or("-".into(), |k| format!("{:.2}", k as f64 * b.dt)),
                steps(b),
                kinks(b)
            );
            Some((ok, evidence))
        }),
    ]
}

/// The escape-weight range of 8.2.2, lowest first: `(variant, base, gain)`.
fn weight_range<'a>(r: &Rows<'a>, w: PlannerLabel) -> Vec<&'a Row> {
    let base = |x: &Row| -> f64 {
        x.key
            .variant
            .trim_start_matches("weight ")
            .split(',')
            .next()
            .and_then(|b| b.trim().parse().ok())
            .unwrap_or(f64::NAN)
    };
    let mut xs: Vec<&Row> =
        r.variants("8.2.2", S8_2_2, w).into_iter().filter(|x| x.key.variant.starts_with("weight ")).collect();
    xs.sort_by(|a, b| base(a).total_cmp(&base(b)));
    xs
}

/// The printed code's escape weight (base 100, gain 1.5), at which Mouton is compared.
const DEFAULT_WEIGHT: &str = "weight 100, gain 1.5";

fn section_8_2_2(r: &Rows<'_>) -> Vec<Claim> {
    let setup = Setup::Report("Figs. 8.5-8.7: three obstacles forming a pocket (`ch8_2_2_three_obstacles`); the report's two weights are lost with its equations, so the claim is judged over a range of eight, printed base 2 to 1000 and corrected gain 0.05 to 6");
    let outcomes = |xs: &[&Row]| {
        xs.iter()
            .map(|x| format!("{}: {}", x.key.variant, if x.metrics.reached { "escapes" } else { "trapped" }))
            .collect::<Vec<_>>()
            .join(", ")
    };
    vec![
        per_profile(r, Spec {
            id: "8.2.2-trapped",
            section: "8.2.2",
            statement: "It depends on the weight of the escape force whether an escape is possible: with a low weight the robot stays in the minimum.",
            setup,
            measure: "trapped (not reached in 1000 steps) at the lowest weight of the range",
            on_fail: finding("even the lowest weight escapes"),
        }, |w| {
            let xs = weight_range(r, w);
            let low = xs.first()?;
            Some((!low.metrics.reached, outcomes(&xs)))
        }),
        per_profile(r, Spec {
            id: "8.2.2-escapes",
            section: "8.2.2",
            statement: "When the weight is increased, the escape force is large enough to drive the robot away from the minimum.",
            setup,
            measure: "above one threshold every weight of the range escapes, and below it none does (the outcome switches once along the range), with the highest escaping",
            on_fail: finding("the outcome does not switch once with the weight"),
        }, |w| {
            let xs = weight_range(r, w);
            let reached: Vec<bool> = xs.iter().map(|x| x.metrics.reached).collect();
            let switches = reached.windows(2).filter(|p| p[0] != p[1]).count();
            let ok = !reached.is_empty() && *reached.last()? && switches <= 1;
            Some((ok, format!("{switches} switch(es) along the range")))
        }),
        per_profile(r, Spec {
            id: "8.2.2-mouton-4x",
            section: "8.2.2",
            statement: "The solution of Mouton also escapes the three-obstacle minimum, although its task completion time is over four times as long.",
            setup,
            measure: "at the printed code's escape weight (base 100, gain 1.5: the value of Fig. 8.6 is lost), both reach and Mouton takes more than four times the steps",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (a, b) = (r.get("8.2.2", S8_2_2, DEFAULT_WEIGHT, w)?, r.mouton("8.2.2", S8_2_2, DEFAULT_WEIGHT)?);
            let ok = b.metrics.reached && a.metrics.reached && b.metrics.steps > 4 * a.metrics.steps;
            let ratio = b.metrics.steps as f64 / a.metrics.steps as f64;
            Some((ok, format!("Mouton {} against {}: {ratio:.1}×", steps(b), steps(a))))
        }),
    ]
}

fn section_8_3(r: &Rows<'_>) -> Vec<Claim> {
    vec![
        about_mouton(r, Spec {
            id: "8.3-mouton-head-on",
            section: "3.3, 8.3",
            statement: "L. Mouton could not avoid a head-on collision at maximum velocity.",
            setup: Setup::Report("the 7.6 head-on set-up (Fig. 7.19), watched 2 s past the arrival"),
            measure: "a contact",
            on_fail: MOUTON_REBUILT,
        }, || r.get("7.6", "mfile_move1_diag_headon", "-", MOUTON).map(|x| (x.metrics.collided, steps(x)))),
        per_profile(r, Spec {
            id: "8.3-intercept",
            section: "8.3",
            statement: "L. Mouton could not efficiently intercept a moving target (the new algorithm reaches it sooner).",
            setup: Setup::Ours("the report runs no Mouton on a moving target (it cites Mouton's own report); judged on the 7.7 set-up, ζ = 1"),
            measure: "its completion time is below Mouton's, or Mouton does not reach",
            on_fail: set_up("the report shows no Mouton run on a moving target"),
        }, |w| {
            let a = r.get("7.7", "s7_7_moving_target", "zeta 1", w)?;
            let b = r.mouton("7.7", "s7_7_moving_target", "zeta 1")?;
            let ok = match (time(a), time(b)) {
                (Some(x), Some(y)) => x < y,
                (Some(_), None) => true,
                _ => false,
            };
            Some((ok, format!("{} against Mouton {}", steps(a), steps(b))))
        }),
    ]
}

fn section_8_4(r: &Rows<'_>) -> Vec<Claim> {
    let (s, behind) = ("ch8_4_target_near_obstacle", "ch8_4_target_near_obstacle_behind");
    let report =
        Setup::Report("Fig. 8.9: the target inside the obstacle's influence zone (`ch8_4_target_near_obstacle`)");
    let ours = Setup::Ours(
        "the obstacle behind the target (`ch8_4_target_near_obstacle_behind`), which the report does not describe",
    );
    let reaches = "reached without contact";
    let settles = "it never comes within 0.1 m (the completion rule) in 1000 steps";
    vec![
        per_profile(r, Spec {
            id: "8.4-reaches",
            section: "8.4",
            statement: "Using the modified repulsive force of Ge and Cui (2000), approaching a target near an obstacle is not a problem.",
            setup: report,
            measure: reaches,
            on_fail: finding("the code does not reach the target near the obstacle"),
        }, |w| {
            let a = r.get("8.4", s, "-", w)?;
            Some((clean(a), steps(a)))
        }),
        per_profile(r, Spec {
            id: "8.4-reaches-behind",
            section: "8.4",
            statement: "Using the modified repulsive force of Ge and Cui (2000), approaching a target near an obstacle is not a problem.",
            setup: ours,
            measure: reaches,
            on_fail: finding("the code does not reach the target with the obstacle behind it"),
        }, |w| {
            let a = r.get("8.4", behind, "-", w)?;
            Some((clean(a), steps(a)))
        }),
        about_mouton(r, Spec {
            id: "8.4-mouton",
            section: "5.1, 8.4",
            statement: "The L. Mouton algorithm is not able to safely approach a target which is near to an obstacle.",
            setup: report,
            measure: settles,
            on_fail: MOUTON_REBUILT,
        }, || r.get("8.4", s, "-", MOUTON).map(|a| (!a.metrics.reached, steps(a)))),
        about_mouton(r, Spec {
            id: "8.4-mouton-behind",
            section: "5.1, 8.4",
            statement: "The L. Mouton algorithm is not able to safely approach a target which is near to an obstacle.",
            setup: ours,
            measure: settles,
            on_fail: MOUTON_REBUILT,
        }, || r.get("8.4", behind, "-", MOUTON).map(|a| (!a.metrics.reached, steps(a)))),
    ]
}

/// The report's own chapter 8 comparisons of the two planners: (experiment, scenario,
/// Wilschut's variant).
const COMPARISONS: [(&str, &str, &str); 5] = [
    ("8.1", S7_2, "-"),
    ("8.1", "ch8_1_one_obstacle", "-"),
    ("8.2.1", "ch8_2_1_two_obstacles", "-"),
    ("8.2.2", S8_2_2, DEFAULT_WEIGHT),
    ("8.4", "ch8_4_target_near_obstacle", "-"),
];

fn section_8_5(r: &Rows<'_>) -> Vec<Claim> {
    let own = |w| -> Option<Vec<(&Row, &Row)>> {
        COMPARISONS.iter().map(|(e, s, v)| Some((r.get(e, s, v, w)?, r.mouton(e, s, v)?))).collect()
    };
    // Ours: every row of ours with a Mouton row beside it, chapter 7 set-ups included.
    let pooled = |w: PlannerLabel| -> Vec<(&Row, &Row)> {
        r.rows
            .iter()
            .filter(|x| x.key.planner == w)
            .filter_map(|x| {
                let m = r.rows.iter().find(|m| {
                    m.key.planner == MOUTON
                        && m.key.experiment == x.key.experiment
                        && m.key.scenario == x.key.scenario
                        && (m.key.variant == x.key.variant || m.key.variant == "-")
                })?;
                Some((x, m))
            })
            .collect()
    };
    let shorter = |a: &Row, b: &Row| match (time(a), time(b)) {
        (Some(x), Some(y)) => x < y,
        (Some(_), None) => true,
        _ => false,
    };
    let smoother = |a: &Row, b: &Row| matches!((a.metrics.sparc, b.metrics.sparc), (Some(x), Some(y)) if x > y);
    let both = |a: &Row, b: &Row| a.metrics.reached && b.metrics.reached;
    vec![
        per_profile(r, Spec {
            id: "8.5-time",
            section: "8.5",
            statement: "The new algorithm has a consistently shorter task completion time.",
            setup: Setup::Report("the report's five chapter 8 comparisons: 8.1 on and off the line, 8.2.1, 8.2.2 (the printed weight), 8.4"),
            measure: "in every comparison it reaches sooner than Mouton, or Mouton does not reach; the share over every run of ours with both planners is given beside",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let pairs = own(w)?;
            let ok_n = pairs.iter().filter(|(a, b)| shorter(a, b)).count();
            let all = pooled(w);
            let all_n = all.iter().filter(|(a, b)| shorter(a, b)).count();
            Some((ok_n == pairs.len(), format!("shorter in {ok_n} of {}; ours, pooled over every run: {all_n} of {}", pairs.len(), all.len())))
        }),
        per_profile(r, Spec {
            id: "8.5-smooth",
            section: "8.5",
            statement: "The new algorithm generates a smoother velocity profile.",
            setup: Setup::Report("the report's chapter 8 comparisons in which both planners reach"),
            measure: "SPARC of the speed from the start to the arrival (within 0.1 m, still moving: not rest to rest) closer to zero than Mouton's in each; the pooled share over every run of ours is given beside",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let pairs: Vec<_> = own(w)?.into_iter().filter(|(a, b)| both(a, b)).collect();
            let ok_n = pairs.iter().filter(|(a, b)| smoother(a, b)).count();
            let all: Vec<_> = pooled(w).into_iter().filter(|(a, b)| both(a, b)).collect();
            let all_n = all.iter().filter(|(a, b)| smoother(a, b)).count();
            Some((
                !pairs.is_empty() && ok_n == pairs.len(),
                format!("smoother in {ok_n} of {} both reach; ours, pooled: {all_n} of {}", pairs.len(), all.len()),
            ))
        }),
    ]
}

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

fn setup_text(s: Setup) -> String {
    match s {
        Setup::Report(t) => format!("the report's: {t}"),
        Setup::Ours(t) => format!("**ours**: {t}"),
    }
}

/// `claims.md`; `sensitivity` is the rendered table of Mouton's readings, if run.
#[must_use]
pub fn render(claims: &[Claim], sensitivity: Option<&str>) -> String {
    let (passed, total) = tally(claims);
    let mut out = String::new();
    let _ = writeln!(out, "# The report's claims, checked\n");
    let _ = writeln!(
        out,
        "Generated by `cargo xtask compare` from the runs in `table.md`. Each claim of report\n\
         sections 7 and 8 is judged on the measured numbers; a claim about Wilschut's planner is\n\
         judged for the profile as printed and for the corrected one. Each claim gives the report's\n\
         sentence, the set-up it is judged on (the report's own, or **ours**), and the measure and\n\
         threshold with the reason for the threshold. A FAIL means the measured numbers do not bear\n\
         the claim out, not that something crashed; each FAIL carries a reading: *finding* (the\n\
         sentence does not hold for the code), *reconstruction* (it depends on how Mouton's lost\n\
         planner was rebuilt) or *set-up* (the report gives too little to rebuild the set-up).\n\n\
         Speed kinks: corners of the speed profile, where its rate of change moves by at least\n\
         {KINK_JUMP} a_max within {KINK_STEPS} steps (as sharp as full acceleration to cruising in 1/16 s).\n\
         Strong speed peaks: peaks {:.0}% of the top speed above the troughs on either side. Both\n\
         are measured from the start to the arrival; contacts also over the settling window.\n",
        100.0 * STRONG_PEAK
    );
    let _ = writeln!(out, "**{passed} of {total} judgements pass.**");
    for kind in [ReadingKind::Finding, ReadingKind::Reconstruction, ReadingKind::SetUp] {
        let _ = writeln!(out, "- FAIL, {}: {}", kind.as_str(), fails_by_reading(claims, kind).len());
    }
    let _ = writeln!(out);
    for c in claims {
        let _ = writeln!(out, "## {} `{}`\n\n> {}\n", c.section, c.id, c.statement);
        let _ = writeln!(out, "- Set-up: {}", setup_text(c.setup));
        let _ = writeln!(out, "- Measure: {}\n", c.measure);
        let _ = writeln!(out, "| planner | verdict | measured | reading |\n|---|---|---|---|");
        for j in &c.judgements {
            let v = match j.verdict {
                Verdict::Pass => "PASS",
                Verdict::Fail => "**FAIL**",
            };
            let reading = match j.reading {
                Some(r) if j.verdict == Verdict::Fail => {
                    let figs = if r.kind == ReadingKind::Finding {
                        let links: Vec<String> = j.figures.iter().map(|f| format!("[figure](figures/{f})")).collect();
                        format!(" ({})", links.join(", "))
                    } else {
                        String::new()
                    };
                    format!("*{}*: {}{figs}", r.kind.as_str(), r.why)
                }
                _ => String::new(),
            };
            let _ = writeln!(
                out,
                "| {} | {v} | {} | {} |",
                j.who,
                j.evidence.replace('|', "\\|"),
                reading.replace('|', "\\|")
            );
        }
        let _ = writeln!(out);
    }
    if let Some(s) = sensitivity {
        out.push_str(s);
    }
    out
}
