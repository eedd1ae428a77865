//! A setting that does not fit a configuration, named by its dotted path.

use serde::de::DeserializeOwned;
use serde_json::Value;

/// A setting that does not fit the planner's configuration, by its dotted path.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct SettingsError {
    /// The dotted path of the setting.
    pub field: String,
    /// The whole message, naming the setting.
    pub message: String,
}

impl SettingsError {
    pub(super) fn invalid(field: String, problem: &str) -> Self {
        SettingsError { message: format!("setting `{field}`: {problem}"), field }
    }

    /// `config` read as a `C`; an error names its path, under `key` (a wrapper's settings
    /// key, or empty for the planner's own).
    pub(super) fn read<C: DeserializeOwned>(config: Value, key: &str) -> Result<C, SettingsError> {
        serde_path_to_error::deserialize(config).map_err(|e| {
            let path = e.path().to_string();
            let path = match (path == ".", key.is_empty()) {
                (true, _) => key.to_string(),
                (false, true) => path,
                (false, false) => format!("{key}.{path}"),
            };
            SettingsError::from_serde(&path, &e.into_inner().to_string())
        })
    }

    /// From serde's message at `path`: an unknown field becomes an unknown setting, named by
    /// its whole path, with the settings known there.
    fn from_serde(path: &str, problem: &str) -> Self {
        // serde_path_to_error's path already ends with an unknown field's name.
        let join = |name: &str| {
            if path.is_empty() {
                name.to_string()
            } else if path == name || path.ends_with(&format!(".{name}")) {
                path.to_string()
            } else {
                format!("{path}.{name}")
            }
        };
        if let Some(rest) = problem.strip_prefix("unknown field `") {
            let (name, known) = rest.split_once('`').unwrap_or((rest, ""));
            let known = known.trim_start_matches(", expected one of ").trim_start_matches(", expected ");
            let field = join(name);
            let message = format!("unknown setting `{field}` (known: {})", known.replace('`', ""));
            return SettingsError { field, message };
        }
        if path.is_empty() {
            return SettingsError { field: String::new(), message: problem.to_string() };
        }
        SettingsError::invalid(path.to_string(), problem)
    }
}
