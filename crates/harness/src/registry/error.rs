//! A setting that does not fit a configuration, named by its dotted path.

use serde::de::DeserializeOwned;
use serde_json::Value;

use super::read::ReadError;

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
    /// key, or empty for the planner's own). An unknown field is an unknown setting, named by
    /// its whole path, with the settings known there.
    pub(super) fn read<C: DeserializeOwned>(config: Value, key: &str) -> Result<C, SettingsError> {
        super::read::read(config).map_err(|(path, e)| {
            let path = match (path.is_empty(), key.is_empty()) {
                (true, _) => key.to_string(),
                (false, true) => path,
                (false, false) => format!("{key}.{path}"),
            };
            match e {
                ReadError::UnknownField { name, expected } => {
                    // serde_path_to_error's path ends with the unknown field's name.
                    let field = if path.is_empty() {
                        name
                    } else if path == name || path.ends_with(&format!(".{name}")) {
                        path
                    } else {
                        format!("{path}.{name}")
                    };
                    let known = if expected.is_empty() { "none".to_string() } else { expected.join(", ") };
                    let message = format!("unknown setting `{field}` (known: {known})");
                    SettingsError { field, message }
                }
                ReadError::Other(problem) if path.is_empty() => {
                    SettingsError { field: String::new(), message: problem }
                }
                ReadError::Other(problem) => SettingsError::invalid(path, &problem),
            }
        })
    }
}
