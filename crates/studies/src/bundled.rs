//! The bundled scenarios (`bench-scenarios/`): every obstacle set of the appendix's
//! `Algorithm()`, every chapter 7 and 8 set-up, with the report's defaults.
//!
//! They are generated from the golden scenarios (`reference/golden/scenarios`, the report's
//! own parameter arrays) plus the set-ups the golden set lacks, so that the two cannot drift
//! apart: `compare scenarios` rewrites them, and a test checks the committed files against
//! this generator.

use std::path::Path;

use harness::io;
use serde_json::{Map, Value};
use world::{Limits, Scenario};

/// The step limit of the bundled scenarios: 1000 steps, 31.25 s. The printed `MaxSteps` of
/// 150 (4.7 s) is too short for Mouton's slow escapes.
pub const BENCH_MAX_STEPS: u64 = 1000;

/// One bundled scenario: its name, the report section it comes from, and what the report
/// says happens there.
#[derive(Debug, Clone, Copy)]
pub struct BenchEntry {
    pub name: &'static str,
    pub section: &'static str,
    pub report_says: &'static str,
}

/// Every bundled scenario, in table order. Those named like a golden scenario are converted
/// from it; the others are built by [`extra_scenario`].
pub const ENTRIES: &[BenchEntry] = &[
    BenchEntry { name: "s7_2_one_obstacle_undamped", section: "7.2, 8.1", report_says: "An obstacle directly between robot and target, undamped (α_v = 0). Wilschut: a smooth path; a dip in the speed where the repulsion suddenly balances the attraction (full acceleration to full deceleration); a second bump when v_RO changes sign; undamped oscillation at the target. Mouton cannot pass an obstacle exactly on the line (8.1)." },
    BenchEntry { name: "s7_3_target_approach", section: "7.3", report_says: "No obstacle. α_v = 0 oscillates at the eigenfrequency; ζ < 1 overshoots; ζ ≥ 1 does not, and a higher ζ is slower; the landing limit reduces the error about as fast as ζ = 1, with larger velocity oscillations; the landing limit with slight over-damping is the preferred setting." },
    BenchEntry { name: "mfile_hessian_test", section: "7.4", report_says: "Four obstacles between robot and target ('Hesian test'). Without the Hessian about 100 steps (3.1 s), with it about 140 (4.4 s); the path is smoother without." },
    BenchEntry { name: "mfile_locmin_one", section: "7.2, 7.5", report_says: "'Local minimum, one obstacle': on the start-target diagonal, printed constants (ζ = 1)." },
    BenchEntry { name: "mfile_locmin_two", section: "7.5", report_says: "'Local minimum, two obstacles', printed constants: the escape force, perpendicular to the repulsion, leads the robot past; small velocity oscillations when it switches on and off." },
    BenchEntry { name: "mfile_locmin_three", section: "7.5", report_says: "'Local minimum, three obstacles' (a pocket), printed constants." },
    BenchEntry { name: "mfile_tricky", section: "7.5", report_says: "'Tricky': three obstacles around the diagonal; probably the configuration of Fig. 7.17 (lost)." },
    BenchEntry { name: "mfile_move1_diag_headon", section: "7.6 (Fig. 7.19), 8.3", report_says: "An obstacle head-on from the upper right at v_max: avoided, target reached. Mouton cannot avoid a head-on collision at maximum velocity (3.3, 8.3). The only active obstacle row of the printed Algorithm()." },
    BenchEntry { name: "mfile_move2_right_to_left", section: "7.6 (Fig. 7.20)", report_says: "An obstacle from right to left at v_max: avoided, target reached." },
    BenchEntry { name: "mfile_move3_lowright_to_upleft", section: "7.6 (Fig. 7.21)", report_says: "An obstacle from the lower right to the upper left at v_max: avoided, target reached." },
    BenchEntry { name: "mfile_move4_bottom_to_top", section: "7.6 (Fig. 7.22)", report_says: "An obstacle from bottom to top at v_max: avoided, target reached." },
    BenchEntry { name: "mfile_move5_chasing", section: "7.6 (Figs. 7.23-7.24)", report_says: "An obstacle chasing the robot at v_max: avoided far from the target; when the robot decelerates near the target, a collision occurs." },
    BenchEntry { name: "s7_7_moving_target", section: "7.7, 8.3", report_says: "The target moves from the upper left towards the lower right (configuration lost; this one is ours). The path depends on α_p and α_v: Ge & Cui intercept rather than chase. Mouton cannot intercept a moving target efficiently (8.3)." },
    BenchEntry { name: "mfile_border_trouble", section: "7.8", report_says: "'Border Trouble': an obstacle near the bottom edge. The robot does not always stay inside the field at high speed, in both algorithms; the wall ghost works in some cases, not all." },
    BenchEntry { name: "ch8_1_one_obstacle", section: "8.1", report_says: "One obstacle shifted 0.05 m off the robot-target line (the report shifts it so that Mouton can pass; this row comes from the printed 'Random' block). Wilschut: a slightly longer path, an average speed about 0.5 m/s higher, a shorter completion time, fewer velocity discontinuities." },
    BenchEntry { name: "ch8_1_one_obstacle_alt", section: "8.1", report_says: "As ch8_1_one_obstacle, with the obstacle at (1.55, 1.45): 0.071 m off the line." },
    BenchEntry { name: "ch8_2_1_two_obstacles", section: "8.2.1", report_says: "Two obstacles closing the diagonal. Wilschut avoids the minimum before entering it, fast, with only two slight velocity discontinuities; Mouton enters it, waits at least 1 s for a ghost, and its speed fluctuates strongly." },
    BenchEntry { name: "ch8_2_2_three_obstacles", section: "8.2.2", report_says: "A three-obstacle pocket, printed escape weight (base 100). Escape depends on the weight: a low weight fails (a slight curve at x ≈ 1-1.5, then trapped), a higher weight escapes. Mouton escapes too, but takes over four times as long." },
    BenchEntry { name: "ch8_2_2_three_obstacles_w10", section: "8.2.2", report_says: "The pocket with escape weight base 10 (a candidate for the report's failing weight, lost in extraction)." },
    BenchEntry { name: "ch8_2_2_three_obstacles_w20", section: "8.2.2", report_says: "The pocket with escape weight base 20 (a candidate for the report's failing weight)." },
    BenchEntry { name: "ch8_2_2_three_obstacles_w1000", section: "8.2.2", report_says: "The pocket with escape weight base 1000 (a higher weight)." },
    BenchEntry { name: "ch8_4_target_near_obstacle", section: "8.4", report_says: "The target inside an obstacle's influence zone (obstacle 0.8 m below it). Wilschut reaches it, thanks to the ρ_t^k factor (k = 2); Mouton overshoots, collides and is trapped in a spurious minimum (5.1)." },
    BenchEntry { name: "ch8_4_target_near_obstacle_behind", section: "8.4", report_says: "As ch8_4_target_near_obstacle, with the obstacle 0.8 m beyond the target on the robot-target line." },
    BenchEntry { name: "mfile_random", section: "appendix", report_says: "'Random': seven obstacles, one far outside the field (the dummy the printed EscapeForce needs, which crashes with no obstacle)." },
    BenchEntry { name: "sens_ch8_1_one_obstacle_flip_as_printed", section: "sensitivity", report_says: "ch8_1_one_obstacle with the escape-side `end` left where the extraction printed it (always flip)." },
    BenchEntry { name: "sens_ch8_4_target_near_obstacle_behind_flip_as_printed", section: "sensitivity", report_says: "ch8_4_target_near_obstacle_behind, escape side always flipped." },
    BenchEntry { name: "sens_mfile_hessian_test_flip_as_printed", section: "sensitivity", report_says: "mfile_hessian_test, escape side always flipped." },
    BenchEntry { name: "sens_mfile_hessian_test_with_hessian", section: "7.4", report_says: "mfile_hessian_test with the (partly reconstructed) Hessian_Local: the report says about 140 steps." },
    BenchEntry { name: "sens_mfile_move1_diag_headon_flip_as_printed", section: "sensitivity", report_says: "mfile_move1_diag_headon, escape side always flipped." },
    BenchEntry { name: "sens_mfile_move4_bottom_to_top_flip_as_printed", section: "sensitivity", report_says: "mfile_move4_bottom_to_top, escape side always flipped." },
    BenchEntry { name: "sens_mfile_random_flip_as_printed", section: "sensitivity", report_says: "mfile_random, escape side always flipped." },
];

/// The printed `Constants` as settings for Wilschut's planner (ζ = 1).
fn printed_constants() -> Value {
    let values = [2.0, 2.0, 2.0, 10.0, 20f64.sqrt(), 1.0, 0.5, 1.0, 5.0];
    let constants = world::scenario::appendix::CONSTANT_KEYS.iter().zip(values);
    Value::Object(constants.map(|(k, v)| ((*k).to_string(), Value::from(v))).collect::<Map<_, _>>())
}

/// The bundled scenarios that have no golden counterpart.
#[must_use]
pub fn extra_scenario(name: &str) -> Option<Scenario> {
    let mut s = match name {
        "s7_3_target_approach" => Scenario::report(name, vec![]),
        "s7_7_moving_target" => {
            let mut s = Scenario::report(name, vec![]);
            s.target.position = [1.0, 4.5];
            s.target.velocity = [0.5, -0.5];
            s
        }
        _ => return None,
    };
    s.settings.insert("wilschut".into(), printed_constants());
    Some(s)
}

/// Builds every bundled scenario, reading the golden ones from `golden_dir`.
pub fn build_all(golden_dir: &Path) -> anyhow::Result<Vec<Scenario>> {
    let mut out = Vec::new();
    for entry in ENTRIES {
        let mut s = match extra_scenario(entry.name) {
            Some(s) => s,
            None => {
                let path = golden_dir.join(format!("{}.json", entry.name));
                let mut s = io::read_scenario(&path, &Limits::default())?;
                s.source = format!("reference/golden/scenarios/{}.json (report appendix A.6 arrays)", entry.name);
                s
            }
        };
        s.name = entry.name.to_string();
        s.max_steps = BENCH_MAX_STEPS;
        s.description = format!("Report {}: {}", entry.section, entry.report_says);
        if s.source.is_empty() {
            s.source = format!("report section {}", entry.section);
        }
        out.push(s);
    }
    Ok(out)
}

/// The `bench-scenarios/README.md` table.
#[must_use]
pub fn readme(scenarios: &[Scenario]) -> String {
    let mut out = String::from(
        "# Bundled scenarios\n\n\
         Generated by `cargo run -p compare -- scenarios` from the report's own parameter arrays\n\
         (`reference/golden/scenarios`, appendix A.6) and the chapter 7 set-ups the golden set lacks;\n\
         do not edit by hand. Each is a 5 m × 5 m field, `dt` = 1/32 s, 1000 steps, a point robot\n\
         from (0, 0) at rest (`v_max` 4 m/s, `a_max` 5 m/s², 1 kg, `τ0` 5 N), target (4, 4), obstacle\n\
         radius 0.5 m, completion within 0.1 m, unless the table says otherwise. `settings.wilschut`\n\
         holds the report's constants for the set-up (chapter 8 and section 7.2 are undamped,\n\
         `alpha_v = 0`; the others use the printed ζ = 1).\n\n\
         | scenario | report | obstacles | what the report says happens |\n|---|---|---|---|\n",
    );
    for (s, e) in scenarios.iter().zip(ENTRIES) {
        let obstacles = s
            .obstacles
            .iter()
            .map(|o| match &o.motion {
                world::Motion::ConstantVelocity { velocity } if *velocity == [0.0, 0.0] => {
                    format!("({}, {})", o.centre[0], o.centre[1])
                }
                world::Motion::ConstantVelocity { velocity } => {
                    format!("({}, {}) moving ({:.2}, {:.2})", o.centre[0], o.centre[1], velocity[0], velocity[1])
                }
                world::Motion::Keyframes { keys, .. } => {
                    format!("({}, {}) on {} keyframes", o.centre[0], o.centre[1], keys.len())
                }
            })
            .collect::<Vec<_>>()
            .join(", ");
        out.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            s.name,
            e.section,
            if obstacles.is_empty() { "none".into() } else { obstacles },
            e.report_says
        ));
    }
    out.push_str(
        "\nSweep presets are in `sweeps/`; `docs/sweeps-and-clusters.md` gives the sweep format. The\n\
         studies that run on these scenarios are data too, in `studies/`: `chapter8.json` (the report's\n\
         chapter 7 and 8 experiments), the BARN and DynaBARN entrants, and `neighbourhoods.json` (the\n\
         chosen entrants again at every point of a grid of settings round their own).\n",
    );
    out
}

/// Writes every bundled scenario and the README into `out`.
pub fn write_all(golden_dir: &Path, out: &Path) -> anyhow::Result<usize> {
    let scenarios = build_all(golden_dir)?;
    io::prepare_output_dir(out)?;
    for s in &scenarios {
        io::write_atomic(&out.join(format!("{}.json", s.name)), s.to_json_pretty().as_bytes())?;
    }
    io::write_atomic(&out.join("README.md"), readme(&scenarios).as_bytes())?;
    io::settle_outputs(out, "scenarios")?;
    Ok(scenarios.len())
}

/// Helper for tests and experiments: a bundled scenario by name.
pub fn load(dir: &Path, name: &str) -> anyhow::Result<Scenario> {
    io::read_scenario(&dir.join(format!("{name}.json")), &Limits::default())
}
