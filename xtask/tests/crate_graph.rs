//! The crate graph is the one ARCHITECTURE.md draws, and it has no cycles.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

type Graph = BTreeMap<String, BTreeSet<String>>;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace")
}

/// The workspace's crates and their dependencies on each other: normal ones, and all
/// (dev-dependencies and build-dependencies too).
fn metadata() -> (Graph, Graph) {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps", "--offline"])
        .current_dir(root())
        .output()
        .expect("cargo metadata runs");
    assert!(out.status.success(), "cargo metadata: {}", String::from_utf8_lossy(&out.stderr));
    let m: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let packages = m["packages"].as_array().unwrap();
    let names: BTreeSet<String> = packages.iter().map(|p| p["name"].as_str().unwrap().to_string()).collect();
    let (mut normal, mut all) = (Graph::new(), Graph::new());
    for p in packages {
        let name = p["name"].as_str().unwrap().to_string();
        normal.entry(name.clone()).or_default();
        all.entry(name.clone()).or_default();
        for d in p["dependencies"].as_array().unwrap() {
            let dep = d["name"].as_str().unwrap().to_string();
            if !names.contains(&dep) {
                continue;
            }
            if d["kind"].is_null() {
                normal.get_mut(&name).unwrap().insert(dep.clone());
            }
            all.get_mut(&name).unwrap().insert(dep);
        }
    }
    (normal, all)
}

/// The graph between the markers of ARCHITECTURE.md.
fn documented() -> Graph {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let (_, rest) = text.split_once("<!-- crate-graph:begin -->").expect("a crate-graph block");
    let (block, _) = rest.split_once("<!-- crate-graph:end -->").expect("its end");
    let mut g = Graph::new();
    for line in block.lines().filter(|l| l.contains("->")) {
        let (from, to) = line.split_once("->").unwrap();
        let deps = to.split(',').map(str::trim).filter(|d| !d.is_empty()).map(String::from).collect();
        g.insert(from.trim().to_string(), deps);
    }
    g
}

fn cycle(g: &Graph) -> Option<Vec<String>> {
    fn visit(g: &Graph, n: &str, path: &mut Vec<String>, done: &mut BTreeSet<String>) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == n) {
            return Some(path[i..].to_vec());
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for d in g.get(n).into_iter().flatten() {
            if let Some(c) = visit(g, d, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    g.keys().find_map(|n| visit(g, n, &mut Vec::new(), &mut done))
}

#[test]
fn the_crate_graph_is_the_documented_one_and_has_no_cycles() {
    let (normal, all) = metadata();
    assert_eq!(normal, documented(), "ARCHITECTURE.md's crate graph is not cargo's");
    assert_eq!(cycle(&all), None, "a cycle among the crates (dev-dependencies included)");
    // The pure crates depend on nothing that does I/O or runs the studies.
    for pure in [
        "perception",
        "world",
        "ghosts",
        "newton-mouton",
        "apf-wilschut",
        "dwa",
        "mppi",
        "orca",
        "khatib",
        "spacetime",
        "guidance",
    ] {
        let deps = &normal[pure];
        assert!(
            deps.iter().all(|d| ["perception", "world", "ghosts"].contains(&d.as_str())),
            "{pure} depends on {deps:?}"
        );
    }
}

#[test]
fn a_cycle_is_found() {
    let mut g = Graph::new();
    g.insert("a".into(), ["b".to_string()].into());
    g.insert("b".into(), ["c".to_string()].into());
    g.insert("c".into(), ["a".to_string()].into());
    assert_eq!(cycle(&g).map(|c| c.len()), Some(3));
    g.get_mut("c").unwrap().clear();
    assert_eq!(cycle(&g), None);
}
