//! `cargo xtask benchmarks [--neighbourhood]`: BARN and DynaBARN into `results/benchmarks/`.

use anyhow::{bail, Context};

use crate::*;

pub(crate) fn benchmarks() -> anyhow::Result<()> {
    for name in ["barn", "dynabarn"] {
        let out = format!("results/benchmarks/{name}");
        compare(&[name, "--out", &out])?;
        splice(name, &table_of(&format!("{out}/overall.md"))?)?;
        splice(&format!("{name}-conditions"), &table_of(&format!("{out}/conditions.md"))?)?;
    }
    barn_neighbourhood()?;
    dynabarn_neighbourhood()?;
    // What DynaBARN's worlds allow a robot that knows the obstacles' future.
    let out = "results/benchmarks/dynabarn";
    compare(&["dynabarn", "--hindsight", "--out", out, "--quiet"])?;
    splice("dynabarn-hindsight", &table_of(&format!("{out}/hindsight.md"))?)?;
    splice("headlines", &headlines()?)
}

/// The best reactive BARN entrant plain and behind the safety filter, at its own wall margin
/// and at eight neighbours 0.1 mm apart: Wilschut's adaptive repulsion is chaotic in BARN's
/// traps (a 2 mm/s change of one step's velocity decides some worlds), so one margin's
/// success is one draw. Writes `results/benchmarks/barn/neighbourhood.md` and the README's
/// table: each margin's success and collisions, the means, and the worlds only one of the two
/// reached, paired.
pub(crate) fn barn_neighbourhood() -> anyhow::Result<()> {
    const PLAIN: &str = "wilschut/corrected+tuned+adaptive";
    const SAFE: &str = "wilschut/corrected+safe+tuned+adaptive";
    let margins = ["0.0296", "0.0297", "0.0298", "0.0299", "0.03", "0.0301", "0.0302", "0.0303", "0.0304"];
    let mut md = String::from("| wall margin m | plain success | plain collision | +safe success | +safe collision | reached plain only | reached +safe only |\n|---|---:|---:|---:|---:|---:|---:|\n");
    let (mut sums, mut only) = ([0.0; 4], [0usize; 2]);
    for m in margins {
        let out = format!("target/barn-neighbourhood/{m}");
        let set = format!("wilschut.safety_margin={m}");
        compare(&[
            "barn",
            "--condition",
            "ideal",
            "--planner",
            PLAIN,
            "--planner",
            SAFE,
            "--set",
            &set,
            "--out",
            &out,
            "--quiet",
        ])?;
        let worlds = CsvRows::read(&format!("{out}/worlds.csv"))?;
        let mut runs: std::collections::BTreeMap<(String, bool), (bool, bool)> = Default::default();
        for row in worlds.rows() {
            let safe = match format!("{}+{}", row.get("planner")?, row.get("variant")?).as_str() {
                PLAIN => false,
                SAFE => true,
                other => bail!("{out}/worlds.csv: unexpected entrant {other}"),
            };
            runs.insert((row.get("world")?.to_string(), safe), (row.flag("reached")?, row.flag("collided")?));
        }
        let share = |safe: bool, pick: fn(&(bool, bool)) -> bool| {
            let mine: Vec<_> = runs.iter().filter(|((_, s), _)| *s == safe).map(|(_, r)| r).collect();
            mine.iter().filter(|r| pick(r)).count() as f64 / mine.len().max(1) as f64
        };
        let row = [share(false, |r| r.0), share(false, |r| r.1), share(true, |r| r.0), share(true, |r| r.1)];
        let mut row_only = [0usize; 2];
        for ((world, safe), r) in &runs {
            if !safe && runs.get(&(world.clone(), true)).is_some_and(|s| r.0 != s.0) {
                row_only[usize::from(!r.0)] += 1;
            }
        }
        md.push_str(&format!(
            "| {m} | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |\n",
            row[0], row[1], row[2], row[3], row_only[0], row_only[1]
        ));
        for k in 0..4 {
            sums[k] += row[k];
        }
        only[0] += row_only[0];
        only[1] += row_only[1];
    }
    let n = margins.len() as f64;
    md.push_str(&format!(
        "| mean | {:.3} | {:.3} | {:.3} | {:.3} | {} | {} |\n",
        sums[0] / n,
        sums[1] / n,
        sums[2] / n,
        sums[3] / n,
        only[0],
        only[1]
    ));
    write_neighbourhood("barn", "the best reactive entrant, plain and behind the filter, at nine wall margins", &md)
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

/// The best DynaBARN entrant, `spacetime+replay+watch`, at 45 sets of its horizon, margin and
/// growth around its own (4 s, 0.05 m, 0.05 m/s), to tell a plateau from one draw. Writes
/// `results/benchmarks/dynabarn/neighbourhood.md` and the README's table: the worlds reached
/// (even- and odd-numbered apart) at each set, and the worlds no set reaches.
pub(crate) fn dynabarn_neighbourhood() -> anyhow::Result<()> {
    const ENTRANT: &str = "spacetime+replay+watch";
    let (horizons, margins, growths) = (["2.4", "2.8", "3.2", "3.6", "4"], ["0", "0.05", "0.1"], ["0", "0.05", "0.1"]);
    let columns: Vec<(&str, &str)> = margins.iter().flat_map(|&m| growths.iter().map(move |&g| (m, g))).collect();
    let mut md = String::from("| horizon s |");
    for (m, g) in &columns {
        md.push_str(&format!(" margin {m}, growth {g} |"));
    }
    md.push_str(&format!("\n|---:|{}\n", "---:|".repeat(columns.len())));
    let (mut total, mut sets, mut lowest, mut highest) = (0usize, 0usize, usize::MAX, 0usize);
    let mut never: Option<std::collections::BTreeSet<u32>> = None;
    for h in horizons {
        md.push_str(&format!("| {h} |"));
        for (m, g) in &columns {
            let out = format!("target/dynabarn-neighbourhood/{h}_{m}_{g}");
            let mut args = vec!["dynabarn", "--condition", "ideal", "--planner", ENTRANT, "--out", &out, "--quiet"];
            let set =
                [format!("spacetime.horizon={h}"), format!("spacetime.margin={m}"), format!("spacetime.growth={g}")];
            for s in &set {
                args.extend(["--set", s.as_str()]);
            }
            compare(&args)?;
            let worlds = CsvRows::read(&format!("{out}/worlds.csv"))?;
            let (mut even, mut odd, mut failed) = (0usize, 0usize, std::collections::BTreeSet::new());
            for row in worlds.rows() {
                let world: u32 = row.get("world")?.parse().with_context(|| format!("{out}/worlds.csv: a world"))?;
                match (row.get("outcome")? == "reached", world.is_multiple_of(2)) {
                    (true, true) => even += 1,
                    (true, false) => odd += 1,
                    (false, _) => {
                        failed.insert(world);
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
    md.push_str(&format!(
        "\nWorlds reached of 40 (even-numbered / odd-numbered, of 20 each): {lowest} to {highest}, mean {:.1} over {sets} sets. Reached under none: {}.\n",
        total as f64 / sets as f64,
        if never.is_empty() { "none".to_string() } else { never.join(", ") }
    ));
    write_neighbourhood("dynabarn", &format!("{ENTRANT} at 45 sets of horizon, margin and growth"), &md)
}
