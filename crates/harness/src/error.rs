//! Two kinds of failure: bad input, which the user can fix (exit code 2), and everything else
//! (exit code 1).

use std::fmt;
use std::path::Path;

/// Bad input: a file that cannot be read or parsed, a field out of range, an unknown
/// setting. The message names the file and the field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError(pub String);

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// An [`InputError`] as an `anyhow::Error`.
pub fn input(message: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(InputError(message.into()))
}

/// An [`InputError`] about `path`.
pub fn input_in(path: &Path, message: impl fmt::Display) -> anyhow::Error {
    input(format!("{}: {message}", path.display()))
}

/// Whether an error (anywhere in its chain) is bad input.
#[must_use]
pub fn is_input_error(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.downcast_ref::<InputError>().is_some())
}

/// Names the option that raises a limit in a message that says one was exceeded: `obstacles`
/// and `steps` are what the front end calls the two limits (`--max-obstacles` and
/// `--max-steps-limit` on the command line, keywords in Python). Other errors pass unchanged.
#[must_use]
pub fn with_limit_hint(e: anyhow::Error, obstacles: &str, steps: &str) -> anyhow::Error {
    let text = format!("{e:#}");
    let option = if text.contains("obstacles exceed the limit") {
        obstacles
    } else if text.contains("steps") && text.contains("exceeds the limit") {
        steps
    } else {
        return e;
    };
    input(format!("{text} (raise it with {option})"))
}

/// The process exit code for an error.
#[must_use]
pub fn exit_code(e: &anyhow::Error) -> i32 {
    if is_input_error(e) {
        2
    } else {
        1
    }
}
