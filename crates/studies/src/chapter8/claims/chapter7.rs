//! The claims of report chapter 7: the behaviour of Wilschut's planner alone.

use harness::registry::PlannerLabel;

use super::model::*;
use super::rows::*;
use crate::chapter8::Row;

pub(super) fn section_7_2(rows: &Rows<'_>) -> Vec<Claim> {
    vec![
        per_profile(rows, Spec {
            id: "7.2-jump",
            section: "7.2",
            statement: "Avoiding an obstacle directly in front, at the balance of attraction and repulsion the acceleration jumps from maximum acceleration to maximum deceleration, which results in a dip in the velocity profile.",
            setup: Setup::Report("Figs. 7.1-7.3: the obstacle on the line, undamped, landing limit on (`s7_2_one_obstacle_undamped`, no decay)"),
            measure: "the first jump of the maximal control force (≥ 0.9 τ0) from speeding the robot up (≥ 0.5 τ0 along the velocity) to slowing it down (a braking part) within two steps comes before the closest approach to the obstacle (the balance point lies on the approach), and the speed then falls by ≥ 5% before rising again (the dip). The sliding-mode controller always applies τ0, so \"maximum deceleration\" is read as the full force turned to brake; the turn and the largest braking part over the next five steps are given",
            on_fail: finding("the code does not show the jump on the approach"),
        }, |w| {
            let no_decay = rows.get("7.2", S7_2, "no decay", w)?;
            let closest = no_decay.extra.closest_approach_time;
            let ok = matches!((no_decay.extra.jump, closest), (Some(j), Some(c)) if j.t <= c && j.dip);
            let jump = no_decay.extra.jump.map_or("no jump".to_string(), |j| {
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
        per_profile(rows, Spec {
            id: "7.2-decay",
            section: "7.2",
            statement: "A less abrupt decay of the repulsive forces eliminates the bump in the velocity profile; the price is a detour, a longer path.",
            setup: Setup::Report("Figs. 7.5-7.6, decay factor 0.9 (the decay law is lost with the equations; ours is `equations.md` 2.8)"),
            measure: "speed kinks after the closest approach (the bump comes as the robot passes the obstacle): fewer with decay 0.9 than without, and the path longer",
            on_fail: set_up("the report's decay law is lost; ours is reconstructed"),
        }, |w| {
            let (no_decay, decay) = (rows.get("7.2", S7_2, "no decay", w)?, rows.get("7.2", S7_2, "decay 0.9", w)?);
            Some((
                decay.extra.kinks_after_closest < no_decay.extra.kinks_after_closest && decay.metrics.path_length > no_decay.metrics.path_length,
                format!(
                    "speed kinks after the passing {} → {} with decay 0.9; path {:.3} → {:.3} m",
                    no_decay.extra.kinks_after_closest, decay.extra.kinks_after_closest, no_decay.metrics.path_length, decay.metrics.path_length
                ),
            ))
        }),
    ]
}

pub(super) const APPROACH: Setup =
    Setup::Report("Figs. 7.6-7.12: a free approach to the target, 10 s observed (`s7_3_target_approach`)");

pub(super) fn settled_within(a: Option<f64>, b: Option<f64>, factor: f64) -> bool {
    matches!((a, b), (Some(y), Some(x)) if y <= factor * x)
}

pub(super) fn section_7_3(rows: &Rows<'_>) -> Vec<Claim> {
    let row = |variant: &str, w| rows.get("7.3", S7_3, variant, w);
    let tuned = finding("the code does not behave as the sentence says");
    let mut out = vec![
        per_profile(rows, Spec {
            id: "7.3-undamped",
            section: "7.3",
            statement: "Undamped (α_v = 0), the robot does not slow down near the target but oscillates around it at its eigenfrequency.",
            setup: APPROACH,
            measure: "still more than 0.5 m from the target within the last 2 s of 10 s: an oscillation ten times the completion tolerance that has not died out",
            on_fail: tuned,
        }, |w| {
            let undamped = row("zeta 0", w)?;
            Some((undamped.extra.final_swing > 0.5, format!("still {:.2} m from the target within the last 2 s of 10 s", undamped.extra.final_swing)))
        }),
        per_profile(rows, Spec {
            id: "7.3-underdamped",
            section: "7.3",
            statement: "Under-damped (ζ = 0.5), the robot overshoots the target.",
            setup: APPROACH,
            measure: "it passes the target along the start-target line by more than 0.1 m, the completion tolerance",
            on_fail: tuned,
        }, |w| {
            let underdamped = row("zeta 0.5", w)?;
            Some((underdamped.extra.overshoot > 0.1, format!("overshoot {:.3} m", underdamped.extra.overshoot)))
        }),
        per_profile(rows, Spec {
            id: "7.3-no-overshoot",
            section: "7.3",
            statement: "Critically or over-damped (ζ = 1, 2), the robot does not overshoot the target.",
            setup: APPROACH,
            measure: "it passes the target by less than 0.05 m at ζ = 1 and at ζ = 2: half the completion tolerance, below what one step at the arrival speed carries it",
            on_fail: tuned,
        }, |w| {
            let (critical, overdamped) = (row("zeta 1", w)?, row("zeta 2", w)?);
            Some((
                critical.extra.overshoot < 0.05 && overdamped.extra.overshoot < 0.05,
                format!("overshoot {:.3} m (ζ = 1), {:.3} m (ζ = 2)", critical.extra.overshoot, overdamped.extra.overshoot),
            ))
        }),
        per_profile(rows, Spec {
            id: "7.3-slower",
            section: "7.3",
            statement: "The higher the damping ratio, the slower the robot approaches the target.",
            setup: APPROACH,
            measure: "it comes within 0.1 m for good later at ζ = 2 than at ζ = 1",
            on_fail: tuned,
        }, |w| {
            let (critical, overdamped) = (row("zeta 1", w)?, row("zeta 2", w)?);
            let ok = matches!((critical.extra.settle_time, overdamped.extra.settle_time), (Some(x), Some(y)) if y > x);
            Some((ok, format!("within 0.1 m for good after {} s (ζ = 1) and {} s (ζ = 2)", fmt_opt(critical.extra.settle_time), fmt_opt(overdamped.extra.settle_time))))
        }),
        per_profile(rows, Spec {
            id: "7.3-landing-fast",
            section: "7.3",
            statement: "Lowering the desired velocity near the target reduces the position error just as fast as a critically damped system.",
            setup: APPROACH,
            measure: "the landing limit (α_v = 0) and ζ = 1 settle within 0.1 m for good within a factor 1.5 of each other: \"just as fast\" read as the same to within half",
            on_fail: tuned,
        }, |w| {
            let (critical, landing) = (row("zeta 1", w)?, row("landing, zeta 0", w)?);
            let (critical_settle, landing_settle) = (critical.extra.settle_time, landing.extra.settle_time);
            let ok = settled_within(landing_settle, critical_settle, 1.5) && settled_within(critical_settle, landing_settle, 1.5);
            Some((ok, format!("settled after {} s (landing limit) against {} s (ζ = 1)", fmt_opt(landing_settle), fmt_opt(critical_settle))))
        }),
        per_profile(rows, Spec {
            id: "7.3-landing-oscillates",
            section: "7.3",
            statement: "... but the oscillations in the velocity profile of a critically damped system have a much smaller amplitude than when the desired velocity is lowered near the target.",
            setup: APPROACH,
            measure: "the largest speed over the second half of the 10 s (once the approach is over) is higher with the landing limit than at ζ = 1",
            on_fail: tuned,
        }, |w| {
            let (critical, landing) = (row("zeta 1", w)?, row("landing, zeta 0", w)?);
            Some((
                landing.extra.late_speed > critical.extra.late_speed,
                format!("speed up to {:.3} m/s in the last 5 s (landing limit) against {:.3} m/s (ζ = 1)", landing.extra.late_speed, critical.extra.late_speed),
            ))
        }),
        per_profile(rows, Spec {
            id: "7.3-preferred",
            section: "7.3",
            statement: "Lowering the desired velocity combined with slightly over-damped settings gives a fast approach with fewer oscillations around the target (the preferred setting).",
            setup: APPROACH,
            measure: "with the landing limit and ζ = 1.2 it settles within a factor 1.5 of ζ = 1, and its late speed is below that of the landing limit alone",
            on_fail: tuned,
        }, |w| {
            let (landing, landing_damped, critical) = (row("landing, zeta 0", w)?, row("landing, zeta 1.2", w)?, row("zeta 1", w)?);
            let fast = settled_within(landing_damped.extra.settle_time, critical.extra.settle_time, 1.5);
            Some((
                fast && landing_damped.extra.late_speed < landing.extra.late_speed,
                format!(
                    "settled after {} s (ζ = 1: {} s); speed up to {:.3} m/s in the last 5 s against {:.3} m/s for the landing limit alone",
                    fmt_opt(landing_damped.extra.settle_time), fmt_opt(critical.extra.settle_time), landing_damped.extra.late_speed, landing.extra.late_speed
                ),
            ))
        }),
    ];
    out.push(about_mouton(rows, Spec {
        id: "3.2-mouton-undamped",
        section: "3.2, 5.1",
        statement: "Mouton's approach always accelerates the robot to its maximum allowable velocity and, undamped, it oscillates around the target.",
        setup: Setup::Ours("the report shows no Mouton run for this; judged on the 7.3 set-up"),
        measure: "its top speed is within 1% of v_max and it is still more than 0.2 m (twice the tolerance) from the target within the last 2 s of 10 s",
        on_fail: MOUTON_REBUILT,
    }, || {
        let mouton = rows.mouton("7.3", S7_3, "zeta 0")?;
        let top = mouton.recording.trace.records.iter().map(|q| q.velocity.norm()).fold(0.0, f64::max);
        Some((
            mouton.extra.final_swing > 0.2 && top > 0.99 * mouton.v_max,
            format!("top speed {top:.2} m/s; still {:.2} m from the target in the last 2 s", mouton.extra.final_swing),
        ))
    }));
    out
}

pub(super) fn section_7_4(rows: &Rows<'_>) -> Vec<Claim> {
    let s = "mfile_hessian_test";
    let slower = |a: &Row, b: &Row| {
        (
            clean(a) && clean(b) && b.metrics.steps > a.metrics.steps,
            format!("without: {}; with: {}", steps(a), steps(b)),
        )
    };
    vec![
        per_profile(rows, Spec {
            id: "7.4-hessian",
            section: "7.4",
            statement: "With the inverse Hessian the robot is slower: about 140 steps against about 100 without it.",
            setup: Setup::Report("Figs. 7.13-7.16: four obstacles between robot and target (`mfile_hessian_test`); as printed with `Hessian_Local`, corrected with the report's scalarised 2×2 form (eq. 80) built from the exact second derivatives"),
            measure: "both runs reach without contact, and the one with the Hessian takes more steps",
            on_fail: finding("the report's scalarised Hessian, with exact entries, does not behave as the printed one"),
        }, |w| {
            let without = rows.get("7.4", s, "without Hessian", w)?;
            let with = if w == PlannerLabel::CORRECTED { "with scalarised Hessian" } else { "with Hessian" };
            let hessian = rows.get("7.4", s, with, w)?;
            Some(slower(without, hessian))
        }),
        for_profiles(rows, Spec {
            id: "7.4-full-hessian",
            section: "7.4",
            statement: "With the inverse Hessian the robot is slower (the true 4×4 Hessian).",
            setup: Setup::Ours("the corrected profile with the true 4×4 Hessian of the repulsive potential, which the report never used"),
            measure: "both runs reach without contact, and the one with the Hessian takes more steps",
            on_fail: finding("the true Hessian's inverse shrinks the repulsion so far that the robot collides"),
        }, &[PlannerLabel::CORRECTED], |w| {
            let without = rows.get("7.4", s, "without Hessian", w)?;
            let full_hessian = rows.get("7.4", s, "with Hessian", w)?;
            Some(slower(without, full_hessian))
        }),
    ]
}

pub(super) fn section_7_6(rows: &Rows<'_>) -> Vec<Claim> {
    let window = |x: &Row| {
        format!(
            "{}; clearance {} m (after the arrival {} m)",
            steps(x),
            x.metrics.min_clearance.map_or("-".into(), |c| format!("{c:.3}")),
            x.extra.window_clearance.map_or("-".into(), |c| format!("{c:.3}"))
        )
    };
    vec![
        per_profile(rows, Spec {
            id: "7.6-head-on",
            section: "7.6",
            statement: "An obstacle travelling head-on at maximum velocity is avoided and the target reached.",
            setup: Setup::Report("Fig. 7.19 (`mfile_move1_diag_headon`), watched 2 s past the arrival"),
            measure: "reached, and no contact over the task and the 2 s after it",
            on_fail: finding("the code collides with the head-on obstacle"),
        }, |w| {
            let head_on = rows.get("7.6", "mfile_move1_diag_headon", "-", w)?;
            Some((clean(head_on), window(head_on)))
        }),
        per_profile(rows, Spec {
            id: "7.6-crossing",
            section: "7.6",
            statement: "Obstacles travelling at maximum velocity from right to left, from the lower right corner and from the bottom are avoided and the target reached.",
            setup: Setup::Report("Figs. 7.20-7.22 (`mfile_move2..4`), watched 2 s past the arrival"),
            measure: "each of the three reached, and no contact over the task and the 2 s after it",
            on_fail: finding("the code collides with a crossing obstacle"),
        }, |w| {
            let names = ["mfile_move2_right_to_left", "mfile_move3_lowright_to_upleft", "mfile_move4_bottom_to_top"];
            let xs = names.iter().map(|n| rows.get("7.6", n, "-", w)).collect::<Option<Vec<&Row>>>()?;
            Some((xs.iter().all(|run| clean(run)), xs.iter().map(|run| window(run)).collect::<Vec<_>>().join("; ")))
        }),
        per_profile(rows, Spec {
            id: "7.6-chaser",
            section: "7.6",
            statement: "When the obstacle travels in the same direction as the robot and the target approach starts, the robot decelerates, which causes a collision.",
            setup: Setup::Report("Figs. 7.23-7.24 (`mfile_move5_chasing`), watched 2 s past the arrival"),
            measure: "a contact, over the task or the 2 s after the arrival (an obstacle at v_max crosses the 5 m field's diagonal in under 2 s: a chaser that has not caught up by then never will)",
            on_fail: finding("the chaser passes the robot without contact"),
        }, |w| {
            let chaser = rows.get("7.6", "mfile_move5_chasing", "-", w)?;
            Some((chaser.metrics.collided, window(chaser)))
        }),
    ]
}

pub(super) fn section_7_7(rows: &Rows<'_>) -> Vec<Claim> {
    vec![per_profile(
        rows,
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
            let critical = rows.get("7.7", "s7_7_moving_target", "zeta 1", w)?;
            let no_velocity_term = rows.get("7.7", "s7_7_moving_target", "alpha_v 0", w)?;
            let ratio = no_velocity_term.metrics.path_length / critical.metrics.path_length;
            Some((
                critical.metrics.reached && no_velocity_term.metrics.reached && (ratio - 1.0).abs() > 0.1,
                format!(
                    "path {:.2} m (ζ = 1) and {:.2} m (α_v = 0)",
                    critical.metrics.path_length, no_velocity_term.metrics.path_length
                ),
            ))
        },
    )]
}

pub(super) fn section_7_8(rows: &Rows<'_>) -> Vec<Claim> {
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
        let border = rows.get("7.8", "mfile_border_trouble", "-", label)?;
        let outside: Vec<String> = rows
            .rows
            .iter()
            .filter(|o| o.key.planner == label && o.metrics.time_outside_field > 0.0)
            .map(|o| format!("{} {} ({:.2} s)", o.key.experiment, o.key.scenario, o.metrics.time_outside_field))
            .collect();
        let elsewhere = if outside.is_empty() { "never".to_string() } else { outside.join(", ") };
        Some((
            border.metrics.time_outside_field > 0.0,
            format!(
                "{:.2} s outside in Border Trouble; outside in any run (ours): {elsewhere}",
                border.metrics.time_outside_field
            ),
        ))
    };
    let mut c = about_mouton(rows, spec(), || judge(MOUTON));
    c.judgements.extend(per_profile(rows, spec(), judge).judgements);
    vec![c]
}
