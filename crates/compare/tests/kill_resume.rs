//! A sweep killed with SIGKILL part way and resumed gives the same bytes as one that was
//! never interrupted.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    ["episodes.csv", "summary.md", "summary.csv", "manifest.json"]
        .iter()
        .map(|f| {
            ((*f).to_string(), std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(f).display())))
        })
        .collect()
}

#[test]
fn a_killed_sweep_resumes_to_the_same_bytes() {
    let exe = env!("CARGO_BIN_EXE_compare");
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("spec.json");
    std::fs::write(
        &spec,
        r#"{"name": "kill", "scenarios": [{"random": {"count": 2500, "seed": 9, "obstacles": [3, 10], "moving_fraction": 0.3}}],
            "planners": ["mouton", "wilschut/as-printed", "wilschut/corrected"]}"#,
    )
    .unwrap();
    let whole = tmp.path().join("whole");
    let status = Command::new(exe)
        .args(["sweep", spec.to_str().unwrap(), "--out", whole.to_str().unwrap(), "--quiet"])
        .status()
        .unwrap();
    assert!(status.success());

    // One thread and small batches, so that the kill lands part way; kill once a few batches
    // are on disk.
    let cut = tmp.path().join("cut");
    let mut child = Command::new(exe)
        .args([
            "sweep",
            spec.to_str().unwrap(),
            "--out",
            cut.to_str().unwrap(),
            "--quiet",
            "--threads",
            "1",
            "--batch",
            "40",
        ])
        .spawn()
        .unwrap();
    let start = Instant::now();
    let done_at_kill = loop {
        let done = studies::sweep::Manifest::read(&cut).ok().flatten().map_or(0, |m| m.done);
        if done >= 200 {
            child.kill().unwrap(); // SIGKILL
            child.wait().unwrap();
            break done;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the sweep finished ({status}) before it could be killed; make it longer");
        }
        assert!(start.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(2));
    };
    let manifest = studies::sweep::Manifest::read(&cut).unwrap().unwrap();
    assert!(!manifest.complete, "killed at {done_at_kill} of {}", manifest.cells);
    assert!(cut.join("episodes.csv.partial").exists());
    assert!(!cut.join("episodes.csv").exists(), "no final file before the sweep is complete");

    let out = Command::new(exe)
        .args(["sweep", spec.to_str().unwrap(), "--out", cut.to_str().unwrap(), "--resume"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("resumed after"), "{stderr}");
    assert_eq!(files(&whole), files(&cut));
    assert!(!cut.join("episodes.csv.partial").exists());
}
