//! Sweeps: the same bytes whatever the thread count, shards that merge into one run, and
//! clear errors for bad sweep files.

use std::path::{Path, PathBuf};

use studies::sweep::{merge, run, RunOptions, Shard, Sweep, SweepLimits};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn write_spec(dir: &Path, body: &str) -> PathBuf {
    let p = dir.join("spec.json");
    std::fs::write(&p, body).unwrap();
    p
}

/// A small sweep: 40 random fields, two scenario files, three planners, a two-valued axis.
fn small_spec(dir: &Path) -> PathBuf {
    let scenarios = root().join("bench-scenarios");
    write_spec(
        dir,
        &format!(
            r#"{{
  "name": "small",
  "scenarios": [
    {{"file": "{s}/ch8_1_one_obstacle.json"}},
    {{"glob": "{s}/ch8_2_*_obstacles.json"}},
    {{"random": {{"count": 40, "seed": 5, "obstacles": [2, 6], "moving_fraction": 0.3}}}}
  ],
  "planners": ["mouton", "wilschut/as-printed", "wilschut/corrected"],
  "settings": {{"wilschut.alpha_v": 0}},
  "axes": [{{"key": "scenario.v_max", "values": [3, 4]}}],
  "max_steps": 400
}}"#,
            s = scenarios.display()
        ),
    )
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    ["episodes.csv", "summary.md", "summary.csv", "manifest.json"]
        .iter()
        .map(|f| {
            ((*f).to_string(), std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(f).display())))
        })
        .collect()
}

fn run_into(sweep: &Sweep, out: &Path, threads: usize, shard: Shard, batch: u64) {
    let opts = RunOptions {
        out: out.to_path_buf(),
        shard,
        threads: Some(threads),
        resume: false,
        batch,
        progress: false,
        monitor: None,
    };
    run(sweep, &opts).unwrap();
}

#[test]
fn one_and_two_threads_give_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = Sweep::load(&small_spec(tmp.path()), &SweepLimits::default()).unwrap();
    // 3 files + 40 fields, 3 planners, 2 values.
    assert_eq!(sweep.cells(), 43 * 3 * 2);
    run_into(&sweep, &tmp.path().join("one"), 1, Shard::ALL, 7);
    run_into(&sweep, &tmp.path().join("two"), 2, Shard::ALL, 50);
    assert_eq!(files(&tmp.path().join("one")), files(&tmp.path().join("two")));
    let episodes = std::fs::read_to_string(tmp.path().join("one/episodes.csv")).unwrap();
    assert_eq!(episodes.lines().count(), 1 + 258);
    // Rows come in cell order.
    for (i, line) in episodes.lines().skip(1).enumerate() {
        assert!(line.starts_with(&format!("{i},")), "row {i}: {line}");
    }
    // The summary has one group per planner and v_max, and counts every episode.
    let summary = std::fs::read_to_string(tmp.path().join("one/summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 3 * 2);
    let episodes_total: u64 =
        summary.lines().skip(1).map(|l| l.split(',').nth(3).unwrap().parse::<u64>().unwrap()).sum();
    assert_eq!(episodes_total, 258);
}

#[test]
fn shards_merge_into_the_bytes_of_one_run() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = Sweep::load(&small_spec(tmp.path()), &SweepLimits::default()).unwrap();
    run_into(&sweep, &tmp.path().join("whole"), 2, Shard::ALL, 64);
    let mut dirs = Vec::new();
    for k in [3, 1, 2] {
        let d = tmp.path().join(format!("part{k}"));
        run_into(&sweep, &d, 1, Shard { index: k, count: 3 }, 16);
        dirs.push(d);
    }
    merge(&tmp.path().join("merged"), &dirs).unwrap();
    assert_eq!(files(&tmp.path().join("whole")), files(&tmp.path().join("merged")));
    // A missing shard is refused.
    let e = merge(&tmp.path().join("bad"), &dirs[..2]).unwrap_err();
    assert!(format!("{e:#}").contains("exactly once"), "{e:#}");
    assert!(harness::error::is_input_error(&e));
}

#[test]
fn a_resumed_sweep_equals_an_uninterrupted_one() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = Sweep::load(&small_spec(tmp.path()), &SweepLimits::default()).unwrap();
    run_into(&sweep, &tmp.path().join("whole"), 2, Shard::ALL, 64);
    // Simulate a crash after two batches: run everything, then roll the output back to the
    // state of the second manifest by hand, with garbage after it.
    let out = tmp.path().join("cut");
    run_into(&sweep, &out, 2, Shard::ALL, 50);
    let episodes = std::fs::read(out.join("episodes.csv")).unwrap();
    let keep: usize = episodes.split_inclusive(|b| *b == b'\n').take(1 + 100).map(<[u8]>::len).sum();
    let mut partial = episodes[..keep].to_vec();
    partial.extend_from_slice(b"123,half a row that never finished");
    std::fs::write(out.join("episodes.csv.partial"), &partial).unwrap();
    std::fs::remove_file(out.join("episodes.csv")).unwrap();
    std::fs::remove_file(out.join("summary.md")).unwrap();
    let mut m = studies::sweep::Manifest::read(&out).unwrap().unwrap();
    m.done = 100;
    m.bytes = keep as u64;
    m.complete = false;
    std::fs::write(out.join("manifest.json"), serde_json::to_string_pretty(&m).unwrap() + "\n").unwrap();
    let opts = RunOptions {
        out: out.clone(),
        shard: Shard::ALL,
        threads: Some(1),
        resume: true,
        batch: 50,
        progress: false,
        monitor: None,
    };
    let outcome = run(&sweep, &opts).unwrap();
    assert_eq!(outcome.resumed_from, 100);
    assert_eq!(files(&tmp.path().join("whole")), files(&out));
}

fn load_err(dir: &Path, body: &str) -> String {
    let p = write_spec(dir, body);
    let e = Sweep::load(&p, &SweepLimits::default()).unwrap_err();
    assert!(harness::error::is_input_error(&e), "not an input error: {e:#}");
    let text = format!("{e:#}");
    assert!(text.contains("spec.json"), "the message names the file: {text}");
    text
}

#[test]
fn bad_sweep_files_get_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let s = root().join("bench-scenarios/ch8_1_one_obstacle.json");
    let file = format!(r#"[{{"file": "{}"}}]"#, s.display());
    let cases: Vec<(String, &str)> = vec![
        (String::new(), "empty"),
        ("{ not json".into(), "not valid JSON"),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["mouton"], "colour": 1}}"#), "unknown field `colour`"),
        (format!(r#"{{"scenarios": {file}, "planners": ["mouton"]}}"#), "missing field `name`"),
        (r#"{"name": "x", "scenarios": [], "planners": ["mouton"]}"#.into(), "names no scenario"),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": []}}"#), "names no planner"),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["rrt"]}}"#), "unknown planner \"rrt\""),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["wilschut"], "settings": {{"wilschut.alpah_v": 1}}}}"#), "unknown setting `alpah_v`"),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["wilschut"], "axes": [{{"key": "alpha_v", "values": [-1]}}]}}"#), "must be zero or positive"),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["mouton"], "axes": [{{"key": "scenario.gravity", "values": [1]}}]}}"#), "scenario parameter `scenario.gravity`: unknown variant `gravity`"),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["mouton"], "axes": [{{"key": "scenario.dt", "values": [0]}}]}}"#), "field `dt`: must be positive"),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["mouton"], "axes": [{{"key": "scenario.obstacle_radius", "values": [0.5, 2.2]}}]}}"#), "starts inside obstacles[0]"),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["mouton"], "axes": [{{"key": "k", "values": [1], "range": {{"from": 0, "to": 1, "step": 1}}}}]}}"#), "exactly one of"),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["mouton"], "axes": [{{"key": "k", "values": []}}]}}"#), "has no values"),
        (format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["mouton"], "axes": [{{"key": "mouton.ghosts", "range": {{"from": 1, "to": 0, "step": 1}}}}]}}"#), "from <= to"),
        (r#"{"name": "x", "scenarios": [{"file": "no/such/file.json"}], "planners": ["mouton"]}"#.into(), "cannot read"),
        (r#"{"name": "x", "scenarios": [{"glob": "nowhere/*.json"}], "planners": ["mouton"]}"#.into(), "matches no file"),
        (r#"{"name": "x", "scenarios": [{"random": {"count": 0, "seed": 1, "obstacles": [1, 2]}}], "planners": ["mouton"]}"#.into(), "count: must be at least 1"),
        (
            format!(r#"{{"name": "x", "scenarios": {file}, "planners": ["mouton"], "axes": [{{"key": "mouton.ghost_decay", "range": {{"from": 0.001, "to": 1000, "step": 0.000001}}}}]}}"#),
            "at most 1000000",
        ),
        (
            format!(
                r#"{{"name": "x", "scenarios": {file}, "planners": ["mouton"], "axes": [{{"key": "mouton.ghost_decay", "random": {{"count": 100000, "low": 0.01, "high": 1, "seed": 1}}}}, {{"key": "mouton.ghost_spacing", "random": {{"count": 100000, "low": 0.01, "high": 1, "seed": 2}}}}]}}"#
            ),
            "more than the limit of 20000000",
        ),
    ];
    for (body, expect) in cases {
        let text = load_err(d, &body);
        assert!(text.contains(expect), "expected {expect:?} in: {text}");
    }
}

#[test]
fn merging_the_wrong_shards_names_the_folder_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = Sweep::load(&small_spec(tmp.path()), &SweepLimits::default()).unwrap();
    let shard = |k: u64, name: &str| {
        let d = tmp.path().join(name);
        run_into(&sweep, &d, 1, Shard { index: k, count: 2 }, 64);
        d
    };
    let (one, two) = (shard(1, "one"), shard(2, "two"));
    let check = |dirs: &[PathBuf], expect: &[&str]| {
        let out = tmp.path().join("merged");
        let e = merge(&out, dirs).unwrap_err();
        let text = format!("{e:#}");
        for x in expect {
            assert!(text.contains(x), "{text:?} lacks {x:?}");
        }
        assert!(harness::error::is_input_error(&e), "{text}");
        assert!(!out.exists(), "no merged output after {text}");
    };
    // The same shard twice, and a missing one.
    check(&[one.clone(), one.clone()], &["one", "is shard 1/2 again", "holds it too"]);
    check(std::slice::from_ref(&one), &["shard 2/2 missing"]);
    // A shard of another sweep.
    let other_spec = tmp.path().join("other");
    std::fs::create_dir_all(&other_spec).unwrap();
    let text = std::fs::read_to_string(small_spec(tmp.path())).unwrap().replace("\"seed\": 5", "\"seed\": 6");
    let other = Sweep::load(&write_spec(&other_spec, &text), &SweepLimits::default()).unwrap();
    let foreign = tmp.path().join("foreign");
    run_into(&other, &foreign, 1, Shard { index: 2, count: 2 }, 64);
    check(
        &[one.clone(), foreign.clone()],
        &["foreign", "holds shard 2/2 of sweep `small`", "merge shards of one sweep"],
    );
    // A shard written by another version of the program.
    let manifest = two.join("manifest.json");
    let edited = std::fs::read_to_string(&manifest)
        .unwrap()
        .replace(&format!("\"version\": \"{}\"", studies::sweep::VERSION), "\"version\": \"0.0.1\"");
    std::fs::write(&manifest, edited).unwrap();
    check(&[one.clone(), two.clone()], &["two", "version 0.0.1", "run every shard with one version"]);
}

/// The value of a top-level field of a manifest.
fn manifest_field(out: &Path, key: &str) -> String {
    let m: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    m[key].to_string()
}

#[test]
fn a_file_listed_again_or_matched_twice_is_read_once_and_runs_each_time() {
    let dir = std::env::temp_dir().join(format!("sweep-listed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("s")).unwrap();
    let scenarios = root().join("bench-scenarios");
    // One file with settings of its own (its blueprint is its own), one without.
    std::fs::copy(scenarios.join("ch8_2_2_three_obstacles.json"), dir.join("s/a.json")).unwrap();
    std::fs::copy(scenarios.join("ch8_1_one_obstacle.json"), dir.join("s/b.json")).unwrap();
    let spec = |name: &str, listed: &str| {
        let p = dir.join(format!("{name}.json"));
        let body =
            format!(r#"{{"name": "listed", "scenarios": [{listed}], "planners": ["mouton", "wilschut/as-printed"]}}"#);
        std::fs::write(&p, body).unwrap();
        Sweep::load(&p, &SweepLimits::default()).unwrap()
    };
    let again = spec(
        "again",
        r#"{"file": "s/a.json"}, {"file": "s/../s/a.json"}, {"glob": "s/*.json"}, {"glob": "s/a*.json"}"#,
    );
    assert_eq!(again.cells(), 2 * 5);
    run_into(&again, &dir.join("out-again"), 2, Shard::ALL, 3);
    // The same listings, each a copy of its own under another name: read five times.
    for (k, from) in ["a", "a", "a", "b", "a"].iter().enumerate() {
        std::fs::copy(dir.join(format!("s/{from}.json")), dir.join(format!("c{k}.json"))).unwrap();
    }
    let copies = spec(
        "copies",
        r#"{"file": "c0.json"}, {"file": "c1.json"}, {"file": "c2.json"}, {"file": "c3.json"}, {"file": "c4.json"}"#,
    );
    run_into(&copies, &dir.join("out-copies"), 1, Shard::ALL, 4);
    let rows = |out: &str| std::fs::read_to_string(dir.join(out).join("episodes.csv")).unwrap();
    assert_eq!(rows("out-again"), rows("out-copies"));
    let names: Vec<String> =
        rows("out-again").lines().skip(1).map(|l| l.split(',').nth(1).unwrap().to_string()).collect();
    let expected = [
        "ch8_2_2_three_obstacles",
        "ch8_2_2_three_obstacles",
        "ch8_2_2_three_obstacles",
        "ch8_1_one_obstacle",
        "ch8_2_2_three_obstacles",
    ];
    assert_eq!(names.iter().step_by(2).map(String::as_str).collect::<Vec<_>>(), expected);
    // The digest is over the files' bytes, wherever they are: the copies' sweep has the same
    // one; a file laid out anew, or with a value changed, does not.
    let digest = manifest_field(&dir.join("out-again"), "digest");
    assert_eq!(manifest_field(&dir.join("out-copies"), "digest"), digest);
    let text = std::fs::read_to_string(dir.join("c0.json")).unwrap();
    let listed =
        r#"{"file": "c0.json"}, {"file": "c1.json"}, {"file": "c2.json"}, {"file": "c3.json"}, {"file": "c4.json"}"#;
    for (k, changed) in
        [text.replace("\"max_steps\": 1000", "\"max_steps\": 999"), text.replace("  ", "\t")].iter().enumerate()
    {
        assert_ne!(changed, &text);
        std::fs::write(dir.join("c0.json"), changed).unwrap();
        let out = dir.join(format!("out-changed-{k}"));
        run_into(&spec("copies", listed), &out, 1, Shard::ALL, 4);
        assert_ne!(manifest_field(&out, "digest"), digest, "change {k}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
