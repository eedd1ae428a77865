//! Named planner settings: what `--set key=value` and a scenario's `settings` block carry.
//!
//! Each planner's config struct implements [`Configurable`], so one mechanism serves the
//! command line, scenario files and sweep axes, and an unknown key is an error that names it.

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};

/// One setting's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SettingValue {
    Bool(bool),
    Number(f64),
    Text(String),
}

impl SettingValue {
    /// Reads `true`/`false`, a number, or else keeps the text.
    #[must_use]
    pub fn parse(text: &str) -> SettingValue {
        let t = text.trim();
        match t {
            "true" | "on" | "yes" => SettingValue::Bool(true),
            "false" | "off" | "no" => SettingValue::Bool(false),
            _ => match t.parse::<f64>() {
                Ok(x) => SettingValue::Number(x),
                Err(_) => SettingValue::Text(t.to_string()),
            },
        }
    }

    /// The value as a finite number, or an error naming `key`.
    pub fn number(&self, key: &str) -> Result<f64, SettingError> {
        match self {
            SettingValue::Number(x) if x.is_finite() => Ok(*x),
            SettingValue::Number(x) => Err(SettingError::invalid(key, format!("must be finite, got {x}"))),
            other => Err(SettingError::invalid(key, format!("expected a number, got {other}"))),
        }
    }

    /// The value as a number that must be positive.
    pub fn positive(&self, key: &str) -> Result<f64, SettingError> {
        let x = self.number(key)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(SettingError::invalid(key, format!("must be positive, got {x}")))
        }
    }

    /// The value as a number that must be zero or positive.
    pub fn non_negative(&self, key: &str) -> Result<f64, SettingError> {
        let x = self.number(key)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(SettingError::invalid(key, format!("must be zero or positive, got {x}")))
        }
    }

    /// The value as a boolean (`true`/`false`, or the numbers 1/0).
    pub fn boolean(&self, key: &str) -> Result<bool, SettingError> {
        match self {
            SettingValue::Bool(b) => Ok(*b),
            SettingValue::Number(x) if *x == 1.0 => Ok(true),
            SettingValue::Number(x) if *x == 0.0 => Ok(false),
            other => Err(SettingError::invalid(key, format!("expected true or false, got {other}"))),
        }
    }

    /// The value as text.
    pub fn text(&self, key: &str) -> Result<&str, SettingError> {
        match self {
            SettingValue::Text(s) => Ok(s),
            other => Err(SettingError::invalid(key, format!("expected a name, got {other}"))),
        }
    }
}

impl fmt::Display for SettingValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SettingValue::Bool(b) => write!(f, "{b}"),
            SettingValue::Number(x) => write!(f, "{x}"),
            SettingValue::Text(s) => write!(f, "{s:?}"),
        }
    }
}

/// Settings by key, in a stable order.
pub type Settings = BTreeMap<String, SettingValue>;

/// A setting that could not be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingError {
    #[error("unknown setting `{key}` (known: {known})")]
    Unknown { key: String, known: String },
    #[error("setting `{key}`: {problem}")]
    Invalid { key: String, problem: String },
}

impl SettingError {
    pub fn invalid(key: &str, problem: impl Into<String>) -> Self {
        SettingError::Invalid { key: key.to_string(), problem: problem.into() }
    }

    pub fn unknown(key: &str, known: &[&str]) -> Self {
        SettingError::Unknown { key: key.to_string(), known: known.join(", ") }
    }
}

/// A config struct whose fields can be set by name.
pub trait Configurable {
    /// Every key [`Configurable::set`] accepts.
    fn keys(&self) -> &'static [&'static str];

    /// Sets one field; an unknown key or a bad value is an error naming the key.
    fn set(&mut self, key: &str, value: &SettingValue) -> Result<(), SettingError>;

    /// Applies every setting in order, stopping at the first error.
    fn apply(&mut self, settings: &Settings) -> Result<(), SettingError> {
        for (k, v) in settings {
            self.set(k, v)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_reads_booleans_numbers_and_names() {
        assert_eq!(SettingValue::parse("true"), SettingValue::Bool(true));
        assert_eq!(SettingValue::parse(" off "), SettingValue::Bool(false));
        assert_eq!(SettingValue::parse("2.5e-1"), SettingValue::Number(0.25));
        assert_eq!(SettingValue::parse("corrected"), SettingValue::Text("corrected".into()));
    }

    #[test]
    fn typed_reads_name_the_key() {
        let e = SettingValue::parse("-1").positive("alpha_p").unwrap_err();
        assert_eq!(e.to_string(), "setting `alpha_p`: must be positive, got -1");
        let e = SettingValue::parse("maybe").boolean("hessian").unwrap_err();
        assert!(e.to_string().contains("`hessian`"));
        assert!(SettingValue::Number(f64::NAN).number("eta").is_err());
    }
}
