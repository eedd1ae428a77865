//! The bad-input catalogue: malformed scenario and sweep files, bad flags and unwritable
//! outputs, each run through the `compare` binary. Every one must give exit code 2, one clear
//! message naming the file and the field or line, no panic, and no output file.
//!
//! The messages are kept in `docs/errors.md`, and the cases as data in `docs/errors.json` (the
//! Python package's tests replay them); `UPDATE_ERRORS_DOC=1 cargo test` rewrites both.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

const GOOD: &str = r#"{
  "name": "good",
  "field": {"left": 0, "bottom": 0, "right": 5, "top": 5},
  "dt": 0.03125,
  "max_steps": 100,
  "robot": {"position": [0, 0], "radius": 0, "mass": 1, "v_max": 4, "a_max": 5, "tau0": 5},
  "target": {"position": [4, 4]},
  "obstacles": [{"centre": [1.5, 1.45], "radius": 0.5}]
}"#;

fn edit(f: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(GOOD).unwrap();
    f(&mut v);
    serde_json::to_string_pretty(&v).unwrap()
}

/// What a case runs and what its message must say.
struct Case {
    title: &'static str,
    file: Option<(&'static str, String)>,
    /// Arguments; `{file}` is the case's file, `{dir}` the case's folder.
    args: Vec<String>,
    expect: &'static [&'static str],
}

fn scenario_case(title: &'static str, body: String, expect: &'static [&'static str]) -> Case {
    Case {
        title,
        file: Some(("scenario.json", body)),
        args: [
            "run",
            "{file}",
            "--planner",
            "wilschut",
            "--trace",
            "{dir}/out/trace.csv",
            "--plot",
            "{dir}/out/figures",
        ]
        .map(String::from)
        .to_vec(),
        expect,
    }
}

/// The bundled chapter 8 study, edited, run by `compare reproduce` on the bundled scenarios.
fn study_case(title: &'static str, f: impl FnOnce(&mut serde_json::Value), expect: &'static [&'static str]) -> Case {
    let text = std::fs::read_to_string(root().join("bench-scenarios/studies/chapter8.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    f(&mut v);
    let scenarios = root().join("bench-scenarios").display().to_string();
    Case {
        title,
        file: Some(("chapter8.json", serde_json::to_string_pretty(&v).unwrap())),
        args: ["reproduce", "--study", "{file}", "--scenarios", &scenarios, "--quiet", "--out", "{dir}/out"]
            .map(String::from)
            .to_vec(),
        expect,
    }
}

fn sweep_case(title: &'static str, body: String, expect: &'static [&'static str]) -> Case {
    Case {
        title,
        file: Some(("sweep.json", body)),
        args: ["sweep", "{file}", "--out", "{dir}/out"].map(String::from).to_vec(),
        expect,
    }
}

fn cases() -> Vec<Case> {
    let good_scenario = root().join("bench-scenarios/ch8_1_one_obstacle.json").display().to_string();
    let file_src = format!(r#"[{{"file": "{good_scenario}"}}]"#);
    // For files rejected while parsing, before any scenario is read: a path of fixed length
    // keeps the error's column, and so docs/errors.md, the same in every checkout.
    let unread_src = r#"[{"file": "never-read.json"}]"#;
    let million: String = {
        let mut s = String::from(
            r#"{"name": "crowd", "field": {"left": 0, "bottom": 0, "right": 5, "top": 5}, "dt": 0.03125, "max_steps": 10, "robot": {"position": [0, 0], "radius": 0, "mass": 1, "v_max": 4, "a_max": 5}, "target": {"position": [4, 4]}, "obstacles": ["#,
        );
        for i in 0..1_000_000 {
            if i > 0 {
                s.push(',');
            }
            s.push_str(r#"{"centre":[2,3],"radius":0.001}"#);
        }
        s.push_str("]}");
        s
    };
    vec![
        scenario_case("empty file", String::new(), &["scenario.json", "the file is empty"]),
        scenario_case("only white space", "  \n\t\n".into(), &["scenario.json", "the file is empty"]),
        scenario_case("not JSON", "hello".into(), &["scenario.json", "not valid JSON", "line 1"]),
        scenario_case("truncated JSON", GOOD[..120].to_string(), &["scenario.json", "not valid JSON", "line"]),
        scenario_case("a JSON array", "[1, 2, 3]".into(), &["scenario.json", "expected a JSON object"]),
        scenario_case("wrong type", edit(|v| v["robot"]["v_max"] = "fast".into()), &["scenario.json", "`robot.v_max`", "invalid type"]),
        scenario_case("obstacles not a list", edit(|v| v["obstacles"] = 3.into()), &["scenario.json", "`obstacles`", "invalid type"]),
        scenario_case("unknown field", edit(|v| v["robot"]["colour"] = "red".into()), &["scenario.json", "unknown field `colour`"]),
        scenario_case("unknown top-level field", edit(|v| v["gravity"] = 9.81.into()), &["scenario.json", "unknown field `gravity`"]),
        scenario_case("missing field", edit(|v| {
            v.as_object_mut().unwrap().remove("dt");
        }), &["scenario.json", "missing field `dt`"]),
        scenario_case("missing nested field", edit(|v| {
            v["robot"].as_object_mut().unwrap().remove("v_max");
        }), &["scenario.json", "`robot`", "missing field `v_max`"]),
        scenario_case("NaN", GOOD.replace("\"mass\": 1", "\"mass\": NaN"), &["scenario.json", "not valid JSON", "line 6"]),
        scenario_case("infinite number", GOOD.replace("\"dt\": 0.03125", "\"dt\": 1e999"), &["scenario.json", "line 4"]),
        scenario_case("negative obstacle radius", edit(|v| v["obstacles"][0]["radius"] = (-0.5).into()), &["scenario.json", "`obstacles[0].radius`", "must be positive"]),
        scenario_case("zero mass", edit(|v| v["robot"]["mass"] = 0.into()), &["scenario.json", "`robot.mass`", "must be positive"]),
        scenario_case("zero time step", edit(|v| v["dt"] = 0.into()), &["scenario.json", "`dt`", "must be positive"]),
        scenario_case("negative speed limit", edit(|v| v["robot"]["v_max"] = (-4).into()), &["scenario.json", "`robot.v_max`", "must be positive"]),
        scenario_case("zero acceleration limit", edit(|v| v["robot"]["a_max"] = 0.into()), &["scenario.json", "`robot.a_max`", "must be positive"]),
        scenario_case("zero force limit", edit(|v| v["robot"]["tau0"] = 0.into()), &["scenario.json", "`robot.tau0`", "must be positive"]),
        scenario_case("negative robot radius", edit(|v| v["robot"]["radius"] = (-0.1).into()), &["scenario.json", "`robot.radius`", "zero or positive"]),
        scenario_case("dt longer than the episode", edit(|v| v["time_limit"] = 0.01.into()), &["scenario.json", "`time_limit`", "shorter than one step"]),
        scenario_case("robot starts inside an obstacle", edit(|v| v["robot"]["position"] = serde_json::json!([1.5, 1.4])), &["scenario.json", "`robot.position`", "starts inside obstacles[0]"]),
        scenario_case("settings for no planner", edit(|v| v["settings"] = serde_json::json!({"wilschutt": {"zeta": 1}})), &["scenario.json", "field `settings.wilschutt`", "no planner is named `wilschutt`"]),
        scenario_case("target inside an obstacle", edit(|v| v["target"]["position"] = serde_json::json!([1.6, 1.5])), &["scenario.json", "`target.position`", "inside obstacles[0]"]),
        scenario_case("start and target overlap", edit(|v| v["target"]["position"] = serde_json::json!([0.05, 0.05])), &["scenario.json", "`target.position`", "completion tolerance"]),
        scenario_case("field of zero area", edit(|v| v["field"]["top"] = 0.into()), &["scenario.json", "`field.top`", "no area"]),
        scenario_case("start outside the field", edit(|v| v["robot"]["position"] = serde_json::json!([-1, 0])), &["scenario.json", "`robot.position`", "outside the field"]),
        scenario_case("inertia not positive definite", edit(|v| v["robot"]["inertia"] = serde_json::json!([[1, 2], [2, 1]])), &["scenario.json", "`robot.inertia`", "positive definite"]),
        scenario_case("a million obstacles", million, &["scenario.json", "`obstacles`", "1000000 obstacles exceed the limit of 100000", "--max-obstacles"]),
        scenario_case("a step limit of 10^12", edit(|v| v["max_steps"] = 1_000_000_000_000u64.into()), &["scenario.json", "`max_steps`", "exceeds the limit of 10000000", "--max-steps-limit"]),
        scenario_case("appendix style, short Robot array", r#"{"Robot": [0, 0, 0], "Obstacles": []}"#.into(), &["scenario.json", "`Robot`", "invalid length 3"]),
        scenario_case("bad planner setting in the file", edit(|v| v["settings"] = serde_json::json!({"wilschut": {"alpha_v": -1}})), &["scenario.json", "settings.wilschut", "`alpha_v`", "zero or positive"]),
        Case {
            title: "unknown --set key",
            file: Some(("scenario.json", GOOD.into())),
            args: ["run", "{file}", "--planner", "mouton", "--set", "speed=3", "--trace", "{dir}/out/trace.csv"].map(String::from).to_vec(),
            expect: &["--set", "unknown setting `speed`"],
        },
        Case {
            title: "bad --set value",
            file: Some(("scenario.json", GOOD.into())),
            args: ["run", "{file}", "--planner", "wilschut", "--set", "profile=printedd", "--trace", "{dir}/out/trace.csv"].map(String::from).to_vec(),
            expect: &["--set", "`profile`", "unknown variant `printedd`", "`as-printed`", "`corrected`"],
        },
        Case {
            title: "scenario file missing",
            file: None,
            args: ["run", "{dir}/nowhere.json", "--planner", "mouton", "--trace", "{dir}/out/trace.csv"].map(String::from).to_vec(),
            expect: &["nowhere.json", "cannot read"],
        },
        Case {
            title: "unwritable trace file",
            file: Some(("scenario.json", GOOD.into())),
            args: ["run", "{file}", "--planner", "mouton", "--trace", "{file}/trace.csv"].map(String::from).to_vec(),
            expect: &["trace.csv", "not a folder"],
        },
        sweep_case("empty sweep file", String::new(), &["sweep.json", "the file is empty"]),
        sweep_case("sweep not JSON", "{ planners: mouton }".into(), &["sweep.json", "not valid JSON", "line 1"]),
        sweep_case("sweep unknown field", format!(r#"{{"name": "x", "scenarios": {unread_src}, "planners": ["mouton"], "threads": 4}}"#), &["sweep.json", "unknown field `threads`"]),
        sweep_case("sweep missing field", format!(r#"{{"scenarios": {unread_src}, "planners": ["mouton"]}}"#), &["sweep.json", "missing field `name`"]),
        sweep_case("sweep with no cells", r#"{"name": "x", "scenarios": [], "planners": ["mouton"]}"#.into(), &["sweep.json", "names no scenario"]),
        sweep_case("sweep with no planner", format!(r#"{{"name": "x", "scenarios": {file_src}, "planners": []}}"#), &["sweep.json", "names no planner"]),
        sweep_case(
            "sweep with a billion cells",
            format!(r#"{{"name": "x", "scenarios": {file_src}, "planners": ["mouton"], "axes": [{{"key": "mouton.ghost_decay", "random": {{"count": 40000, "low": 0.01, "high": 1, "seed": 1}}}}, {{"key": "mouton.ghost_spacing", "random": {{"count": 25000, "low": 0.01, "high": 1, "seed": 2}}}}]}}"#),
            &["sweep.json", "1000000000 cells", "limit of 20000000", "--max-cells"],
        ),
        sweep_case("sweep unknown planner", format!(r#"{{"name": "x", "scenarios": {file_src}, "planners": ["rrt"]}}"#), &["sweep.json", "`planners[0]`", "unknown planner", "dwa", "+guided"]),
        sweep_case("sweep unknown setting", format!(r#"{{"name": "x", "scenarios": {file_src}, "planners": ["wilschut"], "settings": {{"wilschut.alpah_v": 0}}}}"#), &["sweep.json", "`settings`", "unknown setting `alpah_v`"]),
        sweep_case("sweep naming a missing scenario", r#"{"name": "x", "scenarios": [{"file": "gone.json"}], "planners": ["mouton"]}"#.into(), &["gone.json", "cannot read"]),
        sweep_case("sweep naming a bad scenario", r#"{"name": "x", "scenarios": [{"file": "sweep.json"}], "planners": ["mouton"]}"#.into(), &["sweep.json", "unknown field"]),
        sweep_case(
            "sweep axis making a scenario invalid",
            format!(r#"{{"name": "x", "scenarios": {file_src}, "planners": ["mouton"], "axes": [{{"key": "scenario.dt", "values": [0.03125, -1]}}]}}"#),
            &["sweep.json", "`dt`", "must be positive"],
        ),
        Case {
            title: "bad --shard",
            file: Some(("sweep.json", format!(r#"{{"name": "x", "scenarios": {file_src}, "planners": ["mouton"]}}"#))),
            args: ["sweep", "{file}", "--out", "{dir}/out", "--shard", "3/2"].map(String::from).to_vec(),
            expect: &["--shard", "1 <= K <= N"],
        },
        Case {
            title: "unwritable output folder",
            file: Some(("sweep.json", format!(r#"{{"name": "x", "scenarios": {file_src}, "planners": ["mouton"]}}"#))),
            args: ["sweep", "{file}", "--out", "{file}/out"].map(String::from).to_vec(),
            expect: &["out", "cannot create the output folder"],
        },
        Case {
            title: "merge of an unfinished shard",
            file: Some(("manifest.json", r#"{"format": 1, "sweep": "x", "digest": "0", "shard": {"index": 1, "count": 2}, "cells": 10, "done": 4, "bytes": 100, "complete": false}"#.into())),
            args: ["merge", "--out", "{dir}/out", "{dir}"].map(String::from).to_vec(),
            expect: &["shard 1/2 is not finished", "4 of 10 cells"],
        },
    ]
}

/// Bad settings of the planners beside the report's, and of guidance.
/// The settling window, the readings of Mouton's reconstruction, and merges of the wrong shards.
fn settle_and_readings_cases() -> Vec<Case> {
    let finished = r#"{"format": 1, "version": "0.1.0", "sweep": "x", "digest": "0", "shard": {"index": 1, "count": 2}, "cells": 10, "done": 10, "bytes": 100, "complete": true}"#;
    vec![
        Case {
            title: "merge of the same shard twice",
            file: Some(("manifest.json", finished.into())),
            args: ["merge", "--out", "{dir}/out", "{dir}", "{dir}"].map(String::from).to_vec(),
            expect: &["is shard 1/2 again", "holds it too"],
        },
        Case {
            title: "merge with a shard missing",
            file: Some(("manifest.json", finished.into())),
            args: ["merge", "--out", "{dir}/out", "{dir}"].map(String::from).to_vec(),
            expect: &["shard 2/2 missing", "exactly once"],
        },
        Case {
            title: "negative --settle",
            file: Some(("scenario.json", GOOD.into())),
            args: ["run", "{file}", "--planner", "mouton", "--settle=-1", "--trace", "{dir}/out/trace.csv"]
                .map(String::from)
                .to_vec(),
            expect: &["--settle", "non-negative number of seconds", "-1"],
        },
        study_case(
            "a study's negative settling window",
            |v| v["experiments"][0]["settle_seconds"] = (-2).into(),
            &["chapter8.json", "experiments[0].settle_seconds", "non-negative"],
        ),
        study_case(
            "a reading whose first value is not the default",
            |v| v["readings"]["choices"][0]["values"] = serde_json::json!(["exponential", "inverse"]),
            &[
                "chapter8.json",
                "readings.choices[0] (barrier)",
                "the first value must be the default reading, \"inverse\"",
            ],
        ),
    ]
}

fn bench_case(title: &'static str, args: &[&str], expect: &'static [&'static str]) -> Case {
    let mut a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    a.extend(["--out", "{dir}/out", "--quiet"].map(String::from));
    Case { title, file: None, args: a, expect }
}

/// Replays: each would write the page to `{dir}/out`.
fn replay_cases() -> Vec<Case> {
    let args = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let dt = root().join("bench-scenarios/sweeps/dt.json").display().to_string();
    let entrants = root().join("bench-scenarios/studies/dynabarn_entrants.json").display().to_string();
    let keyframes = root().join("reference/benchmarks/dynabarn/dynabarn_keyframes.csv").display().to_string();
    vec![
        Case {
            title: "replay with no planner",
            file: Some(("scenario.json", GOOD.into())),
            args: args(&["replay", "{file}", "--out", "{dir}/out"]),
            expect: &["--planner", "name at least one planner"],
        },
        Case {
            title: "replay of a cell beyond the sweep",
            file: None,
            args: args(&["replay", "--sweep", &dt, "--cell", "60", "--out", "{dir}/out"]),
            expect: &["dt.json", "--cell", "the sweep has 60 cells, 0 to 59"],
        },
        Case {
            title: "a benchmark world without a replay",
            file: None,
            args: args(&["dynabarn", "--world", "3", "--out", "{dir}/out"]),
            expect: &["--world", "only with --replay"],
        },
        Case {
            title: "an MCAP file of a benchmark without a world",
            file: None,
            args: args(&["barn", "--mcap", "{dir}/out"]),
            expect: &["--mcap", "name the world with --world N"],
        },
        Case {
            title: "a benchmark world that does not exist",
            file: None,
            args: args(&[
                "dynabarn",
                "--entrants",
                &entrants,
                "--keyframes",
                &keyframes,
                "--world",
                "3",
                "--planner",
                "dwa",
                "--condition",
                "ideal",
                "--replay",
                "{dir}/out",
            ]),
            expect: &["--world", "dynabarn has no world 3 (worlds 1 to 59)"],
        },
    ]
}

/// BARN's bundled entrants file, edited.
fn edit_entrants(f: impl FnOnce(&mut serde_json::Value)) -> String {
    let text = std::fs::read_to_string(root().join("bench-scenarios/studies/barn_entrants.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    f(&mut v);
    serde_json::to_string_pretty(&v).unwrap()
}

/// What a robot's stack makes of the scan (`world::sensing::stack`).
fn perception_cases() -> Vec<Case> {
    let costmap = GOOD.replacen(
        "\"dt\"",
        r#""sensing": {"lidar": {"perception": {"representation": {"costmap": {"costmap": {"resolution": -0.05}}}}}}, "dt""#,
        1,
    );
    vec![scenario_case(
        "costmap with negative cells",
        costmap,
        &[
            "sensing.lidar.perception.representation.costmap.costmap.resolution",
            "must be positive and finite, got -0.05",
        ],
    )]
}

/// The challenge's conditions: the robot, the lidar, the conditions of an entrants file.
fn condition_cases() -> Vec<Case> {
    let mut entrants: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("bench-scenarios/studies/dynabarn_entrants.json")).unwrap(),
    )
    .unwrap();
    entrants["conditions"][0]["entrants"] = serde_json::json!(["dwa", "nobody"]);
    let lidar = GOOD.replacen("\"dt\"", r#""sensing": {"lidar": {"sensor": {"beams": 1}}}, "dt""#, 1);
    let drive = GOOD.replacen("\"v_max\"", r#""drive": {"differential": {"omega_max": 0}}, "v_max""#, 1);
    vec![
        bench_case(
            "unknown robot",
            &["barn", "--robot", "segway"],
            &["--robot", "no robot is called \"segway\"", "jackal"],
        ),
        bench_case(
            "unknown sensing",
            &["dynabarn", "--sensing", "sonar"],
            &["--sensing", "no sensing is called \"sonar\"", "lidar-points"],
        ),
        Case {
            title: "entrant under a condition that does not name it",
            file: Some((
                "entrants.json",
                std::fs::read_to_string(root().join("bench-scenarios/studies/dynabarn_entrants.json")).unwrap(),
            )),
            args: [
                "dynabarn",
                "--entrants",
                "{file}",
                "--planner",
                "orca+safe",
                "--condition",
                "challenge",
                "--out",
                "{dir}/out",
                "--quiet",
            ]
            .map(String::from)
            .to_vec(),
            expect: &["--planner", "no chosen entrant runs under challenge", "--robot"],
        },
        bench_case(
            "bad top speed",
            &["dynabarn", "--robot", "jackal", "--v-max=-1"],
            &["--v-max", "must be a positive number of m/s, got -1"],
        ),
        bench_case(
            "a controller period between steps",
            &["barn", "--robot", "jackal", "--control-period", "0.05"],
            &["--control-period", "must be a whole number of 1/32 s steps", "got 0.05 s"],
        ),
        Case {
            title: "unknown condition",
            file: Some((
                "entrants.json",
                std::fs::read_to_string(root().join("bench-scenarios/studies/barn_entrants.json")).unwrap(),
            )),
            args: ["barn", "--entrants", "{file}", "--condition", "rain", "--out", "{dir}/out", "--quiet"]
                .map(String::from)
                .to_vec(),
            expect: &["--condition", "no condition is called \"rain\"", "challenge-full-speed"],
        },
        Case {
            title: "condition naming an entrant the file does not have",
            file: Some(("entrants.json", serde_json::to_string_pretty(&entrants).unwrap())),
            args: ["dynabarn", "--entrants", "{file}", "--out", "{dir}/out", "--quiet"].map(String::from).to_vec(),
            expect: &["entrants.json", "conditions[0].entrants", "no entrant is called \"nobody\""],
        },
        bench_case("no trials", &["barn", "--trials", "0"], &["--trials", "must be at least 1"]),
        bench_case("unknown clock", &["barn", "--clock", "wall"], &["--clock", "no clock is called \"wall\"", "episode"]),
        bench_case("unknown body", &["dynabarn", "--body", "tank"], &["--body", "no body is called \"tank\"", "disc"]),
        bench_case("a trial without a replay", &["barn", "--trial", "3"], &["--trial", "only with --replay"]),
        Case {
            title: "entrants file with a split of one",
            file: Some(("entrants.json", edit_entrants(|v| v["split"] = serde_json::json!({"every": 1, "validation": 0})))),
            args: ["barn", "--entrants", "{file}", "--out", "{dir}/out", "--quiet"].map(String::from).to_vec(),
            expect: &["entrants.json", "split.every: must be at least 2, got 1"],
        },
        Case {
            title: "entrants file with a negative phase",
            file: Some(("entrants.json", edit_entrants(|v| v["trial_variation"] = serde_json::json!({"phase": -1})))),
            args: ["barn", "--entrants", "{file}", "--out", "{dir}/out", "--quiet"].map(String::from).to_vec(),
            expect: &["entrants.json", "trial_variation.phase: must be a number of at least 0, got -1"],
        },
        Case {
            title: "entrants file with no headline trials",
            file: Some(("entrants.json", edit_entrants(|v| v["headline_trials"] = serde_json::json!(0)))),
            args: ["barn", "--entrants", "{file}", "--out", "{dir}/out", "--quiet"].map(String::from).to_vec(),
            expect: &["entrants.json", "headline_trials: must be at least 1"],
        },
        Case {
            title: "a headline entrant a condition does not run",
            file: Some(("entrants.json", edit_entrants(|v| v["conditions"][3]["headline"] = serde_json::json!(["khatib"])))),
            args: ["barn", "--entrants", "{file}", "--out", "{dir}/out", "--quiet"].map(String::from).to_vec(),
            expect: &["entrants.json", "conditions[3].headline", "\"khatib\" is not one of this condition's entrants"],
        },
        scenario_case(
            "a footprint box of no width",
            GOOD.replacen(
                "\"v_max\"",
                r#""footprint": {"boxes": [{"centre": [0, 0], "half_extents": [0.2, 0]}]}, "v_max""#,
                1,
            ),
            &["robot.footprint.boxes[0].half_extents", "must be positive"],
        ),
        scenario_case(
            "a keyframed obstacle's phase past its loop",
            GOOD.replacen(
                r#"{"centre": [1.5, 1.45], "radius": 0.5}"#,
                r#"{"centre": [1.5, 1.45], "radius": 0.5, "motion": {"type": "keyframes", "period": 10, "keys": [[0, 1.5, 1.45]], "phase": 12}}"#,
                1,
            ),
            &["obstacles[0]", "phase must lie in [0, period), got 12"],
        ),
        scenario_case("lidar with one beam", lidar, &["sensing.lidar.sensor.beams", "must lie in [2, 100000], got 1"]),
        scenario_case(
            "unicycle that cannot turn",
            drive,
            &["robot.drive.differential.omega_max", "must be positive, got 0"],
        ),
    ]
}

/// Benchmark files with values the loaders must refuse: each case a small file of its own.
fn benchmark_file_cases() -> Vec<Case> {
    let paths = |t: &str| format!("world,path_length_m,optimal_time_s\n1,12.4312,{t}\n");
    // The file not under test is the vendored one.
    let reference = |f: &str| root().join("reference/benchmarks/barn").join(f).display().to_string();
    let barn = |title: &'static str, worlds: &str, paths: String, expect: &'static [&'static str]| {
        let (file, body, circles, optimal) = if worlds.is_empty() {
            ("paths.csv", paths, reference("barn_circles.csv"), "{file}".to_string())
        } else {
            ("circles.csv", worlds.to_string(), "{file}".to_string(), reference("barn_optimal_paths.csv"))
        };
        let entrants = root().join("bench-scenarios/studies/barn_entrants.json").display().to_string();
        let mut args: Vec<String> =
            ["barn", "--entrants", &entrants, "--planner", "dwa", "--condition", "ideal"].map(String::from).to_vec();
        args.extend(["--worlds".into(), circles, "--paths".into(), optimal]);
        args.extend(["--out", "{dir}/out", "--quiet"].map(String::from));
        Case { title, file: Some((file, body)), args, expect }
    };
    let entrants = root().join("bench-scenarios/studies/dynabarn_entrants.json").display().to_string();
    let dynabarn = |title: &'static str, rows: &str, expect: &'static [&'static str]| Case {
        title,
        file: Some(("keyframes.csv", format!("world,obstacle,plugin,r,duration_s,t,x,y\n{rows}"))),
        args: [
            "dynabarn",
            "--entrants",
            entrants.as_str(),
            "--keyframes",
            "{file}",
            "--planner",
            "dwa",
            "--condition",
            "ideal",
            "--out",
            "{dir}/out",
            "--quiet",
        ]
        .map(String::from)
        .to_vec(),
        expect,
    };
    let good = "1,0,a.so,0.5,40,0.0,7.98,-10.0\n1,0,a.so,0.5,40,5.0,5.56,-5.8\n";
    vec![
        barn(
            "negative optimal time",
            "",
            paths("-6.2"),
            &["paths.csv", "line 2", "`optimal_time_s` must be positive, got -6.2"],
        ),
        barn("zero optimal time", "", paths("0"), &["paths.csv", "line 2", "`optimal_time_s` must be positive, got 0"]),
        barn(
            "negative path length",
            "",
            "world,path_length_m,optimal_time_s\n1,-1,6.2\n".into(),
            &["paths.csv", "line 2", "`path_length_m` must be positive, got -1"],
        ),
        barn(
            "zero cylinder radius",
            "world,x,y,r\n1,-2.0,7.0,0\n",
            String::new(),
            &["circles.csv", "line 2", "`r` must be positive, got 0"],
        ),
        dynabarn(
            "two keyframes at one instant",
            &format!("{good}1,0,a.so,0.5,40,5.0,6.0,-5.0\n"),
            &[
                "keyframes.csv",
                "line 4",
                "column `t`",
                "obstacle 0 of world 1 has a keyframe at t = 5 s on line 3 already",
            ],
        ),
        dynabarn(
            "zero loop period",
            "1,0,a.so,0.5,0,0.0,7.98,-10.0\n",
            &["keyframes.csv", "line 2", "`duration_s` must be positive, got 0"],
        ),
        dynabarn(
            "negative obstacle radius",
            "1,0,a.so,-0.5,40,0.0,7.98,-10.0\n",
            &["keyframes.csv", "line 2", "`r` must be positive, got -0.5"],
        ),
        dynabarn(
            "keyframe past the loop",
            &format!("{good}1,0,a.so,0.5,40,41.0,6.0,-5.0\n"),
            &["keyframes.csv", "line 4", "`t` must lie in [0, duration_s = 40], got 41"],
        ),
        dynabarn(
            "one obstacle with two periods",
            "1,0,a.so,0.5,40,0.0,7.98,-10.0\n1,0,a.so,0.5,30,5.0,5.56,-5.8\n",
            &["keyframes.csv", "line 3", "obstacle 0 of world 1 has r = 0.5 and duration_s = 40 on an earlier line"],
        ),
    ]
}

fn planner_setting_cases() -> Vec<Case> {
    vec![
        Case {
            title: "bad DWA setting",
            file: Some(("scenario.json", GOOD.into())),
            args: ["run", "{file}", "--planner", "dwa", "--set", "samples=1", "--trace", "{dir}/out/trace.csv"]
                .map(String::from)
                .to_vec(),
            expect: &["--set", "`samples`", "must lie in [2, 200], got 1"],
        },
        Case {
            title: "unknown ORCA setting",
            file: Some(("scenario.json", GOOD.into())),
            args: ["run", "{file}", "--planner", "orca", "--set", "horizon=2", "--trace", "{dir}/out/trace.csv"]
                .map(String::from)
                .to_vec(),
            expect: &["--set", "unknown setting `horizon`", "time_horizon"],
        },
        Case {
            title: "guidance setting for a planner that is not guided",
            file: Some(("scenario.json", GOOD.into())),
            args: [
                "run",
                "{file}",
                "--planner",
                "khatib",
                "--set",
                "guidance.look_ahead=2",
                "--trace",
                "{dir}/out/trace.csv",
            ]
            .map(String::from)
            .to_vec(),
            expect: &["--set", "`guidance`", "not guided", "khatib+guided"],
        },
        Case {
            title: "bad guidance setting",
            file: Some(("scenario.json", GOOD.into())),
            args: [
                "run",
                "{file}",
                "--planner",
                "dwa",
                "--guided",
                "--set",
                "guidance.resolution=0",
                "--trace",
                "{dir}/out/trace.csv",
            ]
            .map(String::from)
            .to_vec(),
            expect: &["--set", "`guidance.resolution`", "must lie in [0.01, 1], got 0"],
        },
    ]
}

#[test]
fn every_bad_input_gives_exit_code_2_a_clear_message_and_no_output() {
    let exe = env!("CARGO_BIN_EXE_compare");
    let tmp = tempfile::tempdir().unwrap();
    let mut doc = String::from(
        "# Error messages\n\n\
         What `compare` answers to bad input: every case of the catalogue in\n\
         `crates/compare/tests/bad_input.rs`, run through the binary. Each exits with code 2, names the\n\
         file and the field (or the line), writes no output file, and does not panic. `<dir>` is the\n\
         case's folder. Regenerate with `UPDATE_ERRORS_DOC=1 cargo test -p compare --test bad_input`.\n\n\
         | case | message |\n|---|---|\n",
    );
    let all: Vec<Case> = cases()
        .into_iter()
        .chain(settle_and_readings_cases())
        .chain(planner_setting_cases())
        .chain(condition_cases())
        .chain(perception_cases())
        .chain(replay_cases())
        .chain(benchmark_file_cases())
        .collect();
    assert!(all.len() >= 25, "the catalogue has {} cases", all.len());
    let mut catalogue = Vec::new();
    for (i, case) in all.iter().enumerate() {
        let dir = tmp.path().join(format!("case{i:02}"));
        std::fs::create_dir_all(&dir).unwrap();
        let file = match &case.file {
            Some((name, body)) => {
                let p = dir.join(name);
                std::fs::write(&p, body).unwrap();
                p
            }
            None => dir.join("none"),
        };
        let args: Vec<String> = case
            .args
            .iter()
            .map(|a| a.replace("{file}", &file.display().to_string()).replace("{dir}", &dir.display().to_string()))
            .collect();
        let out = Command::new(exe).args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).to_string();
        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
        assert_eq!(out.status.code(), Some(2), "{}: exit code {:?}, stderr: {stderr}", case.title, out.status.code());
        assert!(!stderr.contains("panicked"), "{}: panicked: {stderr}", case.title);
        assert!(stderr.starts_with("error: "), "{}: {stderr}", case.title);
        assert_eq!(stderr.trim_end().lines().count(), 1, "{}: one line, got: {stderr}", case.title);
        assert!(stdout.is_empty(), "{}: printed {stdout}", case.title);
        for e in case.expect {
            assert!(stderr.contains(e), "{}: expected {e:?} in {stderr}", case.title);
        }
        assert!(!dir.join("out").exists(), "{}: left an output behind", case.title);
        let shown = stderr
            .trim_end()
            .replace(&dir.display().to_string(), "<dir>")
            .replace(&root().display().to_string(), "<repo>");
        catalogue.push(catalogue_entry(case, &shown));
        let shown = if shown.len() > 400 { format!("{}…", &shown[..400]) } else { shown };
        doc.push_str(&format!("| {} | `{}` |\n", case.title, shown.replace('|', "\\|").replace('`', "'")));
    }
    let json = serde_json::to_string_pretty(&serde_json::Value::Array(catalogue)).unwrap() + "\n";
    for (name, text) in [("docs/errors.md", doc), ("docs/errors.json", json)] {
        let path = root().join(name);
        if std::env::var_os("UPDATE_ERRORS_DOC").is_some() {
            std::fs::write(&path, &text).unwrap();
        } else {
            let committed = std::fs::read_to_string(&path).unwrap_or_default();
            assert!(
                committed == text,
                "{name} is stale: run UPDATE_ERRORS_DOC=1 cargo test -p compare --test bad_input"
            );
        }
    }
}

/// A case as data, for the Python package's tests (`crates/python/tests/test_errors.py`), which
/// replay the cases that have a Python form and expect the same message. Files too large to
/// keep are left out (their body is `null`); the checkout's path is `<repo>`.
fn catalogue_entry(case: &Case, message: &str) -> serde_json::Value {
    let repo = root().display().to_string();
    let (file, body) = match &case.file {
        Some((name, body)) if body.len() <= 20_000 => (Some(*name), Some(body.replace(&repo, "<repo>"))),
        Some((name, _)) => (Some(*name), None),
        None => (None, None),
    };
    serde_json::json!({
        "title": case.title,
        "file": file,
        "body": body,
        "args": case.args.iter().map(|a| a.replace(&repo, "<repo>")).collect::<Vec<_>>(),
        "message": message.strip_prefix("error: ").unwrap_or(message),
    })
}
