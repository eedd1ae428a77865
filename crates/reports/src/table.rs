//! Tables, and one small exporter type per output format behind one trait.

use std::fmt::Write as _;

/// One cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Text(String),
    Int(u64),
    /// A number, shown with `digits` decimals in human-readable formats and in full
    /// (shortest round-trip form) in machine-readable ones.
    Real {
        value: f64,
        digits: usize,
    },
    Bool(bool),
    /// No value (an unreached episode's completion time, say).
    Empty,
}

impl Cell {
    #[must_use]
    pub fn text(s: impl Into<String>) -> Cell {
        Cell::Text(s.into())
    }

    #[must_use]
    pub fn real(value: f64, digits: usize) -> Cell {
        if value.is_finite() {
            Cell::Real { value, digits }
        } else {
            Cell::Empty
        }
    }

    #[must_use]
    pub fn opt(value: Option<f64>, digits: usize) -> Cell {
        value.map_or(Cell::Empty, |v| Cell::real(v, digits))
    }

    /// The human-readable form.
    #[must_use]
    pub fn display(&self) -> String {
        match self {
            Cell::Text(s) => s.clone(),
            Cell::Int(i) => i.to_string(),
            Cell::Real { value, digits } => format!("{value:.digits$}"),
            Cell::Bool(b) => (if *b { "yes" } else { "no" }).to_string(),
            Cell::Empty => "-".to_string(),
        }
    }

    /// The machine-readable form.
    #[must_use]
    pub fn raw(&self) -> String {
        match self {
            Cell::Text(s) => s.clone(),
            Cell::Int(i) => i.to_string(),
            Cell::Real { value, .. } => format!("{value}"),
            Cell::Bool(b) => (if *b { "1" } else { "0" }).to_string(),
            Cell::Empty => String::new(),
        }
    }

    fn numeric(&self) -> bool {
        matches!(self, Cell::Int(_) | Cell::Real { .. })
    }
}

/// A titled table: column names and rows of cells.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    pub title: String,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    #[must_use]
    pub fn new(title: impl Into<String>, columns: &[&str]) -> Table {
        Table { title: title.into(), columns: columns.iter().map(|c| (*c).to_string()).collect(), rows: Vec::new() }
    }

    pub fn push(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.columns.len(), "row width");
        self.rows.push(row);
    }
}

/// An output format for tables.
pub trait Exporter {
    /// The file extension, without the dot.
    fn extension(&self) -> &'static str;
    fn render(&self, table: &Table) -> String;
}

/// GitHub-flavoured Markdown, numbers right-aligned, with the title as a heading.
#[derive(Debug, Clone, Copy, Default)]
pub struct Markdown {
    /// Heading level of the title (0: no heading).
    pub heading: usize,
}

impl Exporter for Markdown {
    fn extension(&self) -> &'static str {
        "md"
    }

    fn render(&self, table: &Table) -> String {
        let mut out = String::new();
        if self.heading > 0 && !table.title.is_empty() {
            let _ = writeln!(out, "{} {}\n", "#".repeat(self.heading), table.title);
        }
        let cells: Vec<Vec<String>> =
            table.rows.iter().map(|r| r.iter().map(|c| c.display().replace('|', "\\|")).collect()).collect();
        let widths: Vec<usize> = (0..table.columns.len())
            .map(|i| {
                cells
                    .iter()
                    .map(|r| r[i].chars().count())
                    .chain([table.columns[i].chars().count(), 3])
                    .max()
                    .unwrap_or(3)
            })
            .collect();
        let numeric: Vec<bool> = (0..table.columns.len())
            .map(|i| {
                table.rows.iter().any(|r| r[i].numeric())
                    && table.rows.iter().all(|r| r[i].numeric() || r[i] == Cell::Empty)
            })
            .collect();
        let line = |out: &mut String, items: &[String]| {
            out.push('|');
            for (i, item) in items.iter().enumerate() {
                let pad = widths[i] - item.chars().count();
                if numeric[i] {
                    let _ = write!(out, " {}{} |", " ".repeat(pad), item);
                } else {
                    let _ = write!(out, " {}{} |", item, " ".repeat(pad));
                }
            }
            out.push('\n');
        };
        line(&mut out, &table.columns);
        out.push('|');
        for (i, w) in widths.iter().enumerate() {
            if numeric[i] {
                let _ = write!(out, " {}: |", "-".repeat(w - 1));
            } else {
                let _ = write!(out, " {} |", "-".repeat(*w));
            }
        }
        out.push('\n');
        for r in &cells {
            line(&mut out, r);
        }
        out
    }
}

/// Comma-separated values, numbers in full precision, a header row of machine names
/// (`completion time s` becomes `completion_time_s`), no title.
#[derive(Debug, Clone, Copy, Default)]
pub struct Csv;

/// A column name as an identifier: lower case, words joined by `_`.
#[must_use]
pub fn machine_name(human: &str) -> String {
    let mut out = String::new();
    for word in human.split(|c: char| !c.is_ascii_alphanumeric()).filter(|w| !w.is_empty()) {
        if !out.is_empty() {
            out.push('_');
        }
        out.push_str(&word.to_ascii_lowercase());
    }
    out
}

impl Exporter for Csv {
    fn extension(&self) -> &'static str {
        "csv"
    }

    fn render(&self, table: &Table) -> String {
        let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
        w.write_record(table.columns.iter().map(|c| machine_name(c))).expect("writing to memory");
        for r in &table.rows {
            w.write_record(r.iter().map(Cell::raw)).expect("writing to memory");
        }
        String::from_utf8(w.into_inner().expect("writing to memory")).expect("UTF-8 in, UTF-8 out")
    }
}

impl Csv {
    /// The CSV text of a table; the same as [`Exporter::render`].
    #[must_use]
    pub fn render_rows(&self, table: &Table) -> String {
        self.render(table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Table {
        let mut t = Table::new("Sample", &["name", "reached", "time s", "note"]);
        t.push(vec![Cell::text("a"), Cell::Bool(true), Cell::real(2.28125, 3), Cell::text("x|y")]);
        t.push(vec![Cell::text("longer name"), Cell::Bool(false), Cell::Empty, Cell::text("")]);
        t
    }

    #[test]
    fn markdown_aligns_numbers_right_and_escapes_pipes() {
        insta::assert_snapshot!(Markdown { heading: 2 }.render(&sample()), @r"
        ## Sample

        | name        | reached | time s | note |
        | ----------- | ------- | -----: | ---- |
        | a           | yes     |  2.281 | x\|y |
        | longer name | no      |      - |      |
        ");
    }

    #[test]
    fn csv_keeps_full_precision_and_empty_cells() {
        insta::assert_snapshot!(Csv.render(&sample()), @r#"
        name,reached,time_s,note
        a,1,2.28125,x|y
        longer name,0,,
        "#);
    }
}
