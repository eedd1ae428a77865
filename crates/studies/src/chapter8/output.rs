//! The chapter 8 outputs: the full table, the README's chapter 8 table, the claims and one
//! figure per experiment, scenario and variant.

use std::path::Path;

use rayon::prelude::*;
use reports::columns::{metric_cells, METRIC_COLUMNS};
use reports::plot;
use reports::table::{Cell, Csv, Exporter, Markdown, Table};
use world::Scenario;

use harness::episode::Recording;
use harness::io;

use super::readings::Readings;
use super::{claims, figure_name, Row};
use crate::bundled;

/// The chapter 8 table.
#[must_use]
pub fn table(rows: &[Row]) -> Table {
    let mut columns = vec!["experiment", "scenario", "variant", "planner", "profile"];
    columns.extend(METRIC_COLUMNS);
    let mut t = Table::new("Chapter 7 and 8 experiments", &columns);
    for r in rows {
        let mut cells = vec![
            Cell::text(&r.key.experiment),
            Cell::text(&r.key.scenario),
            Cell::text(&r.key.variant),
            Cell::text(r.key.planner.planner_name().as_ref()),
            Cell::text(r.key.planner.profile_name()),
        ];
        cells.extend(metric_cells(&r.metrics));
        t.push(cells);
    }
    t
}

/// The set-ups on which the report compares the planners: chapter 8's, and the moving
/// obstacles and moving target of 7.6 and 7.7 that its section 8.3 draws on.
#[must_use]
pub fn is_comparison(experiment: &str) -> bool {
    experiment.starts_with('8') || experiment == "7.6" || experiment == "7.7"
}

/// The comparison rows, each planner on each set-up's first variant, with the columns that
/// carry the comparison, for the README.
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
            "SPARC to arrival",
            "speed kinks",
            "acceleration reversals",
        ],
    );
    let mut seen: Vec<(&str, &str, harness::registry::PlannerLabel)> = Vec::new();
    for r in rows.iter().filter(|r| is_comparison(&r.key.experiment) && r.key.is_report()) {
        let k = (r.key.experiment.as_str(), r.key.scenario.as_str(), r.key.planner);
        if seen.contains(&k) {
            continue;
        }
        seen.push(k);
        let m = &r.metrics;
        t.push(vec![
            Cell::text(&r.key.experiment),
            Cell::text(&r.key.scenario),
            Cell::text(&r.key.variant),
            Cell::text(r.key.planner.to_string()),
            Cell::Bool(m.reached),
            Cell::Bool(m.collided),
            Cell::opt(m.completion_time, 2),
            Cell::real(m.path_length, 2),
            Cell::real(m.average_speed, 2),
            Cell::opt(m.min_clearance, 2),
            Cell::opt(m.sparc, 2),
            Cell::Int(u64::from(r.extra.speed_kinks)),
            Cell::Int(u64::from(m.acceleration_reversals)),
        ]);
    }
    t
}

/// Every planner over the comparison set-ups ([`is_comparison`], each set-up once, the
/// report's planners on the variant `-` or the first one): how often it reached and
/// collided, and its means over the set-ups it reached.
#[must_use]
pub fn others_table(rows: &[Row]) -> Table {
    let mut t = Table::new(
        "Every planner on the comparison set-ups",
        &["planner", "set-ups", "reached", "collided", "timed out", "mean time s", "mean path m", "mean SPARC"],
    );
    let mut labels: Vec<harness::registry::PlannerLabel> = Vec::new();
    for r in rows {
        if !labels.contains(&r.key.planner) {
            labels.push(r.key.planner);
        }
    }
    // The report's planners first.
    labels.sort_by_key(|l| !super::is_report(l));
    for label in labels {
        let mut seen: Vec<(&str, &str)> = Vec::new();
        let mine: Vec<&Row> = rows
            .iter()
            .filter(|r| r.key.planner == label && is_comparison(&r.key.experiment))
            .filter(|r| {
                let k = (r.key.experiment.as_str(), r.key.scenario.as_str());
                let first = !seen.contains(&k);
                seen.push(k);
                first
            })
            .collect();
        let reached: Vec<&&Row> = mine.iter().filter(|r| r.metrics.outcome == world::Outcome::Reached).collect();
        let mean = |f: &dyn Fn(&Row) -> Option<f64>| {
            let v: Vec<f64> = reached.iter().filter_map(|r| f(r)).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        let count = |o: world::Outcome| mine.iter().filter(|r| r.metrics.outcome == o).count() as u64;
        t.push(vec![
            Cell::text(label.to_string()),
            Cell::Int(mine.len() as u64),
            Cell::Int(count(world::Outcome::Reached)),
            Cell::Int(count(world::Outcome::Collided)),
            Cell::Int(count(world::Outcome::TimedOut)),
            Cell::opt(mean(&|r| r.metrics.completion_time), 2),
            Cell::opt(mean(&|r| Some(r.metrics.path_length)), 2),
            Cell::opt(mean(&|r| r.metrics.sparc), 2),
        ]);
    }
    t
}

/// The claims judged on `rows`, their readings settled by Mouton's readings when run.
#[must_use]
pub fn judge(rows: &[Row], readings: Option<&Readings>) -> Vec<claims::Claim> {
    let mut judged = claims::evaluate(rows);
    if let Some(r) = readings {
        claims::settle_readings(&mut judged, |id, who| r.share(id, who));
    }
    judged
}

/// `claims.md`: the claims and, when run, the table of Mouton's readings.
#[must_use]
pub fn claims_markdown(judged: &[claims::Claim], readings: Option<&Readings>) -> String {
    claims::render(judged, readings.map(Readings::render).as_deref())
}

/// Writes everything into `out` and returns the table as Markdown. `readings`, when run,
/// adds the sensitivity table to `claims.md`.
pub fn write(rows: &[Row], readings: Option<&Readings>, out: &Path, scenario_dir: &Path) -> anyhow::Result<String> {
    let figures = out.join("figures");
    io::prepare_output_dir(&figures)?;
    let t = table(rows);
    let md = Markdown { heading: 0 }.render(&t);
    let preamble = "# Chapter 7 and 8 of Wilschut (2011), reproduced\n\n\
        Generated by `cargo xtask compare`. Mouton's planner, Wilschut's as printed (the report's\n\
        appendix code) and Wilschut's corrected, on the bundled scenarios (`bench-scenarios/`),\n\
        1000 steps of 1/32 s, completion within 0.1 m, an episode ends at the first contact.\n\
        Chapter 8's fairness setting is in the scenarios (Wilschut undamped, no landing limit).\n\
        Experiment 7.3 observes 10 s and never completes; the other chapter 7 experiments run on\n\
        2 s past the arrival (contacts and time outside the field count over it; time, path and\n\
        smoothness are those of the task, from the start to the arrival). SPARC and LDLJ are of\n\
        the speed from the start (at rest) to the arrival (within 0.1 m, often still moving): not\n\
        rest to rest. `-`: no value (not reached, no obstacle).\n\
        Claims: `claims.md`. Figures: `figures/`.\n\n";
    io::write_atomic(&out.join("table.md"), format!("{preamble}{md}").as_bytes())?;
    io::write_atomic(&out.join("table.csv"), Csv.render(&t).as_bytes())?;
    io::write_atomic(&out.join("chapter8.md"), Markdown { heading: 0 }.render(&chapter8_table(rows)).as_bytes())?;
    let judged = judge(rows, readings);
    io::write_atomic(&out.join("claims.md"), claims_markdown(&judged, readings).as_bytes())?;
    io::write_atomic(&out.join("summary.md"), summary(&judged, readings).as_bytes())?;

    if rows.iter().any(|r| !r.key.is_report()) {
        io::write_atomic(&out.join("others.md"), Markdown { heading: 0 }.render(&others_table(rows)).as_bytes())?;
    }

    // One figure per experiment, scenario and variant, with every planner of the report drawn.
    let mut groups: Vec<Vec<&Row>> = Vec::new();
    for r in rows.iter().filter(|r| r.key.is_report()) {
        match groups.last_mut() {
            Some(g)
                if (&g[0].key.experiment, &g[0].key.scenario, &g[0].key.variant)
                    == (&r.key.experiment, &r.key.scenario, &r.key.variant) =>
            {
                g.push(r)
            }
            _ => groups.push(vec![r]),
        }
    }
    let rendered: Vec<anyhow::Result<(String, String)>> = groups
        .par_iter()
        .map(|g| {
            let scenario: Scenario = bundled::load(scenario_dir, &g[0].key.scenario)?;
            let labels: Vec<String> = g.iter().map(|r| r.key.planner.to_string()).collect();
            let runs: Vec<(&str, &Recording, plot::Ranges)> =
                g.iter().zip(&labels).map(|(r, l)| (l.as_str(), &r.recording, r.recording.ranges)).collect();
            let k = &g[0].key;
            let title = if k.variant == "-" {
                format!("{} {}", k.experiment, g[0].title)
            } else {
                format!("{} {} ({})", k.experiment, g[0].title, k.variant)
            };
            Ok((figure_name(&g[0].key), plot::episode_figure(&scenario, &runs, &title)?))
        })
        .collect();
    let mut written = Vec::new();
    for r in rendered {
        let (name, svg) = r?;
        io::write_atomic(&figures.join(&name), svg.as_bytes())?;
        written.push(name);
    }
    // Figures of experiments the study no longer runs would mislead: they go.
    for entry in std::fs::read_dir(&figures)? {
        let path = entry?.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
        if name.ends_with(".svg") && !written.contains(&name) {
            std::fs::remove_file(&path)?;
        }
    }
    Ok(md)
}

/// The README's summary of the claims: findings, reconstruction-dependent verdicts and
/// set-up gaps, each with its numbers.
#[must_use]
pub fn summary(judged: &[claims::Claim], readings: Option<&Readings>) -> String {
    use claims::{fails_by_reading, tally, ReadingKind, Verdict};
    use std::fmt::Write as _;
    let (passed, total) = tally(judged);
    let mut out = String::new();
    let _ = writeln!(out, "{passed} of {total} judgements pass (`results/chapter8/claims.md`).\n");
    let line = |out: &mut String, c: &claims::Claim, j: &claims::Judgement| {
        let share = readings
            .and_then(|r| r.share(c.id, &j.who))
            .map_or(String::new(), |(p, n)| format!(" Passes under {p} of {n} readings of Mouton."));
        let why = j.reading.map_or("", |r| r.why);
        let _ = writeln!(out, "- {} `{}`, {}: {} ({}).{share}", c.section, c.id, j.who, j.evidence, why);
    };
    let heads = [
        (ReadingKind::Finding, "**Findings**: the report's sentence does not hold for the code."),
        (ReadingKind::Reconstruction, "**Depends on the reconstruction** of Mouton's lost planner."),
        (ReadingKind::SetUp, "**Set-up gaps**: the report gives too little to rebuild the set-up."),
    ];
    for (kind, head) in heads {
        let fails = fails_by_reading(judged, kind);
        let _ = writeln!(out, "{head} {} FAIL{}:\n", fails.len(), if fails.len() == 1 { "" } else { "s" });
        for (c, j) in fails {
            line(&mut out, c, j);
        }
        let _ = writeln!(out);
    }
    if let Some(r) = readings {
        // Mouton-dependent PASSes that some reading overturns.
        let fragile: Vec<String> = r
            .rows
            .iter()
            .filter(|s| s.default == Verdict::Pass)
            .filter_map(|s| {
                let (p, n) = r.share(s.id, &s.who)?;
                (p < n).then(|| format!("`{}` ({}): {p} of {n}", s.id, s.who))
            })
            .collect();
        if !fragile.is_empty() {
            let _ = writeln!(
                out,
                "Mouton-dependent PASSes that other readings overturn (share of readings that pass): {}.\n",
                fragile.join("; ")
            );
        }
    }
    out
}
