//! Every claim of report sections 7 and 8, checked against the measured rows.
//!
//! A claim about Wilschut's planner is judged once per profile (as printed, corrected); a
//! FAIL is reported like a PASS, with the numbers behind it.

use std::fmt::Write as _;

use crate::planners::PlannerSpec;
use crate::reproduce::Row;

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

struct Rows<'a>(&'a [Row]);

impl<'a> Rows<'a> {
    fn get(&self, experiment: &str, scenario: &str, variant: &str, spec: PlannerSpec) -> &'a Row {
        self.0
            .iter()
            .find(|r| r.experiment == experiment && r.scenario == scenario && r.variant == variant && r.spec == spec)
            .unwrap_or_else(|| panic!("no row {experiment} {scenario} {variant} {spec}"))
    }

    /// Mouton's row for a variant: Mouton runs once (variant `-`) where the variants only
    /// change Wilschut's settings.
    fn mouton(&self, experiment: &str, scenario: &str, variant: &str) -> &'a Row {
        let m = PlannerSpec::MOUTON;
        let found = self
            .0
            .iter()
            .find(|r| r.experiment == experiment && r.scenario == scenario && r.variant == variant && r.spec == m);
        found.unwrap_or_else(|| self.get(experiment, scenario, "-", m))
    }
}

const WILSCHUT: [PlannerSpec; 2] = [PlannerSpec::AS_PRINTED, PlannerSpec::CORRECTED];

/// A claim about Wilschut's planner, judged for each profile.
fn per_profile(section: &'static str, statement: &'static str, judge: impl Fn(PlannerSpec) -> (bool, String)) -> Claim {
    let judgements = WILSCHUT
        .iter()
        .map(|&w| {
            let (ok, evidence) = judge(w);
            Judgement { who: w.label(), verdict: Verdict::of(ok), evidence }
        })
        .collect();
    Claim { section, statement, judgements }
}

fn steps(r: &Row) -> String {
    if r.metrics.reached {
        format!("reached in {} steps ({:.2} s)", r.metrics.steps, r.metrics.steps as f64 / 32.0)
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

/// Judges every claim.
#[must_use]
#[allow(clippy::too_many_lines)]
pub fn evaluate(rows: &[Row]) -> Vec<Claim> {
    let r = Rows(rows);
    let m = PlannerSpec::MOUTON;
    let mut claims = Vec::new();

    // 7.2
    claims.push(per_profile("7.2", "Avoiding an obstacle directly in front, the acceleration jumps from full acceleration to full deceleration (a dip in the speed).", |w| {
        let x = r.get("7.2", "s7_2_one_obstacle_undamped", "no decay", w);
        (x.metrics.acceleration_reversals >= 1, format!("{} acceleration reversals, {} speed peaks", x.metrics.acceleration_reversals, x.metrics.speed_peaks))
    }));
    claims.push(per_profile(
        "7.2",
        "A decaying repulsion removes the bump in the speed, at the price of a detour (a longer path).",
        |w| {
            let a = r.get("7.2", "s7_2_one_obstacle_undamped", "no decay", w);
            let b = r.get("7.2", "s7_2_one_obstacle_undamped", "decay 0.9", w);
            let fewer = b.metrics.speed_peaks + b.metrics.acceleration_reversals
                <= a.metrics.speed_peaks + a.metrics.acceleration_reversals;
            (
                fewer && b.metrics.path_length > a.metrics.path_length,
                format!(
                    "speed peaks + reversals {} → {} with decay 0.9; path {:.3} → {:.3} m",
                    a.metrics.speed_peaks + a.metrics.acceleration_reversals,
                    b.metrics.speed_peaks + b.metrics.acceleration_reversals,
                    a.metrics.path_length,
                    b.metrics.path_length
                ),
            )
        },
    ));

    // 7.3
    let s73 = "s7_3_target_approach";
    claims.push(per_profile(
        "7.3",
        "Undamped (α_v = 0), the robot keeps oscillating around the target at its eigenfrequency.",
        |w| {
            let x = r.get("7.3", s73, "zeta 0", w);
            (
                x.extra.final_swing > 0.5,
                format!("still {:.2} m from the target within the last 2 s of 10 s", x.extra.final_swing),
            )
        },
    ));
    claims.push(per_profile("7.3", "Under-damped (ζ = 0.5), the robot overshoots the target.", |w| {
        let x = r.get("7.3", s73, "zeta 0.5", w);
        (x.extra.overshoot > 0.1, format!("overshoot {:.3} m", x.extra.overshoot))
    }));
    claims.push(per_profile("7.3", "Critically or over-damped (ζ = 1, 2), the robot does not overshoot.", |w| {
        let a = r.get("7.3", s73, "zeta 1", w);
        let b = r.get("7.3", s73, "zeta 2", w);
        (
            a.extra.overshoot < 0.05 && b.extra.overshoot < 0.05,
            format!("overshoot {:.3} m (ζ = 1), {:.3} m (ζ = 2)", a.extra.overshoot, b.extra.overshoot),
        )
    }));
    claims.push(per_profile("7.3", "A higher damping ratio approaches more slowly.", |w| {
        let a = r.get("7.3", s73, "zeta 1", w);
        let b = r.get("7.3", s73, "zeta 2", w);
        let ok = matches!((a.extra.settle_time, b.extra.settle_time), (Some(x), Some(y)) if y > x);
        (
            ok,
            format!(
                "within 0.1 m for good after {} s (ζ = 1) and {} s (ζ = 2)",
                fmt_opt(a.extra.settle_time),
                fmt_opt(b.extra.settle_time)
            ),
        )
    }));
    claims.push(per_profile("7.3", "The landing limit reduces the error about as fast as ζ = 1 (within a factor 1.5).", |w| {
        let a = r.get("7.3", s73, "zeta 1", w);
        let b = r.get("7.3", s73, "landing, zeta 0", w);
        let ok = matches!((a.extra.settle_time, b.extra.settle_time), (Some(x), Some(y)) if y <= 1.5 * x && y >= x / 1.5);
        (ok, format!("settled after {} s (landing limit) against {} s (ζ = 1)", fmt_opt(b.extra.settle_time), fmt_opt(a.extra.settle_time)))
    }));
    claims.push(per_profile(
        "7.3",
        "... but the velocity oscillates around the target with a larger amplitude than with ζ = 1.",
        |w| {
            let a = r.get("7.3", s73, "zeta 1", w);
            let b = r.get("7.3", s73, "landing, zeta 0", w);
            (
                b.extra.late_speed > a.extra.late_speed,
                format!(
                    "speed up to {:.3} m/s in the last 5 s (landing limit) against {:.3} m/s (ζ = 1)",
                    b.extra.late_speed, a.extra.late_speed
                ),
            )
        },
    ));
    claims.push(per_profile("7.3", "The landing limit with slight over-damping is fast with fewer oscillations (the preferred setting).", |w| {
        let a = r.get("7.3", s73, "landing, zeta 0", w);
        let b = r.get("7.3", s73, "landing, zeta 1.2", w);
        let c = r.get("7.3", s73, "zeta 1", w);
        let fast = matches!((b.extra.settle_time, c.extra.settle_time), (Some(y), Some(x)) if y <= 1.5 * x);
        (
            fast && b.extra.late_speed < a.extra.late_speed,
            format!(
                "settled after {} s (ζ = 1: {} s); speed up to {:.3} m/s in the last 5 s against {:.3} m/s for the landing limit alone",
                fmt_opt(b.extra.settle_time),
                fmt_opt(c.extra.settle_time),
                b.extra.late_speed,
                a.extra.late_speed
            ),
        )
    }));
    {
        let x = r.mouton("7.3", s73, "zeta 0");
        let top = x.recording.trace.records.iter().map(|q| q.velocity.norm()).fold(0.0, f64::max);
        claims.push(Claim {
            section: "3.2, 5.1",
            statement: "Mouton always accelerates to its maximum speed and, undamped, oscillates around the target.",
            judgements: vec![Judgement {
                who: m.label(),
                verdict: Verdict::of(x.extra.final_swing > 0.2 && top > 0.99 * 4.0),
                evidence: format!(
                    "top speed {top:.2} m/s; still {:.2} m from the target in the last 2 s",
                    x.extra.final_swing
                ),
            }],
        });
    }

    // 7.4
    claims.push(per_profile(
        "7.4",
        "With the inverse Hessian the robot is slower (about 140 steps against about 100).",
        |w| {
            let a = r.get("7.4", "mfile_hessian_test", "without Hessian", w);
            let b = r.get("7.4", "mfile_hessian_test", "with Hessian", w);
            (
                a.metrics.reached && b.metrics.reached && b.metrics.steps > a.metrics.steps,
                format!("without: {}; with: {}", steps(a), steps(b)),
            )
        },
    ));

    // 7.6 / 8.3
    claims.push(per_profile("7.6", "A head-on obstacle at maximum speed is avoided and the target reached.", |w| {
        let x = r.get("8.3", "mfile_move1_diag_headon", "-", w);
        (x.metrics.reached && !x.metrics.collided, steps(x))
    }));
    claims.push(per_profile("7.6", "Obstacles at maximum speed from right to left, from the lower right and from the bottom are avoided and the target reached.", |w| {
        let names = ["mfile_move2_right_to_left", "mfile_move3_lowright_to_upleft", "mfile_move4_bottom_to_top"];
        let xs: Vec<&Row> = names.iter().map(|n| r.get("8.3", n, "-", w)).collect();
        let ok = xs.iter().all(|x| x.metrics.reached && !x.metrics.collided);
        (ok, xs.iter().map(|x| steps(x)).collect::<Vec<_>>().join("; "))
    }));
    claims.push(per_profile(
        "7.6",
        "An obstacle chasing the robot causes a collision when the robot slows near the target.",
        |w| {
            let x = r.get("8.3", "mfile_move5_chasing", "-", w);
            (x.metrics.collided, format!("{}; min clearance {} m", steps(x), fmt_opt(x.metrics.min_clearance)))
        },
    ));
    claims.push(per_profile("7.7", "With a moving target the path depends on α_p and α_v (path lengths differ by more than 10%), and the target is reached.", |w| {
        let a = r.get("8.3", "s7_7_moving_target", "zeta 1", w);
        let b = r.get("8.3", "s7_7_moving_target", "alpha_v 0", w);
        let ratio = b.metrics.path_length / a.metrics.path_length;
        (a.metrics.reached && b.metrics.reached && (ratio - 1.0).abs() > 0.1, format!("path {:.2} m (ζ = 1) and {:.2} m (α_v = 0)", a.metrics.path_length, b.metrics.path_length))
    }));
    {
        let outside = |spec: PlannerSpec| {
            rows.iter()
                .filter(|x| x.spec == spec && x.metrics.time_outside_field > 0.0)
                .map(|x| format!("{} ({:.2} s)", x.scenario, x.metrics.time_outside_field))
                .collect::<Vec<_>>()
        };
        let mut judgements = Vec::new();
        for spec in PlannerSpec::ALL {
            let o = outside(spec);
            judgements.push(Judgement {
                who: spec.label(),
                verdict: Verdict::of(!o.is_empty()),
                evidence: if o.is_empty() {
                    "never left the field".into()
                } else {
                    format!("left the field in {}", o.join(", "))
                },
            });
        }
        claims.push(Claim {
            section: "7.8",
            statement: "The robot does not always stay inside the field at high speed, in both algorithms.",
            judgements,
        });
    }

    // 8.1
    {
        let x = r.get("8.1", "s7_2_one_obstacle_undamped", "-", m);
        claims.push(Claim {
            section: "8.1",
            statement: "Mouton cannot avoid an obstacle placed exactly between robot and target.",
            judgements: vec![Judgement {
                who: m.label(),
                verdict: Verdict::of(!x.metrics.reached),
                evidence: steps(x),
            }],
        });
    }
    claims.push(per_profile("8.1", "Wilschut's planner passes the obstacle exactly on the line.", |w| {
        let x = r.get("8.1", "s7_2_one_obstacle_undamped", "-", w);
        (x.metrics.reached, steps(x))
    }));
    let s81 = "ch8_1_one_obstacle";
    claims.push(per_profile("8.1", "Wilschut's planner completes the task faster than Mouton's.", |w| {
        let (a, b) = (r.get("8.1", s81, "-", w), r.get("8.1", s81, "-", m));
        let ok = matches!((time(a), time(b)), (Some(x), Some(y)) if x < y);
        (ok, format!("{:} s against {} s", fmt_opt(time(a)), fmt_opt(time(b))))
    }));
    claims.push(per_profile("8.1", "Its average speed is about 0.5 m/s higher (0.25 to 0.75 m/s).", |w| {
        let (a, b) = (r.get("8.1", s81, "-", w), r.get("8.1", s81, "-", m));
        let d = a.metrics.average_speed - b.metrics.average_speed;
        (
            (0.25..=0.75).contains(&d),
            format!("{:.3} against {:.3} m/s: {d:+.3} m/s", a.metrics.average_speed, b.metrics.average_speed),
        )
    }));
    claims.push(per_profile("8.1", "Its path is slightly longer (longer, by at most 25%).", |w| {
        let (a, b) = (r.get("8.1", s81, "-", w), r.get("8.1", s81, "-", m));
        let ratio = a.metrics.path_length / b.metrics.path_length;
        (
            ratio > 1.0 && ratio <= 1.25,
            format!(
                "{:.3} against {:.3} m ({:+.1}%)",
                a.metrics.path_length,
                b.metrics.path_length,
                100.0 * (ratio - 1.0)
            ),
        )
    }));
    claims.push(per_profile("8.1", "Its velocity profile has fewer discontinuities (acceleration reversals).", |w| {
        let (a, b) = (r.get("8.1", s81, "-", w), r.get("8.1", s81, "-", m));
        (
            a.metrics.acceleration_reversals < b.metrics.acceleration_reversals,
            format!("{} against {} reversals", a.metrics.acceleration_reversals, b.metrics.acceleration_reversals),
        )
    }));

    // 8.2.1
    let s821 = "ch8_2_1_two_obstacles";
    claims.push(per_profile(
        "8.2.1",
        "Wilschut's planner leaves the two-obstacle minimum faster than Mouton's.",
        |w| {
            let (a, b) = (r.get("8.2.1", s821, "-", w), r.get("8.2.1", s821, "-", m));
            let ok = matches!((time(a), time(b)), (Some(x), Some(y)) if x < y);
            (ok, format!("{} against Mouton {}", steps(a), steps(b)))
        },
    ));
    claims.push(per_profile(
        "8.2.1",
        "Its escape causes only two slight velocity discontinuities (at most two acceleration reversals).",
        |w| {
            let a = r.get("8.2.1", s821, "-", w);
            (
                a.metrics.acceleration_reversals <= 2,
                format!(
                    "{} acceleration reversals, {} speed peaks",
                    a.metrics.acceleration_reversals, a.metrics.speed_peaks
                ),
            )
        },
    ));
    {
        let b = r.get("8.2.1", s821, "-", m);
        let ok = b.extra.first_ghost_step.is_some_and(|s| s >= 32) && b.metrics.speed_peaks > 3;
        claims.push(Claim {
            section: "8.2.1",
            statement:
                "Mouton enters the minimum and waits at least a second for a ghost; its speed fluctuates strongly.",
            judgements: vec![Judgement {
                who: m.label(),
                verdict: Verdict::of(ok),
                evidence: format!(
                    "first ghost at step {}, ghosts in {} steps, {} speed peaks, {} reversals",
                    b.extra.first_ghost_step.map_or("-".into(), |s| s.to_string()),
                    b.extra.ghost_steps,
                    b.metrics.speed_peaks,
                    b.metrics.acceleration_reversals
                ),
            }],
        });
    }

    // 8.2.2
    let s822 = "ch8_2_2_three_obstacles";
    claims.push(per_profile(
        "8.2.2",
        "With a low escape weight the robot stays trapped in the three-obstacle pocket.",
        |w| {
            let a = r.get("8.2.2", s822, "low weight", w);
            (!a.metrics.reached, format!("{}, {:.2} m from the target", steps(a), a.metrics.final_distance))
        },
    ));
    claims.push(per_profile("8.2.2", "With a higher escape weight it escapes.", |w| {
        let a = r.get("8.2.2", s822, "high weight", w);
        (a.metrics.reached, steps(a))
    }));
    claims.push(per_profile("8.2.2", "Mouton escapes too, but takes over four times as long.", |w| {
        let (a, b) = (r.get("8.2.2", s822, "high weight", w), r.mouton("8.2.2", s822, "high weight"));
        let ok = b.metrics.reached && a.metrics.reached && b.metrics.steps > 4 * a.metrics.steps;
        (
            ok,
            format!(
                "Mouton {} against {}: {:.1}×",
                steps(b),
                steps(a),
                b.metrics.steps as f64 / a.metrics.steps as f64
            ),
        )
    }));

    // 8.3
    {
        let x = r.get("8.3", "mfile_move1_diag_headon", "-", m);
        claims.push(Claim {
            section: "3.3, 8.3",
            statement: "Mouton cannot avoid a head-on collision at maximum speed.",
            judgements: vec![Judgement {
                who: m.label(),
                verdict: Verdict::of(x.metrics.collided),
                evidence: steps(x),
            }],
        });
    }
    claims.push(per_profile(
        "8.3",
        "Mouton cannot intercept a moving target efficiently: Wilschut's planner reaches it sooner.",
        |w| {
            let (a, b) =
                (r.get("8.3", "s7_7_moving_target", "zeta 1", w), r.mouton("8.3", "s7_7_moving_target", "zeta 1"));
            let ok = match (time(a), time(b)) {
                (Some(x), Some(y)) => x < y,
                (Some(_), None) => true,
                _ => false,
            };
            (ok, format!("{} against Mouton {}", steps(a), steps(b)))
        },
    ));

    // 8.4
    claims.push(per_profile("8.4", "Wilschut's planner reaches a target inside an obstacle's influence zone.", |w| {
        let a = r.get("8.4", "ch8_4_target_near_obstacle", "-", w);
        let b = r.get("8.4", "ch8_4_target_near_obstacle_behind", "-", w);
        (
            a.metrics.reached && b.metrics.reached && !a.metrics.collided && !b.metrics.collided,
            format!("{}; behind: {}", steps(a), steps(b)),
        )
    }));
    {
        let a = r.get("8.4", "ch8_4_target_near_obstacle", "-", m);
        let b = r.get("8.4", "ch8_4_target_near_obstacle_behind", "-", m);
        claims.push(Claim {
            section: "5.1, 8.4",
            statement: "Mouton cannot settle on a target inside an obstacle's influence zone.",
            judgements: vec![Judgement {
                who: m.label(),
                verdict: Verdict::of(!a.metrics.reached && !b.metrics.reached),
                evidence: format!("{}; behind: {}", steps(a), steps(b)),
            }],
        });
    }

    // 8.5
    let pairs = |w: PlannerSpec| -> Vec<(&Row, &Row)> {
        rows.iter()
            .filter(|x| x.spec == w && x.experiment.starts_with('8'))
            .map(|x| (x, r.mouton(x.experiment, x.scenario, x.variant)))
            .collect()
    };
    claims.push(per_profile(
        "8.5",
        "Wilschut's planner has a consistently shorter completion time (every chapter 8 run both complete).",
        |w| {
            let both: Vec<_> = pairs(w).into_iter().filter(|(a, b)| a.metrics.reached && b.metrics.reached).collect();
            let faster = both.iter().filter(|(a, b)| a.metrics.steps < b.metrics.steps).count();
            (
                !both.is_empty() && faster == both.len(),
                format!("faster in {faster} of {} runs both completed", both.len()),
            )
        },
    ));
    claims.push(per_profile(
        "8.5",
        "Wilschut's planner has a smoother velocity profile (SPARC closer to zero in every chapter 8 run).",
        |w| {
            let both: Vec<_> =
                pairs(w).into_iter().filter(|(a, b)| a.metrics.sparc.is_some() && b.metrics.sparc.is_some()).collect();
            let smoother = both.iter().filter(|(a, b)| a.metrics.sparc > b.metrics.sparc).count();
            (!both.is_empty() && smoother == both.len(), format!("smoother in {smoother} of {} runs", both.len()))
        },
    ));
    claims
}

/// `claims.md`.
#[must_use]
pub fn render(claims: &[Claim]) -> String {
    let total = claims.iter().map(|c| c.judgements.len()).sum::<usize>();
    let passed = claims.iter().flat_map(|c| &c.judgements).filter(|j| j.verdict == Verdict::Pass).count();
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
