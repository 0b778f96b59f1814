//! What every task file shares, whatever its kind (push or pull, kick, walk): the default
//! model path, its `kind` read before the rest, TOML read with the line and column of any
//! error, range checks, and why a file is refused ([`TaskError`]).

/// The model a task names when it names none: the repository's HRP-4, relative to the task.
pub const DEFAULT_MODEL: &str = "../models/hrp4.xml";

/// The shortest control period a task may have [s]: the preview servo's Riccati solve is
/// stabilising down to it for every weight tried, and first fails at 1e-6 s (Q = 1, R = 1e-6).
/// Planning is O(samples × preview samples): push_box_10kg takes about 90 s and 650 MB at it.
pub const MIN_DT_S: f64 = 1e-5;

/// Why a task spec is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TaskError {
    /// The file cannot be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// What the OS said.
        message: String,
    },
    /// Not valid TOML, or not the task format (unknown or missing field, wrong type).
    #[error("{path}:{line}:{column}: {message}")]
    Syntax {
        /// The file.
        path: String,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A value outside its allowed range.
    #[error("{field} = {value} is outside the allowed range {allowed}")]
    Range {
        /// Dotted field name, e.g. `object.mass_kg`.
        field: &'static str,
        /// The value given.
        value: String,
        /// The allowed range, with units.
        allowed: &'static str,
    },
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Checks `value` against a range; NaN and infinities are always out.
pub(crate) fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<(), TaskError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(TaskError::Range {
            field,
            value: wbc_model::number::short(value),
            allowed,
        })
    }
}

/// Deserialises TOML, with the line and column of any error.
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, path: &str) -> Result<T, TaskError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((1, 1), |s| line_col(text, s.start));
        TaskError::Syntax {
            path: path.to_string(),
            line,
            column,
            message: e.message().trim().to_string(),
        }
    })
}

/// The `kind` of a task file, read before the rest (push and pull tasks and kick tasks have
/// different fields).
pub fn kind_of(text: &str, path: &str) -> Result<String, TaskError> {
    let table: toml::Table = parse_toml(text, path)?;
    match table.get("kind").and_then(|k| k.as_str()) {
        Some(k) => Ok(k.to_string()),
        None => Err(TaskError::Syntax {
            path: path.to_string(),
            line: 1,
            column: 1,
            message: "missing field `kind` (push, pull or kick)".into(),
        }),
    }
}
