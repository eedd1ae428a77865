//! `cargo xtask sweeps`: the sweep presets into `results/sweeps/`.

use std::path::PathBuf;

use anyhow::Context;

use crate::*;

/// Runs every sweep preset of `bench-scenarios/sweeps` into `results/sweeps/<preset>`.
pub(crate) fn sweeps() -> anyhow::Result<()> {
    let dir = root().join("bench-scenarios/sweeps");
    let mut presets: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    presets.sort();
    for p in presets {
        let name = p.file_stem().expect("a file name").to_string_lossy().to_string();
        let out = format!("results/sweeps/{name}");
        let spec = p.to_string_lossy().to_string();
        compare(&["sweep", &spec, "--out", &out, "--quiet"])?;
        match name.as_str() {
            "random_fields" => splice("random-fields", &random_fields_table(&out, false)?)?,
            "random_fields_safe" => splice("random-fields-safe", &random_fields_table(&out, true)?)?,
            _ => {}
        }
    }
    Ok(())
}
