//! Checks shared by the planners' typed configurations: each names the field it rejects by
//! its dotted path (`escape.gain`), so that a bad value in a file, on the command line or on a
//! sweep axis reads the same everywhere.

use crate::math::Real;

/// A configuration value out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("field `{field}`: {problem}")]
pub struct ConfigError {
    /// The dotted path of the field, `adaptive.rate`.
    pub field: String,
    pub problem: String,
}

impl ConfigError {
    pub fn new(field: impl Into<String>, problem: impl Into<String>) -> Self {
        ConfigError { field: field.into(), problem: problem.into() }
    }

    /// The same error one level down: `rate` inside `adaptive` becomes `adaptive.rate`.
    #[must_use]
    pub fn within(mut self, parent: &str) -> Self {
        self.field = format!("{parent}.{}", self.field);
        self
    }
}

/// A finite number.
pub fn finite(field: &str, x: Real) -> Result<(), ConfigError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, format!("must be finite, got {x}")))
    }
}

/// A finite number above zero.
pub fn positive(field: &str, x: Real) -> Result<(), ConfigError> {
    finite(field, x)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, format!("must be positive, got {x}")))
    }
}

/// A finite number, zero or above.
pub fn non_negative(field: &str, x: Real) -> Result<(), ConfigError> {
    finite(field, x)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, format!("must be zero or positive, got {x}")))
    }
}

/// A finite number in `[low, high)`.
pub fn below(field: &str, x: Real, low: Real, high: Real) -> Result<(), ConfigError> {
    finite(field, x)?;
    if (low..high).contains(&x) {
        Ok(())
    } else {
        Err(ConfigError::new(field, format!("must lie in [{low}, {high}), got {x}")))
    }
}

/// A finite number in `[low, high]`.
pub fn within(field: &str, x: Real, low: Real, high: Real) -> Result<(), ConfigError> {
    finite(field, x)?;
    if (low..=high).contains(&x) {
        Ok(())
    } else {
        Err(ConfigError::new(field, format!("must lie in [{low}, {high}], got {x}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_field_and_the_value() {
        assert_eq!(positive("alpha_p", -1.0).unwrap_err().to_string(), "field `alpha_p`: must be positive, got -1");
        assert!(non_negative("eta", Real::NAN).unwrap_err().to_string().contains("finite"));
        assert_eq!(
            below("factor", 1.0, 0.0, 1.0).unwrap_err().within("decay").to_string(),
            "field `decay.factor`: must lie in [0, 1), got 1"
        );
        assert!(within("x", 1.0, 0.0, 1.0).is_ok());
    }
}

/// Serde support for an option that is off, on with its defaults, or on with settings: `null`
/// or `false` is `None`, `true` is `Some(T::default())`, an object is `Some(T)` with the
/// object's fields over the defaults. Errors inside the object keep their path.
pub mod toggle {
    use std::fmt;
    use std::marker::PhantomData;

    use serde::de::{self, MapAccess, Visitor};
    use serde::{Deserialize, Deserializer};

    /// Reads the option (use with `#[serde(deserialize_with = "toggle::deserialize")]`).
    pub fn deserialize<'de, D, T>(deserializer: D) -> Result<Option<T>, D::Error>
    where
        D: Deserializer<'de>,
        T: Deserialize<'de> + Default,
    {
        deserializer.deserialize_any(ToggleVisitor(PhantomData))
    }

    struct ToggleVisitor<T>(PhantomData<T>);

    impl<'de, T: Deserialize<'de> + Default> Visitor<'de> for ToggleVisitor<T> {
        type Value = Option<T>;

        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("true, false, null or an object of settings")
        }

        fn visit_bool<E: de::Error>(self, on: bool) -> Result<Self::Value, E> {
            Ok(on.then(T::default))
        }

        fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }

        fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }

        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
            T::deserialize(de::value::MapAccessDeserializer::new(map)).map(Some)
        }
    }
}

/// What a harness needs of a planner's typed configuration: how to check it and build the
/// planner. Each planner crate implements it for its own configuration, so that registering
/// the planner (in the harness's registry) is one line.
pub trait PlannerConfig:
    serde::Serialize + serde::de::DeserializeOwned + Default + Clone + std::fmt::Debug + Send + Sync + 'static
{
    /// The profiles a label may name (`wilschut/as-printed`); the first is the default.
    /// Empty: none.
    const PROFILES: &'static [&'static str] = &[];

    /// The profile a label's text names, with any alias the planner accepts (`printed` for
    /// `as-printed`); `None` if it names none of [`PlannerConfig::PROFILES`].
    #[must_use]
    fn profile_named(text: &str) -> Option<&'static str> {
        Self::PROFILES.iter().copied().find(|p| *p == text)
    }

    /// Checks every constant; the error names the field.
    fn validate(&self) -> Result<(), ConfigError>;

    /// A planner with this configuration.
    fn build(&self) -> Box<dyn crate::Planner + Send>;

    /// The profile this configuration runs (`-` for a planner without profiles).
    fn profile(&self) -> &'static str {
        "-"
    }

    /// The completion test the planner was written for.
    fn completion(&self) -> crate::CompletionRule {
        crate::CompletionRule::AfterStep
    }
}

/// What a harness needs of a wrapper's typed configuration: a wrapper (global guidance, the
/// safety filter) takes any planner and is a planner itself.
pub trait WrapperConfig:
    serde::Serialize + serde::de::DeserializeOwned + Default + Clone + std::fmt::Debug + Send + Sync + 'static
{
    /// Checks every constant; the error names the field.
    fn validate(&self) -> Result<(), ConfigError>;

    /// `inner` wrapped.
    fn wrap(&self, inner: Box<dyn crate::Planner + Send>) -> Box<dyn crate::Planner + Send>;
}
