//! The claims of report chapter 8: Wilschut's planner against Mouton's.

use harness::registry::PlannerLabel;

use super::model::*;
use super::rows::*;
use crate::chapter8::Row;

pub(super) fn section_8_1(rows: &Rows<'_>) -> Vec<Claim> {
    let (on_line, s) = (S7_2, "ch8_1_one_obstacle");
    let shifted = Setup::Report(
        "Figs. 8.1-8.2: the obstacle 0.05 m off the line (`ch8_1_one_obstacle`), chapter 8's fairness setting",
    );
    let pair = |w| Some((rows.get("8.1", s, "-", w)?, rows.get("8.1", s, "-", MOUTON)?));
    vec![
        about_mouton(rows, Spec {
            id: "8.1-mouton-on-line",
            section: "8.1",
            statement: "Mouton's algorithm cannot avoid an obstacle placed exactly between target and robot.",
            setup: Setup::Report("8.1: the obstacle on the line (`s7_2_one_obstacle_undamped`)"),
            measure: "it does not reach",
            on_fail: MOUTON_REBUILT,
        }, || rows.get("8.1", on_line, "-", MOUTON).map(|mouton| (!mouton.metrics.reached, steps(mouton)))),
        per_profile(rows, Spec {
            id: "8.1-passes",
            section: "8.1",
            statement: "The new algorithm passes the obstacle placed exactly on the line.",
            setup: Setup::Report("8.1: the obstacle on the line (`s7_2_one_obstacle_undamped`)"),
            measure: "it reaches without contact",
            on_fail: finding("the code does not pass the obstacle on the line"),
        }, |w| {
            let on_line_run = rows.get("8.1", on_line, "-", w)?;
            Some((clean(on_line_run), steps(on_line_run)))
        }),
        per_profile(rows, Spec {
            id: "8.1-faster",
            section: "8.1",
            statement: "The new algorithm gives a shorter task completion time.",
            setup: shifted,
            measure: "its completion time is below Mouton's",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (wilschut, mouton) = pair(w)?;
            let ok = matches!((time(wilschut), time(mouton)), (Some(mouton), Some(y)) if mouton < y);
            Some((ok, format!("{} s against {} s", fmt_opt(time(wilschut)), fmt_opt(time(mouton)))))
        }),
        per_profile(rows, Spec {
            id: "8.1-speed",
            section: "8.1",
            statement: "The average velocity is 0.5 m/s higher.",
            setup: shifted,
            measure: "its average speed exceeds Mouton's by 0.25 to 0.75 m/s: \"0.5 m/s\" read to within half its value",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (wilschut, mouton) = pair(w)?;
            let d = wilschut.metrics.average_speed - mouton.metrics.average_speed;
            Some(((0.25..=0.75).contains(&d), format!("{:.3} against {:.3} m/s: {d:+.3} m/s", wilschut.metrics.average_speed, mouton.metrics.average_speed)))
        }),
        per_profile(rows, Spec {
            id: "8.1-path",
            section: "8.1",
            statement: "The new algorithm generates a slightly longer path.",
            setup: shifted,
            measure: "its path is longer than Mouton's by at most 25%: \"slightly\" read as a quarter at most",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (wilschut, mouton) = pair(w)?;
            let ratio = wilschut.metrics.path_length / mouton.metrics.path_length;
            Some((
                ratio > 1.0 && ratio <= 1.25,
                format!("{:.3} against {:.3} m ({:+.1}%)", wilschut.metrics.path_length, mouton.metrics.path_length, 100.0 * (ratio - 1.0)),
            ))
        }),
        per_profile(rows, Spec {
            id: "8.1-fewer",
            section: "8.1",
            statement: "The velocity profile of the new algorithm shows fewer discontinuities than Mouton's.",
            setup: shifted,
            measure: "fewer speed kinks than Mouton up to the arrival: corners of the speed profile, where its rate of change moves by ≥ a_max within two steps (the report speaks of the speed profile; acceleration reversals, which also count sideways full-force flips at constant speed, are reported beside)",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (wilschut, mouton) = pair(w)?;
            Some((wilschut.extra.speed_kinks < mouton.extra.speed_kinks, format!("{} against Mouton's {}", kinks(wilschut), kinks(mouton))))
        }),
    ]
}

pub(super) fn section_8_2_1(rows: &Rows<'_>) -> Vec<Claim> {
    let s = "ch8_2_1_two_obstacles";
    let setup = Setup::Report("Figs. 8.3-8.4: two obstacles forming a local minimum (`ch8_2_1_two_obstacles`)");
    vec![
        per_profile(rows, Spec {
            id: "8.2.1-faster",
            section: "8.2.1",
            statement: "The escape force starts an avoiding action before the robot enters the local minimum, which results in a fast task completion time (faster than Mouton).",
            setup,
            measure: "its completion time is below Mouton's",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (wilschut, mouton) = (rows.get("8.2.1", s, "-", w)?, rows.get("8.2.1", s, "-", MOUTON)?);
            let ok = matches!((time(wilschut), time(mouton)), (Some(x), Some(y)) if x < y);
            Some((ok, format!("{} against Mouton {}", steps(wilschut), steps(mouton))))
        }),
        per_profile(rows, Spec {
            id: "8.2.1-two",
            section: "8.2.1",
            statement: "The escape force only results in two slight discontinuities in the velocity profile.",
            setup,
            measure: "at most two speed kinks up to the arrival, and at most one strong speed peak (a dip of a quarter of the top speed would not be slight)",
            on_fail: finding("the escape causes more, or stronger, speed discontinuities"),
        }, |w| {
            let wilschut = rows.get("8.2.1", s, "-", w)?;
            Some((wilschut.extra.speed_kinks <= 2 && wilschut.extra.strong_peaks <= 1, kinks(wilschut)))
        }),
        about_mouton(rows, Spec {
            id: "8.2.1-mouton-waits",
            section: "8.2.1",
            statement: "The Mouton robot first enters the local minimum and has to wait until a virtual obstacle is created; the virtual obstacles cause strong fluctuations in the velocity profile.",
            setup,
            measure: "it slows below 10% of v_max (waits) between first moving at 0.5 m/s and its first ghost, then reaches; and its speed has at least three strong peaks (each a quarter of the top speed above its troughs)",
            on_fail: MOUTON_REBUILT,
        }, || {
            let mouton = rows.get("8.2.1", s, "-", MOUTON)?;
            let waits = mouton.extra.stall_speed.is_some_and(|v| v < 0.1 * mouton.v_max);
            let ok = waits && mouton.metrics.reached && mouton.extra.strong_peaks >= 3;
            let evidence = format!(
                "slowest before the first ghost {} m/s; first ghost at {} s; {}; {}",
                fmt_opt(mouton.extra.stall_speed),
                mouton.extra.first_ghost_step.map_or("-".into(), |k| format!("{:.2}", k as f64 * mouton.dt)),
                steps(mouton),
                kinks(mouton)
            );
            Some((ok, evidence))
        }),
    ]
}

/// The escape-weight range of 8.2.2, lowest first: `(variant, base, gain)`.
pub(super) fn weight_range<'a>(rows: &Rows<'a>, w: PlannerLabel) -> Vec<&'a Row> {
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
        rows.variants("8.2.2", S8_2_2, w).into_iter().filter(|run| run.key.variant.starts_with("weight ")).collect();
    xs.sort_by(|a, b| base(a).total_cmp(&base(b)));
    xs
}

/// The printed code's escape weight (base 100, gain 1.5), at which Mouton is compared.
pub(super) const DEFAULT_WEIGHT: &str = "weight 100, gain 1.5";

pub(super) fn section_8_2_2(rows: &Rows<'_>) -> Vec<Claim> {
    let setup = Setup::Report("Figs. 8.5-8.7: three obstacles forming a pocket (`ch8_2_2_three_obstacles`); the report's two weights are lost with its equations, so the claim is judged over a range of eight, printed base 2 to 1000 and corrected gain 0.05 to 6");
    let outcomes = |xs: &[&Row]| {
        xs.iter()
            .map(|run| format!("{}: {}", run.key.variant, if run.metrics.reached { "escapes" } else { "trapped" }))
            .collect::<Vec<_>>()
            .join(", ")
    };
    vec![
        per_profile(rows, Spec {
            id: "8.2.2-trapped",
            section: "8.2.2",
            statement: "It depends on the weight of the escape force whether an escape is possible: with a low weight the robot stays in the minimum.",
            setup,
            measure: "trapped (not reached in 1000 steps) at the lowest weight of the range",
            on_fail: finding("even the lowest weight escapes"),
        }, |w| {
            let xs = weight_range(rows, w);
            let low = xs.first()?;
            Some((!low.metrics.reached, outcomes(&xs)))
        }),
        per_profile(rows, Spec {
            id: "8.2.2-escapes",
            section: "8.2.2",
            statement: "When the weight is increased, the escape force is large enough to drive the robot away from the minimum.",
            setup,
            measure: "above one threshold every weight of the range escapes, and below it none does (the outcome switches once along the range), with the highest escaping",
            on_fail: finding("the outcome does not switch once with the weight"),
        }, |w| {
            let xs = weight_range(rows, w);
            let reached: Vec<bool> = xs.iter().map(|run| run.metrics.reached).collect();
            let switches = reached.windows(2).filter(|p| p[0] != p[1]).count();
            let ok = !reached.is_empty() && *reached.last()? && switches <= 1;
            Some((ok, format!("{switches} switch(es) along the range")))
        }),
        per_profile(rows, Spec {
            id: "8.2.2-mouton-4x",
            section: "8.2.2",
            statement: "The solution of Mouton also escapes the three-obstacle minimum, although its task completion time is over four times as long.",
            setup,
            measure: "at the printed code's escape weight (base 100, gain 1.5: the value of Fig. 8.6 is lost), both reach and Mouton takes more than four times the steps",
            on_fail: MOUTON_REBUILT,
        }, |w| {
            let (wilschut, mouton) = (rows.get("8.2.2", S8_2_2, DEFAULT_WEIGHT, w)?, rows.mouton("8.2.2", S8_2_2, DEFAULT_WEIGHT)?);
            let ok = mouton.metrics.reached && wilschut.metrics.reached && mouton.metrics.steps > 4 * wilschut.metrics.steps;
            let ratio = mouton.metrics.steps as f64 / wilschut.metrics.steps as f64;
            Some((ok, format!("Mouton {} against {}: {ratio:.1}×", steps(mouton), steps(wilschut))))
        }),
    ]
}

pub(super) fn section_8_3(rows: &Rows<'_>) -> Vec<Claim> {
    vec![
        about_mouton(rows, Spec {
            id: "8.3-mouton-head-on",
            section: "3.3, 8.3",
            statement: "L. Mouton could not avoid a head-on collision at maximum velocity.",
            setup: Setup::Report("the 7.6 head-on set-up (Fig. 7.19), watched 2 s past the arrival"),
            measure: "a contact",
            on_fail: MOUTON_REBUILT,
        }, || rows.get("7.6", "mfile_move1_diag_headon", "-", MOUTON).map(|mouton| (mouton.metrics.collided, steps(mouton)))),
        per_profile(rows, Spec {
            id: "8.3-intercept",
            section: "8.3",
            statement: "L. Mouton could not efficiently intercept a moving target (the new algorithm reaches it sooner).",
            setup: Setup::Ours("the report runs no Mouton on a moving target (it cites Mouton's own report); judged on the 7.7 set-up, ζ = 1"),
            measure: "its completion time is below Mouton's, or Mouton does not reach",
            on_fail: set_up("the report shows no Mouton run on a moving target"),
        }, |w| {
            let wilschut = rows.get("7.7", "s7_7_moving_target", "zeta 1", w)?;
            let mouton = rows.mouton("7.7", "s7_7_moving_target", "zeta 1")?;
            let ok = match (time(wilschut), time(mouton)) {
                (Some(mouton), Some(y)) => mouton < y,
                (Some(_), None) => true,
                _ => false,
            };
            Some((ok, format!("{} against Mouton {}", steps(wilschut), steps(mouton))))
        }),
    ]
}

pub(super) fn section_8_4(rows: &Rows<'_>) -> Vec<Claim> {
    let (s, behind) = ("ch8_4_target_near_obstacle", "ch8_4_target_near_obstacle_behind");
    let report =
        Setup::Report("Fig. 8.9: the target inside the obstacle's influence zone (`ch8_4_target_near_obstacle`)");
    let ours = Setup::Ours(
        "the obstacle behind the target (`ch8_4_target_near_obstacle_behind`), which the report does not describe",
    );
    let reaches = "reached without contact";
    let settles = "it never comes within 0.1 m (the completion rule) in 1000 steps";
    vec![
        per_profile(rows, Spec {
            id: "8.4-reaches",
            section: "8.4",
            statement: "Using the modified repulsive force of Ge and Cui (2000), approaching a target near an obstacle is not a problem.",
            setup: report,
            measure: reaches,
            on_fail: finding("the code does not reach the target near the obstacle"),
        }, |w| {
            let wilschut = rows.get("8.4", s, "-", w)?;
            Some((clean(wilschut), steps(wilschut)))
        }),
        per_profile(rows, Spec {
            id: "8.4-reaches-behind",
            section: "8.4",
            statement: "Using the modified repulsive force of Ge and Cui (2000), approaching a target near an obstacle is not a problem.",
            setup: ours,
            measure: reaches,
            on_fail: finding("the code does not reach the target with the obstacle behind it"),
        }, |w| {
            let wilschut = rows.get("8.4", behind, "-", w)?;
            Some((clean(wilschut), steps(wilschut)))
        }),
        about_mouton(rows, Spec {
            id: "8.4-mouton",
            section: "5.1, 8.4",
            statement: "The L. Mouton algorithm is not able to safely approach a target which is near to an obstacle.",
            setup: report,
            measure: settles,
            on_fail: MOUTON_REBUILT,
        }, || rows.get("8.4", s, "-", MOUTON).map(|mouton| (!mouton.metrics.reached, steps(mouton)))),
        about_mouton(rows, Spec {
            id: "8.4-mouton-behind",
            section: "5.1, 8.4",
            statement: "The L. Mouton algorithm is not able to safely approach a target which is near to an obstacle.",
            setup: ours,
            measure: settles,
            on_fail: MOUTON_REBUILT,
        }, || rows.get("8.4", behind, "-", MOUTON).map(|mouton| (!mouton.metrics.reached, steps(mouton)))),
    ]
}

/// The report's own chapter 8 comparisons of the two planners: (experiment, scenario,
/// Wilschut's variant).
pub(super) const COMPARISONS: [(&str, &str, &str); 5] = [
    ("8.1", S7_2, "-"),
    ("8.1", "ch8_1_one_obstacle", "-"),
    ("8.2.1", "ch8_2_1_two_obstacles", "-"),
    ("8.2.2", S8_2_2, DEFAULT_WEIGHT),
    ("8.4", "ch8_4_target_near_obstacle", "-"),
];

pub(super) fn section_8_5(rows: &Rows<'_>) -> Vec<Claim> {
    let own = |w| -> Option<Vec<(&Row, &Row)>> {
        COMPARISONS.iter().map(|(e, s, v)| Some((rows.get(e, s, v, w)?, rows.mouton(e, s, v)?))).collect()
    };
    // Ours: every row of ours with a Mouton row beside it, chapter 7 set-ups included.
    let pooled = |w: PlannerLabel| -> Vec<(&Row, &Row)> {
        rows.rows
            .iter()
            .filter(|run| run.key.planner == w)
            .filter_map(|run| {
                let m = rows.rows.iter().find(|m| {
                    m.key.planner == MOUTON
                        && m.key.experiment == run.key.experiment
                        && m.key.scenario == run.key.scenario
                        && (m.key.variant == run.key.variant || m.key.variant == "-")
                })?;
                Some((run, m))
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
        per_profile(rows, Spec {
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
        per_profile(rows, Spec {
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
