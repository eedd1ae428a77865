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
    let rows = reproduce::run_all(&root().join("bench-scenarios")).unwrap();
    let claims_now = claims::render(&claims::evaluate(&rows));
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
    let verdict = |fragment: &str, who: &str| {
        let c = all.iter().find(|c| c.statement.contains(fragment)).unwrap_or_else(|| panic!("no claim {fragment:?}"));
        c.judgements.iter().find(|j| j.who == who).unwrap_or_else(|| panic!("no judgement for {who}")).verdict
    };
    for who in ["wilschut/as-printed", "wilschut/corrected"] {
        assert_eq!(verdict("completes the task faster", who), Verdict::Pass);
        assert_eq!(verdict("leaves the two-obstacle minimum faster", who), Verdict::Pass);
        assert_eq!(verdict("low escape weight", who), Verdict::Pass);
        assert_eq!(verdict("higher escape weight", who), Verdict::Pass);
        assert_eq!(verdict("over four times as long", who), Verdict::Pass);
        assert_eq!(verdict("head-on obstacle at maximum speed is avoided", who), Verdict::Pass);
        assert_eq!(verdict("inside an obstacle's influence zone", who), Verdict::Pass);
        assert_eq!(verdict("does not overshoot", who), Verdict::Pass);
    }
    assert_eq!(verdict("head-on collision", "mouton"), Verdict::Pass);
    assert_eq!(verdict("exactly between robot and target", "mouton"), Verdict::Pass);
    assert_eq!(verdict("about 140 steps", "wilschut/as-printed"), Verdict::Pass);
}
