//! A configuration read from its JSON with errors kept as structure: an unknown field is
//! `unknown_field(name, expected)` as serde's derive reports it, not a message to be parsed
//! back. The JSON is deserialized through [`ValueDeserializer`], serde_json's `Value` walked
//! with an error type of our own, and serde_path_to_error gives the path.

use std::fmt;

use serde::de::value::{MapDeserializer, SeqDeserializer};
use serde::de::{self, DeserializeOwned, IntoDeserializer, Visitor};
use serde_json::Value;

/// Why a configuration could not be read, as serde's derive said it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum ReadError {
    /// A field the configuration does not have, and the ones it has.
    UnknownField { name: String, expected: &'static [&'static str] },
    /// Anything else, in serde's words (a wrong type, an unknown variant, a missing field).
    Other(String),
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReadError::UnknownField { name, expected } => {
                write!(f, "unknown field `{name}`, expected one of {}", expected.join(", "))
            }
            ReadError::Other(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for ReadError {}

impl de::Error for ReadError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        ReadError::Other(msg.to_string())
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        ReadError::UnknownField { name: field.to_string(), expected }
    }
}

/// `config` read as a `C`, with the dotted path of whatever does not fit.
pub(super) fn read<C: DeserializeOwned>(config: Value) -> Result<C, (String, ReadError)> {
    serde_path_to_error::deserialize(ValueDeserializer(config)).map_err(|e| {
        let path = e.path().to_string();
        (if path == "." { String::new() } else { path }, e.into_inner())
    })
}

/// A JSON value as a deserializer whose errors are [`ReadError`]s. It visits what
/// serde_json's own `Value` deserializer visits, so that a configuration reads the same.
struct ValueDeserializer(Value);

impl<'de> IntoDeserializer<'de, ReadError> for ValueDeserializer {
    type Deserializer = Self;
    fn into_deserializer(self) -> Self {
        self
    }
}

impl<'de> de::Deserializer<'de> for ValueDeserializer {
    type Error = ReadError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ReadError> {
        match self.0 {
            Value::Null => visitor.visit_unit(),
            Value::Bool(b) => visitor.visit_bool(b),
            Value::Number(n) => {
                if let Some(u) = n.as_u64() {
                    visitor.visit_u64(u)
                } else if let Some(i) = n.as_i64() {
                    visitor.visit_i64(i)
                } else {
                    visitor.visit_f64(n.as_f64().unwrap_or(f64::NAN))
                }
            }
            Value::String(s) => visitor.visit_string(s),
            Value::Array(items) => {
                let mut seq = SeqDeserializer::new(items.into_iter().map(ValueDeserializer));
                let out = visitor.visit_seq(&mut seq)?;
                seq.end()?;
                Ok(out)
            }
            Value::Object(map) => {
                let mut m = MapDeserializer::new(map.into_iter().map(|(k, v)| (k, ValueDeserializer(v))));
                let out = visitor.visit_map(&mut m)?;
                m.end()?;
                Ok(out)
            }
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ReadError> {
        match self.0 {
            Value::Null => visitor.visit_none(),
            other => visitor.visit_some(ValueDeserializer(other)),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(self, _: &'static str, visitor: V) -> Result<V::Value, ReadError> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _: &'static str,
        _: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, ReadError> {
        match self.0 {
            Value::String(s) => visitor.visit_enum(s.into_deserializer()),
            Value::Object(map) if map.len() == 1 => {
                let (variant, value) = map.into_iter().next().expect("one entry");
                visitor.visit_enum(EnumDeserializer { variant, value })
            }
            other => Err(de::Error::invalid_type(unexpected(&other), &"a variant name, or an object of one entry")),
        }
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ReadError> {
        visitor.visit_unit()
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf unit unit_struct seq tuple tuple_struct map struct identifier
    }
}

fn unexpected(v: &Value) -> de::Unexpected<'_> {
    match v {
        Value::Null => de::Unexpected::Unit,
        Value::Bool(b) => de::Unexpected::Bool(*b),
        Value::Number(n) => n.as_f64().map_or(de::Unexpected::Other("number"), de::Unexpected::Float),
        Value::String(s) => de::Unexpected::Str(s),
        Value::Array(_) => de::Unexpected::Seq,
        Value::Object(_) => de::Unexpected::Map,
    }
}

/// An externally tagged enum's `{"variant": value}`.
struct EnumDeserializer {
    variant: String,
    value: Value,
}

impl<'de> de::EnumAccess<'de> for EnumDeserializer {
    type Error = ReadError;
    type Variant = ValueDeserializer;

    fn variant_seed<S: de::DeserializeSeed<'de>>(self, seed: S) -> Result<(S::Value, ValueDeserializer), ReadError> {
        let variant = seed.deserialize(self.variant.into_deserializer())?;
        Ok((variant, ValueDeserializer(self.value)))
    }
}

impl<'de> de::VariantAccess<'de> for ValueDeserializer {
    type Error = ReadError;

    fn unit_variant(self) -> Result<(), ReadError> {
        match self.0 {
            Value::Null => Ok(()),
            other => Err(de::Error::invalid_type(unexpected(&other), &"a unit variant")),
        }
    }

    fn newtype_variant_seed<S: de::DeserializeSeed<'de>>(self, seed: S) -> Result<S::Value, ReadError> {
        seed.deserialize(self)
    }

    fn tuple_variant<V: Visitor<'de>>(self, _: usize, visitor: V) -> Result<V::Value, ReadError> {
        de::Deserializer::deserialize_any(self, visitor)
    }

    fn struct_variant<V: Visitor<'de>>(self, _: &'static [&'static str], visitor: V) -> Result<V::Value, ReadError> {
        de::Deserializer::deserialize_any(self, visitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        gain: f64,
        #[serde(default)]
        steps: Option<u32>,
    }

    #[derive(Debug, PartialEq, serde::Deserialize)]
    #[serde(deny_unknown_fields, rename_all = "kebab-case")]
    enum Mode {
        AsPrinted,
        Corrected,
    }

    #[derive(Debug, PartialEq, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        escape: Inner,
        mode: Mode,
        list: Vec<f64>,
    }

    #[test]
    fn reads_what_serde_json_reads_and_keeps_an_unknown_field_as_structure() {
        let ok = serde_json::json!({"escape": {"gain": 2, "steps": null}, "mode": "as-printed", "list": [1, 2.5]});
        let direct: Outer = serde_json::from_value(ok.clone()).unwrap();
        assert_eq!(read::<Outer>(ok).unwrap(), direct);
        let (path, e) =
            read::<Outer>(serde_json::json!({"escape": {"gian": 2}, "mode": "corrected", "list": []})).unwrap_err();
        assert_eq!(path, "escape.gian");
        assert_eq!(e, ReadError::UnknownField { name: "gian".into(), expected: &["gain", "steps"] });
        // Anything else in serde_json's words.
        let bad = serde_json::json!({"escape": {"gain": "high"}, "mode": "corrected", "list": []});
        let serde_says = serde_json::from_value::<Outer>(bad.clone()).unwrap_err().to_string();
        let (path, e) = read::<Outer>(bad).unwrap_err();
        assert_eq!(path, "escape.gain");
        assert!(serde_says.starts_with(&e.to_string()), "{serde_says} / {e}");
        let (_, e) =
            read::<Outer>(serde_json::json!({"escape": {"gain": 1}, "mode": "printedd", "list": []})).unwrap_err();
        assert!(e.to_string().starts_with("unknown variant `printedd`"), "{e}");
    }
}
