//! Any registered planner is reachable from every command: `run`, a sweep, the benchmarks.
//! The trivial `straight-line` planner shows it; `compare planners` lists the registry.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn compare(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_compare")).args(args).current_dir(root()).output().unwrap()
}

fn ok(out: &Output) -> String {
    assert!(out.status.success(), "failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).to_string()
}

#[test]
fn the_registry_is_listed_and_configurations_print_with_settings() {
    let list = ok(&compare(&["planners"]));
    assert_eq!(
        list,
        "mouton\nwilschut (profiles: corrected, as-printed)\nstraight-line\ndwa\norca\nkhatib\nspacetime\nmppi\n"
    );
    let config = ok(&compare(&["planners", "wilschut/as-printed", "--set", "adaptive.rate=0.2"]));
    let v: serde_json::Value = serde_json::from_str(&config).unwrap();
    assert_eq!(v["profile"], "as-printed");
    assert_eq!(v["adaptive"]["rate"], 0.2);
    assert_eq!(v["adaptive"]["max"], 4.0, "the other constants keep their defaults");
    let bad = compare(&["planners", "straight-line", "--set", "k=1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("unknown setting `k`"));
}

#[test]
fn straight_line_runs_from_the_cli_a_sweep_and_the_benchmarks() {
    let tmp = tempfile::tempdir().unwrap();
    // run: through the obstacle of 8.1, which it does not avoid.
    let table = ok(&compare(&["run", "bench-scenarios/ch8_1_one_obstacle.json", "--planner", "straight-line"]));
    assert!(table.lines().any(|l| l.starts_with("| outcome ") && l.contains("| collided |")), "{table}");
    assert!(table.lines().any(|l| l.starts_with("| infeasible safety steps ")), "{table}");
    // A sweep beside Wilschut's planner.
    let spec = tmp.path().join("sweep.json");
    let scenario = root().join("bench-scenarios/s7_3_target_approach.json");
    std::fs::write(
        &spec,
        format!(
            r#"{{"name": "line", "scenarios": [{{"file": "{}"}}], "planners": ["straight-line", "wilschut"]}}"#,
            scenario.display()
        ),
    )
    .unwrap();
    let out = tmp.path().join("sweep");
    ok(&compare(&["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]));
    let episodes = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    let rows: Vec<&str> = episodes.lines().skip(1).collect();
    assert!(rows[0].starts_with("0,s7_3_target_approach,straight-line,-,reached,"), "{}", rows[0]);
    assert!(rows[1].starts_with("1,s7_3_target_approach,wilschut,corrected,reached,"), "{}", rows[1]);
    // BARN, on two worlds of our own: a planner no entrant names joins as `plain`.
    let circles = tmp.path().join("circles.csv");
    let paths = tmp.path().join("paths.csv");
    std::fs::write(&circles, "world,x,y,r\n1,-2.25,8,0.075\n2,-1,8,0.075\n").unwrap();
    std::fs::write(&paths, "world,path_length_m,optimal_time_s\n1,10,5\n2,10,5\n").unwrap();
    let bench = tmp.path().join("barn");
    let args = ["barn", "--worlds", circles.to_str().unwrap(), "--paths", paths.to_str().unwrap()];
    let table = ok(&compare(
        &[&args[..], &["--out", bench.to_str().unwrap(), "--planner", "straight-line", "--planner", "mouton"]].concat(),
    ));
    assert!(table.contains("| straight-line | plain   | reactive |      2 |"), "{table}");
    assert!(table.contains("| mouton        | plain   | reactive |      2 |"), "{table}");
    let worlds = std::fs::read_to_string(bench.join("worlds.csv")).unwrap();
    // World 1 has a cylinder on the straight line; world 2 does not. Of two worlds the
    // first validates and the second tunes (every third in order of number, from the first).
    assert!(worlds.contains("1,0,validation,straight-line,plain,collided,0,1,"), "{worlds}");
    assert!(worlds.contains("2,0,tuning,straight-line,plain,reached,1,0,"), "{worlds}");
    // Run again with one entrant: the other's figures go, a file of the user's own stays.
    let figures = |who: &str| -> usize {
        std::fs::read_dir(bench.join("figures"))
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().contains(who))
            .count()
    };
    assert!(figures("mouton") > 0 && figures("straight-line") > 0);
    std::fs::write(bench.join("figures/mine.txt"), "notes").unwrap();
    ok(&compare(&[&args[..], &["--out", bench.to_str().unwrap(), "--planner", "straight-line", "--quiet"]].concat()));
    assert_eq!(figures("mouton"), 0, "a figure of an entrant this run dropped is left");
    assert!(figures("straight-line") > 0);
    assert!(bench.join("figures/mine.txt").is_file());
    let ledger = std::fs::read_to_string(bench.join(".written-by-barn")).unwrap();
    assert!(ledger.lines().any(|l| l == "overall.md") && !ledger.contains("mouton"), "{ledger}");
}

#[test]
fn a_benchmark_world_is_written_as_one_mcap_file_of_every_chosen_entrant() {
    let tmp = tempfile::tempdir().unwrap();
    let circles = tmp.path().join("circles.csv");
    let paths = tmp.path().join("paths.csv");
    std::fs::write(&circles, "world,x,y,r\n1,-2.25,8,0.075\n2,-1,8,0.075\n").unwrap();
    std::fs::write(&paths, "world,path_length_m,optimal_time_s\n1,10,5\n2,10,5\n").unwrap();
    let file = tmp.path().join("world2.mcap");
    let page = tmp.path().join("world2.html");
    let args = ["barn", "--worlds", circles.to_str().unwrap(), "--paths", paths.to_str().unwrap(), "--world", "2"];
    let chosen = ["--planner", "mouton", "--planner", "dwa", "--condition", "challenge"];
    let outputs = ["--mcap", file.to_str().unwrap(), "--replay", page.to_str().unwrap()];
    ok(&compare(&[&args[..], &chosen, &outputs].concat()));
    assert!(page.is_file(), "--replay and --mcap together write both");
    let bytes = std::fs::read(&file).unwrap();
    let mut counts: std::collections::BTreeMap<String, usize> = std::collections::BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        *counts.entry(m.unwrap().channel.topic.clone()).or_default() += 1;
    }
    // The runs are the chosen entrants the condition enters, by their labels.
    let runs: Vec<&str> =
        counts.keys().filter_map(|t| t.strip_suffix("/pose")).map(|t| t.trim_start_matches('/')).collect();
    assert!(runs.len() >= 2 && runs.iter().any(|r| r.starts_with("mouton")), "{runs:?}");
    for run in runs {
        let steps = counts[&format!("/{run}/pose")];
        assert!(steps > 10, "{run}: {steps} poses");
        // Under the challenge's condition the lidar runs at 16 Hz: a scan every other step.
        let scans = counts[&format!("/{run}/lidar")];
        assert!(scans * 2 >= steps - 1 && scans * 2 <= steps + 2, "{run}: {scans} scans in {steps} steps");
        assert_eq!(counts[&format!("/{run}/perceived")], steps);
        assert_eq!(counts[&format!("/{run}/metrics")], 1);
    }
    assert_eq!(counts["/world"], 1);
}
