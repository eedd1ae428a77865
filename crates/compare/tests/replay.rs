//! `compare replay`, `run --replay` and `barn|dynabarn --world N --replay`: one self-contained
//! HTML file whose embedded data is the episode, small enough, and safe from what a scenario's
//! strings hold. (The page itself is tested in a real browser: `crates/reports/tests/browser`.)

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn compare(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_compare")).args(args).current_dir(root()).output().unwrap()
}

fn ok(args: &[&str]) {
    let out = compare(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

/// The JSON block embedded in a replay page.
fn embedded(html: &str) -> serde_json::Value {
    let start = html.find(r#"<script id="replay-data" type="application/json">"#).unwrap();
    let rest = &html[start..];
    let body = &rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()];
    serde_json::from_str(body).unwrap()
}

fn trace_positions(csv: &str) -> Vec<(f64, f64)> {
    csv.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[2].parse().unwrap(), c[3].parse().unwrap())
        })
        .collect()
}

#[test]
fn a_replay_holds_every_step_of_every_planner_to_the_millimetre() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = root().join("bench-scenarios/mfile_move1_diag_headon.json");
    let s = scenario.to_str().unwrap();
    let out = tmp.path().join("r.html");
    ok(&[
        "replay",
        s,
        "--planner",
        "mouton",
        "--planner",
        "wilschut/corrected",
        "--planner",
        "dwa+safe",
        "--out",
        out.to_str().unwrap(),
    ]);
    let html = std::fs::read_to_string(&out).unwrap();
    // Nothing to fetch: no external script, style, image or font (the one address is SVG's
    // namespace, a name, not a request).
    assert!(!html.contains("<script src") && !html.contains("<link") && !html.contains("url("));
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http") && !html.contains("@import"));
    let data = embedded(&html);
    let runs = data["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for (run, label) in runs.iter().zip(["mouton", "wilschut/corrected", "dwa+safe"]) {
        assert_eq!(run["label"], label);
        let trace = tmp.path().join("t.csv");
        ok(&["run", s, "--planner", label, "--trace", trace.to_str().unwrap()]);
        let expected = trace_positions(&std::fs::read_to_string(&trace).unwrap());
        let (xs, ys) = (run["x"].as_array().unwrap(), run["y"].as_array().unwrap());
        assert_eq!(xs.len(), expected.len(), "{label}");
        for (k, (x, y)) in expected.iter().enumerate() {
            assert!((xs[k].as_f64().unwrap() / 1000.0 - x).abs() <= 0.0005, "{label} step {k}");
            assert!((ys[k].as_f64().unwrap() / 1000.0 - y).abs() <= 0.0005, "{label} step {k}");
        }
    }
    // The obstacles move, so each has a track; Mouton's virtual obstacles have spans.
    assert!(data["obstacles"].as_array().unwrap().iter().any(|o| o.get("xs").is_some()));
    assert!(!runs[0]["markers"].as_array().unwrap().is_empty()); // A holonomic robot given the true obstacles: no heading, nothing perceived.
    assert!(runs.iter().all(|r| r["h"].is_null() && r["seen"].is_null()));
}

/// Under the challenge's conditions a replay also holds where the Jackal faced, every step, and
/// what the planner was given: circles fitted to the scan, near the true cylinders; the
/// lidar's raw points every few steps, within the budget.
#[test]
fn a_lidar_replay_holds_the_heading_and_what_the_planner_perceived() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("c.html");
    ok(&["barn", "--world", "17", "--planner", "dwa", "--condition", "challenge", "--replay", out.to_str().unwrap()]);
    let data = embedded(&std::fs::read_to_string(&out).unwrap());
    let run = &data["runs"][0];
    let steps = run["x"].as_array().unwrap().len();
    let h: Vec<f64> = run["h"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() / 1000.0).collect();
    assert_eq!(h.len(), steps);
    // It sets out facing the goal (+y) and turns on the way.
    assert!((h[0] - std::f64::consts::FRAC_PI_2).abs() < 0.01, "{}", h[0]);
    assert!(h.iter().any(|x| (x - h[0]).abs() > 0.3));
    // Some 80 circles a step, so every step or every other one.
    let seen = &run["seen"];
    let every = seen["every"].as_u64().unwrap() as usize;
    assert!((1..=2).contains(&every), "{every}");
    let seen_steps = seen["steps"].as_array().unwrap();
    assert_eq!(seen_steps.len(), steps.div_ceil(every));
    let truth: Vec<(f64, f64, f64)> = data["obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| (o["p"][0].as_f64().unwrap(), o["p"][1].as_f64().unwrap(), o["r"].as_f64().unwrap()))
        .collect();
    let mut circles = 0;
    for step in seen_steps.iter().step_by(25) {
        let flat: Vec<f64> = step.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        for c in flat.chunks(3) {
            let off = truth.iter().map(|&(x, y, r)| (c[0] - x).hypot(c[1] - y) - r).fold(f64::INFINITY, f64::min);
            assert!(off < 100.0, "a perceived centre {off} mm off every cylinder");
            circles += 1;
        }
    }
    assert!(circles > 1000, "{circles}");
    // The raw points: hundreds a step, so kept every few steps, and the page stays small.
    let points = tmp.path().join("p.html");
    ok(&[
        "barn",
        "--world",
        "17",
        "--planner",
        "dwa",
        "--robot",
        "jackal",
        "--sensing",
        "lidar-points",
        "--replay",
        points.to_str().unwrap(),
    ]);
    let html = std::fs::read_to_string(&points).unwrap();
    let data = embedded(&html);
    let seen = &data["runs"][0]["seen"];
    let every = seen["every"].as_u64().unwrap();
    let steps = data["runs"][0]["x"].as_array().unwrap().len() as u64;
    assert!(every > 1);
    assert_eq!(seen["steps"].as_array().unwrap().len() as u64, steps.div_ceil(every));
    assert!(seen["steps"][0].as_array().unwrap().len() > 3 * 300);
    assert!(html.len() < 3_000_000, "{} bytes", html.len());
}

#[test]
fn a_scenario_cannot_inject_anything_into_its_replay() {
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("bench-scenarios/ch8_1_one_obstacle.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["name"] = "</script><script>window.pwned=1</script><!--".into();
    v["description"] = r#"<img src=x onerror="window.pwned=2"> & </title><b>bold</b>"#.into();
    let path = tmp.path().join("evil.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let out = tmp.path().join("evil.html");
    ok(&["replay", path.to_str().unwrap(), "--planner", "wilschut", "--out", out.to_str().unwrap()]);
    let html = std::fs::read_to_string(&out).unwrap();
    // The page's own two scripts, and no third; no tag of the scenario's survives.
    assert_eq!(html.matches("<script").count(), 2);
    assert_eq!(html.matches("</script>").count(), 2);
    assert!(!html.contains("<img") && !html.contains("<b>") && !html.contains("window.pwned=1</script>"));
    assert_eq!(html.matches("</title>").count(), 1);
    // The strings read back whole from the data.
    let data = embedded(&html);
    assert_eq!(data["scenario"], v["name"]);
    assert_eq!(data["description"], v["description"]);
}

#[test]
fn replays_stay_small() {
    let tmp = tempfile::tempdir().unwrap();
    // 1,000 steps of three planners: a target that runs away faster than the robot.
    let text = std::fs::read_to_string(root().join("bench-scenarios/ch8_2_1_two_obstacles.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["target"]["velocity"] = serde_json::json!([5.0, 0.0]);
    v["max_steps"] = 1000.into();
    let path = tmp.path().join("chase.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let out = tmp.path().join("three.html");
    ok(&[
        "replay",
        path.to_str().unwrap(),
        "--planner",
        "mouton",
        "--planner",
        "wilschut/as-printed",
        "--planner",
        "wilschut/corrected",
        "--no-stop-on-collision",
        "--out",
        out.to_str().unwrap(),
    ]);
    let html = std::fs::read_to_string(&out).unwrap();
    let data = embedded(&html);
    for run in data["runs"].as_array().unwrap() {
        assert_eq!(run["x"].as_array().unwrap().len(), 1001);
    }
    assert!(html.len() < 1_000_000, "three 1,000-step episodes: {} bytes", html.len());
    // A BARN episode to its 100 s limit: 3,200 steps.
    let barn = tmp.path().join("barn.html");
    ok(&["barn", "--world", "1", "--planner", "mouton", "--condition", "ideal", "--replay", barn.to_str().unwrap()]);
    let html = std::fs::read_to_string(&barn).unwrap();
    let data = embedded(&html);
    assert!(data["runs"][0]["x"].as_array().unwrap().len() >= 3200);
    assert!(html.len() < 2_000_000, "a 3,200-step BARN episode: {} bytes", html.len());
}

#[test]
fn run_and_sweep_cells_replay_too_and_bad_flags_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let s = root().join("bench-scenarios/ch8_1_one_obstacle.json");
    let out = tmp.path().join("run.html");
    ok(&["run", s.to_str().unwrap(), "--planner", "khatib", "--replay", out.to_str().unwrap()]);
    assert_eq!(embedded(&std::fs::read_to_string(&out).unwrap())["runs"][0]["label"], "khatib");
    let cell = tmp.path().join("cell.html");
    ok(&["replay", "--sweep", "bench-scenarios/sweeps/dt.json", "--cell", "7", "--out", cell.to_str().unwrap()]);
    let data = embedded(&std::fs::read_to_string(&cell).unwrap());
    // The cell's row in the sweep's committed output names its scenario, planner and step.
    let rows = std::fs::read_to_string(root().join("results/sweeps/dt/episodes.csv")).unwrap();
    let row: Vec<&str> = rows.lines().find(|l| l.starts_with("7,")).unwrap().split(',').collect();
    let label = if row[3] == "-" { row[2].to_string() } else { format!("{}/{}", row[2], row[3]) };
    assert_eq!(data["scenario"], row[1]);
    assert_eq!(data["runs"][0]["label"], label.as_str());
    assert_eq!(data["dt"].as_f64().unwrap(), row[4].parse::<f64>().unwrap());
    assert_eq!(data["runs"][0]["outcome"], row[5]);
    for (args, message) in [
        (
            vec!["replay", "--sweep", "bench-scenarios/sweeps/dt.json", "--cell", "60", "--out", "x.html"],
            "cell 60: the sweep has 60 cells",
        ),
        (vec!["replay", s.to_str().unwrap(), "--out", "x.html"], "--planner: name at least one planner"),
        (vec!["barn", "--world", "1"], "--world: only with --replay"),
        (vec!["dynabarn", "--replay", "x.html"], "--replay: name the world with --world N"),
        (
            vec!["dynabarn", "--world", "3", "--planner", "dwa", "--condition", "ideal", "--replay", "x.html"],
            "dynabarn has no world 3 (worlds 1 to 59)",
        ),
    ] {
        let out = compare(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!root().join("x.html").exists());
    }
}

/// `--trial K` replays trial K of a world: its start moved by a few centimetres, its
/// obstacles further into their loops, and the robot waiting for its controller at first.
#[test]
fn a_trial_replays_its_varied_world() {
    let tmp = tempfile::tempdir().unwrap();
    let path = |name: &str| tmp.path().join(name).to_str().unwrap().to_string();
    let (first, third) = (path("t0.html"), path("t3.html"));
    let args = |trial: &str, out: &str| {
        ["dynabarn", "--world", "2", "--planner", "khatib", "--condition", "ideal", "--trial", trial, "--replay", out]
            .map(String::from)
    };
    let a0 = args("0", &first);
    let a3 = args("3", &third);
    ok(&a0.iter().map(String::as_str).collect::<Vec<_>>());
    ok(&a3.iter().map(String::as_str).collect::<Vec<_>>());
    let (html0, html3) = (std::fs::read_to_string(&first).unwrap(), std::fs::read_to_string(&third).unwrap());
    assert!(html3.contains("world 2 trial 3") && !html0.contains("trial"), "the title names the trial");
    let (d0, d3) = (embedded(&html0), embedded(&html3));
    let start =
        |d: &serde_json::Value| (d["runs"][0]["x"][0].as_f64().unwrap(), d["runs"][0]["y"][0].as_f64().unwrap());
    let (s0, s3) = (start(&d0), start(&d3));
    assert_eq!(s0, (11_000.0, 0.0), "trial 0 starts at the challenge's start, in mm");
    let moved = (s3.0 - s0.0).hypot(s3.1 - s0.1);
    assert!(moved > 0.0 && moved <= 71.0, "{moved} mm");
    assert_ne!(d0["obstacles"], d3["obstacles"], "the obstacles run from another phase");
}
