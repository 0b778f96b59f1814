//! What would compile when a task is refused (`wbc compile --suggest`, issue 32): the task's
//! nearest variants along the limits that usually bind — the timing left to the compiler, a
//! shorter distance, a lighter object, the hands lower or higher — each compiled as `wbc
//! compile` compiles it (the dry run and the plays), the first that compiles on each ladder
//! given as a TOML snippet to paste into the task.

use toml_edit::{DocumentMut, value};
use wbc_compiler::compile::{CompileOptions, TaskSource};
use wbc_compiler::task::TaskSpec;
use wbc_compiler::timing::Duration;
use wbc_model::number::Short;

use super::trial::Trial;

/// A variant of the task that compiles.
#[derive(Debug, Clone, PartialEq)]
pub struct Suggestion {
    /// What changed, in words ("the distance 0.075 m instead of 0.1 m").
    pub what: String,
    /// The lines to put in the task (TOML).
    pub snippet: String,
}

/// One value to try: (table, key, value).
type Edit = (&'static str, &'static str, f64);

/// The ladders tried, each nearest first: the value of one field.
fn ladders(spec: &TaskSpec) -> Vec<(&'static str, Vec<Edit>)> {
    let d = spec.phases.distance_m;
    let m = spec.object.mass_kg;
    let z = spec.hands.height_m;
    let scaled = |table, key, v: f64, ks: &[f64]| ks.iter().map(|k| (table, key, v * k)).collect();
    vec![
        (
            "the largest distance",
            scaled("phases", "distance_m", d, &[0.9, 0.75, 0.5, 0.25]),
        ),
        (
            "the largest mass",
            scaled("object", "mass_kg", m, &[0.9, 0.75, 0.5, 0.25]),
        ),
        (
            "the hands' height",
            [-0.05, 0.05, -0.1, 0.1, -0.2, 0.2]
                .iter()
                .map(|dz| ("hands", "height_m", z + dz))
                .filter(|e| (0.3..=2.0).contains(&e.2))
                .collect(),
        ),
    ]
}

/// The refused `task`'s variants that compile, one per ladder at most, and the timing left to
/// the compiler when the task gives it.
pub fn suggest(
    task: &TaskSource,
    spec: &TaskSpec,
    opts: &CompileOptions,
    trial: &dyn Trial,
) -> Vec<Suggestion> {
    let strict = CompileOptions {
        allow_infeasible: false,
        ..*opts
    };
    let compile = |text: String| {
        let source = TaskSource {
            text,
            ..task.clone()
        };
        super::compile(&source, &strict, Some(trial)).ok()
    };
    let mut out = Vec::new();
    if !spec.free.any()
        && let Some(text) = without_timing(&task.text)
        && let Some(chosen) = compile(text).and_then(|o| o.chosen)
    {
        out.push(Suggestion {
            what: "the timing left to wbc compile, which chooses".into(),
            snippet: snippet(&chosen.durations),
        });
    }
    for (name, ladder) in ladders(spec) {
        for (table, key, v) in ladder {
            let v = (v * 1000.0).round() / 1000.0;
            let Some(text) = with(&task.text, table, key, v) else {
                continue;
            };
            if compile(text).is_some() {
                out.push(Suggestion {
                    what: format!("{name} tried: {table}.{key} = {}", Short(v)),
                    snippet: format!("[{table}]\n{key} = {v:?}"),
                });
                break;
            }
        }
    }
    out
}

/// Durations as TOML lines, table by table.
fn snippet(durations: &[(Duration, f64)]) -> String {
    let mut lines = Vec::new();
    let mut table = "";
    for (d, v) in durations {
        let (t, key) = d.field().split_once('.').unwrap_or(("", d.field()));
        if t != table {
            lines.push(format!("[{t}]"));
            table = t;
        }
        lines.push(format!("{key} = {v:?}"));
    }
    lines.join("\n")
}

/// `text` with `table.key = v`.
fn with(text: &str, table: &str, key: &str, v: f64) -> Option<String> {
    let mut doc: DocumentMut = text.parse().ok()?;
    doc.get_mut(table)?.as_table_mut()?.insert(key, value(v));
    Some(doc.to_string())
}

/// `text` without any of the durations the compiler can choose.
fn without_timing(text: &str) -> Option<String> {
    let mut doc: DocumentMut = text.parse().ok()?;
    for d in Duration::ALL {
        let (table, key) = d.field().split_once('.')?;
        if let Some(t) = doc.get_mut(table).and_then(|t| t.as_table_mut()) {
            t.remove(key);
        }
    }
    Some(doc.to_string())
}
