//! `compare reproduce`: the report's chapter 7 and 8 experiments on the bundled scenarios,
//! into `table.md`, `table.csv`, `claims.md` and `figures/*.svg`.

use std::path::Path;

use rayon::prelude::*;
use world::metrics::Metrics;
use world::{CommandFlags, Scenario, SettingValue, Settings, SimConfig, Vec2};

use crate::bench;
use crate::claims;
use crate::episode::{self, Recording, METRIC_COLUMNS};
use crate::io;
use crate::planners::PlannerSpec;
use crate::plot;
use crate::table::{Cell, Csv, Exporter, Markdown, Table};

/// One set of settings an experiment runs with.
#[derive(Debug, Clone)]
pub struct Variant {
    pub label: &'static str,
    /// Settings on top of the scenario's, keyed `planner.key` or bare.
    pub settings: Vec<(&'static str, SettingValue)>,
}

impl Variant {
    fn plain() -> Variant {
        Variant { label: "-", settings: vec![] }
    }
}

/// One experiment: a scenario, the planners to compare, the variants.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub id: &'static str,
    pub title: &'static str,
    pub scenario: &'static str,
    pub planners: Vec<PlannerSpec>,
    pub variants: Vec<Variant>,
    /// Observe the whole episode: never complete (tolerance 0), this many steps.
    pub observe_steps: Option<u64>,
}

fn num(x: f64) -> SettingValue {
    SettingValue::Number(x)
}

fn on(b: bool) -> SettingValue {
    SettingValue::Bool(b)
}

const WILSCHUT: [PlannerSpec; 2] = [PlannerSpec::AS_PRINTED, PlannerSpec::CORRECTED];

/// The experiments, in table order.
#[must_use]
pub fn experiments() -> Vec<Experiment> {
    let all = PlannerSpec::ALL.to_vec();
    // α_v = ζ √(2 α_p M) with α_p = 10, M = 1 kg.
    let zeta = |z: f64| z * 20f64.sqrt();
    vec![
        Experiment {
            id: "7.2",
            title: "Obstacle avoidance, undamped, landing limit on",
            scenario: "s7_2_one_obstacle_undamped",
            planners: WILSCHUT.to_vec(),
            variants: vec![
                Variant { label: "no decay", settings: vec![("wilschut.landing_limit", on(true))] },
                Variant {
                    label: "decay 0.5",
                    settings: vec![
                        ("wilschut.landing_limit", on(true)),
                        ("wilschut.decay", on(true)),
                        ("wilschut.decay_factor", num(0.5)),
                    ],
                },
                Variant {
                    label: "decay 0.9",
                    settings: vec![
                        ("wilschut.landing_limit", on(true)),
                        ("wilschut.decay", on(true)),
                        ("wilschut.decay_factor", num(0.9)),
                    ],
                },
            ],
            observe_steps: None,
        },
        Experiment {
            id: "7.3",
            title: "Target approach: damping and the landing limit (10 s observed)",
            scenario: "s7_3_target_approach",
            planners: all.clone(),
            variants: vec![
                Variant { label: "zeta 0", settings: vec![("wilschut.alpha_v", num(zeta(0.0)))] },
                Variant { label: "zeta 0.5", settings: vec![("wilschut.alpha_v", num(zeta(0.5)))] },
                Variant { label: "zeta 1", settings: vec![("wilschut.alpha_v", num(zeta(1.0)))] },
                Variant { label: "zeta 2", settings: vec![("wilschut.alpha_v", num(zeta(2.0)))] },
                Variant {
                    label: "landing, zeta 0",
                    settings: vec![("wilschut.alpha_v", num(0.0)), ("wilschut.landing_limit", on(true))],
                },
                Variant {
                    label: "landing, zeta 1.2",
                    settings: vec![("wilschut.alpha_v", num(zeta(1.2))), ("wilschut.landing_limit", on(true))],
                },
            ],
            observe_steps: Some(320),
        },
        Experiment {
            id: "7.4",
            title: "The inverse Hessian",
            scenario: "mfile_hessian_test",
            planners: WILSCHUT.to_vec(),
            variants: vec![
                Variant { label: "without Hessian", settings: vec![("wilschut.hessian", on(false))] },
                Variant { label: "with Hessian", settings: vec![("wilschut.hessian", on(true))] },
            ],
            observe_steps: None,
        },
        Experiment {
            id: "7.8",
            title: "Space boundaries",
            scenario: "mfile_border_trouble",
            planners: all.clone(),
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
        Experiment {
            id: "8.1",
            title: "One obstacle on the line",
            scenario: "s7_2_one_obstacle_undamped",
            planners: all.clone(),
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
        Experiment {
            id: "8.1",
            title: "One obstacle 0.05 m off the line",
            scenario: "ch8_1_one_obstacle",
            planners: all.clone(),
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
        Experiment {
            id: "8.2.1",
            title: "Two obstacles",
            scenario: "ch8_2_1_two_obstacles",
            planners: all.clone(),
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
        Experiment {
            id: "8.2.2",
            title: "Three obstacles, low and high escape weight",
            scenario: "ch8_2_2_three_obstacles",
            planners: all.clone(),
            variants: vec![
                // As printed the weight is base^(log10 |F_rep|); corrected it is gain·|F_rep|.
                Variant {
                    label: "low weight",
                    settings: vec![("wilschut.escape_weight_base", num(20.0)), ("wilschut.escape_gain", num(0.2))],
                },
                Variant {
                    label: "high weight",
                    settings: vec![("wilschut.escape_weight_base", num(100.0)), ("wilschut.escape_gain", num(1.5))],
                },
            ],
            observe_steps: None,
        },
        Experiment {
            id: "8.3",
            title: "Head-on obstacle at v_max (7.6, Fig. 7.19)",
            scenario: "mfile_move1_diag_headon",
            planners: all.clone(),
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
        Experiment {
            id: "8.3",
            title: "Obstacle right to left (7.6, Fig. 7.20)",
            scenario: "mfile_move2_right_to_left",
            planners: all.clone(),
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
        Experiment {
            id: "8.3",
            title: "Obstacle lower right to upper left (7.6, Fig. 7.21)",
            scenario: "mfile_move3_lowright_to_upleft",
            planners: all.clone(),
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
        Experiment {
            id: "8.3",
            title: "Obstacle bottom to top (7.6, Fig. 7.22)",
            scenario: "mfile_move4_bottom_to_top",
            planners: all.clone(),
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
        Experiment {
            id: "8.3",
            title: "Obstacle chasing the robot (7.6, Figs. 7.23-7.24)",
            scenario: "mfile_move5_chasing",
            planners: all.clone(),
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
        Experiment {
            id: "8.3",
            title: "Moving target (7.7)",
            scenario: "s7_7_moving_target",
            planners: all.clone(),
            variants: vec![
                Variant { label: "zeta 1", settings: vec![] },
                Variant { label: "alpha_v 0", settings: vec![("wilschut.alpha_v", num(0.0))] },
            ],
            observe_steps: None,
        },
        Experiment {
            id: "8.4",
            title: "Target inside an influence zone",
            scenario: "ch8_4_target_near_obstacle",
            planners: all.clone(),
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
        Experiment {
            id: "8.4",
            title: "Target inside an influence zone, obstacle behind it",
            scenario: "ch8_4_target_near_obstacle_behind",
            planners: all,
            variants: vec![Variant::plain()],
            observe_steps: None,
        },
    ]
}

/// Measures beyond [`Metrics`] that some claims need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extra {
    /// How far the robot passes the target along the start-target line, m.
    pub overshoot: f64,
    /// When the robot comes within 0.1 m of the target for good, s.
    pub settle_time: Option<f64>,
    /// Largest distance to the target over the last 2 s, m.
    pub final_swing: f64,
    /// Largest speed over the second half of the episode, m/s: the amplitude of the velocity
    /// oscillation around the target once the approach is over.
    pub late_speed: f64,
    /// Steps with a ghost (Mouton) and the first of them.
    pub ghost_steps: u32,
    pub first_ghost_step: Option<u64>,
}

/// One row of the chapter 8 table.
#[derive(Debug, Clone)]
pub struct Row {
    pub experiment: &'static str,
    pub title: &'static str,
    pub scenario: &'static str,
    pub variant: &'static str,
    pub spec: PlannerSpec,
    pub metrics: Metrics,
    pub extra: Extra,
    pub recording: Recording,
    pub ranges: plot::Ranges,
}

fn extra_of(rec: &Recording, start: Vec2) -> Extra {
    let records = &rec.trace.records;
    let target = *rec.target.last().expect("the initial state is recorded");
    let axis = (target - start).try_normalize(0.0).unwrap_or_else(Vec2::zeros);
    let overshoot = records.iter().map(|r| (r.position - target).dot(&axis)).fold(0.0, f64::max);
    let settle_time =
        records.iter().rposition(|r| r.distance_to_target > 0.1).and_then(|i| records.get(i + 1)).map(|r| r.t);
    let tail = records.len().saturating_sub(64);
    let final_swing = records[tail..].iter().map(|r| r.distance_to_target).fold(0.0, f64::max);
    let t_end = records.last().map_or(0.0, |r| r.t);
    let late_speed = records.iter().filter(|r| r.t >= t_end / 2.0).map(|r| r.velocity.norm()).fold(0.0, f64::max);
    let ghost_steps = records.iter().filter(|r| r.flags.contains(CommandFlags::GHOST)).count() as u32;
    let first_ghost_step = records.iter().find(|r| r.flags.contains(CommandFlags::GHOST)).map(|r| r.step);
    Extra { overshoot, settle_time, final_swing, late_speed, ghost_steps, first_ghost_step }
}

/// Runs every experiment (in parallel; the rows come back in table order).
pub fn run_all(scenario_dir: &Path) -> anyhow::Result<Vec<Row>> {
    let mut jobs = Vec::new();
    for e in experiments() {
        let mut scenario = bench::load(scenario_dir, e.scenario)?;
        if let Some(n) = e.observe_steps {
            scenario.max_steps = n;
            scenario.completion_tolerance = f64::MIN_POSITIVE;
        }
        for (i, v) in e.variants.iter().enumerate() {
            for spec in &e.planners {
                // Variants that only change Wilschut's settings leave Mouton's run as it is:
                // Mouton runs once, as variant `-`.
                let only_wilschut = v.settings.iter().all(|(k, _)| k.starts_with("wilschut."));
                let mut label = v.label;
                if *spec == PlannerSpec::MOUTON && only_wilschut && e.variants.len() > 1 {
                    if i > 0 {
                        continue;
                    }
                    label = "-";
                }
                let settings: Settings = v.settings.iter().map(|(k, x)| ((*k).to_string(), x.clone())).collect();
                jobs.push((e.id, e.title, e.scenario, label, *spec, scenario.clone(), settings));
            }
        }
    }
    jobs.into_par_iter()
        .map(|(experiment, title, scenario_name, variant, spec, scenario, settings)| {
            let mut planner = spec
                .build(&scenario, &settings)
                .map_err(|e| crate::error::input(format!("experiment {experiment} {scenario_name} {variant}: {e}")))?;
            let (fixed_reach, influence) = planner.drawing_ranges();
            let recording = episode::record_episode(&scenario, &mut planner, SimConfig::default());
            let extra = extra_of(&recording, Vec2::from(scenario.robot.position));
            Ok(Row {
                experiment,
                title,
                scenario: scenario_name,
                variant,
                spec,
                metrics: recording.metrics,
                extra,
                recording,
                ranges: plot::Ranges { fixed_reach, influence },
            })
        })
        .collect()
}

/// The chapter 8 table.
#[must_use]
pub fn table(rows: &[Row]) -> Table {
    let mut columns = vec!["experiment", "scenario", "variant", "planner", "profile"];
    columns.extend(METRIC_COLUMNS);
    let mut t = Table::new("Chapter 7 and 8 experiments", &columns);
    for r in rows {
        let mut cells = vec![
            Cell::text(r.experiment),
            Cell::text(r.scenario),
            Cell::text(r.variant),
            Cell::text(r.spec.planner_name()),
            Cell::text(r.spec.profile_name()),
        ];
        cells.extend(episode::metric_cells(&r.metrics));
        t.push(cells);
    }
    t
}

/// The chapter 8 rows only, with the columns that carry the comparison, for the README.
#[must_use]
pub fn chapter8_table(rows: &[Row]) -> Table {
    let mut t = Table::new(
        "Chapter 8",
        &[
            "experiment",
            "scenario",
            "variant",
            "planner",
            "reached",
            "collided",
            "completion time s",
            "path length m",
            "average speed m/s",
            "min clearance m",
            "SPARC",
            "acceleration reversals",
        ],
    );
    for r in rows.iter().filter(|r| r.experiment.starts_with('8')) {
        let m = &r.metrics;
        t.push(vec![
            Cell::text(r.experiment),
            Cell::text(r.scenario),
            Cell::text(r.variant),
            Cell::text(r.spec.label()),
            Cell::Bool(m.reached),
            Cell::Bool(m.collided),
            Cell::opt(m.completion_time, 2),
            Cell::real(m.path_length, 2),
            Cell::real(m.average_speed, 2),
            Cell::opt(m.min_clearance, 2),
            Cell::opt(m.sparc, 2),
            Cell::Int(u64::from(m.acceleration_reversals)),
        ]);
    }
    t
}

fn figure_name(r: &Row) -> String {
    let v = if r.variant == "-" {
        String::new()
    } else {
        format!("__{}", r.variant.replace([' ', ','], "_").replace("__", "_"))
    };
    format!("{}_{}{}.svg", r.experiment.replace('.', "_"), r.scenario, v)
}

/// Writes everything into `out` and returns the table as Markdown.
pub fn write(rows: &[Row], out: &Path, scenario_dir: &Path) -> anyhow::Result<String> {
    let figures = out.join("figures");
    io::prepare_output_dir(&figures)?;
    let t = table(rows);
    let md = Markdown { heading: 0 }.render(&t);
    let preamble = "# Chapter 7 and 8 of Wilschut (2011), reproduced\n\n\
        Generated by `cargo xtask compare`. Mouton's planner, Wilschut's as printed (the report's\n\
        appendix code) and Wilschut's corrected, on the bundled scenarios (`bench-scenarios/`),\n\
        1000 steps of 1/32 s, completion within 0.1 m, an episode ends at the first contact.\n\
        Chapter 8's fairness setting is in the scenarios (Wilschut undamped, no landing limit).\n\
        Experiment 7.3 observes 10 s and never completes. `-`: no value (not reached, no obstacle).\n\
        Claims: `claims.md`. Figures: `figures/`.\n\n";
    io::write_atomic(&out.join("table.md"), format!("{preamble}{md}").as_bytes())?;
    io::write_atomic(&out.join("table.csv"), Csv.render(&t).as_bytes())?;
    io::write_atomic(&out.join("chapter8.md"), Markdown { heading: 0 }.render(&chapter8_table(rows)).as_bytes())?;
    io::write_atomic(&out.join("claims.md"), claims::render(&claims::evaluate(rows)).as_bytes())?;

    // One figure per experiment, scenario and variant, with every planner drawn.
    let mut groups: Vec<Vec<&Row>> = Vec::new();
    for r in rows {
        match groups.last_mut() {
            Some(g) if g[0].experiment == r.experiment && g[0].scenario == r.scenario && g[0].variant == r.variant => {
                g.push(r)
            }
            _ => groups.push(vec![r]),
        }
    }
    let rendered: Vec<anyhow::Result<(String, String)>> = groups
        .par_iter()
        .map(|g| {
            let scenario: Scenario = bench::load(scenario_dir, g[0].scenario)?;
            let labels: Vec<String> = g.iter().map(|r| r.spec.label()).collect();
            let runs: Vec<(&str, &Recording, plot::Ranges)> =
                g.iter().zip(&labels).map(|(r, l)| (l.as_str(), &r.recording, r.ranges)).collect();
            let title = if g[0].variant == "-" {
                format!("{} {}", g[0].experiment, g[0].title)
            } else {
                format!("{} {} ({})", g[0].experiment, g[0].title, g[0].variant)
            };
            Ok((figure_name(g[0]), plot::episode_figure(&scenario, &runs, &title)?))
        })
        .collect();
    for r in rendered {
        let (name, svg) = r?;
        io::write_atomic(&figures.join(name), svg.as_bytes())?;
    }
    Ok(md)
}
