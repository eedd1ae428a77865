//! Splicing generated tables into the README between their markers.

use std::path::PathBuf;

use anyhow::{bail, Context};

use crate::*;

/// Puts `results/chapter8/chapter8.md`, its summaries and the claims count between their
/// markers in the README and the book, so that they show the numbers the code produces now.
pub(crate) fn update_readme() -> anyhow::Result<()> {
    let table = std::fs::read_to_string(root().join("results/chapter8/chapter8.md"))?;
    let claims = std::fs::read_to_string(root().join("results/chapter8/claims.md"))?;
    let count = claims.lines().find(|l| l.contains("judgements pass")).unwrap_or("").trim().to_string();
    splice("chapter8", &format!("{table}\n{count} (`results/chapter8/claims.md`)\n"))?;
    let passing = count.split(" (").next().unwrap_or(&count).trim_end_matches('.');
    splice_inline("claims-count", passing)?;
    let summary = std::fs::read_to_string(root().join("results/chapter8/summary.md"))?;
    splice("chapter8-summary", &summary)?;
    let others = std::fs::read_to_string(root().join("results/chapter8/others.md"))?;
    splice("chapter8-others", &others)
}

/// The random-fields summary, with the columns that compare planners, for the README.
pub(crate) fn random_fields_table(out: &str, safety: bool) -> anyhow::Result<String> {
    let text = std::fs::read_to_string(root().join(out).join("summary.md"))?;
    let rows: Vec<Vec<String>> = text
        .lines()
        .filter(|l| l.starts_with('|'))
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect();
    let Some(header) = rows.first() else { bail!("{out}/summary.md holds no table") };
    let wanted = [
        "planner",
        "profile",
        "episodes",
        "reached %",
        "collided %",
        "timed out %",
        "infeasible safety %",
        "collided, always feasible %",
        "completion time s: mean [95% CI]",
        "path length m: mean",
        "min clearance m: median",
        "SPARC: mean",
    ];
    // The safety columns only where a filter ran.
    let wanted: Vec<&str> = wanted.into_iter().filter(|w| safety || !w.contains("feasible")).collect();
    let index: Vec<usize> = wanted
        .iter()
        .map(|w| header.iter().position(|h| h == w).with_context(|| format!("summary.md has no column {w:?}")))
        .collect::<anyhow::Result<_>>()?;
    let pick =
        |r: &Vec<String>| index.iter().map(|&i| r.get(i).cloned().unwrap_or_default()).collect::<Vec<_>>().join(" | ");
    let mut md = format!("| {} |\n|{}\n", pick(header), "---|".repeat(wanted.len()));
    for r in rows.iter().skip(2) {
        md.push_str(&format!("| {} |\n", pick(r)));
    }
    Ok(md)
}

/// The Markdown files a generated table may be spliced into: the README and the book.
fn spliced_files() -> anyhow::Result<Vec<PathBuf>> {
    let mut files = vec![root().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    Ok(files)
}

/// Replaces the text between `<!-- {marker}:begin -->` and `<!-- {marker}:end -->` in the one
/// Markdown file (the README or a page of `docs/`) that has the markers; `text` goes on the
/// lines between them.
pub(crate) fn splice(marker: &str, text: &str) -> anyhow::Result<()> {
    splice_raw(marker, &format!("\n{text}"))
}

/// As [`splice`], with `text` inline between the markers.
pub(crate) fn splice_inline(marker: &str, text: &str) -> anyhow::Result<()> {
    splice_raw(marker, text)
}

fn splice_raw(marker: &str, text: &str) -> anyhow::Result<()> {
    let (begin, end) = (format!("<!-- {marker}:begin -->"), format!("<!-- {marker}:end -->"));
    let mut holders = Vec::new();
    for path in spliced_files()? {
        let page = std::fs::read_to_string(&path)?;
        if let (Some(a), Some(b)) = (page.find(&begin), page.find(&end)) {
            holders.push((path, page, a, b));
        }
    }
    let [(path, page, a, b)] = holders.as_slice() else {
        bail!("{} Markdown files have the {begin} ... {end} markers; one must", holders.len());
    };
    let updated = format!("{}{begin}{text}{}", &page[..*a], &page[*b..]);
    if updated != *page {
        std::fs::write(path, updated)?;
    }
    Ok(())
}

/// A CSV file of results read by its header: each row a map from column to field, so that a
/// reader names the columns it wants (`reached`) and a new column moves nothing.
pub(crate) struct CsvRows {
    pub(crate) path: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl CsvRows {
    /// Reads `path` (relative to the workspace); no field of these files holds a comma.
    pub(crate) fn read(path: &str) -> anyhow::Result<CsvRows> {
        let text = std::fs::read_to_string(root().join(path)).with_context(|| format!("reading {path}"))?;
        let mut lines = text.lines();
        let header = lines.next().with_context(|| format!("{path} is empty"))?.split(',').map(String::from).collect();
        let rows = lines.map(|l| l.split(',').map(String::from).collect()).collect();
        Ok(CsvRows { path: path.to_string(), header, rows })
    }

    /// Every row, as a lookup by column name.
    pub(crate) fn rows(&self) -> impl Iterator<Item = CsvRow<'_>> {
        self.rows.iter().map(move |r| CsvRow { file: self, fields: r })
    }
}

/// One row of a [`CsvRows`].
pub(crate) struct CsvRow<'a> {
    file: &'a CsvRows,
    fields: &'a [String],
}

impl CsvRow<'_> {
    /// The field of `column`; an error names the file and the column.
    pub(crate) fn get(&self, column: &str) -> anyhow::Result<&str> {
        let i = self.file.header.iter().position(|h| h == column);
        let i = i.with_context(|| format!("{} has no column {column:?}", self.file.path))?;
        self.fields.get(i).map(String::as_str).with_context(|| format!("{}: a row without {column:?}", self.file.path))
    }

    /// A number, or `None` for `-` or empty (not entered, no value).
    pub(crate) fn number(&self, column: &str) -> anyhow::Result<Option<f64>> {
        match self.get(column)? {
            "" | "-" => Ok(None),
            t => t.parse().map(Some).with_context(|| format!("{}: {column} is {t:?}", self.file.path)),
        }
    }
}

/// The README's headline table, from each benchmark's `validation.csv` (every entrant under
/// every condition on the validation worlds alone, in the order the conditions ran) and
/// `paired.csv`: under each condition, the entrant with the highest success (then fewer
/// collisions, then the higher score), its intervals, the paired test against the runner-up,
/// and Wilschut's best beside it.
pub(crate) fn headlines() -> anyhow::Result<String> {
    let mut md = String::from(
        "| benchmark | condition | best entrant | runs | success (95% CI) | collision | score (95% CI) | vs the runner-up | Wilschut's best | success (95% CI) | collision |\n\
         |---|---|---|---:|---:|---:|---:|---|---|---:|---:|\n",
    );
    for name in ["barn", "dynabarn"] {
        let validation = CsvRows::read(&format!("results/benchmarks/{name}/validation.csv"))?;
        let paired = CsvRows::read(&format!("results/benchmarks/{name}/paired.csv"))?;
        let mut conditions: Vec<String> = Vec::new();
        let mut entered: Vec<Entered> = Vec::new();
        for row in validation.rows() {
            let condition = row.get("condition")?.to_string();
            if !conditions.contains(&condition) {
                conditions.push(condition.clone());
            }
            let number =
                |c: &str| row.number(c).and_then(|x| x.with_context(|| format!("{}: no {c}", validation.path)));
            entered.push(Entered {
                condition,
                entrant: row.get("entrant")?.to_string(),
                runs: number("runs")?,
                success: number("success")?,
                success_ci: row.get("success_95_ci")?.to_string(),
                collision: number("collision")?,
                score: number("score")?,
                score_ci: row.get("score_95_ci")?.to_string(),
            });
        }
        for condition in &conditions {
            let here = || entered.iter().filter(|e| e.condition == *condition);
            let Some(best) = here().max_by(|a, b| a.key().partial_cmp(&b.key()).unwrap_or(std::cmp::Ordering::Equal))
            else {
                continue;
            };
            let wilschut = here()
                .filter(|e| e.entrant.starts_with("wilschut"))
                .max_by(|a, b| a.key().partial_cmp(&b.key()).unwrap_or(std::cmp::Ordering::Equal));
            // The paired test of the best against the runner-up: the first pair of the
            // condition (paired.csv lists the best against the second first).
            let mut versus = "-".to_string();
            for row in paired.rows() {
                if row.get("condition")? == condition && row.get("entrant_a")? == best.entrant {
                    versus = format!(
                        "`{}`: McNemar p {}, Wilcoxon p {}",
                        row.get("entrant_b")?,
                        p_value(row.number("mcnemar_p")?),
                        p_value(row.number("wilcoxon_p")?)
                    );
                    break;
                }
            }
            let shown = wilschut.map_or("- | - | -".to_string(), |w| {
                format!("`{}` | {:.3} ({}) | {:.3}", w.entrant, w.success, w.success_ci, w.collision)
            });
            md.push_str(&format!(
                "| {} | {condition} | `{}` | {} | {:.3} ({}) | {:.3} | {:.4} ({}) | {versus} | {shown} |\n",
                if name == "barn" { "BARN" } else { "DynaBARN" },
                best.entrant,
                best.runs,
                best.success,
                best.success_ci,
                best.collision,
                best.score,
                best.score_ci,
            ));
        }
    }
    Ok(md)
}

/// One entrant under one condition on the validation worlds, as `validation.csv` gives it.
struct Entered {
    condition: String,
    entrant: String,
    runs: f64,
    success: f64,
    success_ci: String,
    collision: f64,
    score: f64,
    score_ci: String,
}

impl Entered {
    /// Success first, then fewer collisions, then score.
    fn key(&self) -> (f64, f64, f64) {
        (self.success, -self.collision, self.score)
    }
}

/// A p value as the headlines show it.
fn p_value(p: Option<f64>) -> String {
    match p {
        Some(p) if p < 0.001 => "< 0.001".into(),
        Some(p) => format!("{p:.3}"),
        None => "-".into(),
    }
}

/// Every table the README and the book carry, spliced again from the committed results
/// (nothing is run): what `cargo xtask readme` does after results were regenerated in parts.
pub(crate) fn splice_all() -> anyhow::Result<()> {
    update_readme()?;
    for name in ["barn", "dynabarn"] {
        let out = format!("results/benchmarks/{name}");
        splice(name, &table_of(&format!("{out}/overall.md"))?)?;
        splice(&format!("{name}-conditions"), &table_of(&format!("{out}/conditions.md"))?)?;
        splice(&format!("{name}-validation"), &table_of(&format!("{out}/validation.md"))?)?;
        splice(&format!("{name}-paired"), &table_of(&format!("{out}/paired.md"))?)?;
        let neighbourhood = std::fs::read_to_string(root().join(&out).join("neighbourhood.md"))?;
        let body = neighbourhood.split_once("\n\n").map_or("", |(_, rest)| rest);
        splice(&format!("{name}-neighbourhood"), body)?;
    }
    splice("dynabarn-hindsight", &table_of("results/benchmarks/dynabarn/hindsight.md")?)?;
    splice("headlines", &headlines()?)?;
    splice("random-fields", &random_fields_table("results/sweeps/random_fields", false)?)?;
    splice("random-fields-safe", &random_fields_table("results/sweeps/random_fields_safe", true)?)
}

/// The table of a results page, without the page's own heading (the page it is spliced into
/// has its own).
pub(crate) fn table_of(path: &str) -> anyhow::Result<String> {
    let text = std::fs::read_to_string(root().join(path)).with_context(|| format!("reading {path}"))?;
    Ok(text.lines().skip_while(|l| !l.starts_with('|')).map(|l| format!("{l}\n")).collect())
}
