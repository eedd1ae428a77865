//! Planner settings as JSON overlays: the one router of `--set key=value`, a scenario's
//! `settings`, a study's variants and a sweep's fixed settings and axes.
//!
//! A key is a dotted path into a planner's configuration (`escape.gain`). When its first
//! segment is a planner id (`wilschut.escape.gain`) the setting is for that planner only;
//! otherwise it is for every planner of the run, and one that does not have the field
//! rejects it. Values are JSON; on the command line, text that is not JSON is a string, and
//! `on`/`yes` and `off`/`no` are booleans.
//!
//! Overlays merge field by field; an object replaces a scalar (`"adaptive": {"rate": 0.2}`
//! over `null` turns the option on with one constant changed), and `true` over an object
//! keeps the object (an option already on stays as it was set).

use std::collections::BTreeMap;

use serde_json::{Map, Value};

use crate::registry::PlannerId;

/// Merges `overlay` into `base`.
pub fn merge(base: &mut Value, overlay: &Value) {
    match (base, overlay) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (Value::Object(_), Value::Bool(true)) => {}
        (slot, v) => *slot = v.clone(),
    }
}

/// `{"a": {"b": value}}` for the path `a.b`.
#[must_use]
pub fn at_path(path: &str, value: Value) -> Value {
    path.rsplit('.').fold(value, |inner, key| {
        let mut m = Map::new();
        m.insert(key.to_string(), inner);
        Value::Object(m)
    })
}

/// A command-line value: JSON where it parses, `on`/`off`/`yes`/`no` as booleans, else text.
#[must_use]
pub fn parse_value(text: &str) -> Value {
    let t = text.trim();
    match t {
        "on" | "yes" => Value::Bool(true),
        "off" | "no" => Value::Bool(false),
        _ => serde_json::from_str(t).unwrap_or_else(|_| Value::String(t.to_string())),
    }
}

/// The settings of a run: an overlay for every planner, and one per planner.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Settings {
    all: Value,
    by_planner: BTreeMap<PlannerId, Value>,
}

impl Settings {
    #[must_use]
    pub fn new() -> Self {
        Settings { all: Value::Object(Map::new()), by_planner: BTreeMap::new() }
    }

    /// Sets `key` (a dotted path, maybe led by a planner id) to `value`.
    pub fn set(&mut self, key: &str, value: Value) {
        let (target, rest) = match key.split_once('.') {
            Some((first, rest)) => match PlannerId::parse(first) {
                Some(id) => (Some(id), rest),
                None => (None, key),
            },
            None => (None, key),
        };
        let overlay = at_path(rest, value);
        match target {
            Some(id) => merge(self.by_planner.entry(id).or_insert_with(|| Value::Object(Map::new())), &overlay),
            None => merge(&mut self.all, &overlay),
        }
    }

    /// Merges `overlay` into the settings for planner `id` alone.
    pub fn set_for(&mut self, id: PlannerId, overlay: &Value) {
        merge(self.by_planner.entry(id).or_insert_with(|| Value::Object(Map::new())), overlay);
    }

    /// Reads `KEY=VALUE`.
    pub fn parse_assignment(text: &str) -> Result<(String, Value), String> {
        let (k, v) = text.split_once('=').ok_or_else(|| format!("{text:?}: expected KEY=VALUE"))?;
        let k = k.trim();
        if k.is_empty() || k.split('.').any(str::is_empty) {
            return Err(format!("{text:?}: the key must be a dotted path such as wilschut.escape.gain"));
        }
        Ok((k.to_string(), parse_value(v)))
    }

    /// From `KEY=VALUE` pairs, in order.
    pub fn from_assignments(pairs: &[String]) -> Result<Settings, String> {
        let mut s = Settings::new();
        for p in pairs {
            let (k, v) = Settings::parse_assignment(p)?;
            s.set(&k, v);
        }
        Ok(s)
    }

    /// From a JSON object whose keys are dotted paths or nest (`{"wilschut.alpha_v": 0}` is
    /// `{"wilschut": {"alpha_v": 0}}`).
    pub fn from_json(value: &Value) -> Result<Settings, String> {
        let Value::Object(map) = value else {
            return Err(format!("expected an object of settings, got {value}"));
        };
        let mut s = Settings::new();
        for (k, v) in map {
            if k.is_empty() || k.split('.').any(str::is_empty) {
                return Err(format!("`{k}` is not a dotted path"));
            }
            // A planner id alone routes the whole object to it.
            match (PlannerId::parse(k), v) {
                (Some(id), Value::Object(_)) => s.set_for(id, v),
                _ => s.set(k, v.clone()),
            }
        }
        Ok(s)
    }

    /// `other` over these settings.
    pub fn extend(&mut self, other: &Settings) {
        merge(&mut self.all, &other.all);
        for (id, v) in &other.by_planner {
            merge(self.by_planner.entry(*id).or_insert_with(|| Value::Object(Map::new())), v);
        }
    }

    /// The overlays for planner `id`, in the order they apply.
    pub fn overlays(&self, id: PlannerId) -> impl Iterator<Item = &Value> {
        std::iter::once(&self.all).chain(self.by_planner.get(&id))
    }

    /// Whether any setting is for planner `id`.
    #[must_use]
    pub fn touches(&self, id: PlannerId) -> bool {
        self.overlays(id).any(|v| v.as_object().is_some_and(|m| !m.is_empty()))
    }

    /// Whether the settings are for `id` alone.
    #[must_use]
    pub fn only_for(&self, id: PlannerId) -> bool {
        self.all.as_object().is_none_or(Map::is_empty) && self.by_planner.keys().all(|k| *k == id)
    }

    /// Every setting as one JSON object (planner overlays under their ids), for digests and
    /// messages.
    #[must_use]
    pub fn to_json(&self) -> Value {
        let mut out = self.all.clone();
        for (id, v) in &self.by_planner {
            merge(&mut out, &at_path(id.as_str(), v.clone()));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn keys_route_by_their_first_segment() {
        let mut s = Settings::new();
        s.set("wilschut.escape.gain", json!(0.2));
        s.set("alpha_v", json!(0));
        s.set("mouton.ghosts", json!(false));
        let w: Vec<&Value> = s.overlays(PlannerId::WILSCHUT).collect();
        assert_eq!(w, [&json!({"alpha_v": 0}), &json!({"escape": {"gain": 0.2}})]);
        assert!(s.touches(PlannerId::STRAIGHT_LINE));
        assert_eq!(
            s.to_json(),
            json!({"alpha_v": 0, "mouton": {"ghosts": false}, "wilschut": {"escape": {"gain": 0.2}}})
        );
    }

    #[test]
    fn json_objects_may_nest_or_use_dotted_keys() {
        let a = Settings::from_json(&json!({"wilschut.escape.gain": 1, "wilschut": {"k": 0}})).unwrap();
        let b = Settings::from_json(&json!({"wilschut": {"escape": {"gain": 1}, "k": 0}})).unwrap();
        assert_eq!(a, b);
        assert!(a.only_for(PlannerId::WILSCHUT) && !a.touches(PlannerId::MOUTON));
        assert!(Settings::from_json(&json!({"a..b": 1})).is_err());
        assert!(Settings::from_json(&json!([1])).is_err());
    }

    #[test]
    fn merging_turns_options_on_without_losing_their_settings() {
        let mut base = json!({"adaptive": null, "decay": {"factor": 0.5}, "k": 2});
        merge(&mut base, &json!({"adaptive": {"rate": 0.2}, "decay": true, "k": 0}));
        assert_eq!(base, json!({"adaptive": {"rate": 0.2}, "decay": {"factor": 0.5}, "k": 0}));
        merge(&mut base, &json!({"decay": false}));
        assert_eq!(base["decay"], json!(false));
    }

    #[test]
    fn command_line_values() {
        assert_eq!(parse_value("2.5e-1"), json!(0.25));
        assert_eq!(parse_value(" off "), json!(false));
        assert_eq!(parse_value("as-printed"), json!("as-printed"));
        assert_eq!(parse_value("{\"rate\": 1}"), json!({"rate": 1}));
        assert_eq!(Settings::parse_assignment("a.b=1").unwrap(), ("a.b".into(), json!(1)));
        assert!(Settings::parse_assignment("novalue").is_err());
        assert!(Settings::parse_assignment(".x=1").is_err());
    }
}
