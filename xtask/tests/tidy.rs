//! Tidy checks over the source, as rust-analyzer's `tidy.rs`: rules that hold the house
//! together and that no compiler checks.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            if p.file_name().is_some_and(|n| n == "target") {
                continue;
            }
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The crates that must stay pure: no files, no clock, no threads, no command line.
const PURE: &[&str] = &[
    "perception",
    "world",
    "ghosts",
    "newton-mouton",
    "apf-wilschut",
    "khatib",
    "dwa",
    "mppi",
    "orca",
    "guidance",
    "safety",
    "spacetime",
];

/// What a pure crate's library code may not name.
const IMPURE: &[&str] = &[
    "std::fs",
    "std::time",
    "Instant::now",
    "SystemTime",
    "std::thread",
    "thread::spawn",
    "env::args",
    "std::env",
    "std::net",
    "std::process",
    "rayon",
];

#[test]
fn the_pure_crates_do_no_io_read_no_clock_and_start_no_thread() {
    let mut found = Vec::new();
    for c in PURE {
        let mut files = Vec::new();
        rust_files(&root().join("crates").join(c).join("src"), &mut files);
        assert!(!files.is_empty(), "crates/{c}/src has no Rust file");
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for word in IMPURE {
                    if code.contains(word) {
                        found.push(format!("{}:{}: {word}", f.display(), n + 1));
                    }
                }
            }
        }
    }
    assert!(found.is_empty(), "a pure crate reaches outside itself:\n{}", found.join("\n"));
}

#[test]
fn every_allow_states_its_reason() {
    let mut files = Vec::new();
    for dir in ["crates", "xtask", "fuzz"] {
        rust_files(&root().join(dir), &mut files);
    }
    let mut bare = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (n, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            if !(t.starts_with("#[allow(") || t.starts_with("#![allow(")) {
                continue;
            }
            // The reason: `reason = "..."` in the attribute, or a comment on its line or on
            // the line above it.
            let above = n.checked_sub(1).map_or("", |i| lines[i].trim_start());
            if !(line.contains("reason =") || line.contains("//") || above.starts_with("//")) {
                bare.push(format!("{}:{}: {}", f.display(), n + 1, t));
            }
        }
    }
    assert!(bare.is_empty(), "an allow without its reason:\n{}", bare.join("\n"));
}

/// The toolchain the workspace promises is one that builds it: `rust-version` in
/// `Cargo.toml` is at most the toolchain the tests run on, and that promise is what CI
/// checks (`cargo xtask ci` builds with the machine's toolchain and nothing older is to be
/// had here, so the promise is the toolchain CI has).
#[test]
fn the_promised_toolchain_is_the_one_that_builds_the_workspace() {
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let promised = manifest
        .lines()
        .find_map(|l| l.strip_prefix("rust-version = \""))
        .and_then(|l| l.strip_suffix('"'))
        .expect("the workspace states its rust-version");
    let out = std::process::Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
        .arg("--version")
        .output()
        .expect("rustc runs");
    let version = String::from_utf8(out.stdout).unwrap();
    let running = version.split_whitespace().nth(1).expect("rustc prints its version");
    let parse = |v: &str| -> (u32, u32) {
        let mut p = v.split('.').map(|x| x.parse::<u32>().unwrap_or(0));
        (p.next().unwrap_or(0), p.next().unwrap_or(0))
    };
    assert!(
        parse(promised) <= parse(running),
        "Cargo.toml promises Rust {promised}, but the tests run on {running}: nothing checks the promise"
    );
}
