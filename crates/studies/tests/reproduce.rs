//! The committed chapter 8 results are what the code produces now: a change that moves a
//! number or breaks a claim shows up here (regenerate with `cargo xtask compare`).

use std::path::{Path, PathBuf};

use reports::table::{Csv, Exporter};
use studies::chapter8::{
    self as reproduce,
    claims::{self, Verdict},
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn claims_and_table_match_the_committed_results() {
    let (rows, readings) = reproduce::run_all_with_readings(&root().join("bench-scenarios")).unwrap();
    let claims_now = reproduce::claims_markdown(&reproduce::judge(&rows, readings.as_ref()), readings.as_ref());
    let committed = std::fs::read_to_string(root().join("results/chapter8/claims.md")).unwrap();
    if claims_now != committed {
        let diff: Vec<String> = claims_now
            .lines()
            .zip(committed.lines())
            .filter(|(a, b)| a != b)
            .map(|(a, b)| format!("now:       {a}\ncommitted: {b}"))
            .take(10)
            .collect();
        panic!("results/chapter8/claims.md is stale (run `cargo xtask compare`):\n{}", diff.join("\n"));
    }
    let table_now = Csv.render(&reproduce::table(&rows));
    let committed = std::fs::read_to_string(root().join("results/chapter8/table.csv")).unwrap();
    assert!(table_now == committed, "results/chapter8/table.csv is stale (run `cargo xtask compare`)");
}

#[test]
fn the_key_claims_hold() {
    // The report's central findings that this reproduction bears out, pinned so that a
    // regression in either planner is caught with a readable message.
    let rows = reproduce::run_all(&root().join("bench-scenarios")).unwrap();
    let all = claims::evaluate(&rows);
    let verdict = |id: &str, who: &str| {
        let c = all.iter().find(|c| c.id == id).unwrap_or_else(|| panic!("no claim {id:?}"));
        c.judgements.iter().find(|j| j.who == who).unwrap_or_else(|| panic!("no judgement for {who}")).verdict
    };
    for who in ["wilschut/as-printed", "wilschut/corrected"] {
        for id in [
            "8.1-faster",
            "8.2.1-faster",
            "8.2.2-trapped",
            "8.2.2-escapes",
            "8.2.2-mouton-4x",
            "7.6-head-on",
            "8.4-reaches",
            "7.3-no-overshoot",
            "8.5-time",
        ] {
            assert_eq!(verdict(id, who), Verdict::Pass, "{id} for {who}");
        }
    }
    assert_eq!(verdict("8.3-mouton-head-on", "mouton"), Verdict::Pass);
    assert_eq!(verdict("8.1-mouton-on-line", "mouton"), Verdict::Pass);
    assert_eq!(verdict("7.4-hessian", "wilschut/as-printed"), Verdict::Pass);
    // The findings: the chaser collides with the printed code only; the exact Hessians collide.
    assert_eq!(verdict("7.6-chaser", "wilschut/as-printed"), Verdict::Pass);
    assert_eq!(verdict("7.6-chaser", "wilschut/corrected"), Verdict::Fail);
    assert_eq!(verdict("7.4-full-hessian", "wilschut/corrected"), Verdict::Fail);
}
