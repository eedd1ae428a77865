//! Every claim of report sections 7 and 8, checked against the measured rows: one function
//! per report section, each finding its rows by their typed key.
//!
//! A claim about Wilschut's planner is judged once per profile (as printed, corrected); a
//! FAIL is reported like a PASS, with the numbers behind it. A claim whose rows the study did
//! not run is a FAIL that says so. Step counts are converted with each scenario's own time
//! step, speeds compared with its own `v_max`.

use std::fmt::Write as _;

use harness::registry::PlannerLabel;

use super::Row;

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

/// One judgement of one claim.
#[derive(Debug, Clone)]
pub struct Judgement {
    pub who: String,
    pub verdict: Verdict,
    pub evidence: String,
}

/// A claim of the report and its judgements.
#[derive(Debug, Clone)]
pub struct Claim {
    pub section: &'static str,
    pub statement: &'static str,
    pub judgements: Vec<Judgement>,
}

const MOUTON: PlannerLabel = PlannerLabel::MOUTON;
const WILSCHUT: [PlannerLabel; 2] = [PlannerLabel::AS_PRINTED, PlannerLabel::CORRECTED];

/// The measured rows, found by key.
struct Rows<'a>(&'a [Row]);

impl<'a> Rows<'a> {
    fn get(&self, experiment: &str, scenario: &str, variant: &str, planner: PlannerLabel) -> Option<&'a Row> {
        self.0.iter().find(|r| {
            let k = &r.key;
            k.experiment == experiment && k.scenario == scenario && k.variant == variant && k.planner == planner
        })
    }

    /// Mouton's row for a variant: Mouton runs once (variant `-`) where the variants only
    /// change Wilschut's settings.
    fn mouton(&self, experiment: &str, scenario: &str, variant: &str) -> Option<&'a Row> {
        self.get(experiment, scenario, variant, MOUTON).or_else(|| self.get(experiment, scenario, "-", MOUTON))
    }
}

/// The judgement of a claim whose rows are missing.
fn not_run(who: String) -> Judgement {
    Judgement { who, verdict: Verdict::Fail, evidence: "not run: the study has no such experiment".into() }
}

/// A claim about Wilschut's planner, judged for each profile; `judge` gives `None` when a
/// row it needs was not run.
fn per_profile(
    section: &'static str,
    statement: &'static str,
    judge: impl Fn(PlannerLabel) -> Option<(bool, String)>,
) -> Claim {
    let judgements = WILSCHUT
        .iter()
        .map(|&w| match judge(w) {
            Some((ok, evidence)) => Judgement { who: w.to_string(), verdict: Verdict::of(ok), evidence },
            None => not_run(w.to_string()),
        })
        .collect();
    Claim { section, statement, judgements }
}

/// A claim about Mouton's planner.
fn about_mouton(section: &'static str, statement: &'static str, judged: Option<(bool, String)>) -> Claim {
    let judgement = match judged {
        Some((ok, evidence)) => Judgement { who: MOUTON.to_string(), verdict: Verdict::of(ok), evidence },
        None => not_run(MOUTON.to_string()),
    };
    Claim { section, statement, judgements: vec![judgement] }
}

fn steps(r: &Row) -> String {
    if r.metrics.reached {
        format!("reached in {} steps ({:.2} s)", r.metrics.steps, r.metrics.steps as f64 * r.dt)
    } else {
        format!("{} after {} steps", r.metrics.outcome, r.metrics.steps)
    }
}

fn time(r: &Row) -> Option<f64> {
    r.metrics.completion_time
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.2}"))
}

fn section_7_2(r: &Rows<'_>) -> Vec<Claim> {
    let s = "s7_2_one_obstacle_undamped";
    vec![
        per_profile("7.2", "Avoiding an obstacle directly in front, the acceleration jumps from full acceleration to full deceleration (a dip in the speed).", |w| {
            let x = r.get("7.2", s, "no decay", w)?;
            Some((x.metrics.acceleration_reversals >= 1, format!("{} acceleration reversals, {} speed peaks", x.metrics.acceleration_reversals, x.metrics.speed_peaks)))
        }),
        per_profile("7.2", "A decaying repulsion removes the bump in the speed, at the price of a detour (a longer path).", |w| {
            let (a, b) = (r.get("7.2", s, "no decay", w)?, r.get("7.2", s, "decay 0.9", w)?);
            let bumps = |x: &Row| x.metrics.speed_peaks + x.metrics.acceleration_reversals;
            Some((
                bumps(b) <= bumps(a) && b.metrics.path_length > a.metrics.path_length,
                format!(
                    "speed peaks + reversals {} → {} with decay 0.9; path {:.3} → {:.3} m",
                    bumps(a),
                    bumps(b),
                    a.metrics.path_length,
                    b.metrics.path_length
                ),
            ))
        }),
    ]
}

fn section_7_3(r: &Rows<'_>) -> Vec<Claim> {
    let s = "s7_3_target_approach";
    let row = |variant: &str, w| r.get("7.3", s, variant, w);
    let settled_within =
        |a: Option<f64>, b: Option<f64>, factor: f64| matches!((a, b), (Some(y), Some(x)) if y <= factor * x);
    let mut out = vec![
        per_profile(
            "7.3",
            "Undamped (α_v = 0), the robot keeps oscillating around the target at its eigenfrequency.",
            |w| {
                let x = row("zeta 0", w)?;
                Some((
                    x.extra.final_swing > 0.5,
                    format!("still {:.2} m from the target within the last 2 s of 10 s", x.extra.final_swing),
                ))
            },
        ),
        per_profile("7.3", "Under-damped (ζ = 0.5), the robot overshoots the target.", |w| {
            let x = row("zeta 0.5", w)?;
            Some((x.extra.overshoot > 0.1, format!("overshoot {:.3} m", x.extra.overshoot)))
        }),
        per_profile("7.3", "Critically or over-damped (ζ = 1, 2), the robot does not overshoot.", |w| {
            let (a, b) = (row("zeta 1", w)?, row("zeta 2", w)?);
            Some((
                a.extra.overshoot < 0.05 && b.extra.overshoot < 0.05,
                format!("overshoot {:.3} m (ζ = 1), {:.3} m (ζ = 2)", a.extra.overshoot, b.extra.overshoot),
            ))
        }),
        per_profile("7.3", "A higher damping ratio approaches more slowly.", |w| {
            let (a, b) = (row("zeta 1", w)?, row("zeta 2", w)?);
            let ok = matches!((a.extra.settle_time, b.extra.settle_time), (Some(x), Some(y)) if y > x);
            Some((
                ok,
                format!(
                    "within 0.1 m for good after {} s (ζ = 1) and {} s (ζ = 2)",
                    fmt_opt(a.extra.settle_time),
                    fmt_opt(b.extra.settle_time)
                ),
            ))
        }),
        per_profile("7.3", "The landing limit reduces the error about as fast as ζ = 1 (within a factor 1.5).", |w| {
            let (a, b) = (row("zeta 1", w)?, row("landing, zeta 0", w)?);
            let (x, y) = (a.extra.settle_time, b.extra.settle_time);
            let ok = settled_within(y, x, 1.5) && settled_within(x, y, 1.5);
            Some((ok, format!("settled after {} s (landing limit) against {} s (ζ = 1)", fmt_opt(y), fmt_opt(x))))
        }),
        per_profile(
            "7.3",
            "... but the velocity oscillates around the target with a larger amplitude than with ζ = 1.",
            |w| {
                let (a, b) = (row("zeta 1", w)?, row("landing, zeta 0", w)?);
                Some((
                    b.extra.late_speed > a.extra.late_speed,
                    format!(
                        "speed up to {:.3} m/s in the last 5 s (landing limit) against {:.3} m/s (ζ = 1)",
                        b.extra.late_speed, a.extra.late_speed
                    ),
                ))
            },
        ),
        per_profile(
            "7.3",
            "The landing limit with slight over-damping is fast with fewer oscillations (the preferred setting).",
            |w| {
                let (a, b, c) = (row("landing, zeta 0", w)?, row("landing, zeta 1.2", w)?, row("zeta 1", w)?);
                let fast = settled_within(b.extra.settle_time, c.extra.settle_time, 1.5);
                Some((
                fast && b.extra.late_speed < a.extra.late_speed,
                format!(
                    "settled after {} s (ζ = 1: {} s); speed up to {:.3} m/s in the last 5 s against {:.3} m/s for the landing limit alone",
                    fmt_opt(b.extra.settle_time),
                    fmt_opt(c.extra.settle_time),
                    b.extra.late_speed,
                    a.extra.late_speed
                ),
            ))
            },
        ),
    ];
    let mouton = r.mouton("7.3", s, "zeta 0").map(|x| {
        let top = x.recording.trace.records.iter().map(|q| q.velocity.norm()).fold(0.0, f64::max);
        (
            x.extra.final_swing > 0.2 && top > 0.99 * x.v_max,
            format!("top speed {top:.2} m/s; still {:.2} m from the target in the last 2 s", x.extra.final_swing),
        )
    });
    out.push(about_mouton(
        "3.2, 5.1",
        "Mouton always accelerates to its maximum speed and, undamped, oscillates around the target.",
        mouton,
    ));
    out
}

fn section_7_4(r: &Rows<'_>) -> Vec<Claim> {
    vec![per_profile("7.4", "With the inverse Hessian the robot is slower (about 140 steps against about 100).", |w| {
        let a = r.get("7.4", "mfile_hessian_test", "without Hessian", w)?;
        let b = r.get("7.4", "mfile_hessian_test", "with Hessian", w)?;
        Some((
            a.metrics.reached && b.metrics.reached && b.metrics.steps > a.metrics.steps,
            format!("without: {}; with: {}", steps(a), steps(b)),
        ))
    })]
}

fn section_7_6(r: &Rows<'_>) -> Vec<Claim> {
    vec![
        per_profile("7.6", "A head-on obstacle at maximum speed is avoided and the target reached.", |w| {
            let x = r.get("8.3", "mfile_move1_diag_headon", "-", w)?;
            Some((x.metrics.reached && !x.metrics.collided, steps(x)))
        }),
        per_profile("7.6", "Obstacles at maximum speed from right to left, from the lower right and from the bottom are avoided and the target reached.", |w| {
            let names = ["mfile_move2_right_to_left", "mfile_move3_lowright_to_upleft", "mfile_move4_bottom_to_top"];
            let xs = names.iter().map(|n| r.get("8.3", n, "-", w)).collect::<Option<Vec<&Row>>>()?;
            let ok = xs.iter().all(|x| x.metrics.reached && !x.metrics.collided);
            Some((ok, xs.iter().map(|x| steps(x)).collect::<Vec<_>>().join("; ")))
        }),
        per_profile("7.6", "An obstacle chasing the robot causes a collision when the robot slows near the target.", |w| {
            let x = r.get("8.3", "mfile_move5_chasing", "-", w)?;
            Some((x.metrics.collided, format!("{}; min clearance {} m", steps(x), fmt_opt(x.metrics.min_clearance))))
        }),
    ]
}

fn section_7_7(r: &Rows<'_>) -> Vec<Claim> {
    vec![per_profile("7.7", "With a moving target the path depends on α_p and α_v (path lengths differ by more than 10%), and the target is reached.", |w| {
        let a = r.get("8.3", "s7_7_moving_target", "zeta 1", w)?;
        let b = r.get("8.3", "s7_7_moving_target", "alpha_v 0", w)?;
        let ratio = b.metrics.path_length / a.metrics.path_length;
        Some((
            a.metrics.reached && b.metrics.reached && (ratio - 1.0).abs() > 0.1,
            format!("path {:.2} m (ζ = 1) and {:.2} m (α_v = 0)", a.metrics.path_length, b.metrics.path_length),
        ))
    })]
}

fn section_7_8(r: &Rows<'_>) -> Vec<Claim> {
    let judgements = [MOUTON, PlannerLabel::AS_PRINTED, PlannerLabel::CORRECTED]
        .iter()
        .map(|label| {
            let outside: Vec<String> =
                r.0.iter()
                    .filter(|x| x.key.planner == *label && x.metrics.time_outside_field > 0.0)
                    .map(|x| format!("{} ({:.2} s)", x.key.scenario, x.metrics.time_outside_field))
                    .collect();
            Judgement {
                who: label.to_string(),
                verdict: Verdict::of(!outside.is_empty()),
                evidence: if outside.is_empty() {
                    "never left the field".into()
                } else {
                    format!("left the field in {}", outside.join(", "))
                },
            }
        })
        .collect();
    vec![Claim {
        section: "7.8",
        statement: "The robot does not always stay inside the field at high speed, in both algorithms.",
        judgements,
    }]
}

fn section_8_1(r: &Rows<'_>) -> Vec<Claim> {
    let (on_line, s) = ("s7_2_one_obstacle_undamped", "ch8_1_one_obstacle");
    let pair = |w| Some((r.get("8.1", s, "-", w)?, r.get("8.1", s, "-", MOUTON)?));
    vec![
        about_mouton(
            "8.1",
            "Mouton cannot avoid an obstacle placed exactly between robot and target.",
            r.get("8.1", on_line, "-", MOUTON).map(|x| (!x.metrics.reached, steps(x))),
        ),
        per_profile("8.1", "Wilschut's planner passes the obstacle exactly on the line.", |w| {
            let x = r.get("8.1", on_line, "-", w)?;
            Some((x.metrics.reached, steps(x)))
        }),
        per_profile("8.1", "Wilschut's planner completes the task faster than Mouton's.", |w| {
            let (a, b) = pair(w)?;
            let ok = matches!((time(a), time(b)), (Some(x), Some(y)) if x < y);
            Some((ok, format!("{:} s against {} s", fmt_opt(time(a)), fmt_opt(time(b)))))
        }),
        per_profile("8.1", "Its average speed is about 0.5 m/s higher (0.25 to 0.75 m/s).", |w| {
            let (a, b) = pair(w)?;
            let d = a.metrics.average_speed - b.metrics.average_speed;
            Some((
                (0.25..=0.75).contains(&d),
                format!("{:.3} against {:.3} m/s: {d:+.3} m/s", a.metrics.average_speed, b.metrics.average_speed),
            ))
        }),
        per_profile("8.1", "Its path is slightly longer (longer, by at most 25%).", |w| {
            let (a, b) = pair(w)?;
            let ratio = a.metrics.path_length / b.metrics.path_length;
            Some((
                ratio > 1.0 && ratio <= 1.25,
                format!(
                    "{:.3} against {:.3} m ({:+.1}%)",
                    a.metrics.path_length,
                    b.metrics.path_length,
                    100.0 * (ratio - 1.0)
                ),
            ))
        }),
        per_profile("8.1", "Its velocity profile has fewer discontinuities (acceleration reversals).", |w| {
            let (a, b) = pair(w)?;
            Some((
                a.metrics.acceleration_reversals < b.metrics.acceleration_reversals,
                format!("{} against {} reversals", a.metrics.acceleration_reversals, b.metrics.acceleration_reversals),
            ))
        }),
    ]
}

fn section_8_2_1(r: &Rows<'_>) -> Vec<Claim> {
    let s = "ch8_2_1_two_obstacles";
    let mouton = r.get("8.2.1", s, "-", MOUTON);
    let waits = mouton.map(|b| {
        let ok = b.extra.first_ghost_step.is_some_and(|k| k as f64 * b.dt >= 1.0) && b.metrics.speed_peaks > 3;
        let evidence = format!(
            "first ghost at step {}, ghosts in {} steps, {} speed peaks, {} reversals",
            b.extra.first_ghost_step.map_or("-".into(), |k| k.to_string()),
            b.extra.ghost_steps,
            b.metrics.speed_peaks,
            b.metrics.acceleration_reversals
        );
        (ok, evidence)
    });
    vec![
        per_profile("8.2.1", "Wilschut's planner leaves the two-obstacle minimum faster than Mouton's.", |w| {
            let (a, b) = (r.get("8.2.1", s, "-", w)?, mouton?);
            let ok = matches!((time(a), time(b)), (Some(x), Some(y)) if x < y);
            Some((ok, format!("{} against Mouton {}", steps(a), steps(b))))
        }),
        per_profile(
            "8.2.1",
            "Its escape causes only two slight velocity discontinuities (at most two acceleration reversals).",
            |w| {
                let a = r.get("8.2.1", s, "-", w)?;
                Some((
                    a.metrics.acceleration_reversals <= 2,
                    format!(
                        "{} acceleration reversals, {} speed peaks",
                        a.metrics.acceleration_reversals, a.metrics.speed_peaks
                    ),
                ))
            },
        ),
        about_mouton(
            "8.2.1",
            "Mouton enters the minimum and waits at least a second for a ghost; its speed fluctuates strongly.",
            waits,
        ),
    ]
}

fn section_8_2_2(r: &Rows<'_>) -> Vec<Claim> {
    let s = "ch8_2_2_three_obstacles";
    vec![
        per_profile("8.2.2", "With a low escape weight the robot stays trapped in the three-obstacle pocket.", |w| {
            let a = r.get("8.2.2", s, "low weight", w)?;
            Some((!a.metrics.reached, format!("{}, {:.2} m from the target", steps(a), a.metrics.final_distance)))
        }),
        per_profile("8.2.2", "With a higher escape weight it escapes.", |w| {
            let a = r.get("8.2.2", s, "high weight", w)?;
            Some((a.metrics.reached, steps(a)))
        }),
        per_profile("8.2.2", "Mouton escapes too, but takes over four times as long.", |w| {
            let (a, b) = (r.get("8.2.2", s, "high weight", w)?, r.mouton("8.2.2", s, "high weight")?);
            let ok = b.metrics.reached && a.metrics.reached && b.metrics.steps > 4 * a.metrics.steps;
            let ratio = b.metrics.steps as f64 / a.metrics.steps as f64;
            Some((ok, format!("Mouton {} against {}: {ratio:.1}×", steps(b), steps(a))))
        }),
    ]
}

fn section_8_3(r: &Rows<'_>) -> Vec<Claim> {
    vec![
        about_mouton(
            "3.3, 8.3",
            "Mouton cannot avoid a head-on collision at maximum speed.",
            r.get("8.3", "mfile_move1_diag_headon", "-", MOUTON).map(|x| (x.metrics.collided, steps(x))),
        ),
        per_profile(
            "8.3",
            "Mouton cannot intercept a moving target efficiently: Wilschut's planner reaches it sooner.",
            |w| {
                let a = r.get("8.3", "s7_7_moving_target", "zeta 1", w)?;
                let b = r.mouton("8.3", "s7_7_moving_target", "zeta 1")?;
                let ok = match (time(a), time(b)) {
                    (Some(x), Some(y)) => x < y,
                    (Some(_), None) => true,
                    _ => false,
                };
                Some((ok, format!("{} against Mouton {}", steps(a), steps(b))))
            },
        ),
    ]
}

fn section_8_4(r: &Rows<'_>) -> Vec<Claim> {
    let (s, behind) = ("ch8_4_target_near_obstacle", "ch8_4_target_near_obstacle_behind");
    let both = |w| Some((r.get("8.4", s, "-", w)?, r.get("8.4", behind, "-", w)?));
    vec![
        per_profile("8.4", "Wilschut's planner reaches a target inside an obstacle's influence zone.", |w| {
            let (a, b) = both(w)?;
            let clean = |x: &Row| x.metrics.reached && !x.metrics.collided;
            Some((clean(a) && clean(b), format!("{}; behind: {}", steps(a), steps(b))))
        }),
        about_mouton(
            "5.1, 8.4",
            "Mouton cannot settle on a target inside an obstacle's influence zone.",
            both(MOUTON).map(|(a, b)| {
                (!a.metrics.reached && !b.metrics.reached, format!("{}; behind: {}", steps(a), steps(b)))
            }),
        ),
    ]
}

fn section_8_5(r: &Rows<'_>) -> Vec<Claim> {
    let pairs = |w: PlannerLabel| -> Vec<(&Row, &Row)> {
        r.0.iter()
            .filter(|x| x.key.planner == w && x.key.experiment.starts_with('8'))
            .filter_map(|x| Some((x, r.mouton(&x.key.experiment, &x.key.scenario, &x.key.variant)?)))
            .collect()
    };
    vec![
        per_profile(
            "8.5",
            "Wilschut's planner has a consistently shorter completion time (every chapter 8 run both complete).",
            |w| {
                let both: Vec<_> =
                    pairs(w).into_iter().filter(|(a, b)| a.metrics.reached && b.metrics.reached).collect();
                let faster = both.iter().filter(|(a, b)| a.metrics.steps < b.metrics.steps).count();
                Some((
                    !both.is_empty() && faster == both.len(),
                    format!("faster in {faster} of {} runs both completed", both.len()),
                ))
            },
        ),
        per_profile(
            "8.5",
            "Wilschut's planner has a smoother velocity profile (SPARC closer to zero in every chapter 8 run).",
            |w| {
                let both: Vec<_> = pairs(w)
                    .into_iter()
                    .filter(|(a, b)| a.metrics.sparc.is_some() && b.metrics.sparc.is_some())
                    .collect();
                let smoother = both.iter().filter(|(a, b)| a.metrics.sparc > b.metrics.sparc).count();
                Some((
                    !both.is_empty() && smoother == both.len(),
                    format!("smoother in {smoother} of {} runs", both.len()),
                ))
            },
        ),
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
    let r = Rows(&report);
    SECTIONS.iter().flat_map(|section| section(&r)).collect()
}

/// How many judgements pass, of how many.
#[must_use]
pub fn tally(claims: &[Claim]) -> (usize, usize) {
    let total = claims.iter().map(|c| c.judgements.len()).sum::<usize>();
    let passed = claims.iter().flat_map(|c| &c.judgements).filter(|j| j.verdict == Verdict::Pass).count();
    (passed, total)
}

/// `claims.md`.
#[must_use]
pub fn render(claims: &[Claim]) -> String {
    let (passed, total) = tally(claims);
    let mut out = String::new();
    let _ = writeln!(out, "# The report's claims, checked\n");
    let _ = writeln!(
        out,
        "Generated by `cargo xtask compare` from the runs in `table.md`. Each claim of report\n\
         sections 7 and 8 is judged on the measured numbers; a claim about Wilschut's planner is\n\
         judged for the profile as printed and for the corrected one. A FAIL means the measured\n\
         numbers do not bear the claim out, not that something crashed.\n"
    );
    let _ = writeln!(out, "**{passed} of {total} judgements pass.**\n");
    let _ = writeln!(out, "| report | claim | planner | verdict | measured |\n|---|---|---|---|---|");
    for c in claims {
        for j in &c.judgements {
            let v = match j.verdict {
                Verdict::Pass => "PASS",
                Verdict::Fail => "**FAIL**",
            };
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} |",
                c.section,
                c.statement,
                j.who,
                v,
                j.evidence.replace('|', "\\|")
            );
        }
    }
    out
}
