//! Reading inputs with errors that name the file, and writing outputs atomically.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;
use world::{Limits, Scenario};

use crate::error::input_in;

/// Reads a text file; a missing or unreadable file is bad input.
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    fs::read_to_string(path).map_err(|e| input_in(path, format!("cannot read: {e}")))
}

/// Reads and validates a scenario in either format.
pub fn read_scenario(path: &Path, limits: &Limits) -> anyhow::Result<Scenario> {
    let text = read_text(path)?;
    Scenario::from_json_with(&text, limits).map_err(|e| input_in(path, e))
}

/// Writes `bytes` to `path` so that a reader sees either the old file or the whole new one:
/// a temporary file in the same folder, flushed to disk, then renamed over the target.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().with_context(|| format!("{}: not a file name", path.display()))?;
    let tmp = dir.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("{}: cannot write", path.display()));
    }
    Ok(())
}

/// Creates `dir` (and parents) and checks that files can be created in it, before any work
/// is done, so that an unwritable output folder fails fast with no partial output.
pub fn prepare_output_dir(dir: &Path) -> anyhow::Result<()> {
    fs::create_dir_all(dir).map_err(|e| input_in(dir, format!("cannot create the output folder: {e}")))?;
    let probe = dir.join(format!(".write-test-{}", std::process::id()));
    match fs::File::create(&probe) {
        Ok(_) => {
            let _ = fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(input_in(dir, format!("the output folder is not writable: {e}"))),
    }
}

/// Checks that a file can be written at `path` (its folder exists and takes new files),
/// without creating it.
pub fn check_output_file(path: &Path) -> anyhow::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(input_in(path, format!("cannot write here: {} is not a folder", dir.display())));
    }
    if path.is_dir() {
        return Err(input_in(path, "is a folder, not a file"));
    }
    let probe = dir.join(format!(".write-test-{}", std::process::id()));
    match fs::File::create(&probe) {
        Ok(_) => {
            let _ = fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(input_in(path, format!("cannot write in {}: {e}", dir.display()))),
    }
}

/// Expands a glob pattern into sorted paths; a pattern that matches nothing is bad input.
pub fn expand_glob(base: &Path, pattern: &str) -> anyhow::Result<Vec<PathBuf>> {
    let full = if Path::new(pattern).is_absolute() { PathBuf::from(pattern) } else { base.join(pattern) };
    let text = full.to_string_lossy().to_string();
    let paths = glob::glob(&text).map_err(|e| crate::error::input(format!("bad glob pattern {pattern:?}: {e}")))?;
    let mut out: Vec<PathBuf> = paths.filter_map(Result::ok).filter(|p| p.is_file()).collect();
    out.sort();
    if out.is_empty() {
        return Err(crate::error::input(format!("the pattern {pattern:?} matches no file")));
    }
    Ok(out)
}
