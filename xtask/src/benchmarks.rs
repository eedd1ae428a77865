//! `cargo xtask benchmarks [--neighbourhood]`: BARN and DynaBARN into `results/benchmarks/`.

use anyhow::bail;

use crate::*;

pub(crate) fn benchmarks() -> anyhow::Result<()> {
    for name in ["barn", "dynabarn"] {
        let out = format!("results/benchmarks/{name}");
        compare(&[name, "--out", &out])?;
        splice(name, &table_of(&format!("{out}/overall.md"))?)?;
        splice(&format!("{name}-conditions"), &table_of(&format!("{out}/conditions.md"))?)?;
        splice(&format!("{name}-validation"), &table_of(&format!("{out}/validation.md"))?)?;
        splice(&format!("{name}-paired"), &table_of(&format!("{out}/paired.md"))?)?;
    }
    neighbourhoods()?;
    // What DynaBARN's worlds allow a robot that knows the obstacles' future.
    let out = "results/benchmarks/dynabarn";
    compare(&["dynabarn", "--hindsight", "--out", out, "--quiet"])?;
    splice("dynabarn-hindsight", &table_of(&format!("{out}/hindsight.md"))?)?;
    splice("headlines", &headlines()?)
}

/// The neighbourhood studies of `bench-scenarios/studies/neighbourhoods.json`, run by
/// `studies::benchmarks::neighbourhood` (typed rows, one per world and entrant at each point
/// of the grid) and written, each as its table, into `results/benchmarks/NAME/neighbourhood.md`
/// and the book.
pub(crate) fn neighbourhoods() -> anyhow::Result<()> {
    use studies::benchmarks::neighbourhood;
    let file = neighbourhood::load(&root().join("bench-scenarios/studies/neighbourhoods.json"))?;
    for spec in &file.studies {
        eprintln!("xtask: the {} neighbourhood, {} points, on the tuning worlds", spec.benchmark, spec.points());
        let points = spec.run(&root(), None, &harness::executor::Options::default())?;
        let md = match spec.benchmark.as_str() {
            "barn" => barn_neighbourhood(spec, &points)?,
            "dynabarn" => dynabarn_neighbourhood(spec, &points)?,
            other => bail!("neighbourhoods.json: no table is written for {other:?}"),
        };
        write_neighbourhood(&spec.benchmark, &spec.title, &md)?;
    }
    Ok(())
}

/// BARN's: the best reactive entrant plain (the study's first entrant) and behind the safety
/// filter (its second), at its own wall margin and at eight neighbours 0.1 mm apart:
/// Wilschut's adaptive repulsion is chaotic in BARN's traps (a 2 mm/s change of one step's
/// velocity decides some worlds), so one margin's success is one draw. Each margin's success
/// and collisions, the means, and the worlds only one of the two reached, paired.
fn barn_neighbourhood(
    spec: &studies::benchmarks::neighbourhood::NeighbourhoodSpec,
    points: &[studies::benchmarks::neighbourhood::Point],
) -> anyhow::Result<String> {
    let [plain, safe] = spec.entrants.as_slice() else {
        bail!("neighbourhoods.json: the barn study names two entrants, plain and behind the filter");
    };
    let mut md = String::from("| wall margin m | plain success | plain collision | +safe success | +safe collision | reached plain only | reached +safe only |\n|---|---:|---:|---:|---:|---:|---:|\n");
    let (mut sums, mut only) = ([0.0; 4], [0usize; 2]);
    for p in points {
        // By world: (reached, collided) of the plain entrant and of the filtered one.
        let mut runs: std::collections::BTreeMap<(u32, bool), (bool, bool)> = Default::default();
        for r in &p.runs {
            let filtered = match &r.entrant {
                e if e == plain => false,
                e if e == safe => true,
                other => bail!("the barn neighbourhood: unexpected entrant {other}"),
            };
            runs.insert((r.world, filtered), (r.reached, r.collided));
        }
        let share = |filtered: bool, pick: fn(&(bool, bool)) -> bool| {
            let mine: Vec<_> = runs.iter().filter(|((_, s), _)| *s == filtered).map(|(_, r)| r).collect();
            mine.iter().filter(|r| pick(r)).count() as f64 / mine.len().max(1) as f64
        };
        let row = [share(false, |r| r.0), share(false, |r| r.1), share(true, |r| r.0), share(true, |r| r.1)];
        let mut row_only = [0usize; 2];
        for ((world, filtered), r) in &runs {
            if !filtered && runs.get(&(*world, true)).is_some_and(|s| r.0 != s.0) {
                row_only[usize::from(!r.0)] += 1;
            }
        }
        md.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |\n",
            p.values[0], row[0], row[1], row[2], row[3], row_only[0], row_only[1]
        ));
        for k in 0..4 {
            sums[k] += row[k];
        }
        only[0] += row_only[0];
        only[1] += row_only[1];
    }
    let n = points.len() as f64;
    md.push_str(&format!(
        "| mean | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |\n",
        sums[0] / n,
        sums[1] / n,
        sums[2] / n,
        sums[3] / n,
        only[0],
        only[1]
    ));
    Ok(md)
}

/// DynaBARN's: the best entrant at every set of its horizon (rows), margin and growth
/// (columns) round its own, to tell a plateau from one draw: the worlds reached (even- and
/// odd-numbered apart) at each set, and the worlds no set reaches.
fn dynabarn_neighbourhood(
    spec: &studies::benchmarks::neighbourhood::NeighbourhoodSpec,
    points: &[studies::benchmarks::neighbourhood::Point],
) -> anyhow::Result<String> {
    let [horizons, margins, growths] = spec.grid.as_slice() else {
        bail!("neighbourhoods.json: the dynabarn study varies three settings: horizon, margin, growth");
    };
    let columns = margins.values.len() * growths.values.len();
    let mut md = String::from("| horizon s |");
    for m in &margins.values {
        for g in &growths.values {
            md.push_str(&format!(" margin {m}, growth {g} |"));
        }
    }
    md.push_str(&format!("\n|---:|{}\n", "---:|".repeat(columns)));
    let (mut total, mut sets, mut lowest, mut highest) = (0usize, 0usize, usize::MAX, 0usize);
    let mut never: Option<std::collections::BTreeSet<u32>> = None;
    for (row, h) in horizons.values.iter().enumerate() {
        md.push_str(&format!("| {h} |"));
        for p in &points[row * columns..(row + 1) * columns] {
            let (mut even, mut odd, mut failed) = (0usize, 0usize, std::collections::BTreeSet::new());
            for r in &p.runs {
                match (r.outcome.as_str() == "reached", r.world.is_multiple_of(2)) {
                    (true, true) => even += 1,
                    (true, false) => odd += 1,
                    (false, _) => {
                        failed.insert(r.world);
                    }
                }
            }
            md.push_str(&format!(" {} ({even}/{odd}) |", even + odd));
            never = Some(match never {
                None => failed,
                Some(n) => n.intersection(&failed).copied().collect(),
            });
            (total, sets) = (total + even + odd, sets + 1);
            (lowest, highest) = (lowest.min(even + odd), highest.max(even + odd));
        }
        md.push('\n');
    }
    let never: Vec<String> = never.unwrap_or_default().iter().map(u32::to_string).collect();
    let plateau = plateau_choice(spec, points);
    let worlds: std::collections::BTreeSet<u32> = points.iter().flat_map(|p| p.runs.iter().map(|r| r.world)).collect();
    let even = worlds.iter().filter(|w| w.is_multiple_of(2)).count();
    md.push_str(&format!(
        "\nWorlds reached of the {} tuning worlds (even-numbered / odd-numbered, of {even} and {}): {lowest} to {highest}, mean {:.1} over {sets} sets. Reached under none: {}.\n",
        worlds.len(),
        worlds.len() - even,
        total as f64 / sets as f64,
        if never.is_empty() { "none".to_string() } else { never.join(", ") }
    ));
    md.push_str(&plateau);
    Ok(md)
}

/// The plateau's choice of a grid: the set whose box of neighbours (itself and every set at
/// most one step away on each axis) reaches the most worlds on average; the first in the
/// grid's order on a tie.
fn plateau_choice(
    spec: &studies::benchmarks::neighbourhood::NeighbourhoodSpec,
    points: &[studies::benchmarks::neighbourhood::Point],
) -> String {
    let sizes: Vec<usize> = spec.grid.iter().map(|a| a.values.len()).collect();
    let reached: Vec<f64> =
        points.iter().map(|p| p.runs.iter().filter(|r| r.outcome.as_str() == "reached").count() as f64).collect();
    // The grid's coordinates of point k, the last axis fastest.
    let coordinates = |mut k: usize| {
        let mut c = vec![0usize; sizes.len()];
        for (slot, n) in c.iter_mut().zip(&sizes).rev() {
            *slot = k % n;
            k /= n;
        }
        c
    };
    let mut best: Option<(usize, f64)> = None;
    for k in 0..points.len() {
        let here = coordinates(k);
        let box_of: Vec<f64> = (0..points.len())
            .filter(|&j| coordinates(j).iter().zip(&here).all(|(a, b)| a.abs_diff(*b) <= 1))
            .map(|j| reached[j])
            .collect();
        let mean = box_of.iter().sum::<f64>() / box_of.len() as f64;
        if best.is_none_or(|(_, m)| mean > m) {
            best = Some((k, mean));
        }
    }
    let Some((k, mean)) = best else { return String::new() };
    let values: Vec<String> =
        spec.grid.iter().zip(&points[k].values).map(|(axis, v)| format!("`{}` = {v}", axis.key)).collect();
    format!(
        "\nThe plateau's choice (the set whose neighbours one step away on each axis, and itself, reach the most worlds on average): {}, {mean:.1} worlds on average, {} itself.\n",
        values.join(", "),
        reached[k]
    )
}

/// Writes a neighbourhood table, titled, into `results/benchmarks/NAME/neighbourhood.md`
/// (whole or not at all) and splices it into the README between `NAME-neighbourhood` markers.
pub(crate) fn write_neighbourhood(name: &str, title: &str, md: &str) -> anyhow::Result<()> {
    let path = root().join(format!("results/benchmarks/{name}/neighbourhood.md"));
    let tmp = path.with_extension("md.tmp");
    std::fs::write(&tmp, format!("# {name}: {title}\n\n{md}"))?;
    std::fs::rename(&tmp, &path)?;
    splice(&format!("{name}-neighbourhood"), md)
}
