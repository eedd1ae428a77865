//! What the study files share: reading a JSON file into a typed spec with errors that name
//! the file and the field, and settings that `extend` other entries' settings.

use std::path::Path;

use harness::error::{input, input_in};
use harness::io;
use harness::settings::Settings;
use serde::de::DeserializeOwned;

/// Reads a JSON file into `T`; a syntax error or a field of the wrong shape names the file
/// and the field.
pub fn read_json<T: DeserializeOwned>(path: &Path) -> anyhow::Result<T> {
    let text = io::read_text(path)?;
    parse_json(&text, path)
}

/// Parses `text`, which came from `path` (or what stands for it in messages), with the errors
/// of [`read_json`].
pub fn parse_json<T: DeserializeOwned>(text: &str, path: &Path) -> anyhow::Result<T> {
    if text.trim().is_empty() {
        return Err(input_in(path, "the file is empty"));
    }
    let mut de = serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let at = e.path().to_string();
        let inner = e.into_inner();
        if inner.is_syntax() || inner.is_eof() {
            input_in(path, format!("not valid JSON: {inner}"))
        } else {
            input_in(path, format!("field `{at}`: {inner}"))
        }
    })
}

/// No settings: an empty object (the default of every `settings` field of a study file).
pub(crate) fn no_settings() -> serde_json::Value {
    serde_json::Value::Object(serde_json::Map::new())
}

/// An entry of a study file that may build on another's settings.
pub trait Extends {
    /// The name others extend it by.
    fn name(&self) -> String;
    /// The entry it builds on, if any.
    fn extends(&self) -> Option<&str>;
    /// Its own settings, as written.
    fn own_settings(&self) -> &serde_json::Value;
}

/// The settings of entry `index`: those of the entries it extends, in order, then its own.
/// `at` names the list in errors (`experiments[3].variants`).
pub fn settings_of<E: Extends>(entries: &[E], index: usize, at: &str) -> anyhow::Result<Settings> {
    let mut chain = vec![index];
    let mut current = &entries[index];
    while let Some(parent) = current.extends() {
        let Some(p) = entries.iter().position(|e| e.name() == parent) else {
            return Err(input(format!("{at}[{index}].extends: no entry is called {parent:?}")));
        };
        if chain.contains(&p) {
            return Err(input(format!("{at}[{index}].extends: {parent:?} extends itself in a loop")));
        }
        chain.push(p);
        current = &entries[p];
    }
    let mut settings = Settings::new();
    for &i in chain.iter().rev() {
        let own =
            Settings::from_json(entries[i].own_settings()).map_err(|e| input(format!("{at}[{i}].settings: {e}")))?;
        settings.extend(&own);
    }
    Ok(settings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{json, Value};

    struct E(&'static str, Option<&'static str>, Value);
    impl Extends for E {
        fn name(&self) -> String {
            self.0.into()
        }
        fn extends(&self) -> Option<&str> {
            self.1
        }
        fn own_settings(&self) -> &Value {
            &self.2
        }
    }

    #[test]
    fn extends_chains_in_order_and_rejects_loops() {
        let es = [
            E("c", Some("b"), json!({"wilschut.k": 3})),
            E("a", None, json!({"wilschut.k": 1, "wilschut.eta": 2})),
            E("b", Some("a"), json!({"wilschut.k": 2})),
        ];
        let s = settings_of(&es, 0, "list").unwrap();
        assert_eq!(s.to_json(), json!({"wilschut": {"k": 3, "eta": 2}}));
        let looped = [E("a", Some("b"), json!({})), E("b", Some("a"), json!({}))];
        assert!(format!("{:#}", settings_of(&looped, 0, "list").unwrap_err()).contains("loop"));
        let missing = [E("a", Some("z"), json!({}))];
        assert!(format!("{:#}", settings_of(&missing, 0, "list").unwrap_err()).contains("\"z\""));
    }
}
