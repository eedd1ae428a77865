//! What the studies write: tables behind one [`table::Exporter`] trait (one small type per
//! format: [`table::Markdown`], [`table::Csv`]), the metric columns every results table
//! carries ([`columns`]), SVG figures of recorded episodes ([`plot`]), interactive replays
//! of them, one self-contained HTML file each ([`replay`]), and MCAP files of them for
//! Foxglove ([`mcap`]).
//!
//! ```
//! use reports::table::{Cell, Csv, Exporter, Markdown, Table};
//!
//! let mut t = Table::new("Runs", &["planner", "reached", "time s"]);
//! t.push(vec![Cell::text("mouton"), Cell::Bool(true), Cell::real(4.75, 2)]);
//! assert!(Markdown { heading: 0 }.render(&t).contains("| mouton  | yes     |   4.75 |"));
//! assert_eq!(Csv.render(&t), "planner,reached,time_s\nmouton,1,4.75\n");
//! ```

pub mod columns;
pub mod mcap;
pub mod plot;
pub mod replay;
pub mod table;
