//! Reading inputs with errors that name the file, and writing outputs atomically; an output
//! folder keeps only what the last complete run of each command wrote there
//! ([`settle_outputs`]).

use std::collections::BTreeSet;
use std::fs;
use std::io::Write;
use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;

use anyhow::Context;
use world::{Limits, Scenario};

use crate::error::input_in;

/// Reads a text file; a missing or unreadable file is bad input.
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    fs::read_to_string(path).map_err(|e| input_in(path, format!("cannot read: {e}")))
}

/// Reads and validates a scenario in either format.
pub fn read_scenario(path: &Path, limits: &Limits) -> anyhow::Result<Scenario> {
    let scenario = read_scenario_unchecked(path, limits)?;
    crate::registry::check_scenario_settings(&scenario, &path.display().to_string())?;
    Ok(scenario)
}

/// A scenario from the text of the file at `path` (named in errors), checked as
/// [`read_scenario`] checks it: for a caller that keeps the text too.
pub fn scenario_from_text(text: &str, path: &Path, limits: &Limits) -> anyhow::Result<Scenario> {
    let scenario = Scenario::from_json_with(text, limits).map_err(|e| input_in(path, e))?;
    crate::registry::check_scenario_settings(&scenario, &path.display().to_string())?;
    Ok(scenario)
}

/// [`read_scenario`] without the check that its `settings` name registered planners, for a
/// caller that reports that check apart (Python raises a `SettingsError` for it).
pub fn read_scenario_unchecked(path: &Path, limits: &Limits) -> anyhow::Result<Scenario> {
    let text = read_text(path)?;
    Scenario::from_json_with(&text, limits).map_err(|e| input_in(path, e))
}

/// Writes `bytes` to `path` so that a reader sees either the old file or the whole new one:
/// a temporary file in the same folder, flushed to disk, then renamed over the target.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    write_unrecorded(path, bytes)?;
    record_written(path);
    Ok(())
}

/// Every file this process has written through [`write_atomic`] and not yet settled.
static WRITTEN: Mutex<BTreeSet<PathBuf>> = Mutex::new(BTreeSet::new());

fn record_written(path: &Path) {
    WRITTEN.lock().unwrap_or_else(std::sync::PoisonError::into_inner).insert(path.to_path_buf());
}

/// The ledger of what `command` last wrote into a folder.
fn ledger_name(command: &str) -> String {
    format!(".written-by-{command}")
}

/// Ends a complete run of `command` into `dir`: the files its previous run there wrote (its
/// ledger, `.written-by-COMMAND`) and this one did not are removed, unless another command's
/// ledger in `dir` names them; then the ledger lists what this run wrote under `dir`. So a
/// folder holds no figure or table of an entrant or a condition a later run dropped, and two
/// commands that share a folder (`compare dynabarn` and `compare dynabarn --hindsight`)
/// keep each other's files. Only files named in a ledger, inside `dir`, are ever removed;
/// an interrupted run never reaches this, and loses nothing. Returns the files removed.
pub fn settle_outputs(dir: &Path, command: &str) -> anyhow::Result<Vec<PathBuf>> {
    // What this run wrote under `dir`, relative to it, taken out of the process's list.
    let mut mine = BTreeSet::new();
    WRITTEN.lock().unwrap_or_else(std::sync::PoisonError::into_inner).retain(|p| match p.strip_prefix(dir) {
        Ok(relative) => {
            mine.insert(relative.to_path_buf());
            false
        }
        Err(_) => true,
    });
    let others = other_ledgers(dir, command);
    let mut removed = Vec::new();
    for old in read_ledger(&dir.join(ledger_name(command))) {
        if mine.contains(&old) || others.contains(&old) {
            continue;
        }
        let path = dir.join(&old);
        match fs::remove_file(&path) {
            Ok(()) => removed.push(path),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e).with_context(|| format!("{}: cannot remove a stale output", path.display())),
        }
    }
    let text: String = mine.iter().map(|p| format!("{}\n", p.display())).collect();
    write_unrecorded(&dir.join(ledger_name(command)), text.as_bytes())?;
    Ok(removed)
}

/// The files a ledger names: relative paths inside its folder only (a line that would reach
/// outside, or is not valid, is ignored).
fn read_ledger(path: &Path) -> Vec<PathBuf> {
    let Ok(text) = fs::read_to_string(path) else { return Vec::new() };
    text.lines()
        .map(PathBuf::from)
        .filter(|p| !p.as_os_str().is_empty() && p.components().all(|c| matches!(c, Component::Normal(_))))
        .collect()
}

/// What the other commands' ledgers in `dir` name.
fn other_ledgers(dir: &Path, command: &str) -> BTreeSet<PathBuf> {
    let mine = ledger_name(command);
    let Ok(entries) = fs::read_dir(dir) else { return BTreeSet::new() };
    entries
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".written-by-") && *n != mine)
        .flat_map(|n| read_ledger(&dir.join(n)))
        .collect()
}

/// [`write_atomic`] without noting the file as this run's output.
fn write_unrecorded(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("harness-io-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("figures")).unwrap();
        dir
    }

    #[test]
    fn a_folder_keeps_only_what_each_command_last_wrote() {
        let dir = scratch("settle");
        let put = |name: &str| write_atomic(&dir.join(name), name.as_bytes()).unwrap();
        // A full run, and a file of the user's own.
        put("overall.md");
        put("figures/a.svg");
        put("figures/b.svg");
        fs::write(dir.join("notes.txt"), "mine").unwrap();
        assert!(settle_outputs(&dir, "bench").unwrap().is_empty());
        // Another command into the same folder.
        put("hindsight.md");
        put("figures/b.svg");
        settle_outputs(&dir, "hindsight").unwrap();
        // A narrower run of the first: entrant a's figure goes, b's stays (the other
        // command wrote it), and so do the other command's table and the user's file.
        put("overall.md");
        let removed = settle_outputs(&dir, "bench").unwrap();
        assert_eq!(removed, vec![dir.join("figures/a.svg")]);
        for kept in ["overall.md", "figures/b.svg", "hindsight.md", "notes.txt"] {
            assert!(dir.join(kept).is_file(), "{kept}");
        }
        assert_eq!(fs::read_to_string(dir.join(".written-by-bench")).unwrap(), "overall.md\n");
        // A ledger naming a file outside its folder is not followed.
        let outside = dir.with_extension("outside");
        fs::write(&outside, "x").unwrap();
        let name = outside.file_name().unwrap().to_string_lossy().into_owned();
        fs::write(dir.join(".written-by-evil"), format!("../{name}\n{}\n", outside.display())).unwrap();
        assert!(settle_outputs(&dir, "evil").unwrap().is_empty());
        assert!(outside.is_file());
        let _ = fs::remove_file(&outside);
        let _ = fs::remove_dir_all(&dir);
    }
}
